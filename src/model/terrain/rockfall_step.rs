//! The step of a rock on a profile: flight pieces on the closed-form parabola
//! (`flight_events`), contact pieces on the plane model searched for their events
//! (`contact_scan`), and the transitions between them: touch-down, separation, the
//! handovers at vertices, leaving the profile and coming to rest (docs/TERRAIN.md,
//! "Motion on a profile").

use super::contact_scan::{ContactPiece, PieceEnd, ScanError};
use super::contact_watch::{RestTest, Watched, spring_energy};
use super::flight::Parabola;
use super::flight_events::{FlightEnd, next_flight_event, station_pass};
use super::rockfall::{Episode, Mode, Rockfall};
use super::rockfall_error::RockfallError;
use super::rockfall_event::{
    RestCause, RockfallEvent, RockfallStop, StationPassage, VertexCrossing,
};
use super::segment_frame::VertexKind;

/// How one piece of a step ended.
struct Piece {
    /// From the piece's start (s).
    elapsed: f64,
    /// Whether it took the rest of the step (no event cut it).
    complete: bool,
}

impl Piece {
    fn cut(elapsed: f64) -> Piece {
        Piece {
            elapsed,
            complete: false,
        }
    }
}

impl Rockfall {
    /// Advances by `h` seconds under the global external force `force` (N), held
    /// constant over the step; the step's events go to `sink` once it has succeeded. A
    /// failed step leaves the state as it was.
    pub fn advance(
        &mut self,
        h: f64,
        force: [f64; 2],
        sink: &mut dyn FnMut(&RockfallEvent),
    ) -> Result<(), RockfallError> {
        self.advance_until(h, force, RockfallStop::NEVER, sink)
            .map(|_| ())
    }

