//! The FMI 2.0 co-simulation C ABI: short `extern "C"` shims over `Instance`.
//!
//! Every export that takes an instance runs inside one panic-catching boundary:
//! `call_lent` (`call` and, for the per-step calls with their call-free quick path,
//! `call_quick` are its two forms), where a panic becomes fmi2Fatal and a log message.
//! Instantiation and fmi2FreeInstance, which have no instance to log through, catch
//! their own. Every pointer is checked through `slice`, `slice_mut` and `out` (one helper
//! family that returns early with an error), but on the quick paths of the step and the
//! read, which check theirs in place (NULL or a zero count there declines to the full
//! path, which names the error). Signatures use only C types: `fmi2Boolean`
//! is `c_int`, structs come by pointer, no Rust enums or references.

#![allow(non_snake_case)]

use super::data::FsmState;
use super::description::{COMMITTED_GUID, MODEL_NAME};
use super::error::{FmiError, Status};
use super::instance::{Instance, Lent, Logger, Snapshot, mask};
use super::variables::{ApiType, BaseType};
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

type Component = *mut c_void;
pub(super) type FmuState = *mut c_void;
type Status_ = c_int;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

const FMI2_CO_SIMULATION: c_int = 1;

pub(super) fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Runs `body` on the instance behind `c`: NULL gives fmi2Error, an error is logged and
/// moves the state machine, a panic is caught and gives fmi2Fatal.
#[inline(always)]
pub(super) fn call(
    c: Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance) -> Result<Status, FmiError>,
) -> Status_ {
    call_lent(c, function, |lent| lent.with(body))
}

/// `call` for a body that borrows the instance only for parts of the call (fmi3DoStep,
/// which calls the master back between its segments): the one panic-catching boundary
/// of every export of both versions that takes an instance, the per-step calls included.
/// Everything is inside it, the logging of the call and the reporting of an error too;
/// a panic while reporting a panic is caught once more (`panicked`).
#[inline(always)]
pub(super) fn call_lent(
    c: Component,
    function: &'static str,
    body: impl FnOnce(&mut Lent) -> Result<Status, FmiError>,
) -> Status_ {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-NULL component is one this library returned at instantiation and
        // that has not been freed (the master's obligation under the standard); no
        // reference to it is alive but those this call lends out.
        let Some(mut lent) = (unsafe { Lent::new(c) }) else {
            return Status::Error as Status_;
        };
        if lent.with(|i| i.log.all) {
            log_call(&mut lent, function);
        }
        match body(&mut lent) {
            Ok(status) => status as Status_,
            Err(e) => failed(&mut lent, e),
        }
    }));
    match result {
        Ok(status) => status,
        Err(payload) => panicked(c, function, payload),
    }
}

/// `call` for the per-step calls, with a quick path: `quick` is their common case in code
/// that makes no call (`true` when it took the call, having logged nothing), inside a
/// catch_unwind of its own, which costs it nothing (callgrind counts the same without
/// the catch); else `body` decides, through `call_lent`, out of line. The quick path's shape is
/// kept for speed: folded into `body`, the step's calls on its rare branches cost the
/// common case a stack frame and spills (fmi2DoStep 138 instructions instead of 123,
/// fmi2GetReal of four states 119 instead of 100; 6 to 10 ns a step and read).
#[inline(always)]
pub(super) fn call_quick(
    c: Component,
    function: &'static str,
    quick: impl FnOnce(&mut Instance) -> bool,
    body: impl FnOnce(&mut Lent) -> Result<Status, FmiError>,
) -> Status_ {
    let quick = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as in `call_lent`.
        unsafe { Lent::new(c) }.is_some_and(|mut lent| lent.with(|i| !i.log.all && quick(i)))
    }));
    match quick {
        Ok(true) => Status::Ok as Status_,
        Ok(false) => full_path(c, function, body),
        Err(payload) => panicked(c, function, payload),
    }
}

/// `call_quick`'s full path.
#[inline(never)]
fn full_path(
    c: Component,
    function: &'static str,
    body: impl FnOnce(&mut Lent) -> Result<Status, FmiError>,
) -> Status_ {
    call_lent(c, function, body)
}

