//! The exact integrator's fast steps: a step in flight, at rest, in stick or in slip
//! that no event can interrupt, proved from the closed form (bounds of the normal and
//! tangential deviations over the step), taken without the event loop; `false` with
//! the state unchanged otherwise (the general path then takes the step).

use super::general::ratio;
use crate::model::cache::{CarriedProof, ForceTerms, StickPropagator};
use crate::model::contact::is_finite;
use crate::model::state::Phase;
use crate::model::stepper::ContactModel;

/// The steps that need no event search, taken without entering the general loop:
/// `true` when the whole step was taken.
#[inline]
pub(crate) fn fast_step(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    match model.state.phase {
        Phase::Flight => free_flight(model, h, force),
        Phase::Stick => at_rest(model, h, force) || stick_step(model, h, force),
        Phase::Slip => slip_step(model, h, force),
        Phase::AtCap => false,
    }
}

/// The fast steps that need nothing computed or proved first (the force's terms, the
/// maps and any carried proof cached; in flight the plane clear by the cheap test): the
/// same steps `fast_step` takes then, in code that makes no call. `false` changes
/// nothing (`fast_step` may still take the step).
#[inline(always)]
pub(crate) fn cached_fast_step(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    match model.state.phase {
        Phase::Flight => free_flight_cached(model, h, force),
        Phase::Stick => at_rest_cached(model, h, force) || stick_cached(model, h, force),
        Phase::Slip => slip_cached(model, h, force),
        Phase::AtCap => false,
    }
}

/// The relative margin by which a fast step's bounds must clear an event.
const MARGIN: f64 = 1e-9;

/// Whether the contact surely lasts through the step, from the bounds of the normal
/// deviation over it (see `stick_step`) and a relative `margin`: the smallest depth, or
/// `None` if it may end.
#[inline]
fn contact_held(
    d: &crate::model::motion::Dynamics,
    x3_eq: f64,
    n: &Excursion,
    margin: f64,
) -> Option<f64> {
    let depth_min = -(x3_eq + n.highest);
    let held = match d.separation {
        crate::model::params::Separation::Overlap => {
            depth_min > margin * (x3_eq.abs() + n.amplitude)
        }
        crate::model::params::Separation::Force => {
            let push = d.normal_stiffness * depth_min;
            let pull = d.normal.damping * n.fastest;
            push - pull > margin * (d.normal_stiffness * (x3_eq.abs() + n.amplitude) + pull)
        }
    };
    (held && depth_min.is_finite()).then_some(depth_min)
}

/// How far an oscillator's deviation `y` can go within a step of `h`: with amplitude `R`
/// (`y(t) = R e^{-bt} cos(w t - p)`), `|y| <= R`, `|y'| <= w0 R` and `|y''| <= w0^2 R` for
/// every t >= 0, so over `[0, h]` also `y <= y0 + max(v0, 0) h + w0^2 R h^2 / 2`,
/// `y >= y0 + min(v0, 0) h - w0^2 R h^2 / 2`, `|y| <= |y0| + |v0| h + w0^2 R h^2 / 2` and
/// `|y'| <= |v0| + w0^2 R h`: whichever is tighter. The step bound lets a contact step be
/// proved event-free while the oscillation, over a longer time, could still reach an event
/// (mid-impact).
#[derive(Clone, Copy)]
struct Excursion {
    /// `R`.
    amplitude: f64,
    /// The largest `y` within the step.
    highest: f64,
    /// The smallest `y` within the step.
    lowest: f64,
    /// The largest `|y|` within the step.
    largest: f64,
    /// The largest `|y'|` within the step.
    fastest: f64,
}

impl Excursion {
    /// The bounds for all time ahead: `R`, `-R`, `R`, `w0 R` (a few operations: tried
    /// first).
    #[inline]
    fn ever(r: f64, o: &crate::model::formulas::Oscillator) -> Excursion {
        Excursion {
            amplitude: r,
            highest: r,
            lowest: -r,
            largest: r,
            fastest: o.natural_frequency * r,
        }
    }