    /// As `advance`, but ends the step right after the first event that `stop` names
    /// and that happens after the step's start: `Some(elapsed)` then, with the state at
    /// that event; `None` when the whole step was taken.
    pub fn advance_until(
        &mut self,
        h: f64,
        force: [f64; 2],
        stop: RockfallStop,
        sink: &mut dyn FnMut(&RockfallEvent),
    ) -> Result<Option<f64>, RockfallError> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(RockfallError::BadStep(h));
        }
        if !(force[0].is_finite() && force[1].is_finite()) {
            return Err(RockfallError::BadForce(force));
        }
        self.saved.clone_from(&self.motion);
        self.events.clear();
        match self.run(h, force, stop) {
            Ok(stopped) => {
                self.events.iter().for_each(|e| sink(e));
                Ok(stopped)
            }
            Err(e) => {
                self.motion.clone_from(&self.saved);
                Err(e)
            }
        }
    }

    /// The step's pieces, one after the other.
    fn run(
        &mut self,
        h: f64,
        force: [f64; 2],
        stop: RockfallStop,
    ) -> Result<Option<f64>, RockfallError> {
        let start = self.motion.kinematics.time;
        let mut elapsed = 0.0;
        let mut pieces = 0;
        loop {
            let remaining = h - elapsed;
            if !(remaining > 0.0) {
                break;
            }
            let before = self.events.len();
            let piece = self.piece(start + elapsed, remaining, force, stop.stations)?;
            if piece.complete {
                break;
            }
            elapsed += piece.elapsed;
            self.motion.kinematics.time = start + elapsed;
            self.check_finite()?;
            pieces += 1;
            if pieces > self.settings.max_events_per_step {
                return Err(RockfallError::TooManyEvents {
                    time: start + elapsed,
                    events: self.settings.max_events_per_step,
                });
            }
            let stops = self.events[before..].iter().any(|e| stop.matches(e));
            if stops && elapsed > 0.0 {
                return Ok(Some(elapsed));
            }
        }
        self.motion.kinematics.time = start + h;
        self.check_finite()?;
        Ok(None)
    }

    /// The next piece of the step, `remaining` long at most; a station crossing ends it
    /// when `stop_at_stations`.
    fn piece(
        &mut self,
        time: f64,
        remaining: f64,
        force: [f64; 2],
        stop_at_stations: bool,
    ) -> Result<Piece, RockfallError> {
        let stations = stop_at_stations;
        match self.motion.kinematics.mode {
            Mode::Flight => self.flight_piece(time, remaining, force, Some(stations)),
            Mode::LeftProfile => self.flight_piece(time, remaining, force, None),
            Mode::Contact(episode) => self.contact_piece(time, remaining, force, episode, stations),
            Mode::Rest => Ok(Piece {
                elapsed: remaining,
                complete: true,
            }),
        }
    }

    /// Moves the rock to `position`, `velocity`, adding the force's work.
    fn move_to(&mut self, position: [f64; 2], velocity: [f64; 2], force: [f64; 2]) {
        let k = &mut self.motion.kinematics;
        let d = [position[0] - k.position[0], position[1] - k.position[1]];
        k.external_work += force[0] * d[0] + force[1] * d[1];
        k.position = position;
        k.velocity = velocity;
    }

    fn check_finite(&self) -> Result<(), RockfallError> {
        let k = &self.motion.kinematics;
        let values = [
            k.time,
            k.position[0],
            k.position[1],
            k.velocity[0],
            k.velocity[1],
            k.external_work,
            self.dissipated_energy(),
            self.kinetic_energy(),
            self.potential_energy(),
        ];
        if values.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(RockfallError::Overflow { time: k.time })
        }
    }

    /// A flight piece on the parabola, over the ground (`stations`: whether a station
    /// crossing ends it) or past the profile (`None`).
    fn flight_piece(
        &mut self,
        time: f64,
        remaining: f64,
        force: [f64; 2],
        stations: Option<bool>,
    ) -> Result<Piece, RockfallError> {
        let (m, g) = (self.base.mass, self.base.gravity);
        let k = &self.motion.kinematics;
        let path = Parabola {
            position: k.position,
            velocity: k.velocity,
            acceleration: [force[0] / m, force[1] / m - g],
        };
        let (mut t, mut end) = match stations {
            Some(_) => next_flight_event(self.terrain.profile(), &path, remaining),
            None => (remaining, FlightEnd::None),
        };
        if let Some(stop) = stations {
            let first = self.flight_stations(time, &path, t, stop);
            if let Some(station) = first.filter(|&s| stop && s < t) {
                (t, end) = (station, FlightEnd::AtStation);
            }
        }
        self.move_to(path.position_at(t), path.velocity_at(t), force);
        match end {
            FlightEnd::None => Ok(Piece {
                elapsed: remaining,
                complete: true,
            }),
            FlightEnd::Touchdown(c) => {
                let frame = self.segments[c.segment].frame;
                let velocity = frame.vector_to_local(c.velocity);
                self.start_contact(time + t, c.segment, [c.along, 0.0], velocity)?;
                self.events.push(RockfallEvent::Touchdown {
                    time: time + t,
                    segment: c.segment,
                    position: c.position,
                    velocity: c.velocity,
                });
                Ok(Piece::cut(t))
            }
            FlightEnd::LeavesProfile => {
                self.leave_profile(time + t, None);
                Ok(Piece::cut(t))
            }
            FlightEnd::AtStation => Ok(Piece::cut(t)),
        }
    }

    /// Records the stations `path` crosses within `duration`, in time order (only the
    /// first ones, at one instant, when `first_only`); the first crossing's time.
    fn flight_stations(
        &mut self,
        time: f64,
        path: &Parabola,
        duration: f64,
        first_only: bool,
    ) -> Option<f64> {
        let profile = self.terrain.profile();
        let crossings = self.motion.stations.iter().map(|record| {
            let crossing = record
                .passage
                .is_none()
                .then(|| station_pass(profile, path, record));
            crossing.flatten().filter(|c| c.time <= duration)
        });
        let first = crossings.filter_map(|c| c.map(|c| c.time)).reduce(f64::min);
        let limit = if first_only { first? } else { duration };
        let before = self.events.len();
        for (index, record) in self.motion.stations.iter_mut().enumerate() {
            if record.passage.is_some() {
                continue;
            }
            let Some(crossing) = station_pass(profile, path, record) else {
                continue;
            };
            if crossing.time > limit {
                continue;
            }
            let passage = StationPassage {
                time: time + crossing.time,
                position: crossing.position,
                velocity: crossing.velocity,
                height_above_ground: crossing.height_above_ground.unwrap_or(f64::NAN),
                in_contact: false,
            };
            record.passage = Some(passage);
            self.events.push(RockfallEvent::Station { index, passage });
        }
        self.events[before..].sort_by(|a, b| a.time().total_cmp(&b.time()));
        first
    }

    /// A contact piece: the plane model's step searched for the contact's events.
    fn contact_piece(
        &mut self,
        time: f64,
        remaining: f64,
        force: [f64; 2],
        mut episode: Episode,
        stop_at_stations: bool,
    ) -> Result<Piece, RockfallError> {
        let segment = episode.segment;
        let setup = self.segments[segment];
        let model_force = setup.contact.model_force(&setup.frame, force);
        let rest = RestTest::of(&episode.model, model_force, self.settings.rest_speed);
        let piece = ContactPiece {
            model: &episode.model,
            watch: &episode.watch,
            rest: Some(&rest),
            stations: &self.motion.stations,
            force: model_force,
            duration: remaining,
            sample: setup.sample,
            max_samples: self.settings.max_samples_per_step,
            stop_at_stations,
        };
        let mut hits = std::mem::take(&mut self.hits);
        let searched = piece.search(&mut hits);
        let end = match searched {
            Ok(end) => end,
            Err(error) => {
                self.hits = hits;
                return Err(self.scan_error(time, segment, error));
            }
        };
        for hit in &hits {
            self.contact_station(time, &episode, hit.index, hit.elapsed, &hit.model);
        }
        self.hits = hits;
        episode.model = end.model;
        self.motion.kinematics.mode = Mode::Contact(episode);
        let velocity = setup.frame.vector_to_global(end.model.state().velocity);
        self.move_to(episode.watch.global(&end.model), velocity, force);
        self.contact_piece_end(time, remaining, &episode, &end)
    }

    /// What follows a contact piece's end.
    fn contact_piece_end(
        &mut self,
        time: f64,
        remaining: f64,
        episode: &Episode,
        end: &PieceEnd,
    ) -> Result<Piece, RockfallError> {
        let t = time + end.elapsed;
        match end.cause {
            None if end.at_station => {}
            None => {
                return Ok(Piece {
                    elapsed: remaining,
                    complete: true,
                });
            }
            Some(Watched::Flies) => self.separate(t, episode),
            Some(Watched::Rests) => self.come_to_rest(t, episode.segment, RestCause::Sticking),
            Some(Watched::End) => self.at_vertex(t, episode, true)?,
            Some(Watched::Start) => self.at_vertex(t, episode, false)?,
        }
        Ok(Piece::cut(end.elapsed))
    }

    fn scan_error(&self, time: f64, segment: usize, error: ScanError) -> RockfallError {
        match error {
            ScanError::Step { elapsed, error } => RockfallError::Contact {
                time: time + elapsed,
                segment,
                error,
            },
            ScanError::TooManySamples { samples } => RockfallError::TooManySamples {
                time,
                segment,
                samples,
                limit: self.settings.max_samples_per_step,
            },
        }
    }

    /// Records station `index` crossed in contact at `model`, `elapsed` into the piece
    /// starting at `time`.
    fn contact_station(
        &mut self,
        time: f64,
        episode: &Episode,
        index: usize,
        elapsed: f64,
        model: &crate::model::ContactModel,
    ) {
        let position = episode.watch.global(model);
        let frame = &self.segments[episode.segment].frame;
        let record = &mut self.motion.stations[index];
        let ground = self.terrain.profile().ground_height(record.x);
        let passage = StationPassage {
            time: time + elapsed,
            position,
            velocity: frame.vector_to_global(model.state().velocity),
            height_above_ground: ground.map_or(f64::NAN, |g| position[1] - g),
            in_contact: true,
        };
        record.passage = Some(passage);
        self.events.push(RockfallEvent::Station { index, passage });
    }

    /// Ends the contact of `episode` by the model's energy bookkeeping: its dissipated
    /// energy and the spring energy it still holds go to the dissipated energy.
    fn close_contact(&mut self, episode: &Episode) -> f64 {
        let released = spring_energy(&episode.model);
        self.motion.kinematics.dissipated += episode.model.energy_dissipated() + released;
        released
    }

    /// The contact ended by its law: the rock flies.
    fn separate(&mut self, time: f64, episode: &Episode) {
        self.close_contact(episode);
        let k = &mut self.motion.kinematics;
        k.mode = Mode::Flight;
        k.corner = None;
        self.events.push(RockfallEvent::Separation {
            time,
            segment: episode.segment,
            position: k.position,
            velocity: k.velocity,
            record: episode.model.state().last_impact,
        });
    }

    /// The rock comes to rest where it is: held there from now on, its kinetic energy
    /// and the contact's spring energy counted as dissipated.
    fn come_to_rest(&mut self, time: f64, segment: usize, cause: RestCause) {
        if let Mode::Contact(episode) = self.motion.kinematics.mode {
            self.close_contact(&episode);
        }
        let kinetic = self.kinetic_energy();
        let k = &mut self.motion.kinematics;
        k.dissipated += kinetic;
        k.velocity = [0.0, 0.0];
        k.mode = Mode::Rest;
        k.rest = Some(cause);
        k.run_out = Some(k.position[0]);
        self.events.push(RockfallEvent::Stopped {
            time,
            segment,
            position: k.position,
            cause,
        });
    }

    /// Past the profile (in contact: `segment`): the rock flies on with no ground.
    fn leave_profile(&mut self, time: f64, segment: Option<usize>) {
        if let Mode::Contact(episode) = self.motion.kinematics.mode {
            self.close_contact(&episode);
        }
        let k = &mut self.motion.kinematics;
        k.mode = Mode::LeftProfile;
        k.run_out = Some(k.position[0]);
        self.events.push(RockfallEvent::LeftProfile {
            time,
            segment,
            position: k.position,
            velocity: k.velocity,
        });
    }

    /// Whether a handover across the concave `vertex` from segment `from` at `time`
    /// lodges the rock in the corner: slower than the rest speed, or the
    /// `corner_handovers`-th in a row across it within one shortest natural period.
    fn lodges(&mut self, time: f64, from: usize, vertex: usize) -> bool {
        let setup = &self.segments[from];
        let period = setup.sample * self.settings.samples_per_period;
        let k = &mut self.motion.kinematics;
        let row = match k.corner {
            Some((v, n, first)) if v == vertex && time - first <= period => (v, n + 1, first),
            _ => (vertex, 1, time),
        };
        k.corner = Some(row);
        self.speed() < self.settings.rest_speed || row.1 >= self.settings.corner_handovers
    }

    /// The contact of `episode` reached its segment's end (`at_end`) or start.
    fn at_vertex(
        &mut self,
        time: f64,
        episode: &Episode,
        at_end: bool,
    ) -> Result<(), RockfallError> {
        let from = episode.segment;
        let setup = &self.segments[from];
        let (kind, vertex) = if at_end {
            (setup.end, from + 1)
        } else {
            (setup.start, from)
        };
        if kind == VertexKind::ProfileEnd {
            self.leave_profile(time, Some(from));
            return Ok(());
        }
        let concave = kind == VertexKind::Concave;
        let (to, crossing) = match (at_end, concave) {
            (true, true) => (from + 1, VertexCrossing::IntoNext),
            (true, false) => (from + 1, VertexCrossing::PastEnd),
            (false, true) => (from - 1, VertexCrossing::IntoPrevious),
            (false, false) => (from - 1, VertexCrossing::PastStart),
        };
        if concave && self.lodges(time, from, vertex) {
            self.come_to_rest(time, from, RestCause::LodgedInCorner);
            return Ok(());
        }
        let released = self.close_contact(episode);
        let k = self.motion.kinematics;
        let frame = self.segments[to].frame;
        let local = frame.to_local(k.position);
        let (in_contact, stored) = if local[1] > 0.0 {
            self.motion.kinematics.mode = Mode::Flight;
            (false, 0.0)
        } else {
            let velocity = frame.vector_to_local(k.velocity);
            (true, self.start_contact(time, to, local, velocity)?)
        };
        self.events.push(RockfallEvent::Handover {
            time,
            from,
            to,
            vertex,
            kind,
            crossing,
            position: k.position,
            velocity: k.velocity,
            in_contact,
            released_energy: released,
            stored_energy: stored,
        });
        Ok(())
    }
}
