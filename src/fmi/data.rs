//! All mutable state of one FMU instance in one plain `Copy` struct, so that an FMU state
//! snapshot is a copy of it and `fmi2Reset` is an assignment.

use crate::model::formulas::{self, Region};
use crate::model::{ContactModel, Parameters, TangentialDamping};
use std::f64::consts::FRAC_PI_6;

/// The co-simulation states of the standards' state machines: FMI 2.0's, then those
/// only FMI 3.0 has (its other states, configuration and clock modes, are never entered
/// by this FMU). Instantiated, initialization mode, terminated, error and fatal are
/// shared; FMI 3.0's step mode and step discarded are FMI 2.0's step complete and step
/// failed under their FMI 3.0 names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FsmState {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    StepInProgress = 8,
    StepFailed = 16,
    StepCanceled = 32,
    Terminated = 64,
    Error = 128,
    Fatal = 256,
    EventMode = 512,
    StepMode = 1024,
    StepDiscarded = 2048,
    IntermediateUpdateMode = 4096,
}

impl FsmState {
    pub fn name(self) -> &'static str {
        match self {
            FsmState::Instantiated => "instantiated",
            FsmState::InitializationMode => "initialization mode",
            FsmState::StepComplete => "step complete",
            FsmState::StepInProgress => "step in progress",
            FsmState::StepFailed => "step failed",
            FsmState::StepCanceled => "step canceled",
            FsmState::Terminated => "terminated",
            FsmState::Error => "error",
            FsmState::Fatal => "fatal",
            FsmState::EventMode => "event mode",
            FsmState::StepMode => "step mode",
            FsmState::StepDiscarded => "step discarded",
            FsmState::IntermediateUpdateMode => "intermediate update mode",
        }
    }

    /// Every state, FMI 2.0's in the standard's order, then FMI 3.0's own.
    pub const ALL: [FsmState; 13] = [
        FsmState::Instantiated,
        FsmState::InitializationMode,
        FsmState::StepComplete,
        FsmState::StepInProgress,
        FsmState::StepFailed,
        FsmState::StepCanceled,
        FsmState::Terminated,
        FsmState::Error,
        FsmState::Fatal,
        FsmState::EventMode,
        FsmState::StepMode,
        FsmState::StepDiscarded,
        FsmState::IntermediateUpdateMode,
    ];

    /// The states an instance of each version can be in.
    pub const FMI2: [FsmState; 9] = [
        FsmState::Instantiated,
        FsmState::InitializationMode,
        FsmState::StepComplete,
        FsmState::StepInProgress,
        FsmState::StepFailed,
        FsmState::StepCanceled,
        FsmState::Terminated,
        FsmState::Error,
        FsmState::Fatal,
    ];
    pub const FMI3: [FsmState; 9] = [
        FsmState::Instantiated,
        FsmState::InitializationMode,
        FsmState::EventMode,
        FsmState::StepMode,
        FsmState::StepDiscarded,
        FsmState::IntermediateUpdateMode,
        FsmState::Terminated,
        FsmState::Error,
        FsmState::Fatal,
    ];

    pub fn from_bits(bits: u32) -> Option<FsmState> {
        FsmState::ALL.into_iter().find(|s| *s as u32 == bits)
    }

    /// This state as an FMI 2.0 instance knows it (a state restored from the other
    /// version: step mode is step complete, step discarded is step failed, and event
    /// mode, between steps with nothing pending here, is step complete).
    pub fn for_fmi2(self) -> FsmState {
        match self {
            FsmState::StepMode | FsmState::EventMode | FsmState::IntermediateUpdateMode => {
                FsmState::StepComplete
            }
            FsmState::StepDiscarded => FsmState::StepFailed,
            other => other,
        }
    }

    /// This state as an FMI 3.0 instance knows it: step mode, where a step may be taken,
    /// for step complete and for step failed (FMI 3.0 has no discarded state: after
    /// fmi3Discard the FMU stays in step mode), and for the step discarded of older blobs.
    pub fn for_fmi3(self) -> FsmState {
        match self {
            FsmState::StepComplete
            | FsmState::StepInProgress
            | FsmState::StepCanceled
            | FsmState::StepFailed
            | FsmState::StepDiscarded
            | FsmState::IntermediateUpdateMode => FsmState::StepMode,
            other => other,
        }
    }
}

