//! The bad-input table of RELIABILITY.md, made from the real calls: every kind of bad
//! input tried, per function, with the status returned and the message logged. The test
//! fails when the committed table differs from what the calls give now;
//! `PMI_UPDATE_RELIABILITY=1 cargo test --release --test reliability -- --test-threads=1` rewrites it
//! (one thread: the two tables' tests each rewrite the file).

use point_mass_impact::fmi::description::COMMITTED_GUID;
use point_mass_impact::fmi::ffi::testing::callbacks;
use point_mass_impact::fmi::ffi::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

static LOG: Mutex<Vec<(c_int, String)>> = Mutex::new(Vec::new());

extern "C" fn record(
    _: *mut c_void,
    _: *const c_char,
    status: c_int,
    _: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    let format = unsafe { CStr::from_ptr(format) }
        .to_string_lossy()
        .into_owned();
    assert_eq!(format, "%s", "every message goes through a %s format");
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    LOG.lock().unwrap().push((status, text));
}

type C = *mut c_void;

struct Fmu {
    c: C,
    _cb: Box<CallbackFunctions>,
}

impl Fmu {
    fn new() -> Fmu {
        let cb = Box::new(callbacks(record, null_mut()));
        let g = CString::new(COMMITTED_GUID).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                c"bad-input".as_ptr(),
                1,
                g.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Fmu { c, _cb: cb }
    }
    fn initialized() -> Fmu {
        let f = Fmu::new();
        unsafe {
            assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 1.0), 0);
            assert_eq!(fmi2EnterInitializationMode(f.c), 0);
            assert_eq!(fmi2ExitInitializationMode(f.c), 0);
        }
        f
    }
    fn in_init() -> Fmu {
        let f = Fmu::new();
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, 0);
        f
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

fn set_real(c: C, vr: u32, v: f64) -> c_int {
    unsafe { fmi2SetReal(c, &vr, 1, &v) }
}
fn set_int(c: C, vr: u32, v: c_int) -> c_int {
    unsafe { fmi2SetInteger(c, &vr, 1, &v) }
}

fn state_blob(f: &Fmu) -> Vec<u8> {
    let mut s = null_mut();
    let mut size = 0;
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), 0);
        assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut size), 0);
        let mut blob = vec![0u8; size];
        assert_eq!(fmi2SerializeFMUstate(f.c, s, blob.as_mut_ptr(), size), 0);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), 0);
        blob
    }
}

fn deserialize(f: &Fmu, blob: &[u8]) -> c_int {
    let mut s = null_mut();
    let status = unsafe { fmi2DeSerializeFMUstate(f.c, blob.as_ptr(), blob.len(), &mut s) };
    if !s.is_null() {
        unsafe { fmi2FreeFMUstate(f.c, &mut s) };
    }
    status
}

type Case = (&'static str, &'static str, fn() -> c_int);

fn instantiate(
    name: *const c_char,
    kind: c_int,
    guid: *const c_char,
    cb: *const CallbackFunctions,
) -> c_int {
    let c = unsafe { fmi2Instantiate(name, kind, guid, c"file:///tmp".as_ptr(), cb, 0, 0) };
    if c.is_null() {
        -1
    } else {
        unsafe { fmi2FreeInstance(c) };
        0
    }
}

