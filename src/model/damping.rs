//! Choosing the tangential damping ratio `zeta_t` (the paper's design rule, MODEL.md §8):
//! roots of eq. (19) for a target `R_et`, the reachable `R_et` range, and the map of
//! where the sticking take-off is not a backward rebound.

use super::formulas::{
    NormalContact, damping_ratio_from_restitution, frequency_ratio_for, sticking_tangential_ratio,
    sticking_tangential_ratio_for,
};
use super::params::TargetUnreachable;
use super::state::TargetStatus;
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;

/// The range of sticking `R_et` that `zeta_t` in [0, 1) reaches at one `k_t/k_n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachableRange {
    pub min: f64,
    pub zeta_at_min: f64,
    pub max: f64,
    pub zeta_at_max: f64,
}

/// No `zeta_t` in [0, 1) gives the target at this `k_t/k_n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnreachableTarget {
    pub target: f64,
    pub stiffness_ratio: f64,
    pub range: ReachableRange,
    /// The `k_t/k_n` nearest (in ratio) to the requested one at which the target is
    /// reachable, searched over 1e-4..1e4; `None` when not searched or not found.
    pub suggested_stiffness_ratio: Option<f64>,
    /// Whether `suggested_stiffness_ratio` was searched (rule 4's per-impact refusals
    /// are not: their target changes with every impact).
    pub suggestion_searched: bool,
}

impl fmt::Display for UnreachableTarget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "no zeta_t in [0, 1) gives R_et = {} at k_t/k_n = {}: the sticking R_et reachable there is [{:.6}, {:.6}]",
            self.target, self.stiffness_ratio, self.range.min, self.range.max
        )?;
        match self.suggested_stiffness_ratio {
            Some(r) => write!(f, "; the target is reachable at k_t/k_n = {r:.6}"),
            None if self.suggestion_searched => {
                write!(f, "; no k_t/k_n in [1e-4, 1e4] reaches it")
            }
            None => Ok(()),
        }
    }
}

impl std::error::Error for UnreachableTarget {}

/// The largest `zeta_t` evaluated; eq. (19) has a finite limit at 1, which is excluded.
const LAST_ANGLE: f64 = FRAC_PI_2 - 1e-6;

/// The residual `R_et(zeta_t) - target`, parametrised by `zeta_t = sin(theta)` so that a
/// uniform grid in `theta` is uniform enough in `w` (dw/dtheta is bounded by `w(0)`).
struct Residual {
    normal: NormalContact,
    stiffness_ratio: f64,
    target: f64,
}

impl Residual {
    fn at(&self, theta: f64) -> f64 {
        sticking_tangential_ratio_for(self.stiffness_ratio, self.normal, theta.sin()) - self.target
    }

    /// Grid size: at least 2000 points and 50 per unit of `w`, so no oscillation of the
    /// bracket (period 2 in `w`) falls between two points.
    fn grid_size(&self) -> usize {
        let w_max = frequency_ratio_for(self.stiffness_ratio, self.normal, 0.0);
        ((LAST_ANGLE * w_max * 50.0).ceil() as usize).clamp(2000, 400_000)
    }

    fn grid(&self, i: usize, n: usize) -> f64 {
        LAST_ANGLE * i as f64 / n as f64
    }

