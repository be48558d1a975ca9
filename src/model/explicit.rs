//! The explicit integrator of DEM codes: central difference in kick-drift-kick form
//! (velocity Verlet), the linear dashpots taken at the mean of the half-step velocities
//! (solved in closed form, so the scheme stays explicit and second order), contact and
//! slip decided at step ends with an incremental tangential spring, as DEM codes do.

pub use super::contact::MAX_STEPS_PER_ADVANCE;
use super::contact::{Contact, Event, StepError, StopAt};
use super::integrate::Integrate;
use super::state::Phase;

/// The central-difference integrator as one `Integrate`: it keeps no state of its own
/// (the incremental spring is the model's state).
#[derive(Clone, Copy, Debug, Default)]
pub struct CentralDifference;

impl Integrate for CentralDifference {
    /// As `advance_until`, refused first if it would take more than
    /// `MAX_STEPS_PER_ADVANCE` explicit steps (a tiny `dt_explicit` against a long step
    /// would keep the host busy for ever).
    #[inline]
    fn advance(
        &mut self,
        model: &mut Contact,
        h: f64,
        force: [f64; 2],
        stop: StopAt,
        sink: &mut dyn FnMut(&Event),
        work: &mut u64,
    ) -> Result<Option<f64>, StepError> {
        // ceil(h/dt) > N exactly when h/dt > N, N a whole number: no rounding call on
        // every step, the count made only for the message.
        let ratio = h / model.explicit_step;
        if ratio > MAX_STEPS_PER_ADVANCE {
            return Err(StepError::TooManyExplicitSteps {
                steps: ratio.ceil(),
                dt: model.explicit_step,
            });
        }
        // The call's events, for a refusal of the budget (`StepError::after_events`),
        // counted here once a call rather than in the loop once an explicit step.
        let mut events = 0;
        let mut counting = |e: &Event| {
            events += counts(e);
            sink(e)
        };
        advance_until(model, h, force, stop, &mut counting, work)
            .map_err(|e| e.after_events(events))
    }
}

/// Advances by `h` in steps of the model's explicit step; the last step is shortened so
/// that the step ends exactly at `t + h`. `Some(elapsed)` at the end of the first
/// explicit step (before the last) in which an event that `stop` names was found: this
/// integrator knows events only at its step ends. Fails only on a refused per-impact
/// target or on the root-search `work` of its touch-downs (`with_cap` searches) past the
/// step's budget. Unchecked (h, force, the step count): reached only through
/// `CentralDifference`'s `Integrate::advance`, from `ContactModel::advance_general`.
pub(crate) fn advance_until(
    model: &mut Contact,
    h: f64,
    force: [f64; 2],
    stop: StopAt,
    sink: &mut dyn FnMut(&Event),
    work: &mut u64,
) -> Result<Option<f64>, StepError> {
    let dt = model.explicit_step();
    let start = model.state.time;
    // floor(h/dt) by truncation, exact: 0 <= h/dt <= MAX_STEPS_PER_ADVANCE (checked by
    // `CentralDifference::advance`), far below 2^53.
    let n = ((h / dt) as u64) as f64;
    // The last step takes the remainder; within rounding of a whole number of steps the
    // last whole one is the last step. A step shorter than one explicit step (n = 0) is
    // that one short step: never a whole explicit step past the end.
    let full = if n >= 1.0 && h - n * dt <= 1e-12 * dt {
        n - 1.0
    } else {
        n
    };
    let mut k = 0.0;
    while k < full {
        let mut hit = false;
        step(model, dt, force, work, &mut |e: &Event| {
            hit |= stop.matches(e);
            sink(e)
        })?;
        k += 1.0;
        model.state.time = start + k * dt;
        if hit {
            return Ok(Some(k * dt));
        }
    }
    step(model, h - full * dt, force, work, sink)?;
    model.state.time = start + h;
    Ok(None)
}

/// 1 for an event of the motion (a touch-down, a phase change), 0 for the record of a
/// per-impact choice of `zeta_t`, which comes with its touch-down.
fn counts(e: &Event) -> usize {
    usize::from(!matches!(e, Event::DampingChoice { .. }))
}

