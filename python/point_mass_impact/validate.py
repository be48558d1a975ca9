"""The one validation layer: every value a user gives (a case column, a study option, a
distribution's bounds) checked against the FMU's own range (the model description's
min/max and enumerations, with the open ends the FMU refuses: fmu.probe_open_ends), in
the unit the user typed, before anything runs.

Ranges are never restated here: a variable's range is read from the FMU it will run on.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .fmu import ModelInfo, Variable, probe_open_ends


#: The stiffness ratio k_t/k_n the FMU initializes with: the model description carries no
#: range for a ratio of two parameters, so this is the one copy in the package of the FMU's
#: rule (src/model/params.rs, STIFFNESS_RATIO_RANGE, checked at initialization).
STIFFNESS_RATIO_RANGE = (1e-9, 1e9)


class InputError(ValueError):
    """A value the user gave is outside what it may be; the message names it, the value,
    the allowed range and the unit."""


def deg_columns(info: ModelInfo) -> dict:
    """NAME_deg -> NAME for every settable rad variable: the same value in deg."""
    return {f"{n}_deg": n for n in info.settable() if info.variables[n].type == "Real" and info.variables[n].unit == "rad"}


def unit_text(var: Variable | None, deg: bool, unit: str = "") -> str:
    if deg:
        return " deg"
    u = unit or (var.unit if var is not None else "")
    return "" if u in ("", "1") else f" {u}"


def _number(x) -> str:
    if isinstance(x, (float, np.floating, int, np.integer)) and math.isfinite(x) and float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return f"{x:.6g}" if isinstance(x, (float, np.floating)) else str(x)


def range_of(var: Variable | None, deg: bool, low=-math.inf, low_open=False, high=math.inf, high_open=False) -> str:
    if var is not None:
        return var.range_text(180 / math.pi if deg else 1.0)
    lo = "(" if low_open or low == -math.inf else "["
    hi = ")" if high_open or high == math.inf else "]"
    return f"{lo}{_number(low)}, {_number(high)}{hi}"


def check_value(info: ModelInfo, name: str, value, option: str | None = None, deg: bool = False) -> float:
    """One value of variable `name` (in deg if `deg`), checked; returns it in the FMU's
    unit. `option` is how the user named it (a CLI flag), for the message."""
    probe_open_ends(info)
    var = info.variables[name]
    label = option or (f"{name}_deg" if deg else name)
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{label} = {value!r} is not a number (allowed {range_of(var, deg)}{unit_text(var, deg)})") from None
    si = math.radians(number) if deg else number
    if not math.isfinite(number) or not var.allows(si):
        raise InputError(f"{label} = {_number(number)}{unit_text(var, deg)} is out of range: allowed "
                         f"{range_of(var, deg)}{unit_text(var, deg)}")
    return si


def check_real(var: Variable | None, values, n: int, refuse, column: str, scale: float = 1.0, low=-math.inf, low_open=False,
               high=math.inf, high_open=False, unit: str = ""):
    """A case column of a Real variable (`var`; None: a package convenience bounded by
    low/high), checked row by row: missing, non-numeric and out-of-range rows are passed
    to `refuse(mask, messages)`; a column with no value at all raises ValueError. Returns
    the column in the FMU's unit (a float for a scalar column)."""
    deg = scale != 1.0
    where = f"{range_of(var, deg, low, low_open, high, high_open)}{unit_text(var, deg, unit)}"

    def allowed(x):
        x = np.asarray(x, dtype=float)
        # An infinite value is never a value a case can run with, whatever the bounds.
        finite = np.isfinite(x)
        if var is not None:
            lo_ok = x > var.min if var.min_open else x >= var.min
            hi_ok = x < var.max if var.max_open else x <= var.max
        else:
            lo_ok = x > low if low_open else x >= low
            hi_ok = x < high if high_open else x <= high
        return lo_ok & hi_ok & finite

    to_si = np.radians if deg else (lambda x: x)
    if np.ndim(values) == 0:
        if isinstance(values, (bool, np.bool_)):
            raise ValueError(f"column {column}: {values!r} is a boolean, not a number (allowed {where})")
        try:
            number = float(values)
        except (TypeError, ValueError):
            raise ValueError(f"column {column}: {values!r} is not a number (allowed {where})") from None
        if math.isnan(number):
            raise ValueError(f"column {column} has no value (NaN): give one in {where}")
        if not allowed(to_si(number)):
            raise ValueError(f"{column} = {_number(number)}{unit_text(var, deg, unit)} is out of range: allowed {where} (the value "
                             "of every row)")
        return float(to_si(number))
    raw = np.asarray(values)
    if isinstance(values, (list, tuple)) and raw.dtype.kind in "fiu":
        # A list mixing booleans and numbers becomes a float array: look at its items first.
        items = np.asarray(values, dtype=object)
        if any(isinstance(v, (bool, np.bool_)) for v in values):
            raw = items
    if raw.dtype.kind == "b":
        raise ValueError(f"column {column} holds booleans (True/False), not numbers: give values in {where}")
    if raw.dtype.kind in "fiu":
        numbers = raw.astype(float)
        not_number = np.zeros(len(numbers), dtype=bool)
    else:
        # A boolean among numbers is not read as 0 or 1.
        booleans = np.fromiter((isinstance(v, (bool, np.bool_)) for v in raw), dtype=bool, count=len(raw))
        numbers = pd.to_numeric(pd.Series(np.where(booleans, None, raw), dtype=object), errors="coerce").to_numpy(dtype=float)
        not_number = (np.isnan(numbers) & ~pd.isna(raw)) | booleans
    missing = np.isnan(numbers) & ~not_number
    if len(numbers) and (missing | not_number).all():
        raise ValueError(f"column {column} has no usable value (every row is missing or not a number): give values in {where}")
    si = to_si(numbers)
    with np.errstate(invalid="ignore"):
        outside = ~allowed(si) & ~missing & ~not_number
    if not_number.any():
        refuse(not_number, (f"{column} = {raw[i]!r} is not a number (allowed {where})" for i in np.flatnonzero(not_number)))
    if missing.any():
        refuse(missing, (f"{column} is missing (NaN): no start value is substituted" for _ in range(int(missing.sum()))))
    if outside.any():
        refuse(outside, (f"{column} = {_number(numbers[i])}{unit_text(var, deg, unit)} is out of range: allowed {where}"
                         for i in np.flatnonzero(outside)))
    return np.ascontiguousarray(si, dtype=np.float64)


