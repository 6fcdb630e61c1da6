//! Every function of `fmi2Functions.h`, exported with the C ABI.
//!
//! Each export is a shim: it checks its pointers, then runs a safe [`Instance`] method
//! inside `boundary`, which enforces the call-sequence table and catches any panic, so
//! that no panic ever unwinds into the host.

use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::calls::{Func, State};
use super::handles;
use super::instance::{FmiResult, Instance, Logger};
use super::snapshot::FmuState;
use super::types::*;
use super::variables::BaseType;
use crate::models;

/// The instance behind `c`, or `None` for NULL or a handle that is not a live instance.
///
/// # Safety
/// No other call may use the same instance concurrently (FMI 2.0 forbids it).
unsafe fn instance<'a>(c: Fmi2Component) -> Option<&'a mut Instance> {
    // SAFETY: the table holds only live instances, from Box::into_raw.
    handles::lookup(c as usize).map(|p| unsafe { &mut *p })
}

/// The instance behind `c` for callers outside this module (tests, benches): `f` runs on
/// it, or `None` is returned for a handle that is not a live instance.
///
/// # Safety
/// As [`instance`].
pub unsafe fn with_instance<R>(c: Fmi2Component, f: impl FnOnce(&Instance) -> R) -> Option<R> {
    // SAFETY: as the caller promises.
    unsafe { instance(c) }.map(|inst| f(inst))
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Runs `body` on the instance behind `c` after the call-sequence check, inside a panic
/// boundary. A panic makes the instance `fatal`: its invariants may be broken.
///
/// # Safety
/// No other call may use the instance behind `c` concurrently; any value of `c` is
/// looked up, not dereferenced.
unsafe fn boundary(c: Fmi2Component, f: Func, body: impl FnOnce(&mut Instance) -> FmiResult) -> Fmi2StatusC {
    let Some(ptr) = handles::lookup(c as usize) else {
        return Status::Error as c_int;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the table holds only live instances; this borrow ends with the closure,
        // even on unwind.
        let inst = unsafe { &mut *ptr };
        inst.check_call(f)?;
        body(inst)
    }));
    match result {
        Ok(Ok(())) => Status::Ok as c_int,
        Ok(Err(s)) => s as c_int,
        Err(p) => {
            // SAFETY: `ptr` is the live instance and no other borrow of it is alive.
            let inst = unsafe { &mut *ptr };
            let msg = format!("{}: internal error (panic): {}", f.name(), panic_message(&*p));
            catch_unwind(AssertUnwindSafe(|| inst.fatal(&msg))).unwrap_or(Status::Fatal) as c_int
        }
    }
}

/// `(ptr, n)` as a slice; `None` when `ptr` is NULL but `n > 0`.
///
/// # Safety
/// A non-NULL `ptr` must point to `n` valid elements.
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if ptr.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(ptr, n))
    }
}

/// # Safety
/// As [`slice`], for writing.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if ptr.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(ptr, n))
    }
}

fn null_arg<T>(inst: &Instance, f: Func, what: &str, n: usize) -> FmiResult<T> {
    inst.error(&format!("{}: argument {what} is NULL with n = {n}", f.name()))
}

