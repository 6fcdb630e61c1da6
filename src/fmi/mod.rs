//! The FMI 2.0 layer: the only place with `unsafe`.
//!
//! * [`exports`]: every `fmi2*` function of `fmi2Functions.h`, each a short shim that
//!   checks its pointers and calls a safe [`instance::Instance`] method inside a panic
//!   boundary.
//! * [`calls`]: the legal call sequence as a table of allowed states per function.
//! * [`instance`]: the safe instance, shared by every model.
//! * [`handles`]: the handles the host holds, never reused, looked up before use.

pub mod calls;
pub mod exports;
pub mod handles;
pub mod instance;
pub mod snapshot;
pub mod types;
pub mod variables;
