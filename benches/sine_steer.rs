//! Cost of the reference manoeuvre through the C ABI: 10 s of 0.5 Hz, 2 deg sine
//! steer at 20 m/s in 10 ms communication steps (fmi2SetReal, fmi2DoStep, fmi2GetReal of
//! the yaw rate per step; and, as a Simulink block would, of every output), against the same manoeuvre integrated by explicit RK4 at the largest fixed step
//! that is stable for the wheel-slip mode, measured side by side in one run; and the same
//! manoeuvre through DoubleTrack.fmu.
//!
//! Run: `cargo bench --bench sine_steer`. Reports CPU time per manoeuvre (process CPU
//! clock, median of repetitions) and the ratio. With the argument `once` it runs the
//! SingleTrack manoeuvre once at the default tolerance and prints its work (`once-double`:
//! the DoubleTrack manoeuvre), for repeatable instruction counts: `valgrind --tool=callgrind <the binary that cargo bench --bench
//! sine_steer --no-run names> once`, then `callgrind_annotate --inclusive=yes` on its output.

use std::ffi::{c_void, CString};

use nalgebra::SVector;
use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::instance::Instance;
use vehicle_fmu::fmi::types::*;
use vehicle_fmu::fmi::variables::Causality;
use vehicle_fmu::integrator::Stats;
use vehicle_fmu::models::double_track::md as dt;
use vehicle_fmu::models::single_track::md::{self, vr};
use vehicle_fmu::models::single_track::System;
use vehicle_fmu::physics::single_track::{initial_state, Inputs, Params, N};

unsafe extern "C" fn quiet(_: *mut c_void, _: Fmi2String, _: i32, _: Fmi2String, _: Fmi2String, _: Fmi2String) {}

fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn steer(t: f64) -> f64 {
    2f64.to_radians() * (std::f64::consts::PI * t).sin()
}

/// One manoeuvre through the C ABI, the steer set on every value reference of `steer`,
/// at the FMU's default tolerance or at `tolerance`, reading `r_vr` and every value
/// reference of `read` after each step; returns the final yaw rate (value reference
/// `r_vr`) and the integrator's work.
fn fmu_run(
    cb: &Fmi2CallbackFunctions,
    guid: &CString,
    steer_vrs: &[u32],
    r_vr: u32,
    read: &[u32],
    tolerance: Option<f64>,
) -> (f64, Stats) {
    let c = unsafe { fmi2Instantiate(c"bench".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), cb, 0, 0) };
    unsafe { fmi2SetupExperiment(c, tolerance.is_some() as i32, tolerance.unwrap_or(0.0), 0.0, 0, 0.0) };
    unsafe { fmi2EnterInitializationMode(c) };
    unsafe { fmi2ExitInitializationMode(c) };
    let mut r = 0.0;
    for k in 0..1000 {
        let t = k as f64 * 0.01;
        let d = [steer(t); 2];
        unsafe { fmi2SetReal(c, steer_vrs.as_ptr(), steer_vrs.len(), d.as_ptr()) };
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0);
        unsafe { fmi2GetReal(c, &r_vr, 1, &mut r) };
        if !read.is_empty() {
            let mut out = [0.0; 64];
            assert_eq!(unsafe { fmi2GetReal(c, read.as_ptr(), read.len(), out.as_mut_ptr()) }, 0);
        }
    }
    // SAFETY: the component is this library's `Instance`, alive until freed below.
    let stats = unsafe { with_instance(c, Instance::stats) }.expect("a live instance");
    unsafe { fmi2FreeInstance(c) };
    (r, stats)
}

