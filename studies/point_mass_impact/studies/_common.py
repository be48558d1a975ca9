"""What every study shares: where it writes, how it runs batches, figure set-up."""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, field

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from ..batch import run_impacts  # noqa: E402
from ..fmu import REPOSITORY, resolve_fmu  # noqa: E402
from ..reference import restitution_from_normal_damping_ratio  # noqa: E402

#: R_en of the paper's Fig. 6 (zeta_n = 0.75), the default of the sticking studies.
FIG6_RESTITUTION = float(restitution_from_normal_damping_ratio(0.75))
#: The rules by their FMU names, in the FMU's order.
RULES = ["given", "equal_to_normal", "target_R_et", "rigid_body_per_impact"]
#: Backward rebound: R_et below this (the rules' own targets of 0 land within rounding of it).
BACKWARD = -1e-9
#: Speed of the paper's impacts (m/s).
PAPER_SPEED = 10.0


@dataclass
class Context:
    """A study run: its options, output folder and the files it wrote."""

    name: str
    out: pathlib.Path
    fmu: pathlib.Path
    workers: int | None = None
    scheduler: object = None
    quiet: bool = False
    options: dict = field(default_factory=dict)
    written: list = field(default_factory=list)

    def option(self, key, default):
        value = self.options.get(key)
        return default if value is None else value

    def batch(self, cases, local=False, **kw):
        """Runs a batch with the study's workers and scheduler; `local`: a small batch, in this process."""
        if local:
            return run_impacts(cases, fmu=self.fmu, workers=1, progress=False, **kw)
        return run_impacts(cases, fmu=self.fmu, workers=self.workers, scheduler=self.scheduler, progress=not self.quiet, **kw)

    def csv(self, table: pd.DataFrame, name: str):
        path = self.out / name
        table.to_csv(path, index=False, float_format="%.17g")
        self.written.append(path)
        return path

    def png(self, fig, name: str):
        path = self.out / name
        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)
        self.written.append(path)
        return path

    def say(self, text: str = ""):
        if not self.quiet:
            print(text)


def make_context(name, out=None, fmu=None, workers=None, scheduler=None, quiet=False, **options) -> Context:
    folder = pathlib.Path(out) if out is not None else REPOSITORY / "target" / "study" / name
    folder.mkdir(parents=True, exist_ok=True)
    return Context(name, folder, resolve_fmu(fmu), workers, scheduler, quiet, options)


#: R_en of the sweeps under separation = force unless --R-en says otherwise: the Fig. 6
#: value (0.028) is below what a force-zero contact can restitute (exp(-2) = 0.135).
FORCE_RESTITUTION = 0.3


def separation(ctx):
    return ctx.option("separation", "overlap")


def default_restitution(ctx):
    """--R-en, else the paper's Fig. 6 value (overlap) or FORCE_RESTITUTION (force)."""
    return ctx.option("R_en", FORCE_RESTITUTION if separation(ctx) == "force" else FIG6_RESTITUTION)


def common_case(ctx, **extra):
    """The FMU parameters every sweep shares (k_t from --k-ratio with k_n = 1e6 N/m)."""
    case = {"k_n": 1e6, "k_t": 1e6 * ctx.option("k_ratio", 1.0), "separation": separation(ctx),
            "normal_damping": ctx.option("normal_damping", "restitution")}
    case.update(extra)
    return case


def rules(ctx, default=RULES):
    """The rules a study compares: --rules as a comma-separated list, else `default`."""
    value = ctx.option("rules", default)
    return value.split(",") if isinstance(value, str) else list(value)


def rebound_word(r_et):
    if not math.isfinite(r_et):
        return "refused"
    if r_et < BACKWARD:
        return "rebounds toward the incident side"
    if r_et <= -BACKWARD:
        return "takes off along the normal"
    return "keeps moving forward"


__all__ = ["Context", "make_context", "plt", "np", "pd", "FIG6_RESTITUTION", "RULES", "BACKWARD", "PAPER_SPEED", "separation",
           "common_case", "rebound_word", "rules", "default_restitution"]
