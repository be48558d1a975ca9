//! Slope profiles (issue 23, first layer): the terrain file's errors, the example
//! profiles, the exact first crossing of a flight parabola with a profile (against a
//! sampling-and-bisection oracle), station crossings, vertical faces.

use approx::assert_relative_eq;
use point_mass_impact::fmi::terrain_file::{self, TerrainFileError};
use point_mass_impact::model::terrain::profile::Axis;
use point_mass_impact::model::terrain::{
    Parabola, Profile, ProfileError, Terrain, first_crossing, format, station_crossing,
};
use point_mass_impact::model::{ContactModel, NormalDamping, Parameters, Separation};
use std::path::{Path, PathBuf};

const MATERIALS_HEADER: &str = "name, k_n[N/m], k_t[N/m], R_en, normal_damping, zeta_t, tangential_damping, R_et_target, phi[deg], separation";
const ROCK: &str = "rock, 1e7, 1e6, 0.4, restitution, 0.15, given, 0, 35, overlap";
const SOIL: &str = "soil, 1e6, 1e6, 0.2, eq1, 0.15, rigid_body_per_impact, 0, 30, force";

/// A file with the two materials above (lines 1-4) and `profile` after `[profile]` and
/// its header (lines 5-6): the profile's first row is line 7.
fn file_with_profile(profile: &str) -> String {
    format!(
        "[materials]\n{MATERIALS_HEADER}\n{ROCK}\n{SOIL}\n[profile]\nx[m], z[m], material\n{profile}"
    )
}

/// A file with `material` as line 3 and a valid two-vertex profile on it.
fn file_with_material(header: &str, material: &str) -> String {
    format!(
        "[materials]\n{header}\n{material}\n[profile]\nx[m], z[m], material\n0, 1, rock\n1, 0,\n"
    )
}

fn error_of(text: &str) -> TerrainFileError {
    terrain_file::from_text("bad.csv", text).expect_err("the file is refused")
}

/// Asserts the message starts with the file, line and column, and holds `words`.
fn assert_error_at(text: &str, line: usize, column: usize, words: &[&str]) {
    let message = error_of(text).to_string();
    let place = format!("terrain file 'bad.csv', line {line}, column {column}");
    assert!(
        message.starts_with(&place),
        "{message:?} should start with {place:?}"
    );
    for w in words {
        assert!(message.contains(w), "{message:?} should say {w:?}");
    }
}

#[test]
fn a_valid_file_reads_into_its_profile_and_materials() {
    let terrain = terrain_file::from_text(
        "ok.csv",
        &file_with_profile("0, 5, rock\n10, 0, soil\n10, -3, soil # a cliff\n20, -3,\n"),
    )
    .expect("valid");
    let profile = terrain.profile();
    assert_eq!(profile.vertices().len(), 4);
    assert_eq!(terrain.material_of(0).name, "rock");
    assert_eq!(terrain.material_of(2).name, "soil");
    let rock = terrain.material_of(0);
    assert_eq!(rock.law.normal_stiffness, 1e7);
    assert_eq!(rock.law.tangential_stiffness, 1e6);
    assert_relative_eq!(rock.law.friction_angle, 35f64.to_radians());
    let soil = terrain.material_of(1);
    assert_eq!(soil.law.normal_damping, NormalDamping::Eq1);
    assert_eq!(soil.law.separation, Separation::Force);
    assert!(profile.segments()[1].is_vertical());
    assert_eq!(profile.segments()[1].normal, [1.0, 0.0]);
}

#[test]
fn too_few_vertices_name_the_line_and_the_minimum() {
    assert_error_at(
        &file_with_profile("0, 5,\n"),
        7,
        1,
        &["(x[m])", "the profile has 1 vertex;", "at least 2"],
    );
    assert_error_at(&file_with_profile(""), 6, 1, &["0 vertices", "at least 2"]);
}

#[test]
fn a_nan_or_infinite_coordinate_is_refused_where_it_stands() {
    assert_error_at(
        &file_with_profile("0, 5, rock\n5, NaN, rock\n9, 0,\n"),
        8,
        2,
        &["(z[m])", "not a finite number", "(-inf, inf)"],
    );
    assert_error_at(
        &file_with_profile("inf, 5, rock\n9, 0,\n"),
        7,
        1,
        &["(x[m])", "not a finite"],
    );
    assert_error_at(
        &file_with_profile("0, 5, rock\n9, five,\n"),
        8,
        2,
        &["'five' is not a number"],
    );
}

#[test]
fn a_segment_whose_length_overflows_is_refused_where_it_stands() {
    // Each coordinate finite, their difference not: no length, no frame (NaN tangent),
    // and a path would fall through it.
    assert_error_at(
        &file_with_profile("-1e308, 1e308, rock\n1e308, -1e308,\n"),
        8,
        1,
        &[
            "(x[m])",
            "no finite length",
            "allowed: coordinates whose differences are finite, e.g. |x|, |z| below 1e150",
        ],
    );
    assert_error_at(
        &file_with_profile("0, 5, rock\n1, 1e308, soil\n2, -1e308,\n"),
        9,
        2,
        &["(z[m])", "no finite length"],
    );
    assert_eq!(
        Profile::new(vec![[-1e308, 1e308], [1e308, -1e308]], &[0]),
        Err(ProfileError::SegmentNotFinite {
            vertex: 1,
            axis: Axis::X
        })
    );
    // Large coordinates with finite differences are a profile, their frames finite.
    let far = Profile::new(vec![[-1e150, 1e150], [1e150, -1e150]], &[0]).unwrap();
    let s = far.segments()[0];
    assert!(s.length.is_finite() && s.tangent.iter().all(|t| t.is_finite()));
}

