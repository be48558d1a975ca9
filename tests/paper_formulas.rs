//! Every equation of MODEL.md against the code, and §7's cases by formula and by simulation.
//!
//! Tolerances: formula against formula (two algebraically equal forms) 1e-12 relative,
//! the rounding of a few dozen floating-point operations with exp/sin/tan; printed values
//! of MODEL.md to half a unit of their last digit; simulated impacts against the closed
//! forms 1e-10 (the event is located to machine precision, so what is left is the
//! rounding of the closed-form evaluation and of the root's location).

mod common;
use approx::assert_relative_eq;
use common::*;
use point_mass_impact::model::formulas::*;
use point_mass_impact::model::*;
use std::f64::consts::PI;

#[test]
fn eq_1_and_15_are_inverse_and_agree() {
    for i in 1..=200 {
        let r = i as f64 / 200.0;
        let zeta = damping_ratio_from_restitution(r);
        assert_relative_eq!(
            restitution_from_damping_ratio(zeta),
            r,
            max_relative = 1e-12
        );
        // Eq. (1): eta_n = zeta_n eta_0n.
        let (m, k) = (2.5, 3.0e5);
        let eta = normal_damping_coefficient(m, k, r);
        assert_relative_eq!(
            eta,
            zeta * 2.0 * (m * k).sqrt(),
            max_relative = 1e-12,
            epsilon = 1e-300
        );
    }
    assert_eq!(damping_ratio_from_restitution(1.0), 0.0);
}

#[test]
fn oscillator_definitions() {
    let o = Oscillator::new(4.0, 1.0e4, 0.3);
    assert_relative_eq!(o.natural_frequency, 50.0, max_relative = 1e-15);
    assert_relative_eq!(
        o.critical_damping,
        2.0 * (4.0f64 * 1.0e4).sqrt(),
        max_relative = 1e-15
    );
    assert_relative_eq!(o.damping, 0.3 * o.critical_damping, max_relative = 1e-15);
    assert_relative_eq!(o.decay_rate, o.damping / (2.0 * 4.0), max_relative = 1e-15);
    assert_relative_eq!(
        o.damped_frequency,
        (50.0f64 * 50.0 - o.decay_rate * o.decay_rate).sqrt(),
        max_relative = 1e-14
    );
}

/// Eqs. (2), (10)-(14): the simulated normal motion of a gravity-free impact follows the
/// closed form, lasts t_c = pi/omega_dn and leaves with R_en v_n,i.
#[test]
fn eqs_2_10_to_14_normal_motion_and_contact_time() {
    let p = case(0.75, 0.15, 1.0);
    let v = incoming(10.0, 30.0);
    assert_relative_eq!(v[0], 10.0 * (PI / 6.0).sin(), max_relative = 1e-15);
    assert_relative_eq!(v[1], -10.0 * (PI / 6.0).cos(), max_relative = 1e-15);
    let mut model = ContactModel::new(p, [0.0, 0.0], v).unwrap();
    let normal = *model.normal_oscillator();
    let tangential = *model.tangential_oscillator();
    let t_c = contact_time(&normal);
    assert_relative_eq!(t_c, PI / normal.damped_frequency, max_relative = 1e-15);
    let vn = -v[1];
    let n = 40;
    for i in 1..n {
        model
            .advance(t_c / n as f64, [0.0, 0.0], &mut |_| {})
            .unwrap();
        let t = model.state().time;
        let s = model.state();
        let scale = vn / normal.damped_frequency;
        assert!(
            (s.position[1] - normal_penetration(&normal, vn, t)).abs() <= 1e-12 * scale,
            "x3 at {i}"
        );
        assert!(
            (s.velocity[1] - normal_velocity(&normal, vn, t)).abs() <= 1e-12 * vn,
            "v3 at {i}"
        );
        // Eqs. (16)-(17), no slip (phi = 90 deg).
        let vt = v[0];
        assert!(
            (s.position[0] - tangential_displacement(&tangential, vt, t)).abs() <= 1e-12 * scale,
            "x1 at {i}"
        );
        assert!(
            (s.velocity[0] - tangential_velocity(&tangential, vt, t)).abs() <= 1e-12 * vt,
            "v1 at {i}"
        );
        assert_eq!(s.phase, Phase::Stick);
    }
    model.advance(t_c, [0.0, 0.0], &mut |_| {}).unwrap();
    let r = model.state().last_impact;
    assert_relative_eq!(r.duration, t_c, max_relative = 1e-12);
    // Eqs. (13)-(15).
    let r_en = (-normal.decay_rate * PI / normal.damped_frequency).exp();
    assert_relative_eq!(r_en, p.normal_restitution, max_relative = 1e-12);
    assert_relative_eq!(r.normal_ratio, r_en, max_relative = 1e-10);
}

