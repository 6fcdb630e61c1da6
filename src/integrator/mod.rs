//! Time integration: an L-stable, stiffly accurate Rosenbrock method with error control
//! that always lands exactly on the requested stop time.

pub mod etd;
pub mod lu;
pub mod phi;
pub mod rodas4;

pub use etd::Etdrk4;
pub use rodas4::{Failure, OdeSystem, Rodas4, Stats};
