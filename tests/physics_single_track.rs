//! Invariants of the SingleTrack physics that do not repeat the seed's text: mirror
//! symmetry, the closed-form linear (bicycle) limit of the exact Jacobian, the wheel-slip
//! eigenvalue, an analytic steady state, and the integrator's work on the real model.

use approx::assert_relative_eq;
use nalgebra::SVector;
use vehicle_fmu::integrator::Rodas4;
use vehicle_fmu::models::single_track::{System, NOMINALS, RTOL_WEIGHTS};
use vehicle_fmu::physics::single_track::{initial_state, rhs, s, Inputs, Params, N};
use vehicle_fmu::physics::tire::MagicFormula;

fn inputs(delta_f: f64) -> Inputs {
    Inputs { delta_f, mu: 1.0, ..Default::default() }
}

/// The mirror image about the body x axis: lateral quantities change sign.
fn mirror(x: &[f64; N]) -> [f64; N] {
    let mut m = *x;
    for i in [s::VY, s::R, s::Y, s::PSI] {
        m[i] = -m[i];
    }
    m
}

#[test]
fn mirrored_state_and_steering_give_exactly_mirrored_derivatives() {
    let p = Params::default();
    let states = [
        [20.0, 0.4, 0.3, 61.0, 60.0, 3.0, 1.0, 0.2],
        [15.0, -1.2, 0.5, 40.0, 48.0, -2.0, 5.0, -0.7],
        [30.0, 0.0, 0.0, 95.0, 88.0, 0.0, 0.0, 0.0],
    ];
    for x in states {
        for (df, dr, td, tb) in [(0.05, 0.0, 0.0, 0.0), (-0.1, 0.03, 300.0, 0.0), (0.02, -0.01, 0.0, 800.0)] {
            let u =
                Inputs { delta_f: df, delta_r: dr, tau_drive_r: td, tau_brake_f: tb, mu: 0.8, ..Default::default() };
            let um = Inputs { delta_f: -df, delta_r: -dr, ..u };
            let (f, d) = rhs(&p, &u, &x);
            let (fm, dm) = rhs(&p, &um, &mirror(&x));
            assert_eq!(mirror(&f), fm, "x = {x:?}");
            assert_eq!(d.alpha_f, -dm.alpha_f);
            assert_eq!(d.f_y_r, -dm.f_y_r);
            assert_eq!(d.f_x_f, dm.f_x_f);
            assert_eq!(d.a_y, -dm.a_y);
        }
    }
}

/// A car that is not neutral: the rear cornering stiffness per unit load is larger.
fn understeering() -> Params {
    let mut p = Params::default();
    p.tire_y_r = MagicFormula { b: 9.0, ..p.tire_y_r };
    p
}

#[test]
fn jacobian_at_straight_running_is_the_linear_bicycle_model() {
    // Linearised at v_x = U, v_y = r = 0, free-rolling wheels, delta = 0: with
    // F_y = C_a * alpha, alpha_f = -(v_y + l_f r)/U, alpha_r = -(v_y - l_r r)/U and
    // C_a = mu B C D F_z the slope of the Magic Formula at zero slip,
    //   d(dv_y)/dv_y = -(C_f + C_r)/(m U)      d(dv_y)/dr = -(l_f C_f - l_r C_r)/(m U) - U
    //   d(dr)/dv_y  = -(l_f C_f - l_r C_r)/(I U) d(dr)/dr = -(l_f^2 C_f + l_r^2 C_r)/(I U)
    // and the wheel-slip mode d(d omega)/d omega = -R^2 C_x /(I_w U).
    let p = understeering();
    let u = inputs(0.0);
    let speed = 20.0;
    let x0 = initial_state(&p, &u, speed, 0.0, 0.0, [0.0; 3]);
    let sys = System { p, u };
    let (_, j) = sys.jacobian(&SVector::from(x0));
    let (fz_f, fz_r) = p.axle_loads();
    let c_f = p.tire_y_f.b * p.tire_y_f.c * p.tire_y_f.d * fz_f;
    let c_r = p.tire_y_r.b * p.tire_y_r.c * p.tire_y_r.d * fz_r;
    let (m, i, lf, lr) = (p.m, p.i_z, p.l_f, p.l_r);
    let eps = 1e-12;
    assert_relative_eq!(j[(s::VY, s::VY)], -(c_f + c_r) / (m * speed), max_relative = eps);
    assert_relative_eq!(j[(s::VY, s::R)], -(lf * c_f - lr * c_r) / (m * speed) - speed, max_relative = eps);
    assert_relative_eq!(j[(s::R, s::VY)], -(lf * c_f - lr * c_r) / (i * speed), max_relative = eps);
    assert_relative_eq!(j[(s::R, s::R)], -(lf * lf * c_f + lr * lr * c_r) / (i * speed), max_relative = eps);
    let c_x = p.tire_x_f.b * p.tire_x_f.c * p.tire_x_f.d * fz_f;
    let wheel = -p.r_w * p.r_w * c_x / (p.i_w * speed);
    assert_relative_eq!(j[(s::OMEGA_F, s::OMEGA_F)], wheel, max_relative = eps);
    // The figure: about -16,000/v 1/s for the Table 2 car.
    assert!((15_000.0..18_000.0).contains(&(-wheel * speed)), "{}", wheel * speed);
}