fn cases() -> Vec<Case> {
    vec![
        ("fmi2Instantiate", "callbacks NULL", || {
            instantiate(c"i".as_ptr(), 1, guid().as_ptr(), null())
        }),
        ("fmi2Instantiate", "logger NULL", || {
            let mut cb = callbacks(record, null_mut());
            cb.logger = None;
            instantiate(c"i".as_ptr(), 1, guid().as_ptr(), &cb)
        }),
        ("fmi2Instantiate", "instanceName NULL", || {
            instantiate(null(), 1, guid().as_ptr(), &callbacks(record, null_mut()))
        }),
        ("fmi2Instantiate", "instanceName empty", || {
            instantiate(
                c"".as_ptr(),
                1,
                guid().as_ptr(),
                &callbacks(record, null_mut()),
            )
        }),
        ("fmi2Instantiate", "fmuType Model Exchange (0)", || {
            instantiate(
                c"i".as_ptr(),
                0,
                guid().as_ptr(),
                &callbacks(record, null_mut()),
            )
        }),
        ("fmi2Instantiate", "fmuType 7", || {
            instantiate(
                c"i".as_ptr(),
                7,
                guid().as_ptr(),
                &callbacks(record, null_mut()),
            )
        }),
        ("fmi2Instantiate", "wrong GUID", || {
            instantiate(
                c"i".as_ptr(),
                1,
                c"{00000000-0000-0000-0000-000000000000}".as_ptr(),
                &callbacks(record, null_mut()),
            )
        }),
        ("fmi2Instantiate", "GUID NULL", || {
            instantiate(c"i".as_ptr(), 1, null(), &callbacks(record, null_mut()))
        }),
        (
            "fmi2Instantiate",
            "'%' in the name (accepted; messages go as %s arguments)",
            || {
                let cb = callbacks(record, null_mut());
                let c = unsafe {
                    fmi2Instantiate(
                        c"100% %s%n".as_ptr(),
                        1,
                        guid().as_ptr(),
                        c"".as_ptr(),
                        &cb,
                        0,
                        1,
                    )
                };
                let s = unsafe { fmi2Terminate(c) };
                unsafe { fmi2FreeInstance(c) };
                s
            },
        ),
        (
            "any function",
            "component NULL (nothing to log to)",
            || unsafe { fmi2DoStep(null_mut(), 0.0, 1.0, 1) },
        ),
        ("fmi2SetupExperiment", "in initialization mode", || unsafe {
            fmi2SetupExperiment(Fmu::in_init().c, 0, 0.0, 0.0, 0, 0.0)
        }),
        ("fmi2SetupExperiment", "startTime NaN", || unsafe {
            fmi2SetupExperiment(Fmu::new().c, 0, 0.0, f64::NAN, 0, 0.0)
        }),
        (
            "fmi2SetupExperiment",
            "stopTime before startTime",
            || unsafe { fmi2SetupExperiment(Fmu::new().c, 0, 0.0, 1.0, 1, 0.5) },
        ),
        ("fmi2EnterInitializationMode", "twice", || unsafe {
            fmi2EnterInitializationMode(Fmu::in_init().c)
        }),
        ("fmi2ExitInitializationMode", "in instantiated", || unsafe {
            fmi2ExitInitializationMode(Fmu::new().c)
        }),
        (
            "fmi2ExitInitializationMode",
            "rule target_R_et with an unreachable target",
            || {
                let f = Fmu::in_init();
                set_int(f.c, 6, 3);
                set_real(f.c, 7, 0.9);
                unsafe { fmi2ExitInitializationMode(f.c) }
            },
        ),
        (
            "fmi2ExitInitializationMode",
            "R_en = 0.05 with separation = force",
            || {
                let f = Fmu::in_init();
                set_int(f.c, 11, 2);
                set_real(f.c, 4, 0.05);
                unsafe { fmi2ExitInitializationMode(f.c) }
            },
        ),
        (
            "fmi2ExitInitializationMode",
            "start energy overflows (v1 = 1e298)",
            || {
                let f = Fmu::in_init();
                set_real(f.c, 22, 1e298);
                unsafe { fmi2ExitInitializationMode(f.c) }
            },
        ),
        (
            "fmi2ExitInitializationMode",
            "k_n = 5.6e-309 (each in range, k_t/k_n overflows)",
            || {
                let f = Fmu::in_init();
                set_real(f.c, 2, 5.562684646268003e-309);
                unsafe { fmi2ExitInitializationMode(f.c) }
            },
        ),
        ("fmi2Terminate", "in instantiated", || unsafe {
            fmi2Terminate(Fmu::new().c)
        }),
        ("fmi2SetReal", "vr array NULL, n = 1", || unsafe {
            fmi2SetReal(Fmu::new().c, null(), 1, &1.0)
        }),
        ("fmi2SetReal", "unknown value reference 999", || {
            set_real(Fmu::new().c, 999, 1.0)
        }),
        ("fmi2SetReal", "m = NaN", || {
            set_real(Fmu::new().c, 1, f64::NAN)
        }),
        ("fmi2SetReal", "k_n = inf", || {
            set_real(Fmu::new().c, 2, f64::INFINITY)
        }),
        ("fmi2SetReal", "m = -1", || set_real(Fmu::new().c, 1, -1.0)),
        ("fmi2SetReal", "R_en = 2", || set_real(Fmu::new().c, 4, 2.0)),
        ("fmi2SetReal", "zeta_t = 1", || {
            set_real(Fmu::new().c, 5, 1.0)
        }),
        ("fmi2SetReal", "phi = 2 rad", || {
            set_real(Fmu::new().c, 8, 2.0)
        }),
        ("fmi2SetReal", "theta = pi/2", || {
            set_real(Fmu::new().c, 10, std::f64::consts::FRAC_PI_2)
        }),
        ("fmi2SetReal", "calculated parameter t_c", || {
            set_real(Fmu::new().c, 64, 1.0)
        }),
        ("fmi2SetReal", "output R_et_last", || {
            set_real(Fmu::new().c, 50, 1.0)
        }),
        ("fmi2SetReal", "parameter m after initialization", || {
            set_real(Fmu::initialized().c, 1, 2.0)
        }),
        ("fmi2SetReal", "in terminated", || {
            let f = Fmu::initialized();
            unsafe { fmi2Terminate(f.c) };
            set_real(f.c, 30, 1.0)
        }),
        ("fmi2SetInteger", "tangential_damping = 0", || {
            set_int(Fmu::new().c, 6, 0)
        }),
        ("fmi2SetInteger", "separation = 3", || {
            set_int(Fmu::new().c, 11, 3)
        }),
        ("fmi2SetInteger", "normal_damping = -1", || {
            set_int(Fmu::new().c, 69, -1)
        }),
        ("fmi2SetInteger", "read-only n_impacts", || {
            set_int(Fmu::new().c, 48, 1)
        }),
        ("fmi2SetInteger", "target_unreachable = 3", || {
            set_int(Fmu::new().c, 15, 3)
        }),
        ("fmi2SetInteger", "target_model = 0", || {
            set_int(Fmu::new().c, 16, 0)
        }),
        ("fmi2SetInteger", "read-only target_status", || {
            set_int(Fmu::new().c, 57, 2)
        }),
        ("fmi2SetBoolean", "read-only contact", || unsafe {
            fmi2SetBoolean(Fmu::new().c, &40, 1, &1)
        }),
        ("fmi2SetString", "read-only phase", || unsafe {
            fmi2SetString(Fmu::new().c, &56, 1, &c"stick".as_ptr())
        }),
        ("fmi2GetReal", "in instantiated", || unsafe {
            fmi2GetReal(Fmu::new().c, &1, 1, &mut 0.0)
        }),
        ("fmi2GetReal", "value array NULL, n = 1", || unsafe {
            fmi2GetReal(Fmu::initialized().c, &1, 1, null_mut())
        }),
        ("fmi2GetReal", "unknown value reference 999", || unsafe {
            fmi2GetReal(Fmu::initialized().c, &999, 1, &mut 0.0)
        }),
        ("fmi2GetInteger", "a Real's reference (1)", || unsafe {
            fmi2GetInteger(Fmu::initialized().c, &1, 1, &mut 0)
        }),
        ("fmi2GetString", "unknown value reference 1", || unsafe {
            fmi2GetString(Fmu::initialized().c, &1, 1, &mut null())
        }),
        ("fmi2DoStep", "before initialization", || unsafe {
            fmi2DoStep(Fmu::new().c, 0.0, 1e-3, 1)
        }),
        (
            "fmi2DoStep",
            "currentCommunicationPoint 0.5 at time 0",
            || unsafe { fmi2DoStep(Fmu::initialized().c, 0.5, 1e-3, 1) },
        ),
        ("fmi2DoStep", "communicationStepSize 0", || unsafe {
            fmi2DoStep(Fmu::initialized().c, 0.0, 0.0, 1)
        }),
        ("fmi2DoStep", "communicationStepSize -1", || unsafe {
            fmi2DoStep(Fmu::initialized().c, 0.0, -1.0, 1)
        }),
        ("fmi2DoStep", "communicationStepSize NaN", || unsafe {
            fmi2DoStep(Fmu::initialized().c, 0.0, f64::NAN, 1)
        }),
        ("fmi2DoStep", "beyond stopTime (1 s)", || unsafe {
            fmi2DoStep(Fmu::initialized().c, 0.0, 2.0, 1)
        }),
        (
            "fmi2DoStep",
            "rule rigid_body_per_impact, target_model = with_cap, an unreachable target (R_en = 0.5, no sliding)",
            || {
                let f = Fmu::in_init();
                set_int(f.c, 6, 4);
                set_int(f.c, 16, 2);
                set_real(f.c, 4, 0.5);
                set_real(f.c, 21, 1e-3);
                unsafe {
                    assert_eq!(fmi2ExitInitializationMode(f.c), 0);
                    fmi2DoStep(f.c, 0.0, 0.05, 1)
                }
            },
        ),
        (
            "fmi2DoStep",
            "a step whose state overflows (F1_ext = 1e300)",
            || {
                let f = Fmu::initialized();
                set_real(f.c, 30, 1e300);
                unsafe { fmi2DoStep(f.c, 0.0, 1.0, 1) }
            },
        ),
        ("fmi2CancelStep", "no step in progress", || unsafe {
            fmi2CancelStep(Fmu::initialized().c)
        }),
        ("fmi2GetFMUstate", "state pointer NULL", || unsafe {
            fmi2GetFMUstate(Fmu::initialized().c, null_mut())
        }),
        ("fmi2SetFMUstate", "state NULL", || unsafe {
            fmi2SetFMUstate(Fmu::initialized().c, null_mut())
        }),
        ("fmi2SetFMUstate", "a pointer that is no FMU state", || {
            let mut foreign = [0u64; 256];
            unsafe { fmi2SetFMUstate(Fmu::initialized().c, foreign.as_mut_ptr() as *mut c_void) }
        }),
        ("fmi2FreeFMUstate", "state pointer NULL", || unsafe {
            fmi2FreeFMUstate(Fmu::initialized().c, null_mut())
        }),
        ("fmi2SerializedFMUstateSize", "state NULL", || unsafe {
            fmi2SerializedFMUstateSize(Fmu::initialized().c, null_mut(), &mut 0)
        }),
        ("fmi2SerializeFMUstate", "buffer one byte short", || {
            let f = Fmu::initialized();
            let mut s = null_mut();
            unsafe { fmi2GetFMUstate(f.c, &mut s) };
            let mut size = 0;
            unsafe { fmi2SerializedFMUstateSize(f.c, s, &mut size) };
            let mut buf = vec![0u8; size - 1];
            let status = unsafe { fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr(), size - 1) };
            unsafe { fmi2FreeFMUstate(f.c, &mut s) };
            status
        }),
        ("fmi2DeSerializeFMUstate", "truncated blob", || {
            let f = Fmu::initialized();
            let b = state_blob(&f);
            deserialize(&f, &b[..b.len() - 1])
        }),
        ("fmi2DeSerializeFMUstate", "one bit flipped", || {
            let f = Fmu::initialized();
            let mut b = state_blob(&f);
            b[100] ^= 4;
            deserialize(&f, &b)
        }),
        (
            "fmi2DeSerializeFMUstate",
            "a foreign blob of the right length",
            || {
                let f = Fmu::initialized();
                let b: Vec<u8> = (0..state_blob(&f).len()).map(|i| (i * 7) as u8).collect();
                deserialize(&f, &b)
            },
        ),
        ("fmi2DeSerializeFMUstate", "empty", || {
            deserialize(&Fmu::initialized(), &[])
        }),
        ("fmi2GetDirectionalDerivative", "not supported", || unsafe {
            fmi2GetDirectionalDerivative(Fmu::initialized().c, &1, 1, &1, 1, &1.0, &mut 0.0)
        }),
        ("fmi2SetRealInputDerivatives", "not supported", || unsafe {
            fmi2SetRealInputDerivatives(Fmu::initialized().c, &30, 1, &1, &1.0)
        }),
        ("fmi2GetRealOutputDerivatives", "not supported", || unsafe {
            fmi2GetRealOutputDerivatives(Fmu::initialized().c, &20, 1, &1, &mut 0.0)
        }),
        (
            "fmi2GetStatus",
            "kind fmi2PendingStatus (asynchronous steps are not offered)",
            || unsafe { fmi2GetStatus(Fmu::initialized().c, 3, &mut 0) },
        ),
        ("fmi2GetRealStatus", "kind 99", || unsafe {
            fmi2GetRealStatus(Fmu::initialized().c, 99, &mut 0.0)
        }),
        ("fmi2GetStringStatus", "kind fmi2DoStepStatus", || unsafe {
            fmi2GetStringStatus(Fmu::initialized().c, 0, &mut null())
        }),
        ("fmi2SetDebugLogging", "unknown category", || unsafe {
            fmi2SetDebugLogging(Fmu::new().c, 1, 1, &c"logEverything".as_ptr())
        }),
        ("fmi2SetDebugLogging", "categories NULL, n = 1", || unsafe {
            fmi2SetDebugLogging(Fmu::new().c, 1, 1, null())
        }),
    ]
}

