//! The FMI 3.0 operations of an instance that FMI 2.0 has no counterpart for (event mode,
//! discrete-state updates, step mode) and FMI 3.0's typed get/set, in safe Rust over the
//! same instance, table and data as FMI 2.0's.

use super::data::FsmState::*;
use super::data::InstanceData;
use super::error::{FmiError, Status};
use super::instance::{Instance, Lent};
use super::variables::ApiType;
use crate::model::{StepBudget, StopAt};
use std::ffi::{CStr, c_char};

/// FMI 3.0's masks (co-simulation, over the states this FMU can be in).
pub mod mask3 {
    use super::super::data::FsmState::*;
    use super::super::instance::mask::m;
    /// Every state of an FMI 3.0 instance but fatal.
    pub const ANY: u32 = m(&[
        Instantiated,
        InitializationMode,
        EventMode,
        StepMode,
        StepDiscarded,
        IntermediateUpdateMode,
        Terminated,
        Error,
    ]);
    /// Not inside a call of intermediateUpdate (the step is under way).
    const BETWEEN_CALLS: u32 = ANY & !(IntermediateUpdateMode as u32);
    pub const SET_DEBUG_LOGGING: u32 = ANY;
    pub const ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
    pub const EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
    pub const ENTER_EVENT_MODE: u32 = m(&[StepMode]);
    pub const TERMINATE: u32 = m(&[EventMode, StepMode, StepDiscarded]);
    pub const RESET: u32 = BETWEEN_CALLS;
    /// Every state but inside intermediateUpdate (which this FMU calls with
    /// intermediateVariableGetAllowed false). In Instantiated the standard allows reading
    /// start values (FMI 3.0, "State: Instantiated"); variables without one are refused.
    pub const GET: u32 = BETWEEN_CALLS;
    pub const SET: u32 = m(&[Instantiated, InitializationMode, EventMode, StepMode]);
    pub const FMU_STATE: u32 = BETWEEN_CALLS;
    pub const UPDATE_DISCRETE_STATES: u32 = m(&[EventMode]);
    pub const ENTER_STEP_MODE: u32 = m(&[EventMode]);
    pub const DO_STEP: u32 = m(&[StepMode]);
    /// Functions of other interface types or capabilities: every live state, so that
    /// the refusal names the missing capability rather than the state.
    pub const NOT_PROVIDED: u32 = ANY;
}

/// What `fmi3UpdateDiscreteStates` reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DiscreteUpdate {
    /// An event ended the last step: the contact phase (and with it the model's
    /// equations) changed; the outputs `contact`, `n_impacts` and the last impact's
    /// ratios tell how.
    pub values_changed: bool,
}

impl Instance {
    /// Back to `start`, the data a step in segments began from, when a later segment or
    /// the check after intermediateUpdate refuses the step: fmi3Discard leaves "the FMU in
    /// the same state as before the call", and an fmi3Error here does the same. The state
    /// machine and the step status are the refusal's.
    pub(super) fn back_to_step_start(&mut self, start: &InstanceData) {
        let (fsm, status) = (self.data.fsm, self.data.last_step_status);
        self.data = *start;
        self.data.fsm = fsm;
        self.data.last_step_status = status;
    }

    pub fn set_debug_logging3(&mut self, on: bool, categories: &[&CStr]) -> Result<(), FmiError> {
        self.set_debug_logging_as(
            "fmi3SetDebugLogging",
            mask3::SET_DEBUG_LOGGING,
            on,
            categories,
        )
    }

    pub fn exit_initialization_mode3(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi3ExitInitializationMode";
        self.exit_initialization_mode_as(F, mask3::EXIT_INITIALIZATION_MODE)
    }

    pub fn terminate3(&mut self) -> Result<(), FmiError> {
        self.terminate_as("fmi3Terminate", mask3::TERMINATE)
    }

    pub fn reset3(&mut self) -> Result<(), FmiError> {
        self.reset_as("fmi3Reset", mask3::RESET)
    }

