//! The contact law: its parameter record (`ContactLaw`, what a terrain's material holds)
//! and the rules it names, among them when a contact ends, which the closed forms need.
//! (Kept apart from `params` so that `formulas` does not depend on the parameter table,
//! which depends on `formulas` for its defaults.)

/// The contact law of a point mass on a surface: the normal spring-dashpot, the
/// tangential one, its friction cap and the end of contact. A plain record; the model
/// (`Parameters::with_law`) checks and uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Normal spring stiffness `k_n` (N/m), > 0.
    pub normal_stiffness: f64,
    /// Normal restitution coefficient `R_en` in (0, 1]; fixes `zeta_n` by eq. (1)/(15).
    pub normal_restitution: f64,
    /// How `eta_n` follows from `R_en` (matters under `Separation::Force` only).
    pub normal_damping: NormalDamping,
    /// Tangential spring stiffness `k_t` (N/m), > 0.
    pub tangential_stiffness: f64,
    /// Tangential damping ratio `zeta_t` in [0, 1): used by rule `Given`, and as the
    /// preferred root (and the value before the first impact) for the target rules.
    pub tangential_damping_ratio: f64,
    /// Rule choosing `zeta_t`.
    pub tangential_damping: TangentialDamping,
    /// Target sticking `R_et` for rule `TargetRet`, in [-1, 1].
    pub target_tangential_ratio: f64,
    /// Friction angle `phi` in [0, pi/2] (the cap); `mu = tan(phi)`, pi/2: no sliding.
    pub friction_angle: f64,
    /// When a contact ends.
    pub separation: Separation,
}

/// When a contact ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Separation {
    /// When `x3` returns to 0 (the paper's criterion; the force is tensile just before).
    Overlap = 1,
    /// When the normal spring-dashpot force reaches zero, never tensile (Schwager and Poeschel).
    /// While the mass is still below the surface the contact re-engages as soon as the
    /// force would be compressive again (the clamped force model), so a mass can settle.
    Force = 2,
}

impl Separation {
    /// The FMI enumeration value (1-based item index).
    pub fn code(self) -> i32 {
        self as i32
    }
    /// The variant of an FMI enumeration value, if there is one.
    pub fn from_code(code: i32) -> Option<Self> {
        [Separation::Overlap, Separation::Force]
            .into_iter()
            .find(|v| v.code() == code)
    }
}

/// How the tangential damping ratio `zeta_t` is chosen (MODEL.md §8, issue rules 1-4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TangentialDamping {
    /// Use the given `tangential_damping_ratio` as it is.
    Given = 1,
    /// `zeta_t = zeta_n`, the usual DEM default (with `k_t = k_n` it gives `R_et = -R_en`).
    EqualToNormal = 2,
    /// Solve eq. (19) for `zeta_t` so that the sticking `R_et` equals the target.
    TargetRet = 3,
    /// At each touch-down the target is the rigid-body value of eq. (7), clamped at 0.
    RigidBodyPerImpact = 4,
}

/// How the normal damping `eta_n` follows from `R_en`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalDamping {
    /// `R_en` is the restitution the impact achieves under the separation rule in use:
    /// eq. (1) under `Overlap`, the force-zero restitution inverted under `Force`.
    Restitution = 1,
    /// `eta_n` from eq. (1) whatever the separation rule, as DEM codes derive it (Yade's
    /// ViscElMat, LIGGGHTS); under `Force` the achieved restitution is then larger than `R_en`.
    Eq1 = 2,
}