def enum_codes(info: ModelInfo, name: str, values, n: int, refuse):
    """The codes of an Integer/Enumeration column (item names or codes), row by row as
    check_real; a scalar column gives one int."""
    if np.ndim(values) == 0:
        if values is None or (isinstance(values, float) and math.isnan(values)):
            raise ValueError(f"column {name} has no value: give one of {info.variables[name].range_text()}")
        try:
            return info.code(name, values)
        except ValueError as exc:
            raise ValueError(f"column {exc}") from None
    raw = values.to_numpy() if isinstance(values, (pd.Series, pd.Categorical)) else np.asarray(values, dtype=object)
    codes = np.zeros(len(raw), dtype=np.int32)
    if raw.dtype.kind in "iu":
        uniques, inverse = np.unique(raw, return_inverse=True)
    else:
        inverse, uniques = pd.factorize(pd.Series(raw, dtype=object), use_na_sentinel=True)
        uniques = list(uniques)
    messages = {}
    code_of = np.zeros(len(uniques), dtype=np.int32)
    for k, value in enumerate(uniques):
        try:
            code_of[k] = info.code(name, value.item() if isinstance(value, np.generic) else value)
        except ValueError as exc:
            messages[k] = str(exc)
    missing = inverse < 0
    if len(missing) and missing.all():
        raise ValueError(f"column {name} has no value: give one of {info.variables[name].range_text()}")
    codes[~missing] = code_of[inverse[~missing]]
    if missing.any():
        refuse(missing, (f"{name} is missing: no start value is substituted" for _ in range(int(missing.sum()))))
    for k, message in messages.items():
        bad = inverse == k
        refuse(bad, (message for _ in range(int(bad.sum()))))
    return codes


__all__ = ["InputError", "STIFFNESS_RATIO_RANGE", "check_value", "check_real", "enum_codes", "deg_columns", "range_of", "unit_text"]