fn guid() -> CString {
    CString::new(COMMITTED_GUID).unwrap()
}

const STATUS: [&str; 6] = [
    "fmi2OK",
    "fmi2Warning",
    "fmi2Discard",
    "fmi2Error",
    "fmi2Fatal",
    "fmi2Pending",
];

/// The Markdown table of `cases`: each call made, its status named from `status_names`,
/// the messages `log` recorded for it (warnings and worse); `check` vets each status.
fn render(
    cases: Vec<Case>,
    log: &Mutex<Vec<(c_int, String)>>,
    status_names: &[&str],
    check: impl Fn(&str, &str, &str),
) -> String {
    let mut out =
        String::from("| function | bad input | status | message logged |\n|---|---|---|---|\n");
    let mut notes: Vec<String> = Vec::new();
    for (function, input, call) in cases {
        log.lock().unwrap().clear();
        let status = call();
        let logged: Vec<String> = log
            .lock()
            .unwrap()
            .iter()
            .filter(|(s, _)| *s >= 1)
            .map(|(_, m)| m.replace('|', "\\|"))
            .collect();
        let status = match status {
            -1 => "NULL (no instance)".to_string(),
            s => status_names
                .get(s as usize)
                .map_or(format!("{s}"), |n| n.to_string()),
        };
        check(function, input, &status);
        let message = if logged.is_empty() {
            "(none)".to_string()
        } else {
            logged.join(" / ")
        };
        let message = if message.chars().count() > CELL_LIMIT {
            // A cell this long would not render as a table: the text goes in a numbered
            // note under the table, the cell keeps its start.
            let start: String = message.chars().take(CELL_START).collect();
            notes.push(message.replace("\\|", "|"));
            format!("{start}... (note {})", notes.len())
        } else {
            message
        };
        out.push_str(&format!(
            "| `{function}` | {input} | {status} | {message} |\n"
        ));
    }
    if !notes.is_empty() {
        out.push_str("\nNotes, the messages too long for a cell:\n\n");
        for (k, note) in notes.iter().enumerate() {
            out.push_str(&format!("{}. {note}\n", k + 1));
        }
    }
    out
}