#[test]
fn jacobian_matches_central_differences_at_a_cornering_point() {
    let p = understeering();
    let u =
        Inputs { delta_f: 0.04, delta_r: -0.01, tau_drive_r: 200.0, tau_brake_f: 100.0, mu: 0.9, ..Default::default() };
    let x = SVector::from([18.0, 0.3, 0.25, 54.0, 55.5, 1.0, 2.0, 0.3]);
    let sys = System { p, u };
    let (_, j) = sys.jacobian(&x);
    for k in 0..N {
        let h = 1e-6 * NOMINALS[k];
        let mut xp = x;
        let mut xm = x;
        xp[k] += h;
        xm[k] -= h;
        let fd = (sys.rhs(&xp) - sys.rhs(&xm)) / (2.0 * h);
        for i in 0..N {
            // Central-difference error O(h^2 f''') plus rounding eps*|f|/h.
            let tol = 1e-5 * (1.0 + j[(i, k)].abs());
            assert!((fd[i] - j[(i, k)]).abs() < tol, "d f{i} / d x{k}: dual {} vs fd {}", j[(i, k)], fd[i]);
        }
    }
}

/// Integrates the model with inputs held constant over 10 ms communication steps.
fn run(p: Params, u: &dyn Fn(f64) -> Inputs, x0: [f64; N], t_end: f64, rtol: f64) -> (SVector<f64, N>, Rodas4<N>) {
    let mut ig = Rodas4::<N> {
        rtol,
        atol: SVector::from(NOMINALS) * rtol,
        rtol_weight: SVector::from(RTOL_WEIGHTS),
        ..Default::default()
    };
    let mut x = SVector::from(x0);
    let h = 0.01;
    let n = (t_end / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        let sys = System { p, u: u(t) };
        ig.integrate(&sys, &mut x, t, t + h).unwrap();
    }
    (x, ig)
}

#[test]
fn steady_state_yaw_gain_matches_the_linear_bicycle_model() {
    // Steady state of the linear bicycle model at speed U:
    //   r/delta = U / (L + K_us U^2),  K_us = m (l_r/C_f - l_f/C_r) / L.
    // Drag and rolling resistance are switched off: their longitudinal forces on the
    // steered wheel (F_x,f sin delta) are outside the bicycle model and shift the gain by
    // ~0.5 %. At delta = 0.1 deg the slip angles are ~1e-3 rad, where the Magic Formula
    // departs from its tangent by O((B alpha)^2) ~ 1e-4 relative: the tolerance is 1e-3.
    let mut p = understeering();
    p.k_roll = 0.0;
    p.c_air = 0.0;
    let (fz_f, fz_r) = p.axle_loads();
    let c_f = p.tire_y_f.b * p.tire_y_f.c * p.tire_y_f.d * fz_f;
    let c_r = p.tire_y_r.b * p.tire_y_r.c * p.tire_y_r.d * fz_r;
    let l = p.l_f + p.l_r;
    let k_us = p.m * (p.l_r / c_f - p.l_f / c_r) / l;
    assert!(k_us.abs() > 1e-3, "the test car must not be neutral: K_us = {k_us}");
    for speed in [10.0, 20.0, 30.0] {
        let delta = 0.1f64.to_radians();
        let u = |_t: f64| Inputs { delta_f: delta, mu: 1.0, ..Default::default() };
        let x0 = initial_state(&p, &u(0.0), speed, 0.0, 0.0, [0.0; 3]);
        let (x, _) = run(p, &u, x0, 8.0, 1e-8);
        let v = x[s::VX];
        let expected = v / (l + k_us * v * v);
        eprintln!("U={v} gain={} expected={expected} rel={:e}", x[s::R] / delta, (x[s::R] / delta / expected - 1.0));
        assert_relative_eq!(x[s::R] / delta, expected, max_relative = 1e-3);
        assert!((v - speed).abs() < 0.05 * speed, "speed drifted to {v}");
    }
}

#[test]
fn integrator_work_on_a_sine_steer_is_bounded_and_stiffness_costs_nothing() {
    // 10 s of 0.5 Hz, 2 deg sine steer at 20 m/s in 10 ms communication steps, with the
    // FMU's tolerances. The wheel-slip eigenvalue -17,400/20 = -870 1/s would need steps
    // < 3.2 ms for explicit RK4 to be stable at all (3,125 steps). The L-stable method is
    // stable at any step; what it spends goes into accuracy: every held steer value
    // jumps at a communication point and starts a 1.2 ms wheel-slip transient, which the
    // wheel-speed tolerance (3e-6 rad/s, see NOMINALS) resolves in a few small steps.
    // Measured: 4,887 steps, 3,396 rejected; the bounds leave 20 % room.
    let p = Params::default();
    let u = |t: f64| inputs(2f64.to_radians() * (std::f64::consts::PI * t).sin());
    let x0 = initial_state(&p, &u(0.0), 20.0, 0.0, 0.0, [0.0; 3]);
    let (x, ig) = run(p, &u, x0, 10.0, 1e-6);
    assert!(x.iter().all(|v| v.is_finite()));
    let st = ig.stats;
    eprintln!("{st:?}");
    assert!(st.steps >= 1000, "at least one step per communication interval: {st:?}");
    assert!(st.steps <= 6000, "{st:?}");
    assert!(st.rejected <= 4100, "{st:?}");
    assert_eq!(st.rhs_evals, 5 * (st.steps + st.rejected));
    assert_eq!(st.lu, st.steps + st.rejected);
    assert!(st.jac_evals <= st.steps + st.rejected);

    // With the inputs held over the whole run (no jumps) the steps are long: the
    // stiffness itself costs nothing.
    let held = |_t: f64| inputs(0.02);
    let (_, ig) = run(p, &held, x0, 10.0, 1e-6);
    eprintln!("constant steer: {:?}", ig.stats);
    assert!(ig.stats.steps <= 1100, "{:?}", ig.stats);
}
