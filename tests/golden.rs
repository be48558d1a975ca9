//! The golden set: a few thousand seeded random cases (every rule, both separation rules,
//! both integrators, gravity, slopes, external forces, random step sizes) run through the
//! FMI 2.0 and the FMI 3.0 C ABI, each compared bit for bit with the outputs the library
//! gave when the fixture was recorded. It guards redesigns of the step path: any change of
//! any output, at any step, of any case shows here.
//!
//! Each case's record is its step statuses and a 64-bit FNV-1a digest of the bits of every
//! recorded output after every step, plus the final state in hex for diagnosis. Both FMI
//! versions must give the same record (they share the instance runtime).
//!
//! Re-record (only for a deliberate change of results, with the reason in the commit):
//! `GOLDEN_RECORD=1 cargo test --release --test golden`.

mod common;

use common::Rng;
use point_mass_impact::fmi::description::guid;
use point_mass_impact::fmi::ffi::*;
use point_mass_impact::fmi::ffi3::*;
use point_mass_impact::fmi::variables::VARIABLES;
use std::ffi::{CString, c_char, c_int, c_void};
use std::fmt::Write as _;
use std::ptr::null;

const CASES: u64 = 3000;
const STEPS: usize = 12;
const FIXTURE: &str = "tests/fixtures/golden.txt";
const OK: c_int = 0;

/// The outputs recorded after every step, by name (value references are looked up, so
/// the set survives new variables in the table).
const REALS: [&str; 24] = [
    "time",
    "x1",
    "x3",
    "v1",
    "v3",
    "F_n",
    "F_t",
    "e_n",
    "d_n",
    "e_t",
    "d_t",
    "R_en_last",
    "R_et_last",
    "alpha_1_last",
    "alpha_2_last",
    "t_c_last",
    "E_dissipated",
    "zeta_t_impact",
    "zeta_n",
    "zeta_t_used",
    "eta_n",
    "eta_t",
    "t_c",
    "R_et_stick",
];
const INTEGERS: [&str; 2] = ["n_impacts", "region"];
const BOOLEANS: [&str; 2] = ["contact", "sliding"];

