//! The exact integrator's general path: each phase in closed form, the first event
//! located by root isolation, handled at its instant, until the step's end.

use crate::model::contact::{
    CAP_HORIZON, Contact, Event, MAX_PERIODS_PER_STEP, MAX_SEARCH_WORK_PER_STEP, StepError, StopAt,
};
use crate::model::motion::{EventKind, PhaseMotion};
use crate::model::state::Phase;

/// Events handled inside one call before the step is abandoned (about a second of work):
/// a step that long is far too large for the motion, and the master can retry smaller.
pub const MAX_EVENTS_PER_STEP: usize = 1_000_000;

/// Phase changes at one instant before the step is abandoned.
pub const MAX_ZERO_LENGTH_EVENTS: usize = 64;
/// Refused events (a phase that would not hold: a grazing touch) in one step before the
/// step is abandoned. A state so far outside the floating-point range of its own motion
/// (g = 1e300 m/s2 against a tiny friction cap, found by libFuzzer) can refuse the same
/// event again and again, each time a few ulps later, for ever.
pub const MAX_REFUSED_EVENTS: usize = 32;

const KINDS: usize = 6;

fn kind_index(kind: EventKind) -> usize {
    match kind {
        EventKind::Touchdown => 0,
        EventKind::Emerge => 1,
        EventKind::Separation => 2,
        EventKind::SlipPositive => 3,
        EventKind::SlipNegative => 4,
        EventKind::Stick => 5,
    }
}

/// Advances `model` by `h >= 0` (0: only the events due at this instant).
pub(crate) fn advance(
    model: &mut Contact,
    h: f64,
    force: [f64; 2],
    sink: &mut dyn FnMut(&Event),
) -> Result<(), StepError> {
    advance_until(model, h, force, StopAt::NEVER, sink).map(|_| ())
}

/// As `advance`, returning `Some(elapsed)` right after handling the first event that
/// `stop` names once time has moved past the step's start.
#[inline]
pub(crate) fn advance_until(
    model: &mut Contact,
    h: f64,
    force: [f64; 2],
    stop: StopAt,
    sink: &mut dyn FnMut(&Event),
) -> Result<Option<f64>, StepError> {
    advance_counted(model, h, force, stop, sink, &mut 0)
}

/// As `advance_until`, the root-search work added to `work`, which the whole call (a
/// touch-down's `with_cap` search included) keeps within `MAX_SEARCH_WORK_PER_STEP`.
// One pass of the event loop, read top to bottom (search, budget, apply, a touch of the
// cap, the event, the bounds); its parts are first_event, charge_pass and Counts.
#[inline(never)]
pub(crate) fn advance_counted(
    model: &mut Contact,
    h: f64,
    force: [f64; 2],
    stop: StopAt,
    sink: &mut dyn FnMut(&Event),
    work: &mut u64,
) -> Result<Option<f64>, StepError> {
    let start = model.state.time;
    let mut elapsed = 0.0;
    let mut n = Counts::default();
    loop {
        let remaining = h - elapsed;
        let search = search_bound(model, remaining);
        let pm = model.dynamics.phase_motion(&model.state, force);
        let now = model.state.time;
        let first = first_event(model, &pm, &n.refused, search, work);
        charge_pass(model, &n, work)?;
        let Some((t, kind)) = first else {
            return finish_without_event(model, &pm, force, search, remaining, start + h);
        };
        apply(model, &pm, t, force);
        elapsed += t;
        model.state.time = start + elapsed;
        if model.state.time != now {
            n.zero_length = 0;
            n.refused = [false; KINDS];
        }
        if model.state.phase == Phase::Stick
            && n.touches < touches_allowed(model, elapsed)
            && grazes_cap(&pm, kind, t)
        {
            // A touch of the cap, not a crossing: the motion stays in stick, and the
            // function is looked for again only past this instant. Each touch cost a
            // search as an event does: both share the step's event bound.
            n.refused[kind_index(kind)] = true;
            n.touches += 1;
            n.check_events(model)?;
            continue;
        }
        let mut hit = false;
        let handled = if stop.is_never() {
            handle(model, kind, force, sink, work)
        } else {
            handle(
                model,
                kind,
                force,
                &mut |e: &Event| {
                    hit |= stop.matches(e);
                    sink(e)
                },
                work,
            )
        }
        .map_err(|e| e.after_events(n.events + n.touches))?;
        if handled {
            n.events += 1;
            n.refused = [false; KINDS];
            // Early return after an event past the step's start and before its end.
            if hit && elapsed > 0.0 && elapsed < h {
                return Ok(Some(elapsed));
            }
        } else {
            n.refused[kind_index(kind)] = true;
            n.refusals += 1;
        }
        if model.state.time == now {
            n.zero_length += 1;
        }
        n.check(model)?;
    }
}

