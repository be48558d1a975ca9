//! The contact model: parameters, derived constants and the state, with the bookkeeping
//! that both integrators share (touch-down, stick/slip choice, separation records).

use super::capped::{CappedImpact, capped_choice};
use super::damping::{self, PerImpactChoice, UnreachableTarget};
use super::formulas::{self, NormalContact, Oscillator};
use super::motion::Dynamics;
use super::params::{
    ContactLaw, Integrator, ParameterError, Parameters, Separation, TangentialDamping, TargetModel,
    TargetUnreachable,
};
use super::signal::Signal;
use super::state::{ImpactRecord, Phase, State, TargetStatus, Touchdown};
use std::fmt;

/// Something the model reports while stepping (the FMI layer logs these).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    Touchdown {
        time: f64,
        velocity: [f64; 2],
    },
    StickToSlip {
        time: f64,
        direction: f64,
    },
    SlipToStick {
        time: f64,
    },
    /// Entered the stick/slip boundary phase `AtCap` with the spring at `direction * cap`.
    AtCap {
        time: f64,
        direction: f64,
    },
    Separation {
        time: f64,
        record: ImpactRecord,
    },
    /// Rule `RigidBodyPerImpact`, or rule `TargetRet` under `target_model = with_cap`,
    /// chose `zeta_t` for the impact starting at `time`.
    DampingChoice {
        time: f64,
        choice: PerImpactChoice,
    },
}

/// Why a model cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    Parameter(ParameterError),
    /// Rule `TargetRet` has no solution at this `k_t/k_n`.
    Unreachable(UnreachableTarget),
    /// The start is a touch-down whose per-impact target no `zeta_t` reaches
    /// (`target_unreachable = refuse`).
    UnreachableAtStart(TargetRefusal),
    /// A start value is NaN or infinite.
    NonFiniteStart {
        name: &'static str,
        value: f64,
    },
    /// The start state's mechanical energy overflows (speeds or heights too large).
    StartEnergyOverflow {
        energy: f64,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Parameter(e) => e.fmt(f),
            ModelError::Unreachable(e) => write!(f, "R_et_target: {e}"),
            ModelError::UnreachableAtStart(e) => write!(f, "{e}"),
            ModelError::NonFiniteStart { name, value } => {
                write!(f, "start value {name} = {value} is not finite")
            }
            ModelError::StartEnergyOverflow { energy } => write!(
                f,
                "the start state's mechanical energy is {energy} J: x1, x3, v1, v3 are too large for m, k_n, k_t and g"
            ),
        }
    }
}

impl std::error::Error for ModelError {}

/// Why a step failed. The state is left where the failure was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// The step size is not finite and > 0.
    BadStep(f64),
    /// The external force is not finite.
    BadForce([f64; 2]),
    /// More events inside one step than `MAX_EVENTS_PER_STEP`, or a run of
    /// zero-length events (a degenerate contact the model cannot resolve).
    EventStorm { time: f64, events: usize },
    /// More root-search work in one step than `exact::MAX_SEARCH_WORK_PER_STEP`
    /// (evaluations of the event functions): a step that would keep the master waiting.
    /// `events`: those of the step before the refusal; under the central difference the
    /// work is only that of its touch-downs' `with_cap` searches (simulated impacts).
    SearchBudget {
        time: f64,
        events: usize,
        work: u64,
        integrator: Integrator,
    },
    /// More than `exact::MAX_REFUSED_EVENTS` events refused in one step: a grazing
    /// contact the floating-point state cannot follow.
    Unresolved { time: f64, refusals: usize },
    /// The state or the energy overflowed to infinity or NaN.
    Overflow { time: f64 },
    /// A contact step spanning more than `exact::MAX_PERIODS_PER_STEP` oscillations.
    TooManyPeriods { periods: f64, time: f64 },
    /// The explicit integrator would need more than `MAX_STEPS_PER_ADVANCE` steps.
    TooManyExplicitSteps { steps: f64, dt: f64 },
    /// A touch-down whose per-impact target no `zeta_t` reaches, under
    /// `target_unreachable = refuse`.
    TargetUnreachable(TargetRefusal),
}