    pub fn enter_initialization_mode3(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiError> {
        const F: &str = "fmi3EnterInitializationMode";
        self.check_state(F, mask3::ENTER_INITIALIZATION_MODE)?;
        self.experiment(F, tolerance, start, stop)?;
        self.data.fsm = InitializationMode;
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi3EnterEventMode";
        self.check_state(F, mask3::ENTER_EVENT_MODE)?;
        if !self.fmi3.event_mode_used {
            return Err(FmiError::InvalidArgument {
                function: F,
                message:
                    "the instance was made with eventModeUsed = false, so it has no event mode"
                        .into(),
            });
        }
        self.data.fsm = EventMode;
        Ok(())
    }

    /// Reports (and clears) the event that ended the last step early.
    pub fn update_discrete_states(&mut self) -> Result<DiscreteUpdate, FmiError> {
        const F: &str = "fmi3UpdateDiscreteStates";
        self.check_state(F, mask3::UPDATE_DISCRETE_STATES)?;
        let changed = self.data.event_pending;
        if changed {
            let s = self.data.model.state();
            let last = &s.last_impact;
            self.log_fmt(
                Status::Ok,
                c"logEvents",
                format_args!(
                    "t = {:.9} s: event handled in event mode: contact = {}, phase = {:?}, n_impacts = {}, R_en_last = {:.6}, R_et_last = {:.6}",
                    self.data.time(),
                    s.phase.in_contact(),
                    s.phase,
                    s.impact_count,
                    last.normal_ratio,
                    last.tangential_ratio
                ),
            );
        }
        self.data.event_pending = false;
        Ok(DiscreteUpdate {
            values_changed: changed,
        })
    }

    pub fn enter_step_mode(&mut self) -> Result<(), FmiError> {
        self.check_state("fmi3EnterStepMode", mask3::ENTER_STEP_MODE)?;
        self.data.fsm = StepMode;
        Ok(())
    }

    #[inline]
    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.get_reals("fmi3GetFloat64", mask3::GET, ApiType::FLOAT64, vrs, out)
    }

    pub fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.get_values(
            "fmi3GetInt32",
            mask3::GET,
            ApiType::INT32,
            vrs,
            out,
            |v, d| match v.access {
                super::variables::Access::Integer { get } => get(d),
                _ => unreachable!("an Int32 reference"),
            },
        )
    }

    /// Enumerations, which FMI 3.0 reads as Int64.
    pub fn get_int64(&mut self, vrs: &[u32], out: &mut [i64]) -> Result<(), FmiError> {
        self.get_values(
            "fmi3GetInt64",
            mask3::GET,
            ApiType::INT64,
            vrs,
            out,
            |v, d| match v.access {
                super::variables::Access::Enumeration { get, .. } => i64::from(get(d)),
                _ => unreachable!("an enumeration reference"),
            },
        )
    }

    /// `fmi3Boolean` is C's `bool`: one byte, 0 or 1.
    pub fn get_boolean3(&mut self, vrs: &[u32], out: &mut [u8]) -> Result<(), FmiError> {
        self.get_values(
            "fmi3GetBoolean",
            mask3::GET,
            ApiType::BOOLEAN,
            vrs,
            out,
            |v, d| match v.access {
                super::variables::Access::Boolean { get, .. } => u8::from(get(d)),
                _ => unreachable!("a Boolean reference"),
            },
        )
    }

    pub fn get_string3(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Result<(), FmiError> {
        self.get_values(
            "fmi3GetString",
            mask3::GET,
            ApiType::STRING,
            vrs,
            out,
            |v, d| match v.access {
                super::variables::Access::Str { get } => get(d).as_ptr(),
                _ => unreachable!("a String reference"),
            },
        )
    }

    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.set_floats("fmi3SetFloat64", mask3::SET, ApiType::FLOAT64, vrs, values)
    }

    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), FmiError> {
        self.set_enumerations("fmi3SetInt64", mask3::SET, ApiType::INT64, vrs, values)
    }

    pub fn set_boolean3(&mut self, vrs: &[u32], values: &[u8]) -> Result<(), FmiError> {
        self.set_booleans("fmi3SetBoolean", mask3::SET, vrs, values, |b| b != 0)
    }

    /// A type this model has no variable of (Float32, the other integer widths, Binary,
    /// Clock): every value reference is unknown; none at all is a call that does nothing.
    pub fn no_variables_of(
        &self,
        function: &'static str,
        allowed: u32,
        type_name: &'static str,
        vrs: &[u32],
    ) -> Result<(), FmiError> {
        self.check_state(function, allowed)?;
        match vrs.first() {
            Some(&vr) => Err(FmiError::UnknownReference {
                function,
                type_name,
                vr,
            }),
            None => Ok(()),
        }
    }
}

/// What fmi3DoStep hands back once its arguments are accepted: its outputs, written
/// whether or not the step went through (`terminateSimulation` is always false), and the
/// step's own result.
pub struct Step3 {
    pub event_handling_needed: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
    pub result: Result<(), FmiError>,
}

impl Step3 {
    /// A step that ran to its end, or was refused there, at the instance's time.
    fn at(i: &Instance, result: Result<(), FmiError>) -> Step3 {
        Step3 {
            event_handling_needed: false,
            early_return: false,
            last_successful_time: i.data.time(),
            result,
        }
    }
}

