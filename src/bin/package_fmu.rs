//! Writes `target/fmu/PointMassImpact.fmu` from the release build of the library:
//! `cargo build --release && target/release/package_fmu`
//! (or `cargo run --release --bin package_fmu`, which builds the library first).
//! `package_fmu --model-description` writes `modelDescription/modelDescription.xml`
//! instead, the committed copy that a test compares with the table.
//! `package_fmu --library PATH` packages that library instead of the one beside the
//! executable (the set-up script passes the glibc-2.17 build of cargo-zigbuild).

use point_mass_impact::fmi::{description, package};
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    if std::env::args().any(|a| a == "--model-description") {
        let path = root.join("modelDescription/modelDescription.xml");
        if let Err(e) = std::fs::write(&path, description::model_description_xml()) {
            eprintln!("package_fmu: cannot write {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        println!("{}", path.display());
        return ExitCode::SUCCESS;
    }
    let args: Vec<String> = std::env::args().collect();
    let given = args
        .iter()
        .position(|a| a == "--library")
        .and_then(|i| args.get(i + 1));
    // By default the library sits beside this executable in the same profile directory.
    let library = match given {
        Some(path) => PathBuf::from(path),
        None => std::env::current_exe()
            .expect("the executable's path")
            .with_file_name("libpoint_mass_impact.so"),
    };
    if !library.exists() {
        eprintln!(
            "package_fmu: {} not found; build it first with `cargo build --release`",
            library.display()
        );
        return ExitCode::FAILURE;
    }
    if description::guid() != description::COMMITTED_GUID {
        eprintln!(
            "package_fmu: the variable table changed since modelDescription/modelDescription.xml was written; \
             run `package_fmu --model-description`, rebuild, then package"
        );
        return ExitCode::FAILURE;
    }
    let fmu = root.join("target/fmu/PointMassImpact.fmu");
    match package::write_fmu(&library, &fmu) {
        Ok(()) => {
            println!("{}", fmu.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("package_fmu: cannot write {}: {e}", fmu.display());
            ExitCode::FAILURE
        }
    }
}
