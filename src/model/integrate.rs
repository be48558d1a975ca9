//! The one interface of the integrators (`exact::scheme::Exact`,
//! `explicit::CentralDifference`): each advances the model and owns its own caches.

use super::contact::{Contact, Event, StepError, StopAt};

/// A time integrator of the model: its state (caches) is `self`, the model's is `model`.
pub(crate) trait Integrate {
    /// Advances `model` by `h >= 0` (0: only the events due at this instant) under the
    /// external force, held constant; `Some(elapsed)` right after the first event that
    /// `stop` names once time has moved past the step's start, `None` when the whole
    /// step was taken. On an error the model is left to the caller to restore. `work`
    /// is the root-search work spent so far on the step (`MAX_SEARCH_WORK_PER_STEP`
    /// bounds it): 0 for a whole step, more for a later segment of one.
    fn advance(
        &mut self,
        model: &mut Contact,
        h: f64,
        force: [f64; 2],
        stop: StopAt,
        sink: &mut dyn FnMut(&Event),
        work: &mut u64,
    ) -> Result<Option<f64>, StepError>;
}
