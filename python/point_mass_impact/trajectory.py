"""Time histories through the FMU: one output row every `dt` (events inside a step are
handled exactly by the FMU, so `dt` only sets how often the history is sampled)."""

from __future__ import annotations

from ctypes import c_char_p, c_double, c_int

import numpy as np
import pandas as pd

from .batch import encode
from .fmu import FMICallException, Runner

#: Outputs recorded by default.
DEFAULT_OUTPUTS = ["x1", "x3", "v1", "v3", "F_n", "F_t", "e_n", "e_t", "contact", "phase", "n_impacts", "E_dissipated",
                   "R_en_last", "R_et_last", "alpha_2_last"]


class TrajectoryError(RuntimeError):
    """The FMU refused the case or a step; the message is the FMU's."""


def trajectory(values: dict, stop_time: float, dt: float, outputs=None, fmu=None, until=None, runner: Runner = None) -> pd.DataFrame:
    """Simulates one case from t = 0 to `stop_time`, sampling `outputs` every `dt`.

    `values` are FMU variables (and optionally `v_i` with `alpha_1_deg`, NAME_deg for a
    rad variable) as for `run_impacts`, checked the same way (TrajectoryError names a
    value out of range). `until(sample)` (a dict of the outputs at one time) may end the run
    early by returning True; that sample is the last row. Returns a DataFrame with a
    `time` column and one column per output.
    """
    for label, value in (("stop_time", stop_time), ("dt", dt)):
        if isinstance(value, (bool, np.bool_)) or not (isinstance(value, (int, float, np.number)) and np.isfinite(value) and value > 0):
            raise ValueError(f"{label} = {value!r} is out of range: allowed (0, inf) s")
    own = runner is None
    runner = runner or Runner(fmu)
    try:
        values = dict(values)
        # One case: a list or array would be read as rows, of which only the first would run.
        several = [name for name, value in values.items() if np.ndim(value) != 0]
        if several:
            raise TrajectoryError(f"{', '.join(several)}: trajectory simulates one case, so each value must be a single "
                                  f"number or item, not a list or array ({several[0]} = {values[several[0]]!r}); "
                                  "run_impacts takes columns")
        try:
            plan = encode(values, runner.info)
        except ValueError as exc:
            raise TrajectoryError(str(exc)) from None
        if plan.prep_error:
            raise TrajectoryError(plan.prep_error[0])
        outputs = list(outputs or DEFAULT_OUTPUTS)
        unknown = [name for name in outputs if name not in runner.info.variables]
        if unknown:
            raise ValueError(f"outputs {unknown} are not variables of the FMU")
        kinds = {"Real": [], "Integer": [], "Enumeration": [], "Boolean": [], "String": []}
        for name in outputs:
            kinds[runner.info.variables[name].type].append(name)
        real_names = kinds["Real"]
        int_names = kinds["Integer"] + kinds["Enumeration"]
        bool_names, str_names = kinds["Boolean"], kinds["String"]
        arrays = {
            "real": (runner.vr_array(real_names), (c_double * len(real_names))()),
            "int": (runner.vr_array(int_names), (c_int * len(int_names))()),
            "bool": (runner.vr_array(bool_names), (c_int * len(bool_names))()),
            "str": (runner.vr_array(str_names), (c_char_p * len(str_names))()),
        }
        s, c = runner.slave, runner.c
        rows = []

        def sample(t):
            s.fmi2GetReal(c, arrays["real"][0], len(real_names), arrays["real"][1])
            s.fmi2GetInteger(c, arrays["int"][0], len(int_names), arrays["int"][1])
            s.fmi2GetBoolean(c, arrays["bool"][0], len(bool_names), arrays["bool"][1])
            s.fmi2GetString(c, arrays["str"][0], len(str_names), arrays["str"][1])
            row = {"time": t}
            row.update(zip(real_names, arrays["real"][1]))
            row.update(zip(int_names, arrays["int"][1]))
            row.update((n, bool(v)) for n, v in zip(bool_names, arrays["bool"][1]))
            row.update((n, v.decode()) for n, v in zip(str_names, arrays["str"][1]))
            rows.append(row)
            return row

        real_values = (c_double * len(plan.real_names))(*plan.block(plan.real_cols, np.float64)[0])
        int_values = (c_int * len(plan.int_names))(*[int(v) for v in plan.block(plan.int_cols, np.int32)[0]])
        try:
            runner.start_case(runner.vr_array(plan.real_names), real_values, runner.vr_array(plan.int_names), int_values)
            steps = int(np.ceil(stop_time / dt - 1e-9))
            row = sample(0.0)
            for k in range(steps):
                t0 = k * dt
                h = min(dt, stop_time - t0)
                s.fmi2DoStep(c, t0, h, 1)
                row = sample(t0 + h)
                if until is not None and until(row):
                    break
        except FMICallException as exc:
            raise TrajectoryError(runner.error_text(exc)) from exc
        return pd.DataFrame(rows, columns=["time"] + outputs)
    finally:
        if own:
            runner.close()
