//! The exact integrator's dynamics: step-split invariance, energy, rest and sliding on a
//! slope, grazing and zero-speed touch-downs, bounces to rest, any step size, the force
//! separation criterion, and an independent check of the closed form.

mod common;
use approx::assert_relative_eq;
use common::*;
use point_mass_impact::model::*;

/// As `random_params`, out to the edges of the allowed ranges: R_en down to 1e-6
/// (zeta_n near 1), zeta_t up to 0.9999, k_t/k_n from 1e-3 to 1e3.
fn extreme_params(rng: &mut Rng) -> Parameters {
    let p = random_params(rng);
    reachable_normal_damping(Parameters {
        normal_restitution: 10f64.powf(rng.uniform(-6.0, 0.0)),
        tangential_damping_ratio: rng.uniform(0.0, 0.9999),
        tangential_stiffness: p.normal_stiffness * 10f64.powf(rng.uniform(-3.0, 3.0)),
        ..p
    })
}

fn random_start(rng: &mut Rng) -> ([f64; 2], [f64; 2]) {
    let speed = rng.uniform(0.1, 15.0);
    let alpha = rng.uniform(0.0, 85.0);
    let v = incoming(speed, alpha);
    let sign = rng.pick(&[1.0, -1.0]);
    let height = rng.uniform(0.0, 0.05);
    ([0.0, rng.pick(&[0.0, height])], [sign * v[0], v[1]])
}

fn state_distance(a: &State, b: &State, model: &ContactModel) -> f64 {
    // Relative to the impact's length and speed scales.
    let v = a.velocity[0]
        .hypot(a.velocity[1])
        .max(b.velocity[0].hypot(b.velocity[1]))
        .max(1e-3);
    let l = v / model.normal_oscillator().natural_frequency;
    let dx = (a.position[0] - b.position[0])
        .abs()
        .max((a.position[1] - b.position[1]).abs())
        / l.max(a.position[0].abs()).max(a.position[1].abs());
    let dv = (a.velocity[0] - b.velocity[0])
        .abs()
        .max((a.velocity[1] - b.velocity[1]).abs())
        / v;
    dx.max(dv)
}

/// Advancing by H gives the same state however H is cut (1e-12 relative): 300 random
/// cases, each cut into 1 to 200 random pieces.
#[test]
fn step_split_invariance() {
    let mut rng = Rng(7);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let p = random_params(&mut rng);
        let (x, v) = random_start(&mut rng);
        let f1 = rng.uniform(-5.0, 5.0);
        let f3 = rng.uniform(-20.0, 5.0);
        let force = [f1, rng.pick(&[0.0, f3])];
        let mut one = ContactModel::new(p, x, v).unwrap();
        let mut many = one.clone();
        let h = one.contact_time() * rng.uniform(0.5, 6.0);
        one.advance(h, force, &mut |_| {}).unwrap();
        let pieces = 1 + (rng.next_u64() % 200) as usize;
        let mut cuts: Vec<f64> = (0..pieces - 1).map(|_| rng.uniform(0.0, h)).collect();
        cuts.push(0.0);
        cuts.push(h);
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            if w[1] > w[0] {
                many.advance(w[1] - w[0], force, &mut |_| {}).unwrap();
            }
        }
        let (a, b) = (one.state(), many.state());
        assert_eq!(a.phase, b.phase, "{p:?}");
        assert_eq!(a.impact_count, b.impact_count, "{p:?}");
        let d = state_distance(a, b, &one);
        worst = worst.max(d);
        assert!(
            d <= 1e-12,
            "relative difference {d:e} for {p:?} from {x:?} {v:?} in {pieces} pieces"
        );
    }
    println!("worst relative difference {worst:e}");
}

/// Energy never increases without external work: 10,000 seeded random cases (stick,
/// slip, slopes, bounces, both separation criteria) over the whole allowed parameter
/// ranges, checked after every one of 20 steps. (This is how the two separation
/// regressions below were found.)
#[test]
fn energy_never_increases() {
    let mut rng = Rng(2026);
    let mut contacts = 0;
    let mut slips = 0;
    for case in 0..10_000 {
        let p = extreme_params(&mut rng);
        let (x, v) = random_start(&mut rng);
        let mut model = ContactModel::new(p, x, v).unwrap();
        let h = model.contact_time() * rng.uniform(0.05, 1.0);
        let mut e_prev = model.energy();
        let scale = e_prev
            .abs()
            .max(0.5 * p.mass * (v[0] * v[0] + v[1] * v[1]))
            .max(1e-9);
        for _ in 0..20 {
            model
                .advance(h, [0.0, 0.0], &mut |e| {
                    if matches!(e, Event::StickToSlip { .. }) {
                        slips += 1;
                    }
                })
                .unwrap();
            let e = model.energy();
            assert!(
                e <= e_prev + 1e-12 * scale,
                "case {case}: energy rose by {:e} ({p:?})",
                e - e_prev
            );
            e_prev = e;
        }
        contacts +=
            model.state().impact_count as usize + usize::from(model.state().phase.in_contact());
        assert!(model.energy_dissipated() >= -1e-12 * scale);
    }
    assert!(
        contacts > 5000 && slips > 1000,
        "{contacts} contacts, {slips} slips"
    );
}

/// A mass dropped on a slope flatter than phi comes to rest in sustained contact at the
/// static equilibrium x3 = -m g cos(theta)/k_n, s = m g sin(theta)/k_t.
#[test]
fn comes_to_rest_on_a_slope() {
    for separation in [Separation::Overlap, Separation::Force] {
        let theta = 0.3f64;
        let p = Parameters {
            gravity: 9.81,
            slope: theta,
            friction_angle: 0.5,
            normal_stiffness: 1e5,
            tangential_stiffness: 1e5,
            normal_restitution: 0.5,
            tangential_damping_ratio: 0.3,
            separation,
            ..Parameters::default()
        };
        let mut model = ContactModel::new(p, [0.0, 0.01], [0.5, -1.0]).unwrap();
        let mut steps = 0;
        while model.state().time < 20.0 {
            model.advance(1e-3, [0.0, 0.0], &mut |_| {}).unwrap();
            steps += 1;
        }
        let s = model.state();
        assert!(steps == 20_000);
        assert_eq!(s.phase, Phase::Stick, "{separation:?}");
        assert!(s.impact_count >= 1);
        let g = 9.81;
        assert_relative_eq!(
            s.position[1],
            -p.mass * g * theta.cos() / p.normal_stiffness,
            max_relative = 1e-9
        );
        assert_relative_eq!(
            s.spring_elongation,
            p.mass * g * theta.sin() / p.tangential_stiffness,
            max_relative = 1e-9
        );
        assert!(s.velocity[0].abs() < 1e-9 && s.velocity[1].abs() < 1e-9);
        // A 100 s step at rest changes nothing.
        let before = *model.state();
        model.advance(100.0, [0.0, 0.0], &mut |_| {}).unwrap();
        assert_relative_eq!(
            model.state().position[1],
            before.position[1],
            max_relative = 1e-12
        );
    }
}