// The boundary's rare branches, out of line: the step and the read inline `call_lent`.

#[cold]
#[inline(never)]
fn log_call(lent: &mut Lent, function: &'static str) {
    testing::report_hook();
    lent.with(|i| i.log(Status::Ok, c"logAll", function));
}

#[cold]
#[inline(never)]
fn failed(lent: &mut Lent, e: FmiError) -> Status_ {
    testing::report_hook();
    lent.with(|i| i.fail(&e)) as Status_
}

/// Reports a panic caught at the boundary: fmi2Fatal, a log message, state fatal. Called
/// outside the first catch, so it has its own: should the report itself panic (the
/// message, the logger, anything), the instance is put in state fatal by a plain store
/// and fmi2Fatal returned with nothing logged, the second payload leaked, not dropped
/// (its drop could panic again).
#[cold]
#[inline(never)]
fn panicked(
    c: Component,
    function: &'static str,
    payload: Box<dyn std::any::Any + Send>,
) -> Status_ {
    let reported = catch_unwind(AssertUnwindSafe(|| {
        testing::report_hook();
        let message = panic_text(payload.as_ref());
        drop(payload);
        // SAFETY: as in `call_lent`; the lent of the call that panicked is gone.
        match unsafe { Lent::new(c) } {
            Some(mut lent) => lent.with(|i| i.fail(&FmiError::Panic { function, message })),
            None => Status::Fatal,
        }
    }));
    match reported {
        Ok(status) => status as Status_,
        Err(again) => {
            std::mem::forget(again);
            // SAFETY: as above.
            if let Some(mut lent) = unsafe { Lent::new(c) } {
                lent.with(|i| i.data.fsm = FsmState::Fatal);
            }
            Status::Fatal as Status_
        }
    }
}

/// An input array: `n = 0` gives an empty slice whatever the pointer, NULL with `n > 0`
/// an error.
pub(super) unsafe fn slice<'a, T>(
    p: *const T,
    n: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a [T], FmiError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FmiError::NullArgument { function, argument });
    }
    // SAFETY: the master passes an array of n elements (the standard's contract).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// An output array, as `slice`.
pub(super) unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a mut [T], FmiError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(FmiError::NullArgument { function, argument });
    }
    // SAFETY: as for `slice`, writable.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A single output value.
pub(super) unsafe fn out<'a, T>(
    p: *mut T,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a mut T, FmiError> {
    // SAFETY: non-NULL pointers from the master point to a writable T.
    unsafe { p.as_mut() }.ok_or(FmiError::NullArgument { function, argument })
}

/// A C string argument.
pub(super) unsafe fn string<'a>(
    p: *const c_char,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a CStr, FmiError> {
    if p.is_null() {
        return Err(FmiError::NullArgument { function, argument });
    }
    // SAFETY: the master passes NUL-terminated strings.
    Ok(unsafe { CStr::from_ptr(p) })
}

pub(super) fn ok(_: ()) -> Status {
    Status::Ok
}

#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// `categories` points to `n` C strings (or `n = 0`); `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> Status_ {
    const F: &str = "fmi2SetDebugLogging";
    call(c, F, |i| {
        let raw = unsafe { slice(categories, n, F, "categories") }?;
        let mut names = Vec::with_capacity(raw.len());
        for &p in raw {
            names.push(unsafe { string(p, F, "categories[i]") }?);
        }
        i.set_debug_logging(logging_on != 0, &names).map(ok)
    })
}

