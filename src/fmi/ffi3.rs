//! The FMI 3.0 co-simulation C ABI: short `extern "C"` shims over the same `Instance` as
//! FMI 2.0's, through the same panic-catching boundary (`ffi::call`, `call_quick`) and
//! pointer helpers; the step itself (segments, intermediateUpdate) is `Lent::do_step3`.
//!
//! Built with the `fmi3` feature these are the library's exports (and FMI 2.0's are not);
//! without it they are plain Rust functions, so the tests drive both APIs from one build.
//! `fmi3Boolean` is C's `bool`; it is taken as a byte (any non-zero value is true) so a
//! master's stray value is never undefined behaviour.

#![allow(non_snake_case)]

use super::data::FsmState;
use super::description::{COMMITTED_INSTANTIATION_TOKEN, MODEL_NAME};
use super::error::{FmiError, Status};
use super::ffi::{FmuState, call, call_quick, fmu_state, ok, out, slice, slice_mut, string};
use super::instance::{
    Fmi3Options, Instance, IntermediateUpdate, IntermediateUpdate3, Lent, LogMessage3,
};
use super::instance3::mask3;
use super::variables::ApiType;
use std::ffi::{CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

type Instance3 = *mut c_void;
type Status_ = c_int;
type Bool = u8;
type ValueReference = u32;

#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// # Safety
/// `categories` points to `n` C strings (or `n = 0`); `c` comes from an instantiate call.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Instance3,
    logging_on: Bool,
    n: usize,
    categories: *const *const c_char,
) -> Status_ {
    const F: &str = "fmi3SetDebugLogging";
    call(c, F, |i| {
        let raw = unsafe { slice(categories, n, F, "categories") }?;
        let mut names = Vec::with_capacity(raw.len());
        for &p in raw {
            names.push(unsafe { string(p, F, "categories[i]") }?);
        }
        i.set_debug_logging3(logging_on != 0, &names).map(ok)
    })
}

/// Logs a refused instantiation through `logMessage` (when there is one).
fn refuse(log: Option<LogMessage3>, env: *mut c_void, message: String) -> Instance3 {
    if let Some(log) = log {
        let text = CString::new(message.replace('\0', "?")).unwrap_or_default();
        // SAFETY: the master's callback; both strings are NUL-terminated.
        unsafe {
            log(
                env,
                Status::Error as c_int,
                c"logStatusError".as_ptr(),
                text.as_ptr(),
            )
        };
    }
    std::ptr::null_mut()
}

/// The refusal of an interface this FMU does not implement, inside a catch as every
/// export's code: NULL, and the reason logged if the report itself does not fail.
fn only_co_simulation(function: &str, log: Option<LogMessage3>, env: *mut c_void) -> Instance3 {
    let refused = catch_unwind(AssertUnwindSafe(|| {
        refuse(
            log,
            env,
            format!("{function}: this FMU supports only Co-Simulation"),
        )
    }));
    refused.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// Arguments as in the FMI 3.0 standard.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: Bool,
    logging_on: Bool,
    event_mode_used: Bool,
    early_return_allowed: Bool,
    _required_intermediate_variables: *const ValueReference,
    n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage3>,
    intermediate_update: Option<IntermediateUpdate3>,
) -> Instance3 {
    const F: &str = "fmi3InstantiateCoSimulation";
    let env = instance_environment;
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name = match unsafe { string(instance_name, F, "instanceName") } {
            Ok(n) if !n.is_empty() => n,
            _ => {
                return refuse(
                    log_message,
                    env,
                    format!("{F}: instanceName is NULL or empty"),
                );
            }
        };
        let expected = COMMITTED_INSTANTIATION_TOKEN;
        match unsafe { string(instantiation_token, F, "instantiationToken") } {
            Ok(t) if t.to_bytes() == expected.as_bytes() => {}
            Ok(t) => {
                return refuse(
                    log_message,
                    env,
                    format!(
                        "{F}: instantiationToken {} does not match {expected} of {MODEL_NAME}",
                        t.to_string_lossy()
                    ),
                );
            }
            Err(_) => {
                return refuse(log_message, env, format!("{F}: instantiationToken is NULL"));
            }
        }
        if n_required_intermediate_variables > 0 {
            return refuse(
                log_message,
                env,
                format!(
                    "{F}: nRequiredIntermediateVariables = {n_required_intermediate_variables}: no variable of this FMU has intermediateUpdate = true (intermediateUpdate reports event times only)"
                ),
            );
        }
        let resources = match unsafe { string(resource_path, F, "resourcePath") } {
            Ok(r) => r.to_string_lossy().into_owned(),
            Err(_) => String::new(),
        };
        let options = Fmi3Options {
            event_mode_used: event_mode_used != 0,
            early_return_allowed: early_return_allowed != 0,
            // SAFETY: the master's callback, with the environment it gave for it.
            intermediate_update: intermediate_update
                .map(|update| unsafe { IntermediateUpdate::new(update, env) }),
        };
        let instance = Instance::new_fmi3(
            name.to_owned(),
            resources,
            log_message,
            env,
            logging_on != 0,
            options,
        );
        Box::into_raw(Box::new(instance)) as Instance3
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// Arguments as in the FMI 3.0 standard.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: Bool,
    _logging_on: Bool,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage3>,
) -> Instance3 {
    only_co_simulation(
        "fmi3InstantiateModelExchange",
        log_message,
        instance_environment,
    )
}