/// On a slope steeper than phi the mass slides with a = g (sin(theta) - mu cos(theta)).
#[test]
fn slides_down_a_slope_steeper_than_phi() {
    let (theta, phi) = (0.5f64, 0.3f64);
    let p = Parameters {
        gravity: 9.81,
        slope: theta,
        friction_angle: phi,
        normal_stiffness: 1e5,
        tangential_stiffness: 1e5,
        normal_restitution: 0.3,
        ..Parameters::default()
    };
    let mut model = ContactModel::new(p, [0.0, 0.0], [0.0, 0.0]).unwrap();
    model.advance(2.0, [0.0, 0.0], &mut |_| {}).unwrap();
    let v0 = model.state().velocity[0];
    model.advance(1.0, [0.0, 0.0], &mut |_| {}).unwrap();
    let s = model.state();
    assert_eq!(s.phase, Phase::Slip);
    let a = 9.81 * (theta.sin() - phi.tan() * theta.cos());
    assert_relative_eq!(s.velocity[0] - v0, a, max_relative = 1e-8);
}

/// A grazing touch-down (v3 = 0 at x3 = 0, no gravity) and a zero-speed touch-down under
/// gravity; a touch that only grazes the plane ends without an event storm.
#[test]
fn grazing_and_zero_speed_touchdowns() {
    // Sliding along the surface with no normal motion and no force: stays in flight.
    let mut m = ContactModel::new(Parameters::default(), [0.0, 0.0], [3.0, 0.0]).unwrap();
    m.advance(1.0, [0.0, 0.0], &mut |_| {}).unwrap();
    assert_eq!(m.state().phase, Phase::Flight);
    assert_eq!(m.state().position, [3.0, 0.0]);
    // Released at rest on the surface under gravity: settles into contact.
    let p = Parameters {
        gravity: 9.81,
        ..Parameters::default()
    };
    let mut m = ContactModel::new(p, [0.0, 0.0], [0.0, 0.0]).unwrap();
    assert_eq!(m.state().phase, Phase::Stick);
    m.advance(1.0, [0.0, 0.0], &mut |_| {}).unwrap();
    assert_eq!(m.state().impact_count, 0);
    assert_relative_eq!(m.state().position[1], -9.81 / 1e6, max_relative = 1e-9);
    // A parabola that peaks exactly at x3 = 0 from above: touches, no contact.
    let g: f64 = 9.81;
    let v3: f64 = 2.0;
    let mut m = ContactModel::new(p, [0.0, -v3 * v3 / (2.0 * g) + 1e-15], [1.0, v3]).unwrap();
    let mut n = 0;
    m.advance(1.0, [0.0, 0.0], &mut |_| n += 1).unwrap();
    assert!(n < 10);
    // A zero-speed touch-down reached from a drop.
    let mut m = ContactModel::new(p, [0.0, 0.2], [0.0, 0.0]).unwrap();
    let mut touch = Vec::new();
    m.advance(0.25, [0.0, 0.0], &mut |e| {
        if let Event::Touchdown { time, velocity } = e {
            touch.push((*time, *velocity));
        }
    })
    .unwrap();
    assert_relative_eq!(touch[0].0, (2.0 * 0.2 / g).sqrt(), max_relative = 1e-12);
    assert_relative_eq!(
        touch[0].1[1],
        -(2.0 * g * 0.2f64).sqrt(),
        max_relative = 1e-12
    );
}

/// Bounces that shrink toward rest end after finitely many impacts, in one long step.
#[test]
fn bounces_shrink_to_rest() {
    for (r, separation) in [
        (0.9, Separation::Overlap),
        (0.7, Separation::Force),
        (0.95, Separation::Overlap),
    ] {
        let p = Parameters {
            gravity: 9.81,
            normal_restitution: r,
            normal_stiffness: 1e5,
            tangential_stiffness: 1e5,
            friction_angle: 0.6,
            separation,
            ..Parameters::default()
        };
        let mut m = ContactModel::new(p, [0.0, 1.0], [1.0, 0.0]).unwrap();
        let mut events = 0;
        m.advance(100.0, [0.0, 0.0], &mut |_| events += 1).unwrap();
        let s = m.state();
        assert!(s.phase.in_contact());
        assert!(
            s.impact_count > 3 && s.impact_count < 1000,
            "{} impacts",
            s.impact_count
        );
        assert!(events < 10_000, "{events}");
        assert!(s.velocity[0].abs() < 1e-9 && s.velocity[1].abs() < 1e-9);
        println!("R_en {r}: {} impacts, {events} events", s.impact_count);
    }
}

/// Steps from 1e-9 s to 100 s all give the same trajectory.
#[test]
fn steps_of_any_size() {
    let p = Parameters {
        gravity: 9.81,
        friction_angle: 0.4,
        normal_restitution: 0.6,
        ..Parameters::default()
    };
    let start = ([0.0, 0.0], incoming(5.0, 50.0));
    let mut reference = ContactModel::new(p, start.0, start.1).unwrap();
    reference.advance(1e-3, [0.0, 0.0], &mut |_| {}).unwrap();
    for h in [1e-9f64, 1e-7, 1e-6, 1e-5, 1e-4] {
        let mut m = ContactModel::new(p, start.0, start.1).unwrap();
        let n = (1e-3 / h).round() as usize;
        for _ in 0..n {
            m.advance(h, [0.0, 0.0], &mut |_| {}).unwrap();
        }
        assert!(
            state_distance(m.state(), reference.state(), &m) < 1e-10,
            "h {h}"
        );
    }
    let mut m = ContactModel::new(p, start.0, start.1).unwrap();
    m.advance(100.0, [0.0, 0.0], &mut |_| {}).unwrap();
    let mut n = ContactModel::new(p, start.0, start.1).unwrap();
    for _ in 0..100 {
        n.advance(1.0, [0.0, 0.0], &mut |_| {}).unwrap();
    }
    assert_eq!(m.state().impact_count, n.state().impact_count);
    assert!(state_distance(m.state(), n.state(), &m) < 1e-9);
}

