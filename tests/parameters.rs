//! Every invalid parameter gives its error, naming the parameter, the value and the range.

use point_mass_impact::model::*;
use std::f64::consts::FRAC_PI_2;

type Setter = fn(&mut Parameters, f64);

const CASES: [(&str, Setter, &[f64]); 10] = [
    ("m", |p, v| p.mass = v, &[0.0, -1.0]),
    ("k_n", |p, v| p.normal_stiffness = v, &[0.0, -5.0]),
    ("k_t", |p, v| p.tangential_stiffness = v, &[0.0, -5.0]),
    (
        "R_en",
        |p, v| p.normal_restitution = v,
        &[0.0, -0.1, 1.0000001, 2.0],
    ),
    (
        "zeta_t",
        |p, v| p.tangential_damping_ratio = v,
        &[-0.01, 1.0, 1.5],
    ),
    (
        "R_et_target",
        |p, v| p.target_tangential_ratio = v,
        &[-1.01, 1.01],
    ),
    (
        "phi",
        |p, v| p.friction_angle = v,
        &[-0.01, FRAC_PI_2 + 1e-9],
    ),
    ("g", |p, v| p.gravity = v, &[-9.81]),
    ("theta", |p, v| p.slope = v, &[FRAC_PI_2, -FRAC_PI_2, 2.0]),
    ("dt_explicit", |p, v| p.explicit_step = v, &[-1e-6]),
];

#[test]
fn defaults_are_valid_and_are_the_fig_6_case() {
    let p = Parameters::default();
    p.validate().unwrap();
    assert!((formulas::damping_ratio_from_restitution(p.normal_restitution) - 0.75).abs() < 1e-14);
    assert_eq!(p.tangential_damping_ratio, 0.15);
    assert_eq!(p.tangential_stiffness, p.normal_stiffness);
    assert_eq!(p.friction_angle, FRAC_PI_2);
    assert_eq!(p.gravity, 0.0);
}

#[test]
fn every_invalid_value_is_refused_by_name() {
    let mut count = 0;
    for (name, set, bad) in CASES {
        for &v in bad
            .iter()
            .chain(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY])
        {
            let mut p = Parameters::default();
            set(&mut p, v);
            let err = p.validate().expect_err(name);
            assert_eq!(err.name, name);
            assert!(err.value.to_bits() == v.to_bits() || (v.is_nan() && err.value.is_nan()));
            let text = err.to_string();
            assert!(text.contains(name) && text.contains(err.range), "{text}");
            match ContactModel::new(p, [0.0, 1.0], [0.0, 0.0]) {
                Err(ModelError::Parameter(e)) => assert_eq!(e.name, name),
                other => panic!("{name} = {v}: {other:?}"),
            }
            count += 1;
        }
    }
    assert!(count > 40);
}

#[test]
fn boundary_values_are_accepted() {
    for (set, v) in [
        (CASES[3].1, 1.0),
        (CASES[4].1, 0.0),
        (CASES[5].1, -1.0),
        (CASES[5].1, 1.0),
        (CASES[6].1, 0.0),
        (CASES[6].1, FRAC_PI_2),
        (CASES[7].1, 0.0),
        (CASES[9].1, 0.0),
    ] {
        let mut p = Parameters::default();
        set(&mut p, v);
        p.validate().unwrap();
    }
}

#[test]
fn non_finite_start_values_and_steps_are_refused() {
    let p = Parameters::default();
    for (x, v) in [
        ([f64::NAN, 0.0], [0.0, 0.0]),
        ([0.0, 0.0], [0.0, f64::INFINITY]),
    ] {
        assert!(matches!(
            ContactModel::new(p, x, v),
            Err(ModelError::NonFiniteStart { .. })
        ));
    }
    let mut m = ContactModel::new(p, [0.0, 1.0], [0.0, 0.0]).unwrap();
    let before = *m.state();
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(m.advance(h, [0.0, 0.0], &mut |_| {}), Err(StepError::BadStep(x)) if x.to_bits() == h.to_bits())
        );
    }
    assert!(matches!(
        m.advance(1.0, [f64::NAN, 0.0], &mut |_| {}),
        Err(StepError::BadForce(_))
    ));
    assert_eq!(*m.state(), before, "a refused step changes nothing");
}
