//! FMI 3.0 call-sequence fuzzing on stable Rust: seeded random programs through the
//! harness of `tests/fuzz/harness3.rs` (the same target cargo-fuzz runs on nightly, see
//! README), and every input of the committed corpus `tests/fuzz/corpus/call_sequences3/`.

mod common;
#[path = "fuzz/harness3.rs"]
mod harness3;

use common::Rng;
use std::time::{Duration, Instant};

#[test]
fn the_committed_corpus_runs_clean() {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/corpus/call_sequences3");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("the corpus folder") {
        let path = entry.unwrap().path();
        harness3::run(&std::fs::read(&path).unwrap());
        n += 1;
    }
    assert!(n >= 10, "corpus has {n} inputs");
}

#[test]
fn seeded_random_call_sequences() {
    let mut rng = Rng(0x0fa1_7e53);
    let (mut programs, mut calls, mut statuses) = (0u64, 0u64, [0u64; 4]);
    let (mut steps, mut early) = (0u64, 0u64);
    let deadline = Instant::now() + Duration::from_secs(20);
    while programs < 20_000 && Instant::now() < deadline {
        let len = 16 + (rng.next_u64() % 1500) as usize;
        let bytes: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
        let run = harness3::run(&bytes);
        programs += 1;
        calls += run.calls;
        steps += run.steps;
        early += run.early_returns;
        for (a, b) in statuses.iter_mut().zip(run.statuses) {
            *a += b;
        }
    }
    println!(
        "{programs} programs, {calls} calls, {steps} steps taken ({early} returned early); statuses ok/warning/discard/error: {statuses:?}"
    );
    assert!(programs >= 2000, "only {programs} programs in the time");
    // The programs reach both sides of the oracle, steps, and steps that return early.
    assert!(statuses[0] > 1000 && statuses[3] > 1000, "{statuses:?}");
    assert!(
        steps > 10_000 && early > 100,
        "{steps} steps, {early} early returns"
    );
}
