"""R_et and alpha_2 against the incidence angle, per tangential-damping rule (the target
rules under both target models, side by side), beside the rigid-body law of eq. (7): the
point-mass form of the Chung and Ooi oblique-impact test."""

from ..reference import rigid_body_tangential_ratio
from ._common import (BACKWARD, LINE_STYLES, PAPER_SPEED, common_case, default_restitution, np, pd, plt, rules, target_variants,
                      variant_label)

#: k_t/k_n of the sweep unless --k-ratio says otherwise: Fig. 7's ratio. With k_t = k_n and
#: a finite friction angle every rule rebounds backward at steep incidence (the cap
#: collapses with e_n at the end of contact); see the README.
DEFAULT_K_RATIO = 0.1

OPTIONS = ["R_en", "k_ratio", "phi_deg", "zeta_t", "target", "separation", "normal_damping", "rules", "target_unreachable",
           "target_models", "step_deg"]


def case_rows(ctx):
    r_en = default_restitution(ctx)
    angles = np.arange(1.0, 90.0, float(ctx.option("step_deg", 1.0)))
    rows = []
    for rule, model in target_variants(ctx, rules(ctx)):
        extra = {}
        # Every row sets the same columns (a row without one would be an error row); for
        # rules 1 and 2 the target parameters have no effect and get the FMU's first item.
        if ctx.info.has("target_unreachable"):
            extra["target_unreachable"] = ctx.option("target_unreachable", "refuse")
        if ctx.info.has("target_model"):
            extra["target_model"] = model or "stick"
        for a in angles:
            rows.append(common_case(ctx, R_en=r_en, phi_deg=float(ctx.option("phi_deg", 30.0)), tangential_damping=rule,
                                    zeta_t=float(ctx.option("zeta_t", 0.15)), R_et_target=float(ctx.option("target", 0.0)),
                                    v_i=PAPER_SPEED, alpha_1_deg=a, **extra))
    return pd.DataFrame(rows), angles


def check(ctx):
    if ctx.options.get("k_ratio") is None:
        ctx.options["k_ratio"] = DEFAULT_K_RATIO
    cases, _ = case_rows(ctx)
    return cases.head(1).to_dict("records")


def run(ctx):
    r_en = default_restitution(ctx)
    phi_deg = float(ctx.option("phi_deg", 30.0))
    cases, angles = case_rows(ctx)
    r = ctx.batch(cases)
    targeted = cases.tangential_damping.isin(["target_R_et", "rigid_body_per_impact"])
    model = cases["target_model"].where(targeted, "") if "target_model" in cases else pd.Series([""] * len(cases))
    table = pd.DataFrame({"rule": cases.tangential_damping, "target_model": model.astype(str),
                          "v_i": cases.v_i, "zeta_t": cases.zeta_t, "R_et_target": cases.R_et_target, "k_ratio": cases.k_t / cases.k_n,
                          "phi_deg": cases.phi_deg, "alpha_1_deg": cases.alpha_1_deg,
                          "R_en_last": r.R_en_last, "R_et_last": r.R_et_last, "alpha_2_last_deg": r.alpha_2_last_deg,
                          "zeta_t_impact": r.zeta_t_impact, "target_status": r.target_status.astype(object).fillna(""),
                          "R_et_rigid_body": rigid_body_tangential_ratio(np.tan(np.radians(phi_deg)), r_en, np.radians(cases.alpha_1_deg)),
                          "error": r.error})
    ctx.csv(table, "incidence.csv")
    groups = list(table.groupby(["rule", "target_model"], sort=False))
    for column, label, name in (("R_et_last", "R_et (dimensionless)", "incidence_R_et.png"),
                                ("alpha_2_last_deg", "alpha_2 (deg from the normal)", "incidence_alpha_2.png")):
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        for k, ((rule, model), group) in enumerate(groups):
            ax.plot(group.alpha_1_deg, group[column], label=variant_label(rule, model), **LINE_STYLES[k % len(LINE_STYLES)])
        if column == "R_et_last":
            g = groups[0][1]
            ax.plot(g.alpha_1_deg, g.R_et_rigid_body, "k--", lw=0.9, label="rigid body, eq. (7) clamped at 0")
        else:
            ax.plot(angles, angles, "k:", lw=0.8, label="alpha_2 = alpha_1")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xlabel("alpha_1 (deg from the normal)")
        ax.set_ylabel(label)
        ax.set_title(f"v_i = {PAPER_SPEED:g} m/s, R_en = {r_en:.4g}, k_t/k_n = {ctx.option('k_ratio', 1.0):g}, phi = {phi_deg:g} deg, "
                     f"zeta_t = {ctx.option('zeta_t', 0.15):g}, target {ctx.option('target', 0.0):g}\n"
                     f"({ctx.option('separation', 'overlap')}); below 0: backward; missing points: refused", fontsize=9)
        ax.legend(fontsize=7)
        ctx.png(fig, name)
    for (rule, model), group in groups:
        ok = group[group.error.isna()]
        back = ok[ok.R_et_last < BACKWARD]
        text = (f"backward for alpha_1 in [{back.alpha_1_deg.min():g}, {back.alpha_1_deg.max():g}] deg ({len(back)} of {len(ok)} simulated)"
                if len(back) else f"never backward ({len(ok)} simulated)")
        clamped = group.target_status.isin(["nearest_below", "nearest_above"]).sum()
        if clamped:
            text += f"; {clamped} clamped to the nearest reachable R_et"
        refused = group.error.dropna()
        if len(refused):
            text += f"; {len(refused)} refused, e.g. at alpha_1 = {group.alpha_1_deg[refused.index[0]]:g} deg: {refused.iloc[0]}"
        ctx.say(f"  {variant_label(rule, model)}: {text}")
    return {"table": table, "results": r}
