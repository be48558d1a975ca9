"""Many impacts with parameters and incidence drawn from distributions (seeded): the share
of backward rebounds and histograms of R_et and alpha_2 per rule."""

from ._common import BACKWARD, np, pd, plt, rules

#: Distribution per drawn quantity: "uniform:LO:HI", "normal:MEAN:SD", "loguniform:LO:HI" or a number.
DEFAULT_DISTRIBUTIONS = {"R_en": "uniform:0.02:0.6", "alpha_deg": "uniform:1:89", "phi_deg": "uniform:20:40",
                         "k_ratio": "loguniform:0.1:1.5", "zeta_t": "uniform:0.05:0.5", "v_i": "uniform:2:20"}
LIMITS = {"R_en": (1e-6, 1.0), "alpha_deg": (0.0, 89.999), "phi_deg": (0.0, 90.0), "k_ratio": (1e-6, np.inf),
          "zeta_t": (0.0, 0.999), "v_i": (1e-6, np.inf)}


def draw(spec, n, rng):
    """Draws n values from a spec string (see DEFAULT_DISTRIBUTIONS)."""
    spec = str(spec)
    kind, *args = spec.split(":")
    try:
        if not args:
            return np.full(n, float(kind))
        a, b = (float(x) for x in args)
    except ValueError as exc:
        raise ValueError(f"distribution {spec!r}: expected uniform:LO:HI, normal:MEAN:SD, loguniform:LO:HI or a number") from exc
    if kind == "uniform":
        return rng.uniform(a, b, n)
    if kind == "normal":
        return rng.normal(a, b, n)
    if kind == "loguniform":
        return np.exp(rng.uniform(np.log(a), np.log(b), n))
    raise ValueError(f"distribution {spec!r}: unknown kind {kind!r}")


def cases(ctx):
    n = int(ctx.option("cases", 20000))
    rng = np.random.default_rng(int(ctx.option("seed", 1)))
    given = ctx.option("distributions", {}) or {}
    drawn = {}
    for key, default in DEFAULT_DISTRIBUTIONS.items():
        lo, hi = LIMITS[key]
        drawn[key] = np.clip(draw(given.get(key) or default, n, rng), lo, hi)
    frames = []
    for rule in rules(ctx):
        frames.append(pd.DataFrame({"tangential_damping": rule, "R_en": drawn["R_en"], "k_n": 1e6, "k_t": 1e6 * drawn["k_ratio"],
                                    "zeta_t": drawn["zeta_t"], "R_et_target": float(ctx.option("target", 0.0)),
                                    "phi": np.radians(drawn["phi_deg"]), "v_i": drawn["v_i"], "alpha_1_deg": drawn["alpha_deg"],
                                    "separation": ctx.option("separation", "overlap"),
                                    "normal_damping": ctx.option("normal_damping", "restitution")}))
    return pd.concat(frames, ignore_index=True)


def run(ctx):
    table = cases(ctx)
    r = ctx.batch(table)
    out = pd.DataFrame({"rule": table.tangential_damping, "case": np.tile(np.arange(len(table) // max(1, table.tangential_damping.nunique())),
                                                                           table.tangential_damping.nunique()),
                        "R_en_set": table.R_en, "k_ratio": table.k_t / table.k_n, "zeta_t": table.zeta_t, "phi_deg": np.degrees(table.phi),
                        "v_i": table.v_i, "alpha_1_deg": table.alpha_1_deg, "R_en": r.R_en, "R_et": r.R_et,
                        "alpha_2_deg": np.degrees(r.alpha_2), "zeta_t_used": r.zeta_t_used, "phase": r.phase, "error": r.error})
    ctx.csv(out, "monte_carlo.csv")
    summary = []
    for rule, g in out.groupby("rule", sort=False):
        ok = g[g.error == ""]
        summary.append({"rule": rule, "cases": len(g), "refused": len(g) - len(ok),
                        "backward_share": float((ok.R_et < BACKWARD).mean()) if len(ok) else np.nan,
                        "R_et_median": float(ok.R_et.median()), "alpha_2_deg_median": float(ok.alpha_2_deg.median())})
    summary = pd.DataFrame(summary)
    ctx.csv(summary, "monte_carlo_summary.csv")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for rule, g in out[out.error == ""].groupby("rule", sort=False):
        axes[0].hist(g.R_et, bins=80, histtype="step", label=rule)
        axes[1].hist(g.alpha_2_deg, bins=80, histtype="step", label=rule)
    axes[0].axvline(0, color="k", lw=0.6)
    axes[0].set_xlabel("R_et (< 0: backward)"), axes[1].set_xlabel("alpha_2 (deg; < 0: backward)")
    for ax in axes:
        ax.set_ylabel("impacts"), ax.legend(fontsize=7)
    fig.suptitle(f"Monte Carlo: {len(out)} impacts, seed {ctx.option('seed', 1)}")
    ctx.png(fig, "monte_carlo_histograms.png")
    for row in summary.itertuples():
        ctx.say(f"  {row.rule}: {100 * row.backward_share:.2f} % backward of {row.cases - row.refused}"
                f" ({row.refused} refused), median R_et {row.R_et_median:+.4f}")
    return {"table": out, "summary": summary}
