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
use super::variables::{self, Access, ApiType, BaseType, Variable};
use crate::model::contact::is_finite;
use crate::model::{Event, StepBudget, StopAt};
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::io::Write;

use FsmState::*;

/// Allowed states per function (the standard's tables for co-simulation), as bit masks.
pub mod mask {
    use super::FsmState::*;
    /// The mask of a list of states.
    pub(in crate::fmi) const fn m(states: &[super::FsmState]) -> u32 {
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

/// The FMI version an instance was made through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Api {
    Fmi2,
    Fmi3,
}

/// The `logMessage` callback of FMI 3.0 (not variadic: the message is plain text).
pub type LogMessage3 = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// FMI 3.0's `intermediateUpdate` callback; `fmi3Boolean` is C's `bool`, passed and
/// pointed to here as a byte.
pub type IntermediateUpdate3 =
    unsafe extern "C" fn(*mut c_void, f64, u8, u8, u8, u8, *mut u8, *mut f64);

/// Where messages go: FMI 2.0's printf-style logger or FMI 3.0's `logMessage` (which the
/// master may leave NULL).
#[derive(Clone, Copy)]
pub enum LogSink {
    Fmi2(Logger),
    Fmi3(Option<LogMessage3>),
}

/// What an FMI 3.0 master chose at instantiation.
#[derive(Clone, Copy, Default)]
pub struct Fmi3Options {
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    pub intermediate_update: Option<IntermediateUpdate>,
}

/// The master's `intermediateUpdate` with its `instanceEnvironment`: the one place that
/// calls it, so the step's loop in the instance layer stays safe code.
#[derive(Clone, Copy)]
pub struct IntermediateUpdate {
    update: IntermediateUpdate3,
    environment: *mut c_void,
}

impl IntermediateUpdate {
    /// # Safety
    /// `update` is the master's callback of FMI 3.0's signature, callable with
    /// `environment` for the instance's lifetime (the master's obligation at
    /// instantiation).
    pub unsafe fn new(update: IntermediateUpdate3, environment: *mut c_void) -> Self {
        IntermediateUpdate {
            update,
            environment,
        }
    }

    /// Tells the master of an event at `time` (no intermediate variable to set or get, the
    /// step not finished); what the master requests back is not used: this FMU returns
    /// early at every event when early return is allowed.
    pub fn event_at(self, time: f64, can_return_early: bool) {
        let (mut requested, mut requested_time) = (0u8, time);
        // SAFETY: as `new` promised; both outputs are locals that outlive the call.
        unsafe {
            (self.update)(
                self.environment,
                time,
                0,
                0,
                0,
                u8::from(can_return_early),
                &mut requested,
                &mut requested_time,
            )
        };
    }
}

/// An instance behind the master's handle, lent out one closure at a time: a step that
/// calls the master back (which may call the FMU again through the handle) holds no
/// reference to the instance across that call.
pub struct Lent(std::ptr::NonNull<Instance>);

impl Lent {
    /// `None` for a NULL handle.
    ///
    /// # Safety
    /// A non-NULL `c` is an `Instance` this library made and has not freed, and no other
    /// reference to it is alive while `with` runs.
    #[inline(always)]
    pub unsafe fn new(c: *mut c_void) -> Option<Lent> {
        std::ptr::NonNull::new(c as *mut Instance).map(Lent)
    }

