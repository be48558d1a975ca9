//! The events of a flight piece, all on the closed-form parabola: the first crossing
//! with the profile (`flight::first_crossing`), leaving the profile's `x` range, and the
//! stations' first crossings (`station::station_crossing`).

use super::flight::{Crossing, Parabola, first_crossing};
use super::profile::Profile;
use super::quadratic::{SignChanges, sign_changes};
use super::rockfall_event::StationRecord;
use super::station::{StationCrossing, station_crossing};

/// What ends a flight piece before its duration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlightEnd {
    /// The duration is flown.
    None,
    Touchdown(Crossing),
    /// The path passes `x` out of the profile's range.
    LeavesProfile,
    /// A station is crossed (when that ends a piece: an early return at stations).
    AtStation,
}

/// The first `t >= 0` at which `c + b t + h t^2` is positive, the polynomial being `<= 0`
/// at `t = 0` (0 if it is positive there, or zero and about to be).
pub fn first_positive(c: f64, b: f64, h: f64) -> Option<f64> {
    if c > 0.0 || (c == 0.0 && (b > 0.0 || (b == 0.0 && h > 0.0))) {
        return Some(0.0);
    }
    match sign_changes(c, b, h) {
        SignChanges::None => None,
        SignChanges::Linear(t) => (b > 0.0 && t >= 0.0).then_some(t),
        // Positive outside the roots when h > 0 (0 lies between them: the upper),
        // between them when h < 0 (both ahead: the lower).
        SignChanges::Quadratic([lower, upper]) => {
            let t = if h > 0.0 { upper } else { lower };
            (t >= 0.0).then_some(t)
        }
    }
}

/// When `path` passes `x` out of `[x_min, x_max]` (a flight inside it).
pub fn leaving_time(path: &Parabola, x_min: f64, x_max: f64) -> Option<f64> {
    let (x, vx, ax) = (
        path.position[0],
        path.velocity[0],
        0.5 * path.acceleration[0],
    );
    let right = first_positive(x - x_max, vx, ax);
    let left = first_positive(x_min - x, -vx, -ax);
    match (right, left) {
        (Some(r), Some(l)) => Some(r.min(l)),
        (r, l) => r.or(l),
    }
}

/// The first event of a flight over `profile` within `duration`: its time and kind.
pub fn next_flight_event(profile: &Profile, path: &Parabola, duration: f64) -> (f64, FlightEnd) {
    let v = profile.vertices();
    let leave = leaving_time(path, v[0][0], v[v.len() - 1][0]).filter(|&t| t <= duration);
    let touch = first_crossing(profile, path).filter(|c| c.time <= duration);
    match (touch, leave) {
        (Some(c), Some(l)) if l < c.time => (l, FlightEnd::LeavesProfile),
        (Some(c), _) => (c.time, FlightEnd::Touchdown(c)),
        (None, Some(l)) => (l, FlightEnd::LeavesProfile),
        (None, None) => (duration, FlightEnd::None),
    }
}

/// The first crossing of `record`'s station (not yet passed) by `path` in its
/// direction: `station_crossing`'s closed form, or time 0 when the path starts on or,
/// by rounding, just past the line moving on.
pub fn station_pass(
    profile: &Profile,
    path: &Parabola,
    record: &StationRecord,
) -> Option<StationCrossing> {
    let side = record.direction;
    let c = side * (path.position[0] - record.x);
    let (b, h) = (side * path.velocity[0], 0.5 * side * path.acceleration[0]);
    if c > 0.0 || (c == 0.0 && (b > 0.0 || (b == 0.0 && h > 0.0))) {
        let position = path.position;
        return Some(StationCrossing {
            time: 0.0,
            position,
            velocity: path.velocity,
            height_above_ground: profile.ground_height(record.x).map(|g| position[1] - g),
        });
    }
    // c < 0 (or 0 moving back): the first sign change after 0 is the crossing looked
    // for.
    station_crossing(profile, path, record.x)
}
