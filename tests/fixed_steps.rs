//! The fixed-step real-time mode of co-simulation (issue 16, point 7): the Integer
//! parameter `fixed_steps` = n >= 1 makes every fmi2DoStep exactly n ETDRK4 steps with one
//! linearization and no error control or fallback, a constant work per call; 0, the
//! default, leaves the error-controlled integration as it was.

mod common;

use common::*;
use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::types::{Fmi2Byte, Fmi2Component, Fmi2FmuState};
use vehicle_fmu::integrator::Stats;
use vehicle_fmu::models::double_track::md as dt;
use vehicle_fmu::models::single_track::md::{self, vr};

/// The work of one fixed-step call of `n` steps: one Jacobian with its linear part and phi
/// functions, 3 stage right-hand sides per step and one between steps.
fn fixed_work(n: u64) -> Stats {
    Stats { steps: n, jac_evals: 1, linear_parts: 1, phi_sets: 1, rhs_evals: 3 * n + (n - 1), ..Stats::default() }
}

/// An initialized co-simulation instance of the model `guid` with `fixed_steps` set (None:
/// left at its start value) at `tolerance`.
fn ready(host: &Host, guid: &str, fixed_vr: u32, fixed: Option<i32>, tolerance: Option<f64>) -> Fmi2Component {
    let c = host.instantiate_model(CS, guid);
    let (def, tol) = (tolerance.is_some() as i32, tolerance.unwrap_or(0.0));
    assert_eq!(unsafe { fmi2SetupExperiment(c, def, tol, 0.0, 0, 0.0) }, 0);
    if let Some(n) = fixed {
        assert_eq!(unsafe { fmi2SetInteger(c, &fixed_vr, 1, &n) }, 0, "{}", host.last());
    }
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, 0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, 0, "{}", host.last());
    c
}

/// `calls` communication steps of `h` of the sine steer from `from` (2 deg, 0.5 Hz; the
/// front wheels of DoubleTrack), each call's work and the yaw rate after it.
fn sine(host: &Host, c: Fmi2Component, steer: &[u32], r: u32, from: u64, calls: u64, h: f64) -> Vec<(Stats, f64)> {
    let mut out = Vec::new();
    let mut before = stats(c);
    for k in from..from + calls {
        let t = k as f64 * h;
        for &s in steer {
            set(host, c, s, 2f64.to_radians() * (std::f64::consts::PI * t).sin());
        }
        assert_eq!(unsafe { fmi2DoStep(c, t, h, 1) }, 0, "{}", host.last());
        let now = stats(c);
        let d = Stats {
            steps: now.steps - before.steps,
            rejected: now.rejected - before.rejected,
            rhs_evals: now.rhs_evals - before.rhs_evals,
            jac_evals: now.jac_evals - before.jac_evals,
            lu: now.lu - before.lu,
            time_derivative_evals: 0,
            linear_parts: now.linear_parts - before.linear_parts,
            phi_sets: now.phi_sets - before.phi_sets,
            fallbacks: now.fallbacks - before.fallbacks,
        };
        out.push((d, get(c, r)));
        before = now;
    }
    out
}

#[test]
fn the_default_is_error_control_and_fixed_steps_pin_the_work_of_every_call() {
    let fixed_vr = md::vr::FIXED_STEPS;
    let start = md::VARIABLES.iter().find(|v| v.name == "fixed_steps").and_then(|v| v.start);
    assert_eq!(start, Some(0.0), "fixed_steps starts at 0, error control");
    let host = Host::new();
    // The default and fixed_steps = 0 set explicitly: the same run, bit for bit, under error
    // control (more than one step in some calls, a Jacobian kept across none of the sine's
    // calls since its input changes at every one).
    let a = ready(&host, md::GUID, fixed_vr, None, None);
    let b = ready(&host, md::GUID, fixed_vr, Some(0), None);
    let (ra, rb) =
        (sine(&host, a, &[vr::DELTA_F], vr::R, 0, 300, 0.01), sine(&host, b, &[vr::DELTA_F], vr::R, 0, 300, 0.01));
    assert_eq!(
        ra.iter().map(|x| x.1.to_bits()).collect::<Vec<_>>(),
        rb.iter().map(|x| x.1.to_bits()).collect::<Vec<_>>()
    );
    assert!(ra.iter().any(|(s, _)| s.steps + s.rejected > 1), "error control takes more than one step somewhere");
    // n = 1, 2, 4 at 10 ms and 1 ms, and at a tolerance below ETDRK4's (1e-10, where error
    // control runs RODAS4): every call exactly n steps, none rejected, one Jacobian, 3 n
    // stage right-hand sides and n - 1 more between the steps, no LU, no fallback.
    for n in [1i32, 2, 4] {
        for (h, tolerance) in [(0.01, None), (0.001, None), (0.01, Some(1e-10))] {
            let c = ready(&host, md::GUID, fixed_vr, Some(n), tolerance);
            let n = n as u64;
            for (k, (s, r)) in sine(&host, c, &[vr::DELTA_F], vr::R, 0, 200, h).into_iter().enumerate() {
                assert_eq!(s, fixed_work(n), "n = {n}, h = {h}, call {k}");
                assert!(r.is_finite());
            }
            unsafe { fmi2FreeInstance(c) };
        }
    }
    unsafe { fmi2FreeInstance(a) };
    unsafe { fmi2FreeInstance(b) };
}

