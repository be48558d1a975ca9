//! What the two call-sequence harnesses (`harness.rs` over fmi2*, `harness3.rs` over
//! fmi3*) share: the input read as numbers, the instance's data and its serialized image
//! for the "a refused call changes nothing" oracle, and the blobs handed to the
//! deserializers.
#![allow(dead_code)]

use point_mass_impact::fmi::data::{FsmState, InstanceData};
use point_mass_impact::fmi::instance::Instance;
use point_mass_impact::fmi::serialize::{SIZE, serialize};
use point_mass_impact::fmi::variables::{BaseType, VARIABLES};
use std::ffi::{c_int, c_void};

/// Reads the input as numbers; past its end every read gives zeros.
pub struct Input<'a> {
    pub bytes: &'a [u8],
    pub at: usize,
}

impl Input<'_> {
    pub fn u8(&mut self) -> u8 {
        let b = self.bytes.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    pub fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    pub fn below(&mut self, n: usize) -> usize {
        self.u8() as usize % n.max(1)
    }
    pub fn chance(&mut self, percent: u8) -> bool {
        self.u8() % 100 < percent
    }
    /// A real: often a special value, else a scaled ordinary one.
    pub fn real(&mut self) -> f64 {
        match self.u8() % 16 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => f64::MIN_POSITIVE / 4.0,
            4 => -0.0,
            5 => 1e300,
            6 => -1e300,
            7 => f64::from_bits(u64::from(self.u32()) << 32 | u64::from(self.u32())),
            _ => {
                let mantissa = self.u32() as f64 / u32::MAX as f64 * 2.0 - 1.0;
                mantissa * 10f64.powi(self.below(13) as i32 - 6)
            }
        }
    }
    /// An integer for FMI 2.0's `fmi2Integer` (and the status kinds).
    pub fn int32(&mut self) -> c_int {
        match self.u8() % 6 {
            0 => c_int::MIN,
            1 => c_int::MAX,
            2 => -1,
            _ => self.below(7) as c_int,
        }
    }
    /// An integer for FMI 3.0's Int32 and Int64.
    pub fn int64(&mut self) -> i64 {
        match self.u8() % 7 {
            0 => i64::MIN,
            1 => i64::MAX,
            2 => i64::from(i32::MIN),
            3 => -1,
            _ => self.below(7) as i64,
        }
    }
    /// A value reference: usually one of the type's, sometimes any number.
    pub fn vr(&mut self, base: BaseType) -> u32 {
        if self.chance(85) {
            let of_type = references(base);
            of_type[self.below(of_type.len())]
        } else {
            self.u32() % 200
        }
    }

    /// A step's communication point (mostly the instance's time) and size: one in
    /// `long_odds` of 8 is 10 s, and a central-difference step is kept to 10^4 explicit
    /// steps (its cap of 10^7 in one call is tested on its own), so runs stay fast.
    pub fn step_arguments(&mut self, c: *mut c_void, long_odds: usize) -> (f64, f64) {
        let now = data(c).time();
        let point = if self.chance(85) { now } else { self.real() };
        let h = match self.below(8) {
            0 => self.real(),
            1 => 1e-9,
            k if k < 2 + long_odds => 10.0,
            _ => 10f64.powi(-(self.below(6) as i32)),
        };
        let d = data(c);
        let h = if d.params.integrator == point_mass_impact::model::Integrator::CentralDifference {
            h.min(1e4 * d.model.explicit_step())
        } else {
            h
        };
        (point, h)
    }
}

/// The value references of one base type, in the table's order.
pub fn references(base: BaseType) -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v| v.base_type() == base)
        .map(|v| v.vr)
        .collect()
}

pub fn data(c: *mut c_void) -> InstanceData {
    // SAFETY: `c` is a live instance this run created; only its data is copied.
    unsafe { (*(c as *const Instance)).data }
}

/// The instance's data as bytes, with the state machine and step status set aside (a
/// refused call may move those, as the standard says).
pub fn image(c: *mut c_void) -> Vec<u8> {
    let mut d = data(c);
    d.fsm = FsmState::Instantiated;
    d.last_step_status = 0;
    let mut out = vec![0u8; SIZE];
    serialize(&d, &mut out);
    out
}

/// A blob to deserialize: one a serializer wrote (`blobs`), or made-up bytes, then as
/// often as not bit-flipped, truncated or extended.
pub fn blob_to_deserialize(input: &mut Input, blobs: &[Vec<u8>]) -> Vec<u8> {
    let mut blob = if blobs.is_empty() || input.chance(10) {
        (0..input.below(64)).map(|_| input.u8()).collect()
    } else {
        blobs[input.below(blobs.len())].clone()
    };
    let pristine = !blob.is_empty() && input.chance(40);
    if !pristine {
        match input.below(4) {
            0 if !blob.is_empty() => {
                let i = input.u32() as usize % blob.len();
                blob[i] ^= 1 << input.below(8);
            }
            1 => blob.truncate(input.below(blob.len() + 1)),
            2 => blob.extend((0..input.below(17)).map(|_| input.u8())),
            _ => {}
        }
    }
    blob
}
