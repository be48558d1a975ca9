//! One FMU instance in safe Rust: the state machine, get/set through the variable table,
//! stepping, FMU states and logging. Every operation returns `Result`; the `ffi` layer
//! turns errors into statuses and log messages.
//!
//! After an error (fmi2Error) the instance is in state `error`, where only these calls are
//! allowed: the fmi2Get* functions (values as they were), the FMU state functions (so a
//! stored state can be restored with fmi2SetFMUstate, which brings back its instance
//! state too), fmi2Reset, fmi2SetDebugLogging and fmi2FreeInstance. After fmi2Discard from
//! fmi2DoStep the instance is in `step failed` with the state of the last successful time.

use super::data::{FsmState, InstanceData};
use super::description::LOG_CATEGORIES;
use super::error::{FmiError, Status};
use super::variables::{self, Access, BaseType, Variable};
use crate::model::Event;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::io::Write;

use FsmState::*;

/// Allowed states per function (the standard's tables for co-simulation), as bit masks.
pub mod mask {
    use super::FsmState::*;
    const fn m(states: &[super::FsmState]) -> u32 {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i] as u32;
            i += 1;
        }
        bits
    }
    pub const SETUP_EXPERIMENT: u32 = m(&[Instantiated]);
    pub const ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
    pub const EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
    pub const TERMINATE: u32 = m(&[StepComplete, StepFailed]);
    /// Every state but step in progress (and fatal).
    const NOT_IN_STEP: u32 = m(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    /// From initialization mode on (and not fatal).
    const INITIALIZED: u32 = NOT_IN_STEP & !(Instantiated as u32);
    pub const SET_DEBUG_LOGGING: u32 = NOT_IN_STEP | StepInProgress as u32;
    pub const RESET: u32 = NOT_IN_STEP;
    pub const GET: u32 = INITIALIZED;
    pub const SET: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
    pub const FMU_STATE: u32 = NOT_IN_STEP;
    pub const DIRECTIONAL_DERIVATIVE: u32 = INITIALIZED;
    pub const SET_INPUT_DERIVATIVES: u32 = SET;
    pub const GET_OUTPUT_DERIVATIVES: u32 =
        m(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
    pub const DO_STEP: u32 = m(&[StepComplete]);
    pub const CANCEL_STEP: u32 = m(&[StepInProgress]);
    pub const GET_STATUS: u32 = m(&[StepComplete, StepInProgress, StepFailed, Terminated]);
}

/// The logger callback of `fmi2CallbackFunctions` (variadic, printf-style).
pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// Relative tolerance on `currentCommunicationPoint` against the instance's time.
pub const TIME_TOLERANCE: f64 = 1e-10;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LogFlags {
    pub events: bool,
    pub warnings: bool,
    pub errors: bool,
    pub all: bool,
}

pub struct Instance {
    pub name: CString,
    pub resource_location: String,
    pub logger: Logger,
    pub environment: *mut c_void,
    pub log: LogFlags,
    pub data: InstanceData,
}

/// A stored FMU state as handed to the master: a tag, so that a foreign pointer is
/// recognised in most cases, and a copy of the data.
pub struct Snapshot {
    tag: u64,
    pub data: InstanceData,
}

const SNAPSHOT_TAG: u64 = 0x504d_4953_4e41_5053;

impl Snapshot {
    pub fn new(data: InstanceData) -> Snapshot {
        Snapshot {
            tag: SNAPSHOT_TAG,
            data,
        }
    }
    pub fn is_valid(&self) -> bool {
        self.tag == SNAPSHOT_TAG
    }
}

/// A fixed-capacity message buffer, so event logging allocates nothing.
struct MessageBuffer {
    bytes: [u8; 320],
    len: usize,
}

impl Write for MessageBuffer {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let room = self.bytes.len() - 1 - self.len;
        let n = buf.len().min(room);
        self.bytes[self.len..self.len + n].copy_from_slice(&buf[..n]);
        self.len += n;
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Sends one message through the logger, always as the argument of a "%s" format.
fn send(
    logger: Logger,
    env: *mut c_void,
    name: &CStr,
    status: Status,
    category: &CStr,
    message: &[u8],
) {
    let mut buf = MessageBuffer {
        bytes: [0; 320],
        len: 0,
    };
    // Interior NULs would cut the message short; show them as '?'.
    for &b in message {
        let _ = buf.write(&[if b == 0 { b'?' } else { b }]);
    }
    buf.bytes[buf.len] = 0;
    // SAFETY: the logger comes from the master's callbacks, checked non-NULL at
    // instantiation; every string is NUL-terminated and outlives the call.
    unsafe {
        logger(
            env,
            name.as_ptr(),
            status as c_int,
            category.as_ptr(),
            c"%s".as_ptr(),
            buf.bytes.as_ptr() as *const c_char,
        )
    };
}

fn event_message(e: &Event, out: &mut MessageBuffer) {
    let _ = match e {
        Event::Touchdown { time, velocity } => {
            write!(
                out,
                "t = {time:.9} s: touch-down, v = ({:.6}, {:.6}) m/s",
                velocity[0], velocity[1]
            )
        }
        Event::StickToSlip { time, direction } => {
            write!(
                out,
                "t = {time:.9} s: stick to slip, spring at {} cap",
                if *direction > 0.0 { "+" } else { "-" }
            )
        }
        Event::SlipToStick { time } => write!(out, "t = {time:.9} s: slip to stick"),
        Event::AtCap { time, direction } => write!(
            out,
            "t = {time:.9} s: sticking with the spring held at the {} cap (stick/slip boundary)",
            if *direction > 0.0 { "+" } else { "-" }
        ),
        Event::Separation { time, record } => write!(
            out,
            "t = {time:.9} s: separation, v = ({:.6}, {:.6}) m/s, R_en = {:.6}, R_et = {:.6}, alpha_2 = {:.4} deg, contact {:.6e} s",
            record.takeoff_velocity[0],
            record.takeoff_velocity[1],
            record.normal_ratio,
            record.tangential_ratio,
            record.reflection_angle.to_degrees(),
            record.duration
        ),
        Event::DampingChoice { time, choice } => match choice.fallback {
            None => write!(
                out,
                "t = {time:.9} s: rigid_body_per_impact: target R_et = {:.6}, zeta_t = {:.6}",
                choice.target, choice.zeta
            ),
            Some(range) => write!(
                out,
                "t = {time:.9} s: rigid_body_per_impact: target R_et = {:.6} unreachable (sticking R_et in [{:.6}, {:.6}] at this k_t/k_n); fallback zeta_t = {:.6} gives {:.6}",
                choice.target, range.min, range.max, choice.zeta, choice.achieved
            ),
        },
    };
}

impl Instance {
    pub fn new(
        name: CString,
        resource_location: String,
        logger: Logger,
        environment: *mut c_void,
        logging_on: bool,
    ) -> Instance {
        Instance {
            name,
            resource_location,
            logger,
            environment,
            // Warnings and errors are logged unless switched off with fmi2SetDebugLogging.
            log: LogFlags {
                events: logging_on,
                warnings: true,
                errors: true,
                all: logging_on,
            },
            data: InstanceData::default(),
        }
    }

    /// Logs a message of a category if that category is on.
    pub fn log(&self, status: Status, category: &CStr, message: &str) {
        let on = match category.to_bytes() {
            b"logEvents" => self.log.events,
            b"logStatusWarning" => self.log.warnings,
            b"logStatusError" => self.log.errors,
            _ => self.log.all,
        };
        if on {
            send(
                self.logger,
                self.environment,
                &self.name,
                status,
                category,
                message.as_bytes(),
            );
        }
    }

    /// Logs an error and moves to the state the standard prescribes for its status.
    pub fn fail(&mut self, err: &FmiError) -> Status {
        let status = err.status();
        let category = if status == Status::Warning {
            c"logStatusWarning"
        } else {
            c"logStatusError"
        };
        self.log(status, category, &err.to_string());
        match err {
            FmiError::StepDiscarded { .. } => self.data.fsm = StepFailed,
            FmiError::StatusUnavailable { .. } => {}
            FmiError::Panic { .. } => self.data.fsm = Fatal,
            _ => {
                if self.data.fsm != Fatal {
                    self.data.fsm = Error
                }
            }
        }
        status
    }

    pub fn check_state(&self, function: &'static str, mask: u32) -> Result<(), FmiError> {
        if self.data.fsm as u32 & mask == 0 {
            return Err(FmiError::NotAllowed {
                function,
                state: self.data.fsm,
            });
        }
        Ok(())
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetDebugLogging";
        self.check_state(F, mask::SET_DEBUG_LOGGING)?;
        let mut flags = self.log;
        if categories.is_empty() {
            flags = LogFlags {
                events: on,
                warnings: on,
                errors: on,
                all: on,
            };
        }
        for c in categories {
            match c.to_bytes() {
                b"logEvents" => flags.events = on,
                b"logStatusWarning" => flags.warnings = on,
                b"logStatusError" => flags.errors = on,
                b"logAll" => flags.all = on,
                other => {
                    let names: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(FmiError::InvalidArgument {
                        function: F,
                        message: format!(
                            "unknown log category \"{}\": allowed {}",
                            String::from_utf8_lossy(other),
                            names.join(", ")
                        ),
                    });
                }
            }
        }
        self.log = flags;
        Ok(())
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2SetupExperiment";
        self.check_state(F, mask::SETUP_EXPERIMENT)?;
        if !start.is_finite() {
            return Err(FmiError::NotFinite {
                function: F,
                variable: "startTime",
                value: start,
            });
        }
        if let Some(t) = tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(FmiError::OutOfRange {
                    function: F,
                    variable: "tolerance",
                    value: t.to_string(),
                    range: "(0, inf)".into(),
                });
            }
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(FmiError::OutOfRange {
                    function: F,
                    variable: "stopTime",
                    value: stop.to_string(),
                    range: format!("[startTime = {start}, inf)"),
                });
            }
        }
        self.data.start_time = start;
        self.data.stop_time = stop;
        self.data.last_successful_time = start;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.check_state(
            "fmi2EnterInitializationMode",
            mask::ENTER_INITIALIZATION_MODE,
        )?;
        self.data.fsm = InitializationMode;
        Ok(())
    }

    fn refresh(&mut self, function: &'static str) -> Result<(), FmiError> {
        self.data.refresh().map_err(|e| FmiError::Model {
            function,
            message: e.to_string(),
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi2ExitInitializationMode";
        self.check_state(F, mask::EXIT_INITIALIZATION_MODE)?;
        self.refresh(F)?;
        self.data.last_successful_time = self.data.time();
        self.data.fsm = StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), FmiError> {
        self.check_state("fmi2Terminate", mask::TERMINATE)?;
        self.data.fsm = Terminated;
        Ok(())
    }

    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.check_state("fmi2Reset", mask::RESET)?;
        self.data = InstanceData::default();
        Ok(())
    }

    fn lookup(
        function: &'static str,
        base: BaseType,
        vr: u32,
    ) -> Result<&'static Variable, FmiError> {
        variables::find(base, vr).ok_or(FmiError::UnknownReference { function, base, vr })
    }

    /// Reads variables of one base type through `read`.
    fn get_values<T>(
        &mut self,
        function: &'static str,
        base: BaseType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Variable, &InstanceData) -> T,
    ) -> Result<(), FmiError> {
        self.check_state(function, mask::GET)?;
        // Every reference first: an unknown one leaves the output and the instance (its
        // model not yet rebuilt) untouched.
        for &vr in vrs {
            Self::lookup(function, base, vr)?;
        }
        if matches!(self.data.fsm, InitializationMode) {
            self.refresh(function)?;
        }
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = read(Self::lookup(function, base, vr)?, &self.data);
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.get_values("fmi2GetReal", BaseType::Real, vrs, out, |v, d| {
            match v.access {
                Access::Real { get, .. } => get(d),
                _ => unreachable!("a Real reference"),
            }
        })
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.get_values(
            "fmi2GetInteger",
            BaseType::Integer,
            vrs,
            out,
            |v, d| match v.access {
                Access::Integer { get } | Access::Enumeration { get, .. } => get(d),
                _ => unreachable!("an Integer reference"),
            },
        )
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.get_values(
            "fmi2GetBoolean",
            BaseType::Boolean,
            vrs,
            out,
            |v, d| match v.access {
                Access::Boolean { get } => i32::from(get(d)),
                _ => unreachable!("a Boolean reference"),
            },
        )
    }

    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Result<(), FmiError> {
        self.get_values(
            "fmi2GetString",
            BaseType::String,
            vrs,
            out,
            |v, d| match v.access {
                Access::Str { get } => get(d).as_ptr(),
                _ => unreachable!("a String reference"),
            },
        )
    }

    /// Checks that `v` may be set now.
    fn check_settable(&self, function: &'static str, v: &Variable) -> Result<(), FmiError> {
        let setup = matches!(self.data.fsm, Instantiated | InitializationMode);
        let ok = v.settable_always() || (setup && v.settable_in_setup());
        if !ok {
            return Err(FmiError::NotSettable {
                function,
                variable: v.name,
                causality: v.causality_name(),
                state: self.data.fsm,
            });
        }
        Ok(())
    }

    /// Validates every value first, then applies them all: an error changes nothing.
    fn set_values<T: Copy>(
        &mut self,
        function: &'static str,
        base: BaseType,
        vrs: &[u32],
        values: &[T],
        validate: impl Fn(&Variable, T) -> Result<(), FmiError>,
        apply: impl Fn(&Variable, &mut InstanceData, T),
    ) -> Result<(), FmiError> {
        self.check_state(function, mask::SET)?;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(function, base, vr)?;
            self.check_settable(function, v)?;
            validate(v, value)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(function, base, vr)?;
            apply(v, &mut self.data, value);
            // A new parameter or start value: the model is rebuilt before it is used.
            if v.causality != variables::Causality::Input {
                self.data.stale = true;
            }
        }
        Ok(())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetReal";
        let validate = |v: &Variable, value: f64| {
            if !value.is_finite() {
                return Err(FmiError::NotFinite {
                    function: F,
                    variable: v.name,
                    value,
                });
            }
            match v.range {
                Some(r) if !r.contains(value) => Err(FmiError::OutOfRange {
                    function: F,
                    variable: v.name,
                    value: value.to_string(),
                    range: r.text(),
                }),
                _ => Ok(()),
            }
        };
        let apply = |v: &Variable, d: &mut InstanceData, value: f64| {
            if let Access::Real { set: Some(set), .. } = v.access {
                set(d, value);
            }
        };
        self.set_values(F, BaseType::Real, vrs, values, validate, apply)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetInteger";
        let validate = |v: &Variable, value: i32| {
            let Access::Enumeration {
                items, type_name, ..
            } = v.access
            else {
                unreachable!("settable Integer variables are enumerations")
            };
            if value < 1 || value as usize > items.len() {
                let listed: Vec<String> = items
                    .iter()
                    .enumerate()
                    .map(|(i, (n, _))| format!("{} = {n}", i + 1))
                    .collect();
                return Err(FmiError::OutOfRange {
                    function: F,
                    variable: v.name,
                    value: value.to_string(),
                    range: format!("{type_name} {{{}}}", listed.join(", ")),
                });
            }
            Ok(())
        };
        let apply = |v: &Variable, d: &mut InstanceData, value: i32| {
            if let Access::Enumeration { set, .. } = v.access {
                set(d, value);
            }
        };
        self.set_values(F, BaseType::Integer, vrs, values, validate, apply)
    }

    /// Booleans and Strings: every such variable is an output, so any reference is refused.
    pub fn set_read_only(
        &mut self,
        function: &'static str,
        base: BaseType,
        vrs: &[u32],
    ) -> Result<(), FmiError> {
        self.check_state(function, mask::SET)?;
        for &vr in vrs {
            let v = Self::lookup(function, base, vr)?;
            self.check_settable(function, v)?;
        }
        Ok(())
    }

    pub fn do_step(&mut self, current: f64, h: f64) -> Result<(), FmiError> {
        const F: &str = "fmi2DoStep";
        self.check_state(F, mask::DO_STEP)?;
        let now = self.data.time();
        if !current.is_finite() || (current - now).abs() > TIME_TOLERANCE * now.abs().max(1.0) {
            return Err(FmiError::InvalidArgument {
                function: F,
                message: format!(
                    "currentCommunicationPoint = {current} does not match the instance's time {now} (relative tolerance {TIME_TOLERANCE})"
                ),
            });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(FmiError::OutOfRange {
                function: F,
                variable: "communicationStepSize",
                value: h.to_string(),
                range: "(0, inf) s".into(),
            });
        }
        if let Some(stop) = self.data.stop_time {
            if current + h > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(FmiError::InvalidArgument {
                    function: F,
                    message: format!("step to {} goes beyond stopTime = {stop}", current + h),
                });
            }
        }
        // The state alone (not the parameters) is what a failed step must give back.
        let before = *self.data.model.state();
        let force = self.data.input_force;
        let (logger, env, name, log_events) =
            (self.logger, self.environment, &self.name, self.log.events);
        let result = self.data.model.advance(h, force, &mut |e| {
            if log_events {
                let mut buf = MessageBuffer {
                    bytes: [0; 320],
                    len: 0,
                };
                event_message(e, &mut buf);
                send(
                    logger,
                    env,
                    name,
                    Status::Ok,
                    c"logEvents",
                    &buf.bytes[..buf.len],
                );
            }
        });
        match result {
            Ok(()) => {
                self.data.last_successful_time = self.data.time();
                self.data.last_step_status = Status::Ok as i32;
                Ok(())
            }
            Err(e) => {
                self.data.model.set_state(before);
                self.data.last_step_status = Status::Discard as i32;
                Err(FmiError::StepDiscarded {
                    message: format!("{e}; the state is kept at t = {now}"),
                })
            }
        }
    }

    pub fn status_check(&self, function: &'static str) -> Result<(), FmiError> {
        self.check_state(function, mask::GET_STATUS)
    }
}