/// The force criterion: the contact ends when the normal force reaches zero, which
/// happens before x3 returns to 0, and the force is never tensile.
#[test]
fn force_separation_criterion() {
    let p = Parameters {
        separation: Separation::Force,
        ..case(0.5, 0.2, 1.0)
    };
    let mut m = ContactModel::new(p, [0.0, 0.0], incoming(10.0, 30.0)).unwrap();
    let t_c = m.contact_time();
    let mut sep = None;
    for _ in 0..300 {
        m.advance(t_c / 200.0, [0.0, 0.0], &mut |e| {
            if let Event::Separation { time, .. } = e {
                sep = Some(*time);
            }
        })
        .unwrap();
        let f = m.contact_forces();
        assert!(f.normal() >= -1e-6, "tensile force {}", f.normal());
    }
    let t = sep.expect("separated");
    assert!(t < t_c, "earlier than the overlap criterion");
    // Schwager & Poeschel: the force vanishes when tan(omega_d t) = ... ; check F_n = 0.
    let o = *m.normal_oscillator();
    let vn = 10.0 * (30f64).to_radians().cos();
    let x = point_mass_impact::model::formulas::normal_penetration(&o, vn, t);
    let v = point_mass_impact::model::formulas::normal_velocity(&o, vn, t);
    assert!(
        (-p.normal_stiffness * x - o.damping * v).abs()
            < 1e-8 * p.normal_stiffness * vn / o.natural_frequency
    );
}

/// The stick phase's closed form against the matrix exponential of the 5x5 augmented
/// linear system (state x1, x3, v1, v3 and a constant 1 for the forcing), with nalgebra.
#[test]
fn stick_phase_matches_the_matrix_exponential() {
    use nalgebra::{SMatrix, SVector};
    let p = Parameters {
        gravity: 9.81,
        slope: 0.2,
        ..case(0.4, 0.3, 0.6)
    };
    let force = [3.0, -7.0];
    let mut m = ContactModel::new(p, [0.0, 0.0], incoming(2.0, 20.0)).unwrap();
    assert_eq!(m.state().phase, Phase::Stick);
    let s0 = *m.state();
    let dt = m.contact_time() * 0.3;
    m.advance(dt, force, &mut |_| {}).unwrap();
    assert_eq!(m.state().phase, Phase::Stick);
    let (kn, kt, mass) = (p.normal_stiffness, p.tangential_stiffness, p.mass);
    let (en, et) = (
        m.normal_oscillator().damping,
        m.tangential_oscillator().damping,
    );
    let (g1, g3) = p.gravity_components();
    let mut a = SMatrix::<f64, 5, 5>::zeros();
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    a[(2, 0)] = -kt / mass;
    a[(2, 2)] = -et / mass;
    a[(2, 4)] = g1 + force[0] / mass;
    a[(3, 1)] = -kn / mass;
    a[(3, 3)] = -en / mass;
    a[(3, 4)] = g3 + force[1] / mass;
    let x0 = SVector::<f64, 5>::from([
        s0.position[0],
        s0.position[1],
        s0.velocity[0],
        s0.velocity[1],
        1.0,
    ]);
    let x = (a * dt).exp() * x0;
    let s = m.state();
    let scale = 2.0 / m.normal_oscillator().natural_frequency;
    assert!((x[0] - s.position[0]).abs() < 1e-9 * scale);
    assert!((x[1] - s.position[1]).abs() < 1e-9 * scale);
    assert!((x[2] - s.velocity[0]).abs() < 1e-9 * 2.0);
    assert!((x[3] - s.velocity[1]).abs() < 1e-9 * 2.0);
}

/// Events carry the right times: stick to slip where k_t|s| reaches the cap.
#[test]
fn stick_slip_events_sit_on_the_cap() {
    let p = Parameters {
        friction_angle: 30f64.to_radians(),
        ..case(0.4, 0.3, 1.0)
    };
    let mut m = ContactModel::new(p, [0.0, 0.0], incoming(10.0, 25.0)).unwrap();
    let mut snapshots = Vec::new();
    let mut last = *m.state();
    for _ in 0..2000 {
        let before = *m.state();
        let mut hit = None;
        m.advance(m.contact_time() / 1000.0, [0.0, 0.0], &mut |e| {
            if let Event::StickToSlip { time, .. } = e {
                hit = Some(*time);
            }
        })
        .unwrap();
        if hit.is_some() {
            snapshots.push((before, hit.unwrap()));
        }
        last = *m.state();
    }
    assert!(!snapshots.is_empty());
    let _ = last;
    for (before, t) in snapshots {
        let mut probe = m.clone();
        probe.set_state(before);
        probe
            .advance(t - before.time, [0.0, 0.0], &mut |_| {})
            .unwrap();
        let s = probe.state();
        let cap = p.friction_coefficient() * p.normal_stiffness * (-s.position[1]);
        assert_relative_eq!(
            p.tangential_stiffness * s.spring_elongation.abs(),
            cap,
            max_relative = 1e-9
        );
    }
}

/// Impact record: angles, duration and the dissipated energy of a gravity-free impact.
#[test]
fn impact_record_is_consistent() {
    let (rec, _) = impact(case(0.5, 0.2, 0.3), incoming(8.0, 40.0));
    let v_in = incoming(8.0, 40.0);
    assert_relative_eq!(
        rec.incidence_angle,
        40f64.to_radians(),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        rec.reflection_angle,
        rec.takeoff_velocity[0].atan2(rec.takeoff_velocity[1]),
        max_relative = 1e-12
    );
    let ke = |v: [f64; 2]| 0.5 * (v[0] * v[0] + v[1] * v[1]);
    assert_relative_eq!(
        rec.energy_dissipated,
        ke(v_in) - ke(rec.takeoff_velocity),
        max_relative = 1e-10
    );
    assert_relative_eq!(
        rec.normal_ratio,
        -rec.takeoff_velocity[1] / v_in[1],
        max_relative = 1e-15
    );
    assert_relative_eq!(
        rec.tangential_ratio,
        rec.takeoff_velocity[0] / v_in[0],
        max_relative = 1e-15
    );
}

/// Regression: at separation without gravity the friction cap vanishes with the depth, so
/// stick to slip and separation fall on the same instant (one ulp apart). The separation
/// must still happen; it was once refused because the contact's closed form left
/// x3 = -1e-22, which read as an immediate touch-down, and the mass stayed in a tensile
/// "contact" above the plane with its energy rising.
#[test]
fn separation_when_the_cap_vanishes_at_the_same_instant() {
    let p = Parameters {
        mass: 4.213248005603792,
        normal_stiffness: 1250403.1613235206,
        tangential_stiffness: 802970227.1669606,
        normal_restitution: 0.00013309038612972706,
        tangential_damping_ratio: 0.3994616645950251,
        friction_angle: 1.230913253479739,
        slope: -0.05020726434925071,
        ..Parameters::default()
    };
    let mut m =
        ContactModel::new(p, [0.0, 0.0], [-0.07966664601816838, -6.5448539985967935]).unwrap();
    let h = 1.6341967809939874e-2;
    let mut e_prev = m.energy();
    for _ in 0..4 {
        m.advance(h, [0.0, 0.0], &mut |_| {}).unwrap();
        assert!(m.energy() <= e_prev + 1e-15);
        e_prev = m.energy();
    }
    let s = m.state();
    assert_eq!(s.phase, Phase::Flight);
    assert_eq!(s.impact_count, 1);
    assert!(s.position[1] > 0.0 && s.velocity[1] > 0.0);
    assert_relative_eq!(
        s.last_impact.duration,
        m.contact_time(),
        max_relative = 1e-12
    );
}

