//! The one table of the FMU's variables. It drives get/set, `modelDescription.xml` and
//! the GUID: a variable exists exactly where it has a row here.

use super::data::InstanceData;
use crate::model::params::Quantity;
use crate::model::{
    Integrator, NormalDamping, Phase, Separation, TangentialDamping, TargetModel, TargetUnreachable,
};
use std::f64::consts::FRAC_PI_2;
use std::ffi::CStr;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Time (FMI 3.0 requires the independent variable to be declared).
    Independent,
    Parameter,
    CalculatedParameter,
    Input,
    Output,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// An allowed range: `min`/`max` with whether each end is open (the XML can only state
/// closed bounds; the open ends are checked on set and named in the error).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub min: f64,
    pub min_open: bool,
    pub max: f64,
    pub max_open: bool,
}

impl Range {
    pub const fn closed(min: f64, max: f64) -> Range {
        Range {
            min,
            min_open: false,
            max,
            max_open: false,
        }
    }
    pub const fn positive() -> Range {
        Range {
            min: 0.0,
            min_open: true,
            max: f64::INFINITY,
            max_open: true,
        }
    }
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        let below = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        above && below
    }
    /// The range in interval notation, for messages, in the variable's SI unit (the
    /// model description's `unit`; bounds at full precision, so that they can be copied).
    /// An infinite end is written open: only finite values are ever accepted.
    pub fn text(&self) -> String {
        let lo = if self.min_open || self.min.is_infinite() {
            '('
        } else {
            '['
        };
        let hi = if self.max_open || self.max.is_infinite() {
            ')'
        } else {
            ']'
        };
        let num = |v: f64| {
            if v.is_infinite() {
                if v > 0.0 { "inf".into() } else { "-inf".into() }
            } else {
                format!("{v}")
            }
        };
        format!("{lo}{}, {}{hi}", num(self.min), num(self.max))
    }

    /// The range followed by `unit` (none for a dimensionless variable: no unit, or
    /// "1"), as the messages state an allowed range: `[0, 1.5707963267948966] rad`.
    pub fn text_in(&self, unit: Option<&str>) -> String {
        format!("{}{}", self.text(), unit_suffix(unit))
    }
}

/// ` unit` for a message, after a value or a range; empty for a dimensionless one.
pub fn unit_suffix(unit: Option<&str>) -> String {
    match unit {
        Some(u) if u != "1" && !u.is_empty() => format!(" {u}"),
        _ => String::new(),
    }
}

/// How a variable is read and written, by type.
#[derive(Clone, Copy)]
pub enum Access {
    Real {
        get: fn(&InstanceData) -> f64,
        set: Option<fn(&mut InstanceData, f64)>,
        /// Where the value is stored, when it is a stored one: the per-step read loads it
        /// without calling `get` (the same value: tested).
        stored: Option<StoredReal>,
    },
    Integer {
        get: fn(&InstanceData) -> i32,
    },
    Enumeration {
        type_name: &'static str,
        items: &'static [(&'static str, &'static str)],
        get: fn(&InstanceData) -> i32,
        /// `None` for an output.
        set: Option<fn(&mut InstanceData, i32)>,
    },
    Boolean {
        get: fn(&InstanceData) -> bool,
        set: Option<fn(&mut InstanceData, bool)>,
    },
    Str {
        get: fn(&InstanceData) -> &'static CStr,
    },
}

impl Access {
    /// A Real computed by `get` whenever it is read, and read-only.
    const fn computed(get: fn(&InstanceData) -> f64) -> Access {
        Access::Real {
            get,
            set: None,
            stored: None,
        }
    }

    /// A Real read by `get` and written by `set`, not one of the stored states.
    const fn settable(get: fn(&InstanceData) -> f64, set: fn(&mut InstanceData, f64)) -> Access {
        Access::Real {
            get,
            set: Some(set),
            stored: None,
        }
    }
}

/// FMI base types (value references are unique within each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    pub const fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

#[derive(Clone, Copy)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` where the standard forbids the attribute (parameters and inputs are exact).
    pub initial: Option<Initial>,
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    /// The allowed range: the one statement of it, checked on set and at initialization.
    pub range: Option<Range>,
    pub access: Access,
    /// The model's quantity a real parameter carries (to name the model's refusals).
    pub quantity: Option<Quantity>,
}

