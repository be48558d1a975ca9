//! Helpers shared by the integration tests.
#![allow(dead_code)]

use point_mass_impact::model::formulas::restitution_from_damping_ratio;
use point_mass_impact::model::params::FORCE_ZERO_RESTITUTION_FLOOR;
use point_mass_impact::model::*;

/// SplitMix64: a small seeded generator, so random cases are repeatable.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[(self.next_u64() % items.len() as u64) as usize]
    }
}

/// The paper's impact: `v_i` at `alpha_1` (deg) from the normal, starting at (0, 0).
pub fn incoming(speed: f64, alpha_deg: f64) -> [f64; 2] {
    let a = alpha_deg.to_radians();
    [speed * a.sin(), -speed * a.cos()]
}

/// Parameters for a case given by `zeta_n`, `zeta_t`, `k_t/k_n` (m = 1 kg, k_n = 1e6 N/m).
pub fn case(normal_zeta: f64, tangential_zeta: f64, stiffness_ratio: f64) -> Parameters {
    Parameters {
        normal_restitution: restitution_from_damping_ratio(normal_zeta),
        tangential_damping_ratio: tangential_zeta,
        tangential_stiffness: 1.0e6 * stiffness_ratio,
        ..Parameters::default()
    }
}

/// Simulates one impact from (0, 0) and returns the impact record and the events.
pub fn impact(params: Parameters, velocity: [f64; 2]) -> (ImpactRecord, Vec<Event>) {
    let mut model = ContactModel::new(params, [0.0, 0.0], velocity).expect("valid model");
    let mut events = Vec::new();
    let horizon = 3.0 * model.contact_time();
    model
        .advance(horizon, [0.0, 0.0], &mut |e| events.push(*e))
        .expect("step");
    assert!(
        model.state().impact_count >= 1,
        "the impact ended within 3 t_c"
    );
    (model.state().last_impact, events)
}

/// Relative difference with an absolute floor.
pub fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

/// Random parameters over the ordinary ranges: mass, stiffnesses, restitution, zeta_t,
/// friction (or none), gravity (or none), slope (or level), both separation rules.
/// Under `force`, `R_en` is achieved where it can be (above exp(-2)); below it `eta_n`
/// comes from eq. (1) (the DEM codes' way), so both are exercised without more draws.
pub fn random_params(rng: &mut Rng) -> Parameters {
    let kn = 10f64.powf(rng.uniform(4.0, 7.0));
    let p = Parameters {
        mass: 10f64.powf(rng.uniform(-1.0, 2.0)),
        normal_stiffness: kn,
        tangential_stiffness: kn * 10f64.powf(rng.uniform(-1.5, 1.0)),
        normal_restitution: rng.uniform(0.05, 0.95),
        tangential_damping_ratio: rng.uniform(0.0, 0.9),
        friction_angle: {
            let u = rng.uniform(0.05, 1.4);
            rng.pick(&[u, std::f64::consts::FRAC_PI_2])
        },
        gravity: rng.pick(&[0.0, 9.81]),
        slope: {
            let u = rng.uniform(-0.6, 0.6);
            rng.pick(&[0.0, u])
        },
        separation: rng.pick(&[Separation::Overlap, Separation::Force]),
        ..Parameters::default()
    };
    reachable_normal_damping(p)
}

/// `normal_damping = restitution` where `R_en` is reachable under `force`, else `eq1`.
pub fn reachable_normal_damping(p: Parameters) -> Parameters {
    let normal_damping = if p.normal_restitution > FORCE_ZERO_RESTITUTION_FLOOR {
        NormalDamping::Restitution
    } else {
        NormalDamping::Eq1
    };
    Parameters {
        normal_damping,
        ..p
    }
}