/// # Safety
/// Arguments as in the FMI 2.0 standard; `functions` points to a callbacks struct.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-NULL callbacks pointer points to the master's struct.
        let functions = unsafe { functions.as_ref() }?;
        let logger = functions.logger?;
        let env = functions.component_environment;
        let refuse = |name: &CStr, message: String| {
            let text = CString::new(format!("fmi2Instantiate: {message}")).unwrap_or_default();
            // SAFETY: the logger is the master's; the message goes as a "%s" argument.
            unsafe {
                logger(
                    env,
                    name.as_ptr(),
                    Status::Error as c_int,
                    c"logStatusError".as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                )
            };
            None
        };
        let name = match unsafe { string(instance_name, "fmi2Instantiate", "instanceName") } {
            Ok(n) if !n.is_empty() => n,
            _ => return refuse(c"?", "instanceName is NULL or empty".into()),
        };
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse(
                name,
                format!(
                    "fmuType = {fmu_type}: this FMU supports only Co-Simulation (fmi2CoSimulation = 1)"
                ),
            );
        }
        let expected = COMMITTED_GUID;
        match unsafe { string(fmu_guid, "fmi2Instantiate", "fmuGUID") } {
            Ok(g) if g.to_bytes() == expected.as_bytes() => {}
            Ok(g) => {
                return refuse(
                    name,
                    format!(
                        "GUID {} does not match {expected} of {MODEL_NAME}",
                        g.to_string_lossy()
                    ),
                );
            }
            Err(_) => return refuse(name, "fmuGUID is NULL".into()),
        }
        let resources =
            match unsafe { string(resource_location, "fmi2Instantiate", "fmuResourceLocation") } {
                Ok(r) => r.to_string_lossy().into_owned(),
                Err(_) => String::new(),
            };
        let instance = Instance::new(name.to_owned(), resources, logger, env, logging_on != 0);
        Some(Box::into_raw(Box::new(instance)) as Component)
    }));
    result.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` comes from `fmi2Instantiate` and is not used afterwards.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` was made by Box::into_raw in fmi2Instantiate.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    tolerance_defined: c_int,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: c_int,
    stop_time: f64,
) -> Status_ {
    call(c, "fmi2SetupExperiment", |i| {
        i.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
        .map(ok)
    })
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status_ {
    call(c, "fmi2EnterInitializationMode", |i| {
        i.enter_initialization_mode().map(ok)
    })
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status_ {
    call(c, "fmi2ExitInitializationMode", |i| {
        i.exit_initialization_mode().map(ok)
    })
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status_ {
    call(c, "fmi2Terminate", |i| i.terminate().map(ok))
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status_ {
    call(c, "fmi2Reset", |i| i.reset().map(ok))
}

/// A getter's full path: both arrays checked, then `read`, through `call`.
///
/// # Safety
/// As the getters': `vr` and `value` point to `nvr` elements.
unsafe fn get_through_call<T>(
    c: Component,
    name: &'static str,
    (vr, nvr): (*const u32, usize),
    value: *mut T,
    read: impl FnOnce(&mut Instance, &[u32], &mut [T]) -> Result<(), FmiError>,
) -> Status_ {
    call(c, name, |i| {
        let vrs = unsafe { slice(vr, nvr, name, "vr") }?;
        let out = unsafe { slice_mut(value, nvr, name, "value") }?;
        read(i, vrs, out).map(ok)
    })
}

macro_rules! getter {
    ($fname:ident, $name:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `vr` and `value` point to `nvr` elements; `c` comes from `fmi2Instantiate`.
        #[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(
            c: Component,
            vr: *const u32,
            nvr: usize,
            value: *mut $t,
        ) -> Status_ {
            unsafe { get_through_call(c, $name, (vr, nvr), value, |i, v, o| i.$method(v, o)) }
        }
    };
}

/// # Safety
/// `vr` and `value` point to `nvr` elements; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *mut f64,
) -> Status_ {
    const F: &str = "fmi2GetReal";
    let quick = |i: &mut Instance| {
        // SAFETY: as in `slice` and `slice_mut` (the master passes arrays of nvr elements).
        nvr > 0 && !vr.is_null() && !value.is_null() && {
            let vrs = unsafe { std::slice::from_raw_parts(vr, nvr) };
            let out = unsafe { std::slice::from_raw_parts_mut(value, nvr) };
            i.quick_read(mask::GET, vrs, out)
        }
    };
    call_quick(c, F, quick, |lent| {
        let vrs = unsafe { slice(vr, nvr, F, "vr") }?;
        let out = unsafe { slice_mut(value, nvr, F, "value") }?;
        lent.with(|i| i.get_real(vrs, out)).map(ok)
    })
}

getter!(fmi2GetInteger, "fmi2GetInteger", c_int, get_integer);
getter!(fmi2GetBoolean, "fmi2GetBoolean", c_int, get_boolean);
getter!(fmi2GetString, "fmi2GetString", *const c_char, get_string);

/// # Safety
/// `vr` and `value` point to `nvr` elements; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
) -> Status_ {
    const F: &str = "fmi2SetReal";
    call(c, F, |i| {
        let vrs = unsafe { slice(vr, nvr, F, "vr") }?;
        let values = unsafe { slice(value, nvr, F, "value") }?;
        i.set_real(vrs, values).map(ok)
    })
}

/// # Safety
/// `vr` and `value` point to `nvr` elements; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const c_int,
) -> Status_ {
    const F: &str = "fmi2SetInteger";
    call(c, F, |i| {
        let vrs = unsafe { slice(vr, nvr, F, "vr") }?;
        let values = unsafe { slice(value, nvr, F, "value") }?;
        i.set_integer(vrs, values).map(ok)
    })
}

