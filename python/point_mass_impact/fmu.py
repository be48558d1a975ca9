"""One PointMassImpact FMU instance driven through fmpy, reused from case to case.

Everything the studies compute comes from the FMU: this module only sets values, steps
and reads outputs through fmpy's `FMU2Slave` (its `fmi2*` calls, with value-reference
arrays built once per batch so that a case costs a handful of FMI calls).
"""

from __future__ import annotations

import hashlib
import itertools
import math
import os
import pathlib
import shutil
import tempfile
from ctypes import byref, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p
from dataclasses import dataclass, field

import numpy as np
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


def resolve_fmu(fmu, label: str = "fmu=") -> pathlib.Path:
    """The FMU's absolute path (fmpy may leave the working folder elsewhere after a failed
    load, so a relative one would not be found again); an empty path (ValueError: pathlib
    would read it as the current folder), a missing or an FMI 3.0 file refused, the message
    naming the argument as `label` (the CLI passes --fmu)."""
    if fmu is None and "PMI_FMU" in os.environ:
        fmu, label = os.environ["PMI_FMU"], "PMI_FMU"
    if fmu is not None and str(fmu).strip() == "":
        raise ValueError(f"{label} {str(fmu)!r} is empty: give the path of PointMassImpact.fmu (FMI 2.0)")
    path = (pathlib.Path(fmu) if fmu is not None else default_fmu()).absolute()
    if not path.is_file():
        if fmu is not None:
            what = "is a folder, not an FMU file" if path.is_dir() else "no such file"
            raise FileNotFoundError(f"{label} {fmu}: {what}")
        raise FileNotFoundError(
            f"{path} is missing: in a checkout, `bash .ci/setup.sh` builds the FMUs and copies them into the package "
            "(or pass fmu=... / --fmu PATH / set PMI_FMU, e.g. target/fmu/PointMassImpact.fmu)")
    version = _fmi_version(path)
    if version != "2.0":
        raise FileNotFoundError(
            f"{path.name} is an FMI {version} FMU: the studies drive the FMI 2.0 one (PointMassImpact.fmu)")
    return path


def _fmi_version(path: pathlib.Path) -> str:
    """The fmiVersion attribute of the FMU's model description ("unknown" if unreadable)."""
    import re
    import zipfile

    try:
        with zipfile.ZipFile(path) as z:
            head = z.read("modelDescription.xml")[:4096].decode("utf-8", errors="replace")
    except (OSError, KeyError, zipfile.BadZipFile):
        return "unknown"
    m = re.search(r'fmiVersion\s*=\s*"([^"]*)"', head)
    return m.group(1) if m else "unknown"


def fmu_platforms(fmu) -> list[str]:
    """The platforms an FMU has binaries for (its binaries/ folders)."""
    import zipfile

    with zipfile.ZipFile(fmu) as z:
        return sorted({n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2
                       and not n.endswith("/")})


#: The FMU outputs read after each impact, in the order of the result columns: the Real
#: ones first (rad, s; the tangential damping ratio the impact used), then the impact
#: count, the phase at the end and the target rules' status. `run_impacts` (batch.py)
#: reads exactly these; fmpy_tests checks each against the model descriptions.
IMPACT_OUTPUTS = ("R_en_last", "R_et_last", "alpha_1_last", "alpha_2_last", "t_c_last", "zeta_t_impact",
                  "n_impacts", "phase", "target_status")

#: How many of IMPACT_OUTPUTS, from the start, are Real outputs.
IMPACT_REAL_COUNT = 6

#: Result columns of an impact, read after take-off (the contract of `run_impacts`):
#: IMPACT_OUTPUTS with `alpha_2_last_deg` after `alpha_2_last`, then the error (None for
#: a good row).
RESULT_COLUMNS = [c for name in IMPACT_OUTPUTS for c in ((name, "alpha_2_last_deg") if name == "alpha_2_last" else (name,))]
RESULT_COLUMNS.append("error")

