//! What a caller holds: the model (`Contact`, data) with the exact integrator's
//! per-instance cache beside it, not inside it. Reads go through to the model (`Deref`);
//! the steps and the construction are in `step.rs`, the fast steps that use the cache in
//! `exact::fast`.

use super::cache::StickPropagator;
use super::contact::Contact;

/// The point mass and the plane, with the exact integrator's cache.
#[derive(Clone, Copy, Debug)]
pub struct ContactModel {
    pub(crate) contact: Contact,
    /// The cached sticking maps, force terms and carried proofs of `exact::fast`; cleared
    /// when the tangential oscillator changes (`refresh_cache`).
    pub(crate) exact: StickPropagator,
}

impl ContactModel {
    /// The model with an empty cache.
    pub(crate) fn of(contact: Contact) -> ContactModel {
        ContactModel {
            contact,
            exact: StickPropagator::default(),
        }
    }

    /// Clears the cache if the tangential oscillator is no longer the one of damping
    /// ratio `zeta` (the cache holds its maps and proofs).
    #[inline]
    pub(crate) fn refresh_cache(&mut self, zeta: f64) {
        if self.contact.dynamics.tangential.damping_ratio != zeta {
            self.exact = StickPropagator::default();
        }
    }
}

impl std::ops::Deref for ContactModel {
    type Target = Contact;
    #[inline(always)]
    fn deref(&self) -> &Contact {
        &self.contact
    }
}

/// The fast steps write the state through this (it changes no oscillator, so the cache
/// stays valid); anything that may change one goes through `ContactModel`'s own methods.
impl std::ops::DerefMut for ContactModel {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut Contact {
        &mut self.contact
    }
}
