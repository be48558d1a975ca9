//! The model's parameters: one documented struct with `Default` and `validate()`.

pub use super::law::Separation;
use std::f64::consts::FRAC_PI_2;
use std::fmt;

/// How the tangential damping ratio `zeta_t` is chosen (MODEL.md §8, issue rules 1-4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TangentialDamping {
    /// Use `Parameters::tangential_damping_ratio` as given.
    Given = 1,
    /// `zeta_t = zeta_n`, the usual DEM default (with `k_t = k_n` it gives `R_et = -R_en`).
    EqualToNormal = 2,
    /// Solve eq. (19) for `zeta_t` so that the sticking `R_et` equals the target.
    TargetRet = 3,
    /// At each touch-down the target is the rigid-body value of eq. (7), clamped at 0.
    RigidBodyPerImpact = 4,
}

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

/// A parameter outside its allowed range: names the parameter, the value and the range.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterError {
    /// The parameter's name as the FMU calls it.
    pub name: &'static str,
    /// The offending value.
    pub value: f64,
    /// The allowed range, in words.
    pub range: &'static str,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.value;
        // Extreme values in scientific notation (1e-300 written out is 300 digits).
        if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
            write!(
                f,
                "parameter {} = {v:e} is out of range: allowed {}",
                self.name, self.range
            )
        } else {
            write!(
                f,
                "parameter {} = {v} is out of range: allowed {}",
                self.name, self.range
            )
        }
    }
}

impl std::error::Error for ParameterError {}

/// `exp(-2)`: the force-zero restitution's limit as `zeta_n -> 1` (critical damping);
/// every `zeta_n` in [0, 1) gives more (the closed-form phases are underdamped only).
pub const FORCE_ZERO_RESTITUTION_FLOOR: f64 = 0.135_335_283_236_612_7;

const FORCE_ZERO_RANGE: &str = "(0.135335, 1] with separation = force and normal_damping = restitution \
     (a linear spring-dashpot whose contact ends at zero force restitutes at least exp(-2) while \
     zeta_n < 1); use normal_damping = eq1 or separation = overlap for a smaller R_en";

/// One row of the parameter range table: name, accessor, test, range text.
type RangeCheck = (
    &'static str,
    fn(&Parameters) -> f64,
    fn(f64) -> bool,
    &'static str,
);

const RANGE_CHECKS: [RangeCheck; 10] = [
    ("m", |p| p.mass, |v| v > 0.0, "(0, inf) kg"),
    ("k_n", |p| p.normal_stiffness, |v| v > 0.0, "(0, inf) N/m"),
    (
        "k_t",
        |p| p.tangential_stiffness,
        |v| v > 0.0,
        "(0, inf) N/m",
    ),
    (
        "R_en",
        |p| p.normal_restitution,
        |v| v > 0.0 && v <= 1.0,
        "(0, 1]",
    ),
    (
        "zeta_t",
        |p| p.tangential_damping_ratio,
        |v| (0.0..1.0).contains(&v),
        "[0, 1)",
    ),
    (
        "R_et_target",
        |p| p.target_tangential_ratio,
        |v| (-1.0..=1.0).contains(&v),
        "[-1, 1]",
    ),
    (
        "phi",
        |p| p.friction_angle,
        |v| (0.0..=FRAC_PI_2).contains(&v),
        "[0, pi/2] rad",
    ),
    ("g", |p| p.gravity, |v| v >= 0.0, "[0, inf) m/s2"),
    (
        "theta",
        |p| p.slope,
        |v| v > -FRAC_PI_2 && v < FRAC_PI_2,
        "(-pi/2, pi/2) rad",
    ),
    (
        "dt_explicit",
        |p| p.explicit_step,
        |v| v >= 0.0,
        "[0, inf) s (0 = pi/(50 omega_dn))",
    ),
];

impl Parameters {
    /// Checks every value: finite and inside its range. The first violation is returned.
    pub fn validate(&self) -> Result<(), ParameterError> {
        for (name, get, ok, range) in RANGE_CHECKS {
            let value = get(self);
            if !value.is_finite() || !ok(value) {
                return Err(ParameterError { name, value, range });
            }
        }
        // Combinations that each range allows but the closed forms cannot hold: a ratio
        // or a frequency outside the floating-point range (k_n = 5e-324, say).
        let ratio = self.stiffness_ratio();
        if !(1e-9..=1e9).contains(&ratio) {
            return Err(ParameterError {
                name: "k_t",
                value: self.tangential_stiffness,
                range: "k_t/k_n in [1e-9, 1e9]",
            });
        }
        for (name, value, stiffness) in [
            ("k_n", self.normal_stiffness, self.normal_stiffness),
            ("k_t", self.tangential_stiffness, self.tangential_stiffness),
        ] {
            let squared_frequency = stiffness / self.mass;
            if !(squared_frequency.is_normal() && squared_frequency.sqrt().recip().is_normal()) {
                return Err(ParameterError {
                    name,
                    value,
                    range: "(0, inf) with k/m and sqrt(m/k) normal floating-point numbers (about 1e-300 < k/m < 1e300)",
                });
            }
        }
        if self.force_restitution() && self.normal_restitution <= FORCE_ZERO_RESTITUTION_FLOOR {
            return Err(ParameterError {
                name: "R_en",
                value: self.normal_restitution,
                range: FORCE_ZERO_RANGE,
            });
        }
        Ok(())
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
