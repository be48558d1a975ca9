//! Rules 3 and 4 with `target_unreachable` (refuse | nearest) and `target_model`
//! (stick | with_cap), and the output `target_status`, through the core and the FMI 2.0
//! C ABI.
//!
//! Tolerances: eq. (19) is smooth, so an extremum found to 1e-8 in `theta` is within
//! about 1e-12 of its value, and a dense scan of 20,000 points over [0.01, 0.99] misses an
//! extremum by at most (curvature <= (1 + A)^2 ~ 40) x (spacing 7e-5)^2 / 8 = 3e-8: the
//! nearest R_et agrees with the scan's to 1e-7. A simulated R_et reaches its target to
//! 1e-9 (`CAP_TOLERANCE`); the brute-force scan of zeta_t through the FMU has 240 points,
//! so where it shows the target crossed, with_cap must reach it, and where every point
//! misses it by more than 1e-3, with_cap must not claim it. Its nearest end is found by
//! sampling zeta_t and polishing the local extremes: a narrow kink of R_et(zeta_t), where
//! sticking starts or ends, can hide a slightly better value between samples; the test
//! asks for the scan's end to 1e-3 (the largest miss measured on 360 random cases, four
//! seeds, was 2.4e-4).

mod common;
use approx::assert_abs_diff_eq;
use common::*;
use point_mass_impact::fmi::description::guid;
use point_mass_impact::fmi::ffi::*;
use point_mass_impact::model::damping::*;
use point_mass_impact::model::formulas::*;
use point_mass_impact::model::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::Mutex;

const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;

const VR_KT: u32 = 3;
const VR_REN: u32 = 4;
const VR_ZETA_T: u32 = 5;
const VR_RULE: u32 = 6;
const VR_TARGET: u32 = 7;
const VR_PHI: u32 = 8;
const VR_G: u32 = 9;
const VR_THETA: u32 = 10;
const VR_UNREACHABLE: u32 = 15;
const VR_MODEL: u32 = 16;
const VR_X3: u32 = 21;
const VR_V1: u32 = 22;
const VR_V3: u32 = 23;
const VR_N_IMPACTS: u32 = 48;
const VR_RET_LAST: u32 = 50;
const VR_ZETA_IMPACT: u32 = 55;
const VR_STATUS: u32 = 57;

static LOG: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

extern "C" fn logger(
    _: *mut c_void,
    name: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push((s(name), s(message)));
}

fn last_message(name: &str) -> String {
    LOG.lock()
        .unwrap()
        .iter()
        .rev()
        .find(|(n, _)| n == name)
        .map(|(_, m)| m.clone())
        .unwrap_or_default()
}

