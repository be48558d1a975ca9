"""Shared helpers for driving PointMassImpact.fmu through fmpy."""

import importlib.util
import math
import os
import pathlib
import shutil
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU = pathlib.Path(os.environ.get("PMI_FMU", ROOT / "target" / "fmu" / "PointMassImpact.fmu"))


def bench_script(name):
    """A script of benches/ (not part of the installed package), loaded as a module."""
    path = ROOT / "benches" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"benches_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def restitution_from_zeta(z):
    """Eq. (15)."""
    return math.exp(-z * math.pi / math.sqrt(1 - z * z))


def sticking_ratio(kt_kn, zn, zt):
    """Eq. (19)."""
    w = math.sqrt(kt_kn) * math.sqrt((1 - zt * zt) / (1 - zn * zn))
    b = zt * math.sqrt(kt_kn) / math.sqrt(1 - zn * zn)
    return math.exp(-b * math.pi) * (math.cos(math.pi * w) - zt / math.sqrt(1 - zt * zt) * math.sin(math.pi * w))


class Slave:
    """An FMU2Slave with a logger that records every formatted message."""

    def __init__(self, name="pmi", logging_on=True):
        self.md = read_model_description(str(FMU))
        self.dir = extract(str(FMU))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []

        def record(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(record)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(self.callbacks))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)

    def real(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def close(self):
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)