impl Variable {
    /// The allowed range with the unit, as the messages state it (empty without a range).
    pub fn range_text(&self) -> String {
        self.range
            .map_or_else(String::new, |r| r.text_in(self.unit))
    }

    pub const fn base_type(&self) -> BaseType {
        match self.access {
            Access::Real { .. } => BaseType::Real,
            Access::Integer { .. } | Access::Enumeration { .. } => BaseType::Integer,
            Access::Boolean { .. } => BaseType::Boolean,
            Access::Str { .. } => BaseType::String,
        }
    }

    /// Whether the variable has a start value (exact parameters, inputs, exact outputs).
    pub fn has_start(&self) -> bool {
        self.initial != Some(Initial::Calculated) && self.causality != Causality::Independent
    }

    /// Settable before the end of initialization (fixed parameters and exact start values).
    pub fn settable_in_setup(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
            || self.initial == Some(Initial::Exact)
    }

    /// Settable at any time (inputs).
    pub fn settable_always(&self) -> bool {
        self.causality == Causality::Input
    }

    pub fn causality_name(&self) -> &'static str {
        match self.causality {
            Causality::Independent => "independent",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }

    /// The variability as the model description writes it.
    pub fn variability_name(&self) -> &'static str {
        match self.variability {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }

    /// The `initial` attribute as the model description writes it, if it has one.
    pub fn initial_name(&self) -> Option<&'static str> {
        self.initial.map(|i| match i {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        })
    }

    /// An output (listed under the model structure's outputs).
    pub fn is_output(&self) -> bool {
        self.causality == Causality::Output
    }

    /// Listed among the initial unknowns: calculated outputs and calculated parameters.
    pub fn is_initial_unknown(&self) -> bool {
        (self.is_output() && self.initial == Some(Initial::Calculated))
            || self.causality == Causality::CalculatedParameter
    }
}

const TANGENTIAL_DAMPING_ITEMS: &[(&str, &str)] = &[
    ("given", "use zeta_t"),
    ("equal_to_normal", "zeta_t = zeta_n, the usual DEM default"),
    (
        "target_R_et",
        "zeta_t solved from eq. (19) for R_et = R_et_target",
    ),
    (
        "rigid_body_per_impact",
        "at each touch-down, target the rigid-body R_et of eq. (7), clamped at 0",
    ),
];
const TARGET_UNREACHABLE_ITEMS: &[(&str, &str)] = &[
    (
        "refuse",
        "no zeta_t gives the target: target_R_et (stick) fails at initialization; with target_model = with_cap the step of the impact is discarded (rigid_body_per_impact with the stick model takes the nearest)",
    ),
    (
        "nearest",
        "take the reachable R_et nearest the target, zeta_t in [0.01, 0.99] (never an undamped spring); target_status says which end",
    ),
];
const TARGET_MODEL_ITEMS: &[(&str, &str)] = &[
    (
        "stick",
        "eq. (19): the contact sticks throughout (rule 3 solved once at initialization)",
    ),
    (
        "with_cap",
        "the impact as integrated, friction cap included: zeta_t solved at each touch-down (rules 3 and 4)",
    ),
];
const TARGET_STATUS_ITEMS: &[(&str, &str)] = &[
    (
        "not_applicable",
        "rules given and equal_to_normal; a per-impact rule before its first touch-down",
    ),
    (
        "reached",
        "the target model's solve reached the target (under stick, eq. (19)'s: an impact that slides takes off otherwise)",
    ),
    (
        "nearest_below",
        "target below the reachable range: its minimum taken (target_unreachable = nearest)",
    ),
    (
        "nearest_above",
        "target above the reachable range: its maximum taken (target_unreachable = nearest)",
    ),
    (
        "no_takeoff",
        "target_model = with_cap: the contact does not end within 8 t_c (a mass coming to rest); the stick model's zeta_t kept",
    ),
];
const NORMAL_DAMPING_ITEMS: &[(&str, &str)] = &[
    (
        "restitution",
        "eta_n such that the impact achieves R_en under the separation rule in use",
    ),
    (
        "eq1",
        "eta_n from eq. (1) whatever the separation rule, as DEM codes derive it",
    ),
];
const SEPARATION_ITEMS: &[(&str, &str)] = &[
    (
        "overlap",
        "contact ends when x3 returns to 0 (the paper's criterion)",
    ),
    (
        "force",
        "contact ends when the normal force reaches zero; never tensile",
    ),
];
const INTEGRATOR_ITEMS: &[(&str, &str)] = &[
    (
        "exact",
        "closed-form phases, events located to machine precision",
    ),
    (
        "central_difference",
        "DEM central difference with step dt_explicit, events at step ends",
    ),
];

