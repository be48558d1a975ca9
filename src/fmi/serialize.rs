//! The serialized FMU state: field by field, little-endian, behind a magic tag and a
//! format version, closed by a checksum. A truncated, corrupted or foreign blob is refused.
//!
//! Layout: `MAGIC` (8 bytes), version (u32), payload length (u32), payload, FNV-1a 64
//! checksum of everything before it (u64).

use super::data::{Derived, FsmState, InstanceData};
use crate::model::state::{ImpactRecord, Touchdown};
use crate::model::{
    ContactModel, Integrator, NormalDamping, Parameters, Phase, Separation, State,
    TangentialDamping, TargetModel, TargetStatus, TargetUnreachable,
};

pub const MAGIC: [u8; 8] = *b"PMIFMUS\0";
/// 2: with `normal_damping`; 3: with `target_unreachable`, `target_model` and the
/// state's `target_status`.
pub const VERSION: u32 = 3;

const HEADER: usize = 16;
const F64_FIELDS: usize = 10 + 10 + 6 + 9 + 3 + 28;
/// Two parameter blocks of six enumerations each, then five more.
const I32_FIELDS: usize = 6 + 6 + 5;
const U8_FIELDS: usize = 4;
const PAYLOAD: usize = F64_FIELDS * 8 + I32_FIELDS * 4 + U8_FIELDS;
/// The size of every serialized state.
pub const SIZE: usize = HEADER + PAYLOAD + 8;

fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

struct Writer<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn bytes(&mut self, b: &[u8]) {
        self.buf[self.at..self.at + b.len()].copy_from_slice(b);
        self.at += b.len();
    }
    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.bytes(&v.to_le_bytes());
    }
    fn u8(&mut self, v: u8) {
        self.bytes(&[v]);
    }
    fn params(&mut self, p: &Parameters) {
        for v in [
            p.mass,
            p.normal_stiffness,
            p.tangential_stiffness,
            p.normal_restitution,
            p.tangential_damping_ratio,
            p.target_tangential_ratio,
            p.friction_angle,
            p.gravity,
            p.slope,
            p.explicit_step,
        ] {
            self.f64(v);
        }
        self.i32(p.tangential_damping.code());
        self.i32(p.separation.code());
        self.i32(p.integrator.code());
        self.i32(p.normal_damping.code());
        self.i32(p.target_unreachable.code());
        self.i32(p.target_model.code());
    }
}

struct Reader<'a> {
    buf: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        out.copy_from_slice(&self.buf[self.at..self.at + N]);
        self.at += N;
        out
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.take())
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn params(&mut self) -> Result<Parameters, String> {
        let mut p = Parameters {
            mass: self.f64(),
            normal_stiffness: self.f64(),
            tangential_stiffness: self.f64(),
            normal_restitution: self.f64(),
            tangential_damping_ratio: self.f64(),
            target_tangential_ratio: self.f64(),
            friction_angle: self.f64(),
            gravity: self.f64(),
            slope: self.f64(),
            explicit_step: self.f64(),
            ..Parameters::default()
        };
        let (a, b, c) = (self.i32(), self.i32(), self.i32());
        p.tangential_damping =
            TangentialDamping::from_code(a).ok_or(format!("tangential_damping code {a}"))?;
        p.separation = Separation::from_code(b).ok_or(format!("separation code {b}"))?;
        p.integrator = Integrator::from_code(c).ok_or(format!("integrator code {c}"))?;
        let d = self.i32();
        p.normal_damping = NormalDamping::from_code(d).ok_or(format!("normal_damping code {d}"))?;
        let (e, f) = (self.i32(), self.i32());
        p.target_unreachable =
            TargetUnreachable::from_code(e).ok_or(format!("target_unreachable code {e}"))?;
        p.target_model = TargetModel::from_code(f).ok_or(format!("target_model code {f}"))?;
        Ok(p)
    }
}