#: Convenience inputs: incidence speed and angle from the normal, turned into v1, v3 by eq. (2).
INCIDENCE_INPUTS = ("v_i", "alpha_1_deg")

#: The start values of the state a case may set (outputs with initial = exact).
STATE = ("x1", "x3", "v1", "v3")


@dataclass
class Variable:
    name: str
    vr: int
    type: str  # "Real", "Integer", "Enumeration", "Boolean", "String"
    causality: str
    variability: str
    items: dict = field(default_factory=dict)  # enumeration item name -> code
    start: float | None = None  # the start value, where the variable has one
    unit: str = ""
    display_unit: str = ""
    min: float = -math.inf
    max: float = math.inf
    # Whether each end is open: the XML states closed bounds only; the FMU's fmi2SetReal
    # refuses an open end, so ModelInfo asks it (probe_open_ends).
    min_open: bool = False
    max_open: bool = False

    def allows(self, value: float) -> bool:
        above = value > self.min if self.min_open else value >= self.min
        below = value < self.max if self.max_open else value <= self.max
        return above and below

    def range_text(self, scale: float = 1.0) -> str:
        """The allowed range as an interval, e.g. "(0, 1]", in units of `scale` (1 for SI,
        180/pi for deg)."""
        if self.type == "Enumeration":
            return "one of " + ", ".join(f"{n} ({c})" for n, c in self.items.items())
        lo = "(" if self.min_open or self.min == -math.inf else "["
        hi = ")" if self.max_open or self.max == math.inf else "]"
        return f"{lo}{_number(self.min * scale)}, {_number(self.max * scale)}{hi}"


def _number(x: float) -> str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.6g}"


class ModelInfo:
    """What the model description says about the variables (read once per FMU file)."""

    def __init__(self, fmu: pathlib.Path):
        md = read_model_description(str(fmu))
        self.path = pathlib.Path(fmu)
        self.guid = md.guid
        self.model_identifier = md.coSimulation.modelIdentifier
        self.variables: dict[str, Variable] = {}
        for v in md.modelVariables:
            items = {}
            if v.type == "Enumeration" and v.declaredType is not None:
                items = {i.name: int(i.value) for i in v.declaredType.items}
            start = float(v.start) if v.start is not None and v.type in ("Real", "Integer", "Enumeration") else None
            var = Variable(v.name, v.valueReference, v.type, v.causality, v.variability, items, start, v.unit or "",
                           v.displayUnit or "")
            if v.type == "Real":
                var.min = float(v.min) if v.min is not None else -math.inf
                var.max = float(v.max) if v.max is not None else math.inf
            elif items:
                var.min, var.max = float(min(items.values())), float(max(items.values()))
            self.variables[v.name] = var
        self.open_ends_known = False

    def settable(self) -> list[str]:
        """Names a case may set: parameters, inputs and start values of the state."""
        return [v.name for v in self.variables.values()
                if v.causality in ("parameter", "input") or (v.causality == "output" and v.name in STATE)]

    def has(self, name: str) -> bool:
        return name in self.variables

    def code(self, name: str, value) -> int:
        """The integer an Integer or Enumeration variable takes for `value` (a code or an item name)."""
        var = self.variables[name]
        if isinstance(value, str):
            if value not in var.items:
                raise ValueError(f"{name} = {value!r} is not one of {', '.join(var.items)}")
            return var.items[value]
        allowed = f" (allowed {var.range_text()})" if var.items else ""
        if isinstance(value, (bool, np.bool_)) and var.type != "Boolean":
            raise ValueError(f"{name} = {value!r} is not an integer{allowed}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} = {value!r} is not an integer{allowed}") from None
        if not number.is_integer():
            raise ValueError(f"{name} = {value!r} is not an integer{allowed}")
        if var.items and int(number) not in var.items.values():
            # A whole number read from a float column is shown as typed (7, not 7.0).
            raise ValueError(f"{name} = {int(number)} is out of range: allowed {var.range_text()}")
        return int(number)


