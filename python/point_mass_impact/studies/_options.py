"""Study options: what each option is, checked through validate.py against the FMU's own
ranges (or, for what is the package's own, e.g. a count of cases, the bound it needs),
in the unit the option is typed in, before a study runs or writes anything."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..fmu import ModelInfo, probe_open_ends
from ..validate import STIFFNESS_RATIO_RANGE, InputError, check_value, range_of

#: The stiffness the studies hold k_n at; k_t = K_N * k_ratio.
K_N = 1e6


def flag(key: str) -> str:
    """The command-line form of an option key: R_en -> --R-en, dist_R_en -> --R-en-dist."""
    if key.startswith("dist_"):
        return "--" + key[5:].replace("_", "-") + "-dist"
    return "--" + key.replace("_", "-")


@dataclass
class Option:
    """An option: a value of FMU variable `var` (in deg if `deg`, times `factor` for a
    ratio such as k_t/k_n), or a number with its own bounds, or a choice among the
    items of an FMU enumeration, or a list of them."""

    kind: str  # "var", "number", "choice", "choices", "dist"
    var: str | None = None
    deg: bool = False
    factor: float = 1.0
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    unit: str = ""
    quantity: str | None = None  # for "dist": the drawn quantity's own option
    exponent: bool = False  # bounds written as powers of ten (1e-9, 1e9), as the FMU writes them

    def check(self, info: ModelInfo, key: str, value, label: str | None = None):
        """The value in the unit the study uses (the option's own; enumerations as item
        names); InputError otherwise."""
        label = label or flag(key)
        if self.kind == "var":
            number = _number(value, label, self, info)
            var = info.variables[self.var]
            try:
                check_value(info, self.var, number * self.factor, option=label, deg=self.deg)
            except InputError:
                raise InputError(f"{label} {_shown(value, number)}{_unit(self, var)} is out of range: allowed "
                                 f"{self.range_text(info)}{_unit(self, var)}") from None
            return number
        if self.kind == "number":
            number = _number(value, label, self, info)
            if self.integer and not float(number).is_integer():
                raise InputError(f"{label} {_shown(value, number)} is not a whole number (allowed {self.range_text(info)}{_unit(self)})")
            above = number > self.low if self.low_open else number >= self.low
            below = number < self.high if self.high_open else number <= self.high
            if not (math.isfinite(number) and above and below):
                raise InputError(f"{label} {_shown(value, number)}{_unit(self)} is out of range: allowed {self.range_text(info)}{_unit(self)}")
            return int(number) if self.integer else number
        if self.kind in ("choice", "choices"):
            items = list(info.variables[self.var].items)
            given = [v.strip() for v in value.split(",")] if isinstance(value, str) else list(value)
            if self.kind == "choice" and len(given) != 1:
                raise InputError(f"{label} {value!r}: give one of {', '.join(items)}")
            bad = [v for v in given if v not in items]
            if bad or not given:
                raise InputError(f"{label} {value if isinstance(value, str) else ','.join(map(str, given))!s}: "
                                 f"{', '.join(map(repr, bad)) or 'empty'} not one of {', '.join(items)}")
            if len(set(given)) != len(given):
                raise InputError(f"{label} {','.join(given)}: an item is given twice")
            return given[0] if self.kind == "choice" else given
        raise AssertionError(self.kind)

    def range_text(self, info: ModelInfo) -> str:
        if self.kind == "var":
            var = info.variables[self.var]
            probe_open_ends(info)
            scale = (180 / math.pi if self.deg else 1.0) / self.factor
            return var.range_text(scale)
        if self.exponent:
            return f"{'(' if self.low_open else '['}{_power(self.low)}, {_power(self.high)}{')' if self.high_open else ']'}"
        return range_of(None, False, self.low, self.low_open, self.high, self.high_open)

    def allowed(self, info: ModelInfo, x: np.ndarray) -> np.ndarray:
        """Which values (in the option's unit) are in range, vectorised."""
        if self.kind == "var":
            var = info.variables[self.var]
            si = (np.radians(x) if self.deg else np.asarray(x, dtype=float)) * self.factor
            lo = si > var.min if var.min_open else si >= var.min
            hi = si < var.max if var.max_open else si <= var.max
            return lo & hi
        lo = x > self.low if self.low_open else x >= self.low
        hi = x < self.high if self.high_open else x <= self.high
        return lo & hi

    def unit_of(self, info: ModelInfo) -> str:
        return _unit(self, info.variables[self.var] if self.kind == "var" else None).strip()


def _number(value, label, option, info):
    """The option's value as a float; text, NaN or a boolean is refused with the range."""
    where = ""
    try:
        var = info.variables[option.var] if option.kind == "var" else None
        where = f" (allowed {option.range_text(info)}{_unit(option, var)})"
    except (KeyError, AttributeError):
        pass
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"{label} {value!r} is a boolean, not a number{where}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{label} {value!r} is not a number{where}") from None
    if math.isnan(number):
        raise InputError(f"{label} {value!r} is not a number{where}")
    return number


