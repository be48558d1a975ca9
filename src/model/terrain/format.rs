//! The terrain file's syntax (docs/TERRAIN.md): one text file in two sections,
//!
//! ```text
//! # comments run from '#' to the end of the line; blank lines are skipped
//! [materials]
//! name, k_n[N/m], k_t[N/m], R_en, normal_damping, zeta_t, tangential_damping, R_et_target, phi[deg], separation
//! rock, 1e7, 1e7, 0.5, restitution, 0.15, given, 0, 35, overlap
//! [profile]
//! x[m], z[m], material
//! 0, 40, rock
//! 25, 0,
//! ```
//!
//! Fields are separated by commas and trimmed; they cannot hold a comma or a '#'. Each
//! section's first line is its header, units in brackets. A profile row is a vertex and
//! the material of the segment starting there (empty on the last row). The materials
//! section needs a `name` column; its other columns are passed on as text with their
//! positions, for the caller to read and check (the FMU reads them as its parameters of
//! the same names). Columns are numbered from 1, lines from 1.

use std::fmt;

/// One field's text and where it stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    pub text: String,
    pub line: usize,
    pub column: usize,
}

/// The materials section as read: a header and rows of as many cells, names unique.
#[derive(Clone, Debug, PartialEq)]
pub struct RawMaterials {
    pub header: Vec<Cell>,
    pub rows: Vec<Vec<Cell>>,
    /// Position of the `name` column in the header.
    pub name_column: usize,
}

impl RawMaterials {
    pub fn name_of(&self, row: usize) -> &str {
        self.rows_name(&self.rows[row])
    }

    /// The name in a row of this table.
    pub fn rows_name<'a>(&self, row: &'a [Cell]) -> &'a str {
        &row[self.name_column].text
    }
}

/// A profile row: a vertex and the material named for the segment it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct RawVertex {
    pub point: [f64; 2],
    pub material: Option<Cell>,
    pub line: usize,
}

/// The whole file as read.
#[derive(Clone, Debug, PartialEq)]
pub struct RawTerrain {
    pub materials: RawMaterials,
    pub vertices: Vec<RawVertex>,
    /// The line of the profile's header (errors about the profile as a whole point there).
    pub profile_header_line: usize,
}

/// The profile section's header, in order.
pub const PROFILE_HEADER: [&str; 3] = ["x[m]", "z[m]", "material"];
/// The materials section's column naming each material.
pub const NAME_COLUMN: &str = "name";

#[derive(Clone, Copy, PartialEq, Eq)]
enum Section {
    Materials,
    Profile,
}

/// What has been read so far.
#[derive(Default)]
struct Reader {
    section: Option<Section>,
    seen: Vec<Section>,
    materials_header: Option<Vec<Cell>>,
    material_rows: Vec<Vec<Cell>>,
    profile_header_line: Option<usize>,
    vertices: Vec<RawVertex>,
}

/// Reads the file's text into raw records.
pub fn parse(text: &str) -> Result<RawTerrain, TerrainError> {
    let mut reader = Reader::default();
    // Spreadsheets often save CSV with a byte-order mark.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        if let Some(at) = content.find('\u{feff}') {
            let column = content[..at].matches(',').count() + 1;
            return Err(TerrainError::at_column(
                line,
                column,
                "",
                "a byte-order mark (U+FEFF, invisible) inside the file (files joined?); allowed: one at its start only",
            ));
        }
        if content.starts_with('[') {
            reader.start_section(content, line)?;
            continue;
        }
        let cells = split(content, line);
        match reader.section {
            None => {
                return Err(TerrainError::at_line(
                    line,
                    "expected a section first: [materials] or [profile]",
                ));
            }
            Some(Section::Materials) => reader.materials_line(cells),
            Some(Section::Profile) => reader.profile_line(cells),
        }
        .map_err(|e| with_decimal_comma_hint(e, content))?;
    }
    reader.finish()
}

fn split(content: &str, line: usize) -> Vec<Cell> {
    content
        .split(',')
        .enumerate()
        .map(|(i, text)| Cell {
            text: text.trim().to_string(),
            line,
            column: i + 1,
        })
        .collect()
}

impl Reader {
    fn start_section(&mut self, content: &str, line: usize) -> Result<(), TerrainError> {
        let section = match content {
            "[materials]" => Section::Materials,
            "[profile]" => Section::Profile,
            _ => {
                return Err(TerrainError::at_line(
                    line,
                    format!(
                        "unknown section '{content}'; allowed [materials], [profile] (lower case, no blanks inside the brackets)"
                    ),
                ));
            }
        };
        if self.seen.contains(&section) {
            return Err(TerrainError::at_line(
                line,
                format!("a second {content} section; allowed one"),
            ));
        }
        self.seen.push(section);
        self.section = Some(section);
        Ok(())
    }

