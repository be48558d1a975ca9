//! The motion of a rock (a point mass) down a slope profile (issue 23, core layer): the
//! exact flight parabola between contacts, today's plane model (`ContactModel`) in the
//! frame of the segment in contact, and the handovers at vertices (docs/TERRAIN.md,
//! "Motion on a profile"). Knows nothing of FMI.
//!
//! Frames: global `(x, z)`, `z` up, gravity `base.gravity` along `-z`; a contact's is its
//! segment's (`segment_frame`). This file holds the state, its construction and its
//! outputs; the step is in `rockfall_step`.

use super::Terrain;
use super::contact_watch::{Boundary, Watch, spring_energy};
use super::profile::Profile;
use super::rockfall_error::RockfallError;
use super::rockfall_event::{RestCause, StationRecord};
use super::rockfall_settings::RockfallSettings;
use super::segment_frame::{SegmentContact, SegmentFrame, VertexKind, vertex_kind};
use crate::model::{ContactModel, Parameters, Phase};

/// What the plane model needs on one segment, fixed for the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentSetup {
    pub frame: SegmentFrame,
    pub contact: SegmentContact,
    /// The longest sample interval of the contact's event search (s).
    pub sample: f64,
    /// The vertex at the segment's start and at its end.
    pub start: VertexKind,
    pub end: VertexKind,
}

/// A contact with one segment, from its start (a touch-down or a handover).
#[derive(Clone, Copy, Debug)]
pub struct Episode {
    pub segment: usize,
    /// The plane model in the segment frame; its time runs from the contact's start.
    pub model: ContactModel,
    pub watch: Watch,
}

/// What the rock is doing.
#[derive(Clone, Copy, Debug)]
pub enum Mode {
    /// In flight over the profile: the parabola from the state's position and velocity.
    Flight,
    Contact(Episode),
    /// Past the profile (its `x` range or its end): flying with no ground.
    LeftProfile,
    /// At rest, held where it stopped.
    Rest,
}

/// The state that a step changes (a copy is the step's rollback).
#[derive(Clone, Copy, Debug)]
pub struct Kinematics {
    pub time: f64,
    /// Global `(x, z)` (m), `(vx, vz)` (m/s); in contact the model's state mapped.
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    pub mode: Mode,
    /// The segment in contact, or the last one touched.
    pub segment: Option<usize>,
    /// `m |v0|^2/2 + m g z0` (J).
    pub initial_energy: f64,
    /// The external force's work since the start (J), in the global frame.
    pub external_work: f64,
    /// Energy dissipated in the contacts that have ended, with the springs' energy let
    /// go less the energy stored at handovers (J).
    pub dissipated: f64,
    /// Where the rock stopped or left the profile (`x`, m).
    pub run_out: Option<f64>,
    pub rest: Option<RestCause>,
    /// The handovers in a row across one concave vertex: the vertex, how many, the
    /// first one's time (s).
    pub corner: Option<(usize, usize, f64)>,
}

/// The kinematics and the stations: everything a step changes.
#[derive(Debug)]
pub struct Motion {
    pub kinematics: Kinematics,
    pub stations: Vec<StationRecord>,
}

impl Clone for Motion {
    fn clone(&self) -> Motion {
        Motion {
            kinematics: self.kinematics,
            stations: self.stations.clone(),
        }
    }

    /// Reuses the station list's allocation (a step's rollback copy allocates nothing).
    fn clone_from(&mut self, source: &Motion) {
        self.kinematics = source.kinematics;
        self.stations.clone_from(&source.stations);
    }
}

/// A rock on a slope profile.
#[derive(Clone, Debug)]
pub struct Rockfall {
    pub(super) terrain: Terrain,
    pub(super) base: Parameters,
    pub(super) settings: RockfallSettings,
    pub(super) segments: Vec<SegmentSetup>,
    pub(super) motion: Motion,
    /// The step's rollback copy.
    pub(super) saved: Motion,
    /// The step's events, handed to the sink once the step has succeeded.
    pub(super) events: Vec<super::rockfall_event::RockfallEvent>,
    pub(super) hits: Vec<super::contact_scan::StationHit>,
}

/// The rounding within which a start counts as on a segment's line: 16 ulps of the
/// coordinates involved.
fn on_line_tolerance(p: [f64; 2], frame: &SegmentFrame) -> f64 {
    let scale = [p[0], p[1], frame.origin[0], frame.origin[1], frame.length]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    16.0 * f64::EPSILON * scale
}