fn phase_name(d: &InstanceData) -> &'static CStr {
    match d.model.state().phase {
        Phase::Flight => c"flight",
        Phase::Stick => c"stick",
        Phase::Slip => c"slip",
        Phase::AtCap => c"at_cap",
    }
}

macro_rules! real_param {
    ($name:literal, $vr:literal, $unit:expr, $range:expr, $desc:literal, $quantity:ident) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            unit: $unit,
            display_unit: None,
            range: Some($range),
            access: Access::settable(
                |d| Quantity::$quantity.get(&d.params),
                |d, v| Quantity::$quantity.set(&mut d.params, v),
            ),
            quantity: Some(Quantity::$quantity),
        }
    };
}

macro_rules! output {
    ($name:literal, $vr:literal, $var:ident, $unit:expr, $desc:literal, $access:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Causality::Output,
            variability: Variability::$var,
            initial: Some(Initial::Calculated),
            unit: $unit,
            display_unit: None,
            range: None,
            access: $access,
            quantity: None,
        }
    };
}

macro_rules! calculated {
    ($name:literal, $vr:literal, $unit:expr, $desc:literal, $access:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Calculated),
            unit: $unit,
            display_unit: None,
            range: None,
            access: $access,
            quantity: None,
        }
    };
}

macro_rules! start_state {
    ($name:literal, $vr:literal, $unit:literal, $desc:literal, $start:ident, $kind:ident, $axis:ident) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: Some(Initial::Exact),
            unit: Some($unit),
            display_unit: None,
            range: Some(Range::closed(f64::NEG_INFINITY, f64::INFINITY)),
            access: Access::Real {
                stored: Some(StoredReal::$kind(Axis::$axis)),
                get: |d| StoredReal::$kind(Axis::$axis).read(d),
                set: Some(|d, v| d.$start[Axis::$axis as usize] = v),
            },
            quantity: None,
        }
    };
}

macro_rules! input {
    ($name:literal, $vr:literal, $idx:literal, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: None,
            unit: Some("N"),
            display_unit: None,
            range: Some(Range::closed(f64::NEG_INFINITY, f64::INFINITY)),
            // The model sees the new force from the next step on (and in its outputs).
            access: Access::settable(
                |d| d.input_force[$idx],
                |d, v| {
                    d.input_force[$idx] = v;
                    d.model.state.external_force[$idx] = v
                },
            ),
            quantity: None,
        }
    };
}

macro_rules! enum_param {
    ($name:literal, $vr:literal, $ty:literal, $items:ident, $desc:literal, $field:ident, $enum:ident) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            unit: None,
            display_unit: None,
            range: Some(Range::closed(1.0, $items.len() as f64)),
            access: Access::Enumeration {
                type_name: $ty,
                items: $items,
                get: |d| d.params.$field.code(),
                set: Some(|d, v| {
                    d.params.$field = $enum::from_code(v).expect("checked against the range")
                }),
            },
            quantity: None,
        }
    };
}

/// Every variable, in the order of `ModelVariables` (their 1-based index is their
/// position here).
pub static VARIABLES: &[Variable] = TABLE;