/// # Safety
/// Arguments as in the FMI 3.0 standard.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: Bool,
    _logging_on: Bool,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage3>,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> Instance3 {
    only_co_simulation(
        "fmi3InstantiateScheduledExecution",
        log_message,
        instance_environment,
    )
}

/// # Safety
/// `c` comes from `fmi3InstantiateCoSimulation` and is not used afterwards.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3FreeInstance(c: Instance3) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // From inside intermediateUpdate the step that called back still holds the
        // instance: freeing it there is refused (the standard does not allow the call),
        // with a message, and the instance left as it is.
        // SAFETY: `c` was made by Box::into_raw at instantiation and not yet freed.
        let in_callback = unsafe { Lent::new(c) }.is_some_and(|mut lent| {
            lent.with(|i| {
                let busy = i.data.fsm == FsmState::IntermediateUpdateMode;
                if busy {
                    i.fail(&FmiError::NotAllowed {
                        function: "fmi3FreeInstance",
                        state: i.data.fsm,
                    });
                }
                busy
            })
        });
        if !in_callback {
            // SAFETY: as above; nothing else holds the instance now.
            drop(unsafe { Box::from_raw(c as *mut Instance) });
        }
    }));
}

/// # Safety
/// `c` comes from `fmi3InstantiateCoSimulation`.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Instance3,
    tolerance_defined: Bool,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Bool,
    stop_time: f64,
) -> Status_ {
    call(c, "fmi3EnterInitializationMode", |i| {
        i.enter_initialization_mode3(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
        .map(ok)
    })
}

macro_rules! lifecycle {
    ($fname:ident, $name:literal, $method:ident) => {
        /// # Safety
        /// `c` comes from `fmi3InstantiateCoSimulation`.
        #[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(c: Instance3) -> Status_ {
            call(c, $name, |i| i.$method().map(ok))
        }
    };
}

lifecycle!(
    fmi3ExitInitializationMode,
    "fmi3ExitInitializationMode",
    exit_initialization_mode3
);
lifecycle!(fmi3EnterEventMode, "fmi3EnterEventMode", enter_event_mode);
lifecycle!(fmi3EnterStepMode, "fmi3EnterStepMode", enter_step_mode);
lifecycle!(fmi3Terminate, "fmi3Terminate", terminate3);
lifecycle!(fmi3Reset, "fmi3Reset", reset3);

/// Checks FMI 3.0's `nValues` against `nValueReferences`: every variable is a scalar.
fn scalar_count(function: &'static str, nvr: usize, n_values: usize) -> Result<(), FmiError> {
    if n_values != nvr {
        return Err(FmiError::InvalidArgument {
            function,
            message: format!(
                "nValues = {n_values} but the {nvr} value references name {nvr} scalar values (this FMU has no arrays)"
            ),
        });
    }
    Ok(())
}

