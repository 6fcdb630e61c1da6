//! SingleTrack at low speed: rest, braking to a stop and holding, launch, reverse, a
//! drive torque below the rolling resistance, and every communication step size.

use nalgebra::SVector;
use vehicle_fmu::integrator::{Rodas4, Stats};
use vehicle_fmu::models::single_track::{System, NOMINALS};
use vehicle_fmu::physics::single_track::{initial_state, s, Inputs, Params, N};

struct Run {
    /// State after each communication step, with its time.
    trace: Vec<(f64, SVector<f64, N>)>,
    stats: Stats,
}

/// Integrates with the inputs `u(t)` held over communication steps `h`, from `x0`.
fn run(p: Params, u: &dyn Fn(f64) -> Inputs, x0: [f64; N], t_end: f64, h: f64, rtol: f64) -> Run {
    let mut ig = Rodas4::<N> { rtol, atol: SVector::from(NOMINALS) * rtol, ..Default::default() };
    let mut x = SVector::from(x0);
    let n = (t_end / h).round() as usize;
    let mut trace = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * h;
        let sys = System { p, u: u(t) };
        ig.integrate(&sys, &mut x, t, (k + 1) as f64 * h).unwrap_or_else(|e| panic!("t = {t}: {e}"));
        assert!(x.iter().all(|v| v.is_finite()), "non-finite state at t = {t}: {x:?}");
        trace.push(((k + 1) as f64 * h, x));
    }
    Run { trace, stats: ig.stats }
}

fn at_rest() -> [f64; N] {
    initial_state(&Params::default(), &Inputs::default(), 0.0, 0.0, 0.0, [0.0; 3])
}

fn speed(x: &SVector<f64, N>) -> f64 {
    x[s::VX].hypot(x[s::VY])
}

const STEPS: [f64; 4] = [1e-6, 1e-3, 1e-2, 1e-1];

/// Duration of a scenario at communication step `h`: the 1 us runs are kept short.
fn span(h: f64, full: f64) -> f64 {
    if h < 1e-4 {
        0.02
    } else {
        full
    }
}

#[test]
fn at_rest_with_zero_inputs_nothing_moves() {
    let u = |_t: f64| Inputs { mu: 1.0, ..Default::default() };
    for h in STEPS {
        let r = run(Params::default(), &u, at_rest(), span(h, 100.0), h, 1e-6);
        for (t, x) in &r.trace {
            for i in [s::VX, s::VY, s::OMEGA_F, s::OMEGA_R, s::X, s::Y] {
                assert!(x[i].abs() <= 1e-6, "h = {h}, t = {t}: state {i} = {}", x[i]);
            }
        }
        let secs = r.trace.last().unwrap().0;
        eprintln!(
            "rest, h = {h:e}: {:.1} steps/s, {:.1} RHS/s",
            r.stats.steps as f64 / secs,
            r.stats.rhs_evals as f64 / secs
        );
    }
}

fn braking(_t: f64) -> Inputs {
    Inputs { tau_brake_f: 1500.0, tau_brake_r: 1500.0, mu: 1.0, ..Default::default() }
}

#[test]
fn braking_to_a_stop_then_holding_without_chatter() {
    let p = Params::default();
    let x0 = initial_state(&p, &braking(0.0), 20.0, 0.0, 0.0, [0.0; 3]);
    for h in [1e-3, 1e-2, 1e-1] {
        let r = run(p, &braking, x0, 14.0, h, 1e-6);
        let stop = r.trace.iter().position(|(_, x)| speed(x) <= 1e-3).expect("the car never stopped");
        let t_stop = r.trace[stop].0;
        // About 20 m/s / 7.6 m/s^2 = 2.6 s: the stop lies well before the end.
        assert!(t_stop < 4.0, "stopped only at {t_stop}");
        // Held for the remaining >= 10 s with the brake on.
        let held: Vec<_> = r.trace.iter().filter(|(t, _)| *t >= t_stop).collect();
        assert!(held.last().unwrap().0 - t_stop >= 10.0);
        for (t, x) in &held {
            assert!(speed(x) <= 1e-3, "h = {h}, t = {t}: v = {}", speed(x));
            assert!(x[s::OMEGA_F].abs() <= 1e-3 && x[s::OMEGA_R].abs() <= 1e-3, "h = {h}, t = {t}: {x:?}");
        }
        let x_end = held.last().unwrap().1[s::X];
        assert!((x_end - r.trace[stop].1[s::X]).abs() < 1e-3, "the car crept while held");
        eprintln!(
            "braking, h = {h:e}: stop at {t_stop:.3} s after {:.2} m; {} steps, {} rejected in all",
            r.trace[stop].1[s::X],
            r.stats.steps,
            r.stats.rejected
        );
    }
    // The integrator's work over the held phase alone stays bounded: no chatter.
    let h = 1e-2;
    let r1 = run(p, &braking, x0, 4.0, h, 1e-6);
    let r2 = run(p, &braking, x0, 14.0, h, 1e-6);
    let held_steps = r2.stats.steps - r1.stats.steps;
    let held_rej = r2.stats.rejected - r1.stats.rejected;
    eprintln!("held phase 4-14 s at h = 10 ms: {held_steps} steps, {held_rej} rejected");
    assert!(held_steps <= 1000 + 10 && held_rej <= 5, "{held_steps} steps, {held_rej} rejected");
}

