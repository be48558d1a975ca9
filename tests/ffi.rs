//! The C ABI called in-process: instantiation, every illegal call order, NULL pointers,
//! unknown references, NaN and out-of-range values, FMU state round trips and corrupted
//! blobs, status functions, logging, many instances.
//!
//! The logger: stable Rust cannot define a C-variadic function, so the test logger takes
//! the one argument the FMU always passes (the message, for its "%s" format); see
//! `point_mass_impact::fmi::ffi::testing`.

use point_mass_impact::fmi::description::guid;
use point_mass_impact::fmi::ffi::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;

#[derive(Debug, Clone)]
struct Logged {
    env: usize,
    name: String,
    status: c_int,
    category: String,
    format: String,
    message: String,
}

static LOG: Mutex<Vec<Logged>> = Mutex::new(Vec::new());

extern "C" fn logger(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push(Logged {
        env: env as usize,
        name: s(name),
        status,
        category: s(category),
        format: s(format),
        message: s(message),
    });
}

fn callbacks(env: usize) -> CallbackFunctions {
    testing::callbacks(logger, env as *mut c_void)
}

fn messages_for(name: &str) -> Vec<Logged> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|l| l.name == name)
        .cloned()
        .collect()
}

fn last_message(name: &str) -> String {
    messages_for(name)
        .last()
        .map(|l| l.message.clone())
        .unwrap_or_default()
}

struct Fmu {
    c: *mut c_void,
    name: String,
    _callbacks: Box<CallbackFunctions>,
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        let cb = Box::new(callbacks(0xC0FFEE));
        let cname = CString::new(name).unwrap();
        let g = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                cname.as_ptr(),
                1,
                g.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*cb,
                0,
                1,
            )
        };
        assert!(!c.is_null());
        Fmu {
            c,
            name: name.into(),
            _callbacks: cb,
        }
    }
    fn initialized(name: &str) -> Fmu {
        let f = Fmu::new(name);
        assert_eq!(unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) }, OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
        f
    }
    fn get(&self, vr: u32) -> (c_int, f64) {
        let mut v = f64::NAN;
        (unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) }, v)
    }
    fn set(&self, vr: u32, v: f64) -> c_int {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }
    fn step(&self, t: f64, h: f64) -> c_int {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

#[test]
fn version_and_platform() {
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }, c"2.0");
    assert_eq!(
        unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) },
        c"default"
    );
}

#[test]
fn instantiate_refuses_bad_requests_and_says_why() {
    let cb = callbacks(7);
    let g = CString::new(guid()).unwrap();
    unsafe {
        assert!(
            fmi2Instantiate(
                c"wrongguid".as_ptr(),
                1,
                c"{00000000-0000-0000-0000-000000000000}".as_ptr(),
                null(),
                &cb,
                0,
                0
            )
            .is_null()
        );
        assert!(last_message("wrongguid").contains("GUID"));
        assert!(fmi2Instantiate(c"me".as_ptr(), 0, g.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(last_message("me").contains("Co-Simulation"));
        assert!(fmi2Instantiate(c"nullguid".as_ptr(), 1, null(), null(), &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(c"".as_ptr(), 1, g.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(null(), 1, g.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(c"nocb".as_ptr(), 1, g.as_ptr(), null(), null(), 0, 0).is_null());
        let no_logger = CallbackFunctions {
            logger: None,
            ..callbacks(7)
        };
        assert!(
            fmi2Instantiate(c"nolog".as_ptr(), 1, g.as_ptr(), null(), &no_logger, 0, 0).is_null()
        );
    }
    let empty = LOG
        .lock()
        .unwrap()
        .iter()
        .any(|l| l.message.contains("instanceName is NULL or empty"));
    assert!(empty);
}

/// The instance name is copied, `componentEnvironment` comes back, and a '%' in a name or
/// message never reaches the logger as a format.
#[test]
fn name_is_copied_environment_passed_back_and_messages_go_through_percent_s() {
    let cb = callbacks(0xABCD);
    let g = CString::new(guid()).unwrap();
    let c = {
        let temp = CString::new("pct%s%n-name").unwrap();
        let c = unsafe { fmi2Instantiate(temp.as_ptr(), 1, g.as_ptr(), null(), &cb, 0, 1) };
        drop(temp);
        c
    };
    assert!(!c.is_null());
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, 1) }, ERROR);
    let logged = messages_for("pct%s%n-name");
    let last = logged.last().expect("logged");
    assert_eq!(last.env, 0xABCD);
    assert_eq!(last.format, "%s");
    assert_eq!(last.category, "logStatusError");
    assert_eq!(last.status, ERROR);
    assert_eq!(
        last.message,
        "fmi2DoStep: not allowed in state instantiated"
    );
    unsafe { fmi2FreeInstance(c) };
}

// Long by design: one independent block per illegal call order, a list.
#[test]
fn every_illegal_call_order_is_an_error_with_its_message() {
    type Call = fn(&Fmu) -> c_int;
    let calls: [(&str, Call, &str); 8] = [
        ("fmi2DoStep", |f| f.step(0.0, 1e-3), "instantiated"),
        (
            "fmi2ExitInitializationMode",
            |f| unsafe { fmi2ExitInitializationMode(f.c) },
            "instantiated",
        ),
        (
            "fmi2Terminate",
            |f| unsafe { fmi2Terminate(f.c) },
            "instantiated",
        ),
        ("fmi2GetReal", |f| f.get(20).0, "instantiated"),
        (
            "fmi2CancelStep",
            |f| unsafe { fmi2CancelStep(f.c) },
            "instantiated",
        ),
        (
            "fmi2GetRealStatus",
            |f| unsafe { fmi2GetRealStatus(f.c, 2, &mut 0.0) },
            "instantiated",
        ),
        (
            "fmi2GetDirectionalDerivative",
            |f| unsafe {
                fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut())
            },
            "",
        ),
        (
            "fmi2SetRealInputDerivatives",
            |f| unsafe { fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()) },
            "",
        ),
    ];
    for (i, (function, call, state)) in calls.iter().enumerate() {
        let f = Fmu::new(&format!("order{i}"));
        assert_eq!(call(&f), ERROR, "{function}");
        let msg = last_message(&f.name);
        assert!(msg.starts_with(function), "{msg}");
        if !state.is_empty() {
            assert_eq!(msg, format!("{function}: not allowed in state {state}"));
        } else {
            assert!(msg.contains("not provided"), "{msg}");
        }
        // Now in state error: stepping is refused, reading and resetting are allowed.
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, ERROR);
        assert_eq!(
            last_message(&f.name),
            "fmi2EnterInitializationMode: not allowed in state error"
        );
        assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
    }
    // After initialization: setup and parameters are closed, steps are open.
    let f = Fmu::initialized("order-after");
    assert_eq!(
        unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) },
        ERROR
    );
    assert_eq!(
        last_message("order-after"),
        "fmi2SetupExperiment: not allowed in state step complete"
    );
    let f = Fmu::initialized("param-after");
    assert_eq!(f.set(1, 2.0), ERROR);
    assert_eq!(
        last_message("param-after"),
        "fmi2SetReal: variable m (parameter) cannot be set in state step complete"
    );
    let f = Fmu::initialized("cancel");
    assert_eq!(unsafe { fmi2CancelStep(f.c) }, ERROR);
    assert_eq!(
        last_message("cancel"),
        "fmi2CancelStep: not allowed in state step complete"
    );
    let f = Fmu::initialized("terminated");
    assert_eq!(unsafe { fmi2Terminate(f.c) }, OK);
    assert_eq!(f.step(0.0, 1e-3), ERROR);
    assert_eq!(
        last_message("terminated"),
        "fmi2DoStep: not allowed in state terminated"
    );
}

