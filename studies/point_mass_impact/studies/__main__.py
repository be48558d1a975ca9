"""Command line: python -m point_mass_impact.studies NAME [--out DIR] [--fmu PATH] [--workers N]
[--scheduler local|ADDRESS] [--quiet] [study options]."""

import argparse
import sys

from . import STUDIES, run_study
from .monte_carlo import DEFAULT_DISTRIBUTIONS

#: Monte Carlo distribution flags and the quantity each draws.
DISTRIBUTIONS = {"R-en-dist": "R_en", "alpha-deg-dist": "alpha_deg", "phi-deg-dist": "phi_deg", "k-ratio-dist": "k_ratio",
                 "zeta-t-dist": "zeta_t", "v-i-dist": "v_i"}


def parser():
    p = argparse.ArgumentParser(prog="python -m point_mass_impact.studies",
                                description="Impact studies with the PointMassImpact FMU (through fmpy).")
    p.add_argument("name", choices=list(STUDIES) + ["all"], help="the study, or all of them")
    p.add_argument("--out", help="output folder (default target/study/NAME/; with all, one subfolder per study)")
    p.add_argument("--fmu", help="PointMassImpact.fmu (default: $PMI_FMU, else target/fmu/PointMassImpact.fmu)")
    p.add_argument("--workers", type=int, help="worker processes (default: the machine's cores)")
    p.add_argument("--scheduler", help="'local' (a local Dask cluster) or a Dask scheduler address (tcp://host:8786)")
    p.add_argument("--quiet", action="store_true", help="no summary, no progress bar")
    s = p.add_argument_group("study options (each study uses those that apply)")
    s.add_argument("--R-en", dest="R_en", type=float,
                   help="normal restitution (default 0.028375, the paper's Fig. 6, for incidence and design-chart; 0.3 under --separation force and for rockfall)")
    s.add_argument("--k-ratio", dest="k_ratio", type=float, help="k_t/k_n (default 0.1 for incidence and rockfall, 1 elsewhere)")
    s.add_argument("--phi-deg", dest="phi_deg", type=float, help="friction angle in deg (default 30; 35 for rockfall)")
    s.add_argument("--zeta-t", dest="zeta_t", type=float, help="zeta_t of rule 'given' (default 0.15)")
    s.add_argument("--target", type=float, help="R_et target of rule 'target_R_et' (default 0)")
    s.add_argument("--separation", choices=["overlap", "force"], help="end of contact (default overlap, the paper's)")
    s.add_argument("--normal-damping", dest="normal_damping", choices=["restitution", "eq1"],
                   help="eta_n: R_en achieved under the separation in use (default), or eq. (1) as DEM codes derive it")
    s.add_argument("--rules", help="comma-separated rules (incidence, rockfall, monte-carlo)")
    s.add_argument("--cases", type=int, help="monte-carlo: impacts per rule (default 20000)")
    s.add_argument("--seed", type=int, help="monte-carlo: random seed (default 1)")
    for flag, key in DISTRIBUTIONS.items():
        s.add_argument(f"--{flag}", dest=f"dist_{key}",
                       help=f"monte-carlo distribution of {key}: uniform:LO:HI, normal:MEAN:SD, loguniform:LO:HI or a number "
                            f"(default {DEFAULT_DISTRIBUTIONS[key]})")
    s.add_argument("--slope-deg", dest="slope_deg", type=float, help="rockfall: slope in deg (default 30)")
    s.add_argument("--height", type=float, help="rockfall: release height above the slope in m (default 5)")
    s.add_argument("--length", type=float, help="rockfall: slope length in m (default 60)")
    s.add_argument("--stop-time", dest="stop_time", type=float, help="rockfall: longest simulated time in s (default 30)")
    s.add_argument("--resolution", type=int, help="table1 heat map / design chart grid points per axis (default 99 / 80)")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    options = {k: v for k, v in vars(args).items() if k not in ("name", "out", "fmu", "workers", "scheduler", "quiet")}
    options["distributions"] = {k[5:]: options.pop(k) for k in list(options) if k.startswith("dist_") and options[k] is not None}
    for k in [k for k in options if k.startswith("dist_")]:
        del options[k]
    names = list(STUDIES) if args.name == "all" else [args.name]
    for name in names:
        out = args.out if args.name != "all" or args.out is None else f"{args.out}/{name}"
        try:
            run_study(name, out=out, fmu=args.fmu, workers=args.workers, scheduler=args.scheduler, quiet=args.quiet, **options)
        except (FileNotFoundError, ValueError) as exc:
            sys.exit(f"{name}: {exc}")


if __name__ == "__main__":
    main()
