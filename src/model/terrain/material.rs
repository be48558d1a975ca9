//! A ground material: the contact law's parameters that vary from segment to segment.
//! Everything else (mass, gravity, the target rules' options, the integrator) is the
//! model's, the same on every segment. The values are checked where they are read (the
//! FMU checks them against its variable table), not here.

use crate::model::{NormalDamping, Parameters, Separation, TangentialDamping};

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Normal spring stiffness `k_n` (N/m).
    pub normal_stiffness: f64,
    /// Tangential spring stiffness `k_t` (N/m).
    pub tangential_stiffness: f64,
    /// Normal restitution `R_en`.
    pub normal_restitution: f64,
    /// How `eta_n` follows from `R_en`.
    pub normal_damping: NormalDamping,
    /// Tangential damping ratio `zeta_t`.
    pub tangential_damping_ratio: f64,
    /// Rule choosing `zeta_t`.
    pub tangential_damping: TangentialDamping,
    /// Target sticking `R_et` of rule `TargetRet`.
    pub target_tangential_ratio: f64,
    /// Friction angle `phi` (rad).
    pub friction_angle: f64,
    /// When a contact ends.
    pub separation: Separation,
}

impl Material {
    /// The material whose contact values are those of `params`.
    pub fn from_parameters(name: &str, params: &Parameters) -> Material {
        Material {
            name: name.to_string(),
            normal_stiffness: params.normal_stiffness,
            tangential_stiffness: params.tangential_stiffness,
            normal_restitution: params.normal_restitution,
            normal_damping: params.normal_damping,
            tangential_damping_ratio: params.tangential_damping_ratio,
            tangential_damping: params.tangential_damping,
            target_tangential_ratio: params.target_tangential_ratio,
            friction_angle: params.friction_angle,
            separation: params.separation,
        }
    }

    /// `base` with this material's contact values: the parameters of a contact on it.
    pub fn applied_to(&self, base: &Parameters) -> Parameters {
        Parameters {
            normal_stiffness: self.normal_stiffness,
            tangential_stiffness: self.tangential_stiffness,
            normal_restitution: self.normal_restitution,
            normal_damping: self.normal_damping,
            tangential_damping_ratio: self.tangential_damping_ratio,
            tangential_damping: self.tangential_damping,
            target_tangential_ratio: self.target_tangential_ratio,
            friction_angle: self.friction_angle,
            separation: self.separation,
            ..*base
        }
    }
}