#[test]
fn null_pointers_unknown_references_nan_and_ranges() {
    let f = Fmu::initialized("args");
    // n = 0 with NULL arrays is fine.
    assert_eq!(unsafe { fmi2GetReal(f.c, null(), 0, null_mut()) }, OK);
    assert_eq!(unsafe { fmi2SetReal(f.c, null(), 0, null()) }, OK);
    // NULL with n > 0.
    let mut v = [0.0];
    assert_eq!(
        unsafe { fmi2GetReal(f.c, null(), 1, v.as_mut_ptr()) },
        ERROR
    );
    assert_eq!(last_message("args"), "fmi2GetReal: argument vr is NULL");
    unsafe { fmi2Reset(f.c) };
    let f = Fmu::initialized("unknown");
    let vrs = [20u32, 999];
    let mut out = [-1.0, -1.0];
    assert_eq!(
        unsafe { fmi2GetReal(f.c, vrs.as_ptr(), 2, out.as_mut_ptr()) },
        ERROR
    );
    assert_eq!(
        last_message("unknown"),
        "fmi2GetReal: unknown value reference 999 for type Real"
    );
    assert_eq!(out, [-1.0, -1.0], "nothing written");
    // A Real reference asked as Integer.
    let mut i = 0;
    assert_eq!(unsafe { fmi2GetInteger(f.c, &20, 1, &mut i) }, ERROR);

    // Before initialization: NaN, infinity, out of range; nothing changes.
    for (value, expect) in [
        (
            f64::NAN,
            "fmi2SetReal: variable R_en = NaN is not finite: allowed (0, 1]",
        ),
        (
            f64::INFINITY,
            "fmi2SetReal: variable R_en = inf is not finite: allowed (0, 1]",
        ),
        (
            1.5,
            "fmi2SetReal: variable R_en = 1.5 is out of range: allowed (0, 1]",
        ),
        (
            0.0,
            "fmi2SetReal: variable R_en = 0 is out of range: allowed (0, 1]",
        ),
    ] {
        let f = Fmu::new("range");
        unsafe { fmi2EnterInitializationMode(f.c) };
        let vrs = [5u32, 4];
        let values = [0.3, value];
        assert_eq!(
            unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, values.as_ptr()) },
            ERROR
        );
        assert_eq!(last_message("range"), expect);
        // zeta_t (vr 5) came first in the call and is unchanged: validation precedes writing.
        assert_eq!(f.get(5), (OK, 0.15));
    }
    // The range in the variable's unit, the bounds at full precision; none for a
    // dimensionless variable (R_en above).
    for (vr, value, expect) in [
        (
            8,
            30.0,
            "fmi2SetReal: variable phi = 30 is out of range: allowed [0, 1.5707963267948966] rad",
        ),
        (
            8,
            f64::NAN,
            "fmi2SetReal: variable phi = NaN is not finite: allowed [0, 1.5707963267948966] rad",
        ),
        (
            1,
            -1.0,
            "fmi2SetReal: variable m = -1 is out of range: allowed (0, inf) kg",
        ),
        (
            3,
            f64::NEG_INFINITY,
            "fmi2SetReal: variable k_t = -inf is not finite: allowed (0, inf) N/m",
        ),
        (
            9,
            -9.81,
            "fmi2SetReal: variable g = -9.81 is out of range: allowed [0, inf) m/s2",
        ),
        (
            10,
            2.0,
            "fmi2SetReal: variable theta = 2 is out of range: allowed \
             (-1.5707963267948966, 1.5707963267948966) rad",
        ),
    ] {
        let f = Fmu::new("unit");
        assert_eq!(f.set(vr, value), ERROR);
        assert_eq!(last_message("unit"), expect);
    }
    let f = Fmu::new("enum");
    assert_eq!(unsafe { fmi2SetInteger(f.c, &6, 1, &7) }, ERROR);
    assert!(
        last_message("enum").contains(
            "tangential_damping = 7 is out of range: allowed TangentialDamping {1 = given"
        ),
        "{}",
        last_message("enum")
    );
    let f = Fmu::initialized("readonly");
    assert_eq!(f.set(42, 1.0), ERROR);
    assert_eq!(
        last_message("readonly"),
        "fmi2SetReal: variable F_n (output) cannot be set in state step complete"
    );
    let f = Fmu::initialized("bool");
    assert_eq!(unsafe { fmi2SetBoolean(f.c, &40, 1, &1) }, ERROR);
    assert_eq!(
        last_message("bool"),
        "fmi2SetBoolean: variable contact (output) cannot be set in state step complete"
    );
}