/// The lowest ground at `x` (inside the profile's range): at a vertex's `x` the lowest
/// `z` there (the foot of a face), else the segment's height.
fn ground_floor(profile: &Profile, x: f64) -> f64 {
    let v = profile.vertices();
    let i = v.partition_point(|p| p[0] < x);
    if v[i][0] == x {
        return v[i..]
            .iter()
            .take_while(|p| p[0] == x)
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
    }
    let (a, b) = (v[i - 1], v[i]);
    a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1])
}

impl Rockfall {
    /// A rock at time 0 at `position` with `velocity` (global, m and m/s) over `terrain`,
    /// with the default settings (no stations). See `with_settings`.
    pub fn new(
        terrain: Terrain,
        base: Parameters,
        position: [f64; 2],
        velocity: [f64; 2],
    ) -> Result<Rockfall, RockfallError> {
        Rockfall::with_settings(
            terrain,
            base,
            RockfallSettings::default(),
            position,
            velocity,
        )
    }

    /// A rock at time 0. `base` gives the mass, gravity (along `-z`), the integrator and
    /// the target rules' options; its contact law is replaced on each segment by the
    /// segment material's (`Material::applied_to`); its slope must be 0 (the segments
    /// give it). The start must lie inside the profile's `x` range and not below the
    /// ground; a start on a segment's line (to rounding) or behind it by rounding begins
    /// a contact there when it moves in (a start on the line moving out flies).
    pub fn with_settings(
        terrain: Terrain,
        base: Parameters,
        settings: RockfallSettings,
        position: [f64; 2],
        velocity: [f64; 2],
    ) -> Result<Rockfall, RockfallError> {
        if base.slope != 0.0 {
            return Err(RockfallError::SlopeGiven { slope: base.slope });
        }
        base.validate().map_err(RockfallError::Parameters)?;
        for material in terrain.materials() {
            let params = material.applied_to(&base);
            ContactModel::with_suggestion(params, [0.0, 1.0], [0.0, 0.0], false).map_err(
                |error| RockfallError::Material {
                    name: material.name.clone(),
                    error,
                },
            )?;
        }
        for (name, value) in [
            ("x", position[0]),
            ("z", position[1]),
            ("vx", velocity[0]),
            ("vz", velocity[1]),
        ] {
            if !value.is_finite() {
                return Err(RockfallError::StartNotFinite { name, value });
            }
        }
        let profile = terrain.profile();
        let v = profile.vertices();
        let (x_min, x_max) = (v[0][0], v[v.len() - 1][0]);
        settings.check(x_min, x_max)?;
        let x = position[0];
        if !(x >= x_min && x <= x_max) {
            return Err(RockfallError::StartOutsideProfile { x, x_min, x_max });
        }
        let segments = setups(&terrain, &base, settings.samples_per_period);
        let mut rock = Rockfall::at_start(terrain, base, settings, segments, position, velocity);
        rock.check_start()?;
        Ok(rock)
    }

    /// The rock before its start is checked against the ground.
    fn at_start(
        terrain: Terrain,
        base: Parameters,
        settings: RockfallSettings,
        segments: Vec<SegmentSetup>,
        position: [f64; 2],
        velocity: [f64; 2],
    ) -> Rockfall {
        let stations: Vec<StationRecord> = settings
            .stations
            .iter()
            .map(|&x| StationRecord {
                x,
                direction: if position[0] < x || (position[0] == x && velocity[0] >= 0.0) {
                    1.0
                } else {
                    -1.0
                },
                passage: None,
            })
            .collect();
        let [vx, vz] = velocity;
        let energy = 0.5 * base.mass * (vx * vx + vz * vz) + base.mass * base.gravity * position[1];
        let motion = Motion {
            kinematics: Kinematics {
                time: 0.0,
                position,
                velocity,
                mode: Mode::Flight,
                segment: None,
                initial_energy: energy,
                external_work: 0.0,
                dissipated: 0.0,
                run_out: None,
                rest: None,
                corner: None,
            },
            stations,
        };
        Rockfall {
            saved: motion.clone(),
            events: Vec::new(),
            hits: Vec::with_capacity(settings.stations.len()),
            terrain,
            base,
            settings,
            segments,
            motion,
        }
    }