    /// The bounds within a step of `h` (tried when those for all time fail).
    #[inline]
    fn within(y: f64, v: f64, r: f64, o: &crate::model::formulas::Oscillator, h: f64) -> Excursion {
        let w2r = o.natural_frequency * o.natural_frequency * r;
        let curvature = 0.5 * w2r * h * h;
        // f64::min returns the other operand for a NaN: callers refuse a non-finite R.
        Excursion {
            amplitude: r,
            highest: r.min(y + v.max(0.0) * h + curvature),
            lowest: (-r).max(y + v.min(0.0) * h - curvature),
            largest: r.min(y.abs() + v.abs() * h + curvature),
            fastest: (o.natural_frequency * r).min(v.abs() + w2r * h),
        }
    }
}

/// An oscillator's amplitude bound: `|y(t)| <= R` for every t >= 0 (and `|y'| <= w0 R`),
/// given `1 / w_d` (a bound: its rounding is far inside the callers' 1e-9 margins).
#[inline]
fn amplitude(
    y: f64,
    v: f64,
    o: &crate::model::formulas::Oscillator,
    inverse_damped_frequency: f64,
) -> f64 {
    let q = (v + o.decay_rate * y) * inverse_damped_frequency;
    // Not the plain sqrt(y^2 + q^2): at depths near 1e-160 m its squares underflow, R
    // comes out too small, and a step past a separation was "proved" free of events.
    crate::model::signal::norm(y, q)
}

/// Both oscillators' maps for `h`, from the per-instance cache (computed when `h` changes).
#[inline]
fn cached_maps(model: &mut ContactModel, h: f64) -> ([f64; 4], [f64; 4]) {
    if model.exact.cache.h != h {
        refresh_maps(model, h);
    }
    (model.exact.cache.normal, model.exact.cache.tangential)
}

/// Fills the cache of `cached_maps` for `h` (out of line: once per step size).
#[cold]
#[inline(never)]
fn refresh_maps(model: &mut ContactModel, h: f64) {
    let p = &mut model.exact.cache;
    p.h = h;
    p.normal = oscillator_map(&model.contact.dynamics.normal, h);
    p.tangential = oscillator_map(&model.contact.dynamics.tangential, h);
    p.normal_integrals = integrals_map(&model.contact.dynamics.normal, &p.normal, h);
}

/// The integrals over `h` of an oscillator's deviation, `int y` and `int int y`, as linear
/// maps of `(y0, v0)` (`[c0, c1, d0, d1]`: `int y = c0 y0 + c1 v0`, `int int y = d0 y0 +
/// d1 v0`), from its map `p` over `h` and its equation `y'' + 2 b y' + w0^2 y = 0`:
/// `int y = -((v_h - v0) + 2 b (y_h - y0)) / w0^2`,
/// `int int y = -((y_h - y0) - v0 h + 2 b (int y - y0 h)) / w0^2`.
pub fn integrals_map(osc: &crate::model::formulas::Oscillator, p: &[f64; 4], h: f64) -> [f64; 4] {
    let (b2, w2) = (
        2.0 * osc.decay_rate,
        osc.natural_frequency * osc.natural_frequency,
    );
    let c0 = -(p[2] + b2 * (p[0] - 1.0)) / w2;
    let c1 = -((p[3] - 1.0) + b2 * p[1]) / w2;
    let d0 = -((p[0] - 1.0) + b2 * (c0 - h)) / w2;
    let d1 = -((p[1] - h) + b2 * c1) / w2;
    [c0, c1, d0, d1]
}

/// A slipping step that no event can interrupt. In slip the spring sits on the cap and
/// `v1(t) = v1 + a1 t + q int_0^t x3`, `q = sign mu k_n / m`; the phase ends when
/// `sign v1 + (mu k_n / k_t) x3'` reaches 0. With the normal deviation within its
/// amplitude `R_n` (its rate within `w0 R_n`), that function stays above
/// `sign v1 + h min(0, sign a1 + sign q x3_eq - |q| R_n) - (mu k_n / k_t) w0 R_n`; when
/// that is positive (margin 1e-9) and the contact is held (by the bounds for all time,
/// or else by those within the step, `Excursion::within`), the step is the closed form:
/// the normal map, and the integrals of its deviation (`integrals_map`, cached with the
/// map for the step size). An accelerating slide's proof for all time is carried to the
/// next steps (`CarriedProof`, as in `stick_step`; see `prove_slip`).
#[inline]
fn slip_step(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    slip_cached(model, h, force) || slip_step_proving(model, h, force)
}

