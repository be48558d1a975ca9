//! Physics invariants under stress: random parameters, start states, step sizes and
//! external forces (constant over each step, changed between steps), checked after every
//! step of the exact integrator:
//! - the mechanical energy never rises by more than the external work;
//! - the mass never ends deeper in the plane than the bound below;
//! - time and the impact count only grow, and every output is finite;
//! - step-split invariance: the same steps cut in pieces give the same state.
//!
//! The depth bound. The normal motion does not depend on the tangential one. With the
//! load into the plane P = m g cos(theta) - F3 held over a step, the function
//! Phi = m v3^2 / 2 + k_n min(x3, 0)^2 / 2 + P x3 has dPhi/dt = -eta_n v3^2 <= 0 in
//! contact, 0 in flight, and k_n x3 v3 <= 0 in the force rule's flight below the surface
//! (there v3 > 0 until the contact re-engages). So Phi can only grow where P changes, by
//! (P_new - P_old) x3, and at a depth d: k_n d^2 / 2 - P d <= Phi <= Phi_bound, that is
//! d <= (P + sqrt(P^2 + 2 k_n Phi_bound)) / k_n.
//! Tolerance: 1e-9 of the energies involved (rounding over up to a few thousand events).

mod common;
use common::*;
use point_mass_impact::model::*;

/// `common::random_params` with any of the three rules that need no target.
fn params(rng: &mut Rng) -> Parameters {
    let rule = rng.pick(&[
        TangentialDamping::Given,
        TangentialDamping::EqualToNormal,
        TangentialDamping::RigidBodyPerImpact,
    ]);
    Parameters {
        tangential_damping: rule,
        ..random_params(rng)
    }
}

struct Check {
    phi_bound: f64,
    load: f64,
    scale: f64,
}

fn phi(p: &Parameters, s: &State, load: f64) -> f64 {
    let (x3, v3) = (s.position[1], s.velocity[1]);
    0.5 * p.mass * v3 * v3 + 0.5 * p.normal_stiffness * x3.min(0.0).powi(2) + load * x3
}

#[test]
fn invariants_hold_over_random_cases_with_external_forces() {
    let mut rng = Rng(0x57e55);
    let (mut cases, mut steps, mut impacts, mut deepest) = (0, 0, 0u64, 0.0f64);
    for _ in 0..20_000 {
        let p = params(&mut rng);
        let speed = rng.uniform(0.1, 15.0);
        let v = incoming(speed, rng.uniform(0.0, 85.0));
        let lift = rng.uniform(0.0, 0.05);
        let start = [0.0, rng.pick(&[0.0, lift])];
        let Ok(mut m) = ContactModel::new(p, start, v) else {
            continue;
        };
        cases += 1;
        let weight = p.mass * p.gravity;
        let mut check = Check {
            phi_bound: f64::NAN,
            load: 0.0,
            scale: 0.0,
        };
        let (mut time, mut count) = (0.0, 0);
        for k in 0..20 {
            // Forces up to a few body weights (or 50 N without gravity), either sign.
            let scale = weight.max(50.0 / p.mass.max(1.0)) * 3.0;
            let force = [rng.uniform(-scale, scale), rng.uniform(-scale, scale)];
            let load = p.mass * p.gravity * p.slope.cos() - force[1];
            if k == 0 {
                check.phi_bound = phi(&p, m.state(), load);
                check.scale = check.phi_bound.abs() + m.energy().abs() + 1.0;
            } else {
                check.phi_bound += (load - check.load) * m.state().position[1];
            }
            check.load = load;
            let h = 10f64.powf(rng.uniform(-5.0, -1.0));
            let e0 = m.state().initial_energy;
            match m.advance(h, force, &mut |_| {}) {
                Ok(()) => {}
                // A degenerate contact the model gives up on (the step is discarded).
                Err(StepError::EventStorm { .. } | StepError::Unresolved { .. }) => break,
                Err(e) => panic!("{e}"),
            }
            steps += 1;
            let s = *m.state();
            let tol = 1e-9 * (check.scale + s.external_work.abs() + e0.abs());
            // Energy: never more than the start plus the work of the external forces.
            assert!(
                m.energy() <= e0 + s.external_work + tol,
                "energy rose: {} > {} + {}",
                m.energy(),
                e0,
                s.external_work
            );
            // Depth: within the bound, and Phi below its bound.
            let now = phi(&p, &s, load);
            assert!(
                now <= check.phi_bound + tol,
                "Phi {now} above its bound {}",
                check.phi_bound
            );
            let kn = p.normal_stiffness;
            let bound = (load + (load * load + 2.0 * kn * check.phi_bound.max(0.0)).sqrt()) / kn;
            let depth = -s.position[1];
            assert!(
                depth <= bound * (1.0 + 1e-9) + 1e-15,
                "depth {depth} beyond the bound {bound}"
            );
            deepest = deepest.max(depth / bound.max(f64::MIN_POSITIVE));
            // Monotone time and impact count; finite outputs.
            assert!(s.time > time && s.impact_count >= count);
            time = s.time;
            count = s.impact_count;
            let f = m.contact_forces();
            let outputs = [
                s.position[0],
                s.position[1],
                s.velocity[0],
                s.velocity[1],
                f.normal(),
                f.tangential(),
                m.energy(),
                m.energy_dissipated(),
                s.external_work,
            ];
            assert!(outputs.iter().all(|v| v.is_finite()), "{outputs:?}");
        }
        impacts += u64::from(count);
    }
    println!(
        "{cases} cases, {steps} steps, {impacts} impacts; deepest penetration {:.3} of its bound",
        deepest
    );
    assert!(
        cases >= 18_000 && impacts >= 10_000,
        "{cases} cases, {impacts} impacts"
    );
}

#[test]
fn step_split_invariance_with_external_forces() {
    let mut rng = Rng(0x5b117);
    let mut compared = 0;
    for _ in 0..300 {
        let p = params(&mut rng);
        let v = incoming(rng.uniform(0.5, 12.0), rng.uniform(0.0, 80.0));
        let Ok(whole) = ContactModel::new(p, [0.0, 0.02], v) else {
            continue;
        };
        let mut whole = whole;
        let mut cut = whole;
        for _ in 0..5 {
            let force = [rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0)];
            let h = 10f64.powf(rng.uniform(-3.0, -1.5));
            let pieces = 1 + (rng.next_u64() % 40) as usize;
            if whole.advance(h, force, &mut |_| {}).is_err() {
                break;
            }
            for _ in 0..pieces {
                cut.advance(h / pieces as f64, force, &mut |_| {}).unwrap();
            }
        }
        let (a, b) = (whole.state(), cut.state());
        let scale = a.velocity[0].abs().max(a.velocity[1].abs()).max(1.0);
        for i in 0..2 {
            assert!(
                (a.velocity[i] - b.velocity[i]).abs() <= 1e-9 * scale,
                "{:?} vs {:?}",
                a.velocity,
                b.velocity
            );
            assert!(
                (a.position[i] - b.position[i]).abs() <= 1e-9 * (a.position[i].abs() + 1e-3),
                "{:?} vs {:?}",
                a.position,
                b.position
            );
        }
        assert_eq!(a.impact_count, b.impact_count);
        compared += 1;
    }
    assert!(compared >= 250);
}
