"""The batch API: many impacts through the FMU, serially, in worker processes or on Dask.

A case is one row of a table whose columns are FMU variables (parameters, inputs, the
start values x1, x3, v1, v3), plus the conveniences `v_i` and `alpha_1_deg` (incidence
speed and angle from the normal; v1 = v_i sin(alpha_1), v3 = -v_i cos(alpha_1), eq. 2)
and `duration` (the first step's length; default 1.5 t_c). A missing value (NaN or
None, as in a list of dicts with different keys) leaves that variable at its start value. Each case runs on an FMU
instance that is reset, given the row's values, initialized and stepped across the
impact in one `fmi2DoStep` (the exact integrator needs no small steps; if the mass is
still in contact after it, further steps of t_c follow). Every backend runs each case
in exactly the same way, so their results agree value for value.
"""

from __future__ import annotations

import logging
import math
import multiprocessing
import os
import pathlib
import tempfile
import threading
from concurrent.futures import ProcessPoolExecutor, as_completed
from ctypes import c_double, c_int, memmove
from dataclasses import dataclass

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from .fmu import INCIDENCE_INPUTS, RESULT_COLUMNS, FMICallException, ModelInfo, Runner, file_digest, resolve_fmu

#: At most this many steps of t_c after the first one, before a case reports "no take-off".
MAX_STEPS = 64

#: Batches smaller than this run in the calling process whatever `workers` says: starting
#: worker processes costs more than they would save.
MIN_PARALLEL_CASES = 4000


@dataclass
class Plan:
    """A batch encoded for the FMU: the variables each row sets and their values."""

    real_names: list[str]
    int_names: list[str]
    real: np.ndarray  # (n, len(real_names)) float64
    ints: np.ndarray  # (n, len(int_names)) int32
    duration: np.ndarray  # (n,) float64, 0 = 1.5 t_c
    prep_error: list  # per row: None or a message (a value refused before reaching the FMU)

    def __len__(self):
        return len(self.duration)

    def chunk(self, lo, hi) -> "Plan":
        return Plan(self.real_names, self.int_names, self.real[lo:hi], self.ints[lo:hi], self.duration[lo:hi],
                    self.prep_error[lo:hi])


def as_table(cases) -> pd.DataFrame:
    if isinstance(cases, pd.DataFrame):
        return cases
    if isinstance(cases, dict):
        return pd.DataFrame(cases)
    return pd.DataFrame(list(cases))


def encode(cases: pd.DataFrame, info: ModelInfo) -> Plan:
    """Checks the column names against the model and turns rows into value arrays."""
    allowed = set(info.settable()) | set(INCIDENCE_INPUTS) | {"duration"}
    unknown = [c for c in cases.columns if c not in allowed]
    if unknown:
        raise ValueError(f"unknown case columns {unknown}; allowed: {sorted(allowed)}")
    given = set(INCIDENCE_INPUTS) & set(cases.columns)
    if given and given != set(INCIDENCE_INPUTS):
        raise ValueError("give v_i and alpha_1_deg together")
    if given and ({"v1", "v3"} & set(cases.columns)):
        raise ValueError("give either v_i and alpha_1_deg or v1/v3, not both")
    n = len(cases)
    real_names, real_cols, int_names, int_cols = [], [], [], []
    prep_error = [None] * n
    for name in cases.columns:
        if name in INCIDENCE_INPUTS or name == "duration":
            continue
        var = info.variables[name]
        column = cases[name].to_numpy()
        missing = pd.isna(column)
        if missing.any():
            column = np.where(missing, var.start, column)
        if var.type == "Real":
            real_names.append(name)
            real_cols.append(np.asarray(column, dtype=float))
        elif var.type in ("Integer", "Enumeration"):
            codes = np.zeros(n, dtype=np.int32)
            for i, value in enumerate(column):
                try:
                    codes[i] = info.code(name, value)
                except (ValueError, TypeError, OverflowError) as exc:
                    prep_error[i] = prep_error[i] or str(exc)
            int_names.append(name)
            int_cols.append(codes)
        else:
            raise ValueError(f"{name} is a {var.type} variable, which a case cannot set")
    if given:
        speed = cases["v_i"].to_numpy(dtype=float)
        angle = np.radians(cases["alpha_1_deg"].to_numpy(dtype=float))
        real_names += ["v1", "v3"]
        missing = np.isnan(speed) | np.isnan(angle)
        real_cols += [np.where(missing, info.variables["v1"].start, speed * np.sin(angle)),
                      np.where(missing, info.variables["v3"].start, -speed * np.cos(angle))]
    duration = cases["duration"].to_numpy(dtype=float) if "duration" in cases.columns else np.zeros(n)
    duration = np.where(np.isnan(duration), 0.0, duration)
    real = np.column_stack(real_cols) if real_cols else np.zeros((n, 0))
    ints = np.column_stack(int_cols).astype(np.int32) if int_cols else np.zeros((n, 0), dtype=np.int32)
    return Plan(real_names, int_names, np.ascontiguousarray(real), np.ascontiguousarray(ints), duration, prep_error)