/// `slip_step`'s common case: force, maps and a carried proof all as the last step left
/// them. It makes no call, so no value is kept in memory around one.
#[inline(always)]
fn slip_cached(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    if !slip_allowed(model) {
        return false;
    }
    let (p, s) = (&model.exact.cache, &model.state);
    let start = [
        s.position[1],
        s.velocity[1],
        s.velocity[0],
        s.slip_direction * h,
    ];
    if cache_holds(p, force, h)
        && p.slip_proof.remaining > 0
        && same_start(p.slip_proof.from, start)
    {
        let remaining = p.slip_proof.remaining - 1;
        return slip_advance(model, h, force, remaining);
    }
    false
}

/// A fast slip step needs the slip phase and a finite friction cap (`abs() < inf`:
/// `is_finite` in fewer instructions).
#[inline(always)]
fn slip_allowed(model: &ContactModel) -> bool {
    model.state.phase == Phase::Slip && model.dynamics.friction.abs() < f64::INFINITY
}

/// Whether the cache was made for this force and step size.
#[inline(always)]
fn cache_holds(p: &StickPropagator, force: [f64; 2], h: f64) -> bool {
    // `&`, not `&&`: one branch for the three comparisons.
    (p.force.force[0] == force[0]) & (p.force.force[1] == force[1]) & (p.h == h)
}

/// Whether a carried proof's state is `start`, as `==` on the arrays, in one branch.
#[inline(always)]
fn same_start(from: [f64; 4], start: [f64; 4]) -> bool {
    (from[0] == start[0]) & (from[1] == start[1]) & (from[2] == start[2]) & (from[3] == start[3])
}

/// `slip_step` when the force's terms or the maps are to be computed or a proof made.
#[inline(never)]
fn slip_step_proving(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    if !slip_allowed(model) {
        return false;
    }
    let Some(terms) = cached_force_terms(model, force) else {
        return false;
    };
    let s = &model.state;
    let (y0, v0) = (s.position[1] - terms.normal_equilibrium, s.velocity[1]);
    // The direction rides on h's sign: a proof holds for one step size and direction.
    let start = [
        s.position[1],
        s.velocity[1],
        s.velocity[0],
        s.slip_direction * h,
    ];
    let proof = model.exact.cache.slip_proof;
    let Some(remaining) = proof.carry_or_prove(start, || prove_slip(model, h, [y0, v0])) else {
        return false;
    };
    cached_maps(model, h);
    slip_advance(model, h, force, remaining)
}

/// The closed-form slip step from the caches (fresh for `force` and `h`), and the proof
/// left for `remaining` more steps.
#[inline(always)]
fn slip_advance(model: &mut ContactModel, h: f64, force: [f64; 2], remaining: u32) -> bool {
    let (p, s) = (&model.exact.cache, &model.state);
    let terms = &p.force;
    let x3_eq = terms.normal_equilibrium;
    let (y0, v0) = (s.position[1] - x3_eq, s.velocity[1]);
    let sign = s.slip_direction;
    let pn = p.normal;
    let [c0, c1, d0, d1] = p.normal_integrals;
    let a = terms.acceleration;
    let q = sign * terms.cap_acceleration;
    let y_h = pn[0] * y0 + pn[1] * v0;
    let v_h = pn[2] * y0 + pn[3] * v0;
    let int_y = c0 * y0 + c1 * v0;
    let int_int_y = d0 * y0 + d1 * v0;
    let x3 = x3_eq + y_h;
    let v1 = s.velocity[0] + a[0] * h + q * (x3_eq * h + int_y);
    let x1 = s.position[0]
        + s.velocity[0] * h
        + 0.5 * a[0] * h * h
        + q * (0.5 * x3_eq * h * h + int_int_y);
    let work =
        s.external_work + (force[0] * (x1 - s.position[0]) + force[1] * (x3 - s.position[1]));
    let spring = -sign * terms.cap_ratio * x3;
    if !commit(model, h, [x1, x3], [v1, v_h], spring, work) {
        return false;
    }
    model.exact.cache.slip_proof = CarriedProof {
        remaining,
        from: [x3, v_h, v1, sign * h],
    };
    true
}

