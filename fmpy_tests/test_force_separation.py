"""separation = force through the real FMU: R_en achieved, the calculated parameters of
the force-zero end, normal_damping = eq1 as DEM codes derive it, the refusal of an
unreachable R_en, and the studies under --separation force.

Tolerances as in tests/force_separation.rs: 1e-10 between simulation and closed form.
"""

import math

import numpy as np
import pytest

from point_mass_impact import run_impacts
from point_mass_impact.studies import run_study

FLOOR = math.exp(-2)


def force_zero_restitution(z):
    """Schwager and Poeschel (2007): the linear spring-dashpot ending at zero force."""
    angle = math.pi - math.atan2(2 * z * math.sqrt(1 - z * z), 1 - 2 * z * z)
    return math.exp(-z * angle / math.sqrt(1 - z * z))


def force_zero_angle(z):
    return math.pi - math.atan2(2 * z * math.sqrt(1 - z * z), 1 - 2 * z * z)


def test_force_mode_achieves_R_en_and_ends_at_the_force_zero_instant(fmu):
    cases = [{"separation": "force", "R_en": r, "m": m, "k_n": k, "k_t": 0.5 * k, "v_i": 8.0, "alpha_1_deg": 25.0}
             for r in (0.14, 0.3, 0.6, 0.95) for m, k in ((1.0, 1e6), (20.0, 3e5))]
    r = run_impacts(cases, fmu=fmu, outputs=["zeta_n"])
    assert r.error.isna().all()
    assert np.abs(r.R_en_last - r.R_en).max() <= 1e-10
    for row, case in zip(r.itertuples(), cases):
        # zeta_n is the inverted force-zero restitution, and the contact lasted omega_dn t_f / omega_dn.
        assert force_zero_restitution(row.zeta_n) == pytest.approx(case["R_en"], abs=1e-12)
        omega_dn = math.sqrt(case["k_n"] / case["m"]) * math.sqrt(1 - row.zeta_n**2)
        assert row.t_c_last == pytest.approx(force_zero_angle(row.zeta_n) / omega_dn, rel=1e-10)