/// A per-impact target that no `zeta_t` reaches (rule 4, or rule 3 under
/// `target_model = with_cap`), refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetRefusal {
    /// The touch-down's time (s).
    pub time: f64,
    pub rule: TangentialDamping,
    pub model: TargetModel,
    /// The impact's incidence angle from the normal (rad).
    pub incidence_angle: f64,
    pub target: f64,
    pub stiffness_ratio: f64,
    /// The reachable `R_et`: eq. (19)'s range over `zeta_t` in [0, 1) under the stick
    /// model; under `with_cap` the extremes the search found over the simulated impacts.
    pub min: f64,
    pub max: f64,
}

impl fmt::Display for TargetRefusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (rule, target) = match self.rule {
            TangentialDamping::RigidBodyPerImpact => ("rigid_body_per_impact", "eq. (7), >= 0"),
            _ => ("target_R_et", "R_et_target"),
        };
        let model = match self.model {
            TargetModel::Stick => "eq. (19) gives",
            // The search's samples, not polished extremes: a refusal needs no more.
            TargetModel::WithCap => {
                "with the friction cap the impacts simulated for zeta_t in [0, 0.99] give"
            }
        };
        write!(
            f,
            "{rule}: at t = {:.6e} s (alpha_1 = {:.4} deg) target R_et = {:.6} ({target}) is out of reach: {model} R_et in [{:.6}, {:.6}] at k_t/k_n = {:.6}; target_unreachable = nearest takes the nearest",
            self.time,
            self.incidence_angle.to_degrees(),
            self.target,
            self.min,
            self.max,
            self.stiffness_ratio
        )
    }
}

/// A number for a message: plain decimals for everyday magnitudes, exponent form beyond
/// (a time of 1e300 s is not 301 digits).
#[derive(Clone, Copy, Debug)]
pub struct Readable(pub f64);

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::BadStep(h) => write!(f, "step size {h} must be finite and > 0"),
            StepError::BadForce(v) => {
                write!(f, "external force ({}, {}) must be finite", v[0], v[1])
            }
            StepError::TooManyExplicitSteps { steps, dt } => write!(
                f,
                "the central-difference integrator would take {} steps of dt_explicit = {dt:e} s, more than {:e} in one step; take shorter communication steps or a larger dt_explicit",
                if steps.is_finite() {
                    format!("{steps:e}")
                } else {
                    "beyond 1e308".into()
                },
                MAX_STEPS_PER_ADVANCE
            ),
            StepError::TooManyPeriods { periods, time } => write!(
                f,
                "the contact at t = {} would span {periods:e} oscillation periods in this step, more than {:e}; take shorter communication steps",
                Readable(*time),
                MAX_PERIODS_PER_STEP
            ),
            StepError::Overflow { time } => write!(
                f,
                "the state or its energy overflowed the floating-point range by t = {} (forces or speeds too large for the mass)",
                Readable(*time)
            ),
            StepError::Unresolved { time, refusals } => write!(
                f,
                "the contact at t = {time:e} s cannot be resolved: {refusals} events refused in one step (a grazing contact the floating-point state cannot follow; parameters or forces too extreme for the motion); step abandoned"
            ),
            StepError::TargetUnreachable(refusal) => write!(f, "{refusal}"),
            StepError::SearchBudget {
                time,
                events,
                work,
                integrator,
            } => budget_text(f, *time, *events, *work, *integrator),
            StepError::EventStorm { time, events } => {
                write!(
                    f,
                    "{events} events at t = {time} without progress; step abandoned"
                )
            }
        }
    }
}

impl std::error::Error for StepError {}

impl StepError {
    /// As `after_events`, the refused segment's events added to `earlier`, those of the
    /// step's earlier segments (`ContactModel::advance_segment`).
    pub(crate) fn after_earlier_events(self, earlier: usize) -> StepError {
        match self {
            StepError::SearchBudget { events, .. } => self.after_events(earlier + events),
            e => e,
        }
    }

    /// A `SearchBudget` refusal that counted no events (a touch-down's `with_cap`
    /// search) with the `events` of its step before it; any other error as it is.
    pub(crate) fn after_events(self, events: usize) -> StepError {
        match self {
            StepError::SearchBudget {
                time,
                work,
                integrator,
                ..
            } => StepError::SearchBudget {
                time,
                events,
                work,
                integrator,
            },
            e => e,
        }
    }
}