/// The table itself (a constant, so that `INDEX` can be built from it at compile time).
const TABLE: &[Variable] = &[
    Variable {
        name: "time",
        vr: 0,
        description: "simulation time (s)",
        causality: Causality::Independent,
        variability: Variability::Continuous,
        initial: None,
        unit: Some("s"),
        display_unit: None,
        range: None,
        access: Access::computed(|d| d.time()),
        quantity: None,
    },
    real_param!(
        "m",
        1,
        Some("kg"),
        Range::positive(),
        "mass of the point (kg), > 0",
        Mass
    ),
    real_param!(
        "k_n",
        2,
        Some("N/m"),
        Range::positive(),
        "normal spring stiffness (N/m), > 0",
        NormalStiffness
    ),
    real_param!(
        "k_t",
        3,
        Some("N/m"),
        Range::positive(),
        "tangential spring stiffness (N/m), > 0",
        TangentialStiffness
    ),
    real_param!(
        "R_en",
        4,
        Some("1"),
        Range {
            min: 0.0,
            min_open: true,
            max: 1.0,
            max_open: false
        },
        "normal restitution coefficient, in (0, 1] (under separation = force with normal_damping = restitution: (0.135335, 1]); the restitution the impact achieves",
        NormalRestitution
    ),
    real_param!(
        "zeta_t",
        5,
        Some("1"),
        Range {
            min: 0.0,
            min_open: false,
            max: 1.0,
            max_open: true
        },
        "tangential damping ratio, in [0, 1) (rule given; preferred root for the target rules)",
        TangentialDampingRatio
    ),
    enum_param!(
        "tangential_damping",
        6,
        "TangentialDamping",
        TANGENTIAL_DAMPING_ITEMS,
        "rule choosing the tangential damping ratio",
        tangential_damping,
        TangentialDamping
    ),
    real_param!(
        "R_et_target",
        7,
        Some("1"),
        Range::closed(-1.0, 1.0),
        "target sticking R_et for rule target_R_et, in [-1, 1]",
        TargetTangentialRatio
    ),
    enum_param!(
        "target_unreachable",
        15,
        "TargetUnreachable",
        TARGET_UNREACHABLE_ITEMS,
        "what rules target_R_et and rigid_body_per_impact do where no zeta_t gives their target",
        target_unreachable,
        TargetUnreachable
    ),
    enum_param!(
        "target_model",
        16,
        "TargetModel",
        TARGET_MODEL_ITEMS,
        "which contact rules target_R_et and rigid_body_per_impact solve zeta_t for",
        target_model,
        TargetModel
    ),
    Variable {
        display_unit: Some("deg"),
        ..real_param!(
            "phi",
            8,
            Some("rad"),
            Range::closed(0.0, FRAC_PI_2),
            "friction angle, mu = tan(phi); pi/2 means no sliding",
            FrictionAngle
        )
    },
    real_param!(
        "g",
        9,
        Some("m/s2"),
        Range {
            min: 0.0,
            min_open: false,
            max: f64::INFINITY,
            max_open: true
        },
        "gravity (m/s2), >= 0",
        Gravity
    ),
    Variable {
        display_unit: Some("deg"),
        ..real_param!(
            "theta",
            10,
            Some("rad"),
            Range {
                min: -FRAC_PI_2,
                min_open: true,
                max: FRAC_PI_2,
                max_open: true
            },
            "slope of the plane; x1 points downhill, gravity is (g sin theta, -g cos theta)",
            Slope
        )
    },
    enum_param!(
        "separation",
        11,
        "Separation",
        SEPARATION_ITEMS,
        "when a contact ends",
        separation,
        Separation
    ),
    enum_param!(
        "normal_damping",
        69,
        "NormalDamping",
        NORMAL_DAMPING_ITEMS,
        "how eta_n follows from R_en (differs under separation = force only)",
        normal_damping,
        NormalDamping
    ),
    enum_param!(
        "integrator",
        12,
        "Integrator",
        INTEGRATOR_ITEMS,
        "time integrator",
        integrator,
        Integrator
    ),
    real_param!(
        "dt_explicit",
        13,
        Some("s"),
        Range {
            min: 0.0,
            min_open: false,
            max: f64::INFINITY,
            max_open: true
        },
        "step of the central-difference integrator; 0 means pi/(50 omega_dn) (t_c/50 at the overlap end)",
        ExplicitStep
    ),
    Variable {
        name: "early_return_at_stick_slip",
        vr: 14,
        description: "FMI 3.0 early return (earlyReturnAllowed): also return from fmi3DoStep at stick/slip changes, not only at touch-downs and separations; no effect in FMI 2.0",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: None,
        unit: None,
        display_unit: None,
        range: None,
        access: Access::Boolean {
            get: |d| d.early_return_stick_slip,
            set: Some(|d, v| d.early_return_stick_slip = v),
        },
        quantity: None,
    },
    start_state!(
        "x1",
        20,
        "m",
        "position along the plane (downhill)",
        start_position,
        position,
        Along
    ),
    start_state!(
        "x3",
        21,
        "m",
        "position along the plane's outward normal; < 0 is penetration",
        start_position,
        position,
        Normal
    ),
    start_state!(
        "v1",
        22,
        "m/s",
        "velocity along the plane",
        start_velocity,
        velocity,
        Along
    ),
    start_state!(
        "v3",
        23,
        "m/s",
        "velocity along the normal",
        start_velocity,
        velocity,
        Normal
    ),
    input!(
        "F1_ext",
        30,
        0,
        "external force on the mass along x1 (N), held constant over a step"
    ),
    input!(
        "F3_ext",
        31,
        1,
        "external force on the mass along x3 (N), held constant over a step"
    ),
    output!(
        "contact",
        40,
        Discrete,
        None,
        "the mass is in contact with the plane",
        Access::Boolean {
            get: |d| d.model.state().phase.in_contact(),
            set: None,
        }
    ),
    output!(
        "sliding",
        41,
        Discrete,
        None,
        "the tangential spring slips at the friction cap (condition A)",
        Access::Boolean {
            get: |d| d.model.state().phase == Phase::Slip,
            set: None,
        }
    ),
    output!(
        "F_n",
        42,
        Continuous,
        Some("N"),
        "normal contact force on the mass (+x3)",
        Access::computed(|d| d.model.contact_forces().normal())
    ),
    output!(
        "F_t",
        43,
        Continuous,
        Some("N"),
        "tangential contact force on the mass (+x1)",
        Access::computed(|d| d.model.contact_forces().tangential())
    ),
    output!(
        "e_n",
        44,
        Continuous,
        Some("N"),
        "normal spring force on the mass (+x3)",
        Access::computed(|d| d.model.contact_forces().normal_spring)
    ),
    output!(
        "d_n",
        45,
        Continuous,
        Some("N"),
        "normal dashpot force on the mass (+x3)",
        Access::computed(|d| d.model.contact_forces().normal_dashpot)
    ),
    output!(
        "e_t",
        46,
        Continuous,
        Some("N"),
        "tangential spring force on the mass (+x1)",
        Access::computed(|d| d.model.contact_forces().tangential_spring)
    ),
    output!(
        "d_t",
        47,
        Continuous,
        Some("N"),
        "tangential dashpot force on the mass (+x1)",
        Access::computed(|d| d.model.contact_forces().tangential_dashpot)
    ),
    output!(
        "n_impacts",
        48,
        Discrete,
        None,
        "completed contacts",
        Access::Integer {
            get: |d| d.model.state().impact_count.min(i32::MAX as u32) as i32
        }
    ),
    output!(
        "R_en_last",
        49,
        Discrete,
        Some("1"),
        "last impact's normal ratio -v3_out/v3_in",
        Access::computed(|d| d.model.state().last_impact.normal_ratio)
    ),
    output!(
        "R_et_last",
        50,
        Discrete,
        Some("1"),
        "last impact's tangential ratio v1_out/v1_in (< 0: rebound toward the incident side)",
        Access::computed(|d| d.model.state().last_impact.tangential_ratio)
    ),
    Variable {
        display_unit: Some("deg"),
        ..output!(
            "alpha_1_last",
            51,
            Discrete,
            Some("rad"),
            "last impact's incidence angle from the normal",
            Access::computed(|d| d.model.state().last_impact.incidence_angle)
        )
    },
    Variable {
        display_unit: Some("deg"),
        ..output!(
            "alpha_2_last",
            52,
            Discrete,
            Some("rad"),
            "last impact's reflection angle from the normal (< 0: toward the incident side)",
            Access::computed(|d| d.model.state().last_impact.reflection_angle)
        )
    },
    output!(
        "t_c_last",
        53,
        Discrete,
        Some("s"),
        "last impact's contact duration",
        Access::computed(|d| d.model.state().last_impact.duration)
    ),
    output!(
        "E_dissipated",
        54,
        Continuous,
        Some("J"),
        "mechanical energy dissipated since the start (external work accounted for)",
        Access::computed(|d| d.model.energy_dissipated())
    ),
    output!(
        "zeta_t_impact",
        55,
        Discrete,
        Some("1"),
        "tangential damping ratio in use (changes per impact under rule rigid_body_per_impact, and target_R_et with target_model = with_cap)",
        Access::computed(|d| d.model.state().tangential_damping_ratio)
    ),
    output!(
        "target_status",
        57,
        Discrete,
        None,
        "how the target rule's last choice of zeta_t went (at initialization for target_R_et with the stick model, else at each touch-down)",
        Access::Enumeration {
            type_name: "TargetStatus",
            items: TARGET_STATUS_ITEMS,
            get: |d| d.model.state().target_status.code(),
            set: None,
        }
    ),
    output!(
        "phase",
        56,
        Discrete,
        None,
        "flight, stick, slip or at_cap (stick with the spring held at the friction cap)",
        Access::Str { get: phase_name }
    ),
    calculated!(
        "zeta_n",
        60,
        Some("1"),
        "normal damping ratio from R_en: eq. (1)/(15), or the force-zero restitution inverted (separation = force, normal_damping = restitution)",
        Access::computed(|d| d.derived.normal_zeta)
    ),
    calculated!(
        "zeta_t_used",
        61,
        Some("1"),
        "tangential damping ratio chosen by the rule at initialization",
        Access::computed(|d| d.derived.tangential_zeta)
    ),
    calculated!(
        "eta_n",
        62,
        Some("N.s/m"),
        "normal damping coefficient, eq. (1)",
        Access::computed(|d| d.derived.normal_damping)
    ),
    calculated!(
        "eta_t",
        63,
        Some("N.s/m"),
        "tangential damping coefficient zeta_t_used * 2 sqrt(m k_t)",
        Access::computed(|d| d.derived.tangential_damping)
    ),
    calculated!(
        "t_c",
        64,
        Some("s"),
        "contact time of an impact without gravity: pi/omega_dn (eq. 12) under overlap, omega_dn t_f/omega_dn at the force-zero end",
        Access::computed(|d| d.derived.contact_time)
    ),
    calculated!(
        "w",
        65,
        Some("1"),
        "frequency ratio w = omega_dt t_c/pi (omega_dt/omega_dn under overlap)",
        Access::computed(|d| d.derived.frequency_ratio)
    ),
    calculated!(
        "R_et_stick",
        66,
        Some("1"),
        "sticking tangential ratio of eq. (19) at the end of contact in use",
        Access::computed(|d| d.derived.sticking_ratio)
    ),
    calculated!(
        "f_22",
        67,
        Some("1"),
        "f(zeta_n, zeta_t) of eq. (22) with w = omega_dt t_c/pi; its limit +inf at zeta_t = 0 is given as the largest double",
        Access::computed(|d| d.derived.table_function)
    ),
    calculated!(
        "region",
        68,
        None,
        "region of w: 1-4 for (a)-(d) of eq. (21), 5 for w >= 2",
        Access::Integer {
            get: |d| d.derived.region
        }
    ),
];

