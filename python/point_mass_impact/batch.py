"""The batch API: many impacts through the FMU, serially, in worker processes or on Dask.

A case is one row of a table whose columns are FMU variables (parameters, inputs, the
start values x1, x3, v1, v3) in the FMU's units (SI, angles in rad), or a rad variable
in deg with the suffix `_deg` (`phi_deg`, `theta_deg`), plus the conveniences `v_i` and
`alpha_1_deg` (incidence speed and angle from the normal; v1 = v_i sin(alpha_1),
v3 = -v_i cos(alpha_1), eq. 2) and `duration` (the first step's length, s; default
1.5 t_c). Every value is checked against the FMU's own range (validate.py) before
anything runs; a missing (NaN/None) or out-of-range value makes that case an error row,
never the start value; a column with no usable value at all is a ValueError.

Each case runs on an FMU instance that is reset, given the row's values, initialized and
stepped across the impact in one `fmi2DoStep` (the exact integrator needs no small
steps; if the mass is still in contact after it, further steps of t_c follow). An impact
that does not happen (moving away, zero speed, no touch-down within the simulated time,
a start inside the plane) is an error row. Every backend runs each case in exactly the
same way, so their results agree value for value.
"""

from __future__ import annotations

import atexit
import logging
import math
import multiprocessing
import os
import pathlib
import sys
import tempfile
import threading
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from ctypes import byref, c_double, c_int, c_size_t, c_void_p
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from .fmu import IMPACT_OUTPUTS, IMPACT_REAL_COUNT, INCIDENCE_INPUTS, RESULT_COLUMNS, ModelInfo, Runner, file_digest, probe_open_ends, resolve_fmu
from .validate import check_real, deg_columns, enum_codes

#: At most this many steps of t_c after the first one, before a case reports "no take-off".
MAX_STEPS = 64

#: Batches smaller than this run in the calling process whatever `workers` says: starting
#: worker processes costs more than they would save.
MIN_PARALLEL_CASES = 4000

#: The Real outputs read after each impact (the start of fmu.IMPACT_OUTPUTS).
REAL_OUTPUTS = list(IMPACT_OUTPUTS[:IMPACT_REAL_COUNT])
#: The phases an impact may end in (the String output `phase`), coded as small integers.
PHASES = ["flight", "stick", "slip", "at_cap"]


@dataclass
class Plan:
    """A batch encoded for the FMU: the Real and Integer/Enumeration variables each row
    sets, as columns (constant columns kept as one value), and per-row refusals found
    before the FMU (`prep_error`: row -> message)."""

    n: int
    real_names: list[str]
    int_names: list[str]
    real_cols: list  # per real name: an (n,) float64 array or a float
    int_cols: list  # per int name: an (n,) int32 array or an int
    duration: object  # (n,) float64 array or a float; 0 = 1.5 t_c
    state: dict  # x3, v1, v3 per row (arrays or floats), to explain a case without an impact
    prep_error: dict = field(default_factory=dict)
    messages: bool = True  # the FMU's error messages for refused cases (False: the status only)

    def __len__(self):
        return self.n

    def chunk(self, lo, hi) -> "Plan":
        def cut(c):
            return c[lo:hi] if isinstance(c, np.ndarray) else c

        return Plan(hi - lo, self.real_names, self.int_names, [cut(c) for c in self.real_cols], [cut(c) for c in self.int_cols],
                    cut(self.duration), {k: cut(v) for k, v in self.state.items()},
                    {i - lo: m for i, m in self.prep_error.items() if lo <= i < hi}, self.messages)

    def block(self, cols, dtype):
        """The row-major (n, k) array of `cols`, each row one contiguous FMI value array."""
        out = np.empty((self.n, len(cols)), dtype=dtype)
        for j, c in enumerate(cols):
            out[:, j] = c
        return out


def as_table(cases):
    """A DataFrame, or a dict of columns (scalars allowed: they apply to every row), as
    given; a list of dicts becomes a DataFrame (a key missing in a row is a missing value)."""
    if isinstance(cases, (pd.DataFrame, dict)):
        return cases
    return pd.DataFrame(list(cases))