struct Fmu {
    c: *mut c_void,
    name: String,
    _callbacks: Box<CallbackFunctions>,
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        let cb = Box::new(testing::callbacks(logger, std::ptr::null_mut()));
        let cname = CString::new(name).unwrap();
        let g = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                cname.as_ptr(),
                1,
                g.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Fmu {
            c,
            name: name.into(),
            _callbacks: cb,
        }
    }
    fn reals(&self, values: &[(u32, f64)]) -> c_int {
        let vrs: Vec<u32> = values.iter().map(|v| v.0).collect();
        let vals: Vec<f64> = values.iter().map(|v| v.1).collect();
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    fn ints(&self, values: &[(u32, c_int)]) -> c_int {
        let vrs: Vec<u32> = values.iter().map(|v| v.0).collect();
        let vals: Vec<c_int> = values.iter().map(|v| v.1).collect();
        unsafe { fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    fn init(&self) -> c_int {
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            fmi2ExitInitializationMode(self.c)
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
    fn int(&self, vr: u32) -> c_int {
        let mut v = -1;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &vr, 1, &mut v) }, OK);
        v
    }
    fn reset(&self) {
        assert_eq!(unsafe { fmi2Reset(self.c) }, OK);
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// A sliding impact case: `k_t/k_n`, `R_en`, `phi` (rad), `alpha_1` (rad), `v_i`.
#[derive(Clone, Copy, Debug)]
struct Impact {
    ratio: f64,
    restitution: f64,
    phi: f64,
    alpha: f64,
    speed: f64,
}

impl Impact {
    fn random(rng: &mut Rng) -> Impact {
        Impact {
            ratio: rng.uniform(0.05, 1.5),
            restitution: rng.uniform(0.02, 0.6),
            phi: rng.uniform(15.0, 45.0).to_radians(),
            alpha: rng.uniform(1.0, 89.0).to_radians(),
            speed: rng.uniform(1.0, 20.0),
        }
    }

    /// Sets the case on a reset FMU, starting 1 mm above the plane (the touch-down is in
    /// the step).
    fn set(
        &self,
        f: &Fmu,
        rule: c_int,
        zeta_t: f64,
        target: f64,
        unreachable: c_int,
        model: c_int,
    ) {
        assert_eq!(
            f.reals(&[
                (VR_KT, 1.0e6 * self.ratio),
                (VR_REN, self.restitution),
                (VR_ZETA_T, zeta_t),
                (VR_TARGET, target),
                (VR_PHI, self.phi),
                (VR_X3, 1e-3),
                (VR_V1, self.speed * self.alpha.sin()),
                (VR_V3, -self.speed * self.alpha.cos()),
            ]),
            OK
        );
        assert_eq!(
            f.ints(&[
                (VR_RULE, rule),
                (VR_UNREACHABLE, unreachable),
                (VR_MODEL, model)
            ]),
            OK
        );
    }
}

/// `target_unreachable = nearest` (stick model) against an exhaustive scan of eq. (19):
/// where the scan reaches the target the rule reaches it; elsewhere it takes the scan's
/// minimum or maximum over [0.01, 0.99] and says which.
#[test]
fn nearest_takes_the_end_of_the_reachable_range_an_exhaustive_scan_finds() {
    let mut rng = Rng(0x21);
    let (mut reached, mut below, mut above) = (0, 0, 0);
    for _ in 0..300 {
        let zn = rng.uniform(0.05, 0.9);
        let kr = 10f64.powf(rng.uniform(-1.5, 0.5));
        let target = rng.uniform(-0.8, 0.8);
        let n = 20_000;
        let scan = |lo: f64, hi: f64| {
            let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..=n {
                let z = lo + (hi - lo) * i as f64 / n as f64;
                let r = sticking_tangential_ratio(kr, zn, z);
                min = min.min(r);
                max = max.max(r);
            }
            (min, max)
        };
        let (all_min, all_max) = scan(0.0, 0.999_999);
        let choice = sticking_choice(zn, kr, target, 0.15, TargetUnreachable::Nearest, false)
            .expect("nearest never refuses");
        let refused = sticking_choice(zn, kr, target, 0.15, TargetUnreachable::Refuse, false);
        if target > all_min + 1e-6 && target < all_max - 1e-6 {
            assert_eq!(choice.status, TargetStatus::Reached, "{zn} {kr} {target}");
            assert_abs_diff_eq!(choice.achieved, target, epsilon = 1e-10);
            assert_eq!(refused.map(|c| c.zeta), Ok(choice.zeta));
            reached += 1;
            continue;
        }
        if choice.status == TargetStatus::Reached {
            // Within 1e-6 of the range's end: the scan cannot tell; the root is real.
            assert_abs_diff_eq!(choice.achieved, target, epsilon = 1e-10);
            continue;
        }
        let err = refused.expect_err("refuse refuses what nearest clamps");
        assert!(
            err.range.min <= all_min + 1e-7 && err.range.max >= all_max - 1e-7,
            "zeta_n {zn} k_t/k_n {kr}: {:?} vs scan [{all_min}, {all_max}]",
            err.range
        );
        let (min, max) = scan(NEAREST_ZETA_FLOOR, NEAREST_ZETA_CEILING);
        let range = choice.fallback.expect("the range searched");
        assert_abs_diff_eq!(range.min, min, epsilon = 1e-7);
        assert_abs_diff_eq!(range.max, max, epsilon = 1e-7);
        assert!((NEAREST_ZETA_FLOOR..=NEAREST_ZETA_CEILING).contains(&choice.zeta));
        assert_eq!(
            choice.achieved,
            sticking_tangential_ratio(kr, zn, choice.zeta)
        );
        if target < range.min {
            assert_eq!(choice.status, TargetStatus::NearestBelow);
            assert_eq!(choice.achieved, range.min);
            below += 1;
        } else {
            assert!(target > range.max);
            assert_eq!(choice.status, TargetStatus::NearestAbove);
            assert_eq!(choice.achieved, range.max);
            above += 1;
        }
    }
    assert!(
        reached > 30 && below > 10 && above > 10,
        "{reached} {below} {above}"
    );
}

/// The model's root finder gives what the exhaustive scan gives, to the bit, and the fast
/// range contains the scan's.
#[test]
fn the_fast_roots_are_the_scans_roots_to_the_bit() {
    let mut rng = Rng(0x5eed);
    let mut roots = 0;
    for _ in 0..400 {
        let zn = rng.uniform(0.02, 0.95);
        let kr = 10f64.powf(rng.uniform(-2.0, 1.5));
        let target = rng.uniform(-0.6, 0.6);
        let normal = if rng.uniform(0.0, 1.0) < 0.3 {
            NormalContact::force(zn)
        } else {
            NormalContact::overlap(zn)
        };
        let (mut scan, mut fast) = (Vec::new(), Vec::new());
        for_each_root(normal, kr, target, |z| scan.push(z));
        for_each_root_fast(normal, kr, target, |z| fast.push(z));
        assert_eq!(scan, fast, "{normal:?} k_t/k_n {kr} target {target}");
        roots += scan.len();
        for preferred in [0.0, 0.15, 0.9] {
            let nearest = scan.iter().copied().reduce(|b, z| {
                if (z - preferred).abs() < (b - preferred).abs() {
                    z
                } else {
                    b
                }
            });
            assert_eq!(nearest_root(normal, kr, target, preferred), nearest);
        }
    }
    assert!(roots > 100, "{roots}");
}

fn fmu_case(
    f: &Fmu,
    case: Impact,
    rule: c_int,
    zeta_t: f64,
    target: f64,
    unreachable: c_int,
    model: c_int,
) -> (c_int, f64, c_int) {
    f.reset();
    case.set(f, rule, zeta_t, target, unreachable, model);
    if f.init() != OK {
        return (ERROR, f64::NAN, 0);
    }
    let s = f.step(0.0, 0.05);
    if s != OK {
        return (s, f64::NAN, 0);
    }
    assert_eq!(f.int(VR_N_IMPACTS), 1, "{case:?}");
    (s, f.real(VR_RET_LAST), f.int(VR_STATUS))
}

/// `target_model = with_cap` against a brute-force scan of zeta_t through the FMU (rule
/// `given` at zeta_t = 0 and 240 values in [0.01, 0.99]): where the scan crosses the target, the
/// impact reaches it; where it misses it everywhere, the FMU says so (refuse: a discarded
/// step naming the target and the range; nearest: the nearest end, status 3 or 4).
#[test]
fn with_cap_reaches_the_target_where_a_brute_force_scan_of_zeta_t_does() {
    let f = Fmu::new("with_cap");
    let mut rng = Rng(0xca9);
    let (mut reached, mut missed) = (0, 0);
    for k in 0..120 {
        let case = Impact::random(&mut rng);
        let rule4 = k % 2 == 1;
        let target = if rule4 {
            rigid_body_target(case.phi.tan(), case.restitution, case.alpha)
        } else {
            rng.uniform(-0.4, 0.7)
        };
        let n = 240;
        // zeta_t = 0, then [0.01, 0.99], where nearest takes its ends.
        let brute: Vec<f64> = (0..=n + 1)
            .map(|i| {
                let z = if i == 0 {
                    0.0
                } else {
                    0.01 + 0.98 * (i - 1) as f64 / n as f64
                };
                let (s, r, _) = fmu_case(&f, case, 1, z, 0.0, 1, 1);
                assert_eq!(s, OK);
                r
            })
            .collect();
        let crosses = brute
            .windows(2)
            .any(|w| (w[0] - target) * (w[1] - target) <= 0.0);
        let gap = brute
            .iter()
            .map(|r| (r - target).abs())
            .fold(f64::INFINITY, f64::min);
        let rule = if rule4 { 4 } else { 3 };
        let (s, r_et, status) = fmu_case(&f, case, rule, 0.15, target, 2, 2);
        assert_eq!(s, OK, "{case:?}: {}", last_message("with_cap"));
        if crosses {
            assert_eq!(status, 2, "{case:?} target {target}: R_et {r_et}");
            assert_abs_diff_eq!(r_et, target, epsilon = 1e-9);
            reached += 1;
        } else if gap > 1e-3 {
            let (lo, hi) = brute[1..]
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                    (a.min(*r), b.max(*r))
                });
            if target < lo {
                assert_eq!(status, 3, "{case:?} target {target} below [{lo}, {hi}]");
                assert!(
                    r_et <= lo + 1e-3 && r_et >= target,
                    "{r_et} vs [{lo}, {hi}]"
                );
            } else {
                assert_eq!(status, 4, "{case:?} target {target} above [{lo}, {hi}]");
                assert!(
                    r_et >= hi - 1e-3 && r_et <= target,
                    "{case:?} rule4 {rule4} target {target}: {r_et} at zeta_t {} vs [{lo}, {hi}] {brute:?}",
                    f.real(VR_ZETA_IMPACT)
                );
            }
            // Refuse: the step of the impact is discarded and the message says why.
            let (s, _, _) = fmu_case(&f, case, rule, 0.15, target, 1, 2);
            assert_eq!(s, DISCARD);
            let text = last_message("with_cap");
            assert!(
                text.contains("out of reach")
                    && text.contains("friction cap")
                    && text.contains("nearest"),
                "{text}"
            );
            missed += 1;
        }
    }
    assert!(
        reached >= 8 && missed >= 5,
        "reached {reached}, missed {missed}"
    );
}

