//! Closed-form time functions of one phase and the search for their first zero crossing.
//!
//! Every coordinate of every phase is `c0 + c1 t + c2 t^2 + sum of at most two damped
//! waves e^(-beta t) (a cos(omega t) + b sin(omega t))` in the phase's local time. The
//! derivative of a wave is a wave with the same `beta, omega` and its amplitude times
//! `sqrt(beta^2 + omega^2)`, which gives rigorous bounds for the root isolation.

/// The root-search work past which a counted search (`first_crossing_counted`) gives up:
/// a step's budget (`contact::MAX_SEARCH_WORK_PER_STEP` is this), whose caller refuses
/// the step as soon as the search returns; within one search, so that a single search
/// over many periods cannot spend far more than the budget before that check.
pub const SEARCH_WORK_LIMIT: u64 = 2_000_000;

/// `sqrt(c^2 + s^2)`, also where the squares would overflow or lose digits to underflow
/// (there `hypot`: an infinite amplitude made every bound of the root search useless, a
/// zero one made them wrong).
#[inline]
pub(super) fn norm(c: f64, s: f64) -> f64 {
    let r = (c * c + s * s).sqrt();
    if r > 1e-150 && r < 1e150 {
        r
    } else {
        c.hypot(s)
    }
}

/// `e^(-decay t) (cos_coeff cos(freq t) + sin_coeff sin(freq t))`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wave {
    pub decay: f64,
    pub freq: f64,
    pub cos_coeff: f64,
    pub sin_coeff: f64,
    /// Sum of the amplitudes merged into this wave: the scale of its rounding error.
    pub magnitude: f64,
}

impl Wave {
    /// `e^(-decay t) (c cos(freq t) + s sin(freq t))`.
    pub fn new(decay: f64, freq: f64, c: f64, s: f64) -> Wave {
        Wave {
            decay,
            freq,
            cos_coeff: c,
            sin_coeff: s,
            magnitude: norm(c, s),
        }
    }

    fn amplitude(&self) -> f64 {
        norm(self.cos_coeff, self.sin_coeff)
    }

    fn scaled(self, k: f64) -> Wave {
        Wave {
            cos_coeff: self.cos_coeff * k,
            sin_coeff: self.sin_coeff * k,
            magnitude: self.magnitude * k.abs(),
            ..self
        }
    }

    fn derivative(self) -> Wave {
        let (b, w) = (self.decay, self.freq);
        Wave {
            cos_coeff: -b * self.cos_coeff + w * self.sin_coeff,
            sin_coeff: -b * self.sin_coeff - w * self.cos_coeff,
            magnitude: self.magnitude * (b * b + w * w).sqrt(),
            ..self
        }
    }

    /// The antiderivative wave (its value at 0 is `cos_coeff` of the result).
    fn antiderivative(self) -> Wave {
        let (b, w) = (self.decay, self.freq);
        let d = b * b + w * w;
        Wave {
            cos_coeff: (-b * self.cos_coeff - w * self.sin_coeff) / d,
            sin_coeff: (w * self.cos_coeff - b * self.sin_coeff) / d,
            magnitude: self.magnitude / d.sqrt(),
            ..self
        }
    }
}

/// Up to two waves plus a quadratic polynomial.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Signal {
    pub poly: [f64; 3],
    /// Sum of the magnitudes that were added up into each polynomial coefficient: the
    /// scale of its rounding error, which a cancelled coefficient no longer shows.
    pub poly_scale: [f64; 3],
    pub waves: [Wave; 2],
    pub wave_count: usize,
}

/// Values of a signal and its first two derivatives at one time, plus the magnitude of
/// the summed terms (the scale of the rounding error).
#[derive(Clone, Copy, Debug)]
pub struct Jet {
    pub value: [f64; 3],
    pub scale: [f64; 3],
}

impl Signal {
    /// A constant.
    pub fn constant(c: f64) -> Signal {
        Signal::quadratic(c, 0.0, 0.0)
    }