#[test]
fn inputs_are_settable_during_the_simulation() {
    let f = Fmu::initialized("inputs");
    assert_eq!(f.set(30, 2.0), OK);
    assert_eq!(f.set(31, -3.0), OK);
    assert_eq!(f.get(30), (OK, 2.0));
    assert_eq!(f.step(0.0, 0.01), OK);
}

#[test]
fn do_step_checks_its_arguments() {
    let f = Fmu::initialized("steps");
    assert_eq!(f.step(0.0, 0.0), ERROR);
    assert!(last_message("steps").contains("communicationStepSize = 0 is out of range"));
    unsafe { fmi2Reset(f.c) };
    let f = Fmu::initialized("steps2");
    assert_eq!(f.step(0.5, 1e-3), ERROR);
    assert!(last_message("steps2").contains("does not match the instance's time 0"));
    let f = Fmu::initialized("steps3");
    assert_eq!(f.step(0.0, f64::NAN), ERROR);
    // Huge and tiny numbers in exponent form, not hundreds of digits.
    let f = Fmu::initialized("steps4");
    assert_eq!(f.step(1e300, 1e-3), ERROR);
    let m = last_message("steps4");
    assert!(
        m.contains("currentCommunicationPoint = 1e300 does not match"),
        "{m}"
    );
    assert!(m.len() < 200, "{m}");
    let f = Fmu::initialized("steps5");
    assert_eq!(f.step(0.0, -1e-300), ERROR);
    let m = last_message("steps5");
    assert!(
        m.contains("communicationStepSize = -1e-300 is out of range"),
        "{m}"
    );
    let f = Fmu::new("stop");
    unsafe {
        fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 0.01);
        fmi2EnterInitializationMode(f.c);
        fmi2ExitInitializationMode(f.c);
    }
    assert_eq!(f.step(0.0, 0.005), OK);
    assert_eq!(f.step(0.005, 0.006), ERROR);
    assert!(last_message("stop").contains("beyond stopTime"));
}

#[test]
fn an_unreachable_target_fails_initialization_with_the_reason() {
    let f = Fmu::new("target");
    unsafe { fmi2EnterInitializationMode(f.c) };
    assert_eq!(f.set(4, 0.5), OK);
    assert_eq!(unsafe { fmi2SetInteger(f.c, &6, 1, &3) }, OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, ERROR);
    let msg = last_message("target");
    assert!(
        msg.starts_with("fmi2ExitInitializationMode: R_et_target:") && msg.contains("reachable"),
        "{msg}"
    );
}

#[test]
fn status_functions() {
    let f = Fmu::initialized("status");
    assert_eq!(f.step(0.0, 2e-3), OK);
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut t) }, OK);
    assert_eq!(t, 2e-3);
    let mut b = 1;
    assert_eq!(unsafe { fmi2GetBooleanStatus(f.c, 3, &mut b) }, OK);
    assert_eq!(b, 0);
    let mut s = 9;
    assert_eq!(unsafe { fmi2GetStatus(f.c, 0, &mut s) }, OK);
    assert_eq!(s, OK);
    assert_eq!(unsafe { fmi2GetStatus(f.c, 1, &mut s) }, DISCARD);
    assert!(last_message("status").contains("never returns fmi2Pending"));
    // Discard of a status query leaves the instance usable.
    assert_eq!(f.step(2e-3, 1e-3), OK);
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, null_mut()) }, ERROR);
}

#[test]
fn debug_logging_categories() {
    let f = Fmu::new("cats");
    let cats = [c"logEvents".as_ptr(), c"logAll".as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 2, cats.as_ptr()) }, OK);
    let bad = [c"logEvents".as_ptr(), c"noSuch".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, 0, 2, bad.as_ptr()) },
        ERROR
    );
    assert!(last_message("cats").contains("unknown log category \"noSuch\""));
    let f = Fmu::initialized("events");
    assert_eq!(f.step(0.0, 0.01), OK);
    let events: Vec<String> = messages_for("events")
        .into_iter()
        .filter(|l| l.category == "logEvents")
        .map(|l| l.message)
        .collect();
    assert!(
        events
            .iter()
            .any(|m| m.contains("separation") && m.contains("R_et = 0.066314")),
        "{events:?}"
    );
}