/// Value references are below this (checked when `INDEX` is built).
const MAX_VR: usize = 128;

/// Position in the table of each (base type, value reference), `u8::MAX` for none: built
/// at compile time, so that a get or set finds a variable in one load.
static INDEX: [[u8; MAX_VR]; 4] = {
    let mut index = [[u8::MAX; MAX_VR]; 4];
    let mut i = 0;
    while i < TABLE.len() {
        let v = &TABLE[i];
        assert!((v.vr as usize) < MAX_VR && i < u8::MAX as usize);
        let slot = &mut index[v.base_type() as usize][v.vr as usize];
        assert!(
            *slot == u8::MAX,
            "value references are unique within a base type"
        );
        *slot = i as u8;
        i += 1;
    }
    index
};

/// A Real variable's read function.
pub type RealGetter = fn(&InstanceData) -> f64;

/// A state value the per-step read loads from where the model keeps it, with no call:
/// the state's (x1, x3) position or (v1, v3) velocity, and which of the pair.
#[derive(Clone, Copy)]
pub struct StoredReal {
    /// Its place in `StoredReal::gather`'s array: x1, x3, v1, v3.
    index: u8,
}

/// Which of a state pair's components: along the plane or along its normal.
#[derive(Clone, Copy)]
pub enum Axis {
    Along = 0,
    Normal = 1,
}