/// The status codes through the FMU, and rule 4's stick-model refusal: a discarded step,
/// the state kept at the step's start, a message naming the target and the range.
#[test]
fn target_status_codes_and_refusals_through_the_c_abi() {
    let f = Fmu::new("status");
    let case = Impact {
        ratio: 1.0,
        restitution: 0.5,
        phi: std::f64::consts::FRAC_PI_2,
        alpha: 30f64.to_radians(),
        speed: 10.0,
    };
    // Rules 1 and 2: not applicable.
    for rule in [1, 2] {
        assert_eq!(fmu_case(&f, case, rule, 0.15, 0.0, 1, 1).2, 1);
    }
    // Rule 3, stick: R_en = 0.5, k_t = k_n reaches [-0.576, -0.133] (MODEL.md's example).
    let zn = damping_ratio_from_restitution(0.5);
    let range = reachable_range(zn, 1.0);
    let (s, r, status) = fmu_case(&f, case, 3, 0.15, -0.3, 1, 1);
    assert_eq!((s, status), (OK, 2));
    assert_abs_diff_eq!(r, -0.3, epsilon = 1e-9);
    let (s, r, status) = fmu_case(&f, case, 3, 0.15, 0.0, 2, 1);
    assert_eq!((s, status), (OK, 4));
    let near = nearest_range(zn, 1.0);
    assert_abs_diff_eq!(r, near.max, epsilon = 1e-9);
    assert!(r < 0.0);
    let (s, _, status) = fmu_case(&f, case, 3, 0.15, -0.999, 2, 1);
    assert_eq!((s, status), (OK, 3));
    // Refused at initialization, the range named; the suggested ratio only where the
    // master asked for diagnostics (its search costs more than the case).
    let (s, _, _) = fmu_case(&f, case, 3, 0.15, 0.0, 1, 1);
    assert_eq!(s, ERROR);
    let text = last_message("status");
    assert!(
        text.contains("fmi2ExitInitializationMode")
            && text.contains("R_et = 0")
            && text.contains(&format!("[{:.6}, {:.6}]", range.min, range.max))
            && !text.contains("reachable at k_t/k_n"),
        "{text}"
    );
    let events = CString::new("logEvents").unwrap();
    let categories = [events.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, 1, 1, categories.as_ptr()) },
        OK
    );
    let (s, _, _) = fmu_case(&f, case, 3, 0.15, 0.0, 1, 1);
    assert_eq!(s, ERROR);
    let text = last_message("status");
    assert!(text.contains("reachable at k_t/k_n"), "{text}");
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, 0, 1, categories.as_ptr()) },
        OK
    );
    // Rule 4, stick, no sliding: target 0 is out of eq. (19)'s reach. Under the stick
    // model rule 4 takes the nearest whatever target_unreachable says (eq. (19) is no
    // statement about an impact that slides); with the cap it is refused at the step.
    for unreachable in [1, 2] {
        let (s, r, status) = fmu_case(&f, case, 4, 0.15, 0.0, unreachable, 1);
        assert_eq!((s, status), (OK, 4));
        assert_abs_diff_eq!(r, nearest_range(zn, 1.0).max, epsilon = 1e-9);
    }
    f.reset();
    case.set(&f, 4, 0.15, 0.0, 1, 2);
    assert_eq!(f.init(), OK);
    assert_eq!(f.int(VR_STATUS), 1, "before the first touch-down");
    assert_eq!(f.step(0.0, 0.05), DISCARD);
    let text = last_message("status");
    assert!(
        text.contains("fmi2DoStep: rigid_body_per_impact")
            && text.contains("alpha_1 = 30.0000 deg")
            && text.contains("target R_et = 0.000000")
            && text.contains("out of reach: with the friction cap the impacts simulated for zeta_t in [0, 0.99] give R_et in [")
            && text.contains("target_unreachable = nearest")
            && text.contains("the state is kept at t = 0"),
        "{text}"
    );
    let mut t = f64::NAN;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut t) }, OK);
    assert_eq!(t, 0.0, "lastSuccessfulTime: the step's start");
    assert_eq!(f.real(VR_X3), 1e-3, "the state kept");
    // Nearest with the cap: the impact sticks, so the top of eq. (19)'s range over
    // [0.01, 0.99] (to the golden section's precision on the simulated impacts).
    let (s, r, status) = fmu_case(&f, case, 4, 0.15, 0.0, 2, 2);
    assert_eq!((s, status), (OK, 4));
    assert_abs_diff_eq!(r, nearest_range(zn, 1.0).max, epsilon = 1e-6);
    assert!(f.real(VR_ZETA_IMPACT) >= NEAREST_ZETA_FLOOR);
}

