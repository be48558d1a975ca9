//! `target_model = with_cap`: the `zeta_t` whose impact, as an integrator simulates it
//! (friction cap, gravity and the external force included), takes off with the target
//! `R_et`. The simulation is passed in, so this search knows no integrator and no model.

use super::damping::{self, PerImpactChoice, ReachableRange};
use super::formulas::{self, NormalContact};
use super::state::TargetStatus;

/// A simulated `R_et` within this of the target reaches it (`target_model = with_cap`):
/// the root is refined to about 1e-15; a jump of the simulated `R_et` (a change of the
/// event sequence) is not taken for a root.
pub const CAP_TOLERANCE: f64 = 1e-9;

/// Golden-section steps polishing the nearest reachable `R_et` under `with_cap`
/// (0.618^30 = 5e-7 of two sampling cells in `theta`).
const CAP_GOLDEN_STEPS: usize = 30;

/// At most this many local extremes of the samples besides the extreme one are polished.
const CAP_LOCAL_EXTREMES: usize = 4;

/// The extreme sample's index when the extreme is the floor itself, between two samples.
const AT_FLOOR: usize = usize::MAX;

/// The impact whose `zeta_t` is sought.
pub struct CappedImpact<'a> {
    pub normal: NormalContact,
    pub stiffness_ratio: f64,
    /// The `zeta_t` parameter: the root nearest it is taken.
    pub preferred: f64,
    /// `target_unreachable = refuse`.
    pub refuse: bool,
    /// The simulated take-off `R_et` for a `zeta_t`; `None` when the contact does not end.
    pub simulated: &'a dyn Fn(f64) -> Option<f64>,
}

/// The `zeta_t` in [0, 0.99] whose simulated impact takes off with `R_et = target`
/// (within `CAP_TOLERANCE`), the root nearest the `zeta_t` parameter; else, under
/// `nearest`, the `zeta_t` in [0.01, 0.99] whose `R_et` is nearest; else `Err((min,
/// max))`, the extremes found. First the sticking choice `stick` is tried (one simulation:
/// exact where the impact sticks), then `theta` (`zeta_t = sin(theta)`) is sampled at
/// about a third of a radian of eq. (19)'s phase, a sign change refined by regula falsi
/// and an extremum by golden section.
pub fn capped_choice(
    impact: &CappedImpact,
    target: f64,
    stick: PerImpactChoice,
) -> Result<PerImpactChoice, (f64, f64)> {
    let Some(first) = (impact.simulated)(stick.zeta) else {
        return Ok(chosen(
            target,
            stick.zeta,
            stick.achieved,
            TargetStatus::NoTakeoff,
        ));
    };
    if (first - target).abs() <= CAP_TOLERANCE {
        return Ok(chosen(target, stick.zeta, first, TargetStatus::Reached));
    }
    let search = Search::new(impact, target);
    let samples = match search.sample(first - target) {
        Ok(samples) => samples,
        Err(reached) => return Ok(reached),
    };
    if let Some(bracket) = samples.bracket {
        if let Some(reached) = search.regula_falsi(bracket) {
            return Ok(reached);
        }
    }
    let (low, high) = search.with_floor(samples.low, samples.high);
    if !low.0.is_finite() {
        // No impact with the cap ends within the horizon: the sticking choice stays.
        return Ok(chosen(
            target,
            stick.zeta,
            stick.achieved,
            TargetStatus::NoTakeoff,
        ));
    }
    if impact.refuse {
        return Err((samples.span.0 + target, samples.span.1 + target));
    }
    Ok(search.nearest(&samples, low, high))
}

fn chosen(target: f64, zeta: f64, achieved: f64, status: TargetStatus) -> PerImpactChoice {
    PerImpactChoice {
        target,
        zeta,
        achieved,
        fallback: None,
        status,
    }
}

/// The sampling of `theta` over [0, asin(0.99)] and what it found.
struct Samples {
    /// The residual at each sample (`None`: no take-off).
    at: [Option<f64>; 97],
    /// The sign change nearest the preferred `zeta_t`: (theta, theta, residual, residual).
    bracket: Option<(f64, f64, f64, f64)>,
    /// The lowest and highest residual within [floor, ceiling], with their sample.
    low: (f64, usize),
    high: (f64, usize),
    /// Every sample's extremes, the first simulation's included (the refusal's range).
    span: (f64, f64),
}

struct Search<'a> {
    impact: &'a CappedImpact<'a>,
    target: f64,
    /// Samples `0..=n`, `last` the largest `theta`.
    n: usize,
    last: f64,
    floor: f64,
    ceiling: f64,
}