#[test]
fn low_speed_treatment_is_invisible_above_two_v_low() {
    // Until the speed first falls to 2 v_low the floor and the stick zone are inactive,
    // so runs with v_low = 0.5 and v_low = 0.05 m/s agree to the integration tolerance.
    let coarse = Params { v_low: 0.5, ..Default::default() };
    let fine = Params { v_low: 0.05, ..coarse };
    let x0 = initial_state(&coarse, &braking(0.0), 20.0, 0.0, 0.0, [0.0; 3]);
    let a = run(coarse, &braking, x0, 3.0, 1e-2, 1e-10);
    let b = run(fine, &braking, x0, 3.0, 1e-2, 1e-10);
    let mut compared = 0;
    for ((t, xa), (_, xb)) in a.trace.iter().zip(&b.trace) {
        if speed(xa) < 2.0 * coarse.v_low {
            break;
        }
        for i in [s::VX, s::OMEGA_F, s::OMEGA_R, s::X] {
            // Ranges: 20 m/s, 61 rad/s, 26 m; 1e-6 of each range.
            let range = [20.0, 0.0, 0.0, 61.0, 61.0, 26.0][i];
            assert!((xa[i] - xb[i]).abs() <= 1e-6 * range, "t = {t}, state {i}: {} vs {}", xa[i], xb[i]);
        }
        compared += 1;
    }
    assert!(compared > 200, "{compared}");
}

#[test]
fn launch_from_rest_matches_the_traction_prediction_at_5_m_s() {
    let p = Params::default();
    let u = |_t: f64| Inputs { tau_drive_r: 800.0, mu: 1.0, ..Default::default() };
    for h in STEPS {
        let r = run(p, &u, at_rest(), span(h, 6.0), h, 1e-8);
        let v: Vec<f64> = r.trace.iter().map(|(_, x)| x[s::VX]).collect();
        assert!(v.windows(2).all(|w| w[1] >= w[0]), "h = {h}: the speed does not rise monotonically");
        if h < 1e-4 {
            continue;
        }
        // Quasi-steady traction: both wheels accelerate with the car (domega = a/R),
        //   (m + 2 I_w/R^2) a = (tau_d - tau_roll,r - tau_roll,f)/R - F_air(v)
        // with tau_roll = I_w k F_z per axle; slip changes slowly, its effect is O(lambda).
        let k = r.trace.iter().position(|(_, x)| x[s::VX] >= 5.0).unwrap();
        let dt = r.trace[k].0 - r.trace[k - 1].0;
        let a = (r.trace[k].1[s::VX] - r.trace[k - 1].1[s::VX]) / dt;
        let (fz_f, fz_r) = p.axle_loads();
        let vx = r.trace[k].1[s::VX];
        let drag = 0.5 * p.c_air * p.rho_air * p.a_front * vx * vx;
        let pred = ((800.0 - p.i_w * p.k_roll * (fz_f + fz_r)) / p.r_w - drag) / (p.m + 2.0 * p.i_w / (p.r_w * p.r_w));
        assert!((a / pred - 1.0).abs() < 0.02, "h = {h}: a = {a}, predicted {pred}");
        eprintln!("launch, h = {h:e}: a(5 m/s) = {a:.4} vs {pred:.4} m/s^2 ({:+.3} %)", 100.0 * (a / pred - 1.0));
    }
}

#[test]
fn reverse_drives_backwards_and_yaws_with_the_kinematic_sign() {
    let p = Params::default();
    let delta = 0.05;
    let u = |_t: f64| Inputs { tau_drive_r: -400.0, delta_f: delta, mu: 1.0, ..Default::default() };
    for h in STEPS {
        let r = run(p, &u, at_rest(), span(h, 5.0), h, 1e-6);
        let x = r.trace.last().unwrap().1;
        assert!(x[s::VX] < 0.0 && x[s::OMEGA_R] < 0.0, "h = {h}: {x:?}");
        if h < 1e-4 {
            continue;
        }
        // Kinematic steady state r = v delta / L for small speeds (v < 0 here); the
        // dynamic correction K_us v^2 / L is < 1 % at these speeds and the transient 2 %.
        let l = p.l_f + p.l_r;
        let kin = x[s::VX] * delta / l;
        assert!(x[s::R] < 0.0 && (x[s::R] / kin - 1.0).abs() < 0.05, "h = {h}: r = {}, v delta / L = {kin}", x[s::R]);
        eprintln!("reverse, h = {h:e}: v_x = {:.3} m/s, r = {:.4} vs v delta/L = {kin:.4} rad/s", x[s::VX], x[s::R]);
    }
}

#[test]
fn drive_torque_below_rolling_resistance_does_not_creep() {
    let p = Params::default();
    let (_, fz_r) = p.axle_loads();
    let tau = 0.7 * p.i_w * p.k_roll * fz_r; // 70 % of the rear rolling-resistance torque
    for sign in [1.0, -1.0] {
        let u = move |_t: f64| Inputs { tau_drive_r: sign * tau, mu: 1.0, ..Default::default() };
        for h in STEPS {
            let r = run(p, &u, at_rest(), span(h, 20.0), h, 1e-6);
            for (t, x) in &r.trace {
                assert!(
                    speed(x) <= 1e-6 && x[s::X].abs() <= 1e-6 && x[s::OMEGA_R].abs() <= 1e-6,
                    "h = {h}, t = {t}: {x:?}"
                );
            }
        }
    }
}