/// FMU state: get, step, set back and step again gives the same result; serialize and
/// deserialize; corrupted and truncated blobs are refused; free sets NULL.
#[test]
fn fmu_state_round_trip() {
    let f = Fmu::initialized("state");
    assert_eq!(f.step(0.0, 1e-3), OK);
    let stored = f.get(22).1;
    let mut s: *mut c_void = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, OK);
    assert!(!s.is_null());
    assert_eq!(f.step(1e-3, 5e-3), OK);
    let after = f.get(22).1;
    assert_ne!(after, stored);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, OK);
    assert_eq!(f.get(22).1, stored);
    assert_eq!(f.step(1e-3, 5e-3), OK);
    assert_eq!(f.get(22).1, after);
    // Reuse of *state.
    let before = s;
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, OK);
    assert_eq!(s, before);
    // Serialize.
    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(f.c, s, &mut size) }, OK);
    let mut blob = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, blob.as_mut_ptr(), size) },
        OK
    );
    let g = Fmu::initialized("state2");
    let mut t: *mut c_void = null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, blob.as_ptr(), size, &mut t) },
        OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, t) }, OK);
    assert_eq!(g.get(22).1, after);
    assert_eq!(g.step(6e-3, 1e-3), OK);
    assert_eq!(f.step(6e-3, 1e-3), OK);
    assert_eq!(g.get(22).1, f.get(22).1);
    // Corrupted, truncated, too small a buffer.
    let mut bad = blob.clone();
    bad[40] ^= 1;
    let mut u: *mut c_void = null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, bad.as_ptr(), size, &mut u) },
        ERROR
    );
    assert!(
        last_message("state2").contains("checksum"),
        "{}",
        last_message("state2")
    );
    assert!(u.is_null());
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, blob.as_ptr(), size - 1, &mut u) },
        ERROR
    );
    assert!(last_message("state2").contains("size"));
    let mut tag = blob.clone();
    tag[0] = b'X';
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, tag.as_ptr(), size, &mut u) },
        ERROR
    );
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, blob.as_mut_ptr(), size - 1) },
        ERROR
    );
    // After the errors, a stored state brings the instance back to its state.
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, t) }, OK);
    assert_eq!(g.step(6e-3, 1e-3), OK);
    for (c, st) in [(f.c, &mut s), (g.c, &mut t)] {
        assert_eq!(unsafe { fmi2FreeFMUstate(c, st) }, OK);
        assert!(st.is_null());
    }
    assert_eq!(
        unsafe { fmi2FreeFMUstate(g.c, &mut t) },
        OK,
        "freeing NULL is a no-op"
    );
}

/// Many instances step independently and agree with one alone.
#[test]
fn many_instances() {
    let fmus: Vec<Fmu> = (0..64)
        .map(|i| Fmu::initialized(&format!("many{i}")))
        .collect();
    for (i, f) in fmus.iter().enumerate() {
        assert_eq!(f.set(30, i as f64), OK);
    }
    for k in 0..100 {
        for f in &fmus {
            assert_eq!(f.step(k as f64 * 1e-4, 1e-4), OK);
        }
    }
    for (i, f) in fmus.iter().enumerate() {
        let alone = Fmu::initialized("alone");
        alone.set(30, i as f64);
        for k in 0..100 {
            alone.step(k as f64 * 1e-4, 1e-4);
        }
        assert_eq!(f.get(20), alone.get(20));
        assert_eq!(f.get(22), alone.get(22));
    }
}

/// The default experiment's result does not depend on the communication step.
#[test]
fn communication_step_invariance() {
    let mut last = None;
    for n in [1usize, 7, 100, 1000] {
        let f = Fmu::initialized("invariance");
        let h = 0.01 / n as f64;
        for k in 0..n {
            assert_eq!(f.step(k as f64 * h, h), OK);
        }
        let v = [
            f.get(20).1,
            f.get(21).1,
            f.get(22).1,
            f.get(23).1,
            f.get(50).1,
        ];
        if let Some(prev) = last {
            let prev: [f64; 5] = prev;
            for (a, b) in v.iter().zip(prev) {
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1e-3),
                    "{v:?} vs {prev:?}"
                );
            }
        }
        last = Some(v);
    }
    assert!((last.unwrap()[4] - 0.066314).abs() < 1e-6);
}

#[test]
fn strings_and_enumerations() {
    let f = Fmu::initialized("strings");
    let mut p: *const c_char = null();
    assert_eq!(unsafe { fmi2GetString(f.c, &56, 1, &mut p) }, OK);
    assert_eq!(unsafe { CStr::from_ptr(p) }, c"stick");
    let mut e = 0;
    assert_eq!(unsafe { fmi2GetInteger(f.c, &12, 1, &mut e) }, OK);
    assert_eq!(e, 1);
    let v = [c"x".as_ptr()];
    assert_eq!(unsafe { fmi2SetString(f.c, &56, 1, v.as_ptr()) }, ERROR);
}