/// Regression: with the force criterion the separation state (F_n = 0 from the contact's
/// closed form) was rebuilt as a flight whose re-engagement function read a rounding
/// residue of -2e-13 N as "compressive at once", so the separation was refused; the mass
/// then left the plane inside a "contact", came back down, and its spring reversed with a
/// jump in v1 (energy rose by 0.3 J).
#[test]
fn force_separation_is_not_refused_by_a_rounding_residue() {
    let p = Parameters {
        mass: 35.29704531899072,
        normal_stiffness: 231441.64185917447,
        tangential_stiffness: 31136.457467569246,
        normal_restitution: 0.9994630537732742,
        tangential_damping_ratio: 0.6952175237287269,
        friction_angle: 0.9266254162614989,
        gravity: 9.81,
        separation: Separation::Force,
        // The case as the stress run found it (eta_n from eq. 1).
        normal_damping: NormalDamping::Eq1,
        ..Parameters::default()
    };
    let mut m =
        ContactModel::new(p, [0.0, 0.0], [1.4745061286073677, -0.9288061310675281]).unwrap();
    let mut e_prev = m.energy();
    let mut separations = Vec::new();
    for _ in 0..4 {
        m.advance(3.2411531451887986e-2, [0.0, 0.0], &mut |e| {
            if let Event::Separation { record, .. } = e {
                separations.push(*record);
            }
        })
        .unwrap();
        assert!(m.energy() <= e_prev + 1e-12 * e_prev.abs());
        e_prev = m.energy();
    }
    assert!(!separations.is_empty());
    for r in separations {
        assert!(r.takeoff_velocity[1] > 0.0, "leaves moving up: {r:?}");
        assert!(r.normal_ratio > 0.0);
    }
}

/// The sticking fast path (`exact::stick_step`, proved event-free by the oscillators'
/// amplitude bounds) gives the state of the general path (closed form plus root
/// isolation) to rounding, 1e-12 relative, on random sticking states with forces; and
/// it is taken in most of them, declined where an event could occur.
#[test]
fn the_sticking_fast_path_equals_the_general_path() {
    let mut rng = Rng(0x5717c);
    let (mut taken, mut declined) = (0, 0);
    for _ in 0..3000 {
        let p = random_params(&mut rng);
        let (m, kn) = (p.mass, p.normal_stiffness);
        let load = m * p.gravity * p.slope.cos() + rng.uniform(0.0, 50.0);
        // Around the static equilibrium, with a deviation from tiny to large.
        let scale = 10f64.powf(rng.uniform(-9.0, -1.0));
        let x3 = -load / kn * (1.0 + scale * rng.uniform(-1.0, 1.0));
        let v = [
            rng.uniform(-1.0, 1.0) * scale,
            rng.uniform(-1.0, 1.0) * scale,
        ];
        let Ok(mut model) = ContactModel::new(p, [0.0, x3.min(-1e-12)], v) else {
            continue;
        };
        if model.state().phase != Phase::Stick {
            continue;
        }
        let force = [rng.uniform(-0.2, 0.2) * load, rng.uniform(-0.2, 0.2) * load];
        for _ in 0..5 {
            let h = 10f64.powf(rng.uniform(-5.0, -2.0));
            let mut general = model;
            point_mass_impact::model::exact_paths::general_step(
                &mut general,
                h,
                force,
                &mut |_| {},
            )
            .unwrap();
            let mut fast = model;
            if point_mass_impact::model::exact_paths::fast_step(&mut fast, h, force) {
                taken += 1;
                let (a, b, s0) = (fast.state(), general.state(), model.state());
                // Rounding acts on the terms of the closed form (equilibrium, deviation,
                // amplitude), not on their possibly small sum: that is the scale.
                let (g1, g3) = p.gravity_components();
                let (wn, wt) = (
                    model.normal_oscillator().natural_frequency,
                    model.tangential_oscillator().natural_frequency,
                );
                let (x3_eq, s_eq) = (
                    (g3 + force[1] / m) / (wn * wn),
                    (g1 + force[0] / m) / (wt * wt),
                );
                let sx = x3_eq.abs() + (s0.position[1] - x3_eq).abs() + s0.velocity[1].abs() / wn;
                let ss =
                    s_eq.abs() + (s0.spring_elongation - s_eq).abs() + s0.velocity[0].abs() / wt;
                let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-12 * scale;
                assert!(
                    close(a.position[1], b.position[1], sx),
                    "x3 {} vs {}",
                    a.position[1],
                    b.position[1]
                );
                assert!(
                    close(a.velocity[1], b.velocity[1], sx * wn),
                    "v3 {} vs {}",
                    a.velocity[1],
                    b.velocity[1]
                );
                assert!(
                    close(a.spring_elongation, b.spring_elongation, ss),
                    "s {} vs {}",
                    a.spring_elongation,
                    b.spring_elongation
                );
                assert!(
                    close(a.velocity[0], b.velocity[0], ss * wt),
                    "v1 {} vs {}",
                    a.velocity[0],
                    b.velocity[0]
                );
                assert!(
                    close(a.position[0], b.position[0], ss + s0.position[0].abs()),
                    "x1 {} vs {}",
                    a.position[0],
                    b.position[0]
                );
                assert_eq!(a.phase, b.phase);
                assert_eq!(a.time, b.time);
            } else {
                declined += 1;
            }
            model = general;
            if model.state().phase != Phase::Stick {
                break;
            }
        }
    }
    println!("fast path taken {taken} times, declined {declined}");
    assert!(
        taken > 3000 && declined > 100,
        "taken {taken}, declined {declined}"
    );
}

