//! Stations (barriers): the exact crossing of the flight parabola with the vertical line
//! `x = x_s`, and the path's state there, all on the closed-form path (not interpolated
//! between steps). `x(t) = x0 + vx t + ax t^2/2 = x_s` is linear when `ax = 0`, else a
//! quadratic solved without cancellation (`quadratic`). A crossing is a sign change of
//! `x(t) - x_s` after time 0 (strictly: a flight piece starting on the line has crossed
//! it at the previous piece's end); a path that turns back exactly on the line touches
//! it without crossing.

use super::flight::Parabola;
use super::profile::Profile;
use super::quadratic::first_positive_sign_change;

/// The path at a station.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationCrossing {
    pub time: f64,
    /// `p(time)`; its `x` is the station's up to rounding of the closed form.
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    /// `z(time)` less the ground's height at the station (`Profile::ground_height`);
    /// `None` where the station lies outside the profile's `x` range.
    pub height_above_ground: Option<f64>,
}

/// The speed `|v|` (m/s) of a velocity `(vx, vz)`.
pub fn speed_of(velocity: [f64; 2]) -> f64 {
    velocity[0].hypot(velocity[1])
}

/// Translational kinetic energy `m |v|^2 / 2` (J) of a mass `mass` (kg) at `velocity`.
pub fn kinetic_energy_of(velocity: [f64; 2], mass: f64) -> f64 {
    let [vx, vz] = velocity;
    0.5 * mass * (vx * vx + vz * vz)
}

/// The path's angle from the horizontal, `atan2(vz, vx)`: negative descending, beyond
/// +-pi/2 moving toward lower `x`.
pub fn path_angle_of(velocity: [f64; 2]) -> f64 {
    velocity[1].atan2(velocity[0])
}

impl StationCrossing {
    pub fn speed(&self) -> f64 {
        speed_of(self.velocity)
    }

    /// Translational kinetic energy `m |v|^2 / 2` (J) of a mass `mass` (kg).
    pub fn kinetic_energy(&self, mass: f64) -> f64 {
        kinetic_energy_of(self.velocity, mass)
    }

    /// The path's angle from the horizontal (`path_angle_of`).
    pub fn path_angle(&self) -> f64 {
        path_angle_of(self.velocity)
    }

    /// Whether the path crosses toward higher `x`.
    pub fn toward_higher_x(&self) -> bool {
        self.velocity[0] > 0.0
    }
}

/// The first crossing of `path` with `x = station_x` after time 0, or `None`.
pub fn station_crossing(
    profile: &Profile,
    path: &Parabola,
    station_x: f64,
) -> Option<StationCrossing> {
    let c = path.position[0] - station_x;
    let time = first_positive_sign_change(c, path.velocity[0], 0.5 * path.acceleration[0])?;
    let position = path.position_at(time);
    Some(StationCrossing {
        time,
        position,
        velocity: path.velocity_at(time),
        height_above_ground: profile.ground_height(station_x).map(|g| position[1] - g),
    })
}
