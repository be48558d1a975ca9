"""The study package (python/point_mass_impact) through the real FMU: numbers, not files.

Tolerances: a sticking impact's R_et is eq. (19) evaluated by the FMU's exact integrator,
so simulation and formula agree to 1e-9 (the integrator's event location and the
closed form's rounding are ~1e-15; 1e-9 leaves room for the accumulated state update).
Printed values are compared to half a unit of their last digit, as tests/table1.rs does.
"""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from pmi import ROOT, restitution_from_zeta, sticking_ratio
from point_mass_impact import run_impacts, trajectory
from point_mass_impact.reference import rigid_body_tangential_ratio, slides_throughout
from point_mass_impact.studies import run_study

FIXTURE = ROOT / "tests" / "fixtures" / "table1.txt"


def printed_table1():
    rows = [line.split() for line in FIXTURE.read_text().splitlines() if line and not line.startswith("#")]
    header = [float(z) for z in rows[0][1:]]
    cells = {}
    for row in rows[1:]:
        zn = float(row[0])
        for zt, text in zip(header, row[1:]):
            cells[(zn, zt)] = text.rstrip("*")
    return cells


def half_unit(text):
    return 0.5 * 10.0 ** -len(text.split(".")[1]) if "." in text else 0.5


@pytest.fixture(scope="module")
def table1(fmu, tmp_path_factory):
    return run_study("table1", out=tmp_path_factory.mktemp("table1"), fmu=fmu, quiet=True, resolution=15)


def test_table1_simulated_equals_eq19_and_the_printed_table(table1):
    cells = table1["cells"]
    assert len(cells) == 441 and cells.error.isna().all()
    printed = printed_table1()
    assert len(printed) == 441
    worst = 0.0
    for row in cells.itertuples():
        assert row.R_et_simulated == pytest.approx(sticking_ratio(1.0, row.zeta_n, row.zeta_t), abs=1e-9)
        assert row.R_et_formula == pytest.approx(row.R_et_simulated, abs=1e-9)
        assert row.zeta_n_fmu == pytest.approx(row.zeta_n, abs=1e-12)
        text = printed[(round(row.zeta_n, 2), round(row.zeta_t, 2))]
        # (0.75, 0.15) sits next to the pole of tan: the paper printed -54.06 for -54.0652.
        tol = 2 * half_unit(text) if (round(row.zeta_n, 2), round(row.zeta_t, 2)) == (0.75, 0.15) else half_unit(text) + 1e-9
        assert abs(row.f22 - float(text)) <= tol, (row.zeta_n, row.zeta_t, row.f22, text)
        worst = max(worst, abs(row.f22 - float(text)))
    assert table1["max_difference"] < 1e-9


def test_table1_regions_and_where_R_et_is_positive(table1):
    cells = table1["cells"]
    w = np.sqrt((1 - cells.zeta_t**2) / (1 - cells.zeta_n**2))
    expected = np.select([w < 0.5, w < 1, w < 1.5, w < 2], [1, 2, 3, 4], 5)
    assert (cells.region.to_numpy() == expected).all()
    forward = cells[cells.R_et_simulated > 0]
    # MODEL.md section 6: with k_t = k_n, R_et > 0 never in regions (a) or (b).
    assert not forward.region.isin([1, 2]).any()
    assert set(forward.region) == {3, 4, 5}
    csv = pd.read_csv(table1["folder"] / "table1.csv")
    assert list(csv.columns) == ["zeta_n", "zeta_t", "k_ratio", "v_i", "alpha_1_deg", "f22", "region", "R_et_formula", "R_et_simulated"]
    assert np.array_equal(csv.R_et_simulated.to_numpy(), cells.R_et_simulated.to_numpy())  # written with 17 digits