/// The proof of `slip_step` for the normal deviation `[y, y']` from its equilibrium:
/// `None` if an event may occur within the step of `h`, else whether it holds for all time
/// ahead with twice the margin (and may be carried to the next steps). For all time: when
/// the slide accelerates whatever the normal deviation (`sign a1 + sign q x3_eq - |q| R_n
/// > 0`), `sign v1` only grows along the exact motion and `R_n` only decays, so the bound
/// `sign v1 - (mu k_n / k_t) w0 R_n` and the contact's hold, proved once, hold for every
/// later state; the rounding of the carried steps is bounded as in `CarriedProof`, and the
/// acceleration is required to clear zero by the margin too. Out of line: a carried proof
/// skips it.
#[inline(never)]
fn prove_slip(model: &ContactModel, h: f64, [y0, v0]: [f64; 2]) -> Option<bool> {
    // The cache is fresh (`cached_force_terms`); read there, the caller's copy of the
    // terms needs no place in memory.
    let terms = &model.exact.cache.force;
    let d = &model.dynamics;
    let s = &model.state;
    let n = &d.normal;
    let a = terms.acceleration;
    let w0 = n.natural_frequency;
    let x3_eq = terms.normal_equilibrium;
    let inverse_n = terms.inverse_damped_frequency[0];
    let r_n = amplitude(y0, v0, n, inverse_n);
    if !r_n.is_finite() {
        return None;
    }
    let sign = s.slip_direction;
    let q = sign * terms.cap_acceleration;
    let ratio = terms.cap_ratio;
    // What the drift of `sign v1` is made of, the scale its sign is judged against.
    let drift_scale = a[0].abs() + (q * x3_eq).abs() + q.abs() * r_n;
    let scale = s.velocity[0].abs() + h * drift_scale + ratio * w0 * r_n;
    let drift = |e_n: &Excursion| sign * a[0] + sign * q * x3_eq - q.abs() * e_n.largest;
    let event_free = |e_n: &Excursion, margin: f64| {
        let g_min = sign * s.velocity[0] + h * drift(e_n).min(0.0) - ratio * e_n.fastest;
        contact_held(d, x3_eq, e_n, margin).is_some() && g_min > margin * scale && g_min.is_finite()
    };
    let ever = Excursion::ever(r_n, n);
    let accelerating = drift(&ever) > 2.0 * MARGIN * drift_scale;
    if accelerating && event_free(&ever, 2.0 * MARGIN) {
        return Some(w0 * inverse_n <= 1e3);
    }
    (event_free(&ever, MARGIN) || event_free(&Excursion::within(y0, v0, r_n, n, h), MARGIN))
        .then_some(false)
}

/// Writes a fast step's result when the model's finiteness check would accept it at
/// once (every value below the finite limit, where each term of the energy is finite;
/// checked here on their sum); `false` leaves the state as it was, and the general path
/// then takes the step (and refuses it if it overflows). So a fast step needs no copy of
/// the state to undo.
#[inline(always)]
fn commit(
    model: &mut ContactModel,
    h: f64,
    position: [f64; 2],
    velocity: [f64; 2],
    spring: f64,
    work: f64,
) -> bool {
    // The sum below the limit puts each value below it (the sum is stricter, and a NaN
    // or infinity fails it): one comparison for five. A state refused here only by the
    // sum, absurdly near the limit, is the general path's to step.
    let l = model.finite_limit;
    let sum = (position[0].abs() + position[1].abs())
        + (velocity[0].abs() + velocity[1].abs())
        + spring.abs();
    let within = sum < l && work.abs() < f64::MAX / 8.0;
    if !within {
        return false;
    }
    let s = &mut model.state;
    s.position = position;
    s.velocity = velocity;
    s.spring_elongation = spring;
    s.external_work = work;
    s.time += h;
    true
}

/// The 2x2 map of a damped oscillator's (deviation, rate) over `h`:
/// `y(h) = e^{-bh} [y0 (cos wh + b sin(wh)/w) + v0 sin(wh)/w]`,
/// `v(h) = e^{-bh} [-y0 w0^2 sin(wh)/w + v0 (cos wh - b sin(wh)/w)]`.
pub fn oscillator_map(osc: &crate::model::formulas::Oscillator, h: f64) -> [f64; 4] {
    let (b, w, w0) = (osc.decay_rate, osc.damped_frequency, osc.natural_frequency);
    let e = (-b * h).exp();
    let (sin, cos) = (w * h).sin_cos();
    let es = e * sin / w;
    [e * cos + b * es, es, -w0 * w0 * es, e * cos - b * es]
}

