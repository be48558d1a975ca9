//! The C-ABI driver: loads an FMU's binary with dlopen and calls its exported functions
//! exactly as a master does (instantiate, set start values, initialize, then a loop of
//! fmi2DoStep and fmi2GetReal of four outputs, or fmi3DoStep and fmi3GetFloat64 for an
//! FMI 3.0 FMU), timing the loop.
//!
//!     cargo bench --bench c_abi -- [--fmu PATH] [--anchor BouncingBall.fmu] [--runs 21] [--steps 3000]
//!                                  [--only 'part of a scenario name'] [--integrator exact|central] [--h 1e-3]
//!
//! Either FMU may be FMI 2.0 or FMI 3.0 (read from its modelDescription.xml); the FMI 3.0
//! route instantiates without event mode and early return, as a fixed-step master does.
//!
//! Prints ns per fmi2DoStep (median of the runs, with min and max) for each scenario of
//! PointMassImpact at H = 1e-3 and 1e-4 s (exact and central-difference), and, with
//! --anchor, for the Reference FMUs' BouncingBall (FMI 2.0, Release, built locally from
//! a fetched copy; never committed), with every figure also as a ratio to the anchor:
//! the anchor's runs alternate with each scenario's, and the ratio is of the two medians
//! of that window, so a load from another tenant weighs on both alike.

use std::ffi::{CString, c_char, c_int, c_void};
use std::io::Read;
use std::time::Instant;

type C = *mut c_void;
type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Callbacks,
    c_int,
    c_int,
) -> C;
type Unary = unsafe extern "C" fn(C) -> c_int;
type Setup = unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> c_int;
type DoStep = unsafe extern "C" fn(C, f64, f64, c_int) -> c_int;
type GetReal = unsafe extern "C" fn(C, *const u32, usize, *mut f64) -> c_int;
type SetReal = unsafe extern "C" fn(C, *const u32, usize, *const f64) -> c_int;
type SetInteger = unsafe extern "C" fn(C, *const u32, usize, *const c_int) -> c_int;
type Free = unsafe extern "C" fn(C);

type Log3 = extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
type Instantiate3 = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    u8,
    u8,
    *const u32,
    usize,
    *mut c_void,
    Option<Log3>,
    *const c_void,
) -> C;
type Enter3 = unsafe extern "C" fn(C, u8, f64, f64, u8, f64) -> c_int;
type DoStep3 = unsafe extern "C" fn(C, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int;
type GetFloat64 = unsafe extern "C" fn(C, *const u32, usize, *mut f64, usize) -> c_int;
type SetFloat64 = unsafe extern "C" fn(C, *const u32, usize, *const f64, usize) -> c_int;
type SetInt64 = unsafe extern "C" fn(C, *const u32, usize, *const i64, usize) -> c_int;

extern "C" fn quiet3(_: *mut c_void, _: c_int, _: *const c_char, _: *const c_char) {}

/// The FMI 3.0 functions the driver calls.
struct Fmi3 {
    instantiate: Instantiate3,
    enter: Enter3,
    exit: Unary,
    do_step: DoStep3,
    get: GetFloat64,
    set: SetFloat64,
    set_int64: SetInt64,
    free: Free,
}

#[repr(C)]
struct Callbacks {
    logger: extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    allocate: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    env: *mut c_void,
}

/// A logger that ignores its (variadic) arguments: on x86-64 System V a variadic call
/// to a function that reads none of them is well defined.
extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}

struct Fmu {
    guid: CString,
    _dir: std::path::PathBuf,
    /// Set for an FMI 3.0 FMU (then the FMI 2.0 fields are unused).
    fmi3: Option<Fmi3>,
    instantiate: Instantiate,
    setup: Setup,
    enter: Unary,
    exit: Unary,
    do_step: DoStep,
    get_real: GetReal,
    set_real: SetReal,
    set_integer: SetInteger,
    free: Free,
}

fn attribute(xml: &str, name: &str) -> String {
    let key = format!(" {name}=\"");
    let at = xml
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in modelDescription.xml"))
        + key.len();
    xml[at..at + xml[at..].find('"').unwrap()].to_string()
}