    /// Refuses a start below the ground (by more than 16 ulps); a start on (or by
    /// rounding behind) a segment's line begins a contact there if the plane model
    /// begins one (moving in, or pressed in at rest), else it flies.
    fn check_start(&mut self) -> Result<(), RockfallError> {
        let k = &self.motion.kinematics;
        let (position, velocity) = (k.position, k.velocity);
        if !k.initial_energy.is_finite() {
            return Err(RockfallError::Overflow { time: 0.0 });
        }
        let profile = self.terrain.profile();
        // Behind the line of a segment whose extent holds the start, within rounding.
        let mut on: Option<(usize, [f64; 2])> = None;
        for (index, setup) in self.segments.iter().enumerate() {
            let local = setup.frame.to_local(position);
            let tolerance = on_line_tolerance(position, &setup.frame);
            let within = (0.0..=setup.frame.length).contains(&local[0]);
            if within && local[1] <= 0.0 && local[1] >= -tolerance {
                if on.is_none_or(|(_, l)| local[1] > l[1]) {
                    on = Some((index, local));
                }
            }
        }
        if let Some((segment, local)) = on {
            let frame = self.segments[segment].frame;
            let local_velocity = frame.vector_to_local(velocity);
            let start = self.motion.kinematics;
            self.start_contact(0.0, segment, local, local_velocity)?;
            if !self.in_contact() {
                // Moving out: a flight from the start as given.
                self.motion.kinematics = start;
            }
            return Ok(());
        }
        // Below by more than rounding (a start within rounding below the interpolated
        // height that no segment's line has behind it lies in front of its line: a
        // flight, which sees the line from its air side).
        let ground = ground_floor(profile, position[0]);
        let scale = [position[0], position[1], ground]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if position[1] < ground - 16.0 * f64::EPSILON * scale {
            return Err(RockfallError::StartBelowGround { position, ground });
        }
        Ok(())
    }

    /// Begins a contact on `segment` at the local `position` and `velocity`: the plane
    /// model starts there (inside its plane: its normal spring compressed by the depth,
    /// its tangential spring relaxed); its stored spring energy is counted against the
    /// dissipated energy. Returns that energy.
    pub(super) fn start_contact(
        &mut self,
        time: f64,
        segment: usize,
        position: [f64; 2],
        velocity: [f64; 2],
    ) -> Result<f64, RockfallError> {
        let setup = &self.segments[segment];
        let model = ContactModel::with_suggestion(setup.contact.params, position, velocity, false)
            .map_err(|error| RockfallError::ContactStart {
                time,
                segment,
                error,
            })?;
        let boundary = |kind: VertexKind, neighbour: Option<usize>| match (kind, neighbour) {
            (VertexKind::Concave, Some(n)) => Boundary::Bisector(self.segments[n].frame),
            _ => Boundary::Along,
        };
        let start = boundary(setup.start, segment.checked_sub(1));
        let end = boundary(setup.end, Some(segment + 1));
        let watch = Watch::new(setup.frame, start, end, &model);
        let stored = spring_energy(&model);
        let k = &mut self.motion.kinematics;
        k.dissipated -= stored;
        k.segment = Some(segment);
        k.mode = Mode::Contact(Episode {
            segment,
            model,
            watch,
        });
        k.position = watch.global(&model);
        k.velocity = setup.frame.vector_to_global(model.state().velocity);
        Ok(stored)
    }
}

/// Each segment's frame, model parameters, sample length (`samples_per_period` a
/// shortest natural period) and vertex kinds.
fn setups(terrain: &Terrain, base: &Parameters, samples_per_period: f64) -> Vec<SegmentSetup> {
    let profile = terrain.profile();
    profile
        .segments()
        .iter()
        .enumerate()
        .map(|(index, segment)| {
            let params = terrain.material_of(index).applied_to(base);
            let stiffest = params.normal_stiffness.max(params.tangential_stiffness);
            let period = 2.0 * std::f64::consts::PI * (params.mass / stiffest).sqrt();
            SegmentSetup {
                frame: SegmentFrame::of(segment),
                contact: SegmentContact::on(&params, segment),
                sample: period / samples_per_period,
                start: vertex_kind(profile, index),
                end: vertex_kind(profile, index + 1),
            }
        })
        .collect()
}

/// The outputs.
impl Rockfall {
    pub fn time(&self) -> f64 {
        self.motion.kinematics.time
    }

    /// Global `(x, z)` (m).
    pub fn position(&self) -> [f64; 2] {
        self.motion.kinematics.position
    }