/// fmi2Reset brings back every start value, whatever was set and stepped before.
#[test]
fn reset_restores_the_start_values() {
    let fresh = Fmu::initialized("fresh");
    let f = Fmu::new("reset");
    unsafe { fmi2EnterInitializationMode(f.c) };
    assert_eq!(f.set(1, 3.0), OK);
    assert_eq!(f.set(21, 0.2), OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    assert_eq!(f.step(0.0, 0.01), OK);
    assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
    unsafe {
        fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(f.c);
        fmi2ExitInitializationMode(f.c);
    }
    for v in point_mass_impact::fmi::variables::VARIABLES {
        if v.base_type() == point_mass_impact::fmi::variables::BaseType::Real {
            let (a, b) = (f.get(v.vr), fresh.get(v.vr));
            assert!(
                a.1 == b.1 || (a.1.is_nan() && b.1.is_nan()),
                "{}: {a:?} vs {b:?}",
                v.name
            );
        }
    }
}

/// Every state-dependent function in every reachable state: allowed exactly where the
/// standard's table (the masks in `instance::mask`) allows it, else fmi2Error with the
/// "not allowed in state" message.
// Long by design (a table): one row per function and state, in one place so that it reads
// against the standard's state table; data, not control flow.
#[test]
fn state_machine_table() {
    const STATES: [&str; 5] = [
        "instantiated",
        "initialization mode",
        "step complete",
        "terminated",
        "error",
    ];
    fn reach(name: &str, state: &str) -> Fmu {
        let f = Fmu::new(name);
        unsafe {
            match state {
                "instantiated" => {}
                "initialization mode" => assert_eq!(fmi2EnterInitializationMode(f.c), OK),
                "step complete" | "terminated" => {
                    assert_eq!(fmi2EnterInitializationMode(f.c), OK);
                    assert_eq!(fmi2ExitInitializationMode(f.c), OK);
                    if state == "terminated" {
                        assert_eq!(fmi2Terminate(f.c), OK);
                    }
                }
                "error" => assert_eq!(fmi2Terminate(f.c), ERROR),
                _ => unreachable!(),
            }
        }
        f
    }
    type Call = fn(&Fmu) -> c_int;
    // (function, call, states where the standard allows it)
    let table: [(&str, Call, &[&str]); 12] = [
        (
            "fmi2SetupExperiment",
            |f| unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) },
            &["instantiated"],
        ),
        (
            "fmi2EnterInitializationMode",
            |f| unsafe { fmi2EnterInitializationMode(f.c) },
            &["instantiated"],
        ),
        (
            "fmi2ExitInitializationMode",
            |f| unsafe { fmi2ExitInitializationMode(f.c) },
            &["initialization mode"],
        ),
        (
            "fmi2Terminate",
            |f| unsafe { fmi2Terminate(f.c) },
            &["step complete"],
        ),
        (
            "fmi2Reset",
            |f| unsafe { fmi2Reset(f.c) },
            &[
                "instantiated",
                "initialization mode",
                "step complete",
                "terminated",
                "error",
            ],
        ),
        (
            "fmi2GetReal",
            |f| f.get(20).0,
            &[
                "initialization mode",
                "step complete",
                "terminated",
                "error",
            ],
        ),
        (
            "fmi2SetReal",
            |f| f.set(30, 1.0),
            &["instantiated", "initialization mode", "step complete"],
        ),
        ("fmi2DoStep", |f| f.step(0.0, 1e-4), &["step complete"]),
        ("fmi2CancelStep", |f| unsafe { fmi2CancelStep(f.c) }, &[]),
        (
            "fmi2GetRealStatus",
            |f| unsafe { fmi2GetRealStatus(f.c, 2, &mut 0.0) },
            &["step complete", "terminated"],
        ),
        (
            "fmi2GetFMUstate",
            |f| unsafe {
                let mut s = null_mut();
                let status = fmi2GetFMUstate(f.c, &mut s);
                if !s.is_null() {
                    fmi2FreeFMUstate(f.c, &mut s);
                }
                status
            },
            &[
                "instantiated",
                "initialization mode",
                "step complete",
                "terminated",
                "error",
            ],
        ),
        (
            "fmi2SetDebugLogging",
            |f| unsafe { fmi2SetDebugLogging(f.c, 1, 0, null()) },
            &[
                "instantiated",
                "initialization mode",
                "step complete",
                "terminated",
                "error",
            ],
        ),
    ];
    let mut checked = 0;
    for (function, call, allowed) in table {
        for state in STATES {
            let name = format!("fsm-{function}-{state}");
            let f = reach(&name, state);
            let status = call(&f);
            if allowed.contains(&state) {
                assert_eq!(status, OK, "{function} in {state}: {}", last_message(&name));
            } else {
                assert_eq!(status, ERROR, "{function} in {state}");
                assert_eq!(
                    last_message(&name),
                    format!("{function}: not allowed in state {state}")
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 60);
}

/// A step with more events than the core handles in one call (an elastic ball bouncing
/// for 2e5 s in one step) is discarded: fmi2Discard, state step failed, the values and
/// fmi2LastSuccessfulTime of before the step, and the master can go on after setting a
/// stored state back.
#[test]
fn a_step_with_too_many_events_is_discarded() {
    let f = Fmu::new("discard");
    unsafe { fmi2EnterInitializationMode(f.c) };
    for (vr, v) in [(4u32, 1.0), (9, 9.81), (21, 0.0), (22, 0.0), (23, -1.0)] {
        assert_eq!(f.set(vr, v), OK);
    }
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    assert_eq!(f.step(0.0, 1.0), OK);
    let mut s = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, OK);
    let before = [f.get(21).1, f.get(23).1];
    let mut impacts = 0;
    unsafe { fmi2GetInteger(f.c, &48, 1, &mut impacts) };
    assert!(impacts > 3);
    assert_eq!(f.step(1.0, 2e5), DISCARD);
    assert!(
        last_message("discard").contains("events at t ="),
        "{}",
        last_message("discard")
    );
    assert_eq!(
        [f.get(21).1, f.get(23).1],
        before,
        "the state of before the step"
    );
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut t) }, OK);
    assert_eq!(t, 1.0);
    assert_eq!(f.step(1.0, 1.0), ERROR, "no stepping in state step failed");
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, OK);
    assert_eq!(
        f.step(1.0, 1.0),
        OK,
        "a stored state brings the instance back"
    );
    unsafe { fmi2FreeFMUstate(f.c, &mut s) };
}