    /// `c0 + c1 t + c2 t^2`.
    pub fn quadratic(c0: f64, c1: f64, c2: f64) -> Signal {
        Signal {
            poly: [c0, c1, c2],
            poly_scale: [c0.abs(), c1.abs(), c2.abs()],
            ..Signal::default()
        }
    }

    /// `c + wave`, dropping a wave whose coefficients are both zero.
    pub fn oscillation(c: f64, wave: Wave) -> Signal {
        let mut s = Signal::constant(c);
        s.push_wave(wave);
        s
    }

    fn push_wave(&mut self, wave: Wave) {
        if wave.cos_coeff == 0.0 && wave.sin_coeff == 0.0 {
            return;
        }
        // Waves of one oscillator merge, so that most signals keep a single wave.
        for w in &mut self.waves[..self.wave_count] {
            if w.decay == wave.decay && w.freq == wave.freq {
                w.cos_coeff += wave.cos_coeff;
                w.sin_coeff += wave.sin_coeff;
                w.magnitude += wave.magnitude;
                if w.cos_coeff == 0.0 && w.sin_coeff == 0.0 {
                    // Cancelled exactly: keep the rounding scale in the polynomial's.
                    self.poly_scale[0] += wave.magnitude;
                    self.wave_count -= 1;
                    if self.wave_count == 1
                        && self.waves[0].cos_coeff == 0.0
                        && self.waves[0].sin_coeff == 0.0
                    {
                        self.waves[0] = self.waves[1];
                    }
                }
                return;
            }
        }
        assert!(self.wave_count < 2, "a phase signal has at most two waves");
        self.waves[self.wave_count] = wave;
        self.wave_count += 1;
    }

    fn waves(&self) -> &[Wave] {
        &self.waves[..self.wave_count]
    }

    /// `k self`.
    pub fn scaled(&self, k: f64) -> Signal {
        let mut s = Signal::quadratic(self.poly[0] * k, self.poly[1] * k, self.poly[2] * k);
        for i in 0..3 {
            s.poly_scale[i] = self.poly_scale[i] * k.abs();
        }
        for w in self.waves() {
            s.push_wave(w.scaled(k));
        }
        s
    }

    /// `a self + b other`.
    pub fn combine(&self, a: f64, other: &Signal, b: f64) -> Signal {
        let mut s = self.scaled(a);
        for i in 0..3 {
            s.poly[i] += other.poly[i] * b;
            s.poly_scale[i] += other.poly_scale[i] * b.abs();
        }
        for w in other.waves() {
            s.push_wave(w.scaled(b));
        }
        s
    }

    /// The time derivative.
    pub fn derivative(&self) -> Signal {
        let mut s = Signal::quadratic(self.poly[1], 2.0 * self.poly[2], 0.0);
        s.poly_scale = [self.poly_scale[1], 2.0 * self.poly_scale[2], 0.0];
        for w in self.waves() {
            s.push_wave(w.derivative());
        }
        s
    }

    /// The antiderivative that is 0 at `t = 0`. The polynomial must be at most linear.
    pub fn integral(&self) -> Signal {
        debug_assert!(
            self.poly[2] == 0.0,
            "integral of a quadratic is not representable"
        );
        let mut s = Signal::quadratic(0.0, self.poly[0], 0.5 * self.poly[1]);
        s.poly_scale = [0.0, self.poly_scale[0], 0.5 * self.poly_scale[1]];
        for w in self.waves() {
            let a = w.antiderivative();
            s.poly[0] -= a.cos_coeff;
            s.poly_scale[0] += a.cos_coeff.abs();
            s.push_wave(a);
        }
        s
    }

    /// The value at local time `t`.
    pub fn eval(&self, t: f64) -> f64 {
        let [c0, c1, c2] = self.poly;
        let mut v = c0 + t * (c1 + t * c2);
        for w in self.waves() {
            let (sn, cs) = (w.freq * t).sin_cos();
            v += (-w.decay * t).exp() * (w.cos_coeff * cs + w.sin_coeff * sn);
        }
        v
    }