/// MODEL.md §7: R_en, w and R_et by formula (both forms of eq. 19 and the direct oscillator
/// evaluation of eq. 18 with a concrete m and k_n), against the printed values, and by
/// simulating the impact.
#[test]
fn section_7_cases() {
    // (zeta_n, zeta_t, k_t/k_n, R_en, w, R_et) as printed in MODEL.md §7.
    let cases = [
        (0.70, 0.15, 1.0, 0.045988, 1.3844, -0.110259),
        (0.75, 0.15, 1.0, 0.028375, 1.4948, 0.066314),
        (0.36, 0.36, 0.1, 0.297526, 0.3162, 0.151627),
    ];
    for (zn, zt, kr, r_en_printed, w_printed, r_et_printed) in cases {
        let r_en = restitution_from_damping_ratio(zn);
        let w = frequency_ratio(kr, zn, zt);
        let r_et = sticking_tangential_ratio(kr, zn, zt);
        assert!((r_en - r_en_printed).abs() <= 0.5e-6, "R_en {r_en}");
        assert!((w - w_printed).abs() <= 0.5e-4, "w {w}");
        assert!((r_et - r_et_printed).abs() <= 0.5e-6, "R_et {r_et}");
        // Second form of eq. (19).
        assert_relative_eq!(
            sticking_tangential_ratio_from_restitution(kr, r_en, zt),
            r_et,
            max_relative = 1e-12
        );
        // Eq. (18) evaluated with dimensional oscillators.
        let (m, kn) = (3.0, 2.0e5);
        let normal = Oscillator::new(m, kn, zn);
        let tangential = Oscillator::new(m, kn * kr, zt);
        let t_c = contact_time(&normal);
        assert_relative_eq!(
            tangential_velocity(&tangential, 1.0, t_c),
            r_et,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            tangential.damped_frequency / normal.damped_frequency,
            w,
            max_relative = 1e-12
        );
        // Simulation.
        let (rec, _) = impact(case(zn, zt, kr), incoming(10.0, 30.0));
        assert_relative_eq!(rec.normal_ratio, r_en, max_relative = 1e-10);
        assert!(
            (rec.tangential_ratio - r_et).abs() <= 1e-10 * r_et.abs(),
            "simulated R_et {}",
            rec.tangential_ratio
        );
        // The reflection angle follows from the take-off velocity: tan a2 = v_t,r / v_n,r.
        assert_relative_eq!(
            rec.reflection_angle.tan(),
            r_et / r_en * (PI / 6.0).tan(),
            max_relative = 1e-9
        );
    }
}

/// §7 last row and rule 2: zeta_t = zeta_n with k_t = k_n gives R_et = -R_en (w = 1).
#[test]
fn equal_damping_and_stiffness_always_rebounds_backward() {
    for i in 1..=49 {
        let z = i as f64 / 50.0;
        assert_relative_eq!(frequency_ratio(1.0, z, z), 1.0, max_relative = 1e-15);
        assert_relative_eq!(
            sticking_tangential_ratio(1.0, z, z),
            -restitution_from_damping_ratio(z),
            max_relative = 1e-12
        );
    }
    for z in [0.1, 0.4, 0.75, 0.9] {
        let p = Parameters {
            tangential_damping: TangentialDamping::EqualToNormal,
            tangential_damping_ratio: 0.5,
            ..case(z, 0.0, 1.0)
        };
        let (rec, _) = impact(p, incoming(10.0, 30.0));
        assert_relative_eq!(
            rec.tangential_ratio,
            -p.normal_restitution,
            max_relative = 1e-10
        );
        assert!(
            rec.reflection_angle < 0.0,
            "rebounds toward the incident side"
        );
    }
}

/// Eq. (20) and (21a)-(21d): the region rule predicts the sign of eq. (19) everywhere.
#[test]
fn eqs_20_21_region_rule_predicts_the_sign() {
    let mut seen = [0usize; 5];
    for kr in [0.05, 0.1, 2.0 / 7.0, 0.5, 1.0, 2.0, 3.0, 5.0, 12.0] {
        for i in 0..=50 {
            for j in 0..=50 {
                let zn = i as f64 / 51.0;
                let zt = j as f64 / 51.0;
                let r = sticking_tangential_ratio(kr, zn, zt);
                if r.abs() < 1e-12 {
                    continue;
                }
                let bracket = rebound_bracket(kr, zn, zt);
                assert_eq!(r > 0.0, bracket > 0.0, "eq. (20) at {kr} {zn} {zt}");
                let predicted = Region::predicts_forward_takeoff(kr, zn, zt);
                assert_eq!(
                    predicted,
                    r > 0.0,
                    "eq. (21) at k_t/k_n {kr}, zeta_n {zn}, zeta_t {zt}, R_et {r}"
                );
                seen[Region::of(frequency_ratio(kr, zn, zt)) as usize - 1] += 1;
            }
        }
    }
    assert!(
        seen.iter().all(|&n| n > 0),
        "every region visited: {seen:?}"
    );
    assert_eq!(Region::of(0.0), Region::A);
    assert_eq!(Region::of(0.5), Region::B);
    assert_eq!(Region::of(1.0), Region::C);
    assert_eq!(Region::of(1.5), Region::D);
    assert_eq!(Region::of(2.0), Region::Periodic);
    // Eq. (22) is the (21a') form: f > 0 in region (a) is R_et > 0.
    assert!(
        table_function(0.1, 0.36, 0.36) > 0.0 && sticking_tangential_ratio(0.1, 0.36, 0.36) > 0.0
    );
}