/// The longest message cell the tables hold (characters); a longer one becomes a note
/// under the table, its cell the first `CELL_START` characters.
const CELL_LIMIT: usize = 600;
const CELL_START: usize = 160;

fn table() -> String {
    render(cases(), &LOG, &STATUS, |function, input, status| {
        assert!(status != "fmi2Fatal", "{function}, {input}: fatal")
    })
}

/// Puts `fresh` between `begin` and `end` in RELIABILITY.md (`missing` gives the text
/// around it when the markers are absent): written under PMI_UPDATE_RELIABILITY, else
/// the file must already say exactly that.
fn refresh_section(
    begin: &str,
    end: &str,
    fresh: &str,
    missing: impl FnOnce(&str) -> (String, String),
) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("RELIABILITY.md");
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    let (head, tail) = match (text.find(begin), text.find(end)) {
        (Some(b), Some(e)) => (text[..b].to_string(), text[e..].to_string()),
        _ => missing(&text),
    };
    let rebuilt = format!("{head}{begin}{fresh}{tail}");
    if std::env::var_os("PMI_UPDATE_RELIABILITY").is_some() {
        std::fs::write(&path, &rebuilt).unwrap();
    } else {
        assert!(
            rebuilt == text,
            "RELIABILITY.md's table after {begin:?} is stale: run `PMI_UPDATE_RELIABILITY=1 cargo test --release --test reliability -- --test-threads=1`"
        );
    }
}

