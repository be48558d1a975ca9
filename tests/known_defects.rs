//! Known defects, kept as failing reproductions (ignored: `cargo test --release --test
//! known_defects -- --ignored` shows them). Each is described in README's Limits.

use point_mass_impact::model::state::Touchdown;
use point_mass_impact::model::*;

/// The exact integrator refuses a valid step just after a slip-to-stick change, with
/// `Unresolved { refusals: 33 }`: the event it finds there it refuses again and again a
/// few ulps later. Found by the terrain motion layer's random runs (2026-12-23); through
/// the FMU this step is an fmi2Discard, and taking it in two parts (split after the
/// slip-to-stick instant) succeeds. 9 of 1000 step lengths in (0, h] fail from this state.
#[test]
#[ignore = "known defect: the exact integrator refuses this valid step (README, Limits)"]
fn a_step_just_after_slip_to_stick_is_taken() {
    let params = Parameters {
        mass: 16.379831659074622,
        normal_stiffness: 1046005.9686970459,
        tangential_stiffness: 1005260.9553516912,
        normal_restitution: 0.30125300260151816,
        tangential_damping_ratio: 0.43160082869745936,
        tangential_damping: TangentialDamping::RigidBodyPerImpact,
        friction_angle: 0.6753870553278578,
        gravity: 9.81,
        slope: -0.24418970617957905,
        separation: Separation::Force,
        ..Parameters::default()
    };
    let state = State {
        time: 0.1763202547911757,
        position: [3.5169690803478724, -0.0001490614446223644],
        velocity: [-0.004298218292755573, -1.0776729991072412e-11],
        spring_elongation: -0.00012424697223160341,
        phase: Phase::Slip,
        slip_direction: -1.0,
        tangential_damping_ratio: 0.99,
        target_status: TargetStatus::NearestAbove,
        touchdown: Touchdown {
            time: 0.0,
            velocity: [-0.9758209435864568, -0.09374953475490572],
            energy: 147.71525545497093,
            external_work: 0.0,
        },
        impact_count: 0,
        last_impact: ImpactRecord::default(),
        external_force: [0.0, 0.0],
        external_work: 0.0,
        initial_energy: 147.71525545497093,
    };
    let mut m = ContactModel::restore(params, state).unwrap();
    let r = m.advance(0.001210252256625503, [0.0, 0.0], &mut |_| {});
    assert!(r.is_ok(), "{r:?}");
}