    /// Value and first derivative at `t`, sharing one exp/sin/cos per wave.
    pub fn value_and_slope(&self, t: f64) -> (f64, f64) {
        let [c0, c1, c2] = self.poly;
        let mut v = c0 + t * (c1 + t * c2);
        let mut d = c1 + 2.0 * c2 * t;
        for w in self.waves() {
            let (sn, cs) = (w.freq * t).sin_cos();
            let e = (-w.decay * t).exp();
            v += e * (w.cos_coeff * cs + w.sin_coeff * sn);
            let dw = w.derivative();
            d += e * (dw.cos_coeff * cs + dw.sin_coeff * sn);
        }
        (v, d)
    }

    /// Value and first two derivatives at `t`, sharing one exp/sin/cos per wave.
    pub fn jet(&self, t: f64) -> Jet {
        let [c0, c1, c2] = self.poly;
        let [s0, s1, s2] = self.poly_scale;
        let mut value = [c0 + t * (c1 + t * c2), c1 + 2.0 * c2 * t, 2.0 * c2];
        let mut scale = [
            s0 + s1 * t.abs() + s2 * t * t,
            s1 + 2.0 * s2 * t.abs(),
            2.0 * s2,
        ];
        for w in self.waves() {
            let (e, sn, cs) = if t == 0.0 {
                (1.0, 0.0, 1.0)
            } else {
                let (sn, cs) = (w.freq * t).sin_cos();
                ((-w.decay * t).exp(), sn, cs)
            };
            let mut wv = *w;
            for k in 0..3 {
                let term = e * (wv.cos_coeff * cs + wv.sin_coeff * sn);
                value[k] += term;
                scale[k] += e * wv.magnitude;
                wv = wv.derivative();
            }
        }
        Jet { value, scale }
    }

    /// A bound of `|f''|` on `[t0, inf)`, `t0 >= 0` (decays are never negative).
    fn second_derivative_bound(&self, t0: f64) -> f64 {
        let mut m = (2.0 * self.poly[2]).abs();
        for w in self.waves() {
            m += w.amplitude() * (w.decay * w.decay + w.freq * w.freq) * (-w.decay * t0).exp();
        }
        m
    }

    /// Where `f` may be heading from `t = 0`: the sign of the lowest derivative that is
    /// clearly not zero (within rounding), `0` when value and both derivatives vanish.
    pub fn heading(&self) -> f64 {
        const REL: f64 = 64.0 * f64::EPSILON;
        let jet = self.jet(0.0);
        for k in 0..3 {
            if jet.value[k].abs() > REL * jet.scale[k] {
                return jet.value[k].signum();
            }
        }
        0.0
    }

    /// The first time in `(from, horizon]` at which `f` passes from positive to `<= 0`
    /// (a root where `f` only touches zero without going below is no crossing). The
    /// returned time has `f <= 0` there, within one or two ulps of the true crossing.
    pub fn first_crossing(&self, from: f64, horizon: f64) -> Option<f64> {
        self.first_crossing_within(from, horizon, &mut 0, u64::MAX)
    }

    /// `first_crossing`, adding to `work` the evaluations of `f` (or of its value and
    /// slope) it made: the measure of root-search work a step's budget bounds. Past
    /// `SEARCH_WORK_LIMIT` it gives up, `None`, and its caller refuses the step.
    pub fn first_crossing_counted(&self, from: f64, horizon: f64, work: &mut u64) -> Option<f64> {
        self.first_crossing_within(from, horizon, work, SEARCH_WORK_LIMIT)
    }

    /// The search, giving up (`None`) once `work` passes `limit`.
    fn first_crossing_within(
        &self,
        from: f64,
        horizon: f64,
        work: &mut u64,
        limit: u64,
    ) -> Option<f64> {
        if !(horizon > from) {
            return None;
        }
        if self.wave_count == 0 {
            return self.first_crossing_poly(from, horizon, work);
        }
        // Quick exclusion: the constant term dominates every other term for all t >= 0.
        if self.poly[1] == 0.0 && self.poly[2] == 0.0 {
            let amp: f64 = self.waves().iter().map(Wave::amplitude).sum();
            if self.poly[0] > amp {
                return None;
            }
            if self.wave_count == 1 {
                return self.first_crossing_one_wave(from, horizon, work, limit);
            }
        }
        self.first_crossing_bisect(from, horizon, work, limit)
    }

