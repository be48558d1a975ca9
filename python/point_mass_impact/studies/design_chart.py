"""The design chart: for a given R_en, where in (k_t/k_n, zeta_t) a sticking impact takes
off forward (R_et >= 0), with contours of R_et, the R_et = 0 boundary refined by bisection
through the FMU, and the common DEM choices marked."""

from ._common import BACKWARD, PAPER_SPEED, default_restitution, np, pd, plt, rebound_word, separation

OPTIONS = ["R_en", "separation", "normal_damping", "resolution"]


def check(ctx):
    return stick_cases(ctx, default_restitution(ctx), [1.0], [0.1]).to_dict("records")


def stick_cases(ctx, r_en, k_ratio, zeta_t):
    return pd.DataFrame({"R_en": r_en, "k_n": 1e6, "k_t": 1e6 * np.asarray(k_ratio, float), "zeta_t": np.asarray(zeta_t, float),
                         "phi": np.pi / 2, "v_i": PAPER_SPEED, "alpha_1_deg": 30.0, "separation": separation(ctx),
                         "normal_damping": ctx.option("normal_damping", "restitution")})


def boundary(ctx, r_en, k_axis, z_axis, ret, iterations=40):
    """Every sign change of R_et along zeta_t, refined by bisection on simulated impacts."""
    lo_k, lo_z, hi_z, lo_sign = [], [], [], []
    for i, k in enumerate(k_axis):
        col = ret[i]
        for j in range(len(z_axis) - 1):
            if np.sign(col[j]) != np.sign(col[j + 1]) and np.isfinite(col[j]) and np.isfinite(col[j + 1]):
                lo_k.append(k), lo_z.append(z_axis[j]), hi_z.append(z_axis[j + 1]), lo_sign.append(np.sign(col[j]))
    lo, hi, sign = np.array(lo_z, float), np.array(hi_z, float), np.array(lo_sign)
    k = np.array(lo_k, float)
    for _ in range(iterations):
        if not len(k):
            break
        mid = 0.5 * (lo + hi)
        r = ctx.batch(stick_cases(ctx, r_en, k, mid), local=True).R_et_last.to_numpy()
        same = np.sign(r) == sign
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    return pd.DataFrame({"R_en": r_en, "k_ratio": k, "zeta_t": 0.5 * (lo + hi)})


def run(ctx):
    r_en = default_restitution(ctx)
    n = int(ctx.option("resolution", 80))
    k_axis = np.geomspace(0.02, 4.0, n)
    z_axis = np.linspace(0.0, 0.98, n)
    kk, zz = np.meshgrid(k_axis, z_axis, indexing="ij")
    r = ctx.batch(stick_cases(ctx, r_en, kk.ravel(), zz.ravel()), outputs=["zeta_n"])
    table = pd.DataFrame({"R_en": r_en, "k_ratio": kk.ravel(), "zeta_t": zz.ravel(), "v_i": PAPER_SPEED, "alpha_1_deg": 30.0,
                          "R_et_last": r.R_et_last})
    ctx.csv(table, "design_chart.csv")
    ret = table.R_et_last.to_numpy().reshape(n, n)
    edge = boundary(ctx, r_en, k_axis, z_axis, ret)
    ctx.csv(edge, "design_chart_boundary.csv")
    zeta_n = float(r.zeta_n.iloc[0])
    marks = [("k_t = k_n, zeta_t = zeta_n", 1.0, zeta_n), ("k_t/k_n = 2/7, zeta_t = zeta_n", 2 / 7, zeta_n)]
    marked = ctx.batch(stick_cases(ctx, r_en, [m[1] for m in marks], [m[2] for m in marks]), local=True)
    fig, ax = plt.subplots(figsize=(8, 6))
    limit = np.nanmax(np.abs(ret))
    mesh = ax.pcolormesh(k_axis, z_axis, ret.T, cmap="RdBu", vmin=-limit, vmax=limit, shading="nearest")
    fig.colorbar(mesh, ax=ax, label="R_et (dimensionless; sticking impact, simulated)")
    lines = ax.contour(k_axis, z_axis, ret.T, levels=np.linspace(-limit, limit, 11), colors="k", linewidths=0.4)
    ax.clabel(lines, fontsize=6, fmt="%.2f")
    ax.contourf(k_axis, z_axis, ret.T, levels=[-np.inf, BACKWARD], colors="none", hatches=["//"])
    ax.plot(edge.k_ratio, edge.zeta_t, ".", color="gold", ms=3, label="R_et = 0 (bisection through the FMU)")
    for k in (1.0, 2 / 7):
        ax.axvline(k, color="grey", lw=0.8, ls=":")
    ax.axhline(zeta_n, color="grey", lw=0.8, ls="--", label=f"zeta_t = zeta_n = {zeta_n:.4f}")
    for (label, k, z), value, marker in zip(marks, marked.R_et_last, ("*", "P")):
        ax.plot(k, z, marker, color="k", ms=11, ls="none", label=f"{label}: R_et = {value:+.4f}, {rebound_word(value)}")
    ax.set_xscale("log")
    ax.set_xlabel("k_t / k_n (dimensionless)")
    ax.set_ylabel("zeta_t (dimensionless)")
    ax.set_title(f"Design chart for R_en = {r_en:.4g}, v_i = {PAPER_SPEED:g} m/s at 30 deg ({ctx.option('separation', 'overlap')}): "
                 "hatched = rebounds backward", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1)
    ctx.png(fig, "design_chart.png")
    ctx.say(f"  zeta_n = {zeta_n:.6f}; forward (R_et >= 0) in {100 * (table.R_et_last >= 0).mean():.1f} % of the chart;"
            f" {len(edge)} boundary points")
    for (label, k, z), value in zip(marks, marked.R_et_last):
        ctx.say(f"  {label}: R_et = {value:+.6f}, {rebound_word(value)}")
    return {"table": table, "boundary": edge, "zeta_n": zeta_n, "marks": marked}
