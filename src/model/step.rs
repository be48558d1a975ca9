//! The one step entry of the model, and its construction: the model (`contact`) is
//! data, held with the integrators' state (`stepper`); these pick the integrator (an
//! `Integrate`: `exact::Exact`, `explicit::CentralDifference`) and settle the start.

use super::contact::{
    Contact, Event, MAX_SEARCH_WORK_PER_STEP, ModelError, StepError, StopAt, is_finite,
};
use super::explicit::CentralDifference;
use super::integrate::Integrate;
use super::params::{Integrator, Parameters, TangentialDamping};
use super::state::{Phase, State};
use super::stepper::ContactModel;

/// What each segment of a step taken in segments costs against the step's root-search
/// budget: a segment's set-up and the master's callback between segments cost about what
/// this many evaluations of the event functions do, so a step stops at 125,000 segments
/// (about 0.1 s of ours, the callbacks' time aside) if nothing else stops it first.
pub const SEGMENT_WORK: u64 = 16;

/// The bounds one step shares across its segments (`ContactModel::advance_segment`).
#[derive(Clone, Copy, Debug, Default)]
pub struct StepBudget {
    /// Root-search work of the step so far, with `SEGMENT_WORK` a segment.
    pub work: u64,
    /// Segments that ended at an event so far.
    pub events: usize,
}

impl ContactModel {
    /// A model at time 0 with the given position `(x1, x3)` and velocity `(v1, v3)`.
    /// Rule `TargetRet` is solved here; an unreachable target is an error.
    pub fn new(
        params: Parameters,
        position: [f64; 2],
        velocity: [f64; 2],
    ) -> Result<Self, ModelError> {
        Self::with_suggestion(params, position, velocity, true)
    }

    /// As `new`; a refused rule `TargetRet` names a `k_t/k_n` that reaches its target
    /// only if `suggest` (the search costs tens of microseconds: a caller that shows no
    /// message skips it).
    pub fn with_suggestion(
        params: Parameters,
        position: [f64; 2],
        velocity: [f64; 2],
        suggest: bool,
    ) -> Result<Self, ModelError> {
        let mut model = Contact::unsettled(params, position, velocity, suggest)?;
        // Settle the phase at t = 0 (a start on or inside the plane begins a contact):
        // only a refused per-impact target fails (a zero-length advance handles nothing
        // but the events at this instant).
        let settled = if model.params.integrator == Integrator::Exact {
            super::exact::resolve_instant(&mut model, [0.0, 0.0], &mut |_| {})
        } else if model.explicit_in_contact(model.state.position[1], model.state.velocity[1]) {
            let begun = model.begin_contact(super::exact::simulated_ratio, &mut 0, &mut |_| {});
            model.state.phase = Phase::Stick;
            begun
        } else {
            Ok(())
        };
        match settled {
            Err(StepError::TargetUnreachable(refusal)) => {
                Err(ModelError::UnreachableAtStart(refusal))
            }
            _ => Ok(ContactModel::of(model)),
        }
    }

    /// A model with these parameters in a given state (an FMU state restore): the
    /// parameters are validated; the rules' `zeta_t` is the state's.
    pub fn restore(params: Parameters, state: State) -> Result<Self, ModelError> {
        // Built under rule `Given`: the state holds the rule's `zeta_t` and status, so no
        // choice is made again (a touch-down at the restored position would make one).
        let given = Parameters {
            tangential_damping: TangentialDamping::Given,
            ..params
        };
        let mut model = ContactModel::new(given, state.position, state.velocity)?;
        model.params = params;
        model.set_state(state);
        Ok(model)
    }

    /// Replaces the state (an FMU state restore); the `zeta_t` in it is re-applied.
    pub fn set_state(&mut self, state: State) {
        let zeta = self.contact.dynamics.tangential.damping_ratio;
        self.contact.set_state(state);
        self.exact.refresh(&self.contact, zeta);
    }

    /// Advances by `h` seconds under the external force `(F1, F3)`, held constant.
    #[inline]
    pub fn advance(
        &mut self,
        h: f64,
        force: [f64; 2],
        sink: &mut dyn FnMut(&Event),
    ) -> Result<(), StepError> {
        self.advance_until(h, force, StopAt::NEVER, sink)
            .map(|_| ())
    }

    /// The one step entry: as `advance`, but ends the step right after the first event
    /// that `stop` names and that happens after the step's start (an event at the start
    /// instant never ends a step, so a master always makes progress): `Some(elapsed)`
    /// then, with the state at that event's instant, `None` when the whole step was taken.
    /// A failed step leaves the state as it was before the call.
    ///
    /// The exact integrator's cached fast step first (inline, no call), then its proven
    /// fast step, then the general path out of line; a fast step has no event within it,
    /// so the sink is not called then.
    #[inline(always)]
    pub fn advance_until(
        &mut self,
        h: f64,
        force: [f64; 2],
        stop: StopAt,
        sink: &mut dyn FnMut(&Event),
    ) -> Result<Option<f64>, StepError> {
        if h > 0.0 && is_finite(h) && self.try_cached_fast_step(h, force) {
            return Ok(None);
        }
        self.advance_past_cached(h, force, stop, sink, &mut 0)
    }

