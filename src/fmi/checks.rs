//! The parameters checked and the model rebuilt, in the FMU's words: each Real parameter
//! against its range in the variable table, then the model's own consistency checks, a
//! refusal named by the FMI variable that carries the quantity. (Apart from `data`, which
//! the variable table reads and writes, so that neither depends on the other both ways.)

use super::data::{InstanceData, derive};
use super::variables::{self, unit_suffix};
use crate::model::params::{
    FORCE_ZERO_RESTITUTION_FLOOR, ParameterError, Parameters, Quantity, STIFFNESS_RATIO_RANGE,
    Violation, value_text,
};
use crate::model::{ContactModel, ModelError};
use std::fmt;

/// Why the parameters and start values cannot initialize, in the FMU's words: a
/// parameter named as the model description names it, with its allowed range and unit
/// (the variable table's, or the combination the model refused), a ratio of two
/// parameters outside its range, or the model's own reason.
#[derive(Clone, Debug, PartialEq)]
pub enum InitError {
    Parameter {
        variable: &'static str,
        value: f64,
        /// The allowed range with the unit (`[0, 1.5707963267948966] rad`), and what
        /// the model requires of the combination where it refused one.
        range: String,
    },
    /// Two parameters each in range whose ratio is not (`k_t/k_n`; `k_n/m`, `k_t/m`):
    /// both named with their values and units, the ratio with its value and allowed
    /// range; `normal`: the range is that of the normal floating-point numbers (the ratio
    /// of a stiffness and the mass, whose closed forms leave the floating-point range).
    Ratio {
        numerator: &'static str,
        numerator_value: f64,
        denominator: &'static str,
        denominator_value: f64,
        unit: Option<&'static str>,
        denominator_unit: Option<&'static str>,
        range: (f64, f64),
        normal: bool,
    },
    Model(ModelError),
}

impl fmt::Display for InitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InitError::Parameter {
                variable,
                value,
                range,
            } => {
                let problem = if value.is_finite() {
                    "is out of range"
                } else {
                    "is not finite"
                };
                write!(
                    f,
                    "parameter {variable} = {} {problem}: allowed {range}",
                    value_text(*value)
                )
            }
            InitError::Ratio {
                numerator,
                numerator_value,
                denominator,
                denominator_value,
                unit,
                denominator_unit,
                range: (lo, hi),
                normal,
            } => {
                let allowed = if *normal {
                    "is outside the normal floating-point numbers (about 1e-300 < k/m < 1e300)"
                        .to_string()
                } else {
                    format!("is out of range: allowed [{lo:e}, {hi:e}]")
                };
                write!(
                    f,
                    "parameters {numerator} = {}{} and {denominator} = {}{}: \
                     {numerator}/{denominator} = {} {allowed}",
                    value_text(*numerator_value),
                    unit_suffix(*unit),
                    value_text(*denominator_value),
                    unit_suffix(*denominator_unit),
                    ratio_text(*numerator_value, *denominator_value),
                )
            }
            InitError::Model(e) => e.fmt(f),
        }
    }
}

/// `a / b` (both positive and finite) for a message, also where the quotient overflows or
/// underflows the floating-point range (1e6 / 5.6e-309 = 1.786e314): the quotient itself
/// where it is a normal number, else its decimal mantissa (4 digits) and exponent from
/// the logarithms.
fn ratio_text(a: f64, b: f64) -> String {
    let q = a / b;
    if q.is_normal() || !(a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite()) {
        return value_text(q);
    }
    let log = a.log10() - b.log10();
    let mut exponent = log.floor();
    let mut mantissa = 10f64.powf(log - exponent);
    // Rounded to 4 digits, the mantissa may reach 10.
    if (mantissa * 1e3).round() >= 1e4 {
        mantissa /= 10.0;
        exponent += 1.0;
    }
    format!("{mantissa:.3}e{exponent}")
}

/// The range text of a variable in the table, with its unit.
fn range_text(v: &variables::Variable) -> String {
    v.range_text()
}

/// A refusal of the model's parameter check, named by the FMI variable that carries the
/// quantity, with the allowed range in the table's and the enumerations' terms; a ratio
/// refused names both parameters, their values (from `params`) and the ratio.
fn parameter_refusal(e: ParameterError, params: &Parameters) -> InitError {
    let v = variables::of_quantity(e.quantity);
    let range = match e.violation {
        Violation::Range => range_text(v),
        Violation::StiffnessRatio => {
            let (t, n) = (
                variables::of_quantity(Quantity::TangentialStiffness),
                variables::of_quantity(Quantity::NormalStiffness),
            );
            return InitError::Ratio {
                numerator: t.name,
                numerator_value: Quantity::TangentialStiffness.get(params),
                denominator: n.name,
                denominator_value: Quantity::NormalStiffness.get(params),
                unit: t.unit,
                denominator_unit: n.unit,
                range: STIFFNESS_RATIO_RANGE,
                normal: false,
            };
        }
        Violation::Frequency => {
            // The stiffness over the mass (the squared frequency) is not a normal number:
            // both named, neither alone is out of range.
            let m = variables::of_quantity(Quantity::Mass);
            return InitError::Ratio {
                numerator: v.name,
                numerator_value: e.value,
                denominator: m.name,
                denominator_value: Quantity::Mass.get(params),
                unit: v.unit,
                denominator_unit: m.unit,
                range: (f64::MIN_POSITIVE, f64::MAX),
                normal: true,
            };
        }
        Violation::ForceZeroRestitution => format!(
            "({FORCE_ZERO_RESTITUTION_FLOOR:.6}, {}]{} with separation = force and normal_damping = restitution \
             (a linear spring-dashpot whose contact ends at zero force restitutes at least exp(-2) while \
             zeta_n < 1); use normal_damping = eq1 or separation = overlap for a smaller {}",
            v.range.map_or(1.0, |r| r.max),
            unit_suffix(v.unit),
            v.name
        ),
    };
    InitError::Parameter {
        variable: v.name,
        value: e.value,
        range,
    }
}

/// The model's refusal in the FMU's words (a parameter's named by its variable).
fn model_refusal(e: ModelError, params: &Parameters) -> InitError {
    match e {
        ModelError::Parameter(p) => parameter_refusal(p, params),
        e => InitError::Model(e),
    }
}

/// Checks the parameters: every Real parameter against its range in the variable table,
/// then the model's physical consistency, each refusal in the FMU's words.
pub fn check_parameters(data: &InstanceData) -> Result<(), InitError> {
    if let Some((v, value)) = variables::first_out_of_range(data) {
        return Err(InitError::Parameter {
            variable: v.name,
            value,
            range: range_text(v),
        });
    }
    data.params
        .validate()
        .map_err(|e| parameter_refusal(e, &data.params))
}

impl InstanceData {
    /// Rebuilds the model from the parameters and start values if they changed.
    pub fn refresh(&mut self) -> Result<(), InitError> {
        self.refresh_with(true)
    }

    /// Rebuilds the model from the parameters and start values if they changed; a refused
    /// rule `target_R_et` suggests a `k_t/k_n` only if `suggest` (its message is shown).
    pub fn refresh_with(&mut self, suggest: bool) -> Result<(), InitError> {
        if !self.stale {
            return Ok(());
        }
        check_parameters(self)?;
        let mut model = ContactModel::with_suggestion(
            self.params,
            self.start_position,
            self.start_velocity,
            suggest,
        )
        .map_err(|e| model_refusal(e, &self.params))?;
        model.state.external_force = self.input_force;
        self.model = model;
        self.derived = derive(&self.model);
        self.stale = false;
        Ok(())
    }
}