/// The slipping fast path (`exact::slip_step`) gives the general path's state to
/// rounding on random slides (slopes steeper and shallower than the friction angle,
/// with forces), and is declined where the slide may stop or the contact end.
#[test]
fn the_slipping_fast_path_equals_the_general_path() {
    let mut rng = Rng(0x511d);
    let (mut taken, mut declined) = (0, 0);
    for _ in 0..1500 {
        let slope = rng.uniform(0.1, 1.2);
        let p = Parameters {
            gravity: 9.81,
            slope,
            friction_angle: rng.uniform(0.05, 1.3),
            ..random_params(&mut rng)
        };
        let (m, kn) = (p.mass, p.normal_stiffness);
        let x3 = -m * 9.81 * slope.cos() / kn;
        let Ok(mut model) = ContactModel::new(p, [0.0, x3], [rng.uniform(0.1, 5.0), 0.0]) else {
            continue;
        };
        let force = [rng.uniform(-1.0, 1.0) * m, rng.uniform(-1.0, 1.0) * m];
        for _ in 0..40 {
            if model.state().phase == Phase::Slip {
                break;
            }
            point_mass_impact::model::exact_paths::general_step(
                &mut model,
                1e-4,
                force,
                &mut |_| {},
            )
            .unwrap();
        }
        for _ in 0..5 {
            if model.state().phase != Phase::Slip {
                break;
            }
            let h = 10f64.powf(rng.uniform(-5.0, -2.5));
            let mut general = model;
            point_mass_impact::model::exact_paths::general_step(
                &mut general,
                h,
                force,
                &mut |_| {},
            )
            .unwrap();
            let mut fast = model;
            if point_mass_impact::model::exact_paths::fast_step(&mut fast, h, force) {
                taken += 1;
                let (a, b, s0) = (fast.state(), general.state(), model.state());
                let wn = model.normal_oscillator().natural_frequency;
                let sx = s0.position[1].abs() + s0.velocity[1].abs() / wn;
                let sv = s0.velocity[0].abs() + h * (9.81 + force[0].abs() / m) + sx * wn;
                let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-12 * scale;
                assert!(
                    close(a.position[1], b.position[1], sx),
                    "x3 {} vs {}",
                    a.position[1],
                    b.position[1]
                );
                assert!(
                    close(a.velocity[1], b.velocity[1], sx * wn),
                    "v3 {} vs {}",
                    a.velocity[1],
                    b.velocity[1]
                );
                assert!(
                    close(a.velocity[0], b.velocity[0], sv),
                    "v1 {} vs {}",
                    a.velocity[0],
                    b.velocity[0]
                );
                assert!(
                    close(a.position[0], b.position[0], s0.position[0].abs() + sv * h),
                    "x1 {} vs {}",
                    a.position[0],
                    b.position[0]
                );
                assert!(close(
                    a.spring_elongation,
                    b.spring_elongation,
                    a.spring_elongation.abs().max(1e-300)
                ));
                assert_eq!((a.phase, a.time), (b.phase, b.time));
            } else {
                declined += 1;
            }
            model = general;
        }
    }
    println!("slip fast path taken {taken} times, declined {declined}");
    assert!(
        taken > 1000 && declined > 0,
        "taken {taken}, declined {declined}"
    );
    // A slow slide on a shallow slope (5 mm/s, mu = 0.31 > tan 0.1) stops within about
    // 2.5 ms: a 10 ms step must be declined, and the general path ends it sticking.
    let p = Parameters {
        gravity: 9.81,
        slope: 0.1,
        friction_angle: 0.3,
        ..Parameters::default()
    };
    let mut model = ContactModel::new(p, [0.0, -9.81 * 0.1f64.cos() / 1e6], [0.005, 0.0]).unwrap();
    for _ in 0..100_000 {
        if model.state().phase == Phase::Slip {
            break;
        }
        point_mass_impact::model::exact_paths::general_step(
            &mut model,
            1e-6,
            [0.0; 2],
            &mut |_| {},
        )
        .unwrap();
    }
    assert_eq!(model.state().phase, Phase::Slip, "the slide slips");
    let mut fast = model;
    assert!(!point_mass_impact::model::exact_paths::fast_step(
        &mut fast, 1e-2, [0.0; 2]
    ));
    model.advance(1e-2, [0.0; 2], &mut |_| {}).unwrap();
    assert_eq!(model.state().phase, Phase::Stick);
}

/// A slide that comes to a stop after 10^4 normal periods: the event is far beyond the
/// first 64-period search window of a long contact step, and one step over it gives
/// the state that 2,000 short steps give (to 1e-9 of the terms: the windows restart at
/// the step's start, so the first crossing found is the first).
#[test]
fn a_late_event_in_a_long_contact_step_is_found() {
    let slope: f64 = 0.3;
    let p = Parameters {
        gravity: 9.81,
        slope,
        friction_angle: (slope.tan() + 0.001).atan(),
        normal_restitution: 0.5,
        ..Parameters::default()
    };
    let x3 = -p.mass * p.gravity * slope.cos() / p.normal_stiffness;
    let start = ([0.0, x3], [1.0, 0.0]);
    let mut events = Vec::new();
    let mut one = ContactModel::new(p, start.0, start.1).unwrap();
    one.advance(200.0, [0.0, 0.0], &mut |e| events.push(*e))
        .unwrap();
    let stick = events
        .iter()
        .find_map(|e| match e {
            Event::SlipToStick { time } => Some(*time),
            _ => None,
        })
        .expect("the slide stops");
    let period = std::f64::consts::TAU / one.dynamics_for_test().normal.damped_frequency;
    assert!(
        stick > 1e4 * period,
        "the stop comes after {} periods",
        stick / period
    );
    let mut many = ContactModel::new(p, start.0, start.1).unwrap();
    for _ in 0..2000 {
        many.advance(0.1, [0.0, 0.0], &mut |_| {}).unwrap();
    }
    let d = state_distance(one.state(), many.state(), &one);
    assert!(d < 1e-9, "one long step against 2000 short ones: {d:e}");
    assert_eq!(one.state().phase, many.state().phase);
}

/// A step that fails gives the state back as it was, bit for bit: on the fast path (free
/// flight overflowing the floating-point range) and on the general path (an impact, then
/// a flight that overflows), so the FMI layer need not copy the state before each step.
#[test]
fn a_failed_step_leaves_the_state_as_it_was() {
    let p = Parameters::default();
    let mut flight = ContactModel::new(p, [0.0, 1e150], [1e150, 1e150]).unwrap();
    let before = *flight.state();
    let r = flight.advance(1e160, [0.0, 0.0], &mut |_| {});
    assert!(matches!(r, Err(StepError::Overflow { .. })), "{r:?}");
    assert_eq!(*flight.state(), before);

    let mut bounce = ContactModel::new(p, [0.0, 1.0], [1e150, -10.0]).unwrap();
    let before = *bounce.state();
    let mut events = 0;
    let r = bounce.advance(1e200, [3.0, -4.0], &mut |_| events += 1);
    assert!(r.is_err(), "{r:?}");
    assert!(events > 0, "the step went through the general path");
    assert_eq!(*bounce.state(), before);
    // And the model steps on from there as if the failed step had not been asked for.
    let mut fresh = ContactModel::new(p, [0.0, 1.0], [1e150, -10.0]).unwrap();
    bounce.advance(1e-3, [3.0, -4.0], &mut |_| {}).unwrap();
    fresh.advance(1e-3, [3.0, -4.0], &mut |_| {}).unwrap();
    assert_eq!(*bounce.state(), *fresh.state());
}