/// Regression (call-sequence fuzzing): in initialization mode, fmi2GetReal rebuilt the
/// model before checking the references, so a call refused for an unknown reference
/// had already changed the instance.
#[test]
fn a_refused_get_in_initialization_mode_changes_nothing() {
    let f = Fmu::new("get-refused");
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
    assert_eq!(f.set(4, 0.5), OK); // R_en: the model is now to be rebuilt
    let data =
        |f: &Fmu| unsafe { (*(f.c as *const point_mass_impact::fmi::instance::Instance)).data };
    let before = data(&f);
    assert!(before.stale);
    let vrs = [4u32, 9999];
    let mut out = [7.0f64; 2];
    assert_eq!(
        unsafe { fmi2GetReal(f.c, vrs.as_ptr(), 2, out.as_mut_ptr()) },
        ERROR
    );
    let after = data(&f);
    assert!(after.stale, "the model was rebuilt by a refused call");
    assert_eq!(after.params, before.params);
    assert_eq!(out, [7.0, 7.0]);
    let m = messages_for("get-refused");
    assert!(m.iter().any(|l| l.message.contains("9999")), "{m:?}");
}

/// Regression (call-sequence fuzzing): start values whose energy overflows (v1 = 1e298
/// m/s) gave E_dissipated = NaN after a step; a step that overflows gave infinities.
#[test]
fn overflowing_starts_and_steps_are_refused() {
    let f = Fmu::new("overflow");
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
    assert_eq!(f.set(22, 1e298), OK); // v1, finite and in range
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, ERROR);
    let m = messages_for("overflow");
    assert!(
        m.iter()
            .any(|l| l.message.contains("mechanical energy") && l.message.contains("too large")),
        "{m:?}"
    );

    let g = Fmu::initialized("overflow-step");
    assert_eq!(g.set(30, 1e300), OK); // F1_ext on the default 1 kg mass
    assert_eq!(g.step(0.0, 1e10), DISCARD);
    let m = messages_for("overflow-step");
    let overflow = m.iter().find(|l| l.message.contains("overflowed")).unwrap();
    assert!(overflow.message.len() < 300, "{overflow:?}");
    // The state is the one before the step, and every output is finite.
    for vr in 1..=70u32 {
        let (s, v) = g.get(vr);
        if s == OK {
            assert!(v.is_finite(), "vr {vr} = {v}");
        }
    }
}

/// Regression (libFuzzer): zeta_t = 0, or a subnormal, gave f_22 = +inf; the limit is
/// reported as the largest double so that every output is finite.
#[test]
fn f22_is_finite_at_zeta_t_zero() {
    for zt in [0.0, 5.562684646268003e-309] {
        let f = Fmu::new("f22");
        assert_eq!(f.set(5, zt), OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
        assert_eq!(f.get(67), (OK, f64::MAX), "zeta_t = {zt}");
    }
}

/// Serialized blobs of every length from 0 to the real length + 16, each in a buffer of
/// exactly that length (so that valgrind, which runs these tests in CI, sees any read
/// past it): only the real length is accepted, and only the intact blob.
#[test]
fn blobs_of_every_length_are_refused_or_accepted_without_overreading() {
    let f = Fmu::initialized("blob-lengths");
    assert_eq!(f.step(0.0, 1e-3), OK);
    let mut state = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(f.c, state, &mut size) },
        OK
    );
    let mut blob = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, state, blob.as_mut_ptr(), size) },
        OK
    );
    for len in 0..=size + 16 {
        let mut exact: Vec<u8> = Vec::with_capacity(len);
        exact.extend((0..len).map(|i| blob.get(i).copied().unwrap_or(0xA5)));
        assert_eq!(exact.capacity(), len);
        let mut restored = null_mut();
        let status = unsafe { fmi2DeSerializeFMUstate(f.c, exact.as_ptr(), len, &mut restored) };
        if len == size {
            assert_eq!(status, OK);
            assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut restored) }, OK);
        } else {
            assert_eq!(status, ERROR, "length {len}");
            assert!(restored.is_null());
            // A refused blob leaves the instance in error; a reset brings it back.
            assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
            assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
            assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
        }
    }
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, OK);
}

/// Regression (libFuzzer): with integrator = central_difference and a tiny dt_explicit,
/// one long fmi2DoStep asked for ~1e300 explicit steps and never returned (a float loop
/// counter stops growing at 2^53). Now it is discarded at once, state kept, and says why.
#[test]
fn an_explicit_step_count_beyond_the_cap_is_discarded_at_once() {
    let f = Fmu::new("explicit-cap");
    assert_eq!(unsafe { fmi2SetInteger(f.c, &12, 1, &2) }, OK); // central_difference
    assert_eq!(f.set(13, 5e-324), OK); // dt_explicit, in its range [0, inf)
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    let start = std::time::Instant::now();
    assert_eq!(f.step(0.0, 10.0), DISCARD);
    // A guard against the hang, not a timing (the refusal comes before any work).
    assert!(start.elapsed().as_secs_f64() < 60.0);
    let m = messages_for("explicit-cap");
    assert!(
        m.iter()
            .any(|l| l.message.contains("dt_explicit") && l.message.contains("1e7")),
        "{m:?}"
    );
    assert_eq!(f.get(22).1, 5.0); // v1 as it started: 10 m/s at 30 deg
}