#[test]
fn decreasing_x_is_an_overhang() {
    assert_error_at(
        &file_with_profile("0, 5, rock\n5, 3, rock\n4, 0,\n"),
        9,
        1,
        &["(x[m])", "x decreases", "allowed: x >="],
    );
}

#[test]
fn a_zero_length_segment_is_refused() {
    assert_error_at(
        &file_with_profile("0, 5, rock\n5, 3, rock\n5, 3, soil\n9, 0,\n"),
        9,
        1,
        &["zero-length"],
    );
}

#[test]
fn an_unknown_material_names_the_known_ones() {
    assert_error_at(
        &file_with_profile("0, 5, granite\n9, 0,\n"),
        7,
        3,
        &[
            "(material)",
            "unknown material 'granite'",
            "allowed: rock, soil",
        ],
    );
}

#[test]
fn a_materials_section_without_rows_is_named() {
    let text = format!(
        "[materials]\n{MATERIALS_HEADER}\n[profile]\nx[m], z[m], material\n0, 1, rock\n1, 0,\n"
    );
    let message = error_of(&text).to_string();
    assert!(
        message
            .starts_with("terrain file 'bad.csv', line 2: no material is defined in [materials]"),
        "{message:?}"
    );
    assert!(!message.contains("allowed: ,") && !message.ends_with("allowed: "));
}

#[test]
fn the_public_constructors_refuse_instead_of_panicking() {
    assert_eq!(
        Profile::new(vec![[0.0, 1.0], [1.0, 0.0]], &[]),
        Err(ProfileError::MaterialCount {
            materials: 0,
            segments: 1
        })
    );
    assert!(Profile::new(vec![[0.0, 1.0], [1.0, 0.0]], &[0, 0]).is_err());
    assert!(Profile::new(vec![], &[]).is_err());
    let raw = format::parse(&file_with_profile("0, 5, rock\n10, 0,\n")).unwrap();
    let error = Terrain::assemble(&raw, vec![]).unwrap_err();
    assert_eq!(error.line, None);
    assert!(
        error
            .to_string()
            .starts_with("0 materials given for 2 rows of [materials]"),
        "{error}"
    );
}

#[test]
fn missing_columns_are_named() {
    // A profile row without z.
    assert_error_at(
        &file_with_profile("0, 5, rock\n9\n"),
        8,
        2,
        &["(z[m])", "missing column"],
    );
    // A segment without its material.
    assert_error_at(
        &file_with_profile("0, 5, rock\n5, 3\n9, 0,\n"),
        8,
        3,
        &["(material)", "missing column"],
    );
    // A material row one value short: the separation column, the tenth.
    let short = "rock, 1e7, 1e6, 0.4, restitution, 0.15, given, 0, 35";
    assert_error_at(
        &file_with_material(MATERIALS_HEADER, short),
        3,
        10,
        &["(separation)", "missing column"],
    );
    // A header without R_en: the place after its last column.
    let header = "name, k_n[N/m], k_t[N/m], normal_damping, zeta_t, tangential_damping, R_et_target, phi[deg], separation";
    let row = "rock, 1e7, 1e6, restitution, 0.15, given, 0, 35, overlap";
    assert_error_at(
        &file_with_material(header, row),
        2,
        10,
        &["(R_en)", "missing column 'R_en'"],
    );
    // The profile header itself.
    let text = format!(
        "[materials]\n{MATERIALS_HEADER}\n{ROCK}\n[profile]\nx[m], z[m]\n0, 1, rock\n1, 0,\n"
    );
    assert_error_at(&text, 5, 3, &["(material)", "missing column"]);
    // An empty value.
    let empty = "rock, 1e7, , 0.4, restitution, 0.15, given, 0, 35, overlap";
    assert_error_at(
        &file_with_material(MATERIALS_HEADER, empty),
        3,
        3,
        &["(k_t[N/m])", "missing value"],
    );
}

#[test]
fn a_missing_or_unreadable_file_is_named() {
    let dir = scratch_dir("unreadable");
    let message = terrain_file::load("nowhere.csv", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("terrain file 'nowhere.csv': cannot be read ("),
        "{message}"
    );
    assert!(
        message.contains(&dir.join("nowhere.csv").display().to_string()),
        "{message}"
    );
    std::fs::write(dir.join("latin1.csv"), b"[materials]\nname\xe9\n").unwrap();
    let message = terrain_file::load("latin1.csv", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("terrain file 'latin1.csv': cannot be read"),
        "{message}"
    );
    std::fs::create_dir_all(dir.join("a_folder")).unwrap();
    let message = terrain_file::load("a_folder", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("terrain file 'a_folder': cannot be read"),
        "{message}"
    );
}

