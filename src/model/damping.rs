//! Choosing the tangential damping ratio `zeta_t` (the paper's design rule, MODEL.md §8):
//! roots of eq. (19) for a target `R_et`, the reachable `R_et` range, and the map of
//! where the sticking take-off is not a backward rebound.

use super::formulas::{
    NormalContact, damping_ratio_from_restitution, frequency_ratio_for, sticking_tangential_ratio,
    sticking_tangential_ratio_for,
};
use std::f64::consts::FRAC_PI_2;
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
            None => write!(f, "; no k_t/k_n in [1e-4, 1e4] reaches it"),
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

/// Calls `visit(zeta_t)` for every root of `R_et(zeta_t) = target` in [0, 1), ascending:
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

/// Eq. (19)'s range over `zeta_t` in [0, 1) at one `k_t/k_n` (the upper end of the
/// interval is the limit at `zeta_t -> 1`).
pub fn reachable_range(normal: impl Into<NormalContact>, stiffness_ratio: f64) -> ReachableRange {
    let r = Residual {
        normal: normal.into(),
        stiffness_ratio,
        target: 0.0,
    };
    let n = r.grid_size();
    let (mut imin, mut imax) = (0, 0);
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..=n {
        let v = r.at(r.grid(i, n));
        if v < vmin {
            (vmin, imin) = (v, i);
        }
        if v > vmax {
            (vmax, imax) = (v, i);
        }
    }
    let polish = |i: usize, sign: f64| {
        let lo = r.grid(i.saturating_sub(1), n);
        let hi = r.grid((i + 1).min(n), n);
        let t = r.golden(lo, hi, sign);
        let best = [lo, hi, t, r.grid(i, n)]
            .into_iter()
            .max_by(|a, b| (-sign * r.at(*a)).total_cmp(&(-sign * r.at(*b))))
            .unwrap_or(t);
        (r.at(best), best.sin())
    };
    let (min, zeta_at_min) = polish(imin, 1.0);
    let (max, zeta_at_max) = polish(imax, -1.0);
    ReachableRange {
        min,
        zeta_at_min,
        max,
        zeta_at_max,
    }
}

/// The `k_t/k_n` in [1e-4, 1e4] nearest to `stiffness_ratio` (in log scale) at which the
/// target is reachable, searched on 40 points a decade. The lattice is walked outward from
/// `stiffness_ratio` in order of distance (the lower point first on a tie), so the search
/// stops at the first reachable point: a refusal costs a few range scans, not 321.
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
    nearest_root(normal, stiffness_ratio, target, preferred_zeta).ok_or_else(|| UnreachableTarget {
        target,
        stiffness_ratio,
        range: reachable_range(normal, stiffness_ratio),
        suggested_stiffness_ratio: suggest_stiffness_ratio(normal, stiffness_ratio, target),
    })
}

/// The root nearest to `preferred_zeta`, if any (allocates nothing).
pub fn nearest_root(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    target: f64,
    preferred_zeta: f64,
) -> Option<f64> {
    let mut best: Option<f64> = None;
    for_each_root(normal, stiffness_ratio, target, |z| {
        if best.is_none_or(|b| (z - preferred_zeta).abs() < (b - preferred_zeta).abs()) {
            best = Some(z);
        }
    });
    best
}

/// The outcome of rule `RigidBodyPerImpact` for one impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerImpactChoice {
    /// The rigid-body target `max(0, 1 - mu (1 + R_en) cot a1)`.
    pub target: f64,
    /// The `zeta_t` used for this impact.
    pub zeta: f64,
    /// The sticking `R_et` that `zeta` gives (equals `target` unless it fell back).
    pub achieved: f64,
    /// `Some(range)` when the target was unreachable: the fallback is the `zeta_t` whose
    /// sticking `R_et` is nearest the target (the end of the reachable range).
    pub fallback: Option<ReachableRange>,
}

/// Rule `RigidBodyPerImpact` for an impact of incidence angle `alpha_1` (from the normal).
pub fn per_impact_choice(
    normal: impl Into<NormalContact>,
    stiffness_ratio: f64,
    mu: f64,
    normal_restitution: f64,
    incidence_angle: f64,
    preferred_zeta: f64,
) -> PerImpactChoice {
    let normal = normal.into();
    let target = super::formulas::RigidBodyCase::classify(mu, normal_restitution, incidence_angle)
        .physical_ratio();
    match nearest_root(normal, stiffness_ratio, target, preferred_zeta) {
        Some(zeta) => PerImpactChoice {
            target,
            zeta,
            achieved: sticking_tangential_ratio_for(stiffness_ratio, normal, zeta),
            fallback: None,
        },
        None => {
            let range = reachable_range(normal, stiffness_ratio);
            let (achieved, zeta) = if target > range.max {
                (range.max, range.zeta_at_max)
            } else {
                (range.min, range.zeta_at_min)
            };
            PerImpactChoice {
                target,
                zeta,
                achieved,
                fallback: Some(range),
            }
        }
    }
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