def _columns(cases):
    """(names, n rows, getter) of a DataFrame or a dict of columns/scalars."""
    if isinstance(cases, pd.DataFrame):
        return list(cases.columns), len(cases), lambda name: cases[name].to_numpy()
    lengths = {len(v) for v in cases.values() if np.ndim(v) == 1}
    if len(lengths) > 1:
        raise ValueError(f"columns of different lengths: {sorted(lengths)}")
    if any(np.ndim(v) > 1 for v in cases.values()):
        raise ValueError("a column must be one-dimensional")
    n = lengths.pop() if lengths else 1
    return list(cases), n, lambda name: cases[name] if np.ndim(cases[name]) == 1 else cases[name]


def encode(cases, info: ModelInfo) -> Plan:
    """Checks the column names and every value against the model's ranges and turns the
    rows into value columns. Raises ValueError for a bad column; per-row problems are
    recorded in `prep_error`."""
    probe_open_ends(info)
    names, n, get = _columns(cases)
    degrees = deg_columns(info)
    # Only what a case can set: a Boolean or String parameter (early_return_at_stick_slip,
    # an FMI 3.0 matter) is not offered.
    settable = {v for v in info.settable() if info.variables[v].type in ("Real", "Integer", "Enumeration")}
    allowed = settable | set(degrees) | set(INCIDENCE_INPUTS) | {"duration"}
    unknown = [c for c in names if c not in allowed]
    if unknown:
        raise ValueError(f"unknown case columns {unknown}; allowed: {sorted(allowed)}")
    for deg, rad in degrees.items():
        if deg in names and rad in names:
            raise ValueError(f"give {rad} (rad) or {deg} (deg), not both")
    given = set(INCIDENCE_INPUTS) & set(names)
    if given and given != set(INCIDENCE_INPUTS):
        raise ValueError("give v_i and alpha_1_deg together")
    if given and ({"v1", "v3"} & set(names)):
        raise ValueError("give either v_i and alpha_1_deg or v1/v3, not both")
    errors: dict[int, str] = {}

    def refuse(bad, messages):
        for i, m in zip(np.flatnonzero(bad), messages):
            errors.setdefault(int(i), m)

    real_names, real_cols, int_names, int_cols = [], [], [], []
    values = {}
    for name in names:
        if name in INCIDENCE_INPUTS or name == "duration":
            continue
        var_name = degrees.get(name, name)
        var = info.variables[var_name]
        if var.type == "Real":
            column = check_real(var, get(name), n, refuse, column=name, scale=180 / math.pi if name in degrees else 1.0)
            real_names.append(var_name)
            real_cols.append(column)
            values[var_name] = column
        elif var.type in ("Integer", "Enumeration"):
            int_names.append(var_name)
            int_cols.append(enum_codes(info, var_name, get(name), n, refuse))
        else:
            raise ValueError(f"{name} is a {var.type} variable, which a case cannot set")
    if given:
        speed = check_real(None, get("v_i"), n, refuse, column="v_i", low=0.0, unit="m/s")
        # alpha_1 from the normal: 0 is head-on, 90 deg grazing (v3 = 0 exactly, not cos's 6e-17).
        angle = check_real(None, get("alpha_1_deg"), n, refuse, column="alpha_1_deg", low=0.0, high=90.0, unit="deg")
        a = np.radians(angle)
        v1, v3 = speed * np.sin(a), -speed * np.where(angle == 90.0, 0.0, np.cos(a))
        real_names += ["v1", "v3"]
        real_cols += [v1, v3]
        values.update(v1=v1, v3=v3)
    if "duration" in names:
        duration = check_real(None, get("duration"), n, refuse, column="duration", low=0.0, low_open=True, unit="s")
    else:
        duration = 0.0
    state = {k: values.get(k, info.variables[k].start) for k in ("x3", "v1", "v3")}
    plan = Plan(n, real_names, int_names, real_cols, int_cols, duration, state, errors)
    _refuse_impossible(plan, info)
    return plan


def _refuse_impossible(plan: Plan, info: ModelInfo):
    """A start inside the plane has no touch-down to report: refused before running."""
    x3 = np.broadcast_to(np.asarray(plan.state["x3"], dtype=float), (plan.n,))
    for i in np.flatnonzero(x3 < 0):
        plan.prep_error.setdefault(int(i), f"starts inside the plane (x3 = {x3[i]:.6g} m < 0): an impact starts at or above "
                                           "the plane (x3 >= 0)")


