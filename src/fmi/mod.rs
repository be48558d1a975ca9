//! The FMI 2.0 co-simulation layer: `variables` (the one table), `description` (the XML
//! and GUID it drives), `data` (all mutable state, one plain struct), `instance` (safe
//! Rust: state machine, get/set, stepping), `serialize` (FMU state blobs), `error` (the
//! one error enum) and `ffi` (the `extern "C"` shims).

pub mod data;
pub mod description;
pub mod error;
pub mod ffi;
pub mod instance;
pub mod package;
pub mod serialize;
pub mod variables;
