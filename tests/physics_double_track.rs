//! Invariants of the DoubleTrack physics: energy, free roll and pitch decay, steady
//! roll and pitch, exact straight-line symmetry and mirror symmetry, the single-track
//! limit, bounded tire forces for every tire and combined-slip model, split-mu braking.

use nalgebra::{SMatrix, SVector};
use num_dual::DualSVec64;
use vehicle_fmu::integrator::{OdeSystem, Rodas4};
use vehicle_fmu::physics::double_track::{
    self as dt, chassis_accelerations, chassis_energy, s, FrameForces, Inputs, Params, N,
};
use vehicle_fmu::physics::single_track as st;
use vehicle_fmu::physics::tire::{CombinedSlip, TireModel};

struct Sys {
    p: Params,
    u: Inputs,
}

/// The integrator works on the wheel pairs' half-sums and half-differences: in that
/// basis the Jacobian at a left-right symmetric state is exactly block diagonal (even
/// and odd motions), so the LU solves cannot leak rounding from the even into the odd
/// motion, and straight running stays exactly straight.
fn to_pairs<T: vehicle_fmu::physics::scalar::Real>(x: &mut [T; N]) {
    for k in [s::OMEGA, s::OMEGA + 2] {
        let (a, b) = (x[k], x[k + 1]);
        x[k] = (a + b) * 0.5;
        x[k + 1] = (a - b) * 0.5;
    }
}

fn from_pairs<T: vehicle_fmu::physics::scalar::Real>(y: &mut [T; N]) {
    for k in [s::OMEGA, s::OMEGA + 2] {
        let (m, d) = (y[k], y[k + 1]);
        y[k] = m + d;
        y[k + 1] = m - d;
    }
}

fn rhs_pairs<T: vehicle_fmu::physics::scalar::Real>(p: &Params, u: &Inputs<T>, y: &[T; N]) -> [T; N] {
    let mut x = *y;
    from_pairs(&mut x);
    let mut f = dt::rhs(p, u, &x).0;
    to_pairs(&mut f);
    f
}

impl OdeSystem<N> for Sys {
    fn rhs(&self, _t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from(rhs_pairs(&self.p, &self.u, &(*y).into()))
    }
    fn jacobian(&self, _t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
        let u = self.u.lift::<DualSVec64<N>>();
        num_dual::jacobian(|x: SVector<DualSVec64<N>, N>| SVector::from(rhs_pairs(&self.p, &u, &x.into())), y)
    }
}

const NOMINALS: [f64; N] = [10.0, 1.0, 1.0, 0.1, 1.0, 0.1, 1.0, 1.0, 1.0, 1.0, 1.0, 10.0, 10.0, 1.0];

