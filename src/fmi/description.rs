//! `modelDescription.xml` and the GUID, generated from the variable table (serde +
//! quick-xml). The committed copy is `modelDescription/modelDescription.xml`.

use super::data::InstanceData;
use super::variables::{Access, VARIABLES, Variable, canonical_text};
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

#[derive(Serialize)]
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

/// The XML's `min` and `max` of a Real: its range's finite ends (the XML states closed
/// bounds only; the open ends are checked on set).
pub(super) fn real_bounds(v: &Variable) -> (Option<f64>, Option<f64>) {
    v.range
        .map_or((None, None), |r| (finite(r.min), finite(r.max)))
}

/// One enumeration type of the table: its name and its items, numbered from 1.
pub(super) struct EnumerationDef {
    pub name: &'static str,
    pub items: Vec<(&'static str, i32, &'static str)>,
}

/// The enumeration types, one per enumeration variable, in the table's order (both
/// versions declare the same types).
pub(super) fn enumerations() -> Vec<EnumerationDef> {
    VARIABLES
        .iter()
        .filter_map(|v| match v.access {
            Access::Enumeration {
                type_name, items, ..
            } => Some(EnumerationDef {
                name: type_name,
                items: (1..)
                    .zip(items)
                    .map(|(value, (name, description))| (*name, value, *description))
                    .collect(),
            }),
            _ => None,
        })
        .collect()
}

/// `generationTool`, the same in both versions.
pub(super) fn generation_tool() -> String {
    format!("{MODEL_NAME} {MODEL_VERSION} (Rust)")
}

/// A model description as a complete XML document: declaration, two-space indent.
pub(super) fn xml_document(description: impl Serialize) -> String {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    description
        .serialize(ser)
        .expect("the model description serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

/// Each unit with its exponents of kg, m, s and rad (0: the attribute is left out).
const UNITS: &[(&str, [i32; 4])] = &[
    ("1", [0, 0, 0, 0]),
    ("rad", [0, 0, 0, 1]),
    ("kg", [1, 0, 0, 0]),
    ("m", [0, 1, 0, 0]),
    ("s", [0, 0, 1, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("N", [1, 1, -2, 0]),
    ("N/m", [1, 0, -2, 0]),
    ("N.s/m", [1, 0, -1, 0]),
    ("J", [1, 2, -2, 0]),
];

/// The unit definitions (the same in FMI 2.0 and 3.0); angles are shown in deg.
pub(super) fn units() -> UnitDefinitions {
    let exponent = |e: i32| (e != 0).then_some(e);
    let units = UNITS
        .iter()
        .map(|&(name, [kg, m, s, rad])| Unit {
            name,
            base: BaseUnit {
                kg: exponent(kg),
                m: exponent(m),
                s: exponent(s),
                rad: exponent(rad),
            },
            display: match name {
                "rad" => vec![DisplayUnit {
                    name: "deg",
                    factor: 180.0 / std::f64::consts::PI,
                }],
                _ => Vec::new(),
            },
        })
        .collect();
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

/// The FMI 2.0 capability flags (README lists them).
fn co_simulation() -> CoSimulation {
    CoSimulation {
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
    }
}

/// The `ScalarVariable` of one table row, its start value read from `defaults`.
fn scalar_variable(v: &Variable, defaults: &InstanceData) -> ScalarVariable {
    let with_start = v.has_start();
    let (min, max) = real_bounds(v);
    let ty = match v.access {
        Access::Real { get, .. } => TypeElement::Real {
            unit: v.unit,
            display_unit: v.display_unit,
            min,
            max,
            start: with_start.then(|| get(defaults)),
        },
        Access::Integer { get } => TypeElement::Integer {
            start: with_start.then(|| get(defaults)),
        },
        Access::Enumeration { type_name, get, .. } => TypeElement::Enumeration {
            declared_type: type_name,
            start: with_start.then(|| get(defaults)),
        },
        Access::Boolean { get, .. } => TypeElement::Boolean {
            start: with_start.then(|| get(defaults)),
        },
        Access::Str { get } => TypeElement::String {
            start: with_start.then(|| get(defaults).to_string_lossy().into_owned()),
        },
    };
    ScalarVariable {
        name: v.name,
        vr: v.vr,
        description: v.description,
        causality: v.causality_name(),
        variability: v.variability_name(),
        initial: v.initial_name(),
        ty,
    }
}

/// The 1-based indices of the variables `pick` selects.
fn unknowns(pick: fn(&Variable) -> bool) -> Unknowns {
    let indices = (1..).zip(VARIABLES).filter(|(_, v)| pick(v));
    Unknowns {
        unknowns: indices.map(|(index, _)| Unknown { index }).collect(),
    }
}

fn build() -> ModelDescription {
    let defaults = InstanceData::default();
    let types = enumerations()
        .into_iter()
        .map(|e| SimpleType {
            name: e.name,
            enumeration: Enumeration {
                items: e
                    .items
                    .into_iter()
                    .map(|(name, value, description)| Item {
                        name,
                        value,
                        description,
                    })
                    .collect(),
            },
        })
        .collect();
    let variables = VARIABLES
        .iter()
        .map(|v| scalar_variable(v, &defaults))
        .collect();
    ModelDescription {
        fmi_version: "2.0",
        model_name: MODEL_NAME,
        guid: guid(),
        description: DESCRIPTION,
        author: AUTHOR,
        version: MODEL_VERSION,
        generation_tool: generation_tool(),
        naming: "flat",
        event_indicators: 0,
        co_simulation: co_simulation(),
        units: units(),
        types: TypeDefinitions { types },
        log_categories: log_categories(),
        default_experiment: default_experiment(),
        variables: ModelVariables { variables },
        structure: ModelStructure {
            outputs: unknowns(Variable::is_output),
            initial_unknowns: unknowns(Variable::is_initial_unknown),
        },
    }
}

/// The complete `modelDescription.xml`.
pub fn model_description_xml() -> String {
    xml_document(build())
}