// ----- common functions --------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// `categories` must point to `n` C strings when `n > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2StatusC {
    let cats = slice(categories, n);
    boundary(c, Func::SetDebugLogging, |inst| {
        let Some(cats) = cats else { return null_arg(inst, Func::SetDebugLogging, "categories", n) };
        let mut names = Vec::with_capacity(cats.len());
        for &p in cats {
            if p.is_null() {
                return inst.error("fmi2SetDebugLogging: a category is NULL");
            }
            // SAFETY: non-NULL category strings are NUL-terminated per the standard.
            names.push(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        inst.set_debug_logging(logging_on != FMI2_FALSE, &refs)
    })
}

/// # Safety
/// String arguments must be NULL or NUL-terminated; `functions` NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // Without a logger no error could ever be reported: refuse, as Reference-FMUs do.
        let functions = functions.as_ref()?;
        let callback = functions.logger?;
        let logger = Logger { callback, env: functions.component_environment };
        let name = if instance_name.is_null() { None } else { Some(CStr::from_ptr(instance_name).to_owned()) };
        let log_name = name.clone().unwrap_or_else(|| CString::from(c"?"));
        let fail = |msg: String| {
            logger.emit(&log_name, Status::Error, "logStatusError", &format!("fmi2Instantiate: {msg}"));
            None
        };
        let Some(name) = name else { return fail("instanceName is NULL".into()) };
        if guid.is_null() {
            return fail("GUID is NULL".into());
        }
        let guid = CStr::from_ptr(guid).to_string_lossy();
        let Some(info) = models::by_guid(&guid) else {
            let known: Vec<String> =
                models::MODELS.iter().map(|m| format!("{} {}", m.model_identifier, m.guid)).collect();
            return fail(format!("GUID '{guid}' matches none of this binary's models ({})", known.join(", ")));
        };
        let fmu_type = match FmuType::from_c(fmu_type) {
            Some(FmuType::CoSimulation) if info.has_co_simulation => FmuType::CoSimulation,
            Some(FmuType::ModelExchange) if info.has_model_exchange => FmuType::ModelExchange,
            Some(t) => return fail(format!("{} does not implement {t:?}", info.model_identifier)),
            None => {
                return fail(format!("fmuType = {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"))
            }
        };
        let resources = if resource_location.is_null() {
            String::new()
        } else {
            CStr::from_ptr(resource_location).to_string_lossy().into_owned()
        };
        let inst = Instance::new(info, name, resources, fmu_type, logger, logging_on != FMI2_FALSE);
        Some(handles::register(Box::new(inst)) as Fmi2Component)
    }));
    result.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` must be NULL or a live instance; it is invalid afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    // A handle freed before is not in the table: nothing happens, and no other instance
    // can be hit, since handles are never reused.
    let Some(inst) = handles::unregister(c as usize) else { return };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // Freeing is legal in every state but startAndEnd; even a fatal instance is freed.
        if inst.state != State::Fatal {
            let _ = inst.check_call(Func::FreeInstance);
        }
        // Dropping it frees the FMU states the host left open too.
        drop(inst);
    }));
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2StatusC {
    boundary(c, Func::SetupExperiment, |inst| {
        let tol = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
        let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
        inst.setup_experiment(tol, start_time, stop)
    })
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2StatusC {
    boundary(c, Func::EnterInitializationMode, |inst| inst.enter_initialization_mode())
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2StatusC {
    boundary(c, Func::ExitInitializationMode, |inst| inst.exit_initialization_mode())
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2StatusC {
    boundary(c, Func::Terminate, |inst| inst.terminate())
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2StatusC {
    boundary(c, Func::Reset, |inst| inst.reset())
}

// ----- getters and setters -----------------------------------------------------------

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Fmi2StatusC {
    let (vrs, out) = (slice(vr, nvr), slice_mut(value, nvr));
    boundary(c, Func::GetReal, |inst| match (vrs, out) {
        (Some(vrs), Some(out)) => inst.get(Func::GetReal, BaseType::Real, vrs, out),
        (None, _) => null_arg(inst, Func::GetReal, "vr", nvr),
        (_, None) => null_arg(inst, Func::GetReal, "value", nvr),
    })
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2StatusC {
    let (vrs, out) = (slice(vr, nvr), slice_mut(value, nvr));
    boundary(c, Func::GetInteger, |inst| match (vrs, out) {
        (Some(vrs), Some(out)) => {
            let mut tmp = vec![0.0; vrs.len()];
            inst.get(Func::GetInteger, BaseType::Integer, vrs, &mut tmp)?;
            out.iter_mut().zip(&tmp).for_each(|(o, v)| *o = *v as Fmi2Integer);
            Ok(())
        }
        (None, _) => null_arg(inst, Func::GetInteger, "vr", nvr),
        (_, None) => null_arg(inst, Func::GetInteger, "value", nvr),
    })
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2StatusC {
    let (vrs, out) = (slice(vr, nvr), slice_mut(value, nvr));
    boundary(c, Func::GetBoolean, |inst| match (vrs, out) {
        (Some(vrs), Some(out)) => {
            let mut tmp = vec![0.0; vrs.len()];
            inst.get(Func::GetBoolean, BaseType::Boolean, vrs, &mut tmp)?;
            out.iter_mut().zip(&tmp).for_each(|(o, v)| *o = if *v != 0.0 { FMI2_TRUE } else { FMI2_FALSE });
            Ok(())
        }
        (None, _) => null_arg(inst, Func::GetBoolean, "vr", nvr),
        (_, None) => null_arg(inst, Func::GetBoolean, "value", nvr),
    })
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Fmi2StatusC {
    let (vrs, out) = (slice(vr, nvr), slice_mut(value, nvr));
    boundary(c, Func::GetString, |inst| match (vrs, out) {
        // No model has String variables: any value reference is unknown.
        (Some(vrs), Some(_)) => {
            let mut tmp = vec![0.0; vrs.len()];
            inst.get(Func::GetString, BaseType::String, vrs, &mut tmp)
        }
        (None, _) => null_arg(inst, Func::GetString, "vr", nvr),
        (_, None) => null_arg(inst, Func::GetString, "value", nvr),
    })
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Fmi2StatusC {
    let (vrs, vals) = (slice(vr, nvr), slice(value, nvr));
    boundary(c, Func::SetReal, |inst| match (vrs, vals) {
        (Some(vrs), Some(vals)) => inst.set(Func::SetReal, BaseType::Real, vrs, vals),
        (None, _) => null_arg(inst, Func::SetReal, "vr", nvr),
        (_, None) => null_arg(inst, Func::SetReal, "value", nvr),
    })
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2StatusC {
    let (vrs, vals) = (slice(vr, nvr), slice(value, nvr));
    boundary(c, Func::SetInteger, |inst| match (vrs, vals) {
        (Some(vrs), Some(vals)) => {
            let tmp: Vec<f64> = vals.iter().map(|&v| v as f64).collect();
            inst.set(Func::SetInteger, BaseType::Integer, vrs, &tmp)
        }
        (None, _) => null_arg(inst, Func::SetInteger, "vr", nvr),
        (_, None) => null_arg(inst, Func::SetInteger, "value", nvr),
    })
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Boolean,
) -> Fmi2StatusC {
    let (vrs, vals) = (slice(vr, nvr), slice(value, nvr));
    boundary(c, Func::SetBoolean, |inst| match (vrs, vals) {
        (Some(vrs), Some(vals)) => {
            let tmp: Vec<f64> = vals.iter().map(|&v| if v != FMI2_FALSE { 1.0 } else { 0.0 }).collect();
            inst.set(Func::SetBoolean, BaseType::Boolean, vrs, &tmp)
        }
        (None, _) => null_arg(inst, Func::SetBoolean, "vr", nvr),
        (_, None) => null_arg(inst, Func::SetBoolean, "value", nvr),
    })
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2String,
) -> Fmi2StatusC {
    let (vrs, vals) = (slice(vr, nvr), slice(value, nvr));
    boundary(c, Func::SetString, |inst| match (vrs, vals) {
        (Some(vrs), Some(_)) => {
            let tmp = vec![0.0; vrs.len()];
            inst.set(Func::SetString, BaseType::String, vrs, &tmp)
        }
        (None, _) => null_arg(inst, Func::SetString, "vr", nvr),
        (_, None) => null_arg(inst, Func::SetString, "value", nvr),
    })
}

// ----- co-simulation -----------------------------------------------------------------

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2StatusC {
    boundary(c, Func::DoStep, |inst| inst.do_step(current_communication_point, communication_step_size))
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2StatusC {
    // fmi2DoStep always completes synchronously, so the state stepInProgress never
    // occurs and the call-sequence table refuses this call with a message.
    boundary(c, Func::CancelStep, |inst| inst.unsupported(Func::CancelStep, "fmi2DoStep never returns fmi2Pending"))
}

/// # Safety
/// `value` must be valid for writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: Fmi2Component, kind: c_int, _value: *mut Fmi2StatusC) -> Fmi2StatusC {
    boundary(c, Func::GetStatus, |inst| {
        status_kind(inst, Func::GetStatus, kind)?;
        inst.discard("fmi2GetStatus: no status to report, fmi2DoStep never returns fmi2Pending")
    })
}

/// A status kind of the standard (fmi2DoStepStatus 0 to fmi2Terminated 3), else fmi2Error:
/// fmi2Discard is for a kind whose information the slave does not have.
fn status_kind(inst: &Instance, f: Func, kind: c_int) -> FmiResult {
    if (0..=3).contains(&kind) {
        Ok(())
    } else {
        inst.error(&format!("{}: status kind {kind} is not one of fmi2StatusKind (0 to 3)", f.name()))
    }
}

/// # Safety
/// `value` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Fmi2Component, kind: c_int, value: *mut f64) -> Fmi2StatusC {
    let out = value.as_mut();
    boundary(c, Func::GetRealStatus, |inst| {
        let Some(out) = out else { return null_arg(inst, Func::GetRealStatus, "value", 1) };
        status_kind(inst, Func::GetRealStatus, kind)?;
        // fmi2LastSuccessfulTime = 2
        if kind == 2 {
            *out = inst.time();
            Ok(())
        } else {
            inst.discard(&format!(
                "fmi2GetRealStatus: status kind {kind} is not fmi2LastSuccessfulTime (2), the only real status"
            ))
        }
    })
}

/// # Safety
/// `value` must be valid for writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Fmi2Component, kind: c_int, _value: *mut c_int) -> Fmi2StatusC {
    boundary(c, Func::GetIntegerStatus, |inst| {
        status_kind(inst, Func::GetIntegerStatus, kind)?;
        inst.discard("fmi2GetIntegerStatus: no status to report, the standard defines no integer status kind")
    })
}

/// # Safety
/// `value` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Boolean) -> Fmi2StatusC {
    let out = value.as_mut();
    boundary(c, Func::GetBooleanStatus, |inst| {
        let Some(out) = out else { return null_arg(inst, Func::GetBooleanStatus, "value", 1) };
        status_kind(inst, Func::GetBooleanStatus, kind)?;
        // fmi2Terminated = 3: the slave never asks to end the simulation.
        if kind == 3 {
            *out = FMI2_FALSE;
            Ok(())
        } else {
            inst.discard(&format!(
                "fmi2GetBooleanStatus: status kind {kind} is not fmi2Terminated (3), the only boolean status"
            ))
        }
    })
}

/// # Safety
/// `value` must be valid for writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: Fmi2Component, kind: c_int, _value: *mut Fmi2String) -> Fmi2StatusC {
    boundary(c, Func::GetStringStatus, |inst| {
        status_kind(inst, Func::GetStringStatus, kind)?;
        inst.discard("fmi2GetStringStatus: no status to report, fmi2DoStep never returns fmi2Pending")
    })
}

/// # Safety
/// `vr`, `order` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *const f64,
) -> Fmi2StatusC {
    let (vrs, orders, vals) = (slice(vr, nvr), slice(order, nvr), slice(value, nvr));
    let f = Func::SetRealInputDerivatives;
    boundary(c, f, |inst| match (vrs, orders, vals) {
        (Some(vrs), Some(orders), Some(vals)) => inst.set_real_input_derivatives(vrs, orders, vals),
        (None, _, _) => null_arg(inst, f, "vr", nvr),
        (_, None, _) => null_arg(inst, f, "order", nvr),
        (_, _, None) => null_arg(inst, f, "value", nvr),
    })
}

/// # Safety
/// `vr`, `order` and `value` must point to `nvr` elements when `nvr > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *mut f64,
) -> Fmi2StatusC {
    let (vrs, orders, out) = (slice(vr, nvr), slice(order, nvr), slice_mut(value, nvr));
    let f = Func::GetRealOutputDerivatives;
    boundary(c, f, |inst| match (vrs, orders, out) {
        (Some(vrs), Some(orders), Some(out)) => inst.get_real_output_derivatives(vrs, orders, out),
        (None, _, _) => null_arg(inst, f, "vr", nvr),
        (_, None, _) => null_arg(inst, f, "order", nvr),
        (_, _, None) => null_arg(inst, f, "value", nvr),
    })
}

