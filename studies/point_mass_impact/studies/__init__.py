"""The studies: `python -m point_mass_impact.studies NAME [options]`, or from Python:

    >>> from point_mass_impact.studies import run_study
    >>> result = run_study("table1", out="target/study/table1", quiet=True)

Each study writes CSV and PNG files into its folder and returns its tables.
"""

import time

from . import design_chart, figures, incidence, monte_carlo, rockfall, table1
from ._common import make_context

STUDIES = {
    "figures": figures,
    "table1": table1,
    "incidence": incidence,
    "design-chart": design_chart,
    "rockfall": rockfall,
    "monte-carlo": monte_carlo,
}


def run_study(name, out=None, fmu=None, workers=None, scheduler=None, quiet=False, **options):
    """Runs one study; returns its result tables, plus `folder` and `files` (what it wrote)."""
    if name not in STUDIES:
        raise ValueError(f"unknown study {name!r}; one of {', '.join(STUDIES)}")
    ctx = make_context(name, out, fmu, workers, scheduler, quiet, **options)
    start = time.perf_counter()
    ctx.say(f"{name}: writing into {ctx.out}")
    result = STUDIES[name].run(ctx)
    result["folder"] = ctx.out
    result["files"] = list(ctx.written)
    result["seconds"] = time.perf_counter() - start
    ctx.say(f"  wrote {', '.join(p.name for p in ctx.written)} ({result['seconds']:.1f} s)")
    return result


__all__ = ["run_study", "STUDIES"]
