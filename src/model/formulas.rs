//! The paper's closed-form results (MODEL.md §2-§5), each as a pure function.
//! Equation numbers refer to Nishimura's paper as restated in MODEL.md.

use super::law::Separation;
use std::f64::consts::PI;

/// A linear one-DOF damped oscillator `m y'' + eta y' + k y = 0` (eqs. 8-11, 16-17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillator {
    /// Undamped natural frequency `omega_0 = sqrt(k/m)` (rad/s).
    pub natural_frequency: f64,
    /// Damping ratio `zeta = eta / eta_0`.
    pub damping_ratio: f64,
    /// Critical damping coefficient `eta_0 = 2 sqrt(m k)` (N s/m).
    pub critical_damping: f64,
    /// Damping coefficient `eta = zeta eta_0` (N s/m).
    pub damping: f64,
    /// Decay rate `beta = eta / (2 m) = zeta omega_0` (1/s).
    pub decay_rate: f64,
    /// Damped frequency `omega_d = omega_0 sqrt(1 - zeta^2)` (rad/s).
    pub damped_frequency: f64,
}

impl Oscillator {
    /// The oscillator of mass `m`, stiffness `k` and damping ratio `zeta` in [0, 1).
    pub fn new(mass: f64, stiffness: f64, damping_ratio: f64) -> Self {
        let natural_frequency = (stiffness / mass).sqrt();
        let critical_damping = 2.0 * (mass * stiffness).sqrt();
        Oscillator {
            natural_frequency,
            damping_ratio,
            critical_damping,
            damping: damping_ratio * critical_damping,
            decay_rate: damping_ratio * natural_frequency,
            damped_frequency: natural_frequency * (1.0 - damping_ratio * damping_ratio).sqrt(),
        }
    }
}

/// Eq. (15): `R_en = exp(-zeta pi / sqrt(1 - zeta^2))`.
pub fn restitution_from_damping_ratio(damping_ratio: f64) -> f64 {
    (-damping_ratio * PI / (1.0 - damping_ratio * damping_ratio).sqrt()).exp()
}

/// Eq. (15) inverted (the dimensionless form of eq. 1): `zeta_n = |ln R| / sqrt(pi^2 + ln^2 R)`.
pub fn damping_ratio_from_restitution(restitution: f64) -> f64 {
    let l = restitution.ln();
    l.abs() / (PI * PI + l * l).sqrt()
}

/// Eq. (1): `eta_n = |ln R_en| eta_0n / sqrt(pi^2 + (ln R_en)^2)`.
pub fn normal_damping_coefficient(mass: f64, normal_stiffness: f64, restitution: f64) -> f64 {
    let l = restitution.ln();
    l.abs() * 2.0 * (mass * normal_stiffness).sqrt() / (PI * PI + l * l).sqrt()
}

/// How a sticking impact's normal contact ends: the normal damping ratio and the
/// separation rule fix `omega_dn t_c`, the phase at which the mass takes off, and with it
/// eqs. (19)-(22). A bare `zeta_n` means the paper's overlap end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalContact {
    pub zeta: f64,
    pub separation: Separation,
}

impl NormalContact {
    pub fn overlap(zeta: f64) -> Self {
        NormalContact {
            zeta,
            separation: Separation::Overlap,
        }
    }

    pub fn force(zeta: f64) -> Self {
        NormalContact {
            zeta,
            separation: Separation::Force,
        }
    }

    /// `omega_dn t_c`: pi at the overlap end (eq. 12); the force-zero angle otherwise.
    pub fn angle(&self) -> f64 {
        match self.separation {
            Separation::Overlap => PI,
            Separation::Force => force_zero_angle(self.zeta),
        }
    }

    /// The restitution this end of contact gives (eq. 15, or its force-zero form).
    pub fn restitution(&self) -> f64 {
        match self.separation {
            Separation::Overlap => restitution_from_damping_ratio(self.zeta),
            Separation::Force => force_zero_restitution(self.zeta),
        }
    }
}

impl From<f64> for NormalContact {
    fn from(zeta: f64) -> Self {
        NormalContact::overlap(zeta)
    }
}

/// `omega_dn t_f` at which the normal force `k_n x3 + eta_n x3'` of eq. (10)'s motion
/// returns to zero: `tan(omega_dn t_f) = -2 zeta sqrt(1 - zeta^2) / (1 - 2 zeta^2)` on
/// (pi/2, pi] for `zeta < 1/sqrt(2)` and on (0, pi/2] above (Schwager and Poeschel 2007).
pub fn force_zero_angle(normal_zeta: f64) -> f64 {
    let z = normal_zeta;
    PI - (2.0 * z * (1.0 - z * z).sqrt()).atan2(1.0 - 2.0 * z * z)
}