/// The text of a `SearchBudget` refusal, in the integrator's terms: the exact one's root
/// search (its touch-downs' `with_cap` searches included); the central difference has
/// none of its own, only its touch-downs' searches, which simulate each impact.
fn budget_text(
    f: &mut fmt::Formatter<'_>,
    time: f64,
    events: usize,
    work: u64,
    integrator: Integrator,
) -> fmt::Result {
    let limit = MAX_SEARCH_WORK_PER_STEP as f64;
    let t = Readable(time);
    match integrator {
        Integrator::Exact => write!(
            f,
            "the step's root search reached its budget ({work} evaluations of the event functions, more than {limit:e}) after {events} events at t = {t}; step abandoned; take shorter communication steps"
        ),
        Integrator::CentralDifference => write!(
            f,
            "the with_cap searches of the step's touch-downs reached their budget ({work} evaluations of the event functions in the impacts they simulate, more than {limit:e}) after {events} events at t = {t}; step abandoned; take shorter communication steps"
        ),
    }
}

/// The most explicit steps one `advance` takes (about half a second of work); a longer
/// request is refused by `ContactModel::advance_general` before any step is taken.
pub const MAX_STEPS_PER_ADVANCE: f64 = 1e7;

/// The most oscillation periods of a contact one step may span on the general path
/// (10^7: 17 hours of contact at 1000 rad/s).
pub const MAX_PERIODS_PER_STEP: f64 = 1e7;
/// The root-search work one step may do before it is refused (evaluations of the event
/// functions, `Signal::first_crossing_counted`, and one a pass of the event loop): what a
/// master can wait for, about 0.1-0.2 s at the 80 ns a unit of the former slow units
/// (tests/slow_units.rs), which took 2.9e8 units and 11-14 s under the event bound alone.
/// Of the tests' steps only two need more, both refused before as now (a discard either
/// way): 5.5e6 (the 10^6-event step of tests/ffi.rs) and 1.4e7 (a fuzz input's contact
/// refused for its periods); the next is 4.5e5, a step of the golden cases a few hundred.
/// A counted search gives up past it (`signal::SEARCH_WORK_LIMIT`, the same number).
pub const MAX_SEARCH_WORK_PER_STEP: u64 = super::signal::SEARCH_WORK_LIMIT;
/// What a unit of a `with_cap` search's simulated impacts counts against its step's
/// budget: their evaluations cost more than a step's (a contact's many-term signals, the
/// slow underflow of `exp` at high frequencies; 0.7 us a unit measured at k_t/k_n =
/// 1e7, tests/slow_units.rs), so the searches of one step stay within about 0.2 s.
pub const SIMULATED_WORK_WEIGHT: u64 = 8;

/// The events at which `ContactModel::advance_until` ends a step early (FMI 3.0 early
/// return): touch-downs and separations, and optionally the stick/slip changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StopAt {
    pub impacts: bool,
    pub stick_slip: bool,
}

impl StopAt {
    /// Never stop early: the whole step, every event handled inside it.
    pub const NEVER: StopAt = StopAt {
        impacts: false,
        stick_slip: false,
    };

    pub fn is_never(self) -> bool {
        !(self.impacts || self.stick_slip)
    }

    /// Whether `event` ends the step.
    pub fn matches(self, event: &Event) -> bool {
        match event {
            Event::Touchdown { .. } | Event::Separation { .. } => self.impacts,
            Event::StickToSlip { .. } | Event::SlipToStick { .. } | Event::AtCap { .. } => {
                self.stick_slip
            }
            Event::DampingChoice { .. } => false,
        }
    }
}

/// Contact forces on the mass at the current state (N): `e` spring, `d` dashpot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForces {
    pub normal_spring: f64,
    pub normal_dashpot: f64,
    pub tangential_spring: f64,
    pub tangential_dashpot: f64,
}

impl ContactForces {
    pub fn normal(&self) -> f64 {
        self.normal_spring + self.normal_dashpot
    }
    pub fn tangential(&self) -> f64 {
        self.tangential_spring + self.tangential_dashpot
    }
}

/// The take-off `R_et` of the impact starting now with a given `zeta_t`, as an integrator
/// simulates it (`exact::simulated_ratio`), its root-search work added to the third
/// argument (`None` past `MAX_SEARCH_WORK_PER_STEP`); passed in, so the model calls no
/// integrator.
pub type Simulate = fn(&Contact, f64, &mut u64) -> Option<f64>;