/// Acceleration `(a1, a3)` of the state's phase with velocity-independent forces only,
/// plus the dashpot rates `(c1, c3) = eta/m` to apply to the velocity.
fn spring_acceleration(model: &Contact, force: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let d = &model.dynamics;
    let s = &model.state;
    let mut a = d.acceleration(force);
    let mut c = [0.0, 0.0];
    if s.phase.in_contact() {
        a[0] -= d.tangential_stiffness * s.spring_elongation / d.mass;
        a[1] -= d.normal_stiffness * s.position[1] / d.mass;
        c[1] = d.normal.damping / d.mass;
        if s.phase == Phase::Stick {
            c[0] = d.tangential.damping / d.mass;
        }
    }
    (a, c)
}

fn step(
    model: &mut Contact,
    dt: f64,
    force: [f64; 2],
    work: &mut u64,
    sink: &mut dyn FnMut(&Event),
) -> Result<(), StepError> {
    let (a, c) = spring_acceleration(model, force);
    let s = model.state;
    // Kick: half a step with the forces at the step start.
    let half = [
        s.velocity[0] + 0.5 * dt * (a[0] - c[0] * s.velocity[0]),
        s.velocity[1] + 0.5 * dt * (a[1] - c[1] * s.velocity[1]),
    ];
    // Drift.
    let x = [s.position[0] + dt * half[0], s.position[1] + dt * half[1]];
    model.state.external_work +=
        force[0] * (x[0] - s.position[0]) + force[1] * (x[1] - s.position[1]);
    model.state.position = x;
    let was_contact = s.phase.in_contact();
    let now_contact = model.explicit_in_contact(x[1], half[1]);
    if now_contact && !was_contact {
        model.state.time += dt;
        model.begin_contact(super::exact::simulated_ratio, work, sink)?;
        sink(&Event::Touchdown {
            time: model.state.time,
            velocity: s.velocity,
        });
        model.state.time -= dt;
    }
    if now_contact {
        // Incremental tangential spring, capped by friction (condition A).
        let d = &model.dynamics;
        let mut elongation = model.state.spring_elongation + dt * half[0];
        let cap = d.friction * d.normal_stiffness * (-x[1]);
        let slipping = d.tangential_stiffness * elongation.abs() > cap;
        if slipping {
            elongation = elongation.signum() * cap / d.tangential_stiffness;
        }
        let phase = if slipping { Phase::Slip } else { Phase::Stick };
        if phase != model.state.phase && model.state.phase.in_contact() {
            let time = model.state.time + dt;
            sink(&if slipping {
                Event::StickToSlip {
                    time,
                    direction: elongation.signum(),
                }
            } else {
                Event::SlipToStick { time }
            });
        }
        model.state.spring_elongation = elongation;
        model.state.slip_direction = if elongation < 0.0 { -1.0 } else { 1.0 };
        model.state.phase = phase;
    } else {
        model.state.spring_elongation = 0.0;
        model.state.phase = Phase::Flight;
    }
    // Kick: the second half step, dashpots at the end velocity (linear, solved exactly).
    let (a, c) = spring_acceleration(model, force);
    let mut v = [
        (half[0] + 0.5 * dt * a[0]) / (1.0 + 0.5 * dt * c[0]),
        (half[1] + 0.5 * dt * a[1]) / (1.0 + 0.5 * dt * c[1]),
    ];
    if now_contact && model.parameters().separation == super::params::Separation::Force {
        // The clamped model: the normal force never pulls.
        let d = &model.dynamics;
        if -d.normal_stiffness * x[1] - d.normal.damping * v[1] < 0.0 {
            v[1] = half[1] + 0.5 * dt * d.acceleration(force)[1];
        }
    }
    model.state.velocity = v;
    if was_contact && !now_contact {
        model.state.time += dt;
        model.end_contact(sink);
        model.state.time -= dt;
    }
    Ok(())
}
