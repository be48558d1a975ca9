//! The FMI 3.0 call-sequence fuzz target, shared by the stable seeded driver
//! (`tests/call_sequences3.rs`, in the README's test command) and the libFuzzer target
//! (`tests/fuzz/fuzz_targets/call_sequences3.rs`, nightly, a separate command).
//!
//! As `harness.rs` does for fmi2*, the input bytes are read as a program of calls to the
//! fmi3* functions (co-simulation), in and out of order, on up to three instances made
//! with or without event mode, early return and an intermediateUpdate callback (which may
//! ask for an early return, at a good or a bad time): every value type (the absent ones
//! too), nValues that do not match, random value references and values, step sizes and
//! communication points, event mode and discrete-state updates, FMU states and mutated
//! serialized blobs, and the functions this FMU does not provide. The oracle, checked
//! after every call:
//! - no panic (a caught panic would be fmi3Fatal) and no status outside 0..=3;
//! - fmi3OK only where the co-simulation state machine allows the call, tracked by a
//!   shadow of it; fmi3Discard only from fmi3DoStep; a function this FMU does not provide
//!   returns fmi3Error;
//! - a refused call (fmi3Error, or fmi3Discard from fmi3DoStep) changes none of the
//!   instance's data (compared through its serialized image);
//! - fmi3DoStep returns earlyReturn only when the instance allowed it, a
//!   lastSuccessfulTime that is the instance's time, and at most the step's end;
//! - every Float64 read after a successful step or discrete-state update is finite.
#![allow(dead_code)]

#[path = "shared.rs"]
mod shared;
use shared::{Input, blob_to_deserialize, data, image, references};

use point_mass_impact::fmi::description::COMMITTED_INSTANTIATION_TOKEN;
use point_mass_impact::fmi::ffi3::*;
use point_mass_impact::fmi::instance::{IntermediateUpdate3, LogMessage3};
use point_mass_impact::fmi::serialize::SIZE;
use point_mass_impact::fmi::variables::BaseType;
use std::ffi::{CString, c_char, c_int, c_void};
use std::ptr::{null, null_mut};

const OK: c_int = 0;
const WARNING: c_int = 1;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;

/// The FMI 3.0 co-simulation states the shadow tracks (`Unknown` after a foreign blob
/// was accepted: the order checks pause until the next reset).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shadow {
    Instantiated,
    InitializationMode,
    EventMode,
    StepMode,
    Terminated,
    Error,
    Unknown,
}
use Shadow::*;

/// What the intermediateUpdate callback does, chosen per instance (its
/// instanceEnvironment): nothing, or ask for an early return at the time it is given, at
/// NaN, or before the step's start.
#[derive(Clone, Copy)]
#[repr(usize)]
enum Callback {
    Nothing = 1,
    ReturnNow = 2,
    ReturnAtNaN = 3,
    ReturnInThePast = 4,
}

extern "C" fn log_message(_: *mut c_void, _: c_int, _: *const c_char, _: *const c_char) {}

/// Panics nowhere (it runs inside the FMU's call): it only answers.
extern "C" fn intermediate_update(
    env: *mut c_void,
    time: f64,
    _set_requested: u8,
    _get_allowed: u8,
    _step_finished: u8,
    can_return_early: u8,
    early_return_requested: *mut u8,
    early_return_time: *mut f64,
) {
    if early_return_requested.is_null() || early_return_time.is_null() {
        return;
    }
    let (request, at) = match env as usize {
        2 => (1, time),
        3 => (1, f64::NAN),
        4 => (1, time - 1.0),
        _ => (0, time),
    };
    // SAFETY: the FMU passes writable pointers (checked non-NULL above).
    unsafe {
        *early_return_requested = request & can_return_early.min(1);
        *early_return_time = at;
    }
}

struct Slot {
    c: *mut c_void,
    shadow: Shadow,
    event_mode_used: bool,
    early_return_allowed: bool,
    states: Vec<(*mut c_void, Shadow)>,
}

/// Everything one program created, freed at its end as a well-behaved master would.
pub struct Run {
    slots: Vec<Slot>,
    blobs: Vec<Vec<u8>>,
    /// Calls made and, per status, how many returned it (for the drivers' reports).
    pub calls: u64,
    pub statuses: [u64; 4],
    /// fmi3DoStep calls that succeeded, and those that returned early.
    pub steps: u64,
    pub early_returns: u64,
}

