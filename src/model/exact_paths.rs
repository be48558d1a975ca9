//! Not an API: the exact integrator's two paths one at a time, for the tests that
//! compare them (the general path alone against the fast steps). The one step entry is
//! `ContactModel::advance_until`; these refuse what it refuses (a step that is not
//! finite or negative, a force that is not finite) and keep the exact cache in step.

use super::contact::{Event, StepError, is_finite};
use super::stepper::ContactModel;

/// Advances `model` by `h >= 0` on the general path alone, no fast step (0: only the
/// events due at this instant); the cache is cleared if a touch-down changed `zeta_t`.
pub fn general_step(
    model: &mut ContactModel,
    h: f64,
    force: [f64; 2],
    sink: &mut dyn FnMut(&Event),
) -> Result<(), StepError> {
    if !(h >= 0.0 && is_finite(h)) {
        return Err(StepError::BadStep(h));
    }
    if !(is_finite(force[0]) && is_finite(force[1])) {
        return Err(StepError::BadForce(force));
    }
    let zeta = model.contact.dynamics.tangential.damping_ratio;
    let result = super::exact::advance(&mut model.contact, h, force, sink);
    model.exact.refresh(&model.contact, zeta);
    result
}

/// The exact integrator's fast step alone: `true` when the whole step `h > 0` was taken
/// without an event search, `false` with the state unchanged otherwise.
pub fn fast_step(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    h > 0.0 && is_finite(h) && super::exact::fast_step(model, h, force)
}
