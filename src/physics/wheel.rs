//! Wheel kinematics, slip and spin dynamics shared by every model, with the low-speed
//! treatment: a smooth floor of the slip denominators and sticking dry friction.

use super::scalar::{atan, Real};

/// Smooth floor of a non-negative speed `s`: `s` itself from `2 v_low` up, and below
///
/// ```text
/// d(s) = v_low + s^2 / (4 v_low)          (s < 2 v_low)
/// ```
///
/// which meets `s` with equal value (2 v_low) and slope (1) at `s = 2 v_low`, is even in
/// `s` (so smooth in a signed velocity whose absolute value is `s`) and never below
/// `v_low`. It replaces the denominators |v_xw| of the slip angle and
/// max(|omega R|, |v_xw|) of the slip ratio, which are 0 at rest.
#[inline]
pub fn speed_floor<T: Real>(s: T, v_low: f64) -> T {
    if s.re() >= 2.0 * v_low {
        s
    } else {
        s * s * (0.25 / v_low) + v_low
    }
}

/// Slip angle `-atan(v_yw / |v_xw|)` with the floored denominator (finite at rest).
#[inline]
pub fn slip_angle<T: Real>(v_xw: T, v_yw: T, v_low: f64) -> T {
    // floor >= v_low > 0: atan2(-v_yw, floor) = atan(-v_yw / floor), cheaper, and exactly odd in v_yw.
    atan(-v_yw / speed_floor(v_xw.abs(), v_low))
}

/// Slip ratio `(omega R - v_xw) / max(|omega R|, |v_xw|)` with the floored denominator.
#[inline]
pub fn slip_ratio<T: Real>(omega_r: T, v_xw: T, v_low: f64) -> T {
    let larger = if omega_r.abs().re() >= v_xw.abs().re() { omega_r.abs() } else { v_xw.abs() };
    (omega_r - v_xw) / speed_floor(larger, v_low)
}

/// Wheel-frame velocity `(v_xw, v_yw)` of a contact point moving at `(v_x, v_y)` in the
/// vehicle frame, for a wheel steered by `delta` (rotation by `-delta`).
#[inline]
pub fn to_wheel_frame<T: Real>(v_x: T, v_y: T, cos_d: T, sin_d: T) -> (T, T) {
    (v_x * cos_d + v_y * sin_d, v_y * cos_d - v_x * sin_d)
}

/// Spin-axis data of one wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spin {
    /// Wheel radius (m).
    pub r_w: f64,
    /// Spin inertia (kg m^2).
    pub i_w: f64,
    /// Rolling-resistance coefficient k: the wheel decelerates by `k F_z` (rad/(kg m)).
    pub k_roll: f64,
    /// Relaxation time of a held wheel (s).
    pub t_stick: f64,
}

/// Angular acceleration of a wheel with Coulomb friction that can stick.
///
/// The brake torque and the rolling resistance (the CTU report's `k F_z`, an angular
/// acceleration, i.e. the torque `I_w k F_z`) form one dry-friction torque of capacity
/// `tau_c = tau_b + I_w k F_z`. With `tau_ext = tau_d - R F_x` the friction torque is
///
/// ```text
/// tau_fric = -clamp(tau_ext + I_w omega / t_stick, -tau_c, tau_c)
/// I_w domega/dt = tau_ext + tau_fric
/// ```
///
/// Sliding (`|tau_ext + I_w omega/t_stick| >= tau_c`, which holds whenever
/// `|omega| >= t_stick (tau_c + |tau_ext|)/I_w`, e.g. above 0.4 rad/s for 1500 N m of
/// brake in full braking) this is exactly the report's `-sign(omega) tau_c`. Otherwise
/// the friction cancels the external torque and leaves `domega/dt = -omega/t_stick`: the
/// wheel is held and its residual speed decays instead of chattering around 0, and a
/// drive torque below `tau_c` cannot make it creep.
#[inline]
pub fn spin_acceleration<T: Real>(w: &Spin, tau_drive: T, tau_brake: T, f_x: T, omega: T, f_z: T) -> T {
    let tau_c = tau_brake + f_z * (w.i_w * w.k_roll);
    let tau_ext = f_x * (-w.r_w) + tau_drive;
    let z = tau_ext + omega * (w.i_w / w.t_stick);
    let tau_fric = if z.re() >= tau_c.re() {
        -tau_c
    } else if z.re() <= -tau_c.re() {
        tau_c
    } else {
        -z
    };
    (tau_ext + tau_fric) * (1.0 / w.i_w)
}