/// A block dropped on a slope under rule 4 with nearest: where the nearest would be an
/// undamped spring (zeta_t = 0, the old fallback) it takes zeta_t >= 0.01, and the block
/// comes to rest: its velocity decays to nothing instead of oscillating for ever.
#[test]
fn rule_4_nearest_lets_a_block_on_a_slope_come_to_rest() {
    for model in [1, 2] {
        let f = Fmu::new("slope");
        f.reset();
        assert_eq!(
            f.reals(&[
                (VR_KT, 1.0e6),
                (VR_REN, 0.3),
                (VR_ZETA_T, 0.15),
                (VR_PHI, 35f64.to_radians()),
                (VR_G, 9.81),
                (VR_THETA, 20f64.to_radians()),
                (VR_X3, 0.05),
                (VR_V1, 0.5),
                (VR_V3, -1.0),
            ]),
            OK
        );
        assert_eq!(
            f.ints(&[(VR_RULE, 4), (VR_UNREACHABLE, 2), (VR_MODEL, model)]),
            OK
        );
        assert_eq!(f.init(), OK);
        let h = 1e-3;
        let mut peak_late: f64 = 0.0;
        for k in 0..3000 {
            assert_eq!(f.step(k as f64 * h, h), OK, "{}", last_message("slope"));
            if k >= 2500 {
                let v = f.real(VR_V1).hypot(f.real(VR_V3));
                peak_late = peak_late.max(v);
            }
        }
        let zeta = f.real(VR_ZETA_IMPACT);
        assert!(zeta >= NEAREST_ZETA_FLOOR, "zeta_t {zeta}");
        assert!(
            peak_late < 1e-6,
            "model {model}: still moving at {peak_late} m/s after 2.5 s"
        );
    }
}

