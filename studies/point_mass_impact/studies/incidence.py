"""R_et and alpha_2 against the incidence angle, per tangential-damping rule, beside the
rigid-body law of eq. (7): the point-mass form of the Chung and Ooi oblique-impact test."""

from ..reference import rigid_body_tangential_ratio
from ._common import BACKWARD, PAPER_SPEED, common_case, default_restitution, np, pd, plt, rules


#: k_t/k_n of the sweep unless --k-ratio says otherwise: Fig. 7's ratio. With k_t = k_n and
#: a finite friction angle every rule rebounds backward at steep incidence (the cap
#: collapses with e_n at the end of contact); see the README.
DEFAULT_K_RATIO = 0.1


def run(ctx):
    ctx.options.setdefault("k_ratio", None)
    if ctx.options["k_ratio"] is None:
        ctx.options["k_ratio"] = DEFAULT_K_RATIO
    r_en = default_restitution(ctx)
    phi = np.radians(ctx.option("phi_deg", 30.0))
    angles = np.arange(1.0, 90.0, float(ctx.option("step_deg", 1.0)))
    rows = []
    for rule in rules(ctx):
        for a in angles:
            rows.append(common_case(ctx, R_en=r_en, phi=phi, tangential_damping=rule, zeta_t=ctx.option("zeta_t", 0.15),
                                    R_et_target=ctx.option("target", 0.0), v_i=PAPER_SPEED, alpha_1_deg=a))
    cases = pd.DataFrame(rows)
    r = ctx.batch(cases)
    table = pd.DataFrame({"rule": cases.tangential_damping, "alpha_1_deg": cases.alpha_1_deg, "R_en": r.R_en, "R_et": r.R_et,
                          "alpha_2_deg": np.degrees(r.alpha_2),
                          "R_et_rigid_body": rigid_body_tangential_ratio(np.tan(phi), r_en, np.radians(cases.alpha_1_deg))})
    ctx.csv(table, "incidence.csv")
    for column, label, name in (("R_et", "R_et", "incidence_R_et.png"), ("alpha_2_deg", "alpha_2 (deg)", "incidence_alpha_2.png")):
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        for rule, group in table.groupby("rule", sort=False):
            ax.plot(group.alpha_1_deg, group[column], label=rule)
        if column == "R_et":
            g = table[table.rule == table.rule.iloc[0]]
            ax.plot(g.alpha_1_deg, g.R_et_rigid_body, "k--", label="rigid body, eq. (7) clamped at 0")
        else:
            ax.plot(angles, angles, "k:", lw=0.8, label="alpha_2 = alpha_1")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xlabel("alpha_1 (deg from the normal)")
        ax.set_ylabel(label)
        ax.set_title(f"R_en = {r_en:.4g}, k_t/k_n = {ctx.option('k_ratio', 1.0):g}, phi = {np.degrees(phi):g} deg"
                     f" ({ctx.option('separation', 'overlap')}); below 0: backward")
        ax.legend(fontsize=8)
        ctx.png(fig, name)
    for rule, group in table.groupby("rule", sort=False):
        back = group[group.R_et < BACKWARD]
        refused = r.error[group.index]
        text = (f"backward for alpha_1 in [{back.alpha_1_deg.min():g}, {back.alpha_1_deg.max():g}] deg ({len(back)} of {len(group)})"
                if len(back) else "never backward")
        if (refused != "").any():
            text += f"; {int((refused != '').sum())} refused: {refused[refused != ''].iloc[0]}"
        ctx.say(f"  {rule}: {text}")
    return {"table": table, "results": r}
