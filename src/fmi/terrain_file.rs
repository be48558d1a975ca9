//! The FMU's reading of a terrain file (parameter `terrain`, docs/TERRAIN.md): resolves
//! the name (relative names and `file:` URIs against the FMU's resources folder), reads
//! the file, and reads each material's values as the FMU parameters of the same names:
//! unit from the variable table, range from its `Range`, enumerations by item name or
//! code, written with the table's own setters; then the model's own combination checks
//! (`Parameters::validate`) per material. Errors name the file, line, column and range.

use super::checks::{InitError, check_parameters};
use super::data::InstanceData;
use super::variables::{Access, Range, VARIABLES, Variable};
use crate::model::params::value_text;
use crate::model::terrain::format::{self, NAME_COLUMN};
use crate::model::terrain::{Cell, Material, RawMaterials, Terrain, TerrainError};
use std::fmt;
use std::path::{Path, PathBuf};

/// The FMU parameters a material sets (each a column of the materials section).
pub const MATERIAL_PARAMETERS: [&str; 9] = [
    "k_n",
    "k_t",
    "R_en",
    "normal_damping",
    "zeta_t",
    "tangential_damping",
    "R_et_target",
    "phi",
    "separation",
];

/// A terrain file that cannot be used: the name as given and what is wrong where.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainFileError {
    pub file: String,
    pub detail: TerrainError,
}

impl fmt::Display for TerrainFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.detail.line.is_none() {
            write!(f, "terrain file '{}': {}", self.file, self.detail)
        } else {
            write!(f, "terrain file '{}', {}", self.file, self.detail)
        }
    }
}

impl std::error::Error for TerrainFileError {}

/// The path a terrain name stands for: a `file:` URI's path (percent-escapes decoded),
/// an absolute path as it is, or a relative name inside `resources`.
pub fn resolve(name: &str, resources: &Path) -> Result<PathBuf, TerrainError> {
    let path = match name.strip_prefix("file:") {
        Some(rest) => {
            // file:///p and file://localhost/p name /p; file:/p too.
            let rest = match rest.strip_prefix("//") {
                Some(authority_and_path) => {
                    let slash = authority_and_path
                        .find('/')
                        .unwrap_or(authority_and_path.len());
                    let host = &authority_and_path[..slash];
                    if !(host.is_empty() || host == "localhost") {
                        return Err(TerrainError::whole_file(format!(
                            "file URI host '{host}' is not this machine; allowed: file:///path or file://localhost/path"
                        )));
                    }
                    &authority_and_path[slash..]
                }
                None => rest,
            };
            PathBuf::from(percent_decoded(rest)?)
        }
        None => PathBuf::from(name),
    };
    if path.as_os_str().is_empty() {
        return Err(TerrainError::whole_file("no file named"));
    }
    Ok(if path.is_absolute() {
        path
    } else {
        resources.join(path)
    })
}

fn percent_decoded(text: &str) -> Result<String, TerrainError> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            let Some(byte) = hex else {
                return Err(TerrainError::whole_file(format!(
                    "'{text}' has a '%' not followed by two hexadecimal digits"
                )));
            };
            out.push(byte);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out)
        .map_err(|_| TerrainError::whole_file(format!("'{text}' decodes to invalid UTF-8")))
}

/// The terrain of the file `name` (resolved against `resources`).
pub fn load(name: &str, resources: &Path) -> Result<Terrain, TerrainFileError> {
    let fail = |detail| TerrainFileError {
        file: name.to_string(),
        detail,
    };
    let path = resolve(name, resources).map_err(fail)?;
    let text = std::fs::read_to_string(&path).map_err(|e| {
        fail(TerrainError::whole_file(format!(
            "cannot be read ({}): {e}",
            path.display()
        )))
    })?;
    from_text(name, &text)
}

/// The terrain of a file's text, `file` being its name for messages.
pub fn from_text(file: &str, text: &str) -> Result<Terrain, TerrainFileError> {
    let read = || -> Result<Terrain, TerrainError> {
        let raw = format::parse(text)?;
        let columns = material_columns(&raw.materials)?;
        let materials = raw
            .materials
            .rows
            .iter()
            .map(|row| read_material(&raw.materials, &columns, row))
            .collect::<Result<Vec<_>, _>>()?;
        Terrain::assemble(&raw, materials)
    };
    read().map_err(|detail| TerrainFileError {
        file: file.to_string(),
        detail,
    })
}

