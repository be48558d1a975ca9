//! No call takes long: the inputs of the FMI 2.0 call-sequence target that once made one
//! fmi2DoStep search for 11-24 s (the grazing stick/slip regime at g = 1e300, stopped
//! only by the 10^6-event bound), and a libFuzzer timeout of 2026-12-23, replay with
//! every call returning within 1 s: the step's root-search budget
//! (`exact::MAX_SEARCH_WORK_PER_STEP`) refuses such a step first. A timing, so with a
//! wide margin: the slowest call takes 0.1-0.2 s natively (printed with `--nocapture`).
//! Meaningful in a release build (`cargo test --release`).

#[path = "fuzz/harness.rs"]
mod harness;

const SLOW_UNITS: [&str; 4] = [
    "slow-unit-2116bf24db55b0ecc2b0c1319dd180a080e501be",
    "slow-unit-b5d575ecc1bc943c4d495b0cae7525c686fc73c9",
    "slow-unit-e37d26ab688e07cba67fa8fa4a6de19cdd7b9979",
    // A libFuzzer timeout (10 s a unit, under AddressSanitizer) of 2026-12-23.
    "slow-unit-420335aac46cc495ea40f8f79f82ab2e6b56d100",
];

#[test]
fn every_call_of_the_former_slow_units_returns_within_a_second() {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/corpus/call_sequences");
    for name in SLOW_UNITS {
        let bytes = std::fs::read(dir.join(name)).expect("the slow unit in the corpus");
        let run = harness::run(&bytes);
        let slowest = run.slowest_call.as_secs_f64();
        eprintln!("{name}: {} calls, slowest {slowest:.4} s", run.calls);
        if cfg!(debug_assertions) {
            continue;
        }
        assert!(slowest < 1.0, "{name}: a call took {slowest} s");
    }
}

/// The model's side of the bound: an elastic ball bouncing for days in one step is
/// refused once the step's root search has spent its budget, with the state kept.
#[test]
fn a_step_beyond_the_search_budget_is_refused_with_the_state_kept() {
    use point_mass_impact::model::exact::MAX_SEARCH_WORK_PER_STEP;
    use point_mass_impact::model::{ContactModel, Parameters, StepError};
    let params = Parameters {
        normal_restitution: 1.0,
        gravity: 9.81,
        ..Parameters::default()
    };
    let mut m = ContactModel::new(params, [0.0, 0.0], [0.0, -1.0]).unwrap();
    m.advance(1.0, [0.0, 0.0], &mut |_| {}).unwrap();
    let before = *m.state();
    let mut events = 0usize;
    let r = m.advance(2e5, [0.0, 0.0], &mut |_| events += 1);
    match r {
        Err(StepError::SearchBudget {
            events: n, work, ..
        }) => {
            assert!(work > MAX_SEARCH_WORK_PER_STEP, "{work}");
            assert!(n < 1_000_000, "refused before the event bound: {n}");
            assert!(r.unwrap_err().to_string().contains("budget"));
        }
        other => panic!("{other:?}"),
    }
    assert!(
        events > 1000,
        "the events were handled until then: {events}"
    );
    assert_eq!(*m.state(), before, "the state of before the step");
    m.advance(1.0, [0.0, 0.0], &mut |_| {}).unwrap();
}

/// The `with_cap` searches of a step's touch-downs share the step's root-search budget:
/// a worst case (k_t/k_n = 1e7: the most samples, a long scan of eq. (19) and slow
/// simulated impacts; an elastic ball sliding and bouncing, each touch-down a search)
/// is refused within a second with the state kept. Each simulated impact had a budget of
/// its own before: this step took 25 s (0.23 s now, `cargo test --release`).
#[test]
fn a_with_cap_search_shares_the_step_budget() {
    use point_mass_impact::model::{ContactModel, StepError};
    let params = with_cap_worst_case();
    let mut m = ContactModel::new(params, [0.0, 1e-3], [30.0, -1.0]).unwrap();
    let before = *m.state();
    let started = std::time::Instant::now();
    let r = m.advance(1000.0, [1.0, 0.0], &mut |_| {});
    let took = started.elapsed().as_secs_f64();
    eprintln!("with_cap worst case: {took:.4} s, {r:?}");
    match r {
        Err(StepError::SearchBudget { events, .. }) => {
            // The touch-downs before the one whose search tripped the budget are counted.
            assert!(events > 0, "{r:?}");
            let text = r.unwrap_err().to_string();
            eprintln!("{text}");
            assert!(
                text.contains("root search") && text.contains(&format!("after {events} events")),
                "{text}"
            );
            assert_eq!(*m.state(), before, "the state of before the step")
        }
        other => panic!("{other:?}"),
    }
    if !cfg!(debug_assertions) {
        assert!(took < 1.0, "the call took {took} s");
    }
}