def why_no_impact(plan: Plan, i: int, t_end: float) -> str:
    """The message of a case that ran without a touch-down."""
    x3, v1, v3 = (float(np.broadcast_to(np.asarray(plan.state[k], dtype=float), (plan.n,))[i]) for k in ("x3", "v1", "v3"))
    simulated = f"no impact within the simulated {t_end:.6g} s"
    if x3 <= 0 and v1 == 0 and v3 == 0:
        return f"zero speed at the plane (v1 = v3 = 0): {simulated}"
    if x3 <= 0 and v3 > 0:
        return f"moving away from the plane (v3 = {v3:.6g} m/s > 0): {simulated}"
    if x3 <= 0 and v3 == 0:
        return f"grazing the plane (v3 = 0, v1 = {v1:.6g} m/s): {simulated}"
    return f"starts x3 = {x3:.6g} m above the plane: {simulated} (a longer `duration` reaches it)"


def run_plan(runner: Runner, plan: Plan, outputs=()) -> dict:
    """Runs every case of `plan` on `runner`; returns the result columns as arrays, and
    the Real, Integer or Boolean variables named in `outputs` as read after the impact.

    The loop passes raw addresses of numpy rows to the FMI functions (no per-case copies,
    no pandas or numpy scalar work); it reads the contact flag and the outputs only."""
    n = len(plan)
    info = runner.info
    floats = np.full((n, len(REAL_OUTPUTS)), np.nan)
    status_name = "target_status" if info.has("target_status") else None
    int_out = ["n_impacts"] + ([status_name] if status_name else [])
    ints_out = np.full((n, len(int_out)), -1, dtype=np.int32)
    phase = np.zeros(n, dtype=np.int8)
    extra = np.full((n, len(outputs)), np.nan)
    readers = [runner.reader(name) for name in outputs]
    error: dict[int, str] = dict(plan.prep_error)
    real = plan.block(plan.real_cols, np.float64)
    ints = plan.block(plan.int_cols, np.int32)
    duration = np.broadcast_to(np.asarray(plan.duration, dtype=float), (n,)).tolist()
    runner.set_messages(plan.messages)
    raw = runner.fn.raw
    reset, set_real, set_int = raw["fmi2Reset"], raw["fmi2SetReal"], raw["fmi2SetInteger"]
    enter, exit_ = raw["fmi2EnterInitializationMode"], raw["fmi2ExitInitializationMode"]
    get_real, get_int, get_bool = raw["fmi2GetReal"], raw["fmi2GetInteger"], raw["fmi2GetBoolean"]
    do_step = runner.fn.doStep
    c = c_void_p(runner.c)
    real_vr, int_vr = runner.vr_array(plan.real_names), runner.vr_array(plan.int_names)
    n_real, n_int = c_size_t(len(plan.real_names)), c_size_t(len(plan.int_names))
    tc_vr, contact_vr = runner.vr_array(["t_c"]), runner.vr_array(["contact"])
    out_vr, int_out_vr = runner.vr_array(REAL_OUTPUTS), runner.vr_array(int_out)
    n_out, n_int_out, one = c_size_t(len(REAL_OUTPUTS)), c_size_t(len(int_out)), c_size_t(1)
    tc, contact = (c_double * 1)(), (c_int * 1)()
    # ctypes views of the numpy arrays (no copies): a case passes byref(view, offset of its row).
    real_view = _view(real, c_double)
    int_view = _view(ints, c_int)
    floats_view, io_view = _view(floats, c_double), _view(ints_out, c_int)
    real_row = real.strides[0] if real.shape[1] else 0
    int_row = ints.strides[0] if ints.shape[1] else 0
    floats_row, io_row = floats.strides[0], ints_out.strides[0]
    has_real, has_int = bool(real.shape[1]), bool(ints.shape[1])
    io_cols = ints_out.shape[1]
    messages = runner.messages
    skip = error.keys()
    for i in range(n):
        if i in skip:
            continue
        if messages:
            messages.clear()
        reset(c)
        if (set_real(c, real_vr, n_real, byref(real_view, i * real_row)) if has_real else 0) > 1 \
                or (set_int(c, int_vr, n_int, byref(int_view, i * int_row)) if has_int else 0) > 1 \
                or enter(c) > 1 or exit_(c) > 1:
            error[i] = runner.error_text("the FMU refused the case at initialization")
            continue
        get_real(c, tc_vr, one, tc)
        t_c = tc[0]
        h = duration[i] or 1.5 * t_c
        t = 0.0
        status = 0
        for _ in range(MAX_STEPS):
            status = do_step(c, t, h, 1)
            if status > 1:
                break
            t += h
            get_bool(c, contact_vr, one, contact)
            if not contact[0]:
                break
            h = t_c
        else:
            get_int(c, int_out_vr, n_int_out, byref(io_view, i * io_row))
            ph = runner.string("phase")
            phase[i] = PHASES.index(ph) if ph in PHASES else -1
            error[i] = f"no take-off: still in contact (phase {ph}) at t = {t:.6g} s"
            continue
        if status > 1:
            error[i] = runner.error_text(f"the FMU {'discarded' if status == 2 else 'refused'} the step at t = {t:.6g} s")
            continue
        get_int(c, int_out_vr, n_int_out, byref(io_view, i * io_row))
        if io_view[i * io_cols] == 0:
            error[i] = why_no_impact(plan, i, t)
            continue
        get_real(c, out_vr, n_out, byref(floats_view, i * floats_row))
        for j, read in enumerate(readers):
            extra[i, j] = read()
    return {"floats": floats, "ints": ints_out, "int_names": int_out, "phase": phase, "error": error, "extra": extra}


