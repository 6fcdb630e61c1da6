//! Integrator work on the benchmark's manoeuvre (benches/sine_steer.rs: 10 s of 0.5 Hz,
//! 2 deg sine steer at 20 m/s in 10 ms communication steps) through the C ABI, pinned: at
//! the default tolerance the exponential integrator does all of it with one Jacobian per
//! communication step; at 1e-10 RODAS4 does, without a rejected first step per call.

mod common;

use common::*;
use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::integrator::Stats;
use vehicle_fmu::models::single_track::md::vr;

const CALLS: u64 = 1000;

fn sine_steer(tolerance: Option<f64>) -> Stats {
    let host = Host::new();
    let c = host.ready(CS, &[], tolerance);
    for k in 0..CALLS {
        let t = k as f64 * 0.01;
        set(&host, c, vr::DELTA_F, 2f64.to_radians() * (std::f64::consts::PI * t).sin());
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0, "{}", host.last());
    }
    let s = stats(c);
    unsafe { fmi2FreeInstance(c) };
    s
}

#[test]
fn default_tolerance_runs_the_exponential_integrator_alone() {
    let s = sine_steer(None);
    // Measured 1,275 steps and 7 rejected (README, `cargo bench --bench sine_steer`): one
    // step per call, two where the proposal falls below 10 ms; the wheel-speed rows alone
    // as the linear part needed 2,576, RODAS4 5,041 for the same bound.
    assert!((1150..=1400).contains(&s.steps), "{s:?}");
    assert!(s.rejected * 100 <= s.steps, "more than 1 % rejected: {s:?}");
    assert_eq!((s.fallbacks, s.lu), (0, 0), "RODAS4 did some of the work: {s:?}");
    // One Jacobian (for A) per call; 3 right-hand sides per attempt and one more after
    // each accepted step that is not the last of its call.
    assert_eq!(s.jac_evals, CALLS, "{s:?}");
    assert_eq!(s.rhs_evals, 3 * (s.steps + s.rejected) + (s.steps - CALLS), "{s:?}");
}

#[test]
fn tight_tolerance_runs_rodas4_with_few_rejected_steps() {
    let s = sine_steer(Some(1e-10));
    assert_eq!(s.fallbacks, 0, "{s:?}");
    assert!(s.rejected * 25 <= s.steps, "more than 4 % rejected: {s:?}");
    // Every attempt costs 5 right-hand sides and an LU; the Jacobian is evaluated once per
    // point the integrator starts from, i.e. once per accepted step.
    assert_eq!(s.rhs_evals, 5 * (s.steps + s.rejected), "{s:?}");
    assert_eq!(s.lu, s.steps + s.rejected, "{s:?}");
    assert_eq!(s.jac_evals, s.steps, "{s:?}");
}

/// A held 2 deg steer from 20 m/s (the step steer after its step), `calls` communication
/// steps of `h_ns` nanoseconds from call `from`, on instance `c`, with time kept as libcosim
/// keeps it: in integer nanoseconds, the step size passed as `t(k+1) - t(k)` in doubles
/// (not exactly `h_ns * 1e-9`). The yaw rate after each.
fn held_steer(host: &Host, c: vehicle_fmu::fmi::types::Fmi2Component, from: u64, calls: u64, h_ns: u64) -> Vec<f64> {
    let seconds = |k: u64| (k * h_ns) as f64 * 1e-9;
    let mut r = Vec::new();
    for k in from..from + calls {
        set(host, c, vr::DELTA_F, 2f64.to_radians());
        assert_eq!(unsafe { fmi2DoStep(c, seconds(k), seconds(k + 1) - seconds(k), 1) }, 0, "{}", host.last());
        r.push(get(c, vr::R));
    }
    r
}

