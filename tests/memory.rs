//! Memory: instances and FMU states allocated and freed a million times leave resident
//! memory flat. (Blobs of every length, and valgrind over the C ABI tests, are in
//! `tests/ffi.rs` and `.ci/run`.)

use point_mass_impact::fmi::description::COMMITTED_GUID;
use point_mass_impact::fmi::ffi::testing::{callbacks, discard};
use point_mass_impact::fmi::ffi::*;
use std::ffi::CString;

/// Resident set size of this process (bytes), from /proc/self/statm.
fn resident() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: usize = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

fn cycle(n: usize) {
    let cb = callbacks(discard, std::ptr::null_mut());
    let g = CString::new(COMMITTED_GUID).unwrap();
    for i in 0..n {
        unsafe {
            let c = fmi2Instantiate(
                c"memory".as_ptr(),
                1,
                g.as_ptr(),
                c"file:///tmp".as_ptr(),
                &cb,
                0,
                (i % 2) as i32,
            );
            assert!(!c.is_null());
            assert_eq!(fmi2EnterInitializationMode(c), 0);
            assert_eq!(fmi2ExitInitializationMode(c), 0);
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), 0);
            let mut state = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut state), 0);
            assert_eq!(fmi2GetFMUstate(c, &mut state), 0); // reused in place
            let mut other = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut other), 0);
            assert_eq!(fmi2FreeFMUstate(c, &mut state), 0);
            assert_eq!(fmi2FreeFMUstate(c, &mut other), 0);
            fmi2FreeInstance(c);
        }
    }
}

#[test]
fn a_million_instances_and_states_leave_resident_memory_flat() {
    cycle(100_000); // warm-up: the allocator's pools reach their working size
    let before = resident();
    cycle(1_000_000);
    let after = resident();
    println!(
        "resident memory: {before} B after 1e5 cycles, {after} B after 1e6 more (growth {} B)",
        after as i64 - before as i64
    );
    // One leaked instance a cycle would be > 1 GB; allow the allocator 256 KiB of drift.
    assert!(
        after <= before + 256 * 1024,
        "resident memory grew from {before} to {after} bytes"
    );
}
