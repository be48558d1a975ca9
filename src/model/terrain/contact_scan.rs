//! The event search of one contact piece: the first instant within a step at which one
//! of a contact's event functions (`contact_watch`) turns true, found by root finding on
//! the exact model, never by interpolating between steps.
//!
//! The piece (the rest of the step) is cut into `n` sample intervals no longer than the
//! sample length (a fraction of the contact's shortest natural period), each advanced
//! from the previous sample; at each sample the event functions are evaluated. In the
//! first interval where some turn true, each of those is bisected on the sign of its
//! predicate, every trial advanced from the interval's start, down to `2^-52` of the
//! interval (rounding of the time, about 1e-19 s at a 1 ms interval). The earliest of the
//! motion's events (`Watched`) ends the piece in the state of its trial; station
//! crossings (which change nothing) before it are recorded on the way. Without an event
//! the piece ends in the state of one advance of the whole piece from its start, so that
//! a step without events is the plane model's own step, bit for bit.
//!
//! The model is stepped without early stops (`StopAt::NEVER`): its separation is seen as
//! the `Flies` event (in flight above its line), so that its own touch-downs never cut a
//! step (which would change the central difference's step grid).
//!
//! Residual limits: an event function that turns true and back within one sample
//! interval (a contact point that passes a vertex and comes back within an eighth of a
//! period) is not seen; a separation and a new touch-down on the same segment within
//! one sample interval (a hop shorter than the interval) stay in the model, whose own
//! flight over its line is the same parabola.

use super::contact_watch::{RestTest, Watch, Watched};
use super::rockfall_event::StationRecord;
use crate::model::{ContactModel, StepError, StopAt};

/// One contact piece to search.
#[derive(Clone, Copy, Debug)]
pub struct ContactPiece<'a> {
    /// The model at the piece's start (unchanged by the search).
    pub model: &'a ContactModel,
    pub watch: &'a Watch,
    /// The rest test, when coming to rest is watched.
    pub rest: Option<&'a RestTest>,
    pub stations: &'a [StationRecord],
    /// The force the model is given, in the segment frame (N).
    pub force: [f64; 2],
    /// The piece's longest duration (s): the rest of the step.
    pub duration: f64,
    /// The longest sample interval (s).
    pub sample: f64,
    pub max_samples: u64,
    /// Whether a station crossing ends the piece (an early return asked for at
    /// stations); else stations are recorded on the way.
    pub stop_at_stations: bool,
}

/// How a piece ended.
#[derive(Clone, Copy, Debug)]
pub struct PieceEnd {
    /// From the piece's start (s).
    pub elapsed: f64,
    /// The model at the piece's end.
    pub model: ContactModel,
    /// The motion event that ended it, if one did.
    pub cause: Option<Watched>,
    /// Whether a station crossing ended it (`stop_at_stations`).
    pub at_station: bool,
}

/// A station crossed within the piece, before its end.
#[derive(Clone, Copy, Debug)]
pub struct StationHit {
    pub index: usize,
    /// From the piece's start (s).
    pub elapsed: f64,
    pub model: ContactModel,
}

/// Why the search failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScanError {
    /// A model step failed, `elapsed` into the piece.
    Step { elapsed: f64, error: StepError },
    /// The piece would take more sample intervals than allowed.
    TooManySamples { samples: f64 },
}

/// The model advanced by `duration` from `from` (a copy).
fn trial(from: &ContactModel, duration: f64, force: [f64; 2]) -> Result<ContactModel, StepError> {
    let mut model = *from;
    if duration > 0.0 {
        model.advance_until(duration, force, StopAt::NEVER, &mut |_| {})?;
    }
    Ok(model)
}

/// The model `duration` after `from` in two halves, each refused half halved again,
/// while `trials` (advances left) lasts.
fn in_legs(
    from: &ContactModel,
    duration: f64,
    force: [f64; 2],
    trials: &mut u32,
) -> Result<ContactModel, StepError> {
    let half = 0.5 * duration;
    let leg = |from: &ContactModel, d: f64, trials: &mut u32| {
        *trials = trials.saturating_sub(1);
        trial(from, d, force).or_else(|e| {
            if *trials == 0 || !(d > 0.0) {
                Err(e)
            } else {
                in_legs(from, d, force, trials)
            }
        })
    };
    let middle = leg(from, half, trials)?;
    leg(&middle, duration - half, trials)
}

