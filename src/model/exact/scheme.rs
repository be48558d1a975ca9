//! The exact integrator as one `Integrate`: the general path, with the per-instance
//! cache of the fast steps (`exact::fast`), which it clears when a touch-down changes the
//! tangential oscillator the cache was made for.

use super::general;
use crate::model::cache::StickPropagator;
use crate::model::contact::{Contact, Event, StepError, StopAt};
use crate::model::integrate::Integrate;

/// The exact integrator's state: the cached sticking maps, force terms and carried
/// proofs of the fast steps.
#[derive(Clone, Copy, Debug, Default)]
pub struct Exact {
    pub(crate) cache: StickPropagator,
}

impl Exact {
    /// Clears the cache if `model`'s tangential oscillator is no longer the one of damping
    /// ratio `zeta` (the cache holds its maps and proofs).
    #[inline]
    pub(crate) fn refresh(&mut self, model: &Contact, zeta: f64) {
        if model.dynamics.tangential.damping_ratio != zeta {
            self.cache = StickPropagator::default();
        }
    }
}

impl Integrate for Exact {
    /// The general path alone (root isolation, events); the fast steps are tried first
    /// by `ContactModel::advance_until`.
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
        let zeta = model.dynamics.tangential.damping_ratio;
        let result = general::advance_counted(model, h, force, stop, sink, work);
        self.refresh(model, zeta);
        result
    }
}