/// The same worst case under the central difference: its budget counts only its
/// touch-downs' `with_cap` searches (it has no root search of its own), and says so,
/// with the events of the step before the refusal.
#[test]
fn the_explicit_budget_names_the_with_cap_searches() {
    use point_mass_impact::model::{ContactModel, Integrator, Parameters, StepError};
    let params = Parameters {
        integrator: Integrator::CentralDifference,
        explicit_step: 1e-6,
        ..with_cap_worst_case()
    };
    let mut m = ContactModel::new(params, [0.0, 1e-3], [30.0, -1.0]).unwrap();
    let before = *m.state();
    let r = m.advance(5.0, [1.0, 0.0], &mut |_| {});
    match r {
        Err(StepError::SearchBudget { events, .. }) => {
            assert!(events > 0, "{r:?}");
            let text = r.unwrap_err().to_string();
            eprintln!("{text}");
            assert!(
                text.contains("with_cap searches of the step's touch-downs")
                    && !text.contains("root search")
                    && text.contains(&format!("after {events} events")),
                "{text}"
            );
            assert_eq!(*m.state(), before, "the state of before the step")
        }
        other => panic!("{other:?}"),
    }
}

/// The with_cap worst case both budget tests step: target_R_et solved per impact with the
/// cap, k_t/k_n = 1e7, an elastic ball sliding on a rough plane.
fn with_cap_worst_case() -> point_mass_impact::model::Parameters {
    use point_mass_impact::model::{Parameters, TangentialDamping, TargetModel, TargetUnreachable};
    Parameters {
        normal_restitution: 1.0,
        tangential_stiffness: 1e13,
        tangential_damping: TangentialDamping::TargetRet,
        target_model: TargetModel::WithCap,
        target_unreachable: TargetUnreachable::Nearest,
        target_tangential_ratio: 0.3,
        tangential_damping_ratio: 0.01,
        friction_angle: 0.2,
        gravity: 9.81,
        ..Parameters::default()
    }
}

/// A single search is bounded by the step's budget, not only the step: a contact pushed
/// out by F3 = 1e300 N for 8.2e4 s spent 13.7 million evaluations in one search (0.53 s)
/// before the budget was looked at, after the search; the search now gives up at the
/// budget (`signal::SEARCH_WORK_LIMIT`) and the step is refused at once. From a libFuzzer
/// timeout of the FMI 3.0 target (2026-12-23, eight such steps in one unit; that unit,
/// in the corpus, also replays through `call_sequences3`).
#[test]
fn one_search_stops_at_the_step_budget() {
    use point_mass_impact::model::exact::MAX_SEARCH_WORK_PER_STEP;
    use point_mass_impact::model::{ContactModel, Parameters, StepError};
    let params = Parameters {
        gravity: 8.117213265066314e-8,
        ..Parameters::default()
    };
    let mut m = ContactModel::new(params, [0.0, 0.0], [5.0, -8.660254037844386]).unwrap();
    let before = *m.state();
    let started = std::time::Instant::now();
    let r = m.advance(8.196078431372548e4, [0.0, 1e300], &mut |_| {});
    let took = started.elapsed().as_secs_f64();
    match r {
        Err(StepError::SearchBudget { work, .. }) => {
            // One evaluation past the limit, and the loop's own unit: no more.
            assert!(work > MAX_SEARCH_WORK_PER_STEP, "{work}");
            assert!(work <= MAX_SEARCH_WORK_PER_STEP + 16, "{work}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(*m.state(), before);
    if !cfg!(debug_assertions) {
        assert!(took < 1.0, "{took} s");
    }
}