fn vr(name: &str) -> u32 {
    VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// One random case: values to set before initialization, and the steps.
struct Case {
    reals: Vec<(&'static str, f64)>,
    enums: Vec<(&'static str, i32)>,
    /// (step size, F1_ext, F3_ext) per step.
    steps: Vec<(f64, f64, f64)>,
}

/// `draw(rng)` with probability `p`, else `otherwise` (the draw is made either way, so
/// the stream does not depend on the branch).
fn either(rng: &mut Rng, p: f64, draw: impl Fn(&mut Rng) -> f64, otherwise: f64) -> f64 {
    let v = draw(rng);
    if rng.uniform(0.0, 1.0) < p {
        v
    } else {
        otherwise
    }
}

fn random_case(seed: u64) -> Case {
    let mut rng = Rng(0x601D_E115_0000 ^ seed.wrapping_mul(0x9E37_79B9));
    let mass = 10f64.powf(rng.uniform(-1.0, 2.0));
    let k_n = 10f64.powf(rng.uniform(4.0, 7.0));
    let k_t = k_n * 10f64.powf(rng.uniform(-1.5, 1.0));
    let r_en = rng.uniform(0.05, 0.95);
    let rule = rng.pick(&[1, 1, 2, 3, 4]);
    let separation = rng.pick(&[1, 1, 2]);
    // Under force, restitution below exp(-2) is refused: take eq. (1) there, as DEM codes do.
    let normal_damping = if separation == 2 && r_en <= 0.14 {
        2
    } else {
        rng.pick(&[1, 1, 2])
    };
    let integrator = rng.pick(&[1, 1, 1, 2]);
    let phi = either(
        &mut rng,
        0.5,
        |r| r.uniform(0.05, 1.4),
        std::f64::consts::FRAC_PI_2,
    );
    let g = rng.pick(&[0.0, 9.81]);
    let theta = either(&mut rng, 0.5, |r| r.uniform(-0.6, 0.6), 0.0);
    let speed = rng.uniform(0.1, 20.0);
    let angle = rng.uniform(0.0, 1.5);
    let (v1, v3) = (speed * angle.sin(), -speed * angle.cos());
    let x3 = either(&mut rng, 0.33, |r| r.uniform(0.0, 0.5), 0.0);
    let reals = vec![
        ("m", mass),
        ("k_n", k_n),
        ("k_t", k_t),
        ("R_en", r_en),
        (
            "zeta_t",
            either(&mut rng, 0.5, |r| r.uniform(0.0, 0.9), 0.0),
        ),
        ("R_et_target", rng.uniform(-0.3, 0.5)),
        ("phi", phi),
        ("g", g),
        ("theta", theta),
        ("x1", rng.uniform(-1.0, 1.0)),
        ("x3", x3),
        ("v1", v1),
        ("v3", v3),
    ];
    let enums = vec![
        ("tangential_damping", rule),
        ("separation", separation),
        ("normal_damping", normal_damping),
        ("integrator", integrator),
    ];
    let t_c = std::f64::consts::PI * (mass / k_n).sqrt();
    let steps = (0..STEPS)
        .map(|_| {
            let h = t_c * 10f64.powf(rng.uniform(-2.0, 1.5));
            let force = |rng: &mut Rng| either(rng, 0.33, |r| mass * r.uniform(-20.0, 20.0), 0.0);
            (h, force(&mut rng), force(&mut rng))
        })
        .collect();
    Case {
        reals,
        enums,
        steps,
    }
}

/// What a case gave: statuses, digest, final state.
#[derive(Debug, PartialEq)]
struct Record {
    statuses: String,
    digest: u64,
    last: [f64; 5],
}

impl Record {
    fn line(&self, seed: u64) -> String {
        let mut s = format!("{seed} {} {:016x}", self.statuses, self.digest);
        for v in self.last {
            write!(s, " {:016x}", v.to_bits()).unwrap();
        }
        s
    }
}

/// FNV-1a over the outputs' bits.
struct Digest(u64);

impl Digest {
    fn add(&mut self, bits: u64) {
        for b in bits.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01B3);
        }
    }
}

extern "C" fn quiet2(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
    _: *const c_char,
) {
}

extern "C" fn quiet3(_: *mut c_void, _: c_int, _: *const c_char, _: *const c_char) {}

/// The calls a version offers, so one driver runs both.
trait Api {
    fn set_real(&self, vr: u32, v: f64) -> c_int;
    fn set_enum(&self, vr: u32, v: i32) -> c_int;
    fn init(&self) -> c_int;
    fn step(&self, t: f64, h: f64) -> c_int;
    fn real(&self, vr: u32) -> f64;
    fn int(&self, vr: u32) -> i64;
    fn boolean(&self, vr: u32) -> bool;
}

struct Fmi2 {
    c: *mut c_void,
    _callbacks: Box<CallbackFunctions>,
}

impl Fmi2 {
    fn new() -> Fmi2 {
        let cb = Box::new(testing::callbacks(quiet2, null::<c_void>() as *mut c_void));
        let g = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                c"golden".as_ptr(),
                1,
                g.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Fmi2 { c, _callbacks: cb }
    }
}

impl Drop for Fmi2 {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

impl Api for Fmi2 {
    fn set_real(&self, vr: u32, v: f64) -> c_int {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }
    fn set_enum(&self, vr: u32, v: i32) -> c_int {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &v) }
    }
    fn init(&self) -> c_int {
        unsafe {
            fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0)
                .max(fmi2EnterInitializationMode(self.c))
                .max(fmi2ExitInitializationMode(self.c))
        }
    }
    fn step(&self, t: f64, h: f64) -> c_int {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    fn real(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) }, OK);
        v
    }
    fn int(&self, vr: u32) -> i64 {
        let mut v = 0;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &vr, 1, &mut v) }, OK);
        v as i64
    }
    fn boolean(&self, vr: u32) -> bool {
        let mut v = 0;
        assert_eq!(unsafe { fmi2GetBoolean(self.c, &vr, 1, &mut v) }, OK);
        v != 0
    }
}

struct Fmi3 {
    c: *mut c_void,
}

impl Fmi3 {
    fn new() -> Fmi3 {
        let token = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                c"golden".as_ptr(),
                token.as_ptr(),
                null(),
                0,
                0,
                0,
                0,
                null(),
                0,
                null::<c_void>() as *mut c_void,
                Some(quiet3),
                None,
            )
        };
        assert!(!c.is_null());
        Fmi3 { c }
    }
}