/// Eqs. (3)-(7): a mass that slides through the whole contact takes off with the
/// rigid-body value; the case split of §2.
#[test]
fn eqs_3_to_7_full_sliding_reproduces_the_rigid_body_value() {
    let mut checked = 0;
    for (phi_deg, alpha_deg, zn) in [
        (10.0, 60.0, 0.3),
        (20.0, 70.0, 0.6),
        (5.0, 45.0, 0.1),
        (30.0, 80.0, 0.75),
    ] {
        let p = Parameters {
            friction_angle: f64::to_radians(phi_deg),
            tangential_stiffness: 5.0e7,
            ..case(zn, 0.2, 50.0)
        };
        let mu = p.friction_coefficient();
        let a1 = f64::to_radians(alpha_deg);
        assert!(a1.tan() > mu * (1.0 + p.normal_restitution));
        let (rec, events) = impact(p, incoming(10.0, alpha_deg));
        assert!(
            !events
                .iter()
                .any(|e| matches!(e, Event::SlipToStick { .. })),
            "slides through the whole contact"
        );
        let expected = rigid_body_tangential_ratio(mu, p.normal_restitution, a1);
        assert_relative_eq!(rec.tangential_ratio, expected, max_relative = 1e-10);
        assert!(
            matches!(RigidBodyCase::classify(mu, p.normal_restitution, a1), RigidBodyCase::Sliding(r) if (r - expected).abs() < 1e-15)
        );
        let vtr = rigid_body_takeoff_tangential_speed(10.0, mu, p.normal_restitution, a1);
        assert_relative_eq!(rec.takeoff_velocity[0], vtr, max_relative = 1e-10);
        // Eq. (B): tan a2 = (R_et/R_en) tan a1.
        assert_relative_eq!(
            rec.reflection_angle,
            sliding_reflection_angle(expected, p.normal_restitution, a1),
            max_relative = 1e-9
        );
        checked += 1;
    }
    assert_eq!(checked, 4);
    // The case split.
    let mu = 0.5f64;
    let r = 0.4;
    let critical = (mu * (1.0 + r)).atan();
    assert_eq!(
        RigidBodyCase::classify(mu, r, critical + 0.1).physical_ratio() > 0.0,
        true
    );
    assert!(
        matches!(RigidBodyCase::classify(mu, r, critical - 0.1), RigidBodyCase::NotFullyMobilised(v) if v < 0.0)
    );
    assert_eq!(
        RigidBodyCase::classify(mu, r, critical - 0.1).physical_ratio(),
        0.0
    );
    assert!(rigid_body_tangential_ratio(mu, r, critical).abs() < 1e-15);
    assert_eq!(
        RigidBodyCase::classify(f64::INFINITY, r, 0.5).physical_ratio(),
        0.0
    );
}

/// Condition (A): the tangential spring force never exceeds tan(phi) times the normal
/// spring force, and the tangential dashpot is off while slipping.
#[test]
fn condition_a_caps_the_spring_and_switches_the_dashpot_off() {
    let p = Parameters {
        friction_angle: 30f64.to_radians(),
        ..case(0.4, 0.3, 1.0)
    };
    let mut model = ContactModel::new(p, [0.0, 0.0], incoming(10.0, 25.0)).unwrap();
    let t_c = model.contact_time();
    let mu = p.friction_coefficient();
    let (mut slipping, mut sticking) = (0, 0);
    for _ in 0..400 {
        model.advance(t_c / 300.0, [0.0, 0.0], &mut |_| {}).unwrap();
        let f = model.contact_forces();
        let s = model.state();
        if !s.phase.in_contact() {
            continue;
        }
        assert!(f.tangential_spring.abs() <= mu * f.normal_spring.abs() * (1.0 + 1e-12) + 1e-9);
        if s.phase == Phase::Slip {
            slipping += 1;
            assert_eq!(f.tangential_dashpot, 0.0);
            assert_relative_eq!(
                f.tangential_spring.abs(),
                mu * f.normal_spring.abs(),
                max_relative = 1e-12,
                epsilon = 1e-9
            );
        } else {
            sticking += 1;
        }
    }
    assert!(slipping > 5 && sticking > 5, "{slipping} {sticking}");
}
