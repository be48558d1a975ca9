//! `modelDescription.xml` and the GUID, generated from the variable table (serde +
//! quick-xml). The committed copy is `modelDescription/modelDescription.xml`.

use super::data::InstanceData;
use super::variables::{Access, Causality, Initial, VARIABLES, Variability, canonical_text};
use serde::Serialize;

pub const MODEL_NAME: &str = "PointMassImpact";
pub const MODEL_VERSION: &str = env!("CARGO_PKG_VERSION");
/// The default experiment: long enough to show the default impact (t_c = 4.75 ms).
pub const DEFAULT_STOP_TIME: f64 = 0.01;
pub const DEFAULT_STEP_SIZE: f64 = 1e-4;
/// The log categories, in `fmi2SetDebugLogging`'s names.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "touch-down, stick/slip, separation and per-impact damping choices, with time and values",
    ),
    (
        "logStatusWarning",
        "messages of calls that return fmi2Warning",
    ),
    (
        "logStatusError",
        "messages of calls that return fmi2Error, fmi2Discard or fmi2Fatal",
    ),
    ("logAll", "every call into the FMU"),
];

/// FNV-1a, 128 bits: a stable hash, so the GUID changes exactly when the interface does.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in bytes {
        h ^= b as u128;
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    h
}

/// The GUID of the committed `modelDescription/modelDescription.xml`, read at compile
/// time, so that fmi2Instantiate compares with a constant instead of hashing the table
/// (53 us a call). `package_fmu` refuses to package when it differs from `guid()`, and a
/// test keeps the committed file equal to the generated one.
pub const COMMITTED_GUID: &str = attribute(
    include_str!("../../modelDescription/modelDescription.xml"),
    b" guid=\"",
);

/// The FMI 3.0 `instantiationToken` of the committed
/// `modelDescription/fmi3/modelDescription.xml`: the same table hash as the GUID.
pub const COMMITTED_INSTANTIATION_TOKEN: &str = attribute(
    include_str!("../../modelDescription/fmi3/modelDescription.xml"),
    b" instantiationToken=\"",
);

/// The value of the first attribute `key` (` name="`) in `xml`, at compile time.
const fn attribute<'a>(xml: &'a str, key: &[u8]) -> &'a str {
    let b = xml.as_bytes();
    let mut i = 0;
    while i + key.len() < b.len() {
        let mut j = 0;
        while j < key.len() && b[i + j] == key[j] {
            j += 1;
        }
        if j == key.len() {
            let (_, rest) = b.split_at(i + key.len());
            let mut end = 0;
            while end < rest.len() && rest[end] != b'"' {
                end += 1;
            }
            let (value, _) = rest.split_at(end);
            return match std::str::from_utf8(value) {
                Ok(v) => v,
                Err(_) => panic!("the attribute is not UTF-8"),
            };
        }
        i += 1;
    }
    panic!("the model description lacks the attribute")
}

/// The GUID: a hash of the model name, version, log categories and the variable table.
pub fn guid() -> String {
    let text = format!(
        "{MODEL_NAME}|{MODEL_VERSION}|{LOG_CATEGORIES:?}|{DEFAULT_STOP_TIME}|{DEFAULT_STEP_SIZE}\n{}",
        canonical_text()
    );
    let h = fnv1a_128(text.as_bytes());
    let hex = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: String,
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
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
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

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
pub(super) struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
pub(super) struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
    #[serde(rename = "DisplayUnit", skip_serializing_if = "Vec::is_empty")]
    display: Vec<DisplayUnit>,
}

#[derive(Serialize, Default)]
pub(super) struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    kg: Option<i32>,
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    m: Option<i32>,
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    s: Option<i32>,
    #[serde(rename = "@rad", skip_serializing_if = "Option::is_none")]
    rad: Option<i32>,
}

#[derive(Serialize)]
pub(super) struct DisplayUnit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@factor")]
    factor: f64,
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    types: Vec<SimpleType>,
}

#[derive(Serialize)]
struct SimpleType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Enumeration")]
    enumeration: Enumeration,
}

#[derive(Serialize)]
struct Enumeration {
    #[serde(rename = "Item")]
    items: Vec<Item>,
}

#[derive(Serialize)]
struct Item {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
pub(super) struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
pub(super) struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
pub(super) struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: f64,
    #[serde(rename = "@stopTime")]
    stop: f64,
    #[serde(rename = "@stepSize")]
    step: f64,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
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
    #[serde(rename = "$value")]
    ty: TypeElement,
}

