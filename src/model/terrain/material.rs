//! A ground material: a name and the contact law (`ContactLaw`) on the segments made of
//! it. Everything else (mass, gravity, the target rules' options, the integrator) is the
//! model's, the same on every segment. The values are checked where they are read (the
//! FMU checks them against its variable table), not here.

use crate::model::{ContactLaw, Parameters};

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// The contact law on this material.
    pub law: ContactLaw,
}

impl Material {
    /// The material whose contact law is that of `params`.
    pub fn from_parameters(name: &str, params: &Parameters) -> Material {
        Material {
            name: name.to_string(),
            law: params.law(),
        }
    }

    /// `base` with this material's contact law: the parameters of a contact on it.
    pub fn applied_to(&self, base: &Parameters) -> Parameters {
        base.with_law(&self.law)
    }
}