/// A getter's full path: the count and both arrays checked, then `read`, through `call`.
///
/// # Safety
/// As the getters': `vr` points to `nvr` and `values` to `n_values` elements.
unsafe fn get_through_call<T>(
    c: Instance3,
    name: &'static str,
    (vr, nvr): (*const ValueReference, usize),
    (values, n_values): (*mut T, usize),
    read: impl FnOnce(&mut Instance, &[u32], &mut [T]) -> Result<(), FmiError>,
) -> Status_ {
    call(c, name, |i| {
        scalar_count(name, nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, name, "valueReferences") }?;
        let out = unsafe { slice_mut(values, nvr, name, "values") }?;
        read(i, vrs, out).map(ok)
    })
}

macro_rules! getter {
    ($fname:ident, $name:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `vr` points to `nvr` and `values` to `n_values` elements.
        #[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(
            c: Instance3,
            vr: *const ValueReference,
            nvr: usize,
            values: *mut $t,
            n_values: usize,
        ) -> Status_ {
            unsafe {
                get_through_call(c, $name, (vr, nvr), (values, n_values), |i, v, o| {
                    i.$method(v, o)
                })
            }
        }
    };
}

/// # Safety
/// `vr` points to `nvr` and `values` to `n_values` elements.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Instance3,
    vr: *const ValueReference,
    nvr: usize,
    values: *mut f64,
    n_values: usize,
) -> Status_ {
    const F: &str = "fmi3GetFloat64";
    let quick = |i: &mut Instance| {
        // SAFETY: as in `slice` and `slice_mut` (the master passes arrays of nvr elements).
        n_values == nvr && nvr > 0 && !vr.is_null() && !values.is_null() && {
            let vrs = unsafe { std::slice::from_raw_parts(vr, nvr) };
            let out = unsafe { std::slice::from_raw_parts_mut(values, nvr) };
            i.quick_read(mask3::GET, vrs, out)
        }
    };
    call_quick(c, F, quick, |lent| {
        scalar_count(F, nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, F, "valueReferences") }?;
        let out = unsafe { slice_mut(values, nvr, F, "values") }?;
        lent.with(|i| i.get_float64(vrs, out)).map(ok)
    })
}

getter!(fmi3GetInt32, "fmi3GetInt32", i32, get_int32);
getter!(fmi3GetInt64, "fmi3GetInt64", i64, get_int64);
getter!(fmi3GetBoolean, "fmi3GetBoolean", Bool, get_boolean3);
getter!(fmi3GetString, "fmi3GetString", *const c_char, get_string3);

macro_rules! setter {
    ($fname:ident, $name:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `vr` points to `nvr` and `values` to `n_values` elements.
        #[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(
            c: Instance3,
            vr: *const ValueReference,
            nvr: usize,
            values: *const $t,
            n_values: usize,
        ) -> Status_ {
            call(c, $name, |i| {
                scalar_count($name, nvr, n_values)?;
                let vrs = unsafe { slice(vr, nvr, $name, "valueReferences") }?;
                let values = unsafe { slice(values, nvr, $name, "values") }?;
                i.$method(vrs, values).map(ok)
            })
        }
    };
}

setter!(fmi3SetFloat64, "fmi3SetFloat64", f64, set_float64);
setter!(fmi3SetInt64, "fmi3SetInt64", i64, set_int64);
setter!(fmi3SetBoolean, "fmi3SetBoolean", Bool, set_boolean3);

/// # Safety
/// `vr` points to `nvr` and `values` to `n_values` elements.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetInt32(
    c: Instance3,
    vr: *const ValueReference,
    nvr: usize,
    values: *const i32,
    n_values: usize,
) -> Status_ {
    const F: &str = "fmi3SetInt32";
    call(c, F, |i| {
        scalar_count(F, nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, F, "valueReferences") }?;
        unsafe { slice(values, nvr, F, "values") }?;
        i.set_read_only(F, mask3::SET, ApiType::INT32, vrs).map(ok)
    })
}

/// # Safety
/// `vr` points to `nvr` and `values` to `n_values` C strings.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetString(
    c: Instance3,
    vr: *const ValueReference,
    nvr: usize,
    values: *const *const c_char,
    n_values: usize,
) -> Status_ {
    const F: &str = "fmi3SetString";
    call(c, F, |i| {
        scalar_count(F, nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, F, "valueReferences") }?;
        for &p in unsafe { slice(values, nvr, F, "values") }? {
            unsafe { string(p, F, "values[i]") }?;
        }
        i.set_read_only(F, mask3::SET, ApiType::STRING, vrs).map(ok)
    })
}