/// How a header column's numbers are turned into the variable's unit.
#[derive(Clone, Copy, PartialEq)]
enum Scale {
    AsIs,
    /// The column is in degrees, the variable in rad (its display unit).
    Degrees,
}

/// A materials column: the FMU variable it sets and its scale (`None`: the name column).
type Column = Option<(&'static Variable, Scale)>;

/// Each header column's variable; every material parameter must have one.
fn material_columns(materials: &RawMaterials) -> Result<Vec<Column>, TerrainError> {
    let header = &materials.header;
    let columns = header
        .iter()
        .map(|cell| {
            if cell.text == format::NAME_COLUMN {
                Ok(None)
            } else {
                header_column(cell).map(Some)
            }
        })
        .collect::<Result<Vec<Column>, _>>()?;
    for name in MATERIAL_PARAMETERS {
        if !columns.iter().flatten().any(|(v, _)| v.name == name) {
            let variable = variable(name);
            return Err(TerrainError::at_column(
                header[0].line,
                header.len() + 1,
                name,
                format!("missing column '{}'", header_name(variable)),
            ));
        }
    }
    Ok(columns)
}

fn variable(name: &str) -> &'static Variable {
    VARIABLES
        .iter()
        .find(|v| v.name == name)
        .expect("every material parameter is in the variable table")
}

/// The header text a variable's column is written with: its name and unit.
fn header_name(variable: &Variable) -> String {
    match variable.unit {
        Some(unit) if unit != "1" => format!("{}[{unit}]", variable.name),
        _ => variable.name.to_string(),
    }
}

/// The variable of a header cell `name` or `name[unit]`, its unit checked.
fn header_column(cell: &Cell) -> Result<(&'static Variable, Scale), TerrainError> {
    let (name, unit) = match cell.text.split_once('[') {
        Some((name, rest)) => (name.trim(), rest.strip_suffix(']').map(str::trim)),
        None => (cell.text.as_str(), Some("")),
    };
    if !MATERIAL_PARAMETERS.contains(&name) {
        let allowed: Vec<String> = MATERIAL_PARAMETERS
            .iter()
            .map(|n| header_name(variable(n)))
            .collect();
        return Err(TerrainError::at(
            cell,
            &cell.text,
            format!("unknown column; allowed name, {}", allowed.join(", ")),
        ));
    }
    let variable = variable(name);
    let scale = match (unit, variable.unit) {
        (Some(""), None | Some("1")) => Scale::AsIs,
        (Some(u), Some(v)) if u == v => Scale::AsIs,
        (Some("deg"), Some("rad")) if variable.display_unit == Some("deg") => Scale::Degrees,
        _ => {
            let allowed = match variable.unit {
                Some("rad") => format!("{name}[rad] or {name}[deg]"),
                _ => header_name(variable),
            };
            return Err(TerrainError::at(
                cell,
                name,
                format!("'{}': wrong unit; allowed {allowed}", cell.text),
            ));
        }
    };
    Ok((variable, scale))
}

/// One material row read into the FMU's parameters, then into a `Material`.
fn read_material(
    materials: &RawMaterials,
    columns: &[Column],
    row: &[Cell],
) -> Result<Material, TerrainError> {
    let mut data = InstanceData::default();
    for (cell, column) in row.iter().zip(columns) {
        if let Some((variable, scale)) = column {
            set_value(&mut data, variable, *scale, cell)?;
        }
    }
    // The ranges hold one by one; the model's checks of their combinations
    // (k_t/k_n, R_en under the force-zero end, k/m) name the column of the value refused.
    // The same check as at initialization, so a material is refused in the FMU's words.
    if let Err(refusal) = check_parameters(&data) {
        return Err(material_refusal(refusal, materials, columns, row));
    }
    Ok(Material::from_parameters(
        materials.rows_name(row),
        &data.params,
    ))
}

