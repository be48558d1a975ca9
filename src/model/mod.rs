//! The physics core: pure, safe Rust that knows nothing of FMI.
//!
//! One algorithm per file: `formulas` (the paper's closed forms), `damping` (choosing
//! `zeta_t`), `capped` (the `with_cap` search of it over simulated impacts), `signal`
//! (closed-form time functions and their root isolation), `motion` (each phase's closed
//! form), `integrate` (the integrators' one interface, `Integrate`), `exact` (`general`:
//! the event loop; `fast`: the proven event-free steps; `scheme`: `Exact`, owning the
//! per-instance cache, `cache`) and `explicit` (`CentralDifference`), the two
//! integrators; `contact` (the model, `Contact`: data and bookkeeping, calling no
//! integrator), `stepper` (`ContactModel`: the model with the integrators' state beside
//! it), `step` (its one step entry and its construction, which pick the integrator), `law` (the contact law's record, `ContactLaw`, and its rules),
//! `params` and `state`; `exact_paths` (hidden, not an API) the exact integrator's two paths
//! apart, for the tests that compare them. No module depends on itself through
//! others (tests/module_graph.rs).

pub mod cache;
pub mod capped;
pub mod contact;
pub mod damping;
pub mod exact;
#[doc(hidden)]
pub mod exact_paths;
pub mod explicit;
pub mod formulas;
pub mod integrate;
pub mod law;
pub mod motion;
pub mod params;
pub mod signal;
pub mod state;
pub mod step;
pub mod stepper;
pub mod terrain;

pub use contact::{Contact, ContactForces, Event, ModelError, StepError, StopAt};
pub use params::{
    ContactLaw, Integrator, NormalDamping, ParameterError, Parameters, Separation,
    TangentialDamping, TargetModel, TargetUnreachable,
};
pub use state::{ImpactRecord, Phase, State, TargetStatus};
pub use step::{SEGMENT_WORK, StepBudget};
pub use stepper::ContactModel;
