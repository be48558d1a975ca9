//! The tangential damping rules (issue rules 1-4) and the design-chart map.
//! Tolerances: a solved zeta_t reproduces its target to 1e-10 absolute in eq. (19) (the
//! root is bisected to machine precision in zeta_t; 1e-10 leaves room for the slope of
//! eq. (19)) and in a simulated impact.

mod common;
use approx::assert_relative_eq;
use common::*;
use point_mass_impact::model::damping::*;
use point_mass_impact::model::formulas::*;
use point_mass_impact::model::*;

fn damping_choice(events: &[Event]) -> Option<PerImpactChoice> {
    events.iter().find_map(|e| match e {
        Event::DampingChoice { choice, .. } => Some(*choice),
        _ => None,
    })
}

#[test]
fn rule_1_given_uses_zeta_t() {
    let m = ContactModel::new(case(0.5, 0.37, 1.0), [0.0, 1.0], [0.0, 0.0]).unwrap();
    assert_eq!(m.tangential_oscillator().damping_ratio, 0.37);
}

#[test]
fn rule_3_hits_its_target_and_prefers_the_nearest_root() {
    for (zn, kr, target) in [
        (0.75, 1.0, 0.05),
        (0.36, 0.1, 0.0),
        (0.36, 0.1, 0.3),
        (0.2, 3.0, 0.1),
        (0.5, 5.0, -0.2),
        (0.9, 1.0, 0.05),
        (0.3, 12.0, 0.0),
    ] {
        let mut roots = Vec::new();
        for_each_root(zn, kr, target, |z| roots.push(z));
        assert!(
            !roots.is_empty(),
            "zeta_n {zn}, k_t/k_n {kr}, target {target}"
        );
        for &z in &roots {
            assert!((0.0..1.0).contains(&z));
            assert!(
                (sticking_tangential_ratio(kr, zn, z) - target).abs() <= 1e-10,
                "root {z}"
            );
        }
        for preferred in [0.0, 0.5, 0.99] {
            let z = solve_for_target(zn, kr, target, preferred).unwrap();
            let nearest = roots
                .iter()
                .copied()
                .min_by(|a, b| (a - preferred).abs().total_cmp(&(b - preferred).abs()))
                .unwrap();
            assert_eq!(z, nearest);
            // Simulated impact (phi = 90 deg: sticking, no gravity).
            let p = Parameters {
                tangential_damping: TangentialDamping::TargetRet,
                target_tangential_ratio: target,
                tangential_damping_ratio: preferred,
                ..case(zn, 0.0, kr)
            };
            let (rec, _) = impact(p, incoming(10.0, 30.0));
            assert!(
                (rec.tangential_ratio - target).abs() <= 1e-10,
                "simulated {}",
                rec.tangential_ratio
            );
        }
    }
}

/// All roots: the robust search finds every sign change a 400,000-point scan finds.
#[test]
fn rule_3_finds_all_roots() {
    for (zn, kr, target) in [
        (0.5, 5.0, 0.0),
        (0.3, 12.0, 0.0),
        (0.75, 1.0, 0.05),
        (0.1, 30.0, 0.0),
    ] {
        let n = 400_000;
        let mut brute = 0;
        let mut prev = sticking_tangential_ratio(kr, zn, 0.0) - target;
        for i in 1..n {
            let z = i as f64 / n as f64;
            let cur = sticking_tangential_ratio(kr, zn, z) - target;
            if (cur > 0.0) != (prev > 0.0) {
                brute += 1;
            }
            prev = cur;
        }
        let mut found = 0;
        for_each_root(zn, kr, target, |_| found += 1);
        assert!(brute >= 2, "a case with several roots");
        assert_eq!(found, brute, "zeta_n {zn}, k_t/k_n {kr}");
    }
}

/// The example: for R_en = 0.5 and k_t/k_n in {1, 0.5, 2/7} no zeta_t gives
/// R_et >= 0; the error states the reachable range and a ratio where it is reachable.
#[test]
fn rule_3_reports_an_unreachable_target() {
    let zn = damping_ratio_from_restitution(0.5);
    for kr in [1.0, 0.5, 2.0 / 7.0] {
        let err = solve_for_target(zn, kr, 0.0, 0.2).unwrap_err();
        assert!(err.range.max < 0.0, "max {}", err.range.max);
        // The range is the true range: a dense scan stays inside it and reaches its ends.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..100_000 {
            let r = sticking_tangential_ratio(kr, zn, i as f64 / 100_000.0);
            lo = lo.min(r);
            hi = hi.max(r);
        }
        assert!(
            lo >= err.range.min - 1e-12 && hi <= err.range.max + 1e-9,
            "{lo} {hi} {:?}",
            err.range
        );
        assert!((lo - err.range.min).abs() < 1e-6 && (hi - err.range.max).abs() < 1e-4);
        let suggested = err
            .suggested_stiffness_ratio
            .expect("a ratio that reaches 0");
        assert!(
            solve_for_target(zn, suggested, 0.0, 0.2).is_ok(),
            "the suggestion works"
        );
        let text = err.to_string();
        assert!(
            text.contains("reachable") && text.contains("k_t/k_n"),
            "{text}"
        );
        let p = Parameters {
            normal_restitution: 0.5,
            tangential_stiffness: 1.0e6 * kr,
            tangential_damping: TangentialDamping::TargetRet,
            target_tangential_ratio: 0.0,
            ..Parameters::default()
        };
        match ContactModel::new(p, [0.0, 0.0], [1.0, -1.0]) {
            Err(ModelError::Unreachable(e)) => assert_eq!(e.stiffness_ratio, kr),
            other => panic!("expected an unreachable-target error, got {other:?}"),
        }
    }
}

