//! No call takes long: the inputs of the FMI 2.0 call-sequence target that once made one
//! fmi2DoStep search for 11-14 s (the grazing stick/slip regime at g = 1e300, stopped
//! only by the 10^6-event bound) replay with every call returning within 1 s: the step's
//! root-search budget (`exact::MAX_SEARCH_WORK_PER_STEP`) refuses such a step first.
//! A timing, so with a wide margin: the slowest call takes milliseconds natively
//! (see the commit). Meaningful in a release build (`cargo test --release`).

#[path = "fuzz/harness.rs"]
mod harness;

const SLOW_UNITS: [&str; 3] = [
    "slow-unit-2116bf24db55b0ecc2b0c1319dd180a080e501be",
    "slow-unit-b5d575ecc1bc943c4d495b0cae7525c686fc73c9",
    "slow-unit-e37d26ab688e07cba67fa8fa4a6de19cdd7b9979",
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
