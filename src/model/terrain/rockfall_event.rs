//! What the motion on a profile reports (`RockfallEvent`), which of it ends a step early
//! (`RockfallStop`, for FMI 3.0's early return), and the station records.

use super::segment_frame::VertexKind;
use super::station;
use crate::model::ImpactRecord;

/// The path at a station's first crossing: on the closed-form flight path, or on the
/// exact contact path where the rock crosses in contact (never interpolated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationPassage {
    /// Global time (s).
    pub time: f64,
    /// `(x, z)` (m); `x` is the station's to rounding.
    pub position: [f64; 2],
    /// `(vx, vz)` (m/s).
    pub velocity: [f64; 2],
    /// `z` less the ground's height at the station (`Profile::ground_height`).
    pub height_above_ground: f64,
    /// Whether the rock was in contact with a segment (else in flight).
    pub in_contact: bool,
}

impl StationPassage {
    pub fn speed(&self) -> f64 {
        station::speed_of(self.velocity)
    }

    /// Translational kinetic energy `m |v|^2 / 2` (J) of a mass `mass` (kg).
    pub fn kinetic_energy(&self, mass: f64) -> f64 {
        station::kinetic_energy_of(self.velocity, mass)
    }

    /// The path's angle from the horizontal, `atan2(vz, vx)` (rad).
    pub fn path_angle(&self) -> f64 {
        station::path_angle_of(self.velocity)
    }
}

/// A station (a vertical line `x = x_s`, e.g. a barrier) and its first crossing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationRecord {
    /// The station's `x` (m).
    pub x: f64,
    /// The crossing looked for: `+1` toward higher `x` (the start lies at or left of the
    /// station, and moves right if on it), `-1` toward lower `x`.
    pub direction: f64,
    /// The first crossing, once it happened.
    pub passage: Option<StationPassage>,
}

/// How a contact ended at a vertex or at the profile's end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexCrossing {
    /// The contact point passed the end (`u > L`) of its segment.
    PastEnd,
    /// The contact point passed the start (`u < 0`) of its segment.
    PastStart,
    /// At a concave vertex at the segment's end, the rock became deeper behind the next
    /// segment's line than behind its own (it crossed the corner's bisector).
    IntoNext,
    /// As `IntoNext`, at the concave vertex at the segment's start.
    IntoPrevious,
}

/// Why the rock is at rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RestCause {
    /// Sticking on a segment with the energy of its oscillation about the stick
    /// equilibrium below `m rest_speed^2 / 2`.
    Sticking,
    /// Lodged in a concave corner: handed over across its bisector at a speed below
    /// `rest_speed`, or `corner_handovers` times back and forth within one natural
    /// period of the contact.
    LodgedInCorner,
}

/// Something the motion on the profile did. Times are global (s); positions and
/// velocities global `(x, z)`, `(vx, vz)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RockfallEvent {
    /// The flight reached segment `segment`: a contact begins there.
    Touchdown {
        time: f64,
        segment: usize,
        position: [f64; 2],
        velocity: [f64; 2],
    },
    /// The contact with `segment` ended by its law (the plane model's separation, or
    /// the rock emerging above the line under `separation = force`): the rock flies.
    Separation {
        time: f64,
        segment: usize,
        position: [f64; 2],
        velocity: [f64; 2],
        /// The plane model's record of the contact (its `R_en`, `R_et`, ... in the
        /// segment frame; the contact's start is the episode's start on this segment).
        record: ImpactRecord,
    },
    /// The contact with `from` ended at `vertex`; the rock is handed to `to`, in contact
    /// (`in_contact`) where it lies behind `to`'s line, else in flight.
    Handover {
        time: f64,
        from: usize,
        to: usize,
        vertex: usize,
        kind: VertexKind,
        crossing: VertexCrossing,
        position: [f64; 2],
        velocity: [f64; 2],
        in_contact: bool,
        /// The old contact's spring energy let go (J), counted as dissipated.
        released_energy: f64,
        /// The new contact's normal spring energy at its start (J), its compression the
        /// rock's depth behind the new line; counted against the dissipated energy.
        stored_energy: f64,
    },
    /// The first crossing of station `index`.
    Station {
        index: usize,
        passage: StationPassage,
    },
    /// The rock left the profile's `x` range (in flight) or passed the profile's end in
    /// contact (`segment` set): it flies on with no ground; the run-out is `position[0]`.
    LeftProfile {
        time: f64,
        segment: Option<usize>,
        position: [f64; 2],
        velocity: [f64; 2],
    },
    /// The rock came to rest: it is held there from now on.
    Stopped {
        time: f64,
        segment: usize,
        position: [f64; 2],
        cause: RestCause,
    },
}

impl RockfallEvent {
    /// The event's global time (s).
    pub fn time(&self) -> f64 {
        match self {
            RockfallEvent::Touchdown { time, .. }
            | RockfallEvent::Separation { time, .. }
            | RockfallEvent::Handover { time, .. }
            | RockfallEvent::LeftProfile { time, .. }
            | RockfallEvent::Stopped { time, .. } => *time,
            RockfallEvent::Station { passage, .. } => passage.time,
        }
    }
}

/// The events at which `Rockfall::advance_until` ends a step early.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RockfallStop {
    /// Touch-downs and separations.
    pub impacts: bool,
    /// Handovers at vertices.
    pub handovers: bool,
    /// Station crossings.
    pub stations: bool,
    /// Leaving the profile and coming to rest (the run's end).
    pub run_end: bool,
}

impl RockfallStop {
    /// Never stop early.
    pub const NEVER: RockfallStop = RockfallStop {
        impacts: false,
        handovers: false,
        stations: false,
        run_end: false,
    };

    /// Every event.
    pub const ALL: RockfallStop = RockfallStop {
        impacts: true,
        handovers: true,
        stations: true,
        run_end: true,
    };

    /// Whether `event` ends the step.
    pub fn matches(self, event: &RockfallEvent) -> bool {
        match event {
            RockfallEvent::Touchdown { .. } | RockfallEvent::Separation { .. } => self.impacts,
            RockfallEvent::Handover { .. } => self.handovers,
            RockfallEvent::Station { .. } => self.stations,
            RockfallEvent::LeftProfile { .. } | RockfallEvent::Stopped { .. } => self.run_end,
        }
    }
}