    /// Global `(vx, vz)` (m/s).
    pub fn velocity(&self) -> [f64; 2] {
        self.motion.kinematics.velocity
    }

    pub fn speed(&self) -> f64 {
        let [vx, vz] = self.velocity();
        vx.hypot(vz)
    }

    pub fn mode(&self) -> &Mode {
        &self.motion.kinematics.mode
    }

    /// The contact in progress, if any.
    pub fn episode(&self) -> Option<&Episode> {
        match &self.motion.kinematics.mode {
            Mode::Contact(e) => Some(e),
            _ => None,
        }
    }

    /// The plane model of the contact in progress (segment frame), if any.
    pub fn contact_model(&self) -> Option<&ContactModel> {
        self.episode().map(|e| &e.model)
    }

    /// Whether the plane model of the episode in progress is in a contact phase (under
    /// `separation = force` an episode goes on in the model's flight below its line
    /// until the rock emerges or the contact re-engages).
    pub fn in_contact(&self) -> bool {
        self.phase().in_contact()
    }

    /// The plane model's phase in contact, `Flight` otherwise.
    pub fn phase(&self) -> Phase {
        self.contact_model()
            .map_or(Phase::Flight, |m| m.state().phase)
    }

    /// The segment in contact, or the last one touched (`None` before the first contact).
    pub fn segment(&self) -> Option<usize> {
        self.motion.kinematics.segment
    }

    /// The material of `segment()`.
    pub fn material(&self) -> Option<&str> {
        self.segment()
            .map(|s| self.terrain.material_of(s).name.as_str())
    }

    /// `z` less the ground's height at `x` (`Profile::ground_height`); `None` outside
    /// the profile's `x` range.
    pub fn height_above_ground(&self) -> Option<f64> {
        let [x, z] = self.position();
        self.terrain.profile().ground_height(x).map(|g| z - g)
    }

    /// Whether the rock is at rest (held where it stopped from then on).
    pub fn stopped(&self) -> bool {
        self.motion.kinematics.rest.is_some()
    }

    pub fn rest_cause(&self) -> Option<RestCause> {
        self.motion.kinematics.rest
    }

    /// Whether the rock has left the profile (it flies on with no ground).
    pub fn left_profile(&self) -> bool {
        matches!(self.motion.kinematics.mode, Mode::LeftProfile)
    }

    /// Where the rock stopped or left the profile (`x`, m).
    pub fn run_out(&self) -> Option<f64> {
        self.motion.kinematics.run_out
    }

    pub fn stations(&self) -> &[StationRecord] {
        &self.motion.stations
    }

    /// `m |v|^2 / 2` (J).
    pub fn kinetic_energy(&self) -> f64 {
        let [vx, vz] = self.velocity();
        0.5 * self.base.mass * (vx * vx + vz * vz)
    }

    /// `m g z` (J), from `z = 0`.
    pub fn potential_energy(&self) -> f64 {
        self.base.mass * self.base.gravity * self.position()[1]
    }

    /// The energy the contact in progress holds in its springs (J).
    pub fn spring_energy(&self) -> f64 {
        self.contact_model().map_or(0.0, spring_energy)
    }

    /// Energy dissipated since the start (J): the contacts' dashpots and slip (as each
    /// plane model counts them), the springs' energy let go at handovers, at the end of
    /// the profile and at rest, less the energy stored in a new contact's springs at a
    /// handover, and the kinetic energy at rest.
    pub fn dissipated_energy(&self) -> f64 {
        let closed = self.motion.kinematics.dissipated;
        closed + self.contact_model().map_or(0.0, |m| m.energy_dissipated())
    }

    /// The external force's work since the start (J).
    pub fn external_work(&self) -> f64 {
        self.motion.kinematics.external_work
    }

    /// The start's `m |v0|^2/2 + m g z0` (J).
    pub fn initial_energy(&self) -> f64 {
        self.motion.kinematics.initial_energy
    }

    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// The base parameters.
    pub fn parameters(&self) -> &Parameters {
        &self.base
    }

    pub fn settings(&self) -> &RockfallSettings {
        &self.settings
    }

    /// What the plane model gets on segment `segment`: its frame, parameters, gravity
    /// (`None` past the last segment).
    pub fn segment_setup(&self, segment: usize) -> Option<&SegmentSetup> {
        self.segments.get(segment)
    }
}