// ----- FMU state ---------------------------------------------------------------------

/// Stores `new` under the handle in `*out`: the open state already there (the standard
/// lets the host pass one to be overwritten), or a new handle when `*out` is NULL.
/// `*out` is written only on success.
///
/// # Safety
/// `out` must be valid for reading and writing.
unsafe fn store_state(inst: &mut Instance, f: Func, out: *mut Fmi2FmuState, new: FmuState) -> FmiResult {
    let handle = *out as usize;
    if handle == 0 {
        let handle = handles::fresh();
        inst.open_states.insert(handle, new);
        *out = handle as Fmi2FmuState;
        return Ok(());
    }
    match inst.open_states.get_mut(&handle) {
        Some(old) => {
            *old = new;
            Ok(())
        }
        None => inst.error(&format!("{}: *FMUstate is neither NULL nor an open FMU state of this instance", f.name())),
    }
}

fn not_open<T>(inst: &Instance, f: Func) -> FmiResult<T> {
    inst.error(&format!("{}: FMUstate is NULL or not an open FMU state of this instance", f.name()))
}

/// # Safety
/// `state` must be valid for reading and writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2StatusC {
    let f = Func::GetFmuState;
    boundary(c, f, |inst| {
        if state.is_null() {
            return inst.error("fmi2GetFMUstate: argument FMUstate is NULL");
        }
        let snap = inst.get_fmu_state();
        // SAFETY: `state` is non-NULL and valid per the standard.
        unsafe { store_state(inst, f, state, snap) }
    })
}