/// The proof of stick the next fast step may reuse (for tests and diagnostics).
pub fn stick_proof(model: &ContactModel) -> CarriedProof {
    model.exact.cache.proof
}

/// The proof of slip the next fast step may reuse (for tests and diagnostics).
pub fn slip_proof(model: &ContactModel) -> CarriedProof {
    model.exact.cache.slip_proof
}

/// The force's terms, from the per-instance cache (computed when the force changes);
/// `None` for a non-finite force (never cached, so a cached force is a finite one).
#[inline]
fn cached_force_terms(model: &mut ContactModel, force: [f64; 2]) -> Option<ForceTerms> {
    let cached = model.exact.cache.force.force;
    if cached[0] != force[0] || cached[1] != force[1] {
        if !(is_finite(force[0]) && is_finite(force[1])) {
            return None;
        }
        // The proofs were made under the old force.
        model.exact.cache.proof.remaining = 0;
        model.exact.cache.slip_proof.remaining = 0;
        let d = &model.dynamics;
        let a = d.acceleration(force);
        let (n, t) = (&d.normal, &d.tangential);
        model.exact.cache.force = ForceTerms {
            force,
            acceleration: a,
            normal_equilibrium: a[1] / (n.natural_frequency * n.natural_frequency),
            spring_equilibrium: a[0] / (t.natural_frequency * t.natural_frequency),
            cap_ratio: ratio(d),
            cap_acceleration: d.friction * d.normal_stiffness / d.mass,
            inverse_damped_frequency: [1.0 / n.damped_frequency, 1.0 / t.damped_frequency],
        };
    }
    Some(model.exact.cache.force)
}

/// A sticking step that no event can interrupt, proved from the closed form: each
/// oscillator's deviation from its equilibrium stays within its amplitude
/// `R = sqrt(y0^2 + ((v0 + b y0)/w)^2)` (its rate within `w0 R`) for every t >= 0, so
/// the depth stays above `-(x3_eq + R_n)`, the normal force above
/// `k_n (-(x3_eq + R_n)) - eta_n w0_n R_n`, and the spring force below
/// `k_t (|s_eq| + R_t)`; when those bounds for all time fail (mid-impact, or a spring
/// loading from slack), the tighter ones within the step (`Excursion::within`: the
/// spring within `s_eq + [lowest, highest]`) are tried. With the contact and the cap
/// held by either, with a relative margin of 1e-9, the step is the closed form itself:
/// a 2x2 map per oscillator, cached for the step size. A proof for all time with twice
/// that margin is carried to the next steps (`CarriedProof`). `true` when the step was
/// taken.
#[inline]
fn stick_step(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    stick_cached(model, h, force) || stick_step_proving(model, h, force)
}

/// `stick_step`'s common case, as `slip_cached`: everything cached, no call.
#[inline(always)]
fn stick_cached(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    if model.state.phase != Phase::Stick {
        return false;
    }
    let (p, s) = (&model.exact.cache, &model.state);
    let start = [
        s.position[1],
        s.velocity[1],
        s.spring_elongation,
        s.velocity[0],
    ];
    if cache_holds(p, force, h) && p.proof.remaining > 0 && same_start(p.proof.from, start) {
        let remaining = p.proof.remaining - 1;
        return stick_advance(model, h, force, remaining);
    }
    false
}

/// `stick_step` when the force's terms or the maps are to be computed or a proof made.
#[inline(never)]
fn stick_step_proving(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    if model.state.phase != Phase::Stick {
        return false;
    }
    let Some(terms) = cached_force_terms(model, force) else {
        return false;
    };
    let s = &model.state;
    let (y, vy) = (s.position[1] - terms.normal_equilibrium, s.velocity[1]);
    let (u, vu) = (
        s.spring_elongation - terms.spring_equilibrium,
        s.velocity[0],
    );
    let proof = model.exact.cache.proof;
    let start = [
        s.position[1],
        s.velocity[1],
        s.spring_elongation,
        s.velocity[0],
    ];
    let Some(remaining) = proof.carry_or_prove(start, || prove_stick(model, h, [y, vy, u, vu]))
    else {
        return false;
    };
    cached_maps(model, h);
    stick_advance(model, h, force, remaining)
}