/// The restitution of the linear spring-dashpot whose contact ends at zero force:
/// `R = exp(-zeta omega_dn t_f / sqrt(1 - zeta^2))`. Falls from 1 at `zeta = 0` to `exp(-2)`
/// as `zeta -> 1`.
pub fn force_zero_restitution(normal_zeta: f64) -> f64 {
    let z = normal_zeta;
    (-z * force_zero_angle(z) / (1.0 - z * z).sqrt()).exp()
}

/// `force_zero_restitution` inverted: the `zeta_n` in [0, 1) whose force-zero contact
/// restitutes `R`, or `None` when `R <= exp(-2)` (or is not in (0, 1]). Bisection on the
/// increasing `zeta omega_dn t_f / sqrt(1 - zeta^2) = -ln R`, to the last bit.
pub fn damping_ratio_from_force_zero_restitution(restitution: f64) -> Option<f64> {
    let target = -restitution.ln();
    if !(target.is_finite() && (0.0..2.0).contains(&target)) {
        return None;
    }
    let decrement = |z: f64| z * force_zero_angle(z) / (1.0 - z * z).sqrt();
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if decrement(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let best = if (decrement(lo) - target).abs() <= (decrement(hi) - target).abs() {
        lo
    } else {
        hi
    };
    Some(best.min(1.0 - f64::EPSILON))
}

/// The part of the normal impulse the spring does not carry, over `m v_n,i`: under the
/// force end of contact `eta_n |x3(t_f)| / (m v_n,i) = 2 zeta/sqrt(1 - zeta^2) R sin(omega_dn t_f)`
/// (the dashpot's impulse, `eta_n` times the penetration left at take-off); 0 at the
/// overlap end, where `x3 = 0` at take-off.
pub fn dashpot_impulse_share(normal: NormalContact) -> f64 {
    match normal.separation {
        Separation::Overlap => 0.0,
        Separation::Force => {
            let z = normal.zeta;
            2.0 * z / (1.0 - z * z).sqrt() * force_zero_restitution(z) * force_zero_angle(z).sin()
        }
    }
}

/// R_et of an impact that slides through the whole contact. The cap acts on the spring
/// force, whose impulse is the normal impulse `m v_n,i (1 + R_en)` less the dashpot's:
/// `R_et = 1 - mu (1 + R_en - dashpot_impulse_share) cot(alpha_1)`; eq. (7) at the overlap end.
pub fn full_sliding_tangential_ratio(mu: f64, normal: NormalContact, incidence_angle: f64) -> f64 {
    1.0 - mu * (1.0 + normal.restitution() - dashpot_impulse_share(normal)) / incidence_angle.tan()
}

/// Eq. (12): contact time `t_c = pi / omega_dn`.
pub fn contact_time(normal: &Oscillator) -> f64 {
    PI / normal.damped_frequency
}

/// Eq. (10): normal penetration during an impact without gravity, `x3(t)`.
pub fn normal_penetration(normal: &Oscillator, incoming_normal_speed: f64, t: f64) -> f64 {
    let wd = normal.damped_frequency;
    -(-normal.decay_rate * t).exp() * incoming_normal_speed / wd * (wd * t).sin()
}

/// Eq. (11): normal velocity during that impact, `x3'(t)`.
pub fn normal_velocity(normal: &Oscillator, incoming_normal_speed: f64, t: f64) -> f64 {
    let (b, wd) = (normal.decay_rate, normal.damped_frequency);
    -((wd * t).cos() - b / wd * (wd * t).sin()) * incoming_normal_speed * (-b * t).exp()
}

/// Eq. (16): tangential displacement while sticking, `x1(t)`.
pub fn tangential_displacement(tangential: &Oscillator, incoming_speed: f64, t: f64) -> f64 {
    let wd = tangential.damped_frequency;
    (-tangential.decay_rate * t).exp() * incoming_speed / wd * (wd * t).sin()
}

/// Eq. (17): tangential velocity while sticking, `x1'(t)`.
pub fn tangential_velocity(tangential: &Oscillator, incoming_speed: f64, t: f64) -> f64 {
    let (b, wd) = (tangential.decay_rate, tangential.damped_frequency);
    ((wd * t).cos() - b / wd * (wd * t).sin()) * incoming_speed * (-b * t).exp()
}

/// `w = omega_dt / omega_dn = sqrt(k_t/k_n) sqrt((1 - zeta_t^2)/(1 - zeta_n^2))` (§5).
/// For another end of contact, `w = omega_dt t_c / pi`, so that eqs. (19)-(22) keep their
/// form (`frequency_ratio_for`).
pub fn frequency_ratio(stiffness_ratio: f64, normal_zeta: f64, tangential_zeta: f64) -> f64 {
    frequency_ratio_for(
        stiffness_ratio,
        NormalContact::overlap(normal_zeta),
        tangential_zeta,
    )
}

/// `w = omega_dt t_c / pi` for the end of contact `normal` (times `angle / pi`, exactly 1
/// at the overlap end, so the paper's values are unchanged to the bit).
pub fn frequency_ratio_for(
    stiffness_ratio: f64,
    normal: NormalContact,
    tangential_zeta: f64,
) -> f64 {
    stiffness_ratio.sqrt()
        * ((1.0 - tangential_zeta * tangential_zeta) / (1.0 - normal.zeta * normal.zeta)).sqrt()
        * (normal.angle() / PI)
}

/// The bracket of eqs. (19)-(20): `cos(pi w) - (beta_t/omega_dt) sin(pi w)`.
pub fn rebound_bracket(stiffness_ratio: f64, normal_zeta: f64, tangential_zeta: f64) -> f64 {
    rebound_bracket_for(
        stiffness_ratio,
        NormalContact::overlap(normal_zeta),
        tangential_zeta,
    )
}

/// The bracket with `w = omega_dt t_c / pi` for the end of contact `normal`.
pub fn rebound_bracket_for(
    stiffness_ratio: f64,
    normal: NormalContact,
    tangential_zeta: f64,
) -> f64 {
    let w = frequency_ratio_for(stiffness_ratio, normal, tangential_zeta);
    let beta_over_wd = tangential_zeta / (1.0 - tangential_zeta * tangential_zeta).sqrt();
    (PI * w).cos() - beta_over_wd * (PI * w).sin()
}

/// Eq. (19), first form: the sticking tangential velocity ratio
/// `R_et = exp(-beta_t pi / omega_dn) [cos(pi w) - (beta_t/omega_dt) sin(pi w)]`.
pub fn sticking_tangential_ratio(
    stiffness_ratio: f64,
    normal_zeta: f64,
    tangential_zeta: f64,
) -> f64 {
    sticking_tangential_ratio_for(
        stiffness_ratio,
        NormalContact::overlap(normal_zeta),
        tangential_zeta,
    )
}

/// Eq. (19) for the end of contact `normal`: the tangential oscillator's velocity ratio at
/// `t_c`, `exp(-beta_t t_c) [cos(pi w) - (beta_t/omega_dt) sin(pi w)]`, `w = omega_dt t_c / pi`.
pub fn sticking_tangential_ratio_for(
    stiffness_ratio: f64,
    normal: NormalContact,
    tangential_zeta: f64,
) -> f64 {
    // beta_t / omega_dn = zeta_t sqrt(k_t/k_n) / sqrt(1 - zeta_n^2): no m or k_n needed.
    let beta_t_over_wdn =
        tangential_zeta * stiffness_ratio.sqrt() / (1.0 - normal.zeta * normal.zeta).sqrt();
    (-beta_t_over_wdn * normal.angle()).exp()
        * rebound_bracket_for(stiffness_ratio, normal, tangential_zeta)
}

/// Eq. (19), second form: `R_en^((zeta_t/zeta_n) sqrt(k_t/k_n))` times the same bracket.
/// Needs `zeta_n > 0`.
pub fn sticking_tangential_ratio_from_restitution(
    stiffness_ratio: f64,
    normal_restitution: f64,
    tangential_zeta: f64,
) -> f64 {
    let normal_zeta = damping_ratio_from_restitution(normal_restitution);
    normal_restitution.powf(tangential_zeta / normal_zeta * stiffness_ratio.sqrt())
        * rebound_bracket(stiffness_ratio, normal_zeta, tangential_zeta)
}

/// Eq. (22): `f = sqrt((1 - zeta_t^2)/zeta_t^2) - tan(pi w)`; Table 1 lists it for `k_t = k_n`.
pub fn table_function(stiffness_ratio: f64, normal_zeta: f64, tangential_zeta: f64) -> f64 {
    table_function_for(
        stiffness_ratio,
        NormalContact::overlap(normal_zeta),
        tangential_zeta,
    )
}

/// Eq. (22) with `w = omega_dt t_c / pi` for the end of contact `normal`.
pub fn table_function_for(
    stiffness_ratio: f64,
    normal: NormalContact,
    tangential_zeta: f64,
) -> f64 {
    let w = frequency_ratio_for(stiffness_ratio, normal, tangential_zeta);
    ((1.0 - tangential_zeta * tangential_zeta) / (tangential_zeta * tangential_zeta)).sqrt()
        - (PI * w).tan()
}

/// The range of `w` that decides the sign rule of eq. (21).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// (a) `0 <= w < 1/2`: `R_et > 0` iff `omega_dt/beta_t > tan(pi w)`, i.e. `f > 0`.
    A = 1,
    /// (b) `1/2 <= w < 1`: never (`R_et <= 0`).
    B = 2,
    /// (c) `1 <= w < 3/2`: `R_et > 0` iff `omega_dt/beta_t < tan(pi w)`, i.e. `f < 0`.
    C = 3,
    /// (d) `3/2 <= w < 2`: always.
    D = 4,
    /// `w >= 2`: the bracket is periodic in `w` with period 2; reduce `w` mod 2.
    Periodic = 5,
}

