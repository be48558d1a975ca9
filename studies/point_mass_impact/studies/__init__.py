"""The studies: `python -m point_mass_impact.studies NAME [options]`, or from Python:

    >>> from point_mass_impact.studies import run_study
    >>> result = run_study("table1", out="target/study/table1", quiet=True)

Each study writes CSV and PNG files into its folder and returns its tables. Every option
is checked first (against the FMU's ranges, in the option's unit; options the study does
not use are refused), then one case of the study through the FMU's initialization (what
it refuses for the combination, e.g. R_en <= exp(-2) under separation = force); only then
is the folder made and the study run. A refusal raises InputError (a ValueError).
"""

import pathlib
import time

import numpy as np

from ..batch import run_impacts
from ..validate import InputError
from . import design_chart, figures, incidence, monte_carlo, rockfall, table1
from ._common import make_context
from ._options import check_options

STUDIES = {
    "figures": figures,
    "table1": table1,
    "incidence": incidence,
    "design-chart": design_chart,
    "rockfall": rockfall,
    "monte-carlo": monte_carlo,
}


def _check_out(out, label):
    if out is None:
        return
    path = pathlib.Path(out)
    if path.exists() and not path.is_dir():
        raise InputError(f"{label} {out} names a file, not a folder: give a folder (it is created if missing)")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"{label} {out}: {parent} is a file, so the folder cannot be made")
            break


def check_workers(workers, label="workers"):
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InputError(f"{label} {workers} is out of range: allowed whole numbers >= 1 (processes)")
    return int(workers)


def prepare(name, out=None, fmu=None, workers=None, scheduler=None, quiet=False, labels=None, **options):
    """Every check a study makes before it runs: returns its context, or raises InputError."""
    labels = labels or (lambda key: key)
    if name not in STUDIES:
        raise InputError(f"unknown study {name!r}; one of {', '.join(STUDIES)}")
    module = STUDIES[name]
    workers = check_workers(workers, labels("workers"))
    if scheduler is not None and not (scheduler == "local" or (isinstance(scheduler, str) and "://" in scheduler)
                                      or hasattr(scheduler, "scheduler_info")):
        raise InputError(f"{labels('scheduler')} {scheduler}: give local or a scheduler address such as tcp://host:8786")
    _check_out(out, labels("out"))
    try:
        ctx = make_context(name, out, fmu, workers, scheduler, quiet)
    except FileNotFoundError as exc:
        raise InputError(str(exc)) from None
    ctx.options = check_options(ctx.info, name, module.OPTIONS, options, labels)
    probe = module.check(ctx) if hasattr(module, "check") else []
    if probe:
        # The rule given: the combination's physics, not a target that some cases cannot reach.
        cases = [{k: v for k, v in case.items() if k not in ("R_et_target", "target_unreachable", "target_model")}
                 | {"tangential_damping": "given"} for case in probe[:1]]
        r = run_impacts(cases, fmu=ctx.fmu, workers=1, progress=False)
        bad = r.error.dropna()
        if len(bad):
            given = ", ".join(f"{labels(k)} {v}" for k, v in options.items() if v is not None and k != "distributions") or "the defaults"
            raise InputError(f"the FMU refuses {name}'s cases with {given}: {bad.iloc[0]}")
    return ctx


def run_study(name, out=None, fmu=None, workers=None, scheduler=None, quiet=False, labels=None, **options):
    """Runs one study; returns its result tables, plus `folder` and `files` (what it wrote).
    Raises InputError (nothing written) for an option out of range, one the study does
    not use, or a combination the FMU refuses."""
    ctx = prepare(name, out, fmu, workers, scheduler, quiet, labels, **options)
    start = time.perf_counter()
    ctx.out.mkdir(parents=True, exist_ok=True)
    ctx.say(f"{name}: writing into {ctx.out}")
    result = STUDIES[name].run(ctx)
    result["folder"] = ctx.out
    result["files"] = list(ctx.written)
    result["seconds"] = time.perf_counter() - start
    ctx.say(f"  wrote {', '.join(p.name for p in ctx.written)} ({result['seconds']:.1f} s)")
    return result


__all__ = ["run_study", "prepare", "STUDIES", "InputError"]