def test_sticking_ratio_and_region_describe_the_force_end(fmu):
    cases = [{"separation": "force", "R_en": 0.4, "zeta_t": zt, "k_t": 1e6 * k, "phi": math.pi / 2, "v_i": 10.0, "alpha_1_deg": 30.0}
             for zt in (0.0, 0.1, 0.3, 0.6) for k in (0.1, 0.5, 1.0, 2.0)]
    r = run_impacts(cases, fmu=fmu, outputs=["R_et_stick", "w", "region"])
    assert np.abs(r.R_et_last - r.R_et_stick).max() <= 1e-10
    for row, case in zip(r.itertuples(), cases):
        omega_dt = math.sqrt(case["k_t"]) * math.sqrt(1 - case["zeta_t"] ** 2)  # m = 1 kg
        assert row.w == pytest.approx(omega_dt * row.t_c_last / math.pi, rel=1e-9)  # w = omega_dt t_c / pi
        assert row.region == min(5, int(row.w // 0.5) + 1)


def test_eq1_reproduces_the_dem_codes_and_restitution_refuses_what_it_cannot_reach(fmu):
    # R_en given in every row: a row without it would be an error row, not the start value.
    fig6 = {"separation": "force", "v_i": 10.0, "alpha_1_deg": 30.0, "R_en": 0.02837544174570507, "normal_damping": "restitution"}
    r = run_impacts([dict(fig6, normal_damping="eq1"), dict(fig6), dict(fig6, R_en=0.2)], fmu=fmu)
    assert r.R_en_last[0] == pytest.approx(0.194173, abs=5e-7) and r.R_et_last[0] == pytest.approx(-0.491598, abs=5e-7)
    assert "R_en" in r.error[1] and "(0.135335, 1]" in r.error[1] and "normal_damping = eq1" in r.error[1]
    assert math.isnan(r.R_et_last[1])
    assert r.R_en_last[2] == pytest.approx(0.2, abs=1e-10)


def test_rule_3_hits_its_target_under_force(fmu):
    cases = [{"separation": sep, "R_en": 0.3, "k_t": 1e5, "tangential_damping": "target_R_et", "R_et_target": t,
              "phi": math.pi / 2, "v_i": 10.0, "alpha_1_deg": 40.0} for sep in ("overlap", "force") for t in (0.2, 0.3, 0.45)]
    r = run_impacts(cases, fmu=fmu)
    assert r.error.isna().all(), list(r.error)
    assert np.abs(r.R_et_last - r.R_et_target).max() <= 1e-10


def test_studies_under_force(fmu, tmp_path):
    t1 = run_study("table1", out=tmp_path / "t1", fmu=fmu, quiet=True, separation="force", resolution=9)
    cells = t1["cells"]
    assert cells.error.isna().all() and t1["max_difference"] < 1e-9
    # With k_t = k_n, no cell of the grid goes forward when the contact ends at zero force.
    assert (cells.R_et_simulated < 0).all()
    dc = run_study("design-chart", out=tmp_path / "dc", fmu=fmu, quiet=True, separation="force", resolution=12)
    assert dc["marks"].R_et_last.iloc[0] == pytest.approx(-0.3, abs=1e-10)  # R_en = 0.3 achieved, k_t = k_n, zeta_t = zeta_n
    assert (dc["table"].R_et_last >= 0).any()


@pytest.mark.parametrize("zn,zt,k,overlap,force", [
    (0.70, 0.15, 1.0, (0.045988, -0.110259), (0.210285, -0.510376)),
    (0.75, 0.15, 1.0, (0.028375, 0.066314), (0.194173, -0.491598)),
    (0.36, 0.36, 0.1, (0.297526, 0.151627), (0.395326, 0.341868)),
    (0.75, 0.75, 1.0, (0.028375, -0.028375), (0.194173, -0.194173)),
])
def test_the_readme_table_of_the_papers_constants_in_a_force_zero_code(fmu, zn, zt, k, overlap, force):
    r_en = math.exp(-zn * math.pi / math.sqrt(1 - zn * zn))
    cases = [{"R_en": r_en, "zeta_t": zt, "k_t": 1e6 * k, "separation": s, "normal_damping": "eq1", "v_i": 10, "alpha_1_deg": 30}
             for s in ("overlap", "force")]
    r = run_impacts(cases, fmu=fmu)
    assert (r.R_en_last[0], r.R_et_last[0]) == pytest.approx(overlap, abs=5e-7)
    assert (r.R_en_last[1], r.R_et_last[1]) == pytest.approx(force, abs=5e-7)
    assert r.R_en_last[1] == pytest.approx(force_zero_restitution(zn), abs=1e-10)


def test_the_readme_choice_of_constants_for_a_force_zero_code(fmu):
    c = [{"R_en": 0.3, "k_t": 1e5, "tangential_damping": "target_R_et", "R_et_target": 0.2, "separation": s, "v_i": 10,
          "alpha_1_deg": 30} for s in ("overlap", "force")]
    r = run_impacts(c, fmu=fmu, outputs=["zeta_n"])
    assert (r.zeta_n[0], r.zeta_t_impact[0]) == pytest.approx((0.3579, 0.2843), abs=5e-5)
    assert (r.zeta_n[1], r.zeta_t_impact[1]) == pytest.approx((0.4972, 0.7040), abs=5e-5)
    carried = run_impacts([{"R_en": 0.3, "k_t": 1e5, "zeta_t": r.zeta_t_impact[0], "separation": "force", "normal_damping": "eq1",
                            "v_i": 10, "alpha_1_deg": 30}], fmu=fmu)
    assert (carried.R_en_last[0], carried.R_et_last[0]) == pytest.approx((0.397, 0.397), abs=5e-4)
