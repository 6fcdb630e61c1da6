//! Instances in parallel threads are independent: 8 maneuvers (both models, both
//! interfaces, several tolerances and DoubleTrack tire models) run in 8 threads at once
//! give outputs and log messages identical bit for bit to the same maneuvers run one
//! after another in one thread. Meanwhile every thread instantiates and frees throwaway
//! instances and FMU states at each step, so that the global handle table
//! (src/fmi/handles.rs) is locked from all threads at once: the handles it hands out must
//! all differ, and the maneuvers' own instances must not notice.
//!
//! The FMU calls the logger on the thread of the call: each thread's instances log into
//! that thread's own sink (a Mutex, so the logger is thread-safe anyway), and a message
//! that arrives on another thread is counted as a failure.

use std::collections::HashSet;
use std::ffi::{c_void, CStr, CString};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Barrier, Mutex};
use std::thread::{self, ThreadId};

use vehicle_fmu::fmi::exports::*;
use vehicle_fmu::fmi::types::*;
use vehicle_fmu::fmi::variables::{BaseType, Causality, VarInfo};
use vehicle_fmu::models::double_track::md as dt;
use vehicle_fmu::models::single_track::md as st;

const ME: i32 = 0;
const CS: i32 = 1;
const H: f64 = 0.01;
const STEPS: usize = 300;

// ----- the logger ----------------------------------------------------------------------

/// Where the instances of one thread log.
struct Sink {
    owner: ThreadId,
    messages: Mutex<Vec<String>>,
}

/// Messages that arrived on a thread other than their sink's.
static FOREIGN: AtomicUsize = AtomicUsize::new(0);

/// Maneuvers running right now, and the most there ever were at once.
static ACTIVE: AtomicUsize = AtomicUsize::new(0);
static MOST_ACTIVE: AtomicUsize = AtomicUsize::new(0);

/// A logger with a fixed argument list: the FMU always passes exactly one argument after
/// the format "%s" (as tests/common/mod.rs). It must not panic: it is called from C.
unsafe extern "C" fn log_to_sink(
    env: *mut c_void,
    name: Fmi2String,
    status: i32,
    cat: Fmi2String,
    _fmt: Fmi2String,
    msg: Fmi2String,
) {
    // SAFETY: env is the Sink of the Callbacks below, alive while its instances are.
    let sink = unsafe { &*(env as *const Sink) };
    if thread::current().id() != sink.owner {
        FOREIGN.fetch_add(1, Ordering::SeqCst);
    }
    let text = |p: Fmi2String| {
        if p.is_null() {
            "(null)".into()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let line = format!("{} {status} {} {}", text(name), text(cat), text(msg));
    sink.messages.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).push(line);
}

/// The sink and the callback struct that points to it, for the current thread.
struct Callbacks {
    sink: Box<Sink>,
    functions: Box<Fmi2CallbackFunctions>,
}

impl Callbacks {
    fn new() -> Callbacks {
        let sink = Box::new(Sink { owner: thread::current().id(), messages: Mutex::new(Vec::new()) });
        // SAFETY: called with exactly one argument after the format, see log_to_sink.
        let logger: Fmi2CallbackLogger = unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(*mut c_void, Fmi2String, i32, Fmi2String, Fmi2String, Fmi2String),
                Fmi2CallbackLogger,
            >(log_to_sink)
        };
        let functions = Box::new(Fmi2CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        });
        Callbacks { sink, functions }
    }

    fn instantiate(&self, name: &str, kind: i32, guid: &str) -> Fmi2Component {
        let (name, guid) = (CString::new(name).unwrap(), CString::new(guid).unwrap());
        let c = unsafe {
            fmi2Instantiate(name.as_ptr(), kind, guid.as_ptr(), c"file:///tmp".as_ptr(), &*self.functions, 0, 0)
        };
        assert!(!c.is_null(), "fmi2Instantiate({name:?}): {:?}", self.messages().last());
        c
    }

    fn messages(&self) -> Vec<String> {
        self.sink.messages.lock().unwrap().clone()
    }
}

// ----- the maneuvers -------------------------------------------------------------------