/// The states from which a call may succeed, per the FMI 3.0 co-simulation state machine.
fn allowed(call: &str, s: Shadow) -> bool {
    match call {
        "enter" => s == Instantiated,
        "exit" => s == InitializationMode,
        "enter_event" | "step" => s == StepMode,
        "enter_step" | "update" => s == EventMode,
        "terminate" => matches!(s, EventMode | StepMode),
        "reset" | "logging" | "state" => true,
        "set" => matches!(s, Instantiated | InitializationMode | EventMode | StepMode),
        // Instantiated too: start values (a calculated variable is refused there).
        "get" => true,
        _ => false,
    }
}

impl Run {
    fn new() -> Run {
        Run {
            slots: Vec::new(),
            blobs: Vec::new(),
            calls: 0,
            statuses: [0; 4],
            steps: 0,
            early_returns: 0,
        }
    }

    /// Checks one call's status against the oracle and moves the shadow.
    fn check(&mut self, k: usize, call: &str, status: c_int, before: &[u8], ok_next: Shadow) {
        self.calls += 1;
        assert!(
            (0..=3).contains(&status),
            "{call}: status {status} (fatal means a caught panic)"
        );
        self.statuses[status as usize] += 1;
        let slot = &mut self.slots[k];
        if slot.shadow != Unknown && (status == OK || status == WARNING) {
            assert!(
                allowed(call, slot.shadow),
                "{call} succeeded in state {:?}",
                slot.shadow
            );
        }
        if status == DISCARD {
            assert_eq!(call, "step", "{call}: fmi3Discard");
        }
        if status == ERROR || status == DISCARD {
            assert_eq!(
                image(slot.c),
                before,
                "{call}: a refused call changed the instance's data"
            );
        }
        slot.shadow = match status {
            OK | WARNING if slot.shadow == Unknown && call != "reset" => Unknown,
            OK | WARNING => ok_next,
            // FMI 3.0 has no discarded state: the FMU stays in step mode.
            DISCARD => StepMode,
            _ if slot.shadow == Unknown => Unknown,
            _ => Error,
        };
    }