def run_plan(runner: Runner, plan: Plan, outputs=()) -> dict:
    """Runs every case of `plan` on `runner`; returns the result columns as arrays, and
    the Real, Integer or Boolean variables named in `outputs` as read after the impact."""
    n = len(plan)
    floats = np.full((n, 6), np.nan)
    extra = np.full((n, len(outputs)), np.nan)
    readers = [runner.reader(name) for name in outputs]
    impacts = np.full(n, -1, dtype=np.int64)
    phase = [""] * n
    error = [""] * n
    real_vr = runner.vr_array(plan.real_names)
    int_vr = runner.vr_array(plan.int_names)
    real_values = (c_double * len(plan.real_names))()
    int_values = (c_int * len(plan.int_names))()
    real = np.ascontiguousarray(plan.real, dtype=np.float64)
    ints = np.ascontiguousarray(plan.ints, dtype=np.int32)
    real_base, real_row = real.ctypes.data, real.shape[1] * 8
    int_base, int_row = ints.ctypes.data, ints.shape[1] * 4
    for i in range(n):
        if plan.prep_error[i]:
            error[i] = plan.prep_error[i]
            continue
        # One copy per row into the arrays the FMI calls read (the rows are contiguous).
        memmove(real_values, real_base + i * real_row, real_row)
        memmove(int_values, int_base + i * int_row, int_row)
        try:
            runner.start_case(real_vr, real_values, int_vr, int_values)
            r_en, r_et, a1, a2, t_c, zeta, count, ph, in_contact, t_end = runner.impact(plan.duration[i], MAX_STEPS)
        except FMICallException as exc:
            error[i] = runner.error_text(exc)
            continue
        impacts[i] = count
        phase[i] = ph
        if in_contact:
            error[i] = f"no take-off: still in contact (phase {ph}) at t = {t_end:.6g} s"
            continue
        floats[i] = (r_en, r_et, a1, a2, t_c, zeta)
        for j, read in enumerate(readers):
            extra[i, j] = read()
    return {"floats": floats, "n_impacts": impacts, "phase": phase, "error": error, "extra": extra}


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


def _chunks(n: int, parts: int):
    size = max(256, min(20000, math.ceil(n / max(1, parts))))
    return [(lo, min(n, lo + size)) for lo in range(0, n, size)]


def _assemble(cases: pd.DataFrame, pieces: list[dict], outputs=()) -> pd.DataFrame:
    floats = np.concatenate([p["floats"] for p in pieces]) if pieces else np.zeros((0, 6))
    impacts = np.concatenate([p["n_impacts"] for p in pieces]) if pieces else np.zeros(0, dtype=np.int64)
    phase = [s for p in pieces for s in p["phase"]]
    error = [s for p in pieces for s in p["error"]]
    out = cases.copy()
    # An input column named like a result (R_en: the parameter) is kept as NAME_param.
    out = out.rename(columns={c: f"{c}_param" for c in cases.columns if c in RESULT_COLUMNS})
    values = dict(zip(["R_en", "R_et", "alpha_1", "alpha_2", "t_c", "zeta_t_used"], floats.T))
    counts = pd.array(np.where(impacts < 0, 0, impacts), dtype="Int64")
    counts[impacts < 0] = pd.NA
    values.update(n_impacts=counts, phase=phase, error=error)
    for name in RESULT_COLUMNS:
        out[name] = values[name]
    extra = np.concatenate([p["extra"] for p in pieces]) if pieces else np.zeros((0, len(outputs)))
    for j, name in enumerate(outputs):
        out[name] = extra[:, j]
    return out