impl StoredReal {
    pub const fn position(axis: Axis) -> StoredReal {
        StoredReal { index: axis as u8 }
    }

    pub const fn velocity(axis: Axis) -> StoredReal {
        StoredReal {
            index: 2 + axis as u8,
        }
    }

    /// The four stored values, x1, x3, v1, v3: gathered once for a read of several.
    #[inline(always)]
    pub fn gather(data: &InstanceData) -> [f64; 4] {
        let s = &data.model.state;
        [s.position[0], s.position[1], s.velocity[0], s.velocity[1]]
    }

    /// This value, from the gathered four.
    #[inline(always)]
    pub fn pick(self, stored: &[f64; 4]) -> f64 {
        stored[usize::from(self.index & 3)]
    }

    /// The value stored there.
    #[inline(always)]
    pub fn read(self, data: &InstanceData) -> f64 {
        self.pick(&Self::gather(data))
    }
}

/// How the per-step read reaches a Real value reference: a load for a stored value, else
/// a call of its getter.
#[derive(Clone, Copy)]
pub struct RealRead {
    /// `READ_*`, or the stored value's place in `StoredReal::gather`'s array.
    code: u8,
    /// The value reference (below `MAX_VR`), for the getter.
    vr: u8,
}

/// `RealRead::code` of a Real computed by its getter.
const READ_COMPUTED: u8 = 4;
/// `RealRead::code` of a value reference that is not a Real's.
const READ_NONE: u8 = 5;