#[test]
fn material_values_out_of_range_name_the_variable_tables_range() {
    let cases = [
        (
            "rock, 1e7, 1e6, 1.5, restitution, 0.15, given, 0, 35, overlap",
            4,
            "(R_en): 1.5 is out of range; allowed (0, 1]",
        ),
        (
            "rock, -1, 1e6, 0.4, restitution, 0.15, given, 0, 35, overlap",
            2,
            "(k_n): -1 is out of range; allowed (0, inf) N/m",
        ),
        (
            "rock, 1e7, 1e6, 0.4, restitution, 1, given, 0, 35, overlap",
            6,
            "(zeta_t): 1 is out of range; allowed [0, 1)",
        ),
        (
            "rock, 1e7, 1e6, 0.4, restitution, 0.15, given, -2, 35, overlap",
            8,
            "(R_et_target): -2 is out of range; allowed [-1, 1]",
        ),
        (
            "rock, 1e7, 1e6, 0.4, restitution, 0.15, given, 0, 95, overlap",
            9,
            "(phi): 95 is out of range; allowed [0, 90] deg",
        ),
        (
            "rock, 1e7, NaN, 0.4, restitution, 0.15, given, 0, 35, overlap",
            3,
            "(k_t): NaN is not finite; allowed (0, inf) N/m",
        ),
        (
            "rock, 1e7, 1e6, 0.4, restitution, 0.15, sometimes, 0, 35, overlap",
            7,
            "'sometimes' is not an item; allowed given, equal_to_normal, target_R_et, rigid_body_per_impact",
        ),
        (
            "rock, 1e7, 1e6, 0.4, restitution, 0.15, given, 0, 35, 3",
            10,
            "(separation): '3' is not an item; allowed overlap, force (or their codes 1 to 2)",
        ),
        // Each value in range, the combination not: the model's own check, named at R_en.
        (
            "rock, 1e7, 1e6, 0.1, restitution, 0.15, given, 0, 35, force",
            4,
            "(R_en): 0.1 is out of range; allowed (0.135335, 1] with separation = force",
        ),
        (
            "rock, 1e7, 1e-3, 0.4, restitution, 0.15, given, 0, 35, overlap",
            3,
            "(k_t): parameters k_t = 0.001 N/m and k_n = 10000000 N/m: k_t/k_n = 1e-10 is out of range: allowed [1e-9, 1e9]",
        ),
    ];
    for (row, column, words) in cases {
        assert_error_at(
            &file_with_material(MATERIALS_HEADER, row),
            3,
            column,
            &[words],
        );
    }
    // Codes are read as the FMU reads them, and 90 deg is the range's closed end.
    let coded = "rock, 1e7, 1e6, 0.4, 2, 0.15, 4, 0, 90, 2";
    let terrain = terrain_file::from_text("ok.csv", &file_with_material(MATERIALS_HEADER, coded))
        .expect("valid");
    assert_eq!(
        terrain.material_of(0).law.normal_damping,
        NormalDamping::Eq1
    );
    assert_eq!(
        terrain.material_of(0).law.friction_angle,
        std::f64::consts::FRAC_PI_2
    );
}

#[test]
fn extreme_values_are_written_as_the_fmu_writes_them() {
    let row = |k_n: &str, k_t: &str| {
        file_with_material(
            MATERIALS_HEADER,
            &format!("rock, {k_n}, {k_t}, 0.4, restitution, 0.15, given, 0, 35, overlap"),
        )
    };
    // The ratio at the k_t column, both values and the ratio, no 300 digits.
    let tiny = row("1e7", "1e-300");
    assert_error_at(
        &tiny,
        3,
        3,
        &[
            "(k_t): parameters k_t = 1e-300 N/m and k_n = 10000000 N/m: k_t/k_n = 1",
            "e-307 is out of range: allowed [1e-9, 1e9]",
        ],
    );
    assert!(error_of(&tiny).to_string().len() < 200);
    // A quotient beyond the floating-point range still gets its value.
    assert_error_at(
        &row("1e-300", "1e300"),
        3,
        3,
        &["k_t/k_n = 1.000e600 is out of range"],
    );
    // Each in (0, inf), k/m not a normal number: said so, not "out of range".
    let subnormal = row("1e-310", "1e-310");
    assert_error_at(
        &subnormal,
        3,
        2,
        &[
            "(k_n): parameters k_n = 1e-310 N/m and m = 1 kg: k_n/m = 1.000e-310 is outside the normal floating-point numbers",
            "(m = 1 kg is the FMU's default, with which a terrain file is checked)",
            "about 1e-300 < k/m < 1e300",
        ],
    );
    assert!(!error_of(&subnormal).to_string().contains("out of range"));
    assert_error_at(
        &row("-1e300", "1e6"),
        3,
        2,
        &["(k_n): -1e300 is out of range; allowed (0, inf) N/m"],
    );
    assert_error_at(
        &row("1e7", "-inf"),
        3,
        3,
        &["(k_t): -inf is not finite; allowed (0, inf) N/m"],
    );
}

#[test]
fn header_units_are_the_variable_tables() {
    let header = MATERIALS_HEADER.replace("k_n[N/m]", "k_n[kN/m]");
    assert_error_at(
        &file_with_material(&header, ROCK),
        2,
        2,
        &["(k_n)", "wrong unit; allowed k_n[N/m]"],
    );
    let header = MATERIALS_HEADER.replace("phi[deg]", "phi");
    assert_error_at(
        &file_with_material(&header, ROCK),
        2,
        9,
        &["(phi)", "allowed phi[rad] or phi[deg]"],
    );
    let header = MATERIALS_HEADER.replace("R_en", "R_n");
    assert_error_at(
        &file_with_material(&header, ROCK),
        2,
        4,
        &["(R_n)", "unknown column"],
    );
    let radians = MATERIALS_HEADER.replace("phi[deg]", "phi[rad]");
    let row = ROCK.replace(", 35,", ", 0.5,");
    let terrain =
        terrain_file::from_text("ok.csv", &file_with_material(&radians, &row)).expect("valid");
    assert_eq!(terrain.material_of(0).law.friction_angle, 0.5);
}