    /// A quadratic: its roots in closed form, each polished on a bracket.
    fn first_crossing_poly(&self, from: f64, horizon: f64, work: &mut u64) -> Option<f64> {
        let [c0, c1, c2] = self.poly;
        // The roots do not change when every coefficient is scaled: a power of two near
        // the largest one's inverse keeps the discriminant's squares in range.
        let largest = c0.abs().max(c1.abs()).max(c2.abs());
        let k = if largest > 1e150 || (largest < 1e-150 && largest > 0.0) {
            2f64.powi(-(largest.log2().floor().clamp(-1000.0, 1000.0) as i32))
        } else {
            1.0
        };
        let [c0, c1, c2] = [c0 * k, c1 * k, c2 * k];
        let mut roots = [f64::NAN; 2];
        if c2 == 0.0 {
            if c1 < 0.0 {
                roots[0] = -c0 / c1;
            }
        } else {
            let disc = c1 * c1 - 4.0 * c0 * c2;
            if disc <= 0.0 {
                // No real root, or a double root where f only touches zero.
                return None;
            }
            let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
            let (r1, r2) = if q == 0.0 {
                (0.0, 0.0)
            } else {
                (q / c2, c0 / q)
            };
            roots = if r1 <= r2 { [r1, r2] } else { [r2, r1] };
        }
        for r in roots {
            // Only roots where f goes down; rounding may put one a little outside.
            if !r.is_finite() || c1 + 2.0 * c2 * r >= 0.0 {
                continue;
            }
            let slack = 4.0 * (r.abs().max(horizon).next_up() - r.abs().max(horizon));
            if r < from - slack || r > horizon + slack {
                continue;
            }
            let center = r.clamp(from, horizon);
            let mut delta = slack.max(f64::MIN_POSITIVE);
            for _ in 0..64 {
                let a = (center - delta).max(from);
                let b = (center + delta).min(horizon);
                *work += 2;
                if self.eval(a) > 0.0 && self.eval(b) <= 0.0 {
                    return Some(self.refine(a, b, work));
                }
                if a <= from && b >= horizon {
                    break;
                }
                delta *= 4.0;
            }
        }
        None
    }

    /// Constant plus one wave: the derivative's zeros are `pi/freq` apart and known in
    /// closed form, so `f` is monotone between them and each piece has at most one root.
    fn first_crossing_one_wave(
        &self,
        from: f64,
        horizon: f64,
        work: &mut u64,
        limit: u64,
    ) -> Option<f64> {
        let c = self.poly[0];
        let w = self.waves[0];
        let d = w.derivative();
        if w.freq == 0.0 {
            return self.first_crossing_bisect(from, horizon, work, limit);
        }
        // d(t) = e^(-bt) R cos(freq t - phase): zeros at (phase + pi/2 + k pi)/freq.
        let phase = d.sin_coeff.atan2(d.cos_coeff);
        let half = std::f64::consts::PI / w.freq;
        let mut first = (phase + std::f64::consts::FRAC_PI_2) / w.freq;
        if first > from {
            first -= half * ((first - from) / half).floor();
        } else {
            first += half * ((from - first) / half).floor();
        }
        while first > from {
            first -= half;
        }
        while first <= from {
            first += half;
        }
        let amp = w.amplitude();
        let mut a = from;
        let mut fa = self.eval(from);
        let mut b = first.min(horizon);
        // The wave's own zeros, (phase_w + pi/2 + k pi)/freq: the root itself when c = 0,
        // and a close start for Newton when c is small.
        let phase_w = w.sin_coeff.atan2(w.cos_coeff);
        let zero_near = |a: f64, b: f64| {
            let z0 = (phase_w + std::f64::consts::FRAC_PI_2) / w.freq;
            let z = z0 + half * ((0.5 * (a + b) - z0) / half).round();
            if z > a && z < b { z } else { 0.5 * (a + b) }
        };
        *work += 1;
        loop {
            let fb = self.eval(b);
            *work += 1;
            if fa > 0.0 && fb <= 0.0 {
                return Some(self.refine_from(a, b, zero_near(a, b), work));
            }
            if b >= horizon || *work > limit {
                return None;
            }
            // No further root once the wave's envelope cannot reach the constant.
            if c > amp * (-w.decay * b).exp() && c > 0.0 {
                return None;
            }
            a = b;
            fa = fb;
            b = (b + half).min(horizon);
        }
    }