_OPEN_ENDS: dict = {}


def probe_open_ends(info: ModelInfo) -> ModelInfo:
    """Fills min_open/max_open of every settable Real variable with a finite bound by
    asking the FMU (fmi2SetReal of the bound on a fresh instance): the XML's min and max
    are closed, the FMU's ranges may be open at an end. Cached per FMU file."""
    if info.open_ends_known:
        return info
    stat = info.path.stat()
    key = (str(info.path.resolve()), stat.st_size, stat.st_mtime_ns)
    known = _OPEN_ENDS.get(key)
    if known is None:
        known = {}
        with Runner(info.path, info=info) as r:
            for name in info.settable():
                var = info.variables[name]
                if var.type != "Real":
                    continue
                ends = []
                for bound in (var.min, var.max):
                    if math.isinf(bound):
                        ends.append(False)
                        continue
                    r.fn.reset(r.c)
                    value = (c_double * 1)(bound)
                    ends.append(r.fn.setReal(r.c, r.vr_array([name]), 1, value) != 0)
                known[name] = tuple(ends)
            r.messages.clear()
        _OPEN_ENDS[key] = known
    for name, (lo, hi) in known.items():
        info.variables[name].min_open, info.variables[name].max_open = lo, hi
    info.open_ends_known = True
    return info