    /// Bisection to machine precision on a bracket with a sign change.
    fn bisect(&self, mut a: f64, mut b: f64) -> f64 {
        let fa = self.at(a);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if (self.at(m) > 0.0) == (fa > 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        let (ra, rb) = (self.at(a).abs(), self.at(b).abs());
        if ra <= rb { a } else { b }
    }

    /// Golden-section search for the extremum of `sign * r` in `[a, b]`.
    fn golden(&self, mut a: f64, mut b: f64, sign: f64) -> f64 {
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let mut c = b - g * (b - a);
        let mut d = a + g * (b - a);
        let (mut fc, mut fd) = (sign * self.at(c), sign * self.at(d));
        for _ in 0..120 {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - g * (b - a);
                fc = sign * self.at(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + g * (b - a);
                fd = sign * self.at(d);
            }
        }
        0.5 * (a + b)
    }
}

/// Calls `visit(zeta_t)` for every root of `R_et(zeta_t) = target` in [0, 1), ascending,
/// by a scan (the exhaustive reference for `for_each_root_fast`, which the model uses):
/// sign changes on a fine grid refined by bisection, plus touching (double) roots found
/// by a golden-section search of the residual's local extrema.
pub fn for_each_root(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    target: f64,
    mut visit: impl FnMut(f64),
) {
    let r = Residual {
        normal: normal.into(),
        stiffness_ratio,
        target,
    };
    let n = r.grid_size();
    let mut prev_t = 0.0;
    let mut prev = r.at(0.0);
    let mut before_prev = f64::NAN;
    if prev == 0.0 {
        visit(0.0);
    }
    for i in 1..=n {
        let t = r.grid(i, n);
        let cur = r.at(t);
        if cur == 0.0 {
            visit(t.sin());
        } else if prev != 0.0 && (cur > 0.0) != (prev > 0.0) {
            visit(r.bisect(prev_t, t).sin());
        } else if prev != 0.0 && before_prev.is_finite() {
            // A local extremum of |r| at the previous point that does not cross: look for a
            // double root between the neighbours.
            let dip = prev.abs() < before_prev.abs() && prev.abs() < cur.abs();
            if dip && prev.abs() < 1e-6 {
                let (lo, hi) = (r.grid(i - 2, n), t);
                let e = r.golden(lo, hi, prev.signum());
                if r.at(e).abs() <= 1e-14 {
                    visit(e.sin());
                }
            }
        }
        before_prev = prev;
        prev = cur;
        prev_t = t;
    }
}

/// The smallest `zeta_t` that `target_unreachable = nearest` takes where the target is out
/// of reach: the reachable `R_et` nearest the target is sought over [0.01, 0.99], so that a
/// clamped choice never leaves an undamped tangential spring (at 0.01 the spring's free
/// oscillation decays by e within 1/(2 pi 0.01) = 16 periods: a mass left resting on the
/// plane settles).
pub const NEAREST_ZETA_FLOOR: f64 = 0.01;

/// The largest `zeta_t` that `nearest` takes: eq. (19)'s limit at `zeta_t -> 1` is
/// critical damping, where the closed-form phases (underdamped only) lose their
/// frequency; 0.99 keeps `omega_dt = 0.14 omega_0t`.
pub const NEAREST_ZETA_CEILING: f64 = 0.99;

/// Eq. (19) along `theta` (`zeta_t = sin(theta)`): with `A = omega_0t t_c`,
/// `R = exp(-A sin(theta)) cos(A cos(theta) + theta) / cos(theta)`, whose phase changes by
/// at most `1 + A` per unit of `theta`. Sampled at a quarter radian of phase, its slope's
/// sign changes give every extremum (each solved by a few regula falsi steps), and
/// between two extrema the curve is monotone: the range and every root follow from a few
/// dozen evaluations, not a scan.
#[derive(Clone, Copy)]
struct Curve {
    normal: NormalContact,
    stiffness_ratio: f64,
    a: f64,
}

/// At most this many samples of the slope (`A` up to 5e4: `k_t/k_n` far beyond 1e4).
const MAX_CELLS: usize = 200_000;

/// The root-search work units (`exact::MAX_SEARCH_WORK_PER_STEP`) that a `sticking_choice`
/// at this contact is charged in a step: its scan of the slope over [0, pi/2] costs
/// about 250 ns a cell (three transcendental functions, two passes), 4 units of 80 ns.
pub fn sticking_choice_work(normal: NormalContact, stiffness_ratio: f64) -> u64 {
    4 * Curve::new(normal, stiffness_ratio).cells(0.0, FRAC_PI_2) as u64
}

impl Curve {
    fn new(normal: NormalContact, stiffness_ratio: f64) -> Curve {
        Curve {
            normal,
            stiffness_ratio,
            a: PI * frequency_ratio_for(stiffness_ratio, normal, 0.0),
        }
    }

    /// Eq. (19) as the model evaluates it (every value reported comes from here).
    fn value(&self, theta: f64) -> f64 {
        sticking_tangential_ratio_for(self.stiffness_ratio, self.normal, theta.sin())
    }

    /// `dR/dtheta = exp(-A s)/c [(s/c - A c) cos x - (1 - A s) sin x]`, `x = A c + theta`.
    fn slope(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        let (sx, cx) = (self.a * c + theta).sin_cos();
        (-self.a * s).exp() / c * ((s / c - self.a * c) * cx - (1.0 - self.a * s) * sx)
    }

    fn cells(&self, lo: f64, hi: f64) -> usize {
        (((hi - lo) * (1.0 + self.a) * 2.0).ceil() as usize).clamp(8, MAX_CELLS)
    }