/// # Safety
/// `vr` and `value` point to `nvr` elements; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const c_int,
) -> Status_ {
    const F: &str = "fmi2SetBoolean";
    call(c, F, |i| {
        let vrs = unsafe { slice(vr, nvr, F, "vr") }?;
        let values = unsafe { slice(value, nvr, F, "value") }?;
        i.set_boolean(vrs, values).map(ok)
    })
}

/// # Safety
/// `vr` and `value` point to `nvr` elements; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const *const c_char,
) -> Status_ {
    const F: &str = "fmi2SetString";
    call(c, F, |i| {
        let vrs = unsafe { slice(vr, nvr, F, "vr") }?;
        for &p in unsafe { slice(value, nvr, F, "value") }? {
            unsafe { string(p, F, "value[i]") }?;
        }
        i.set_read_only(F, mask::SET, ApiType::fmi2(BaseType::String), vrs)
            .map(ok)
    })
}

/// The snapshot behind an FMU state pointer, refusing NULL and foreign pointers.
pub(super) unsafe fn snapshot<'a>(
    state: FmuState,
    function: &'static str,
) -> Result<&'a mut Snapshot, FmiError> {
    // SAFETY: a non-NULL state comes from fmi2GetFMUstate or fmi2DeSerializeFMUstate.
    // Each version's spelling of the argument.
    let argument = if function.starts_with("fmi3") {
        "FMUState"
    } else {
        "FMUstate"
    };
    let s = unsafe { (state as *mut Snapshot).as_mut() }
        .ok_or(FmiError::NullArgument { function, argument })?;
    if !s.is_valid() {
        return Err(FmiError::BadFmuState {
            function,
            reason: "not an FMU state of this FMU".into(),
        });
    }
    Ok(s)
}

/// Stores `data` in `*slot`, reusing the snapshot there if there is one.
pub(super) unsafe fn store(
    slot: &mut FmuState,
    data: super::data::InstanceData,
    function: &'static str,
) -> Result<(), FmiError> {
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(Snapshot::new(data))) as FmuState;
    } else {
        unsafe { snapshot(*slot, function) }?.data = data;
    }
    Ok(())
}

/// The FMU state operations of both versions: `function` and `allowed` are the calling
/// version's name and mask, `argument` its name for the state pointer.
pub(super) mod fmu_state {
    use super::super::error::{FmiError, Status};
    use super::super::instance::{Instance, Snapshot};
    use super::super::serialize;
    use super::{FmuState, out, slice, slice_mut, snapshot, store};

    pub unsafe fn get(
        i: &mut Instance,
        function: &'static str,
        allowed: u32,
        argument: &'static str,
        state: *mut FmuState,
    ) -> Result<Status, FmiError> {
        i.check_state(function, allowed)?;
        let slot = unsafe { out(state, function, argument) }?;
        unsafe { store(slot, i.data, function) }.map(super::ok)
    }

    pub unsafe fn set(
        i: &mut Instance,
        function: &'static str,
        allowed: u32,
        state: FmuState,
    ) -> Result<Status, FmiError> {
        i.check_state(function, allowed)?;
        let data = unsafe { snapshot(state, function) }?.data;
        i.adopt(data);
        Ok(Status::Ok)
    }

