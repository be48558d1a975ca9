//! The force-zero end of contact (`separation = force`): the closed-form restitution and
//! its inversion against simulation, R_en achieved, eq. (19)'s family at the force-zero
//! instant, rules 3 and 4 under both rules, full sliding, and what must not change.
//!
//! Tolerances: the exact integrator locates the separation to machine precision, so
//! simulated ratios agree with the closed forms to 1e-10 (the closed forms' own rounding
//! is ~1e-15; the rest is the state update across the contact). The inversion is a
//! bisection to the last bit: 1e-12.
#![allow(non_snake_case)] // R_en, R_et: the paper's names

mod common;
use common::*;
use point_mass_impact::model::damping::*;
use point_mass_impact::model::formulas::*;
use point_mass_impact::model::params::FORCE_ZERO_RESTITUTION_FLOOR;
use point_mass_impact::model::*;

fn force(p: Parameters) -> Parameters {
    Parameters {
        separation: Separation::Force,
        ..p
    }
}

#[test]
fn the_closed_form_restitution_equals_simulation() {
    for zn in [0.01, 0.1, 0.3, 0.5, 0.7, 1.0 / 2f64.sqrt(), 0.75, 0.9, 0.99] {
        for (m, kn) in [(1.0, 1e6), (0.1, 1e4), (50.0, 1e7)] {
            // eq1 makes zeta_n the one of eq. (15) for R_en: the force-zero restitution differs.
            let p = Parameters {
                mass: m,
                normal_stiffness: kn,
                tangential_stiffness: kn,
                normal_damping: NormalDamping::Eq1,
                friction_angle: std::f64::consts::FRAC_PI_2,
                ..force(case(zn, 0.2, 1.0))
            };
            let (r, _) = impact(p, incoming(10.0, 30.0));
            let expected = force_zero_restitution(zn);
            assert!(
                (r.normal_ratio - expected).abs() <= 1e-10,
                "zeta_n {zn}, m {m}: {} vs {expected}",
                r.normal_ratio
            );
            let wdn = (kn / m).sqrt() * (1.0 - zn * zn).sqrt();
            let t_f = force_zero_angle(zn) / wdn;
            assert!(
                (r.duration - t_f).abs() <= 1e-10 * t_f,
                "zeta_n {zn}: t_c {} vs {t_f}",
                r.duration
            );
            // t_f is where k_n x3 + eta_n x3' = 0: the contact ended at zero force.
            let model = ContactModel::new(p, [0.0, 0.0], incoming(10.0, 30.0)).unwrap();
            assert!((model.contact_time() - t_f).abs() <= 1e-12 * t_f);
        }
    }
    // The two branches of the angle meet at zeta = 1/sqrt(2) (pi/2), and zeta = 0 is the overlap end.
    assert!((force_zero_angle(1.0 / 2f64.sqrt()) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert_eq!(force_zero_angle(0.0), std::f64::consts::PI);
    // Schwager and Poeschel's value at critical damping is the floor, exp(-2).
    assert!((force_zero_restitution(1.0 - 1e-12) - FORCE_ZERO_RESTITUTION_FLOOR).abs() < 1e-5);
    assert_eq!(FORCE_ZERO_RESTITUTION_FLOOR, (-2.0f64).exp());
}

#[test]
fn the_inversion_round_trips_and_refuses_what_it_cannot_reach() {
    let mut prev = 1.0;
    for i in 0..=990 {
        let zn = i as f64 / 1000.0;
        let r = force_zero_restitution(zn);
        assert!(r < prev || i == 0, "monotone at zeta_n {zn}");
        prev = r;
        let back = damping_ratio_from_force_zero_restitution(r).unwrap();
        assert!((back - zn).abs() <= 1e-12, "zeta_n {zn}: {back}");
    }
    assert_eq!(damping_ratio_from_force_zero_restitution(1.0), Some(0.0));
    for bad in [FORCE_ZERO_RESTITUTION_FLOOR, 0.1, 0.0, -0.5, 1.5, f64::NAN] {
        assert_eq!(
            damping_ratio_from_force_zero_restitution(bad),
            None,
            "{bad}"
        );
    }
}

#[test]
fn force_mode_achieves_R_en() {
    for r_en in [0.1354, 0.14, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0] {
        for (m, kn) in [(1.0, 1e6), (0.1, 1e4), (50.0, 1e7), (3.0, 2e5)] {
            let p = force(Parameters {
                mass: m,
                normal_stiffness: kn,
                tangential_stiffness: 0.3 * kn,
                normal_restitution: r_en,
                ..Parameters::default()
            });
            let (r, _) = impact(p, incoming(7.0, 20.0));
            assert!(
                (r.normal_ratio - r_en).abs() <= 1e-10,
                "R_en {r_en}, m {m}, k_n {kn}: {}",
                r.normal_ratio
            );
        }
    }
}

#[test]
fn out_of_range_R_en_under_force_names_the_reachable_range() {
    for r_en in [0.028375, 0.1, FORCE_ZERO_RESTITUTION_FLOOR] {
        let err = ContactModel::new(
            force(Parameters {
                normal_restitution: r_en,
                ..Parameters::default()
            }),
            [0.0; 2],
            [0.0; 2],
        )
        .unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("restitution coefficient")
                && text.contains("(0.135335, 1]")
                && text.contains("NormalDamping::Eq1"),
            "{text}"
        );
    }
    // The same values are fine under overlap, and under force with eq1.
    let p = Parameters::default();
    assert!(ContactModel::new(p, [0.0; 2], [0.0; 2]).is_ok());
    assert!(
        ContactModel::new(
            force(Parameters {
                normal_damping: NormalDamping::Eq1,
                ..p
            }),
            [0.0; 2],
            [0.0; 2]
        )
        .is_ok()
    );
}

#[test]
fn sticking_R_et_is_eq19_at_the_force_zero_instant() {
    let mut rng = Rng(11);
    for _ in 0..200 {
        let r_en = rng.uniform(0.14, 0.99);
        let zt = rng.uniform(0.0, 0.95);
        let kr = 10f64.powf(rng.uniform(-1.5, 1.0));
        let p = force(Parameters {
            normal_restitution: r_en,
            tangential_damping_ratio: zt,
            tangential_stiffness: 1e6 * kr,
            ..Parameters::default()
        });
        let (r, _) = impact(p, incoming(rng.uniform(1.0, 15.0), rng.uniform(1.0, 80.0)));
        let zn = damping_ratio_from_force_zero_restitution(r_en).unwrap();
        let expected = sticking_tangential_ratio_for(kr, NormalContact::force(zn), zt);
        assert!(
            (r.tangential_ratio - expected).abs() <= 1e-10,
            "R_en {r_en}, zeta_t {zt}, k {kr}: {} vs {expected}",
            r.tangential_ratio
        );
        // Eq. (22)'s f keeps its sign rule with w = omega_dt t_c / pi.
        let w = frequency_ratio_for(kr, NormalContact::force(zn), zt);
        let wt = (1e6 * kr).sqrt() * (1.0 - zt * zt).sqrt();
        let t_c = ContactModel::new(p, [0.0; 2], [0.0; 2])
            .unwrap()
            .contact_time();
        assert!((w - wt * t_c / std::f64::consts::PI).abs() <= 1e-12 * w.max(1.0));
        if zt > 0.0 && expected.abs() > 1e-9 {
            assert_eq!(
                expected > 0.0,
                Region::predicts_forward_takeoff_for(kr, NormalContact::force(zn), zt),
                "w {w}"
            );
        }
    }
}

#[test]
fn rule_3_hits_its_target_under_both_rules() {
    for separation in [Separation::Overlap, Separation::Force] {
        for (r_en, kr, target) in [
            (0.3, 0.1, 0.05),
            (0.5, 0.1, 0.0),
            (0.2, 0.3, 0.1),
            (0.9, 0.05, 0.2),
            (0.15, 1.0, 0.02),
        ] {
            let p = Parameters {
                normal_restitution: r_en,
                tangential_stiffness: 1e6 * kr,
                tangential_damping: TangentialDamping::TargetRet,
                target_tangential_ratio: target,
                separation,
                ..Parameters::default()
            };
            match ContactModel::new(p, [0.0; 2], [0.0; 2]) {
                Ok(_) => {
                    let (r, _) = impact(p, incoming(10.0, 30.0));
                    assert!(
                        (r.tangential_ratio - target).abs() <= 1e-10,
                        "{separation:?} {r_en} {kr} {target}: {}",
                        r.tangential_ratio
                    );
                }
                Err(ModelError::Unreachable(e)) => {
                    // Then the range, checked against a dense scan, must really miss the target.
                    let zn = ContactModel::new(
                        Parameters {
                            tangential_damping: TangentialDamping::Given,
                            ..p
                        },
                        [0.0; 2],
                        [0.0; 2],
                    )
                    .unwrap()
                    .normal_contact();
                    let hit = (0..20000).any(|i| {
                        let z = i as f64 / 20000.0;
                        (sticking_tangential_ratio_for(kr, zn, z) - target).signum()
                            != (sticking_tangential_ratio_for(
                                kr,
                                zn,
                                (i + 1) as f64 / 20000.0 * 0.99995,
                            ) - target)
                                .signum()
                    });
                    assert!(
                        !hit,
                        "{separation:?} {r_en} {kr} {target}: refused but reachable ({e})"
                    );
                }
                Err(e) => panic!("{e}"),
            }
        }
    }
    // At least the force end reaches a case the overlap end does not, and the other way round.
    let reach = |sep, r_en: f64, kr: f64, target: f64| {
        let n = if sep == Separation::Force {
            NormalContact::force(damping_ratio_from_force_zero_restitution(r_en).unwrap())
        } else {
            NormalContact::overlap(damping_ratio_from_restitution(r_en))
        };
        nearest_root(n, kr, target, 0.2).is_some()
    };
    assert!((0..50).any(|i| {
        let t = -0.5 + i as f64 * 0.03;
        reach(Separation::Force, 0.3, 1.0, t) != reach(Separation::Overlap, 0.3, 1.0, t)
    }));
}

#[test]
fn rule_4_in_full_sliding_follows_eq7_under_overlap_and_the_spring_impulse_under_force() {
    let phi = 0.3f64;
    for separation in [Separation::Overlap, Separation::Force] {
        for r_en in [0.2, 0.5, 0.8] {
            for alpha in [50.0, 65.0, 80.0] {
                // k_t = k_n: the spring slips from touch-down when tan(alpha_1) > tan(phi).
                let p = Parameters {
                    normal_restitution: r_en,
                    tangential_damping: TangentialDamping::RigidBodyPerImpact,
                    friction_angle: phi,
                    separation,
                    ..Parameters::default()
                };
                let (r, _) = impact(p, incoming(10.0, alpha));
                let model = ContactModel::new(p, [0.0; 2], [0.0; 2]).unwrap();
                let a = f64::to_radians(alpha);
                let expected = full_sliding_tangential_ratio(phi.tan(), model.normal_contact(), a);
                assert!(expected > 0.0);
                assert!(
                    (r.tangential_ratio - expected).abs() <= 1e-10,
                    "{separation:?} R_en {r_en} alpha {alpha}: {} vs {expected}",
                    r.tangential_ratio
                );
                let eq7 = rigid_body_tangential_ratio(phi.tan(), r_en, a);
                if separation == Separation::Overlap {
                    assert!((expected - eq7).abs() <= 1e-15);
                } else {
                    // The spring carries less than the whole normal impulse: less friction, more R_et.
                    assert!(
                        dashpot_impulse_share(model.normal_contact()) > 0.0 && expected > eq7,
                        "R_en {r_en} alpha {alpha}: {expected} vs eq. (7) {eq7}"
                    );
                }
            }
        }
    }
}

/// The overlap end and its formulas give, bit for bit, what they gave before the force
/// end was generalised (values recorded from the previous version of the code).
#[test]
fn the_overlap_values_are_unchanged_to_the_bit() {
    let cases = [
        (
            (0.70, 0.15, 1.0),
            [
                0x3fa78bba3528911e_u64,
                0xbfbc39f65e9a71a6,
                0x3f7204ccff87e904,
            ],
        ),
        (
            (0.75, 0.15, 1.0),
            [0x3f9d0e73a93abb96, 0x3fb0f9ef65852304, 0x3f73745c38a87b48],
        ),
        (
            (0.36, 0.36, 0.1),
            [0x3fd30aac7ca7d486, 0x3fc3688553f0b104, 0x3f6b95e14f1eb8ff],
        ),
    ];
    for ((zn, zt, kr), bits) in cases {
        let mut m =
            ContactModel::new(case(zn, zt, kr), [0.0; 2], [5.0, -8.660254037844386]).unwrap();
        m.advance(0.02, [0.0; 2], &mut |_| {}).unwrap();
        let r = m.state().last_impact;
        assert_eq!(
            [
                r.normal_ratio.to_bits(),
                r.tangential_ratio.to_bits(),
                r.duration.to_bits()
            ],
            bits,
            "({zn}, {zt}, {kr})"
        );
    }
    let table = [
        ((0.75, 0.15), [0xc04b085959edef0e_u64, 0x3fb0f9ef658522e5]),
        ((0.30, 0.90), [0xc01b72e7e7fb4926, 0xbfb940258209a089]),
        ((0.99, 0.01), [0x4058ed6c0e859da2, 0xbfe88ef6f4b4ab50]),
    ];
    for ((zn, zt), bits) in table {
        assert_eq!(
            [
                table_function(1.0, zn, zt).to_bits(),
                sticking_tangential_ratio(1.0, zn, zt).to_bits()
            ],
            bits
        );
    }
}

/// `normal_damping = eq1` with `separation = force` integrates as the force mode did
/// before (values recorded from the previous version; the table: R_en_last
/// 0.194173, R_et_last -0.491598 for `given`, 0.522597 for `rigid_body_per_impact` at
/// phi = 20 deg, which slides throughout). Rule 3 is the exception by design: it used to
/// pick zeta_t from the overlap eq. (19) (R_et_last -0.443785 for a target of 0.05); it
/// now solves the force end, where 0.05 is out of reach at k_t = k_n, and says so.
#[test]
fn eq1_with_force_reproduces_the_previous_force_mode() {
    let base = Parameters {
        separation: Separation::Force,
        normal_damping: NormalDamping::Eq1,
        ..Parameters::default()
    };
    let cases = [
        (base, 0xbfdf76570a5b2652_u64),
        (
            Parameters {
                tangential_damping: TangentialDamping::RigidBodyPerImpact,
                friction_angle: 20f64.to_radians(),
                ..base
            },
            0x3fe0b91ce7183c00,
        ),
    ];
    for (p, r_et) in cases {
        let mut m = ContactModel::new(p, [0.0; 2], [5.0, -8.660254037844386]).unwrap();
        m.advance(0.02, [0.0; 2], &mut |_| {}).unwrap();
        let r = m.state().last_impact;
        assert_eq!(
            r.normal_ratio.to_bits(),
            0x3fc8daa6d1ce15b8,
            "R_en_last 0.194173"
        );
        assert_eq!(r.duration.to_bits(), 0x3f61e6ff10692af5);
        assert_eq!(r.tangential_ratio.to_bits(), r_et);
    }
    let rule3 = Parameters {
        tangential_damping: TangentialDamping::TargetRet,
        target_tangential_ratio: 0.05,
        ..base
    };
    match ContactModel::new(rule3, [0.0; 2], [0.0; 2]) {
        Err(ModelError::Unreachable(e)) => {
            assert!(e.range.max < 0.05, "{e}");
            let ratio = e
                .suggested_stiffness_ratio
                .expect("a ratio that reaches it");
            let reaching = Parameters {
                tangential_stiffness: 1e6 * ratio,
                ..rule3
            };
            let (r, _) = impact(reaching, [5.0, -8.660254037844386]);
            assert!(
                (r.tangential_ratio - 0.05).abs() <= 1e-10,
                "{}",
                r.tangential_ratio
            );
        }
        other => panic!("expected the target to be out of reach at the force end: {other:?}"),
    }
}

/// The Fig. 6 case under `force` with `restitution` (the default): R_en and the
/// rules now do what they say.
#[test]
fn the_fig6_case_under_force_does_what_it_says() {
    let p = force(Parameters {
        normal_restitution: 0.3,
        ..Parameters::default()
    });
    let (r, _) = impact(p, incoming(10.0, 30.0));
    assert!((r.normal_ratio - 0.3).abs() <= 1e-10);
    let target = force(Parameters {
        normal_restitution: 0.3,
        tangential_stiffness: 1e5,
        tangential_damping: TangentialDamping::TargetRet,
        target_tangential_ratio: 0.2,
        ..Parameters::default()
    });
    let (r, _) = impact(target, incoming(10.0, 30.0));
    assert!(
        (r.tangential_ratio - 0.2).abs() <= 1e-10,
        "{}",
        r.tangential_ratio
    );
}