#[test]
fn held_inputs_keep_the_linear_part_within_its_drift_and_a_restored_state_continues_bit_for_bit() {
    use vehicle_fmu::fmi::types::Fmi2Byte;
    // Inputs held, 1 ms steps: every call takes the Jacobian at its start (the drift
    // check), and its split and phi functions are made anew only where the kept ones have
    // drifted past Etdrk4::max_drift: measured 172 linear parts in 2,000 calls (with
    // max_drift 0, 2,000; at 10 ms steps the drift of one call, about 0.1, is past the
    // bound, and 191 of 202).
    let host = Host::new();
    let c = host.ready(CS, &[], None);
    let (h_ns, calls) = (1_000_000, 2000);
    held_steer(&host, c, 0, calls, h_ns);
    let s = stats(c);
    assert!(s.jac_evals >= calls && s.linear_parts * 5 < calls, "{s:?}");
    assert_eq!(s.fallbacks, 0, "{s:?}");
    // The kept linearization is part of the FMU state: serialize, go on, restore the blob
    // into a fresh instance, go on the same way: the same numbers, bit for bit.
    let mut st: vehicle_fmu::fmi::types::Fmi2FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut st) }, 0);
    let mut n = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(c, st, &mut n) }, 0);
    let mut blob = vec![0u8; n];
    assert_eq!(unsafe { fmi2SerializeFMUstate(c, st, blob.as_mut_ptr() as *mut Fmi2Byte, n) }, 0);
    let first = held_steer(&host, c, calls, 500, h_ns);
    let s2 = stats(c);
    // The continuation keeps its linear parts and their phi functions (the last step of a
    // call takes the kept step size where the master's h differs from it by rounding).
    assert!((s2.linear_parts - s.linear_parts) * 5 < 500, "the continuation made a linear part per call: {s2:?}");
    assert!((s2.phi_sets - s.phi_sets) * 5 < 500, "the continuation made phi functions per call: {s2:?}");
    let d = host.ready(CS, &[], None);
    let mut sd: vehicle_fmu::fmi::types::Fmi2FmuState = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(d, blob.as_ptr() as *const Fmi2Byte, n, &mut sd) },
        0,
        "{}",
        host.last()
    );
    assert_eq!(unsafe { fmi2SetFMUstate(d, sd) }, 0, "{}", host.last());
    let second = held_steer(&host, d, calls, 500, h_ns);
    assert_eq!(
        first.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        second.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    unsafe { fmi2FreeInstance(c) };
    unsafe { fmi2FreeInstance(d) };
}

#[test]
fn a_step_size_that_differs_by_rounding_changes_no_decision() {
    // fmpy passes h = 0.001 at every point; libcosim keeps time in integer nanoseconds and
    // passes t(k+1) - t(k) in doubles, which differs from 0.001 in its last bits. The kept
    // linear part's use depends on its drift, not on the bits of h, and a last step that
    // differs from the kept step size by rounding takes that size: the same work, phi
    // functions included (measured 672 sets in both runs; 1,850 with the rounded h where the
    // last step keeps its own size), and the same trajectory up to rounding (the old rule,
    // reuse only where h was exactly the previous call's, set libcosim and fmpy 1.2e-6 of
    // a signal's range apart).
    let host = Host::new();
    let run = |rounded: bool| {
        let c = host.ready(CS, &[], None);
        let mut yaw = Vec::new();
        for k in 0..3000u64 {
            let t = k as f64 * 1e-3;
            let h = if rounded { ((k + 1) * 1_000_000) as f64 * 1e-9 - (k * 1_000_000) as f64 * 1e-9 } else { 1e-3 };
            set(&host, c, vr::DELTA_F, 2f64.to_radians() * (std::f64::consts::PI * t).sin());
            assert_eq!(unsafe { fmi2DoStep(c, t, h, 1) }, 0, "{}", host.last());
            yaw.push(get(c, vr::R));
        }
        let s = stats(c);
        unsafe { fmi2FreeInstance(c) };
        (s, yaw)
    };
    let (exact, r_exact) = run(false);
    let (rounded, r_rounded) = run(true);
    assert_eq!(exact, rounded);
    assert!(exact.linear_parts * 2 < 3000, "the kept linear part hardly served: {exact:?}");
    let range = r_exact.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let worst = r_exact.iter().zip(&r_rounded).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst <= 1e-12 * range, "{worst:e} of {range:e}");
}
