//! A bounded cost per call: the three ways an outside fuzzing campaign found into calls of
//! 5 to 25 s (a huge communication step, a start value of 1e6 rad/s, a re-sealed state
//! blob with such a value), each refused now with a message and the state kept; and a
//! call whose integration needs more than its step budget gives up within it.

mod common;

use common::*;
use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::types::*;
use vehicle_fmu::models::double_track::md as dt;
use vehicle_fmu::models::ode::{step_budget, MAX_COMMUNICATION_STEP};
use vehicle_fmu::models::single_track::md as st;

fn steps(c: Fmi2Component) -> u64 {
    stats(c).steps
}

/// A DoubleTrack co-simulation instance after `n` 10 ms steps of a 0.7 Hz sine steer.
fn double_track_after(host: &Host, n: usize) -> Fmi2Component {
    let c = host.ready_model(CS, dt::GUID, &[], None);
    for k in 0..n {
        let t = k as f64 * 0.01;
        let delta = 0.04 * (2.0 * std::f64::consts::PI * 0.7 * t).sin();
        set(host, c, dt::vr::DELTA_FL, delta);
        set(host, c, dt::vr::DELTA_FR, delta);
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0, "{}", host.last());
    }
    c
}

#[test]
fn a_communication_step_longer_than_the_largest_is_refused_before_any_work() {
    let host = Host::new();
    // DoubleTrack at t = 3.56 s with h = 1e9 s took 20 s to fail; SingleTrack with 1e20 s 4 to 14 s.
    let c = double_track_after(&host, 356);
    let t = 3.56;
    let (before, work) = (get_all(c, &[dt::vr::V, dt::vr::R, dt::vr::Q]), steps(c));
    for h in [1e9, 1e20, MAX_COMMUNICATION_STEP * (1.0 + 1e-12)] {
        assert_eq!(unsafe { fmi2DoStep(c, t, h, 1) }, 3);
        assert!(host.last().contains("longer than the largest step, 60 s"), "{}", host.last());
    }
    assert_eq!(steps(c), work, "integrator steps were taken");
    assert_eq!(get_all(c, &[dt::vr::V, dt::vr::R, dt::vr::Q]), before);
    assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0, "{}", host.last());
    unsafe { fmi2FreeInstance(c) };
    let c = host.ready(CS, &[], None);
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e20, 1) }, 3);
    // The largest step itself is taken: 100 s of coasting, within its budget.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, MAX_COMMUNICATION_STEP, 1) }, 0, "{}", host.last());
    assert!(steps(c) <= step_budget(MAX_COMMUNICATION_STEP), "{}", steps(c));
    assert!(get(c, st::vr::X) > 100.0);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn an_initial_condition_far_outside_a_vehicle_s_motion_is_refused_at_initialization() {
    // q = 1e6 rad/s was accepted, and the first 10 ms step took 13 s and returned fmi2OK.
    // The initial pitch rate is a parameter: its range is checked at
    // fmi2ExitInitializationMode, named, and a corrected value is then taken.
    let host = Host::new();
    let c = host.instantiate_model(CS, dt::GUID);
    set(&host, c, dt::vr::Q_INIT, 1e6);
    assert_eq!(unsafe { fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) }, 0);
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, 0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, 3);
    assert!(host.last().contains("parameter q_init = 1000000 is outside its range [-20, 20]"), "{}", host.last());
    // At the bound it is taken, and the step is bounded by its budget.
    set(&host, c, dt::vr::Q_INIT, 20.0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, 0, "{}", host.last());
    let status = unsafe { fmi2DoStep(c, 0.0, 0.01, 1) };
    assert!(status == 0 || status == 3, "{status}");
    assert!(steps(c) <= step_budget(0.01), "{} steps", steps(c));
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn a_resealed_state_blob_with_an_implausible_rate_is_refused() {
    // A blob whose stored pitch rate was changed and its checksum recomputed took 18 s for
    // one 10 ms step. The state's own copy of the states is checked against the ranges.
    let host = Host::new();
    let c = double_track_after(&host, 100);
    let mut s = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut s) }, 0);
    let mut n = 0;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(c, s, &mut n) }, 0);
    let mut blob = vec![0u8; n];
    assert_eq!(unsafe { fmi2SerializeFMUstate(c, s, blob.as_mut_ptr() as *mut Fmi2Byte, n) }, 0);
    let q = get(c, dt::vr::Q);
    assert!(q != 0.0);
    // Every copy of q's bits in the blob (the value array's and the model's) becomes 1e6.
    let (old, new) = (q.to_le_bytes(), 1e6f64.to_le_bytes());
    let at: Vec<usize> = (28..n - 7).filter(|&i| blob[i..i + 8] == old).collect();
    assert!(at.len() >= 2, "q found at {at:?}");
    for &i in &at {
        blob[i..i + 8].copy_from_slice(&new);
    }
    // The checksum of the header (FNV-1a 64 of every byte from offset 28), recomputed.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &blob[28..] {
        hash = (hash ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    blob[20..28].copy_from_slice(&hash.to_le_bytes());
    let mut back = std::ptr::null_mut();
    let status = unsafe { fmi2DeSerializeFMUstate(c, blob.as_ptr() as *const Fmi2Byte, n, &mut back) };
    assert_eq!(status, 3, "a re-sealed blob with q = 1e6 rad/s was accepted");
    assert!(host.last().contains("q = 1000000") && host.last().contains("above its maximum 20"), "{}", host.last());
    assert!(back.is_null());
    // Only the model's copy changed: refused the same way.
    let mut only_model = blob.clone();
    only_model[at[0]..at[0] + 8].copy_from_slice(&old);
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &only_model[28..] {
        hash = (hash ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    only_model[20..28].copy_from_slice(&hash.to_le_bytes());
    let status = unsafe { fmi2DeSerializeFMUstate(c, only_model.as_ptr() as *const Fmi2Byte, n, &mut back) };
    assert_eq!(status, 3, "{}", host.last());
    assert!(host.last().contains("the state's q = 1000000"), "{}", host.last());
    assert_eq!(get(c, dt::vr::Q), q, "the instance changed");
    unsafe { fmi2FreeFMUstate(c, &mut s) };
    unsafe { fmi2FreeInstance(c) };
}