class _Functions:
    """The FMI functions of the loaded library as fresh ctypes function objects, with
    pointer arguments typed c_void_p so that a case passes raw addresses into numpy arrays
    (fmpy's own wrappers add a Python call, a status check and optional logging per call)."""

    def __init__(self, dll):
        p, st = c_void_p, c_size_t

        def fn(name, *argtypes):
            f = dll[name]  # indexing makes a new object: fmpy's own bound functions stay as they are
            f.argtypes = argtypes
            f.restype = c_int
            return f

        self.reset = fn("fmi2Reset", p)
        self.setReal = fn("fmi2SetReal", p, p, st, p)
        self.setInteger = fn("fmi2SetInteger", p, p, st, p)
        self.getReal = fn("fmi2GetReal", p, p, st, p)
        self.getInteger = fn("fmi2GetInteger", p, p, st, p)
        self.getBoolean = fn("fmi2GetBoolean", p, p, st, p)
        self.getString = fn("fmi2GetString", p, p, st, p)
        self.enterInit = fn("fmi2EnterInitializationMode", p)
        self.exitInit = fn("fmi2ExitInitializationMode", p)
        self.doStep = fn("fmi2DoStep", p, c_double, c_double, c_int)
        # The same functions untyped, for the batch loop: every argument a ctypes object
        # (c_void_p, c_size_t, byref into an array), which ctypes passes without the
        # per-argument from_param conversion (about 0.4 us a pointer here).
        self.raw = {}
        for name in ("fmi2Reset", "fmi2SetReal", "fmi2SetInteger", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean",
                     "fmi2EnterInitializationMode", "fmi2ExitInitializationMode"):
            f = dll[name]
            f.restype = c_int
            self.raw[name] = f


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
    `fn` holds the raw FMI functions the batch loop calls (see `_Functions`).
    """

    def __init__(self, fmu=None, name: str = "point_mass_impact", info: ModelInfo | None = None):
        self.path = resolve_fmu(fmu)
        self.info = info if info is not None else ModelInfo(self.path)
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
        cwd = os.getcwd()
        try:
            self.slave = FMU2Slave(guid=self.info.guid, unzipDirectory=self._dir,
                                   modelIdentifier=self.info.model_identifier, instanceName=name)
        except Exception as exc:
            import platform as host
            from fmpy import platform
            os.chdir(cwd)  # fmpy leaves the working folder in the extracted FMU when a load fails
            shutil.rmtree(self._dir, ignore_errors=True)
            _MESSAGES.pop(name, None)
            has = fmu_platforms(self.path)
            if host.system() == "Linux" and host.machine() in ("aarch64", "arm64"):
                # FMI 2.0 has no aarch64 Linux platform: fmpy looks in linux64, which holds x86-64.
                raise MissingPlatformError(
                    f"{exc} (this machine is aarch64 Linux, which FMI 2.0 has no binary folder for; {self.path.name}'s "
                    f"linux64 binary is x86-64; its binaries: {', '.join(has) or 'none'})") from exc
            if platform in has:
                raise
            # No binary for this platform: fmpy's own message, and the platforms the FMU has.
            raise MissingPlatformError(f"{exc} (this machine is {platform}; {self.path.name} has binaries for: "
                                       f"{', '.join(has) or 'none'})") from exc
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=False)
        self.c = self.slave.component
        self.fn = _Functions(self.slave.dll)
        self.messages_on = True  # the FMU logs warnings and errors unless told otherwise

    # -- helpers -------------------------------------------------------------------------

    def error_text(self, exc: Exception | str | None = None) -> str:
        """The FMU's first discard or error message since the case began (the later ones follow from
        it: calls refused in the error state), else the exception or `exc`'s text."""
        for s, _, m in self.messages:
            if s >= 2:  # fmi2Discard (a per-impact target refused), fmi2Error, fmi2Fatal
                return m
        text = str(exc) if exc is not None else "the FMU refused the case"
        return text if self.messages_on else f"{text} (error messages off: run with messages=True for the FMU's reason)"

    def set_messages(self, on: bool):
        """Switches the FMU's error and warning messages (logStatusError, logStatusWarning)
        on or off; off, the FMU skips work done only for a message."""
        if on == self.messages_on:
            return
        categories = (c_char_p * 2)(b"logStatusError", b"logStatusWarning")
        self.slave.fmi2SetDebugLogging(self.c, 1 if on else 0, 2, categories)
        self.messages_on = on

    def vr_array(self, names):
        return (c_uint * len(names))(*[self.info.variables[n].vr for n in names])

    def reader(self, name: str):
        """A function returning the current value of a Real, Integer or Boolean variable."""
        var = self.info.variables[name]
        vr = (c_uint * 1)(var.vr)
        f, c = self.fn, self.c
        if var.type == "Real":
            value = (c_double * 1)()
            return lambda: (f.getReal(c, vr, 1, value), value[0])[1]
        value = (c_int * 1)()
        get = f.getBoolean if var.type == "Boolean" else f.getInteger
        return lambda: (get(c, vr, 1, value), value[0])[1]

    def string(self, name: str) -> str:
        vr, value = (c_uint * 1)(self.info.variables[name].vr), (c_char_p * 1)()
        self.fn.getString(self.c, vr, 1, value)
        return (value[0] or b"").decode()

    def start_case(self, real_vr, real_values, int_vr, int_values):
        """Reset, set the case's values and initialize (time 0); raises FMICallException
        (the FMU's message is in `error_text()`) where the FMU refuses."""
        self.messages.clear()
        f, c = self.fn, self.c
        f.reset(c)
        status = f.setReal(c, real_vr, len(real_vr), real_values) if len(real_vr) else 0
        status = status or (f.setInteger(c, int_vr, len(int_vr), int_values) if len(int_vr) else 0)
        status = status or f.enterInit(c) or f.exitInit(c)
        if status > 1:
            raise FMICallException(function="start_case", status=status)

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


__all__ = ["Runner", "ModelInfo", "Variable", "probe_open_ends", "STATE", "FMICallException", "default_fmu", "resolve_fmu",
           "fmu_platforms", "PACKAGED_FMUS", "MissingPlatformError", "RESULT_COLUMNS", "IMPACT_OUTPUTS", "INCIDENCE_INPUTS",
           "file_digest"]