#[derive(Clone, Copy)]
enum Steer {
    /// amplitude (rad), frequency (Hz)
    Sine(f64, f64),
    /// amplitude (rad), time of the step (s)
    Step(f64, f64),
}

impl Steer {
    fn at(self, t: f64) -> f64 {
        match self {
            Steer::Sine(a, f) => a * (2.0 * std::f64::consts::PI * f * t).sin(),
            Steer::Step(a, t0) => {
                if t >= t0 {
                    a
                } else {
                    0.0
                }
            }
        }
    }
}

struct Model {
    guid: &'static str,
    variables: &'static [VarInfo],
    nx: usize,
    steering: &'static [u32],
}

const SINGLE: Model =
    Model { guid: st::GUID, variables: &st::VARIABLES, nx: st::STATES.len(), steering: &[st::vr::DELTA_F] };
const DOUBLE: Model = Model {
    guid: dt::GUID,
    variables: &dt::VARIABLES,
    nx: dt::STATES.len(),
    steering: &[dt::vr::DELTA_FL, dt::vr::DELTA_FR],
};

struct Maneuver {
    model: &'static Model,
    kind: i32,
    steer: Steer,
    tolerance: Option<f64>,
    /// DoubleTrack's tire_model and combined_slip.
    integers: &'static [(u32, i32)],
}

/// DoubleTrack's (tire_model, combined_slip): MagicFormula or HSRI, and the combined-slip method.
const MF_ELLIPSE: &[(u32, i32)] = &[(dt::vr::TIRE_MODEL, 1), (dt::vr::COMBINED_SLIP, 2)];
const HSRI: &[(u32, i32)] = &[(dt::vr::TIRE_MODEL, 2), (dt::vr::COMBINED_SLIP, 1)];
const MF_WEIGHTING: &[(u32, i32)] = &[(dt::vr::TIRE_MODEL, 1), (dt::vr::COMBINED_SLIP, 3)];
const MF_TRACTION: &[(u32, i32)] = &[(dt::vr::TIRE_MODEL, 1), (dt::vr::COMBINED_SLIP, 4)];

fn maneuvers() -> Vec<Maneuver> {
    let m = |model, kind, steer, tolerance, integers| Maneuver { model, kind, steer, tolerance, integers };
    vec![
        m(&SINGLE, CS, Steer::Sine(0.03, 0.5), None, &[]),
        m(&DOUBLE, CS, Steer::Sine(0.04, 0.7), None, MF_ELLIPSE),
        m(&SINGLE, CS, Steer::Step(0.05, 0.5), Some(1e-4), &[]),
        m(&DOUBLE, CS, Steer::Step(0.03, 1.0), Some(1e-4), HSRI),
        m(&SINGLE, CS, Steer::Sine(0.02, 1.1), Some(1e-9), &[]),
        m(&DOUBLE, CS, Steer::Sine(0.05, 0.4), Some(1e-8), MF_WEIGHTING),
        m(&SINGLE, ME, Steer::Sine(0.04, 0.8), None, &[]),
        m(&DOUBLE, ME, Steer::Step(0.04, 0.8), None, MF_TRACTION),
    ]
}

fn outputs(vars: &[VarInfo]) -> Vec<u32> {
    vars.iter().filter(|v| v.causality == Causality::Output && v.base == BaseType::Real).map(|v| v.vr).collect()
}

/// What a maneuver produced: every output after initialization and after each step as
/// bits, every log message, and the handles of the throwaway instances and states.
struct Trace {
    outputs: Vec<u64>,
    log: Vec<String>,
    handles: Vec<usize>,
}

fn ok(status: i32, what: &str, cb: &Callbacks) {
    assert_eq!(status, 0, "{what}: {:?}", cb.messages().last());
}