    /// Runs `f` on the instance (`&mut self`: never nested).
    #[inline(always)]
    pub fn with<R>(&mut self, f: impl FnOnce(&mut Instance) -> R) -> R {
        // SAFETY: as `new` promised; the reference does not outlive `f`.
        f(unsafe { self.0.as_mut() })
    }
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
    pub logger: LogSink,
    pub environment: *mut c_void,
    pub log: LogFlags,
    pub data: InstanceData,
    pub api: Api,
    pub fmi3: Fmi3Options,
    /// A call from inside FMI 3.0's intermediateUpdate failed: the step stops there.
    pub callback_failed: bool,
    /// Events logged (logEvents) in the step in segments under way (FMI 3.0), against
    /// `MAX_LOGGED_EVENTS_PER_STEP`; not part of an FMU state.
    pub events_logged: u32,
}

/// The most events one step logs (logEvents): a step may hold hundreds of thousands
/// (and a discarded one undoes them), and the master's logger is not ours to keep
/// waiting. Past it one line says that the step's other events are not logged.
pub const MAX_LOGGED_EVENTS_PER_STEP: u32 = 1000;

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

/// The longest message passed to the logger, its NUL included: room for the longest the
/// FMU writes (a refused target with its range and suggestion, about 400 bytes); a longer
/// one ends in "..." rather than mid-word without a sign.
const MESSAGE_CAPACITY: usize = 1024;

/// A fixed-capacity message buffer, so event logging allocates nothing.
struct MessageBuffer {
    bytes: [u8; MESSAGE_CAPACITY],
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

/// Sends one message through the logger: FMI 2.0's always as the argument of a "%s"
/// format, FMI 3.0's as plain text.
fn send(
    logger: LogSink,
    env: *mut c_void,
    name: &CStr,
    status: Status,
    category: &CStr,
    message: &[u8],
) {
    let mut buf = MessageBuffer {
        bytes: [0; MESSAGE_CAPACITY],
        len: 0,
    };
    // Interior NULs would cut the message short; show them as '?'.
    for &b in message {
        let _ = buf.write(&[if b == 0 { b'?' } else { b }]);
    }
    if message.len() >= MESSAGE_CAPACITY {
        buf.bytes[MESSAGE_CAPACITY - 4..MESSAGE_CAPACITY - 1].copy_from_slice(b"...");
    }
    buf.bytes[buf.len] = 0;
    match logger {
        // SAFETY: the logger comes from the master's callbacks, checked non-NULL at
        // instantiation; every string is NUL-terminated and outlives the call.
        LogSink::Fmi2(logger) => unsafe {
            logger(
                env,
                name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                buf.bytes.as_ptr() as *const c_char,
            )
        },
        // SAFETY: as above; FMI 3.0 passes the message as it is, with no format.
        LogSink::Fmi3(Some(log)) => unsafe {
            log(
                env,
                status as c_int,
                category.as_ptr(),
                buf.bytes.as_ptr() as *const c_char,
            )
        },
        LogSink::Fmi3(None) => {}
    }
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
            None if choice.status == crate::model::TargetStatus::NoTakeoff => write!(
                out,
                "t = {time:.9} s: per-impact target R_et = {:.6}: the contact does not end within the search horizon (coming to rest); the stick model's zeta_t = {:.6} kept",
                choice.target, choice.zeta
            ),
            None => write!(
                out,
                "t = {time:.9} s: per-impact target R_et = {:.6}, zeta_t = {:.6}",
                choice.target, choice.zeta
            ),
            Some(range) => write!(
                out,
                "t = {time:.9} s: per-impact target R_et = {:.6} unreachable (R_et in [{:.6}, {:.6}] with zeta_t in [0.01, 0.99]); nearest: zeta_t = {:.6} gives {:.6}",
                choice.target, range.min, range.max, choice.zeta, choice.achieved
            ),
        },
    };
}

/// Where a step's events are logged (category logEvents), copied out of the instance so
/// that the model can be stepped while they are written.
struct EventLog<'a> {
    logger: LogSink,
    environment: *mut c_void,
    name: &'a CStr,
    on: bool,
    /// The step's count so far (`Instance::events_logged`).
    logged: &'a mut u32,
}

impl EventLog<'_> {
    fn log(&mut self, e: &Event) {
        if self.on && *self.logged <= MAX_LOGGED_EVENTS_PER_STEP {
            *self.logged += 1;
            let mut buf = MessageBuffer {
                bytes: [0; MESSAGE_CAPACITY],
                len: 0,
            };
            if *self.logged > MAX_LOGGED_EVENTS_PER_STEP {
                let _ = write!(
                    buf,
                    "{MAX_LOGGED_EVENTS_PER_STEP} events logged in this step, the most a step logs: its further events are not logged"
                );
            } else {
                event_message(e, &mut buf);
            }
            send(
                self.logger,
                self.environment,
                self.name,
                Status::Ok,
                c"logEvents",
                &buf.bytes[..buf.len],
            );
        }
    }
}

impl Instance {
    pub fn new(
        name: CString,
        resource_location: String,
        logger: Logger,
        environment: *mut c_void,
        logging_on: bool,
    ) -> Instance {
        Self::with_sink(
            name,
            resource_location,
            LogSink::Fmi2(logger),
            environment,
            logging_on,
        )
    }

