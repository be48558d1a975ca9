//! The explicit (DEM central-difference) scheme against the exact integrator.

mod common;
use common::*;
use point_mass_impact::model::*;

fn explicit(p: Parameters, dt: f64) -> Parameters {
    Parameters {
        integrator: Integrator::CentralDifference,
        explicit_step: dt,
        ..p
    }
}

fn error_at(p: Parameters, v: [f64; 2], t: f64, dt: f64) -> f64 {
    let mut exact = ContactModel::new(p, [0.0, 0.0], v).unwrap();
    exact.advance(t, [0.0, 0.0], &mut |_| {}).unwrap();
    let mut approx = ContactModel::new(explicit(p, dt), [0.0, 0.0], v).unwrap();
    approx.advance(t, [0.0, 0.0], &mut |_| {}).unwrap();
    let (a, b) = (exact.state(), approx.state());
    let l = 10.0 / exact.normal_oscillator().natural_frequency;
    let dx = (a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]) / l;
    let dv = (a.velocity[0] - b.velocity[0]).hypot(a.velocity[1] - b.velocity[1]) / 10.0;
    dx.max(dv)
}

/// Order 2: halving the step divides the error inside a sticking contact by 4. Measured
/// at 0.45 t_c with gravity and a slope (no event between 0 and the sample time, so the
/// scheme's own order shows; events decided at step ends cost accuracy, see below).
/// Accepted observed order: 1.8 to 2.2 over each of four halvings.
#[test]
fn converges_with_order_two() {
    let p = Parameters {
        gravity: 9.81,
        slope: 0.2,
        ..case(0.75, 0.15, 0.7)
    };
    let v = incoming(10.0, 30.0);
    let t_c = ContactModel::new(p, [0.0, 0.0], v).unwrap().contact_time();
    let errors: Vec<f64> = (0..5)
        .map(|k| error_at(p, v, 0.45 * t_c, t_c / 25.0 / 2f64.powi(k)))
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (1.8..=2.2).contains(&order),
            "order {order} from {errors:?}"
        );
    }
}

/// The take-off: the step-end contact decision adds an error of the order of the step
/// to the separation, so R_et converges, but at first order; the test states that and
/// prints the errors for BENCHMARKS.md.
#[test]
fn takeoff_converges_to_the_exact_value() {
    let p = case(0.75, 0.15, 1.0);
    let v = incoming(10.0, 30.0);
    let (exact, _) = impact(p, v);
    let t_c = ContactModel::new(p, [0.0, 0.0], v).unwrap().contact_time();
    let mut errors = Vec::new();
    for k in 0..6 {
        let dt = t_c / 50.0 / 2f64.powi(k);
        let (rec, _) = impact(explicit(p, dt), v);
        errors.push((rec.tangential_ratio - exact.tangential_ratio).abs());
        println!(
            "dt = t_c/{}: R_et {:.6} (exact {:.6}), R_en {:.6}",
            50 * 2usize.pow(k as u32),
            rec.tangential_ratio,
            exact.tangential_ratio,
            rec.normal_ratio
        );
    }
    assert!(errors[5] < errors[0] / 8.0, "{errors:?}");
    assert!(errors[5] < 0.01);
}

/// The default step is t_c / 50, and the explicit scheme keeps the energy bounded.
#[test]
fn default_step_and_energy() {
    let p = explicit(
        Parameters {
            gravity: 9.81,
            friction_angle: 0.5,
            ..case(0.5, 0.3, 1.0)
        },
        0.0,
    );
    let mut m = ContactModel::new(p, [0.0, 0.05], [1.0, -1.0]).unwrap();
    assert_eq!(m.explicit_step(), m.contact_time() / 50.0);
    let e0 = m.energy();
    let mut impacts = 0;
    m.advance(2.0, [0.0, 0.0], &mut |e| {
        impacts += usize::from(matches!(e, Event::Separation { .. }))
    })
    .unwrap();
    assert!(impacts >= 1);
    assert!(m.energy() < e0);
    assert!(m.state().phase.in_contact(), "settled");
}

/// A step shorter than 1e-12 explicit steps is that short step, not a whole explicit
/// step past its end (a review finding: h = 1e-15 s with dt = 1e-3 s moved the mass
/// 4.25 mm and took 1e-3 s of its velocity; every output reported OK). In free flight
/// the step is the parabola's: x1 = v1 h to rounding (4 ulps of the motion).
#[test]
fn a_step_shorter_than_the_explicit_step_is_taken_as_it_is() {
    for (dt, h) in [
        (1e-3, 1e-15),
        (1.0, 1e-13),
        (1e9, 1e-3),
        (1e-3, 1e-3 * (1.0 - 1e-13)),
    ] {
        let p = explicit(
            Parameters {
                gravity: 9.81,
                ..Parameters::default()
            },
            dt,
        );
        let mut m = ContactModel::new(p, [0.0, 1.0], [5.0, 0.0]).unwrap();
        m.advance(h, [0.0, 0.0], &mut |_| {}).unwrap();
        let s = m.state();
        approx::assert_relative_eq!(s.position[0], 5.0 * h, max_relative = 4.0 * f64::EPSILON);
        approx::assert_relative_eq!(s.velocity[0], 5.0);
        approx::assert_abs_diff_eq!(s.velocity[1], -9.81 * h, epsilon = 1e-15);
        assert_eq!(s.time, h);
    }
}
