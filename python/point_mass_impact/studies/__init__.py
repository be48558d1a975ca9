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
from ..fmu import resolve_fmu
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
    if str(out).strip() == "":
        # pathlib reads "" as the current folder: an empty option is a mistake, not a choice.
        raise InputError(f"{label} {str(out)!r} is empty: give a folder (it is created if missing)")
    path = pathlib.Path(out)
    resolved = path.resolve()
    if resolved == pathlib.Path(resolved.anchor):
        raise InputError(f"{label} {out} is the filesystem root: give a folder below it (it is created if missing)")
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


#: The rules that use a target (R_et_target, target_model, target_unreachable).
TARGET_RULES = ("target_R_et", "rigid_body_per_impact")
#: The options only those rules use.
TARGET_OPTIONS = ("target", "target_models", "target_unreachable")


def _refuse_target_options_without_target_rules(options, labels):
    """A target option with --rules naming none of the target rules would have no effect."""
    chosen = options.get("rules")
    given = [k for k in TARGET_OPTIONS if options.get(k) is not None]
    if chosen is None or not given or any(rule in TARGET_RULES for rule in chosen):
        return
    names = ", ".join(labels(k) for k in given)
    raise InputError(f"{names} {'has' if len(given) == 1 else 'have'} no effect with {labels('rules')} {','.join(chosen)}: "
                     f"only the rules {' and '.join(TARGET_RULES)} use {'it' if len(given) == 1 else 'them'}")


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
    fmu_label = labels("fmu")
    try:
        # The path checked under the argument's own name (an empty one is never the cwd).
        path = resolve_fmu(fmu, "fmu=" if fmu_label == "fmu" else fmu_label)
    except (FileNotFoundError, ValueError) as exc:
        raise InputError(str(exc)) from None
    try:
        ctx = make_context(name, out, path, workers, scheduler, quiet)
    except FileNotFoundError as exc:
        raise InputError(str(exc)) from None
    ctx.options = check_options(ctx.info, name, module.OPTIONS, options, labels)
    _refuse_target_options_without_target_rules(ctx.options, labels)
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
    # The folders this run would make (the missing ancestors too): removed again if a
    # refusal or failure leaves them empty. The study makes them at its first file.
    made = [p for p in [ctx.out, *ctx.out.parents] if not p.exists()]
    try:
        result = STUDIES[name].run(ctx)
    except BaseException:
        for folder in made:
            try:
                folder.rmdir()  # only an empty folder goes
            except OSError:
                break
        raise
    result["folder"] = ctx.out
    result["files"] = list(ctx.written)
    result["seconds"] = time.perf_counter() - start
    ctx.say(f"  wrote {', '.join(p.name for p in ctx.written)} ({result['seconds']:.1f} s)")
    return result


__all__ = ["run_study", "prepare", "STUDIES", "InputError"]