/// Get and set of the types this model has no variable of: every reference is unknown.
macro_rules! absent_type {
    ($fname:ident, $name:literal, $type_name:literal, $t:ty, $allowed:expr) => {
        /// # Safety
        /// `vr` points to `nvr` elements.
        #[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(
            c: Instance3,
            vr: *const ValueReference,
            nvr: usize,
            values: $t,
            n_values: usize,
        ) -> Status_ {
            call(c, $name, |i| {
                let _ = values;
                scalar_count($name, nvr, n_values)?;
                let vrs = unsafe { slice(vr, nvr, $name, "valueReferences") }?;
                i.no_variables_of($name, $allowed, $type_name, vrs).map(ok)
            })
        }
    };
}

absent_type!(
    fmi3GetFloat32,
    "fmi3GetFloat32",
    "Float32",
    *mut f32,
    mask3::GET
);
absent_type!(fmi3GetInt8, "fmi3GetInt8", "Int8", *mut i8, mask3::GET);
absent_type!(fmi3GetUInt8, "fmi3GetUInt8", "UInt8", *mut u8, mask3::GET);
absent_type!(fmi3GetInt16, "fmi3GetInt16", "Int16", *mut i16, mask3::GET);
absent_type!(
    fmi3GetUInt16,
    "fmi3GetUInt16",
    "UInt16",
    *mut u16,
    mask3::GET
);
absent_type!(
    fmi3GetUInt32,
    "fmi3GetUInt32",
    "UInt32",
    *mut u32,
    mask3::GET
);
absent_type!(
    fmi3GetUInt64,
    "fmi3GetUInt64",
    "UInt64",
    *mut u64,
    mask3::GET
);
absent_type!(
    fmi3SetFloat32,
    "fmi3SetFloat32",
    "Float32",
    *const f32,
    mask3::SET
);
absent_type!(fmi3SetInt8, "fmi3SetInt8", "Int8", *const i8, mask3::SET);
absent_type!(fmi3SetUInt8, "fmi3SetUInt8", "UInt8", *const u8, mask3::SET);
absent_type!(
    fmi3SetInt16,
    "fmi3SetInt16",
    "Int16",
    *const i16,
    mask3::SET
);
absent_type!(
    fmi3SetUInt16,
    "fmi3SetUInt16",
    "UInt16",
    *const u16,
    mask3::SET
);
absent_type!(
    fmi3SetUInt32,
    "fmi3SetUInt32",
    "UInt32",
    *const u32,
    mask3::SET
);
absent_type!(
    fmi3SetUInt64,
    "fmi3SetUInt64",
    "UInt64",
    *const u64,
    mask3::SET
);

/// # Safety
/// `vr` points to `nvr` elements.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Instance3,
    vr: *const ValueReference,
    nvr: usize,
    _value_sizes: *mut usize,
    _values: *mut *const u8,
    n_values: usize,
) -> Status_ {
    const F: &str = "fmi3GetBinary";
    call(c, F, |i| {
        scalar_count(F, nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, F, "valueReferences") }?;
        i.no_variables_of(F, mask3::GET, "Binary", vrs).map(ok)
    })
}

/// # Safety
/// `vr` points to `nvr` elements.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Instance3,
    vr: *const ValueReference,
    nvr: usize,
    _value_sizes: *const usize,
    _values: *const *const u8,
    n_values: usize,
) -> Status_ {
    const F: &str = "fmi3SetBinary";
    call(c, F, |i| {
        scalar_count(F, nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, F, "valueReferences") }?;
        i.no_variables_of(F, mask3::SET, "Binary", vrs).map(ok)
    })
}

macro_rules! clock_access {
    ($fname:ident, $name:literal, $t:ty) => {
        /// # Safety
        /// `vr` points to `nvr` elements.
        #[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(
            c: Instance3,
            vr: *const ValueReference,
            nvr: usize,
            _values: $t,
        ) -> Status_ {
            call(c, $name, |i| {
                let vrs = unsafe { slice(vr, nvr, $name, "valueReferences") }?;
                i.no_variables_of($name, mask3::ANY, "Clock", vrs).map(ok)
            })
        }
    };
}