impl Region {
    /// The region of a frequency ratio `w >= 0`.
    pub fn of(w: f64) -> Region {
        match w {
            w if w < 0.5 => Region::A,
            w if w < 1.0 => Region::B,
            w if w < 1.5 => Region::C,
            w if w < 2.0 => Region::D,
            _ => Region::Periodic,
        }
    }

    /// Eq. (21): does the sticking contact end with `R_et > 0`, judged by the region's rule?
    pub fn predicts_forward_takeoff(
        stiffness_ratio: f64,
        normal_zeta: f64,
        tangential_zeta: f64,
    ) -> bool {
        Self::predicts_forward_takeoff_for(
            stiffness_ratio,
            NormalContact::overlap(normal_zeta),
            tangential_zeta,
        )
    }

    /// Eq. (21) with `w = omega_dt t_c / pi` for the end of contact `normal`.
    pub fn predicts_forward_takeoff_for(
        stiffness_ratio: f64,
        normal: NormalContact,
        tangential_zeta: f64,
    ) -> bool {
        let w = frequency_ratio_for(stiffness_ratio, normal, tangential_zeta);
        let f = |w: f64| {
            ((1.0 - tangential_zeta * tangential_zeta) / (tangential_zeta * tangential_zeta)).sqrt()
                - (PI * w).tan()
        };
        let reduced = w % 2.0;
        match Region::of(reduced) {
            Region::A => tangential_zeta == 0.0 || f(reduced) > 0.0,
            Region::B => false,
            Region::C => tangential_zeta > 0.0 && f(reduced) < 0.0,
            Region::D => true,
            Region::Periodic => unreachable!("w mod 2 is below 2"),
        }
    }
}

