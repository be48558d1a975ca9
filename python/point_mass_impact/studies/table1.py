"""Table 1 through the FMU: for k_t = k_n, every (zeta_n, zeta_t) of the paper's grid
simulated as one impact, beside the FMU's eq. (19) and eq. (22) and the region of eq. (21);
and a heat map of the simulated R_et over (zeta_n, zeta_t)."""

from ..reference import restitution_from_normal_damping_ratio
from ._common import PAPER_SPEED, np, pd, plt

#: The paper's grid: 0.01, 0.05, 0.10, ..., 0.95, 0.99.
GRID = [0.01] + [round(0.05 * i, 2) for i in range(1, 20)] + [0.99]
REGION_NAMES = {1: "(a)", 2: "(b)", 3: "(c)", 4: "(d)", 5: "w>=2"}

OPTIONS = ["separation", "resolution"]


def check(ctx):
    return cases(ctx, [0.5], [0.5])[0].to_dict("records")


def cases(ctx, zeta_n, zeta_t):
    """The grid's cells as FMU cases. R_en is set by eq. (15) and eta_n follows eq. (1)
    (normal_damping = eq1), so zeta_n is the grid's under either end of contact; under
    separation = force the contact then ends at zero force (and restitutes more)."""
    zn, zt = np.meshgrid(np.asarray(zeta_n, float), np.asarray(zeta_t, float), indexing="ij")
    return pd.DataFrame({"R_en": restitution_from_normal_damping_ratio(zn.ravel()), "zeta_t": zt.ravel(), "k_n": 1e6, "k_t": 1e6,
                         "phi": np.pi / 2, "v_i": PAPER_SPEED, "alpha_1_deg": 30.0, "separation": ctx.option("separation", "overlap"),
                         "normal_damping": "eq1"}), zn.ravel()


def simulate(ctx, zeta_n, zeta_t):
    table, zn = cases(ctx, zeta_n, zeta_t)
    r = ctx.batch(table, outputs=["zeta_n", "f_22", "region", "R_et_stick"])
    return pd.DataFrame({"zeta_n": zn, "zeta_t": table.zeta_t, "zeta_n_fmu": r.zeta_n, "f22": r.f_22, "region": r.region.astype(int),
                         "R_et_formula": r.R_et_stick, "R_et_simulated": r.R_et_last, "error": r.error})


def run(ctx):
    cells = simulate(ctx, GRID, GRID)
    cells = cells.assign(k_ratio=1.0, v_i=PAPER_SPEED, alpha_1_deg=30.0)
    ctx.csv(cells[["zeta_n", "zeta_t", "k_ratio", "v_i", "alpha_1_deg", "f22", "region", "R_et_formula", "R_et_simulated"]], "table1.csv")
    fine_axis = np.round(np.linspace(0.01, 0.99, int(ctx.option("resolution", 99))), 6)
    fine = simulate(ctx, fine_axis, fine_axis)
    n = len(fine_axis)
    ret = fine.R_et_simulated.to_numpy().reshape(n, n)
    region = fine.region.to_numpy().reshape(n, n)
    fig, ax = plt.subplots(figsize=(7.5, 6))
    limit = np.nanmax(np.abs(ret))
    mesh = ax.pcolormesh(fine_axis, fine_axis, ret.T, cmap="RdBu", vmin=-limit, vmax=limit, shading="nearest")
    fig.colorbar(mesh, ax=ax, label="R_et (dimensionless, simulated; < 0: rebound toward the incident side)")
    ax.contour(fine_axis, fine_axis, region.T, levels=[1.5, 2.5, 3.5, 4.5], colors="k", linewidths=0.8, linestyles="dashed")
    zero = ax.contour(fine_axis, fine_axis, ret.T, levels=[0.0], colors="gold", linewidths=1.8)
    ax.clabel(zero, fmt={0.0: "R_et = 0"}, fontsize=8)
    for code, label in REGION_NAMES.items():
        where = np.argwhere(region == code)
        if len(where):
            i, j = where[len(where) // 2]
            ax.text(fine_axis[i], fine_axis[j], label, ha="center", va="center", fontsize=10, weight="bold")
    ax.set_xlabel("zeta_n (dimensionless)")
    ax.set_ylabel("zeta_t (dimensionless)")
    ax.set_title(f"Table 1 (k_t = k_n): simulated R_et; regions of eq. (21) dashed ({ctx.option('separation', 'overlap')})")
    ctx.png(fig, "table1_heatmap.png")
    diff = (cells.R_et_simulated - cells.R_et_formula).abs()
    forward = cells[cells.R_et_simulated > 0]
    ctx.say(f"  {len(cells)} cells; largest |R_et_simulated - R_et_formula| = {diff.max():.3e}")
    by_region = ", ".join(f"{REGION_NAMES[k]} {v}" for k, v in forward.region.value_counts().sort_index().items())
    ctx.say(f"  R_et > 0 in {len(forward)} cells, by region: {by_region}" if len(forward) else "  R_et > 0 in no cell")
    return {"cells": cells, "fine": fine, "max_difference": float(diff.max())}