/// The point mass and the plane: parameters, derived dynamics and state (data; the
/// integrators advance it, and `ContactModel` bundles it with their caches).
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    pub(crate) params: Parameters,
    normal_zeta: f64,
    /// Positions, speeds and elongations below this keep every energy term finite:
    /// `sqrt(f64::MAX / (8 max(m, k_n, k_t, m g, 1)))`.
    pub(crate) finite_limit: f64,
    pub(crate) dynamics: Dynamics,
    pub(crate) explicit_step: f64,
    pub(crate) state: State,
}

impl Contact {
    /// The model of `new` before the phase at t = 0 is settled (`ContactModel::new` in
    /// `step.rs` settles it): parameters validated, damping chosen, dynamics derived.
    pub(crate) fn unsettled(
        params: Parameters,
        position: [f64; 2],
        velocity: [f64; 2],
        suggest: bool,
    ) -> Result<Self, ModelError> {
        params.validate().map_err(ModelError::Parameter)?;
        for (name, value) in [
            ("x1", position[0]),
            ("x3", position[1]),
            ("v1", velocity[0]),
            ("v3", velocity[1]),
        ] {
            if !value.is_finite() {
                return Err(ModelError::NonFiniteStart { name, value });
            }
        }
        let normal_zeta = normal_damping_ratio(&params)?;
        let (zeta_t, target_status) = initial_tangential_damping(&params, normal_zeta, suggest)?;
        let dynamics = dynamics_of(&params, normal_zeta, zeta_t);
        // The explicit default step is a fiftieth of half the damped normal period (t_c/50
        // at the overlap end), whatever the separation rule.
        let t_c = formulas::contact_time(&dynamics.normal);
        let explicit_step = if params.explicit_step > 0.0 {
            params.explicit_step
        } else {
            t_c / 50.0
        };
        let scale = [
            params.mass,
            params.normal_stiffness,
            params.tangential_stiffness,
            params.mass * params.gravity,
            1.0,
        ]
        .into_iter()
        .fold(0.0, f64::max);
        let mut model = Contact {
            params,
            normal_zeta,
            finite_limit: (f64::MAX / (8.0 * scale)).sqrt(),
            dynamics,
            explicit_step,
            state: State {
                time: 0.0,
                position,
                velocity,
                spring_elongation: 0.0,
                phase: Phase::Flight,
                slip_direction: 1.0,
                tangential_damping_ratio: zeta_t,
                target_status,
                touchdown: Touchdown::default(),
                impact_count: 0,
                last_impact: ImpactRecord::default(),
                external_force: [0.0, 0.0],
                external_work: 0.0,
                initial_energy: 0.0,
            },
        };
        model.state.initial_energy = model.energy();
        if !model.state.initial_energy.is_finite() {
            return Err(ModelError::StartEnergyOverflow {
                energy: model.state.initial_energy,
            });
        }
        Ok(model)
    }

    #[doc(hidden)]
    pub fn dynamics_for_test(&self) -> &Dynamics {
        &self.dynamics
    }

    pub fn parameters(&self) -> &Parameters {
        &self.params
    }