impl RealRead {
    #[inline(always)]
    pub fn read(self, data: &InstanceData) -> f64 {
        self.read_with(data, &StoredReal::gather(data))
    }

    /// `read` with the stored values gathered (`StoredReal::gather`).
    #[inline(always)]
    pub fn read_with(self, data: &InstanceData, stored: &[f64; 4]) -> f64 {
        if self.code < READ_COMPUTED {
            StoredReal { index: self.code }.pick(stored)
        } else {
            REAL_GETTERS[usize::from(self.vr) % MAX_VR](data)
        }
    }
}

/// Each value reference's `RealRead::code`, derived from the table at compile time:
/// fmi2GetReal and fmi3GetFloat64, the calls a master makes every step, reach a state in
/// one load and any other value in one call, through a table of one byte a reference.
static REAL_CODES: [u8; MAX_VR] = {
    let mut codes = [READ_NONE; MAX_VR];
    let mut i = 0;
    while i < TABLE.len() {
        if let Access::Real { stored, .. } = TABLE[i].access {
            codes[TABLE[i].vr as usize] = match stored {
                Some(place) => place.index,
                None => READ_COMPUTED,
            };
        }
        i += 1;
    }
    codes
};

/// Each Real's getter by value reference (NaN for the others, which `REAL_CODES` names
/// as none).
static REAL_GETTERS: [RealGetter; MAX_VR] = {
    let mut getters: [RealGetter; MAX_VR] = [|_| f64::NAN; MAX_VR];
    let mut i = 0;
    while i < TABLE.len() {
        if let Access::Real { get, .. } = TABLE[i].access {
            getters[TABLE[i].vr as usize] = get;
        }
        i += 1;
    }
    getters
};

/// The stored state behind a Real value reference, if it is one of x1, x3, v1, v3.
#[inline(always)]
pub fn stored_real(vr: u32) -> Option<StoredReal> {
    let code = *REAL_CODES.get(vr as usize)?;
    (code < READ_COMPUTED).then_some(StoredReal { index: code })
}

/// `stored_real(vr)` for a reference it has already accepted, not checked again: the
/// masks keep any reference in the table and any code among the four stored places.
#[inline(always)]
pub fn stored_real_of_accepted(vr: u32) -> StoredReal {
    StoredReal {
        index: REAL_CODES[vr as usize % MAX_VR] & 3,
    }
}