def _text(x: float) -> str:
    return f"{x:g}"


def _power(x: float) -> str:
    """1e-09 -> 1e-9, 1e+09 -> 1e9."""
    return f"{x:g}".replace("e+0", "e").replace("e-0", "e-").replace("e+", "e")


def _shown(value, number: float) -> str:
    """The value as the user gave it: the text typed (never a rounding that may look inside
    the range, e.g. 100000001 as 1e+08, or 1e-400 as 0), else the number in full."""
    if isinstance(value, str):
        return value.strip()
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        return str(int(value))
    return repr(float(number))


def _unit(option: Option, var=None) -> str:
    if option.deg:
        return " deg"
    u = option.unit or (var.unit if var is not None and option.factor == 1.0 else "")
    return "" if u in ("", "1") else f" {u}"


#: Every study option: what it is and how it is checked.
OPTIONS = {
    "R_en": Option("var", "R_en"),
    # k_t/k_n: the FMU's own rule for the ratio (k_t alone is only bounded by > 0).
    "k_ratio": Option("number", low=STIFFNESS_RATIO_RANGE[0], high=STIFFNESS_RATIO_RANGE[1], exponent=True),
    "phi_deg": Option("var", "phi", deg=True),
    "zeta_t": Option("var", "zeta_t"),
    "target": Option("var", "R_et_target"),
    "slope_deg": Option("var", "theta", deg=True),
    "separation": Option("choice", "separation"),
    "normal_damping": Option("choice", "normal_damping"),
    "rules": Option("choices", "tangential_damping"),
    "target_unreachable": Option("choice", "target_unreachable"),
    "target_models": Option("choices", "target_model"),
    # The package's own quantities: bounds that make the study meaningful.
    "height": Option("number", low=0.0, low_open=True, unit="m"),  # released above the slope
    "length": Option("number", low=0.0, low_open=True, unit="m"),
    "stop_time": Option("number", low=0.0, low_open=True, high=1e6, unit="s"),
    "resolution": Option("number", low=2, high=2000, integer=True),  # a grid needs two points an axis
    "cases": Option("number", low=1, high=1e8, integer=True),
    "seed": Option("number", low=0, high=2**63 - 1, integer=True),
    # A finer step would only multiply the cases (0.01 deg: 8,801 angles a rule; 1e-9 deg: ~9e10).
    "step_deg": Option("number", low=0.01, high=89.0, unit="deg"),
    "table": Option("number"),  # checked by the study (a word)
    # The Monte Carlo draws: the quantity each distribution draws, checked as its option.
    "alpha_deg": Option("number", low=0.0, high=90.0, high_open=True, unit="deg"),  # 90 deg grazes: no impact
    "v_i": Option("number", low=0.0, low_open=True, unit="m/s"),  # zero speed: no impact
}


def check_options(info: ModelInfo, study: str, applies: list[str], options: dict, labels=flag) -> dict:
    """The study's options checked (None: not given). Options the study does not use are
    refused with the list of those it does."""
    given = {k: v for k, v in options.items() if v is not None and not (k == "distributions" and not v)}
    extra = [k for k in given if k not in applies]
    if extra:
        names = ", ".join(labels(k) for k in extra)
        uses = ", ".join(labels(k) for k in applies if k != "distributions") or "none"
        if "distributions" in applies:
            uses += ", the --*-dist distributions"
        raise InputError(f"{names} {'does' if len(extra) == 1 else 'do'} not apply to {study}; its options: {uses}")
    checked = {}
    for key, value in given.items():
        if key == "distributions" or key == "table":
            checked[key] = value
            continue
        option = OPTIONS[key]
        if option.kind in ("choice", "choices") and option.var not in info.variables:
            raise InputError(f"{labels(key)}: this FMU has no variable {option.var} (rebuild it)")
        checked[key] = option.check(info, key, value, labels(key))
    return checked


__all__ = ["Option", "OPTIONS", "check_options", "flag", "K_N", "InputError"]
