//! Integrator work on the benchmark's manoeuvre (benches/sine_steer.rs: 10 s of 0.5 Hz,
//! 2 deg sine steer at 20 m/s in 10 ms communication steps) through the C ABI, pinned:
//! a held input that jumps at every communication point must not cost a rejected first
//! step per call.

mod common;

use common::*;
use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::instance::Instance;
use vehicle_fmu::models::single_track::md::vr;

#[test]
fn sine_steer_takes_few_rejected_steps() {
    let host = Host::new();
    let c = host.ready(CS, &[], None);
    for k in 0..1000 {
        let t = k as f64 * 0.01;
        set(&host, c, vr::DELTA_F, 2f64.to_radians() * (std::f64::consts::PI * t).sin());
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0, "{}", host.last());
    }
    // SAFETY: the component is this library's `Instance`, alive until freed below.
    let s = unsafe { &*(c as *const Instance) }.stats();
    unsafe { fmi2FreeInstance(c) };
    // Measured 5,041 steps and 79 rejected (README, `cargo bench --bench sine_steer`);
    // starting each call from the last step's proposal instead took 4,887 steps and
    // 3,396 rejected.
    assert!((4800..=5300).contains(&s.steps), "{s:?}");
    assert!(s.rejected * 25 <= s.steps, "more than 4 % rejected: {s:?}");
    // Every attempt costs 5 right-hand sides and an LU; the Jacobian is evaluated once per
    // point the integrator starts from, i.e. once per accepted step.
    assert_eq!(s.rhs_evals, 5 * (s.steps + s.rejected), "{s:?}");
    assert_eq!(s.lu, s.steps + s.rejected, "{s:?}");
    assert_eq!(s.jac_evals, s.steps, "{s:?}");
}