/// Rule 4: below the sliding threshold the target is 0 and the impact takes off along the
/// normal; above it the impact slides and reproduces eq. (7); an unreachable target falls
/// back to the nearest reachable R_et and says so.
#[test]
fn rule_4_rigid_body_per_impact() {
    // No sliding (phi = 90 deg): target 0 for every incidence.
    let p = Parameters {
        tangential_damping: TangentialDamping::RigidBodyPerImpact,
        ..case(0.36, 0.3, 0.1)
    };
    for alpha in [10.0, 30.0, 60.0] {
        let (rec, events) = impact(p, incoming(10.0, alpha));
        let choice = damping_choice(&events);
        // The start at (0,0) resolves at construction; the choice is in the state.
        assert!(choice.is_none());
        assert!(
            rec.tangential_ratio.abs() <= 1e-10,
            "alpha {alpha}: R_et {}",
            rec.tangential_ratio
        );
    }
    // A falling mass, so the touch-down happens while stepping and is reported.
    let p = Parameters {
        friction_angle: 20f64.to_radians(),
        tangential_stiffness: 5.0e7,
        ..p
    };
    let mu = p.friction_coefficient();
    for alpha in [20.0f64, 75.0] {
        let v = incoming(10.0, alpha);
        let mut model = ContactModel::new(p, [0.0, 1e-3], v).unwrap();
        let mut events = Vec::new();
        model
            .advance(0.05, [0.0, 0.0], &mut |e| events.push(*e))
            .unwrap();
        let choice = damping_choice(&events).expect("a choice at touch-down");
        let a1 = alpha.to_radians();
        let expected = RigidBodyCase::classify(mu, p.normal_restitution, a1).physical_ratio();
        assert_eq!(choice.target, expected);
        let rec = model.state().last_impact;
        if expected > 0.0 {
            assert_relative_eq!(rec.tangential_ratio, expected, max_relative = 1e-10);
        } else {
            assert!(rec.tangential_ratio.abs() < 0.2);
        }
    }
    // Unreachable: R_en = 0.5, k_t = k_n: the fallback is the top of the range.
    let p = Parameters {
        normal_restitution: 0.5,
        tangential_damping: TangentialDamping::RigidBodyPerImpact,
        ..Parameters::default()
    };
    let mut model = ContactModel::new(p, [0.0, 1e-3], incoming(10.0, 30.0)).unwrap();
    let mut events = Vec::new();
    model
        .advance(0.05, [0.0, 0.0], &mut |e| events.push(*e))
        .unwrap();
    let choice = damping_choice(&events).unwrap();
    let range = choice.fallback.expect("unreachable");
    assert_eq!(choice.target, 0.0);
    assert_eq!(choice.achieved, range.max);
    assert_eq!(model.state().tangential_damping_ratio, range.zeta_at_max);
    assert_relative_eq!(
        model.state().last_impact.tangential_ratio,
        range.max,
        max_relative = 1e-9
    );
}

#[test]
fn rebound_map_agrees_with_eq_19_and_the_region_rule() {
    let ratios: Vec<f64> = (0..40)
        .map(|i| 10f64.powf(-2.0 + i as f64 / 10.0))
        .collect();
    let zetas: Vec<f64> = (0..50).map(|i| i as f64 / 50.0).collect();
    let map = rebound_map(0.5, &ratios, &zetas);
    let zn = damping_ratio_from_restitution(0.5);
    let mut forward = 0;
    for (i, row) in map.iter().enumerate() {
        for (j, &r) in row.iter().enumerate() {
            assert_eq!(r, sticking_tangential_ratio(ratios[i], zn, zetas[j]));
            if r.abs() > 1e-12 {
                assert_eq!(
                    r > 0.0,
                    Region::predicts_forward_takeoff(ratios[i], zn, zetas[j])
                );
            }
            forward += usize::from(r >= 0.0);
        }
    }
    assert!(forward > 0 && forward < 40 * 50);
}

/// The outward walk of `suggest_stiffness_ratio` finds what a scan of the whole lattice
/// finds: the reachable lattice point nearest in log scale, the lower one on a tie.
#[test]
fn suggested_stiffness_ratio_is_the_nearest_reachable_lattice_point() {
    let exhaustive = |zn: f64, ratio: f64, target: f64| {
        let mut best: Option<(f64, f64)> = None;
        for i in 0..=320 {
            let r = 10f64.powf(-4.0 + i as f64 / 40.0);
            let range = reachable_range(zn, r);
            if target >= range.min && target <= range.max {
                let d = (r / ratio).ln().abs();
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, r));
                }
            }
        }
        best.map(|(_, r)| r)
    };
    let mut rng = Rng(7);
    let mut found = 0;
    for _ in 0..12 {
        let zn = rng.uniform(0.05, 0.95);
        let ratio = 10f64.powf(rng.uniform(-4.5, 4.5));
        let target = rng.uniform(-0.3, 0.5);
        let walk = suggest_stiffness_ratio(zn, ratio, target);
        assert_eq!(
            walk,
            exhaustive(zn, ratio, target),
            "zeta_n {zn}, k_t/k_n {ratio}, target {target}"
        );
        found += walk.is_some() as usize;
    }
    // Exact lattice points and the range's ends, where the tie rule matters.
    for ratio in [1e-4, 1e4, 1.0, 10f64.powf(-4.0 + 163.5 / 40.0)] {
        assert_eq!(
            suggest_stiffness_ratio(0.3, ratio, 0.05),
            exhaustive(0.3, ratio, 0.05)
        );
    }
    assert!(
        found >= 4,
        "too few reachable cases to test the walk: {found}"
    );
}
