"""Impacts per second through the FMU: `python -m point_mass_impact.bench [--cases N]`.

Prints, from one run: a plain fmpy `FMU2Slave` loop (reset, set, initialize, one doStep,
get) as the baseline, then `run_impacts` serially, with worker processes and on a local
Dask cluster, as impacts per second and as ratios to the baseline.
"""

import argparse
import os
import time

import numpy as np
import pandas as pd

from . import run_impacts
from .fmu import Runner


def cases(n, seed=2):
    rng = np.random.default_rng(seed)
    return pd.DataFrame({"tangential_damping": "given", "R_en": rng.uniform(0.05, 0.8, n), "zeta_t": rng.uniform(0.0, 0.6, n),
                         "k_t": 1e6 * rng.uniform(0.1, 1.5, n), "phi": rng.uniform(0.2, 1.5, n), "v_i": rng.uniform(1, 20, n),
                         "alpha_1_deg": rng.uniform(1, 89, n)})


def plain_loop(table, fmu=None):
    """The baseline: fmpy's high-level FMU2Slave calls, one case after another."""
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
    fn()
    return time.perf_counter() - start


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m point_mass_impact.bench")
    p.add_argument("--cases", type=int, default=200_000)
    p.add_argument("--workers", type=int, default=os.cpu_count())
    p.add_argument("--fmu")
    args = p.parse_args(argv)
    table = cases(args.cases)
    results = [("plain FMU2Slave loop (baseline)", plain_loop(table, args.fmu))]
    results.append(("run_impacts, serial (workers=1)", timed(lambda: run_impacts(table, fmu=args.fmu, workers=1, progress=False))))
    results.append((f"run_impacts, {args.workers} worker processes",
                    timed(lambda: run_impacts(table, fmu=args.fmu, workers=args.workers, progress=False))))
    results.append((f"run_impacts, local Dask cluster of {args.workers} (start-up included)",
                    timed(lambda: run_impacts(table, fmu=args.fmu, workers=args.workers, scheduler="local", progress=False))))
    base = args.cases / results[0][1]
    print(f"{args.cases} impacts (rule given, random R_en, zeta_t, k_t, phi, incidence), {os.cpu_count()} cores")
    print(f"| what | seconds | impacts/s | ratio to baseline |\n|---|---:|---:|---:|")
    for name, seconds in results:
        rate = args.cases / seconds
        print(f"| {name} | {seconds:.2f} | {rate:,.0f} | {rate / base:.2f} |")


if __name__ == "__main__":
    main()