def _view(array: np.ndarray, ctype):
    """A ctypes array sharing `array`'s memory (one element for an empty array)."""
    if array.size == 0:
        return (ctype * 1)()
    return (ctype * array.size).from_buffer(array)


# -- workers: one Runner per (process, thread, FMU file), reused across chunks ------------

_local = threading.local()


def _runner_for(path: str) -> Runner:
    cache = getattr(_local, "runners", None)
    if cache is None:
        cache = _local.runners = {}
    runner = cache.get(path)
    if runner is None:
        runner = cache[path] = Runner(path)
    return runner


def _process_chunk(path: str, plan: Plan, outputs=()) -> dict:
    return run_plan(_runner_for(path), plan, outputs)


def _dask_chunk(fmu_bytes: bytes, digest: str, plan: Plan, outputs=()) -> dict:
    """On a Dask worker: the FMU arrives as bytes, is written once per worker, then cached."""
    path = pathlib.Path(tempfile.gettempdir()) / f"pmi_{digest[:16]}_{os.getpid()}.fmu"
    if not path.exists():
        tmp = path.with_suffix(".part")
        tmp.write_bytes(fmu_bytes)
        tmp.replace(path)
    return run_plan(_runner_for(str(path)), plan, outputs)


#: Cases per chunk: large enough that a chunk's pickling and scheduling are small beside
#: its impacts, small enough that a chunk's arrays stay a few MB.
CHUNK_MAX = 50_000


def _chunks(n: int, parts: int):
    size = max(256, min(CHUNK_MAX, math.ceil(n / max(1, parts))))
    return [(lo, min(n, lo + size)) for lo in range(0, n, size)]


def _assemble(cases, n, pieces: list[dict], info: ModelInfo, outputs=(), inputs=True) -> pd.DataFrame:
    floats = np.concatenate([p["floats"] for p in pieces]) if pieces else np.zeros((0, len(REAL_OUTPUTS)))
    int_names = pieces[0]["int_names"] if pieces else ["n_impacts"]
    ints = np.concatenate([p["ints"] for p in pieces]) if pieces else np.zeros((0, len(int_names)), dtype=np.int32)
    phase = np.concatenate([p["phase"] for p in pieces]) if pieces else np.zeros(0, dtype=np.int8)
    error = np.full(n, None, dtype=object)
    bad = np.zeros(n, dtype=bool)
    offset = 0
    for p in pieces:
        if p["error"]:
            rows = offset + np.fromiter(p["error"].keys(), dtype=np.int64, count=len(p["error"]))
            error[rows] = list(p["error"].values())
            bad[rows] = True
        offset += len(p["phase"])
    if not inputs:
        out = pd.DataFrame(index=pd.RangeIndex(n))
    elif isinstance(cases, pd.DataFrame):
        out = cases.copy()
    else:
        out = pd.DataFrame({k: (v if np.ndim(v) == 1 else np.full(n, v)) for k, v in cases.items()})
    results = {name: floats[:, j] for j, name in enumerate(REAL_OUTPUTS)}
    results["alpha_2_last_deg"] = np.degrees(results["alpha_2_last"])
    counts = pd.array(ints[:, 0], dtype="Int64")
    counts[ints[:, 0] < 0] = pd.NA
    results["n_impacts"] = counts
    ran = ints[:, 0] >= 0
    results["phase"] = pd.Categorical.from_codes(np.where(ran, phase, -1), categories=PHASES)
    if "target_status" in int_names:
        items = info.variables["target_status"].items
        names = [None] * (max(items.values()) + 1)
        for name, code in items.items():
            names[code] = name
        codes = ints[:, int_names.index("target_status")]
        codes = np.where(bad | (codes < 1), -1, codes - 1)
        results["target_status"] = pd.Categorical.from_codes(codes, categories=names[1:])
    else:
        results["target_status"] = pd.Categorical.from_codes(np.full(n, -1), categories=["not_applicable"])
    # An object column whatever pandas would infer: a good row's error is None, never NaN.
    results["error"] = pd.Series(error, index=out.index, dtype=object)
    for name in RESULT_COLUMNS:
        out[name] = results[name]
    extra = np.concatenate([p["extra"] for p in pieces]) if pieces else np.zeros((0, len(outputs)))
    for j, name in enumerate(outputs):
        out[name] = extra[:, j]
    return out