/// Integrates with inputs `u(t)` held over 10 ms steps; returns the state after each.
fn run(p: Params, u: &dyn Fn(f64) -> Inputs, x0: [f64; N], t_end: f64, rtol: f64) -> Vec<(f64, SVector<f64, N>)> {
    let mut ig = Rodas4::<N> { rtol, atol: SVector::from(NOMINALS) * rtol, ..Default::default() };
    ig.rtol_weight = SVector::from([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    let h = 0.01;
    let mut y = x0;
    to_pairs(&mut y);
    let mut y = SVector::from(y);
    let mut out = Vec::new();
    for k in 0..(t_end / h).round() as usize {
        let t = k as f64 * h;
        ig.integrate(&Sys { p, u: u(t) }, &mut y, t, t + h).unwrap_or_else(|e| panic!("t = {t}: {e}"));
        assert!(y.iter().all(|v| v.is_finite()));
        let mut x: [f64; N] = y.into();
        from_pairs(&mut x);
        out.push((t + h, SVector::from(x)));
    }
    out
}

/// The chassis alone, with no tire forces: states (v_x, v_y, r, phi, p, theta, q).
struct Chassis(Params);

fn chassis_rhs<T: vehicle_fmu::physics::scalar::Real>(p: &Params, y: &[T; 7]) -> [T; 7] {
    let z = T::from(0.0);
    let f = FrameForces { f_x: z, f_y: z, m_z: z };
    let a = chassis_accelerations(p, y[0], y[1], y[2], y[3], y[4], y[5], y[6], &f).unwrap();
    [a[0], a[1], a[2], y[4], a[4], y[6], a[3]]
}

impl OdeSystem<7> for Chassis {
    fn rhs(&self, _t: f64, y: &SVector<f64, 7>) -> SVector<f64, 7> {
        SVector::from(chassis_rhs(&self.0, &(*y).into()))
    }
    fn jacobian(&self, _t: f64, y: &SVector<f64, 7>) -> (SVector<f64, 7>, SMatrix<f64, 7, 7>) {
        num_dual::jacobian(|x: SVector<DualSVec64<7>, 7>| SVector::from(chassis_rhs(&self.0, &x.into())), y)
    }
}

fn chassis_run(p: Params, y0: [f64; 7], t_end: f64, h: f64) -> Vec<(f64, SVector<f64, 7>)> {
    let mut ig = Rodas4::<7> { rtol: 1e-11, atol: SVector::repeat(1e-12), ..Default::default() };
    let mut y = SVector::from(y0);
    let mut out = vec![(0.0, y)];
    for k in 0..(t_end / h).round() as usize {
        ig.integrate(&Chassis(p), &mut y, k as f64 * h, (k + 1) as f64 * h).unwrap();
        out.push(((k + 1) as f64 * h, y));
    }
    out
}

fn full_state(y: &SVector<f64, 7>) -> [f64; N] {
    let mut x = [0.0; N];
    x[..7].copy_from_slice(y.as_slice());
    x
}

#[test]
fn without_tires_and_dampers_the_chassis_conserves_energy() {
    // A tumbling start: large angles and all rates nonzero exercise every term of
    // b_G, alpha_0 and the inertia; any error in them shows up as energy drift.
    let p = Params { d_phi: 0.0, d_theta: 0.0, ..Default::default() };
    let y0 = [5.0, -1.0, 0.8, 0.15, 0.6, -0.1, -0.4];
    let trace = chassis_run(p, y0, 5.0, 0.01);
    let e0 = chassis_energy(&p, &full_state(&trace[0].1));
    let drift = trace.iter().map(|(_, y)| (chassis_energy(&p, &full_state(y)) - e0).abs()).fold(0.0, f64::max);
    // Integration error at rtol 1e-11 over 500 steps: well below 1e-8 of the energy.
    assert!(drift < 1e-8 * e0, "energy drift {drift:e} of {e0}");
    // ... and the motion is far from trivial.
    let max_phi = trace.iter().map(|(_, y)| y[3].abs()).fold(0.0, f64::max);
    assert!(max_phi > 0.1);
}

/// Period and damping ratio of a decaying oscillation from its successive maxima.
fn period_and_damping(t: &[f64], x: &[f64]) -> (f64, f64) {
    let mut peaks = Vec::new();
    for i in 1..x.len() - 1 {
        if x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0 {
            // Parabolic refinement of the peak time and value.
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            let dt = t[1] - t[0];
            peaks.push((t[i] + d * dt, b - 0.25 * (a - c) * d));
        }
    }
    assert!(peaks.len() >= 3, "too few peaks");
    let period = (peaks[2].0 - peaks[0].0) / 2.0;
    let delta = (peaks[0].1 / peaks[1].1).ln();
    let zeta = delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt();
    (period, zeta)
}

#[test]
fn free_roll_and_pitch_decay_match_the_linearised_values() {
    // Without tires the ground point O slides freely, so the CG stays put horizontally
    // and the body turns about its CG: linearised
    //   I_xx phi'' + D_phi phi' + (K_phi - m g h) phi = 0   (and likewise for pitch),
    // omega_n = sqrt((K - m g h)/I), zeta = D / (2 sqrt((K - m g h) I)).
    let p = Params::default();
    let mgh = p.m * p.g * p.h;
    for (axis, k, d, i, y0) in [
        ("roll", p.k_phi, p.d_phi, p.i_xx, [0.0, 0.0, 0.0, 0.002, 0.0, 0.0, 0.0]),
        ("pitch", p.k_theta, p.d_theta, p.i_yy, [0.0, 0.0, 0.0, 0.0, 0.0, 0.002, 0.0]),
    ] {
        let trace = chassis_run(p, y0, 3.0, 0.0005);
        let t: Vec<f64> = trace.iter().map(|(t, _)| *t).collect();
        let idx = if axis == "roll" { 3 } else { 5 };
        let x: Vec<f64> = trace.iter().map(|(_, y)| y[idx]).collect();
        let (period, zeta) = period_and_damping(&t, &x);
        let wn = ((k - mgh) / i).sqrt();
        let zeta_exact = d / (2.0 * ((k - mgh) * i).sqrt());
        let period_exact = 2.0 * std::f64::consts::PI / (wn * (1.0 - zeta_exact * zeta_exact).sqrt());
        eprintln!("{axis}: period {period:.6} s vs {period_exact:.6} s, zeta {zeta:.6} vs {zeta_exact:.6}");
        // 2 mrad amplitude: nonlinear terms O(angle^2) ~ 4e-6; peak refinement ~1e-5.
        assert!((period / period_exact - 1.0).abs() < 1e-3, "{axis}: {period} vs {period_exact}");
        assert!((zeta / zeta_exact - 1.0).abs() < 1e-3, "{axis}: {zeta} vs {zeta_exact}");
    }
}

fn steer(delta: f64) -> Inputs {
    Inputs { delta: [delta, delta, 0.0, 0.0], ..Default::default() }
}

#[test]
fn steady_cornering_roll_matches_the_closed_form() {
    // Roll equation at steady state, to first order in phi:
    //   -m h a_y = -K_phi phi + m g h phi  =>  phi = m a_y h / (K_phi - m g h)
    // where a_y is the lateral CG acceleration; omitted terms are O(r^2 I/K) ~ 1e-3.
    let p = Params::default();
    let x0 = dt::initial_state(&p, &steer(0.03), 20.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
    // Hold the speed with rear drive torque against drag and rolling resistance.
    let u = |_t: f64| Inputs { delta: [0.03, 0.03, 0.0, 0.0], tau_drive: [0.0, 0.0, 60.0, 60.0], ..Default::default() };
    let trace = run(p, &u, x0, 6.0, 1e-8);
    let x: [f64; N] = trace.last().unwrap().1.into();
    let (_, d) = dt::rhs(&p, &u(0.0), &x);
    let phi_pred = p.m * d.a_y * p.h / (p.k_phi - p.m * p.g * p.h);
    eprintln!("roll {:.6} rad vs closed form {phi_pred:.6} (a_y = {:.3})", x[s::PHI], d.a_y);
    assert!(d.a_y > 3.0, "a real corner: a_y = {}", d.a_y);
    assert!((x[s::PHI] / phi_pred - 1.0).abs() < 0.01);
}

#[test]
fn pitch_under_constant_deceleration_matches_the_closed_form() {
    // Pitch equation, quasi-steady: m h a_x = -K_theta theta + m g h theta.
    let p = Params::default();
    let u = |_t: f64| Inputs { tau_brake: [500.0, 500.0, 300.0, 300.0], ..Default::default() };
    let x0 = dt::initial_state(&p, &u(0.0), 25.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
    let trace = run(p, &u, x0, 2.0, 1e-8);
    let x: [f64; N] = trace.last().unwrap().1.into();
    let (_, d) = dt::rhs(&p, &u(0.0), &x);
    let theta_pred = -p.m * d.a_x * p.h / (p.k_theta - p.m * p.g * p.h);
    eprintln!("pitch {:.6} rad vs closed form {theta_pred:.6} (a_x = {:.3})", x[s::THETA], d.a_x);
    assert!(d.a_x < -2.0);
    assert!((x[s::THETA] / theta_pred - 1.0).abs() < 0.01);
}

#[test]
fn symmetric_straight_driving_and_braking_keep_lateral_motion_exactly_zero() {
    let p = Params::default();
    for u in [
        Inputs { tau_drive: [100.0, 100.0, 300.0, 300.0], ..Default::default() },
        Inputs { tau_brake: [900.0, 900.0, 600.0, 600.0], ..Default::default() },
    ] {
        let x0 = dt::initial_state(&p, &u, 20.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
        for (t, x) in run(p, &move |_t| u, x0, 2.0, 1e-6) {
            for i in [s::R, s::VY, s::PHI, s::P, s::PSI, s::Y] {
                assert_eq!(x[i], 0.0, "t = {t}: state {i}");
            }
        }
    }
}

#[test]
fn mirrored_steering_gives_mirrored_motion() {
    let p = Params::default();
    let u = |t: f64| steer(0.04 * (3.0 * t).sin());
    let um = |t: f64| steer(-0.04 * (3.0 * t).sin());
    let x0 = dt::initial_state(&p, &u(0.0), 20.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
    let a = run(p, &u, x0, 3.0, 1e-8);
    let b = run(p, &um, x0, 3.0, 1e-8);
    let flip = [s::VY, s::R, s::PHI, s::P, s::PSI, s::Y];
    for ((t, xa), (_, xb)) in a.iter().zip(&b) {
        for i in 0..N {
            let j = match i {
                7 => 8,
                8 => 7,
                9 => 10,
                10 => 9,
                _ => i,
            };
            let sign = if flip.contains(&i) { -1.0 } else { 1.0 };
            // Sums over the wheels run in mirrored order: rounding, then 1e-8 control.
            assert!(
                (xa[i] - sign * xb[j]).abs() <= 1e-9 * (1.0 + xa[i].abs()),
                "t = {t}, state {i}: {} vs {}",
                xa[i],
                xb[j]
            );
        }
    }
}

#[test]
fn with_no_height_and_no_track_it_is_the_single_track_model() {
    // h = 0 removes roll and pitch; w = 0 puts both wheels of an axle at its centre. Two
    // half-load wheels with the Magic Formula (force proportional to load) give the axle
    // force of the single-track model if each has half the spin inertia and, since the
    // report's rolling resistance is an angular deceleration k F_z, twice the k.
    let mut p = Params {
        h: 0.0,
        w_f: 0.0,
        w_r: 0.0,
        k_phi: 1.0,
        k_theta: 1.0,
        combined_slip: CombinedSlip::TractionEllipse,
        tire_model: TireModel::MagicFormula,
        ..Default::default()
    };
    p.spin.i_w = 0.5;
    p.spin.k_roll = 0.02;
    let sp = st::Params::default();
    let delta = |t: f64| 0.04 * (std::f64::consts::PI * t).sin();
    let u = |t: f64| steer(delta(t));
    let x0 = dt::initial_state(&p, &u(0.0), 20.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
    let a = run(p, &u, x0, 6.0, 1e-8);
    // The single-track model at the same tolerance.
    let su = |t: f64| st::Inputs { delta_f: delta(t), mu: 1.0, ..Default::default() };
    let mut ig = Rodas4::<8> { rtol: 1e-8, atol: SVector::repeat(1e-8), ..Default::default() };
    let mut x = SVector::from(st::initial_state(&sp, &su(0.0), 20.0, 0.0, 0.0, [0.0; 3]));
    let mut worst = [0.0f64; 3];
    let (mut range_b, mut range_r) = (0.0f64, 0.0f64);
    for (k, (_, xd)) in a.iter().enumerate() {
        let t = k as f64 * 0.01;
        let sys = vehicle_fmu::models::single_track::System { p: sp, u: su(t) };
        ig.integrate(&sys, &mut x, t, t + 0.01).unwrap();
        let (v_s, b_s) = (x[0].hypot(x[1]), x[1].atan2(x[0]));
        let (v_d, b_d) = (xd[s::VX].hypot(xd[s::VY]), xd[s::VY].atan2(xd[s::VX]));
        worst[0] = worst[0].max((v_s - v_d).abs() / v_s);
        worst[1] = worst[1].max((b_s - b_d).abs());
        worst[2] = worst[2].max((x[2] - xd[s::R]).abs());
        range_b = range_b.max(b_s.abs());
        range_r = range_r.max(x[2].abs());
    }
    let rel = [worst[0], worst[1] / range_b, worst[2] / range_r];
    eprintln!("single-track limit: v {:.2e}, beta {:.2e}, r {:.2e} (of peak)", rel[0], rel[1], rel[2]);
    assert!(rel.iter().all(|&e| e < 0.01), "{rel:?}");
}

#[test]
fn every_tire_and_combined_slip_model_brakes_in_a_turn_within_friction() {
    let models = [TireModel::MagicFormula, TireModel::Hsri];
    let methods = [
        CombinedSlip::None,
        CombinedSlip::FrictionEllipse,
        CombinedSlip::WeightingFunctions,
        CombinedSlip::TractionEllipse,
    ];
    for model in models {
        for method in methods {
            let p = Params { tire_model: model, combined_slip: method, ..Default::default() };
            let u = |t: f64| {
                let b = if t > 0.5 { 1200.0 } else { 0.0 };
                Inputs {
                    delta: [0.06, 0.06, 0.0, 0.0],
                    tau_brake: [b, b, 0.6 * b, 0.6 * b],
                    mu: [0.9; 4],
                    ..Default::default()
                }
            };
            let x0 = dt::initial_state(&p, &u(0.0), 20.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
            let mut worst: f64 = 0.0;
            for (_, x) in run(p, &u, x0, 3.0, 1e-6) {
                let xa: [f64; N] = x.into();
                let (_, d) = dt::rhs(&p, &u(1.0), &xa);
                for w in &d.wheels {
                    assert!(w.f_x.is_finite() && w.f_y.is_finite());
                    if w.f_z > 0.0 {
                        worst = worst.max(w.f_x.hypot(w.f_y) / (0.9 * w.f_z));
                    }
                }
            }
            eprintln!("{model:?} + {method:?}: max |F| / (mu F_z) = {worst:.6}");
            let bounded = !matches!(
                (model, method),
                (TireModel::MagicFormula, CombinedSlip::None) | (_, CombinedSlip::WeightingFunctions)
            );
            if bounded {
                assert!(worst <= 1.0 + 1e-9, "{model:?} + {method:?}: {worst}");
            } else {
                // Pure slip and the weighting functions do not bound the resultant: the
                // README documents the overshoot (at most sqrt(2) for pure slip).
                assert!(worst <= 2f64.sqrt() + 1e-9, "{model:?} + {method:?}: {worst}");
            }
        }
    }
}

#[test]
fn split_mu_braking_yaws_towards_the_high_mu_side() {
    // mu 1.0 on the left, 0.2 on the right: the left brakes pull harder, so the car
    // yaws left, i.e. r > 0 and psi > 0 (z up, y left).
    let p = Params::default();
    let u =
        |_t: f64| Inputs { tau_brake: [1200.0, 1200.0, 700.0, 700.0], mu: [1.0, 0.2, 1.0, 0.2], ..Default::default() };
    let x0 = dt::initial_state(&p, &u(0.0), 20.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
    let trace = run(p, &u, x0, 1.0, 1e-6);
    let x = trace.last().unwrap().1;
    assert!(x[s::R] > 0.01 && x[s::PSI] > 0.0, "r = {}, psi = {}", x[s::R], x[s::PSI]);
}

#[test]
fn a_singular_mass_matrix_is_reported_not_solved() {
    // With h = 0 and I_xx = 0 nothing resists roll: the roll row of M is zero. The solve
    // says so (None), the right-hand side turns NaN, and the FMU then fails the step
    // with a message; valid parameters (I_xx > 0) never get here.
    let p = Params { h: 0.0, i_xx: 0.0, ..Default::default() };
    let z = FrameForces { f_x: 0.0, f_y: 0.0, m_z: 0.0 };
    assert!(chassis_accelerations(&p, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, &z).is_none());
    let x = dt::initial_state(&p, &Inputs::default(), 20.0, 0.0, 0.0, [0.0; 3], [0.0; 4]);
    let (f, _) = dt::rhs(&p, &Inputs::default(), &x);
    assert!(f[s::VX].is_nan());
    assert!(p.validate().unwrap_err().contains("I_xx = 0"));
}