    /// The contact law the model was built from.
    pub fn law(&self) -> ContactLaw {
        self.params.law()
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// Replaces the state (an FMU state restore); the `zeta_t` in it is re-applied.
    /// Crate-private: a caller replaces the state through `ContactModel::set_state`,
    /// which also refreshes the exact integrator's cache for that `zeta_t`.
    pub(crate) fn set_state(&mut self, state: State) {
        self.state = state;
        self.set_tangential_damping_ratio(state.tangential_damping_ratio);
    }

    pub fn normal_damping_ratio(&self) -> f64 {
        self.normal_zeta
    }

    /// The normal damping ratio with the end of contact in use.
    pub fn normal_contact(&self) -> NormalContact {
        NormalContact {
            zeta: self.normal_zeta,
            separation: self.params.separation,
        }
    }

    pub fn normal_oscillator(&self) -> &Oscillator {
        &self.dynamics.normal
    }

    pub fn tangential_oscillator(&self) -> &Oscillator {
        &self.dynamics.tangential
    }

    /// The contact time of an impact without gravity under the separation rule in use:
    /// eq. (12) at the overlap end, `omega_dn t_f / omega_dn` at the force-zero end.
    pub fn contact_time(&self) -> f64 {
        match self.params.separation {
            Separation::Overlap => formulas::contact_time(&self.dynamics.normal),
            Separation::Force => {
                self.normal_contact().angle() / self.dynamics.normal.damped_frequency
            }
        }
    }

    /// The explicit integrator's step in use (s).
    pub fn explicit_step(&self) -> f64 {
        self.explicit_step
    }

    fn set_tangential_damping_ratio(&mut self, zeta: f64) {
        self.state.tangential_damping_ratio = zeta;
        if self.dynamics.tangential.damping_ratio != zeta {
            self.dynamics.tangential =
                Oscillator::new(self.params.mass, self.params.tangential_stiffness, zeta);
        }
    }

    /// A step whose state or energy left the floating-point range (a huge force on a
    /// tiny mass, say) is refused rather than handed on as infinities.
    #[inline]
    pub(crate) fn check_finite(&self) -> Result<(), StepError> {
        let s = &self.state;
        // Below `finite_limit` every term of the energy is finite (six comparisons, NaN
        // failing them); only near the floating-point limits is the energy computed.
        let l = self.finite_limit;
        if s.position[0].abs() < l
            && s.position[1].abs() < l
            && s.velocity[0].abs() < l
            && s.velocity[1].abs() < l
            && s.spring_elongation.abs() < l
            && s.external_work.abs() < f64::MAX / 8.0
        {
            return Ok(());
        }
        self.check_finite_near_the_limits()
    }

    #[cold]
    #[inline(never)]
    fn check_finite_near_the_limits(&self) -> Result<(), StepError> {
        let s = &self.state;
        let finite = s.position.iter().chain(&s.velocity).all(|v| v.is_finite())
            && s.spring_elongation.is_finite()
            && s.external_work.is_finite()
            && self.energy().is_finite();
        if finite {
            Ok(())
        } else {
            Err(StepError::Overflow { time: s.time })
        }
    }

    /// Mechanical energy (J): kinetic, gravity, and the springs' stored energy.
    pub fn energy(&self) -> f64 {
        let s = &self.state;
        let p = &self.params;
        let [x1, x3] = s.position;
        let [v1, v3] = s.velocity;
        let [g1, g3] = self.dynamics.gravity;
        let depth = x3.min(0.0);
        0.5 * p.mass * (v1 * v1 + v3 * v3) - p.mass * (g1 * x1 + g3 * x3)
            + 0.5 * p.normal_stiffness * depth * depth
            + 0.5 * p.tangential_stiffness * s.spring_elongation * s.spring_elongation
    }

    /// Energy dissipated since the start (J): initial energy plus external work minus now.
    pub fn energy_dissipated(&self) -> f64 {
        self.state.initial_energy + self.state.external_work - self.energy()
    }

    /// The contact forces on the mass now.
    pub fn contact_forces(&self) -> ContactForces {
        let s = &self.state;
        if !s.phase.in_contact() {
            return ContactForces::default();
        }
        let d = &self.dynamics;
        let normal_spring = -d.normal_stiffness * s.position[1];
        let normal_dashpot = -d.normal.damping * s.velocity[1];
        let tangential_dashpot = match s.phase {
            Phase::Stick => -d.tangential.damping * s.velocity[0],
            Phase::AtCap => {
                // The dashpot force that keeps the spring on the cap: m (a1_cap - a1_ext) + k_t s.
                let [a1_ext, a3_ext] = d.acceleration(s.external_force);
                let a3 = a3_ext
                    - (d.normal_stiffness * s.position[1] + d.normal.damping * s.velocity[1])
                        / d.mass;
                let ratio = d.friction * d.normal_stiffness / d.tangential_stiffness;
                let a1_cap = -s.slip_direction * ratio * a3;
                d.mass * (a1_cap - a1_ext) + d.tangential_stiffness * s.spring_elongation
            }
            _ => 0.0,
        };
        ContactForces {
            normal_spring,
            normal_dashpot,
            tangential_spring: -d.tangential_stiffness * s.spring_elongation,
            tangential_dashpot,
        }
    }

    /// Starts a contact at the current instant: spring relaxed, touch-down recorded, and
    /// the per-impact choice of `zeta_t` made (rule `RigidBodyPerImpact`, or rule
    /// `TargetRet` under `target_model = with_cap`); a refused target is an error and
    /// leaves the model to be discarded by the caller. The `with_cap` search's work is
    /// added to `work`, the calling step's, and refused as `SearchBudget` past
    /// `MAX_SEARCH_WORK_PER_STEP` (each simulated impact is a step's worth of search).
    pub(crate) fn begin_contact(
        &mut self,
        simulate: Simulate,
        work: &mut u64,
        sink: &mut dyn FnMut(&Event),
    ) -> Result<(), StepError> {
        let velocity = self.state.velocity;
        self.state.spring_elongation = 0.0;
        self.state.touchdown = Touchdown {
            time: self.state.time,
            velocity,
            energy: self.energy(),
            external_work: self.state.external_work,
        };
        let target = match (self.params.tangential_damping, self.params.target_model) {
            (TangentialDamping::RigidBodyPerImpact, _) => None,
            (TangentialDamping::TargetRet, TargetModel::WithCap) => {
                Some(self.params.target_tangential_ratio)
            }
            _ => return Ok(()),
        };
        let incidence = velocity[0]
            .abs()
            .atan2(-velocity[1])
            .min(std::f64::consts::FRAC_PI_2);
        let target = target.unwrap_or_else(|| {
            damping::rigid_body_target(
                self.dynamics.friction,
                self.params.normal_restitution,
                incidence,
            )
        });
        // The sticking choice's scan grows with the frequency ratio: a step's touch-downs
        // share its budget.
        *work +=
            damping::sticking_choice_work(self.normal_contact(), self.params.stiffness_ratio());
        let choice = match self.params.target_model {
            // Rule 4 under the stick model takes the nearest whatever target_unreachable
            // says: eq. (19) ignores the cap, so "unreachable" there is no statement about
            // the impact (one that slides throughout reaches eq. (7) whatever zeta_t), and
            // this was the rule's behaviour (now over [0.01, 0.99]). A refusal needs the
            // impact itself: target_model = with_cap.
            TargetModel::Stick => damping::sticking_choice(
                self.normal_contact(),
                self.params.stiffness_ratio(),
                target,
                self.params.tangential_damping_ratio,
                TargetUnreachable::Nearest,
                false,
            )
            .map_err(|e| (e.range.min, e.range.max)),
            TargetModel::WithCap => self.capped_choice(target, simulate, work),
        };
        self.within_budget(*work)?;
        let choice = choice.map_err(|(min, max)| {
            StepError::TargetUnreachable(TargetRefusal {
                time: self.state.time,
                rule: self.params.tangential_damping,
                model: self.params.target_model,
                incidence_angle: incidence,
                target,
                stiffness_ratio: self.params.stiffness_ratio(),
                min,
                max,
            })
        })?;
        self.set_tangential_damping_ratio(choice.zeta);
        self.state.target_status = choice.status;
        sink(&Event::DampingChoice {
            time: self.state.time,
            choice,
        });
        Ok(())
    }

    /// A `SearchBudget` refusal past `MAX_SEARCH_WORK_PER_STEP` of a step's `work`, with
    /// no events counted: the caller's step knows its events (`StepError::after_events`).
    fn within_budget(&self, work: u64) -> Result<(), StepError> {
        if work > MAX_SEARCH_WORK_PER_STEP {
            return Err(StepError::SearchBudget {
                time: self.state.time,
                events: 0,
                work,
                integrator: self.params.integrator,
            });
        }
        Ok(())
    }

    /// A copy of this model for simulating the impact starting now with `zeta_t` fixed:
    /// rule `Given`, the exact integrator.
    pub(crate) fn with_fixed_zeta(&self, zeta: f64) -> Contact {
        let mut copy = *self;
        copy.params.tangential_damping = TangentialDamping::Given;
        copy.params.integrator = Integrator::Exact;
        copy.set_tangential_damping_ratio(zeta);
        copy
    }

    /// `target_model = with_cap`: the search of `capped::capped_choice` on this impact,
    /// from the sticking choice, with the impact simulated by `simulate`.
    fn capped_choice(
        &self,
        target: f64,
        simulate: Simulate,
        work: &mut u64,
    ) -> Result<PerImpactChoice, (f64, f64)> {
        let normal = self.normal_contact();
        let ratio = self.params.stiffness_ratio();
        let preferred = self.params.tangential_damping_ratio;
        let stick = damping::sticking_choice(
            normal,
            ratio,
            target,
            preferred,
            TargetUnreachable::Nearest,
            false,
        )
        .map_err(|e| (e.range.min, e.range.max))?;
        // Past the budget every further simulation is declined at once (the search's
        // loops are bounded), and `begin_contact` refuses the step.
        let spent = std::cell::Cell::new(*work);
        let simulated = |zeta| {
            let left = MAX_SEARCH_WORK_PER_STEP.checked_sub(spent.get())?;
            // The simulation counts its own units from where its weighted share ends.
            let start = MAX_SEARCH_WORK_PER_STEP - left / SIMULATED_WORK_WEIGHT;
            let mut w = start + 1;
            let ratio = simulate(self, zeta, &mut w);
            spent.set(spent.get() + (w - start) * SIMULATED_WORK_WEIGHT);
            ratio
        };
        let impact = CappedImpact {
            normal,
            stiffness_ratio: ratio,
            preferred,
            refuse: self.params.target_unreachable == TargetUnreachable::Refuse,
            simulated: &simulated,
        };
        let choice = capped_choice(&impact, target, stick);
        *work = spent.get();
        choice
    }

    /// Ends the contact: the impact record, the spring released.
    pub(crate) fn end_contact(&mut self, sink: &mut dyn FnMut(&Event)) {
        let td = self.state.touchdown;
        let [u1, u3] = td.velocity;
        self.state.spring_elongation = 0.0;
        self.state.phase = Phase::Flight;
        let [v1, v3] = self.state.velocity;
        let direction = if u1 < 0.0 { -1.0 } else { 1.0 };
        let record = ImpactRecord {
            takeoff_velocity: [v1, v3],
            normal_ratio: speed_ratio(-v3, u3),
            tangential_ratio: speed_ratio(v1, u1),
            incidence_angle: u1.abs().atan2(-u3).clamp(0.0, std::f64::consts::FRAC_PI_2),
            reflection_angle: (direction * v1).atan2(v3),
            duration: self.state.time - td.time,
            energy_dissipated: td.energy + (self.state.external_work - td.external_work)
                - self.energy(),
        };
        self.state.impact_count += 1;
        self.state.last_impact = record;
        sink(&Event::Separation {
            time: self.state.time,
            record,
        });
    }

    /// The explicit integrator's contact test at a step end (DEM style). A mass exactly on
    /// the surface and moving in counts as touching, as in the exact integrator.
    pub(crate) fn explicit_in_contact(&self, x3: f64, v3: f64) -> bool {
        let touching = x3 < 0.0 || (x3 == 0.0 && v3 < 0.0);
        let d = &self.dynamics;
        match self.params.separation {
            super::params::Separation::Overlap => touching,
            super::params::Separation::Force => {
                touching && -d.normal_stiffness * x3 - d.normal.damping * v3 > 0.0
            }
        }
    }

    /// Chooses the contact phase the motion heads into from this instant: stick if the
    /// spring stays under the cap; else slip (spring set to `direction * cap`) if slipping
    /// keeps it there; else the boundary phase `AtCap`. Returns the new phase.
    pub(crate) fn choose_contact_phase(&mut self, force: [f64; 2]) -> Phase {
        use super::motion::EventKind;
        self.state.phase = Phase::Stick;
        if !self.dynamics.friction.is_finite() {
            return Phase::Stick;
        }
        let pm = self.dynamics.phase_motion(&self.state, force);
        let (mut worst, mut direction) = (0.0, 0.0);
        for (kind, f) in pm.events() {
            let sign = match kind {
                EventKind::SlipPositive => 1.0,
                EventKind::SlipNegative => -1.0,
                _ => continue,
            };
            let h = heading_strength(f);
            if h < worst {
                (worst, direction) = (h, sign);
            }
        }
        if direction == 0.0 {
            return Phase::Stick;
        }
        let d = &self.dynamics;
        let ratio = d.friction * d.normal_stiffness / d.tangential_stiffness;
        self.state.spring_elongation = -direction * ratio * self.state.position[1].min(0.0);
        self.state.slip_direction = direction;
        self.state.phase = Phase::Slip;
        let pm = self.dynamics.phase_motion(&self.state, force);
        let unloads = pm
            .events()
            .iter()
            .any(|(kind, f)| *kind == EventKind::Stick && f.heading() < 0.0);
        if !unloads {
            return Phase::Slip;
        }
        // Neither holds: stay on the boundary, the spring moving with the cap. There
        // v1 = -direction ratio v3 already (to rounding, as the slip/stick functions both
        // vanish); only such a rounding-size correction is applied, never a jump.
        let v1 = -direction * ratio * self.state.velocity[1];
        let scale = self.state.velocity[0]
            .abs()
            .max(v1.abs())
            .max(f64::MIN_POSITIVE);
        if (v1 - self.state.velocity[0]).abs() > 1e-9 * scale {
            return Phase::Slip;
        }
        self.state.phase = Phase::AtCap;
        self.state.velocity[0] = v1;
        Phase::AtCap
    }
}

/// The heading of `f` (see `Signal::heading`) weighted so that the more strongly
/// violated of two constraints wins: `-1`, `0` or `+1` times the derivative order rank.
fn heading_strength(f: &Signal) -> f64 {
    let h = f.heading();
    if h >= 0.0 {
        return h;
    }
    let jet = f.jet(0.0);
    // Lower-order violations are stronger; ties broken by magnitude of the first derivative.
    -1.0 - jet.value[1].abs() / (1.0 + jet.scale[1])
}

/// The longest contact `target_model = with_cap` simulates, in contact times `t_c`: a
/// contact still on after it is a mass coming to rest, not an impact.
pub const CAP_HORIZON: f64 = 8.0;

/// The `zeta_t` and target status before the first impact, by the rule in use.
fn initial_tangential_damping(
    params: &Parameters,
    normal_zeta: f64,
    suggest: bool,
) -> Result<(f64, TargetStatus), ModelError> {
    let end = NormalContact {
        zeta: normal_zeta,
        separation: params.separation,
    };
    let ratio = params.stiffness_ratio();
    Ok(match params.tangential_damping {
        TangentialDamping::Given | TangentialDamping::RigidBodyPerImpact => {
            (params.tangential_damping_ratio, TargetStatus::NotApplicable)
        }
        TangentialDamping::EqualToNormal => (normal_zeta, TargetStatus::NotApplicable),
        TangentialDamping::TargetRet => {
            // With the cap the target is solved at each touch-down; the sticking
            // choice is the value before the first (and the search's first guess).
            let with_cap = params.target_model == TargetModel::WithCap;
            let policy = if with_cap {
                TargetUnreachable::Nearest
            } else {
                params.target_unreachable
            };
            let choice = damping::sticking_choice(
                end,
                ratio,
                params.target_tangential_ratio,
                params.tangential_damping_ratio,
                policy,
                suggest,
            )
            .map_err(ModelError::Unreachable)?;
            if with_cap {
                (choice.zeta, TargetStatus::NotApplicable)
            } else {
                (choice.zeta, choice.status)
            }
        }
    })
}

/// The phases' dynamics for these parameters and damping ratios.
fn dynamics_of(params: &Parameters, normal_zeta: f64, zeta_t: f64) -> Dynamics {
    let (g1, g3) = params.gravity_components();
    Dynamics {
        mass: params.mass,
        normal_stiffness: params.normal_stiffness,
        tangential_stiffness: params.tangential_stiffness,
        normal: Oscillator::new(params.mass, params.normal_stiffness, normal_zeta),
        tangential: Oscillator::new(params.mass, params.tangential_stiffness, zeta_t),
        friction: params.friction_coefficient(),
        separation: params.separation,
        gravity: [g1, g3],
    }
}

/// `zeta_n` from `R_en`: eq. (1)/(15), or under `separation = force` with
/// `normal_damping = restitution` the force-zero restitution inverted, so that the impact
/// achieves `R_en` under the rule in use.
pub fn normal_damping_ratio(params: &Parameters) -> Result<f64, ModelError> {
    if params.force_restitution() {
        formulas::damping_ratio_from_force_zero_restitution(params.normal_restitution).ok_or(
            ModelError::Parameter(ParameterError::force_zero_restitution(
                params.normal_restitution,
            )),
        )
    } else {
        Ok(formulas::damping_ratio_from_restitution(
            params.normal_restitution,
        ))
    }
}

/// `outgoing / incoming`, 0 when the incoming speed is 0 or so small against the outgoing
/// one that the quotient overflows (a subnormal incoming speed, found by libFuzzer: the
/// impact record's outputs stay finite).
fn speed_ratio(outgoing: f64, incoming: f64) -> f64 {
    let ratio = outgoing / incoming;
    if incoming != 0.0 && ratio.is_finite() {
        ratio
    } else {
        0.0
    }
}

/// `x.is_finite()` as one subtraction and one comparison (`x - x` is 0 for a finite `x`,
/// NaN otherwise): LLVM turns `is_finite` into a dozen integer operations, and this
/// runs every step.
#[inline]
pub fn is_finite(x: f64) -> bool {
    x - x == 0.0
}
