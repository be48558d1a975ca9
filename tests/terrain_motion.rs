//! The motion of a rock down a slope profile (issue 23, core layer:
//! `model::terrain::rockfall`): a one-segment profile against the plane model bit for bit,
//! the energy balance over random profiles, step-size invariance, a convex fly-off and a
//! concave corner against an independent RK4 oracle, station crossings in flight against
//! the parabola's closed form, the run's ends (leaving the profile, rest), early return,
//! and bad inputs.

use approx::assert_relative_eq;
use point_mass_impact::fmi::terrain_file;
use point_mass_impact::model::terrain::Terrain;
use point_mass_impact::model::terrain::rockfall::Rockfall;
use point_mass_impact::model::terrain::rockfall_error::RockfallError;
use point_mass_impact::model::terrain::rockfall_event::{
    RestCause, RockfallEvent, RockfallStop, VertexCrossing,
};
use point_mass_impact::model::terrain::rockfall_settings::RockfallSettings;
use point_mass_impact::model::terrain::segment_frame::VertexKind;
use point_mass_impact::model::{ContactModel, Integrator, Parameters};

const HEADER: &str = "name, k_n[N/m], k_t[N/m], R_en, normal_damping, zeta_t, tangential_damping, R_et_target, phi[deg], separation";

/// A terrain from material rows (`HEADER`'s columns) and vertices `(x, z, material)`
/// (the last vertex's material ignored), through the terrain file reader.
fn terrain(materials: &[&str], vertices: &[(f64, f64, &str)]) -> Terrain {
    let mut text = format!("[materials]\n{HEADER}\n");
    for m in materials {
        text += m;
        text += "\n";
    }
    text += "[profile]\nx[m], z[m], material\n";
    for (i, (x, z, m)) in vertices.iter().enumerate() {
        let m = if i + 1 == vertices.len() { "" } else { m };
        text += &format!("{x:?}, {z:?}, {m}\n");
    }
    terrain_file::from_text("test.csv", &text).expect("a valid terrain")
}

