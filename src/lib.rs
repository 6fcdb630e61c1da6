//! vehicle-fmu: nonlinear vehicle-dynamics models as FMI 2.0 FMUs.
//!
//! * [`physics`]: the models' right-hand sides and tires, pure Rust, generic over the
//!   scalar type (f64 or dual numbers).
//! * [`integrator`]: the stiff, error-controlled integrator used inside `fmi2DoStep`.
//! * [`models`]: each model bound to the interface generated from its
//!   `modelDescription/<Model>.xml`.
//! * [`fmi`]: the FMI 2.0 C ABI shared by all models; the only place with `unsafe`.

pub mod display;
pub mod fmi;
pub mod integrator;
pub mod models;
pub mod physics;