/// The check of a material's values refused them: the refusal at the column of the value
/// it names (`k_t` for the ratio), values written as the FMU writes them (`value_text`).
fn material_refusal(
    refusal: InitError,
    materials: &RawMaterials,
    columns: &[Column],
    row: &[Cell],
) -> TerrainError {
    let cell_of = |variable: &str| {
        columns
            .iter()
            .position(|c| c.is_some_and(|(v, _)| v.name == variable))
            .map_or(&row[materials.name_column], |i| &row[i])
    };
    match refusal {
        // Both values and the ratio, in the FMU's words: `parameters k_t = ... and k_n =
        // ...: k_t/k_n = ... is out of range: allowed [1e-9, 1e9]`.
        // A k/m outside the normal numbers is checked with the FMU's default mass.
        InitError::Ratio {
            numerator, normal, ..
        } => {
            let note = if normal {
                " (m = 1 kg is the FMU's default, with which a terrain file is checked)"
            } else {
                ""
            };
            let problem = format!("{refusal}{note}");
            TerrainError::at(cell_of(numerator), numerator, problem)
        }
        InitError::Parameter {
            variable,
            value,
            range,
        } => {
            let at = cell_of(variable);
            let problem = if value.is_finite() {
                "is out of range"
            } else {
                "is not finite"
            };
            let value = value_text(value);
            TerrainError::at(at, variable, format!("{value} {problem}; allowed {range}"))
        }
        // No other refusal comes of the parameters alone; named at the material's name.
        InitError::Model(e) => {
            TerrainError::at(&row[materials.name_column], NAME_COLUMN, e.to_string())
        }
    }
}

/// Reads `cell` as `variable`'s value, checks its range, and writes it into `data`.
fn set_value(
    data: &mut InstanceData,
    variable: &Variable,
    scale: Scale,
    cell: &Cell,
) -> Result<(), TerrainError> {
    let range = variable.range.expect("parameters have a range");
    match variable.access {
        Access::Real { set: Some(set), .. } => {
            let number = cell.text.parse::<f64>().map_err(|_| {
                let hint = format::separator_hint(std::slice::from_ref(cell));
                TerrainError::at(
                    cell,
                    variable.name,
                    format!("'{}' is not a number{hint}", cell.text),
                )
            })?;
            let value = match scale {
                Scale::AsIs => number,
                Scale::Degrees => number.to_radians(),
            };
            if !(value.is_finite() && range.contains(value)) {
                return Err(out_of_range(cell, number, variable, scale, range));
            }
            set(data, value);
        }
        Access::Enumeration {
            items,
            set: Some(set),
            ..
        } => {
            let code = match items.iter().position(|(item, _)| *item == cell.text) {
                Some(index) => index as i32 + 1,
                None => cell
                    .text
                    .parse::<i32>()
                    .ok()
                    .filter(|&c| range.contains(f64::from(c)))
                    .ok_or_else(|| unknown_item(cell, variable, items))?,
            };
            set(data, code);
        }
        _ => unreachable!("material parameters are settable Reals and Enumerations"),
    }
    Ok(())
}

/// `number` (as written, in the column's unit) outside `range`, or not finite, in the
/// FMU's words (`fmi2SetReal`'s: `is not finite`, `is out of range`).
fn out_of_range(
    cell: &Cell,
    number: f64,
    variable: &Variable,
    scale: Scale,
    range: Range,
) -> TerrainError {
    let (range, unit) = match scale {
        Scale::AsIs => (range, variable.unit.unwrap_or("1")),
        Scale::Degrees => (
            Range {
                min: range.min.to_degrees(),
                max: range.max.to_degrees(),
                ..range
            },
            "deg",
        ),
    };
    let unit = if unit == "1" {
        String::new()
    } else {
        format!(" {unit}")
    };
    let problem = if number.is_finite() {
        "is out of range"
    } else {
        "is not finite"
    };
    TerrainError::at(
        cell,
        variable.name,
        format!(
            "{} {problem}; allowed {}{unit}",
            value_text(number),
            range.text()
        ),
    )
}

fn unknown_item(cell: &Cell, variable: &Variable, items: &[(&str, &str)]) -> TerrainError {
    let names: Vec<&str> = items.iter().map(|(name, _)| *name).collect();
    TerrainError::at(
        cell,
        variable.name,
        format!(
            "'{}' is not an item; allowed {} (or their codes 1 to {})",
            cell.text,
            names.join(", "),
            items.len()
        ),
    )
}
