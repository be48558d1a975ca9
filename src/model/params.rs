//! The model's parameters: one documented struct with `Default` and `validate()`.

pub use super::law::{ContactLaw, NormalDamping, Separation, TangentialDamping};
use std::f64::consts::FRAC_PI_2;
use std::fmt;

/// What the target rules (3 `TargetRet`, 4 `RigidBodyPerImpact`) do where no `zeta_t`
/// gives their target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetUnreachable {
    /// Refuse: rule 3 (stick) at initialization (a model error); a per-impact target
    /// under `target_model = with_cap` at the impact (the step is refused, the state kept
    /// at the step's start). Rule 4 under the stick model takes the nearest: eq. (19)
    /// ignores the cap, so its range says nothing about an impact that slides.
    Refuse = 1,
    /// Take the reachable `R_et` nearest the target, over `zeta_t` in
    /// [`damping::NEAREST_ZETA_FLOOR`, 0.99]: never an undamped tangential spring.
    ///
    /// [`damping::NEAREST_ZETA_FLOOR`]: super::damping::NEAREST_ZETA_FLOOR
    Nearest = 2,
}

/// Which contact the target rules solve `zeta_t` for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetModel {
    /// Eq. (19): the contact sticks throughout (rule 3 solved once at initialization).
    Stick = 1,
    /// The impact as the exact integrator follows it, friction cap, gravity and external
    /// force included: `zeta_t` solved at each touch-down (rules 3 and 4).
    WithCap = 2,
}

/// Which time integrator advances the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Closed-form phases with every event located to machine precision.
    Exact = 1,
    /// DEM central-difference (velocity Verlet) with the user's step; events at step ends.
    CentralDifference = 2,
}

macro_rules! int_enum {
    ($t:ty, $($v:ident),+) => {
        impl $t {
            /// The FMI enumeration value (1-based item index).
            pub fn code(self) -> i32 { self as i32 }
            /// The variant of an FMI enumeration value, if there is one.
            pub fn from_code(code: i32) -> Option<Self> {
                [$(<$t>::$v),+].into_iter().find(|v| v.code() == code)
            }
        }
    };
}
int_enum!(
    TangentialDamping,
    Given,
    EqualToNormal,
    TargetRet,
    RigidBodyPerImpact
);
int_enum!(TargetUnreachable, Refuse, Nearest);
int_enum!(TargetModel, Stick, WithCap);
int_enum!(NormalDamping, Restitution, Eq1);
int_enum!(Integrator, Exact, CentralDifference);

/// Physical and numerical parameters. Frame: `x1` along the plane (downhill when the
/// slope is positive), `x3` along the plane's outward normal; SI units, angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    /// Mass `m` (kg), > 0.
    pub mass: f64,
    /// Normal spring stiffness `k_n` (N/m), > 0.
    pub normal_stiffness: f64,
    /// Tangential spring stiffness `k_t` (N/m), > 0.
    pub tangential_stiffness: f64,
    /// Normal restitution coefficient `R_en` in (0, 1]; fixes `zeta_n` by eq. (1)/(15).
    pub normal_restitution: f64,
    /// Tangential damping ratio `zeta_t` in [0, 1): used by rule `Given`, and as the
    /// preferred root (and the value before the first impact) for the target rules.
    pub tangential_damping_ratio: f64,
    /// Rule choosing `zeta_t`.
    pub tangential_damping: TangentialDamping,
    /// Target sticking `R_et` for rule `TargetRet`, in [-1, 1].
    pub target_tangential_ratio: f64,
    /// What rules 3 and 4 do with an unreachable target.
    pub target_unreachable: TargetUnreachable,
    /// Which contact rules 3 and 4 solve `zeta_t` for.
    pub target_model: TargetModel,
    /// Friction angle `phi` in [0, pi/2]; `mu = tan(phi)`, pi/2 means no sliding.
    pub friction_angle: f64,
    /// Gravity `g` >= 0 (m/s^2).
    pub gravity: f64,
    /// Slope `theta` in (-pi/2, pi/2): gravity has components `(g sin theta, -g cos theta)`.
    pub slope: f64,
    /// Separation criterion.
    pub separation: Separation,
    /// How `eta_n` follows from `R_en` (matters under `Separation::Force` only).
    pub normal_damping: NormalDamping,
    /// Time integrator.
    pub integrator: Integrator,
    /// Step of the explicit integrator (s); 0 means `t_c / 50`.
    pub explicit_step: f64,
}