def run_impacts(cases, fmu=None, workers=None, scheduler=None, progress=None, outputs=(), chunk_parts=4, inputs=True,
                messages=True) -> pd.DataFrame:
    """Runs one impact per case and returns the cases with the take-off results.

    Parameters
    ----------
    cases : DataFrame, list of dicts or dict of columns (a scalar applies to every row)
        FMU parameters, inputs and start values per row in SI units and rad (enumerations
        by name or code), a rad variable in deg as NAME_deg (phi_deg, theta_deg), and
        optionally `v_i` (m/s) with `alpha_1_deg`, and `duration` (s).
    fmu : path of PointMassImpact.fmu (default: `$PMI_FMU`, else the one inside the package).
    workers : worker processes (default: the machine's cores; 1: in this process).
    scheduler : None (processes), "local" (a local dask.distributed cluster of `workers`
        processes), a scheduler address ("tcp://host:8786"), or a dask Client.
    progress : show a tqdm bar on stderr (default: when stderr is a terminal).
    outputs : more FMU variables (Real, Integer, Boolean) to read after each impact, as
        columns of those names (e.g. the calculated parameters "f_22", "region").
    inputs : False: return the result columns only (a large batch whose inputs the caller
        holds need not have them copied into the table).
    messages : False: the FMU's error messages switched off (logStatusError), which saves
        formatting and passing them; a refused row's error then names the call the FMU
        refused, not the FMU's reason.

    Returns the input columns unchanged, then R_en_last, R_et_last (take-off ratios),
    alpha_1_last, alpha_2_last (rad), alpha_2_last_deg, t_c_last (contact time, s),
    zeta_t_impact (the tangential damping ratio of the impact), n_impacts, phase (at the
    end), target_status (the target rules': not_applicable, reached, nearest_below,
    nearest_above) and error: None for a good row, else why the case was refused or did
    not impact (its numbers are NaN); `error.notna()` counts the bad rows. A column with
    no usable value raises ValueError before anything runs.
    """
    if workers is not None and (isinstance(workers, (bool, np.bool_)) or not isinstance(workers, (int, np.integer)) or workers < 1):
        raise ValueError(f"workers = {workers!r}: give a whole number >= 1")
    if scheduler is not None and not (scheduler == "local" or (isinstance(scheduler, str) and "://" in scheduler)
                                      or hasattr(scheduler, "scheduler_info")):
        raise ValueError(f"scheduler= {scheduler!r}: give None (processes), 'local' or a scheduler address such as "
                         "tcp://host:8786 (or a dask Client)")
    table = as_table(cases)
    path = resolve_fmu(fmu)
    info = ModelInfo(path)
    outputs = tuple(outputs)
    names = list(table.columns) if isinstance(table, pd.DataFrame) else list(table)
    for name in outputs:
        if name not in info.variables or info.variables[name].type not in ("Real", "Integer", "Enumeration", "Boolean"):
            raise ValueError(f"{name!r} is not a Real, Integer or Boolean variable of the FMU")
        if name in names or name in RESULT_COLUMNS:
            raise ValueError(f"output {name!r} would overwrite a column of that name")
    clash = [c for c in names if c in RESULT_COLUMNS]
    if clash:
        raise ValueError(f"case columns {clash} are result names; rename them")
    plan = encode(table, info)
    plan.messages = bool(messages)
    n = len(plan)
    workers = workers or os.cpu_count() or 1
    show = progress if progress is not None else sys.stderr.isatty()
    if scheduler is None and (workers == 1 or n < MIN_PARALLEL_CASES):
        pieces = _serial(str(path), plan, outputs, show)
    elif scheduler is None:
        pieces = _processes(str(path), plan, outputs, workers, show, chunk_parts)
    else:
        pieces = _dask(path, plan, outputs, workers, scheduler, show, chunk_parts)
    if isinstance(table, dict) and not any(np.ndim(v) == 1 for v in table.values()):
        table = {k: [v] for k, v in table.items()}
    return _assemble(table, n, pieces, info, outputs, inputs)


