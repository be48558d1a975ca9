//! Why a motion on a profile cannot be built or stepped: one enum, with messages that
//! name the value, the place and what is allowed.

use crate::model::params::value_text;
use crate::model::{ModelError, ParameterError, StepError};
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub enum RockfallError {
    /// The base parameters (mass, gravity, the integrator, ...) are refused.
    Parameters(ParameterError),
    /// The base parameters give a slope: the segments give it.
    SlopeGiven { slope: f64 },
    /// The plane model refuses a material's parameters (with the base's mass, gravity and
    /// rules).
    Material { name: String, error: ModelError },
    /// A start value is NaN or infinite.
    StartNotFinite { name: &'static str, value: f64 },
    /// The start `x` lies outside the profile's `x` range.
    StartOutsideProfile { x: f64, x_min: f64, x_max: f64 },
    /// The start lies below the ground (strictly behind the profile).
    StartBelowGround { position: [f64; 2], ground: f64 },
    /// A station is not finite or outside the profile's `x` range.
    Station {
        index: usize,
        x: f64,
        x_min: f64,
        x_max: f64,
    },
    /// A setting is out of its range.
    Setting {
        name: &'static str,
        value: f64,
        requirement: &'static str,
    },
    /// The step size is not finite and > 0.
    BadStep(f64),
    /// The external force is not finite.
    BadForce([f64; 2]),
    /// A contact could not begin on `segment` (the plane model refused its start: e.g.
    /// a per-impact target that no `zeta_t` reaches under `target_unreachable = refuse`).
    ContactStart {
        time: f64,
        segment: usize,
        error: ModelError,
    },
    /// The plane model's step on `segment` failed.
    Contact {
        time: f64,
        segment: usize,
        error: StepError,
    },
    /// One contact piece of the step would need more sample intervals than allowed.
    TooManySamples {
        time: f64,
        segment: usize,
        samples: f64,
        limit: u64,
    },
    /// More events in one step than allowed.
    TooManyEvents { time: f64, events: usize },
    /// The global state or an energy left the floating-point range.
    Overflow { time: f64 },
}

impl fmt::Display for RockfallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RockfallError::BadStep(_)
            | RockfallError::BadForce(_)
            | RockfallError::ContactStart { .. }
            | RockfallError::Contact { .. }
            | RockfallError::TooManySamples { .. }
            | RockfallError::TooManyEvents { .. }
            | RockfallError::Overflow { .. } => self.fmt_step(f),
            _ => self.fmt_setup(f),
        }
    }
}

impl RockfallError {
    /// The messages of a refused construction.
    fn fmt_setup(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = |x: f64| value_text(x);
        match self {
            RockfallError::Parameters(e) => write!(f, "parameters: {e}"),
            RockfallError::SlopeGiven { slope } => write!(
                f,
                "the slope is {} rad: on a profile each segment gives the slope; allowed: slope = 0",
                v(*slope)
            ),
            RockfallError::Material { name, error } => write!(f, "material '{name}': {error}"),
            RockfallError::StartNotFinite { name, value } => {
                write!(
                    f,
                    "start value {name} = {value} is not finite; allowed: finite"
                )
            }
            RockfallError::StartOutsideProfile { x, x_min, x_max } => write!(
                f,
                "the start x = {} m lies outside the profile; allowed: x in [{}, {}] m",
                v(*x),
                v(*x_min),
                v(*x_max)
            ),
            RockfallError::StartBelowGround { position, ground } => write!(
                f,
                "the start (x, z) = ({}, {}) m lies below the ground (z = {} m there); allowed: on or above the profile",
                v(position[0]),
                v(position[1]),
                v(*ground)
            ),
            RockfallError::Station {
                index,
                x,
                x_min,
                x_max,
            } => write!(
                f,
                "station {index} at x = {} m: allowed: finite, inside the profile's x range [{}, {}] m",
                v(*x),
                v(*x_min),
                v(*x_max)
            ),
            RockfallError::Setting {
                name,
                value,
                requirement,
            } => write!(f, "setting {name} = {}: allowed: {requirement}", v(*value)),
            _ => self.fmt_step(f),
        }
    }

    /// The messages of a refused step.
    fn fmt_step(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = |x: f64| value_text(x);
        match self {
            RockfallError::BadStep(h) => write!(f, "step size {h} s: allowed: finite and > 0"),
            RockfallError::BadForce(force) => write!(
                f,
                "external force ({}, {}) N: allowed: finite",
                force[0], force[1]
            ),
            RockfallError::ContactStart {
                time,
                segment,
                error,
            } => write!(
                f,
                "at t = {} s the contact on segment {segment} cannot begin: {error}; step abandoned",
                v(*time)
            ),
            RockfallError::Contact {
                time,
                segment,
                error,
            } => write!(
                f,
                "at t = {} s the contact on segment {segment} failed: {error}",
                v(*time)
            ),
            RockfallError::TooManySamples {
                time,
                segment,
                samples,
                limit,
            } => write!(
                f,
                "at t = {} s the contact on segment {segment} would be searched in {} sample intervals, more than {limit}; step abandoned; take shorter steps",
                v(*time),
                v(*samples)
            ),
            RockfallError::TooManyEvents { time, events } => write!(
                f,
                "more than {events} events in one step by t = {} s (a corner the one-contact rule cannot settle); step abandoned",
                v(*time)
            ),
            RockfallError::Overflow { time } => write!(
                f,
                "the state or its energy overflowed the floating-point range by t = {} s",
                v(*time)
            ),
            // fmt sends the others to fmt_setup.
            _ => write!(f, "{self:?}"),
        }
    }
}

impl std::error::Error for RockfallError {}
