"""Impacts per second through the FMU: `.venv/bin/python benches/studies_batch.py [--cases N]`.

Prints, from one run: a plain fmpy `FMU2Slave` loop (reset, set, initialize, one doStep,
get) as the baseline, then `run_impacts` serially for every rule on two sets of cases
(sticking: no friction cap; sliding: k_t/k_n 0.05-1.5, phi 15-45 deg), refused cases
included, the target rules under both target models and both `target_unreachable`
choices (refuse also with the FMU's error messages off, `messages=False`), then worker
processes and a local Dask cluster; as impacts per second and as
ratios to the baseline.
"""

import argparse
import math
import os
import platform
import time

import numpy as np
import pandas as pd

from point_mass_impact import run_impacts
from point_mass_impact.fmu import ModelInfo, Runner, resolve_fmu

RULES = ["given", "equal_to_normal", "target_R_et", "rigid_body_per_impact"]


def cases(n, seed=2, sliding=True, rule="given"):
    """Random impacts: R_en, zeta_t, k_t/k_n, incidence, and with `sliding` a friction angle."""
    rng = np.random.default_rng(seed)
    table = {"tangential_damping": rule, "R_en": rng.uniform(0.05, 0.8, n), "zeta_t": rng.uniform(0.0, 0.6, n),
             "k_t": 1e6 * rng.uniform(0.05 if sliding else 0.1, 1.5, n), "v_i": rng.uniform(1, 20, n), "alpha_1_deg": rng.uniform(1, 89, n)}
    table["phi"] = np.radians(rng.uniform(15, 45, n)) if sliding else np.full(n, np.pi / 2)
    return pd.DataFrame(table)


def plain_loop(table, fmu=None):
    """The baseline: fmpy's high-level FMU2Slave calls, one case after another (rule given)."""
    with Runner(fmu) as r:
        s, vr = r.slave, {n: v.vr for n, v in r.info.variables.items()}
        names = ["R_en", "zeta_t", "k_t", "phi", "v1", "v3"]
        refs = [vr[n] for n in names]
        a = np.radians(table.alpha_1_deg.to_numpy())
        rows = np.column_stack([table.R_en, table.zeta_t, table.k_t, table.phi, table.v_i * np.sin(a), -table.v_i * np.cos(a)])
        out = [vr[n] for n in ("R_en_last", "R_et_last", "alpha_2_last", "t_c_last")]
        start = time.perf_counter()
        for row in rows.tolist():
            s.reset()
            s.setReal(refs, row)
            s.enterInitializationMode()
            s.exitInitializationMode()
            t_c = s.getReal([vr["t_c"]])[0]
            s.doStep(0.0, 1.5 * t_c)
            s.getReal(out)
        return time.perf_counter() - start


def timed(fn):
    start = time.perf_counter()
    result = fn()
    return time.perf_counter() - start, result


def variants(info):
    """(label, extra columns) per rule: the target rules under each model and unreachable choice."""
    out = []
    for rule in RULES:
        if rule in ("target_R_et", "rigid_body_per_impact") and info.has("target_model"):
            for model in info.variables["target_model"].items:
                for unreachable in info.variables["target_unreachable"].items:
                    extra = {"tangential_damping": rule, "target_model": model, "target_unreachable": unreachable}
                    out.append((f"{rule}, {model}, {unreachable}", extra, True))
                    if unreachable == "refuse":
                        out.append((f"{rule}, {model}, {unreachable}, messages=False", extra, False))
        else:
            out.append((rule, {"tangential_damping": rule}, True))
    return out


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line, exit 2: a bad option is refused before anything is measured.
        self.exit(2, f"{self.prog}: {message} (--help lists the options)\n")


def _whole_number_at_least_1(label):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value.is_integer() and value >= 1):
            raise argparse.ArgumentTypeError(f"{label} {text}: allowed whole numbers >= 1")
        return int(value)
    parse.__name__ = label
    return parse


def main(argv=None):
    p = _Parser(prog="benches/studies_batch.py", allow_abbrev=False)
    p.add_argument("--cases", type=_whole_number_at_least_1("--cases"), default=20_000,
                   help="impacts per measured row, >= 1 (default 20000)")
    p.add_argument("--workers", type=_whole_number_at_least_1("--workers"), default=os.cpu_count(),
                   help="worker processes of the parallel rows, >= 1 (default: the machine's cores)")
    p.add_argument("--fmu")
    p.add_argument("--no-parallel", action="store_true", help="only the serial rows")
    args = p.parse_args(argv)
    try:
        resolve_fmu(args.fmu, "--fmu")
    except (FileNotFoundError, ValueError) as exc:
        p.error(str(exc))
    info = ModelInfo(resolve_fmu(args.fmu))
    n = args.cases
    base_seconds, _ = timed(lambda: plain_loop(cases(n, sliding=False), args.fmu))
    base = n / base_seconds
    print(f"{n} impacts a row; {os.cpu_count()} cores, {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    print(f"baseline: plain FMU2Slave loop, rule given, sticking set: {base:,.0f} impacts/s\n")
    print("| run_impacts, workers=1 | sticking: impacts/s (ratio) | refused | sliding: impacts/s (ratio) | refused |")
    print("|---|---:|---:|---:|---:|")
    for label, extra, messages in variants(info):
        cells = []
        for sliding in (False, True):
            table = cases(n, sliding=sliding).assign(**extra)
            seconds, r = timed(lambda: run_impacts(table, fmu=args.fmu, workers=1, progress=False, messages=messages))
            cells += [f"{n / seconds:,.0f} ({n / seconds / base:.2f})", f"{int(r.error.notna().sum()):,}"]
        print(f"| {label} | " + " | ".join(cells) + " |")
    if args.no_parallel:
        return
    table = cases(n * 5, sliding=True)
    print()
    print(f"| rule given, sliding set, {n * 5} impacts | seconds | impacts/s | ratio to baseline |\n|---|---:|---:|---:|")
    for label, fn in ((f"run_impacts, serial (workers=1)", lambda: run_impacts(table, fmu=args.fmu, workers=1, progress=False)),
                      (f"run_impacts, {args.workers} worker processes (start-up included)",
                       lambda: run_impacts(table, fmu=args.fmu, workers=args.workers, progress=False)),
                      (f"run_impacts, local Dask cluster of {args.workers} (start-up included)",
                       lambda: run_impacts(table, fmu=args.fmu, workers=args.workers, scheduler="local", progress=False))):
        seconds, _ = timed(fn)
        rate = len(table) / seconds
        print(f"| {label} | {seconds:.2f} | {rate:,.0f} | {rate / base:.2f} |")


if __name__ == "__main__":
    main()
