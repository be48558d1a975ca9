//! The FMI 3.0 `modelDescription.xml`, generated from the same variable table as FMI
//! 2.0's (serde + quick-xml), with the same table hash as its `instantiationToken`. The
//! committed copy is `modelDescription/fmi3/modelDescription.xml`.
//!
//! FMI 3.0 names the types: Real is Float64, the plain Integers are Int32, the
//! enumerations are their own element (read and written as Int64); value references are
//! unique over all types (they already are in the table).

use super::data::InstanceData;
use super::description::{
    self, AUTHOR, DESCRIPTION, DefaultExperiment, LogCategories, MODEL_NAME, MODEL_VERSION,
    UnitDefinitions, real_bounds,
};
use super::variables::{Access, VARIABLES, Variable};
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@instantiationToken")]
    token: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@author")]
    author: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions")]
    units: UnitDefinitions,
    #[serde(rename = "TypeDefinitions")]
    types: TypeDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    structure: ModelStructure,
}

/// The capability flags (README lists them).
#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives")]
    directional_derivatives: bool,
    #[serde(rename = "@providesAdjointDerivatives")]
    adjoint_derivatives: bool,
    #[serde(rename = "@providesPerElementDependencies")]
    per_element_dependencies: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@providesIntermediateUpdate")]
    intermediate_update: bool,
    #[serde(rename = "@mightReturnEarlyFromDoStep")]
    might_return_early: bool,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate")]
    early_after_intermediate_update: bool,
    #[serde(rename = "@hasEventMode")]
    event_mode: bool,
    #[serde(rename = "@providesEvaluateDiscreteStates")]
    evaluate_discrete_states: bool,
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "EnumerationType")]
    types: Vec<EnumerationType>,
}

#[derive(Serialize)]
struct EnumerationType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Item")]
    items: Vec<Item>,
}

#[derive(Serialize)]
struct Item {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@value")]
    value: i64,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "$value")]
    variables: Vec<Var>,
}

/// The attributes every variable element has.
#[derive(Serialize)]
struct Common {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    vr: u32,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
}

#[derive(Serialize)]
enum Var {
    Float64 {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
        #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
        display_unit: Option<&'static str>,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<f64>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<f64>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<f64>,
    },
    Int32 {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Enumeration {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@declaredType")]
        declared_type: &'static str,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i64>,
    },
    Boolean {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
    String {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "Start", skip_serializing_if = "Option::is_none")]
        start: Option<StringStart>,
    },
}

#[derive(Serialize)]
struct StringStart {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "$value")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
enum Unknown {
    Output {
        #[serde(rename = "@valueReference")]
        vr: u32,
    },
    InitialUnknown {
        #[serde(rename = "@valueReference")]
        vr: u32,
    },
}

/// The FMI 3.0 capability flags (README lists them).
fn co_simulation() -> CoSimulation {
    CoSimulation {
        model_identifier: MODEL_NAME,
        needs_execution_tool: false,
        once_per_process: false,
        get_set_state: true,
        serialize_state: true,
        directional_derivatives: false,
        adjoint_derivatives: false,
        per_element_dependencies: false,
        variable_step: true,
        max_output_derivative_order: 0,
        intermediate_update: true,
        might_return_early: true,
        early_after_intermediate_update: true,
        event_mode: true,
        evaluate_discrete_states: false,
    }
}

/// The variable element of one table row, its start value read from `defaults`.
fn variable(v: &Variable, defaults: &InstanceData) -> Var {
    let with_start = v.has_start();
    let common = Common {
        name: v.name,
        vr: v.vr,
        description: v.description,
        causality: v.causality_name(),
        variability: v.variability_name(),
        initial: v.initial_name(),
    };
    match v.access {
        Access::Real { get, .. } => {
            let (min, max) = real_bounds(v);
            Var::Float64 {
                common,
                unit: v.unit,
                display_unit: v.display_unit,
                min,
                max,
                start: with_start.then(|| get(defaults)),
            }
        }
        Access::Integer { get } => Var::Int32 {
            common,
            start: with_start.then(|| get(defaults)),
        },
        Access::Enumeration { type_name, get, .. } => Var::Enumeration {
            common,
            declared_type: type_name,
            start: with_start.then(|| i64::from(get(defaults))),
        },
        Access::Boolean { get, .. } => Var::Boolean {
            common,
            start: with_start.then(|| get(defaults)),
        },
        Access::Str { get } => Var::String {
            common,
            start: with_start.then(|| StringStart {
                value: get(defaults).to_string_lossy().into_owned(),
            }),
        },
    }
}

/// The same unknowns as FMI 2.0's ModelStructure, named by value reference.
fn model_structure() -> ModelStructure {
    let outputs = VARIABLES.iter().filter(|v| v.is_output());
    let initial = VARIABLES.iter().filter(|v| v.is_initial_unknown());
    let unknowns = outputs
        .map(|v| Unknown::Output { vr: v.vr })
        .chain(initial.map(|v| Unknown::InitialUnknown { vr: v.vr }))
        .collect();
    ModelStructure { unknowns }
}

fn build() -> ModelDescription {
    let defaults = InstanceData::default();
    let types = description::enumerations()
        .into_iter()
        .map(|e| EnumerationType {
            name: e.name,
            items: e
                .items
                .into_iter()
                .map(|(name, value, description)| Item {
                    name,
                    value: i64::from(value),
                    description,
                })
                .collect(),
        })
        .collect();
    let variables = VARIABLES.iter().map(|v| variable(v, &defaults)).collect();
    ModelDescription {
        fmi_version: "3.0",
        model_name: MODEL_NAME,
        token: description::guid(),
        description: DESCRIPTION,
        author: AUTHOR,
        version: MODEL_VERSION,
        generation_tool: description::generation_tool(),
        naming: "flat",
        co_simulation: co_simulation(),
        units: description::units(),
        types: TypeDefinitions { types },
        log_categories: description::log_categories(),
        default_experiment: description::default_experiment(),
        variables: ModelVariables { variables },
        structure: model_structure(),
    }
}

/// The complete FMI 3.0 `modelDescription.xml`.
pub fn model_description_xml() -> String {
    description::xml_document(build())
}