/// Regression (libFuzzer): k_n = 5.6e-309 is in its range (0, inf), but k_t/k_n overflows:
/// w = inf and R_et_stick = NaN. Such combinations are refused at initialization.
#[test]
fn stiffness_combinations_outside_the_floating_point_range_are_refused() {
    for (vr, value, what) in [
        (2u32, 5.562684646268003e-309, "k_t/k_n"),
        (3, 1e-300, "k_t/k_n"),
        (1, 1e300, "k/m"),
    ] {
        let name = format!("stiffness-{vr}");
        let f = Fmu::new(&name);
        assert_eq!(f.set(vr, value), OK);
        if vr == 1 {
            assert_eq!(f.set(2, 1e-20), OK);
            assert_eq!(f.set(3, 1e-20), OK);
        }
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
        assert_eq!(
            unsafe { fmi2ExitInitializationMode(f.c) },
            ERROR,
            "vr {vr} = {value}"
        );
        let m = messages_for(&name);
        assert!(m.iter().any(|l| l.message.contains(what)), "{m:?}");
    }
}

/// Regression (libFuzzer timeout): one fmi2DoStep of 1e300 s on a contact that never
/// ends and never slips, but that the fast path cannot prove so (pressed to twice its
/// static depth; an undamped spring oscillating below the cap), made root isolation walk
/// ~1e300 oscillations. With no event within 1e7 periods the step is discarded at once.
#[test]
fn a_contact_step_over_too_many_periods_is_discarded_at_once() {
    let f = Fmu::new("periods");
    let x3 = -2.0 * 9.81 / 1e6;
    for (vr, v) in [
        (9u32, 9.81),
        (21, x3),
        (22, 1e-3),
        (23, 0.0),
        (5, 0.0),
        (8, 0.3),
    ] {
        assert_eq!(f.set(vr, v), OK, "vr {vr}");
    }
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    let start = std::time::Instant::now();
    assert_eq!(f.step(0.0, 1e300), DISCARD);
    // A guard against the hang (the step never returned), not a timing: it takes
    // milliseconds natively and seconds under valgrind, more on a loaded machine.
    assert!(start.elapsed().as_secs_f64() < 120.0);
    let m = messages_for("periods");
    assert!(
        m.iter().any(|l| l.message.contains("oscillation periods")),
        "{m:?}"
    );
    assert_eq!(f.get(21), (OK, x3), "the state is kept");
    // A long step over an impact that ends is not refused: the ball flies on.
    let g = Fmu::initialized("periods-impact");
    assert_eq!(g.step(0.0, 1e300), OK);
}

/// libFuzzer (a timeout): a grazing contact whose state the floating-point numbers cannot
/// follow (no gravity; R_en, slope and friction angle below 1e-264; after 0.1 s the depth
/// is 4e-45 m and the tangential state subnormal) had an event refused again and again,
/// each time a tick later, for ever. More than `exact::MAX_REFUSED_EVENTS` refusals in one
/// step are a discard, the state kept. The first such input, g = 1e300 m/s2 against a
/// friction cap of mu = 2.6e-57, no longer gets there: its refusals came from a root
/// search whose bounds had overflowed (`signal::norm`); its step is now discarded because
/// the state overflows, the state kept as well.
#[test]
fn a_contact_that_refuses_its_events_for_ever_is_discarded() {
    let f = Fmu::new("refusals");
    let tiny = 5.562684646268003e-309;
    for (vr, v) in [
        (9u32, 0.0),
        (4, tiny),
        (10, tiny),
        (8, 8.313805000061395e-275),
        (21, 0.0),
        (22, tiny),
        (23, -8.660254037844386),
    ] {
        assert_eq!(f.set(vr, v), OK, "vr {vr}");
    }
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    assert_eq!(f.step(0.0, 0.2), DISCARD);
    let m = messages_for("refusals");
    assert!(
        m.iter()
            .any(|l| l.message.contains("cannot be resolved: 33 events refused")),
        "{m:?}"
    );
    assert_eq!(f.get(23), (OK, -8.660254037844386), "the state is kept");
    assert_eq!(f.get(0), (OK, 0.0), "at the last successful time");

    let g = Fmu::new("overflows");
    for (vr, v) in [
        (9u32, 1e300),
        (8, 2.575728387469331e-57),
        (10, 8.313805000061395e-275),
    ] {
        assert_eq!(g.set(vr, v), OK, "vr {vr}");
    }
    assert_eq!(unsafe { fmi2EnterInitializationMode(g.c) }, OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(g.c) }, OK);
    let (_, v3) = g.get(23);
    assert_eq!(g.step(0.0, 1e-4), DISCARD);
    let m = messages_for("overflows");
    assert!(
        m.iter()
            .any(|l| l.message.contains("overflowed the floating-point range")),
        "{m:?}"
    );
    assert_eq!(g.get(23), (OK, v3), "the state is kept");
    assert_eq!(g.get(0), (OK, 0.0), "at the last successful time");
}