def _bar(n, show):
    # Only on a terminal: a redirected stderr gets no carriage-return redraws.
    return tqdm(total=n, unit="impact", disable=not show or n == 0 or not sys.stderr.isatty(), delay=1.0, leave=False,
                dynamic_ncols=True)


def _serial(path, plan, outputs, show):
    pieces = []
    with _bar(len(plan), show) as bar:
        for lo, hi in _chunks(len(plan), max(1, len(plan) // 5000)):
            pieces.append(_process_chunk(path, plan.chunk(lo, hi), outputs))
            bar.update(hi - lo)
    return pieces


_POOLS: dict = {}


def _pool(workers: int) -> ProcessPoolExecutor:
    """A process pool kept for the session (a study runs several batches: the workers
    start, import and load the FMU once)."""
    pool = _POOLS.get(workers)
    if pool is None:
        # spawn: the parent may hold threads (a Dask client, a GUI); forking them is unsafe.
        pool = _POOLS[workers] = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    return pool


@atexit.register
def _close_pools():
    for pool in _POOLS.values():
        pool.shutdown(wait=True, cancel_futures=True)
    _POOLS.clear()


#: Why worker processes die at start-up when the calling script has no main guard.
MAIN_GUARD = ("run_impacts with worker processes (a batch of {n} cases or more, workers > 1) was called while the script's "
              "module is imported by a starting worker: put the code that calls it under `if __name__ == \"__main__\":` "
              "(worker processes are spawned, and each imports the main script), or pass workers=1")


def _processes(path, plan, outputs, workers, show, parts):
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        # In a spawned worker importing an unguarded main script: one line, then the
        # worker ends (the caller then raises the same explanation, not BrokenProcessPool).
        print(f"point_mass_impact: {MAIN_GUARD.format(n=MIN_PARALLEL_CASES)}", file=sys.stderr)
        raise SystemExit(1)
    spans = _chunks(len(plan), workers * parts)
    pieces = [None] * len(spans)
    pool = _pool(workers)
    try:
        with _bar(len(plan), show) as bar:
            futures = {pool.submit(_process_chunk, path, plan.chunk(lo, hi), outputs): k for k, (lo, hi) in enumerate(spans)}
            for future in as_completed(futures):
                k = futures[future]
                pieces[k] = future.result()
                bar.update(spans[k][1] - spans[k][0])
    except BrokenProcessPool:
        _POOLS.pop(workers, None)
        pool.shutdown(wait=False, cancel_futures=True)
        raise RuntimeError(f"the worker processes died: {MAIN_GUARD.format(n=MIN_PARALLEL_CASES)}; if the script is "
                           "guarded, a worker crashed (run with workers=1 to see the case)") from None
    except BaseException:
        # A broken or interrupted pool is not reused.
        _POOLS.pop(workers, None)
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    return pieces


def _dask(path, plan, outputs, workers, scheduler, show, parts):
    from dask.distributed import Client, LocalCluster
    from dask.distributed import as_completed as dask_completed

    own_cluster = own_client = None
    if isinstance(scheduler, Client):
        client = scheduler
    elif scheduler == "local":
        # On loopback only, the dashboard on a free port: a local cluster serves no one else.
        own_cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
        client = own_client = Client(own_cluster)
    else:
        client = own_client = Client(scheduler)
    try:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})) or workers)
        data = path.read_bytes()
        digest = file_digest(path)
        shipped = client.scatter(data, broadcast=True)
        spans = _chunks(len(plan), n_workers * parts)
        futures = [client.submit(_dask_chunk, shipped, digest, plan.chunk(lo, hi), outputs, pure=False) for lo, hi in spans]
        index = {f.key: k for k, f in enumerate(futures)}
        pieces = [None] * len(spans)
        with _bar(len(plan), show) as bar:
            for future in dask_completed(futures):
                k = index[future.key]
                pieces[k] = future.result()
                bar.update(spans[k][1] - spans[k][0])
        return pieces
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
