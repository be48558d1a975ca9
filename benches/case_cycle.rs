//! The cost of one impact case through the FMI 2.0 C ABI, as a study's loop pays it:
//! fmi2Reset, ten values set (fmi2SetReal, fmi2SetInteger), fmi2EnterInitializationMode,
//! fmi2ExitInitializationMode, one fmi2DoStep across the impact, and the outputs read
//! (fmi2GetReal of five, fmi2GetInteger of two). Refused cases (rule 3 at initialization,
//! rule 4 at the step) are cycled the same way and counted.
//!
//!     cargo bench --bench case_cycle -- [--cases 2000] [--rounds 7] [--with-cap-cases 300]
//!
//! Two case sets of seeded random impacts: "sticking" (phi = 90 deg, k_t/k_n 0.05-1.5,
//! v_i 1-20 m/s, alpha_1 1-89 deg, R_en 0.02-0.6) and "sliding" (the same with phi
//! 15-45 deg). Every figure is the median over the rounds of: the mean ns per case, its
//! ratio to the baseline (rule 1 `given` on the same set) measured in the same round, so a
//! load from another tenant weighs on both alike, and the median and 99th percentile of the
//! cases' own times (the mean carries the integrator's rare slow contacts). The instance logs through a logger that drops the
//! messages (every message is still formatted, as for a master that shows them).

use point_mass_impact::fmi::description::guid;
use point_mass_impact::fmi::ffi::*;
use std::ffi::{CString, c_int};
use std::time::Instant;

const VR_KT: u32 = 3;
const VR_REN: u32 = 4;
const VR_ZETA_T: u32 = 5;
const VR_RULE: u32 = 6;
const VR_TARGET: u32 = 7;
const VR_PHI: u32 = 8;
const VR_UNREACHABLE: u32 = 15;
const VR_MODEL: u32 = 16;
const VR_X3: u32 = 21;
const VR_V1: u32 = 22;
const VR_V3: u32 = 23;
const OUTPUTS: [u32; 5] = [49, 50, 52, 54, 55];
const INT_OUTPUTS: [u32; 2] = [48, 57];

/// SplitMix64.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

#[derive(Clone, Copy)]
struct Case {
    ratio: f64,
    restitution: f64,
    phi: f64,
    speed: f64,
    alpha: f64,
}

fn cases(n: usize, sliding: bool, seed: u64) -> Vec<Case> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| Case {
            ratio: rng.uniform(0.05, 1.5),
            restitution: rng.uniform(0.02, 0.6),
            phi: if sliding {
                rng.uniform(15.0, 45.0).to_radians()
            } else {
                std::f64::consts::FRAC_PI_2
            },
            speed: rng.uniform(1.0, 20.0),
            alpha: rng.uniform(1.0, 89.0).to_radians(),
        })
        .collect()
}

#[derive(Clone, Copy)]
struct Rule {
    name: &'static str,
    code: c_int,
    unreachable: c_int,
    model: c_int,
    /// Error messages switched off (fmi2SetDebugLogging false): nothing is shown.
    quiet: bool,
}