/// # Safety
/// As every export: `c` NULL or a handle fmi2Instantiate returned; `state` is only looked up.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2StatusC {
    let f = Func::SetFmuState;
    boundary(c, f, |inst| {
        // Taken out for the call, which needs the whole instance, and put back.
        let Some(s) = inst.open_states.remove(&(state as usize)) else { return not_open(inst, f) };
        let result = inst.set_fmu_state(&s);
        inst.open_states.insert(state as usize, s);
        result
    })
}

/// # Safety
/// `state` must be NULL or valid for reading and writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2StatusC {
    boundary(c, Func::FreeFmuState, |inst| {
        if state.is_null() {
            return inst.error("fmi2FreeFMUstate: argument FMUstate is NULL");
        }
        // SAFETY: `state` is non-NULL and valid per the standard.
        let handle = unsafe { *state } as usize;
        if handle == 0 {
            return Ok(());
        }
        match inst.open_states.remove(&handle) {
            Some(_) => {
                // SAFETY: as above.
                unsafe { *state = std::ptr::null_mut() };
                Ok(())
            }
            None => inst.error("fmi2FreeFMUstate: *FMUstate is not an open FMU state of this instance"),
        }
    })
}

/// # Safety
/// `size` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2StatusC {
    let out = size.as_mut();
    let f = Func::SerializedFmuStateSize;
    boundary(c, f, |inst| match (inst.open_states.get(&(state as usize)), out) {
        (Some(s), Some(out)) => {
            *out = inst.serialize_fmu_state(f, s)?.len();
            Ok(())
        }
        (None, _) => not_open(inst, f),
        (_, None) => null_arg(inst, f, "size", 1),
    })
}