/// Calculated parameters, fixed at the end of initialization.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Derived {
    pub normal_zeta: f64,
    pub tangential_zeta: f64,
    pub normal_damping: f64,
    pub tangential_damping: f64,
    pub contact_time: f64,
    pub frequency_ratio: f64,
    pub sticking_ratio: f64,
    pub table_function: f64,
    pub region: i32,
}

/// The instance's data.
#[derive(Clone, Copy, Debug)]
pub struct InstanceData {
    pub fsm: FsmState,
    pub params: Parameters,
    /// Start values of `(x1, x3)` and `(v1, v3)`.
    pub start_position: [f64; 2],
    pub start_velocity: [f64; 2],
    /// The inputs `F1_ext`, `F3_ext` (N).
    pub input_force: [f64; 2],
    /// The model, rebuilt from `params` and the start values while `stale`.
    pub model: ContactModel,
    pub stale: bool,
    pub derived: Derived,
    /// `fmi2SetupExperiment`'s start time: FMU time is `start_time + model time`.
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    /// The status of the last `fmi2DoStep`.
    pub last_step_status: i32,
    /// Parameter `early_return_at_stick_slip`: FMI 3.0 early return also at stick/slip
    /// changes, not only at touch-downs and separations.
    pub early_return_stick_slip: bool,
    /// FMI 3.0: a step ended at an event that `fmi3UpdateDiscreteStates` has not yet
    /// reported.
    pub event_pending: bool,
}

/// The paper's impact: 10 m/s at 30 degrees from the normal, starting at (0, 0).
pub const DEFAULT_SPEED: f64 = 10.0;

impl Default for InstanceData {
    fn default() -> Self {
        let params = Parameters::default();
        let start_velocity = [
            DEFAULT_SPEED * FRAC_PI_6.sin(),
            -DEFAULT_SPEED * FRAC_PI_6.cos(),
        ];
        let model =
            ContactModel::new(params, [0.0, 0.0], start_velocity).expect("the defaults are valid");
        let mut data = InstanceData {
            fsm: FsmState::Instantiated,
            params,
            start_position: [0.0, 0.0],
            start_velocity,
            input_force: [0.0, 0.0],
            model,
            stale: false,
            derived: Derived::default(),
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            last_step_status: 0,
            early_return_stick_slip: false,
            event_pending: false,
        };
        data.derived = derive(&data.model);
        data
    }
}

pub(super) fn derive(model: &ContactModel) -> Derived {
    let p = model.parameters();
    let ratio = p.stiffness_ratio();
    // Eqs. (19)-(22) for the end of contact in use (w = omega_dt t_c / pi): the paper's
    // values at the overlap end, their force-zero counterparts otherwise.
    let end = model.normal_contact();
    let zt = model.tangential_oscillator().damping_ratio;
    let w = formulas::frequency_ratio_for(ratio, end, zt);
    Derived {
        normal_zeta: end.zeta,
        tangential_zeta: zt,
        normal_damping: model.normal_oscillator().damping,
        tangential_damping: model.tangential_oscillator().damping,
        contact_time: model.contact_time(),
        frequency_ratio: w,
        sticking_ratio: formulas::sticking_tangential_ratio_for(ratio, end, zt),
        // f -> +inf as zeta_t -> 0 (omega_dt/beta_t unbounded): reported as the largest
        // double, so that every output stays finite.
        table_function: formulas::table_function_for(ratio, end, zt).min(f64::MAX),
        region: Region::of(w) as i32,
    }
}

impl InstanceData {
    /// FMU time.
    pub fn time(&self) -> f64 {
        self.start_time + self.model.state().time
    }

    /// Whether the per-impact rule is active (its `zeta_t` changes at each touch-down).
    pub fn per_impact(&self) -> bool {
        self.params.tangential_damping == TangentialDamping::RigidBodyPerImpact
    }
}