def test_figures_reproduce_model_md_section_7(fmu, tmp_path):
    result = run_study("figures", out=tmp_path, fmu=fmu, quiet=True)
    summary = result["summary"].set_index("case")
    assert summary.loc["fig5_zn0.70_zt0.15", "R_et_last"] == pytest.approx(-0.110259, abs=5e-7)
    assert summary.loc["fig6_zn0.75_zt0.15", "R_et_last"] == pytest.approx(0.066314, abs=5e-7)
    assert summary.loc["fig7_zn0.36_zt0.36_k0.1", "R_et_last"] == pytest.approx(0.151627, abs=5e-7)
    assert summary.loc["dem_default_zn0.75_zt0.75", "R_et_last"] == pytest.approx(-restitution_from_zeta(0.75), rel=1e-9)
    assert summary.loc["fig6_zn0.75_zt0.15", "R_en_last"] == pytest.approx(0.028375, abs=5e-7)
    table = pd.read_csv(tmp_path / "figures.csv")
    assert list(table.columns) == ["case", "t", "x1", "x3", "v1", "v3", "v_i", "alpha_1_deg", "zeta_n", "zeta_t", "k_ratio"]
    fig6 = table[table.case == "fig6_zn0.75_zt0.15"]
    # Fig. 6: v1 goes negative during contact and is positive again at take-off.
    assert fig6.v1.min() < 0 and fig6.v1.iloc[-1] > 0
    assert fig6.x3.iloc[0] == 0 and (fig6.x3.iloc[1:-1] < 0).all()
    assert (fig6.v1.iloc[-1], fig6.v3.iloc[-1]) == pytest.approx((5 * 0.066314, 8.660254 * 0.028375), abs=1e-5)
    for name in ("fig4_path.png", "fig5_velocities.png", "fig6_velocities.png", "fig7_velocities.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_incidence_follows_eq7_where_the_mass_slides_throughout(fmu, tmp_path):
    phi = math.radians(30)
    result = run_study("incidence", out=tmp_path, fmu=fmu, quiet=True, R_en=0.3, k_ratio=1.0, phi_deg=30.0, step_deg=2.0,
                       rules="given,equal_to_normal,rigid_body_per_impact", target_unreachable="nearest")
    table = result["table"]
    assert len(table) == 4 * 45 and result["results"].error.isna().all()  # rule 4 under both target models
    # The spring slips from touch-down when (k_t/k_n) tan(alpha_1) > tan(phi) (the forces'
    # ratio as t -> 0) and keeps slipping to take-off when the rigid-body v_t,r > 0 (eq. 6).
    angle = np.radians(table.alpha_1_deg)
    sliding = slides_throughout(math.tan(phi), 0.3, angle) & (np.tan(angle) > math.tan(phi))
    assert sliding.sum() >= 4 * 25
    for row in table[sliding].itertuples():
        eq7 = 1 - math.tan(phi) * 1.3 / math.tan(math.radians(row.alpha_1_deg))
        assert row.R_et_last == pytest.approx(eq7, abs=1e-9), row
        assert row.R_et_rigid_body == pytest.approx(eq7, abs=1e-12)
    assert (table.R_en_last - 0.3).abs().max() < 1e-10
    csv = pd.read_csv(tmp_path / "incidence.csv")
    assert list(csv.columns) == ["rule", "target_model", "v_i", "zeta_t", "R_et_target", "k_ratio", "phi_deg", "alpha_1_deg", "R_en_last",
                                 "R_et_last", "alpha_2_last_deg", "zeta_t_impact", "target_status", "R_et_rigid_body", "error"]
    assert (csv.v_i == 10).all() and (csv.zeta_t == 0.15).all() and (csv.phi_deg == 30).all()


def test_incidence_equal_to_normal_rebounds_backward_at_steep_incidence(fmu, tmp_path):
    """The study's default setting: the DEM default goes backward, the paper's recipe does not."""
    result = run_study("incidence", out=tmp_path, fmu=fmu, quiet=True, step_deg=4.0)
    table = result["table"]
    steep = table[table.alpha_1_deg <= 21]
    back = steep.groupby("rule").R_et_last.max()
    assert back["equal_to_normal"] < 0
    assert (table[table.rule.isin(["target_R_et", "rigid_body_per_impact"])].R_et_last.dropna() > -1e-9).all()
    # Without the friction cap (phi = 90 deg), a reachable target 0 is a take-off along the
    # normal to rounding; with the cap it is not exact (the cap acts at the end of contact).
    normal = run_impacts([{"tangential_damping": "target_R_et", "R_et_target": 0.0, "k_t": 1e5, "phi": math.pi / 2, "v_i": 10,
                           "alpha_1_deg": a} for a in (5, 45, 85)], fmu=fmu)
    assert normal.R_et_last.abs().max() < 1e-9
    # And with k_t = k_n, zeta_t = zeta_n the sticking impact gives R_et = -R_en exactly (MODEL.md 7).
    dem = run_impacts([{"tangential_damping": "equal_to_normal", "v_i": 10, "alpha_1_deg": a} for a in (5, 15, 25)], fmu=fmu)
    assert dem.R_et_last.to_numpy() == pytest.approx(-dem.R_en_last.to_numpy(), rel=1e-9)


def eq19_root(k, lo, hi, zn):
    f = lambda z: sticking_ratio(k, zn, z)
    flo = f(lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0) == (flo > 0):
            lo, flo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_design_chart_boundary_is_eq19s_zero(fmu, tmp_path):
    r_en = 0.3
    result = run_study("design-chart", out=tmp_path, fmu=fmu, quiet=True, R_en=r_en, resolution=24)
    zn = result["zeta_n"]
    assert r_en == pytest.approx(restitution_from_zeta(zn), rel=1e-12)
    table = result["table"]
    formula = np.array([sticking_ratio(k, zn, z) for k, z in zip(table.k_ratio, table.zeta_t)])
    assert np.abs(table.R_et_last.to_numpy() - formula).max() < 1e-9
    edge = result["boundary"]
    # Every sign change of eq. (19) along zeta_t on the grid is one boundary point ...
    grid = table.R_et_last.to_numpy().reshape(24, 24)
    changes = sum(int(np.sign(col[j]) != np.sign(col[j + 1])) for col in grid for j in range(23))
    assert changes == len(edge) and changes > 5
    # ... at eq. (19)'s root, found here independently by bisection on the formula.
    z_axis = np.sort(table.zeta_t.unique())
    for row in edge.itertuples():
        j = np.searchsorted(z_axis, row.zeta_t) - 1
        root = eq19_root(row.k_ratio, z_axis[j], z_axis[j + 1], zn)
        assert row.zeta_t == pytest.approx(root, abs=1e-9)
    marks = result["marks"]
    assert marks.R_et_last.iloc[0] == pytest.approx(-r_en, rel=1e-9)  # k_t = k_n, zeta_t = zeta_n
    assert marks.R_et_last.iloc[1] < 0
    assert list(pd.read_csv(tmp_path / "design_chart.csv").columns) == ["R_en", "k_ratio", "zeta_t", "v_i", "alpha_1_deg", "R_et_last"]


def test_rockfall_energy_balance_and_losses(fmu, tmp_path):
    result = run_study("rockfall", out=tmp_path, fmu=fmu, quiet=True, stop_time=8.0, length=40.0)
    assert len(result["runs"]) == 4  # rule 4 under both target models
    for h in result["runs"]:
        rule = h.rule.iloc[0]
        assert h.n_impacts.max() >= 2, rule
        assert (np.diff(h.n_impacts) >= 0).all()
        mechanical = h.E_kin + h.E_pot + h.E_spring
        e0 = mechanical.iloc[0]
        # What the mass lost is what the FMU says it dissipated (1e-9 of the initial energy).
        assert np.abs(mechanical + h.E_dissipated - e0).max() < 1e-9 * e0, rule
        # Losses only: the mechanical energy (gravity's work included) never rises.
        assert (np.diff(mechanical) <= 1e-9 * e0).all(), rule
        assert (np.diff(h.E_dissipated) >= -1e-12 * e0).all(), rule
        flight = h[~h.contact.astype(bool)]
        for _, f in flight.groupby("n_impacts"):
            m = f.E_kin + f.E_pot
            assert m.max() - m.min() < 1e-9 * e0, rule  # no loss in flight
    runout = result["runout"]
    assert list(runout.rule) == ["given", "equal_to_normal", "rigid_body_per_impact", "rigid_body_per_impact"]
    assert list(runout.target_model) == ["", "", "stick", "with_cap"]
    # No rule is left oscillating on an undamped spring: every block comes to rest or leaves.
    assert not runout.state.str.contains("still moving").any(), runout
    assert (runout.runout_x1 > 0).all()
    csv = pd.read_csv(tmp_path / "rockfall.csv")
    assert list(csv.columns) == ["rule", "target_model", "t", "x1", "x3", "v1", "v3", "E_kin", "n_impacts"]


def test_monte_carlo_is_seeded_and_counts_backward_rebounds(fmu, tmp_path):
    kw = dict(fmu=fmu, quiet=True, cases=300, seed=5, workers=1)
    a = run_study("monte-carlo", out=tmp_path / "a", **kw)
    b = run_study("monte-carlo", out=tmp_path / "b", **kw)
    assert a["table"].equals(b["table"])
    # Rules 1 and 2, and rules 3 and 4 under both target models: six variants of each case.
    assert len(a["table"]) == 6 * 300
    t = a["table"]
    assert (t.alpha_1_deg.between(1, 89)).all() and (t.R_en.between(0.02, 0.6)).all()
    summary = a["summary"].set_index(["rule", "target_model"])
    assert (summary.cases == 300).all() and (summary.simulated + summary.refused == summary.cases).all()
    for (rule, model), g in t.groupby(["rule", "target_model"], observed=True):
        ok = g[g.error.isna()]
        row = summary.loc[(rule, model)]
        assert row.simulated == len(ok)
        assert row.backward_share_of_simulated == pytest.approx((ok.R_et_last < -1e-9).mean())
        assert row.target_below_range == (g.target_status == "nearest_below").sum()
        assert row.target_above_range == (g.target_status == "nearest_above").sum()
    # nearest by default: the target rules clamp instead of refusing, and say so.
    targeted = summary.loc[["target_R_et", "rigid_body_per_impact"]]
    assert (targeted.target_below_range + targeted.target_above_range).sum() > 300
    assert set(t[t.rule.isin(["given", "equal_to_normal"])].target_status) == {"not_applicable"}
    csv = pd.read_csv(tmp_path / "a" / "monte_carlo_summary.csv")
    assert {"simulated", "refused", "target_below_range", "target_above_range", "refusal_reasons", "backward_share_of_simulated"} <= set(csv.columns)
    # Refusing instead: the reasons are counted, in the summary and in monte_carlo_refusals.csv.
    r = run_study("monte-carlo", out=tmp_path / "r", fmu=fmu, quiet=True, cases=300, seed=5, workers=1, rules="target_R_et",
                  target_models="stick", target_unreachable="refuse")
    t = r["table"]
    refused = t[t.error.notna()]
    assert len(refused) > 100 and refused.error.str.contains("R_et_target").all() and refused.R_et_last.isna().all()
    assert r["refusals"]["count"].sum() == len(refused) == r["summary"].refused.iloc[0]
    assert str(len(refused)) in r["summary"].refusal_reasons.iloc[0]
    # Only the DEM default at k_t = k_n and no sliding: every impact rebounds backward.
    c = run_study("monte-carlo", out=tmp_path / "c", fmu=fmu, quiet=True, cases=100, seed=1, rules="equal_to_normal",
                  distributions={"k_ratio": "1", "phi_deg": "90"})
    assert c["summary"].backward_share_of_simulated.iloc[0] == 1.0
    assert c["table"].R_et_last.to_numpy() == pytest.approx(-c["table"].R_en_last.to_numpy(), rel=1e-9)


def sweep(n):
    rng = np.random.default_rng(3)
    cases = pd.DataFrame({"tangential_damping": rng.choice(["given", "equal_to_normal", "rigid_body_per_impact"], n),
                          "R_en": rng.uniform(0.05, 0.8, n), "zeta_t": rng.uniform(0, 0.6, n), "k_t": 1e6 * rng.uniform(0.1, 1.5, n),
                          "phi": rng.uniform(0.2, 1.5, n), "v_i": rng.uniform(1, 20, n), "alpha_1_deg": rng.uniform(1, 89, n)})
    cases["target_unreachable"] = "nearest"  # rule 4 takes the nearest reachable R_et where its target is not
    cases.loc[7, "R_en"] = 1.5  # refused by the FMU's range
    cases.loc[11, "tangential_damping"] = "no_such_rule"  # refused before the FMU
    return cases


def test_serial_processes_and_dask_agree_exactly(fmu):
    cases = sweep(6000)
    serial = run_impacts(cases, fmu=fmu, workers=1, progress=False)
    processes = run_impacts(cases, fmu=fmu, workers=2, progress=False)
    dask = run_impacts(cases, fmu=fmu, workers=2, scheduler="local", progress=False)
    assert serial.equals(processes)
    assert serial.equals(dask)
    # A refused case reports why and the sweep goes on.
    assert "R_en = 1.5 is out of range" in serial.error[7] and math.isnan(serial.R_et_last[7])
    assert "no_such_rule" in serial.error[11]
    assert serial.error.isna().sum() == len(cases) - 2
    assert serial.R_et_last.notna().sum() == len(cases) - 2


def test_batch_api_columns_and_bad_tables(fmu):
    r = run_impacts([{"R_en": 0.5, "v_i": 10, "alpha_1_deg": 30}, {"R_en": 0.3, "v_i": 5, "alpha_1_deg": 20}], fmu=fmu,
                    outputs=["f_22", "w"])
    # Input columns as given, then the results under their own names.
    assert list(r.columns) == ["R_en", "v_i", "alpha_1_deg", "R_en_last", "R_et_last", "alpha_1_last", "alpha_2_last", "alpha_2_last_deg",
                               "t_c_last", "zeta_t_impact", "n_impacts", "phase", "target_status", "error", "f_22", "w"]
    assert r.R_en.tolist() == [0.5, 0.3]
    assert r.R_en_last[0] == pytest.approx(0.5, rel=1e-10) and r.alpha_1_last[0] == pytest.approx(math.radians(30), rel=1e-12)
    assert r.alpha_2_last_deg[0] == pytest.approx(math.degrees(r.alpha_2_last[0]), rel=1e-15)
    assert r.zeta_t_impact[1] == 0.15 and r.phase.tolist() == ["flight", "flight"] and r.n_impacts.tolist() == [1, 1]
    assert r.error.isna().all() and r.error.notna().sum() == 0
    with pytest.raises(ValueError, match="unknown case columns"):
        run_impacts([{"Ren": 0.5}], fmu=fmu)
    with pytest.raises(ValueError, match="together"):
        run_impacts([{"v_i": 3}], fmu=fmu)
    with pytest.raises(ValueError, match="not a Real"):
        run_impacts([{}], fmu=fmu, outputs=["phase"])
    with pytest.raises(ValueError, match="result names"):
        run_impacts([{"R_en": 0.5, "R_et_last": 1.0}], fmu=fmu)
    with pytest.raises(ValueError, match="phi .rad. or phi_deg"):
        run_impacts([{"phi": 0.5, "phi_deg": 30}], fmu=fmu)
    stuck = run_impacts([{"g": 9.81, "R_en": 0.2, "duration": 5.0}], fmu=fmu)
    assert stuck.error[0].startswith("no take-off")


def test_trajectory_does_not_depend_on_the_sampling(fmu):
    values = {"g": 9.81, "R_en": 0.6, "x3": 0.2, "v1": 1.0, "v3": 0.0, "phi": 0.4}
    coarse = trajectory(values, 0.5, 1e-2, fmu=fmu)
    fine = trajectory(values, 0.5, 1e-3, fmu=fmu)
    assert coarse.n_impacts.iloc[-1] >= 2
    at = fine.iloc[::10].reset_index(drop=True)
    for name in ("x1", "x3", "v1", "v3"):
        assert coarse[name].to_numpy() == pytest.approx(at[name].to_numpy(), abs=1e-9)


def test_command_line(fmu, tmp_path):
    out = subprocess.run([sys.executable, "-m", "point_mass_impact.studies", "design-chart", "--out", str(tmp_path), "--fmu", fmu,
                          "--R-en", "0.4", "--resolution", "12"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert str(tmp_path) in out.stdout and "k_t = k_n, zeta_t = zeta_n: R_et = -0.400000" in out.stdout
    assert (tmp_path / "design_chart.png").exists()
    bad = subprocess.run([sys.executable, "-m", "point_mass_impact.studies", "monte-carlo", "--out", str(tmp_path), "--fmu", fmu,
                          "--R-en-dist", "triangle:1:2", "--quiet"], capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown kind 'triangle'" in bad.stderr and "Traceback" not in bad.stderr
    missing = subprocess.run([sys.executable, "-m", "point_mass_impact.studies", "table1", "--fmu", str(tmp_path / "none.fmu")],
                             capture_output=True, text=True)
    assert missing.returncode != 0 and "none.fmu: no such file" in missing.stderr


def test_each_runner_gets_its_own_messages(fmu):
    """fmpy's logger proxy holds one logger per process; two live instances must still
    each report their own refusal (a regression: the second runner took the first's).
    The cases pass the package's range checks: only the FMU refuses them."""
    from point_mass_impact.batch import encode, run_plan
    from point_mass_impact.fmu import Runner

    with Runner(fmu) as first, Runner(fmu) as second:
        bad_first = encode(pd.DataFrame([{"R_en": 0.1, "separation": "force"}]), first.info)
        bad_second = encode(pd.DataFrame([{"tangential_damping": "target_R_et", "R_et_target": 0.9}]), second.info)
        assert not bad_first.prep_error and not bad_second.prep_error
        assert "R_en = 0.1" in run_plan(first, bad_first)["error"][0]
        assert "R_et_target" in run_plan(second, bad_second)["error"][0]
        assert all("R_et_target" not in m for _, _, m in first.messages)


def test_simulate_fmu_phases_cover_the_run_and_unwrap(fmu):
    """benches/simulate_fmu.py --phases: every part of a simulate_fmu run is timed, the parts fit
    in the total, and fmpy's functions are its own again afterwards."""
    import fmpy.simulation
    from pmi import bench_script

    bench = bench_script("simulate_fmu")

    before = [getattr(owner, name) for _, owner, name in bench.PHASES]
    kw = dict(filename=str(fmu), output=["x3", "v3"], output_interval=1e-4, step_size=1e-4, stop_time=0.01)
    m = bench.phases(2, {"a": kw, "b": kw})
    for key in ("a", "b"):
        parts = [m[key][label] for label, _, _ in bench.PHASES]
        assert all(p > 0 for p in parts), m[key]
        assert sum(parts) <= m[key]["total"]
    assert [getattr(owner, name) for _, owner, name in bench.PHASES] == before
    assert fmpy.simulation.simulateCS is before[4]


def test_monte_carlo_numpy_table_holds_every_case(fmu, tmp_path):
    r = run_study("monte-carlo", out=tmp_path, fmu=fmu, quiet=True, cases=200, seed=2, workers=1, rules="given,target_R_et",
                  target_models="with_cap", target_unreachable="refuse", table="npz")
    assert not (tmp_path / "monte_carlo.csv").exists()
    z = np.load(tmp_path / "monte_carlo.npz")  # plain arrays: no pickle needed
    assert list(z["variants"]) == ["given", "target_R_et (with_cap)"]
    assert np.array_equal(z["case_R_en"], r["cases"].R_en.to_numpy())
    for k, key in enumerate(r["results"]):
        res = r["results"][key]
        assert np.array_equal(z[f"{k}_R_et_last"], res.R_et_last.to_numpy(), equal_nan=True)
        assert list(z[f"{k}_error_rows"]) == list(np.flatnonzero(res.error.notna()))
        assert list(z[f"{k}_error_text"]) == res.error.dropna().tolist()
        status = z["target_status_items"][z[f"{k}_target_status"][res.error.isna().to_numpy()]]
        assert list(status) == res.target_status[res.error.isna()].astype(str).tolist()
    assert len(z["1_error_rows"]) > 0


@pytest.mark.parametrize("source", ["fmu", "modelDescription/modelDescription.xml", "modelDescription/fmi3/modelDescription.xml"])
def test_impact_outputs_are_the_model_descriptions_outputs(source, fmu):
    """fmu.IMPACT_OUTPUTS, the one list of outputs run_impacts reads: each is an output of
    the FMU (and of both committed model descriptions), the Real ones first, and the
    result columns follow from it."""
    from fmpy import read_model_description
    from point_mass_impact import RESULT_COLUMNS, batch
    from point_mass_impact.fmu import IMPACT_OUTPUTS, IMPACT_REAL_COUNT

    md = read_model_description(fmu if source == "fmu" else str(ROOT / source))
    outputs = {v.name: v.type for v in md.modelVariables if v.causality == "output"}
    assert set(IMPACT_OUTPUTS) <= set(outputs), set(IMPACT_OUTPUTS) - set(outputs)
    real = {"Real", "Float64"}
    assert all(outputs[n] in real for n in IMPACT_OUTPUTS[:IMPACT_REAL_COUNT])
    assert not any(outputs[n] in real for n in IMPACT_OUTPUTS[IMPACT_REAL_COUNT:])
    assert {outputs["n_impacts"], outputs["phase"], outputs["target_status"]} <= {"Integer", "Int32", "String", "Enumeration"}
    assert batch.REAL_OUTPUTS == list(IMPACT_OUTPUTS[:IMPACT_REAL_COUNT])
    assert RESULT_COLUMNS == ["R_en_last", "R_et_last", "alpha_1_last", "alpha_2_last", "alpha_2_last_deg", "t_c_last",
                              "zeta_t_impact", "n_impacts", "phase", "target_status", "error"]