    pub unsafe fn free(
        i: &mut Instance,
        function: &'static str,
        allowed: u32,
        argument: &'static str,
        state: *mut FmuState,
    ) -> Result<Status, FmiError> {
        i.check_state(function, allowed)?;
        let slot = unsafe { out(state, function, argument) }?;
        if !slot.is_null() {
            unsafe { snapshot(*slot, function) }?;
            // SAFETY: checked to be a snapshot made by Box::into_raw here.
            drop(unsafe { Box::from_raw(*slot as *mut Snapshot) });
            *slot = std::ptr::null_mut();
        }
        Ok(Status::Ok)
    }

    pub unsafe fn size(
        i: &mut Instance,
        function: &'static str,
        allowed: u32,
        state: FmuState,
        size: *mut usize,
    ) -> Result<Status, FmiError> {
        i.check_state(function, allowed)?;
        unsafe { snapshot(state, function) }?;
        *unsafe { out(size, function, "size") }? = serialize::SIZE;
        Ok(Status::Ok)
    }

    /// `size_function` is the version's name of the size query, for the message.
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn serialize(
        i: &mut Instance,
        function: &'static str,
        allowed: u32,
        size_function: &'static str,
        state: FmuState,
        bytes: *mut u8,
        size: usize,
    ) -> Result<Status, FmiError> {
        i.check_state(function, allowed)?;
        let data = unsafe { snapshot(state, function) }?.data;
        if size < serialize::SIZE {
            return Err(FmiError::InvalidArgument {
                function,
                message: format!(
                    "size = {size} bytes is too small: the state needs {} ({size_function})",
                    serialize::SIZE
                ),
            });
        }
        let buf = unsafe { slice_mut(bytes, serialize::SIZE, function, "serializedState") }?;
        serialize::serialize(&data, buf);
        Ok(Status::Ok)
    }

    pub unsafe fn deserialize(
        i: &mut Instance,
        function: &'static str,
        allowed: u32,
        argument: &'static str,
        bytes: *const u8,
        size: usize,
        state: *mut FmuState,
    ) -> Result<Status, FmiError> {
        i.check_state(function, allowed)?;
        let blob = unsafe { slice(bytes, size, function, "serializedState") }?;
        let slot = unsafe { out(state, function, argument) }?;
        let data = serialize::deserialize(blob)
            .map_err(|reason| FmiError::BadFmuState { function, reason })?;
        unsafe { store(slot, data, function) }.map(super::ok)
    }
}

/// # Safety
/// `state` points to an `fmi2FMUstate` (NULL or one from this FMU).
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status_ {
    const F: &str = "fmi2GetFMUstate";
    call(c, F, |i| unsafe {
        fmu_state::get(i, F, mask::FMU_STATE, "FMUstate", state)
    })
}

/// # Safety
/// `state` comes from this FMU.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status_ {
    const F: &str = "fmi2SetFMUstate";
    call(c, F, |i| unsafe {
        fmu_state::set(i, F, mask::FMU_STATE, state)
    })
}

/// # Safety
/// `state` points to an `fmi2FMUstate` (NULL or one from this FMU).
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Status_ {
    const F: &str = "fmi2FreeFMUstate";
    call(c, F, |i| unsafe {
        fmu_state::free(i, F, mask::FMU_STATE, "FMUstate", state)
    })
}

/// # Safety
/// `state` comes from this FMU; `size` is writable.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Status_ {
    const F: &str = "fmi2SerializedFMUstateSize";
    call(c, F, |i| unsafe {
        fmu_state::size(i, F, mask::FMU_STATE, state, size)
    })
}

/// # Safety
/// `state` comes from this FMU; `bytes` has room for `size` bytes.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    state: FmuState,
    bytes: *mut u8,
    size: usize,
) -> Status_ {
    const F: &str = "fmi2SerializeFMUstate";
    call(c, F, |i| unsafe {
        fmu_state::serialize(
            i,
            F,
            mask::FMU_STATE,
            "fmi2SerializedFMUstateSize",
            state,
            bytes,
            size,
        )
    })
}