/// The read of a Real value reference (`None`: not a Real).
#[inline(always)]
pub fn real_read(vr: u32) -> Option<RealRead> {
    let code = *REAL_CODES.get(vr as usize)?;
    // Below MAX_VR (128), so the reference fits the byte.
    (code != READ_NONE).then_some(RealRead { code, vr: vr as u8 })
}

/// The variable of a value reference of a base type.
pub fn find(base: BaseType, vr: u32) -> Option<&'static Variable> {
    let i = *INDEX[base as usize].get(vr as usize)?;
    VARIABLES.get(i as usize)
}

/// A value type as one version's C API names it: the base type looked up, the name for
/// messages, and for FMI 3.0's Int32 and Int64 (FMI 2.0's Integer split) whether it reaches
/// the enumerations (Int64) or the plain integers (Int32).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ApiType {
    pub base: BaseType,
    pub name: &'static str,
    pub enumerations: Option<bool>,
}

impl ApiType {
    pub const fn fmi2(base: BaseType) -> ApiType {
        ApiType {
            base,
            name: base.name(),
            enumerations: None,
        }
    }
    pub const FLOAT64: ApiType = ApiType {
        base: BaseType::Real,
        name: "Float64",
        enumerations: None,
    };
    pub const INT32: ApiType = ApiType {
        base: BaseType::Integer,
        name: "Int32",
        enumerations: Some(false),
    };
    /// FMI 3.0 reads and writes enumerations as Int64.
    pub const INT64: ApiType = ApiType {
        base: BaseType::Integer,
        name: "Int64",
        enumerations: Some(true),
    };
    pub const BOOLEAN: ApiType = ApiType {
        base: BaseType::Boolean,
        name: "Boolean",
        enumerations: None,
    };
    pub const STRING: ApiType = ApiType {
        base: BaseType::String,
        name: "String",
        enumerations: None,
    };
}

/// The variable of a value reference of a type as an API names it.
#[inline]
pub fn find_typed(ty: ApiType, vr: u32) -> Option<&'static Variable> {
    let v = find(ty.base, vr)?;
    match ty.enumerations {
        Some(e) if matches!(v.access, Access::Enumeration { .. }) != e => None,
        _ => Some(v),
    }
}

/// The variable of a value reference of any type (for messages).
pub fn find_any(vr: u32) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.vr == vr)
}

/// Canonical text of the table (everything the XML states), for the GUID.
pub fn canonical_text() -> String {
    let defaults = InstanceData::default();
    let mut s = String::new();
    for v in VARIABLES {
        let start = match v.access {
            Access::Real { get, .. } => format!("{:?}", get(&defaults)),
            Access::Integer { get } | Access::Enumeration { get, .. } => get(&defaults).to_string(),
            Access::Boolean { get, .. } => get(&defaults).to_string(),
            Access::Str { get } => get(&defaults).to_string_lossy().into_owned(),
        };
        let items = match v.access {
            Access::Enumeration {
                type_name, items, ..
            } => format!("{type_name}{items:?}"),
            _ => String::new(),
        };
        s.push_str(&format!(
            "{}|{}|{}|{}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{}|{}\n",
            v.name,
            v.vr,
            v.base_type().name(),
            v.causality_name(),
            v.variability,
            v.initial,
            v.unit,
            v.display_unit,
            v.range,
            start,
            items,
            v.description
        ));
    }
    s
}

/// The parameter variable that carries a model quantity.
pub fn of_quantity(quantity: Quantity) -> &'static Variable {
    VARIABLES
        .iter()
        .find(|v| v.quantity == Some(quantity))
        .expect("every quantity has its parameter variable")
}

/// The first Real parameter that is not finite or outside its range, with its value.
pub fn first_out_of_range(data: &InstanceData) -> Option<(&'static Variable, f64)> {
    VARIABLES
        .iter()
        .find_map(|v| match (v.causality, v.range, v.access) {
            (Causality::Parameter, Some(range), Access::Real { get, .. }) => {
                let value = get(data);
                (!value.is_finite() || !range.contains(value)).then_some((v, value))
            }
            _ => None,
        })
}
