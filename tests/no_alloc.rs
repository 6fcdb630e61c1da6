//! The stepping paths allocate nothing: a counting global allocator watches 1000
//! co-simulation steps (inputs held and ramped, the exponential integrator), 200 at
//! tolerance 1e-10 (RODAS4) and 1000 model-exchange evaluations.
//! One test function, so that no other test thread allocates meanwhile.

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_void, CString};
use std::sync::atomic::{AtomicUsize, Ordering};

use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::types::*;
use vehicle_fmu::models::single_track::md::{self, vr};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Only the test's own thread is counted: the test harness's thread may allocate
    /// at any time (timers, output capture).
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTED.try_with(|c| c.get()).unwrap_or(false) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

unsafe extern "C" fn quiet(_: *mut c_void, _: Fmi2String, _: i32, _: Fmi2String, _: Fmi2String, _: Fmi2String) {}

#[test]
fn stepping_and_model_exchange_evaluations_do_not_allocate() {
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
    COUNTED.with(|c| c.set(true));
    let guid = CString::new(md::GUID).unwrap();
    let c = unsafe { fmi2Instantiate(c"car".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert_eq!(unsafe { fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) }, 0);
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, 0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, 0);
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut r = 0.0;
    for k in 0..1000 {
        let t = k as f64 * 0.01;
        let delta = 0.03 * (3.0 * t).sin();
        assert_eq!(unsafe { fmi2SetReal(c, &vr::DELTA_F, 1, &delta) }, 0);
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0);
        assert_eq!(unsafe { fmi2GetReal(c, &vr::R, 1, &mut r) }, 0);
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(r.is_finite());
    assert_eq!(after - before, 0, "heap allocations during 1000 communication steps");

    // Ramped inputs: fmi2SetRealInputDerivatives and the non-autonomous step.
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 1000..2000 {
        let t = k as f64 * 0.01;
        let delta = 0.03 * (3.0 * t).sin();
        let slope = 0.09 * (3.0 * t).cos();
        assert_eq!(unsafe { fmi2SetReal(c, &vr::DELTA_F, 1, &delta) }, 0);
        assert_eq!(unsafe { fmi2SetRealInputDerivatives(c, &vr::DELTA_F, 1, &1, &slope) }, 0);
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0);
        assert_eq!(unsafe { fmi2GetReal(c, &vr::R, 1, &mut r) }, 0);
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "heap allocations during 1000 ramped communication steps");
    unsafe { fmi2FreeInstance(c) };

    // Tolerance 1e-10: RODAS4 instead of the exponential integrator.
    let c = unsafe { fmi2Instantiate(c"car".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert_eq!(unsafe { fmi2SetupExperiment(c, 1, 1e-10, 0.0, 0, 0.0) }, 0);
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, 0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, 0);
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let delta = 0.03 * (3.0 * t).sin();
        assert_eq!(unsafe { fmi2SetReal(c, &vr::DELTA_F, 1, &delta) }, 0);
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 1) }, 0);
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "heap allocations during 200 RODAS4 communication steps");
    unsafe { fmi2FreeInstance(c) };

    // Model exchange: what an integrator calls per step.
    let c = unsafe { fmi2Instantiate(c"car".as_ptr(), 0, guid.as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert_eq!(unsafe { fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) }, 0);
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, 0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, 0);
    let mut info = Fmi2EventInfo::default();
    assert_eq!(unsafe { fmi2NewDiscreteStates(c, &mut info) }, 0);
    assert_eq!(unsafe { fmi2EnterContinuousTimeMode(c) }, 0);
    let mut x = [0.0; 8];
    let mut dx = [0.0; 8];
    assert_eq!(unsafe { fmi2GetContinuousStates(c, x.as_mut_ptr(), 8) }, 0);
    let (mut enter, mut term) = (0, 0);
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        let delta = 0.03 * (3.0 * t).sin();
        assert_eq!(unsafe { fmi2SetTime(c, t) }, 0);
        assert_eq!(unsafe { fmi2SetReal(c, &vr::DELTA_F, 1, &delta) }, 0);
        assert_eq!(unsafe { fmi2SetContinuousStates(c, x.as_ptr(), 8) }, 0);
        assert_eq!(unsafe { fmi2GetDerivatives(c, dx.as_mut_ptr(), 8) }, 0);
        assert_eq!(unsafe { fmi2GetReal(c, &vr::A_Y, 1, &mut r) }, 0);
        assert_eq!(unsafe { fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut term) }, 0);
        // Explicit Euler is enough to move the state around.
        x.iter_mut().zip(&dx).for_each(|(x, d)| *x += 1e-4 * d);
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(x.iter().all(|v| v.is_finite()));
    assert_eq!(after - before, 0, "heap allocations during 1000 model-exchange evaluations");
    unsafe { fmi2FreeInstance(c) };
}