    fn with_sink(
        name: CString,
        resource_location: String,
        logger: LogSink,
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
            api: Api::Fmi2,
            fmi3: Fmi3Options::default(),
            callback_failed: false,
            events_logged: 0,
        }
    }

    /// An FMI 3.0 instance.
    pub fn new_fmi3(
        name: CString,
        resource_location: String,
        logger: Option<LogMessage3>,
        environment: *mut c_void,
        logging_on: bool,
        options: Fmi3Options,
    ) -> Instance {
        Instance {
            api: Api::Fmi3,
            fmi3: options,
            ..Self::with_sink(
                name,
                resource_location,
                LogSink::Fmi3(logger),
                environment,
                logging_on,
            )
        }
    }

    /// Takes the data of an FMU state, its instance state as this version knows it.
    pub fn adopt(&mut self, mut data: InstanceData) {
        data.fsm = match self.api {
            Api::Fmi2 => data.fsm.for_fmi2(),
            Api::Fmi3 => match data.fsm.for_fmi3() {
                FsmState::EventMode if !self.fmi3.event_mode_used => FsmState::StepMode,
                other => other,
            },
        };
        if self.api == Api::Fmi2 || !self.fmi3.event_mode_used {
            data.event_pending = false;
        }
        self.data = data;
    }

    /// The early-return events of this instance's steps.
    pub fn stop_at(&self) -> StopAt {
        if self.fmi3.early_return_allowed || self.fmi3.intermediate_update.is_some() {
            StopAt {
                impacts: true,
                stick_slip: self.data.early_return_stick_slip,
            }
        } else {
            StopAt::NEVER
        }
    }

    /// Logs formatted text of a category if that category is on, without allocating
    /// (a fixed buffer; a longer message is cut).
    pub fn log_fmt(&self, status: Status, category: &CStr, args: std::fmt::Arguments) {
        if !self.category_on(category) {
            return;
        }
        let mut buf = MessageBuffer {
            bytes: [0; MESSAGE_CAPACITY],
            len: 0,
        };
        let _ = buf.write_fmt(args);
        send(
            self.logger,
            self.environment,
            &self.name,
            status,
            category,
            &buf.bytes[..buf.len],
        );
    }

    fn category_on(&self, category: &CStr) -> bool {
        match category.to_bytes() {
            b"logEvents" => self.log.events,
            b"logStatusWarning" => self.log.warnings,
            b"logStatusError" => self.log.errors,
            _ => self.log.all,
        }
    }

    /// Logs a message of a category if that category is on.
    pub fn log(&self, status: Status, category: &CStr, message: &str) {
        if self.category_on(category) {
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
        if self.data.fsm == IntermediateUpdateMode && !matches!(err, FmiError::Panic { .. }) {
            // Inside intermediateUpdate the step is under way: fmi3DoStep fails when
            // the callback returns, and the instance stays where the step needs it.
            self.callback_failed = true;
            return status;
        }
        match err {
            FmiError::StepDiscarded { .. } => {
                self.data.fsm = match self.api {
                    Api::Fmi2 => StepFailed,
                    // FMI 3.0 has no discarded state: fmi3Discard leaves the FMU in the
                    // state it was in before the call ("the computation may continue"),
                    // so a master can retry the step, smaller.
                    Api::Fmi3 => StepMode,
                }
            }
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

    /// Whether the instance is in one of the states `mask` allows.
    #[inline(always)]
    fn in_state(&self, mask: u32) -> bool {
        self.data.fsm as u32 & mask != 0
    }

    pub fn check_state(&self, function: &'static str, mask: u32) -> Result<(), FmiError> {
        if !self.in_state(mask) {
            return Err(FmiError::NotAllowed {
                function,
                state: self.data.fsm,
            });
        }
        Ok(())
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetDebugLogging";
        self.set_debug_logging_as(F, mask::SET_DEBUG_LOGGING, on, categories)
    }

    /// Either version's fmi*SetDebugLogging, as `f`, in states `allowed`.
    pub(super) fn set_debug_logging_as(
        &mut self,
        f: &'static str,
        allowed: u32,
        on: bool,
        categories: &[&CStr],
    ) -> Result<(), FmiError> {
        self.check_state(f, allowed)?;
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
                        function: f,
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
        self.experiment(F, tolerance, start, stop)
    }

    /// Checks and stores the experiment (FMI 2.0's fmi2SetupExperiment, FMI 3.0's
    /// fmi3EnterInitializationMode).
    pub fn experiment(
        &mut self,
        function: &'static str,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiError> {
        if !start.is_finite() {
            return Err(FmiError::NotFinite {
                function,
                variable: "startTime",
                value: start,
                range: "(-inf, inf) s".into(),
            });
        }
        if let Some(t) = tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(FmiError::OutOfRange {
                    function,
                    variable: "tolerance",
                    value: t.to_string(),
                    range: "(0, inf)".into(),
                });
            }
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(FmiError::OutOfRange {
                    function,
                    variable: "stopTime",
                    value: stop.to_string(),
                    range: format!("[startTime = {start}, inf) s"),
                });
            }
        }
        self.data.start_time = start;
        self.data.stop_time = stop;
        self.data.last_successful_time = start;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi2EnterInitializationMode";
        self.check_state(F, mask::ENTER_INITIALIZATION_MODE)?;
        self.data.fsm = InitializationMode;
        Ok(())
    }

    fn refresh(&mut self, function: &'static str) -> Result<(), FmiError> {
        // The suggested k_t/k_n of a refused target costs tens of microseconds, more than
        // the whole case: searched only when the master asked for diagnostics (loggingOn,
        // or the logEvents or logAll category), so a batch's refusals cost what its
        // accepted cases do while their messages still give the reason and the range.
        let shown = self.log.errors && (self.log.events || self.log.all);
        self.data.refresh_with(shown).map_err(|e| FmiError::Model {
            function,
            message: e.to_string(),
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi2ExitInitializationMode";
        self.exit_initialization_mode_as(F, mask::EXIT_INITIALIZATION_MODE)
    }

    /// Either version's fmi*ExitInitializationMode, as `f`, in states `allowed`.
    pub(super) fn exit_initialization_mode_as(
        &mut self,
        f: &'static str,
        allowed: u32,
    ) -> Result<(), FmiError> {
        self.check_state(f, allowed)?;
        self.refresh(f)?;
        self.data.last_successful_time = self.data.time();
        self.data.fsm = match self.api {
            Api::Fmi2 => StepComplete,
            // FMI 3.0 co-simulation: event mode first if the master uses it.
            Api::Fmi3 if self.fmi3.event_mode_used => EventMode,
            Api::Fmi3 => StepMode,
        };
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), FmiError> {
        self.terminate_as("fmi2Terminate", mask::TERMINATE)
    }

    /// Either version's fmi*Terminate, as `f`, in states `allowed`.
    pub(super) fn terminate_as(&mut self, f: &'static str, allowed: u32) -> Result<(), FmiError> {
        self.check_state(f, allowed)?;
        self.data.fsm = Terminated;
        Ok(())
    }

    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.reset_as("fmi2Reset", mask::RESET)
    }

    /// Either version's fmi*Reset, as `f`, in states `allowed`.
    pub(super) fn reset_as(&mut self, f: &'static str, allowed: u32) -> Result<(), FmiError> {
        self.check_state(f, allowed)?;
        self.data = InstanceData::default();
        Ok(())
    }

    pub(super) fn lookup(
        function: &'static str,
        ty: ApiType,
        vr: u32,
    ) -> Result<&'static Variable, FmiError> {
        variables::find_typed(ty, vr).ok_or(FmiError::UnknownReference {
            function,
            type_name: ty.name,
            vr,
        })
    }

    /// Before initialization (FMI 3.0's Instantiated) only start values can be read: a
    /// calculated variable has no value until fmi3EnterInitializationMode.
    fn readable_now(&self, function: &'static str, v: &Variable) -> Result<(), FmiError> {
        if self.data.fsm == Instantiated && !v.has_start() {
            return Err(FmiError::InvalidArgument {
                function,
                message: format!(
                    "{} is calculated and has no value before initialization; in state instantiated only start values can be read",
                    v.name
                ),
            });
        }
        Ok(())
    }

    /// Reads variables of one type through `read`, in states `allowed`.
    pub(super) fn get_values<T>(
        &mut self,
        function: &'static str,
        allowed: u32,
        ty: ApiType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Variable, &InstanceData) -> T,
    ) -> Result<(), FmiError> {
        self.check_state(function, allowed)?;
        // Every reference first: an unknown one leaves the output and the instance (its
        // model not yet rebuilt) untouched.
        for &vr in vrs {
            self.readable_now(function, Self::lookup(function, ty, vr)?)?;
        }
        if matches!(self.data.fsm, InitializationMode | Instantiated) {
            self.refresh(function)?;
        }
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = read(Self::lookup(function, ty, vr)?, &self.data);
        }
        Ok(())
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.get_reals(
            "fmi2GetReal",
            mask::GET,
            ApiType::fmi2(BaseType::Real),
            vrs,
            out,
        )
    }

    /// `get_values` for Reals (Float64), through the getter table: the per-step read.
    #[inline]
    pub(super) fn get_reals(
        &mut self,
        function: &'static str,
        allowed: u32,
        ty: ApiType,
        vrs: &[u32],
        out: &mut [f64],
    ) -> Result<(), FmiError> {
        self.check_state(function, allowed)?;
        let unknown = |vr| FmiError::UnknownReference {
            function,
            type_name: ty.name,
            vr,
        };
        // Every reference first: an unknown one leaves the output and the instance (its
        // model not yet rebuilt) untouched.
        if let Some(&vr) = vrs.iter().find(|&&vr| variables::real_read(vr).is_none()) {
            return Err(unknown(vr));
        }
        if matches!(self.data.fsm, InitializationMode | Instantiated) {
            for &vr in vrs {
                self.readable_now(function, Self::lookup(function, ty, vr)?)?;
            }
            self.refresh(function)?;
        }
        // One pass, the states gathered once: the per-step read is of states.
        let stored = variables::StoredReal::gather(&self.data);
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = variables::real_read(vr)
                .ok_or_else(|| unknown(vr))?
                .read_with(&self.data, &stored);
        }
        Ok(())
    }

    /// The per-step read of states in code that makes no call (the boundary's quick
    /// path), kept for speed: 100 instructions for four states where the full path takes
    /// 119 (callgrind, benches/c_abi.rs). `true` with `out` written as `get_reals`
    /// writes it, when every reference is a state's and the state is one `allowed` where
    /// no refresh is due; else `false` with nothing written (the full path decides).
    #[inline(always)]
    pub(super) fn quick_read(&self, allowed: u32, vrs: &[u32], out: &mut [f64]) -> bool {
        if !self.in_state(allowed)
            || matches!(self.data.fsm, InitializationMode | Instantiated)
            || vrs.len() != out.len()
            || !vrs.iter().all(|&vr| variables::stored_real(vr).is_some())
        {
            return false;
        }
        let stored = variables::StoredReal::gather(&self.data);
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = variables::stored_real_of_accepted(vr).pick(&stored);
        }
        true
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.get_values(
            "fmi2GetInteger",
            mask::GET,
            ApiType::fmi2(BaseType::Integer),
            vrs,
            out,
            read_integer,
        )
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.get_values(
            "fmi2GetBoolean",
            mask::GET,
            ApiType::fmi2(BaseType::Boolean),
            vrs,
            out,
            |v, d| i32::from(read_boolean(v, d)),
        )
    }

    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Result<(), FmiError> {
        self.get_values(
            "fmi2GetString",
            mask::GET,
            ApiType::fmi2(BaseType::String),
            vrs,
            out,
            read_string,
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
    #[allow(clippy::too_many_arguments)]
    pub(super) fn set_values<T: Copy>(
        &mut self,
        function: &'static str,
        allowed: u32,
        ty: ApiType,
        vrs: &[u32],
        values: &[T],
        validate: impl Fn(&Variable, T) -> Result<(), FmiError>,
        apply: impl Fn(&Variable, &mut InstanceData, T),
    ) -> Result<(), FmiError> {
        self.check_state(function, allowed)?;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(function, ty, vr)?;
            self.check_settable(function, v)?;
            validate(v, value)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(function, ty, vr)?;
            apply(v, &mut self.data, value);
            // A new parameter or start value: the model is rebuilt before it is used.
            if v.causality != variables::Causality::Input {
                self.data.stale = true;
            }
        }
        Ok(())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        let ty = ApiType::fmi2(BaseType::Real);
        self.set_floats("fmi2SetReal", mask::SET, ty, vrs, values)
    }

    /// Sets Real (Float64) variables: finite and in range, or nothing is set.
    pub(super) fn set_floats(
        &mut self,
        function: &'static str,
        allowed: u32,
        ty: ApiType,
        vrs: &[u32],
        values: &[f64],
    ) -> Result<(), FmiError> {
        let validate = |v: &Variable, value: f64| {
            if !value.is_finite() {
                return Err(FmiError::NotFinite {
                    function,
                    variable: v.name,
                    value,
                    range: v.range_text(),
                });
            }
            match v.range {
                Some(r) if !r.contains(value) => Err(FmiError::OutOfRange {
                    function,
                    variable: v.name,
                    value: crate::model::params::value_text(value),
                    range: v.range_text(),
                }),
                _ => Ok(()),
            }
        };
        let apply = |v: &Variable, d: &mut InstanceData, value: f64| {
            if let Access::Real { set: Some(set), .. } = v.access {
                set(d, value);
            }
        };
        self.set_values(function, allowed, ty, vrs, values, validate, apply)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        let ty = ApiType::fmi2(BaseType::Integer);
        self.set_enumerations("fmi2SetInteger", mask::SET, ty, vrs, values)
    }

    /// Sets enumerations (FMI 2.0 Integer, FMI 3.0 Int64): every code must name an item.
    pub(super) fn set_enumerations<T: Copy + Into<i64>>(
        &mut self,
        function: &'static str,
        allowed: u32,
        ty: ApiType,
        vrs: &[u32],
        values: &[T],
    ) -> Result<(), FmiError> {
        let validate = |v: &Variable, value: T| {
            let value: i64 = value.into();
            let Access::Enumeration {
                items, type_name, ..
            } = v.access
            else {
                // Only the enumerations are settable integers (the rest are outputs and
                // calculated parameters, refused by check_settable first).
                unreachable!("settable integer variables are enumerations")
            };
            if value < 1 || value > items.len() as i64 {
                let listed: Vec<String> = items
                    .iter()
                    .enumerate()
                    .map(|(i, (n, _))| format!("{} = {n}", i + 1))
                    .collect();
                return Err(FmiError::OutOfRange {
                    function,
                    variable: v.name,
                    value: value.to_string(),
                    range: format!("{type_name} {{{}}}", listed.join(", ")),
                });
            }
            Ok(())
        };
        let apply = |v: &Variable, d: &mut InstanceData, value: T| {
            if let Access::Enumeration { set: Some(set), .. } = v.access {
                set(d, value.into() as i32);
            }
        };
        self.set_values(function, allowed, ty, vrs, values, validate, apply)
    }

    /// Sets Boolean variables (`truth` reads the API's boolean: FMI 2.0's int, FMI 3.0's
    /// byte; any non-zero value is true).
    pub(super) fn set_booleans<T: Copy>(
        &mut self,
        function: &'static str,
        allowed: u32,
        vrs: &[u32],
        values: &[T],
        truth: fn(T) -> bool,
    ) -> Result<(), FmiError> {
        let ty = match self.api {
            Api::Fmi2 => ApiType::fmi2(BaseType::Boolean),
            Api::Fmi3 => ApiType::BOOLEAN,
        };
        let apply = move |v: &Variable, d: &mut InstanceData, value: T| {
            if let Access::Boolean { set: Some(set), .. } = v.access {
                set(d, truth(value));
            }
        };
        self.set_values(function, allowed, ty, vrs, values, |_, _| Ok(()), apply)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[c_int]) -> Result<(), FmiError> {
        self.set_booleans("fmi2SetBoolean", mask::SET, vrs, values, |b| b != 0)
    }

    /// A type with no settable variable (Strings; FMI 3.0's Int32): any reference is
    /// refused, naming why.
    pub fn set_read_only(
        &mut self,
        function: &'static str,
        allowed: u32,
        ty: ApiType,
        vrs: &[u32],
    ) -> Result<(), FmiError> {
        self.check_state(function, allowed)?;
        for &vr in vrs {
            let v = Self::lookup(function, ty, vr)?;
            self.check_settable(function, v)?;
        }
        Ok(())
    }

    /// Inlined into the export: the step is every step's cost.
    #[inline(always)]
    pub fn do_step(&mut self, current: f64, h: f64) -> Result<(), FmiError> {
        const F: &str = "fmi2DoStep";
        self.check_step(F, mask::DO_STEP, current, h)?;
        self.advance(F, h, StopAt::NEVER).map(|_| ())
    }

    /// The checks of a step's arguments, in states `allowed`.
    #[inline(always)]
    pub(super) fn check_step(
        &self,
        function: &'static str,
        allowed: u32,
        current: f64,
        h: f64,
    ) -> Result<(), FmiError> {
        self.check_state(function, allowed)?;
        let now = self.data.time();
        if !step_rules::at_time(current, now) {
            return Err(step_errors::time_mismatch(function, current, now));
        }
        if !step_rules::step_size(h) {
            return Err(step_errors::bad_step_size(function, h));
        }
        if let Some(stop) = self.data.stop_time {
            if !step_rules::within_stop(current, h, stop) {
                return Err(step_errors::beyond_stop_time(function, current + h, stop));
            }
        }
        Ok(())
    }

    /// A step by `h` (positive), or to the first event `stop` names (`Some(FMU time)` of
    /// it). A failure leaves the state of the segment's start (the last successful time)
    /// and is a discard.
    #[inline(always)]
    pub(super) fn advance(
        &mut self,
        function: &'static str,
        h: f64,
        stop: StopAt,
    ) -> Result<Option<f64>, FmiError> {
        self.step_model(function, h, stop, Reach::Any, None)
            .unwrap_or_else(|| unreachable!("Reach::Any always steps"))
    }

    /// As `advance`, one segment of a step taken in segments: the step's segments share
    /// `budget` (`ContactModel::advance_segment`), so that no call takes long however
    /// many events end its segments.
    pub(super) fn advance_segment(
        &mut self,
        function: &'static str,
        h: f64,
        stop: StopAt,
        budget: &mut StepBudget,
    ) -> Result<Option<f64>, FmiError> {
        self.step_model(function, h, stop, Reach::Any, Some(budget))
            .unwrap_or_else(|| unreachable!("Reach::Any always steps"))
    }

    /// The common step in code that makes no call (the boundary's quick path): in a state
    /// `allowed`, with arguments `check_step` accepts, taken by the model's cached fast
    /// step (`true`, as `advance` takes it); else nothing changed (`false`: the full path
    /// decides, and names any error).
    #[inline(always)]
    pub(super) fn quick_step(&mut self, allowed: u32, current: f64, h: f64) -> bool {
        let d = &self.data;
        // Only the exact integrator caches fast steps: any other declines before the
        // checks (the full path makes them).
        let arguments_hold = d.model.caches_fast_steps()
            && self.in_state(allowed)
            && step_rules::at_time(current, d.time())
            && step_rules::step_size(h)
            && d.stop_time
                .is_none_or(|stop| step_rules::within_stop(current, h, stop));
        arguments_hold
            && self
                .step_model("", h, StopAt::NEVER, Reach::Cached, None)
                .is_some()
    }

    /// The one place that steps the model, for every step and segment of both versions
    /// (`advance`, `quick_step`): `None` only when `reach` is `Cached` and the cached
    /// fast step declined, with nothing changed.
    #[inline(always)]
    fn step_model(
        &mut self,
        function: &'static str,
        h: f64,
        stop: StopAt,
        reach: Reach,
        budget: Option<&mut StepBudget>,
    ) -> Option<Result<Option<f64>, FmiError>> {
        debug_assert!(h > 0.0);
        // A segment's h may have overflowed to infinity: only the general path takes it
        // (and refuses it).
        let valid_h = is_finite(h);
        // The cached fast step inline (no call, no event, no sink): every step's cost.
        if valid_h
            && self
                .data
                .model
                .try_cached_fast_step(h, self.data.input_force)
        {
            self.step_succeeded();
            return Some(Ok(None));
        }
        if reach == Reach::Cached {
            return None;
        }
        /// Past the cached fast step, out of line so that the cached step stays short: the
        /// proven fast step, then the general path with its event log.
        #[inline(never)]
        fn uncached(
            i: &mut Instance,
            function: &'static str,
            h: f64,
            stop: StopAt,
            budget: Option<&mut StepBudget>,
        ) -> Result<Option<f64>, FmiError> {
            let force = i.data.input_force;
            // The model's step entry past the cached fast step, which declined: the
            // proven fast step (no event, the sink unused), or the general path; a
            // segment of a step in segments shares the step's budget. A failed step
            // leaves the model's state as it was.
            // A whole step starts its count of logged events (a step in segments, as it
            // starts: `step_in_segments`).
            if i.log.events && budget.is_none() {
                i.events_logged = 0;
            }
            let mut events = EventLog {
                logger: i.logger,
                environment: i.environment,
                name: &i.name,
                on: i.log.events,
                logged: &mut i.events_logged,
            };
            let model = &mut i.data.model;
            let sink = &mut |e: &Event| events.log(e);
            let result = match budget {
                None => model.advance_past_cached(h, force, stop, sink, &mut 0),
                Some(budget) => model.advance_segment(h, force, stop, sink, budget),
            };
            match result {
                Ok(stopped) => {
                    i.step_succeeded();
                    Ok(stopped.map(|_| i.data.last_successful_time))
                }
                Err(e) => {
                    // A failed step leaves the model at its start: the time is the
                    // step's (or segment's) start.
                    i.data.last_step_status = Status::Discard as i32;
                    Err(step_errors::discarded(function, &e, i.data.time()))
                }
            }
        }

        Some(uncached(self, function, h, stop, budget))
    }

    /// A step's bookkeeping once the model has taken it.
    #[inline(always)]
    fn step_succeeded(&mut self) {
        self.data.last_successful_time = self.data.time();
        self.data.last_step_status = Status::Ok as i32;
    }

    pub fn status_check(&self, function: &'static str) -> Result<(), FmiError> {
        self.check_state(function, mask::GET_STATUS)
    }
}

