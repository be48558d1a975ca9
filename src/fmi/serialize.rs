//! The serialized FMU state: field by field, little-endian, behind a magic tag and a
//! format version, closed by a checksum. A truncated, corrupted or foreign blob is refused.
//!
//! Layout: `MAGIC` (8 bytes), version (u32), payload length (u32), payload, FNV-1a 64
//! checksum of everything before it (u64).

use super::data::{FsmState, InstanceData};
use crate::model::params::Quantity;
use crate::model::{
    ContactModel, Integrator, NormalDamping, Parameters, Phase, Separation, State,
    TangentialDamping, TargetModel, TargetStatus, TargetUnreachable,
};

pub const MAGIC: [u8; 8] = *b"PMIFMUS\0";
/// 2: with `normal_damping`; 3: with `target_unreachable`, `target_model` and the
/// state's `target_status`.
pub const VERSION: u32 = 3;

/// A Real field of `T` in the blob: how it is read out and written back.
type RealField<T> = (fn(&T) -> f64, fn(&mut T, f64));

/// An Integer field of `T` in the blob: read out, and written back if the code is valid
/// (else the message).
type CodeField<T> = (fn(&T) -> i32, fn(&mut T, i32) -> Result<(), String>);

/// The row of a Real field at `path` (`data.path`), for a table of `RealField`s.
macro_rules! real {
    ($($path:tt)+) => {
        (|d| d.$($path)+, |d, v| d.$($path)+ = v)
    };
}

/// The row of an enumeration parameter, decoded by its type's `from_code`.
macro_rules! code {
    ($field:ident: $ty:ident) => {
        (
            |p| p.$field.code(),
            |p, c| {
                p.$field = $ty::from_code(c).ok_or(format!("{} code {c}", stringify!($field)))?;
                Ok(())
            },
        )
    };
}

/// A reserved Real: written as 0, ignored when read.
const fn reserved<T>() -> RealField<T> {
    (|_| 0.0, |_, _| {})
}

/// The Real parameters of a parameter block: every quantity, in the core's order (the
/// blob's layout, unchanged since the list was written out here).
const PARAM_REALS: &[Quantity] = &Quantity::ALL;

const PARAM_CODES: &[CodeField<Parameters>] = &[
    code!(tangential_damping: TangentialDamping),
    code!(separation: Separation),
    code!(integrator: Integrator),
    code!(normal_damping: NormalDamping),
    code!(target_unreachable: TargetUnreachable),
    code!(target_model: TargetModel),
];

/// The instance's Reals outside the model: start values, inputs, derived values, times.
const DATA_REALS: &[RealField<InstanceData>] = &[
    real!(start_position[0]),
    real!(start_position[1]),
    real!(start_velocity[0]),
    real!(start_velocity[1]),
    real!(input_force[0]),
    real!(input_force[1]),
    real!(derived.normal_zeta),
    real!(derived.tangential_zeta),
    real!(derived.normal_damping),
    real!(derived.tangential_damping),
    real!(derived.contact_time),
    real!(derived.frequency_ratio),
    real!(derived.sticking_ratio),
    real!(derived.table_function),
    real!(start_time),
    // `None` is written as 0: the flag `has_stop` below says which.
    (|d| d.stop_time.unwrap_or(0.0), |d, v| d.stop_time = Some(v)),
    real!(last_successful_time),
    reserved(),
];

/// The model state's Reals (every one must be finite).
const STATE_REALS: &[RealField<State>] = &[
    real!(time),
    real!(position[0]),
    real!(position[1]),
    real!(velocity[0]),
    real!(velocity[1]),
    real!(spring_elongation),
    real!(slip_direction),
    real!(tangential_damping_ratio),
    real!(touchdown.time),
    real!(touchdown.velocity[0]),
    real!(touchdown.velocity[1]),
    real!(touchdown.energy),
    real!(touchdown.external_work),
    real!(last_impact.takeoff_velocity[0]),
    real!(last_impact.takeoff_velocity[1]),
    real!(last_impact.normal_ratio),
    real!(last_impact.tangential_ratio),
    real!(last_impact.incidence_angle),
    real!(last_impact.reflection_angle),
    real!(last_impact.duration),
    real!(last_impact.energy_dissipated),
    real!(external_force[0]),
    real!(external_force[1]),
    real!(external_work),
    real!(initial_energy),
    reserved(),
    reserved(),
    reserved(),
];

/// The instance's Integers after the Reals.
const DATA_CODES: &[CodeField<InstanceData>] = &[
    (
        |d| d.derived.region,
        |d, c| {
            d.derived.region = c;
            Ok(())
        },
    ),
    (
        |d| d.last_step_status,
        |d, c| {
            d.last_step_status = c;
            Ok(())
        },
    ),
    (
        |d| d.fsm as i32,
        |d, c| {
            d.fsm = FsmState::from_bits(c as u32).ok_or(format!("instance state {c}"))?;
            Ok(())
        },
    ),
    (
        |d| d.model.state.impact_count as i32,
        |d, c| {
            d.model.state.impact_count =
                u32::try_from(c).map_err(|_| "invalid counters or flags")?;
            Ok(())
        },
    ),
    (
        |d| d.model.state.target_status.code(),
        |d, c| {
            d.model.state.target_status =
                TargetStatus::from_code(c).ok_or(format!("target_status code {c}"))?;
            Ok(())
        },
    ),
];

