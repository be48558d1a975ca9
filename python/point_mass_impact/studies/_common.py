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
from ..fmu import REPOSITORY, ModelInfo, resolve_fmu  # noqa: E402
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
    info: object = None  # the FMU's ModelInfo (ranges, enumerations)
    state: dict = field(default_factory=dict)  # what a study's check() prepared for its run()

    def option(self, key, default):
        value = self.options.get(key)
        return default if value is None else value

    def batch(self, cases, local=False, **kw):
        """Runs a batch with the study's workers and scheduler; `local`: a small batch, in this process."""
        if local:
            return run_impacts(cases, fmu=self.fmu, workers=1, progress=False, **kw)
        return run_impacts(cases, fmu=self.fmu, workers=self.workers, scheduler=self.scheduler, progress=None if not self.quiet else False,
                           **kw)

    def folder(self) -> pathlib.Path:
        """The output folder, made when the first result is about to be written."""
        if not self.out.is_dir():
            self.out.mkdir(parents=True, exist_ok=True)
        if not self.state.get("announced"):
            self.state["announced"] = True
            self.say(f"{self.name}: writing into {self.out}")
        return self.out

    def csv(self, table: pd.DataFrame, name: str):
        path = self.folder() / name
        table.to_csv(path, index=False, float_format="%.17g")
        self.written.append(path)
        return path

    def png(self, fig, name: str):
        path = self.folder() / name
        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)
        self.written.append(path)
        return path

    def say(self, text: str = ""):
        if not self.quiet:
            print(text)


def make_context(name, out=None, fmu=None, workers=None, scheduler=None, quiet=False, **options) -> Context:
    """The study's context; creates nothing (the folder is made once every check passed)."""
    folder = pathlib.Path(out) if out is not None else REPOSITORY / "target" / "study" / name
    path = resolve_fmu(fmu)
    return Context(name, folder, path, workers, scheduler, quiet, options, info=ModelInfo(path))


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
    """The rules a study compares: --rules (checked against the FMU's items), else `default`."""
    value = ctx.option("rules", default)
    return value.split(",") if isinstance(value, str) else list(value)


def target_variants(ctx, rule_list):
    """(rule, target model or None): rules 3 and 4 once per target model (--target-models,
    default both) where the FMU has the parameter target_model."""
    models = list(ctx.option("target_models", ["stick", "with_cap"])) if ctx.info.has("target_model") else [None]
    out = []
    for rule in rule_list:
        out += [(rule, m) for m in models] if rule in ("target_R_et", "rigid_body_per_impact") else [(rule, None)]
    return out


def variant_label(rule, model):
    return rule if not model else f"{rule} ({model})"


#: Line styles that keep coinciding curves visible: dashes and markers differ per curve.
LINE_STYLES = [dict(ls="-", lw=2.6, alpha=0.55), dict(ls="--", lw=1.6, marker="o", ms=3, markevery=6),
               dict(ls="-.", lw=1.4, marker="s", ms=3, markevery=(3, 6)), dict(ls=":", lw=1.8, marker="^", ms=3, markevery=(1, 6)),
               dict(ls=(0, (5, 2, 1, 2)), lw=1.2, marker="x", ms=4, markevery=(4, 6)),
               dict(ls=(0, (1, 1)), lw=1.2, marker="d", ms=3, markevery=(2, 6))]


def rebound_word(r_et):
    if not math.isfinite(r_et):
        return "refused"
    if r_et < BACKWARD:
        return "rebounds toward the incident side"
    if r_et <= -BACKWARD:
        return "takes off along the normal"
    return "keeps moving forward"


__all__ = ["Context", "make_context", "plt", "np", "pd", "FIG6_RESTITUTION", "RULES", "BACKWARD", "PAPER_SPEED", "separation",
           "common_case", "rebound_word", "rules", "default_restitution", "target_variants", "variant_label", "LINE_STYLES"]
