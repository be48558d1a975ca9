"""Command line: python -m point_mass_impact.studies NAME [--out DIR] [--fmu PATH] [--workers N]
[--scheduler local|ADDRESS] [--quiet] [study options].

A bad option exits with status 2 and one line naming the option, the value and the
allowed range in the option's unit, before any file is written. Anything else that goes
wrong is a bug: its traceback is shown, with a line saying so (status 1)."""

import argparse
import math
import pathlib
import os
import sys
import traceback

from . import STUDIES, _check_out, prepare, run_study
from ._options import OPTIONS, flag
from .monte_carlo import DEFAULT_DISTRIBUTIONS
from ..validate import InputError

#: Monte Carlo distribution flags and the quantity each draws.
DISTRIBUTIONS = {"R-en-dist": "R_en", "alpha-deg-dist": "alpha_deg", "phi-deg-dist": "phi_deg", "k-ratio-dist": "k_ratio",
                 "zeta-t-dist": "zeta_t", "v-i-dist": "v_i"}
#: Options of the command itself (every study takes them).
GENERAL = ("name", "out", "fmu", "workers", "scheduler", "quiet")


class Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line, no usage block: a batch log shows what was wrong and nothing else.
        self.exit(2, f"{self.prog}: {message} (--help lists the options)\n")


