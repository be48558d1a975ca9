"""Yade's ViscElMat beside the FMU: `python -m point_mass_impact.peers.yade [--out VALIDATION.md]`.

Needs Yade (Debian: `apt-get install yade`); a separate command, not part of CI. For
each case and each step dt = t_c/N, Yade's take-off ratios beside the FMU with
separation = force and normal_damping = eq1 (eta_n from eq. 1, as Yade derives it from
en), exact and central-difference at the same dt. t_c = pi/omega_dn.
"""

import argparse
import json
import math
import pathlib
import platform
import subprocess
import sys
import tempfile

import pandas as pd

from .. import run_impacts
from ..reference import restitution_from_normal_damping_ratio

SCRIPT = pathlib.Path(__file__).with_name("yade_script.py")

#: (name, zeta_n, zeta_t, k_t/k_n, phi in deg, alpha_1 in deg)
CASES = [("Fig. 6 constants, no sliding", 0.75, 0.15, 1.0, 90.0, 30.0),
         ("Fig. 7 constants, no sliding", 0.36, 0.36, 0.1, 90.0, 30.0),
         ("sliding, phi = 20 deg at 60 deg", 0.5, 0.2, 1.0, 20.0, 60.0)]
DIVISIONS = [50, 100, 200, 500, 1000]


def escape(text) -> str:
    """A markdown table cell: a `|` in it (as in |Yade - exact|) would end the cell."""
    return str(text).replace("|", "\\|")


def header(columns) -> str:
    """The table's header row and its rule, every cell escaped."""
    return "| " + " | ".join(escape(c) for c in columns) + " |\n" + "|" + "---|" * len(columns)


def markdown(table):
    cell = lambda v: f"{v:.6f}" if isinstance(v, float) else escape(v)
    lines = [header(list(table.columns))]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join(lines)


def yade_version():
    out = subprocess.run(["yade", "--version"], capture_output=True, text=True)
    return (out.stdout + out.stderr).strip().splitlines()[-1] if out.returncode == 0 else "unknown"


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m point_mass_impact.peers.yade")
    p.add_argument("--out", help="write the table as markdown into this file (e.g. VALIDATION.md)")
    p.add_argument("--fmu")
    args = p.parse_args(argv)
    m, kn, speed = 1.0, 1e6, 10.0
    rows, yade_cases, fmu_cases = [], [], []
    for name, zn, zt, kr, phi_deg, alpha_deg in CASES:
        wdn = math.sqrt(kn / m) * math.sqrt(1 - zn * zn)
        t_c = math.pi / wdn
        a = math.radians(alpha_deg)
        for n in DIVISIONS:
            dt = t_c / n
            yade_cases.append({"m": m, "k_n": kn, "k_t": kr * kn, "eta_n": zn * 2 * math.sqrt(m * kn), "eta_t": zt * 2 * math.sqrt(m * kr * kn),
                               "phi": math.radians(phi_deg), "v1": speed * math.sin(a), "v3": -speed * math.cos(a), "dt": dt})
            base = {"m": m, "k_n": kn, "k_t": kr * kn, "R_en": float(restitution_from_normal_damping_ratio(zn)), "zeta_t": zt,
                    "phi": math.radians(phi_deg), "separation": "force", "normal_damping": "eq1", "v_i": speed, "alpha_1_deg": alpha_deg}
            fmu_cases += [dict(base, integrator="exact"), dict(base, integrator="central_difference", dt_explicit=dt)]
            rows.append({"case": name, "dt": f"t_c/{n}"})
    with tempfile.TemporaryDirectory() as tmp:
        cases_file, out_file = pathlib.Path(tmp) / "cases.json", pathlib.Path(tmp) / "out.json"
        cases_file.write_text(json.dumps(yade_cases))
        run = subprocess.run(["yade", "-n", "-x", str(SCRIPT), str(cases_file), str(out_file)], capture_output=True, text=True, cwd=tmp)
        if run.returncode != 0 or not out_file.exists():
            sys.exit(f"yade failed:\n{run.stdout}\n{run.stderr}")
        yade = json.loads(out_file.read_text())
    fmu = run_impacts(fmu_cases, fmu=args.fmu, workers=1, progress=False)
    for k, row in enumerate(rows):
        exact, explicit = fmu.iloc[2 * k], fmu.iloc[2 * k + 1]
        row.update({"Yade R_en": yade[k]["R_en"], "Yade R_et": yade[k]["R_et"], "FMU central-difference R_en": explicit.R_en,
                    "FMU central-difference R_et": explicit.R_et, "FMU exact R_en": exact.R_en, "FMU exact R_et": exact.R_et,
                    "|Yade - exact| R_et": abs(yade[k]["R_et"] - exact.R_et)})
    table = pd.DataFrame(rows)
    text = markdown(table)
    print(text)
    if args.out:
        pathlib.Path(args.out).write_text(report(table, text))


