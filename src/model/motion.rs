//! The closed-form motion of each phase from a given state, with its event functions.
//! Each phase is linear with constant forcing, so every coordinate is a `Signal`.

use super::formulas::Oscillator;
use super::params::Separation;
use super::signal::{Signal, Wave};
use super::state::{Phase, State};

/// Constants the phases need (derived from the parameters and the `zeta_t` in use).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics {
    pub mass: f64,
    pub normal_stiffness: f64,
    pub tangential_stiffness: f64,
    pub normal: Oscillator,
    pub tangential: Oscillator,
    /// `mu = tan(phi)`, infinite for no sliding.
    pub friction: f64,
    pub separation: Separation,
    /// Gravity's components `(a1, a3)`.
    pub gravity: [f64; 2],
}

/// Why a phase ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// Flight to contact: `x3` reaches 0 from above, or (force criterion, below the
    /// surface) the clamped normal force turns compressive again.
    Touchdown,
    /// Force criterion: a mass below the surface in flight rises through `x3 = 0`.
    Emerge,
    /// Contact to flight.
    Separation,
    /// Stick to slip with the spring at `+cap` (`+1`) or `-cap` (`-1`).
    SlipPositive,
    SlipNegative,
    /// Slip to stick: the spring would unload.
    Stick,
}

/// The motion of one phase as functions of local time: two signals whose values and
/// first derivatives give the whole state.
#[derive(Clone, Copy, Debug)]
pub struct Motion {
    /// `x3(t)`; its derivative is `v3`.
    pub normal: Signal,
    /// Flight and slip: `x1(t)`. Stick and at-cap: the spring elongation `s(t)`, with
    /// `x1 = x1_offset + s` and `v1 = s'`.
    pub tangential: Signal,
    pub x1_offset: f64,
}

/// A phase's motion and the functions whose first crossing to `<= 0` ends it.
#[derive(Clone, Copy, Debug)]
pub struct PhaseMotion {
    pub motion: Motion,
    pub events: [(EventKind, Signal); 3],
    pub event_count: usize,
}

impl PhaseMotion {
    pub fn events(&self) -> &[(EventKind, Signal)] {
        &self.events[..self.event_count]
    }

    fn push(&mut self, kind: EventKind, f: Signal) {
        self.events[self.event_count] = (kind, f);
        self.event_count += 1;
    }
}

/// `y'' + 2 beta y' + omega_0^2 y = q` from `(y0, v0)`.
fn oscillation(osc: &Oscillator, y0: f64, v0: f64, q: f64) -> Signal {
    let equilibrium = q / (osc.natural_frequency * osc.natural_frequency);
    let y = y0 - equilibrium;
    Signal::oscillation(
        equilibrium,
        Wave::new(
            osc.decay_rate,
            osc.damped_frequency,
            y,
            (v0 + osc.decay_rate * y) / osc.damped_frequency,
        ),
    )
}

impl Dynamics {
    /// The acceleration `(a1, a3)` from gravity and the external force `(F1, F3)`.
    pub fn acceleration(&self, force: [f64; 2]) -> [f64; 2] {
        [
            self.gravity[0] + force[0] / self.mass,
            self.gravity[1] + force[1] / self.mass,
        ]
    }

    /// The motion of `state.phase` from `state` under the external force `(F1, F3)`.
    // 82 lines: one match over the four phases, each arm the closed form of its phase.
    pub fn phase_motion(&self, state: &State, force: [f64; 2]) -> PhaseMotion {
        let [x1, x3] = state.position;
        let [v1, v3] = state.velocity;
        let [a1, a3] = self.acceleration(force);
        let empty = (EventKind::Touchdown, Signal::default());
        let mut pm = PhaseMotion {
            motion: Motion {
                normal: Signal::quadratic(x3, v3, 0.5 * a3),
                tangential: Signal::quadratic(x1, v1, 0.5 * a1),
                x1_offset: 0.0,
            },
            events: [empty; 3],
            event_count: 0,
        };
        if state.phase == Phase::Flight {
            let height = pm.motion.normal;
            if self.separation == Separation::Force && x3 < 0.0 {
                // k_n x3 + eta_n v3 <= 0 is a compressive force: the contact re-engages.
                let force_off = height.combine(
                    self.normal_stiffness,
                    &height.derivative(),
                    self.normal.damping,
                );
                pm.push(EventKind::Emerge, height.scaled(-1.0));
                pm.push(EventKind::Touchdown, force_off);
            } else {
                pm.push(EventKind::Touchdown, height);
            }
            return pm;
        }
        let x3s = oscillation(&self.normal, x3, v3, a3);
        pm.motion.normal = x3s;
        pm.push(EventKind::Separation, self.separation_function(&x3s));
        let ratio = self.friction * self.normal_stiffness / self.tangential_stiffness;
        let sign = state.slip_direction;
        match state.phase {
            Phase::Flight => unreachable!("handled above"),
            Phase::Stick => {
                let s0 = state.spring_elongation;
                let spring = oscillation(&self.tangential, s0, v1, a1);
                pm.motion.tangential = spring;
                pm.motion.x1_offset = x1 - s0;
                if self.friction.is_finite() {
                    let cap = x3s.scaled(-self.friction * self.normal_stiffness);
                    let k = self.tangential_stiffness;
                    pm.push(EventKind::SlipPositive, cap.combine(1.0, &spring, -k));
                    pm.push(EventKind::SlipNegative, cap.combine(1.0, &spring, k));
                }
            }
            Phase::AtCap => {
                pm.motion.tangential = x3s.scaled(-sign * ratio);
                pm.motion.x1_offset = x1 - state.spring_elongation;
                // sign (a1_cap - a1_slip) and sign (a1_stick - a1_cap): both >= 0 while the
                // boundary holds (a1_cap keeps the spring on the cap).
                let v3s = x3s.derivative();
                let to_slip = v3s
                    .derivative()
                    .combine(-ratio, &x3s, -self.tangential_stiffness * ratio / self.mass)
                    .combine(1.0, &Signal::constant(-sign * a1), 1.0);
                let to_stick =
                    to_slip.combine(-1.0, &v3s, self.tangential.damping * ratio / self.mass);
                let kind = if sign > 0.0 {
                    EventKind::SlipPositive
                } else {
                    EventKind::SlipNegative
                };
                pm.push(kind, to_slip);
                pm.push(EventKind::Stick, to_stick);
            }
            Phase::Slip => {
                // Spring at the cap: -k_t s = sign mu k_n x3, no tangential dashpot.
                let q = sign * self.friction * self.normal_stiffness / self.mass;
                let v1s = Signal::quadratic(v1, a1, 0.0).combine(1.0, &x3s.integral(), q);
                pm.motion.tangential = v1s.integral().combine(1.0, &Signal::constant(x1), 1.0);
                pm.push(
                    EventKind::Stick,
                    v1s.combine(sign, &x3s.derivative(), ratio),
                );
            }
        }
        pm
    }

    /// Positive while the contact lasts: the depth `-x3`, or the normal force.
    fn separation_function(&self, x3: &Signal) -> Signal {
        match self.separation {
            Separation::Overlap => x3.scaled(-1.0),
            Separation::Force => x3.combine(
                -self.normal_stiffness,
                &x3.derivative(),
                -self.normal.damping,
            ),
        }
    }
}