impl Search<'_> {
    fn new<'a>(impact: &'a CappedImpact<'a>, target: f64) -> Search<'a> {
        // zeta_t up to 0.99: nearer critical damping the closed-form phases lose their
        // frequency and one simulated impact costs milliseconds.
        let last = damping::NEAREST_ZETA_CEILING.asin();
        let a = std::f64::consts::PI
            * formulas::frequency_ratio_for(impact.stiffness_ratio, impact.normal, 0.0);
        let n = (((1.0 + a) * 3.0 * last).ceil() as usize).clamp(12, 96);
        Search {
            impact,
            target,
            n,
            last,
            floor: damping::NEAREST_ZETA_FLOOR.asin(),
            ceiling: damping::NEAREST_ZETA_CEILING.asin(),
        }
    }

    /// The simulated `R_et` minus the target at `zeta_t = sin(theta)`.
    fn residual(&self, theta: f64) -> Option<f64> {
        (self.impact.simulated)(theta.sin()).map(|r| r - self.target)
    }

    fn theta(&self, i: usize) -> f64 {
        self.last * i as f64 / self.n as f64
    }

    /// Every sample, or `Err` with the choice when one is a root.
    fn sample(&self, first: f64) -> Result<Samples, PerImpactChoice> {
        let preferred = self.impact.preferred;
        let mut s = Samples {
            at: [None; 97],
            bracket: None,
            low: (f64::INFINITY, 0usize),
            high: (f64::NEG_INFINITY, 0usize),
            span: (first, first),
        };
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..=self.n {
            let t = self.theta(i);
            let Some(r) = self.residual(t) else {
                prev = None;
                continue;
            };
            s.at[i] = Some(r);
            (s.span.0, s.span.1) = (s.span.0.min(r), s.span.1.max(r));
            if r == 0.0 {
                return Err(chosen(
                    self.target,
                    t.sin(),
                    self.target,
                    TargetStatus::Reached,
                ));
            }
            if let Some((pt, pr)) = prev {
                if (pr > 0.0) != (r > 0.0) {
                    let distance = |a: f64, b: f64| (0.5 * (a.sin() + b.sin()) - preferred).abs();
                    if s.bracket
                        .is_none_or(|(a, b, _, _)| distance(pt, t) < distance(a, b))
                    {
                        s.bracket = Some((pt, t, pr, r));
                    }
                }
            }
            if t >= self.floor && (t <= self.ceiling || i == self.n) {
                if r < s.low.0 {
                    s.low = (r, i);
                }
                if r > s.high.0 {
                    s.high = (r, i);
                }
            }
            prev = Some((t, r));
        }
        Ok(s)
    }

    /// Illinois regula falsi on the simulated residual over a sign change: the choice if
    /// it reaches the target.
    fn regula_falsi(
        &self,
        (mut lo, mut hi, mut flo, mut fhi): (f64, f64, f64, f64),
    ) -> Option<PerImpactChoice> {
        let mut side = 0;
        for _ in 0..60 {
            let m = (lo * fhi - hi * flo) / (fhi - flo);
            let m = if m > lo && m < hi { m } else { 0.5 * (lo + hi) };
            if m <= lo || m >= hi {
                break;
            }
            let Some(fm) = self.residual(m) else { break };
            if fm.abs() <= 1e-15 {
                (lo, flo, hi, fhi) = (m, fm, m, fm);
                break;
            }
            if (fm > 0.0) == (flo > 0.0) {
                (lo, flo) = (m, fm);
                if side == -1 {
                    fhi *= 0.5;
                }
                side = -1;
            } else {
                (hi, fhi) = (m, fm);
                if side == 1 {
                    flo *= 0.5;
                }
                side = 1;
            }
        }
        let (t, r) = if flo.abs() <= fhi.abs() {
            (lo, flo)
        } else {
            (hi, fhi)
        };
        let r = self.residual(t).unwrap_or(r);
        (r.abs() <= CAP_TOLERANCE)
            .then(|| chosen(self.target, t.sin(), r + self.target, TargetStatus::Reached))
    }

    /// The extremes with the floor itself: nearest's range starts there, between two
    /// samples.
    fn with_floor(
        &self,
        mut low: (f64, usize),
        mut high: (f64, usize),
    ) -> ((f64, usize), (f64, usize)) {
        if let Some(r) = self.residual(self.floor) {
            if r < low.0 {
                low = (r, AT_FLOOR);
            }
            if r > high.0 {
                high = (r, AT_FLOOR);
            }
        }
        (low, high)
    }

    /// The nearest: the extreme sample on the target's side, polished by golden section
    /// over its two cells (within [floor, ceiling]). Where the extreme is a plateau (an
    /// impact that slides throughout, whatever zeta_t: the take-off R_et jumps to it where
    /// sticking ends), both its ends are polished: the extreme may be the limit at the
    /// jump, on the cell beside the plateau.
    fn nearest(&self, s: &Samples, low: (f64, usize), high: (f64, usize)) -> PerImpactChoice {
        let (min, max) = (low.0 + self.target, high.0 + self.target);
        let (sign, i, status) = if low.0 > 0.0 {
            (1.0, low.1, TargetStatus::NearestBelow)
        } else {
            (-1.0, high.1, TargetStatus::NearestAbove)
        };
        let polish = Polish {
            search: self,
            sign,
            level: 0.0,
        };
        let above_floor = (0..=self.n)
            .find(|&j| self.theta(j) > self.floor)
            .unwrap_or(self.n);
        let (i, at_floor) = if i == AT_FLOOR {
            (above_floor, true)
        } else {
            (i, false)
        };
        let level = if at_floor {
            if sign > 0.0 { low.0 } else { high.0 }
        } else {
            s.at[i].unwrap_or(0.0)
        };
        let polish = Polish { level, ..polish };
        let sampled = if at_floor {
            self.floor
        } else {
            self.theta(i).clamp(self.floor, self.ceiling)
        };
        let mut best = (sampled, polish.objective(sampled));
        let candidates = if at_floor {
            [
                Some(polish.golden(self.floor, self.theta(above_floor))),
                None,
            ]
        } else {
            polish.extreme(s, i)
        };
        for candidate in candidates.into_iter().flatten() {
            if candidate.1 < best.1 {
                best = candidate;
            }
        }
        polish.local_extremes(s, i, &mut best);
        PerImpactChoice {
            target: self.target,
            zeta: best.0.sin(),
            achieved: sign * best.1 + self.target,
            fallback: Some(ReachableRange {
                min,
                zeta_at_min: f64::NAN,
                max,
                zeta_at_max: f64::NAN,
            }),
            status,
        }
    }

    /// The cells either side of sample `i`, within [floor, ceiling].
    fn cells(&self, i: usize) -> (f64, f64) {
        (
            self.theta(i.saturating_sub(1)).max(self.floor),
            self.theta((i + 1).min(self.n)).min(self.ceiling),
        )
    }
}