    /// `advance_until` past its first tier, for a caller whose cached fast step already
    /// declined (`try_cached_fast_step`): the proven fast step, then the general path,
    /// whose root search adds to `work` (0 for a whole step).
    #[inline(always)]
    pub(crate) fn advance_past_cached(
        &mut self,
        h: f64,
        force: [f64; 2],
        stop: StopAt,
        sink: &mut dyn FnMut(&Event),
        work: &mut u64,
    ) -> Result<Option<f64>, StepError> {
        // A fast step changes nothing unless it is taken whole (`exact::commit`); it
        // refuses a non-finite force itself, where the force's terms are cached.
        if h > 0.0
            && is_finite(h)
            && self.caches_fast_steps()
            && super::exact::fast_step(self, h, force)
        {
            self.state.external_force = force;
            return Ok(None);
        }
        self.advance_general(h, force, stop, sink, work)
    }

    /// One segment of a step taken in segments (FMI 3.0 early return and
    /// intermediateUpdate: each segment ends at an event or at the step's end), as
    /// `advance_until`. The segments of one step share `budget`: its root-search work and
    /// `SEGMENT_WORK` for each segment count against `MAX_SEARCH_WORK_PER_STEP`, so that a
    /// step of many short segments is bounded as a step of many events is.
    pub fn advance_segment(
        &mut self,
        h: f64,
        force: [f64; 2],
        stop: StopAt,
        sink: &mut dyn FnMut(&Event),
        budget: &mut StepBudget,
    ) -> Result<Option<f64>, StepError> {
        budget.work += SEGMENT_WORK;
        let earlier = budget.events;
        let result = if budget.work > MAX_SEARCH_WORK_PER_STEP {
            Err(StepError::SearchBudget {
                time: self.state.time,
                events: 0,
                work: budget.work,
                integrator: self.params.integrator,
            })
        } else if h > 0.0 && is_finite(h) && self.try_cached_fast_step(h, force) {
            Ok(None)
        } else {
            self.advance_past_cached(h, force, stop, sink, &mut budget.work)
        };
        match result {
            Ok(Some(elapsed)) => {
                budget.events += 1;
                Ok(Some(elapsed))
            }
            Ok(None) => Ok(None),
            Err(e) => Err(e.after_earlier_events(earlier)),
        }
    }

    /// Whether the first tier of `advance_until` (`try_cached_fast_step`) can take a step
    /// at all: only the exact integrator caches fast steps.
    #[inline(always)]
    pub(crate) fn caches_fast_steps(&self) -> bool {
        self.params.integrator == Integrator::Exact
    }

    /// The first tier of `advance_until` alone, for a caller's quick path that must stay
    /// a leaf function making no call (the FMI step's quick path, inside the boundary's
    /// catch_unwind): the
    /// steps that need nothing computed or proved first (`exact::cached_fast_step`).
    /// `false` changes nothing; the caller then takes the step by `advance_until`.
    #[inline(always)]
    pub(crate) fn try_cached_fast_step(&mut self, h: f64, force: [f64; 2]) -> bool {
        debug_assert!(h > 0.0 && is_finite(h));
        if self.caches_fast_steps() && super::exact::cached_fast_step(self, h, force) {
            self.state.external_force = force;
            return true;
        }
        false
    }

    /// The step on the general path, as `advance_until` after the fast steps declined:
    /// the chosen integrator's `Integrate::advance` (a match on the parameters, no `dyn`),
    /// out of line, so that the fast steps' code stays small. A failed step leaves the
    /// state as it was.
    #[inline(never)]
    fn advance_general(
        &mut self,
        h: f64,
        force: [f64; 2],
        stop: StopAt,
        sink: &mut dyn FnMut(&Event),
        work: &mut u64,
    ) -> Result<Option<f64>, StepError> {
        if !(h > 0.0 && is_finite(h)) {
            return Err(StepError::BadStep(h));
        }
        if !(is_finite(force[0]) && is_finite(force[1])) {
            return Err(StepError::BadForce(force));
        }
        let before = self.state;
        self.contact.state.external_force = force;
        let contact = &mut self.contact;
        let result = match contact.params.integrator {
            Integrator::Exact => self.exact.advance(contact, h, force, stop, sink, work),
            Integrator::CentralDifference => {
                CentralDifference.advance(contact, h, force, stop, sink, work)
            }
        }
        .and_then(|stopped| contact.check_finite().map(|()| stopped));
        if result.is_err() {
            // The state of before, and so the oscillator the cache was made for.
            let zeta = contact.dynamics.tangential.damping_ratio;
            contact.set_state(before);
            self.exact.refresh(contact, zeta);
        }
        result
    }
}