impl Default for Parameters {
    /// The paper's Fig. 6 case: `zeta_n = 0.75` (R_en = 0.028375), `zeta_t = 0.15`,
    /// `k_t = k_n`, `phi = 90 deg`, no gravity; `m = 1 kg` and `k_n = 1e6 N/m`.
    fn default() -> Self {
        Parameters {
            mass: 1.0,
            normal_stiffness: 1.0e6,
            tangential_stiffness: 1.0e6,
            normal_restitution: crate::model::formulas::restitution_from_damping_ratio(0.75),
            tangential_damping_ratio: 0.15,
            tangential_damping: TangentialDamping::Given,
            target_tangential_ratio: 0.0,
            target_unreachable: TargetUnreachable::Refuse,
            target_model: TargetModel::Stick,
            friction_angle: FRAC_PI_2,
            gravity: 0.0,
            slope: 0.0,
            separation: Separation::Overlap,
            normal_damping: NormalDamping::Restitution,
            integrator: Integrator::Exact,
            explicit_step: 0.0,
        }
    }
}

/// The field of each `Quantity` (one list for reading and writing).
macro_rules! quantity_fields {
    ($q:expr, $($p:tt)+) => {
        match $q {
            Quantity::Mass => $($p)+.mass,
            Quantity::NormalStiffness => $($p)+.normal_stiffness,
            Quantity::TangentialStiffness => $($p)+.tangential_stiffness,
            Quantity::NormalRestitution => $($p)+.normal_restitution,
            Quantity::TangentialDampingRatio => $($p)+.tangential_damping_ratio,
            Quantity::TargetTangentialRatio => $($p)+.target_tangential_ratio,
            Quantity::FrictionAngle => $($p)+.friction_angle,
            Quantity::Gravity => $($p)+.gravity,
            Quantity::Slope => $($p)+.slope,
            Quantity::ExplicitStep => $($p)+.explicit_step,
        }
    };
}

/// A real-valued physical parameter, as the core names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Mass,
    NormalStiffness,
    TangentialStiffness,
    NormalRestitution,
    TangentialDampingRatio,
    TargetTangentialRatio,
    FrictionAngle,
    Gravity,
    Slope,
    ExplicitStep,
}

impl Quantity {
    /// Every quantity, in the order `validate` checks them.
    pub const ALL: [Quantity; 10] = [
        Quantity::Mass,
        Quantity::NormalStiffness,
        Quantity::TangentialStiffness,
        Quantity::NormalRestitution,
        Quantity::TangentialDampingRatio,
        Quantity::TargetTangentialRatio,
        Quantity::FrictionAngle,
        Quantity::Gravity,
        Quantity::Slope,
        Quantity::ExplicitStep,
    ];

    /// The quantity's value in `p`.
    #[inline(always)]
    pub fn get(self, p: &Parameters) -> f64 {
        quantity_fields!(self, p)
    }

    /// Sets the quantity's value in `p`.
    #[inline(always)]
    pub fn set(self, p: &mut Parameters, v: f64) {
        *quantity_fields!(self, &mut p) = v;
    }