    /// General case: split `[0, horizon]` left to right, discarding intervals on which a
    /// second-order Taylor bound keeps `f` away from zero, and refining on intervals on
    /// which `f` is provably monotone.
    fn first_crossing_bisect(
        &self,
        from: f64,
        horizon: f64,
        work: &mut u64,
        limit: u64,
    ) -> Option<f64> {
        let min_half_width = horizon * 1e-15;
        let mut stack = [(0.0f64, 0.0f64); 128];
        let mut top = 1;
        stack[0] = (from, horizon);
        let mut budget = 100_000usize;
        while top > 0 {
            budget -= 1;
            if *work > limit {
                return None;
            }
            if budget == 0 {
                return self.first_crossing_scan(from, horizon, work);
            }
            top -= 1;
            let (a, b) = stack[top];
            let c = 0.5 * (a + b);
            let r = 0.5 * (b - a);
            let (fc, dc) = self.value_and_slope(c);
            let m = self.second_derivative_bound(a);
            *work += 1;
            if !(m < f64::INFINITY) {
                // No bound (magnitudes beyond the floating-point range): no interval could
                // ever be discarded, and splitting would only spend the budget.
                return self.first_crossing_scan(from, horizon, work);
            }
            if fc.abs() > dc.abs() * r + 0.5 * m * r * r {
                continue;
            }
            if dc.abs() > m * r || r < min_half_width || top + 2 > stack.len() {
                // Monotone (or too small to split): a crossing shows as a sign change.
                let (fa, fb) = (self.eval(a), self.eval(b));
                *work += 2;
                if fa > 0.0 && fc <= 0.0 {
                    return Some(self.refine(a, c, work));
                }
                if fc > 0.0 && fb <= 0.0 {
                    return Some(self.refine(c, b, work));
                }
                continue;
            }
            stack[top] = (c, b);
            stack[top + 1] = (a, c);
            top += 2;
        }
        None
    }

    /// Last resort for a signal that stays within rounding of zero over a long stretch:
    /// the first sign change on a uniform grid of 4096 intervals.
    fn first_crossing_scan(&self, from: f64, horizon: f64, work: &mut u64) -> Option<f64> {
        let n = 4096;
        let mut a = from;
        let mut fa = self.eval(a);
        for i in 1..=n {
            let b = from + (horizon - from) * i as f64 / n as f64;
            let fb = self.eval(b);
            *work += 1;
            if fa > 0.0 && fb <= 0.0 {
                return Some(self.refine(a, b, work));
            }
            (a, fa) = (b, fb);
        }
        None
    }

    /// Safeguarded Newton on a bracket with `f(a) > 0 >= f(b)`; returns the right end of
    /// the final bracket, where `f <= 0`, once the bracket is a few ulps wide.
    fn refine(&self, a: f64, b: f64, work: &mut u64) -> f64 {
        self.refine_from(a, b, 0.5 * (a + b), work)
    }

