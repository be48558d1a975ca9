//! The exact first crossing of a flight parabola with the profile.
//!
//! Along segment `k` (start `s`, unit tangent `t`, outward normal `n`, length `L`) the
//! path `p(t) = p0 + v0 t + a t^2/2` has the signed distance `d(t) = n . (p(t) - s)`, a
//! quadratic in `t`, and the along-segment coordinate `u(t) = t . (p(t) - s)`. A crossing
//! of segment `k` is a root of `d` where the path passes from the air side (`d > 0`) to
//! the ground side, with `u` in the closed interval `[0, L]`. The first crossing is the
//! earliest over all segments.
//!
//! - Time 0: a start on a segment's line (`d(0) = 0` exactly) counts only if the path
//!   moves into the ground there (`d'(0) < 0`, or `d'(0) = 0` and `d'' < 0`); a start on
//!   the surface moving away is skipped, and so is its root at `t ~ 0` from rounding
//!   (an exit, `d' > 0`).
//! - A touch (double root, the parabola tangent to a segment's line) is not a crossing.
//! - Only the air side counts: a path coming from under the profile, beyond its ends,
//!   passes up through a segment unseen.
//! - Vertices: segments are closed, so a path through a vertex crosses both neighbours
//!   there (a path just over a ridge's tip touches it). The earlier root in floating
//!   point wins; at equal times the segment of lower index (to the left).
//! - Vertical segments are segments like the others (`n = (-+1, 0)`).

use super::profile::{Profile, Segment};
use super::quadratic::{SignChanges, sign_changes};

/// `p(t) = position + velocity t + acceleration t^2 / 2`, global frame (`z` up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parabola {
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    /// `(F1/m, F3/m - g)`: gravity and the external force, constant over the flight.
    pub acceleration: [f64; 2],
}

impl Parabola {
    pub fn position_at(&self, t: f64) -> [f64; 2] {
        let (p, v, a) = (self.position, self.velocity, self.acceleration);
        [
            p[0] + t * (v[0] + 0.5 * a[0] * t),
            p[1] + t * (v[1] + 0.5 * a[1] * t),
        ]
    }

    pub fn velocity_at(&self, t: f64) -> [f64; 2] {
        let (v, a) = (self.velocity, self.acceleration);
        [v[0] + a[0] * t, v[1] + a[1] * t]
    }

    /// The path relative to `origin` projected on `direction`: `(c, b, h)` of
    /// `c + b t + h t^2`.
    fn projected(&self, origin: [f64; 2], direction: [f64; 2]) -> (f64, f64, f64) {
        let dot = |u: [f64; 2]| u[0] * direction[0] + u[1] * direction[1];
        let relative = [self.position[0] - origin[0], self.position[1] - origin[1]];
        (
            dot(relative),
            dot(self.velocity),
            0.5 * dot(self.acceleration),
        )
    }
}

/// Where and when the path first reaches the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub time: f64,
    /// Index of the segment crossed.
    pub segment: usize,
    /// The along-segment coordinate `u` in `[0, L]` (from the segment's start).
    pub along: f64,
    /// `p(time)`.
    pub position: [f64; 2],
    /// `p'(time)`.
    pub velocity: [f64; 2],
}

/// The first crossing of `path` with `profile` at a time `>= 0` (module doc), or `None`
/// if the path never reaches it.
pub fn first_crossing(profile: &Profile, path: &Parabola) -> Option<Crossing> {
    let mut first: Option<(f64, usize, f64)> = None;
    for (index, segment) in profile.segments().iter().enumerate() {
        let Some((time, along)) = segment_crossing(segment, path) else {
            continue;
        };
        // Strictly earlier: at equal times the lower index stays.
        if first.is_none_or(|(t, _, _)| time < t) {
            first = Some((time, index, along));
        }
    }
    first.map(|(time, segment, along)| Crossing {
        time,
        segment,
        along,
        position: path.position_at(time),
        velocity: path.velocity_at(time),
    })
}

/// The time and along-coordinate at which `path` enters the ground through `segment`.
pub fn segment_crossing(segment: &Segment, path: &Parabola) -> Option<(f64, f64)> {
    let (c, b, h) = path.projected(segment.start, segment.normal);
    let time = entering_root(c, b, h)?;
    let (uc, ub, uh) = path.projected(segment.start, segment.tangent);
    let along = uc + time * (ub + uh * time);
    (0.0..=segment.length)
        .contains(&along)
        .then_some((time, along))
}

/// The earliest `t >= 0` where `c + b t + h t^2` passes from positive to negative.
fn entering_root(c: f64, b: f64, h: f64) -> Option<f64> {
    if c == 0.0 && (b < 0.0 || (b == 0.0 && h < 0.0)) {
        return Some(0.0);
    }
    let time = match sign_changes(c, b, h) {
        SignChanges::None => return None,
        // Decreasing through the root: b < 0.
        SignChanges::Linear(t) => (b < 0.0).then_some(t)?,
        // Negative between the roots when h > 0 (enter at the lower), outside them when
        // h < 0 (enter at the upper).
        SignChanges::Quadratic([lower, upper]) => {
            if h > 0.0 {
                lower
            } else {
                upper
            }
        }
    };
    (time > 0.0).then_some(time)
}