def report(table, text):
    """VALIDATION.md: what was run, the table, and what it shows (figures from this run)."""
    finest = table[table.dt == f"t_c/{DIVISIONS[-1]}"].set_index("case")
    coarse = table[table.dt == f"t_c/{DIVISIONS[0]}"].set_index("case")
    stick = [c for c in finest.index if "no sliding" in c]
    slide = [c for c in finest.index if c.startswith("sliding")][0]
    en = lambda t, c: abs(t.loc[c, "Yade R_en"] - t.loc[c, "FMU exact R_en"])
    et = lambda t, c: abs(t.loc[c, "Yade R_et"] - t.loc[c, "FMU exact R_et"])
    return f"""# Validation against a DEM code: Yade's ViscElMat

Command (a separate one, not in CI; needs `apt-get install yade`):
`.venv/bin/python -m point_mass_impact.peers.yade --out VALIDATION.md` (this file is its output).
Yade: {yade_version()}; {platform.machine()}, Python {platform.python_version()} for the FMU side.

Set-up: a sphere with its rotations blocked (a point mass, m = 1 kg) hits a wall at 10 m/s
with Yade's `ViscElMat` / `Law2_ScGeom_ViscElPhys_Basic`, k_n = 1e6 N/m, the constants given
directly (k_n, k_s, c_n, c_s, each material twice the contact's value since Yade combines
the two in series), no gravity, dt = t_c/N with t_c = pi/omega_dn. The FMU runs the same
impact with `separation = force` and `normal_damping = eq1`, exactly and with its
central-difference integrator at the same dt.

What Yade's law does (read from its source, `computeForceTorqueViscEl`): the normal force
`k_n pen + c_n v_n` is set to 0 when it would pull, while the overlap lasts (the contact
ends at zero force and re-engages if the force turns compressive: the FMU's `force` rule);
`c_n` comes from `en` by eq. (1) when the material is given (tc, en, et) (the FMU's `eq1`);
the elastic shear force is incremental and capped at `tan(phi)` times the *total* normal
force (spring and dashpot), and the shear dashpot is added on top while the elastic part
is under the cap.

{text}

What it shows:

- Without sliding (phi = 90 deg) Yade converges to the FMU's exact take-off: at t_c/{DIVISIONS[0]}
  its R_en is off by {max(en(coarse, c) for c in stick):.4f} and at t_c/{DIVISIONS[-1]} by {max(en(finest, c) for c in stick):.4f} (first order: Yade
  decides contact at step ends and its velocities are leapfrog half-step values); R_et is
  within {max(et(finest, c) for c in stick):.4f} at t_c/{DIVISIONS[-1]}. The FMU's central-difference mode converges to the same
  exact values, as a DEM code should.
- With sliding the models differ by design. Case "{slide}": Yade's R_et
  stays at {finest.loc[slide, "Yade R_et"]:.4f} while the FMU's is {finest.loc[slide, "FMU exact R_et"]:.4f} (its
  full-sliding law under `force`, see the README). Yade's cap uses the total normal force,
  which at touch-down already holds the dashpot's `c_n v_n`: the spring sticks at first and
  the shear dashpot takes more tangential momentum. The FMU caps with the normal *spring*
  force, as the paper's condition (A) says, so it slips from the first instant. A DEM user
  comparing sliding impacts with such a code must expect this difference; without sliding
  the two agree.
"""


if __name__ == "__main__":
    main()
