//! The parameters checked and the model rebuilt, in the FMU's words: each Real parameter
//! against its range in the variable table, then the model's own consistency checks, a
//! refusal named by the FMI variable that carries the quantity. (Apart from `data`, which
//! the variable table reads and writes, so that neither depends on the other both ways.)

use super::data::{InstanceData, derive};
use super::variables;
use crate::model::params::{
    FORCE_ZERO_RESTITUTION_FLOOR, ParameterError, Quantity, STIFFNESS_RATIO_RANGE, Violation,
    value_text,
};
use crate::model::{ContactModel, ModelError};
use std::fmt;

/// Why the parameters and start values cannot initialize, in the FMU's words: a
/// parameter named as the model description names it, with its allowed range (the
/// variable table's, or the combination the model refused), or the model's own reason.
#[derive(Clone, Debug, PartialEq)]
pub enum InitError {
    Parameter {
        variable: &'static str,
        value: f64,
        range: String,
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
            } => write!(
                f,
                "parameter {variable} = {} is out of range: allowed {range}",
                value_text(*value)
            ),
            InitError::Model(e) => e.fmt(f),
        }
    }
}

impl From<ModelError> for InitError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Parameter(p) => parameter_refusal(p),
            e => InitError::Model(e),
        }
    }
}

/// The range text of a variable in the table.
fn range_text(v: &variables::Variable) -> String {
    v.range.map_or_else(String::new, |r| r.text())
}

/// A refusal of the model's parameter check, named by the FMI variable that carries the
/// quantity, with the allowed range in the table's and the enumerations' terms.
fn parameter_refusal(e: ParameterError) -> InitError {
    let v = variables::of_quantity(e.quantity);
    let name = |q| variables::of_quantity(q).name;
    let range = match e.violation {
        Violation::Range => range_text(v),
        Violation::StiffnessRatio => {
            let (lo, hi) = STIFFNESS_RATIO_RANGE;
            let (t, n) = (
                name(Quantity::TangentialStiffness),
                name(Quantity::NormalStiffness),
            );
            format!("{t}/{n} in [{lo:e}, {hi:e}]")
        }
        Violation::Frequency => format!(
            "{} with k/m and sqrt(m/k) normal floating-point numbers (about 1e-300 < k/m < 1e300)",
            range_text(v)
        ),
        Violation::ForceZeroRestitution => format!(
            "({FORCE_ZERO_RESTITUTION_FLOOR:.6}, {}] with separation = force and normal_damping = restitution \
             (a linear spring-dashpot whose contact ends at zero force restitutes at least exp(-2) while \
             zeta_n < 1); use normal_damping = eq1 or separation = overlap for a smaller {}",
            v.range.map_or(1.0, |r| r.max),
            v.name
        ),
    };
    InitError::Parameter {
        variable: v.name,
        value: e.value,
        range,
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
    data.params.validate().map_err(parameter_refusal)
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
        )?;
        model.state.external_force = self.input_force;
        self.model = model;
        self.derived = derive(&self.model);
        self.stale = false;
        Ok(())
    }
}
