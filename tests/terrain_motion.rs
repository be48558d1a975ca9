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
use point_mass_impact::model::{
    ContactModel, Integrator, Parameters, Phase, Separation, TangentialDamping,
};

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
