"""One PointMassImpact FMU instance driven through fmpy, reused from case to case.

Everything the studies compute comes from the FMU: this module only sets values, steps
and reads outputs through fmpy's `FMU2Slave` (its `fmi2*` calls, with value-reference
arrays built once per batch so that a case costs a handful of FMI calls).
"""

from __future__ import annotations

import hashlib
import itertools
import os
import pathlib
import shutil
import tempfile
from ctypes import byref, c_char_p, c_double, c_int, c_uint
from dataclasses import dataclass, field

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)
from fmpy.logging import addLoggerProxy

_PACKAGE = pathlib.Path(__file__).resolve().parent

#: The FMUs inside the package (package data, both FMI 2.0 and 3.0 with every platform
#: built): the wheel carries them; in a checkout .ci/setup.sh and .ci/build-all copy the
#: built FMUs of target/fmu here.
PACKAGED_FMUS = _PACKAGE / "fmus"

#: Where the studies write target/study/NAME: the checkout this package lives in, or,
#: installed from the wheel, the current folder.
REPOSITORY = _PACKAGE.parent.parent if (_PACKAGE.parent.parent / "Cargo.toml").is_file() else pathlib.Path.cwd()


def default_fmu() -> pathlib.Path:
    """The FMU the studies use: `$PMI_FMU`, else the FMI 2.0 FMU inside the package (a
    checkout's target/fmu is used only when given: fmu=..., --fmu PATH or PMI_FMU)."""
    return pathlib.Path(os.environ.get("PMI_FMU", PACKAGED_FMUS / "PointMassImpact.fmu"))


def resolve_fmu(fmu) -> pathlib.Path:
    path = pathlib.Path(fmu) if fmu is not None else default_fmu()
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} is missing: in a checkout, `bash .ci/setup.sh` builds the FMUs and copies them into the package "
            "(or pass fmu=... / --fmu PATH / set PMI_FMU, e.g. target/fmu/PointMassImpact.fmu)")
    return path


def fmu_platforms(fmu) -> list[str]:
    """The platforms an FMU has binaries for (its binaries/ folders)."""
    import zipfile

    with zipfile.ZipFile(fmu) as z:
        return sorted({n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2
                       and not n.endswith("/")})


#: Result columns of an impact, read after take-off (the contract of `run_impacts`).
RESULT_COLUMNS = ["R_en", "R_et", "alpha_1", "alpha_2", "t_c", "n_impacts", "phase", "zeta_t_used", "error"]

#: Convenience inputs: incidence speed and angle from the normal, turned into v1, v3 by eq. (2).
INCIDENCE_INPUTS = ("v_i", "alpha_1_deg")


@dataclass
class Variable:
    name: str
    vr: int
    type: str  # "Real", "Integer", "Enumeration", "Boolean", "String"
    causality: str
    variability: str
    items: list[str] = field(default_factory=list)  # enumeration item names, 1-based codes
    start: float | None = None  # the start value, where the variable has one


class ModelInfo:
    """What the model description says about the variables (read once per FMU file)."""

    def __init__(self, fmu: pathlib.Path):
        md = read_model_description(str(fmu))
        self.guid = md.guid
        self.model_identifier = md.coSimulation.modelIdentifier
        self.variables: dict[str, Variable] = {}
        for v in md.modelVariables:
            items = [i.name for i in v.declaredType.items] if v.type == "Enumeration" and v.declaredType is not None else []
            start = float(v.start) if v.start is not None and v.type in ("Real", "Integer", "Enumeration") else None
            self.variables[v.name] = Variable(v.name, v.valueReference, v.type, v.causality, v.variability, items, start)

    def settable(self) -> list[str]:
        """Names a case may set: parameters, inputs and start values of the state."""
        return [v.name for v in self.variables.values()
                if v.causality in ("parameter", "input") or (v.causality == "output" and v.variability == "continuous"
                                                               and v.type == "Real" and v.name in ("x1", "x3", "v1", "v3"))]

    def code(self, name: str, value) -> int:
        """The integer an Integer or Enumeration variable takes for `value` (a code or an item name)."""
        var = self.variables[name]
        if isinstance(value, str):
            if value not in var.items:
                raise ValueError(f"{name}: {value!r} is not one of {', '.join(var.items)}")
            return var.items.index(value) + 1
        if isinstance(value, float) and not float(value).is_integer():
            raise ValueError(f"{name}: {value!r} is not an integer")
        return int(value)


# fmpy's native logger proxy (addLoggerProxy) keeps one Python logger per process: the
# last one registered receives every instance's messages. So there is one logger, which
# hands each message to the list of the instance it names.
_MESSAGES: dict[str, list] = {}
_NAMES = itertools.count()


def _dispatch(env, instance, status, category, message):
    target = _MESSAGES.get(instance.decode(errors="replace") if instance else "")
    if target is not None:
        target.append((status, category.decode(errors="replace"), message.decode(errors="replace")))


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)


class MissingPlatformError(FileNotFoundError):
    """The FMU has no binary for the running platform (the message names those it has)."""