/// The closed-form sticking step from the caches (fresh for `force` and `h`), and the
/// proof left for `remaining` more steps.
#[inline(always)]
fn stick_advance(model: &mut ContactModel, h: f64, force: [f64; 2], remaining: u32) -> bool {
    let (p, s) = (&model.exact.cache, &model.state);
    let (x3_eq, s_eq) = (p.force.normal_equilibrium, p.force.spring_equilibrium);
    let (y, vy) = (s.position[1] - x3_eq, s.velocity[1]);
    let (u, vu) = (s.spring_elongation - s_eq, s.velocity[0]);
    let (pn, pt) = (p.normal, p.tangential);
    let x3 = x3_eq + (pn[0] * y + pn[1] * vy);
    let v3 = pn[2] * y + pn[3] * vy;
    let spring = s_eq + (pt[0] * u + pt[1] * vu);
    let v1 = pt[2] * u + pt[3] * vu;
    // As the general path does: x1 is its offset from the spring plus the spring.
    let x1 = (s.position[0] - s.spring_elongation) + spring;
    let work =
        s.external_work + (force[0] * (x1 - s.position[0]) + force[1] * (x3 - s.position[1]));
    if !commit(model, h, [x1, x3], [v1, v3], spring, work) {
        return false;
    }
    model.exact.cache.proof = CarriedProof {
        remaining,
        from: [x3, v3, spring, v1],
    };
    true
}

/// The proof of `stick_step` for the deviations `[y, y', u, u']` from the equilibria:
/// `None` if an event may occur within the step of `h`, else whether the proof holds for
/// all time ahead with twice the margin (and may be carried to the next steps).
#[inline]
fn prove_stick(model: &ContactModel, h: f64, [y, vy, u, vu]: [f64; 4]) -> Option<bool> {
    // As in `prove_slip`: the terms from the fresh cache.
    let terms = &model.exact.cache.force;
    let d = &model.dynamics;
    let (n, t) = (&d.normal, &d.tangential);
    let (x3_eq, s_eq) = (terms.normal_equilibrium, terms.spring_equilibrium);
    let [inverse_n, inverse_t] = terms.inverse_damped_frequency;
    let (r_n, r_t) = (
        amplitude(y, vy, n, inverse_n),
        amplitude(u, vu, t, inverse_t),
    );
    if !(r_n.is_finite() && r_t.is_finite()) {
        return None;
    }
    let event_free = |e_n: &Excursion, e_t: &Excursion, margin: f64| {
        let Some(depth_min) = contact_held(d, x3_eq, e_n, margin) else {
            return false;
        };
        // phi = 90 deg: no cap, no slip event (as in the general path).
        !d.friction.is_finite() || {
            // The spring is s_eq + u with u within [lowest, highest].
            let elongation = (s_eq + e_t.highest).abs().max((s_eq + e_t.lowest).abs());
            let spring = d.tangential_stiffness * elongation;
            let cap = d.friction * d.normal_stiffness * depth_min;
            cap - spring > margin * (cap.abs() + spring)
        }
    };
    // The bounds within the step are tighter than those for all time, so trying the
    // latter with twice the margin first loses no step.
    if event_free(
        &Excursion::ever(r_n, n),
        &Excursion::ever(r_t, t),
        2.0 * MARGIN,
    ) {
        let rounding_bounded =
            n.natural_frequency * inverse_n <= 1e3 && t.natural_frequency * inverse_t <= 1e3;
        return Some(rounding_bounded);
    }
    event_free(
        &Excursion::within(y, vy, r_n, n, h),
        &Excursion::within(u, vu, r_t, t, h),
        MARGIN,
    )
    .then_some(false)
}

/// The common case of a step in flight with no touch-down in it, without building the
/// general phase machinery: `true` when the whole step was taken.
#[inline]
fn free_flight(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    free_flight_cached(model, h, force) || free_flight_checking(model, h, force)
}

/// `free_flight`'s common case, as `slip_cached`: the force's terms cached and the plane
/// clear of the step by the cheap test, with no call.
#[inline(always)]
fn free_flight_cached(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    if !flight_allowed(model) {
        return false;
    }
    let [x3, v3] = [model.state.position[1], model.state.velocity[1]];
    let cached = &model.exact.cache.force;
    if (cached.force[0] == force[0]) & (cached.force[1] == force[1]) {
        let a = cached.acceleration;
        let dx = flight_displacement(&model.state, a, h);
        if clear_of_plane(x3, v3, a, dx) {
            return flight_advance(model, h, force, a, dx);
        }
    }
    false
}