/// # Safety
/// `bytes` points to `size` bytes; `state` points to an `fmi2FMUstate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    bytes: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Status_ {
    const F: &str = "fmi2DeSerializeFMUstate";
    call(c, F, |i| unsafe {
        fmu_state::deserialize(i, F, mask::FMU_STATE, "FMUstate", bytes, size, state)
    })
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    _unknown: *const u32,
    _n_unknown: usize,
    _known: *const u32,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Status_ {
    const F: &str = "fmi2GetDirectionalDerivative";
    call(c, F, |_| {
        Err(FmiError::NotProvided {
            function: F,
            capability: "providesDirectionalDerivative",
        })
    })
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const u32,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status_ {
    const F: &str = "fmi2SetRealInputDerivatives";
    call(c, F, |_| {
        Err(FmiError::NotProvided {
            function: F,
            capability: "canInterpolateInputs",
        })
    })
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const u32,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status_ {
    const F: &str = "fmi2GetRealOutputDerivatives";
    call(c, F, |_| {
        Err(FmiError::NotProvided {
            function: F,
            capability: "maxOutputDerivativeOrder > 0",
        })
    })
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_prior: c_int,
) -> Status_ {
    let (current, h) = (current_communication_point, communication_step_size);
    call_quick(
        c,
        "fmi2DoStep",
        |i| i.quick_step(mask::DO_STEP, current, h),
        |lent| lent.with(|i| i.do_step(current, h)).map(ok),
    )
}

/// # Safety
/// `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status_ {
    // Steps are never asynchronous, so there is never a step in progress to cancel.
    call(c, "fmi2CancelStep", |i| {
        i.check_state("fmi2CancelStep", mask::CANCEL_STEP).map(ok)
    })
}

const DO_STEP_STATUS: c_int = 0;
const LAST_SUCCESSFUL_TIME: c_int = 2;
const TERMINATED: c_int = 3;

/// # Safety
/// `value` is writable; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut c_int) -> Status_ {
    const F: &str = "fmi2GetStatus";
    call(c, F, |i| {
        i.status_check(F)?;
        let v = unsafe { out(value, F, "value") }?;
        match kind {
            DO_STEP_STATUS => *v = i.data.last_step_status,
            _ => return Err(FmiError::StatusUnavailable { function: F, kind }),
        }
        Ok(Status::Ok)
    })
}

/// # Safety
/// `value` is writable; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status_ {
    const F: &str = "fmi2GetRealStatus";
    call(c, F, |i| {
        i.status_check(F)?;
        let v = unsafe { out(value, F, "value") }?;
        match kind {
            LAST_SUCCESSFUL_TIME => *v = i.data.last_successful_time,
            _ => return Err(FmiError::StatusUnavailable { function: F, kind }),
        }
        Ok(Status::Ok)
    })
}

/// # Safety
/// `value` is writable; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Component,
    kind: c_int,
    value: *mut c_int,
) -> Status_ {
    const F: &str = "fmi2GetIntegerStatus";
    call(c, F, |i| {
        i.status_check(F)?;
        unsafe { out(value, F, "value") }?;
        Err(FmiError::StatusUnavailable { function: F, kind })
    })
}

/// # Safety
/// `value` is writable; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Component,
    kind: c_int,
    value: *mut c_int,
) -> Status_ {
    const F: &str = "fmi2GetBooleanStatus";
    call(c, F, |i| {
        i.status_check(F)?;
        let v = unsafe { out(value, F, "value") }?;
        match kind {
            // The slave never asks to end the simulation.
            TERMINATED => *v = 0,
            _ => return Err(FmiError::StatusUnavailable { function: F, kind }),
        }
        Ok(Status::Ok)
    })
}

/// # Safety
/// `value` is writable; `c` comes from `fmi2Instantiate`.
#[cfg_attr(not(feature = "fmi3"), unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Component,
    kind: c_int,
    value: *mut *const c_char,
) -> Status_ {
    const F: &str = "fmi2GetStringStatus";
    call(c, F, |i| {
        i.status_check(F)?;
        unsafe { out(value, F, "value") }?;
        Err(FmiError::StatusUnavailable { function: F, kind })
    })
}

/// For tests and benchmarks in Rust, which cannot define a C-variadic logger.
#[doc(hidden)]
pub mod testing {
    use super::{CallbackFunctions, Logger};
    use std::ffi::{c_char, c_int, c_void};

