//! The call-sequence fuzz target, shared by the stable seeded driver
//! (`tests/call_sequences.rs`, in the README's test command) and the libFuzzer target
//! (`tests/fuzz/fuzz_targets/call_sequences.rs`, nightly, a separate command).
//!
//! The input bytes are read as a program: a sequence of calls to the exported fmi2*
//! functions, in and out of order, on up to three instances, with random value
//! references, values (NaN, infinities, subnormals, huge and negative numbers, every
//! enumeration code and out-of-range integers), step sizes, communication points, FMU
//! states and mutated serialized blobs. The oracle, checked after every call:
//! - no panic (a caught panic would be fmi2Fatal) and no status outside 0..=3;
//! - fmi2OK only where the standard's state machine allows the call, tracked by a shadow
//!   of that state machine; fmi2Discard only from fmi2DoStep and the status queries;
//! - a refused call (fmi2Error, or fmi2Discard from fmi2DoStep) changes none of the
//!   instance's data (compared through its serialized image);
//! - every Real read after a successful step is finite.
#![allow(dead_code)]

#[path = "shared.rs"]
mod shared;
use shared::{Input, blob_to_deserialize, image, references};

use point_mass_impact::fmi::description::COMMITTED_GUID;
use point_mass_impact::fmi::ffi::testing::{callbacks, discard};
use point_mass_impact::fmi::ffi::*;
use point_mass_impact::fmi::serialize::SIZE;
use point_mass_impact::fmi::variables::BaseType;
use std::ffi::{CString, c_char, c_int, c_void};
use std::ptr::{null, null_mut};

const OK: c_int = 0;
const WARNING: c_int = 1;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;

/// The FMI 2.0 co-simulation states the shadow tracks (`Unknown` after a foreign blob
/// was accepted: the order checks pause until the next reset).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shadow {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Unknown,
}
use Shadow::*;

struct Slot {
    c: *mut c_void,
    shadow: Shadow,
    states: Vec<(*mut c_void, Shadow)>,
}

/// Everything one program created, freed at its end as a well-behaved master would.
pub struct Run {
    slots: Vec<Slot>,
    blobs: Vec<Vec<u8>>,
    /// Calls made and, per status, how many returned it (for the drivers' reports).
    pub calls: u64,
    pub statuses: [u64; 4],
    /// The longest one call of the program took, with the oracle's checks after it.
    pub slowest_call: std::time::Duration,
}