/// A fast flight step needs flight, and under the force-zero end of contact a mass not
/// below the plane.
#[inline(always)]
fn flight_allowed(model: &ContactModel) -> bool {
    model.state.phase == Phase::Flight
        && !(model.state.position[1] < 0.0
            && model.dynamics.separation == crate::model::params::Separation::Force)
}

/// `free_flight` when the force's terms are to be computed or the closed form asked
/// whether the mass touches down within the step.
#[inline(never)]
fn free_flight_checking(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    if !flight_allowed(model) {
        return false;
    }
    let [x3, v3] = [model.state.position[1], model.state.velocity[1]];
    let Some(terms) = cached_force_terms(model, force) else {
        return false;
    };
    let a = terms.acceleration;
    let dx = flight_displacement(&model.state, a, h);
    if !clear_of_plane(x3, v3, a, dx) {
        let height = crate::model::signal::Signal::quadratic(x3, v3, 0.5 * a[1]);
        if height.heading() < 0.0 || height.first_crossing(0.0, h).is_some() {
            return false;
        }
    }
    flight_advance(model, h, force, a, dx)
}

/// The displacement over a flight step of `h` under the acceleration `a`.
#[inline(always)]
fn flight_displacement(s: &crate::model::state::State, a: [f64; 2], h: f64) -> [f64; 2] {
    [
        h * (s.velocity[0] + 0.5 * a[0] * h),
        h * (s.velocity[1] + 0.5 * a[1] * h),
    ]
}

/// Above the plane at both ends of the step, and the height concave or rising: its
/// minimum over the step is at an end, so no touch-down (else ask the closed form).
#[inline(always)]
fn clear_of_plane(x3: f64, v3: f64, a: [f64; 2], dx: [f64; 2]) -> bool {
    x3 > 0.0 && x3 + dx[1] > 0.0 && (a[1] <= 0.0 || v3 >= 0.0)
}

/// Commits the flight step of displacement `dx`.
#[inline(always)]
fn flight_advance(
    model: &mut ContactModel,
    h: f64,
    force: [f64; 2],
    a: [f64; 2],
    dx: [f64; 2],
) -> bool {
    let s = &model.state;
    let work = s.external_work + (force[0] * dx[0] + force[1] * dx[1]);
    let position = [s.position[0] + dx[0], s.position[1] + dx[1]];
    let velocity = [s.velocity[0] + a[0] * h, s.velocity[1] + a[1] * h];
    let spring = s.spring_elongation;
    commit(model, h, position, velocity, spring, work)
}

/// A sticking contact exactly at its static equilibrium under this force stays there:
/// the closed form would give the same state bit for bit, so only time moves.
#[inline]
fn at_rest(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    let v = model.state.velocity;
    if model.state.phase != Phase::Stick || v[0] != 0.0 || v[1] != 0.0 {
        return false;
    }
    cached_force_terms(model, force).is_some() && at_rest_cached(model, h, force)
}

/// `at_rest` with the force's terms cached (else `false`): no call.
#[inline(always)]
fn at_rest_cached(model: &mut ContactModel, h: f64, force: [f64; 2]) -> bool {
    let v = model.state.velocity;
    let terms = &model.exact.cache.force;
    if model.state.phase != Phase::Stick
        || v[0] != 0.0
        || v[1] != 0.0
        || terms.force[0] != force[0]
        || terms.force[1] != force[1]
    {
        return false;
    }
    let d = &model.contact.dynamics;
    let s = &mut model.contact.state;
    let resting = s.position[1] == terms.normal_equilibrium
        && s.spring_elongation == terms.spring_equilibrium;
    // Pressed into the plane and strictly under the friction cap (as the event functions
    // would find at t = 0), so no event can occur.
    let depth = -s.position[1];
    let held = depth > 0.0
        && d.tangential_stiffness * s.spring_elongation.abs()
            < d.friction * d.normal_stiffness * depth
        && d.normal_stiffness * depth > 0.0;
    if !(resting && held) {
        return false;
    }
    s.time += h;
    true
}
