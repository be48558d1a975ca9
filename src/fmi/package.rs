//! Packaging: the `.fmu` archive, its HTML documentation and the default experiment's
//! reference result, all generated from the variable table.

use super::data::InstanceData;
use super::description::{self, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, MODEL_NAME};
use super::variables::{Access, Causality, VARIABLES, Variable};
use std::io::Write;
use std::path::Path;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One row of the documentation's variable table.
fn variable_row(v: &Variable, defaults: &InstanceData) -> String {
    let start = if v.has_start() {
        match v.access {
            Access::Real { get, .. } => format!("{}", get(defaults)),
            Access::Integer { get } => get(defaults).to_string(),
            Access::Enumeration { get, items, .. } => {
                let code = get(defaults);
                format!("{code} ({})", items[(code - 1) as usize].0)
            }
            Access::Boolean { get, .. } => get(defaults).to_string(),
            Access::Str { get } => get(defaults).to_string_lossy().into_owned(),
        }
    } else {
        String::new()
    };
    let items = match v.access {
        Access::Enumeration { items, .. } => {
            let list: Vec<String> = items
                .iter()
                .enumerate()
                .map(|(i, (n, d))| format!("{} = {n}: {d}", i + 1))
                .collect();
            format!("<br>{}", escape(&list.join("; ")))
        }
        _ => String::new(),
    };
    format!(
        "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}{}</td></tr>\n",
        escape(v.name),
        v.vr,
        v.causality_name(),
        v.base_type().name(),
        escape(v.unit.unwrap_or("")),
        escape(&start),
        v.range.map(|r| r.text()).unwrap_or_default(),
        escape(v.description),
        items
    )
}

/// `documentation/index.html`: what the model is, its variables, its limits (most of it
/// one HTML template, kept whole so that it reads as the page does).
pub fn documentation_html() -> String {
    let defaults = InstanceData::default();
    let rows: String = VARIABLES
        .iter()
        .map(|v| variable_row(v, &defaults))
        .collect();
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_NAME}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:3px 6px;vertical-align:top}}</style>
</head><body>
<h1>{MODEL_NAME} {version}</h1>
<p>FMI 2.0 and FMI 3.0 co-simulation model (two FMUs from one variable table) of a point mass (a falling rock) hitting a rough plane. During contact the
plane is a normal and a tangential spring-dashpot (DEM contact); the tangential spring force is capped by
friction, <code>k_t |s| &lt;= tan(phi) k_n |x3|</code> (condition A: above the cap the spring slips and the
tangential dashpot is off). The normal damping follows from the restitution coefficient <code>R_en</code>
(eq. 1); the tangential damping is chosen by one of four rules, among them the paper's: choose
<code>zeta_t</code> so that the take-off does not point back toward the incident side (eqs. 19-22).
Source: T. Nishimura, "Determination of the tangential damping constant in point-mass rockfall trajectory
analysis".</p>
<p>Frame: <code>x1</code> along the plane (downhill for a positive slope <code>theta</code>), <code>x3</code>
along its outward normal; <code>x3 &lt; 0</code> is penetration. SI units; angles in rad (display unit deg).
The default is the paper's Fig. 6 case: 10 m/s at 30 deg from the normal, <code>zeta_n = 0.75</code>,
<code>zeta_t = 0.15</code>, <code>k_t = k_n = 1e6 N/m</code>, <code>m = 1 kg</code>, no sliding, no gravity.</p>
<h2>Integrators</h2>
<p><b>exact</b>: every phase (flight, stick, slip, and stick with the spring held at the cap) is linear with
constant forcing and is advanced in closed form; touch-down, stick/slip changes and separation are located
inside the step to machine precision, so the result does not depend on the communication step.
<b>central_difference</b>: the DEM scheme with step <code>dt_explicit</code> (default <code>t_c/50</code>),
contact and slip decided at step ends, to show its step-size error.</p>
<h2>Variables</h2>
<table><tr><th>name</th><th>vr</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}</table>
<h2>Limits</h2>
<ul>
<li>A point mass: no rotation, no rolling. For a rigid body the contact point's velocity differs from the centre's
and the paper's result does not carry over.</li>
<li>The plane is flat and fixed; the slope is constant.</li>
<li>The external force is held constant over each communication step (no input interpolation).</li>
<li>With separation = overlap the normal force is slightly tensile just before separation, as in the paper.</li>
<li>Calculated parameters (<code>zeta_t_used</code>, <code>eta_t</code>, <code>w</code>, <code>R_et_stick</code>,
<code>f_22</code>, <code>region</code>) are fixed at initialization; under rule rigid_body_per_impact (and
target_R_et with target_model = with_cap) the per-impact value is the output <code>zeta_t_impact</code>,
and <code>target_status</code> says whether the target was reached.</li>
<li>target_unreachable = nearest takes zeta_t in [0.01, 0.99]; with_cap samples zeta_t in [0, 0.99].</li>
<li>No directional derivatives, no input or output derivatives, no asynchronous stepping.</li>
</ul>
</body></html>
"#,
        version = description::MODEL_VERSION
    )
}

