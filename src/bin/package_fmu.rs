//! Writes `target/fmu/PointMassImpact.fmu` (FMI 2.0) and
//! `target/fmu/PointMassImpact-fmi3.fmu` (FMI 3.0) from the release builds of the library:
//!
//! ```text
//! cargo build --release
//! cargo build --release --lib --features fmi3 --target-dir target/fmi3
//! target/release/package_fmu
//! ```
//!
//! The two builds are of the same crate; the `fmi3` feature only chooses which version's
//! functions the library exports. `package_fmu --model-description` writes the committed
//! copies `modelDescription/modelDescription.xml` and
//! `modelDescription/fmi3/modelDescription.xml` instead (a test compares them with the
//! table). `--library PATH` and `--fmi3-library PATH` package those libraries instead of
//! the default ones (the set-up script passes the glibc-2.17 builds of cargo-zigbuild).
//! `--all-platforms` packages every platform of `.ci/platforms` instead, from the tree
//! `.ci/build-all` writes: `target/platforms/fmi2/binaries/FOLDER/FILE` and
//! `target/platforms/fmi3/binaries/FOLDER/FILE`.

use point_mass_impact::fmi::package::Version;
use point_mass_impact::fmi::{description, description3, package};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn write(path: &Path, text: String) -> bool {
    match std::fs::write(path, text) {
        Ok(()) => {
            println!("{}", path.display());
            true
        }
        Err(e) => {
            eprintln!("package_fmu: cannot write {}: {e}", path.display());
            false
        }
    }
}

/// The committed model descriptions were written from the current variable table.
fn model_descriptions_current() -> bool {
    let guid = description::guid();
    if guid != description::COMMITTED_GUID || guid != description::COMMITTED_INSTANTIATION_TOKEN {
        eprintln!(
            "package_fmu: the variable table changed since the committed model descriptions were written; \
             run `package_fmu --model-description`, rebuild, then package"
        );
        return false;
    }
    true
}

/// `--model-description`: the committed copies of both model descriptions.
fn write_model_descriptions(root: &Path) -> bool {
    let fmi2 = root.join("modelDescription/modelDescription.xml");
    let fmi3 = root.join("modelDescription/fmi3/modelDescription.xml");
    write(&fmi2, description::model_description_xml())
        && write(&fmi3, description3::model_description_xml())
}

/// `--all-platforms`: both FMUs with every platform's binary, from `.ci/build-all`'s tree.
fn package_all_platforms(root: &Path) -> bool {
    if !model_descriptions_current() {
        return false;
    }
    for (name, version, tree) in [
        ("PointMassImpact.fmu", Version::Fmi2, "fmi2"),
        ("PointMassImpact-fmi3.fmu", Version::Fmi3, "fmi3"),
    ] {
        let staged = root.join("target/platforms").join(tree);
        let binaries: Vec<(String, PathBuf)> = package::binary_paths(version)
            .into_iter()
            .map(|p| {
                let file = staged.join(&p);
                (p, file)
            })
            .collect();
        if let Some((_, missing)) = binaries.iter().find(|(_, f)| !f.exists()) {
            eprintln!(
                "package_fmu: {} not found; build every platform first with `bash .ci/build-all`",
                missing.display()
            );
            return false;
        }
        let fmu = root.join("target/fmu").join(name);
        match package::write_fmu_binaries(&binaries, &fmu, version) {
            Ok(()) => println!("{} ({} binaries)", fmu.display(), binaries.len()),
            Err(e) => {
                eprintln!("package_fmu: cannot write {}: {e}", fmu.display());
                return false;
            }
        }
    }
    true
}

/// The default: both FMUs with this machine's binary, from the libraries given or built.
fn package_host(root: &Path, args: &[String]) -> bool {
    let given = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map(PathBuf::from)
    };
    // By default the FMI 2.0 library sits beside this executable in the same profile
    // directory, and the FMI 3.0 one in target/fmi3/release.
    let library = given("--library").unwrap_or_else(|| {
        std::env::current_exe()
            .expect("the executable's path")
            .with_file_name("libpoint_mass_impact.so")
    });
    let library3 = given("--fmi3-library")
        .unwrap_or_else(|| root.join("target/fmi3/release/libpoint_mass_impact.so"));
    for (path, build) in [
        (&library, "cargo build --release"),
        (
            &library3,
            "cargo build --release --lib --features fmi3 --target-dir target/fmi3",
        ),
    ] {
        if !path.exists() {
            eprintln!(
                "package_fmu: {} not found; build it first with `{build}`",
                path.display()
            );
            return false;
        }
    }
    if !model_descriptions_current() {
        return false;
    }
    for (lib, name, version) in [
        (&library, "PointMassImpact.fmu", Version::Fmi2),
        (&library3, "PointMassImpact-fmi3.fmu", Version::Fmi3),
    ] {
        let fmu = root.join("target/fmu").join(name);
        match package::write_fmu_version(lib, &fmu, version) {
            Ok(()) => println!("{}", fmu.display()),
            Err(e) => {
                eprintln!("package_fmu: cannot write {}: {e}", fmu.display());
                return false;
            }
        }
    }
    true
}

fn main() -> ExitCode {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let args: Vec<String> = std::env::args().collect();
    let ok = if args.iter().any(|a| a == "--model-description") {
        write_model_descriptions(&root)
    } else if args.iter().any(|a| a == "--all-platforms") {
        package_all_platforms(&root)
    } else {
        package_host(&root, &args)
    };
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
