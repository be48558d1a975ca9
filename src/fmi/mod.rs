//! The FMI co-simulation layer, 2.0 and 3.0 over one instance runtime: `variables` (the
//! one table), `description` and `description3` (each version's XML, and the GUID /
//! instantiation token the table hashes to), `data` (all mutable state, one plain
//! struct), `instance` and `instance3` (safe Rust: state machines, get/set, stepping),
//! `serialize` (FMU state blobs, one format for both versions), `error` (the one error
//! enum), and `ffi` / `ffi3` (the `extern "C"` shims of each version; the `fmi3` feature
//! chooses which of them the library exports).

pub mod checks;
pub mod data;
pub mod description;
pub mod description3;
pub mod error;
pub mod ffi;
pub mod ffi3;
pub mod instance;
pub mod instance3;
pub mod package;
pub mod serialize;
pub mod terrain_file;
pub mod variables;