    /// A logger that takes the one argument the FMU always passes after its "%s" format.
    pub type FixedLogger = extern "C" fn(
        *mut c_void,
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const c_char,
    );

    /// A logger that drops every message.
    pub extern "C" fn discard(
        _: *mut c_void,
        _: *const c_char,
        _: c_int,
        _: *const c_char,
        _: *const c_char,
        _: *const c_char,
    ) {
    }

    /// Unit tests' hook into the boundary's reporting (`log_call`, `failed`,
    /// `panicked`): each of the next `n` reports on this thread panics. Nothing outside
    /// `cfg(test)`, so the library's reports are untouched.
    #[cfg(test)]
    pub(super) fn panic_in_reports(n: u32) {
        REPORT_PANICS.set(n);
    }

    #[cfg(test)]
    thread_local! {
        static REPORT_PANICS: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
    }

    #[inline(always)]
    pub(super) fn report_hook() {
        #[cfg(test)]
        if REPORT_PANICS.get() > 0 {
            REPORT_PANICS.set(REPORT_PANICS.get() - 1);
            panic!("injected into the report");
        }
    }

    /// Callbacks with `logger` as the logger and `env` as `componentEnvironment`.
    pub fn callbacks(logger: FixedLogger, env: *mut c_void) -> CallbackFunctions {
        // SAFETY: every message goes as exactly one argument after "%s", and on x86-64
        // System V a variadic call passes it in the same register as this fixed signature.
        let logger = unsafe { std::mem::transmute::<FixedLogger, Logger>(logger) };
        CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: env,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    static MESSAGES: Mutex<Vec<(c_int, String)>> = Mutex::new(Vec::new());

    extern "C" fn record(
        _: *mut c_void,
        _: *const c_char,
        status: c_int,
        _: *const c_char,
        _: *const c_char,
        message: *const c_char,
    ) {
        let text = unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned();
        MESSAGES.lock().unwrap().push((status, text));
    }

    /// A co-simulation instance named `name` with the callbacks `cb` (the instance copies
    /// them); never NULL.
    fn instantiate(cb: &CallbackFunctions, name: &CStr, logging_on: c_int) -> Component {
        let g = CString::new(crate::fmi::description::guid()).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                1,
                g.as_ptr(),
                std::ptr::null(),
                cb,
                0,
                logging_on,
            )
        };
        assert!(!c.is_null());
        c
    }

    /// A panic inside an export is caught: fmi2Fatal, a log message, and the instance is
    /// in state fatal, where every further call is refused.
    #[test]
    fn a_panic_becomes_fmi2_fatal() {
        let cb = testing::callbacks(record, std::ptr::null_mut());
        let c = instantiate(&cb, c"panics", 0);
        let status = call(c, "fmi2Test", |_| panic!("boom"));
        assert_eq!(status, Status::Fatal as c_int);
        let (st, msg) = MESSAGES.lock().unwrap().last().cloned().unwrap();
        assert_eq!(st, Status::Fatal as c_int);
        assert_eq!(msg, "fmi2Test: internal error (panic): boom");
        assert_eq!(unsafe { fmi2Reset(c) }, Status::Error as c_int);
        assert_eq!(
            MESSAGES.lock().unwrap().last().unwrap().1,
            "fmi2Reset: not allowed in state fatal"
        );
        unsafe { fmi2FreeInstance(c) };
    }

    /// The quick path of the per-step calls is inside the boundary too: a panic there is
    /// fmi2Fatal, as anywhere else.
    #[test]
    fn a_panic_on_the_quick_path_becomes_fmi2_fatal() {
        let cb = testing::callbacks(testing::discard, std::ptr::null_mut());
        let c = instantiate(&cb, c"panics", 0);
        let status = call_quick(c, "fmi2Test", |_| panic!("boom"), |_| Ok(Status::Ok));
        assert_eq!(status, Status::Fatal as c_int);
        assert_eq!(unsafe { fmi2Reset(c) }, Status::Error as c_int);
        unsafe { fmi2FreeInstance(c) };
    }

    type Log = Vec<(c_int, String)>;

    /// A logger that records into the `Log` its environment points to (one per test, so
    /// tests in parallel do not see each other's messages).
    extern "C" fn record_into(
        env: *mut c_void,
        _: *const c_char,
        status: c_int,
        _: *const c_char,
        _: *const c_char,
        message: *const c_char,
    ) {
        let text = unsafe { CStr::from_ptr(message) }.to_string_lossy();
        unsafe { &mut *(env as *mut Log) }.push((status, text.into_owned()));
    }

    /// An instance logging into `*log` (a raw pointer: the test reads the log between
    /// calls, the logger writes it during them).
    fn instance(log: *mut Log, logging_on: c_int) -> Component {
        let cb = testing::callbacks(record_into, log as *mut c_void);
        let c = instantiate(&cb, c"reports", logging_on);
        c
    }

    /// The state is fatal: every further call is refused (with fmi2Error).
    fn assert_fatal(c: Component) {
        assert_eq!(unsafe { fmi2Reset(c) }, Status::Error as c_int);
        assert_eq!(unsafe { fmi2Terminate(c) }, Status::Error as c_int);
    }

    /// Reporting an error is inside the boundary: a panic there is fmi2Fatal, reported
    /// as a panic of the function.
    #[test]
    fn a_panic_while_reporting_an_error_becomes_fmi2_fatal() {
        let mut log = Log::new();
        let c = instance(&raw mut log, 0);
        testing::panic_in_reports(1);
        let status = call(c, "fmi2Test", |_| {
            Err(FmiError::NotProvided {
                function: "fmi2Test",
                capability: "none",
            })
        });
        assert_eq!(status, Status::Fatal as c_int);
        assert_eq!(
            log.last().unwrap(),
            &(
                Status::Fatal as c_int,
                "fmi2Test: internal error (panic): injected into the report".into()
            )
        );
        assert_fatal(c);
        unsafe { fmi2FreeInstance(c) };
    }

    /// A panic while reporting a panic is caught again: fmi2Fatal, state fatal, nothing
    /// logged, on the full path and the quick path alike.
    #[test]
    fn a_panic_while_reporting_a_panic_still_returns_fmi2_fatal() {
        let mut log = Log::new();
        let c = instance(&raw mut log, 0);
        testing::panic_in_reports(1);
        assert_eq!(
            call(c, "fmi2Test", |_| panic!("boom")),
            Status::Fatal as c_int
        );
        assert!(log.is_empty(), "{log:?}");
        assert_fatal(c);
        unsafe { fmi2FreeInstance(c) };

        let mut log = Log::new();
        let c = instance(&raw mut log, 0);
        testing::panic_in_reports(1);
        let status = call_quick(c, "fmi2Test", |_| panic!("boom"), |_| Ok(Status::Ok));
        assert_eq!(status, Status::Fatal as c_int);
        assert!(log.is_empty(), "{log:?}");
        assert_fatal(c);
        unsafe { fmi2FreeInstance(c) };
    }

    /// Logging the call (logAll) is inside the boundary too, on both paths: a panic
    /// there is fmi2Fatal, and the body never runs.
    #[test]
    fn a_panic_while_logging_the_call_becomes_fmi2_fatal() {
        let mut log = Log::new();
        let c = instance(&raw mut log, 1);
        assert_eq!(
            unsafe { fmi2SetDebugLogging(c, 1, 0, std::ptr::null()) },
            Status::Ok as c_int
        );
        testing::panic_in_reports(1);
        let status = call(c, "fmi2Test", |_| {
            unreachable!("the body runs after the log")
        });
        assert_eq!(status, Status::Fatal as c_int);
        assert_eq!(
            log.last().unwrap().1,
            "fmi2Test: internal error (panic): injected into the report"
        );
        assert_fatal(c);
        unsafe { fmi2FreeInstance(c) };

        let mut log = Log::new();
        let c = instance(&raw mut log, 1);
        unsafe { fmi2SetDebugLogging(c, 1, 0, std::ptr::null()) };
        testing::panic_in_reports(2);
        let status = call_quick(c, "fmi2Test", |_| true, |_| Ok(Status::Ok));
        assert_eq!(status, Status::Fatal as c_int);
        assert_fatal(c);
        unsafe { fmi2FreeInstance(c) };
    }
}
