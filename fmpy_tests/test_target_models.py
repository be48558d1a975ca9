"""The target rules' `target_unreachable = nearest` and `target_model = with_cap`, checked
through the FMU against a brute-force scan of zeta_t with rule `given` (the same impact,
the FMU's own integration, friction cap included).

Tolerances: the scan samples zeta_t in [0.01, 0.99] (where `nearest` searches) at 4000 points, so the scan's best R_et
is an upper bound of the distance to the target that the rule's own search must meet to
1e-9 (the root search ends within a few ulps); and no scan point may beat it by more than
the scan's own step in R_et (the largest jump between neighbours), which bounds what a
grid can miss. A reached target is met to 1e-7 (|R_et| of order 1; the per-impact root
search stops at a bracket of about 1e-12 in zeta_t, times |dR_et/dzeta_t| <= 10 here).
"""

import math

import numpy as np
import pandas as pd
import pytest

from point_mass_impact import run_impacts

#: zeta_t in [0.01, 0.99]: the range `nearest` searches (the model description's item text).
SCAN = np.linspace(0.01, 0.99, 4000)


def scan(fmu, case):
    """R_et over the scan's zeta_t for `case` under rule given."""
    rows = pd.DataFrame([{**case, "tangential_damping": "given", "zeta_t": z} for z in SCAN])
    r = run_impacts(rows, fmu=fmu, workers=1, progress=False)
    assert r.error.isna().all()
    return r.R_et_last.to_numpy()


def status_reached(r):
    return r.target_status[0] == "reached"


def rigid_body_target(case):
    mu = math.tan(math.radians(case["phi_deg"]))
    return max(0.0, 1 - mu * (1 + case["R_en"]) / math.tan(math.radians(case["alpha_1_deg"])))


CASES = [
    # (rule, model, case, target or None for rule 4's eq. (7))
    ("target_R_et", "stick", {"R_en": 0.3, "k_t": 1e6, "phi_deg": 90.0, "v_i": 10.0, "alpha_1_deg": 30.0, "R_et_target": 0.0}, 0.0),
    ("target_R_et", "stick", {"R_en": 0.3, "k_t": 1e5, "phi_deg": 90.0, "v_i": 10.0, "alpha_1_deg": 30.0, "R_et_target": -1.0}, -1.0),
    ("target_R_et", "with_cap", {"R_en": 0.3, "k_t": 1e6, "phi_deg": 30.0, "v_i": 10.0, "alpha_1_deg": 20.0, "R_et_target": 0.0}, 0.0),
    ("target_R_et", "with_cap", {"R_en": 0.3, "k_t": 1e6, "phi_deg": 30.0, "v_i": 10.0, "alpha_1_deg": 60.0, "R_et_target": 0.9}, 0.9),
    ("rigid_body_per_impact", "stick", {"R_en": 0.3, "k_t": 1e6, "phi_deg": 90.0, "v_i": 10.0, "alpha_1_deg": 30.0}, None),
    ("rigid_body_per_impact", "with_cap", {"R_en": 0.3, "k_t": 1e6, "phi_deg": 30.0, "v_i": 10.0, "alpha_1_deg": 15.0}, None),
    ("rigid_body_per_impact", "with_cap", {"R_en": 0.5, "k_t": 2e5, "phi_deg": 25.0, "v_i": 5.0, "alpha_1_deg": 70.0}, None),
]


@pytest.mark.parametrize("rule,model,case,target", CASES, ids=[f"{r}-{m}-{c['alpha_1_deg']}" for r, m, c, _ in CASES])
def test_nearest_is_the_scans_closest_reachable_R_et(fmu, rule, model, case, target):
    target = rigid_body_target(case) if target is None else target
    values = scan(fmu, {k: v for k, v in case.items() if k != "R_et_target"})
    if model == "stick" and case["phi_deg"] < 90:
        pytest.skip("the stick model is eq. (19): a scan with the cap is not its reference")
    r = run_impacts([{**case, "tangential_damping": rule, "target_model": model, "target_unreachable": "nearest"}], fmu=fmu, workers=1)
    assert pd.isna(r.error[0]), r.error[0]
    got = r.R_et_last[0]
    best = np.min(np.abs(values - target))
    step = np.max(np.abs(np.diff(values)))
    assert abs(got - target) <= best + 1e-9
    assert abs(got - target) >= best - step
    assert 0.01 <= r.zeta_t_impact[0] <= 0.99 or status_reached(r)  # never an undamped spring
    status = r.target_status[0]
    lo, hi = values.min(), values.max()
    if lo - 1e-9 <= target <= hi + 1e-9 and best <= max(step, 1e-9):  # step 0: sliding throughout, R_et free of zeta_t
        assert status == "reached" and abs(got - target) < 1e-7
    elif target > hi:
        assert status == "nearest_above"
    else:
        assert status == "nearest_below"
    # Refusing instead: the same case is an error row whose message says the target is out of reach.
    refused = run_impacts([{**case, "tangential_damping": rule, "target_model": model, "target_unreachable": "refuse"}], fmu=fmu)
    if status == "reached" or (rule, model) == ("rigid_body_per_impact", "stick"):
        # Rule 4 under the stick model always takes the nearest (README: eq. (19)'s range says
        # nothing of an impact that slides), and says so in target_status.
        assert pd.isna(refused.error[0]) and refused.R_et_last[0] == pytest.approx(got, abs=1e-12)
        assert refused.target_status[0] == status
    else:
        assert refused.error.notna()[0] and math.isnan(refused.R_et_last[0])


def test_with_cap_keeps_rule_4_forward_where_a_zeta_t_does(fmu):
    """The issue's case: k_t = k_n, phi = 30 deg, steep incidence. Under the stick model every
    rule rebounds backward for alpha_1 <= 30 deg; with the cap rule 4 reaches its target
    wherever the scan finds a zeta_t that does, and says where none does."""
    angles = [5.0, 10.0, 20.0, 30.0]
    base = {"R_en": 0.3, "k_t": 1e6, "phi_deg": 30.0, "v_i": 10.0}
    rows = [{**base, "alpha_1_deg": a, "tangential_damping": "rigid_body_per_impact", "target_unreachable": "nearest", "target_model": m}
            for m in ("stick", "with_cap") for a in angles]
    r = run_impacts(rows, fmu=fmu, workers=1)
    assert r.error.isna().all()
    stick, cap = r.iloc[:len(angles)].reset_index(drop=True), r.iloc[len(angles):].reset_index(drop=True)
    assert (stick.R_et_last < 0).all()
    for k, a in enumerate(angles):
        values = scan(fmu, {**base, "alpha_1_deg": a})
        target = rigid_body_target({**base, "alpha_1_deg": a})
        if values.max() >= target:
            assert cap.target_status[k] == "reached" and cap.R_et_last[k] == pytest.approx(target, abs=1e-7)
        else:
            # The rule's search may find a higher peak between the scan's points, never a lower one.
            step = np.max(np.abs(np.diff(values)))
            assert cap.target_status[k] == "nearest_above"
            assert values.max() - 1e-9 <= cap.R_et_last[k] <= values.max() + step