static LONG_LOG: Mutex<Vec<(c_int, String)>> = Mutex::new(Vec::new());

#[test]
fn a_message_too_long_for_a_cell_becomes_a_note_under_the_table() {
    fn long_message() -> c_int {
        let text = format!("fmi2DoStep: {}| end", "x".repeat(CELL_LIMIT));
        LONG_LOG.lock().unwrap().push((3, text));
        3
    }
    fn short_message() -> c_int {
        LONG_LOG
            .lock()
            .unwrap()
            .push((3, "fmi2DoStep: short".to_string()));
        3
    }
    let cases: Vec<Case> = vec![
        ("fmi2DoStep", "long", long_message),
        ("fmi2DoStep", "short", short_message),
    ];
    let out = render(cases, &LONG_LOG, &STATUS, |_, _, _| {});
    let rows: Vec<&str> = out.lines().filter(|l| l.starts_with('|')).collect();
    assert_eq!(rows.len(), 4, "{out}");
    assert!(rows.iter().all(|r| r.chars().count() < CELL_LIMIT), "{out}");
    assert!(rows[2].ends_with("... (note 1) |"), "{out}");
    assert!(rows[3].ends_with("| fmi2DoStep: short |"), "{out}");
    let note = out
        .lines()
        .find(|l| l.starts_with("1. "))
        .expect("the note");
    assert!(
        note.starts_with("1. fmi2DoStep: xxx") && note.ends_with("x| end"),
        "{note}"
    );
}