#[test]
fn the_files_structure_is_checked() {
    assert_error_at(
        &file_with_profile("0, 5, rock\n9, 0, soil\n"),
        8,
        3,
        &["last vertex starts no segment"],
    );
    assert_error_at(
        &file_with_profile("0, 5, rock, 7\n9, 0,\n"),
        7,
        4,
        &["an extra column"],
    );
    let twice = format!("{}\n[materials]\n", file_with_profile("0, 5, rock\n9, 0,"));
    assert!(
        error_of(&twice)
            .to_string()
            .starts_with("terrain file 'bad.csv', line 9: a second [materials]")
    );
    assert!(
        error_of("0, 1, rock\n")
            .to_string()
            .starts_with("terrain file 'bad.csv', line 1: expected a section")
    );
    let no_profile = format!("[materials]\n{MATERIALS_HEADER}\n{ROCK}\n");
    assert_eq!(
        error_of(&no_profile).to_string(),
        "terrain file 'bad.csv': no [profile] section with a header line"
    );
    let duplicate = format!(
        "[materials]\n{MATERIALS_HEADER}\n{ROCK}\n{ROCK}\n[profile]\nx[m], z[m], material\n0, 1, rock\n1, 0,\n"
    );
    assert_error_at(&duplicate, 4, 1, &["a second material named 'rock'"]);
}

#[test]
fn a_vertical_face_folding_back_is_refused() {
    assert_error_at(
        &file_with_profile("0, 5, rock\n5, 5, rock\n5, 0, soil\n5, 3, soil\n9, 3,\n"),
        10,
        2,
        &["(z[m])", "turns back on itself"],
    );
    // Running one way along a face, split into two materials, is a profile.
    let text = file_with_profile("0, 5, rock\n5, 5, rock\n5, 3, soil\n5, 0, soil\n9, 0,\n");
    assert!(terrain_file::from_text("ok.csv", &text).is_ok());
}

fn resources_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/resources")
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("terrain_{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_example_profiles_load_and_their_materials_make_models() {
    for name in ["profiles/default.csv", "profiles/plane.csv"] {
        let terrain = terrain_file::load(name, &resources_dir()).unwrap_or_else(|e| panic!("{e}"));
        for material in terrain.materials() {
            let params = material.applied_to(&Parameters {
                mass: 10.0,
                gravity: 9.81,
                ..Parameters::default()
            });
            ContactModel::new(params, [0.0, 0.0], [5.0, -5.0])
                .unwrap_or_else(|e| panic!("{name}, {}: {e}", material.name));
        }
    }
    let default = terrain_file::load("profiles/default.csv", &resources_dir()).unwrap();
    let names: Vec<&str> = default
        .materials()
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(names, ["rock", "scree", "soil", "runout"]);
    assert!(
        default.profile().segments().iter().any(|s| s.is_vertical()),
        "the rock face has its step"
    );
    // The same file by absolute path and as a file: URI with an escape.
    let absolute = resources_dir().join("profiles/default.csv");
    let by_path = terrain_file::load(absolute.to_str().unwrap(), Path::new("/nowhere")).unwrap();
    assert_eq!(by_path, default);
    let uri = format!("file://{}", absolute.display()).replace("default", "%64efault");
    assert_eq!(
        terrain_file::load(&uri, Path::new("/nowhere")).unwrap(),
        default
    );
    assert!(
        terrain_file::load("file://elsewhere/x.csv", Path::new("/"))
            .unwrap_err()
            .to_string()
            .contains("not this machine")
    );
}

/// SplitMix64: a seeded, reproducible stream without a crate.
struct Random(u64);

impl Random {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }
}

/// A random profile of 2-12 vertices over about 0..100 m, a vertical step with chance 0.2
/// at each vertex.
fn random_vertices(random: &mut Random) -> Vec<[f64; 2]> {
    let count = 2 + (random.next_u64() % 11) as usize;
    let mut vertices = vec![[random.uniform(-5.0, 5.0), random.uniform(0.0, 40.0)]];
    let mut last_vertical = false;
    while vertices.len() < count {
        let [x, z] = *vertices.last().unwrap();
        // No two vertical steps in a row: a second one could fold the face back.
        let vertical = !last_vertical && random.chance(0.2);
        let dx = if vertical {
            0.0
        } else {
            random.uniform(0.5, 20.0)
        };
        let dz = random.uniform(-15.0, 10.0);
        vertices.push([x + dx, z + if dz.abs() < 0.1 { 0.5 } else { dz }]);
        last_vertical = vertical;
    }
    vertices
}

/// The test's own path: `p0 + v0 t + a t^2 / 2`.
fn path_at(path: &Parabola, t: f64) -> [f64; 2] {
    let at =
        |i: usize| path.position[i] + path.velocity[i] * t + 0.5 * path.acceleration[i] * t * t;
    [at(0), at(1)]
}