    fn materials_line(&mut self, cells: Vec<Cell>) -> Result<(), TerrainError> {
        let Some(header) = &self.materials_header else {
            check_materials_header(&cells)?;
            self.materials_header = Some(cells);
            return Ok(());
        };
        check_row_width(&cells, header)?;
        if let Some(empty) = cells.iter().find(|c| c.text.is_empty()) {
            return Err(missing_value(empty, header));
        }
        let name_column = column_of(header, NAME_COLUMN);
        let name = &cells[name_column];
        let taken = self
            .material_rows
            .iter()
            .any(|r| r[name_column].text == name.text);
        if taken {
            return Err(TerrainError::at(
                name,
                NAME_COLUMN,
                format!(
                    "a second material named '{}'; allowed: unique names",
                    name.text
                ),
            ));
        }
        self.material_rows.push(cells);
        Ok(())
    }

    fn profile_line(&mut self, cells: Vec<Cell>) -> Result<(), TerrainError> {
        if self.profile_header_line.is_none() {
            check_profile_header(&cells)?;
            self.profile_header_line = Some(cells[0].line);
            return Ok(());
        }
        let line = cells[0].line;
        if cells.len() > PROFILE_HEADER.len() {
            return Err(extra_column(&cells, PROFILE_HEADER.len()));
        }
        let x = number(cells.first(), line, 1)?;
        let z = number(cells.get(1), line, 2)?;
        let material = cells.get(2).filter(|c| !c.text.is_empty()).cloned();
        self.vertices.push(RawVertex {
            point: [x, z],
            material,
            line,
        });
        Ok(())
    }

    fn finish(self) -> Result<RawTerrain, TerrainError> {
        let Some(header) = self.materials_header else {
            return Err(TerrainError::whole_file(
                "no [materials] section with a header line",
            ));
        };
        let Some(profile_header_line) = self.profile_header_line else {
            return Err(TerrainError::whole_file(
                "no [profile] section with a header line",
            ));
        };
        let name_column = column_of(&header, NAME_COLUMN);
        Ok(RawTerrain {
            materials: RawMaterials {
                header,
                rows: self.material_rows,
                name_column,
            },
            vertices: self.vertices,
            profile_header_line,
        })
    }
}

fn column_of(header: &[Cell], name: &str) -> usize {
    header
        .iter()
        .position(|c| c.text == name)
        .expect("the header was checked to hold it")
}

fn check_materials_header(cells: &[Cell]) -> Result<(), TerrainError> {
    for (i, cell) in cells.iter().enumerate() {
        if cell.text.is_empty() {
            return Err(TerrainError::at(
                cell,
                "",
                "an empty column name in the header",
            ));
        }
        if cells[..i].iter().any(|c| c.text == cell.text) {
            return Err(TerrainError::at(
                cell,
                &cell.text,
                "a second column of this name; allowed one",
            ));
        }
    }
    if !cells.iter().any(|c| c.text == NAME_COLUMN) {
        let after = cells.len() + 1;
        return Err(TerrainError::at_column(
            cells[0].line,
            after,
            NAME_COLUMN,
            format!(
                "missing column: the materials header needs a 'name' column{}",
                separator_hint(cells)
            ),
        ));
    }
    Ok(())
}

fn check_profile_header(cells: &[Cell]) -> Result<(), TerrainError> {
    let line = cells[0].line;
    for (i, expected) in PROFILE_HEADER.iter().enumerate() {
        match cells.get(i) {
            None => {
                return Err(TerrainError::at_column(
                    line,
                    i + 1,
                    expected,
                    format!(
                        "missing column; the profile header is {}",
                        PROFILE_HEADER.join(", ")
                    ),
                ));
            }
            Some(c) if c.text != *expected => {
                return Err(TerrainError::at(
                    c,
                    expected,
                    format!(
                        "'{}' found; the profile header is {}{}",
                        c.text,
                        PROFILE_HEADER.join(", "),
                        separator_hint(cells)
                    ),
                ));
            }
            Some(_) => {}
        }
    }
    match cells.get(PROFILE_HEADER.len()) {
        Some(_) => Err(extra_column(cells, PROFILE_HEADER.len())),
        None => Ok(()),
    }
}