/// Cycles every case once: (mean ns per case, refused cases, cases clamped to the
/// nearest), each case's time in `each` (ns).
fn cycle(
    c: *mut std::ffi::c_void,
    rule: Rule,
    set: &[Case],
    each: &mut Vec<f64>,
) -> (f64, usize, usize) {
    each.clear();
    let mut refused = 0;
    let mut clamped = 0;
    let mut out = [0.0; OUTPUTS.len()];
    let mut ints = [0; INT_OUTPUTS.len()];
    // Errors logged (the instance's default) or not; events never.
    let errors = [c"logStatusError".as_ptr()];
    unsafe { fmi2SetDebugLogging(c, c_int::from(!rule.quiet), 1, errors.as_ptr()) };
    let start = Instant::now();
    for case in set {
        let case_start = Instant::now();
        unsafe {
            fmi2Reset(c);
            let vrs = [
                VR_KT, VR_REN, VR_ZETA_T, VR_TARGET, VR_PHI, VR_X3, VR_V1, VR_V3,
            ];
            let values = [
                1.0e6 * case.ratio,
                case.restitution,
                0.15,
                0.0,
                case.phi,
                0.0,
                case.speed * case.alpha.sin(),
                -case.speed * case.alpha.cos(),
            ];
            fmi2SetReal(c, vrs.as_ptr(), vrs.len(), values.as_ptr());
            let ivrs = [VR_RULE, VR_UNREACHABLE, VR_MODEL];
            let ivals = [rule.code, rule.unreachable, rule.model];
            fmi2SetInteger(c, ivrs.as_ptr(), 3, ivals.as_ptr());
            fmi2EnterInitializationMode(c);
            if fmi2ExitInitializationMode(c) != 0 || fmi2DoStep(c, 0.0, 0.02, 1) != 0 {
                refused += 1;
            } else {
                fmi2GetReal(c, OUTPUTS.as_ptr(), OUTPUTS.len(), out.as_mut_ptr());
                fmi2GetInteger(
                    c,
                    INT_OUTPUTS.as_ptr(),
                    INT_OUTPUTS.len(),
                    ints.as_mut_ptr(),
                );
                clamped += usize::from(ints[1] == 3 || ints[1] == 4);
            }
        }
        std::hint::black_box((&out, &ints));
        each.push(case_start.elapsed().as_nanos() as f64);
    }
    (
        start.elapsed().as_nanos() as f64 / set.len() as f64,
        refused,
        clamped,
    )
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str, default: usize| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let (n, rounds, n_cap) = (
        arg("--cases", 2000),
        arg("--rounds", 7),
        arg("--with-cap-cases", 300),
    );
    let name = CString::new("cycle").unwrap();
    let g = CString::new(guid()).unwrap();
    let cb = Box::new(testing::callbacks(testing::discard, std::ptr::null_mut()));
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            1,
            g.as_ptr(),
            c"file:///tmp".as_ptr(),
            &*cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    let rule = |name, code, unreachable, model| Rule {
        name,
        code,
        unreachable,
        model,
        quiet: false,
    };
    let quiet = |r: Rule| Rule { quiet: true, ..r };
    let rules = [
        rule("given", 1, 1, 1),
        rule("equal_to_normal", 2, 1, 1),
        rule("target_R_et refuse", 3, 1, 1),
        quiet(rule("target_R_et refuse, no message", 3, 1, 1)),
        rule("target_R_et nearest", 3, 2, 1),
        rule("rigid_body_per_impact (default)", 4, 1, 1),
        rule("rigid_body_per_impact nearest", 4, 2, 1),
    ];
    let cap_rules = [
        rule("target_R_et refuse with_cap", 3, 1, 2),
        rule("target_R_et nearest with_cap", 3, 2, 2),
        rule("rigid_body_per_impact refuse with_cap", 4, 1, 2),
        rule("rigid_body_per_impact nearest with_cap", 4, 2, 2),
    ];
    println!(
        "case cycle through the FMI 2.0 C ABI: {n} cases a set (with_cap: {n_cap}), median of {rounds} rounds"
    );
    for (set_name, sliding, seed) in [("sticking", false, 1), ("sliding", true, 2)] {
        let set = cases(n, sliding, seed);
        let cap_set = &set[..n_cap.min(n)];
        println!("\n{set_name} impacts:");
        println!(
            "{:<40} {:>10} {:>7} {:>10} {:>10} {:>9} {:>9}",
            "rule", "mean ns", "ratio", "median ns", "p99 ns", "refused", "clamped"
        );
        let all: Vec<(Rule, &[Case])> = rules
            .iter()
            .map(|r| (*r, &set[..]))
            .chain(cap_rules.iter().map(|r| (*r, cap_set)))
            .collect();
        let mut times = vec![Vec::new(); all.len()];
        let mut ratios = vec![Vec::new(); all.len()];
        let mut medians = vec![Vec::new(); all.len()];
        let mut p99 = vec![Vec::new(); all.len()];
        let mut counts = vec![(0, 0); all.len()];
        let mut each = Vec::with_capacity(n);
        for _ in 0..rounds {
            let (base, _, _) = cycle(c, rules[0], &set, &mut each);
            for (k, (r, s)) in all.iter().enumerate() {
                let (t, refused, clamped) = cycle(c, *r, s, &mut each);
                times[k].push(t);
                ratios[k].push(t / base);
                each.sort_by(f64::total_cmp);
                medians[k].push(each[each.len() / 2]);
                p99[k].push(each[each.len() * 99 / 100]);
                counts[k] = (refused, clamped);
            }
        }
        for (k, (r, s)) in all.iter().enumerate() {
            println!(
                "{:<40} {:>10.0} {:>7.2} {:>10.0} {:>10.0} {:>9} {:>9}",
                r.name,
                median(times[k].clone()),
                median(ratios[k].clone()),
                median(medians[k].clone()),
                median(p99[k].clone()),
                format!("{}/{}", counts[k].0, s.len()),
                counts[k].1
            );
        }
    }
    unsafe { fmi2FreeInstance(c) };
}