clock_access!(fmi3GetClock, "fmi3GetClock", *mut Bool);
clock_access!(fmi3SetClock, "fmi3SetClock", *const Bool);

/// Refuses a function this FMU does not have, naming why.
macro_rules! not_applicable {
    ($fname:ident, $name:literal, $reason:expr, ($($arg:ident: $t:ty),*)) => {
        /// # Safety
        /// `c` comes from `fmi3InstantiateCoSimulation`.
        #[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(c: Instance3, $($arg: $t),*) -> Status_ {
            $(let _ = $arg;)*
            call(c, $name, |i| {
                i.check_state($name, mask3::NOT_PROVIDED)?;
                Err(FmiError::NotApplicable {
                    function: $name,
                    reason: $reason,
                })
            })
        }
    };
}

const NO_CLOCKS: &str = "this FMU has no clocks";
const CO_SIMULATION_ONLY: &str =
    "a Model Exchange function, and this FMU supports only Co-Simulation";
const NO_STRUCTURAL_PARAMETERS: &str =
    "this FMU has no structural parameters, so no configuration mode";

not_applicable!(
    fmi3EnterConfigurationMode,
    "fmi3EnterConfigurationMode",
    NO_STRUCTURAL_PARAMETERS,
    ()
);
not_applicable!(
    fmi3ExitConfigurationMode,
    "fmi3ExitConfigurationMode",
    NO_STRUCTURAL_PARAMETERS,
    ()
);
not_applicable!(fmi3GetIntervalDecimal, "fmi3GetIntervalDecimal", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, intervals: *mut f64, qualifiers: *mut c_int));
not_applicable!(fmi3GetIntervalFraction, "fmi3GetIntervalFraction", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut c_int));
not_applicable!(fmi3GetShiftDecimal, "fmi3GetShiftDecimal", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, shifts: *mut f64));
not_applicable!(fmi3GetShiftFraction, "fmi3GetShiftFraction", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, counters: *mut u64, resolutions: *mut u64));
not_applicable!(fmi3SetIntervalDecimal, "fmi3SetIntervalDecimal", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, intervals: *const f64));
not_applicable!(fmi3SetIntervalFraction, "fmi3SetIntervalFraction", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, counters: *const u64, resolutions: *const u64));
not_applicable!(fmi3SetShiftDecimal, "fmi3SetShiftDecimal", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, shifts: *const f64));
not_applicable!(fmi3SetShiftFraction, "fmi3SetShiftFraction", NO_CLOCKS,
    (vr: *const ValueReference, nvr: usize, counters: *const u64, resolutions: *const u64));
not_applicable!(
    fmi3EvaluateDiscreteStates,
    "fmi3EvaluateDiscreteStates",
    NO_CLOCKS,
    ()
);
not_applicable!(fmi3ActivateModelPartition, "fmi3ActivateModelPartition",
    "a Scheduled Execution function, and this FMU supports only Co-Simulation",
    (clock_reference: ValueReference, activation_time: f64));
not_applicable!(
    fmi3EnterContinuousTimeMode,
    "fmi3EnterContinuousTimeMode",
    CO_SIMULATION_ONLY,
    ()
);
not_applicable!(fmi3CompletedIntegratorStep, "fmi3CompletedIntegratorStep", CO_SIMULATION_ONLY,
    (no_set_prior: Bool, enter_event_mode: *mut Bool, terminate_simulation: *mut Bool));
not_applicable!(fmi3SetTime, "fmi3SetTime", CO_SIMULATION_ONLY, (time: f64));
not_applicable!(fmi3SetContinuousStates, "fmi3SetContinuousStates", CO_SIMULATION_ONLY,
    (states: *const f64, n: usize));
not_applicable!(fmi3GetContinuousStateDerivatives, "fmi3GetContinuousStateDerivatives",
    CO_SIMULATION_ONLY, (derivatives: *mut f64, n: usize));
not_applicable!(fmi3GetEventIndicators, "fmi3GetEventIndicators", CO_SIMULATION_ONLY,
    (indicators: *mut f64, n: usize));