/// The polishing of the nearest on the target's side (`sign`: the residual times it is
/// minimised), about the extreme's `level`.
#[derive(Clone, Copy)]
struct Polish<'a> {
    search: &'a Search<'a>,
    sign: f64,
    level: f64,
}

impl Polish<'_> {
    fn objective(&self, t: f64) -> f64 {
        self.search
            .residual(t)
            .map_or(f64::INFINITY, |r| self.sign * r)
    }

    fn golden(&self, mut a: f64, mut b: f64) -> (f64, f64) {
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (self.objective(c), self.objective(d));
        for _ in 0..CAP_GOLDEN_STEPS {
            if fc < fd {
                (b, d, fd) = (d, c, fc);
                c = b - g * (b - a);
                fc = self.objective(c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + g * (b - a);
                fd = self.objective(d);
            }
        }
        if fc < fd { (c, fc) } else { (d, fd) }
    }

    /// The plateau's edge between a sample off it and one on it (bisected to 2^-30 of
    /// the cell); then the golden section between the off sample and the edge, where the
    /// other branch rises to its extreme and falls steeply onto the plateau.
    fn edge(&self, mut off: f64, mut on: f64) -> (f64, f64) {
        let outer = off;
        for _ in 0..30 {
            let m = 0.5 * (off + on);
            if self
                .search
                .residual(m)
                .is_some_and(|r| (r - self.level).abs() <= 1e-9)
            {
                on = m;
            } else {
                off = m;
            }
        }
        let (a, b) = if outer < on { (outer, on) } else { (on, outer) };
        self.golden(a, b)
    }

    /// The candidates about the extreme sample `i`: its cells, or a plateau's two edges.
    fn extreme(&self, s: &Samples, i: usize) -> [Option<(f64, f64)>; 2] {
        let search = self.search;
        let (n, floor, ceiling) = (search.n, search.floor, search.ceiling);
        let flat = |j: usize| s.at[j].is_some_and(|r| (r - self.level).abs() <= 1e-9);
        let (mut first, mut last_flat) = (i, i);
        while first > 0 && flat(first - 1) {
            first -= 1;
        }
        while last_flat < n && flat(last_flat + 1) {
            last_flat += 1;
        }
        let mut candidates = [None; 2];
        if first == last_flat {
            let (a, b) = search.cells(i);
            candidates[0] = Some(self.golden(a, b));
        } else {
            if first > 0 && search.theta(first - 1) >= floor {
                candidates[0] = Some(self.edge(search.theta(first - 1), search.theta(first)));
            }
            if last_flat < n && search.theta(last_flat + 1) <= ceiling {
                candidates[1] =
                    Some(self.edge(search.theta(last_flat + 1), search.theta(last_flat)));
            }
        }
        candidates
    }

    /// Every other local extreme of the samples on the target's side (a kink where
    /// sticking starts or ends can rise above the extreme sample between two samples),
    /// the first few, polished into `best`.
    fn local_extremes(&self, s: &Samples, i: usize, best: &mut (f64, f64)) {
        let mut polished = 0;
        for j in 1..self.search.n {
            let (Some(l), Some(m), Some(r)) = (s.at[j - 1], s.at[j], s.at[j + 1]) else {
                continue;
            };
            let sign = self.sign;
            let (l, m, r) = (sign * l, sign * m, sign * r);
            if j == i || !(m <= l && m <= r && (m < l || m < r)) || polished == CAP_LOCAL_EXTREMES {
                continue;
            }
            polished += 1;
            let (a, b) = self.search.cells(j);
            let candidate = self.golden(a, b);
            if candidate.1 < best.1 {
                *best = candidate;
            }
        }
    }
}
