//! The exact integrator: each phase in closed form, every event located inside the step
//! by root isolation on the closed form, then handled at its instant.
//!
//! Termination: each loop pass either reaches the end of the step or handles an event
//! that changes the phase. An event that would not change the phase (a grazing touch) is
//! refused and not looked for again at that instant, and a phase is only entered when
//! all of its event functions head inwards, so the same instant cannot ping-pong between
//! phases except in degenerate cases, which `MAX_ZERO_LENGTH_EVENTS` catches. Bounces
//! that shrink toward rest stop after finitely many: every contact lasts a finite time
//! (at least the time for the linear oscillator to return to `x3 = 0`), and below a
//! finite incoming speed the damped normal oscillation about the gravity equilibrium
//! `-m g cos(theta)/k_n` no longer reaches `x3 = 0`, so the mass stays in contact.
//!
//! `general` is the event loop (root isolation, events); `fast` the steps that need no
//! event search, proved event-free from the closed form, with their per-instance cache
//! (`cache::StickPropagator`); `scheme` the integrator as one `Integrate`, `Exact`,
//! which owns that cache.

pub(crate) mod fast;
mod general;
pub mod scheme;

pub use super::cache::{CarriedProof, ForceTerms, StickPropagator};
pub use super::contact::{MAX_PERIODS_PER_STEP, MAX_SEARCH_WORK_PER_STEP};
pub(crate) use fast::{cached_fast_step, fast_step};
pub use fast::{integrals_map, oscillator_map, slip_proof, stick_proof};
pub use general::{
    MAX_EVENTS_PER_STEP, MAX_REFUSED_EVENTS, MAX_ZERO_LENGTH_EVENTS, simulated_ratio,
};
pub(crate) use general::{advance, resolve_instant};
pub use scheme::Exact;
