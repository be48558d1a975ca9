//! The exact integrator's per-instance cache, kept with the model's state (a copy of the
//! model carries it): the maps of the last step size and force, and the proofs carried.
//! Plain data, so that the model holding it does not depend on the integrator.

/// The maps of both oscillators for the last step size used in stick (NaN: none yet),
/// and the terms of the last external force (NaN: none yet): the divisions a fast step
/// would otherwise repeat every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickPropagator {
    pub h: f64,
    pub normal: [f64; 4],
    pub tangential: [f64; 4],
    /// The normal deviation's integrals over `h` (`integrals_map`), for slip.
    pub normal_integrals: [f64; 4],
    pub force: ForceTerms,
    /// The proof of stick carried (`stick_step`).
    pub proof: CarriedProof,
    /// The proof of slip carried (`slip_step`).
    pub slip_proof: CarriedProof,
}

/// A sticking or slipping contact proved event-free for all time ahead (see `stick_step`
/// and `prove_slip`), carried to the next steps: the exact motion from the proved state
/// never reaches an event, and the amplitudes only decay along it, so the proof holds for
/// the states the steps then compute, up to their rounding. The proof is made with twice
/// the margin a step needs, and reused for at most `REUSE` steps that start exactly from
/// the state the previous one committed, under the same force (so no one else changed
/// the state in between): the rounding of those steps moves the amplitudes by about
/// `REUSE * 8 * 2^-53 * (1 + w0/w_d)` of the terms the margin is relative to, far inside
/// the margin's other half for `w0/w_d <= 1000` (checked when the proof is made).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarriedProof {
    /// Steps that may still reuse the proof (0: none).
    pub remaining: u32,
    /// The state a step must start from to reuse it: (x3, v3, spring, v1) in stick,
    /// (x3, v3, v1, slip direction x h) in slip.
    pub from: [f64; 4],
}

impl CarriedProof {
    pub(crate) const NONE: CarriedProof = CarriedProof {
        remaining: 0,
        from: [f64::NAN; 4],
    };

    /// The steps that may reuse the proof after a step from `start`: one fewer than this
    /// proof's when the step starts where the proof was left, else (a new proof being
    /// needed) `REUSE` when `prove` holds for all time, 0 when only for the step, `None`
    /// when an event may occur within it.
    #[inline(always)]
    pub(crate) fn carry_or_prove(
        self,
        start: [f64; 4],
        prove: impl FnOnce() -> Option<bool>,
    ) -> Option<u32> {
        if self.remaining > 0 && self.from == start {
            Some(self.remaining - 1)
        } else {
            prove().map(|for_all_time| for_all_time as u32 * REUSE)
        }
    }
}

/// Steps that reuse one proof before it is made again.
const REUSE: u32 = 64;

impl Default for StickPropagator {
    fn default() -> Self {
        StickPropagator {
            h: f64::NAN,
            normal: [0.0; 4],
            tangential: [0.0; 4],
            normal_integrals: [0.0; 4],
            force: ForceTerms {
                force: [f64::NAN; 2],
                acceleration: [0.0; 2],
                normal_equilibrium: 0.0,
                spring_equilibrium: 0.0,
                cap_ratio: 0.0,
                cap_acceleration: 0.0,
                inverse_damped_frequency: [0.0; 2],
            },
            proof: CarriedProof::NONE,
            slip_proof: CarriedProof::NONE,
        }
    }
}

/// What a fast step needs of one external force, computed as the general path computes
/// it (so bit for bit the same values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceTerms {
    pub force: [f64; 2],
    /// `g + F / m` along (x1, x3).
    pub acceleration: [f64; 2],
    /// `x3_eq = a3 / w0_n^2`: the normal oscillator's equilibrium.
    pub normal_equilibrium: f64,
    /// `s_eq = a1 / w0_t^2`: the spring's equilibrium in stick.
    pub spring_equilibrium: f64,
    /// `mu k_n / k_t`: the spring elongation per unit depth at the cap.
    pub cap_ratio: f64,
    /// `mu k_n / m`: the friction force per unit depth and mass.
    pub cap_acceleration: f64,
    /// `1 / w_d` of the normal and the tangential oscillators (for the amplitude bounds).
    pub inverse_damped_frequency: [f64; 2],
}
