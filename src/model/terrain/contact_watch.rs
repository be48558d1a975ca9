//! The event functions watched while the rock is in contact with one segment, each a
//! predicate on the plane model's state (in the segment frame) that turns true when the
//! event has happened:
//!
//! - `End`, `Start`: at an end that is the profile's end, a convex vertex or a straight
//!   one, the contact point passing it (`u - L > c`, `-u > c`); at a concave vertex the
//!   rock becoming deeper behind the neighbour's line than behind its own
//!   (`x3 - d_other(p) > c`, `d_other` the signed distance from the neighbour's line of
//!   the global point `p`): the corner's bisector, on which both depths are equal.
//! - `Flies`: the model in flight above its line (`x3 > 0`): under `separation = force`
//!   the model may fly below its line after its separation; the rock leaves the segment
//!   when it emerges.
//! - `Rests`: sticking with the energy of the oscillation about the stick equilibrium
//!   below `m v_rest^2 / 2` (`RestTest`).
//! - a station: the global `x` past the station's line in the direction looked for.
//!
//! The constant `c` of each end is its function's value at the contact's start where
//! that is positive, else 0: a contact handed over across a boundary starts on it to
//! rounding (a few ulps either side), and only a further crossing is an event.

use super::rockfall_event::StationRecord;
use super::segment_frame::SegmentFrame;
use crate::model::{ContactModel, Phase};

/// How one end of a segment ends a contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Boundary {
    /// The contact point passing the end (the profile's end, a convex or straight vertex).
    Along,
    /// The corner's bisector at a concave vertex; the neighbour's frame.
    Bisector(SegmentFrame),
}

/// Which event function turned true.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Watched {
    End,
    Start,
    Flies,
    Rests,
}

/// The event functions of one contact (one segment, from its start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Watch {
    pub frame: SegmentFrame,
    pub start: Boundary,
    pub end: Boundary,
    pub start_threshold: f64,
    pub end_threshold: f64,
}

impl Watch {
    /// The watch of a contact starting with `model` on the segment of `frame`.
    pub fn new(frame: SegmentFrame, start: Boundary, end: Boundary, model: &ContactModel) -> Watch {
        let mut watch = Watch {
            frame,
            start,
            end,
            start_threshold: 0.0,
            end_threshold: 0.0,
        };
        watch.start_threshold = watch.value(Watched::Start, model).max(0.0);
        watch.end_threshold = watch.value(Watched::End, model).max(0.0);
        watch
    }

    /// The global position of the model's state.
    pub fn global(&self, model: &ContactModel) -> [f64; 2] {
        self.frame.to_global(model.state().position)
    }

    /// The value of an end's function (`End` or `Start`; others 0).
    fn value(&self, which: Watched, model: &ContactModel) -> f64 {
        let [u, x3] = model.state().position;
        let (boundary, along) = match which {
            Watched::End => (self.end, u - self.frame.length),
            Watched::Start => (self.start, -u),
            _ => return 0.0,
        };
        match boundary {
            Boundary::Along => along,
            Boundary::Bisector(other) => x3 - other.distance(self.global(model)),
        }
    }

    /// Whether `which` has happened at `model` (`rest`: the rest test, if watched).
    pub fn holds(&self, which: Watched, model: &ContactModel, rest: Option<&RestTest>) -> bool {
        match which {
            Watched::End => self.value(which, model) > self.end_threshold,
            Watched::Start => self.value(which, model) > self.start_threshold,
            Watched::Flies => {
                let s = model.state();
                s.phase == Phase::Flight && s.position[1] > 0.0
            }
            Watched::Rests => rest.is_some_and(|r| r.holds(model)),
        }
    }

    /// Whether the station of `record` (not yet passed) has been crossed at `model`.
    pub fn past_station(&self, record: &StationRecord, model: &ContactModel) -> bool {
        record.passage.is_none() && record.direction * (self.global(model)[0] - record.x) > 0.0
    }
}

/// The rest criterion on one segment under a constant force: in stick, the stick
/// equilibrium `x3_eq = m a3 / k_n < 0` (pressed), `s_eq = m a1 / k_t` (within the cap:
/// `k_t |s_eq| <= mu k_n |x3_eq|`), and the energy of the oscillation about it
/// `m |v|^2/2 + k_n (x3 - x3_eq)^2/2 + k_t (s - s_eq)^2/2` below `threshold`. In stick that
/// energy only falls (its rate is `-eta_t v1^2 - eta_n v3^2`), so the speed stays below
/// `sqrt(2 threshold / m)` while the rock sticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestTest {
    mass: f64,
    normal_stiffness: f64,
    tangential_stiffness: f64,
    /// `(x3_eq, s_eq)`; `None` when the equilibrium is not a sticking contact.
    equilibrium: Option<[f64; 2]>,
    threshold: f64,
}

impl RestTest {
    /// The test of `model` under the model force `force` (the segment-frame force the
    /// model is given), for the rest speed `rest_speed`.
    pub fn of(model: &ContactModel, force: [f64; 2], rest_speed: f64) -> RestTest {
        let p = model.parameters();
        let (g1, g3) = p.gravity_components();
        let a = [g1 + force[0] / p.mass, g3 + force[1] / p.mass];
        let x3 = p.mass * a[1] / p.normal_stiffness;
        let s = p.mass * a[0] / p.tangential_stiffness;
        let mu = p.friction_coefficient();
        let holds = x3 < 0.0 && p.tangential_stiffness * s.abs() <= mu * p.normal_stiffness * -x3;
        RestTest {
            mass: p.mass,
            normal_stiffness: p.normal_stiffness,
            tangential_stiffness: p.tangential_stiffness,
            equilibrium: holds.then_some([x3, s]),
            threshold: 0.5 * p.mass * rest_speed * rest_speed,
        }
    }

    /// The energy of the oscillation about the stick equilibrium at `model` (J), if the
    /// equilibrium sticks.
    pub fn oscillation_energy(&self, model: &ContactModel) -> Option<f64> {
        let [x3_eq, s_eq] = self.equilibrium?;
        let st = model.state();
        let [v1, v3] = st.velocity;
        let dx = st.position[1] - x3_eq;
        let ds = st.spring_elongation - s_eq;
        Some(
            0.5 * self.mass * (v1 * v1 + v3 * v3)
                + 0.5 * self.normal_stiffness * dx * dx
                + 0.5 * self.tangential_stiffness * ds * ds,
        )
    }

    pub fn holds(&self, model: &ContactModel) -> bool {
        model.state().phase == Phase::Stick
            && self
                .oscillation_energy(model)
                .is_some_and(|e| e < self.threshold)
    }
}

/// The spring energy a contact holds (J): the normal spring's `k_n x3^2/2` behind the
/// line and the tangential spring's `k_t s^2/2`, as the plane model counts them.
pub fn spring_energy(model: &ContactModel) -> f64 {
    let p = model.parameters();
    let s = model.state();
    let depth = s.position[1].min(0.0);
    0.5 * p.normal_stiffness * depth * depth
        + 0.5 * p.tangential_stiffness * s.spring_elongation * s.spring_elongation
}