    /// Whether a finite `v` is physically meaningful for this quantity (the closed forms
    /// hold there).
    pub fn admits(self, v: f64) -> bool {
        match self {
            Quantity::Mass | Quantity::NormalStiffness | Quantity::TangentialStiffness => v > 0.0,
            Quantity::NormalRestitution => v > 0.0 && v <= 1.0,
            Quantity::TangentialDampingRatio => (0.0..1.0).contains(&v),
            Quantity::TargetTangentialRatio => (-1.0..=1.0).contains(&v),
            Quantity::FrictionAngle => (0.0..=FRAC_PI_2).contains(&v),
            Quantity::Gravity | Quantity::ExplicitStep => v >= 0.0,
            Quantity::Slope => v > -FRAC_PI_2 && v < FRAC_PI_2,
        }
    }

    /// What `admits` requires, in words.
    pub fn requirement(self) -> &'static str {
        match self {
            Quantity::Mass => "the mass must be positive and finite",
            Quantity::NormalStiffness => "the normal stiffness must be positive and finite",
            Quantity::TangentialStiffness => "the tangential stiffness must be positive and finite",
            Quantity::NormalRestitution => "the restitution coefficient must lie in (0, 1]",
            Quantity::TangentialDampingRatio => "the tangential damping ratio must lie in [0, 1)",
            Quantity::TargetTangentialRatio => "the target tangential ratio must lie in [-1, 1]",
            Quantity::FrictionAngle => "the friction angle must lie in [0, pi/2]",
            Quantity::Gravity => "gravity must be non-negative and finite",
            Quantity::Slope => "the slope must lie in (-pi/2, pi/2)",
            Quantity::ExplicitStep => "the explicit step must be non-negative and finite",
        }
    }
}

/// What is wrong with a parameter set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Violation {
    /// The quantity is NaN, infinite or outside what `Quantity::admits`.
    Range,
    /// `k_t / k_n` outside `STIFFNESS_RATIO_RANGE` (reported on the tangential stiffness).
    StiffnessRatio,
    /// `k/m` or `sqrt(m/k)` of this stiffness is not a normal floating-point number.
    Frequency,
    /// The restitution is at most `FORCE_ZERO_RESTITUTION_FLOOR` while it is to be achieved
    /// with the force-zero end of contact.
    ForceZeroRestitution,
}

/// A parameter set the closed forms cannot hold: which quantity, its value, and why. Its
/// text is the physics'; the FMI layer names its own variables and ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterError {
    pub quantity: Quantity,
    pub value: f64,
    pub violation: Violation,
}

impl ParameterError {
    /// The force-zero restitution floor violated by `restitution`.
    pub fn force_zero_restitution(restitution: f64) -> ParameterError {
        ParameterError {
            quantity: Quantity::NormalRestitution,
            value: restitution,
            violation: Violation::ForceZeroRestitution,
        }
    }
}

/// `v` for a message: extreme values in scientific notation (1e-300 written out is 300
/// digits).
pub fn value_text(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = value_text(self.value);
        let (lo, hi) = STIFFNESS_RATIO_RANGE;
        match self.violation {
            Violation::Range => write!(f, "{} (got {v})", self.quantity.requirement()),
            Violation::StiffnessRatio => write!(
                f,
                "the stiffness ratio k_t/k_n must lie in [{lo:e}, {hi:e}] (tangential stiffness {v})"
            ),
            Violation::Frequency => write!(
                f,
                "the stiffness over the mass and its inverse square root must be normal floating-point numbers (stiffness {v})"
            ),
            Violation::ForceZeroRestitution => write!(
                f,
                "the restitution coefficient must lie in ({FORCE_ZERO_RESTITUTION_FLOOR:.6}, 1] when it is achieved with the force-zero end of contact (got {v}): a linear spring-dashpot whose contact ends at zero force restitutes at least exp(-2) while zeta_n < 1; derive the normal damping by eq. (1) (NormalDamping::Eq1) or end the contact at zero overlap (Separation::Overlap) for a smaller one"
            ),
        }
    }
}

impl std::error::Error for ParameterError {}

/// `exp(-2)`: the force-zero restitution's limit as `zeta_n -> 1` (critical damping);
/// every `zeta_n` in [0, 1) gives more (the closed-form phases are underdamped only).
pub const FORCE_ZERO_RESTITUTION_FLOOR: f64 = 0.135_335_283_236_612_7;