/// The states from which a call may succeed, per the FMI 2.0 co-simulation state machine.
fn allowed(call: &str, s: Shadow) -> bool {
    let initialized = matches!(
        s,
        InitializationMode | StepComplete | StepFailed | Terminated | Error
    );
    match call {
        "setup" | "enter" => s == Instantiated,
        "exit" => s == InitializationMode,
        "terminate" => matches!(s, StepComplete | StepFailed),
        "reset" | "logging" | "state" => true,
        "set" => matches!(s, Instantiated | InitializationMode | StepComplete),
        "get" => initialized,
        "step" => s == StepComplete,
        "status" => matches!(s, StepComplete | StepFailed | Terminated),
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
            slowest_call: std::time::Duration::ZERO,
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
        if slot.shadow != Unknown {
            if status == OK || status == WARNING {
                assert!(
                    allowed(call, slot.shadow),
                    "{call} succeeded in state {:?}",
                    slot.shadow
                );
            }
        }
        if status == DISCARD {
            assert!(call == "step" || call == "status", "{call}: fmi2Discard");
        }
        if status == ERROR || (status == DISCARD && call == "step") {
            assert_eq!(
                image(slot.c),
                before,
                "{call}: a refused call changed the instance's data"
            );
        }
        slot.shadow = match status {
            OK | WARNING if slot.shadow == Unknown && call != "reset" => Unknown,
            OK | WARNING => ok_next,
            DISCARD if call == "step" => StepFailed,
            DISCARD => slot.shadow,
            _ if slot.shadow == Unknown => Unknown,
            _ => Error,
        };
    }

    fn instantiate(&mut self, input: &mut Input) {
        if self.slots.len() >= 3 {
            return;
        }
        let good = input.chance(85);
        let fmu_type = if good || input.chance(50) {
            1
        } else {
            input.int32()
        };
        let id = if good || input.chance(50) {
            COMMITTED_GUID
        } else {
            "{not-the-guid}"
        };
        let id = CString::new(id).unwrap();
        let name = match input.below(8) {
            0 => None,
            1 => Some(CString::new("").unwrap()),
            2 => Some(CString::new("100% %s %n").unwrap()),
            _ => Some(CString::new(format!("fuzz{}", self.slots.len())).unwrap()),
        };
        let mut cb = callbacks(discard, 0x5eed as *mut c_void);
        if !good && input.chance(30) {
            cb.logger = None;
        }
        let cb_ptr: *const CallbackFunctions = if !good && input.chance(20) {
            null()
        } else {
            &cb
        };
        let name_ptr = name.as_ref().map_or(null(), |n| n.as_ptr());
        let c = unsafe {
            fmi2Instantiate(
                name_ptr,
                fmu_type,
                id.as_ptr(),
                c"file:///tmp".as_ptr(),
                cb_ptr,
                0,
                input.u8() as c_int % 2,
            )
        };
        self.calls += 1;
        let valid = fmu_type == 1
            && !cb_ptr.is_null()
            && cb.logger.is_some()
            && name.as_ref().is_some_and(|n| !n.as_bytes().is_empty())
            && id.to_bytes() == COMMITTED_GUID.as_bytes();
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi2Instantiate: returned {c:?} for a request valid = {valid}"
        );
        if !c.is_null() {
            self.slots.push(Slot {
                c,
                shadow: Instantiated,
                states: Vec::new(),
            });
        }
    }

    fn free(&mut self, k: usize) {
        let mut slot = self.slots.swap_remove(k);
        for (mut s, _) in slot.states.drain(..) {
            assert_eq!(unsafe { fmi2FreeFMUstate(slot.c, &mut s) }, OK);
        }
        unsafe { fmi2FreeInstance(slot.c) };
        self.calls += 1;
    }

    // Long by design: one match arm per C function the fuzzer calls, so the dispatch
    // reads as the API's list; each arm is a few lines.
    fn one_call(&mut self, input: &mut Input) {
        let op = input.below(24);
        if op == 0 || self.slots.is_empty() {
            return self.instantiate(input);
        }
        let k = input.below(self.slots.len());
        let c = self.slots[k].c;
        let before = image(c);
        match op {
            1 => self.free(k),
            2 => {
                let (start, stop) = (input.real(), input.real());
                let s = unsafe {
                    fmi2SetupExperiment(
                        c,
                        input.u8() as c_int % 2,
                        input.real(),
                        start,
                        input.u8() as c_int % 2,
                        stop,
                    )
                };
                self.check(k, "setup", s, &before, Instantiated);
            }
            3 => {
                let s = unsafe { fmi2EnterInitializationMode(c) };
                self.check(k, "enter", s, &before, InitializationMode);
            }
            4 => {
                let s = unsafe { fmi2ExitInitializationMode(c) };
                self.check(k, "exit", s, &before, StepComplete);
            }
            5 => {
                let s = unsafe { fmi2Terminate(c) };
                self.check(k, "terminate", s, &before, Terminated);
            }
            6 => {
                let s = unsafe { fmi2Reset(c) };
                assert_eq!(s, OK, "fmi2Reset is allowed in every state but fatal");
                self.check(k, "reset", s, &before, Instantiated);
            }
            7..=10 => self.set(input, k, op, &before),
            11..=14 => self.get(input, k, op, &before),
            15 | 16 => self.step(input, k, &before),
            17 => {
                let mut state = if input.chance(50) && !self.slots[k].states.is_empty() {
                    self.slots[k].states.pop().unwrap().0
                } else {
                    null_mut()
                };
                let s = unsafe { fmi2GetFMUstate(c, &mut state) };
                let shadow = self.slots[k].shadow;
                self.check(k, "state", s, &before, shadow);
                if s == OK {
                    self.slots[k].states.push((state, shadow));
                } else if !state.is_null() {
                    // A refused call leaves a reused state as it was: keep it, to free it.
                    self.slots[k].states.push((state, Unknown));
                }
            }
            18 => {
                let n = self.slots[k].states.len();
                let (state, shadow) = if n > 0 && input.chance(90) {
                    self.slots[k].states[input.below(n)]
                } else {
                    (null_mut(), Error)
                };
                let s = unsafe { fmi2SetFMUstate(c, state) };
                self.check(k, "state", s, &before, shadow);
            }
            19 => {
                if !self.slots[k].states.is_empty() {
                    let i = input.below(self.slots[k].states.len());
                    let (mut state, _) = self.slots[k].states.swap_remove(i);
                    let s = unsafe { fmi2FreeFMUstate(c, &mut state) };
                    let shadow = self.slots[k].shadow;
                    self.check(k, "state", s, &before, shadow);
                    assert!(state.is_null(), "fmi2FreeFMUstate leaves *state NULL");
                }
            }
            20 => self.serialize(input, k, &before),
            21 => self.deserialize(input, k, &before),
            22 => {
                let kind = input.int32();
                let mut i: c_int = 0;
                let mut r: f64 = 0.0;
                let mut b: c_int = 0;
                let mut text: *const c_char = null();
                let s = match input.below(5) {
                    0 => unsafe { fmi2GetStatus(c, kind, &mut i) },
                    1 => unsafe { fmi2GetRealStatus(c, kind, &mut r) },
                    2 => unsafe { fmi2GetIntegerStatus(c, kind, &mut i) },
                    3 => unsafe { fmi2GetBooleanStatus(c, kind, &mut b) },
                    _ => unsafe { fmi2GetStringStatus(c, kind, &mut text) },
                };
                let shadow = self.slots[k].shadow;
                self.check(k, "status", s, &before, shadow);
                assert!(r.is_finite());
            }
            _ => {
                // The calls this FMU does not support, and logging.
                let shadow = self.slots[k].shadow;
                let cats = [
                    c"logEvents".as_ptr(),
                    c"noSuchCategory".as_ptr(),
                    c"logAll".as_ptr(),
                ];
                let n = input.below(4);
                let s = match input.below(5) {
                    0 => unsafe { fmi2CancelStep(c) },
                    1 => {
                        let (vr, mut out, seed) = ([1u32], [0.0f64], [1.0f64]);
                        unsafe {
                            fmi2GetDirectionalDerivative(
                                c,
                                vr.as_ptr(),
                                1,
                                vr.as_ptr(),
                                1,
                                seed.as_ptr(),
                                out.as_mut_ptr(),
                            )
                        }
                    }
                    2 => {
                        let (vr, order, value) = ([1u32], [1 as c_int], [0.0f64]);
                        unsafe {
                            fmi2SetRealInputDerivatives(
                                c,
                                vr.as_ptr(),
                                1,
                                order.as_ptr(),
                                value.as_ptr(),
                            )
                        }
                    }
                    3 => {
                        let (vr, order, mut value) = ([1u32], [1 as c_int], [0.0f64]);
                        unsafe {
                            fmi2GetRealOutputDerivatives(
                                c,
                                vr.as_ptr(),
                                1,
                                order.as_ptr(),
                                value.as_mut_ptr(),
                            )
                        }
                    }
                    _ => {
                        let p = if input.chance(10) {
                            null()
                        } else {
                            cats.as_ptr()
                        };
                        let s =
                            unsafe { fmi2SetDebugLogging(c, input.u8() as c_int % 2, n.min(3), p) };
                        // Logging touches no data, and keeps the state when it succeeds.
                        self.check(k, "logging", s, &before, shadow);
                        return;
                    }
                };
                assert_eq!(s, ERROR, "an unsupported call must be refused");
                self.check(k, "unsupported", s, &before, shadow);
            }
        }
    }

    fn set(&mut self, input: &mut Input, k: usize, op: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let n = input.below(4);
        let null_arrays = input.chance(5) && n > 0;
        let s = match op {
            7 => {
                let vr: Vec<u32> = (0..n).map(|_| input.vr(BaseType::Real)).collect();
                let v: Vec<f64> = (0..n).map(|_| input.real()).collect();
                let (pv, pval) = if null_arrays {
                    (null(), null())
                } else {
                    (vr.as_ptr(), v.as_ptr())
                };
                unsafe { fmi2SetReal(c, pv, n, pval) }
            }
            8 => {
                let vr: Vec<u32> = (0..n).map(|_| input.vr(BaseType::Integer)).collect();
                let v: Vec<c_int> = (0..n).map(|_| input.int32()).collect();
                let (pv, pval) = if null_arrays {
                    (null(), null())
                } else {
                    (vr.as_ptr(), v.as_ptr())
                };
                unsafe { fmi2SetInteger(c, pv, n, pval) }
            }
            9 => {
                let vr: Vec<u32> = (0..n).map(|_| input.vr(BaseType::Boolean)).collect();
                let v: Vec<c_int> = (0..n).map(|_| input.int32()).collect();
                let (pv, pval) = if null_arrays {
                    (null(), null())
                } else {
                    (vr.as_ptr(), v.as_ptr())
                };
                unsafe { fmi2SetBoolean(c, pv, n, pval) }
            }
            _ => {
                let vr: Vec<u32> = (0..n).map(|_| input.vr(BaseType::String)).collect();
                let text = [c"flight".as_ptr(), null(), c"%s%n".as_ptr()];
                let v: Vec<*const c_char> = (0..n).map(|_| text[input.below(3)]).collect();
                let (pv, pval) = if null_arrays {
                    (null(), null())
                } else {
                    (vr.as_ptr(), v.as_ptr())
                };
                unsafe { fmi2SetString(c, pv, n, pval) }
            }
        };
        let shadow = self.slots[k].shadow;
        self.check(k, "set", s, before, shadow);
    }

    fn get(&mut self, input: &mut Input, k: usize, op: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let n = input.below(5);
        let null_arrays = input.chance(5) && n > 0;
        let base = [
            BaseType::Real,
            BaseType::Integer,
            BaseType::Boolean,
            BaseType::String,
        ][op - 11];
        let vr: Vec<u32> = (0..n).map(|_| input.vr(base)).collect();
        let pv = if null_arrays { null() } else { vr.as_ptr() };
        let mut reals = vec![0.0f64; n];
        let mut ints = vec![0 as c_int; n];
        let mut texts = vec![null::<c_char>(); n];
        let s = unsafe {
            match base {
                BaseType::Real => fmi2GetReal(
                    c,
                    pv,
                    n,
                    if null_arrays {
                        null_mut()
                    } else {
                        reals.as_mut_ptr()
                    },
                ),
                BaseType::Integer => fmi2GetInteger(
                    c,
                    pv,
                    n,
                    if null_arrays {
                        null_mut()
                    } else {
                        ints.as_mut_ptr()
                    },
                ),
                BaseType::Boolean => fmi2GetBoolean(
                    c,
                    pv,
                    n,
                    if null_arrays {
                        null_mut()
                    } else {
                        ints.as_mut_ptr()
                    },
                ),
                BaseType::String => fmi2GetString(
                    c,
                    pv,
                    n,
                    if null_arrays {
                        null_mut()
                    } else {
                        texts.as_mut_ptr()
                    },
                ),
            }
        };
        let shadow = self.slots[k].shadow;
        self.check(k, "get", s, before, shadow);
        if s == OK {
            assert!(
                reals.iter().all(|v| v.is_finite()),
                "fmi2GetReal gave a non-finite value: {reals:?}"
            );
            assert!(
                texts
                    .iter()
                    .all(|t| !t.is_null() || base != BaseType::String)
            );
        }
    }

    fn step(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let (point, h) = input.step_arguments(c, 1);
        let s = unsafe { fmi2DoStep(c, point, h, input.u8() as c_int % 2) };
        self.check(k, "step", s, before, StepComplete);
        if s == OK {
            let reals = references(BaseType::Real);
            let mut out = vec![0.0; reals.len()];
            assert_eq!(
                unsafe { fmi2GetReal(c, reals.as_ptr(), reals.len(), out.as_mut_ptr()) },
                OK
            );
            assert!(
                out.iter().all(|v| v.is_finite()),
                "a non-finite output after a step: {out:?}"
            );
        }
    }

    fn serialize(&mut self, input: &mut Input, k: usize, before: &[u8]) {
        let c = self.slots[k].c;
        let Some(&(state, _)) = self.slots[k].states.first() else {
            return;
        };
        let mut size = 0usize;
        let s = unsafe { fmi2SerializedFMUstateSize(c, state, &mut size) };
        let shadow = self.slots[k].shadow;
        self.check(k, "state", s, before, shadow);
        if s != OK {
            return;
        }
        assert_eq!(size, SIZE);
        let wrong = input.chance(20);
        let len = if wrong { input.below(size + 17) } else { size };
        let mut blob = vec![0u8; len];
        let s = unsafe { fmi2SerializeFMUstate(c, state, blob.as_mut_ptr(), len) };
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
        let s = unsafe { fmi2DeSerializeFMUstate(c, blob.as_ptr(), blob.len(), &mut state) };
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
    let mut run = Run::new();
    let mut guard = 0;
    while !input.done() && guard < 400 {
        let began = std::time::Instant::now();
        run.one_call(&mut input);
        run.slowest_call = run.slowest_call.max(began.elapsed());
        guard += 1;
    }
    run.finish();
    run
}