impl Drop for Fmi3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) }
    }
}

impl Api for Fmi3 {
    fn set_real(&self, vr: u32, v: f64) -> c_int {
        unsafe { fmi3SetFloat64(self.c, &vr, 1, &v, 1) }
    }
    fn set_enum(&self, vr: u32, v: i32) -> c_int {
        let v = v as i64;
        unsafe { fmi3SetInt64(self.c, &vr, 1, &v, 1) }
    }
    fn init(&self) -> c_int {
        unsafe {
            fmi3EnterInitializationMode(self.c, 0, 0.0, 0.0, 0, 0.0)
                .max(fmi3ExitInitializationMode(self.c))
        }
    }
    fn step(&self, t: f64, h: f64) -> c_int {
        let (mut needed, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        unsafe {
            fmi3DoStep(
                self.c,
                t,
                h,
                1,
                &mut needed,
                &mut terminate,
                &mut early,
                &mut last,
            )
        }
    }
    fn real(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi3GetFloat64(self.c, &vr, 1, &mut v, 1) }, OK);
        v
    }
    fn int(&self, vr: u32) -> i64 {
        let mut v = 0;
        assert_eq!(unsafe { fmi3GetInt32(self.c, &vr, 1, &mut v, 1) }, OK);
        v as i64
    }
    fn boolean(&self, vr: u32) -> bool {
        let mut v = 0u8;
        assert_eq!(unsafe { fmi3GetBoolean(self.c, &vr, 1, &mut v, 1) }, OK);
        v != 0
    }
}

/// Runs one case; stops at the first step that is not fmi2OK / fmi3OK.
fn run(api: &dyn Api, case: &Case) -> Record {
    let mut statuses = String::new();
    let mut digest = Digest(0xCBF2_9CE4_8422_2325);
    let mut status = OK;
    for (name, v) in &case.reals {
        status = status.max(api.set_real(vr(name), *v));
    }
    for (name, v) in &case.enums {
        status = status.max(api.set_enum(vr(name), *v));
    }
    status = status.max(api.init());
    statuses.push(char::from(b'0' + status as u8));
    let reals: Vec<u32> = REALS.iter().map(|n| vr(n)).collect();
    let ints: Vec<u32> = INTEGERS.iter().map(|n| vr(n)).collect();
    let bools: Vec<u32> = BOOLEANS.iter().map(|n| vr(n)).collect();
    let mut t = 0.0;
    if status == OK {
        for &(h, f1, f3) in &case.steps {
            api.set_real(vr("F1_ext"), f1);
            api.set_real(vr("F3_ext"), f3);
            let st = api.step(t, h);
            statuses.push(char::from(b'0' + st as u8));
            if st != OK {
                break;
            }
            t = api.real(vr("time"));
            reals
                .iter()
                .for_each(|&r| digest.add(api.real(r).to_bits()));
            ints.iter().for_each(|&r| digest.add(api.int(r) as u64));
            bools
                .iter()
                .for_each(|&r| digest.add(api.boolean(r) as u64));
        }
    }
    let last = if status == OK {
        ["x1", "x3", "v1", "v3", "E_dissipated"].map(|n| api.real(vr(n)))
    } else {
        [f64::NAN; 5]
    };
    Record {
        statuses,
        digest: digest.0,
        last,
    }
}