/// One unit of work for a pass of the event loop itself (building the phase's motion,
/// applying it); past the budget the step is refused.
#[inline]
fn charge_pass(model: &Contact, n: &Counts, work: &mut u64) -> Result<(), StepError> {
    *work += 1;
    if *work > MAX_SEARCH_WORK_PER_STEP {
        return Err(StepError::SearchBudget {
            time: model.state.time,
            events: n.events + n.touches,
            work: *work,
            integrator: crate::model::params::Integrator::Exact,
        });
    }
    Ok(())
}

/// The rest of the step when no event lies within the search: taken whole if the search
/// covered it, else refused (the search bound stops short of a step of too many periods).
#[inline]
fn finish_without_event(
    model: &mut Contact,
    pm: &PhaseMotion,
    force: [f64; 2],
    search: f64,
    remaining: f64,
    end_time: f64,
) -> Result<Option<f64>, StepError> {
    if search < remaining {
        let d = &model.dynamics;
        let fastest = d.normal.damped_frequency.max(d.tangential.damped_frequency);
        return Err(StepError::TooManyPeriods {
            periods: remaining * fastest / std::f64::consts::TAU,
            time: model.state.time,
        });
    }
    apply(model, pm, remaining, force);
    model.state.time = end_time;
    Ok(None)
}

/// What one step of `advance_until` has done so far, against its bounds.
#[derive(Default)]
struct Counts {
    events: usize,
    /// Phase changes at the current instant.
    zero_length: usize,
    /// The event kinds refused at the current instant.
    refused: [bool; KINDS],
    refusals: usize,
    /// Touches of the cap (`grazes_cap`), which share the event bound.
    touches: usize,
}

impl Counts {
    fn check_events(&self, model: &Contact) -> Result<(), StepError> {
        if self.events + self.touches > MAX_EVENTS_PER_STEP {
            return Err(StepError::EventStorm {
                time: model.state.time,
                events: self.events + self.touches,
            });
        }
        Ok(())
    }

    fn check(&self, model: &Contact) -> Result<(), StepError> {
        if self.refusals > MAX_REFUSED_EVENTS {
            return Err(StepError::Unresolved {
                time: model.state.time,
                refusals: self.refusals,
            });
        }
        if self.zero_length > MAX_ZERO_LENGTH_EVENTS {
            return Err(StepError::EventStorm {
                time: model.state.time,
                events: self.events + self.touches,
            });
        }
        self.check_events(model)
    }
}

/// How far this pass searches for an event. Root isolation walks the oscillations:
/// searching a contact over more than MAX_PERIODS_PER_STEP of them (say 1e300 s of an
/// undamped spring) would keep the host busy for ever. The search goes that far at most;
/// a contact with no event within it while more of the step remains is refused (the
/// caller keeps the state).
fn search_bound(model: &Contact, remaining: f64) -> f64 {
    if model.state.phase == Phase::Flight {
        remaining
    } else {
        let d = &model.dynamics;
        let fastest = d.normal.damped_frequency.max(d.tangential.damped_frequency);
        remaining.min(MAX_PERIODS_PER_STEP * std::f64::consts::TAU / fastest)
    }
}

/// The first event within `search` of the phase's motion, its time from now and kind
/// (time 0: an event function already heading out), the search's work added to `work`.
/// A refused event is looked for again only from the next representable time on.
fn first_event(
    model: &Contact,
    pm: &PhaseMotion,
    refused: &[bool; KINDS],
    search: f64,
    work: &mut u64,
) -> Option<(f64, EventKind)> {
    let now = model.state.time;
    let next_tick = (now.abs().next_up() - now.abs()) * 2.0;
    // A long contact search looks in windows growing 64-fold from 64 periods, so its
    // cost follows the time to the first event rather than the search bound: one event
    // function with no crossing (separation, deep in the plane) no longer walks all 10^7
    // periods while another's crossing is near. Windows restart at 0, so the first
    // crossing found is the first within the search.
    let period = if model.state.phase == Phase::Flight {
        f64::INFINITY
    } else {
        let d = &model.dynamics;
        std::f64::consts::TAU / d.normal.damped_frequency.max(d.tangential.damped_frequency)
    };
    let mut window = (64.0 * period).min(search);
    let mut first: Option<(f64, EventKind)> = None;
    loop {
        for (kind, f) in pm.events() {
            let is_refused = refused[kind_index(*kind)];
            if !is_refused && f.heading() < 0.0 {
                first = Some((0.0, *kind));
                break;
            }
            let from = if is_refused {
                next_tick.min(window)
            } else {
                0.0
            };
            let horizon = first.map_or(window, |(t, _)| t);
            if let Some(t) = f.first_crossing_counted(from, horizon, work) {
                if first.is_none_or(|(best, _)| t < best) {
                    first = Some((t, *kind));
                }
            }
        }
        if first.is_some() || window >= search {
            return first;
        }
        window = (window * 64.0).min(search);
    }
}