    /// Regula falsi (Illinois) for the slope's zero in `[a, b]`, `fa` and `fb` of
    /// opposite signs: superlinear, to a few ulps.
    fn extremum(&self, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
        let mut side = 0;
        for _ in 0..60 {
            let m = (a * fb - b * fa) / (fb - fa);
            let m = if m > a && m < b { m } else { 0.5 * (a + b) };
            if m <= a || m >= b || b - a <= 4.0 * f64::EPSILON * b.abs() {
                break;
            }
            let fm = self.slope(m);
            if fm == 0.0 {
                return m;
            }
            if (fm > 0.0) == (fa > 0.0) {
                (a, fa) = (m, fm);
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                (b, fb) = (m, fm);
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        if fa.abs() <= fb.abs() { a } else { b }
    }

    /// Calls `visit(theta, R)` at `lo`, at every extremum inside `(lo, hi)` ascending, and
    /// at `hi`: between two consecutive calls the curve is monotone.
    fn for_each_knot(&self, lo: f64, hi: f64, mut visit: impl FnMut(f64, f64)) {
        visit(lo, self.value(lo));
        let n = self.cells(lo, hi);
        let (mut prev_t, mut prev_d) = (lo, self.slope(lo));
        for i in 1..n {
            let t = lo + (hi - lo) * i as f64 / n as f64;
            if t > FRAC_PI_2 - 1e-3 {
                break;
            }
            let d = self.slope(t);
            if d == 0.0 {
                visit(t, self.value(t));
            } else if prev_d != 0.0 && (d > 0.0) != (prev_d > 0.0) {
                let e = self.extremum(prev_t, t, prev_d, d);
                visit(e, self.value(e));
            }
            (prev_t, prev_d) = (t, d);
        }
        // Within 1e-3 of zeta_t = 1 the slope's closed form cancels (its terms grow as
        // 1/cos(theta)): the last cell ends there, and the curve is taken as monotone
        // over the last 1e-3 rad (where it changes by O(1e-6) at most).
        let end = hi.min(FRAC_PI_2 - 1e-3).max(prev_t);
        let d = self.slope(end);
        if end > prev_t && prev_d != 0.0 && d != 0.0 && (d > 0.0) != (prev_d > 0.0) {
            let e = self.extremum(prev_t, end, prev_d, d);
            visit(e, self.value(e));
        }
        visit(hi, self.value(hi));
    }

    /// The range over `theta` in `[lo, hi]`.
    fn range(&self, lo: f64, hi: f64) -> ReachableRange {
        let mut range = ReachableRange {
            min: f64::INFINITY,
            zeta_at_min: 0.0,
            max: f64::NEG_INFINITY,
            zeta_at_max: 0.0,
        };
        self.for_each_knot(lo, hi, |t, v| {
            if v < range.min {
                (range.min, range.zeta_at_min) = (v, t.sin());
            }
            if v > range.max {
                (range.max, range.zeta_at_max) = (v, t.sin());
            }
        });
        range
    }
}

/// The roots of `R - target` along the knots of a `Curve`, fed in ascending order: a
/// piece whose ends straddle the target holds one root, located on `for_each_root`'s grid
/// by bisection of the grid index and then bisected from the same grid cell, so that the
/// root is the one `for_each_root` gives, to the bit; an interior extremum within 1e-14 of
/// the target is a touching root.
struct RootWalker {
    grid: Residual,
    n: usize,
    prev: Option<(f64, f64)>,
    touching: Option<f64>,
    last_visit: f64,
}

impl RootWalker {
    fn new(normal: NormalContact, stiffness_ratio: f64, target: f64) -> RootWalker {
        let grid = Residual {
            normal,
            stiffness_ratio,
            target,
        };
        RootWalker {
            n: grid.grid_size(),
            grid,
            prev: None,
            touching: None,
            last_visit: f64::NAN,
        }
    }

    fn emit(&mut self, z: f64, visit: &mut impl FnMut(f64)) {
        if z != self.last_visit {
            self.last_visit = z;
            visit(z);
        }
    }

    /// The root in `(a, b)`, whose residuals have opposite signs.
    fn cell(&self, a: f64, b: f64) -> f64 {
        let (grid, n) = (&self.grid, self.n);
        let index = |t: f64| t / LAST_ANGLE * n as f64;
        let (mut i, mut j) = (
            (index(a).floor() as usize).min(n),
            (index(b).ceil() as usize).min(n),
        );
        let (ri, rj) = (grid.at(grid.grid(i, n)), grid.at(grid.grid(j, n)));
        if ri == 0.0 {
            return grid.grid(i, n).sin();
        }
        if rj == 0.0 || (ri > 0.0) == (rj > 0.0) {
            // The grid's neighbours do not bracket this root alone: bisect the piece.
            return grid.bisect(a, b).sin();
        }
        while j - i > 1 {
            let m = (i + j) / 2;
            let rm = grid.at(grid.grid(m, n));
            if rm == 0.0 {
                return grid.grid(m, n).sin();
            }
            if (rm > 0.0) == (ri > 0.0) {
                i = m;
            } else {
                j = m;
            }
        }
        grid.bisect(grid.grid(i, n), grid.grid(j, n)).sin()
    }

    fn knot(&mut self, t: f64, v: f64, visit: &mut impl FnMut(f64)) {
        let r = v - self.grid.target;
        let mut crossed = false;
        match self.prev {
            None if r == 0.0 => self.emit(t.sin(), visit),
            None => {}
            Some((pt, pr)) => {
                if r == 0.0 {
                    self.emit(t.sin(), visit);
                } else if pr != 0.0 && (pr > 0.0) != (r > 0.0) {
                    self.touching = None;
                    crossed = true;
                    let z = self.cell(pt, t);
                    self.emit(z, visit);
                } else if let Some(z) = self.touching.take() {
                    self.emit(z, visit);
                }
            }
        }
        if self.prev.is_some() && !crossed && r != 0.0 && r.abs() <= 1e-14 {
            self.touching = Some(t.sin());
        }
        self.prev = Some((t, r));
    }
}

/// Calls `visit(zeta_t)` for every root of `R_et(zeta_t) = target` in [0, 1), ascending,
/// as `for_each_root` finds them, but from the curve's monotone pieces (`RootWalker`):
/// a few dozen evaluations of eq. (19) and its slope, not a scan.
pub fn for_each_root_fast(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    target: f64,
    mut visit: impl FnMut(f64),
) {
    let normal = normal.into();
    let mut walker = RootWalker::new(normal, stiffness_ratio, target);
    Curve::new(normal, stiffness_ratio)
        .for_each_knot(0.0, LAST_ANGLE, |t, v| walker.knot(t, v, &mut visit));
}

/// At most this many knots are kept for a one-pass choice (more: two passes).
const KEPT_KNOTS: usize = 48;

/// A curve's knots over [0, `LAST_ANGLE`], kept when there are few.
struct Knots {
    theta: [f64; KEPT_KNOTS],
    value: [f64; KEPT_KNOTS],
    len: usize,
    complete: bool,
}

impl Knots {
    fn of(curve: &Curve) -> Knots {
        let mut k = Knots {
            theta: [0.0; KEPT_KNOTS],
            value: [0.0; KEPT_KNOTS],
            len: 0,
            complete: true,
        };
        curve.for_each_knot(0.0, LAST_ANGLE, |t, v| {
            if k.len < KEPT_KNOTS {
                (k.theta[k.len], k.value[k.len]) = (t, v);
                k.len += 1;
            } else {
                k.complete = false;
            }
        });
        k
    }

    fn iter(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.theta[..self.len]
            .iter()
            .copied()
            .zip(self.value[..self.len].iter().copied())
    }

    /// The range over `theta` in `[lo, hi]` (both within the knots' span): the ends and
    /// the extrema between them, the curve being monotone between knots.
    fn range(&self, curve: &Curve, lo: f64, hi: f64) -> ReachableRange {
        let mut range = ReachableRange {
            min: f64::INFINITY,
            zeta_at_min: 0.0,
            max: f64::NEG_INFINITY,
            zeta_at_max: 0.0,
        };
        let ends = [(lo, curve.value(lo)), (hi, curve.value(hi))];
        let inside = self.iter().filter(|&(t, _)| t > lo && t < hi);
        for (t, v) in [ends[0]].into_iter().chain(inside).chain([ends[1]]) {
            if v < range.min {
                (range.min, range.zeta_at_min) = (v, t.sin());
            }
            if v > range.max {
                (range.max, range.zeta_at_max) = (v, t.sin());
            }
        }
        range
    }
}

/// Eq. (19)'s range over `zeta_t` in [0, 1) at one `k_t/k_n` (the upper end of the
/// interval is the limit at `zeta_t -> 1`).
pub fn reachable_range(normal: impl Into<NormalContact>, stiffness_ratio: f64) -> ReachableRange {
    Curve::new(normal.into(), stiffness_ratio).range(0.0, LAST_ANGLE)
}

/// Eq. (19)'s range over `zeta_t` in [`NEAREST_ZETA_FLOOR`, `NEAREST_ZETA_CEILING`], where
/// `target_unreachable = nearest` takes its end.
pub fn nearest_range(normal: impl Into<NormalContact>, stiffness_ratio: f64) -> ReachableRange {
    Curve::new(normal.into(), stiffness_ratio)
        .range(NEAREST_ZETA_FLOOR.asin(), NEAREST_ZETA_CEILING.asin())
}

/// The `k_t/k_n` in [1e-4, 1e4] nearest to `stiffness_ratio` (in log scale) at which the
/// target is reachable, searched on 40 points a decade. The lattice is walked outward from
/// `stiffness_ratio` in order of distance (the lower point first on a tie), so the search
/// stops at the first reachable point: a refusal costs a few range evaluations, not 321.
pub fn suggest_stiffness_ratio(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    target: f64,
) -> Option<f64> {
    let normal = normal.into();
    const LAST: i32 = 320;
    let lattice = |i: i32| 10f64.powf(-4.0 + i as f64 / 40.0);
    let distance = |i: i32| {
        if (0..=LAST).contains(&i) {
            (lattice(i) / stiffness_ratio).ln().abs()
        } else {
            f64::INFINITY
        }
    };
    let reachable = |i: i32| {
        let range = reachable_range(normal, lattice(i));
        target >= range.min && target <= range.max
    };
    let split = ((stiffness_ratio.log10() + 4.0) * 40.0).floor();
    let mut below = split.clamp(-1.0, LAST as f64) as i32;
    let mut above = below + 1;
    loop {
        let (d_below, d_above) = (distance(below), distance(above));
        if d_below.is_infinite() && d_above.is_infinite() {
            return None;
        }
        if d_below <= d_above {
            if reachable(below) {
                return Some(lattice(below));
            }
            below -= 1;
        } else {
            if reachable(above) {
                return Some(lattice(above));
            }
            above += 1;
        }
    }
}

/// Rule `TargetRet`: the root of eq. (19) nearest to `preferred_zeta`, or an error with
/// the reachable range and a `k_t/k_n` that would reach the target.
pub fn solve_for_target(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    target: f64,
    preferred_zeta: f64,
) -> Result<f64, UnreachableTarget> {
    let normal = normal.into();
    nearest_root(normal, stiffness_ratio, target, preferred_zeta)
        .ok_or_else(|| unreachable(normal, stiffness_ratio, target, true))
}

/// The refusal of `target` at `stiffness_ratio`, with the suggestion searched or not.
fn unreachable(
    normal: NormalContact,
    stiffness_ratio: f64,
    target: f64,
    suggest: bool,
) -> UnreachableTarget {
    UnreachableTarget {
        target,
        stiffness_ratio,
        range: reachable_range(normal, stiffness_ratio),
        suggested_stiffness_ratio: if suggest {
            suggest_stiffness_ratio(normal, stiffness_ratio, target)
        } else {
            None
        },
        suggestion_searched: suggest,
    }
}

/// The root nearest to `preferred_zeta`, if any (allocates nothing): the root
/// `for_each_root`'s scan would choose, found from the curve's monotone pieces.
pub fn nearest_root(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    target: f64,
    preferred_zeta: f64,
) -> Option<f64> {
    let mut best: Option<f64> = None;
    for_each_root_fast(normal, stiffness_ratio, target, |z| {
        if best.is_none_or(|b| (z - preferred_zeta).abs() < (b - preferred_zeta).abs()) {
            best = Some(z);
        }
    });
    best
}

/// The outcome of a target rule's choice of `zeta_t` (rule 3 at initialization, or one
/// impact's under rule 4 or `target_model = with_cap`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerImpactChoice {
    /// The target: `R_et_target`, or rule 4's rigid-body `max(0, 1 - mu (1 + R_en) cot a1)`.
    pub target: f64,
    /// The `zeta_t` used.
    pub zeta: f64,
    /// The `R_et` that `zeta` gives under the target model (equals `target` when reached).
    pub achieved: f64,
    /// `Some(range)` when the target was unreachable and the nearest taken: the range
    /// searched (over [`NEAREST_ZETA_FLOOR`, `NEAREST_ZETA_CEILING`]).
    pub fallback: Option<ReachableRange>,
    /// Reached, or which end of the range was taken.
    pub status: TargetStatus,
}

/// A target rule's sticking choice (eq. (19)): the root nearest `preferred_zeta`, else
/// the nearest reachable `R_et` over `zeta_t` in [`NEAREST_ZETA_FLOOR`,
/// `NEAREST_ZETA_CEILING`], or a refusal
/// (without the suggested `k_t/k_n` unless `suggest`).
pub fn sticking_choice(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    target: f64,
    preferred_zeta: f64,
    unreachable_policy: TargetUnreachable,
    suggest: bool,
) -> Result<PerImpactChoice, UnreachableTarget> {
    let normal = normal.into();
    let curve = Curve::new(normal, stiffness_ratio);
    // One pass over the curve gives the roots and the range (two where it has many
    // extrema: k_t/k_n far above 1).
    let knots = Knots::of(&curve);
    let mut best: Option<f64> = None;
    let mut nearest = |z: f64| {
        if best.is_none_or(|b| (z - preferred_zeta).abs() < (b - preferred_zeta).abs()) {
            best = Some(z);
        }
    };
    if knots.complete {
        let mut walker = RootWalker::new(normal, stiffness_ratio, target);
        for (t, v) in knots.iter() {
            walker.knot(t, v, &mut nearest);
        }
    } else {
        for_each_root_fast(normal, stiffness_ratio, target, &mut nearest);
    }
    if let Some(zeta) = best {
        return Ok(PerImpactChoice {
            target,
            zeta,
            achieved: sticking_tangential_ratio_for(stiffness_ratio, normal, zeta),
            fallback: None,
            status: TargetStatus::Reached,
        });
    }
    let range_over = |lo: f64, hi: f64| {
        if knots.complete {
            knots.range(&curve, lo, hi)
        } else {
            curve.range(lo, hi)
        }
    };
    if unreachable_policy == TargetUnreachable::Refuse {
        return Err(UnreachableTarget {
            target,
            stiffness_ratio,
            range: range_over(0.0, LAST_ANGLE),
            suggested_stiffness_ratio: if suggest {
                suggest_stiffness_ratio(normal, stiffness_ratio, target)
            } else {
                None
            },
            suggestion_searched: suggest,
        });
    }
    let range = range_over(NEAREST_ZETA_FLOOR.asin(), NEAREST_ZETA_CEILING.asin());
    let (achieved, zeta, status) = if target > range.max {
        (range.max, range.zeta_at_max, TargetStatus::NearestAbove)
    } else {
        (range.min, range.zeta_at_min, TargetStatus::NearestBelow)
    };
    Ok(PerImpactChoice {
        target,
        zeta,
        achieved,
        fallback: Some(range),
        status,
    })
}

/// Rule `RigidBodyPerImpact`'s target for an impact of incidence angle `alpha_1` (from
/// the normal): eq. (7) where friction is fully mobilised, else 0.
pub fn rigid_body_target(mu: f64, normal_restitution: f64, incidence_angle: f64) -> f64 {
    super::formulas::RigidBodyCase::classify(mu, normal_restitution, incidence_angle)
        .physical_ratio()
}

/// Rule `RigidBodyPerImpact` under the stick model for an impact of incidence angle
/// `alpha_1` (from the normal).
pub fn per_impact_choice(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    mu: f64,
    normal_restitution: f64,
    incidence_angle: f64,
    preferred_zeta: f64,
    unreachable_policy: TargetUnreachable,
) -> Result<PerImpactChoice, UnreachableTarget> {
    let target = rigid_body_target(mu, normal_restitution, incidence_angle);
    sticking_choice(
        normal,
        stiffness_ratio,
        target,
        preferred_zeta,
        unreachable_policy,
        false,
    )
}

/// The design chart's data: for a given `R_en`, the sticking `R_et` at every
/// (`k_t/k_n`, `zeta_t`) pair; `R_et >= 0` is a take-off that does not point back.
/// Rows follow `stiffness_ratios`, columns `tangential_zetas`.
pub fn rebound_map(
    normal_restitution: f64,
    stiffness_ratios: &[f64],
    tangential_zetas: &[f64],
) -> Vec<Vec<f64>> {
    let normal_zeta = damping_ratio_from_restitution(normal_restitution);
    stiffness_ratios
        .iter()
        .map(|&kr| {
            tangential_zetas
                .iter()
                .map(|&z| sticking_tangential_ratio(kr, normal_zeta, z))
                .collect()
        })
        .collect()
}
