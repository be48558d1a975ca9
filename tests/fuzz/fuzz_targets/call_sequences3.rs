//! libFuzzer over the exported fmi3* functions: the harness and its oracle are
//! `tests/fuzz/harness3.rs`, shared with the stable driver `tests/call_sequences3.rs`.
#![no_main]

#[path = "../harness3.rs"]
mod harness3;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    harness3::run(data);
});
