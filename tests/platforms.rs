//! The platforms table `.ci/platforms`, the one list that drives the all-platform build,
//! the packaging and the platform tests: well formed, and naming the folders the FMI
//! standards define for those platforms.

use point_mass_impact::fmi::package::{Version, binary_paths, platforms};

#[test]
fn every_desktop_platform_is_declared_once() {
    let p = platforms();
    let targets: Vec<&str> = p.iter().map(|p| p.rust_target).collect();
    assert_eq!(
        targets,
        [
            "x86_64-unknown-linux-gnu",
            "aarch64-unknown-linux-gnu",
            "x86_64-pc-windows-gnu",
            "x86_64-apple-darwin",
            "aarch64-apple-darwin"
        ]
    );
    let mut fmi3: Vec<&str> = p.iter().map(|p| p.fmi3_folder).collect();
    fmi3.dedup();
    assert_eq!(fmi3.len(), p.len(), "one FMI 3.0 folder a platform");
    for row in &p {
        // FMI 3.0's platform tuple is <arch>-<os>, arch and os as the standard spells them.
        let (arch, os) = row.fmi3_folder.split_once('-').expect("arch-os");
        assert!(row.rust_target.starts_with(arch), "{row:?}");
        let (ext, fmi2_os) = match os {
            "linux" => ("so", "linux"),
            "windows" => ("dll", "win"),
            "darwin" => ("dylib", "darwin"),
            other => panic!("unknown os {other}"),
        };
        assert_eq!(row.file, format!("PointMassImpact.{ext}"), "{row:?}");
        // FMI 2.0 has only 32 and 64 (x86) folders: no aarch64 Linux there.
        if let Some(f) = row.fmi2_folder {
            assert_eq!(f, format!("{fmi2_os}64"), "{row:?}");
        }
        assert!(
            ["native", "qemu", "wine", "read"].contains(&row.runner),
            "{row:?}"
        );
        // Linux rows name their glibc floor, darwin rows their minimum macOS.
        match os {
            "linux" => assert_eq!(row.floor, Some("2.17")),
            "darwin" if arch == "x86_64" => assert_eq!(row.floor, Some("10.12")),
            "darwin" => assert_eq!(row.floor, Some("11.0")),
            _ => assert_eq!(row.floor, None),
        }
    }
}

#[test]
fn each_fmu_lists_its_binaries() {
    assert_eq!(
        binary_paths(Version::Fmi2),
        [
            "binaries/linux64/PointMassImpact.so",
            "binaries/win64/PointMassImpact.dll",
            "binaries/darwin64/PointMassImpact.dylib"
        ]
    );
    assert_eq!(
        binary_paths(Version::Fmi3),
        [
            "binaries/x86_64-linux/PointMassImpact.so",
            "binaries/aarch64-linux/PointMassImpact.so",
            "binaries/x86_64-windows/PointMassImpact.dll",
            "binaries/x86_64-darwin/PointMassImpact.dylib",
            "binaries/aarch64-darwin/PointMassImpact.dylib"
        ]
    );
}