#[test]
fn every_golden_case_gives_the_recorded_outputs_through_both_fmi_versions() {
    let lines: Vec<String> = (0..CASES)
        .map(|seed| {
            let case = random_case(seed);
            // GOLDEN_SHOW=SEED prints a case's inputs, to reproduce a difference.
            if std::env::var("GOLDEN_SHOW").is_ok_and(|v| v == seed.to_string()) {
                println!(
                    "case {seed}: {:?} {:?}\nsteps {:?}",
                    case.reals, case.enums, case.steps
                );
            }
            let r2 = run(&Fmi2::new(), &case);
            let r3 = run(&Fmi3::new(), &case);
            assert_eq!(
                r2.line(seed),
                r3.line(seed),
                "case {seed}: FMI 2.0 against 3.0"
            );
            r2.line(seed)
        })
        .collect();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(FIXTURE);
    if std::env::var_os("GOLDEN_RECORD").is_some() {
        let mut text =
            String::from("# seed statuses(init, steps) digest x1 x3 v1 v3 E_dissipated\n");
        lines.iter().for_each(|l| writeln!(text, "{l}").unwrap());
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).expect("the golden fixture");
    let recorded: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(recorded.len(), lines.len(), "number of cases");
    let differing: Vec<String> = lines
        .iter()
        .zip(&recorded)
        .filter(|(now, then)| now.as_str() != **then)
        .map(|(now, then)| format!("  now  {now}\n  then {then}"))
        .collect();
    assert!(
        differing.is_empty(),
        "{} of {CASES} cases differ from the golden set:\n{}",
        differing.len(),
        differing[..differing.len().min(5)].join("\n")
    );
    // The set must exercise what it guards: refused starts, and mostly complete runs.
    let statuses: Vec<&str> = recorded
        .iter()
        .map(|l| l.split(' ').nth(1).unwrap())
        .collect();
    assert!(
        statuses.iter().filter(|s| s.starts_with('3')).count() > 0,
        "a refused start"
    );
    assert!(statuses.iter().filter(|s| s.len() == STEPS + 1).count() > CASES as usize / 2);
}

// The FMI 3.0 step in segments (early return, intermediateUpdate): the same cases, each
// communication step taken as a master with early return takes it (from each early
// return on to the step's end), and once more through intermediateUpdate alone (one
// call, a callback at each event). The record adds each call's status, early return
// and last successful time, the callbacks' times and the events' log messages.

const SEGMENTS_FIXTURE: &str = "tests/fixtures/golden_segments.txt";

/// Early returns and callbacks over the set, to show it exercises them.
static EARLY_RETURNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
static CALLBACKS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

thread_local! {
    /// What the callbacks saw, in order: bytes digested after each call.
    static SEEN: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

extern "C" fn events3(
    _: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let category = unsafe { std::ffi::CStr::from_ptr(category) }.to_bytes();
    if category == b"logEvents" {
        let message = unsafe { std::ffi::CStr::from_ptr(message) }.to_bytes();
        SEEN.with(|s| {
            let mut s = s.borrow_mut();
            s.push(status as u8);
            s.extend_from_slice(message);
        });
    }
}

unsafe extern "C" fn update3(
    _: *mut c_void,
    time: f64,
    _: u8,
    _: u8,
    _: u8,
    can_return_early: u8,
    requested: *mut u8,
    _: *mut f64,
) {
    CALLBACKS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    SEEN.with(|s| {
        let mut s = s.borrow_mut();
        s.extend_from_slice(&time.to_bits().to_le_bytes());
        s.push(can_return_early);
    });
    unsafe { *requested = 0 };
}

type Update3 = unsafe extern "C" fn(*mut c_void, f64, u8, u8, u8, u8, *mut u8, *mut f64);

/// An FMI 3.0 instance that steps in segments: early return (no event mode) with
/// intermediateUpdate, or intermediateUpdate alone; its events logged.
struct Segmented {
    c: *mut c_void,
    early_return: bool,
}

impl Segmented {
    fn new(early_return: bool) -> Segmented {
        let token = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                c"golden".as_ptr(),
                token.as_ptr(),
                null(),
                0,
                0,
                0,
                u8::from(early_return),
                null(),
                0,
                null::<c_void>() as *mut c_void,
                Some(events3),
                Some(update3 as Update3),
            )
        };
        assert!(!c.is_null());
        let categories = [c"logEvents".as_ptr()];
        assert_eq!(
            unsafe { fmi3SetDebugLogging(c, 1, 1, categories.as_ptr()) },
            OK
        );
        Segmented { c, early_return }
    }
}

impl Drop for Segmented {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) }
    }
}