/// The quick paths of `fmi2DoStep` and `fmi2GetReal` (the common step and the per-step
/// read of the states, in code that makes no call) give what the full paths give, bit for
/// bit: an instance logging every call (logAll, which always takes the full path) and one
/// that does not, stepped alike through flight, impacts, slip and stick, with the step size
/// and the force changed on the way; mixed and unknown references take the full path, and
/// an unknown one leaves the output untouched.
// Over 80 lines: the scenarios and the comparison of the two paths belong together.
#[test]
fn quick_paths_give_what_the_full_paths_give() {
    // 10 kg on a slope (k_n = 1e6 N/m): dropped from 0.2 m onto 25 deg with phi = 0.3
    // rad, it bounces and slips down for good (tan 0.3 < tan 25 deg); the C-ABI
    // benchmark's steady slide down 40 deg and settling on 20 deg (phi = 0.6 rad, from
    // the normal equilibrium), whose steps carry their proofs.
    let start = |name: &str, log_all: bool, (theta_deg, phi, x3, v1): (f64, f64, f64, f64)| {
        // `Fmu::new` instantiates with loggingOn, which logs every call.
        let f = Fmu::new(name);
        let cats = [c"logAll".as_ptr()];
        let on = c_int::from(log_all);
        assert_eq!(
            unsafe { fmi2SetDebugLogging(f.c, on, 1, cats.as_ptr()) },
            OK
        );
        for (vr, v) in [
            (1, 10.0),
            (2, 1e6),
            (3, 3e5),
            (4, 0.5),
            (5, 0.3),
            (8, phi),
            (9, 9.81),
            (10, theta_deg.to_radians()),
            (20, 0.0),
            (21, x3),
            (22, v1),
            (23, 0.0),
        ] {
            assert_eq!(f.set(vr, v), OK, "vr {vr}");
        }
        assert_eq!(unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) }, OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
        f
    };
    let read = |f: &Fmu, vrs: &[u32]| {
        let mut out = vec![f64::NAN; vrs.len()];
        let status = unsafe { fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        let mut last = f64::NAN;
        assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut last) }, OK);
        out.push(last);
        (status, out.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
    };
    let mut phases = std::collections::BTreeSet::new();
    let pressed = |theta_deg: f64| -10.0 * 9.81 * f64::cos(theta_deg.to_radians()) / 1e6;
    let scenarios = [
        (25.0, 0.3, 0.2, 0.5),
        (40.0, 0.6, pressed(40.0), 1.0),
        (20.0, 0.6, pressed(20.0), 0.0),
    ];
    for scenario in scenarios {
        let full = start("full paths", true, scenario);
        let quick = start("quick paths", false, scenario);
        let mut t = 0.0;
        for k in 0..6000 {
            let h = if k % 1000 < 500 { 1e-4 } else { 3e-4 };
            if k == 3000 {
                // A push along the slope: the force's terms and the proofs are made again.
                for f in [&full, &quick] {
                    assert_eq!(f.set(30, 5.0), OK);
                }
            }
            assert_eq!(full.step(t, h), OK);
            assert_eq!(quick.step(t, h), OK);
            t += h;
            for vrs in [&[20, 21, 22, 23][..], &[23, 20], &[20, 42, 21], &[0, 54]] {
                assert_eq!(read(&full, vrs), read(&quick, vrs), "step {k}, {vrs:?}");
            }
            let mut phase = null();
            assert_eq!(unsafe { fmi2GetString(quick.c, &56, 1, &mut phase) }, OK);
            phases.insert(
                unsafe { CStr::from_ptr(phase) }
                    .to_string_lossy()
                    .into_owned(),
            );
        }
        // A step at the wrong time takes the full path and is refused with its message.
        assert_eq!(quick.step(t + 1.0, 1e-4), ERROR);
        assert!(last_message("quick paths").contains("currentCommunicationPoint"));
    }
    assert!(
        ["flight", "slip", "stick"]
            .iter()
            .all(|p| phases.contains(*p)),
        "{phases:?}"
    );
    // An unknown reference among stored ones: refused, the output untouched.
    let fresh = start("quick paths, a fresh instance", false, scenarios[0]);
    let mut out = [7.0; 3];
    let vrs = [20, 99, 21];
    assert_eq!(
        unsafe { fmi2GetReal(fresh.c, vrs.as_ptr(), 3, out.as_mut_ptr()) },
        ERROR
    );
    assert_eq!(out, [7.0; 3]);
    assert!(last_message("quick paths, a fresh instance").contains("99"));
}

/// A message longer than the old 320-byte logger buffer (the refusal of R_en under
/// separation = force, with its two ways out) reaches the master whole.
#[test]
fn long_messages_reach_the_master_whole() {
    use point_mass_impact::fmi::checks::check_parameters;
    use point_mass_impact::fmi::data::InstanceData;
    use point_mass_impact::model::{NormalDamping, Parameters, Separation};
    let params = Parameters {
        normal_restitution: 0.123456789012345,
        separation: Separation::Force,
        normal_damping: NormalDamping::Restitution,
        ..Parameters::default()
    };
    let mut data = InstanceData::default();
    data.params = params;
    let expected = check_parameters(&data).expect_err("refused").to_string();
    let expected = format!("fmi2ExitInitializationMode: {expected}");
    assert!(expected.len() > 320, "{} bytes: {expected}", expected.len());
    let f = Fmu::new("long-message");
    let (r_en, separation) = (4u32, 11u32);
    assert_eq!(f.set(r_en, 0.123456789012345), OK);
    assert_eq!(unsafe { fmi2SetInteger(f.c, &separation, 1, &2) }, OK);
    unsafe {
        fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(f.c);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
    }
    let message = last_message("long-message");
    assert_eq!(message, expected);
}
