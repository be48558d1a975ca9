//! The one error type of the FMI layer; each variant knows its status and its message.

use super::data::FsmState;
use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FmiError {
    NullArgument {
        function: &'static str,
        argument: &'static str,
    },
    NotAllowed {
        function: &'static str,
        state: FsmState,
    },
    UnknownReference {
        function: &'static str,
        /// The type as the function's API names it.
        type_name: &'static str,
        vr: u32,
    },
    /// A NaN or infinite value, with the variable's allowed range and unit (empty: none).
    NotFinite {
        function: &'static str,
        variable: &'static str,
        value: f64,
        range: String,
    },
    OutOfRange {
        function: &'static str,
        variable: &'static str,
        value: String,
        range: String,
    },
    NotSettable {
        function: &'static str,
        variable: &'static str,
        causality: &'static str,
        state: FsmState,
    },
    InvalidArgument {
        function: &'static str,
        message: String,
    },
    Model {
        function: &'static str,
        message: String,
    },
    /// A step the model could not complete: fmi2Discard, the state as before the step.
    StepDiscarded {
        function: &'static str,
        message: String,
    },
    NotProvided {
        function: &'static str,
        capability: &'static str,
    },
    /// A function of an interface type or feature this FMU does not have (FMI 3.0's
    /// Model Exchange, Scheduled Execution, clocks, configuration mode).
    NotApplicable {
        function: &'static str,
        reason: &'static str,
    },
    StatusUnavailable {
        function: &'static str,
        kind: i32,
    },
    BadFmuState {
        function: &'static str,
        reason: String,
    },
    Panic {
        function: &'static str,
        message: String,
    },
}

impl FmiError {
    pub fn status(&self) -> Status {
        match self {
            FmiError::StepDiscarded { .. } | FmiError::StatusUnavailable { .. } => Status::Discard,
            FmiError::Panic { .. } => Status::Fatal,
            _ => Status::Error,
        }
    }
}

impl fmt::Display for FmiError {
    // 82 lines: one match arm per error variant, each arm its message.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FmiError::NullArgument { function, argument } => {
                write!(f, "{function}: argument {argument} is NULL")
            }
            FmiError::NotAllowed { function, state } => {
                write!(f, "{function}: not allowed in state {}", state.name())
            }
            FmiError::UnknownReference {
                function,
                type_name,
                vr,
            } => {
                write!(
                    f,
                    "{function}: unknown value reference {vr} for type {type_name}"
                )
            }
            FmiError::NotFinite {
                function,
                variable,
                value,
                range,
            } => {
                write!(f, "{function}: variable {variable} = {value} is not finite")?;
                if !range.is_empty() {
                    write!(f, ": allowed {range}")?;
                }
                Ok(())
            }
            FmiError::OutOfRange {
                function,
                variable,
                value,
                range,
            } => {
                write!(
                    f,
                    "{function}: variable {variable} = {value} is out of range: allowed {range}"
                )
            }
            FmiError::NotSettable {
                function,
                variable,
                causality,
                state,
            } => write!(
                f,
                "{function}: variable {variable} ({causality}) cannot be set in state {}",
                state.name()
            ),
            FmiError::InvalidArgument { function, message }
            | FmiError::Model { function, message } => {
                write!(f, "{function}: {message}")
            }
            FmiError::StepDiscarded { function, message } => write!(f, "{function}: {message}"),
            FmiError::NotProvided {
                function,
                capability,
            } => {
                write!(
                    f,
                    "{function}: not provided (the model description declares {capability} = false)"
                )
            }
            FmiError::NotApplicable { function, reason } => {
                write!(f, "{function}: not applicable: {reason}")
            }
            FmiError::StatusUnavailable { function, kind } => {
                write!(
                    f,
                    "{function}: status kind {kind} is not available from this FMU (it never returns fmi2Pending)"
                )
            }
            FmiError::BadFmuState { function, reason } => {
                write!(f, "{function}: FMU state refused: {reason}")
            }
            FmiError::Panic { function, message } => {
                write!(f, "{function}: internal error (panic): {message}")
            }
        }
    }
}