def run_impacts(cases, fmu=None, workers=None, scheduler=None, progress=None, outputs=(), chunk_parts=4) -> pd.DataFrame:
    """Runs one impact per case and returns the cases with the take-off results.

    Parameters
    ----------
    cases : DataFrame, list of dicts or dict of columns
        FMU parameters, inputs and start values per row (enumerations by name or code),
        and optionally `v_i` with `alpha_1_deg`, and `duration`.
    fmu : path of PointMassImpact.fmu (default: `$PMI_FMU`, else the one inside the package).
    workers : worker processes (default: the machine's cores; 1: in this process).
    scheduler : None (processes), "local" (a local dask.distributed cluster of `workers`
        processes), a scheduler address ("tcp://host:8786"), or a dask Client.
    progress : show a tqdm bar on stderr (default: yes, for runs longer than a second).
    outputs : more FMU variables (Real, Integer, Boolean) to read after each impact, as
        columns of those names (e.g. the calculated parameters "f_22", "region").

    Returns the table with columns R_en, R_et (take-off ratios), alpha_1, alpha_2 (rad),
    t_c (contact time, s), n_impacts, phase (at the end), zeta_t_used (the tangential
    damping ratio of the impact) and error ("" or the FMU's message for a refused case,
    whose other results are NaN). Input columns named like a result are kept as NAME_param.
    """
    table = as_table(cases).reset_index(drop=True) if not isinstance(cases, pd.DataFrame) else cases
    path = resolve_fmu(fmu)
    info = ModelInfo(path)
    plan = encode(table, info)
    outputs = tuple(outputs)
    for name in outputs:
        if name not in info.variables or info.variables[name].type not in ("Real", "Integer", "Enumeration", "Boolean"):
            raise ValueError(f"{name!r} is not a Real, Integer or Boolean variable of the FMU")
        if name in table.columns or name in RESULT_COLUMNS:
            raise ValueError(f"output {name!r} would overwrite a column of that name")
    n = len(plan)
    workers = workers or os.cpu_count() or 1
    show = progress if progress is not None else True
    if scheduler is None and (workers == 1 or n < MIN_PARALLEL_CASES):
        pieces = _serial(str(path), plan, outputs, show)
    elif scheduler is None:
        pieces = _processes(str(path), plan, outputs, workers, show, chunk_parts)
    else:
        pieces = _dask(path, plan, outputs, workers, scheduler, show, chunk_parts)
    return _assemble(table, pieces, outputs)


def _bar(n, show):
    return tqdm(total=n, unit="impact", disable=not show or n == 0, delay=1.0, leave=False, dynamic_ncols=True)


def _serial(path, plan, outputs, show):
    pieces = []
    with _bar(len(plan), show) as bar:
        for lo, hi in _chunks(len(plan), max(1, len(plan) // 5000)):
            pieces.append(_process_chunk(path, plan.chunk(lo, hi), outputs))
            bar.update(hi - lo)
    return pieces


def _processes(path, plan, outputs, workers, show, parts):
    spans = _chunks(len(plan), workers * parts)
    pieces = [None] * len(spans)
    # spawn: the parent may hold threads (a Dask client, a GUI); forking them is unsafe.
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool, _bar(len(plan), show) as bar:
        futures = {pool.submit(_process_chunk, path, plan.chunk(lo, hi), outputs): k for k, (lo, hi) in enumerate(spans)}
        for future in as_completed(futures):
            k = futures[future]
            pieces[k] = future.result()
            bar.update(spans[k][1] - spans[k][0])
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