not_applicable!(fmi3GetContinuousStates, "fmi3GetContinuousStates", CO_SIMULATION_ONLY,
    (states: *mut f64, n: usize));
not_applicable!(fmi3GetNominalsOfContinuousStates, "fmi3GetNominalsOfContinuousStates",
    CO_SIMULATION_ONLY, (nominals: *mut f64, n: usize));
not_applicable!(fmi3GetNumberOfEventIndicators, "fmi3GetNumberOfEventIndicators",
    CO_SIMULATION_ONLY, (n: *mut usize));
not_applicable!(fmi3GetNumberOfContinuousStates, "fmi3GetNumberOfContinuousStates",
    CO_SIMULATION_ONLY, (n: *mut usize));

/// Refuses a capability the model description declares false.
macro_rules! not_provided {
    ($fname:ident, $name:literal, $capability:literal, ($($arg:ident: $t:ty),*)) => {
        /// # Safety
        /// `c` comes from `fmi3InstantiateCoSimulation`.
        #[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(c: Instance3, $($arg: $t),*) -> Status_ {
            $(let _ = $arg;)*
            call(c, $name, |i| {
                i.check_state($name, mask3::NOT_PROVIDED)?;
                Err(FmiError::NotProvided {
                    function: $name,
                    capability: $capability,
                })
            })
        }
    };
}

not_provided!(fmi3GetNumberOfVariableDependencies, "fmi3GetNumberOfVariableDependencies",
    "providesPerElementDependencies", (vr: ValueReference, n: *mut usize));
not_provided!(fmi3GetVariableDependencies, "fmi3GetVariableDependencies",
    "providesPerElementDependencies",
    (dependent: ValueReference, element_indices: *mut usize, independents: *mut ValueReference,
     independent_indices: *mut usize, kinds: *mut c_int, n: usize));
not_provided!(fmi3GetDirectionalDerivative, "fmi3GetDirectionalDerivative",
    "providesDirectionalDerivatives",
    (unknowns: *const ValueReference, n_unknowns: usize, knowns: *const ValueReference,
     n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize));
not_provided!(fmi3GetAdjointDerivative, "fmi3GetAdjointDerivative",
    "providesAdjointDerivatives",
    (unknowns: *const ValueReference, n_unknowns: usize, knowns: *const ValueReference,
     n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize));
not_provided!(fmi3GetOutputDerivatives, "fmi3GetOutputDerivatives",
    "maxOutputDerivativeOrder > 0",
    (vr: *const ValueReference, nvr: usize, orders: *const i32, values: *mut f64, n_values: usize));

/// # Safety
/// `state` points to an `fmi3FMUState` (NULL or one from this FMU).
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetFMUState(c: Instance3, state: *mut FmuState) -> Status_ {
    const F: &str = "fmi3GetFMUState";
    call(c, F, |i| unsafe {
        fmu_state::get(i, F, mask3::FMU_STATE, "FMUState", state)
    })
}

/// # Safety
/// `state` comes from this FMU.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetFMUState(c: Instance3, state: FmuState) -> Status_ {
    const F: &str = "fmi3SetFMUState";
    call(c, F, |i| unsafe {
        fmu_state::set(i, F, mask3::FMU_STATE, state)
    })
}

/// # Safety
/// `state` points to an `fmi3FMUState` (NULL or one from this FMU).
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Instance3, state: *mut FmuState) -> Status_ {
    const F: &str = "fmi3FreeFMUState";
    call(c, F, |i| unsafe {
        fmu_state::free(i, F, mask3::FMU_STATE, "FMUState", state)
    })
}

/// # Safety
/// `state` comes from this FMU; `size` is writable.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: Instance3,
    state: FmuState,
    size: *mut usize,
) -> Status_ {
    const F: &str = "fmi3SerializedFMUStateSize";
    call(c, F, |i| unsafe {
        fmu_state::size(i, F, mask3::FMU_STATE, state, size)
    })
}