/// # Safety
/// `bytes` must point to `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2StatusC {
    let out = slice_mut(bytes as *mut u8, size);
    let f = Func::SerializeFmuState;
    boundary(c, f, |inst| match (inst.open_states.get(&(state as usize)), out) {
        (Some(s), Some(out)) => {
            let b = inst.serialize_fmu_state(f, s)?;
            if out.len() < b.len() {
                return inst.error(&format!(
                    "fmi2SerializeFMUstate: size = {} is smaller than the {} bytes that fmi2SerializedFMUstateSize reports",
                    out.len(),
                    b.len()
                ));
            }
            out[..b.len()].copy_from_slice(&b);
            Ok(())
        }
        (None, _) => not_open(inst, f),
        (_, None) => null_arg(inst, f, "serializedState", size),
    })
}

/// # Safety
/// `bytes` must point to `size` bytes; `state` valid for reading and writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2StatusC {
    let input = slice(bytes as *const u8, size);
    let f = Func::DeSerializeFmuState;
    boundary(c, f, |inst| {
        let Some(input) = input else { return null_arg(inst, f, "serializedState", size) };
        if state.is_null() {
            return inst.error("fmi2DeSerializeFMUstate: argument FMUstate is NULL");
        }
        let snap = inst.deserialize_fmu_state(input)?;
        // SAFETY: `state` is non-NULL and valid per the standard.
        unsafe { store_state(inst, f, state, snap) }
    })
}

// ----- directional derivatives -------------------------------------------------------