fn load(path: &str) -> Fmu {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut zip = zip::ZipArchive::new(file).expect("an FMU is a zip archive");
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .expect("modelDescription.xml")
        .read_to_string(&mut xml)
        .unwrap();
    let cosim = &xml[xml.find("<CoSimulation").expect("a co-simulation FMU")..];
    let id = attribute(cosim, "modelIdentifier");
    let v3 = attribute(&xml, "fmiVersion").starts_with('3');
    let dir = std::env::temp_dir().join(format!(
        "c_abi_{}_{}_{}",
        id,
        u8::from(v3) + 2,
        std::process::id()
    ));
    zip.extract(&dir).unwrap();
    let platform = if v3 { "x86_64-linux" } else { "linux64" };
    let so = CString::new(
        dir.join(format!("binaries/{platform}/{id}.so"))
            .to_str()
            .unwrap(),
    )
    .unwrap();
    let lib = unsafe { libc::dlopen(so.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    assert!(!lib.is_null(), "dlopen {so:?} failed");
    let sym = |name: &str| {
        let n = CString::new(name).unwrap();
        let f = unsafe { libc::dlsym(lib, n.as_ptr()) };
        assert!(!f.is_null(), "{name} missing");
        f
    };
    // An FMI 3.0 binary has no fmi2* symbols: their slots get a stand-in never called.
    let sym2 = |name: &str| {
        if v3 {
            std::ptr::null_mut::<c_void>().wrapping_add(1)
        } else {
            sym(name)
        }
    };
    let fmi3 = v3.then(|| unsafe {
        Fmi3 {
            instantiate: std::mem::transmute::<*mut c_void, Instantiate3>(sym(
                "fmi3InstantiateCoSimulation",
            )),
            enter: std::mem::transmute::<*mut c_void, Enter3>(sym("fmi3EnterInitializationMode")),
            exit: std::mem::transmute::<*mut c_void, Unary>(sym("fmi3ExitInitializationMode")),
            do_step: std::mem::transmute::<*mut c_void, DoStep3>(sym("fmi3DoStep")),
            get: std::mem::transmute::<*mut c_void, GetFloat64>(sym("fmi3GetFloat64")),
            set: std::mem::transmute::<*mut c_void, SetFloat64>(sym("fmi3SetFloat64")),
            set_int64: std::mem::transmute::<*mut c_void, SetInt64>(sym("fmi3SetInt64")),
            free: std::mem::transmute::<*mut c_void, Free>(sym("fmi3FreeInstance")),
        }
    });
    let sym = sym2;
    unsafe {
        Fmu {
            guid: CString::new(attribute(
                &xml,
                if v3 { "instantiationToken" } else { "guid" },
            ))
            .unwrap(),
            _dir: dir,
            fmi3,
            instantiate: std::mem::transmute::<*mut c_void, Instantiate>(sym("fmi2Instantiate")),
            setup: std::mem::transmute::<*mut c_void, Setup>(sym("fmi2SetupExperiment")),
            enter: std::mem::transmute::<*mut c_void, Unary>(sym("fmi2EnterInitializationMode")),
            exit: std::mem::transmute::<*mut c_void, Unary>(sym("fmi2ExitInitializationMode")),
            do_step: std::mem::transmute::<*mut c_void, DoStep>(sym("fmi2DoStep")),
            get_real: std::mem::transmute::<*mut c_void, GetReal>(sym("fmi2GetReal")),
            set_real: std::mem::transmute::<*mut c_void, SetReal>(sym("fmi2SetReal")),
            set_integer: std::mem::transmute::<*mut c_void, SetInteger>(sym("fmi2SetInteger")),
            free: std::mem::transmute::<*mut c_void, Free>(sym("fmi2FreeInstance")),
        }
    }
}

struct Scenario {
    name: &'static str,
    reals: Vec<(u32, f64)>,
    ints: Vec<(u32, c_int)>,
    outputs: [u32; 4],
}

/// One FMI 3.0 run, as `run`.
fn run3(fmu: &Fmu, f: &Fmi3, s: &Scenario, h: f64, steps: usize) -> f64 {
    let mut out = [0.0f64; 4];
    unsafe {
        let c = (f.instantiate)(
            c"bench".as_ptr(),
            fmu.guid.as_ptr(),
            c"/tmp/".as_ptr(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(quiet3),
            std::ptr::null(),
        );
        assert!(!c.is_null(), "instantiate {}", s.name);
        for &(vr, v) in &s.reals {
            assert_eq!((f.set)(c, &vr, 1, &v, 1), 0, "{} vr {vr}", s.name);
        }
        for &(vr, v) in &s.ints {
            let v = i64::from(v);
            assert_eq!((f.set_int64)(c, &vr, 1, &v, 1), 0, "{} vr {vr}", s.name);
        }
        assert_eq!((f.enter)(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!((f.exit)(c), 0, "{}", s.name);
        let (mut needed, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let start = Instant::now();
        for k in 0..steps {
            let status = (f.do_step)(
                c,
                k as f64 * h,
                h,
                1,
                &mut needed,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert_eq!(status, 0, "{} step {k}", s.name);
            (f.get)(c, s.outputs.as_ptr(), 4, out.as_mut_ptr(), 4);
        }
        let ns = start.elapsed().as_nanos() as f64 / steps as f64;
        std::hint::black_box(out);
        (f.free)(c);
        ns
    }
}

/// One run: a fresh instance, `steps` steps of `h`; returns ns per step of the loop.
fn run(fmu: &Fmu, s: &Scenario, h: f64, steps: usize) -> f64 {
    if let Some(f) = &fmu.fmi3 {
        return run3(fmu, f, s, h, steps);
    }
    let cb = Callbacks {
        logger: quiet,
        allocate: libc::calloc,
        free: libc::free,
        step_finished: std::ptr::null(),
        env: std::ptr::null_mut(),
    };
    let mut out = [0.0f64; 4];
    unsafe {
        let c = (fmu.instantiate)(
            c"bench".as_ptr(),
            1,
            fmu.guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null(), "instantiate {}", s.name);
        for &(vr, v) in &s.reals {
            assert_eq!((fmu.set_real)(c, &vr, 1, &v), 0, "{} vr {vr}", s.name);
        }
        for &(vr, v) in &s.ints {
            assert_eq!((fmu.set_integer)(c, &vr, 1, &v), 0, "{} vr {vr}", s.name);
        }
        assert_eq!((fmu.setup)(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!((fmu.enter)(c), 0);
        assert_eq!((fmu.exit)(c), 0, "{}", s.name);
        let start = Instant::now();
        for k in 0..steps {
            let status = (fmu.do_step)(c, k as f64 * h, h, 1);
            assert_eq!(status, 0, "{} step {k}", s.name);
            (fmu.get_real)(c, s.outputs.as_ptr(), 4, out.as_mut_ptr());
        }
        let ns = start.elapsed().as_nanos() as f64 / steps as f64;
        std::hint::black_box(out);
        (fmu.free)(c);
        ns
    }
}

fn scenarios(integrator: c_int) -> Vec<Scenario> {
    let (m, kn, g) = (10.0, 1e6, 9.81);
    let base = |extra: &[(u32, f64)]| {
        let mut v = vec![
            (1, m),
            (2, kn),
            (3, 3e5),
            (4, 0.5),
            (5, 0.3),
            (8, 0.6),
            (9, g),
            (20, 0.0),
            (22, 0.0),
            (23, 0.0),
        ];
        v.extend_from_slice(extra);
        v
    };
    let rest = |theta_deg: f64| -m * g * f64::to_radians(theta_deg).cos() / kn;
    let out = [20, 21, 22, 23];
    let ints = vec![(12, integrator)];
    vec![
        Scenario {
            name: "free flight (x3 = 100 m, falling)",
            reals: base(&[(21, 100.0)]),
            ints: ints.clone(),
            outputs: out,
        },
        Scenario {
            name: "resting on a level plane",
            reals: base(&[(21, rest(0.0))]),
            ints: ints.clone(),
            outputs: out,
        },
        Scenario {
            name: "settling on a 20 deg slope",
            reals: base(&[(10, 20f64.to_radians()), (21, rest(20.0))]),
            ints: ints.clone(),
            outputs: out,
        },
        Scenario {
            name: "steady slide down a 40 deg slope",
            reals: base(&[(10, 40f64.to_radians()), (21, rest(40.0)), (22, 1.0)]),
            ints: ints.clone(),
            outputs: out,
        },
        Scenario {
            name: "R_en = 0.9 ball dropped from 1 m",
            reals: base(&[(4, 0.9), (21, 1.0)]),
            ints: ints.clone(),
            outputs: out,
        },
        Scenario {
            name: "R_en = 0.5 ball dropped from 1 m, comes to rest",
            reals: base(&[(21, 1.0)]),
            ints: ints.clone(),
            outputs: out,
        },
        Scenario {
            name: "1 m above a 10 deg slope, v1 = 2 m/s",
            reals: base(&[(10, 10f64.to_radians()), (21, 1.0), (22, 2.0)]),
            ints,
            outputs: out,
        },
    ]
}

fn stats(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

/// A bad option: one line naming it, the value as typed and what is allowed; exit 2.
fn refuse(message: String) -> ! {
    eprintln!("c_abi: {message}");
    std::process::exit(2)
}

/// A whole number >= 1 (`--runs`, `--steps`), refused as typed otherwise.
fn count(name: &str, text: Option<String>, default: usize) -> usize {
    match text {
        None => default,
        Some(t) => match t.parse::<usize>() {
            Ok(n) if n >= 1 => n,
            _ => refuse(format!("{name} {t}: allowed whole numbers >= 1")),
        },
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        let i = args.iter().position(|a| a == name)?;
        match args.get(i + 1) {
            Some(v) => Some(v.clone()),
            None => refuse(format!("{name} needs a value")),
        }
    };
    let fmu_path = arg("--fmu").unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/target/fmu/PointMassImpact.fmu"
        )
        .into()
    });
    let runs = count("--runs", arg("--runs"), 21);
    let steps = count("--steps", arg("--steps"), 3000);
    // For profiling one case (e.g. under callgrind): a part of the scenario's name, and
    // the integrator ("exact" or "central").
    let only = arg("--only");
    let integrators = [("exact", 1), ("central_difference at t_c/50", 2)];
    let only_integrator = arg("--integrator");
    if let Some(o) = &only_integrator {
        if !integrators
            .iter()
            .any(|(label, _)| label.starts_with(o.as_str()))
        {
            refuse(format!("--integrator {o}: allowed exact, central"));
        }
    }
    // One communication step size only (e.g. for instruction counts per H).
    let all_sizes = [1e-3, 1e-4];
    let only_h: Option<f64> = arg("--h").map(|v| match v.parse::<f64>() {
        Ok(h) if all_sizes.contains(&h) => h,
        _ => refuse(format!("--h {v}: allowed 1e-3, 1e-4 (s)")),
    });
    let sizes: Vec<(usize, f64)> = all_sizes
        .into_iter()
        .enumerate()
        .filter(|&(_, h)| only_h.is_none_or(|o| o == h))
        .collect();
    let names: Vec<&str> = scenarios(1).iter().map(|s| s.name).collect();
    if let Some(o) = &only {
        if !names.iter().any(|n| n.contains(o.as_str())) {
            refuse(format!(
                "--only {o} matches no scenario; give part of one of: {}",
                names.join("; ")
            ));
        }
    }
    let ours = load(&fmu_path);
    let anchor = arg("--anchor").map(|p| load(&p));
    println!(
        "C-ABI driver: {steps} steps a run, median of {runs} runs (min..max); ns per doStep + get of 4 Real/Float64 values ({} ours, {} anchor)",
        if ours.fmi3.is_some() {
            "FMI 3.0"
        } else {
            "FMI 2.0"
        },
        match &anchor {
            Some(a) if a.fmi3.is_some() => "FMI 3.0",
            Some(_) => "FMI 2.0",
            None => "no",
        }
    );
    let mut base = [f64::NAN; 2];
    // BouncingBall's defaults (h = 1 m, e = 0.7); read h, v and two more of its reals.
    let anchor_scenario = anchor.as_ref().map(|_| Scenario {
        name: "Reference FMUs BouncingBall (anchor)",
        reals: vec![],
        ints: vec![],
        outputs: [1, 3, 1, 3],
    });
    // The anchor's row is measured once and printed as the first row of each table.
    let mut anchor_row = String::new();
    if let (Some(bb), Some(s)) = (&anchor, &anchor_scenario) {
        anchor_row = format!("| {} |", s.name);
        for &(j, h) in &sizes {
            let (med, lo, hi) = stats((0..runs).map(|_| run(bb, s, h, steps)).collect());
            base[j] = med;
            anchor_row += &format!(" {med:.1} ({lo:.1}..{hi:.1}) |");
        }
    }
    for (label, integrator) in integrators {
        if only_integrator
            .as_ref()
            .is_some_and(|o| !label.starts_with(o.as_str()))
        {
            continue;
        }
        println!();
        let columns: String = sizes
            .iter()
            .map(|&(_, h)| format!(" H = {h:e} s |"))
            .collect();
        let align: String = sizes.iter().map(|_| "---:|").collect();
        println!("| scenario ({label}) |{columns}\n|---|{align}");
        if !anchor_row.is_empty() {
            println!("{anchor_row}");
        }
        for s in scenarios(integrator) {
            if only.as_ref().is_some_and(|o| !s.name.contains(o.as_str())) {
                continue;
            }
            print!("| {} |", s.name);
            for &(j, h) in &sizes {
                // With an anchor, its runs alternate with ours, so that another tenant's
                // load falls on both alike: the ratio is of the medians of this window.
                let mut times = Vec::with_capacity(runs);
                let mut anchor_times = Vec::with_capacity(runs);
                for _ in 0..runs {
                    if let (Some(bb), Some(a)) = (&anchor, &anchor_scenario) {
                        anchor_times.push(run(bb, a, h, steps));
                    }
                    times.push(run(&ours, &s, h, steps));
                }
                let (med, lo, hi) = stats(times);
                if base[j].is_nan() {
                    print!(" {med:.1} ({lo:.1}..{hi:.1}) |");
                } else {
                    let (anchor_med, _, _) = stats(anchor_times);
                    print!(" {med:.1} ({lo:.1}..{hi:.1}), {:.2}x |", med / anchor_med);
                }
            }
            println!();
        }
    }
}