/// The allowed `k_t / k_n`: outside it the frequency ratio and its closed forms leave
/// the floating-point range.
pub const STIFFNESS_RATIO_RANGE: (f64, f64) = (1e-9, 1e9);

impl Parameters {
    /// Checks physical consistency: every quantity finite and admitted, and the
    /// combinations the closed forms need. The first violation is returned.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let refuse = |quantity, value, violation| {
            Err(ParameterError {
                quantity,
                value,
                violation,
            })
        };
        for q in Quantity::ALL {
            let value = q.get(self);
            if !value.is_finite() || !q.admits(value) {
                return refuse(q, value, Violation::Range);
            }
        }
        // Combinations that each quantity allows but the closed forms cannot hold: a ratio
        // or a frequency outside the floating-point range (k_n = 5e-324, say).
        let (lo, hi) = STIFFNESS_RATIO_RANGE;
        if !(lo..=hi).contains(&self.stiffness_ratio()) {
            let k_t = self.tangential_stiffness;
            return refuse(
                Quantity::TangentialStiffness,
                k_t,
                Violation::StiffnessRatio,
            );
        }
        for q in [Quantity::NormalStiffness, Quantity::TangentialStiffness] {
            let squared_frequency = q.get(self) / self.mass;
            if !(squared_frequency.is_normal() && squared_frequency.sqrt().recip().is_normal()) {
                return refuse(q, q.get(self), Violation::Frequency);
            }
        }
        if self.force_restitution() && self.normal_restitution <= FORCE_ZERO_RESTITUTION_FLOOR {
            return Err(ParameterError::force_zero_restitution(
                self.normal_restitution,
            ));
        }
        Ok(())
    }

    /// The contact law these parameters hold (the values a terrain's material sets).
    pub fn law(&self) -> ContactLaw {
        ContactLaw {
            normal_stiffness: self.normal_stiffness,
            normal_restitution: self.normal_restitution,
            normal_damping: self.normal_damping,
            tangential_stiffness: self.tangential_stiffness,
            tangential_damping_ratio: self.tangential_damping_ratio,
            tangential_damping: self.tangential_damping,
            target_tangential_ratio: self.target_tangential_ratio,
            friction_angle: self.friction_angle,
            separation: self.separation,
        }
    }

    /// These parameters with the contact law `law`; the rest (mass, gravity, slope, the
    /// target rules' options, the integrator) kept.
    pub fn with_law(&self, law: &ContactLaw) -> Parameters {
        Parameters {
            normal_stiffness: law.normal_stiffness,
            normal_restitution: law.normal_restitution,
            normal_damping: law.normal_damping,
            tangential_stiffness: law.tangential_stiffness,
            tangential_damping_ratio: law.tangential_damping_ratio,
            tangential_damping: law.tangential_damping,
            target_tangential_ratio: law.target_tangential_ratio,
            friction_angle: law.friction_angle,
            separation: law.separation,
            ..*self
        }
    }

    /// Whether `R_en` is to be achieved with the force-zero end of contact.
    pub fn force_restitution(&self) -> bool {
        self.separation == Separation::Force && self.normal_damping == NormalDamping::Restitution
    }

    /// Friction coefficient `mu = tan(phi)`; infinite at `phi = pi/2` (no sliding).
    pub fn friction_coefficient(&self) -> f64 {
        if self.friction_angle >= FRAC_PI_2 {
            f64::INFINITY
        } else {
            self.friction_angle.tan()
        }
    }

    /// Stiffness ratio `k_t / k_n`.
    pub fn stiffness_ratio(&self) -> f64 {
        self.tangential_stiffness / self.normal_stiffness
    }

    /// Gravity's acceleration components `(a1, a3)` in the plane frame.
    pub fn gravity_components(&self) -> (f64, f64) {
        (
            self.gravity * self.slope.sin(),
            -self.gravity * self.slope.cos(),
        )
    }
}