/// # Safety
/// `unknown` and `dv_unknown` must point to `n_unknown` elements, `known` and
/// `dv_known` to `n_known`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    unknown: *const Fmi2ValueReference,
    n_unknown: usize,
    known: *const Fmi2ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Fmi2StatusC {
    let (u, k, dk, du) =
        (slice(unknown, n_unknown), slice(known, n_known), slice(dv_known, n_known), slice_mut(dv_unknown, n_unknown));
    let f = Func::GetDirectionalDerivative;
    boundary(c, f, |inst| match (u, k, dk, du) {
        (Some(u), Some(k), Some(dk), Some(du)) => inst.directional_derivative(u, k, dk, du),
        (None, ..) => null_arg(inst, f, "vUnknown_ref", n_unknown),
        (_, None, ..) => null_arg(inst, f, "vKnown_ref", n_known),
        (_, _, None, _) => null_arg(inst, f, "dvKnown", n_known),
        (.., None) => null_arg(inst, f, "dvUnknown", n_unknown),
    })
}

// ----- model exchange ----------------------------------------------------------------

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2StatusC {
    boundary(c, Func::EnterEventMode, |inst| inst.enter_event_mode())
}

/// # Safety
/// `info` must be NULL or valid for writing an `fmi2EventInfo`.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Fmi2Component, info: *mut Fmi2EventInfo) -> Fmi2StatusC {
    let out = info.as_mut();
    boundary(c, Func::NewDiscreteStates, |inst| match out {
        Some(out) => inst.new_discrete_states(out),
        None => inst.error("fmi2NewDiscreteStates: argument fmi2eventInfo is NULL"),
    })
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2StatusC {
    boundary(c, Func::EnterContinuousTimeMode, |inst| inst.enter_continuous_time_mode())
}

/// # Safety
/// `enter_event_mode` and `terminate_simulation` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Fmi2Component,
    _no_set_fmu_state_prior: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate_simulation: *mut Fmi2Boolean,
) -> Fmi2StatusC {
    let (e, t) = (enter_event_mode.as_mut(), terminate_simulation.as_mut());
    let f = Func::CompletedIntegratorStep;
    boundary(c, f, |inst| match (e, t) {
        (Some(e), Some(t)) => {
            let (enter, terminate) = inst.completed_integrator_step()?;
            *e = enter as Fmi2Boolean;
            *t = terminate as Fmi2Boolean;
            Ok(())
        }
        (None, _) => null_arg(inst, f, "enterEventMode", 1),
        (_, None) => null_arg(inst, f, "terminateSimulation", 1),
    })
}

/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, time: f64) -> Fmi2StatusC {
    boundary(c, Func::SetTime, |inst| inst.set_time(time))
}

/// # Safety
/// `x` must point to `nx` elements when `nx > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: Fmi2Component, x: *const f64, nx: usize) -> Fmi2StatusC {
    let x = slice(x, nx);
    let f = Func::SetContinuousStates;
    boundary(c, f, |inst| match x {
        Some(x) => inst.set_continuous_states(x),
        None => null_arg(inst, f, "x", nx),
    })
}

/// # Safety
/// `x` must point to `nx` elements when `nx > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: Fmi2Component, x: *mut f64, nx: usize) -> Fmi2StatusC {
    let x = slice_mut(x, nx);
    let f = Func::GetContinuousStates;
    boundary(c, f, |inst| match x {
        Some(x) => inst.get_continuous_states(x),
        None => null_arg(inst, f, "x", nx),
    })
}

/// # Safety
/// `derivatives` must point to `nx` elements when `nx > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: Fmi2Component, derivatives: *mut f64, nx: usize) -> Fmi2StatusC {
    let out = slice_mut(derivatives, nx);
    let f = Func::GetDerivatives;
    boundary(c, f, |inst| match out {
        Some(out) => inst.get_derivatives(out),
        None => null_arg(inst, f, "derivatives", nx),
    })
}

/// # Safety
/// `x_nominal` must point to `nx` elements when `nx > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Fmi2Component,
    x_nominal: *mut f64,
    nx: usize,
) -> Fmi2StatusC {
    let out = slice_mut(x_nominal, nx);
    let f = Func::GetNominalsOfContinuousStates;
    boundary(c, f, |inst| match out {
        Some(out) => inst.get_nominals(out),
        None => null_arg(inst, f, "x_nominal", nx),
    })
}

/// # Safety
/// `indicators` must point to `ni` elements when `ni > 0`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: Fmi2Component, _indicators: *mut f64, ni: usize) -> Fmi2StatusC {
    boundary(c, Func::GetEventIndicators, |inst| inst.get_event_indicators(ni))
}
