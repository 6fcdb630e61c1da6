//! The CTU Prague nonlinear single-track model (seed report 000, eqs 1-24), with the
//! README's five conventions, plus the ground-frame pose.
//!
//! State vector, body frame `_bs` unless named otherwise:
//!
//! ```text
//! x = [v_x, v_y, r, omega_f, omega_r, x_gs, y_gs, psi]
//! ```
//!
//! (v_x, v_y) replaces the report's (v, beta): with v_x = v cos(beta), v_y = v sin(beta),
//! eqs (1)-(2) read m (dv_x/dt - r v_y) = F_x - F_air,x and m (dv_y/dt + r v_x) =
//! F_y - F_air,y, which is eq (5) multiplied out and free of its 1/v.

use super::scalar::{c, sin_cos, Real};
use super::tire::{traction_ellipse, MagicFormula};
use super::wheel::{slip_angle, slip_ratio, spin_acceleration, to_wheel_frame, Spin};
use crate::display::Num;

/// Number of continuous states.
pub const N: usize = 8;

/// Positions in the state vector.
pub mod s {
    pub const VX: usize = 0;
    pub const VY: usize = 1;
    pub const R: usize = 2;
    pub const OMEGA_F: usize = 3;
    pub const OMEGA_R: usize = 4;
    pub const X: usize = 5;
    pub const Y: usize = 6;
    pub const PSI: usize = 7;
}

/// Vehicle parameters; defaults are Table 2 of the report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Vehicle mass (default: `1200.0` kg).
    pub m: f64,
    /// Yaw moment of inertia (default: `2688.0` kg m^2).
    pub i_z: f64,
    /// CG to front axle (default: `1.4` m).
    pub l_f: f64,
    /// CG to rear axle (default: `1.6` m).
    pub l_r: f64,
    /// Wheel radius, the report's p (default: `0.33` m).
    pub r_w: f64,
    /// Wheel spin inertia (default: `1.0` kg m^2).
    pub i_w: f64,
    /// Rolling-resistance coefficient, the report's k (default: `0.01` rad/(kg m)).
    pub k_roll: f64,
    /// Drag coefficient (default: `0.3`).
    pub c_air: f64,
    /// Air density (default: `1.2` kg/m^3).
    pub rho_air: f64,
    /// Frontal area (default: `2.0` m^2).
    pub a_front: f64,
    /// Gravity (default: `9.81` m/s^2).
    pub g: f64,
    /// Front tire, longitudinal (default: B 15, C 1.7, D 1, E -0.5).
    pub tire_x_f: MagicFormula,
    /// Front tire, lateral (default: B 6.9, C 1.8, D 1, E 0.1).
    pub tire_y_f: MagicFormula,
    /// Rear tire, longitudinal (default: as front).
    pub tire_x_r: MagicFormula,
    /// Rear tire, lateral (default: as front).
    pub tire_y_r: MagicFormula,
    /// Low-speed threshold: the slip denominators are floored smoothly below
    /// `2 v_low` and are the seed's exactly above (default: `0.5` m/s).
    pub v_low: f64,
    /// Relaxation time of a wheel held by its brake and rolling resistance: a stuck
    /// wheel's residual speed decays as `exp(-t/t_stick)` (default: `1e-4` s).
    pub t_stick: f64,
}

impl Default for Params {
    fn default() -> Self {
        let x = MagicFormula { b: 15.0, c: 1.7, d: 1.0, e: -0.5 };
        let y = MagicFormula { b: 6.9, c: 1.8, d: 1.0, e: 0.1 };
        Params {
            m: 1200.0,
            i_z: 2688.0,
            l_f: 1.4,
            l_r: 1.6,
            r_w: 0.33,
            i_w: 1.0,
            k_roll: 0.01,
            c_air: 0.3,
            rho_air: 1.2,
            a_front: 2.0,
            g: 9.81,
            tire_x_f: x,
            tire_y_f: y,
            tire_x_r: x,
            tire_y_r: y,
            v_low: 0.5,
            t_stick: 1e-4,
        }
    }
}

impl Params {
    /// The wheels' spin-axis data (both axles alike).
    pub fn spin(&self) -> Spin {
        Spin { r_w: self.r_w, i_w: self.i_w, k_roll: self.k_roll, t_stick: self.t_stick }
    }

    /// Static axle loads of eq (11): `(F_z,f, F_z,r)`.
    pub fn axle_loads(&self) -> (f64, f64) {
        let l = self.l_f + self.l_r;
        (self.m * self.g * self.l_r / l, self.m * self.g * self.l_f / l)
    }