/// The oracle: for each segment, `d(t)`, the signed distance of the path from the
/// segment's line (normal computed here from the vertices), sampled at `samples` points
/// over [0, horizon]; the first sample interval where it goes from > 0 to <= 0 is
/// bisected to adjacent floats, and kept if the point lies along the segment. Knows
/// nothing of the quadratic.
fn oracle_crossing(
    vertices: &[[f64; 2]],
    path: &Parabola,
    horizon: f64,
    samples: usize,
) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for (k, w) in vertices.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let (tx, tz) = ((b[0] - a[0]) / length, (b[1] - a[1]) / length);
        let distance = |t: f64| {
            let p = path_at(path, t);
            tx * (p[1] - a[1]) - tz * (p[0] - a[0])
        };
        let along = |t: f64| {
            let p = path_at(path, t);
            tx * (p[0] - a[0]) + tz * (p[1] - a[1])
        };
        let mut previous = (0.0, distance(0.0));
        for i in 1..=samples {
            let t = horizon * i as f64 / samples as f64;
            let d = distance(t);
            if previous.1 > 0.0 && d <= 0.0 {
                let (mut lo, mut hi) = (previous.0, t);
                loop {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if distance(mid) > 0.0 {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                let u = along(hi);
                if (0.0..=length).contains(&u) {
                    if best.is_none_or(|(bt, _)| hi < bt) {
                        best = Some((hi, k));
                    }
                    break;
                }
            }
            previous = (t, d);
        }
    }
    best
}

/// A random start at least 0.5 m above the ground and from every segment (or anywhere
/// beside the profile beyond its ends), any direction, up to 20 m/s; gravity 9.81 m/s2 with an external force of
/// up to +-5 m/s2 along x (half the cases) and +-3 m/s2 along z, upward overall in 5 %.
fn random_path(random: &mut Random, profile: &Profile) -> Parabola {
    let v = profile.vertices();
    // Mostly above the profile, a fifth of the starts up to 10 m beyond its ends.
    let beyond = if random.chance(0.2) { 10.0 } else { 0.0 };
    let x = random.uniform(v[0][0] - beyond, v[v.len() - 1][0] + beyond);
    let z = match profile.ground_height(x) {
        Some(ground) => ground + random.uniform(0.5, 30.0),
        None => random.uniform(-20.0, 60.0),
    };
    // At least 0.5 m from every segment (a start just beside a face or a steep slope
    // crosses within microseconds, a time known only to |p| eps / |v| absolute).
    if distance_to_profile(profile.vertices(), [x, z]) < 0.5 {
        return random_path(random, profile);
    }
    let (speed, direction) = (random.uniform(0.0, 20.0), random.uniform(-3.2, 3.2));
    let ax = if random.chance(0.5) {
        random.uniform(-5.0, 5.0)
    } else {
        0.0
    };
    let az = if random.chance(0.05) {
        random.uniform(0.1, 3.0)
    } else {
        -9.81 + random.uniform(-3.0, 3.0)
    };
    Parabola {
        position: [x, z],
        velocity: [speed * direction.cos(), speed * direction.sin()],
        acceleration: [ax, az],
    }
}