/// Where a bisection probes its bracket: the middle, else points near it.
const PROBE_POINTS: [f64; 5] = [0.5, 0.375, 0.625, 0.25, 0.75];
/// Where a sample interval ends: its end, else points before it.
const SAMPLE_POINTS: [f64; 4] = [1.0, 0.875, 0.75, 0.5];
/// The most advances of the model the legs of one refused advance may take (a refused
/// leg is halved again; a leg that goes through is not split further): 64, so that a
/// contact the model cannot resolve at all costs a bounded effort.
const SPLIT_TRIALS: u32 = 64;

/// The motion's events in their order of priority at equal times.
const MOTION_EVENTS: [Watched; 4] = [Watched::End, Watched::Start, Watched::Flies, Watched::Rests];

impl ContactPiece<'_> {
    /// The model `duration` after `base` (which is `at` into the piece). Where the plane
    /// model refuses that advance (it can fail to resolve a grazing slip-to-stick change
    /// in a step ending at one instant and not in one ending at a neighbouring instant or
    /// starting after the change), the same instant is reached along another path: from
    /// the piece's start, then in legs from `base`, each refused leg halved again (at most
    /// `SPLIT_TRIALS` advances in all); the first refusal is returned if every path
    /// fails.
    fn probe(
        &self,
        base: &ContactModel,
        at: f64,
        duration: f64,
    ) -> Result<ContactModel, StepError> {
        let first = match trial(base, duration, self.force) {
            Ok(model) => return Ok(model),
            Err(e) => e,
        };
        if at > 0.0 {
            if let Ok(model) = trial(self.model, at + duration, self.force) {
                return Ok(model);
            }
        }
        let mut trials = SPLIT_TRIALS;
        in_legs(base, duration, self.force, &mut trials).map_err(|_| first)
    }

    /// A probe at a point of `(lo, hi)` after `base`: at `lo + f (hi - lo)` for the first
    /// `f` of `fractions` at which the plane model takes it; the point and the model.
    fn probe_within(
        &self,
        base: &ContactModel,
        at: f64,
        (lo, hi): (f64, f64),
        fractions: &[f64],
    ) -> Result<(f64, ContactModel), StepError> {
        let mut first = None;
        for f in fractions {
            let point = lo + f * (hi - lo);
            match self.probe(base, at, point) {
                Ok(model) => return Ok((point, model)),
                Err(e) => first = first.or(Some(e)),
            }
        }
        Err(first.unwrap_or(StepError::BadStep(hi)))
    }

    fn holds(&self, which: Watched, model: &ContactModel) -> bool {
        self.watch.holds(which, model, self.rest)
    }

    /// Whether station `index` (not crossed before the piece nor in `hits`) is past.
    fn station_past(&self, index: usize, model: &ContactModel, hits: &[StationHit]) -> bool {
        !hits.iter().any(|h| h.index == index)
            && self.watch.past_station(&self.stations[index], model)
    }

    /// The first instant after `base` (`at` into the piece) within `span` (where
    /// `at_span` is the model) at which `holds` is true (it is false at `base`, true at
    /// `at_span`), and the model there: bisection on trials from `base`.
    fn bisect(
        &self,
        base: &ContactModel,
        at: f64,
        span: f64,
        at_span: &ContactModel,
        holds: &dyn Fn(&ContactModel) -> bool,
    ) -> Result<(f64, ContactModel), StepError> {
        let (mut lo, mut hi, mut model) = (0.0, span, *at_span);
        let resolution = f64::EPSILON * span;
        loop {
            let mid = lo + 0.5 * (hi - lo);
            if !(mid > lo && mid < hi) || hi - lo <= resolution {
                return Ok((hi, model));
            }
            // Any point inside keeps the bracket: where the model refuses the middle, a
            // neighbour.
            let (mid, m) = self.probe_within(base, at, (lo, hi), &PROBE_POINTS)?;
            if holds(&m) {
                (hi, model) = (mid, m);
            } else {
                lo = mid;
            }
        }
    }

    /// The events that hold at `model` before anything moves: a contact can start past a
    /// boundary only where the previous piece ended on it to rounding.
    fn at_start(&self, hits: &mut Vec<StationHit>) -> Option<Watched> {
        let model = self.model;
        for index in 0..self.stations.len() {
            if self.station_past(index, model, hits) {
                hits.push(StationHit {
                    index,
                    elapsed: 0.0,
                    model: *model,
                });
            }
        }
        MOTION_EVENTS.into_iter().find(|&w| self.holds(w, model))
    }

    /// The search (module doc). `hits` is cleared, then holds the stations crossed before
    /// the piece's end, in time order.
    pub fn search(&self, hits: &mut Vec<StationHit>) -> Result<PieceEnd, ScanError> {
        hits.clear();
        let cause = self.at_start(hits);
        if cause.is_some() || (self.stop_at_stations && !hits.is_empty()) {
            return Ok(PieceEnd {
                elapsed: 0.0,
                model: *self.model,
                cause,
                at_station: cause.is_none(),
            });
        }
        let samples = (self.duration / self.sample).ceil().max(1.0);
        if samples > self.max_samples as f64 {
            return Err(ScanError::TooManySamples { samples });
        }
        let step_error = |elapsed| move |error| ScanError::Step { elapsed, error };
        let (mut base, mut at) = (*self.model, 0.0);
        let mut k = 1.0;
        loop {
            let last = k >= samples;
            let (sample, tau) = if last {
                // The whole piece in one advance from its start (else from the last
                // sample).
                let whole = trial(self.model, self.duration, self.force)
                    .or_else(|_| self.probe(&base, at, self.duration - at))
                    .map_err(step_error(at))?;
                (whole, self.duration)
            } else {
                let tau = self.duration * (k / samples);
                let (d, m) = self
                    .probe_within(&base, at, (0.0, tau - at), &SAMPLE_POINTS)
                    .map_err(step_error(at))?;
                (m, at + d)
            };
            if let Some(found) = self.in_interval(&base, at, tau, &sample, hits)? {
                return Ok(found);
            }
            if last {
                return Ok(PieceEnd {
                    elapsed: self.duration,
                    model: sample,
                    cause: None,
                    at_station: false,
                });
            }
            (base, at) = (sample, tau);
            k += 1.0;
        }
    }

    /// The events within the sample interval from `base` (at `at`) to `sample` (at
    /// `tau`): stations crossed before the first motion event go to `hits`; the motion
    /// event, if any, ends the piece.
    fn in_interval(
        &self,
        base: &ContactModel,
        at: f64,
        tau: f64,
        sample: &ContactModel,
        hits: &mut Vec<StationHit>,
    ) -> Result<Option<PieceEnd>, ScanError> {
        let span = tau - at;
        let error = |error| ScanError::Step { elapsed: at, error };
        let mut first: Option<(f64, Watched, ContactModel)> = None;
        for which in MOTION_EVENTS {
            if !self.holds(which, sample) {
                continue;
            }
            let found = self
                .bisect(base, at, span, sample, &|m| self.holds(which, m))
                .map_err(error)?;
            if first.is_none_or(|(t, _, _)| found.0 < t) {
                first = Some((found.0, which, found.1));
            }
        }
        let limit = first.map_or(f64::INFINITY, |(t, _, _)| t);
        let before = hits.len();
        for index in 0..self.stations.len() {
            if !self.station_past(index, sample, hits) {
                continue;
            }
            let (t, model) = self
                .bisect(base, at, span, sample, &|m| {
                    self.station_past(index, m, hits)
                })
                .map_err(error)?;
            if t <= limit {
                hits.push(StationHit {
                    index,
                    elapsed: at + t,
                    model,
                });
            }
        }
        hits[before..].sort_by(|a, b| a.elapsed.total_cmp(&b.elapsed));
        if self.stop_at_stations && hits.len() > before {
            // The first station crossing ends the piece, unless a motion event comes at
            // the same instant or before (then the stations up to it are recorded).
            let earliest = hits[before].elapsed;
            if first.is_none_or(|(t, _, _)| at + t > earliest) {
                hits.retain(|h| h.elapsed <= earliest);
                return Ok(Some(PieceEnd {
                    elapsed: earliest,
                    model: hits[before].model,
                    cause: None,
                    at_station: true,
                }));
            }
        }
        Ok(first.map(|(t, cause, model)| PieceEnd {
            elapsed: at + t,
            model,
            cause: Some(cause),
            at_station: false,
        }))
    }
}
