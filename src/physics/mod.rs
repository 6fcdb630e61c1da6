//! Pure-Rust vehicle physics: no FFI, no allocation, generic over the scalar type so that
//! the same right-hand side gives values (`f64`) and exact Jacobians (dual numbers).

pub mod double_track;
pub mod scalar;
pub mod single_track;
pub mod tire;
pub mod wheel;
