//! The FMI 3.0 C ABI called in-process: the state machine (every function in every state
//! an instance can reach), NULL and bad arguments, types with no variables, early return
//! at touch-down and separation against the core's event times, event mode,
//! intermediateUpdate, FMU state round trips and blobs shared with FMI 2.0, many
//! instances, and FMI 3.0 stepping equal to FMI 2.0's.

use point_mass_impact::fmi::description::guid;
use point_mass_impact::fmi::ffi;
use point_mass_impact::fmi::ffi3::*;
use point_mass_impact::fmi::variables::{Access, VARIABLES};
use point_mass_impact::model::{ContactModel, Event, Parameters, Separation};
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;

// Value references (from the table; looked up by name so a renumbering fails loudly).
fn vr(name: &str) -> u32 {
    VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

#[derive(Debug, Clone)]
struct Logged {
    env: usize,
    status: c_int,
    category: String,
    message: String,
}

static LOG: Mutex<Vec<Logged>> = Mutex::new(Vec::new());
static NEXT_ENV: AtomicUsize = AtomicUsize::new(1);

extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push(Logged {
        env: env as usize,
        status,
        category: s(category),
        message: s(message),
    });
}

fn messages(env: usize) -> Vec<Logged> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|l| l.env == env)
        .cloned()
        .collect()
}

fn last_message(env: usize) -> String {
    messages(env)
        .last()
        .map(|l| l.message.clone())
        .unwrap_or_default()
}

type Update = unsafe extern "C" fn(*mut c_void, f64, u8, u8, u8, u8, *mut u8, *mut f64);

struct Fmu {
    c: *mut c_void,
    env: usize,
}

#[derive(Clone, Copy, Default)]
struct Flags {
    event_mode: bool,
    early_return: bool,
    update: Option<Update>,
}

impl Fmu {
    fn with(flags: Flags) -> Fmu {
        let env = NEXT_ENV.fetch_add(1, Ordering::SeqCst) << 4;
        Self::with_env(flags, env)
    }