/// Gravity on, the paper's mass and stiffness otherwise; slope 0 (the segments give it).
fn base(mass: f64) -> Parameters {
    Parameters {
        mass,
        gravity: 9.81,
        ..Parameters::default()
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Steps `rock` `steps` times by `h` under `force`, collecting the events.
fn run(rock: &mut Rockfall, h: f64, steps: usize, force: [f64; 2]) -> Vec<RockfallEvent> {
    let mut events = Vec::new();
    for _ in 0..steps {
        rock.advance(h, force, &mut |e| events.push(*e))
            .expect("the step succeeds");
    }
    events
}

// ---------------------------------------------------------------------------------------
// A one-segment profile is today's plane, bit for bit.
// ---------------------------------------------------------------------------------------

/// One case of the bit-for-bit comparison.
struct PlaneCase {
    angle_deg: f64,
    material: &'static str,
    integrator: Integrator,
    /// Local start velocity `(v1, v3)`; the start is the segment's first vertex.
    velocity: [f64; 2],
    force: [f64; 2],
}

/// Steps a rock on a one-segment profile and the plane model built from the same local
/// start side by side, comparing the model's state in the segment frame after every
/// step with `assert_eq!` on f64, until the rock's first separation (after it the rock
/// flies on the global parabola, the plane model on its own: the flight is a different
/// closed form, equal only to rounding) or its rest (after it the rock is held).
/// Returns the steps compared.
fn compare_with_plane(case: &PlaneCase, steps: usize) -> usize {
    let a = case.angle_deg.to_radians();
    let end = if case.angle_deg.abs() == 90.0 {
        [0.0, 100.0 * a.sin()]
    } else {
        [100.0, 100.0 * a.tan()]
    };
    let t = terrain(&[case.material], &[(0.0, 0.0, "m"), (end[0], end[1], "")]);
    let segment = t.profile().segments()[0];
    let params = Parameters {
        integrator: case.integrator,
        ..base(2.0)
    };
    let material = t.material_of(0).applied_to(&params);
    // The rock starts on the first vertex, exactly on the line: its local start is
    // (0, 0) with the velocity turned into the global frame (which rounds); the plane
    // model is given the rock's own local velocity, computed as the documented frame
    // does it (t . v, n . v), so that both start from the same numbers.
    let (tn, nn) = (segment.tangent, segment.normal);
    let global_velocity = [
        case.velocity[0] * tn[0] + case.velocity[1] * nn[0],
        case.velocity[0] * tn[1] + case.velocity[1] * nn[1],
    ];
    let local_velocity = [dot(tn, global_velocity), dot(nn, global_velocity)];
    let vertical = segment.is_vertical();
    let (plane_params, weight) = if vertical {
        let w = [0.0, -params.mass * params.gravity];
        let p = Parameters {
            slope: 0.0,
            gravity: 0.0,
            ..material
        };
        (p, [dot(tn, w), dot(nn, w)])
    } else {
        let p = Parameters {
            slope: -segment.angle,
            ..material
        };
        (p, [0.0, 0.0])
    };
    let local_force = [dot(tn, case.force), dot(nn, case.force)];
    let plane_force = [local_force[0] + weight[0], local_force[1] + weight[1]];
    let mut plane = ContactModel::new(plane_params, [0.0, 0.0], local_velocity).unwrap();
    // Rest is not looked for (a rest speed whose energy underflows to 0): a sticking rock
    // would be held within 300 steps, ending the comparison.
    let settings = RockfallSettings {
        rest_speed: 1e-200,
        ..RockfallSettings::default()
    };
    let mut rock =
        Rockfall::with_settings(t, params, settings, [0.0, 0.0], global_velocity).unwrap();
    let h = 1e-3;
    for step in 0..steps {
        let mut separated = false;
        rock.advance(h, case.force, &mut |e| {
            separated |= matches!(e, RockfallEvent::Separation { .. })
        })
        .unwrap();
        plane.advance(h, plane_force, &mut |_| {}).unwrap();
        if separated || rock.stopped() {
            return step;
        }
        let Some(model) = rock.contact_model() else {
            panic!(
                "step {step}: {:?} {:?} {:?}",
                rock.mode(),
                rock.position(),
                plane.state()
            );
        };
        let (r, p) = (model.state(), plane.state());
        assert_eq!(r.position, p.position, "step {step}");
        assert_eq!(r.velocity, p.velocity, "step {step}");
        assert_eq!(r.phase, p.phase, "step {step}");
        assert_eq!(r.spring_elongation, p.spring_elongation, "step {step}");
        assert_eq!(r.external_work, p.external_work, "step {step}");
        assert_eq!(model.energy(), plane.energy(), "step {step}");
        assert_eq!(rock.dissipated_energy(), plane.energy_dissipated());
        assert_eq!(rock.segment(), Some(0));
    }
    steps
}

#[test]
fn a_one_segment_profile_is_the_plane_bit_for_bit() {
    const SLIDING: &str = "m, 1e6, 1e6, 0.4, restitution, 0.15, given, 0, 20, overlap";
    const STICKY: &str = "m, 1e6, 5e5, 0.3, restitution, 0.2, equal_to_normal, 0, 60, overlap";
    const TARGET: &str = "m, 2e7, 2e6, 0.3, restitution, 0.15, target_R_et, 0.2, 35, overlap";
    const PER_IMPACT: &str =
        "m, 1e6, 1e6, 0.3, restitution, 0.15, rigid_body_per_impact, 0, 30, force";
    const FORCE: &str = "m, 1e6, 1e6, 0.6, eq1, 0.1, given, 0, 25, force";
    let mut compared = 0;
    for integrator in [Integrator::Exact, Integrator::CentralDifference] {
        let cases = [
            (0.0, SLIDING, [3.0, 0.0], [0.0, 0.0]),
            (-30.0, SLIDING, [2.0, 0.0], [3.0, -5.0]),
            (-15.0, STICKY, [0.5, 0.0], [0.0, 0.0]),
            (10.0, TARGET, [1.0, 0.0], [1.0, 2.0]),
            (-25.0, PER_IMPACT, [3.0, 0.0], [0.0, 0.0]),
            (-40.0, FORCE, [0.0, 0.0], [0.0, -3.0]),
            // A vertical face, dropping with x: gravity is tangential and given to the
            // model as a force; the rock is pressed against the face by the force.
            (-90.0, SLIDING, [0.0, 0.0], [-30.0, 0.0]),
        ];
        for (angle_deg, material, velocity, force) in cases {
            let case = PlaneCase {
                angle_deg,
                material,
                integrator,
                velocity,
                force,
            };
            let steps = compare_with_plane(&case, 300);
            // These starts press into the plane and stay in contact: a separation within
            // the 300 steps would leave the comparison short.
            assert_eq!(steps, 300, "{angle_deg} deg, {material}, {integrator:?}");
            compared += steps;
        }
    }
    assert_eq!(compared, 14 * 300);
}

// ---------------------------------------------------------------------------------------
// Energy over random profiles and starts.
// ---------------------------------------------------------------------------------------

/// xorshift64*: a small seeded generator (no crate needed).
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.uniform(lo.ln(), hi.ln()).exp()
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A random material row named `name`.
fn random_material(random: &mut Random, name: &str) -> String {
    let k_n = random.log_uniform(1e5, 1e7);
    let k_t = k_n * random.uniform(0.1, 1.0);
    let damping = ["restitution", "eq1"][random.below(2)];
    let rule = ["given", "equal_to_normal", "rigid_body_per_impact"][random.below(3)];
    let separation = ["overlap", "force"][random.below(2)];
    format!(
        "{name}, {k_n:?}, {k_t:?}, {:?}, {damping}, {:?}, {rule}, 0, {:?}, {separation}",
        random.uniform(0.2, 0.8),
        random.uniform(0.0, 0.6),
        random.uniform(15.0, 50.0)
    )
}

/// Random vertices: slopes from -60 to +25 degrees, now and then a vertical face.
fn random_vertices(random: &mut Random, materials: usize) -> Vec<(f64, f64, String)> {
    let n = 3 + random.below(6);
    let mut v = vec![(0.0, random.uniform(20.0, 60.0))];
    let mut face = false;
    for _ in 1..n {
        let (x, z) = *v.last().unwrap();
        if !face && random.uniform(0.0, 1.0) < 0.12 {
            let dz = random.uniform(1.0, 5.0) * if random.below(2) == 0 { 1.0 } else { -1.0 };
            v.push((x, z + dz));
            face = true;
        } else {
            let dx = random.uniform(2.0, 15.0);
            let angle = random.uniform(-60.0f64, 25.0).to_radians();
            v.push((x + dx, z + dx * angle.tan()));
            face = false;
        }
    }
    v.into_iter()
        .map(|(x, z)| (x, z, format!("m{}", random.below(materials))))
        .collect()
}

/// The distance of `p` below the profile (0 on or above it, or outside its `x` range).
fn depth_below(t: &Terrain, p: [f64; 2]) -> f64 {
    let profile = t.profile();
    let Some(ground) = profile.ground_height(p[0]) else {
        return 0.0;
    };
    let below = profile.vertices().windows(2).any(|w| {
        // Strictly inside a non-vertical segment's x range and below its line.
        let (a, b) = (w[0], w[1]);
        a[0] < p[0] && p[0] < b[0] && p[1] < a[1] + (p[0] - a[0]) / (b[0] - a[0]) * (b[1] - a[1])
    });
    if !(below || p[1] < ground) {
        return 0.0;
    }
    profile
        .segments()
        .iter()
        .map(|s| {
            let d = [p[0] - s.start[0], p[1] - s.start[1]];
            let u = dot(d, s.tangent).clamp(0.0, s.length);
            let q = [s.start[0] + u * s.tangent[0], s.start[1] + u * s.tangent[1]];
            (p[0] - q[0]).hypot(p[1] - q[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// `1/sin(a/2)` for the narrowest air angle `a` of the profile's concave vertices (1
/// without any): a point at most `d` behind both lines of a notch lies within
/// `d / sin(a/2)` of its vertex.
fn notch_factor(t: &Terrain) -> f64 {
    t.profile()
        .segments()
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0].tangent, w[1].tangent);
            let turn = (a[0] * b[1] - a[1] * b[0]).atan2(dot(a, b));
            (turn > 0.0).then(|| 1.0 / (0.5 * (std::f64::consts::PI - turn)).sin())
        })
        .fold(1.0, f64::max)
}

/// What the random runs saw.
#[derive(Debug, Default)]
struct Tally {
    cases: usize,
    steps: usize,
    touchdowns: usize,
    handovers_convex: usize,
    handovers_concave: usize,
    stations: usize,
    left: usize,
    stopped: usize,
    lodged: usize,
    worst_balance: f64,
    worst_dissipation_drop: f64,
    /// The contact's penetration `-x3` over the compression bound.
    worst_penetration_ratio: f64,
    /// The distance below the profile over the bound times the notch factor.
    worst_depth_ratio: f64,
    errors: Vec<String>,
}

/// One random case: profile, materials, start, force, step; checks every step.
fn random_case(random: &mut Random, tally: &mut Tally) {
    let materials: Vec<String> = (0..1 + random.below(3))
        .map(|i| random_material(random, &format!("m{i}")))
        .collect();
    let vertices = random_vertices(random, materials.len());
    let rows: Vec<&str> = materials.iter().map(String::as_str).collect();
    let verts: Vec<(f64, f64, &str)> = vertices
        .iter()
        .map(|(x, z, m)| (*x, *z, m.as_str()))
        .collect();
    let t = terrain(&rows, &verts);
    let mass = random.log_uniform(1.0, 50.0);
    let params = base(mass);
    let (x_min, x_max) = (verts[0].0, verts[verts.len() - 1].0);
    // Half the starts in the air, half on a segment (its point at a random u, on the line
    // to rounding) moving along it and a little into it.
    let ([x, z], velocity) = if random.below(2) == 0 {
        let x = random.uniform(x_min + 0.1 * (x_max - x_min), x_max);
        let z = t.profile().ground_height(x).unwrap() + random.uniform(0.05, 5.0);
        (
            [x, z],
            [random.uniform(-5.0, 5.0), random.uniform(-5.0, 5.0)],
        )
    } else {
        let segments = t.profile().segments();
        let s = segments[random.below(segments.len())];
        let u = random.uniform(0.0, s.length);
        let p = [s.start[0] + u * s.tangent[0], s.start[1] + u * s.tangent[1]];
        let (along, into) = (random.uniform(-2.0, 8.0), random.uniform(0.0, 1.0));
        let v = [
            along * s.tangent[0] - into * s.normal[0],
            along * s.tangent[1] - into * s.normal[1],
        ];
        (p, v)
    };
    let force = if random.below(2) == 0 {
        [0.0, 0.0]
    } else {
        let w = 0.5 * mass * 9.81;
        [random.uniform(-w, w), random.uniform(-w, w)]
    };
    let stations: Vec<f64> = (0..4).map(|_| random.uniform(x_min, x_max)).collect();
    let h = random.log_uniform(1e-3, 1e-2);
    let k_min = (0..t.profile().segments().len())
        .map(|s| t.material_of(s).law.normal_stiffness)
        .fold(f64::INFINITY, f64::min);
    let settings = RockfallSettings::with_stations(&stations);
    let check_terrain = t.clone();
    let notch = notch_factor(&t);

    let mut rock = Rockfall::with_settings(t, params, settings, [x, z], velocity).unwrap();
    let mut max_speed = rock.speed();
    let mut dissipated = rock.dissipated_energy();
    tally.cases += 1;
    for _ in 0..2000 {
        let mut events = Vec::new();
        if let Err(e) = rock.advance(h, force, &mut |e| events.push(*e)) {
            tally.errors.push(format!("{e}"));
            return;
        }
        tally.steps += 1;
        let mut stored_more = false;
        for e in &events {
            match e {
                RockfallEvent::Touchdown { .. } => tally.touchdowns += 1,
                RockfallEvent::Handover {
                    kind,
                    stored_energy,
                    released_energy,
                    ..
                } => {
                    stored_more |= stored_energy > released_energy;
                    if *kind == VertexKind::Concave {
                        tally.handovers_concave += 1
                    } else {
                        tally.handovers_convex += 1
                    }
                }
                RockfallEvent::Station { .. } => tally.stations += 1,
                RockfallEvent::LeftProfile { .. } => tally.left += 1,
                RockfallEvent::Stopped { cause, .. } => {
                    tally.stopped += 1;
                    tally.lodged += usize::from(*cause == RestCause::LodgedInCorner);
                }
                RockfallEvent::Separation { .. } => {}
            }
        }
        let (k, p, s, d, w) = (
            rock.kinetic_energy(),
            rock.potential_energy(),
            rock.spring_energy(),
            rock.dissipated_energy(),
            rock.external_work(),
        );
        let e0 = rock.initial_energy();
        let scale = e0.abs() + k + p.abs() + s + d.abs() + w.abs();
        let balance = (k + p + s + d - e0 - w).abs() / scale;
        tally.worst_balance = tally.worst_balance.max(balance);
        if !stored_more {
            tally.worst_dissipation_drop =
                tally.worst_dissipation_drop.max((dissipated - d) / scale);
        }
        dissipated = d;
        max_speed = max_speed.max(rock.speed());
        let f = force[0].hypot(force[1]);
        let bound = max_speed * (mass / k_min).sqrt() + 2.0 * (mass * 9.81 + f) / k_min;
        let penetration = rock.contact_model().map_or(0.0, |m| -m.state().position[1]);
        tally.worst_penetration_ratio = tally.worst_penetration_ratio.max(penetration / bound);
        // Past the profile there is no ground (the rock may then fly where the profile's
        // extension would be ground: off the foot of a face that ends it).
        let depth = if rock.left_profile() {
            0.0
        } else {
            depth_below(&check_terrain, rock.position())
        };

        tally.worst_depth_ratio = tally.worst_depth_ratio.max(depth / (bound * notch));
        if rock.left_profile() || rock.stopped() {
            return;
        }
    }
}

#[test]
fn energy_balances_over_random_profiles_and_starts() {
    let started = std::time::Instant::now();
    // Another seed: TERRAIN_MOTION_SEED (36 other seeds of 10^4 cases pass).
    let seed =
        std::env::var("TERRAIN_MOTION_SEED").map_or(0x5eed_2023_0023, |v| v.parse().unwrap());
    let mut random = Random(seed);
    let mut tally = Tally {
        worst_dissipation_drop: f64::NEG_INFINITY,
        ..Tally::default()
    };
    let cases: usize = std::env::var("TERRAIN_MOTION_CASES").map_or(10_000, |v| v.parse().unwrap());
    for _ in 0..cases {
        random_case(&mut random, &mut tally);
    }
    eprintln!("{tally:#?}\n{:?}", started.elapsed());
    // The balance K + P + S + D = E0 + W, with K, P and W in the global frame and D and S
    // from the plane models in their segment frames: to 1e-9 of the sum of the terms'
    // magnitudes (the rotations and each model's closed forms round at 1e-16; 1e-14 is
    // measured).
    assert!(tally.worst_balance < 1e-9, "{tally:?}");
    // The dissipated energy never falls over a step (the dashpots and the slip only take
    // energy), but where a handover stores more in the new contact's spring than the
    // old one let go: to 1e-12 of the terms (rounding).
    assert!(tally.worst_dissipation_drop < 1e-12, "{tally:?}");
    // Never deeper than the contact's own compression: behind its line by at most the
    // bound; below the profile by at most the bound over sin of half the narrowest
    // notch's air angle.
    assert!(tally.worst_penetration_ratio <= 1.0, "{tally:?}");
    assert!(tally.worst_depth_ratio <= 1.0, "{tally:?}");
    assert!(tally.errors.is_empty(), "{:?}", tally.errors);
    // What the runs exercise (10^4 cases; a smaller TERRAIN_MOTION_CASES skips this).
    if cases >= 10_000 {
        for (what, n) in [
            ("touch-downs", tally.touchdowns),
            ("convex handovers", tally.handovers_convex),
            ("concave handovers", tally.handovers_concave),
            ("stations", tally.stations),
            ("left the profile", tally.left),
            ("stopped", tally.stopped),
            ("lodged", tally.lodged),
        ] {
            assert!(n >= 100, "only {n} {what}: {tally:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Step-size invariance.
// ---------------------------------------------------------------------------------------

/// The repository's example profile (a rock face with a vertical step, scree, soil and
/// a run-out under `separation = force`).
fn default_profile() -> Terrain {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/resources/profiles/default.csv"
    );
    terrain_file::from_text("default.csv", &std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A 100 kg rock released at 2 m/s over the default profile's top, four stations;
/// stepped by `h` to `end` (s) under `force`. Its events and the rock.
fn default_run(h: f64, end: f64, force: [f64; 2]) -> (Vec<RockfallEvent>, Rockfall) {
    let settings = RockfallSettings::with_stations(&[5.0, 12.0, 20.0, 30.0]);
    let mut rock = Rockfall::with_settings(
        default_profile(),
        base(100.0),
        settings,
        [0.5, 61.0],
        [2.0, 0.0],
    )
    .unwrap();
    let steps = (end / h).round() as usize;
    let mut events = Vec::new();
    for _ in 0..steps {
        rock.advance(h, force, &mut |e| events.push(*e)).unwrap();
    }
    (events, rock)
}

/// The numbers of an event, with its kind and segments as a label.
fn event_numbers(e: &RockfallEvent) -> (String, Vec<f64>) {
    match *e {
        RockfallEvent::Touchdown {
            time,
            segment,
            position,
            velocity,
        } => (
            format!("touchdown {segment}"),
            vec![time, position[0], position[1], velocity[0], velocity[1]],
        ),
        RockfallEvent::Separation {
            time,
            segment,
            position,
            velocity,
            ..
        } => (
            format!("separation {segment}"),
            vec![time, position[0], position[1], velocity[0], velocity[1]],
        ),
        RockfallEvent::Handover {
            time,
            from,
            to,
            crossing,
            position,
            velocity,
            ..
        } => (
            format!("handover {from} {to} {crossing:?}"),
            vec![time, position[0], position[1], velocity[0], velocity[1]],
        ),
        RockfallEvent::Station { index, passage } => (
            format!("station {index}"),
            vec![
                passage.time,
                passage.position[0],
                passage.position[1],
                passage.velocity[0],
                passage.velocity[1],
                passage.height_above_ground,
            ],
        ),
        RockfallEvent::LeftProfile {
            time,
            position,
            velocity,
            ..
        } => (
            "left".into(),
            vec![time, position[0], position[1], velocity[0], velocity[1]],
        ),
        RockfallEvent::Stopped {
            time,
            segment,
            position,
            cause,
        } => (
            format!("stopped {segment} {cause:?}"),
            vec![time, position[0], position[1]],
        ),
    }
}

/// The largest difference between two runs' numbers, relative to each number's
/// magnitude where it exceeds 1 (absolute below): the events one by one (kinds and
/// segments equal), the stations, the final state.
fn run_difference(
    (ea, a): &(Vec<RockfallEvent>, Rockfall),
    (eb, b): &(Vec<RockfallEvent>, Rockfall),
) -> f64 {
    assert_eq!(ea.len(), eb.len(), "the same events");
    let mut numbers = Vec::new();
    for (x, y) in ea.iter().zip(eb) {
        let ((lx, nx), (ly, ny)) = (event_numbers(x), event_numbers(y));
        assert_eq!(lx, ly);
        numbers.extend(nx.into_iter().zip(ny));
    }
    for (r, s) in a.stations().iter().zip(b.stations()) {
        let (p, q) = (r.passage.unwrap(), s.passage.unwrap());
        numbers.extend([(p.time, q.time), (p.speed(), q.speed())]);
        numbers.extend([(p.kinetic_energy(100.0), q.kinetic_energy(100.0))]);
        numbers.extend([(p.path_angle(), q.path_angle())]);
    }
    let (pa, pb) = (a.position(), b.position());
    numbers.extend([(pa[0], pb[0]), (pa[1], pb[1])]);
    numbers.extend([(a.dissipated_energy(), b.dissipated_energy())]);
    numbers.extend([(a.run_out().unwrap_or(0.0), b.run_out().unwrap_or(0.0))]);
    assert_eq!(a.stopped(), b.stopped());
    assert_eq!(a.segment(), b.segment());
    numbers
        .iter()
        .map(|(p, q)| (p - q).abs() / p.abs().max(1.0))
        .fold(0.0, f64::max)
}

#[test]
fn the_motion_does_not_depend_on_the_step_size() {
    // Over vertices (a convex edge onto a vertical face, a concave scree-soil corner),
    // stations in flight and in contact, four materials, to rest: h = 1e-3 s, 1e-4 s
    // and one step of 12 s give the same events (kinds, segments) and numbers to
    // 1e-10. The exact integrator's closed forms and the event search's bisections are
    // evaluated at other instants, which rounds differently (1e-16 an evaluation); the
    // impacts carry such differences on (measured without force: 8.3e-12 between 1e-3
    // and 1e-4 s, 1.2e-12 to the single step; with it 1.5e-11 and 2.7e-13).
    // Convex handover, concave handover, station in contact, station in flight.
    let mut seen = [false; 4];
    for force in [[0.0, 0.0], [60.0, -200.0]] {
        let end = 12.0;
        let coarse = default_run(1e-3, end, force);
        let fine = default_run(1e-4, end, force);
        let one = default_run(end, end, force);
        let kinds = |events: &[RockfallEvent]| {
            let has = |f: fn(&RockfallEvent) -> bool| events.iter().any(f);
            [
                has(|e| {
                    matches!(
                        e,
                        RockfallEvent::Handover {
                            kind: VertexKind::Convex,
                            ..
                        }
                    )
                }),
                has(|e| {
                    matches!(
                        e,
                        RockfallEvent::Handover {
                            kind: VertexKind::Concave,
                            ..
                        }
                    )
                }),
                has(|e| matches!(e, RockfallEvent::Station { passage, .. } if passage.in_contact)),
                has(|e| matches!(e, RockfallEvent::Station { passage, .. } if !passage.in_contact)),
            ]
        };
        let k = kinds(&coarse.0);
        seen = std::array::from_fn(|i| seen[i] | k[i]);
        for (name, other) in [("1e-4 s", &fine), ("one step", &one)] {
            let d = run_difference(&coarse, other);
            eprintln!("force {force:?}: {} events, {name}: {d:e}", coarse.0.len());
            assert!(d < 1e-10, "{name}: {d:e}");
        }
    }
    assert_eq!(seen, [true; 4], "the runs cross what they should");
}

// ---------------------------------------------------------------------------------------
// A convex fly-off and a concave corner against an independent oracle.
// ---------------------------------------------------------------------------------------

/// The oracle: a fixed-step RK4 of the same law, written here from docs/MODEL.md and
/// docs/TERRAIN.md alone, in global coordinates: in contact with segment `k` (start `s`,
/// tangent `t`, normal `n`) the force is `(-k_t e - eta_t t.v) t + (-k_n x3 - eta_n n.v) n`
/// with `x3 = n.(p - s)` and the tangential spring's elongation `e' = t.v` (no friction
/// cap: phi = 90 deg, always sticking); `eta_n` from `R_en` by eq. (1), `eta_t = 2 zeta_t
/// sqrt(m k_t)`. Events are located by re-stepping the RK4 step from its start with a
/// bisected length; the rules: the contact ends when `x3 > 0` (overlap); at a convex
/// vertex when `u > L` (or `u < 0`), at a concave one when the rock is deeper behind the
/// neighbour's line than its own; the neighbour takes over (spring relaxed) if the rock
/// is behind its line, else the rock flies; a flight touches down when it passes behind
/// a segment's line within `[0, L]`.
struct Oracle {
    segments: Vec<([f64; 2], [f64; 2], [f64; 2], f64)>,
    /// Whether vertex `i` (between segments `i - 1` and `i`) is concave.
    concave: Vec<bool>,
    mass: f64,
    gravity: f64,
    k_n: f64,
    k_t: f64,
    eta_n: f64,
    eta_t: f64,
}

#[derive(Clone, Copy, Debug)]
struct OracleState {
    t: f64,
    p: [f64; 2],
    v: [f64; 2],
    /// The tangential spring's elongation.
    e: f64,
    contact: Option<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum OracleEvent {
    Touchdown(usize),
    Separation(usize),
    Handover(usize, usize),
}

impl Oracle {
    fn new(vertices: &[[f64; 2]], mass: f64, k_n: f64, k_t: f64, r_en: f64, zeta_t: f64) -> Oracle {
        let segments: Vec<_> = vertices
            .windows(2)
            .map(|w| {
                let d = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
                let l = d[0].hypot(d[1]);
                let t = [d[0] / l, d[1] / l];
                (w[0], t, [-t[1], t[0]], l)
            })
            .collect();
        let concave = (0..=segments.len())
            .map(|i| {
                i > 0 && i < segments.len() && {
                    let (a, b) = (segments[i - 1].1, segments[i].1);
                    a[0] * b[1] - a[1] * b[0] > 0.0
                }
            })
            .collect();
        let ln = r_en.ln();
        let zeta_n = -ln / (std::f64::consts::PI.powi(2) + ln * ln).sqrt();
        Oracle {
            segments,
            concave,
            mass,
            gravity: 9.81,
            k_n,
            k_t,
            eta_n: 2.0 * zeta_n * (mass * k_n).sqrt(),
            eta_t: 2.0 * zeta_t * (mass * k_t).sqrt(),
        }
    }

    /// `(u, x3)` of `p` on segment `k`.
    fn local(&self, k: usize, p: [f64; 2]) -> [f64; 2] {
        let (s, t, n, _) = self.segments[k];
        let d = [p[0] - s[0], p[1] - s[1]];
        [dot(t, d), dot(n, d)]
    }

    /// `(p', v', e')`.
    fn rates(&self, st: &OracleState) -> ([f64; 2], [f64; 2], f64) {
        let mut a = [0.0, -self.gravity];
        let mut de = 0.0;
        if let Some(k) = st.contact {
            let (_, t, n, _) = self.segments[k];
            let x3 = self.local(k, st.p)[1];
            let (v1, v3) = (dot(t, st.v), dot(n, st.v));
            let ft = -self.k_t * st.e - self.eta_t * v1;
            let fn_ = -self.k_n * x3 - self.eta_n * v3;
            a[0] += (ft * t[0] + fn_ * n[0]) / self.mass;
            a[1] += (ft * t[1] + fn_ * n[1]) / self.mass;
            de = v1;
        }
        (st.v, a, de)
    }

    fn rk4(&self, st: &OracleState, dt: f64) -> OracleState {
        let at = |k: &([f64; 2], [f64; 2], f64), f: f64| OracleState {
            p: [st.p[0] + f * k.0[0], st.p[1] + f * k.0[1]],
            v: [st.v[0] + f * k.1[0], st.v[1] + f * k.1[1]],
            e: st.e + f * k.2,
            ..*st
        };
        let k1 = self.rates(st);
        let k2 = self.rates(&at(&k1, 0.5 * dt));
        let k3 = self.rates(&at(&k2, 0.5 * dt));
        let k4 = self.rates(&at(&k3, dt));
        let c = |i: fn(&([f64; 2], [f64; 2], f64)) -> f64| {
            dt / 6.0 * (i(&k1) + 2.0 * i(&k2) + 2.0 * i(&k3) + i(&k4))
        };
        OracleState {
            t: st.t + dt,
            p: [st.p[0] + c(|k| k.0[0]), st.p[1] + c(|k| k.0[1])],
            v: [st.v[0] + c(|k| k.1[0]), st.v[1] + c(|k| k.1[1])],
            e: st.e + c(|k| k.2),
            contact: st.contact,
        }
    }

    /// The event that has happened at `st` (coming from `before`), if any.
    fn event(&self, before: &OracleState, st: &OracleState) -> Option<OracleEvent> {
        let Some(k) = st.contact else {
            return (0..self.segments.len())
                .find(|&j| {
                    let [u, x3] = self.local(j, st.p);
                    x3 < 0.0
                        && self.local(j, before.p)[1] >= 0.0
                        && (0.0..=self.segments[j].3).contains(&u)
                })
                .map(OracleEvent::Touchdown);
        };
        let [u, x3] = self.local(k, st.p);
        if x3 > 0.0 {
            return Some(OracleEvent::Separation(k));
        }
        let length = self.segments[k].3;
        let deeper = |j: usize| x3 - self.local(j, st.p)[1] > 0.0;
        let end = if self.concave[k + 1] {
            deeper(k + 1)
        } else {
            u > length
        };
        let start = if self.concave[k] {
            deeper(k - 1)
        } else {
            u < 0.0
        };
        // The profile's ends do not occur in these runs.
        if end {
            Some(OracleEvent::Handover(k, k + 1))
        } else if start {
            Some(OracleEvent::Handover(k, k - 1))
        } else {
            None
        }
    }

    /// Runs from `st` to `end` with steps `dt`; the events with their times.
    fn run(
        &self,
        mut st: OracleState,
        dt: f64,
        end: f64,
    ) -> (Vec<(f64, OracleEvent)>, OracleState) {
        let mut events = Vec::new();
        while st.t < end {
            let step = dt.min(end - st.t);
            let next = self.rk4(&st, step);
            let Some(_) = self.event(&st, &next) else {
                st = next;
                continue;
            };
            // The first instant of the step at which an event holds, by bisection.
            let (mut lo, mut hi) = (0.0, step);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if self.event(&st, &self.rk4(&st, mid)).is_some() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let mut at = self.rk4(&st, hi);
            let event = self.event(&st, &at).unwrap();
            match event {
                OracleEvent::Touchdown(j) => (at.contact, at.e) = (Some(j), 0.0),
                OracleEvent::Separation(_) => at.contact = None,
                OracleEvent::Handover(_, j) => {
                    let behind = self.local(j, at.p)[1] <= 0.0;
                    (at.contact, at.e) = (behind.then_some(j), 0.0);
                }
            }
            events.push((at.t, event));
            st = at;
        }
        (events, st)
    }
}

/// The rock's events as the oracle's, with times.
fn as_oracle_events(events: &[RockfallEvent]) -> Vec<(f64, OracleEvent)> {
    events
        .iter()
        .filter_map(|e| match *e {
            RockfallEvent::Touchdown { time, segment, .. } => {
                Some((time, OracleEvent::Touchdown(segment)))
            }
            RockfallEvent::Separation { time, segment, .. } => {
                Some((time, OracleEvent::Separation(segment)))
            }
            RockfallEvent::Handover { time, from, to, .. } => {
                Some((time, OracleEvent::Handover(from, to)))
            }
            _ => None,
        })
        .collect()
}

/// A rock and the oracle from the same start over `vertices` (one material: k_n = 1e6
/// N/m, k_t = 5e5 N/m, R_en = 0.5, zeta_t = 0.2, no sliding, overlap), to `end`.
fn against_oracle(
    vertices: &[[f64; 2]],
    start: [f64; 2],
    velocity: [f64; 2],
    end: f64,
) -> (f64, f64, Vec<RockfallEvent>) {
    let rows: Vec<(f64, f64, &str)> = vertices.iter().map(|v| (v[0], v[1], "m")).collect();
    let t = terrain(
        &["m, 1e6, 5e5, 0.5, restitution, 0.2, given, 0, 90, overlap"],
        &rows,
    );
    let settings = RockfallSettings {
        rest_speed: 1e-200,
        ..RockfallSettings::default()
    };
    let mut rock = Rockfall::with_settings(t, base(1.0), settings, start, velocity).unwrap();
    let h = 1e-3;
    let mut events = Vec::new();
    for _ in 0..(end / h).round() as usize {
        rock.advance(h, [0.0, 0.0], &mut |e| events.push(*e))
            .unwrap();
    }
    let oracle = Oracle::new(vertices, 1.0, 1e6, 5e5, 0.5, 0.2);
    let st = OracleState {
        t: 0.0,
        p: start,
        v: velocity,
        e: 0.0,
        contact: None,
    };
    let (oracle_events, last) = oracle.run(st, 1e-6, end);
    let mine = as_oracle_events(&events);

    assert_eq!(
        mine.iter().map(|e| e.1).collect::<Vec<_>>(),
        oracle_events.iter().map(|e| e.1).collect::<Vec<_>>(),
        "the same events"
    );
    let time_error = mine
        .iter()
        .zip(&oracle_events)
        .map(|(a, b)| (a.0 - b.0).abs())
        .fold(0.0, f64::max);
    let (p, v) = (rock.position(), rock.velocity());
    let state_error = [
        p[0] - last.p[0],
        p[1] - last.p[1],
        v[0] - last.v[0],
        v[1] - last.v[1],
    ]
    .iter()
    .fold(0.0f64, |m, d| m.max(d.abs()));
    (time_error, state_error, events)
}

/// A start `along` before the vertex at the origin on the segment of slope `angle` (rad)
/// arriving at it, `height` above its line, moving `speed` along it and `into` into it.
fn start_before_origin(
    angle: f64,
    along: f64,
    height: f64,
    speed: f64,
    into: f64,
) -> ([f64; 2], [f64; 2]) {
    let (t, n) = ([angle.cos(), angle.sin()], [-angle.sin(), angle.cos()]);
    (
        [-along * t[0] + height * n[0], -along * t[1] + height * n[1]],
        [speed * t[0] - into * n[0], speed * t[1] - into * n[1]],
    )
}

#[test]
fn a_convex_fly_off_and_a_concave_corner_agree_with_an_rk4_oracle() {
    // Tolerances: the oracle's RK4 at 1 us has a truncation error of about
    // (omega dt)^4 omega T / 120, 1e-12 omega T at omega = 1000 rad/s (1e-15 over a 3 ms
    // contact), and a rounding error growing as N eps |p| (7e5 steps, |p| < 6 m: about
    // 1e-10 m at the end, which the later small bounces turn into 1e-11 s); its events
    // are located by bisection to 1e-21 s. Measured: the first contact's events within
    // 5e-16 s; the later bounces within 4.3e-11 s, the final state within 3.4e-11 (m,
    // m/s), differences that change sign with the oracle's step (0.5 us), i.e. the
    // oracle's rounding. Asserted: 1e-9 s and 1e-9 m, m/s.
    let deg = |d: f64| d.to_radians();
    let ridge = [
        [-10.0, 10.0 * deg(20.0).tan()],
        [0.0, 0.0],
        [20.0, -20.0 * deg(30.0).tan()],
    ];
    // Lands 1 cm before a ridge (20 deg, then 30 deg down) at 15 m/s: sticking, its
    // contact point passes the vertex; the steeper segment's spring, compressed by the
    // rock's depth behind its line, unloads and the rock flies off; it lands again on
    // the steeper segment and bounces on (11 more events in 0.7 s).
    let (start, velocity) = start_before_origin(-deg(20.0), 0.0475, 0.005, 15.0, 2.0);
    let (time, state, events) = against_oracle(&ridge, start, velocity, 0.7);
    let handover = events.iter().find_map(|e| match e {
        RockfallEvent::Handover {
            kind,
            crossing,
            in_contact,
            ..
        } => Some((*kind, *crossing, *in_contact)),
        _ => None,
    });
    assert_eq!(
        handover,
        Some((VertexKind::Convex, VertexCrossing::PastEnd, true))
    );
    let kinds: Vec<_> = as_oracle_events(&events).iter().map(|e| e.1).collect();
    assert_eq!(
        &kinds[..4],
        [
            OracleEvent::Touchdown(0),
            OracleEvent::Handover(0, 1),
            OracleEvent::Separation(1),
            OracleEvent::Touchdown(1),
        ]
    );
    assert!(time < 1e-9 && state < 1e-9, "ridge: {time:e} s, {state:e}");
    // Lands 2 cm before a valley (30 deg down, 40 deg up) at 20 m/s: it crosses the
    // corner's bisector in contact and is handed to the far side, which throws it out.
    let valley = [
        [-10.0, 10.0 * deg(30.0).tan()],
        [0.0, 0.0],
        [5.0, 5.0 * deg(40.0).tan()],
        [15.0, 5.0 * deg(40.0).tan()],
    ];
    let (start, velocity) = start_before_origin(-deg(30.0), 0.06, 0.002, 20.0, 1.0);
    let (time, state, events) = against_oracle(&valley, start, velocity, 0.3);
    let handover = events.iter().find_map(|e| match e {
        RockfallEvent::Handover {
            kind,
            crossing,
            in_contact,
            ..
        } => Some((*kind, *crossing, *in_contact)),
        _ => None,
    });
    assert_eq!(
        handover,
        Some((VertexKind::Concave, VertexCrossing::IntoNext, true))
    );
    assert!(
        time < 1e-12 && state < 1e-9,
        "valley: {time:e} s, {state:e}"
    );
}

// ---------------------------------------------------------------------------------------
// Stations in flight against the parabola's closed form.
// ---------------------------------------------------------------------------------------

#[test]
fn stations_crossed_in_flight_are_the_parabolas_closed_form() {
    // A slope far below the path (no touch-down before the last station): the rock flies
    // under gravity and a constant force through four stations (and, going left, back
    // through one). The expected crossing is the textbook root written here,
    // t = 2 (x_s - x0) / (vx + sqrt(vx^2 + 2 ax (x_s - x0))), and the path there; the
    // rock's flight is restarted at every step (1e-2 s), so its pieces round differently
    // from the one parabola (about eps |p| a piece, 3e-15 m at 30 m): to 1e-12 relative,
    // or 1e-12 absolute (m, m/s, s) for a value passing near zero. Measured: 1.4e-13.
    let t = terrain(
        &["m, 1e6, 1e6, 0.5, restitution, 0.15, given, 0, 30, overlap"],
        &[(0.0, 0.0, "m"), (100.0, -60.0, "")],
    );
    let ground = |x: f64| -0.6 * x;
    let mass = 3.0;
    let mut worst = 0.0f64;
    for (start, velocity, force, stations) in [
        (
            [1.0, 30.0],
            [12.0, 3.0],
            [6.0, -4.5],
            vec![1.0, 5.0, 10.0, 20.0, 40.0],
        ),
        (
            [1.0, 30.0],
            [12.0, 3.0],
            [-9.0, 0.0],
            vec![2.5, 7.0, 15.0, 22.0],
        ),
        (
            [1.0, 30.0],
            [12.0, 3.0],
            [0.0, 0.0],
            vec![3.0, 9.0, 27.0, 33.0],
        ),
        (
            [60.0, 10.0],
            [-8.0, 6.0],
            [-3.0, 0.0],
            vec![59.0, 50.0, 45.0, 40.0],
        ),
    ] {
        let settings = RockfallSettings::with_stations(&stations);
        let mut rock =
            Rockfall::with_settings(t.clone(), base(mass), settings, start, velocity).unwrap();
        let events = run(&mut rock, 1e-2, 400, force);
        let a = [force[0] / mass, force[1] / mass - 9.81];
        for (index, record) in rock.stations().iter().enumerate() {
            let p = record.passage.expect("every station is crossed");
            assert!(!p.in_contact);
            assert!(events.contains(&RockfallEvent::Station { index, passage: p }));
            let dx = record.x - start[0];
            let time = if dx == 0.0 {
                0.0
            } else {
                2.0 * dx
                    / (velocity[0]
                        + velocity[0].signum() * (velocity[0].powi(2) + 2.0 * a[0] * dx).sqrt())
            };
            let z = start[1] + velocity[1] * time + 0.5 * a[1] * time * time;
            let v = [velocity[0] + a[0] * time, velocity[1] + a[1] * time];
            let speed = v[0].hypot(v[1]);
            let pairs = [
                (p.time, time),
                (p.position[1], z),
                (p.velocity[0], v[0]),
                (p.velocity[1], v[1]),
                (p.height_above_ground, z - ground(record.x)),
            ];
            for (got, want) in pairs {
                worst = worst.max((got - want).abs() / want.abs().max(1.0));
            }
            assert_relative_eq!(p.time, time, max_relative = 1e-12, epsilon = 1e-12);
            assert_relative_eq!(
                p.position[0],
                record.x,
                max_relative = 1e-12,
                epsilon = 1e-12
            );
            assert_relative_eq!(p.position[1], z, max_relative = 1e-12, epsilon = 1e-12);
            assert_relative_eq!(p.velocity[0], v[0], max_relative = 1e-12, epsilon = 1e-12);
            assert_relative_eq!(p.velocity[1], v[1], max_relative = 1e-12, epsilon = 1e-12);
            assert_relative_eq!(p.speed(), speed, max_relative = 1e-12, epsilon = 1e-12);
            assert_relative_eq!(
                p.kinetic_energy(mass),
                0.5 * mass * speed * speed,
                max_relative = 1e-12,
                epsilon = 1e-12
            );
            assert_relative_eq!(
                p.path_angle(),
                v[1].atan2(v[0]),
                max_relative = 1e-12,
                epsilon = 1e-12
            );
            assert_relative_eq!(
                p.height_above_ground,
                z - ground(record.x),
                max_relative = 1e-12,
                epsilon = 1e-12
            );
        }
    }
    eprintln!("stations in flight: worst {worst:e}");
}

// ---------------------------------------------------------------------------------------
// The run's ends, early return, materials.
// ---------------------------------------------------------------------------------------

const SLIPPERY: &str = "ice, 1e6, 1e6, 0.3, restitution, 0.15, given, 0, 5, overlap";
const ROUGH: &str = "rough, 2e6, 1e6, 0.3, restitution, 0.15, given, 0, 40, overlap";

#[test]
fn sliding_off_the_profiles_end_leaves_it_and_flies_on() {
    // A 30 deg slope of ice ending in the air: the contact passes the last vertex, the
    // rock leaves the profile there (run-out = that x) and flies on with no ground.
    let t = terrain(
        &[SLIPPERY],
        &[
            (0.0, 0.0, "ice"),
            (10.0, -10.0 * 30f64.to_radians().tan(), ""),
        ],
    );
    let mut rock = Rockfall::new(t, base(1.0), [0.0, 0.0], [1.0, 0.0]).unwrap();
    let events = run(&mut rock, 1e-3, 3000, [0.0, 0.0]);
    let left = events
        .iter()
        .find_map(|e| match e {
            RockfallEvent::LeftProfile {
                time,
                segment,
                position,
                ..
            } => Some((*time, *segment, *position)),
            _ => None,
        })
        .expect("left the profile");
    assert_eq!(left.1, Some(0), "in contact with the last segment");
    // The contact point passes u = L: within the contact's depth of the vertex.
    assert_relative_eq!(left.2[0], 10.0, epsilon = 1e-4);
    assert_eq!(rock.run_out(), Some(left.2[0]));
    assert!(rock.left_profile() && !rock.in_contact());
    assert_eq!(rock.height_above_ground(), None);
    // Flies on: the parabola from there (the last steps have no ground).
    let (p, v) = (rock.position(), rock.velocity());
    run(&mut rock, 1e-3, 100, [0.0, 0.0]);
    assert_relative_eq!(rock.position()[0], p[0] + 0.1 * v[0], max_relative = 1e-12);
    assert_relative_eq!(
        rock.position()[1],
        p[1] + 0.1 * v[1] - 0.5 * 9.81 * 0.01,
        max_relative = 1e-12
    );
    // Over the end in flight: `LeftProfile` without a segment.
    let t = terrain(&[SLIPPERY], &[(0.0, 0.0, "ice"), (10.0, 0.0, "")]);
    let mut rock = Rockfall::new(t, base(1.0), [9.0, 1.0], [5.0, 0.0]).unwrap();
    let events = run(&mut rock, 1e-3, 1000, [0.0, 0.0]);
    assert!(
        events
            .iter()
            .any(|e| matches!(e, RockfallEvent::LeftProfile { segment: None, .. }))
    );
    assert_relative_eq!(rock.run_out().unwrap(), 10.0, max_relative = 1e-12);
}

#[test]
fn a_rock_comes_to_rest_and_is_held() {
    // On a rough flat the sliding rock sticks, its oscillation decays below the rest
    // speed's energy: stopped, held there, its kinetic energy counted as dissipated.
    let t = terrain(&[ROUGH], &[(0.0, 0.0, "rough"), (20.0, 0.0, "")]);
    let mut rock = Rockfall::new(t, base(2.0), [1.0, 0.0], [2.0, 0.0]).unwrap();
    let events = run(&mut rock, 1e-3, 2000, [0.0, 0.0]);
    let stop = events
        .iter()
        .find_map(|e| match e {
            RockfallEvent::Stopped {
                time,
                position,
                cause,
                ..
            } => Some((*time, *position, *cause)),
            _ => None,
        })
        .expect("stopped");
    assert_eq!(stop.2, RestCause::Sticking);
    // Sliding at g tan(40 deg): stops after 2^2 / (2 g tan 40) = 0.243 m, 0.24 s, plus
    // the stick's settling.
    assert!((1.2..1.3).contains(&stop.1[0]), "{stop:?}");
    assert!(rock.stopped() && rock.run_out() == Some(stop.1[0]));
    let (p, e) = (rock.position(), rock.dissipated_energy());
    run(&mut rock, 1e-3, 100, [5.0, 0.0]);
    assert_eq!(rock.position(), p, "held");
    assert_eq!(rock.velocity(), [0.0, 0.0]);
    assert_eq!(rock.dissipated_energy(), e);
    // The start's kinetic energy and the potential energy of the static compression
    // (m g / k_n = 9.8 um, held to within the rest oscillation: 1 %): 1e-9 relative.
    let static_depth = 2.0 * 9.81 / 2e6;
    assert_relative_eq!(
        rock.potential_energy(),
        -2.0 * 9.81 * static_depth,
        max_relative = 1e-2
    );
    assert_relative_eq!(
        e,
        0.5 * 2.0 * 4.0 - rock.potential_energy(),
        max_relative = 1e-9
    );
    assert_eq!(rock.kinetic_energy() + rock.spring_energy(), 0.0);
}

#[test]
fn a_rock_pinned_in_a_steep_notch_lodges() {
    // A V of 60 deg slopes with a friction angle of 5 deg: the rock cannot stick on
    // either side; it ends handed back and forth across the corner's bisector, and is
    // taken as lodged there.
    let d = 60f64.to_radians().tan();
    let t = terrain(
        &[SLIPPERY],
        &[
            (0.0, 5.0 * d, "ice"),
            (5.0, 0.0, "ice"),
            (10.0, 5.0 * d, ""),
        ],
    );
    let mut rock = Rockfall::new(t, base(1.0), [4.0, 1.0 * d + 0.1], [0.0, 0.0]).unwrap();
    let events = run(&mut rock, 1e-3, 5000, [0.0, 0.0]);
    assert_eq!(
        rock.rest_cause(),
        Some(RestCause::LodgedInCorner),
        "{:?}",
        events.last()
    );
    assert_relative_eq!(rock.run_out().unwrap(), 5.0, epsilon = 1e-3);
    let handovers = events
        .iter()
        .filter(|e| matches!(e, RockfallEvent::Handover { .. }))
        .count();
    assert!(handovers >= 2, "{handovers}");
}

#[test]
fn advance_until_returns_at_the_events_asked_for() {
    // Early return at touch-downs and separations: each return's time is its event's;
    // a return never comes at the step's start; the path is the one of plain steps.
    let t = terrain(&[ROUGH], &[(0.0, 5.0, "rough"), (30.0, 0.0, "")]);
    let start = ([1.0, 7.0], [3.0, 0.0]);
    let mut plain = Rockfall::new(t.clone(), base(1.0), start.0, start.1).unwrap();
    let plain_events = run(&mut plain, 1e-3, 1500, [0.0, 0.0]);
    let mut rock = Rockfall::new(t, base(1.0), start.0, start.1).unwrap();
    let stop = RockfallStop {
        impacts: true,
        ..RockfallStop::NEVER
    };
    let mut returns = 0;
    let mut events = Vec::new();
    while rock.time() < 1.5 - 1e-9 {
        let before = rock.time();
        let h = (1.5 - before).min(1e-3);
        let mut last = None;
        let r = rock
            .advance_until(h, [0.0, 0.0], stop, &mut |e| {
                events.push(*e);
                last = Some(*e)
            })
            .unwrap();
        if let Some(elapsed) = r {
            returns += 1;
            assert!(elapsed > 0.0 && elapsed <= h);
            assert_eq!(rock.time(), before + elapsed);
            let e = last.unwrap();
            assert!(stop.matches(&e));
            assert_relative_eq!(e.time(), rock.time(), max_relative = 1e-15);
        }
    }
    let impacts = |es: &[RockfallEvent]| es.iter().filter(|e| stop.matches(e)).count();
    assert_eq!(returns, impacts(&events));
    assert_eq!(impacts(&events), impacts(&plain_events));
    assert!(returns >= 4, "{returns}");
    // The returns cut the steps elsewhere: the same motion to rounding (step-size
    // invariance, 1e-10).
    for (a, b) in events.iter().zip(&plain_events) {
        assert_relative_eq!(a.time(), b.time(), max_relative = 1e-10);
    }
    assert_relative_eq!(
        rock.position()[0],
        plain.position()[0],
        max_relative = 1e-10
    );
}

#[test]
fn each_segment_contacts_with_its_material() {
    // Ice then rough ground: the contact on each segment is its material's law.
    let t = terrain(
        &[SLIPPERY, ROUGH],
        &[(0.0, 3.0, "ice"), (10.0, 0.0, "rough"), (30.0, 0.0, "")],
    );
    let ice = t.material_of(0).law;
    let rough = t.material_of(1).law;
    let mut rock = Rockfall::new(t, base(1.0), [0.0, 3.0], [3.0, 0.0]).unwrap();
    let mut seen = Vec::new();
    for _ in 0..3000 {
        rock.advance(1e-3, [0.0, 0.0], &mut |_| {}).unwrap();
        if let (Some(m), Some(segment)) = (rock.contact_model(), rock.segment()) {
            let law = m.law();
            let expected = if segment == 0 { ice } else { rough };
            assert_eq!(law, expected);
            assert_eq!(
                rock.material(),
                Some(if segment == 0 { "ice" } else { "rough" })
            );
            if seen.last() != Some(&segment) {
                seen.push(segment);
            }
        }
        if rock.stopped() {
            break;
        }
    }
    assert_eq!(seen, [0, 1]);
    assert!(rock.stopped());
}

// ---------------------------------------------------------------------------------------
// Bad inputs.
// ---------------------------------------------------------------------------------------

/// Everything a caller reads of the rock, as text (a failed step must change none).
fn outputs(rock: &Rockfall) -> String {
    format!(
        "{} {:?} {:?} {:?} {:?} {:?} {:?} {} {} {} {} {} {:?}",
        rock.time(),
        rock.position(),
        rock.velocity(),
        rock.segment(),
        rock.phase(),
        rock.height_above_ground(),
        rock.run_out(),
        rock.kinetic_energy(),
        rock.potential_energy(),
        rock.spring_energy(),
        rock.dissipated_energy(),
        rock.external_work(),
        rock.stations()
    )
}

#[test]
fn bad_inputs_are_refused_with_their_values() {
    let t = terrain(
        &[ROUGH],
        &[
            (0.0, 2.0, "rough"),
            (10.0, 0.0, "rough"),
            (10.0, -3.0, "rough"),
            (20.0, -3.0, ""),
        ],
    );
    let new = |params: Parameters, settings: RockfallSettings, p: [f64; 2], v: [f64; 2]| {
        Rockfall::with_settings(t.clone(), params, settings, p, v)
            .map(|_| ())
            .unwrap_err()
    };
    let ok = RockfallSettings::default();
    let message = |e: RockfallError| e.to_string();
    let e = new(base(1.0), ok.clone(), [5.0, 0.0], [0.0, 0.0]);
    assert!(matches!(e, RockfallError::StartBelowGround { .. }), "{e:?}");
    assert!(message(e).contains("(5, 0) m lies below the ground (z = 1 m there)"));
    // At the face's x, below its foot is below; on the face is not.
    let e = new(base(1.0), ok.clone(), [10.0, -3.5], [0.0, 0.0]);
    assert!(matches!(e, RockfallError::StartBelowGround { .. }), "{e:?}");
    assert!(Rockfall::new(t.clone(), base(1.0), [10.0, -1.0], [1.0, 0.0]).is_ok());
    let e = new(base(1.0), ok.clone(), [25.0, 1.0], [0.0, 0.0]);
    assert!(message(e).contains("x = 25 m lies outside the profile; allowed: x in [0, 20] m"));
    let e = new(base(1.0), ok.clone(), [5.0, f64::NAN], [0.0, 0.0]);
    assert!(message(e).contains("z = NaN is not finite"));
    let e = new(base(1.0), ok.clone(), [5.0, 3.0], [f64::INFINITY, 0.0]);
    assert!(message(e).contains("vx = inf is not finite"));
    let sloped = Parameters {
        slope: 0.1,
        ..base(1.0)
    };
    assert!(message(new(sloped, ok.clone(), [5.0, 3.0], [0.0, 0.0])).contains("slope is 0.1 rad"));
    let massless = Parameters {
        mass: f64::NAN,
        ..base(1.0)
    };
    assert!(matches!(
        new(massless, ok.clone(), [5.0, 3.0], [0.0, 0.0]),
        RockfallError::Parameters(_)
    ));
    for (settings, words) in [
        (
            RockfallSettings::with_stations(&[f64::NAN]),
            "station 0 at x = NaN m",
        ),
        (
            RockfallSettings::with_stations(&[1.0, 21.0]),
            "station 1 at x = 21 m",
        ),
        (
            RockfallSettings {
                rest_speed: 0.0,
                ..ok.clone()
            },
            "rest_speed = 0",
        ),
        (
            RockfallSettings {
                rest_speed: f64::NAN,
                ..ok.clone()
            },
            "rest_speed = NaN",
        ),
        (
            RockfallSettings {
                samples_per_period: 0.5,
                ..ok.clone()
            },
            "samples_per_period = 0.5",
        ),
        (
            RockfallSettings {
                corner_handovers: 0,
                ..ok.clone()
            },
            "corner_handovers",
        ),
        (
            RockfallSettings {
                max_events_per_step: 0,
                ..ok.clone()
            },
            "max_events_per_step",
        ),
    ] {
        let text = message(new(base(1.0), settings, [5.0, 3.0], [0.0, 0.0]));
        assert!(text.contains(words), "{text}");
    }
    // A material the plane model refuses with these base parameters.
    let unreachable = terrain(
        &["m, 1e6, 1e6, 0.5, restitution, 0.15, target_R_et, 0.9, 30, overlap"],
        &[(0.0, 0.0, "m"), (1.0, 0.0, "")],
    );
    let e = Rockfall::new(unreachable, base(1.0), [0.5, 1.0], [0.0, 0.0]).unwrap_err();
    assert!(
        message(e).starts_with("material 'm': R_et_target"),
        "refused at construction"
    );
    // An empty station list is fine: nothing to record.
    let mut rock = Rockfall::with_settings(
        t.clone(),
        base(1.0),
        RockfallSettings::with_stations(&[]),
        [5.0, 3.0],
        [1.0, 0.0],
    )
    .unwrap();
    run(&mut rock, 1e-3, 100, [0.0, 0.0]);
    assert!(rock.stations().is_empty());
    // Steps: NaN, infinite, zero, negative h; a NaN or infinite force. Nothing changes.
    let before = outputs(&rock);
    for h in [f64::NAN, f64::INFINITY, 0.0, -1e-3, f64::NEG_INFINITY] {
        let e = rock
            .advance(h, [0.0, 0.0], &mut |_| panic!("no event"))
            .unwrap_err();
        assert!(matches!(e, RockfallError::BadStep(x) if x.to_bits() == h.to_bits()));
        assert!(message(e).contains("allowed: finite and > 0"));
        assert_eq!(outputs(&rock), before);
    }
    for f in [
        [f64::NAN, 0.0],
        [0.0, f64::INFINITY],
        [f64::NEG_INFINITY, f64::NAN],
    ] {
        let e = rock
            .advance(1e-3, f, &mut |_| panic!("no event"))
            .unwrap_err();
        assert!(matches!(e, RockfallError::BadForce(_)));
        assert!(message(e).contains("allowed: finite"));
        assert_eq!(outputs(&rock), before);
    }
}

#[test]
fn a_failed_step_leaves_the_state_as_it_was() {
    // A step that fails after some of its pieces (a touch-down, then the step's second
    // event past max_events_per_step = 1; a contact piece past max_samples_per_step = 2)
    // is undone whole: every output as before, no event handed out; a shorter step then
    // goes on.
    let t = terrain(&[ROUGH], &[(0.0, 0.0, "rough"), (20.0, 0.0, "")]);
    let settings = RockfallSettings {
        max_events_per_step: 1,
        ..RockfallSettings::default()
    };
    let mut rock =
        Rockfall::with_settings(t.clone(), base(1.0), settings, [1.0, 0.01], [1.0, -1.0]).unwrap();
    let before = outputs(&rock);
    let e = rock
        .advance(0.1, [0.0, 0.0], &mut |_| panic!("no event"))
        .unwrap_err();
    assert!(
        matches!(e, RockfallError::TooManyEvents { events: 1, .. }),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("more than 1 events in one step"),
        "{e}"
    );
    assert_eq!(outputs(&rock), before);
    let mut events = Vec::new();
    // Lands at 9.5 ms, separates 2.4 ms later.
    rock.advance(0.011, [0.0, 0.0], &mut |e| events.push(*e))
        .unwrap();
    assert!(
        matches!(events[..], [RockfallEvent::Touchdown { .. }]),
        "{events:?}"
    );
    let settings = RockfallSettings {
        max_samples_per_step: 2,
        ..RockfallSettings::default()
    };
    let mut rock =
        Rockfall::with_settings(t, base(1.0), settings, [1.0, 0.0], [1.0, -1.0]).unwrap();
    rock.advance(1e-4, [0.0, 0.0], &mut |_| {}).unwrap();
    assert!(rock.in_contact());
    let before = outputs(&rock);
    let e = rock
        .advance(0.1, [0.0, 0.0], &mut |_| panic!("no event"))
        .unwrap_err();
    assert!(
        matches!(
            e,
            RockfallError::TooManySamples {
                limit: 2,
                segment: 0,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("more than 2; step abandoned; take shorter steps"),
        "{e}"
    );
    assert_eq!(outputs(&rock), before);
}

#[test]
fn advance_until_returns_at_stations_in_flight_and_in_contact() {
    // The default profile's run (stations crossed in flight and in contact): returning at
    // every station, each return is at its crossing, and the crossings are those of a run
    // without returns (to 1e-10: the returns cut the steps elsewhere).
    let (_, plain) = default_run(1e-3, 12.0, [0.0, 0.0]);
    let settings = RockfallSettings::with_stations(&[5.0, 12.0, 20.0, 30.0]);
    let mut rock = Rockfall::with_settings(
        default_profile(),
        base(100.0),
        settings,
        [0.5, 61.0],
        [2.0, 0.0],
    )
    .unwrap();
    let stop = RockfallStop {
        stations: true,
        ..RockfallStop::NEVER
    };
    let mut returns = Vec::new();
    while rock.time() < 12.0 - 1e-9 {
        let before = rock.time();
        let mut stations = Vec::new();
        let r = rock
            .advance_until((12.0 - before).min(1e-3), [0.0, 0.0], stop, &mut |e| {
                if let RockfallEvent::Station { passage, .. } = e {
                    stations.push(*passage)
                }
            })
            .unwrap();
        if r.is_some() {
            assert_eq!(stations.len(), 1);
            assert_eq!(stations[0].time, rock.time());
            assert_eq!(stations[0].position, rock.position());
            returns.push(stations[0]);
        }
    }
    assert_eq!(returns.len(), 4);
    assert!(returns.iter().any(|p| p.in_contact) && returns.iter().any(|p| !p.in_contact));

    for (p, record) in returns.iter().zip(plain.stations()) {
        let q = record.passage.unwrap();
        assert_relative_eq!(p.time, q.time, max_relative = 1e-10);
        assert_relative_eq!(p.position[1], q.position[1], max_relative = 1e-10);
        assert_relative_eq!(p.speed(), q.speed(), max_relative = 1e-10);
    }
}

#[test]
fn extreme_inputs_return_errors_without_panicking() {
    // Steps, forces and starts from the floating-point range's corners, on profiles of
    // everyday and of huge coordinates: every call returns (no panic), a refused step
    // changes nothing, and the state stays finite.
    let extremes = [
        0.0,
        5e-324,
        f64::MIN_POSITIVE,
        1e-300,
        1e-12,
        1e-3,
        1.0,
        1e3,
        1e150,
        1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
    ];
    let mut random = Random(0xe7_7e_4e);
    let pick = |random: &mut Random| {
        let v = extremes[random.below(extremes.len())];
        if random.below(2) == 0 { -v } else { v }
    };
    let (mut built, mut refused, mut stepped) = (0, 0, 0);
    for scale in [1.0, 1e100] {
        let t = terrain(
            &[ROUGH, SLIPPERY],
            &[
                (0.0, 3.0 * scale, "rough"),
                (2.0 * scale, 0.0, "ice"),
                (2.0 * scale, -scale, "rough"),
                (4.0 * scale, 0.0, ""),
            ],
        );
        for _ in 0..3000 {
            let x = random.uniform(0.0, 4.0) * scale;
            let z = t.profile().ground_height(x).unwrap() + pick(&mut random).abs().min(1e300);
            let v = [pick(&mut random), pick(&mut random)];
            let params = Parameters {
                mass: [1.0, 1e-6, 1e6][random.below(3)],
                integrator: [Integrator::Exact, Integrator::CentralDifference][random.below(2)],
                ..base(1.0)
            };
            let Ok(mut rock) = Rockfall::new(t.clone(), params, [x, z], v) else {
                refused += 1;
                continue;
            };
            built += 1;
            for _ in 0..5 {
                let (h, force) = (pick(&mut random), [pick(&mut random), pick(&mut random)]);
                let before = outputs(&rock);
                match rock.advance(h, force, &mut |_| {}) {
                    Ok(()) => stepped += 1,
                    Err(_) => assert_eq!(outputs(&rock), before),
                }
                assert!(rock.time().is_finite() && rock.position().iter().all(|p| p.is_finite()));
                assert!(rock.dissipated_energy().is_finite());
            }
        }
    }
    eprintln!("{built} rocks built, {refused} refused, {stepped} steps taken");
    assert!(built > 1000 && refused > 100 && stepped > 1000);
}