const DO_STEP: &str = "fmi3DoStep";

impl Lent {
    /// fmi3DoStep with its output pointers checked: `Err` when the arguments are refused
    /// (then no output is written), else the step. A step that may end early or call
    /// intermediateUpdate runs in segments, lending the instance out one segment at a
    /// time, so that no reference to it is alive while intermediateUpdate runs (the master
    /// may call back into the FMU from it, and gets a clear refusal for what is not
    /// allowed there).
    #[inline(always)]
    pub fn do_step3(&mut self, current: f64, h: f64) -> Result<Step3, FmiError> {
        match self.with(|i| i.plain_step3(current, h))? {
            Some(step) => Ok(step),
            None => Ok(self.step_in_segments(h)),
        }
    }

    /// A step that may end early or call intermediateUpdate (out of line: the plain step
    /// is every step's cost).
    #[inline(never)]
    fn step_in_segments(&mut self, h: f64) -> Step3 {
        let (stop, options, start) = self.with(|i| (i.stop_at(), i.fmi3, i.data));
        // The FMU time the step must reach.
        let target = start.model.state().time + h;
        let mut first = true;
        // The step's bounds, shared by its segments, and its count of logged events.
        let mut budget = StepBudget::default();
        self.with(|i| i.events_logged = 0);
        loop {
            let segment = self.with(|i| {
                let segment = i.segment3(first.then_some(h), target, stop, &start, &mut budget);
                segment.map_err(|e| Step3::at(i, Err(e)))
            });
            first = false;
            let time = match segment {
                Ok(Some(time)) => time,
                Ok(None) => return self.with(|i| Step3::at(i, Ok(()))),
                Err(refused) => return refused,
            };
            if let Some(update) = options.intermediate_update {
                self.with(|i| i.data.fsm = IntermediateUpdateMode);
                update.event_at(time, options.early_return_allowed);
                if let Err(refused) = self.with(|i| i.after_intermediate_update(time, &start)) {
                    return refused;
                }
            }
            if options.early_return_allowed {
                // The FMU returns at the event on its own initiative; with event mode the
                // master handles it there first.
                let event_mode = options.event_mode_used;
                self.with(|i| i.data.event_pending = event_mode);
                return Step3 {
                    event_handling_needed: event_mode,
                    early_return: true,
                    last_successful_time: time,
                    result: Ok(()),
                };
            }
        }
    }
}

impl Instance {
    /// fmi3DoStep's checks, then the step itself when no event ends it and nobody is
    /// called back: one segment, in this call, exactly as FMI 2.0 takes the step (`None`:
    /// the step runs in segments).
    #[inline(always)]
    fn plain_step3(&mut self, current: f64, h: f64) -> Result<Option<Step3>, FmiError> {
        self.check_step(DO_STEP, mask3::DO_STEP, current, h)?;
        // `stop_at` is never only without early return and intermediateUpdate.
        if !self.stop_at().is_never() {
            return Ok(None);
        }
        let result = self.advance(DO_STEP, h, StopAt::NEVER).map(|_| ());
        Ok(Some(Step3::at(self, result)))
    }

    /// One segment of a step in segments: the first (`first_h`) is the whole step, as FMI
    /// 2.0 takes it; a later one runs on to the step's end `target` (FMU time). A later
    /// one refused undoes the earlier ones (a first one refused has changed nothing).
    fn segment3(
        &mut self,
        first_h: Option<f64>,
        target: f64,
        stop: StopAt,
        start: &InstanceData,
        budget: &mut StepBudget,
    ) -> Result<Option<f64>, FmiError> {
        let h = first_h.unwrap_or(target - self.data.model.state().time);
        let result = if h > 0.0 {
            self.advance_segment(DO_STEP, h, stop, budget)
        } else {
            Ok(None)
        };
        if result.is_err() && first_h.is_none() {
            self.back_to_step_start(start);
        }
        result
    }

    /// Back in step mode once intermediateUpdate at `time` has returned; a call the
    /// master made from it that failed refuses the whole step, the instance back at its
    /// `start`.
    fn after_intermediate_update(&mut self, time: f64, start: &InstanceData) -> Result<(), Step3> {
        if self.data.fsm == IntermediateUpdateMode {
            self.data.fsm = StepMode;
        }
        if std::mem::take(&mut self.callback_failed) {
            self.back_to_step_start(start);
            let message = format!(
                "a call from intermediateUpdate at t = {time} failed (logged before this); the step is refused and the instance left at its start"
            );
            return Err(Step3::at(
                self,
                Err(FmiError::InvalidArgument {
                    function: DO_STEP,
                    message,
                }),
            ));
        }
        Ok(())
    }
}
