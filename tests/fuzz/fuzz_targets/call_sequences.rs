//! libFuzzer over the exported fmi2* functions: the harness and its oracle are
//! `tests/fuzz/harness.rs`, shared with the stable driver `tests/call_sequences.rs`.
#![no_main]

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    harness::run(data);
});
