"""The paper's Figs. 4-7: the path of the mass during contact and v1(t), v3(t), for the
cases of MODEL.md section 7 (10 m/s at 30 deg, phi = 90 deg, m = 1 kg, k_n = 1e6 N/m)."""

from ..reference import restitution_from_normal_damping_ratio
from ..trajectory import trajectory
from ._common import LINE_STYLES, PAPER_SPEED, make_context, np, pd, plt, rebound_word  # noqa: F401

OPTIONS = ["separation"]

#: (case name, zeta_n, zeta_t, k_t/k_n): Figs. 4-5, 6, 7 and the DEM default.
CASES = [
    ("fig5_zn0.70_zt0.15", 0.70, 0.15, 1.0),
    ("fig6_zn0.75_zt0.15", 0.75, 0.15, 1.0),
    ("fig7_zn0.36_zt0.36_k0.1", 0.36, 0.36, 0.1),
    ("dem_default_zn0.75_zt0.75", 0.75, 0.75, 1.0),
]


def case_values(ctx, zeta_n, zeta_t, k_ratio):
    return {"R_en": float(restitution_from_normal_damping_ratio(zeta_n)), "zeta_t": zeta_t, "k_n": 1e6, "k_t": 1e6 * k_ratio,
            "v_i": PAPER_SPEED, "alpha_1_deg": 30.0, "separation": ctx.option("separation", "overlap"),
            # zeta_n as in the paper's figures, under either end of contact (eta_n by eq. 1).
            "normal_damping": "eq1"}


def check(ctx):
    return [case_values(ctx, zn, zt, k) for _, zn, zt, k in CASES[:1]]


def contact_history(ctx, values, contact_time, samples=400):
    """One impact sampled from touch-down to the first sample after take-off."""
    return trajectory(values, stop_time=3 * contact_time, dt=contact_time / samples, fmu=ctx.fmu, until=lambda row: not row["contact"],
                      outputs=["x1", "x3", "v1", "v3", "contact", "R_en_last", "R_et_last", "alpha_2_last"])


def run(ctx):
    frames, last = [], {}
    values = [case_values(ctx, zn, zt, k) for _, zn, zt, k in CASES]
    takeoff = ctx.batch(values, local=True)  # the contact times set the sampling
    for (name, zn, zt, k), v, t_c in zip(CASES, values, takeoff.t_c_last):
        h = contact_history(ctx, v, t_c)
        frames.append(pd.DataFrame({"case": name, "t": h.time, "x1": h.x1, "x3": h.x3, "v1": h.v1, "v3": h.v3, "v_i": PAPER_SPEED,
                                    "alpha_1_deg": 30.0, "zeta_n": zn, "zeta_t": zt, "k_ratio": k}))
        last[name] = h.iloc[-1]
    table = pd.concat(frames, ignore_index=True)
    ctx.csv(table, "figures.csv")

    fig, ax = plt.subplots(figsize=(7, 4))
    for k, (name, group) in enumerate(table.groupby("case", sort=False)):
        # Figs. 6 and the DEM default share k_t and zeta_n: their paths nearly coincide.
        ax.plot(group.x1 * 1e3, group.x3 * 1e3, label=name, **{**LINE_STYLES[k], "markevery": 40})
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_xlabel("x1 (mm)")
    ax.set_ylabel("x3 (mm)")
    ax.set_title("Fig. 4: path of the mass during contact (10 m/s at 30 deg)")
    ax.legend(fontsize=8)
    ctx.png(fig, "fig4_path.png")
    for number, (name, zn, zt, k) in zip((5, 6, 7, "dem"), CASES):
        group = table[table.case == name]
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(group.t * 1e3, group.v1, label="v1 (tangential)", **{**LINE_STYLES[0], "markevery": 40})
        ax.plot(group.t * 1e3, group.v3, label="v3 (normal)", **{**LINE_STYLES[1], "markevery": 40})
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xlabel("t (ms)")
        ax.set_ylabel("velocity (m/s)")
        r = last[name]
        ax.set_title(f"Fig. {number}: zeta_n = {zn}, zeta_t = {zt}, k_t/k_n = {k}: R_et = {r.R_et_last:+.6f}")
        ax.legend(fontsize=8)
        ctx.png(fig, f"fig{number}_velocities.png")
    summary = []
    for name, *_ in CASES:
        r = last[name]
        summary.append((name, r.R_en_last, r.R_et_last, np.degrees(r.alpha_2_last)))
        ctx.say(f"  {name}: R_en = {r.R_en_last:.6f}, R_et = {r.R_et_last:+.6f}, alpha_2 = {np.degrees(r.alpha_2_last):+.2f} deg:"
                f" {rebound_word(r.R_et_last)}")
    return {"table": table, "summary": pd.DataFrame(summary, columns=["case", "R_en_last", "R_et_last", "alpha_2_last_deg"])}