/// The test's own distance from `point` to the nearest segment.
fn distance_to_profile(vertices: &[[f64; 2]], point: [f64; 2]) -> f64 {
    let to_segment = |a: [f64; 2], b: [f64; 2]| {
        let (ex, ez) = (b[0] - a[0], b[1] - a[1]);
        let (px, pz) = (point[0] - a[0], point[1] - a[1]);
        let s = ((px * ex + pz * ez) / (ex * ex + ez * ez)).clamp(0.0, 1.0);
        (px - s * ex).hypot(pz - s * ez)
    };
    vertices
        .windows(2)
        .map(|w| to_segment(w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// Time by which the path is below every vertex (or 20 s if it rises for ever).
fn horizon(path: &Parabola, vertices: &[[f64; 2]]) -> f64 {
    let lowest = vertices.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    if path.acceleration[1] >= 0.0 {
        return 20.0;
    }
    let mut t = 1.0;
    while path_at(path, t)[1] >= lowest - 1.0 {
        t *= 2.0;
    }
    t
}

#[test]
fn first_crossing_equals_a_sampling_oracle_over_random_profiles() {
    let mut random = Random(0x7e44a1);
    let (mut crossings, mut on_vertical, mut misses) = (0, 0, 0);
    for case in 0..15_000 {
        let vertices = random_vertices(&mut random);
        let materials = vec![0; vertices.len() - 1];
        let profile = Profile::new(vertices.clone(), &materials).expect("valid by construction");
        let path = random_path(&mut random, &profile);
        let horizon = horizon(&path, &vertices);
        let expected = oracle_crossing(&vertices, &path, horizon, 4000);
        let found = first_crossing(&profile, &path).filter(|c| c.time <= horizon);
        match (expected, found) {
            (None, None) => misses += 1,
            (Some((t, k)), Some(c)) => {
                // 1e-12 relative: both sides are within a few ulps of the root of the
                // f64 distance function; starts >= 0.5 m from the ground keep the root's
                // condition (|p| eps / (|d'| t) ~ 1e-14) well below that.
                assert_relative_eq!(c.time, t, max_relative = 1e-12);
                // Another segment only at a shared vertex, where both are crossed.
                if c.segment != k {
                    let shared = vertices[c.segment.max(k)];
                    let distance = (c.position[0] - shared[0]).hypot(c.position[1] - shared[1]);
                    assert!(
                        distance < 1e-9,
                        "case {case}: segment {} against {k}",
                        c.segment
                    );
                }
                let s = profile.segments()[c.segment];
                assert!((0.0..=s.length).contains(&c.along));
                crossings += 1;
                on_vertical += usize::from(s.is_vertical());
            }
            (e, f) => panic!(
                "case {case}: oracle {e:?}, first_crossing {f:?}, path {path:?}, vertices {vertices:?}"
            ),
        }
    }
    eprintln!("{crossings} crossings ({on_vertical} on vertical faces), {misses} misses");
    // Both outcomes, and vertical faces, are exercised (counts of this seed).
    assert!(
        crossings > 9000 && misses > 5000 && on_vertical > 200,
        "{crossings} {misses} {on_vertical}"
    );
}

/// A flat ground at z = 0 from x = 0 to 10, then a cliff down to z = -10, then flat.
fn step_profile() -> Profile {
    Profile::new(
        vec![[0.0, 0.0], [10.0, 0.0], [10.0, -10.0], [30.0, -10.0]],
        &[0, 0, 0],
    )
    .unwrap()
}

#[test]
fn a_start_on_the_surface_counts_only_moving_in() {
    let profile = step_profile();
    let g = [0.0, -9.81];
    let path = |v: [f64; 2], a: [f64; 2]| Parabola {
        position: [2.0, 0.0],
        velocity: v,
        acceleration: a,
    };
    // Moving away: the next touch-down, 2 v_z / g later; 1e-15 relative: the root is
    // -b/h of one quadratic, a few roundings from 4/9.81.
    let away = first_crossing(&profile, &path([1.0, 2.0], g)).unwrap();
    assert_relative_eq!(away.time, 4.0 / 9.81, max_relative = 1e-15);
    assert_eq!(away.segment, 0);
    // Moving in, or sliding along it with gravity pulling in: at once.
    assert_eq!(
        first_crossing(&profile, &path([1.0, -2.0], g))
            .unwrap()
            .time,
        0.0
    );
    assert_eq!(
        first_crossing(&profile, &path([1.0, 0.0], g)).unwrap().time,
        0.0
    );
    // Sliding along it with the force lifting it: never; a touch from above neither.
    assert!(first_crossing(&profile, &path([1.0, 0.0], [0.0, 1.0])).is_none());
    let touch = Parabola {
        position: [2.0, 1.0],
        velocity: [1.0, 0.0],
        acceleration: [0.0, 0.0],
    };
    assert!(first_crossing(&profile, &touch).is_none());
}

#[test]
fn vertical_faces_are_crossed_and_stations_on_them_see_the_top() {
    let profile = step_profile();
    assert_eq!(profile.segments()[1].normal, [1.0, 0.0]);
    assert_eq!(profile.segments()[1].angle, -std::f64::consts::FRAC_PI_2);
    // Thrown back toward the face from x = 15 at 10 m/s: it reaches x = 10 at t = 0.5 s.
    let path = Parabola {
        position: [15.0, -5.0],
        velocity: [-10.0, 0.0],
        acceleration: [0.0, -9.81],
    };
    let hit = first_crossing(&profile, &path).unwrap();
    assert_eq!((hit.segment, hit.time), (1, 0.5));
    assert_relative_eq!(
        hit.position[1],
        -5.0 - 0.5 * 9.81 * 0.25,
        max_relative = 1e-15
    );
    assert_relative_eq!(hit.along, 5.0 + 0.5 * 9.81 * 0.25, max_relative = 1e-15);
    // Going over the edge from the top: it misses the face and lands below.
    let over = Parabola {
        position: [8.0, 3.0],
        velocity: [4.0, 0.0],
        acceleration: [0.0, -9.81],
    };
    let landing = first_crossing(&profile, &over).unwrap();
    assert_eq!(landing.segment, 2);
    assert_relative_eq!(
        landing.time,
        (2.0 * 13.0 / 9.81f64).sqrt(),
        max_relative = 1e-14
    );
    // The ground at the face's x is its top.
    assert_eq!(profile.ground_height(10.0), Some(0.0));
    let station = station_crossing(&profile, &over, 10.0).unwrap();
    assert_relative_eq!(station.time, 0.5, max_relative = 1e-15);
    assert_relative_eq!(
        station.height_above_ground.unwrap(),
        3.0 - 0.5 * 9.81 * 0.25,
        max_relative = 1e-15
    );
    // A face rising with x has its normal toward lower x.
    let up = Profile::new(
        vec![[0.0, 0.0], [5.0, 0.0], [5.0, 3.0], [9.0, 3.0]],
        &[0, 0, 0],
    )
    .unwrap();
    assert_eq!(up.segments()[1].normal, [-1.0, 0.0]);
    let toward = Parabola {
        position: [1.0, 1.0],
        velocity: [8.0, 0.0],
        acceleration: [0.0, 0.0],
    };
    let face = first_crossing(&up, &toward).unwrap();
    assert_eq!((face.segment, face.time, face.along), (1, 0.5, 1.0));
}

/// The test's own ground height: linear between the two vertices around `x`.
fn ground_at(vertices: &[[f64; 2]], x: f64) -> Option<f64> {
    vertices
        .windows(2)
        .find(|w| w[0][0] < x && x < w[1][0])
        .map(|w| w[0][1] + (w[1][1] - w[0][1]) * (x - w[0][0]) / (w[1][0] - w[0][0]))
}

#[test]
fn station_crossings_equal_the_parabolas_closed_form() {
    let mut random = Random(0x57a7105);
    let vertices = vec![[0.0, 50.0], [30.0, 20.0], [60.0, 15.0], [100.0, 0.0]];
    let profile = Profile::new(vertices.clone(), &[0, 0, 0]).unwrap();
    let mass = 7.5;
    let mut compared = 0;
    for case in 0..10_000 {
        let ax = if case % 2 == 0 {
            0.0
        } else {
            random.uniform(-5.0, 5.0)
        };
        let path = Parabola {
            position: [random.uniform(0.0, 100.0), random.uniform(0.0, 80.0)],
            velocity: [random.uniform(-20.0, 20.0), random.uniform(-20.0, 20.0)],
            acceleration: [ax, random.uniform(-12.0, 0.0)],
        };
        // A time before x turns back (so that it is the first crossing), where x moves at
        // least 1 m/s, after 0.1 s: the crossing time is then conditioned to 2e-13 relative.
        let turn = if ax * path.velocity[0] < 0.0 {
            -path.velocity[0] / ax
        } else {
            f64::INFINITY
        };
        if turn <= 0.1 {
            continue;
        }
        let t = random.uniform(0.1, 5.0f64.min(turn));
        let vx = path.velocity[0] + ax * t;
        if vx.abs() < 1.0 {
            continue;
        }
        compared += 1;
        let x = path_at(&path, t)[0];
        let c = station_crossing(&profile, &path, x).unwrap_or_else(|| panic!("case {case}"));
        // 1e-12 relative: x_s is rounded once, |x| eps / (|vx| t) <= 200 eps / 0.1 = 2e-13.
        assert_relative_eq!(c.time, t, max_relative = 1e-12);
        let (z, vz) = (
            path_at(&path, t)[1],
            path.velocity[1] + path.acceleration[1] * t,
        );
        assert_relative_eq!(c.position[1], z, max_relative = 1e-12, epsilon = 1e-12);
        assert_relative_eq!(c.speed(), vx.hypot(vz), max_relative = 1e-12);
        assert_relative_eq!(
            c.kinetic_energy(mass),
            0.5 * mass * (vx * vx + vz * vz),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            c.path_angle(),
            vz.atan2(vx),
            max_relative = 1e-12,
            epsilon = 1e-12
        );
        match ground_at(&vertices, x) {
            // Absolute 1e-11 m: the height is a difference of heights of up to 100 m.
            Some(ground) => {
                assert_relative_eq!(c.height_above_ground.unwrap(), z - ground, epsilon = 1e-11)
            }
            None => assert!(c.height_above_ground.is_none() || vertices.iter().any(|v| v[0] == x)),
        }
    }
    assert!(compared > 8000, "{compared} cases compared");
}

#[test]
fn station_crossings_are_sign_changes_after_time_zero() {
    let profile = step_profile();
    // x(t) = 10 t - t^2: at x = 16 at t = 2 (and 8), turns at x = 25 at t = 5.
    let path = Parabola {
        position: [0.0, 0.0],
        velocity: [10.0, 0.0],
        acceleration: [-2.0, -9.81],
    };
    assert_eq!(station_crossing(&profile, &path, 16.0).unwrap().time, 2.0);
    assert!(
        station_crossing(&profile, &path, 16.0)
            .unwrap()
            .toward_higher_x()
    );
    assert!(
        station_crossing(&profile, &path, 25.0).is_none(),
        "a touch is not a crossing"
    );
    assert!(station_crossing(&profile, &path, -1.0).unwrap().time > 10.0);
    // Starting on the station: not at 0; back through it at t = 10 when x turns.
    assert_eq!(station_crossing(&profile, &path, 0.0).unwrap().time, 10.0);
    let straight = Parabola {
        acceleration: [0.0, -9.81],
        ..path
    };
    assert!(station_crossing(&profile, &straight, 0.0).is_none());
    let back = station_crossing(&profile, &path, 0.0).unwrap();
    assert!(!back.toward_higher_x());
    assert_eq!(back.height_above_ground, Some(back.position[1]));
    // Beyond the profile's ends there is no ground.
    assert_eq!(
        station_crossing(&profile, &straight, 40.0)
            .unwrap()
            .height_above_ground,
        None
    );
}

#[test]
fn a_terrain_is_built_only_from_checked_parts() {
    // Terrain::assemble is the only way to a Terrain: reading twice gives equal values.
    let text = file_with_profile("0, 5, rock\n10, 0,\n");
    let a: Terrain = terrain_file::from_text("a.csv", &text).unwrap();
    let b: Terrain = terrain_file::from_text("b.csv", &text).unwrap();
    assert_eq!(a, b);
}

#[test]
fn a_path_through_a_vertex_is_given_to_the_left_segment() {
    // Flat, then down at 45 deg: a vertical drop onto the vertex crosses both segments at
    // t = 1 (exactly, in binary), the flat one at its end, the slope at its start.
    let profile = Profile::new(vec![[0.0, 0.0], [10.0, 0.0], [20.0, -10.0]], &[0, 0]).unwrap();
    let drop = Parabola {
        position: [10.0, 5.0],
        velocity: [0.0, -5.0],
        acceleration: [0.0, 0.0],
    };
    let hit = first_crossing(&profile, &drop).unwrap();
    assert_eq!((hit.time, hit.segment, hit.along), (1.0, 0, 10.0));
    // Just right of the vertex it is the slope's.
    let right = Parabola {
        position: [10.5, 5.0],
        ..drop
    };
    assert_eq!(first_crossing(&profile, &right).unwrap().segment, 1);
}

#[test]
fn a_spreadsheets_byte_order_mark_and_crlf_lines_are_read() {
    let text =
        format!("\u{feff}{}", file_with_profile("0, 5, rock\n10, 0,\n")).replace('\n', "\r\n");
    let terrain = terrain_file::from_text("excel.csv", &text).expect("valid");
    assert_eq!(terrain.profile().vertices(), [[0.0, 5.0], [10.0, 0.0]]);
    assert_error_at(
        &text.replace("10, 0,", "10, x,"),
        8,
        2,
        &["'x' is not a number"],
    );
}

#[test]
fn a_spreadsheets_other_habits_get_a_hint() {
    // A byte-order mark past the start (two files joined) is named, not shown invisibly.
    assert_error_at(
        &file_with_profile("0, 5, rock\n\u{feff}10, 0,\n"),
        8,
        1,
        &["a byte-order mark (U+FEFF"],
    );
    // Decimal commas.
    assert_error_at(
        &file_with_profile("0, 1,5, rock\n10, 0,\n"),
        7,
        4,
        &["an extra column", "a decimal comma? use '.' for decimals"],
    );
    assert_error_at(
        &file_with_material(MATERIALS_HEADER, &ROCK.replace("0.4", "0,4")),
        3,
        11,
        &["a decimal comma?"],
    );
    assert_error_at(
        &file_with_profile("0, 5, rock, 7\n9, 0,\n"),
        7,
        4,
        &["an extra column"],
    );
    assert!(
        !error_of(&file_with_profile("0, 5, rock, 7\n9, 0,\n"))
            .to_string()
            .contains("decimal comma")
    );
    // Semicolons as separators.
    let semicolons = "fields are separated by commas";
    assert_error_at(
        &file_with_material(&MATERIALS_HEADER.replace(',', ";"), ROCK),
        2,
        2,
        &["needs a 'name' column", semicolons],
    );
    assert_error_at(
        &file_with_material(MATERIALS_HEADER, &ROCK.replace(',', ";")),
        3,
        2,
        &["missing column", semicolons],
    );
    assert_error_at(
        &file_with_profile("0; 5; rock\n9; 0;\n"),
        7,
        1,
        &["is not a number", semicolons],
    );
    // Section names: lower case, no blanks.
    for section in ["[Materials]", "[ profile ]"] {
        let message = error_of(&format!("{section}\n")).to_string();
        assert!(
            message.contains("allowed [materials], [profile] (lower case, no blanks"),
            "{message:?}"
        );
    }
}

#[test]
fn segment_frames_are_unit_orthogonal_and_face_the_air() {
    let mut random = Random(0xf4a3e);
    for _ in 0..1000 {
        let vertices = random_vertices(&mut random);
        let profile = Profile::new(vertices.clone(), &vec![0; vertices.len() - 1]).unwrap();
        for (s, w) in profile.segments().iter().zip(vertices.windows(2)) {
            let (dx, dz) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            // A few roundings of quantities of order 1 (or of the length, up to 25 m).
            assert_relative_eq!(s.length, (dx * dx + dz * dz).sqrt(), max_relative = 1e-15);
            assert_relative_eq!(s.tangent[0].hypot(s.tangent[1]), 1.0, max_relative = 1e-15);
            assert_eq!(s.normal, [-s.tangent[1], s.tangent[0]]);
            assert!(
                s.normal[1] >= 0.0,
                "the air is above (or beside, on a face)"
            );
            assert_relative_eq!(s.angle, dz.atan2(dx), max_relative = 1e-15);
            assert_relative_eq!(
                s.end[0],
                s.start[0] + s.length * s.tangent[0],
                max_relative = 1e-14,
                epsilon = 1e-13
            );
        }
    }
}

#[test]
fn every_real_material_column_is_refused_just_outside_the_variable_tables_range() {
    use point_mass_impact::fmi::variables::{Access, VARIABLES};
    let header = MATERIALS_HEADER.replace("phi[deg]", "phi[rad]");
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let valid = ROCK.replace(", 35,", ", 0.6,");
    let mut checked = Vec::new();
    for variable in VARIABLES
        .iter()
        .filter(|v| terrain_file::MATERIAL_PARAMETERS.contains(&v.name))
        .filter(|v| matches!(v.access, Access::Real { .. }))
    {
        let range = variable.range.unwrap();
        let outside = if range.min_open {
            range.min
        } else if range.min.is_finite() {
            range.min - 0.5
        } else {
            range.max + 0.5
        };
        let column = columns
            .iter()
            .position(|c| c.split('[').next() == Some(variable.name))
            .unwrap();
        let mut cells: Vec<String> = valid.split(',').map(|c| c.trim().to_string()).collect();
        cells[column] = outside.to_string();
        let text = file_with_material(&header, &cells.join(", "));
        let allowed = format!("allowed {}", range.text());
        assert_error_at(
            &text,
            3,
            column + 1,
            &[&format!("({})", variable.name), &allowed],
        );
        checked.push(variable.name);
    }
    assert_eq!(
        checked,
        ["k_n", "k_t", "R_en", "zeta_t", "R_et_target", "phi"]
    );
}
