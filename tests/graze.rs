//! The zeta_t = 0 graze: a mass that slides to rest on a slope with an undamped tangential
//! spring oscillates with its peak spring force on the friction cap, touching it once a
//! period without passing it. Condition (A) slips only above the cap, so a touch is no
//! event: the stick/slip events are counted against an oracle written here (the undamped
//! oscillation's closed form from the instant the mass sticks), and the motion is checked
//! against the same closed form.

use approx::assert_relative_eq;
use point_mass_impact::model::*;

/// The case of the issue: 10 kg, k_t = 3e5 N/m, theta = 0.2 rad, phi = 0.21 rad, starting
/// in contact at x3 = 0 with v = (1, -1) m/s.
fn resting_slide(zeta_t: f64) -> Parameters {
    Parameters {
        mass: 10.0,
        tangential_stiffness: 3e5,
        slope: 0.2,
        friction_angle: 0.21,
        gravity: 9.81,
        tangential_damping_ratio: zeta_t,
        ..Parameters::default()
    }
}

#[derive(Default)]
struct Log {
    stick_slip: Vec<(f64, &'static str)>,
    others: usize,
}

fn run(params: Parameters, duration: f64, steps: usize) -> (ContactModel, Log) {
    let mut model = ContactModel::new(params, [0.0, 0.0], [1.0, -1.0]).unwrap();
    let mut log = Log::default();
    for _ in 0..steps {
        model
            .advance(duration / steps as f64, [0.0, 0.0], &mut |e| match e {
                Event::StickToSlip { time, .. } => log.stick_slip.push((*time, "slip")),
                Event::SlipToStick { time } => log.stick_slip.push((*time, "stick")),
                Event::AtCap { time, .. } => log.stick_slip.push((*time, "at_cap")),
                _ => log.others += 1,
            })
            .unwrap();
    }
    (model, log)
}

/// The oracle: from a sticking state at `t0` with zeta_t = 0, the tangential spring is an
/// undamped oscillator about `s_eq = m a1 / k_t` and the normal one a damped oscillator
/// about `x3_eq = m a3 / k_n`. Returns the state at `t` and the largest spring force over
/// the oscillation (its peak) against the cap at rest.
struct Oracle {
    t0: f64,
    s0: f64,
    x1_offset: f64,
    v1: f64,
    x3: f64,
    v3: f64,
    p: Parameters,
}

impl Oracle {
    fn accelerations(&self) -> (f64, f64) {
        let g = self.p.gravity;
        (g * self.p.slope.sin(), -g * self.p.slope.cos())
    }
    fn state_at(&self, t: f64) -> [f64; 4] {
        let p = &self.p;
        let (a1, a3) = self.accelerations();
        let omega_t = (p.tangential_stiffness / p.mass).sqrt();
        let s_eq = p.mass * a1 / p.tangential_stiffness;
        let tau = t - self.t0;
        let (sn, cs) = (omega_t * tau).sin_cos();
        let s = s_eq + (self.s0 - s_eq) * cs + self.v1 / omega_t * sn;
        let v1 = -(self.s0 - s_eq) * omega_t * sn + self.v1 * cs;
        // Normal: m x3'' + eta_n x3' + k_n x3 = m a3, underdamped.
        let zeta_n = -p.normal_restitution.ln()
            / (std::f64::consts::PI.powi(2) + p.normal_restitution.ln().powi(2)).sqrt();
        let omega_n = (p.normal_stiffness / p.mass).sqrt();
        let (beta, omega_d) = (zeta_n * omega_n, omega_n * (1.0 - zeta_n * zeta_n).sqrt());
        let x3_eq = p.mass * a3 / p.normal_stiffness;
        let (y0, w0) = (self.x3 - x3_eq, self.v3);
        let (sn, cs) = (omega_d * tau).sin_cos();
        let e = (-beta * tau).exp();
        let b = (w0 + beta * y0) / omega_d;
        let x3 = x3_eq + e * (y0 * cs + b * sn);
        let v3 = e * ((-beta * y0 + omega_d * b) * cs + (-omega_d * y0 - beta * b) * sn);
        [self.x1_offset + s, x3, v1, v3]
    }
    /// Peak spring force of the undamped oscillation over the cap at the rest depth.
    fn peak_over_cap(&self) -> f64 {
        let p = &self.p;
        let (a1, a3) = self.accelerations();
        let omega_t = (p.tangential_stiffness / p.mass).sqrt();
        let s_eq = p.mass * a1 / p.tangential_stiffness;
        let amplitude = (self.s0 - s_eq).hypot(self.v1 / omega_t);
        let peak = p.tangential_stiffness * (s_eq.abs() + amplitude);
        let cap = p.friction_angle.tan() * p.mass * (-a3);
        peak / cap
    }
}

#[test]
fn an_undamped_spring_at_rest_touches_the_cap_without_stick_slip_events() {
    let params = resting_slide(0.0);
    // Up to the instant the mass sticks for good.
    let (at_rest, log) = run(params, 8.0, 800);
    let &(t_stick, last) = log.stick_slip.last().unwrap();
    assert_eq!(last, "stick");
    assert!(t_stick < 8.0 && at_rest.state().phase == Phase::Stick);
    // The oracle from that state (advanced to 8 s, still sticking: the closed form holds
    // from any sticking instant).
    let s = at_rest.state();
    let oracle = Oracle {
        t0: s.time,
        s0: s.spring_elongation,
        x1_offset: s.position[0] - s.spring_elongation,
        v1: s.velocity[0],
        x3: s.position[1],
        v3: s.velocity[1],
        p: params,
    };
    // The peak spring force equals the cap to rounding (the mass stuck with the spring on
    // it): a touch, so the oracle has no slip after t_stick.
    let over = oracle.peak_over_cap();
    assert_relative_eq!(over, 1.0, max_relative = 1e-9);
    // The model over 20 s, in 2000 steps and in one: the stick/slip events of the slide,
    // none after the mass stuck.
    for steps in [2000, 1] {
        let (model, log) = run(params, 20.0, steps);
        let after: Vec<_> = log
            .stick_slip
            .iter()
            .filter(|(t, _)| *t > t_stick + 1e-9)
            .collect();
        assert!(
            after.is_empty(),
            "{steps} steps: {} stick/slip events after the mass stuck at {t_stick} s: {:?}",
            after.len(),
            &after[..after.len().min(6)]
        );
        // The same instant however the 20 s are cut (step-size invariance, to 1e-12).
        assert_relative_eq!(
            log.stick_slip.last().unwrap().0,
            t_stick,
            max_relative = 1e-12
        );
        // The motion is the oracle's, to 1e-9 of the oscillation's scale (the normal
        // transient has died out: its scale is the rest depth).
        let expected = oracle.state_at(20.0);
        let s = model.state();
        let got = [s.position[0], s.position[1], s.velocity[0], s.velocity[1]];
        let scales = [1.0, expected[1].abs(), 1e-3, 1e-3];
        for k in 0..4 {
            assert!(
                (got[k] - expected[k]).abs() <= 1e-9 * scales[k],
                "{steps} steps, component {k}: {} against the oracle's {}",
                got[k],
                expected[k]
            );
        }
    }
}

#[test]
fn a_tiny_damping_gives_the_same_events_and_motion() {
    // zeta_t = 1e-12 never reaches the cap again after sticking (its peak decays): the
    // undamped case must give the same event list and, to 1e-9, the same motion.
    let (undamped, log0) = run(resting_slide(0.0), 20.0, 200);
    let (damped, log1) = run(resting_slide(1e-12), 20.0, 200);
    assert_eq!(log0.stick_slip.len(), log1.stick_slip.len());
    for ((t0, k0), (t1, k1)) in log0.stick_slip.iter().zip(&log1.stick_slip) {
        assert_eq!(k0, k1);
        assert_relative_eq!(t0, t1, max_relative = 1e-12);
    }
    let (a, b) = (undamped.state(), damped.state());
    assert_relative_eq!(a.position[0], b.position[0], max_relative = 1e-9);
    assert_relative_eq!(a.velocity[0], b.velocity[0], epsilon = 1e-9);
}

#[test]
fn a_real_crossing_of_the_cap_is_still_a_slip() {
    // A steep impact that sticks, then slips as the cap falls with the normal force at the
    // end of contact: the spring force crosses the cap with a clear slope, an event.
    let params = Parameters {
        friction_angle: 0.5,
        tangential_damping_ratio: 0.0,
        ..Parameters::default()
    };
    let mut model = ContactModel::new(params, [0.0, 1e-3], [1.0, -8.66]).unwrap();
    let mut events = Vec::new();
    model
        .advance(0.01, [0.0, 0.0], &mut |e| events.push(*e))
        .unwrap();
    let touchdown = events
        .iter()
        .position(|e| matches!(e, Event::Touchdown { .. }))
        .expect("a touch-down");
    let slip = events
        .iter()
        .position(|e| matches!(e, Event::StickToSlip { .. }))
        .expect("a stick-to-slip event");
    assert!(slip > touchdown, "{events:?}");
    assert_eq!(model.state().impact_count, 1);
}