/// Bad values of the new enumerations are refused with the variable and the allowed
/// items; the output cannot be set.
#[test]
fn bad_enumeration_values_are_refused_with_the_allowed_items() {
    let f = Fmu::new("bad");
    for (vr, value, expect) in [
        (
            VR_UNREACHABLE,
            0,
            "target_unreachable = 0 is out of range: allowed TargetUnreachable {1 = refuse, 2 = nearest}",
        ),
        (
            VR_UNREACHABLE,
            3,
            "target_unreachable = 3 is out of range: allowed TargetUnreachable {1 = refuse, 2 = nearest}",
        ),
        (
            VR_MODEL,
            -1,
            "target_model = -1 is out of range: allowed TargetModel {1 = stick, 2 = with_cap}",
        ),
    ] {
        f.reset();
        assert_eq!(f.ints(&[(vr, value)]), ERROR);
        let text = last_message("bad");
        assert!(
            text.contains("fmi2SetInteger") && text.contains(expect),
            "{text}"
        );
    }
    f.reset();
    assert_eq!(f.ints(&[(VR_STATUS, 2)]), ERROR);
    assert!(
        last_message("bad").contains("target_status"),
        "{}",
        last_message("bad")
    );
}

/// An FMU state taken mid-contact under with_cap and nearest serializes, deserializes
/// into another instance and continues bit for bit, target_status included.
#[test]
fn the_serialized_state_carries_the_new_parameters_and_the_status() {
    let case = Impact {
        ratio: 0.4,
        restitution: 0.3,
        phi: 25f64.to_radians(),
        alpha: 50f64.to_radians(),
        speed: 8.0,
    };
    let a = Fmu::new("a");
    let b = Fmu::new("b");
    a.reset();
    case.set(&a, 4, 0.15, 0.0, 2, 2);
    assert_eq!(a.init(), OK);
    let h = 5e-4;
    let mut t = 0.0;
    while a.int(VR_STATUS) == 1 {
        assert_eq!(a.step(t, h), OK);
        t += h;
    }
    let mut s = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut s) }, OK);
    let mut size = 0;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(a.c, s, &mut size) }, OK);
    let mut blob = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(a.c, s, blob.as_mut_ptr(), size) },
        OK
    );
    let mut restored = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(b.c, blob.as_ptr(), size, &mut restored) },
        OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, restored) }, OK);
    let mut u = -1;
    assert_eq!(
        unsafe { fmi2GetInteger(b.c, &VR_UNREACHABLE, 1, &mut u) },
        OK
    );
    assert_eq!(u, 2);
    assert_eq!(unsafe { fmi2GetInteger(b.c, &VR_MODEL, 1, &mut u) }, OK);
    assert_eq!(u, 2);
    assert_eq!(b.int(VR_STATUS), a.int(VR_STATUS));
    for _ in 0..40 {
        assert_eq!(a.step(t, h), OK);
        assert_eq!(b.step(t, h), OK);
        t += h;
        for vr in [VR_V1, VR_V3, VR_RET_LAST, VR_ZETA_IMPACT] {
            assert_eq!(a.real(vr).to_bits(), b.real(vr).to_bits());
        }
        assert_eq!(a.int(VR_STATUS), b.int(VR_STATUS));
    }
    unsafe {
        fmi2FreeFMUstate(a.c, &mut s);
        fmi2FreeFMUstate(b.c, &mut restored);
    }
}