    /// Checks what the equations need; the error names the parameter and its value.
    pub fn validate(&self) -> Result<(), String> {
        let named = [
            ("m", self.m),
            ("I_z", self.i_z),
            ("l_f", self.l_f),
            ("l_r", self.l_r),
            ("R_w", self.r_w),
            ("I_w", self.i_w),
            ("k_roll", self.k_roll),
            ("c_air", self.c_air),
            ("rho_air", self.rho_air),
            ("A_front", self.a_front),
            ("g", self.g),
            ("v_low", self.v_low),
            ("t_stick", self.t_stick),
        ];
        for (n, v) in named {
            if !v.is_finite() {
                return Err(format!("parameter {n} = {} is not finite", Num(v)));
            }
        }
        for (n, v) in [
            ("m", self.m),
            ("I_z", self.i_z),
            ("I_w", self.i_w),
            ("R_w", self.r_w),
            ("v_low", self.v_low),
            ("t_stick", self.t_stick),
        ] {
            if v <= 0.0 {
                return Err(format!("parameter {n} = {} must be > 0", Num(v)));
            }
        }
        if self.l_f + self.l_r <= 0.0 {
            return Err(format!(
                "parameters l_f + l_r = {} + {} = {} must be > 0",
                self.l_f,
                self.l_r,
                self.l_f + self.l_r
            ));
        }
        for (n, v) in [
            ("k_roll", self.k_roll),
            ("c_air", self.c_air),
            ("rho_air", self.rho_air),
            ("A_front", self.a_front),
            ("g", self.g),
        ] {
            if v < 0.0 {
                return Err(format!("parameter {n} = {} must be >= 0", Num(v)));
            }
        }
        for (axle, dir, t) in [
            ("f", "x", &self.tire_x_f),
            ("f", "y", &self.tire_y_f),
            ("r", "x", &self.tire_x_r),
            ("r", "y", &self.tire_y_r),
        ] {
            for (k, v) in [("B", t.b), ("C", t.c), ("D", t.d), ("E", t.e)] {
                if !v.is_finite() {
                    return Err(format!("parameter {k}_{dir}_{axle} = {} is not finite", Num(v)));
                }
            }
            for (k, v) in [("B", t.b), ("C", t.c), ("D", t.d)] {
                if v <= 0.0 {
                    return Err(format!("parameter {k}_{dir}_{axle} = {} must be > 0", Num(v)));
                }
            }
            if t.e > 1.0 {
                return Err(format!("parameter E_{dir}_{axle} = {} must be <= 1 (Magic Formula curvature)", t.e));
            }
        }
        Ok(())
    }
}

/// Inputs, generic over the scalar so that the right-hand side can be differentiated
/// with respect to them (directional derivatives, input ramps).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs<T = f64> {
    /// Front road-wheel steering angle (default: `0.0` rad).
    pub delta_f: T,
    /// Rear road-wheel steering angle (default: `0.0` rad).
    pub delta_r: T,
    /// Front drive torque (default: `0.0` N m).
    pub tau_drive_f: T,
    /// Front brake torque, >= 0 (default: `0.0` N m).
    pub tau_brake_f: T,
    /// Rear drive torque (default: `0.0` N m).
    pub tau_drive_r: T,
    /// Rear brake torque, >= 0 (default: `0.0` N m).
    pub tau_brake_r: T,
    /// Road friction coefficient (default: `1.0`).
    pub mu: T,
}

/// Number of inputs.
pub const NU: usize = 7;

impl<T: Copy> Inputs<T> {
    /// The inputs in the order delta_f, delta_r, tau_drive_f, tau_brake_f, tau_drive_r,
    /// tau_brake_r, mu.
    pub fn from_array(u: [T; NU]) -> Self {
        let [delta_f, delta_r, tau_drive_f, tau_brake_f, tau_drive_r, tau_brake_r, mu] = u;
        Inputs { delta_f, delta_r, tau_drive_f, tau_brake_f, tau_drive_r, tau_brake_r, mu }
    }

    /// The inputs as an array, in the order of [`Inputs::from_array`].
    pub fn to_array(&self) -> [T; NU] {
        [self.delta_f, self.delta_r, self.tau_drive_f, self.tau_brake_f, self.tau_drive_r, self.tau_brake_r, self.mu]
    }
}

impl Inputs<f64> {
    /// The same inputs as constants of the scalar type `T`.
    pub fn lift<T: Real>(&self) -> Inputs<T> {
        Inputs::from_array(self.to_array().map(c::<T>))
    }
}

/// Quantities derived on the way to the derivatives, reported as outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics<T> {
    pub a_x: T,
    pub a_y: T,
    pub alpha_f: T,
    pub alpha_r: T,
    pub lambda_f: T,
    pub lambda_r: T,
    pub f_x_f: T,
    pub f_y_f: T,
    pub f_x_r: T,
    pub f_y_r: T,
}