    // Over 80 lines: one short branch per instantiation argument the fuzzer varies.
    fn instantiate(&mut self, input: &mut Input) {
        if self.slots.len() >= 3 {
            return;
        }
        let good = input.chance(85);
        let token = if good || input.chance(50) {
            COMMITTED_INSTANTIATION_TOKEN
        } else {
            "{not-the-token}"
        };
        let token = CString::new(token).unwrap();
        let token_ptr = if !good && input.chance(20) {
            null()
        } else {
            token.as_ptr()
        };
        let name = match input.below(8) {
            0 => None,
            1 => Some(CString::new("").unwrap()),
            2 => Some(CString::new("100% %s %n").unwrap()),
            _ => Some(CString::new(format!("fuzz{}", self.slots.len())).unwrap()),
        };
        let name_ptr = name.as_ref().map_or(null(), |n| n.as_ptr());
        let (event_mode_used, early_return_allowed) = (input.chance(50), input.chance(50));
        let callback = [
            Callback::Nothing,
            Callback::ReturnNow,
            Callback::ReturnAtNaN,
            Callback::ReturnInThePast,
        ][input.below(4)];
        let update: Option<IntermediateUpdate3> = if input.chance(50) {
            Some(intermediate_update)
        } else {
            None
        };
        let logger: Option<LogMessage3> = if input.chance(80) {
            Some(log_message)
        } else {
            None
        };
        let required = [1u32];
        let n_required = usize::from(!good && input.chance(20));
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                name_ptr,
                token_ptr,
                if input.chance(50) {
                    c"file:///tmp/".as_ptr()
                } else {
                    null()
                },
                0,
                input.u8() % 2,
                u8::from(event_mode_used),
                u8::from(early_return_allowed),
                required.as_ptr(),
                n_required,
                callback as usize as *mut c_void,
                logger,
                update,
            )
        };
        self.calls += 1;
        let valid = name.as_ref().is_some_and(|n| !n.as_bytes().is_empty())
            && !token_ptr.is_null()
            && token.to_bytes() == COMMITTED_INSTANTIATION_TOKEN.as_bytes()
            && n_required == 0;
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi3InstantiateCoSimulation: returned {c:?} for a request valid = {valid}"
        );
        if !c.is_null() {
            self.slots.push(Slot {
                c,
                shadow: Instantiated,
                event_mode_used,
                early_return_allowed,
                states: Vec::new(),
            });
        }
    }

    fn free(&mut self, k: usize) {
        let mut slot = self.slots.swap_remove(k);
        for (mut s, _) in slot.states.drain(..) {
            assert_eq!(unsafe { fmi3FreeFMUState(slot.c, &mut s) }, OK);
        }
        unsafe { fmi3FreeInstance(slot.c) };
        self.calls += 1;
    }

    // Long by design: one match arm per C function the fuzzer calls, so the dispatch
    // reads as the API's list; each arm is a few lines.
    fn one_call(&mut self, input: &mut Input, guided: bool) {
        let mut op = input.below(26);
        if op == 0 || self.slots.is_empty() {
            return self.instantiate(input);
        }
        let k = input.below(self.slots.len());
        // A guided program takes the lifecycle's next call half of the time, so that it
        // gets past initialization to steps and event mode (a random call in the wrong
        // state is refused, and the instance then needs a reset).
        if guided && input.chance(50) {
            op = match self.slots[k].shadow {
                Instantiated => 2,
                InitializationMode => 3,
                EventMode => [5, 6][input.below(2)],
                StepMode => 15,
                _ => 8,
            };
        }
        let c = self.slots[k].c;
        let before = image(c);
        let shadow = self.slots[k].shadow;
        match op {
            1 => self.free(k),
            2 => {
                // Mostly an experiment a master would set up, sometimes any numbers.
                let sane = input.chance(85);
                let (tolerance, start, stop) = if sane {
                    (1e-6, 0.0, 1e6)
                } else {
                    (input.real(), input.real(), input.real())
                };
                let s = unsafe {
                    fmi3EnterInitializationMode(
                        c,
                        input.u8() % 2,
                        tolerance,
                        start,
                        input.u8() % 2,
                        stop,
                    )
                };
                self.check(k, "enter", s, &before, InitializationMode);
            }
            3 => {
                let s = unsafe { fmi3ExitInitializationMode(c) };
                let next = if self.slots[k].event_mode_used {
                    EventMode
                } else {
                    StepMode
                };
                self.check(k, "exit", s, &before, next);
            }
            4 => {
                let s = unsafe { fmi3EnterEventMode(c) };
                self.check(k, "enter_event", s, &before, EventMode);
            }
            5 => {
                let s = unsafe { fmi3EnterStepMode(c) };
                self.check(k, "enter_step", s, &before, StepMode);
            }
            6 => self.update(input, k, &before),
            7 => {
                let s = unsafe { fmi3Terminate(c) };
                self.check(k, "terminate", s, &before, Terminated);
            }
            8 => {
                let s = unsafe { fmi3Reset(c) };
                assert_eq!(s, OK, "fmi3Reset is allowed in every state but fatal");
                self.check(k, "reset", s, &before, Instantiated);
            }
            9..=11 => self.set(input, k, &before),
            12..=14 => self.get(input, k, &before),
            15..=17 => self.step(input, k, &before),
            18 => {
                let mut state = if input.chance(50) && !self.slots[k].states.is_empty() {
                    self.slots[k].states.pop().unwrap().0
                } else {
                    null_mut()
                };
                let s = unsafe { fmi3GetFMUState(c, &mut state) };
                self.check(k, "state", s, &before, shadow);
                if s == OK {
                    self.slots[k].states.push((state, shadow));
                } else if !state.is_null() {
                    // A refused call leaves a reused state as it was: keep it, to free it.
                    self.slots[k].states.push((state, Unknown));
                }
            }
            19 => {
                let n = self.slots[k].states.len();
                let (state, next) = if n > 0 && input.chance(90) {
                    self.slots[k].states[input.below(n)]
                } else {
                    (null_mut(), Error)
                };
                let s = unsafe { fmi3SetFMUState(c, state) };
                self.check(k, "state", s, &before, next);
            }
            20 => {
                if !self.slots[k].states.is_empty() {
                    let i = input.below(self.slots[k].states.len());
                    let (mut state, _) = self.slots[k].states.swap_remove(i);
                    let s = unsafe { fmi3FreeFMUState(c, &mut state) };
                    self.check(k, "state", s, &before, shadow);
                    assert!(state.is_null(), "fmi3FreeFMUState leaves *state NULL");
                }
            }
            21 => self.serialize(input, k, &before),
            22 => self.deserialize(input, k, &before),
            23 => {
                let cats = [
                    c"logEvents".as_ptr(),
                    c"noSuchCategory".as_ptr(),
                    c"logStatusError".as_ptr(),
                ];
                let n = input.below(4);
                let p = if input.chance(10) {
                    null()
                } else {
                    cats.as_ptr()
                };
                let s = unsafe { fmi3SetDebugLogging(c, input.u8() % 2, n.min(3), p) };
                // Logging touches no data, and keeps the state when it succeeds.
                self.check(k, "logging", s, &before, shadow);
            }
            _ => self.not_provided(input, k, &before),
        }
    }

    /// The functions of other interface types and of capabilities this FMU declares
    /// false: always fmi3Error.
    fn not_provided(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let shadow = self.slots[k].shadow;
        let (vr, mut out, seed) = ([1u32], [0.0f64; 2], [1.0f64]);
        let (mut n, mut b1, mut b2) = (0usize, 0u8, 0u8);
        let s = unsafe {
            match input.below(8) {
                0 => fmi3EnterConfigurationMode(c),
                1 => fmi3ExitConfigurationMode(c),
                2 => fmi3EnterContinuousTimeMode(c),
                3 => fmi3SetTime(c, input.real()),
                4 => fmi3GetNumberOfEventIndicators(c, &mut n),
                5 => fmi3CompletedIntegratorStep(c, 0, &mut b1, &mut b2),
                6 => fmi3GetContinuousStates(c, out.as_mut_ptr(), 2),
                _ => fmi3GetDirectionalDerivative(
                    c,
                    vr.as_ptr(),
                    1,
                    vr.as_ptr(),
                    1,
                    seed.as_ptr(),
                    1,
                    out.as_mut_ptr(),
                    1,
                ),
            }
        };
        assert_eq!(
            s, ERROR,
            "a function this FMU does not provide must be refused"
        );
        self.check(k, "unsupported", s, before, shadow);
    }

    fn set(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let n = input.below(4);
        // nValues = nValueReferences for scalars; sometimes not (then fmi3Error).
        let n_values = if input.chance(10) { input.below(4) } else { n };
        let null_arrays = input.chance(5) && n > 0;
        let pick =
            |input: &mut Input, base| -> Vec<u32> { (0..n).map(|_| input.vr(base)).collect() };
        let s = match input.below(7) {
            0 | 1 => {
                let vr = pick(input, BaseType::Real);
                let v: Vec<f64> = (0..n.max(n_values)).map(|_| input.real()).collect();
                let (pv, pval) = if null_arrays {
                    (null(), null())
                } else {
                    (vr.as_ptr(), v.as_ptr())
                };
                unsafe { fmi3SetFloat64(c, pv, n, pval, n_values) }
            }
            2 => {
                let vr = pick(input, BaseType::Integer);
                let v: Vec<i32> = (0..n.max(n_values)).map(|_| input.int64() as i32).collect();
                unsafe { fmi3SetInt32(c, vr.as_ptr(), n, v.as_ptr(), n_values) }
            }
            3 => {
                let vr = pick(input, BaseType::Integer);
                let v: Vec<i64> = (0..n.max(n_values)).map(|_| input.int64()).collect();
                unsafe { fmi3SetInt64(c, vr.as_ptr(), n, v.as_ptr(), n_values) }
            }
            4 => {
                let vr = pick(input, BaseType::Boolean);
                // fmi3Boolean is C's bool: 0 and 1, and sometimes a byte that is neither.
                let v: Vec<u8> = (0..n.max(n_values)).map(|_| input.u8() % 3).collect();
                unsafe { fmi3SetBoolean(c, vr.as_ptr(), n, v.as_ptr(), n_values) }
            }
            5 => {
                let vr = pick(input, BaseType::String);
                let text = [c"flight".as_ptr(), null(), c"%s%n".as_ptr()];
                let v: Vec<*const c_char> =
                    (0..n.max(n_values)).map(|_| text[input.below(3)]).collect();
                unsafe { fmi3SetString(c, vr.as_ptr(), n, v.as_ptr(), n_values) }
            }
            _ => {
                // Types without variables: every reference refused, none is fine.
                let vr: Vec<u32> = (0..n).map(|_| input.u32() % 80).collect();
                let v = [0.0f32; 4];
                let w = [0u64; 4];
                match input.below(3) {
                    0 => unsafe { fmi3SetFloat32(c, vr.as_ptr(), n, v.as_ptr(), n_values) },
                    1 => unsafe { fmi3SetUInt64(c, vr.as_ptr(), n, w.as_ptr(), n_values) },
                    _ => unsafe { fmi3SetInt8(c, vr.as_ptr(), n, [0i8; 4].as_ptr(), n_values) },
                }
            }
        };
        let shadow = self.slots[k].shadow;
        self.check(k, "set", s, before, shadow);
        if s == OK {
            assert_eq!(
                n, n_values,
                "a set with nValues != nValueReferences succeeded"
            );
        }
    }

    fn get(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let n = input.below(5);
        let n_values = if input.chance(10) { input.below(5) } else { n };
        let null_arrays = input.chance(5) && n > 0;
        let size = n.max(n_values);
        let mut reals = vec![0.0f64; size];
        let mut int32s = vec![0i32; size];
        let mut int64s = vec![0i64; size];
        let mut bools = vec![0u8; size];
        let mut texts = vec![null::<c_char>(); size];
        let mut float32s = vec![0.0f32; size];
        let which = input.below(6);
        let base = match which {
            0 => BaseType::Real,
            1 | 2 => BaseType::Integer,
            3 => BaseType::Boolean,
            4 => BaseType::String,
            _ => BaseType::Real,
        };
        let vr: Vec<u32> = (0..n).map(|_| input.vr(base)).collect();
        let pv = if null_arrays { null() } else { vr.as_ptr() };
        let s = unsafe {
            match which {
                0 => fmi3GetFloat64(c, pv, n, reals.as_mut_ptr(), n_values),
                1 => fmi3GetInt32(c, pv, n, int32s.as_mut_ptr(), n_values),
                2 => fmi3GetInt64(c, pv, n, int64s.as_mut_ptr(), n_values),
                3 => fmi3GetBoolean(c, pv, n, bools.as_mut_ptr(), n_values),
                4 => fmi3GetString(c, pv, n, texts.as_mut_ptr(), n_values),
                _ => fmi3GetFloat32(c, pv, n, float32s.as_mut_ptr(), n_values),
            }
        };
        let shadow = self.slots[k].shadow;
        self.check(k, "get", s, before, shadow);
        if s == OK {
            assert_eq!(
                n, n_values,
                "a get with nValues != nValueReferences succeeded"
            );
            assert!(
                reals.iter().all(|v| v.is_finite()),
                "fmi3GetFloat64 gave a non-finite value: {reals:?}"
            );
            assert!(
                bools.iter().all(|&b| b <= 1),
                "fmi3GetBoolean gave {bools:?}"
            );
            if which == 4 {
                assert!(texts[..n].iter().all(|t| !t.is_null()));
            }
        }
    }

    /// Every Float64 output after a successful step or update is finite.
    fn outputs_finite(&self, c: *mut c_void, call: &str) {
        let reals = references(BaseType::Real);
        let mut out = vec![0.0; reals.len()];
        let s = unsafe {
            fmi3GetFloat64(
                c,
                reals.as_ptr(),
                reals.len(),
                out.as_mut_ptr(),
                reals.len(),
            )
        };
        assert_eq!(s, OK, "fmi3GetFloat64 of every Float64 after {call}");
        assert!(
            out.iter().all(|v| v.is_finite()),
            "a non-finite output after {call}: {out:?}"
        );
    }

    fn step(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let now = data(c).time();
        // Long steps more often than in harness.rs: they hold the events an early return
        // stops at.
        let (point, h) = input.step_arguments(c, 2);
        let (mut needed, mut terminate, mut early) = (7u8, 7u8, 7u8);
        let mut last = f64::NAN;
        let null_out = input.chance(3);
        let s = unsafe {
            fmi3DoStep(
                c,
                point,
                h,
                input.u8() % 2,
                if null_out { null_mut() } else { &mut needed },
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        self.check(k, "step", s, before, StepMode);
        if s == OK {
            self.steps += 1;
            assert!(
                needed <= 1 && terminate <= 1 && early <= 1,
                "{needed} {terminate} {early}"
            );
            if early == 1 {
                self.early_returns += 1;
                assert!(
                    self.slots[k].early_return_allowed,
                    "an early return the instance did not allow"
                );
            }
            let time = data(c).time();
            assert_eq!(last, time, "lastSuccessfulTime is not the instance's time");
            // A step through events sums its pieces, and the time is the start time plus
            // the model's time: its end may be some ulps of either off now + h.
            let d = data(c);
            let slack = 1e-12 * (now.abs() + h.abs())
                + 8.0 * f64::EPSILON * (d.start_time.abs() + d.model.state().time.abs());
            assert!(
                now <= last && last <= now + h + slack,
                "lastSuccessfulTime {last} outside the step from {now} by {h}"
            );
            if early == 0 {
                assert!(
                    (last - (now + h)).abs() <= slack,
                    "a whole step ended at {last}, not at {now} + {h}"
                );
            }
            self.outputs_finite(c, "fmi3DoStep");
        }
    }

    fn update(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let mut flags = [7u8; 5];
        let mut next = f64::NAN;
        let null_out = input.chance(5);
        let [a, b, cc, d, e] = &mut flags;
        let s = unsafe {
            fmi3UpdateDiscreteStates(
                c,
                if null_out { null_mut() } else { a },
                b,
                cc,
                d,
                e,
                &mut next,
            )
        };
        let shadow = self.slots[k].shadow;
        self.check(k, "update", s, before, shadow);
        if s == OK {
            assert!(
                flags.iter().all(|&f| f <= 1),
                "fmi3UpdateDiscreteStates flags {flags:?}"
            );
            self.outputs_finite(c, "fmi3UpdateDiscreteStates");
        }
    }

    fn serialize(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let Some(&(state, _)) = self.slots[k].states.first() else {
            return;
        };
        let mut size = 0usize;
        let s = unsafe { fmi3SerializedFMUStateSize(c, state, &mut size) };
        let shadow = self.slots[k].shadow;
        self.check(k, "state", s, before, shadow);
        if s != OK {
            return;
        }
        assert_eq!(size, SIZE);
        let wrong = input.chance(20);
        let len = if wrong { input.below(size + 17) } else { size };
        let mut blob = vec![0u8; len];
        let s = unsafe { fmi3SerializeFMUState(c, state, blob.as_mut_ptr(), len) };
        let shadow = self.slots[k].shadow;
        self.check(k, "state", s, before, shadow);
        if s == OK {
            self.blobs.push(blob);
        }
    }

    fn deserialize(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let blob = blob_to_deserialize(input, &self.blobs);
        let mut state = null_mut();
        let s = unsafe { fmi3DeserializeFMUState(c, blob.as_ptr(), blob.len(), &mut state) };
        let shadow = self.slots[k].shadow;
        self.check(k, "state", s, before, shadow);
        if s == OK {
            // An accepted blob carries some instance state the shadow cannot know.
            self.slots[k].states.push((state, Unknown));
        }
    }

    fn finish(&mut self) {
        while !self.slots.is_empty() {
            self.free(self.slots.len() - 1);
        }
    }
}

/// Runs one program; panics (the oracle) on any finding. Returns the run's counts.
pub fn run(bytes: &[u8]) -> Run {
    let mut input = Input { bytes, at: 0 };
    let guided = input.u8() % 2 == 1;
    let mut run = Run::new();
    let mut guard = 0;
    while !input.done() && guard < 400 {
        run.one_call(&mut input, guided);
        guard += 1;
    }
    run.finish();
    run
}