/// The same manoeuvre with classical RK4 at a fixed step `h` (no error control).
fn rk4_run(h: f64) -> f64 {
    let p = Params::default();
    let mut x = SVector::from(initial_state(&p, &Inputs { mu: 1.0, ..Default::default() }, 20.0, 0.0, 0.0, [0.0; 3]));
    let sub = (0.01 / h).round() as usize;
    for k in 0..1000 {
        let t = k as f64 * 0.01;
        let sys = System { p, u: Inputs { delta_f: steer(t), mu: 1.0, ..Default::default() } };
        for _ in 0..sub {
            let k1 = sys.rhs(&x);
            let k2 = sys.rhs(&(x + k1 * (h / 2.0)));
            let k3 = sys.rhs(&(x + k2 * (h / 2.0)));
            let k4 = sys.rhs(&(x + k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
    }
    let _: [f64; N] = x.into();
    x[2]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let logger: Fmi2CallbackLogger = unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(*mut c_void, Fmi2String, i32, Fmi2String, Fmi2String, Fmi2String),
            Fmi2CallbackLogger,
        >(quiet)
    };
    let cb = Fmi2CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let guid = CString::new(md::GUID).unwrap();
    if std::env::args().any(|a| a == "once-double") {
        let guid_dt = CString::new(dt::GUID).unwrap();
        let (r, s) = fmu_run(&cb, &guid_dt, &[dt::vr::DELTA_FL, dt::vr::DELTA_FR], dt::vr::R, &[], None);
        println!(
            "DoubleTrack.fmu, default tolerance: final r = {r:.9}; {} steps, {} rejected, {} RHS, {} Jacobians",
            s.steps, s.rejected, s.rhs_evals, s.jac_evals
        );
        return;
    }
    if std::env::args().any(|a| a == "once") {
        let (r, s) = fmu_run(&cb, &guid, &[vr::DELTA_F], vr::R, &[], None);
        println!(
            "SingleTrack.fmu, default tolerance: final r = {r:.9}; {} steps, {} rejected, {} RHS, {} Jacobians",
            s.steps, s.rejected, s.rhs_evals, s.jac_evals
        );
        return;
    }
    let guid_dt = CString::new(dt::GUID).unwrap();
    // Every output of SingleTrack, as a Simulink block reads them after each step.
    let outputs: Vec<u32> = md::VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect();
    assert!(outputs.len() <= 64);
    // RK4 is stable for h |lambda| < 2.78: lambda = -17,400/20 -> h < 3.2 ms; 2 ms is the
    // largest step dividing 10 ms that keeps a margin.
    let rk4_h = 0.002;
    let reps = 31;
    let (mut t_fmu, mut t_rk4, mut t_dt) = (Vec::new(), Vec::new(), Vec::new());
    let (mut r_fmu, mut r_rk4, mut r_dt) = (0.0, 0.0, 0.0);
    let (mut stats, mut stats_dt, mut stats_loose) = (Stats::default(), Stats::default(), Stats::default());
    let (mut t_loose, mut t_all) = (Vec::new(), Vec::new());
    for _ in 0..reps {
        let t0 = cpu_seconds();
        (r_fmu, stats) = fmu_run(&cb, &guid, &[vr::DELTA_F], vr::R, &[], None);
        let t1 = cpu_seconds();
        r_rk4 = rk4_run(rk4_h);
        let t2 = cpu_seconds();
        (r_dt, stats_dt) = fmu_run(&cb, &guid_dt, &[dt::vr::DELTA_FL, dt::vr::DELTA_FR], dt::vr::R, &[], None);
        let t3 = cpu_seconds();
        (_, stats_loose) = fmu_run(&cb, &guid, &[vr::DELTA_F], vr::R, &[], Some(1e-4));
        let t4 = cpu_seconds();
        fmu_run(&cb, &guid, &[vr::DELTA_F], vr::R, &outputs, None);
        let t5 = cpu_seconds();
        t_loose.push(t4 - t3);
        t_all.push(t5 - t4);
        t_fmu.push(t1 - t0);
        t_rk4.push(t2 - t1);
        t_dt.push(t3 - t2);
    }
    let (a, b, d, l, all) = (median(t_fmu), median(t_rk4), median(t_dt), median(t_loose), median(t_all));
    println!("sine steer 10 s @ 10 ms, median of {reps} (CPU):");
    println!("  SingleTrack.fmu via C ABI, default tolerance: {:8.3} ms   final r = {r_fmu:.9}", a * 1e3);
    println!("  explicit RK4, fixed h = {} ms:     {:8.3} ms   final r = {r_rk4:.9}", rk4_h * 1e3, b * 1e3);
    println!("  ratio FMU / RK4 = {:.2}", a / b);
    println!(
        "  SingleTrack.fmu reading all {} outputs per step (each read after a step evaluates the outputs once): {:8.3} ms, ratio to RK4 {:.2}",
        outputs.len(),
        all * 1e3,
        all / b
    );
    println!("  DoubleTrack.fmu, same steer on both front wheels: {:8.3} ms   final r = {r_dt:.9}", d * 1e3);
    println!("  SingleTrack.fmu at tolerance 1e-4 (about one step per communication step): {:8.3} ms", l * 1e3);
    for (name, s) in [("SingleTrack", stats), ("DoubleTrack", stats_dt), ("SingleTrack at 1e-4", stats_loose)] {
        println!(
            "  {name} work: {} steps, {} rejected, {} RHS, {} Jacobians, {} LU",
            s.steps, s.rejected, s.rhs_evals, s.jac_evals, s.lu
        );
    }
}
