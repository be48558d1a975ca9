//! Slope profiles (issue 23): a polyline ground in the global frame (`x` horizontal, `z`
//! up, gravity along `-z`), a material per segment, the exact first crossing of a flight
//! parabola with it, and the exact crossings of stations (vertical lines `x = x_s`).
//!
//! One algorithm per file: `format` (the file's syntax into raw records with their
//! positions), `profile` (the validated polyline and its segment frames), `material`
//! (a segment's contact values), `quadratic` (sign changes of a quadratic without
//! cancellation), `flight` (the parabola's first crossing of the profile), `station`
//! (the parabola's crossing of a vertical line and the height above ground there).
//!
//! The motion on a profile (docs/TERRAIN.md, "Motion on a profile"): `rockfall` (the
//! rock's state, construction and outputs, `Rockfall`), `rockfall_step` (its step: flight
//! and contact pieces and the transitions between them), `segment_frame` (a segment's
//! frame, the plane model's parameters on it, the kinds of vertices), `contact_watch`
//! (the event functions of a contact), `contact_scan` (their root finding on the exact
//! model), `flight_events` (a flight's events on the parabola), `rockfall_event`,
//! `rockfall_settings`, `rockfall_error`. `rockfall` names this module's `Terrain`, so
//! its items are not re-exported here (that would be a module circle,
//! tests/module_graph.rs): they are `terrain::rockfall::Rockfall` and so on.
//! Nothing here knows of FMI: the values of a material are read and range-checked by the
//! FMU (`crate::fmi::terrain_file`), which hands them back to `Terrain::assemble`.

pub mod contact_scan;
pub mod contact_watch;
pub mod flight;
pub mod flight_events;
pub mod format;
pub mod material;
pub mod profile;
pub mod quadratic;
pub mod rockfall;
pub mod rockfall_error;
pub mod rockfall_event;
pub mod rockfall_settings;
pub mod rockfall_step;
pub mod segment_frame;
pub mod station;

pub use flight::{Crossing, Parabola, first_crossing};
pub use format::{Cell, RawMaterials, RawTerrain, RawVertex, TerrainError};
pub use material::Material;
pub use profile::{Profile, ProfileError, Segment};
pub use station::{StationCrossing, station_crossing};

/// A profile with its materials: every segment's material index is valid.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    profile: Profile,
    materials: Vec<Material>,
}

impl Terrain {
    /// The terrain of `raw`, with `materials[i]` the material of `raw.materials.rows[i]`
    /// (its values read by the caller): checks the geometry, then the material names.
    /// A `materials` not of one material a row is refused (the caller's error, not the
    /// file's: a whole-file error).
    pub fn assemble(raw: &RawTerrain, materials: Vec<Material>) -> Result<Terrain, TerrainError> {
        let rows = raw.materials.rows.len();
        if materials.len() != rows {
            return Err(TerrainError::whole_file(format!(
                "{} materials given for {rows} rows of [materials]; allowed: one material a row",
                materials.len()
            )));
        }
        let points: Vec<[f64; 2]> = raw.vertices.iter().map(|v| v.point).collect();
        profile::check_vertices(&points).map_err(|e| locate(raw, e))?;
        let last = raw.vertices.len() - 1;
        if let Some(cell) = &raw.vertices[last].material {
            return Err(TerrainError::at(
                cell,
                format::PROFILE_HEADER[2],
                "the last vertex starts no segment; allowed: an empty material",
            ));
        }
        let indices = raw.vertices[..last]
            .iter()
            .map(|v| material_index(&raw.materials, v))
            .collect::<Result<Vec<usize>, TerrainError>>()?;
        let profile = Profile::new(points, &indices).map_err(|e| locate(raw, e))?;
        Ok(Terrain { profile, materials })
    }

    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The material of segment `segment`.
    pub fn material_of(&self, segment: usize) -> &Material {
        &self.materials[self.profile.segments()[segment].material]
    }
}

/// The index of the material named on `vertex`'s row.
fn material_index(materials: &RawMaterials, vertex: &RawVertex) -> Result<usize, TerrainError> {
    let field = format::PROFILE_HEADER[2];
    let Some(cell) = &vertex.material else {
        return Err(TerrainError::at_column(
            vertex.line,
            3,
            field,
            "missing column: every vertex but the last names the material of the segment it starts",
        ));
    };
    if materials.rows.is_empty() {
        // The header's line: there is no row to point at.
        let line = materials.header.first().map_or(cell.line, |c| c.line);
        return Err(TerrainError::at_line(
            line,
            format!(
                "no material is defined in [materials] (the profile names '{}'); allowed: one row a material after the header",
                cell.text
            ),
        ));
    }
    (0..materials.rows.len())
        .find(|&row| materials.name_of(row) == cell.text)
        .ok_or_else(|| {
            let names: Vec<&str> = (0..materials.rows.len())
                .map(|row| materials.name_of(row))
                .collect();
            TerrainError::at(
                cell,
                field,
                format!(
                    "unknown material '{}'; allowed: {}",
                    cell.text,
                    names.join(", ")
                ),
            )
        })
}

/// A profile error placed at its vertex's line and column.
fn locate(raw: &RawTerrain, error: ProfileError) -> TerrainError {
    let problem = error.to_string();
    let (vertex, column) = match error {
        // Where the next vertex would have stood: the last one's line, else the header's.
        ProfileError::TooFewVertices { .. } => {
            let line = raw
                .vertices
                .last()
                .map_or(raw.profile_header_line, |v| v.line);
            return TerrainError::at_column(line, 1, format::PROFILE_HEADER[0], problem);
        }
        ProfileError::NotFinite { vertex, axis }
        | ProfileError::SegmentNotFinite { vertex, axis } => {
            (vertex, if axis == profile::Axis::X { 1 } else { 2 })
        }
        ProfileError::XDecreasing { vertex } | ProfileError::ZeroLength { vertex } => (vertex, 1),
        ProfileError::FaceFoldsBack { vertex } => (vertex, 2),
        // One material a row is assemble's own doing: not the file's.
        ProfileError::MaterialCount { .. } => return TerrainError::whole_file(problem),
    };
    TerrainError::at_column(
        raw.vertices[vertex].line,
        column,
        format::PROFILE_HEADER[column - 1],
        problem,
    )
}