/// Mid-impact contact steps: the fast paths (proved event-free by the oscillators'
/// bounds within the step when the bounds for all time fail) give the general path's
/// state to rounding (1e-12 of the terms), are declined on every step in which the
/// general path handles an event, and are taken on steps whose oscillation could reach
/// the surface later in the contact (the all-time bound fails) but not within the step.
#[test]
fn mid_impact_fast_steps_equal_the_general_path() {
    let mut rng = Rng(0x1d1a);
    let (mut taken, mut taken_mid_impact, mut declined) = (0, 0, 0);
    for _ in 0..400 {
        let p = random_params(&mut rng);
        let (mut x, v) = random_start(&mut rng);
        x[1] = 0.0;
        let Ok(mut model) = ContactModel::new(p, x, v) else {
            continue;
        };
        let force = [rng.uniform(-5.0, 5.0), rng.uniform(-20.0, 5.0)];
        let wn = model.normal_oscillator().natural_frequency;
        // About 20 to 2000 steps a contact.
        let h = std::f64::consts::PI / wn * 10f64.powf(rng.uniform(-3.3, -1.3));
        for _ in 0..3000 {
            let s0 = *model.state();
            if s0.impact_count > 0 || !s0.phase.in_contact() {
                if s0.impact_count > 0 {
                    break;
                }
                point_mass_impact::model::exact_paths::general_step(
                    &mut model,
                    h,
                    force,
                    &mut |_| {},
                )
                .unwrap();
                continue;
            }
            let mut general = model;
            let mut events = 0;
            point_mass_impact::model::exact_paths::general_step(
                &mut general,
                h,
                force,
                &mut |_| events += 1,
            )
            .unwrap();
            let mut fast = model;
            if point_mass_impact::model::exact_paths::fast_step(&mut fast, h, force) {
                assert_eq!(events, 0, "a fast step over an event at t = {}", s0.time);
                taken += 1;
                // The all-time bound: the normal amplitude about the equilibrium.
                let n = model.normal_oscillator();
                let x3_eq = (p.gravity_components().1 + force[1] / p.mass) / (wn * wn);
                let y = s0.position[1] - x3_eq;
                let q = (s0.velocity[1] + n.decay_rate * y) / n.damped_frequency;
                if x3_eq + y.hypot(q) > 0.0 {
                    taken_mid_impact += 1;
                }
                let scales = (x3_eq, wn, 9.81 + force[0].abs() / p.mass);
                assert_same_step(fast.state(), general.state(), &s0, h, scales);
            } else {
                declined += 1;
            }
            model = general;
        }
    }
    println!(
        "mid-impact: fast {taken} ({taken_mid_impact} beyond the all-time bound), declined {declined}"
    );
    assert!(
        taken_mid_impact > 10_000 && declined > 1000,
        "{taken} {taken_mid_impact} {declined}"
    );
}

/// A fast step's state `a` against the general path's `b` from `s0` over `h`: equal to
/// 1e-12 of the step's length and speed scales, from the normal equilibrium, the normal
/// natural frequency and a bound on the tangential acceleration (`scales`).
fn assert_same_step(a: &State, b: &State, s0: &State, h: f64, scales: (f64, f64, f64)) {
    let (x3_eq, wn, acceleration) = scales;
    let speed = s0.velocity[0].abs() + s0.velocity[1].abs();
    let sx = x3_eq.abs() + s0.position[1].abs() + speed / wn;
    let sv = speed + sx * wn + h * acceleration;
    let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-12 * scale;
    assert!(close(a.position[1], b.position[1], sx), "x3 {a:?} vs {b:?}");
    assert!(close(a.velocity[1], b.velocity[1], sv), "v3 {a:?} vs {b:?}");
    assert!(close(a.velocity[0], b.velocity[0], sv), "v1 {a:?} vs {b:?}");
    let x1_scale = s0.position[0].abs() + sx + sv * h;
    assert!(
        close(a.position[0], b.position[0], x1_scale),
        "x1 {a:?} vs {b:?}"
    );
    let s_scale = sx + sv * h;
    assert!(
        close(a.spring_elongation, b.spring_elongation, s_scale),
        "s {a:?} vs {b:?}"
    );
    assert_eq!((a.phase, a.time), (b.phase, b.time));
}

/// An incoming speed so small that a ratio of the impact record would overflow gives a
/// ratio of 0, as an incoming speed of 0 does (found by libFuzzer: R_et_last was -inf
/// after an impact at a subnormal v1 under a tangential force).
#[test]
fn an_impact_record_stays_finite_for_a_subnormal_incoming_speed() {
    let p = Parameters::default();
    // Tangential: v1 = 5e-324 in, 5 mm/s out under F1 = -10 N.
    let mut m = ContactModel::new(p, [0.0, 0.0], [5e-324, -1.0]).unwrap();
    m.advance(0.1, [-10.0, 0.0], &mut |_| {}).unwrap();
    let r = m.state().last_impact;
    assert_eq!(m.state().impact_count, 1);
    assert!(r.takeoff_velocity[0].abs() > 1e-3, "{r:?}");
    assert_eq!(r.tangential_ratio, 0.0);
    assert!(r.normal_ratio > 0.0 && r.normal_ratio.is_finite(), "{r:?}");
    // Normal: v3 = -5e-324 in, pressed in by F3 = -1e4 N then released (F3 = +1e4 N).
    let mut m = ContactModel::new(p, [0.0, 0.0], [0.0, -5e-324]).unwrap();
    m.advance(1e-4, [0.0, -1e4], &mut |_| {}).unwrap();
    m.advance(0.1, [0.0, 1e4], &mut |_| {}).unwrap();
    let r = m.state().last_impact;
    assert_eq!(m.state().impact_count, 1);
    assert!(r.takeoff_velocity[1] > 1e-3, "{r:?}");
    assert_eq!(r.normal_ratio, 0.0);
    assert!(r.tangential_ratio.is_finite());
}

/// What a carried-proof test counts.
#[derive(Default)]
struct CarriedCounts {
    /// Steps of the phase taken on a carried proof.
    carried: usize,
    /// Fast steps of the phase that made a proof to carry.
    proved: usize,
    /// Steps that began in the phase.
    in_phase: usize,
    /// Kicks, and new forces, followed by an event within the step.
    kicked_events: usize,
    forced_events: usize,
}

impl CarriedCounts {
    /// Prints the counts, and asserts that at least `min_carried` steps reused a proof,
    /// that over 1000 proofs were made, and that kicks and new forces did cause events.
    fn check(&self, what: &str, min_carried: usize) {
        let c = self;
        println!(
            "carried {what} proofs: {} of {} steps in the phase, {} proofs made, events at {} kicks and {} new forces",
            c.carried, c.in_phase, c.proved, c.kicked_events, c.forced_events
        );
        assert!(
            c.carried > min_carried
                && c.proved > 1000
                && c.kicked_events > 100
                && c.forced_events >= 5,
            "{what}: {} {} {} {}",
            c.carried,
            c.proved,
            c.kicked_events,
            c.forced_events
        );
    }
}

/// Which proof a carried-proof test follows: the phase it is made in, how to read it,
/// and the state a step must start from to reuse it.
struct Carried {
    phase: Phase,
    proof: fn(&ContactModel) -> point_mass_impact::model::exact::CarriedProof,
    from: fn(&State, f64) -> [f64; 4],
}