/// One communication step from `t` to `t + h`: `(status, calls)`, each call's early
/// return and last successful time added to `digest` with what the callbacks saw.
fn segmented_step(s: &Segmented, t: f64, h: f64, digest: &mut Digest) -> c_int {
    let end = t + h;
    let mut now = t;
    // A step holds at most a few thousand events here (12 steps of up to 30 t_c).
    for _ in 0..100_000 {
        let (mut needed, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let st = unsafe {
            fmi3DoStep(
                s.c,
                now,
                if now == t { h } else { end - now },
                1,
                &mut needed,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        digest.add(st as u64);
        SEEN.with(|seen| {
            for &b in seen.borrow().iter() {
                digest.add(b as u64);
            }
            seen.borrow_mut().clear();
        });
        if st != OK {
            return st;
        }
        digest.add(early as u64);
        digest.add(last.to_bits());
        EARLY_RETURNS.fetch_add(early as usize, std::sync::atomic::Ordering::Relaxed);
        if early == 0 || !s.early_return || last >= end {
            return OK;
        }
        now = last;
    }
    panic!("a step of more than 100000 early returns");
}

fn run_segmented(early_return: bool, case: &Case) -> Record {
    let s = Segmented::new(early_return);
    let api = Fmi3 { c: s.c };
    let mut statuses = String::new();
    let mut digest = Digest(0xCBF2_9CE4_8422_2325);
    let mut status = OK;
    for (name, v) in &case.reals {
        status = status.max(api.set_real(vr(name), *v));
    }
    for (name, v) in &case.enums {
        status = status.max(api.set_enum(vr(name), *v));
    }
    status = status.max(api.init());
    statuses.push(char::from(b'0' + status as u8));
    let mut t = 0.0;
    if status == OK {
        for &(h, f1, f3) in &case.steps {
            api.set_real(vr("F1_ext"), f1);
            api.set_real(vr("F3_ext"), f3);
            let st = segmented_step(&s, t, h, &mut digest);
            statuses.push(char::from(b'0' + st as u8));
            if st != OK {
                break;
            }
            t = api.real(vr("time"));
            for n in REALS {
                digest.add(api.real(vr(n)).to_bits());
            }
            for n in INTEGERS {
                digest.add(api.int(vr(n)) as u64);
            }
            for n in BOOLEANS {
                digest.add(api.boolean(vr(n)) as u64);
            }
        }
    }
    let last = if status == OK {
        ["x1", "x3", "v1", "v3", "E_dissipated"].map(|n| api.real(vr(n)))
    } else {
        [f64::NAN; 5]
    };
    // `s` frees the instance; `api` must not.
    std::mem::forget(api);
    Record {
        statuses,
        digest: digest.0,
        last,
    }
}

/// The golden cases through FMI 3.0's step in segments, compared bit for bit with the
/// library before the step-path redesign (the fixture recorded from it, 2026-12-23):
/// the segment loop moved from the FFI glue to the instance layer in the redesign.
#[test]
fn every_golden_case_gives_the_recorded_segments_through_fmi3() {
    let lines: Vec<String> = (0..CASES)
        .flat_map(|seed| {
            let case = random_case(seed);
            [true, false].map(|early| {
                let tag = if early { "return" } else { "update" };
                format!("{tag} {}", run_segmented(early, &case).line(seed))
            })
        })
        .collect();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(SEGMENTS_FIXTURE);
    if std::env::var_os("GOLDEN_RECORD").is_some() {
        let mut text = String::from(
            "# mode seed statuses(init, steps) digest x1 x3 v1 v3 E_dissipated (FMI 3.0 in segments)\n",
        );
        lines.iter().for_each(|l| writeln!(text, "{l}").unwrap());
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).expect("the golden fixture of segments");
    let recorded: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(recorded.len(), lines.len(), "number of cases");
    let differing: Vec<String> = lines
        .iter()
        .zip(&recorded)
        .filter(|(now, then)| now.as_str() != **then)
        .map(|(now, then)| format!("  now  {now}\n  then {then}"))
        .collect();
    assert!(
        differing.is_empty(),
        "{} of {} segmented runs differ from the golden set:\n{}",
        differing.len(),
        lines.len(),
        differing[..differing.len().min(5)].join("\n")
    );
    let early = EARLY_RETURNS.load(std::sync::atomic::Ordering::Relaxed);
    let callbacks = CALLBACKS.load(std::sync::atomic::Ordering::Relaxed);
    println!("{early} early returns, {callbacks} intermediateUpdate calls");
    assert!(
        early > 1000 && callbacks >= 2 * early,
        "{early} {callbacks}"
    );
}
