"""fmpy `simulate_fmu`, PointMassImpact beside an anchor FMU (the Reference FMUs'
BouncingBall, built locally): `python -m point_mass_impact.bench_simulate --anchor BB.fmu`.

Each row is the median of `--runs` runs in this process (ours and the anchor alternating): the default experiment and a 3 s
bouncing run at output intervals 1e-3 and 1e-5 s, recording two outputs in both FMUs
(ours: x3, v3; BouncingBall: h, v), and ours with fmpy's default of every output, with
and without the String output `phase`.
"""

import argparse
import statistics
import time

from fmpy import read_model_description, simulate_fmu

from .fmu import default_fmu


def once(**kw):
    start = time.perf_counter()
    simulate_fmu(fmi_type="CoSimulation", **kw)
    return time.perf_counter() - start


def timed(runs, **kw):
    return statistics.median(once(**kw) for _ in range(runs))


def timed_pair(runs, first, second):
    """Medians of two runs alternating, so that another tenant's load weighs on both."""
    a, b = [], []
    for _ in range(runs):
        a.append(once(**first))
        b.append(once(**second))
    return statistics.median(a), statistics.median(b)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m point_mass_impact.bench_simulate")
    p.add_argument("--anchor", required=True, help="BouncingBall.fmu (FMI 2.0)")
    p.add_argument("--fmu", default=str(default_fmu()))
    p.add_argument("--runs", type=int, default=7)
    args = p.parse_args(argv)
    ours, anchor = args.fmu, args.anchor
    names = [v.name for v in read_model_description(ours).modelVariables if v.causality == "output"]
    no_string = [n for n in names if n != "phase"]
    bounce = {"g": 9.81, "R_en": 0.7, "x3": 1.0, "v1": 0.0, "v3": 0.0}
    print(f"fmpy simulate_fmu, median of {args.runs} runs (s); ratio ours / anchor")
    print("| run | ours | anchor | ratio |\n|---|---:|---:|---:|")
    # Both FMUs over the same interval and output grid (ours: its default experiment first).
    for label, stop, dt, start in [("our default experiment (0.01 s, output every 1e-5 s)", 0.01, 1e-5, {}),
                                   ("3 s bouncing, output every 1e-3 s", 3.0, 1e-3, bounce),
                                   ("3 s bouncing, output every 1e-5 s", 3.0, 1e-5, bounce)]:
        kw = {"output_interval": dt, "step_size": dt, "stop_time": stop}
        a, o = timed_pair(args.runs, dict(filename=anchor, output=["h", "v"], **kw),
                          dict(filename=ours, output=["x3", "v3"], start_values=start, **kw))
        print(f"| {label}, two outputs | {o:.4f} | {a:.4f} | {o / a:.2f} |")
        if stop == 3.0 and dt == 1e-3:
            every = timed(args.runs, filename=ours, start_values=bounce, **kw)
            reals = timed(args.runs, filename=ours, output=no_string, start_values=bounce, **kw)
            print(f"| {label}, ours with every output ({len(names)}) | {every:.4f} | {a:.4f} | {every / a:.2f} |")
            print(f"| {label}, ours with every output but phase | {reals:.4f} | {a:.4f} | {reals / a:.2f} |")


if __name__ == "__main__":
    main()
