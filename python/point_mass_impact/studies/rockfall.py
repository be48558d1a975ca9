"""A block released above a slope, bouncing down it until it rests or passes a given
length, for several tangential-damping rules side by side."""

from ..trajectory import TrajectoryError, trajectory
from ..validate import InputError
from ._common import LINE_STYLES, np, pd, plt, rules, target_variants, variant_label

DEFAULT_RULES = ["given", "equal_to_normal", "rigid_body_per_impact"]
OPTIONS = ["R_en", "k_ratio", "phi_deg", "zeta_t", "target", "separation", "normal_damping", "rules", "target_unreachable",
           "target_models", "slope_deg", "height", "length", "stop_time"]
OUTPUTS = ["x1", "x3", "v1", "v3", "e_n", "e_t", "contact", "n_impacts", "E_dissipated", "phase", "zeta_t_impact"]


def settings(ctx):
    return {
        "mass": 10.0, "k_n": 1e6, "k_ratio": ctx.option("k_ratio", 0.1), "R_en": ctx.option("R_en", 0.3),
        "phi": np.radians(ctx.option("phi_deg", 35.0)), "slope": np.radians(ctx.option("slope_deg", 30.0)),
        "height": float(ctx.option("height", 5.0)), "length": float(ctx.option("length", 60.0)),
        "stop_time": float(ctx.option("stop_time", 30.0)), "dt": float(ctx.option("dt", 1e-3)),
    }


def case_values(ctx, rule, model, s):
    values = {"m": s["mass"], "k_n": s["k_n"], "k_t": s["k_n"] * s["k_ratio"], "R_en": s["R_en"], "phi": s["phi"], "g": 9.81,
              "theta": s["slope"], "tangential_damping": rule, "zeta_t": ctx.option("zeta_t", 0.15),
              "R_et_target": ctx.option("target", 0.0), "x1": 0.0, "x3": s["height"], "v1": 0.0, "v3": 0.0,
              "separation": ctx.option("separation", "overlap"), "normal_damping": ctx.option("normal_damping", "restitution")}
    if ctx.info.has("target_unreachable"):
        # Mid-run, a refusal would end the trajectory: the nearest reachable R_et instead.
        values["target_unreachable"] = ctx.option("target_unreachable", "nearest")
    if model is not None:
        values["target_model"] = model
    return values


def check(ctx):
    """One impact of the release: the block touching the slope at the speed of its fall."""
    s = settings(ctx)
    v = case_values(ctx, "given", None, s)
    fall = float(np.sqrt(2 * 9.81 * s["height"]))
    v.update(x3=0.0, v3=-fall * np.cos(s["slope"]), v1=fall * np.sin(s["slope"]), g=0.0)
    return [v]


def run_rule(ctx, rule, model, s):
    values = case_values(ctx, rule, model, s)
    still = {"since": None}

    def stop(row):
        if row["x1"] > s["length"]:
            return True
        resting = row["contact"] and np.hypot(row["v1"], row["v3"]) < 1e-3
        still["since"] = (still["since"] if still["since"] is not None else row["time"]) if resting else None
        return still["since"] is not None and row["time"] - still["since"] > 0.2

    try:
        h = trajectory(values, s["stop_time"], s["dt"], outputs=OUTPUTS, fmu=ctx.fmu, until=stop)
    except TrajectoryError as exc:
        # Before any file is written: a target refused mid-run (--target-unreachable refuse).
        raise InputError(f"{variant_label(rule, model)}: the FMU refused during the run: {exc}") from None
    m, g, th = s["mass"], 9.81, s["slope"]
    h["rule"] = rule
    h["target_model"] = model or ""
    h["label"] = variant_label(rule, model)
    h["E_kin"] = 0.5 * m * (h.v1**2 + h.v3**2)
    # Height above the release point's foot, in the horizontal frame (Z up, X downhill).
    h["X"] = h.x1 * np.cos(th) + h.x3 * np.sin(th)
    h["Z"] = -h.x1 * np.sin(th) + h.x3 * np.cos(th)
    h["E_pot"] = m * g * h.Z
    h["E_spring"] = h.e_n**2 / (2 * s["k_n"]) + h.e_t**2 / (2 * s["k_n"] * s["k_ratio"])
    return h


def bounce_heights(h):
    """The apex of x3 in each flight between impacts."""
    flight = h[~h.contact.astype(bool)]
    return flight.groupby("n_impacts").x3.max()