/// Right-hand side `dx/dt = f(x, u)` and the diagnostics, generic over the scalar.
///
/// The inputs are of the same scalar type as the state: with dual numbers in both, one
/// evaluation gives any directional derivative with respect to states and inputs.
pub fn rhs<T: Real>(p: &Params, u: &Inputs<T>, x: &[T; N]) -> ([T; N], Diagnostics<T>) {
    let (v_x, v_y, r) = (x[s::VX], x[s::VY], x[s::R]);
    let (omega_f, omega_r, psi) = (x[s::OMEGA_F], x[s::OMEGA_R], x[s::PSI]);
    let (fz_f, fz_r) = p.axle_loads();
    let (sin_f, cos_f) = sin_cos(u.delta_f);
    let (sin_r, cos_r) = sin_cos(u.delta_r);

    // Wheel kinematics, eqs (18)-(21), with the low-speed floor of the denominator.
    // The contact points move at (v_x, v_y + l r) in the body frame; rotate by -delta.
    let (v_xf, v_yf) = to_wheel_frame(v_x, v_y + r * p.l_f, cos_f, sin_f);
    let (v_xr, v_yr) = to_wheel_frame(v_x, v_y - r * p.l_r, cos_r, sin_r);
    let alpha_f = slip_angle(v_xf, v_yf, p.v_low);
    let alpha_r = slip_angle(v_xr, v_yr, p.v_low);

    // Slip ratios, eq (22).
    let lambda_f = slip_ratio(omega_f * p.r_w, v_xf, p.v_low);
    let lambda_r = slip_ratio(omega_r * p.r_w, v_xr, p.v_low);

    // Tires, eqs (7)-(17), with mu scaling the peak factors (convention 3).
    let (f_x_f, f_y_f) = traction_ellipse(&p.tire_x_f, &p.tire_y_f, lambda_f, alpha_f, u.mu * fz_f);
    let (f_x_r, f_y_r) = traction_ellipse(&p.tire_x_r, &p.tire_y_r, lambda_r, alpha_r, u.mu * fz_r);

    // Steering projection, eq (6).
    let fx_f_b = f_x_f * cos_f - f_y_f * sin_f;
    let fy_f_b = f_x_f * sin_f + f_y_f * cos_f;
    let fx_r_b = f_x_r * cos_r - f_y_r * sin_r;
    let fy_r_b = f_x_r * sin_r + f_y_r * cos_r;
    let m_z = fy_f_b * p.l_f - fy_r_b * p.l_r;

    // Aerodynamic drag opposing the velocity (convention 1), eq (4) corrected.
    let k_air = 0.5 * p.c_air * p.rho_air * p.a_front;
    let f_air_x = v_x * v_x.abs() * k_air;
    let f_air_y = v_y * v_y.abs() * k_air;

    // Rigid body, eqs (1)-(3) in (v_x, v_y).
    let a_x = (fx_f_b + fx_r_b - f_air_x) * (1.0 / p.m);
    let a_y = (fy_f_b + fy_r_b - f_air_y) * (1.0 / p.m);
    let dv_x = a_x + r * v_y;
    let dv_y = a_y - r * v_x;
    let dr = m_z * (1.0 / p.i_z);

    // Wheels, eqs (23)-(24): brake and rolling resistance oppose the rotation
    // (convention 2) as dry friction that holds a wheel at rest.
    let spin = p.spin();
    let d_omega_f = spin_acceleration(&spin, u.tau_drive_f, u.tau_brake_f, f_x_f, omega_f, c(fz_f));
    let d_omega_r = spin_acceleration(&spin, u.tau_drive_r, u.tau_brake_r, f_x_r, omega_r, c(fz_r));

    // Pose in the ground frame: d(x, y)/dt = R(psi) (v_x, v_y) = v (cos, sin)(psi + beta).
    let (sin_psi, cos_psi) = sin_cos(psi);
    let dx = v_x * cos_psi - v_y * sin_psi;
    let dy = v_x * sin_psi + v_y * cos_psi;

    (
        [dv_x, dv_y, dr, d_omega_f, d_omega_r, dx, dy, r],
        Diagnostics { a_x, a_y, alpha_f, alpha_r, lambda_f, lambda_r, f_x_f, f_y_f, f_x_r, f_y_r },
    )
}

/// The initial state for speed `v`, side-slip `beta`, yaw rate `r` and pose, with both
/// wheels free-rolling: zero slip, omega R = v_xw, the wheel-frame longitudinal velocity.
pub fn initial_state<T: Real>(p: &Params, u: &Inputs<T>, v: T, beta: T, r: T, pose: [T; 3]) -> [T; N] {
    let (sin_b, cos_b) = sin_cos(beta);
    let (v_x, v_y) = (v * cos_b, v * sin_b);
    let (sin_f, cos_f) = sin_cos(u.delta_f);
    let (sin_r, cos_r) = sin_cos(u.delta_r);
    let (v_xf, _) = to_wheel_frame(v_x, v_y + r * p.l_f, cos_f, sin_f);
    let (v_xr, _) = to_wheel_frame(v_x, v_y - r * p.l_r, cos_r, sin_r);
    [v_x, v_y, r, v_xf / p.r_w, v_xr / p.r_w, pose[0], pose[1], pose[2]]
}