/// Steps `model` 2000 times by `h` under `force`, kicked every 97 steps (either velocity,
/// either sign: the proof's state is no longer the state) and given a new tangential force
/// (`new_force`) every 131; every step compared with the general path's from the same
/// state, no fast step taken over an event, and a proof reused exactly when the step
/// starts from its state under the same force. `scales` are the normal equilibrium and
/// natural frequency.
#[allow(clippy::too_many_arguments)]
fn run_carried(
    rng: &mut Rng,
    mut model: ContactModel,
    h: f64,
    mut force: [f64; 2],
    (x3_eq, wn): (f64, f64),
    mass: f64,
    kind: &Carried,
    new_force: &mut dyn FnMut(&mut Rng) -> f64,
    counts: &mut CarriedCounts,
) {
    for step in 0..2000 {
        if step % 97 == 96 {
            let mut s = *model.state();
            let kick = wn * x3_eq.abs() * rng.uniform(0.01, 3.0) * rng.pick(&[1.0, -1.0]);
            s.velocity[rng.pick(&[0, 1])] += kick;
            model.set_state(s);
        }
        let renewed = step % 131 == 130;
        if renewed {
            force[0] = new_force(rng);
        }
        let s0 = *model.state();
        let mut general = model;
        let mut events = 0;
        point_mass_impact::model::exact_paths::general_step(&mut general, h, force, &mut |_| {
            events += 1
        })
        .unwrap();
        let before = (kind.proof)(&model);
        let in_phase = s0.phase == kind.phase;
        let carrying =
            in_phase && !renewed && before.remaining > 0 && before.from == (kind.from)(&s0, h);
        counts.in_phase += usize::from(in_phase);
        let mut fast = model;
        if point_mass_impact::model::exact_paths::fast_step(&mut fast, h, force) {
            assert_eq!(events, 0, "a fast step over an event at t = {}", s0.time);
            if carrying {
                counts.carried += 1;
                assert_eq!((kind.proof)(&fast).remaining, before.remaining - 1);
            } else if in_phase && (kind.proof)(&fast).remaining > 0 {
                counts.proved += 1;
            }
            let scales = (x3_eq, wn, 9.81 + force[0].abs() / mass);
            assert_same_step(fast.state(), general.state(), &s0, h, scales);
            model = fast;
        } else {
            counts.kicked_events += usize::from(events > 0 && step % 97 == 96);
            counts.forced_events += usize::from(events > 0 && renewed);
            model = general;
        }
        if model.state().impact_count > 0 {
            break;
        }
    }
}

/// A proof of stick carried over the next steps (`exact::CarriedProof`) gives the general
/// path's state to rounding at every step, and is never carried over a change of state:
/// contacts settling from random deviations about their equilibrium, kicked now and then
/// (a change of velocity that may make the mass slip or leave at once) and now and then
/// given a new force (`run_carried`).
#[test]
fn carried_stick_proofs_equal_the_general_path() {
    use point_mass_impact::model::exact;
    let stick = Carried {
        phase: Phase::Stick,
        proof: exact::stick_proof,
        from: |s, _| {
            [
                s.position[1],
                s.velocity[1],
                s.spring_elongation,
                s.velocity[0],
            ]
        },
    };
    let mut rng = Rng(0x57c4);
    let mut counts = CarriedCounts::default();
    for _ in 0..300 {
        let p = random_params(&mut rng);
        let force = [rng.uniform(-1.0, 1.0), -p.mass * rng.uniform(1.0, 20.0)];
        let Ok(probe) = ContactModel::new(p, [0.0, 0.0], [0.0, 0.0]) else {
            continue;
        };
        let wn = probe.normal_oscillator().natural_frequency;
        let x3_eq = (p.gravity_components().1 + force[1] / p.mass) / (wn * wn);
        let deviation = x3_eq.abs() * rng.uniform(0.0, 0.5);
        let x = [0.0, x3_eq + rng.uniform(-1.0, 1.0) * deviation];
        let v = [rng.uniform(-1.0, 1.0) * 1e-3, rng.uniform(-1.0, 1.0)].map(|f| f * wn * deviation);
        let Ok(model) = ContactModel::new(p, x, v) else {
            continue;
        };
        let h = std::f64::consts::PI / wn * 10f64.powf(rng.uniform(-3.0, -0.5));
        // Up to four times the friction cap at the equilibrium: a slip or not.
        let cap = p.friction_angle.tan().min(2.0) * p.mass * wn * wn * x3_eq.abs();
        let mut new_force = |rng: &mut Rng| rng.uniform(-4.0, 4.0) * cap;
        let scales = (x3_eq, wn);
        run_carried(
            &mut rng,
            model,
            h,
            force,
            scales,
            p.mass,
            &stick,
            &mut new_force,
            &mut counts,
        );
    }
    counts.check("stick", 100_000);
}

/// A proof of slip carried over the next steps (`exact::CarriedProof`, made when the slide
/// accelerates whatever the normal deviation) gives the general path's state to rounding
/// at every step, and is never carried over a change of state or force: contacts pushed
/// along the plane by a force beyond the cap (an accelerating slide) or below it (a slide
/// that slows to stick), kicked now and then and now and then given a new force
/// (`run_carried`).
#[test]
fn carried_slip_proofs_equal_the_general_path() {
    use point_mass_impact::model::exact;
    let slip = Carried {
        phase: Phase::Slip,
        proof: exact::slip_proof,
        // The direction rides on h's sign, as in `exact::slip_step`.
        from: |s, h| {
            [
                s.position[1],
                s.velocity[1],
                s.velocity[0],
                s.slip_direction * h,
            ]
        },
    };
    let mut rng = Rng(0x511d);
    let mut counts = CarriedCounts::default();
    for _ in 0..300 {
        let mut p = random_params(&mut rng);
        p.friction_angle = rng.uniform(0.05, 1.4);
        let Ok(probe) = ContactModel::new(p, [0.0, 0.0], [0.0, 0.0]) else {
            continue;
        };
        let wn = probe.normal_oscillator().natural_frequency;
        let press = -p.mass * rng.uniform(1.0, 20.0);
        let x3_eq = (p.gravity_components().1 + press / p.mass) / (wn * wn);
        let cap = p.friction_angle.tan() * p.mass * wn * wn * x3_eq.abs();
        // Beyond the cap the slide accelerates, below it the slide slows.
        let mut push = |rng: &mut Rng| rng.uniform(0.2, 4.0) * rng.pick(&[1.0, -1.0]) * cap;
        let force = [push(&mut rng), press];
        let deviation = x3_eq.abs() * rng.uniform(0.0, 0.3);
        let x = [0.0, x3_eq + rng.uniform(-1.0, 1.0) * deviation];
        let speed = wn * x3_eq.abs() * 10f64.powf(rng.uniform(-1.0, 1.0));
        let v = [
            speed * rng.pick(&[1.0, -1.0]),
            rng.uniform(-1.0, 1.0) * wn * deviation,
        ];
        let Ok(model) = ContactModel::new(p, x, v) else {
            continue;
        };
        let h = std::f64::consts::PI / wn * 10f64.powf(rng.uniform(-3.0, -0.5));
        let scales = (x3_eq, wn);
        run_carried(
            &mut rng,
            model,
            h,
            force,
            scales,
            p.mass,
            &slip,
            &mut push,
            &mut counts,
        );
    }
    counts.check("slip", 50_000);
}