/// # Safety
/// `state` comes from this FMU; `bytes` has room for `size` bytes.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Instance3,
    state: FmuState,
    bytes: *mut u8,
    size: usize,
) -> Status_ {
    const F: &str = "fmi3SerializeFMUState";
    call(c, F, |i| unsafe {
        fmu_state::serialize(
            i,
            F,
            mask3::FMU_STATE,
            "fmi3SerializedFMUStateSize",
            state,
            bytes,
            size,
        )
    })
}

/// # Safety
/// `bytes` points to `size` bytes; `state` points to an `fmi3FMUState`.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Instance3,
    bytes: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Status_ {
    const F: &str = "fmi3DeserializeFMUState";
    call(c, F, |i| unsafe {
        fmu_state::deserialize(i, F, mask3::FMU_STATE, "FMUState", bytes, size, state)
    })
}

/// # Safety
/// The pointers are writable; `c` comes from `fmi3InstantiateCoSimulation`.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Instance3,
    discrete_states_need_update: *mut Bool,
    terminate_simulation: *mut Bool,
    nominals_changed: *mut Bool,
    values_changed: *mut Bool,
    next_event_time_defined: *mut Bool,
    next_event_time: *mut f64,
) -> Status_ {
    const F: &str = "fmi3UpdateDiscreteStates";
    call(c, F, |i| {
        let need = unsafe { out(discrete_states_need_update, F, "discreteStatesNeedUpdate") }?;
        let terminate = unsafe { out(terminate_simulation, F, "terminateSimulation") }?;
        let nominals = unsafe { out(nominals_changed, F, "nominalsOfContinuousStatesChanged") }?;
        let values = unsafe { out(values_changed, F, "valuesOfContinuousStatesChanged") }?;
        let defined = unsafe { out(next_event_time_defined, F, "nextEventTimeDefined") }?;
        let next = unsafe { out(next_event_time, F, "nextEventTime") }?;
        let update = i.update_discrete_states()?;
        // One pass settles everything; the model has no time events.
        *need = 0;
        *terminate = 0;
        *nominals = 0;
        *values = u8::from(update.values_changed);
        *defined = 0;
        *next = 0.0;
        Ok(Status::Ok)
    })
}

/// # Safety
/// The output pointers are writable; `c` comes from `fmi3InstantiateCoSimulation`.
#[cfg_attr(feature = "fmi3", unsafe(no_mangle))]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    c: Instance3,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_prior: Bool,
    event_handling_needed: *mut Bool,
    terminate_simulation: *mut Bool,
    early_return: *mut Bool,
    last_successful_time: *mut f64,
) -> Status_ {
    const F: &str = "fmi3DoStep";
    let (current, h) = (current_communication_point, communication_step_size);
    let outputs = [event_handling_needed, terminate_simulation, early_return];
    // The common step, as fmi2DoStep's: no event can end it and nobody is called back,
    // every output pointer is there, and the cached fast step takes it.
    let quick = |i: &mut Instance| {
        let taken = i.data.model.caches_fast_steps()
            && outputs.iter().all(|p| !p.is_null())
            && !last_successful_time.is_null()
            && i.stop_at().is_never()
            && i.fmi3.intermediate_update.is_none()
            && i.quick_step(mask3::DO_STEP, current, h);
        if taken {
            // SAFETY: checked non-NULL; the master's variables outlive the call.
            unsafe {
                for p in outputs {
                    *p = 0;
                }
                *last_successful_time = i.data.time();
            }
        }
        taken
    };
    // The full path lends the instance out by segment (`Lent::do_step3`): the outputs
    // are held as pointers, checked here and written once the step is over.
    call_quick(c, F, quick, |lent| {
        let needed: *mut Bool = unsafe { out(event_handling_needed, F, "eventHandlingNeeded") }?;
        let terminate: *mut Bool = unsafe { out(terminate_simulation, F, "terminateSimulation") }?;
        let early: *mut Bool = unsafe { out(early_return, F, "earlyReturn") }?;
        let last: *mut f64 = unsafe { out(last_successful_time, F, "lastSuccessfulTime") }?;
        let step = lent.do_step3(current, h)?;
        // SAFETY: checked non-NULL above; the master's variables outlive the call.
        unsafe {
            *needed = u8::from(step.event_handling_needed);
            *terminate = 0;
            *early = u8::from(step.early_return);
            *last = step.last_successful_time;
        }
        step.result.map(ok)
    })
}
