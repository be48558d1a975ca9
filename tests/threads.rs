//! Instances on many threads: the standard lets a master step different instances from
//! different threads. 64 instances stepped from 8 threads at once give, bit for bit, what
//! the same instances give stepped one after another; and the library holds no global
//! mutable state (checked on its source below), which is what makes that so.

mod common;
use common::Rng;
use point_mass_impact::fmi::description::COMMITTED_GUID;
use point_mass_impact::fmi::ffi::testing::{callbacks, discard};
use point_mass_impact::fmi::ffi::*;
use point_mass_impact::fmi::variables::{BaseType, VARIABLES};
use std::ffi::{CString, c_void};

/// One instance's case: parameters, start values and an input schedule.
#[derive(Clone)]
struct Case {
    reals: Vec<(u32, f64)>,
    ints: Vec<(u32, i32)>,
    steps: Vec<(f64, [f64; 2])>,
}

fn case(seed: u64) -> Case {
    let mut r = Rng(seed);
    let reals = vec![
        (1, 10f64.powf(r.uniform(-1.0, 2.0))),
        (2, 10f64.powf(r.uniform(4.0, 7.0))),
        (3, 10f64.powf(r.uniform(3.0, 7.0))),
        (4, r.uniform(0.15, 0.95)),
        (5, r.uniform(0.0, 0.8)),
        (8, r.uniform(0.1, 1.5)),
        (9, r.pick(&[0.0, 9.81])),
        (10, r.uniform(-0.5, 0.5)),
        (21, r.uniform(0.0, 0.3)),
        (22, r.uniform(-3.0, 3.0)),
        (23, r.uniform(-5.0, 1.0)),
    ];
    let ints = vec![
        (6, r.pick(&[1, 2, 4])),
        (11, r.pick(&[1, 2])),
        (12, r.pick(&[1, 1, 2])),
    ];
    let steps = (0..2000)
        .map(|_| {
            (
                r.pick(&[1e-4, 1e-3, 3e-3]),
                [r.uniform(-50.0, 50.0), r.uniform(-50.0, 20.0)],
            )
        })
        .collect();
    Case { reals, ints, steps }
}

/// Runs a case through the C ABI; returns every Real output after every step, as bits.
fn run(case: &Case, name: &str) -> Vec<u64> {
    let cb = Box::new(callbacks(discard, std::ptr::null_mut::<c_void>()));
    let n = CString::new(name).unwrap();
    let g = CString::new(COMMITTED_GUID).unwrap();
    let reals: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| v.base_type() == BaseType::Real)
        .map(|v| v.vr)
        .collect();
    let mut out = vec![0.0; reals.len()];
    let mut trace = Vec::with_capacity(case.steps.len() * reals.len());
    unsafe {
        let c = fmi2Instantiate(
            n.as_ptr(),
            1,
            g.as_ptr(),
            c"file:///tmp".as_ptr(),
            &*cb,
            0,
            1,
        );
        assert!(!c.is_null());
        for &(vr, v) in &case.reals {
            assert_eq!(fmi2SetReal(c, &vr, 1, &v), 0, "vr {vr}");
        }
        for &(vr, v) in &case.ints {
            assert_eq!(fmi2SetInteger(c, &vr, 1, &v), 0, "vr {vr}");
        }
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        if fmi2ExitInitializationMode(c) != 0 {
            fmi2FreeInstance(c);
            return vec![u64::MAX];
        }
        let mut t = 0.0;
        for &(h, force) in &case.steps {
            let vrs = [30u32, 31];
            assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 2, force.as_ptr()), 0);
            let status = fmi2DoStep(c, t, h, 1);
            assert!(status == 0 || status == 2, "status {status}");
            if status == 2 {
                break;
            }
            t += h;
            assert_eq!(
                fmi2GetReal(c, reals.as_ptr(), reals.len(), out.as_mut_ptr()),
                0
            );
            trace.extend(out.iter().map(|v| v.to_bits()));
        }
        fmi2FreeInstance(c);
    }
    trace
}

#[test]
fn sixty_four_instances_on_eight_threads_match_a_serial_run_bit_for_bit() {
    let cases: Vec<Case> = (0..64).map(|i| case(1000 + i)).collect();
    let serial: Vec<Vec<u64>> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| run(c, &format!("serial{i}")))
        .collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|t| {
                let cases = &cases;
                // Interleaved: thread t takes instances t, t + 8, ...; all start together.
                s.spawn(move || {
                    (t..64)
                        .step_by(8)
                        .map(|i| (i, run(&cases[i], &format!("thread{t}-{i}"))))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all = vec![Vec::new(); 64];
        for h in handles {
            for (i, trace) in h.join().unwrap() {
                all[i] = trace;
            }
        }
        all
    });
    let stepped = serial.iter().filter(|t| t.len() > 1).count();
    assert!(stepped >= 48, "only {stepped} of 64 cases initialized");
    for i in 0..64 {
        assert!(
            serial[i] == parallel[i],
            "instance {i} differs between the serial and the threaded run"
        );
    }
}

/// No global mutable state in the library: no `static mut`, no statics with interior
/// mutability (locks, atomics, cells, lazy or once values), no thread-locals. All
/// state lives in the instance (`InstanceData`), so instances on different threads share
/// nothing; the GUID is a compile-time constant.
#[test]
fn the_library_holds_no_global_mutable_state() {
    let forbidden = [
        "static mut",
        "thread_local!",
        "Mutex",
        "RwLock",
        "Atomic",
        "OnceLock",
        "OnceCell",
        "LazyLock",
        "lazy_static",
        "RefCell",
        "Cell<",
        "UnsafeCell",
    ];
    let mut found = Vec::new();
    let mut files = 0;
    let mut stack = vec![std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/src"
    ))];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            files += 1;
            let text = std::fs::read_to_string(&path).unwrap();
            // The library's own unit tests may record messages in a static: skip them.
            let code = text.split("#[cfg(test)]").next().unwrap();
            for (n, line) in code.lines().enumerate() {
                let line = line.trim_start();
                if line.starts_with("//") {
                    continue;
                }
                for f in forbidden {
                    if line.contains(f) {
                        found.push(format!("{}:{}: {line}", path.display(), n + 1));
                    }
                }
            }
        }
    }
    assert!(files > 15);
    assert!(found.is_empty(), "global mutable state: {found:#?}");
}