/// One step many binades longer than the flight before a touch-down (9.2e77 s, a fuzzing
/// finding) meets the plane where the height is zero: before, the touch-down came out
/// 23 s late, 5.8 m deep, and the impact threw the mass off at 370 m/s (R_en 1437),
/// a million events of such impacts following. Now the first impacts restitute R_en,
/// and the step ends as any contact step over more than 10^7 periods does: refused,
/// the state kept.
#[test]
fn a_touchdown_in_an_enormous_step_is_where_the_height_is_zero() {
    let (x3, v3, a3) = (2.4823181427958, 0.24061449506579902, -0.0005098038889723378);
    let start = [3.381591571205443, x3];
    let velocity = [0.3315685381182301, v3];
    let mut m = ContactModel::new(Parameters::default(), start, velocity).unwrap();
    let before = *m.state();
    let mut events = Vec::new();
    let result = m.advance(9.189387346053997e77, [0.0, a3], &mut |e| events.push(*e));
    assert!(
        matches!(result, Err(StepError::TooManyPeriods { .. })),
        "{result:?}"
    );
    assert_eq!(*m.state(), before, "a refused step keeps the state");
    // The flight's closed form: x3 + v3 t + a3 t^2 / 2 = 0 on the way down.
    let root = (-v3 - (v3 * v3 - 2.0 * a3 * x3).sqrt()) / a3;
    let Some(Event::Touchdown { time, .. }) = events.first() else {
        panic!("a touch-down first: {events:?}")
    };
    assert_relative_eq!(*time, root, max_relative = 1e-12);
    let ratios: Vec<f64> = events
        .iter()
        .filter_map(|e| match e {
            Event::Separation { record, .. } => Some(record.normal_ratio),
            _ => None,
        })
        .collect();
    assert!(ratios.len() >= 2, "{events:?}");
    let r_en = Parameters::default().normal_restitution;
    // Under the small pressing force each bounce restitutes a little less than R_en.
    assert!(
        ratios.iter().all(|&r| r > 0.5 * r_en && r <= r_en),
        "{ratios:?}"
    );
}

/// The motion is linear in (position, velocity, gravity, force): scaling all four by a
/// power of two scales the trajectory and changes no event. 1000 seeded random cases, 400
/// fixed steps each (so the fast paths and their carried proofs run), at 2^-1000 (speeds
/// near 1e-300 m/s), 2^-520 (depths near 1e-160 m, where squares underflow) and 2^500
/// (near 1e150, where a bound's squares times a frequency squared overflow; from 2^520
/// on, the start's energy passes the model's finite limit and is refused). Before the
/// amplitudes were computed without under- and overflow (`signal::norm`), the small scale
/// stepped past a separation the fast path had "proved" absent, and the large one refused
/// ordinary contacts as unresolvable (33 events refused). Tolerance: the scaled run rounds differently only
/// where it takes `hypot`; a last-ulp change in a root's bracket, carried over 400 steps
/// and several impacts, measured up to 7.8e-12 of the speed and the impact's length: 1e-10.
#[test]
fn the_motion_does_not_depend_on_the_scale() {
    let mut rng = Rng(99);
    let mut impacts = 0;
    for case in 0..1000 {
        let p = random_params(&mut rng);
        let speed = rng.uniform(0.1, 15.0);
        let v = incoming(speed, rng.uniform(0.0, 85.0));
        let x = [0.0, rng.pick(&[0.0, 0.01])];
        let force = [rng.uniform(-5.0, 5.0), 0.0];
        let unscaled = ContactModel::new(p, x, v).unwrap();
        let h = unscaled.contact_time() / rng.uniform(3.0, 30.0);
        let length = speed / unscaled.normal_oscillator().natural_frequency;
        for exponent in [-1000, -520, 500] {
            let k = 2f64.powi(exponent);
            let mut a = unscaled.clone();
            let q = Parameters {
                gravity: p.gravity * k,
                ..p
            };
            let mut b = ContactModel::new(q, [x[0] * k, x[1] * k], [v[0] * k, v[1] * k]).unwrap();
            for step in 0..400 {
                let at = format!("case {case}, scale 2^{exponent}, step {step}, {p:?}");
                a.advance(h, force, &mut |_| {}).unwrap();
                b.advance(h, [force[0] * k, force[1] * k], &mut |_| {})
                    .unwrap_or_else(|e| panic!("{at}: {e:?}"));
                let (sa, sb) = (a.state(), b.state());
                assert_eq!(sa.phase, sb.phase, "{at}");
                assert_eq!(sa.impact_count, sb.impact_count, "{at}");
                for i in 0..2 {
                    assert_relative_eq!(
                        sa.position[i] / length,
                        sb.position[i] / k / length,
                        epsilon = 1e-10
                    );
                    assert_relative_eq!(
                        sa.velocity[i] / speed,
                        sb.velocity[i] / k / speed,
                        epsilon = 1e-10
                    );
                }
            }
            impacts += a.state().impact_count;
        }
    }
    assert!(impacts > 1500, "{impacts}");
}

/// The exact integrator's paths apart (`model::exact_paths`, for the tests above) refuse
/// what the one step entry refuses: a step that is not finite or negative, a force that
/// is not finite, the state unchanged.
#[test]
fn the_exact_paths_apart_refuse_what_the_step_entry_refuses() {
    use point_mass_impact::model::exact_paths::{fast_step, general_step};
    let mut m = ContactModel::new(Parameters::default(), [0.0, 0.0], [1.0, 0.0]).unwrap();
    let before = *m.state();
    for (h, force) in [
        (f64::NAN, [0.0, 0.0]),
        (-1.0, [0.0, 0.0]),
        (f64::INFINITY, [0.0, 0.0]),
        (1e-3, [f64::NAN, 0.0]),
    ] {
        let r = general_step(&mut m, h, force, &mut |_| {});
        assert!(
            matches!(r, Err(StepError::BadStep(_) | StepError::BadForce(_))),
            "{h} {force:?}: {r:?}"
        );
        assert!(!fast_step(&mut m, h, force), "{h} {force:?}");
        assert_eq!(*m.state(), before);
        let r = m.advance(h, force, &mut |_| {});
        assert!(matches!(
            r,
            Err(StepError::BadStep(_) | StepError::BadForce(_))
        ));
    }
}