/// The core: with_cap on sticking impacts (phi = 90 deg, no gravity) takes the stick
/// model's zeta_t, whose simulated impact reaches the target (one simulation).
#[test]
fn with_cap_on_a_sticking_impact_is_the_stick_solution() {
    for target in [0.0, 0.05, 0.1] {
        let base = Parameters {
            tangential_damping: TangentialDamping::TargetRet,
            target_tangential_ratio: target,
            tangential_stiffness: 1e5,
            normal_restitution: 0.3,
            ..Parameters::default()
        };
        let stick = ContactModel::new(base, [0.0, 1e-3], incoming(10.0, 30.0)).unwrap();
        let capped = Parameters {
            target_model: TargetModel::WithCap,
            ..base
        };
        let mut m = ContactModel::new(capped, [0.0, 1e-3], incoming(10.0, 30.0)).unwrap();
        m.advance(0.05, [0.0; 2], &mut |_| {}).unwrap();
        assert_eq!(m.state().target_status, TargetStatus::Reached);
        assert_eq!(
            m.state().tangential_damping_ratio,
            stick.state().tangential_damping_ratio
        );
        assert_abs_diff_eq!(
            m.state().last_impact.tangential_ratio,
            target,
            epsilon = 1e-9
        );
    }
}

/// FMI 3.0: the new enumerations as Int64 (bad values refused with their items),
/// target_status read as Int64, and a refused with_cap impact as fmi3Discard.
#[test]
fn fmi3_reads_and_refuses_the_same() {
    use point_mass_impact::fmi::ffi3::*;
    static LOG3: Mutex<Vec<String>> = Mutex::new(Vec::new());
    extern "C" fn log3(_: *mut c_void, _: c_int, _: *const c_char, message: *const c_char) {
        let text = unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned();
        LOG3.lock().unwrap().push(text);
    }
    let last = || LOG3.lock().unwrap().last().cloned().unwrap_or_default();
    let token = CString::new(guid()).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"fmi3_target".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(log3),
            None,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi3SetInt64(c, &VR_UNREACHABLE, 1, &3i64, 1), ERROR);
        assert!(
            last().contains("target_unreachable = 3 is out of range: allowed TargetUnreachable {1 = refuse, 2 = nearest}"),
            "{}",
            last()
        );
        assert_eq!(fmi3SetInt64(c, &VR_STATUS, 1, &2i64, 1), ERROR);
        assert_eq!(fmi3Reset(c), OK);
        // Rule 4 with the cap, no sliding, R_en = 0.5, k_t = k_n: target 0 out of reach.
        let reals = [
            (VR_REN, 0.5),
            (VR_X3, 1e-3),
            (VR_V1, 5.0),
            (VR_V3, -8.660254037844386),
        ];
        for (vr, v) in reals {
            assert_eq!(fmi3SetFloat64(c, &vr, 1, &v, 1), OK);
        }
        for (vr, v) in [(VR_RULE, 4i64), (VR_MODEL, 2)] {
            assert_eq!(fmi3SetInt64(c, &vr, 1, &v, 1), OK);
        }
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        let mut status = 0i64;
        assert_eq!(fmi3GetInt64(c, &VR_STATUS, 1, &mut status, 1), OK);
        assert_eq!(status, 1);
        let (mut event, mut terminate, mut early, mut t) = (0u8, 0u8, 0u8, f64::NAN);
        let s = fmi3DoStep(
            c,
            0.0,
            0.05,
            1,
            &mut event,
            &mut terminate,
            &mut early,
            &mut t,
        );
        assert_eq!(s, DISCARD, "{}", last());
        assert!(
            last().contains("fmi3DoStep: rigid_body_per_impact"),
            "{}",
            last()
        );
        assert_eq!(t, 0.0);
        fmi3FreeInstance(c);
    }
}
