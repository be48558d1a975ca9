//! All mutable state of the model in one plain `Copy` struct, so a snapshot is a copy.

/// What the mass is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// No contact force (above the plane, or below it with the clamped force at zero).
    Flight = 0,
    /// In contact, the tangential spring below the friction cap: eqs. (8)-(9).
    Stick = 1,
    /// In contact, the tangential spring force at the cap, its dashpot off: condition (A).
    Slip = 2,
    /// In contact, sticking with the spring force held at the cap while the cap changes:
    /// slip would unload the spring at once and stick (dashpot on) would exceed the cap at
    /// once, so the motion stays on the stick/slip boundary with the dashpot partly on
    /// (the Filippov solution; the limit of a DEM code's stick/slip chatter as dt -> 0).
    AtCap = 3,
}

impl Phase {
    /// `true` in stick or slip.
    pub fn in_contact(self) -> bool {
        self != Phase::Flight
    }

    /// The phase of a serialized code.
    pub fn from_code(code: u8) -> Option<Phase> {
        [Phase::Flight, Phase::Stick, Phase::Slip, Phase::AtCap]
            .into_iter()
            .find(|p| *p as u8 == code)
    }
}

/// How the target rules' last choice of `zeta_t` went (FMU output `target_status`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetStatus {
    /// Rules 1 and 2, and a per-impact choice before the first touch-down.
    NotApplicable = 1,
    /// A `zeta_t` gives the target.
    Reached = 2,
    /// The target is below the reachable range: the minimum was taken.
    NearestBelow = 3,
    /// The target is above the reachable range: the maximum was taken.
    NearestAbove = 4,
    /// `target_model = with_cap`: the contact does not end within the search horizon at
    /// the stick model's `zeta_t` (a mass coming to rest), which is kept.
    NoTakeoff = 5,
}

impl TargetStatus {
    /// The FMI enumeration value.
    pub fn code(self) -> i32 {
        self as i32
    }

    pub fn from_code(code: i32) -> Option<TargetStatus> {
        [
            TargetStatus::NotApplicable,
            TargetStatus::Reached,
            TargetStatus::NearestBelow,
            TargetStatus::NearestAbove,
            TargetStatus::NoTakeoff,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }
}

/// What the last completed contact did (issue: the impact record).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImpactRecord {
    /// Take-off velocity `(v1, v3)` (m/s).
    pub takeoff_velocity: [f64; 2],
    /// `R_en = -v3_out / v3_in` (0 when the incoming normal speed was 0, or so small that
    /// the quotient overflows).
    pub normal_ratio: f64,
    /// `R_et = v1_out / v1_in` (0 when the incoming tangential speed was 0, or so small
    /// that the quotient overflows).
    pub tangential_ratio: f64,
    /// Incidence angle `alpha_1` from the normal (rad), in [0, pi/2].
    pub incidence_angle: f64,
    /// Reflection angle `alpha_2` from the normal (rad), positive in the incoming
    /// tangential direction, negative for a rebound toward the incident side.
    pub reflection_angle: f64,
    /// Contact duration (s).
    pub duration: f64,
    /// Mechanical energy dissipated in the contact (J), external work accounted for.
    pub energy_dissipated: f64,
}

/// Where and how the current contact began.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Touchdown {
    pub time: f64,
    pub velocity: [f64; 2],
    pub energy: f64,
    pub external_work: f64,
}

/// The complete mutable state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Time (s).
    pub time: f64,
    /// `(x1, x3)` (m): along the plane and along its outward normal.
    pub position: [f64; 2],
    /// `(v1, v3)` (m/s).
    pub velocity: [f64; 2],
    /// Stored elongation `s` of the tangential spring (m); its force on the mass is `-k_t s`.
    pub spring_elongation: f64,
    pub phase: Phase,
    /// `+1` or `-1`: the sign of `s` while slipping or at the cap.
    pub slip_direction: f64,
    /// The `zeta_t` in use (changes per impact under rule `RigidBodyPerImpact`).
    pub tangential_damping_ratio: f64,
    /// How the rule's last choice of `zeta_t` went.
    pub target_status: TargetStatus,
    pub touchdown: Touchdown,
    /// Completed contacts.
    pub impact_count: u32,
    pub last_impact: ImpactRecord,
    /// The external force `(F1, F3)` of the last step (N).
    pub external_force: [f64; 2],
    /// Work done by the external force since the start (J).
    pub external_work: f64,
    /// Mechanical energy at the start (J), for the total dissipated energy.
    pub initial_energy: f64,
}
