//! What a caller holds: the model (`Contact`, data) with the integrators' state beside
//! it, not inside it. Reads go through to the model (`Deref`); the steps and the
//! construction are in `step.rs`, the fast steps that use the exact integrator's cache
//! in `exact::fast`.

use super::contact::Contact;
use super::exact::scheme::Exact;

/// The point mass and the plane, with the integrators' state: the exact integrator's
/// (its cache; the central difference keeps none, `explicit::CentralDifference`).
#[derive(Clone, Copy, Debug)]
pub struct ContactModel {
    pub(crate) contact: Contact,
    /// The exact integrator with its cache, cleared when the tangential oscillator
    /// changes (`Exact::refresh`). Kept whatever the integrator chosen, so that the
    /// fast steps reach their cache with no match (the FMI quick path is a leaf).
    pub(crate) exact: Exact,
}

impl ContactModel {
    /// The model with an empty cache.
    pub(crate) fn of(contact: Contact) -> ContactModel {
        ContactModel {
            contact,
            exact: Exact::default(),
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