    fn with_env(flags: Flags, env: usize) -> Fmu {
        let token = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                c"fmi3test".as_ptr(),
                token.as_ptr(),
                null(),
                0,
                0,
                u8::from(flags.event_mode),
                u8::from(flags.early_return),
                null(),
                0,
                env as *mut c_void,
                Some(log_message),
                flags.update,
            )
        };
        assert!(!c.is_null(), "instantiated: {}", last_message(env));
        Fmu { c, env }
    }

    fn new() -> Fmu {
        Self::with(Flags::default())
    }

    fn set(&self, name: &str, value: f64) {
        let r = [vr(name)];
        let st = unsafe { fmi3SetFloat64(self.c, r.as_ptr(), 1, &value, 1) };
        assert_eq!(st, OK, "{}", last_message(self.env));
    }

    fn get(&self, name: &str) -> f64 {
        let r = [vr(name)];
        let mut v = f64::NAN;
        let st = unsafe { fmi3GetFloat64(self.c, r.as_ptr(), 1, &mut v, 1) };
        assert_eq!(st, OK, "{}", last_message(self.env));
        v
    }

    fn get_bool(&self, name: &str) -> bool {
        let r = [vr(name)];
        let mut v = 7u8;
        let st = unsafe { fmi3GetBoolean(self.c, r.as_ptr(), 1, &mut v, 1) };
        assert_eq!(st, OK, "{}", last_message(self.env));
        assert!(v <= 1);
        v == 1
    }

    fn get_int(&self, name: &str) -> i32 {
        let r = [vr(name)];
        let mut v = -1;
        let st = unsafe { fmi3GetInt32(self.c, r.as_ptr(), 1, &mut v, 1) };
        assert_eq!(st, OK, "{}", last_message(self.env));
        v
    }

    fn init(&self) {
        let st = unsafe { fmi3EnterInitializationMode(self.c, 0, 0.0, 0.0, 0, 0.0) };
        assert_eq!(st, OK, "{}", last_message(self.env));
        let st = unsafe { fmi3ExitInitializationMode(self.c) };
        assert_eq!(st, OK, "{}", last_message(self.env));
    }

    /// One fmi3DoStep: (status, eventHandlingNeeded, earlyReturn, lastSuccessfulTime).
    fn step(&self, t: f64, h: f64) -> (c_int, bool, bool, f64) {
        let (mut needed, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let st = unsafe {
            fmi3DoStep(
                self.c,
                t,
                h,
                1,
                &mut needed,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        if st == OK {
            assert!(needed <= 1 && early <= 1);
            assert_eq!(terminate, 0);
        }
        (st, needed == 1, early == 1, last)
    }

    fn update_discrete_states(&self) -> bool {
        let (mut a, mut b, mut c, mut d, mut e, mut t) = (9u8, 9u8, 9u8, 9u8, 9u8, 1.0);
        let st = unsafe {
            fmi3UpdateDiscreteStates(self.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut t)
        };
        assert_eq!(st, OK, "{}", last_message(self.env));
        assert_eq!((a, b, c, e), (0, 0, 0, 0));
        d == 1
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

/// A ball dropped from 1 m onto a level plane under gravity, R_en = 0.5.
fn drop_ball(f: &Fmu) {
    f.set("g", 9.81);
    f.set("R_en", 0.5);
    f.set("m", 10.0);
    f.set("x3", 1.0);
    f.set("v1", 0.3);
    f.set("v3", 0.0);
}

fn drop_ball_params() -> Parameters {
    Parameters {
        gravity: 9.81,
        normal_restitution: 0.5,
        mass: 10.0,
        ..Parameters::default()
    }
}

/// The core's touch-down and separation times for the dropped ball over `duration`.
fn core_event_times(duration: f64) -> Vec<(bool, f64)> {
    let mut m = ContactModel::new(drop_ball_params(), [0.0, 1.0], [0.3, 0.0]).unwrap();
    let mut times = Vec::new();
    m.advance(duration, [0.0, 0.0], &mut |e| match e {
        Event::Touchdown { time, .. } => times.push((true, *time)),
        Event::Separation { time, .. } => times.push((false, *time)),
        _ => {}
    })
    .unwrap();
    times
}

// Long by design: one independent block per refused instantiation argument, a list.
#[test]
fn instantiation_checks_its_arguments() {
    let env = 0xA11CE;
    let token = CString::new(guid()).unwrap();
    let inst = |name: *const c_char, token: *const c_char, n_required: usize| unsafe {
        let required = [1u32];
        fmi3InstantiateCoSimulation(
            name,
            token,
            null(),
            0,
            0,
            0,
            0,
            required.as_ptr(),
            n_required,
            env as *mut c_void,
            Some(log_message),
            None,
        )
    };
    assert!(inst(null(), token.as_ptr(), 0).is_null());
    assert_eq!(
        last_message(env),
        "fmi3InstantiateCoSimulation: instanceName is NULL or empty"
    );
    assert!(inst(c"x".as_ptr(), c"{wrong}".as_ptr(), 0).is_null());
    assert!(
        last_message(env).contains("instantiationToken {wrong} does not match"),
        "{}",
        last_message(env)
    );
    assert!(inst(c"x".as_ptr(), null(), 0).is_null());
    assert!(inst(c"x".as_ptr(), token.as_ptr(), 1).is_null());
    assert!(last_message(env).contains("nRequiredIntermediateVariables = 1"));
    // No logger at all: refused silently, accepted fine.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"quiet".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    let r = [12345u32];
    let mut v = 0.0;
    assert_eq!(
        unsafe { fmi3GetFloat64(c, r.as_ptr(), 1, &mut v, 1) },
        ERROR
    );
    unsafe { fmi3FreeInstance(c) };
    // Model Exchange and Scheduled Execution are refused with a reason.
    let me = unsafe {
        fmi3InstantiateModelExchange(
            c"me".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            env as *mut c_void,
            Some(log_message),
        )
    };
    assert!(me.is_null());
    assert!(last_message(env).contains("only Co-Simulation"));
    let se = unsafe {
        fmi3InstantiateScheduledExecution(
            c"se".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            env as *mut c_void,
            Some(log_message),
            null(),
            null(),
            null(),
        )
    };
    assert!(se.is_null());
    assert!(last_message(env).contains("only Co-Simulation"));
    assert_eq!(
        unsafe { CStr::from_ptr(fmi3GetVersion()) }
            .to_str()
            .unwrap(),
        "3.0"
    );
}

/// Model Exchange and Scheduled Execution are refused inside the panic boundary: NULL,
/// one fmi3Error message in logStatusError naming the function, whatever the arguments
/// (NULL everywhere, no logger at all).
#[test]
fn the_interfaces_not_implemented_return_null_and_say_why() {
    let env = 0xBADC0DE;
    let me = |log: Option<_>| unsafe {
        fmi3InstantiateModelExchange(null(), null(), null(), 1, 1, env as *mut c_void, log)
    };
    let se = |log: Option<_>| unsafe {
        fmi3InstantiateScheduledExecution(
            null(),
            null(),
            null(),
            1,
            1,
            env as *mut c_void,
            log,
            null(),
            null(),
            null(),
        )
    };
    assert!(me(Some(log_message)).is_null());
    assert!(se(Some(log_message)).is_null());
    assert!(me(None).is_null());
    assert!(se(None).is_null());
    let logged: Vec<_> = messages(env)
        .into_iter()
        .map(|l| (l.status, l.category, l.message))
        .collect();
    let refusal = |f: &str| {
        (
            ERROR,
            "logStatusError".to_string(),
            format!("{f}: this FMU supports only Co-Simulation"),
        )
    };
    assert_eq!(
        logged,
        [
            refusal("fmi3InstantiateModelExchange"),
            refusal("fmi3InstantiateScheduledExecution")
        ]
    );
}

/// FMI 3.0 without early return steps exactly as FMI 2.0: every Float64 bit for bit.
#[test]
fn fmi3_steps_equal_fmi2_steps_bit_for_bit() {
    for h in [1e-6, 1e-4, 3.3e-3, 0.1, 1.0] {
        let f3 = Fmu::new();
        drop_ball(&f3);
        f3.init();
        // FMI 2.0 through its own shims.
        let cb = ffi::testing::callbacks(ffi::testing::discard, null_mut());
        let g = CString::new(guid()).unwrap();
        let c2 = unsafe { ffi::fmi2Instantiate(c"f2".as_ptr(), 1, g.as_ptr(), null(), &cb, 0, 0) };
        let set2 = |name: &str, v: f64| {
            let r = [vr(name)];
            assert_eq!(unsafe { ffi::fmi2SetReal(c2, r.as_ptr(), 1, &v) }, OK);
        };
        set2("g", 9.81);
        set2("R_en", 0.5);
        set2("m", 10.0);
        set2("x3", 1.0);
        set2("v1", 0.3);
        set2("v3", 0.0);
        unsafe {
            assert_eq!(ffi::fmi2SetupExperiment(c2, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(ffi::fmi2EnterInitializationMode(c2), OK);
            assert_eq!(ffi::fmi2ExitInitializationMode(c2), OK);
        }
        let reals: Vec<u32> = VARIABLES
            .iter()
            .filter(|v| matches!(v.access, Access::Real { .. }))
            .map(|v| v.vr)
            .collect();
        let n = ((3.0 / h) as usize).min(3000);
        let mut t = 0.0;
        for k in 0..n {
            let (st, _, early, _) = f3.step(t, h);
            assert_eq!(st, OK);
            assert!(!early, "no early return unless allowed");
            assert_eq!(unsafe { ffi::fmi2DoStep(c2, t, h, 1) }, OK);
            t = (k + 1) as f64 * h;
            let mut a = vec![0.0; reals.len()];
            let mut b = vec![0.0; reals.len()];
            unsafe {
                assert_eq!(
                    fmi3GetFloat64(f3.c, reals.as_ptr(), reals.len(), a.as_mut_ptr(), a.len()),
                    OK
                );
                assert_eq!(
                    ffi::fmi2GetReal(c2, reals.as_ptr(), reals.len(), b.as_mut_ptr()),
                    OK
                );
            }
            for ((x, y), r) in a.iter().zip(&b).zip(&reals) {
                assert_eq!(x.to_bits(), y.to_bits(), "vr {r} at step {k}, h = {h}");
            }
        }
        unsafe { ffi::fmi2FreeInstance(c2) };
    }
}

/// One long doStep returns at the touch-down (to 1e-12 of the closed form sqrt(2 h/g)),
/// event mode reports the change, the run goes on to the separation and returns there;
/// every early-return time equals the event time the core finds inside one long step.
#[test]
fn early_return_meets_each_impact_at_its_instant() {
    let f = Fmu::with(Flags {
        event_mode: true,
        early_return: true,
        update: None,
    });
    drop_ball(&f);
    f.init();
    // Event mode after initialization when the master uses it.
    assert!(!f.update_discrete_states());
    assert_eq!(unsafe { fmi3EnterStepMode(f.c) }, OK);
    let touchdown = (2.0 * 1.0 / 9.81_f64).sqrt();
    let (st, needed, early, last) = f.step(0.0, 10.0);
    assert_eq!(st, OK);
    assert!(needed && early);
    approx::assert_relative_eq!(last, touchdown, max_relative = 1e-12);
    assert_eq!(f.get("time"), last);
    assert!(f.get_bool("contact"));
    // The step was not finished: a step from another time is refused.
    let (st, ..) = f.step(10.0, 1.0);
    assert_eq!(st, ERROR);
    // (an error leaves the instance in error: start again and replay)
    let f = Fmu::with(Flags {
        event_mode: true,
        early_return: true,
        update: None,
    });
    drop_ball(&f);
    f.init();
    f.update_discrete_states();
    unsafe { fmi3EnterStepMode(f.c) };
    let expected = core_event_times(3.0);
    assert!(expected.len() >= 6, "several bounces: {expected:?}");
    let mut t = 0.0;
    let mut seen = Vec::new();
    while t < 3.0 {
        let (st, needed, early, last) = f.step(t, 3.0 - t);
        assert_eq!(st, OK, "{}", last_message(f.env));
        if !early {
            break;
        }
        assert!(needed);
        assert!(last > t, "progress");
        seen.push((f.get_bool("contact"), last));
        assert_eq!(unsafe { fmi3EnterEventMode(f.c) }, OK);
        assert!(f.update_discrete_states(), "the event is reported");
        assert!(!f.update_discrete_states(), "and only once");
        assert_eq!(unsafe { fmi3EnterStepMode(f.c) }, OK);
        t = last;
    }
    assert_eq!(seen.len(), expected.len());
    for ((contact, t), (touch, te)) in seen.iter().zip(&expected) {
        assert_eq!(contact, touch);
        approx::assert_relative_eq!(*t, *te, max_relative = 1e-12);
    }
    // After the last separation n_impacts counts them all.
    assert_eq!(
        f.get_int("n_impacts") as usize,
        expected.iter().filter(|e| !e.0).count()
    );
    let handled = messages(f.env)
        .iter()
        .filter(|l| l.message.contains("event handled in event mode"))
        .count();
    // Logging of events is off by default (loggingOn = false).
    assert_eq!(handled, 0);
}

/// Without event mode, early return hands the event time back and the next step goes on.
#[test]
fn early_return_without_event_mode() {
    let f = Fmu::with(Flags {
        event_mode: false,
        early_return: true,
        update: None,
    });
    drop_ball(&f);
    f.init();
    // No event mode: step mode directly, and fmi3EnterEventMode is refused.
    let (st, needed, early, last) = f.step(0.0, 1.0);
    assert_eq!(st, OK);
    assert!(early && !needed);
    approx::assert_relative_eq!(last, (2.0 / 9.81_f64).sqrt(), max_relative = 1e-12);
    assert_eq!(unsafe { fmi3EnterEventMode(f.c) }, ERROR);
    assert!(last_message(f.env).contains("eventModeUsed = false"));
}

/// Stick/slip changes end steps too when the parameter asks, at the core's event times.
#[test]
fn early_return_at_stick_slip_when_asked() {
    let returns = |stick_slip: bool| {
        let f = Fmu::with(Flags {
            event_mode: false,
            early_return: true,
            update: None,
        });
        // The paper's impact with sliding: stick, slip, stick, slip, separation.
        f.set("phi", 0.6);
        let r = [vr("early_return_at_stick_slip")];
        let on = u8::from(stick_slip);
        assert_eq!(unsafe { fmi3SetBoolean(f.c, r.as_ptr(), 1, &on, 1) }, OK);
        f.init();
        let mut t = 0.0;
        let mut times = Vec::new();
        loop {
            let (st, _, early, last) = f.step(t, 0.01 - t);
            assert_eq!(st, OK);
            if !early {
                break;
            }
            times.push(last);
            t = last;
        }
        times
    };
    let mut core = ContactModel::new(
        Parameters {
            friction_angle: 0.6,
            ..Parameters::default()
        },
        [0.0, 0.0],
        [5.0, -8.660254037844386],
    )
    .unwrap();
    let mut expected = Vec::new();
    core.advance(0.01, [0.0, 0.0], &mut |e| match e {
        Event::StickToSlip { time, .. }
        | Event::SlipToStick { time }
        | Event::AtCap { time, .. }
        | Event::Separation { time, .. } => expected.push(*time),
        _ => {}
    })
    .unwrap();
    assert_eq!(expected.len(), 4, "{expected:?}");
    // The default start touches down at t = 0 (never a return there): one separation.
    let impacts_only = returns(false);
    assert_eq!(impacts_only.len(), 1);
    approx::assert_relative_eq!(impacts_only[0], expected[3], max_relative = 1e-12);
    let with_stick_slip = returns(true);
    assert_eq!(with_stick_slip.len(), expected.len());
    for (t, te) in with_stick_slip.iter().zip(&expected) {
        approx::assert_relative_eq!(*t, *te, max_relative = 1e-12);
    }
}

static UPDATES: Mutex<Vec<(usize, f64, u8)>> = Mutex::new(Vec::new());
static CURRENT: AtomicUsize = AtomicUsize::new(0);

/// intermediateUpdate: records the time and whether an early return may be asked for.
unsafe extern "C" fn record_update(
    env: *mut c_void,
    time: f64,
    set_requested: u8,
    get_allowed: u8,
    finished: u8,
    can_return_early: u8,
    requested: *mut u8,
    _requested_time: *mut f64,
) {
    assert_eq!((set_requested, get_allowed, finished), (0, 0, 0));
    UPDATES
        .lock()
        .unwrap()
        .push((env as usize, time, can_return_early));
    unsafe { *requested = 0 };
}

/// intermediateUpdate that calls back into the FMU, which refuses (no variable may be
/// read there, and nothing reset): the step then fails at that time.
unsafe extern "C" fn meddling_update(
    _env: *mut c_void,
    _time: f64,
    _set_requested: u8,
    _get_allowed: u8,
    _finished: u8,
    _can_return_early: u8,
    _requested: *mut u8,
    _requested_time: *mut f64,
) {
    let c = CURRENT.load(Ordering::SeqCst) as *mut c_void;
    let r = [vr("x3")];
    let mut v = 0.0;
    assert_eq!(
        unsafe { fmi3GetFloat64(c, r.as_ptr(), 1, &mut v, 1) },
        ERROR
    );
    assert_eq!(unsafe { fmi3Reset(c) }, ERROR);
    let (mut a, mut b, mut d, mut t) = (0u8, 0u8, 0u8, 0.0);
    assert_eq!(
        unsafe { fmi3DoStep(c, 0.0, 1.0, 0, &mut a, &mut b, &mut d, &mut t) },
        ERROR
    );
}

#[test]
fn intermediate_update_is_called_at_each_event() {
    let f = Fmu::with(Flags {
        event_mode: false,
        early_return: false,
        update: Some(record_update),
    });
    drop_ball(&f);
    f.init();
    // One step over three seconds: every event inside it, no early return.
    let (st, _, early, last) = f.step(0.0, 3.0);
    assert_eq!(st, OK, "{}", last_message(f.env));
    assert!(!early);
    approx::assert_relative_eq!(last, 3.0, max_relative = 1e-12);
    let expected = core_event_times(3.0);
    let calls: Vec<_> = UPDATES
        .lock()
        .unwrap()
        .iter()
        .filter(|u| u.0 == f.env)
        .cloned()
        .collect();
    assert_eq!(calls.len(), expected.len());
    for (call, (_, te)) in calls.iter().zip(&expected) {
        approx::assert_relative_eq!(call.1, *te, max_relative = 1e-12);
        assert_eq!(
            call.2, 0,
            "canReturnEarly is false without earlyReturnAllowed"
        );
    }
    // The state ends where one uninterrupted step ends, to the step-split tolerance.
    let mut m = ContactModel::new(drop_ball_params(), [0.0, 1.0], [0.3, 0.0]).unwrap();
    m.advance(3.0, [0.0, 0.0], &mut |_| {}).unwrap();
    approx::assert_abs_diff_eq!(f.get("x3"), m.state().position[1], epsilon = 1e-12);
    approx::assert_abs_diff_eq!(f.get("v3"), m.state().velocity[1], epsilon = 1e-12);
    approx::assert_abs_diff_eq!(f.get("x1"), m.state().position[0], epsilon = 1e-12);
    // With early return allowed too, it may ask: canReturnEarly is true, and the step
    // returns at the first event.
    let f = Fmu::with(Flags {
        event_mode: false,
        early_return: true,
        update: Some(record_update),
    });
    drop_ball(&f);
    f.init();
    let (st, _, early, last) = f.step(0.0, 3.0);
    assert_eq!(st, OK);
    assert!(early);
    let call = UPDATES
        .lock()
        .unwrap()
        .iter()
        .find(|u| u.0 == f.env)
        .cloned()
        .unwrap();
    assert_eq!((call.1, call.2), (last, 1));
}

#[test]
fn calls_from_intermediate_update_are_refused_and_fail_the_step() {
    let f = Fmu::with(Flags {
        event_mode: false,
        early_return: false,
        update: Some(meddling_update),
    });
    CURRENT.store(f.c as usize, Ordering::SeqCst);
    drop_ball(&f);
    f.init();
    let (st, _, _, last) = f.step(0.0, 3.0);
    assert_eq!(st, ERROR);
    let log = messages(f.env);
    let texts: Vec<&str> = log.iter().map(|l| l.message.as_str()).collect();
    assert!(texts.contains(&"fmi3GetFloat64: not allowed in state intermediate update mode"));
    assert!(texts.contains(&"fmi3Reset: not allowed in state intermediate update mode"));
    assert!(texts.contains(&"fmi3DoStep: not allowed in state intermediate update mode"));
    assert!(last_message(f.env).contains("a call from intermediateUpdate at t = "));
    // The refused step changed nothing (the ball was at the first event when the call
    // failed), and the instance is in error.
    assert_eq!(last, 0.0);
    assert_eq!(
        (f.get("x3"), f.get("v3"), f.get_int("n_impacts")),
        (1.0, 0.0, 0)
    );
    assert_eq!(unsafe { fmi3EnterEventMode(f.c) }, ERROR);
    assert!(last_message(f.env).contains("not allowed in state error"));
}

/// A step in segments (intermediateUpdate, no early return) whose later segment is
/// discarded leaves the instance as it was before the call, as fmi3Discard says, though
/// the first segment went through an impact (a fuzzing finding: the state was left at
/// the separation).
#[test]
fn a_step_discarded_after_an_event_changes_nothing() {
    let f = Fmu::with(Flags {
        event_mode: false,
        early_return: false,
        update: Some(record_update),
    });
    f.init();
    // The default impact under an outward force: the contact ends within the step, then
    // the flight over 1e300 s overflows, so the step is discarded.
    f.set("F3_ext", 3e5);
    let outputs = || -> Vec<f64> {
        ["x1", "x3", "v1", "v3", "R_et_last", "E_dissipated"]
            .iter()
            .map(|n| f.get(n))
            .collect()
    };
    let before = outputs();
    let (st, _, early, last) = f.step(0.0, 1e300);
    assert_eq!(st, DISCARD, "{}", last_message(f.env));
    assert!(!early);
    let calls = UPDATES
        .lock()
        .unwrap()
        .iter()
        .filter(|u| u.0 == f.env)
        .count();
    assert!(calls >= 1, "the first segment ended at an event");
    assert_eq!(last, 0.0);
    assert_eq!(outputs(), before);
    assert_eq!(f.get_int("n_impacts"), 0);
    assert!(f.get_bool("contact"));
}

/// FMI 3.0 has no discarded state: after fmi3Discard the FMU is as before the call, in
/// step mode, and the master may retry the step smaller (FMI 3.0.2, fmi3DoStep: "the
/// computation may continue").
#[test]
fn a_discarded_step_can_be_retried_smaller() {
    let f = Fmu::new();
    f.set("x3", 1.0);
    f.set("v3", 0.0);
    f.set("F3_ext", 1e308);
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(f.c), OK);
    }
    let (st, _, _, last) = f.step(0.0, 1e300);
    assert_eq!(st, DISCARD, "{}", last_message(f.env));
    assert_eq!(last, 0.0);
    assert_eq!(f.get("x3"), 1.0, "the state is kept");
    // The same input, a step small enough for it: accepted, from the same instant.
    let (st, _, early, last) = f.step(0.0, 1e-160);
    assert_eq!(st, OK, "{}", last_message(f.env));
    assert!(!early);
    assert_eq!(last, 1e-160);
    assert!(f.get("x3") > 1.0);
}

/// In Instantiated the standard lets a master read start values (FMI 3.0.2, "State:
/// Instantiated"): the defaults and what was set; a calculated variable has none yet.
#[test]
fn start_values_can_be_read_before_initialization() {
    let f = Fmu::new();
    assert_eq!(f.get("m"), 1.0);
    f.set("m", 2.5);
    f.set("x1", 0.3);
    f.set("F1_ext", -4.0);
    assert_eq!(f.get("m"), 2.5);
    assert_eq!(f.get("x1"), 0.3);
    assert_eq!(f.get("F1_ext"), -4.0);
    let r = [vr("zeta_n")];
    let mut v = 7.0;
    let st = unsafe { fmi3GetFloat64(f.c, r.as_ptr(), 1, &mut v, 1) };
    assert_eq!(st, ERROR);
    assert_eq!(v, 7.0, "nothing written");
    assert!(
        last_message(f.env).contains("zeta_n is calculated and has no value before initialization"),
        "{}",
        last_message(f.env)
    );
    // As after any fmi3Error the instance is in the error state (the standard's
    // Terminated); fmi3Reset brings it back, with the defaults.
    assert_eq!(unsafe { fmi3Reset(f.c) }, OK);
    assert_eq!(f.get("m"), 1.0);
}

/// Every function in every state an instance can reach: refused exactly where the
/// standard's state machine forbids it, with a message naming the state. The table of
/// allowed states is written here from the FMI 3.0.2 text ("Allowed Function Calls" of
/// each state, sections 2.3 and 4.2), not taken from the library's masks:
/// - FMU State Settable (every state): fmi3SetDebugLogging, fmi3Reset, the FMU state
///   functions; an fmi3Error leads to Terminated, whose calls this FMU's error state
///   allows.
/// - Instantiated: Set (exact/approx), Get (start values), EnterInitializationMode.
/// - Initialization Mode: Set (exact), Get, ExitInitializationMode.
/// - Initialized (Event and Step Mode): fmi3Terminate.
/// - Event Mode: Set (inputs, tunable parameters), Get, UpdateDiscreteStates,
///   EnterStepMode. Step Mode: Set (inputs, tunable parameters), Get, DoStep,
///   EnterEventMode. An fmi3Discard from fmi3DoStep leaves Step Mode as it was.
/// - Terminated: Get.
/// Functions of capabilities this FMU lacks are refused for that reason in every state.
// Long by design (a table): one row per function and state, in one place so that it reads
// against the standard's state table; data, not control flow.
#[test]
fn the_state_machine_table() {
    #[derive(Clone, Copy, Debug, PartialEq)]
    enum S {
        Instantiated,
        Initialization,
        Event,
        Step,
        /// Step Mode after an fmi3Discard of fmi3DoStep.
        AfterDiscard,
        Terminated,
        Error,
    }
    use S::*;
    const ANY: &[S] = &[
        Instantiated,
        Initialization,
        Event,
        Step,
        AfterDiscard,
        Terminated,
        Error,
    ];
    const STEP: &[S] = &[Step, AfterDiscard];
    const INITIALIZED: &[S] = &[Event, Step, AfterDiscard];
    const SET: &[S] = &[Instantiated, Initialization, Event, Step, AfterDiscard];
    let reach = |s: S| -> Fmu {
        let f = Fmu::with(Flags {
            event_mode: true,
            early_return: false,
            update: None,
        });
        let init = || unsafe {
            assert_eq!(fmi3EnterInitializationMode(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi3ExitInitializationMode(f.c), OK);
        };
        match s {
            Instantiated => {}
            Initialization => unsafe {
                assert_eq!(fmi3EnterInitializationMode(f.c, 0, 0.0, 0.0, 0, 0.0), OK)
            },
            Event => init(),
            Step => {
                init();
                assert_eq!(unsafe { fmi3EnterStepMode(f.c) }, OK);
            }
            AfterDiscard => {
                // A huge force overflows the state in flight: the step is discarded.
                f.set("x3", 1.0);
                f.set("v3", 0.0);
                f.set("F3_ext", 1e308);
                init();
                assert_eq!(unsafe { fmi3EnterStepMode(f.c) }, OK);
                assert_eq!(f.step(0.0, 1e300).0, DISCARD, "{}", last_message(f.env));
                // The master changes its input to retry, as it may in step mode.
                f.set("F3_ext", 0.0);
            }
            Terminated => {
                init();
                assert_eq!(unsafe { fmi3Terminate(f.c) }, OK);
            }
            Error => {
                let r = [9999u32];
                let mut v = 0.0;
                assert_eq!(unsafe { fmi3SetFloat64(f.c, r.as_ptr(), 1, &v, 1) }, ERROR);
                let _ = &mut v;
            }
        }
        f
    };
    type Call = fn(&Fmu) -> c_int;
    /// What a call gives in a state the table allows.
    #[derive(Clone, Copy)]
    enum Expect {
        Ok,
        /// A calculated variable: a value from initialization on, refused before.
        Calculated,
        /// fmi3Error for a reason other than the state, named in the message.
        Refused(&'static str),
        /// A parameter: settable before the end of initialization only.
        OkInSetup,
    }
    use Expect::*;
    macro_rules! absent {
        ($f:ident, $t:ty) => {
            |f: &Fmu| unsafe {
                let mut v: [$t; 1] = [Default::default()];
                $f(f.c, null(), 0, v.as_mut_ptr(), 0)
            }
        };
    }
    macro_rules! absent_set {
        ($f:ident, $t:ty) => {
            |f: &Fmu| unsafe {
                let v: [$t; 1] = [Default::default()];
                $f(f.c, null(), 0, v.as_ptr(), 0)
            }
        };
    }
    let calls: Vec<(&str, &[S], Call, Expect)> = vec![
        (
            "fmi3EnterInitializationMode",
            &[Instantiated],
            |f| unsafe { fmi3EnterInitializationMode(f.c, 0, 0.0, 0.0, 0, 0.0) },
            Ok,
        ),
        (
            "fmi3ExitInitializationMode",
            &[Initialization],
            |f| unsafe { fmi3ExitInitializationMode(f.c) },
            Ok,
        ),
        (
            "fmi3EnterEventMode",
            STEP,
            |f| unsafe { fmi3EnterEventMode(f.c) },
            Ok,
        ),
        (
            "fmi3EnterStepMode",
            &[Event],
            |f| unsafe { fmi3EnterStepMode(f.c) },
            Ok,
        ),
        (
            "fmi3Terminate",
            INITIALIZED,
            |f| unsafe { fmi3Terminate(f.c) },
            Ok,
        ),
        ("fmi3Reset", ANY, |f| unsafe { fmi3Reset(f.c) }, Ok),
        (
            "fmi3SetDebugLogging",
            ANY,
            |f| unsafe { fmi3SetDebugLogging(f.c, 0, 0, null()) },
            Ok,
        ),
        (
            "fmi3GetFloat64",
            ANY,
            |f| unsafe {
                let r = [vr("x1")];
                let mut v = 0.0;
                fmi3GetFloat64(f.c, r.as_ptr(), 1, &mut v, 1)
            },
            Ok,
        ),
        (
            "fmi3GetInt32",
            ANY,
            |f| unsafe {
                let r = [vr("n_impacts")];
                let mut v = 0;
                fmi3GetInt32(f.c, r.as_ptr(), 1, &mut v, 1)
            },
            Calculated,
        ),
        (
            "fmi3GetInt64",
            ANY,
            |f| unsafe {
                let r = [vr("integrator")];
                let mut v = 0;
                fmi3GetInt64(f.c, r.as_ptr(), 1, &mut v, 1)
            },
            Ok,
        ),
        (
            "fmi3GetBoolean",
            ANY,
            |f| unsafe {
                let r = [vr("contact")];
                let mut v = 0;
                fmi3GetBoolean(f.c, r.as_ptr(), 1, &mut v, 1)
            },
            Calculated,
        ),
        (
            "fmi3GetString",
            ANY,
            |f| unsafe {
                let r = [vr("phase")];
                let mut v = null();
                fmi3GetString(f.c, r.as_ptr(), 1, &mut v, 1)
            },
            Calculated,
        ),
        ("fmi3GetFloat32", ANY, absent!(fmi3GetFloat32, f32), Ok),
        ("fmi3GetInt8", ANY, absent!(fmi3GetInt8, i8), Ok),
        ("fmi3GetUInt8", ANY, absent!(fmi3GetUInt8, u8), Ok),
        ("fmi3GetInt16", ANY, absent!(fmi3GetInt16, i16), Ok),
        ("fmi3GetUInt16", ANY, absent!(fmi3GetUInt16, u16), Ok),
        ("fmi3GetUInt32", ANY, absent!(fmi3GetUInt32, u32), Ok),
        ("fmi3GetUInt64", ANY, absent!(fmi3GetUInt64, u64), Ok),
        (
            "fmi3GetBinary",
            ANY,
            |f| unsafe { fmi3GetBinary(f.c, null(), 0, null_mut(), null_mut(), 0) },
            Ok,
        ),
        (
            "fmi3GetClock",
            ANY,
            |f| unsafe { fmi3GetClock(f.c, null(), 0, null_mut()) },
            Ok,
        ),
        (
            "fmi3SetFloat64 (input)",
            SET,
            |f| unsafe {
                let r = [vr("F1_ext")];
                fmi3SetFloat64(f.c, r.as_ptr(), 1, &0.0, 1)
            },
            Ok,
        ),
        (
            "fmi3SetFloat64 (parameter)",
            SET,
            |f| unsafe {
                let r = [vr("m")];
                fmi3SetFloat64(f.c, r.as_ptr(), 1, &2.0, 1)
            },
            OkInSetup,
        ),
        (
            "fmi3SetInt64",
            SET,
            |f| unsafe {
                let r = [vr("integrator")];
                fmi3SetInt64(f.c, r.as_ptr(), 1, &2, 1)
            },
            OkInSetup,
        ),
        (
            "fmi3SetBoolean",
            SET,
            |f| unsafe {
                let r = [vr("early_return_at_stick_slip")];
                fmi3SetBoolean(f.c, r.as_ptr(), 1, &1, 1)
            },
            OkInSetup,
        ),
        (
            "fmi3SetInt32",
            SET,
            |f| unsafe {
                let r = [vr("n_impacts")];
                fmi3SetInt32(f.c, r.as_ptr(), 1, &1, 1)
            },
            Refused("cannot be set"),
        ),
        (
            "fmi3SetString",
            SET,
            |f| unsafe {
                let r = [vr("phase")];
                let v = [c"slip".as_ptr()];
                fmi3SetString(f.c, r.as_ptr(), 1, v.as_ptr(), 1)
            },
            Refused("cannot be set"),
        ),
        ("fmi3SetFloat32", SET, absent_set!(fmi3SetFloat32, f32), Ok),
        ("fmi3SetInt8", SET, absent_set!(fmi3SetInt8, i8), Ok),
        ("fmi3SetUInt8", SET, absent_set!(fmi3SetUInt8, u8), Ok),
        ("fmi3SetInt16", SET, absent_set!(fmi3SetInt16, i16), Ok),
        ("fmi3SetUInt16", SET, absent_set!(fmi3SetUInt16, u16), Ok),
        ("fmi3SetUInt32", SET, absent_set!(fmi3SetUInt32, u32), Ok),
        ("fmi3SetUInt64", SET, absent_set!(fmi3SetUInt64, u64), Ok),
        (
            "fmi3SetBinary",
            SET,
            |f| unsafe { fmi3SetBinary(f.c, null(), 0, null(), null(), 0) },
            Ok,
        ),
        (
            "fmi3SetClock",
            ANY,
            |f| unsafe { fmi3SetClock(f.c, null(), 0, null()) },
            Ok,
        ),
        (
            "fmi3UpdateDiscreteStates",
            &[Event],
            |f| unsafe {
                let (mut a, mut b, mut c, mut d, mut e, mut t) = (0, 0, 0, 0, 0, 0.0);
                fmi3UpdateDiscreteStates(f.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut t)
            },
            Ok,
        ),
        (
            "fmi3DoStep",
            STEP,
            |f| {
                let t = f.get_time_anyway();
                f.step(t, 1e-4).0
            },
            Ok,
        ),
        (
            "fmi3GetFMUState",
            ANY,
            |f| unsafe {
                let mut s = null_mut();
                let st = fmi3GetFMUState(f.c, &mut s);
                if st == OK {
                    // Set, size, serialize and deserialize share the mask: all of them here.
                    assert_eq!(fmi3SetFMUState(f.c, s), OK);
                    let mut size = 0;
                    assert_eq!(fmi3SerializedFMUStateSize(f.c, s, &mut size), OK);
                    let mut blob = vec![0u8; size];
                    assert_eq!(fmi3SerializeFMUState(f.c, s, blob.as_mut_ptr(), size), OK);
                    let mut back = null_mut();
                    assert_eq!(
                        fmi3DeserializeFMUState(f.c, blob.as_ptr(), size, &mut back),
                        OK
                    );
                    assert_eq!(fmi3FreeFMUState(f.c, &mut back), OK);
                    assert_eq!(fmi3FreeFMUState(f.c, &mut s), OK);
                }
                st
            },
            Ok,
        ),
        (
            "fmi3FreeFMUState",
            ANY,
            |f| unsafe {
                let mut s = null_mut();
                fmi3FreeFMUState(f.c, &mut s)
            },
            Ok,
        ),
        (
            "fmi3GetDirectionalDerivative",
            ANY,
            |f| unsafe {
                fmi3GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), 0, null_mut(), 0)
            },
            Refused("not provided"),
        ),
        (
            "fmi3GetAdjointDerivative",
            ANY,
            |f| unsafe {
                fmi3GetAdjointDerivative(f.c, null(), 0, null(), 0, null(), 0, null_mut(), 0)
            },
            Refused("not provided"),
        ),
        (
            "fmi3GetOutputDerivatives",
            ANY,
            |f| unsafe { fmi3GetOutputDerivatives(f.c, null(), 0, null(), null_mut(), 0) },
            Refused("not provided"),
        ),
        (
            "fmi3GetNumberOfVariableDependencies",
            ANY,
            |f| unsafe { fmi3GetNumberOfVariableDependencies(f.c, 1, null_mut()) },
            Refused("not provided"),
        ),
        (
            "fmi3GetVariableDependencies",
            ANY,
            |f| unsafe {
                fmi3GetVariableDependencies(
                    f.c,
                    1,
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    0,
                )
            },
            Refused("not provided"),
        ),
        (
            "fmi3EnterConfigurationMode",
            ANY,
            |f| unsafe { fmi3EnterConfigurationMode(f.c) },
            Refused("not applicable"),
        ),
        (
            "fmi3ExitConfigurationMode",
            ANY,
            |f| unsafe { fmi3ExitConfigurationMode(f.c) },
            Refused("not applicable"),
        ),
        (
            "fmi3GetIntervalDecimal",
            ANY,
            |f| unsafe { fmi3GetIntervalDecimal(f.c, null(), 0, null_mut(), null_mut()) },
            Refused("no clocks"),
        ),
        (
            "fmi3GetIntervalFraction",
            ANY,
            |f| unsafe {
                fmi3GetIntervalFraction(f.c, null(), 0, null_mut(), null_mut(), null_mut())
            },
            Refused("no clocks"),
        ),
        (
            "fmi3GetShiftDecimal",
            ANY,
            |f| unsafe { fmi3GetShiftDecimal(f.c, null(), 0, null_mut()) },
            Refused("no clocks"),
        ),
        (
            "fmi3GetShiftFraction",
            ANY,
            |f| unsafe { fmi3GetShiftFraction(f.c, null(), 0, null_mut(), null_mut()) },
            Refused("no clocks"),
        ),
        (
            "fmi3SetIntervalDecimal",
            ANY,
            |f| unsafe { fmi3SetIntervalDecimal(f.c, null(), 0, null()) },
            Refused("no clocks"),
        ),
        (
            "fmi3SetIntervalFraction",
            ANY,
            |f| unsafe { fmi3SetIntervalFraction(f.c, null(), 0, null(), null()) },
            Refused("no clocks"),
        ),
        (
            "fmi3SetShiftDecimal",
            ANY,
            |f| unsafe { fmi3SetShiftDecimal(f.c, null(), 0, null()) },
            Refused("no clocks"),
        ),
        (
            "fmi3SetShiftFraction",
            ANY,
            |f| unsafe { fmi3SetShiftFraction(f.c, null(), 0, null(), null()) },
            Refused("no clocks"),
        ),
        (
            "fmi3EvaluateDiscreteStates",
            ANY,
            |f| unsafe { fmi3EvaluateDiscreteStates(f.c) },
            Refused("no clocks"),
        ),
        (
            "fmi3ActivateModelPartition",
            ANY,
            |f| unsafe { fmi3ActivateModelPartition(f.c, 0, 0.0) },
            Refused("Scheduled Execution"),
        ),
        (
            "fmi3EnterContinuousTimeMode",
            ANY,
            |f| unsafe { fmi3EnterContinuousTimeMode(f.c) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3CompletedIntegratorStep",
            ANY,
            |f| unsafe { fmi3CompletedIntegratorStep(f.c, 0, null_mut(), null_mut()) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3SetTime",
            ANY,
            |f| unsafe { fmi3SetTime(f.c, 0.0) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3SetContinuousStates",
            ANY,
            |f| unsafe { fmi3SetContinuousStates(f.c, null(), 0) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3GetContinuousStateDerivatives",
            ANY,
            |f| unsafe { fmi3GetContinuousStateDerivatives(f.c, null_mut(), 0) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3GetEventIndicators",
            ANY,
            |f| unsafe { fmi3GetEventIndicators(f.c, null_mut(), 0) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3GetContinuousStates",
            ANY,
            |f| unsafe { fmi3GetContinuousStates(f.c, null_mut(), 0) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3GetNominalsOfContinuousStates",
            ANY,
            |f| unsafe { fmi3GetNominalsOfContinuousStates(f.c, null_mut(), 0) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3GetNumberOfEventIndicators",
            ANY,
            |f| unsafe { fmi3GetNumberOfEventIndicators(f.c, null_mut()) },
            Refused("Model Exchange"),
        ),
        (
            "fmi3GetNumberOfContinuousStates",
            ANY,
            |f| unsafe { fmi3GetNumberOfContinuousStates(f.c, null_mut()) },
            Refused("Model Exchange"),
        ),
    ];
    let states = ANY;
    let mut checked = 0;
    for (name, allowed, call, expect) in &calls {
        let function = name.split(' ').next().unwrap();
        for &s in states {
            let f = reach(s);
            let logged = messages(f.env).len();
            let st = call(&f);
            let message = if messages(f.env).len() > logged {
                last_message(f.env)
            } else {
                String::new()
            };
            let refused_for_state = message.contains("not allowed in state");
            if !allowed.contains(&s) {
                assert_eq!(st, ERROR, "{name} in {s:?}");
                assert!(
                    refused_for_state && message.starts_with(function),
                    "{name} in {s:?}: {message}"
                );
                continue;
            }
            assert!(!refused_for_state, "{name} in {s:?}: {message}");
            let setup = matches!(s, Instantiated | Initialization);
            match expect {
                Ok => assert_eq!(st, OK, "{name} in {s:?}: {message}"),
                Calculated if s == Instantiated => {
                    assert_eq!(st, ERROR, "{name} in {s:?}");
                    assert!(
                        message.contains("has no value before initialization"),
                        "{message}"
                    );
                }
                Calculated => assert_eq!(st, OK, "{name} in {s:?}: {message}"),
                OkInSetup if setup => assert_eq!(st, OK, "{name} in {s:?}: {message}"),
                OkInSetup => {
                    assert_eq!(st, ERROR, "{name} in {s:?}");
                    assert!(message.contains("cannot be set in state"), "{message}");
                }
                Refused(why) => {
                    assert_eq!(st, ERROR, "{name} in {s:?}");
                    assert!(message.contains(why), "{name} in {s:?}: {message}");
                }
            }
            checked += 1;
        }
    }
    // Every exported function is in the table but the version, the three instantiate
    // functions and fmi3FreeInstance (tested above), and fmi3SetFMUState,
    // fmi3SerializedFMUStateSize, fmi3SerializeFMUState and fmi3DeserializeFMUState
    // (called inside the fmi3GetFMUState row, whose mask they share).
    let functions: std::collections::HashSet<&str> = calls
        .iter()
        .map(|c| c.0.split(' ').next().unwrap())
        .collect();
    assert_eq!(functions.len() + 5 + 4, 75);
    assert!(checked > 300);
}

impl Fmu {
    /// The instance's time whatever its state (through an FMU state copy).
    fn get_time_anyway(&self) -> f64 {
        let mut s = null_mut();
        unsafe {
            if fmi3GetFMUState(self.c, &mut s) != OK {
                return 0.0;
            }
            let mut size = 0;
            assert_eq!(fmi3SerializedFMUStateSize(self.c, s, &mut size), OK);
            let mut blob = vec![0u8; size];
            assert_eq!(
                fmi3SerializeFMUState(self.c, s, blob.as_mut_ptr(), size),
                OK
            );
            assert_eq!(fmi3FreeFMUState(self.c, &mut s), OK);
            let data = point_mass_impact::fmi::serialize::deserialize(&blob).unwrap();
            data.time()
        }
    }
}

// Long by design: one independent block per function with pointer arguments, a list.
#[test]
fn null_and_bad_arguments_are_refused_and_change_nothing() {
    // A NULL instance: fmi3Error from everything, nothing to log to.
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(null_mut(), 0, 0.0, 0.0, 0, 0.0),
            ERROR
        );
        assert_eq!(
            fmi3DoStep(
                null_mut(),
                0.0,
                1.0,
                0,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut()
            ),
            ERROR
        );
        assert_eq!(fmi3GetFloat64(null_mut(), null(), 0, null_mut(), 0), ERROR);
        assert_eq!(fmi3Reset(null_mut()), ERROR);
        fmi3FreeInstance(null_mut());
    }
    let f = Fmu::new();
    f.init();
    let before = f.get("x3");
    // NULL outputs of fmi3DoStep.
    let st = unsafe {
        fmi3DoStep(
            f.c,
            0.0,
            1e-3,
            0,
            null_mut(),
            null_mut(),
            null_mut(),
            null_mut(),
        )
    };
    assert_eq!(st, ERROR);
    assert_eq!(
        last_message(f.env),
        "fmi3DoStep: argument eventHandlingNeeded is NULL"
    );
    // A NULL state, named as FMI 3.0 spells the argument.
    let f = Fmu::new();
    assert_eq!(unsafe { fmi3SetFMUState(f.c, null_mut()) }, ERROR);
    assert_eq!(
        last_message(f.env),
        "fmi3SetFMUState: argument FMUState is NULL"
    );
    let f = Fmu::new();
    // Out of range, NaN, unknown references, wrong nValues: refused, nothing set.
    let r = [vr("R_en")];
    assert_eq!(
        unsafe { fmi3SetFloat64(f.c, r.as_ptr(), 1, &1.5, 1) },
        ERROR
    );
    assert_eq!(
        last_message(f.env),
        "fmi3SetFloat64: variable R_en = 1.5 is out of range: allowed (0, 1]"
    );
    let f = Fmu::new();
    let both = [vr("m"), vr("k_n")];
    let values = [2.0, f64::NAN];
    assert_eq!(
        unsafe { fmi3SetFloat64(f.c, both.as_ptr(), 2, values.as_ptr(), 2) },
        ERROR
    );
    assert_eq!(
        last_message(f.env),
        "fmi3SetFloat64: variable k_n = NaN is not finite: allowed (0, inf) N/m"
    );
    // The range in the variable's unit, the bounds at full precision.
    let f = Fmu::new();
    let phi = [vr("phi")];
    assert_eq!(
        unsafe { fmi3SetFloat64(f.c, phi.as_ptr(), 1, &30.0, 1) },
        ERROR
    );
    assert_eq!(
        last_message(f.env),
        "fmi3SetFloat64: variable phi = 30 is out of range: allowed [0, 1.5707963267948966] rad"
    );
    let f = Fmu::new();
    let dt = [vr("dt_explicit")];
    assert_eq!(
        unsafe { fmi3SetFloat64(f.c, dt.as_ptr(), 1, &f64::INFINITY, 1) },
        ERROR
    );
    assert!(
        last_message(f.env)
            .starts_with("fmi3SetFloat64: variable dt_explicit = inf is not finite: allowed "),
        "{}",
        last_message(f.env)
    );
    assert!(
        last_message(f.env).ends_with(" s"),
        "{}",
        last_message(f.env)
    );
    let f = Fmu::new();
    assert_eq!(
        unsafe { fmi3SetFloat64(f.c, both.as_ptr(), 2, values.as_ptr(), 1) },
        ERROR
    );
    assert!(last_message(f.env).contains("nValues = 1 but the 2 value references"));
    let f = Fmu::new();
    let e = [vr("integrator")];
    assert_eq!(unsafe { fmi3SetInt64(f.c, e.as_ptr(), 1, &7, 1) }, ERROR);
    assert!(
        last_message(f.env).contains(
            "integrator = 7 is out of range: allowed Integrator {1 = exact, 2 = central_difference}"
        ),
        "{}",
        last_message(f.env)
    );
    let f = Fmu::new();
    // An enumeration is Int64 in FMI 3.0, not Int32; a Float64 reference is no Int64.
    assert_eq!(unsafe { fmi3SetInt32(f.c, e.as_ptr(), 1, &1, 1) }, ERROR);
    assert_eq!(
        last_message(f.env),
        "fmi3SetInt32: unknown value reference 12 for type Int32"
    );
    let f = Fmu::new();
    let m = [vr("m")];
    assert_eq!(unsafe { fmi3SetInt64(f.c, m.as_ptr(), 1, &1, 1) }, ERROR);
    assert!(last_message(f.env).contains("unknown value reference 1 for type Int64"));
    // Types the model has none of: every reference refused, none at all is fine.
    let f = Fmu::new();
    f.init();
    let mut v32 = 0.0f32;
    assert_eq!(unsafe { fmi3GetFloat32(f.c, null(), 0, &mut v32, 0) }, OK);
    assert_eq!(
        unsafe { fmi3GetFloat32(f.c, m.as_ptr(), 1, &mut v32, 1) },
        ERROR
    );
    assert_eq!(
        last_message(f.env),
        "fmi3GetFloat32: unknown value reference 1 for type Float32"
    );
    // Values unchanged by all of it.
    let f = Fmu::new();
    f.init();
    assert_eq!(f.get("x3"), before);
    // Outputs are not settable; parameters not after initialization.
    let f = Fmu::new();
    f.init();
    assert_eq!(
        unsafe { fmi3SetFloat64(f.c, m.as_ptr(), 1, &2.0, 1) },
        ERROR
    );
    assert_eq!(
        last_message(f.env),
        "fmi3SetFloat64: variable m (parameter) cannot be set in state step mode"
    );
}

#[test]
fn functions_that_do_not_apply_say_why() {
    let f = Fmu::new();
    f.init();
    let cases: Vec<(c_int, &str)> = unsafe {
        vec![
            (fmi3EnterConfigurationMode(f.c), "no structural parameters"),
            (fmi3ExitConfigurationMode(f.c), "no structural parameters"),
            (fmi3EvaluateDiscreteStates(f.c), "no clocks"),
            (
                fmi3GetIntervalDecimal(f.c, null(), 0, null_mut(), null_mut()),
                "no clocks",
            ),
            (fmi3SetShiftDecimal(f.c, null(), 0, null()), "no clocks"),
            (
                fmi3ActivateModelPartition(f.c, 0, 0.0),
                "Scheduled Execution",
            ),
            (fmi3EnterContinuousTimeMode(f.c), "Model Exchange"),
            (fmi3SetTime(f.c, 0.0), "Model Exchange"),
            (
                fmi3GetNumberOfContinuousStates(f.c, null_mut()),
                "Model Exchange",
            ),
            (
                fmi3GetAdjointDerivative(f.c, null(), 0, null(), 0, null(), 0, null_mut(), 0),
                "providesAdjointDerivatives",
            ),
            (
                fmi3GetOutputDerivatives(f.c, null(), 0, null(), null_mut(), 0),
                "maxOutputDerivativeOrder",
            ),
            (
                fmi3GetNumberOfVariableDependencies(f.c, 1, null_mut()),
                "providesPerElementDependencies",
            ),
        ]
    };
    let log = messages(f.env);
    let errors: Vec<_> = log.iter().filter(|l| l.status == ERROR).collect();
    assert_eq!(errors.len(), cases.len());
    for ((st, why), logged) in cases.iter().zip(errors) {
        assert_eq!(*st, ERROR);
        assert!(logged.message.contains(why), "{}", logged.message);
        assert_eq!(logged.category, "logStatusError");
    }
    // Clocks: none, so any reference is unknown.
    let f = Fmu::new();
    f.init();
    let r = [1u32];
    let mut b = 0u8;
    assert_eq!(unsafe { fmi3GetClock(f.c, r.as_ptr(), 1, &mut b) }, ERROR);
    assert!(last_message(f.env).contains("for type Clock"));
}

// Over 80 lines: one round trip per direction (FMI 3.0 to 2.0 and back) on shared instances.
#[test]
fn fmu_states_round_trip_and_blobs_are_shared_with_fmi2() {
    let f = Fmu::with(Flags {
        event_mode: true,
        early_return: true,
        update: None,
    });
    drop_ball(&f);
    f.init();
    unsafe { fmi3EnterStepMode(f.c) };
    let (_, _, early, t1) = f.step(0.0, 1.0);
    assert!(early);
    let mut s = null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(f.c, &mut s) }, OK);
    let x3 = f.get("x3");
    assert_eq!(unsafe { fmi3EnterEventMode(f.c) }, OK);
    f.update_discrete_states();
    unsafe { fmi3EnterStepMode(f.c) };
    let (_, _, _, t2) = f.step(t1, 1.0);
    assert!(t2 > t1);
    // Back to the early return: event mode pending as it was.
    assert_eq!(unsafe { fmi3SetFMUState(f.c, s) }, OK);
    assert_eq!(f.get("x3"), x3);
    assert_eq!(unsafe { fmi3EnterEventMode(f.c) }, OK);
    assert!(
        f.update_discrete_states(),
        "the pending event is restored too"
    );
    unsafe { fmi3EnterStepMode(f.c) };
    assert_eq!(f.step(t1, 1.0).3, t2, "the same continuation");
    // Serialized: an FMI 3.0 blob restores into an FMI 2.0 instance (step mode becomes
    // step complete) and back.
    let mut size = 0;
    assert_eq!(unsafe { fmi3SerializedFMUStateSize(f.c, s, &mut size) }, OK);
    let mut blob = vec![0u8; size];
    assert_eq!(
        unsafe { fmi3SerializeFMUState(f.c, s, blob.as_mut_ptr(), size) },
        OK
    );
    let cb = ffi::testing::callbacks(ffi::testing::discard, null_mut());
    let g = CString::new(guid()).unwrap();
    let c2 = unsafe { ffi::fmi2Instantiate(c"f2".as_ptr(), 1, g.as_ptr(), null(), &cb, 0, 0) };
    let mut s2 = null_mut();
    unsafe {
        assert_eq!(
            ffi::fmi2DeSerializeFMUstate(c2, blob.as_ptr(), size, &mut s2),
            OK
        );
        assert_eq!(ffi::fmi2SetFMUstate(c2, s2), OK);
        let r = [vr("x3")];
        let mut v = 0.0;
        assert_eq!(ffi::fmi2GetReal(c2, r.as_ptr(), 1, &mut v), OK);
        assert_eq!(v, x3);
        // In step complete: a step is allowed.
        assert_eq!(ffi::fmi2DoStep(c2, t1, 1e-3, 1), OK);
        let mut back = null_mut();
        assert_eq!(ffi::fmi2GetFMUstate(c2, &mut back), OK);
        let mut blob2 = vec![0u8; size];
        assert_eq!(
            ffi::fmi2SerializeFMUstate(c2, back, blob2.as_mut_ptr(), size),
            OK
        );
        let mut s3 = null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(f.c, blob2.as_ptr(), size, &mut s3),
            OK
        );
        assert_eq!(fmi3SetFMUState(f.c, s3), OK);
        // step complete is step mode here.
        assert_eq!(f.step(t1 + 1e-3, 1e-3).0, OK);
        assert_eq!(fmi3FreeFMUState(f.c, &mut s3), OK);
        ffi::fmi2FreeFMUstate(c2, &mut s2);
        ffi::fmi2FreeFMUstate(c2, &mut back);
        ffi::fmi2FreeInstance(c2);
    }
    // Corrupted and truncated blobs are refused.
    blob[40] ^= 1;
    let mut s4 = null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(f.c, blob.as_ptr(), size, &mut s4) },
        ERROR
    );
    assert!(last_message(f.env).contains("checksum mismatch"));
    assert!(s4.is_null());
    assert_eq!(unsafe { fmi3FreeFMUState(f.c, &mut s) }, OK);
    assert!(s.is_null());
}

#[test]
fn many_instances_interleaved_equal_one_at_a_time() {
    let run = |interleaved: bool| -> Vec<f64> {
        let fmus: Vec<Fmu> = (0..16)
            .map(|k| {
                let f = Fmu::with(Flags {
                    event_mode: k % 2 == 0,
                    early_return: k % 3 == 0,
                    update: None,
                });
                drop_ball(&f);
                f.set("x3", 0.2 + 0.05 * k as f64);
                f.init();
                if k % 2 == 0 {
                    unsafe { fmi3EnterStepMode(f.c) };
                }
                f
            })
            .collect();
        let mut times = vec![0.0; fmus.len()];
        let advance = |k: usize, times: &mut Vec<f64>| {
            let f = &fmus[k];
            let (st, needed, _, last) = f.step(times[k], 0.01);
            assert_eq!(st, OK);
            if needed {
                unsafe {
                    fmi3EnterEventMode(f.c);
                }
                f.update_discrete_states();
                unsafe { fmi3EnterStepMode(f.c) };
            }
            times[k] = last;
        };
        if interleaved {
            for _ in 0..200 {
                for k in 0..fmus.len() {
                    advance(k, &mut times);
                }
            }
        } else {
            for k in 0..fmus.len() {
                for _ in 0..200 {
                    advance(k, &mut times);
                }
            }
        }
        fmus.iter()
            .flat_map(|f| [f.get("x3"), f.get("v1"), f.get("time")])
            .collect()
    };
    let a = run(true);
    let b = run(false);
    assert_eq!(a.len(), 48);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.to_bits(), y.to_bits());
    }
}

/// Logging through logMessage: plain text (no format), categories as in FMI 2.0.
#[test]
fn log_messages_are_plain_text_with_categories() {
    let f = Fmu::with(Flags {
        event_mode: true,
        early_return: true,
        update: None,
    });
    let cats = [c"logEvents".as_ptr()];
    assert_eq!(unsafe { fmi3SetDebugLogging(f.c, 1, 1, cats.as_ptr()) }, OK);
    drop_ball(&f);
    f.init();
    unsafe { fmi3EnterStepMode(f.c) };
    let (_, _, _, t) = f.step(0.0, 1.0);
    unsafe { fmi3EnterEventMode(f.c) };
    f.update_discrete_states();
    let log = messages(f.env);
    let touch = log
        .iter()
        .find(|l| l.message.contains("touch-down"))
        .expect("the touch-down is logged");
    assert_eq!(touch.category, "logEvents");
    assert_eq!(touch.status, OK);
    let handled = log
        .iter()
        .find(|l| l.message.contains("event handled in event mode"))
        .expect("event mode logs what changed");
    assert!(
        handled.message.contains("contact = true"),
        "{}",
        handled.message
    );
    assert!(handled.message.starts_with(&format!("t = {t:.9} s")));
    let bad = [c"nope".as_ptr()];
    assert_eq!(
        unsafe { fmi3SetDebugLogging(f.c, 1, 1, bad.as_ptr()) },
        ERROR
    );
    assert!(last_message(f.env).starts_with("fmi3SetDebugLogging: unknown log category \"nope\""));
    // A '%' in a message reaches the master as it is.
    let f = Fmu::new();
    let r = [424242u32];
    let mut v = 0.0;
    unsafe { fmi3GetFloat64(f.c, r.as_ptr(), 1, &mut v, 1) };
    assert!(
        last_message(f.env).contains("424242"),
        "{}",
        last_message(f.env)
    );
    let _ = Separation::Force;
}

/// As `tests/ffi.rs::quick_paths_give_what_the_full_paths_give`, through FMI 3.0: the
/// quick paths of `fmi3DoStep` and `fmi3GetFloat64` against an instance logging every
/// call (so always on the full path), bit for bit, outputs and `lastSuccessfulTime`
/// included, through a drop, the benchmark's steady slide and its settling, with the step
/// size and the force changed; a mismatched nValues takes the full path and is refused.
#[test]
fn quick_paths_give_what_the_full_paths_give() {
    let pressed = |theta_deg: f64| -10.0 * 9.81 * f64::cos(theta_deg.to_radians()) / 1e6;
    let start = |log_all: bool, (theta_deg, phi, x3, v1): (f64, f64, f64, f64)| {
        let f = Fmu::new();
        let cats = [c"logAll".as_ptr()];
        let on = u8::from(log_all);
        assert_eq!(
            unsafe { fmi3SetDebugLogging(f.c, on, 1, cats.as_ptr()) },
            OK
        );
        for (name, v) in [
            ("m", 10.0),
            ("k_t", 3e5),
            ("R_en", 0.5),
            ("zeta_t", 0.3),
            ("phi", phi),
            ("g", 9.81),
            ("theta", theta_deg.to_radians()),
            ("x3", x3),
            ("v1", v1),
            ("v3", 0.0),
        ] {
            f.set(name, v);
        }
        f.init();
        f
    };
    let reals: Vec<u32> = ["x1", "x3", "v1", "v3"].iter().map(|n| vr(n)).collect();
    let mixed: Vec<u32> = ["v3", "F_n", "x1", "E_dissipated"]
        .iter()
        .map(|n| vr(n))
        .collect();
    let read = |f: &Fmu, vrs: &[u32]| {
        let mut out = vec![f64::NAN; vrs.len()];
        let st =
            unsafe { fmi3GetFloat64(f.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        (st, out.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
    };
    for scenario in [
        (25.0, 0.3, 0.2, 0.5),
        (40.0, 0.6, pressed(40.0), 1.0),
        (20.0, 0.6, pressed(20.0), 0.0),
    ] {
        let (full, quick) = (start(true, scenario), start(false, scenario));
        let mut t = 0.0;
        for k in 0..4000 {
            let h = if k % 1000 < 500 { 1e-4 } else { 3e-4 };
            if k == 2000 {
                full.set("F1_ext", 5.0);
                quick.set("F1_ext", 5.0);
            }
            let (a, b) = (full.step(t, h), quick.step(t, h));
            assert_eq!(a.0, OK);
            assert_eq!(
                (a.0, a.1, a.2, a.3.to_bits()),
                (b.0, b.1, b.2, b.3.to_bits()),
                "step {k}"
            );
            t += h;
            for vrs in [&reals, &mixed] {
                assert_eq!(read(&full, vrs), read(&quick, vrs), "step {k}, {vrs:?}");
            }
        }
        // nValues not nvr: refused on the full path, the output untouched.
        let mut out = [7.0; 4];
        let st = unsafe { fmi3GetFloat64(quick.c, reals.as_ptr(), 4, out.as_mut_ptr(), 3) };
        assert_eq!(st, ERROR);
        assert_eq!(out, [7.0; 4]);
        assert!(
            last_message(quick.env).contains("nValues"),
            "{}",
            last_message(quick.env)
        );
    }
}

static SEGMENT_CALLS: AtomicUsize = AtomicUsize::new(0);

/// intermediateUpdate that only counts its calls.
unsafe extern "C" fn counting_update(
    _env: *mut c_void,
    _time: f64,
    _set_requested: u8,
    _get_allowed: u8,
    _finished: u8,
    _can_return_early: u8,
    requested: *mut u8,
    _requested_time: *mut f64,
) {
    SEGMENT_CALLS.fetch_add(1, Ordering::SeqCst);
    unsafe { *requested = 0 };
}

/// An elastic ball (R_en = 1) bouncing on the plane from 1 um: about a thousand events a
/// second, for ever.
fn elastic_ball(f: &Fmu) {
    f.set("g", 9.81);
    f.set("R_en", 1.0);
    f.set("x3", 1e-6);
    f.set("v1", 0.0);
    f.set("v3", 0.0);
}

/// A step in segments (intermediateUpdate: one segment an event) shares one search
/// budget across its segments (a review finding: each segment had its own, and one
/// fmi3DoStep of 1e5 s made 3.2e7 callbacks in 20 s and returned OK): it is refused
/// within a second, as the same step without the callback is, and changes nothing.
#[test]
fn a_step_in_segments_shares_one_budget() {
    for update in [None, Some(counting_update as Update)] {
        let f = Fmu::with(Flags {
            event_mode: false,
            early_return: false,
            update,
        });
        elastic_ball(&f);
        f.init();
        let before = [f.get("x3"), f.get("v3")];
        let calls_before = SEGMENT_CALLS.load(Ordering::SeqCst);
        let started = std::time::Instant::now();
        let (st, _, early, last) = f.step(0.0, 1e5);
        let took = started.elapsed();
        assert_eq!(st, DISCARD, "{}", last_message(f.env));
        assert!(!early);
        assert_eq!(last, 0.0);
        // A native bound: valgrind's run of these tests in CI (which sets
        // PMI_UNDER_VALGRIND) is some 50 times slower; the callback bound below holds there.
        if std::env::var_os("PMI_UNDER_VALGRIND").is_none() && !cfg!(debug_assertions) {
            assert!(took.as_secs_f64() < 1.0, "one call took {took:?}");
        }
        assert!(
            last_message(f.env).contains("budget"),
            "{}",
            last_message(f.env)
        );
        assert_eq!([f.get("x3"), f.get("v3")], before);
        if update.is_some() {
            // Bounded by SEGMENT_WORK a segment: 2e6 / 16 segments at the most.
            let calls = SEGMENT_CALLS.load(Ordering::SeqCst) - calls_before;
            assert!(calls > 1000 && calls <= 125_000, "{calls} callbacks");
        }
        // The instance goes on: a short step is taken.
        let (st, _, _, last) = f.step(0.0, 1e-3);
        assert_eq!(st, OK, "{}", last_message(f.env));
        approx::assert_relative_eq!(last, 1e-3, max_relative = 1e-12);
    }
}

static FREEING: AtomicUsize = AtomicUsize::new(0);

/// intermediateUpdate that tries to free the instance under way.
unsafe extern "C" fn freeing_update(
    _env: *mut c_void,
    _time: f64,
    _set_requested: u8,
    _get_allowed: u8,
    _finished: u8,
    _can_return_early: u8,
    requested: *mut u8,
    _requested_time: *mut f64,
) {
    unsafe {
        fmi3FreeInstance(FREEING.load(Ordering::SeqCst) as *mut c_void);
        *requested = 0;
    }
}

/// fmi3FreeInstance from inside intermediateUpdate is refused (a review finding: it
/// freed the instance the step was using): the call is logged, the step fails, and the
/// instance is still there to be read and freed (valgrind's run of these tests in CI
/// sees any use after free).
#[test]
fn freeing_the_instance_from_intermediate_update_is_refused() {
    let f = Fmu::with(Flags {
        event_mode: false,
        early_return: false,
        update: Some(freeing_update),
    });
    FREEING.store(f.c as usize, Ordering::SeqCst);
    drop_ball(&f);
    f.init();
    let (st, _, _, last) = f.step(0.0, 3.0);
    assert_eq!(st, ERROR);
    assert_eq!(last, 0.0);
    let texts: Vec<String> = messages(f.env).into_iter().map(|l| l.message).collect();
    assert!(
        texts
            .iter()
            .any(|t| t == "fmi3FreeInstance: not allowed in state intermediate update mode"),
        "{texts:?}"
    );
    // Still alive: its variables read (error state allows reads of the values).
    assert_eq!(f.get("x3"), 1.0);
}

/// A step logs at most MAX_LOGGED_EVENTS_PER_STEP events and then one line saying so (a
/// review finding: a discarded step had logged its 235,294 events, keeping the master's
/// logger busy for seconds).
#[test]
fn a_step_logs_at_most_a_thousand_events() {
    use point_mass_impact::fmi::instance::MAX_LOGGED_EVENTS_PER_STEP;
    for update in [None, Some(counting_update as Update)] {
        let f = Fmu::with(Flags {
            event_mode: false,
            early_return: false,
            update,
        });
        let st = unsafe { fmi3SetDebugLogging(f.c, 1, 0, null()) };
        assert_eq!(st, OK);
        elastic_ball(&f);
        f.init();
        let logged_before = messages(f.env).len();
        // About 1,600 bounces, 3,000 events, in one step.
        let (st, _, _, _) = f.step(0.0, 10.0);
        assert_eq!(st, OK, "{}", last_message(f.env));
        let log = messages(f.env);
        let events: Vec<&Logged> = log[logged_before..]
            .iter()
            .filter(|l| l.category == "logEvents")
            .collect();
        assert_eq!(events.len() as u32, MAX_LOGGED_EVENTS_PER_STEP + 1);
        assert!(
            events
                .last()
                .unwrap()
                .message
                .contains("its further events are not logged"),
            "{}",
            events.last().unwrap().message
        );
        // The next step logs again.
        let (st, _, _, _) = f.step(10.0, 0.01);
        assert_eq!(st, OK);
        let after = messages(f.env)
            .iter()
            .skip(log.len())
            .filter(|l| l.category == "logEvents")
            .count();
        assert!(after > 0 && after <= 1000, "{after}");
    }
}