/// A spring touches its cap at most once a period in each direction; more touches than
/// that within a step are rounding noise of a state at the edge of the floating-point
/// range, and are handled as the events they look like (refused or taken), so that the
/// step's refusal and event bounds keep its work finite.
fn touches_allowed(model: &Contact, elapsed: f64) -> usize {
    let d = &model.dynamics;
    let fastest = d.normal.damped_frequency.max(d.tangential.damped_frequency);
    let periods = elapsed * fastest / std::f64::consts::TAU;
    // At most as many as the events a step may hold (each touch costs a search too).
    (2.0 * periods + 4.0).min(MAX_EVENTS_PER_STEP as f64) as usize
}

/// Whether a stick-to-slip crossing at `t` is a graze: the spring force touching the cap
/// without passing it. The slip function's local minimum near `t` (its quadratic model
/// from the value, slope and curvature there) lies within rounding of zero, as when an
/// undamped spring (`zeta_t = 0`) oscillates at rest with its peak force on the cap:
/// rounding alone would read each touch as a slip lasting a few ulps of the period.
fn grazes_cap(pm: &PhaseMotion, kind: EventKind, t: f64) -> bool {
    const REL: f64 = 64.0 * f64::EPSILON;
    if !matches!(kind, EventKind::SlipPositive | EventKind::SlipNegative) {
        return false;
    }
    let Some((_, f)) = pm.events().iter().find(|(k, _)| *k == kind) else {
        return false;
    };
    let jet = f.jet(t);
    let [value, slope, curvature] = jet.value;
    // slope * (slope / curvature): the quotient is a time, so the product scales as the
    // value does and neither underflows nor overflows where the values themselves do not.
    curvature > 0.0 && value - 0.5 * slope * (slope / curvature) >= -REL * jet.scale[0]
}

/// The take-off `R_et` of the impact starting now, simulated by the exact integrator
/// on a copy with `zeta_t` fixed (friction cap, gravity and the external force of the
/// last step included); `None` if the contact does not end within `CAP_HORIZON`
/// contact times or the copy's step fails.
pub fn simulated_ratio(model: &Contact, zeta: f64, work: &mut u64) -> Option<f64> {
    let mut copy = model.with_fixed_zeta(zeta);
    let force = model.state.external_force;
    let count = copy.state.impact_count;
    let stop = StopAt {
        impacts: true,
        stick_slip: false,
    };
    let mut left = CAP_HORIZON * model.contact_time();
    // A touch-down found just after this instant (a rounding above the plane) ends
    // the first call: go on until the separation or the horizon.
    for _ in 0..4 {
        match advance_counted(&mut copy, left, force, stop, &mut |_| {}, work) {
            Ok(_) if copy.state.impact_count > count => {
                return Some(copy.state.last_impact.tangential_ratio);
            }
            Ok(Some(elapsed)) if elapsed < left => left -= elapsed,
            _ => return None,
        }
    }
    None
}

/// Handles only the events due at the current instant.
pub(crate) fn resolve_instant(
    model: &mut Contact,
    force: [f64; 2],
    sink: &mut dyn FnMut(&Event),
) -> Result<(), StepError> {
    advance(model, 0.0, force, sink)
}