const BEGIN: &str =
    "<!-- bad-input table: generated by tests/reliability.rs; do not edit by hand -->\n";
const END: &str = "<!-- end of the bad-input table -->";

#[test]
fn the_bad_input_table_of_reliability_md_is_current() {
    let fresh = table();
    refresh_section(BEGIN, END, &fresh, |text| {
        (text.to_string(), format!("\n{END}\n"))
    });
    // Every row is an error or a discard, or the one accepted case.
    for line in fresh.lines().skip(2).filter(|l| l.starts_with('|')) {
        assert!(
            line.contains("fmi2Error")
                || line.contains("fmi2Discard")
                || line.contains("NULL (no instance)")
                || line.contains("accepted"),
            "{line}"
        );
    }
}

// FMI 3.0: the same kinds of bad input through the fmi3* functions, in a second table.
mod fmi3_table {
    use point_mass_impact::fmi::description::COMMITTED_INSTANTIATION_TOKEN;
    use point_mass_impact::fmi::ffi3::*;
    use std::ffi::{CStr, CString, c_char, c_int, c_void};
    use std::ptr::{null, null_mut};
    use std::sync::Mutex;

    static LOG3: Mutex<Vec<(c_int, String)>> = Mutex::new(Vec::new());

    extern "C" fn record3(_: *mut c_void, status: c_int, _: *const c_char, message: *const c_char) {
        let text = unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned();
        LOG3.lock().unwrap().push((status, text));
    }

    fn token() -> CString {
        CString::new(COMMITTED_INSTANTIATION_TOKEN).unwrap()
    }

    fn instantiate(name: *const c_char, token: *const c_char, n_required: usize) -> *mut c_void {
        let required = [20u32];
        unsafe {
            fmi3InstantiateCoSimulation(
                name,
                token,
                null(),
                0,
                0,
                1,
                1,
                required.as_ptr(),
                n_required,
                null_mut(),
                Some(record3),
                None,
            )
        }
    }

    struct Fmu3(*mut c_void);

    impl Fmu3 {
        fn new() -> Fmu3 {
            let t = token();
            let c = instantiate(c"bad-input-3".as_ptr(), t.as_ptr(), 0);
            assert!(!c.is_null());
            Fmu3(c)
        }
        /// Initialized, in step mode.
        fn stepping() -> Fmu3 {
            let f = Fmu3::new();
            unsafe {
                assert_eq!(fmi3EnterInitializationMode(f.0, 0, 0.0, 0.0, 1, 1.0), 0);
                assert_eq!(fmi3ExitInitializationMode(f.0), 0);
                assert_eq!(fmi3EnterStepMode(f.0), 0);
            }
            f
        }
        fn step(&self, t: f64, h: f64) -> c_int {
            let (mut a, mut b, mut e, mut l) = (0u8, 0u8, 0u8, 0.0);
            unsafe { fmi3DoStep(self.0, t, h, 0, &mut a, &mut b, &mut e, &mut l) }
        }
    }

    impl Drop for Fmu3 {
        fn drop(&mut self) {
            unsafe { fmi3FreeInstance(self.0) }
        }
    }

