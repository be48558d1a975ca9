"""The default impact study through fmpy: the paper's Fig. 6 impact, the common DEM
default (zeta_t = zeta_n, k_t = k_n) that always rebounds toward the incident side, and
the way out (zeta_t solved from eq. 19 for a forward R_et). Prints the take-off summary of each and
writes a plot of the velocities during contact to target/study/default_impact.png.

Run: .venv/bin/python fmpy_tests/default_impact.py  (after building the FMU)
"""

import math
import sys

from fmpy import simulate_fmu

from pmi import FMU, ROOT

OUTPUTS = ["x1", "x3", "v1", "v3", "F_n", "F_t", "n_impacts", "R_en_last", "R_et_last", "alpha_1_last", "alpha_2_last", "t_c_last",
           "zeta_n", "zeta_t_used", "t_c", "w", "R_et_stick", "region"]

CASES = [
    ("paper Fig. 6 (zeta_t = 0.15)", {}),
    ("DEM default: zeta_t = zeta_n, k_t = k_n", {"tangential_damping": 2}),
    ("way out: zeta_t solved from eq. (19) for R_et = +0.05", {"tangential_damping": 3, "R_et_target": 0.05}),
]


def run(start_values, step=1e-5):
    return simulate_fmu(str(FMU), fmi_type="CoSimulation", start_values=start_values, output=OUTPUTS, step_size=step, output_interval=step,
                        stop_time=0.01)


def summary(name, r):
    last = r[-1]
    zn, zt, w = last["zeta_n"], last["zeta_t_used"], last["w"]
    print(f"{name}")
    print(f"  zeta_n = {zn:.6f}, zeta_t = {zt:.6f}, w = {w:.4f} (region {last['region']}), t_c = {last['t_c'] * 1e3:.4f} ms")
    print(f"  take-off: v = ({last['v1']:.6f}, {last['v3']:.6f}) m/s after {last['t_c_last'] * 1e3:.4f} ms of contact, impacts {last['n_impacts']}")
    print(f"  R_en = {last['R_en_last']:.6f}, R_et = {last['R_et_last']:+.6f} (eq. 19: {last['R_et_stick']:+.6f}), "
          f"alpha_1 = {math.degrees(last['alpha_1_last']):.2f} deg, alpha_2 = {math.degrees(last['alpha_2_last']):+.2f} deg")
    if last["R_et_last"] < -1e-9:
        verdict = "rebounds toward the incident side"
    elif last["R_et_last"] <= 1e-9:
        verdict = "takes off along the normal"
    else:
        verdict = "keeps moving forward (no backward rebound)"
    print(f"  -> {verdict}")


def main():
    if not FMU.exists():
        sys.exit(f"{FMU} is missing: build it with `cargo build --release && target/release/package_fmu`")
    results = []
    for name, start in CASES:
        r = run(start)
        summary(name, r)
        results.append((name, r))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 4.5))
        for name, r in results:
            ax.plot(r["time"] * 1e3, r["v1"], label=f"v1, {name}")
        ax.plot(results[0][1]["time"] * 1e3, results[0][1]["v3"], "k--", label="v3 (all cases)")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("velocity (m/s)")
        ax.set_title("Velocities during the impact (10 m/s at 30 deg)")
        ax.legend(fontsize=8)
        out = ROOT / "target" / "study" / "default_impact.png"
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=120, bbox_inches="tight")
        print(f"plot: {out}")
    except ImportError:
        print("matplotlib missing: no plot")


if __name__ == "__main__":
    main()