#[derive(Serialize)]
enum TypeElement {
    Real {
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
    Integer {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Enumeration {
        #[serde(rename = "@declaredType")]
        declared_type: &'static str,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Boolean {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
    String {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The unit definitions (the same in FMI 2.0 and 3.0).
pub(super) fn units() -> UnitDefinitions {
    let unit = |name, base: BaseUnit| Unit {
        name,
        base,
        display: Vec::new(),
    };
    let units = vec![
        unit("1", BaseUnit::default()),
        Unit {
            display: vec![DisplayUnit {
                name: "deg",
                factor: 180.0 / std::f64::consts::PI,
            }],
            ..unit(
                "rad",
                BaseUnit {
                    rad: Some(1),
                    ..Default::default()
                },
            )
        },
        unit(
            "kg",
            BaseUnit {
                kg: Some(1),
                ..Default::default()
            },
        ),
        unit(
            "m",
            BaseUnit {
                m: Some(1),
                ..Default::default()
            },
        ),
        unit(
            "s",
            BaseUnit {
                s: Some(1),
                ..Default::default()
            },
        ),
        unit(
            "m/s",
            BaseUnit {
                m: Some(1),
                s: Some(-1),
                ..Default::default()
            },
        ),
        unit(
            "m/s2",
            BaseUnit {
                m: Some(1),
                s: Some(-2),
                ..Default::default()
            },
        ),
        unit(
            "N",
            BaseUnit {
                kg: Some(1),
                m: Some(1),
                s: Some(-2),
                ..Default::default()
            },
        ),
        unit(
            "N/m",
            BaseUnit {
                kg: Some(1),
                s: Some(-2),
                ..Default::default()
            },
        ),
        unit(
            "N.s/m",
            BaseUnit {
                kg: Some(1),
                s: Some(-1),
                ..Default::default()
            },
        ),
        unit(
            "J",
            BaseUnit {
                kg: Some(1),
                m: Some(2),
                s: Some(-2),
                ..Default::default()
            },
        ),
    ];
    UnitDefinitions { units }
}

pub(super) fn log_categories() -> LogCategories {
    LogCategories {
        categories: LOG_CATEGORIES
            .iter()
            .map(|(name, description)| Category { name, description })
            .collect(),
    }
}

pub(super) fn default_experiment() -> DefaultExperiment {
    DefaultExperiment {
        start: 0.0,
        stop: DEFAULT_STOP_TIME,
        step: DEFAULT_STEP_SIZE,
    }
}

pub(super) const DESCRIPTION: &str = "Impact of a point mass on a rough plane: normal and tangential spring-dashpots with a friction cap \
                      (Nishimura, tangential damping for point-mass rockfall analysis)";
pub(super) const AUTHOR: &str = "PointMassImpact developers";

fn build() -> ModelDescription {
    let defaults = InstanceData::default();
    let mut types = Vec::new();
    for v in VARIABLES {
        if let Access::Enumeration {
            type_name, items, ..
        } = v.access
        {
            types.push(SimpleType {
                name: type_name,
                enumeration: Enumeration {
                    items: items
                        .iter()
                        .enumerate()
                        .map(|(i, (name, description))| Item {
                            name,
                            value: i as i32 + 1,
                            description,
                        })
                        .collect(),
                },
            });
        }
    }
    let variables = VARIABLES
        .iter()
        .map(|v| {
            let with_start = v.has_start();
            let (min, max) = match v.range {
                Some(r) if !matches!(v.access, Access::Enumeration { .. }) => {
                    (finite(r.min), finite(r.max))
                }
                _ => (None, None),
            };
            let ty = match v.access {
                Access::Real { get, .. } => TypeElement::Real {
                    unit: v.unit,
                    display_unit: v.display_unit,
                    min,
                    max,
                    start: with_start.then(|| get(&defaults)),
                },
                Access::Integer { get } => TypeElement::Integer {
                    start: with_start.then(|| get(&defaults)),
                },
                Access::Enumeration { type_name, get, .. } => TypeElement::Enumeration {
                    declared_type: type_name,
                    start: with_start.then(|| get(&defaults)),
                },
                Access::Boolean { get, .. } => TypeElement::Boolean {
                    start: with_start.then(|| get(&defaults)),
                },
                Access::Str { get } => TypeElement::String {
                    start: with_start.then(|| get(&defaults).to_string_lossy().into_owned()),
                },
            };
            ScalarVariable {
                name: v.name,
                vr: v.vr,
                description: v.description,
                causality: v.causality_name(),
                variability: match v.variability {
                    Variability::Fixed => "fixed",
                    Variability::Discrete => "discrete",
                    Variability::Continuous => "continuous",
                },
                initial: v.initial.map(|i| match i {
                    Initial::Exact => "exact",
                    Initial::Calculated => "calculated",
                }),
                ty,
            }
        })
        .collect();
    let index = |pred: fn(&super::variables::Variable) -> bool| -> Vec<Unknown> {
        VARIABLES
            .iter()
            .enumerate()
            .filter(|(_, v)| pred(v))
            .map(|(i, _)| Unknown { index: i + 1 })
            .collect()
    };
    ModelDescription {
        fmi_version: "2.0",
        model_name: MODEL_NAME,
        guid: guid(),
        description: DESCRIPTION,
        author: AUTHOR,
        version: MODEL_VERSION,
        generation_tool: format!("PointMassImpact {MODEL_VERSION} (Rust)"),
        naming: "flat",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: MODEL_NAME,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_management: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        units: units(),
        types: TypeDefinitions { types },
        log_categories: log_categories(),
        default_experiment: default_experiment(),
        variables: ModelVariables { variables },
        structure: ModelStructure {
            outputs: Unknowns {
                unknowns: index(|v| v.causality == Causality::Output),
            },
            initial_unknowns: Unknowns {
                unknowns: index(|v| {
                    (v.causality == Causality::Output && v.initial == Some(Initial::Calculated))
                        || v.causality == Causality::CalculatedParameter
                }),
            },
        },
    }
}

/// The complete `modelDescription.xml`.
pub fn model_description_xml() -> String {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    build()
        .serialize(ser)
        .expect("the model description serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}
