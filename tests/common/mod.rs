//! A host for the C ABI tests: a logger that collects messages, instantiation in either
//! interface, and small get/set helpers that assert fmi2OK.

#![allow(dead_code)]

use std::ffi::{c_void, CStr, CString};

use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::types::*;
use vehicle_fmu::models::single_track::md;

unsafe extern "C" fn collect(
    env: *mut c_void,
    _name: Fmi2String,
    status: i32,
    _cat: Fmi2String,
    _fmt: Fmi2String,
    msg: Fmi2String,
) {
    let log = unsafe { &mut *(env as *mut Vec<(i32, String)>) };
    let msg = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    log.push((status, msg));
}

pub struct Host {
    // Boxed: the FMU keeps its address as componentEnvironment; it must not move.
    #[allow(clippy::box_collection)]
    pub log: Box<Vec<(i32, String)>>,
    callbacks: Box<Fmi2CallbackFunctions>,
}

pub const ME: i32 = 0;
pub const CS: i32 = 1;

impl Host {
    pub fn new() -> Host {
        let mut log = Box::new(Vec::new());
        // SAFETY: the FMU always calls the logger with exactly one argument after the format.
        let logger: Fmi2CallbackLogger = unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(*mut c_void, Fmi2String, i32, Fmi2String, Fmi2String, Fmi2String),
                Fmi2CallbackLogger,
            >(collect)
        };
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &mut *log as *mut Vec<_> as *mut c_void,
        });
        Host { log, callbacks }
    }

    /// A SingleTrack instance of `kind` (ME or CS) in state instantiated.
    pub fn instantiate(&self, kind: i32) -> Fmi2Component {
        self.instantiate_model(kind, md::GUID)
    }

    /// An instance of the model whose GUID is `guid`, of `kind` (ME or CS).
    pub fn instantiate_model(&self, kind: i32, guid: &str) -> Fmi2Component {
        let guid = CString::new(guid).unwrap();
        let c = unsafe {
            fmi2Instantiate(c"car".as_ptr(), kind, guid.as_ptr(), c"file:///tmp".as_ptr(), &*self.callbacks, 0, 0)
        };
        assert!(!c.is_null(), "{}", self.last());
        c
    }

    /// A SingleTrack instance after initialization with the given start values and parameters.
    pub fn ready(&self, kind: i32, start: &[(u32, f64)], tolerance: Option<f64>) -> Fmi2Component {
        self.ready_model(kind, md::GUID, start, tolerance)
    }

    /// An instance of the model whose GUID is `guid` after initialization with the given
    /// start values and parameters.
    pub fn ready_model(&self, kind: i32, guid: &str, start: &[(u32, f64)], tolerance: Option<f64>) -> Fmi2Component {
        let c = self.instantiate_model(kind, guid);
        let (def, tol) = (tolerance.is_some() as i32, tolerance.unwrap_or(0.0));
        assert_eq!(unsafe { fmi2SetupExperiment(c, def, tol, 0.0, 0, 0.0) }, 0);
        for &(r, v) in start {
            set(self, c, r, v);
        }
        assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, 0);
        assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, 0, "{}", self.last());
        if kind == ME {
            let mut info = Fmi2EventInfo::default();
            assert_eq!(unsafe { fmi2NewDiscreteStates(c, &mut info) }, 0);
            assert_eq!(unsafe { fmi2EnterContinuousTimeMode(c) }, 0);
        }
        c
    }

    pub fn last(&self) -> String {
        self.log.last().map(|l| l.1.clone()).unwrap_or_default()
    }
}

/// The integrator work of a live instance of this library so far.
pub fn stats(c: Fmi2Component) -> vehicle_fmu::integrator::Stats {
    // SAFETY: the component is this library's `Instance`, alive until the caller frees it.
    unsafe { with_instance(c, vehicle_fmu::fmi::instance::Instance::stats) }.expect("a live instance")
}

pub fn get(c: Fmi2Component, r: u32) -> f64 {
    let mut v = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(c, &r, 1, &mut v) }, 0, "fmi2GetReal({r})");
    v
}

pub fn get_all(c: Fmi2Component, vrs: &[u32]) -> Vec<f64> {
    let mut v = vec![f64::NAN; vrs.len()];
    assert_eq!(unsafe { fmi2GetReal(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) }, 0);
    v
}

pub fn set(host: &Host, c: Fmi2Component, r: u32, v: f64) {
    assert_eq!(unsafe { fmi2SetReal(c, &r, 1, &v) }, 0, "fmi2SetReal({r}, {v}): {}", host.last());
}

/// Value references of every Real output, in XML order.
pub fn outputs() -> Vec<u32> {
    use vehicle_fmu::fmi::variables::Causality;
    md::VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect()
}

/// A small deterministic generator of uniform numbers in [0, 1) (64-bit LCG).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}
