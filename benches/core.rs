//! Benchmarks of the physics core (`cargo bench --bench core`). Not a test: it prints
//! timings, each also as a ratio to a baseline measured in the same run, for BENCHMARKS.md.
//!
//! Baseline: one evaluation of eq. (10), the closed-form normal penetration (one exp and
//! one sin), the unit of work the closed-form phases are built from.

use point_mass_impact::model::formulas::{self, restitution_from_damping_ratio};
use point_mass_impact::model::*;
use std::hint::black_box;
use std::time::Instant;

/// Time per call in nanoseconds: the fastest of 31 batches of about 20 ms. On a shared
/// machine other tenants only ever add time, so the minimum is the least disturbed
/// estimate (the median moved by up to 2x between runs here).
fn time_per_call(mut f: impl FnMut()) -> f64 {
    // Size a batch to about 20 ms.
    let mut n = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..n {
            f();
        }
        if t.elapsed().as_secs_f64() > 0.02 {
            break;
        }
        n *= 2;
    }
    let mut samples: Vec<f64> = (0..31)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / n as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[0]
}

fn paper_impact(params: Parameters) -> ContactModel {
    let a = 30f64.to_radians();
    ContactModel::new(params, [0.0, 0.0], [10.0 * a.sin(), -10.0 * a.cos()]).unwrap()
}

/// R_et of one impact from the prepared start, over 1.5 t_c.
fn impact_ratio(prepared: &ContactModel, t_c: f64) -> f64 {
    let mut m = *prepared;
    m.advance(1.5 * t_c, [0.0, 0.0], &mut |_| {}).unwrap();
    m.state().last_impact.tangential_ratio
}

/// Time of one complete impact from a copy of the prepared start.
fn time_impact(prepared: &ContactModel, t_c: f64) -> f64 {
    time_per_call(|| {
        black_box(impact_ratio(black_box(prepared), t_c));
    })
}

fn main() {
    let fig6 = Parameters::default();
    let normal = formulas::Oscillator::new(1.0, 1e6, 0.75);
    let baseline = time_per_call(|| {
        black_box(formulas::normal_penetration(
            black_box(&normal),
            black_box(8.66),
            black_box(1.3e-3),
        ));
    });

    let prepared = paper_impact(fig6);
    let t_c = prepared.contact_time();
    let impact = time_impact(&prepared, t_c);
    let exact_ret = impact_ratio(&prepared, t_c);
    let sliding = paper_impact(Parameters {
        friction_angle: 20f64.to_radians(),
        ..fig6
    });
    let impact_slip = time_impact(&sliding, t_c);
    let prepared_explicit = paper_impact(Parameters {
        integrator: Integrator::CentralDifference,
        ..fig6
    });
    let explicit = time_impact(&prepared_explicit, t_c);
    let explicit_ret = impact_ratio(&prepared_explicit, t_c);

    // A mass at rest on a slope (settled for 10 s), then steps of 1 ms.
    let resting_params = Parameters {
        gravity: 9.81,
        slope: 0.2,
        friction_angle: 0.6,
        normal_restitution: restitution_from_damping_ratio(0.3),
        ..fig6
    };
    let mut resting = ContactModel::new(resting_params, [0.0, 0.0], [0.0, 0.0]).unwrap();
    resting.advance(10.0, [0.0, 0.0], &mut |_| {}).unwrap();
    assert_eq!(resting.state().phase, Phase::Stick);
    let rest_step = time_per_call(|| {
        black_box(&mut resting)
            .advance(1e-3, [0.0, 0.0], &mut |_| {})
            .unwrap();
    });

    let mut flying = ContactModel::new(
        Parameters {
            gravity: 9.81,
            ..fig6
        },
        // High enough that all the calls of the benchmark (about 1e5 s of falling) stay
        // in the air.
        [0.0, 1e12],
        [1.0, 0.0],
    )
    .unwrap();
    let flight_step = time_per_call(|| {
        black_box(&mut flying)
            .advance(1e-3, [0.0, 0.0], &mut |_| {})
            .unwrap();
    });
    assert_eq!(flying.state().phase, Phase::Flight, "still flying");

    // The same free-flight step through the C ABI (fmi2DoStep), to show the FMI overhead.
    let fmi_step = fmi_do_step_time();

    println!("| what | ns per call | ratio to baseline |");
    println!("|---|---:|---:|");
    let row = |name: &str, ns: f64| println!("| {name} | {ns:.1} | {:.2} |", ns / baseline);
    row("baseline: one evaluation of eq. (10) (exp + sin)", baseline);
    row(
        "one complete impact, exact (Fig. 6 case, no sliding)",
        impact,
    );
    row(
        "one complete impact, exact, sliding (phi = 20 deg)",
        impact_slip,
    );
    row(
        "one complete impact, central difference at t_c/50",
        explicit,
    );
    row("one 1 ms step of a resting contact, exact", rest_step);
    row("one 1 ms step of free flight, exact", flight_step);
    row(
        "one 1 ms fmi2DoStep of free flight through the C ABI",
        fmi_step,
    );
    scenario_table(baseline);
    println!();
    println!(
        "R_et of the Fig. 6 impact: exact {exact_ret:.6}, central difference at t_c/50 {explicit_ret:.6} (error {:.2e}, {:.1} %)",
        (explicit_ret - exact_ret).abs(),
        100.0 * (explicit_ret - exact_ret).abs() / exact_ret.abs()
    );
}