/// The bytes last: the phase, then flags (each refused above its largest value).
const DATA_BYTES: &[CodeField<InstanceData>] = &[
    (
        |d| d.model.state.phase as i32,
        |d, c| {
            d.model.state.phase = Phase::from_code(c as u8).ok_or(format!("phase {c}"))?;
            Ok(())
        },
    ),
    (
        |d| i32::from(d.stale),
        |d, c| flag(c, 1).map(|_| d.stale = c == 1),
    ),
    (
        |d| i32::from(d.stop_time.is_some()),
        |d, c| flag(c, 1).map(|_| d.stop_time = d.stop_time.filter(|_| c == 1)),
    ),
    // Once reserved (0 in older blobs, which so read as both flags off).
    (
        |d| i32::from(d.early_return_stick_slip) | i32::from(d.event_pending) << 1,
        |d, c| {
            flag(c, 3)?;
            d.early_return_stick_slip = c & 1 != 0;
            d.event_pending = c & 2 != 0;
            Ok(())
        },
    ),
];

fn flag(c: i32, max: i32) -> Result<(), String> {
    (0..=max)
        .contains(&c)
        .then_some(())
        .ok_or("invalid counters or flags".into())
}

const HEADER: usize = 16;
const PARAM_BYTES: usize = PARAM_REALS.len() * 8 + PARAM_CODES.len() * 4;
/// Derived from the tables: two parameter blocks (the instance's and the model's), the
/// instance's Reals, the state's, the Integers, the bytes.
const PAYLOAD: usize = 2 * PARAM_BYTES
    + (DATA_REALS.len() + STATE_REALS.len()) * 8
    + DATA_CODES.len() * 4
    + DATA_BYTES.len();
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
    fn reals<T>(&mut self, fields: &[RealField<T>], of: &T) {
        for (get, _) in fields {
            self.bytes(&get(of).to_le_bytes());
        }
    }
    fn codes<T>(&mut self, fields: &[CodeField<T>], of: &T) {
        for (get, _) in fields {
            self.bytes(&get(of).to_le_bytes());
        }
    }
    fn params(&mut self, p: &Parameters) {
        for &q in PARAM_REALS {
            self.bytes(&q.get(p).to_le_bytes());
        }
        self.codes(PARAM_CODES, p);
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
    /// Reads the fields into `into`; whether every value read was finite.
    fn reals<T>(&mut self, fields: &[RealField<T>], into: &mut T) -> bool {
        let mut finite = true;
        for (_, set) in fields {
            let v = f64::from_le_bytes(self.take());
            finite &= v.is_finite();
            set(into, v);
        }
        finite
    }
    fn codes<T>(&mut self, fields: &[CodeField<T>], into: &mut T) -> Result<(), String> {
        fields
            .iter()
            .try_for_each(|(_, set)| set(into, i32::from_le_bytes(self.take())))
    }
    fn bytes<T>(&mut self, fields: &[CodeField<T>], into: &mut T) -> Result<(), String> {
        fields
            .iter()
            .try_for_each(|(_, set)| set(into, i32::from(self.take::<1>()[0])))
    }
    fn params(&mut self) -> Result<Parameters, String> {
        let mut p = Parameters::default();
        for &q in PARAM_REALS {
            q.set(&mut p, f64::from_le_bytes(self.take()));
        }
        self.codes(PARAM_CODES, &mut p)?;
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
    w.reals(DATA_REALS, data);
    w.reals(STATE_REALS, data.model.state());
    w.codes(DATA_CODES, data);
    for (get, _) in DATA_BYTES {
        w.bytes(&[get(data) as u8]);
    }
    let at = w.at;
    debug_assert_eq!(at, HEADER + PAYLOAD);
    let sum = fnv1a_64(&out[..at]);
    out[at..at + 8].copy_from_slice(&sum.to_le_bytes());
}

/// Checks the blob's size, tag, version and checksum.
fn check_envelope(bytes: &[u8]) -> Result<(), String> {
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
    Ok(())
}

/// Reads a serialized state, checking size, tag, version, checksum and every value.
pub fn deserialize(bytes: &[u8]) -> Result<InstanceData, String> {
    check_envelope(bytes)?;
    let mut r = Reader {
        buf: bytes,
        at: HEADER,
    };
    // Every field of the blob is overwritten; the default only supplies the others.
    let mut data = InstanceData::default();
    data.params = r.params()?;
    let model_params = r.params()?;
    r.reals(DATA_REALS, &mut data);
    let finite = r.reals(STATE_REALS, &mut data.model.state);
    r.codes(DATA_CODES, &mut data)?;
    r.bytes(DATA_BYTES, &mut data)?;
    let state = data.model.state;
    if !finite || ![1.0, -1.0].contains(&state.slip_direction) {
        return Err("a state value is not finite".into());
    }
    super::checks::check_parameters(&data).map_err(|e| e.to_string())?;
    data.model = ContactModel::restore(model_params, state).map_err(|e| e.to_string())?;
    Ok(data)
}