/// Writes `data` into `out`, which must be `SIZE` bytes.
pub fn serialize(data: &InstanceData, out: &mut [u8]) {
    let mut w = Writer { buf: out, at: 0 };
    w.bytes(&MAGIC);
    w.bytes(&VERSION.to_le_bytes());
    w.bytes(&(PAYLOAD as u32).to_le_bytes());
    w.params(&data.params);
    w.params(data.model.parameters());
    for v in [
        data.start_position[0],
        data.start_position[1],
        data.start_velocity[0],
        data.start_velocity[1],
        data.input_force[0],
        data.input_force[1],
    ] {
        w.f64(v);
    }
    let d = &data.derived;
    for v in [
        d.normal_zeta,
        d.tangential_zeta,
        d.normal_damping,
        d.tangential_damping,
        d.contact_time,
        d.frequency_ratio,
        d.sticking_ratio,
        d.table_function,
        data.start_time,
    ] {
        w.f64(v);
    }
    w.f64(data.stop_time.unwrap_or(0.0));
    w.f64(data.last_successful_time);
    w.f64(0.0); // reserved
    let s = data.model.state();
    let l = &s.last_impact;
    for v in [
        s.time,
        s.position[0],
        s.position[1],
        s.velocity[0],
        s.velocity[1],
        s.spring_elongation,
        s.slip_direction,
        s.tangential_damping_ratio,
        s.touchdown.time,
        s.touchdown.velocity[0],
        s.touchdown.velocity[1],
        s.touchdown.energy,
        s.touchdown.external_work,
        l.takeoff_velocity[0],
        l.takeoff_velocity[1],
        l.normal_ratio,
        l.tangential_ratio,
        l.incidence_angle,
        l.reflection_angle,
        l.duration,
        l.energy_dissipated,
        s.external_force[0],
        s.external_force[1],
        s.external_work,
        s.initial_energy,
        0.0,
        0.0,
        0.0,
    ] {
        w.f64(v);
    }
    w.i32(d.region);
    w.i32(data.last_step_status);
    w.i32(data.fsm as i32);
    w.i32(s.impact_count as i32);
    w.i32(s.target_status.code());
    w.u8(s.phase as u8);
    w.u8(u8::from(data.stale));
    w.u8(u8::from(data.stop_time.is_some()));
    // Once reserved (0 in older blobs, which so read as both flags off).
    w.u8(u8::from(data.early_return_stick_slip) | u8::from(data.event_pending) << 1);
    let at = w.at;
    debug_assert_eq!(at, HEADER + PAYLOAD);
    let sum = fnv1a_64(&out[..at]);
    out[at..at + 8].copy_from_slice(&sum.to_le_bytes());
}

/// Reads a serialized state, checking size, tag, version, checksum and every value.
pub fn deserialize(bytes: &[u8]) -> Result<InstanceData, String> {
    if bytes.len() != SIZE {
        return Err(format!("size {} bytes, expected {SIZE}", bytes.len()));
    }
    if bytes[..8] != MAGIC {
        return Err("not a PointMassImpact state (wrong tag)".into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(format!(
            "format version {version}, this FMU reads {VERSION}"
        ));
    }
    let sum = u64::from_le_bytes(bytes[SIZE - 8..].try_into().expect("8 bytes"));
    if fnv1a_64(&bytes[..SIZE - 8]) != sum {
        return Err("checksum mismatch (corrupted)".into());
    }
    let mut r = Reader {
        buf: bytes,
        at: HEADER,
    };
    let params = r.params()?;
    let model_params = r.params()?;
    let start_position = [r.f64(), r.f64()];
    let start_velocity = [r.f64(), r.f64()];
    let input_force = [r.f64(), r.f64()];
    let mut derived = Derived {
        normal_zeta: r.f64(),
        tangential_zeta: r.f64(),
        normal_damping: r.f64(),
        tangential_damping: r.f64(),
        contact_time: r.f64(),
        frequency_ratio: r.f64(),
        sticking_ratio: r.f64(),
        table_function: r.f64(),
        region: 0,
    };
    let start_time = r.f64();
    let stop_value = r.f64();
    let last_successful_time = r.f64();
    let _reserved = r.f64();
    let mut f = [0.0; 28];
    for v in &mut f {
        *v = r.f64();
    }
    derived.region = r.i32();
    let last_step_status = r.i32();
    let fsm_bits = r.i32();
    let impact_count = r.i32();
    let status = r.i32();
    let target_status =
        TargetStatus::from_code(status).ok_or(format!("target_status code {status}"))?;
    let phase = r.u8();
    let stale = r.u8();
    let has_stop = r.u8();
    let flags = r.u8();
    let fsm = FsmState::from_bits(fsm_bits as u32).ok_or(format!("instance state {fsm_bits}"))?;
    let phase = Phase::from_code(phase).ok_or(format!("phase {phase}"))?;
    if impact_count < 0 || stale > 1 || has_stop > 1 || flags > 3 {
        return Err("invalid counters or flags".into());
    }
    let state = State {
        time: f[0],
        position: [f[1], f[2]],
        velocity: [f[3], f[4]],
        spring_elongation: f[5],
        phase,
        slip_direction: f[6],
        tangential_damping_ratio: f[7],
        target_status,
        touchdown: Touchdown {
            time: f[8],
            velocity: [f[9], f[10]],
            energy: f[11],
            external_work: f[12],
        },
        impact_count: impact_count as u32,
        last_impact: ImpactRecord {
            takeoff_velocity: [f[13], f[14]],
            normal_ratio: f[15],
            tangential_ratio: f[16],
            incidence_angle: f[17],
            reflection_angle: f[18],
            duration: f[19],
            energy_dissipated: f[20],
        },
        external_force: [f[21], f[22]],
        external_work: f[23],
        initial_energy: f[24],
    };
    if f.iter().any(|v| !v.is_finite()) || ![1.0, -1.0].contains(&state.slip_direction) {
        return Err("a state value is not finite".into());
    }
    params.validate().map_err(|e| e.to_string())?;
    let model = ContactModel::restore(model_params, state).map_err(|e| e.to_string())?;
    Ok(InstanceData {
        fsm,
        params,
        start_position,
        start_velocity,
        input_force,
        model,
        stale: stale == 1,
        derived,
        start_time,
        stop_time: (has_stop == 1).then_some(stop_value),
        last_successful_time,
        last_step_status,
        early_return_stick_slip: flags & 1 != 0,
        event_pending: flags & 2 != 0,
    })
}
