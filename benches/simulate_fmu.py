"""fmpy `simulate_fmu`, PointMassImpact beside an anchor FMU (the Reference FMUs'
BouncingBall, built locally):
`.venv/bin/python benches/simulate_fmu.py --anchor BB.fmu`.

Each row is the median of `--runs` runs in this process (ours and the anchor alternating): the default experiment and a 3 s
bouncing run at output intervals 1e-3 and 1e-5 s, recording two outputs in both FMUs
(ours: x3, v3; BouncingBall: h, v), and ours with fmpy's default of every output, with
and without the String output `phase`.

With `--phases`, the default experiment's runs are also timed by part (fmpy's own
functions, wrapped for the run): reading the model description, unzipping, loading and
instantiating, the simulation loop, freeing, removing the unzipped copy; the table shows
where the two FMUs' totals differ.
"""

import argparse
import collections
import contextlib
import math
import pathlib
import statistics
import time

import fmpy
import fmpy.fmi2
import fmpy.model_description
import fmpy.simulation
from fmpy import read_model_description, simulate_fmu

from point_mass_impact.fmu import _fmi_version, resolve_fmu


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


# The parts of one simulate_fmu run, as (label, module, function name): fmpy looks each
# up in that module at call time, so wrapping it there times every call the run makes.
PHASES = [
    ("platforms", fmpy, "supported_platforms"),
    ("read_model_description", fmpy.model_description, "read_model_description"),
    ("extract", fmpy.simulation, "extract"),
    ("instantiate (load + fmi2Instantiate)", fmpy.simulation, "instantiate_fmu"),
    ("simulateCS (init, steps, terminate)", fmpy.simulation, "simulateCS"),
    ("freeInstance (+ unload)", fmpy.fmi2.FMU2Slave, "freeInstance"),
    ("rmtree", fmpy.simulation.shutil, "rmtree"),
]


@contextlib.contextmanager
def timed_phases(spent):
    """Adds the time of each of PHASES' calls to `spent[label]` while in the block."""
    saved = []

    def wrap(label, f):
        def timed_call(*args, **kwargs):
            start = time.perf_counter()
            try:
                return f(*args, **kwargs)
            finally:
                spent[label] += time.perf_counter() - start
        return timed_call

    try:
        for label, owner, name in PHASES:
            f = getattr(owner, name)
            saved.append((owner, name, f))
            setattr(owner, name, wrap(label, f))
        yield spent
    finally:
        for owner, name, f in saved:
            setattr(owner, name, f)


def phases(runs, runs_kw):
    """Median seconds of each part and of the whole, per FMU: {key: {label: s}}. The FMUs'
    runs alternate; `runs_kw` maps a key to simulate_fmu's arguments."""
    samples = {key: collections.defaultdict(list) for key in runs_kw}
    for _ in range(runs):
        for key, kw in runs_kw.items():
            spent = collections.defaultdict(float)
            with timed_phases(spent):
                spent["total"] = once(**kw)
            for label, s in spent.items():
                samples[key][label].append(s)
    return {key: {label: statistics.median(v) for label, v in d.items()} for key, d in samples.items()}


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line, exit 2: a bad option is refused before anything is measured.
        self.exit(2, f"{self.prog}: {message} (--help lists the options)\n")


def _runs(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value.is_integer() and value >= 1):
        raise argparse.ArgumentTypeError(f"--runs {text}: allowed whole numbers >= 1")
    return int(value)


def check_anchor(text):
    """The anchor as given: an existing FMI 2.0 FMU (the rows compare FMI 2.0 with FMI 2.0)."""
    path = pathlib.Path(text)
    if text.strip() == "":
        raise ValueError(f"--anchor {text!r} is empty: give the path of BouncingBall.fmu (FMI 2.0)")
    if not path.is_file():
        raise ValueError(f"--anchor {text}: {'is a folder, not an FMU file' if path.is_dir() else 'no such file'}")
    version = _fmi_version(path)
    if version != "2.0":
        raise ValueError(f"--anchor {text} is an FMI {version} FMU: the anchor is the FMI 2.0 BouncingBall")
    return str(path.absolute())


def main(argv=None):
    p = _Parser(prog="benches/simulate_fmu.py", allow_abbrev=False)
    p.add_argument("--anchor", required=True, help="the Reference FMUs' BouncingBall.fmu, FMI 2.0")
    p.add_argument("--fmu", help="PointMassImpact.fmu, FMI 2.0 (default: $PMI_FMU, else the one inside the package)")
    p.add_argument("--runs", type=_runs, default=7, help="runs per row, >= 1 (default 7); each row is their median")
    p.add_argument("--phases", action="store_true", help="also time the default experiment by part")
    args = p.parse_args(argv)
    try:
        ours = str(resolve_fmu(args.fmu, "--fmu"))
        anchor = check_anchor(args.anchor)
    except (FileNotFoundError, ValueError) as exc:
        p.error(str(exc))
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
    if args.phases:
        kw = {"output_interval": 1e-5, "step_size": 1e-5, "stop_time": 0.01}
        m = phases(args.runs, {"anchor": dict(filename=anchor, output=["h", "v"], **kw),
                               "ours": dict(filename=ours, output=["x3", "v3"], **kw)})
        print("\nour default experiment by part, median of the runs (ms)")
        print("| part | ours | anchor | ours - anchor |\n|---|---:|---:|---:|")
        for label in ["total"] + [label for label, _, _ in PHASES]:
            o, a = m["ours"][label] * 1e3, m["anchor"][label] * 1e3
            print(f"| {label} | {o:.3f} | {a:.3f} | {o - a:+.3f} |")


if __name__ == "__main__":
    main()