def _workers(text):
    """--workers as a whole number; what is not one is refused with the range (prepare checks >= 1)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value.is_integer()):
        raise argparse.ArgumentTypeError(f"--workers {text} is not a whole number (allowed whole numbers >= 1, processes)")
    return int(value)


def parser():
    # allow_abbrev off: a mistyped option is refused, never read as another one.
    # The name the user typed: the console script or `python -m point_mass_impact.studies`.
    script = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    prog = script if script and not script.startswith("__main__") else "python -m point_mass_impact.studies"
    p = Parser(prog=prog, allow_abbrev=False,
               description="Impact studies with the PointMassImpact FMU (through fmpy). Every option is checked against "
                           "the FMU's ranges before anything runs; an option a study does not use is refused.")
    p.add_argument("name", choices=list(STUDIES) + ["all"], help="the study, or all of them")
    p.add_argument("--out", help="output folder (default target/study/NAME/; with all, one subfolder per study)")
    p.add_argument("--fmu", help="PointMassImpact.fmu, FMI 2.0 (default: $PMI_FMU, else the one inside the package, "
                                 "point_mass_impact/fmus/PointMassImpact.fmu)")
    p.add_argument("--workers", type=_workers, help="worker processes, >= 1 (default: the machine's cores)")
    p.add_argument("--scheduler", help="'local' (a local Dask cluster) or a Dask scheduler address (tcp://host:8786)")
    p.add_argument("--quiet", action="store_true", help="no summary, no progress bar")
    s = p.add_argument_group("study options (each study takes only those it uses; values in the unit named)")
    s.add_argument("--R-en", dest="R_en",
                   help="normal restitution in (0, 1] (incidence, design-chart, rockfall; default 0.028375, the paper's Fig. 6; "
                        "0.3 under --separation force and for rockfall)")
    s.add_argument("--k-ratio", dest="k_ratio",
                   help=f"k_t/k_n in {OPTIONS['k_ratio'].range_text(None)}, the FMU's range (incidence, rockfall; default 0.1)")
    s.add_argument("--phi-deg", dest="phi_deg", help="friction angle in deg, [0, 90] (incidence 30, rockfall 35)")
    s.add_argument("--zeta-t", dest="zeta_t", help="zeta_t of rule 'given', [0, 1) (incidence, rockfall; default 0.15)")
    s.add_argument("--target", help="R_et target of rule 'target_R_et', [-1, 1] (default 0)")
    s.add_argument("--target-unreachable", dest="target_unreachable",
                   help="rules target_R_et, rigid_body_per_impact where the target cannot be reached: refuse or nearest "
                        "(incidence, rockfall, monte-carlo; default: refuse for incidence, nearest otherwise)")
    s.add_argument("--target-models", dest="target_models",
                   help="target models of rules 3 and 4, comma-separated: stick (eq. 19), with_cap (the friction cap included); "
                        "default both, side by side")
    s.add_argument("--separation", help="end of contact: overlap (the paper's, default) or force")
    s.add_argument("--normal-damping", dest="normal_damping",
                   help="eta_n: restitution (R_en achieved under the separation in use, default) or eq1 (eq. (1), as DEM codes)")
    s.add_argument("--rules", help="comma-separated rules (incidence, rockfall, monte-carlo)")
    s.add_argument("--cases", help="monte-carlo: impacts per rule, >= 1 (default 20000)")
    s.add_argument("--seed", help="monte-carlo: random seed, >= 0 (default 1)")
    s.add_argument("--table", help="monte-carlo: per-case table as auto (CSV up to 400,000 rows, else .npz), csv, npz or none")
    for name, key in DISTRIBUTIONS.items():
        s.add_argument(f"--{name}", dest=f"dist_{key}",
                       help=f"monte-carlo distribution of {key}: uniform:LO:HI, normal:MEAN:SD (truncated to the range by "
                            f"resampling), loguniform:LO:HI or a number (default {DEFAULT_DISTRIBUTIONS[key]})")
    s.add_argument("--step-deg", dest="step_deg", help=f"incidence: alpha_1 step in deg, {OPTIONS['step_deg'].range_text(None)} (default 1: 1..89 deg)")
    s.add_argument("--slope-deg", dest="slope_deg", help="rockfall: slope in deg, (-90, 90) (default 30)")
    s.add_argument("--height", help="rockfall: release height above the slope in m, > 0 (default 5)")
    s.add_argument("--length", help="rockfall: slope length in m, > 0 (default 60)")
    s.add_argument("--stop-time", dest="stop_time", help="rockfall: longest simulated time in s, > 0 (default 30)")
    s.add_argument("--resolution", help="table1 heat map / design chart grid points per axis, >= 2 (default 99 / 80)")
    return p


def _label(key):
    return f"--{key}" if key in ("out", "workers", "scheduler") else flag(key)


def main(argv=None):
    args = parser().parse_args(argv)
    options = {k: v for k, v in vars(args).items() if k not in GENERAL}
    options["distributions"] = {k[5:]: options.pop(k) for k in list(options) if k.startswith("dist_") and options[k] is not None}
    for k in [k for k in options if k.startswith("dist_")]:
        del options[k]
    names = list(STUDIES) if args.name == "all" else [args.name]
    name = args.name  # until a study is checked: "all" names itself
    try:
        # --out itself (with all, the parent of the subfolders): empty or the root is refused.
        _check_out(args.out, "--out")
        if args.name == "all":
            given = [k for k, v in options.items() if v is not None and v != {}]
            common = [k for k in STUDIES["figures"].OPTIONS if all(k in STUDIES[n].OPTIONS for n in STUDIES)]
            extra = [k for k in given if k not in common]
            if extra:
                raise InputError(f"{', '.join(_label(k) for k in extra)}: not used by every study; with all, only "
                                 f"{', '.join(_label(k) for k in common)}")
        # Every study is checked before the first one runs: nothing is written for a bad option.
        for name in names:
            prepare(name, out=_out(args, name), fmu=args.fmu, workers=args.workers, scheduler=args.scheduler, quiet=True,
                    labels=_label, **options)
        for name in names:
            run_study(name, out=_out(args, name), fmu=args.fmu, workers=args.workers, scheduler=args.scheduler, quiet=args.quiet,
                      labels=_label, **options)
    except InputError as exc:
        print(f"{name}: {exc}", file=sys.stderr)
        sys.exit(2)
    except OSError as exc:
        # The environment, not the package: a folder that cannot be written, a scheduler
        # that cannot be reached.
        print(f"{name}: {type(exc).__name__}: {exc}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        sys.exit(130)
    except Exception:
        traceback.print_exc()
        print(f"{name}: this is a bug in point_mass_impact, not a problem with the input: please report it with the traceback above",
              file=sys.stderr)
        sys.exit(1)


def _out(args, name):
    if args.name != "all" or args.out is None or args.out.strip() == "":
        # An empty --out is refused as it is (never turned into "/NAME").
        return args.out
    return pathlib.Path(args.out) / name


if __name__ == "__main__":
    main()