/// Moves the state along the phase's closed form by `t` (0 leaves it untouched).
fn apply(model: &mut Contact, pm: &PhaseMotion, t: f64, force: [f64; 2]) {
    if t == 0.0 {
        return;
    }
    let m = &pm.motion;
    let s = &mut model.state;
    let (x3, v3) = m.normal.value_and_slope(t);
    let (tangential, rate) = m.tangential.value_and_slope(t);
    let (x1, v1, spring) = match s.phase {
        Phase::Stick | Phase::AtCap => (m.x1_offset + tangential, rate, tangential),
        Phase::Slip => (
            tangential,
            rate,
            -s.slip_direction * ratio(&model.dynamics) * x3,
        ),
        Phase::Flight => (tangential, rate, 0.0),
    };
    s.external_work += force[0] * (x1 - s.position[0]) + force[1] * (x3 - s.position[1]);
    s.position = [x1, x3];
    s.velocity = [v1, v3];
    s.spring_elongation = spring;
}

/// Handles one event at the current instant; `Ok(false)` when it is refused (the other
/// phase would not hold: a grazing touch), leaving the model unchanged; an error when a
/// touch-down's per-impact target is refused.
fn handle(
    model: &mut Contact,
    kind: EventKind,
    force: [f64; 2],
    sink: &mut dyn FnMut(&Event),
    work: &mut u64,
) -> Result<bool, StepError> {
    Ok(match kind {
        EventKind::Touchdown => {
            let mut trial = model.clone();
            let mut pending = None;
            // A refused target counts only for a touch-down that holds (the normal motion
            // decides that, whatever zeta_t).
            let begun = trial.begin_contact(simulated_ratio, work, &mut |e| pending = Some(*e));
            trial.choose_contact_phase(force);
            // Only the contact's end matters here; a degenerate stick/slip choice is no
            // reason to let the mass pass through the plane.
            let pm = trial.dynamics.phase_motion(&trial.state, force);
            let stays = pm
                .events()
                .iter()
                .all(|(k, f)| *k != EventKind::Separation || f.heading() >= 0.0);
            if !stays {
                return Ok(false);
            }
            begun?;
            *model = trial;
            if let Some(e) = pending {
                sink(&e);
            }
            sink(&Event::Touchdown {
                time: model.state.time,
                velocity: model.state.touchdown.velocity,
            });
            if model.state.phase != Phase::Stick {
                report_phase(model, sink);
            }
            true
        }
        // Below the surface and rising through it: only the event functions change.
        EventKind::Emerge => true,
        EventKind::Separation => {
            let mut trial = model.state;
            trial.phase = Phase::Flight;
            // Put the state exactly on the boundary it reached (it is there to the precision
            // of the event): a residue of the contact's closed form, of the order of eps
            // times the oscillation's amplitude, must not read as an immediate touch-down
            // in the flight that follows.
            let d = &model.dynamics;
            trial.position[1] = match d.separation {
                crate::model::params::Separation::Overlap => trial.position[1].max(0.0),
                // Zero normal force: k_n x3 + eta_n v3 = 0.
                crate::model::params::Separation::Force => {
                    (-d.normal.damping * trial.velocity[1] / d.normal_stiffness).min(0.0)
                }
            };
            let pm = model.dynamics.phase_motion(&trial, force);
            if !heads_inward(&pm) {
                return Ok(false);
            }
            model.state.position[1] = trial.position[1];
            model.end_contact(sink);
            true
        }
        EventKind::SlipPositive | EventKind::SlipNegative | EventKind::Stick => {
            let before = (model.state.phase, model.state.slip_direction);
            let saved = model.state;
            let after = model.choose_contact_phase(force);
            if after == before.0
                && (after == Phase::Stick || model.state.slip_direction == before.1)
            {
                model.state = saved;
                return Ok(false);
            }
            report_phase(model, sink);
            true
        }
    })
}

fn report_phase(model: &Contact, sink: &mut dyn FnMut(&Event)) {
    let time = model.state.time;
    match model.state.phase {
        Phase::Slip => sink(&Event::StickToSlip {
            time,
            direction: model.state.slip_direction,
        }),
        Phase::Stick => sink(&Event::SlipToStick { time }),
        Phase::AtCap => sink(&Event::AtCap {
            time,
            direction: model.state.slip_direction,
        }),
        Phase::Flight => {}
    }
}

/// Whether every event function of a phase stays on its inner side from `t = 0`.
fn heads_inward(pm: &PhaseMotion) -> bool {
    pm.events().iter().all(|(_, f)| f.heading() >= 0.0)
}

/// `mu k_n / k_t`: the spring elongation per unit depth at the cap.
pub(super) fn ratio(d: &crate::model::motion::Dynamics) -> f64 {
    d.friction * d.normal_stiffness / d.tangential_stiffness
}