class Runner:
    """One FMU instance (fmpy `FMU2Slave`), reset between cases.

    The FMU file is extracted to a private temporary folder that `close()` removes.
    """

    def __init__(self, fmu=None, name: str = "point_mass_impact"):
        self.path = resolve_fmu(fmu)
        self.info = ModelInfo(self.path)
        self._dir = tempfile.mkdtemp(prefix="pmi_")
        extract(str(self.path), self._dir)
        self.messages: list[tuple[int, str, str]] = []
        name = f"{name}-{os.getpid()}-{next(_NAMES)}"
        _MESSAGES[name] = self.messages
        self.name = name
        # The callbacks must outlive the instance: keep a reference on self.
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = _LOGGER
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self._callbacks))
        try:
            self.slave = FMU2Slave(guid=self.info.guid, unzipDirectory=self._dir,
                                   modelIdentifier=self.info.model_identifier, instanceName=name)
        except Exception as exc:
            from fmpy import platform
            shutil.rmtree(self._dir, ignore_errors=True)
            _MESSAGES.pop(name, None)
            if platform in fmu_platforms(self.path):
                raise
            # No binary for this platform: fmpy's own message, and the platforms the FMU has.
            raise MissingPlatformError(f"{exc} (this machine is {platform}; {self.path.name} has binaries for: "
                                       f"{', '.join(fmu_platforms(self.path)) or 'none'})") from exc
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=False)
        self.c = self.slave.component
        vr = {n: v.vr for n, v in self.info.variables.items()}
        self._tc_vr = (c_uint * 1)(vr["t_c"])
        self._tc = (c_double * 1)()
        names = ["R_en_last", "R_et_last", "alpha_1_last", "alpha_2_last", "t_c_last", "zeta_t_impact"]
        self._out_vr = (c_uint * len(names))(*[vr[n] for n in names])
        self._out = (c_double * len(names))()
        self._n_vr = (c_uint * 1)(vr["n_impacts"])
        self._n = (c_int * 1)()
        self._phase_vr = (c_uint * 1)(vr["phase"])
        self._phase = (c_char_p * 1)()

    # -- helpers -------------------------------------------------------------------------

    def error_text(self, exc: Exception) -> str:
        """The FMU's own error messages since the case began, else the exception."""
        logged = [m for s, _, m in self.messages if s >= 3]
        return " | ".join(logged) if logged else str(exc)

    def vr_array(self, names):
        return (c_uint * len(names))(*[self.info.variables[n].vr for n in names])

    def reader(self, name: str):
        """A function returning the current value of a Real, Integer or Boolean variable."""
        var = self.info.variables[name]
        vr = (c_uint * 1)(var.vr)
        s, c = self.slave, self.c
        if var.type == "Real":
            value = (c_double * 1)()
            return lambda: (s.fmi2GetReal(c, vr, 1, value), value[0])[1]
        value = (c_int * 1)()
        get = s.fmi2GetBoolean if var.type == "Boolean" else s.fmi2GetInteger
        return lambda: (get(c, vr, 1, value), value[0])[1]

    def start_case(self, real_vr, real_values, int_vr, int_values):
        """Reset, set the case's values and initialize (time 0)."""
        self.messages.clear()
        s, c = self.slave, self.c
        s.fmi2Reset(c)
        if len(real_vr):
            s.fmi2SetReal(c, real_vr, len(real_vr), real_values)
        if len(int_vr):
            s.fmi2SetInteger(c, int_vr, len(int_vr), int_values)
        s.fmi2EnterInitializationMode(c)
        s.fmi2ExitInitializationMode(c)

    def impact(self, duration: float, max_steps: int):
        """Steps across one impact: one fmi2DoStep of `duration` (default 1.5 t_c), then more
        steps of t_c while the mass is still in contact, at most `max_steps` in all.
        Returns (R_en, R_et, alpha_1, alpha_2, t_c, zeta_t_used, n_impacts, phase, still_in_contact)."""
        s, c = self.slave, self.c
        s.fmi2GetReal(c, self._tc_vr, 1, self._tc)
        t_c = self._tc[0]
        h = duration if duration > 0 else 1.5 * t_c
        t = 0.0
        for _ in range(max_steps):
            s.fmi2DoStep(c, t, h, 1)
            t += h
            s.fmi2GetString(c, self._phase_vr, 1, self._phase)
            if self._phase[0] == b"flight":
                break
            h = t_c
        s.fmi2GetReal(c, self._out_vr, len(self._out_vr), self._out)
        s.fmi2GetInteger(c, self._n_vr, 1, self._n)
        o = self._out
        phase = self._phase[0].decode()
        return o[0], o[1], o[2], o[3], o[4], o[5], self._n[0], phase, phase != "flight", t

    def close(self):
        try:
            self.slave.freeInstance()
        finally:
            _MESSAGES.pop(self.name, None)
            shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def file_digest(path: pathlib.Path) -> str:
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


__all__ = ["Runner", "ModelInfo", "FMICallException", "default_fmu", "resolve_fmu", "fmu_platforms", "PACKAGED_FMUS",
           "MissingPlatformError", "RESULT_COLUMNS", "INCIDENCE_INPUTS",
           "file_digest"]