/// The three cases of the rigid-body impact (MODEL.md §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RigidBodyCase {
    /// `tan a1 > mu (1 + R_en)`: slides through the impact with `R_et` of eq. (7).
    Sliding(f64),
    /// `tan a1 = mu (1 + R_en)`: `R_et = 0`, take-off along the normal.
    NormalTakeOff,
    /// `tan a1 < mu (1 + R_en)`: eq. (7) would give the contained (negative) value, a
    /// rebound toward the incident side; friction is not fully mobilised and `R_et = 0`
    /// is the full-loss case.
    NotFullyMobilised(f64),
}

impl RigidBodyCase {
    /// Eq. (7) with its case split, for friction coefficient `mu` (may be infinite),
    /// restitution `R_en` and incidence angle `alpha_1` from the normal.
    pub fn classify(mu: f64, normal_restitution: f64, incidence_angle: f64) -> RigidBodyCase {
        let threshold = mu * (1.0 + normal_restitution);
        let tan_a1 = incidence_angle.tan();
        let ratio = rigid_body_tangential_ratio(mu, normal_restitution, incidence_angle);
        if tan_a1 > threshold {
            RigidBodyCase::Sliding(ratio)
        } else if tan_a1 == threshold {
            RigidBodyCase::NormalTakeOff
        } else {
            RigidBodyCase::NotFullyMobilised(ratio)
        }
    }

    /// The physical ratio: eq. (7) where friction is fully mobilised, else 0.
    pub fn physical_ratio(self) -> f64 {
        match self {
            RigidBodyCase::Sliding(r) => r,
            _ => 0.0,
        }
    }
}

/// Eq. (7): `R_et = 1 - mu (1 + R_en) cot a1` (unclamped). Infinite `mu` gives `-inf`.
pub fn rigid_body_tangential_ratio(mu: f64, normal_restitution: f64, incidence_angle: f64) -> f64 {
    if incidence_angle == 0.0 {
        return f64::NEG_INFINITY;
    }
    1.0 - mu * (1.0 + normal_restitution) / incidence_angle.tan()
}

/// Eq. (6): the rigid-body take-off tangential speed `v_t,r = v_i (sin a1 - mu (1+R_en) cos a1)`.
pub fn rigid_body_takeoff_tangential_speed(
    speed: f64,
    mu: f64,
    normal_restitution: f64,
    incidence_angle: f64,
) -> f64 {
    speed * (incidence_angle.sin() - mu * (1.0 + normal_restitution) * incidence_angle.cos())
}

/// Eq. (B): the reflection angle while sliding, `tan a2 = (R_et / R_en) tan a1` (measured
/// from the normal, positive on the far side from the incoming direction).
pub fn sliding_reflection_angle(
    tangential_ratio: f64,
    normal_restitution: f64,
    incidence_angle: f64,
) -> f64 {
    (tangential_ratio / normal_restitution * incidence_angle.tan()).atan()
}