/// How far `Instance::step_model` may go: the cached fast step only (the quick path, code
/// that makes no call), or every path.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Reach {
    Cached,
    Any,
}

/// What a step's arguments must satisfy (`check_step`, `quick_step`).
mod step_rules {
    use super::{TIME_TOLERANCE, is_finite};

    /// `current` is the instance's time `now` (a NaN or infinite `current` fails).
    #[inline(always)]
    pub(super) fn at_time(current: f64, now: f64) -> bool {
        (current - now).abs() <= TIME_TOLERANCE * now.abs().max(1.0)
    }

    /// A step size positive and finite.
    #[inline(always)]
    pub(super) fn step_size(h: f64) -> bool {
        h > 0.0 && is_finite(h)
    }

    /// The step's end not beyond the stop time.
    #[inline(always)]
    pub(super) fn within_stop(current: f64, h: f64, stop: f64) -> bool {
        !(current + h > stop + TIME_TOLERANCE * stop.abs().max(1.0))
    }
}

/// The errors of a step, built out of line: the step itself is every step's cost.
mod step_errors {
    use super::{FmiError, TIME_TOLERANCE};
    use crate::model::contact::Readable;

    #[cold]
    #[inline(never)]
    pub(super) fn time_mismatch(function: &'static str, current: f64, now: f64) -> FmiError {
        FmiError::InvalidArgument {
            function,
            message: format!(
                "currentCommunicationPoint = {} does not match the instance's time {} (relative tolerance {TIME_TOLERANCE})",
                Readable(current),
                Readable(now)
            ),
        }
    }