#[test]
fn double_track_takes_the_same_fixed_work_per_call() {
    let host = Host::new();
    for n in [1i32, 3] {
        let c = ready(&host, dt::GUID, dt::vr::FIXED_STEPS, Some(n), None);
        let steer = [dt::vr::DELTA_FL, dt::vr::DELTA_FR];
        for (s, r) in sine(&host, c, &steer, dt::vr::R, 0, 100, 0.01) {
            let n = n as u64;
            assert_eq!(s, fixed_work(n));
            assert!(r.is_finite());
        }
        unsafe { fmi2FreeInstance(c) };
    }
}

#[test]
fn fixed_steps_out_of_range_are_refused_and_a_restored_state_continues_bit_for_bit() {
    let host = Host::new();
    // Outside [0, 1000]: refused at fmi2ExitInitializationMode, naming the parameter.
    for bad in [-1i32, 1001] {
        let c = host.instantiate_model(CS, md::GUID);
        assert_eq!(unsafe { fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) }, 0);
        let r = unsafe { fmi2SetInteger(c, &vr::FIXED_STEPS, 1, &bad) };
        let refused = r != 0 || {
            assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, 0);
            (unsafe { fmi2ExitInitializationMode(c) }) != 0
        };
        assert!(refused && host.last().contains("fixed_steps"), "{bad}: {}", host.last());
        unsafe { fmi2FreeInstance(c) };
    }
    // 1,000 steps of a 2e-12 s call are below the time's resolution (16 eps of 1 s): the
    // call fails, nothing falls back, and the state before it is kept; the next call goes on.
    let c = ready(&host, md::GUID, vr::FIXED_STEPS, Some(1000), None);
    set(&host, c, vr::DELTA_F, 0.03);
    let before = get_all(c, &[vr::V_X, vr::R, vr::OMEGA_F]);
    assert_ne!(unsafe { fmi2DoStep(c, 0.0, 2e-12, 1) }, 0);
    assert!(host.last().contains("fixed-step mode"), "{}", host.last());
    assert_eq!(get_all(c, &[vr::V_X, vr::R, vr::OMEGA_F]), before);
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.01, 1) }, 0, "{}", host.last());
    assert_eq!(stats(c).steps, 1000);
    unsafe { fmi2FreeInstance(c) };
    // The setting is part of the FMU state: a restored instance (fixed_steps left at 0
    // before the restore) continues in the fixed-step mode, bit for bit.
    let c = ready(&host, md::GUID, vr::FIXED_STEPS, Some(2), None);
    sine(&host, c, &[vr::DELTA_F], vr::R, 0, 50, 0.01);
    let mut st: Fmi2FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut st) }, 0);
    let mut n = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(c, st, &mut n) }, 0);
    let mut blob = vec![0u8; n];
    assert_eq!(unsafe { fmi2SerializeFMUstate(c, st, blob.as_mut_ptr() as *mut Fmi2Byte, n) }, 0);
    let first = sine(&host, c, &[vr::DELTA_F], vr::R, 50, 50, 0.01);
    let d = ready(&host, md::GUID, vr::FIXED_STEPS, None, None);
    let mut sd: Fmi2FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(d, blob.as_ptr() as *const Fmi2Byte, n, &mut sd) }, 0);
    assert_eq!(unsafe { fmi2SetFMUstate(d, sd) }, 0, "{}", host.last());
    let second = sine(&host, d, &[vr::DELTA_F], vr::R, 50, 50, 0.01);
    assert!(second.iter().all(|(s, _)| s.steps == 2 && s.jac_evals == 1));
    assert_eq!(
        first.iter().map(|x| x.1.to_bits()).collect::<Vec<_>>(),
        second.iter().map(|x| x.1.to_bits()).collect::<Vec<_>>()
    );
    unsafe { fmi2FreeInstance(c) };
    unsafe { fmi2FreeInstance(d) };
}