    /// `refine` starting Newton from `t` inside the bracket.
    fn refine_from(&self, mut a: f64, mut b: f64, mut t: f64, work: &mut u64) -> f64 {
        for _ in 0..200 {
            let (ft, slope) = self.value_and_slope(t);
            *work += 1;
            if ft > 0.0 {
                a = t;
            } else {
                b = t;
            }
            if b - a <= 4.0 * (b.next_up() - b) {
                break;
            }
            let mid = 0.5 * (a + b);
            let step = ft / slope;
            let ulp = t.abs().next_up() - t.abs();
            let newton = t - step;
            t = if (newton - t).abs() < 2.0 * ulp {
                // Newton has converged from one side: probe just across the root to close
                // the bracket from the other side.
                if ft > 0.0 {
                    (t + 2.0 * ulp).min(mid)
                } else {
                    (t - 2.0 * ulp).max(mid)
                }
            } else if newton > a && newton < b {
                newton
            } else {
                mid
            };
        }
        // Newton only halves its distance to a root far below a wide bracket (a step of
        // 1e77 s with the touch-down at 954 s needs some 250 halvings): finish by
        // bisection, so that the crossing is always the root to a few ulps. Each halving is
        // sure, and two doubles are at most about 2,100 halvings apart.
        while b - a > 4.0 * (b.next_up() - b) {
            let mid = 0.5 * a + 0.5 * b;
            if mid <= a || mid >= b {
                break;
            }
            *work += 1;
            if self.eval(mid) > 0.0 {
                a = mid;
            } else {
                b = mid;
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64, for repeatable random signals.
    fn rng(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A random signal of the `case`'s shape (a constant, line or parabola plus up to two
    /// waves, coefficients of order one) and a horizon of 0.5 to 4.5.
    fn random_signal(case: usize, s: &mut u64) -> (Signal, f64) {
        let mut f = Signal::quadratic(
            rng(s) * 2.0 - 0.5,
            (rng(s) - 0.5) * (case % 3) as f64,
            (rng(s) - 0.5) * (case % 2) as f64,
        );
        for _ in 0..(case % 3) {
            let decay = rng(s) * 3.0;
            let freq = 1.0 + rng(s) * 20.0;
            f = f.combine(
                1.0,
                &Signal::oscillation(0.0, Wave::new(decay, freq, rng(s) - 0.5, rng(s) - 0.5)),
                1.0,
            );
        }
        (f, 0.5 + rng(s) * 4.0)
    }

    /// The first crossing agrees with a dense scan (to the scan's resolution), and the
    /// returned time has f <= 0 with f > 0 a few ulps before.
    #[test]
    fn first_crossing_matches_a_dense_scan() {
        let mut s = 11u64;
        let mut found = 0;
        for case in 0..1500 {
            let (f, horizon) = random_signal(case, &mut s);
            let n = 20_000;
            let mut scan = None;
            let mut prev = f.eval(0.0);
            for i in 1..=n {
                let t = horizon * i as f64 / n as f64;
                let v = f.eval(t);
                if prev > 0.0 && v <= 0.0 {
                    scan = Some(t);
                    break;
                }
                prev = v;
            }
            let got = f.first_crossing(0.0, horizon);
            match (scan, got) {
                (Some(a), Some(b)) => {
                    assert!(
                        (a - b).abs() <= 2.0 * horizon / n as f64,
                        "case {case}: scan {a}, search {b}"
                    );
                    assert!(f.eval(b) <= 0.0);
                    found += 1;
                }
                (None, None) => {}
                // A crossing and a return within one scan interval: the search may see it.
                (None, Some(b)) => assert!(
                    f.eval(b) <= 0.0 && f.jet(b).value[1].abs() < 1e-2,
                    "case {case}: spurious {b}"
                ),
                (Some(a), None) => panic!("case {case}: missed the crossing at {a}: {f:?}"),
            }
        }
        assert!(found > 500, "{found}");
    }

    /// An amplitude is `sqrt(c^2 + s^2)` also where the squares leave the floating-point
    /// range (3e200 and 4e200 gave inf, 3e-200 and 4e-200 gave 0).
    #[test]
    fn amplitudes_of_huge_and_tiny_waves_are_finite_and_exact() {
        for k in [1.0, 1e200, 1e-200, 1e307, 1e-300] {
            let w = Wave::new(0.5, 2.0, 3.0 * k, -4.0 * k);
            // Two roundings of 5k (the scaling and the square root's): 1e-15.
            approx::assert_relative_eq!(w.amplitude(), 5.0 * k, max_relative = 1e-15);
            approx::assert_relative_eq!(w.magnitude, 5.0 * k, max_relative = 1e-15);
        }
    }

    /// Scaling a signal by a power of two changes none of its crossings, nor whether it
    /// has one, even where the scaled coefficients' squares overflow (2^830) or underflow
    /// (2^-830): the root search's bounds must stay bounds there. (A fuzzing finding: at
    /// g = 1e300 every contact search spent its whole budget splitting intervals under an
    /// infinite bound, seconds a step.)
    #[test]
    fn crossings_do_not_depend_on_the_scale() {
        let mut s = 11u64;
        let mut found = 0;
        for case in 0..1500 {
            let (f, horizon) = random_signal(case, &mut s);
            let reference = f.first_crossing(0.0, horizon);
            for exponent in [830, -830] {
                let k = 2f64.powi(exponent);
                match (reference, f.scaled(k).first_crossing(0.0, horizon)) {
                    // Each is the root to a few ulps, from brackets that may differ: 1e-12.
                    (Some(a), Some(b)) => approx::assert_relative_eq!(a, b, max_relative = 1e-12),
                    (None, None) => {}
                    (a, b) => panic!("case {case}, scale 2^{exponent}: {a:?} unscaled, {b:?}"),
                }
            }
            found += reference.is_some() as usize;
        }
        assert!(found > 500, "{found}");
    }

    #[test]
    fn derivative_and_integral_are_inverse() {
        let w = Wave::new(0.7, 3.0, 0.4, -1.1);
        let f = Signal::oscillation(0.3, w).combine(1.0, &Signal::quadratic(0.0, 0.5, 0.0), 1.0);
        let g = f.integral().derivative();
        for t in [0.0, 0.3, 1.7] {
            assert!((g.eval(t) - f.eval(t)).abs() < 1e-14);
            let h = 1e-6;
            let numeric = (f.eval(t + h) - f.eval(t - h)) / (2.0 * h);
            assert!((f.derivative().eval(t) - numeric).abs() < 1e-8);
        }
        assert_eq!(f.integral().eval(0.0), 0.0);
    }

    #[test]
    fn identically_zero_and_constant_signals_never_cross() {
        assert_eq!(Signal::constant(0.0).first_crossing(0.0, 100.0), None);
        assert_eq!(Signal::constant(1.0).first_crossing(0.0, 100.0), None);
        assert_eq!(
            Signal::quadratic(0.0, 0.0, -1.0).first_crossing(0.0, 1.0),
            None
        );
        assert!(
            Signal::quadratic(1.0, 0.0, -1.0)
                .first_crossing(0.0, 2.0)
                .is_some_and(|t| (t - 1.0).abs() < 1e-15)
        );
    }

    /// A crossing near the start of a horizon many binades longer (a fuzzing finding: a
    /// flight's touch-down at 954 s in a step of 9.2e77 s came out at 977 s, 5.8 m deep,
    /// because Newton ran out of iterations halving its way down) is the root to a few
    /// ulps, whatever the horizon; each crossing is where f turns from > 0 to <= 0.
    #[test]
    fn a_crossing_far_below_the_horizon_is_the_root() {
        let (x3, v3, a) = (2.4823181427958, 0.24061449506579902, -0.0005098038889723378);
        let f = Signal::quadratic(x3, v3, 0.5 * a);
        // The root where the height falls through zero, from the stable formula.
        let root = (-v3 - (v3 * v3 - 2.0 * a * x3).sqrt()) / a;
        for horizon in [2000.0, 1e20, 1e77, 9.189387346053997e77, 1e300] {
            let t = f.first_crossing(0.0, horizon).expect("a crossing");
            let ulp = t.next_up() - t;
            assert!(
                f.eval(t) <= 0.0 && f.eval(t - 4.0 * ulp) > 0.0,
                "{horizon}: {t}"
            );
            approx::assert_relative_eq!(t, root, max_relative = 1e-13);
        }
    }
}
