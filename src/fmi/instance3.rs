//! The FMI 3.0 operations of an instance that FMI 2.0 has no counterpart for (event mode,
//! discrete-state updates, step mode) and FMI 3.0's typed get/set, in safe Rust over the
//! same instance, table and data as FMI 2.0's.

use super::data::FsmState::*;
use super::data::InstanceData;
use super::error::{FmiError, Status};
use super::instance::{Instance, mask3};
use super::variables::ApiType;
use std::ffi::c_char;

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