    #[cold]
    #[inline(never)]
    pub(super) fn bad_step_size(function: &'static str, h: f64) -> FmiError {
        // An argument of the call, not a variable of the model.
        FmiError::InvalidArgument {
            function,
            message: format!(
                "argument communicationStepSize = {} is out of range: allowed (0, inf) s",
                Readable(h)
            ),
        }
    }

    #[cold]
    #[inline(never)]
    pub(super) fn beyond_stop_time(function: &'static str, end: f64, stop: f64) -> FmiError {
        FmiError::InvalidArgument {
            function,
            message: format!(
                "step to {} goes beyond stopTime = {}",
                Readable(end),
                Readable(stop)
            ),
        }
    }

    #[cold]
    #[inline(never)]
    pub(super) fn discarded(
        function: &'static str,
        e: &crate::model::StepError,
        now: f64,
    ) -> FmiError {
        FmiError::StepDiscarded {
            function,
            message: format!("{e}; the state is kept at t = {}", Readable(now)),
        }
    }
}

fn read_integer(v: &Variable, d: &InstanceData) -> i32 {
    match v.access {
        Access::Integer { get } | Access::Enumeration { get, .. } => get(d),
        _ => unreachable!("an Integer reference"),
    }
}

fn read_boolean(v: &Variable, d: &InstanceData) -> bool {
    match v.access {
        Access::Boolean { get, .. } => get(d),
        _ => unreachable!("a Boolean reference"),
    }
}

fn read_string(v: &Variable, d: &InstanceData) -> *const c_char {
    match v.access {
        Access::Str { get } => get(d).as_ptr(),
        _ => unreachable!("a String reference"),
    }
}