    fn set(c: *mut c_void, vr: u32, v: f64) -> c_int {
        unsafe { fmi3SetFloat64(c, &vr, 1, &v, 1) }
    }

    fn made(c: *mut c_void) -> c_int {
        if c.is_null() {
            -1
        } else {
            unsafe { fmi3FreeInstance(c) };
            0
        }
    }

    use super::Case;

    fn cases() -> Vec<Case> {
        vec![
            ("fmi3InstantiateCoSimulation", "instanceName NULL", || {
                made(instantiate(null(), token().as_ptr(), 0))
            }),
            (
                "fmi3InstantiateCoSimulation",
                "wrong instantiationToken",
                || made(instantiate(c"i".as_ptr(), c"{0}".as_ptr(), 0)),
            ),
            (
                "fmi3InstantiateCoSimulation",
                "instantiationToken NULL",
                || made(instantiate(c"i".as_ptr(), null(), 0)),
            ),
            (
                "fmi3InstantiateCoSimulation",
                "required intermediate variables",
                || made(instantiate(c"i".as_ptr(), token().as_ptr(), 1)),
            ),
            (
                "fmi3InstantiateModelExchange",
                "not this FMU's interface",
                || unsafe {
                    made(fmi3InstantiateModelExchange(
                        c"i".as_ptr(),
                        token().as_ptr(),
                        null(),
                        0,
                        0,
                        null_mut(),
                        Some(record3),
                    ))
                },
            ),
            ("fmi3DoStep", "before initialization", || {
                Fmu3::new().step(0.0, 1e-3)
            }),
            ("fmi3DoStep", "output pointers NULL", || unsafe {
                fmi3DoStep(
                    Fmu3::stepping().0,
                    0.0,
                    1e-3,
                    0,
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut(),
                )
            }),
            ("fmi3DoStep", "step size NaN", || {
                Fmu3::stepping().step(0.0, f64::NAN)
            }),
            ("fmi3DoStep", "step size 0", || {
                Fmu3::stepping().step(0.0, 0.0)
            }),
            (
                "fmi3DoStep",
                "currentCommunicationPoint not the instance's time",
                || Fmu3::stepping().step(0.5, 1e-3),
            ),
            ("fmi3DoStep", "beyond stopTime", || {
                Fmu3::stepping().step(0.0, 2.0)
            }),
            (
                "fmi3DoStep",
                "state overflows (a 1e308 N force in flight)",
                || {
                    let f = Fmu3::new();
                    set(f.0, 21, 1.0);
                    set(f.0, 23, 0.0);
                    set(f.0, 31, 1e308);
                    unsafe {
                        fmi3EnterInitializationMode(f.0, 0, 0.0, 0.0, 0, 0.0);
                        fmi3ExitInitializationMode(f.0);
                        fmi3EnterStepMode(f.0);
                    }
                    f.step(0.0, 1e300)
                },
            ),
            ("fmi3EnterEventMode", "in initialization mode", || unsafe {
                let f = Fmu3::new();
                fmi3EnterInitializationMode(f.0, 0, 0.0, 0.0, 0, 0.0);
                fmi3EnterEventMode(f.0)
            }),
            (
                "fmi3EnterInitializationMode",
                "startTime infinite",
                || unsafe {
                    fmi3EnterInitializationMode(Fmu3::new().0, 0, 0.0, f64::INFINITY, 0, 0.0)
                },
            ),
            (
                "fmi3EnterInitializationMode",
                "stopTime before startTime",
                || unsafe { fmi3EnterInitializationMode(Fmu3::new().0, 0, 0.0, 1.0, 1, 0.5) },
            ),
            ("fmi3SetFloat64", "R_en = 1.5", || {
                set(Fmu3::new().0, 4, 1.5)
            }),
            ("fmi3SetFloat64", "k_n = NaN", || {
                set(Fmu3::new().0, 2, f64::NAN)
            }),
            ("fmi3SetFloat64", "unknown value reference 999", || {
                set(Fmu3::new().0, 999, 1.0)
            }),
            ("fmi3SetFloat64", "an output (F_n)", || {
                set(Fmu3::new().0, 42, 1.0)
            }),
            ("fmi3SetFloat64", "a parameter in step mode", || {
                set(Fmu3::stepping().0, 1, 2.0)
            }),
            (
                "fmi3SetFloat64",
                "nValues differs from nValueReferences",
                || unsafe {
                    fmi3SetFloat64(Fmu3::new().0, [1u32, 2].as_ptr(), 2, [1.0, 2.0].as_ptr(), 1)
                },
            ),
            ("fmi3SetFloat64", "values NULL, n = 1", || unsafe {
                fmi3SetFloat64(Fmu3::new().0, &1, 1, null(), 1)
            }),
            ("fmi3SetInt64", "integrator = 3", || unsafe {
                fmi3SetInt64(Fmu3::new().0, &12, 1, &3, 1)
            }),
            (
                "fmi3SetInt32",
                "an enumeration (Int64 in FMI 3.0)",
                || unsafe { fmi3SetInt32(Fmu3::new().0, &12, 1, &1, 1) },
            ),
            (
                "fmi3GetFloat32",
                "any value reference (the model has no Float32)",
                || unsafe {
                    let mut v = 0.0f32;
                    fmi3GetFloat32(Fmu3::stepping().0, &1, 1, &mut v, 1)
                },
            ),
            (
                "fmi3GetFloat64",
                "calculated zeta_n in instantiated",
                || unsafe {
                    let mut v = 0.0;
                    fmi3GetFloat64(Fmu3::new().0, &60, 1, &mut v, 1)
                },
            ),
            ("fmi3DeserializeFMUState", "a truncated blob", || unsafe {
                let f = Fmu3::stepping();
                let mut s = null_mut();
                let b = [0u8; 16];
                fmi3DeserializeFMUState(f.0, b.as_ptr(), b.len(), &mut s)
            }),
            ("fmi3SetFMUState", "NULL state", || unsafe {
                fmi3SetFMUState(Fmu3::stepping().0, null_mut())
            }),
            (
                "fmi3EnterConfigurationMode",
                "no structural parameters",
                || unsafe { fmi3EnterConfigurationMode(Fmu3::new().0) },
            ),
            (
                "fmi3EnterContinuousTimeMode",
                "Model Exchange only",
                || unsafe { fmi3EnterContinuousTimeMode(Fmu3::stepping().0) },
            ),
            (
                "fmi3GetClock",
                "any value reference (no clocks)",
                || unsafe {
                    let mut v = 0u8;
                    fmi3GetClock(Fmu3::stepping().0, &1, 1, &mut v)
                },
            ),
            ("fmi3GetDirectionalDerivative", "not provided", || unsafe {
                fmi3GetDirectionalDerivative(
                    Fmu3::stepping().0,
                    &20,
                    1,
                    &1,
                    1,
                    &1.0,
                    1,
                    &mut 0.0,
                    1,
                )
            }),
            ("fmi3SetDebugLogging", "unknown category", || unsafe {
                fmi3SetDebugLogging(Fmu3::new().0, 1, 1, &c"logEverything".as_ptr())
            }),
            (
                "any function",
                "instance NULL (nothing to log to)",
                || unsafe { fmi3Reset(null_mut()) },
            ),
        ]
    }

    const STATUS: [&str; 5] = [
        "fmi3OK",
        "fmi3Warning",
        "fmi3Discard",
        "fmi3Error",
        "fmi3Fatal",
    ];

    pub fn table() -> String {
        super::render(cases(), &LOG3, &STATUS, |function, input, status| {
            assert!(
                status != "fmi3Fatal" && status != "fmi3OK",
                "{function}, {input}: {status}"
            )
        })
    }
}

const BEGIN3: &str =
    "<!-- FMI 3.0 bad-input table: generated by tests/reliability.rs; do not edit by hand -->\n";
const END3: &str = "<!-- end of the FMI 3.0 bad-input table -->";

#[test]
fn the_fmi3_bad_input_table_of_reliability_md_is_current() {
    let fresh = fmi3_table::table();
    refresh_section(BEGIN3, END3, &fresh, |text| {
        (
            format!(
                "{}\n## Bad input through FMI 3.0\n\nThe same kinds of bad input through the fmi3* functions of `PointMassImpact-fmi3.fmu`, from the real calls (`tests/reliability.rs`; CI fails when this table is stale):\n\n",
                text.trim_end()
            ),
            format!("{END3}\n"),
        )
    });
}