/// Runs maneuver `i`; with `churn`, each step also instantiates and frees a throwaway
/// instance (and every 10th step an FMU state of it).
fn run(i: usize, m: &Maneuver, churn: bool) -> Trace {
    MOST_ACTIVE.fetch_max(ACTIVE.fetch_add(1, Ordering::SeqCst) + 1, Ordering::SeqCst);
    let cb = Callbacks::new();
    let name = format!("maneuver{i}");
    let outs = outputs(m.model.variables);
    let mut trace =
        Trace { outputs: Vec::with_capacity((STEPS + 1) * outs.len()), log: Vec::new(), handles: Vec::new() };
    let c = cb.instantiate(&name, m.kind, m.model.guid);
    unsafe {
        let categories = [c"logStep".as_ptr(), c"logCalls".as_ptr()];
        ok(fmi2SetDebugLogging(c, 1, categories.len(), categories.as_ptr()), "fmi2SetDebugLogging", &cb);
        let (def, tol) = (m.tolerance.is_some() as i32, m.tolerance.unwrap_or(0.0));
        ok(fmi2SetupExperiment(c, def, tol, 0.0, 0, 0.0), "fmi2SetupExperiment", &cb);
        for &(vr, v) in m.integers {
            ok(fmi2SetInteger(c, &vr, 1, &v), "fmi2SetInteger", &cb);
        }
        ok(fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode", &cb);
        let set_steer = |t: f64| {
            let u = vec![m.steer.at(t); m.model.steering.len()];
            ok(fmi2SetReal(c, m.model.steering.as_ptr(), u.len(), u.as_ptr()), "fmi2SetReal", &cb);
        };
        set_steer(0.0);
        ok(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode", &cb);
        if m.kind == ME {
            let mut info = Fmi2EventInfo::default();
            ok(fmi2NewDiscreteStates(c, &mut info), "fmi2NewDiscreteStates", &cb);
            ok(fmi2EnterContinuousTimeMode(c), "fmi2EnterContinuousTimeMode", &cb);
        }
        let mut y = vec![f64::NAN; outs.len()];
        let mut read = |trace: &mut Trace| {
            ok(fmi2GetReal(c, outs.as_ptr(), outs.len(), y.as_mut_ptr()), "fmi2GetReal", &cb);
            trace.outputs.extend(y.iter().map(|v| v.to_bits()));
        };
        read(&mut trace);
        let (mut x, mut dx) = (vec![0.0; m.model.nx], vec![0.0; m.model.nx]);
        for k in 0..STEPS {
            let t = k as f64 * H;
            set_steer(t);
            if m.kind == CS {
                ok(fmi2DoStep(c, t, H, 1), "fmi2DoStep", &cb);
            } else {
                ok(fmi2GetContinuousStates(c, x.as_mut_ptr(), x.len()), "fmi2GetContinuousStates", &cb);
                ok(fmi2GetDerivatives(c, dx.as_mut_ptr(), dx.len()), "fmi2GetDerivatives", &cb);
                for (x, dx) in x.iter_mut().zip(&dx) {
                    *x += H * dx;
                }
                ok(fmi2SetTime(c, t + H), "fmi2SetTime", &cb);
                ok(fmi2SetContinuousStates(c, x.as_ptr(), x.len()), "fmi2SetContinuousStates", &cb);
                let (mut enter, mut term) = (1, 1);
                ok(fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut term), "fmi2CompletedIntegratorStep", &cb);
                assert_eq!((enter, term), (0, 0));
            }
            read(&mut trace);
            if churn {
                let (model, kind) = if (i + k).is_multiple_of(2) { (&SINGLE, CS) } else { (&DOUBLE, ME) };
                let tmp = cb.instantiate("throwaway", kind, model.guid);
                trace.handles.push(tmp as usize);
                ok(fmi2SetupExperiment(tmp, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment (throwaway)", &cb);
                if k.is_multiple_of(10) {
                    let mut s: Fmi2FmuState = std::ptr::null_mut();
                    ok(fmi2GetFMUstate(tmp, &mut s), "fmi2GetFMUstate (throwaway)", &cb);
                    trace.handles.push(s as usize);
                    if k.is_multiple_of(20) {
                        ok(fmi2FreeFMUstate(tmp, &mut s), "fmi2FreeFMUstate (throwaway)", &cb);
                    } // else left open: fmi2FreeInstance frees it
                }
                fmi2FreeInstance(tmp);
            }
        }
        ok(fmi2Terminate(c), "fmi2Terminate", &cb);
        fmi2FreeInstance(c);
    }
    trace.log = cb.messages();
    ACTIVE.fetch_sub(1, Ordering::SeqCst);
    trace
}

/// The first difference of two traces of maneuver `i`, if any.
fn difference(i: usize, m: &Maneuver, serial: &Trace, parallel: &Trace) -> Option<String> {
    let outs = outputs(m.model.variables);
    if let Some(j) = (0..serial.outputs.len().max(parallel.outputs.len()))
        .find(|&j| serial.outputs.get(j) != parallel.outputs.get(j))
    {
        let (step, o) = (j / outs.len(), j % outs.len());
        let name = m.model.variables.iter().find(|v| v.vr == outs[o]).map_or("?", |v| v.name);
        let val = |t: &Trace| t.outputs.get(j).map(|&b| f64::from_bits(b));
        return Some(format!(
            "maneuver {i}: output {name} after step {step}: serial {:?}, parallel {:?}",
            val(serial),
            val(parallel)
        ));
    }
    if let Some(j) = (0..serial.log.len().max(parallel.log.len())).find(|&j| serial.log.get(j) != parallel.log.get(j)) {
        return Some(format!(
            "maneuver {i}: log message {j}: serial {:?}, parallel {:?}",
            serial.log.get(j),
            parallel.log.get(j)
        ));
    }
    None
}

#[test]
fn parallel_maneuvers_are_bit_identical_to_serial_ones() {
    let ms = maneuvers();
    assert_eq!(ms.len(), 8);

    let serial: Vec<Trace> = ms.iter().enumerate().map(|(i, m)| run(i, m, true)).collect();
    assert_eq!(MOST_ACTIVE.swap(0, Ordering::SeqCst), 1);

    let barrier = Barrier::new(ms.len());
    let parallel: Vec<Trace> = thread::scope(|scope| {
        let handles: Vec<_> = ms
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let barrier = &barrier;
                thread::Builder::new()
                    .name(format!("maneuver{i}"))
                    .spawn_scoped(scope, move || {
                        barrier.wait();
                        run(i, m, true)
                    })
                    .unwrap()
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a maneuver thread panicked")).collect()
    });

    // Not vacuous: the threads overlapped; every maneuver steers, logs, and yaws.
    let most = MOST_ACTIVE.load(Ordering::SeqCst);
    assert!(most >= 2, "the maneuver threads never overlapped (at most {most} at once)");
    for (i, (m, t)) in ms.iter().zip(&serial).enumerate() {
        let outs = outputs(m.model.variables);
        assert_eq!(t.outputs.len(), (STEPS + 1) * outs.len());
        let r = outs
            .iter()
            .position(|&v| m.model.variables.iter().any(|x| x.vr == v && x.name == "r"))
            .expect("an output r");
        let max_r = (0..=STEPS).map(|k| f64::from_bits(t.outputs[k * outs.len() + r]).abs()).fold(0.0, f64::max);
        assert!(max_r > 1e-3 && max_r.is_finite(), "maneuver {i}: max |r| = {max_r}");
        assert!(t.log.len() > STEPS, "maneuver {i}: only {} log messages", t.log.len());
        assert!(
            t.log.iter().all(|l| l.starts_with(&format!("maneuver{i} ")) || l.starts_with("throwaway ")),
            "maneuver {i}: a message of another instance"
        );
    }

    let diffs: Vec<String> =
        ms.iter().enumerate().filter_map(|(i, m)| difference(i, m, &serial[i], &parallel[i])).collect();
    assert!(diffs.is_empty(), "parallel runs differ from serial ones:\n{}", diffs.join("\n"));

    assert_eq!(FOREIGN.load(Ordering::SeqCst), 0, "log messages arrived on another thread than their instance's");

    // Every throwaway instance and state of the parallel run got its own handle.
    let all: Vec<usize> = parallel.iter().flat_map(|t| t.handles.iter().copied()).collect();
    assert!(all.iter().all(|&h| h != 0));
    let distinct: HashSet<usize> = all.iter().copied().collect();
    assert_eq!(distinct.len(), all.len(), "a handle was handed out twice");
    let serial_handles: HashSet<usize> = serial.iter().flat_map(|t| t.handles.iter().copied()).collect();
    assert!(serial_handles.is_disjoint(&distinct), "a handle of the serial run came back in the parallel run");
}