fn check_row_width(cells: &[Cell], header: &[Cell]) -> Result<(), TerrainError> {
    if cells.len() > header.len() {
        return Err(extra_column(cells, header.len()));
    }
    if cells.len() < header.len() {
        let missing = &header[cells.len()];
        return Err(TerrainError::at_column(
            cells[0].line,
            missing.column,
            &missing.text,
            format!(
                "missing column; the header has {} columns{}",
                header.len(),
                separator_hint(cells)
            ),
        ));
    }
    Ok(())
}

fn missing_value(cell: &Cell, header: &[Cell]) -> TerrainError {
    TerrainError::at(cell, &header[cell.column - 1].text, "missing value")
}

/// The column `allowed + 1` of `cells`, beyond the header's.
fn extra_column(cells: &[Cell], allowed: usize) -> TerrainError {
    TerrainError::at(
        &cells[allowed],
        "",
        format!("{EXTRA_COLUMN}; allowed {allowed} columns, as in the header"),
    )
}

/// The number in profile column `column` (1 or 2) of `line`: missing, not a number, or
/// any f64 (NaN and infinities are refused by the profile's checks, with this position).
fn number(cell: Option<&Cell>, line: usize, column: usize) -> Result<f64, TerrainError> {
    let field = PROFILE_HEADER[column - 1];
    match cell {
        None => Err(TerrainError::at_column(
            line,
            column,
            field,
            "missing column",
        )),
        Some(c) if c.text.is_empty() => Err(TerrainError::at(c, field, "missing value")),
        Some(c) => c.text.parse::<f64>().map_err(|_| {
            let hint = separator_hint(std::slice::from_ref(c));
            TerrainError::at(c, field, format!("'{}' is not a number{hint}", c.text))
        }),
    }
}

/// A hint where a line's fields look separated by `;` or tabs (a spreadsheet's other
/// CSV): empty if none holds one.
pub fn separator_hint(cells: &[Cell]) -> &'static str {
    if cells.iter().any(|c| c.text.contains([';', '\t'])) {
        " (fields are separated by commas, not ';' or tabs)"
    } else {
        ""
    }
}

/// The start of an extra column's problem.
const EXTRA_COLUMN: &str = "an extra column";

/// `error` with a hint if it is a row too wide whose `content` looks written with decimal
/// commas: a digit, a comma and a digit with no blank between (`1,5`).
fn with_decimal_comma_hint(mut error: TerrainError, content: &str) -> TerrainError {
    let tight = content
        .as_bytes()
        .windows(3)
        .any(|w| w[0].is_ascii_digit() && w[1] == b',' && w[2].is_ascii_digit());
    if tight && error.problem.starts_with(EXTRA_COLUMN) {
        error
            .problem
            .push_str(" (a decimal comma? use '.' for decimals)");
    }
    error
}

/// What is wrong with a terrain file, and where: line and column from 1 (`None`: the
/// file as a whole, or the whole line), `field` the column's header name.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainError {
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub field: String,
    pub problem: String,
}

impl TerrainError {
    pub fn at(cell: &Cell, field: &str, problem: impl Into<String>) -> TerrainError {
        Self::at_column(cell.line, cell.column, field, problem)
    }

    pub fn at_column(
        line: usize,
        column: usize,
        field: &str,
        problem: impl Into<String>,
    ) -> TerrainError {
        TerrainError {
            line: Some(line),
            column: Some(column),
            field: field.to_string(),
            problem: problem.into(),
        }
    }

    pub fn at_line(line: usize, problem: impl Into<String>) -> TerrainError {
        TerrainError {
            line: Some(line),
            column: None,
            field: String::new(),
            problem: problem.into(),
        }
    }

    pub fn whole_file(problem: impl Into<String>) -> TerrainError {
        TerrainError {
            line: None,
            column: None,
            field: String::new(),
            problem: problem.into(),
        }
    }
}

impl fmt::Display for TerrainError {
    /// `line 4, column 3 (R_en): problem`, leaving out what is not known.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut place = Vec::new();
        if let Some(line) = self.line {
            place.push(format!("line {line}"));
        }
        if let Some(column) = self.column {
            place.push(format!("column {column}"));
        }
        let mut place = place.join(", ");
        if !self.field.is_empty() {
            place = format!("{place} ({})", self.field);
        }
        if place.is_empty() {
            write!(f, "{}", self.problem)
        } else {
            write!(f, "{place}: {}", self.problem)
        }
    }
}

impl std::error::Error for TerrainError {}