/// The scenarios of the C-ABI driver (benches/c_abi.rs) on the core, each started from
/// its given state (not settled first): ns per step over whole runs of 3000 steps.
fn scenario_table(baseline: f64) {
    let (m, kn, g) = (10.0, 1e6, 9.81);
    let base = Parameters {
        mass: m,
        normal_stiffness: kn,
        tangential_stiffness: 3e5,
        normal_restitution: 0.5,
        tangential_damping_ratio: 0.3,
        friction_angle: 0.6,
        gravity: g,
        ..Parameters::default()
    };
    let rest = |theta: f64| -m * g * f64::to_radians(theta).cos() / kn;
    let slope = |deg: f64| Parameters {
        slope: f64::to_radians(deg),
        ..base
    };
    let cases: [(&str, Parameters, [f64; 2], [f64; 2]); 7] = [
        (
            "free flight (x3 = 100 m, falling)",
            base,
            [0.0, 100.0],
            [0.0, 0.0],
        ),
        (
            "resting on a level plane",
            base,
            [0.0, rest(0.0)],
            [0.0, 0.0],
        ),
        (
            "settling on a 20 deg slope",
            slope(20.0),
            [0.0, rest(20.0)],
            [0.0, 0.0],
        ),
        (
            "steady slide down a 40 deg slope",
            slope(40.0),
            [0.0, rest(40.0)],
            [1.0, 0.0],
        ),
        (
            "R_en = 0.9 ball dropped from 1 m",
            Parameters {
                normal_restitution: 0.9,
                ..base
            },
            [0.0, 1.0],
            [0.0, 0.0],
        ),
        (
            "R_en = 0.5 ball dropped from 1 m, comes to rest",
            base,
            [0.0, 1.0],
            [0.0, 0.0],
        ),
        (
            "1 m above a 10 deg slope, v1 = 2 m/s",
            slope(10.0),
            [0.0, 1.0],
            [2.0, 0.0],
        ),
    ];
    println!();
    println!(
        "Scenarios from their given states (ns per step over runs of 3000 steps; ratio to the baseline):"
    );
    println!(
        "| scenario | exact, H = 1e-3 s | exact, H = 1e-4 s | central difference, H = 1e-3 s | central difference, H = 1e-4 s |"
    );
    println!("|---|---:|---:|---:|---:|");
    for (name, params, x, v) in cases {
        print!("| {name} |");
        for integrator in [Integrator::Exact, Integrator::CentralDifference] {
            let start = ContactModel::new(
                Parameters {
                    integrator,
                    ..params
                },
                x,
                v,
            )
            .unwrap();
            for h in [1e-3, 1e-4] {
                let ns = time_per_call(|| {
                    let mut model = black_box(start);
                    for _ in 0..3000 {
                        model.advance(h, [0.0, 0.0], &mut |_| {}).unwrap();
                    }
                    black_box(&model);
                }) / 3000.0;
                print!(" {ns:.1} ({:.2}) |", ns / baseline);
            }
        }
        println!();
    }
}

fn fmi_do_step_time() -> f64 {
    use point_mass_impact::fmi::ffi::*;
    let cb = point_mass_impact::fmi::ffi::testing::callbacks(
        point_mass_impact::fmi::ffi::testing::discard,
        std::ptr::null_mut(),
    );
    let guid = std::ffi::CString::new(point_mass_impact::fmi::description::guid()).unwrap();
    unsafe {
        let c = fmi2Instantiate(
            c"bench".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        fmi2EnterInitializationMode(c);
        fmi2SetReal(c, [9u32, 21].as_ptr(), 2, [9.81, 1e12].as_ptr());
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        let mut t = 0.0;
        let ns = time_per_call(|| {
            assert_eq!(fmi2DoStep(c, t, 1e-3, 1), 0);
            t += 1e-3;
        });
        fmi2FreeInstance(c);
        ns
    }
}