/// The default experiment's result (every Real output and the state), as CSV.
pub fn reference_csv() -> String {
    let mut data = InstanceData::default();
    let columns: Vec<_> = VARIABLES
        .iter()
        .filter(|v| {
            v.causality == Causality::Output
                && matches!(
                    v.access,
                    Access::Real { .. } | Access::Integer { .. } | Access::Boolean { .. }
                )
        })
        .collect();
    let mut out = String::from("time");
    for v in &columns {
        out.push(',');
        out.push_str(v.name);
    }
    out.push('\n');
    let steps = (DEFAULT_STOP_TIME / DEFAULT_STEP_SIZE).round() as usize;
    for k in 0..=steps {
        if k > 0 {
            data.model
                .advance(DEFAULT_STEP_SIZE, data.input_force, &mut |_| {})
                .expect("the default experiment steps");
        }
        out.push_str(&format!("{:?}", data.time()));
        for v in &columns {
            let value = match v.access {
                Access::Real { get, .. } => format!("{:?}", get(&data)),
                Access::Integer { get } => get(&data).to_string(),
                Access::Boolean { get, .. } => i32::from(get(&data)).to_string(),
                _ => unreachable!(),
            };
            out.push(',');
            out.push_str(&value);
        }
        out.push('\n');
    }
    out
}

/// The FMI version of an FMU to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

/// One platform of the FMUs, a row of `.ci/platforms` (the one list that drives the
/// all-platform build, the packaging and the platform tests).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Platform {
    /// The Rust target triple it is built for.
    pub rust_target: &'static str,
    /// The oldest glibc (Linux) or macOS (darwin) it loads on.
    pub floor: Option<&'static str>,
    /// Its folder under `binaries/` in the FMI 2.0 FMU, if it has one there.
    pub fmi2_folder: Option<&'static str>,
    /// Its folder under `binaries/` in the FMI 3.0 FMU.
    pub fmi3_folder: &'static str,
    /// The library's file name in that folder.
    pub file: &'static str,
    /// How the tests reach it: `native`, `qemu`, `wine` or `read` (not run here).
    pub runner: &'static str,
}

impl Platform {
    /// Its folder in the FMU of a version.
    pub fn folder(&self, version: Version) -> Option<&'static str> {
        match version {
            Version::Fmi2 => self.fmi2_folder,
            Version::Fmi3 => Some(self.fmi3_folder),
        }
    }
}

/// The platforms table, `.ci/platforms`, compiled in.
pub const PLATFORMS_TABLE: &str = include_str!("../../.ci/platforms");

/// The rows of `.ci/platforms`; a malformed row is a build defect, so it panics.
pub fn platforms() -> Vec<Platform> {
    let dash = |s: &'static str| (s != "-").then_some(s);
    PLATFORMS_TABLE
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|line| {
            let f: Vec<&'static str> = line.split_whitespace().collect();
            assert_eq!(
                f.len(),
                6,
                ".ci/platforms: six columns expected in {line:?}"
            );
            Platform {
                rust_target: f[0],
                floor: dash(f[1]),
                fmi2_folder: dash(f[2]),
                fmi3_folder: f[3],
                file: f[4],
                runner: f[5],
            }
        })
        .collect()
}

/// The binaries of an FMU of a version, `binaries/FOLDER/FILE` each once (FMI 2.0's
/// `darwin64` is one universal file for both darwin rows).
pub fn binary_paths(version: Version) -> Vec<String> {
    let mut paths: Vec<String> = Vec::new();
    for p in platforms() {
        if let Some(folder) = p.folder(version) {
            let path = format!("binaries/{folder}/{}", p.file);
            if !paths.contains(&path) {
                paths.push(path);
            }
        }
    }
    paths
}

/// Writes the FMI 2.0 `.fmu` with the given shared library as
/// `binaries/linux64/PointMassImpact.so`.
pub fn write_fmu(library: &Path, fmu: &Path) -> std::io::Result<()> {
    write_fmu_version(library, fmu, Version::Fmi2)
}

/// Writes the `.fmu` of a version with one binary, the host's: FMI 2.0's binary directory
/// is `linux64`, FMI 3.0's `x86_64-linux`; the documentation and the reference result are
/// the same.
pub fn write_fmu_version(library: &Path, fmu: &Path, version: Version) -> std::io::Result<()> {
    let binary_path = match version {
        Version::Fmi2 => "binaries/linux64/PointMassImpact.so",
        Version::Fmi3 => "binaries/x86_64-linux/PointMassImpact.so",
    };
    write_fmu_binaries(
        &[(binary_path.to_string(), library.to_path_buf())],
        fmu,
        version,
    )
}

/// Writes the `.fmu` of a version with the given binaries: (path in the archive, library).
pub fn write_fmu_binaries(
    binaries: &[(String, std::path::PathBuf)],
    fmu: &Path,
    version: Version,
) -> std::io::Result<()> {
    let xml = match version {
        Version::Fmi2 => description::model_description_xml(),
        Version::Fmi3 => super::description3::model_description_xml(),
    };
    let mut libraries = Vec::new();
    for (path, library) in binaries {
        libraries.push((path.as_str(), std::fs::read(library)?));
    }
    if let Some(dir) = fmu.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::fs::File::create(fmu)?;
    let mut zip = zip::ZipWriter::new(file);
    let deflated = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    // The binary is stored, not deflated: a master unzips the FMU at every instantiation
    // (fmpy's simulate_fmu does), and inflating 0.5 MB took 3.5 of its 5 ms; the text
    // files stay deflated.
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let mut entries: Vec<(&str, Vec<u8>)> = vec![("modelDescription.xml", xml.into_bytes())];
    entries.extend(libraries);
    entries.push((
        "documentation/index.html",
        documentation_html().into_bytes(),
    ));
    entries.push((
        "documentation/reference_result.csv",
        reference_csv().into_bytes(),
    ));
    for (name, bytes) in entries {
        let options = if name.starts_with("binaries/") {
            stored
        } else {
            deflated
        };
        zip.start_file(name, options)
            .map_err(std::io::Error::other)?;
        zip.write_all(&bytes)?;
    }
    zip.finish().map_err(std::io::Error::other)?;
    Ok(())
}