def run(ctx):
    s = settings(ctx)
    runs = [run_rule(ctx, rule, model, s) for rule, model in target_variants(ctx, rules(ctx, DEFAULT_RULES))]
    full = pd.concat(runs, ignore_index=True)
    full = full.rename(columns={"time": "t"})
    ctx.csv(full[["rule", "target_model", "t", "x1", "x3", "v1", "v3", "E_kin", "n_impacts"]], "rockfall.csv")
    fig, axes = plt.subplots(2, 1, figsize=(9, 7))
    for k, h in enumerate(runs):
        style = {**LINE_STYLES[k % len(LINE_STYLES)], "markevery": max(1, len(h) // 25)}
        axes[0].plot(h.x1, h.x3, label=h.label.iloc[0], **style)
        axes[1].plot(h.X, h.Z, label=h.label.iloc[0], **style)
    x = np.linspace(0, max(h.X.max() for h in runs), 2)
    axes[1].plot(x, -x * np.tan(s["slope"]), "k", lw=1.2, label="slope")
    axes[0].set_xlabel("x1 along the slope (m)"), axes[0].set_ylabel("x3 above the slope (m)")
    axes[1].set_xlabel("X horizontal (m)"), axes[1].set_ylabel("Z (m)"), axes[1].set_aspect("equal", adjustable="datalim")
    axes[0].set_title(f"Rockfall: slope {np.degrees(s['slope']):g} deg, R_en = {s['R_en']:g}, k_t/k_n = {s['k_ratio']:g}, "
                      f"phi = {np.degrees(s['phi']):g} deg")
    for ax in axes:
        ax.legend(fontsize=8)
    ctx.png(fig, "rockfall_trajectory.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for k, h in enumerate(runs):
        heights = bounce_heights(h)
        style = LINE_STYLES[k % len(LINE_STYLES)]
        axes[0].plot(heights.index, heights.values, label=h.label.iloc[0], **{**style, "marker": style.get("marker", "o"), "markevery": 1})
        axes[1].plot(h.time, h.E_kin, label=f"E_kin, {h.label.iloc[0]}", **{**style, "markevery": max(1, len(h) // 25)})
        axes[1].plot(h.time, h.E_dissipated, lw=0.8, ls="--", color=axes[1].lines[-1].get_color(), label=f"E_dissipated, {h.label.iloc[0]}")
    axes[0].set_xlabel("impacts so far (count)"), axes[0].set_ylabel("bounce apex x3 (m)"), axes[0].set_yscale("log")
    axes[1].set_xlabel("t (s)"), axes[1].set_ylabel("energy (J)")
    for ax in axes:
        ax.legend(fontsize=7)
    ctx.png(fig, "rockfall_energy.png")
    runout = []
    for h in runs:
        end = h.iloc[-1]
        if end.x1 > s["length"] and int(end.n_impacts) == 0 and not end.contact:
            state = "passed the length in flight, never touching the slope"
        elif end.x1 > s["length"]:
            state = "passed the length"
        elif end.contact and np.hypot(end.v1, end.v3) < 1e-3:
            state = "at rest" if int(end.n_impacts) else "at rest in its first contact"
        elif end.contact:
            # e.g. zeta_t = 0 from a rule's fallback: an undamped tangential spring never settles.
            state = f"in contact ({end.phase}), still moving with zeta_t = {end.zeta_t_impact:.4g}"
        else:
            state = "in flight"
        runout.append((h.rule.iloc[0], h.target_model.iloc[0], float(end.x1), int(end.n_impacts), float(end.time), state))
        ctx.say(f"  {h.label.iloc[0]}: run-out {end.x1:.3f} m along the slope after {int(end.n_impacts)} impacts, "
                f"t = {end.time:.3f} s ({state}); E_dissipated = {end.E_dissipated:.2f} J")
    runout = pd.DataFrame(runout, columns=["rule", "target_model", "runout_x1", "n_impacts", "t_end", "state"])
    for key in ("R_en", "k_ratio", "height", "length"):
        runout[key] = s[key]
    runout["phi_deg"], runout["slope_deg"] = np.degrees(s["phi"]), np.degrees(s["slope"])
    runout["zeta_t"], runout["R_et_target"] = ctx.option("zeta_t", 0.15), ctx.option("target", 0.0)
    ctx.csv(runout, "rockfall_runout.csv")
    return {"runs": runs, "runout": runout, "settings": s}
