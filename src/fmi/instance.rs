//! The safe FMU instance: values, call-sequence state, logging, and the model behind it.
//! Every `fmi2*` export ends in one method here; none of them is `unsafe`.

use std::collections::BTreeMap;
use std::ffi::CString;

use super::calls::{Func, State};
use super::snapshot::FmuState;
use super::types::{Fmi2CallbackLogger, Fmi2ComponentEnvironment, Fmi2EventInfo, FmuType, Status, FMI2_FALSE};
use super::variables::{state_out_of_range, BaseType, Causality, Initial, VarInfo, Variability};
use crate::display::Num;
use crate::models::ode::MAX_COMMUNICATION_STEP;
use crate::models::{Model, ModelInfo};

/// Whether the time `t` passes the experiment's `stop`: by more than the rounding that a
/// master's `t + h` may carry (1e-9 relative), the slack fmi2DoStep allows.
fn passes_stop(t: f64, stop: f64) -> bool {
    !(t <= stop + 1e-9 * stop.abs().max(1.0))
}

/// The host's logger and environment pointer.
pub struct Logger {
    pub callback: Fmi2CallbackLogger,
    pub env: Fmi2ComponentEnvironment,
}

impl Logger {
    /// Calls the logger with `"%s"` as format and the message as its argument, so that a
    /// `%` in the message is never read as a conversion (fmpy runs vsnprintf on it).
    pub fn emit(&self, instance: &CString, status: Status, category: &str, message: &str) {
        let cat = CString::new(category.replace('\0', " ")).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the callback was given by the host at fmi2Instantiate, checked non-NULL;
        // every pointer passed is a valid NUL-terminated string that outlives the call.
        unsafe {
            (self.callback)(self.env, instance.as_ptr(), status as i32, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr());
        }
    }
}

/// Result of an instance method: an error carries the status to return, and has been
/// logged already.
pub type FmiResult<T = ()> = Result<T, Status>;

pub struct Instance {
    pub info: &'static ModelInfo,
    pub name: CString,
    pub resource_location: String,
    pub fmu_type: FmuType,
    pub state: State,
    logger: Logger,
    /// loggingOn of fmi2Instantiate, restored by fmi2Reset.
    logging_on: bool,
    log_enabled: Vec<bool>,
    /// One value per variable, in XML order; Integer, Boolean and Enumeration as f64.
    values: Vec<f64>,
    time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
    model: Box<dyn Model>,
    /// Outputs must be recomputed before the next get of one of them (inputs, states or
    /// time changed since).
    outputs_stale: bool,
    /// Per variable, in XML order: whether its value comes from an evaluation of the
    /// model (outputs and locals other than the continuous states, calculated
    /// parameters), so that a get of it needs fresh outputs; states, inputs and
    /// parameters are always current in `values`.
    derived: Vec<bool>,
    /// Per continuous input: whether fmi2SetRealInputDerivatives set its derivative since
    /// the last fmi2DoStep, so that an fmi2SetReal of its value at the same communication
    /// point keeps the derivative (the standard prescribes no order of the two calls).
    derivative_fresh: Vec<bool>,
    /// Real value reference -> variable index (`u32::MAX`: none), and variable index ->
    /// continuous-input slot (`u32::MAX`: not an input): the get and set of every
    /// communication step look values up through these (callgrind: a third of
    /// fmi2GetReal's and fmi2SetReal's instructions went to the generated `index_of`
    /// behind a function pointer and the search of the input slot).
    real_index: Vec<u32>,
    input_slot: Vec<u32>,
    /// The FMU states the host holds, by handle ([`super::handles::fresh`]): freed with
    /// the instance, as FMI 2.0 requires of fmi2FreeInstance, and found by look-up, so a
    /// freed or foreign handle is refused without being dereferenced.
    pub open_states: BTreeMap<usize, FmuState>,
}

impl Instance {
    /// A fresh instance in state `instantiated`, all values at their start values.
    pub fn new(
        info: &'static ModelInfo,
        name: CString,
        resource_location: String,
        fmu_type: FmuType,
        logger: Logger,
        logging_on: bool,
    ) -> Instance {
        let mut inst = Instance {
            info,
            name,
            resource_location,
            fmu_type,
            state: State::Instantiated,
            logger,
            logging_on,
            log_enabled: Vec::new(),
            values: Vec::new(),
            time: 0.0,
            stop_time: None,
            tolerance: None,
            model: (info.new)(),
            outputs_stale: true,
            derived: Vec::new(),
            derivative_fresh: Vec::new(),
            real_index: Vec::new(),
            input_slot: Vec::new(),
            open_states: BTreeMap::new(),
        };
        let max_vr = info.variables.iter().filter(|v| v.base == BaseType::Real).map(|v| v.vr).max();
        inst.real_index = (0..max_vr.map_or(0, |m| m + 1))
            .map(|vr| (info.index_of)(BaseType::Real, vr).map_or(u32::MAX, |i| i as u32))
            .collect();
        let inputs = inst.model.input_indices();
        inst.input_slot = (0..info.variables.len())
            .map(|i| inputs.iter().position(|&k| k == i).map_or(u32::MAX, |j| j as u32))
            .collect();
        let states = inst.model.state_indices();
        inst.derived = info
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| {
                matches!(v.causality, Causality::Output | Causality::Local | Causality::CalculatedParameter)
                    && !states.contains(&i)
            })
            .collect();
        inst.reset_values();
        inst
    }

    /// Everything as fmi2Instantiate leaves it: start values, time 0, no experiment, a
    /// fresh model (state, integrator, input derivatives), the initial log settings.
    fn reset_values(&mut self) {
        let on = self.logging_on;
        self.log_enabled =
            self.info.log_categories.iter().map(|c| on || matches!(*c, "logStatusError" | "logStatusFatal")).collect();
        self.values = self.info.variables.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        self.time = 0.0;
        self.stop_time = None;
        self.tolerance = None;
        self.model = (self.info.new)();
        self.model.set_tolerance(self.info.default_tolerance.unwrap_or(1e-6));
        self.outputs_stale = true;
        self.derivative_fresh = vec![false; self.model.input_indices().len()];
    }

    // ----- logging -------------------------------------------------------------------

    /// Logs `message` under `category` if that category is enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let enabled = match self.info.log_categories.iter().position(|c| *c == category) {
            Some(i) => self.log_enabled[i],
            None => true,
        };
        if enabled {
            self.logger.emit(&self.name, status, category, message);
        }
    }

    /// Logs why and returns `Err(fmi2Discard)`: for the status queries of co-simulation,
    /// whose information the slave does not have (FMI 2.0.2 sec. 2.1.3: "fmi2Discard is
    /// returned also if the slave is not able to return the required status information").
    pub fn discard<T>(&self, message: &str) -> FmiResult<T> {
        self.log(Status::Discard, "logStatusDiscard", message);
        Err(Status::Discard)
    }

    /// Logs an error and returns `Err(fmi2Error)`.
    pub fn error<T>(&self, message: &str) -> FmiResult<T> {
        self.log(Status::Error, "logStatusError", message);
        Err(Status::Error)
    }

    /// Enforces the call-sequence table before any function body runs.
    pub fn check_call(&self, f: Func) -> FmiResult {
        if self.log_enabled_for("logCalls") {
            self.log(Status::Ok, "logCalls", &format!("{} (state {})", f.name(), self.state.name()));
        }
        if !f.belongs_to(self.fmu_type) {
            let other = match self.fmu_type {
                FmuType::ModelExchange => "co-simulation",
                FmuType::CoSimulation => "model-exchange",
            };
            return self.error(&format!(
                "{}: a {other} function, but this instance was instantiated for {:?}",
                f.name(),
                self.fmu_type
            ));
        }
        if f.allowed_in(self.state) {
            Ok(())
        } else {
            self.error(&format!("{}: Illegal call sequence: not allowed in state {}", f.name(), self.state.name()))
        }
    }

    fn log_enabled_for(&self, category: &str) -> bool {
        self.info.log_categories.iter().position(|c| *c == category).is_some_and(|i| self.log_enabled[i])
    }

    /// Marks the instance as no longer trustworthy after a panic.
    pub fn fatal(&mut self, what: &str) -> Status {
        self.state = State::Fatal;
        self.log(Status::Fatal, "logStatusFatal", what);
        Status::Fatal
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> FmiResult {
        if categories.is_empty() {
            // Off for all categories is what fmi2Instantiate's loggingOn = fmi2False sets:
            // errors are still reported, or a refused call would go unexplained.
            for (e, c) in self.log_enabled.iter_mut().zip(self.info.log_categories) {
                *e = on || matches!(*c, "logStatusError" | "logStatusFatal");
            }
            return Ok(());
        }
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match self.info.log_categories.iter().position(|k| k == c) {
                Some(i) => idx.push(i),
                None => {
                    return self.error(&format!(
                        "fmi2SetDebugLogging: unknown log category '{c}'; the categories are {:?}",
                        self.info.log_categories
                    ))
                }
            }
        }
        for i in idx {
            self.log_enabled[i] = on;
        }
        Ok(())
    }

    // ----- life cycle ----------------------------------------------------------------

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> FmiResult {
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
                return self.error(&format!("fmi2SetupExperiment: tolerance = {tol} must be in (0, 1)"));
            }
        }
        if !start.is_finite() {
            return self.error(&format!("fmi2SetupExperiment: startTime = {start} is not finite"));
        }
        if let Some(s) = stop {
            if !(s >= start) {
                return self.error(&format!(
                    "fmi2SetupExperiment: stopTime = {} is before startTime = {}",
                    Num(s),
                    Num(start)
                ));
            }
        }
        // A tolerance below what f64 arithmetic can resolve would stall the integrator.
        let tol = tolerance.map(|t| t.max(1e-13));
        self.tolerance = tol;
        self.model.set_tolerance(tol.or(self.info.default_tolerance).unwrap_or(1e-6));
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.state = State::InitializationMode;
        self.outputs_stale = true;
        Ok(())
    }

    /// Every value within its declared range, and the model's own checks of parameters
    /// and start values; the message names the culprit and its value.
    /// Checks `values` against the declared ranges and the model's own checks; with
    /// `outputs_too` false, the computed variables are left out (stale copies, recomputed
    /// from the state when read).
    fn check_values(&self, f: &str, values: &[f64], outputs_too: bool) -> FmiResult {
        for (v, &val) in self.info.variables.iter().zip(values) {
            if !outputs_too && matches!(v.causality, Causality::Output | Causality::Local) {
                continue;
            }
            let below = v.min.is_some_and(|lo| val < lo);
            let above = v.max.is_some_and(|hi| val > hi);
            if below || above {
                return self.error(&format!(
                    "{f}: {} {} = {} is outside its range [{}, {}]",
                    if v.causality == Causality::Parameter { "parameter" } else { "variable" },
                    v.name,
                    Num(val),
                    Num(v.min.unwrap_or(f64::NEG_INFINITY)),
                    Num(v.max.unwrap_or(f64::INFINITY))
                ));
            }
        }
        if let Err(e) = self.model.validate(values) {
            return self.error(&format!("{f}: {e}"));
        }
        Ok(())
    }

    /// The first of `model`'s continuous states outside its declared range, described.
    fn states_out_of_range(&self, model: &dyn Model) -> Option<String> {
        let indices = model.state_indices();
        let mut x = [0.0; 64];
        let x = x.get_mut(..indices.len()).expect("no model has more than 64 states");
        model.states(x);
        state_out_of_range(self.info.variables, indices, x)
    }

    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        let f = "fmi2ExitInitializationMode";
        self.check_values(f, &self.values, true)?;
        // On copies, committed only when everything holds: a refused call changes nothing.
        let (mut values, mut model) = (self.values.clone(), self.model.clone_box());
        if let Err(e) = model.initialize(&mut values) {
            return self.error(&format!("{f}: {e}"));
        }
        // Values within their ranges should always give a finite model; this is the last
        // guard, here, where the parameters and start values can still be changed, not at
        // the first get or step.
        if let Some((v, val)) = self.info.variables.iter().zip(&values).find(|(_, x)| !x.is_finite()) {
            return self.error(&format!(
                "{f}: {} = {val} at the initial state: the parameters and start values give a model that cannot be evaluated",
                v.name
            ));
        }
        // The initial state itself within the states' ranges (v = 150 m/s at beta = 0.9
        // rad is in v's range but not the lateral speed's).
        if let Some(what) = self.states_out_of_range(&*model) {
            return self.error(&format!("{f}: the initial state's {what}"));
        }
        self.values = values;
        self.model = model;
        self.outputs_stale = false;
        self.state = match self.fmu_type {
            FmuType::CoSimulation => State::StepComplete,
            FmuType::ModelExchange => State::EventMode,
        };
        Ok(())
    }

    pub fn terminate(&mut self) -> FmiResult {
        self.state = State::Terminated;
        Ok(())
    }

    pub fn reset(&mut self) -> FmiResult {
        self.reset_values();
        self.state = State::Instantiated;
        Ok(())
    }

    // ----- values --------------------------------------------------------------------

    #[inline]
    fn lookup(&self, f: Func, base: BaseType, vr: u32) -> FmiResult<usize> {
        if base == BaseType::Real {
            if let Some(&i) = self.real_index.get(vr as usize).filter(|&&i| i != u32::MAX) {
                return Ok(i as usize);
            }
        }
        self.lookup_slow(f, base, vr)
    }

    #[cold]
    fn lookup_slow(&self, f: Func, base: BaseType, vr: u32) -> FmiResult<usize> {
        match (self.info.index_of)(base, vr) {
            Some(i) => Ok(i),
            None => self.error(&format!(
                "{}: no variable has value reference {vr}: {} has no {} variable with it",
                f.name(),
                self.info.model_identifier,
                match base {
                    BaseType::Integer | BaseType::Enumeration => "Integer or Enumeration",
                    b => match b {
                        BaseType::Real => "Real",
                        BaseType::Boolean => "Boolean",
                        _ => "String",
                    },
                }
            )),
        }
    }

    /// Makes the model's state current for functions that evaluate the model themselves
    /// (continuous states, directional and output derivatives): in initialization mode the
    /// state follows from the start values; elsewhere it is always current.
    fn refresh_state(&mut self) -> FmiResult {
        if self.state == State::InitializationMode {
            self.refresh()?;
        }
        Ok(())
    }

    /// Makes the outputs consistent with the current inputs and parameters.
    fn refresh(&mut self) -> FmiResult {
        if !self.outputs_stale {
            return Ok(());
        }
        if self.state == State::InitializationMode {
            // Calculated start values follow from the current start values and parameters.
            if let Err(e) = self.model.initialize(&mut self.values) {
                return self.error(&format!("cannot compute the initial values: {e}"));
            }
        } else {
            self.model.update_outputs(&mut self.values);
        }
        self.outputs_stale = false;
        Ok(())
    }

    /// Reads the values of `vrs` of base type `base` into `out` (written only on success).
    pub fn get(&mut self, f: Func, base: BaseType, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        // Two passes, so that nothing is allocated and `out` is written only on success.
        let mut derived = false;
        for &vr in vrs {
            derived |= self.derived[self.lookup(f, base, vr)?];
        }
        // Outside initialization (where the calculated start values depend on the start
        // values) states, inputs and parameters are current: only a derived variable
        // needs the model evaluated.
        if derived || self.state == State::InitializationMode {
            self.refresh()?;
        }
        for &vr in vrs {
            let i = self.lookup(f, base, vr)?;
            let v = self.values[i];
            if !v.is_finite() && self.info.variables[i].base == BaseType::Real {
                let name = self.info.variables[i].name;
                return self.error(&format!("{}: {name} is {v}; refusing to report a non-finite value", f.name()));
            }
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values[self.lookup(f, base, vr)?];
        }
        Ok(())
    }

    /// Whether the variable may be set in the current state (FMI 2.0 sections 3.2.3 and 4.2.4).
    fn settable(&self, v: &VarInfo) -> bool {
        if v.variability == Variability::Constant {
            return false;
        }
        let input = v.causality == Causality::Input;
        let tunable = v.causality == Causality::Parameter && v.variability == Variability::Tunable;
        match self.state {
            State::Instantiated => input || matches!(v.initial, Initial::Exact | Initial::Approx),
            State::InitializationMode => input || v.initial == Initial::Exact,
            State::StepComplete | State::EventMode => input || tunable,
            State::ContinuousTimeMode => input && v.variability == Variability::Continuous,
            _ => false,
        }
    }

    /// Writes `vals` to `vrs`. Every value is checked first; on any error nothing is set.
    pub fn set(&mut self, f: Func, base: BaseType, vrs: &[u32], vals: &[f64]) -> FmiResult {
        // Check every value first (nothing allocated), then write them all.
        for (&vr, &val) in vrs.iter().zip(vals) {
            let i = self.lookup(f, base, vr)?;
            let v = &self.info.variables[i];
            if !self.settable(v) {
                // Before 0.2 the start values of v, beta, r, ... set the initial state: point
                // a user of that interface at the parameter that does it now.
                let init = format!("{}_init", v.name);
                let hint = match self.info.variables.iter().any(|p| p.name == init) {
                    true => format!("; its initial value is the parameter {init}"),
                    false => String::new(),
                };
                return self.error(&format!(
                    "{}: {} (causality {:?}, variability {:?}) cannot be set in state {}{hint}",
                    f.name(),
                    v.name,
                    v.causality,
                    v.variability,
                    self.state.name()
                ));
            }
            if !val.is_finite() {
                return self.error(&format!(
                    "{}: {} = {val} is not a finite number; nothing was set",
                    f.name(),
                    v.name
                ));
            }
            // Parameters are checked against min/max, with the model's own checks, at
            // fmi2ExitInitializationMode; inputs here, since nothing checks them later.
            if v.causality != Causality::Parameter {
                if let Some((what, bound)) = v.out_of_range(val) {
                    return self.error(&format!(
                        "{}: {} = {} is {what} {}; nothing was set",
                        f.name(),
                        v.name,
                        Num(val),
                        Num(bound)
                    ));
                }
            }
        }
        for (&vr, &val) in vrs.iter().zip(vals) {
            let i = self.lookup(f, base, vr)?;
            // A subnormal number (below 2.2e-308 in magnitude) is taken as 0: no physical
            // quantity is that small, and its reciprocal overflows (mu = 1e-310 gave NaN).
            self.values[i] = if val.abs() < f64::MIN_POSITIVE { 0.0 } else { val };
            // A new input value starts a new hold: a ramp set at an earlier communication
            // point by fmi2SetRealInputDerivatives ends here, until a derivative is set
            // again; one set at this point (before this value) stays.
            if let Some(j) = Some(self.input_slot[i] as usize).filter(|&j| j != u32::MAX as usize) {
                if !self.derivative_fresh[j] {
                    self.model.set_input_derivative(j, 0.0);
                }
            }
        }
        self.outputs_stale = true;
        Ok(())
    }

    // ----- co-simulation -------------------------------------------------------------

    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        if !h.is_finite() || h <= 0.0 {
            return self.error(&format!("fmi2DoStep: communicationStepSize = {} must be a finite number > 0", Num(h)));
        }
        if !t.is_finite() {
            return self.error(&format!("fmi2DoStep: currentCommunicationPoint = {t} is not finite"));
        }

        // The master's time and ours may differ by rounding of t + h; more is a mistake
        // (a slack growing with h would let a long step skip the gap unintegrated).
        let slack = 1e-9 * self.time.abs().max(1.0);
        if (t - self.time).abs() > slack {
            return self.error(&format!(
                "fmi2DoStep: currentCommunicationPoint = {} differs from the FMU's time {}",
                Num(t),
                Num(self.time)
            ));
        }
        // The integrator's budget grows with h; bounded h, bounded time per call.
        if h > MAX_COMMUNICATION_STEP {
            return self.error(&format!(
                "fmi2DoStep: communicationStepSize = {} s is longer than the largest step, {} s, that one call integrates (a bounded time per call); split it",
                Num(h),
                Num(MAX_COMMUNICATION_STEP)
            ));
        }
        // At a large time, t + h is t plus a few ulps at best: the integrators' steps could
        // not be told apart. Refused where the time axis cannot hold h to 1e-6.
        let resolved = (t + h) - t;
        if (resolved - h).abs() > 1e-6 * h {
            return self.error(&format!(
                "fmi2DoStep: at t = {t:e} s the time axis cannot resolve communicationStepSize = {h:e} s (t + h - t = {resolved:e} s); use a smaller startTime"
            ));
        }
        if let Some(stop) = self.stop_time {
            if passes_stop(t + h, stop) {
                return self.error(&format!(
                    "fmi2DoStep: t + h = {} passes the stopTime {} of fmi2SetupExperiment",
                    Num(t + h),
                    Num(stop)
                ));
            }
        }
        // A ramped input stays within its bounds over the step (it is linear: its end
        // value decides), as fmi2SetReal keeps a held one.
        for (&i, &du) in self.model.input_indices().iter().zip(self.model.input_derivatives()) {
            if du == 0.0 {
                continue;
            }
            let (v, end) = (&self.info.variables[i], self.values[i] + du * h);
            // (Every input is bounded, so an infinite end value is out of range too.)
            if let Some((what, bound)) = v.out_of_range(end) {
                return self.error(&format!(
                    "fmi2DoStep: the ramp of {} (derivative {} per s from {}) reaches {} at t + h = {} s, {what} {}; the state at t is kept",
                    v.name,
                    Num(du),
                    Num(self.values[i]),
                    Num(end),
                    Num(t + h),
                    Num(bound)
                ));
            }
        }
        let before = self.model.stats();
        if let Err(e) = self.model.do_step(&mut self.values, self.info.variables, t, h) {
            return self.error(&format!(
                "fmi2DoStep from t = {} s with h = {} s: {e}; the state at t is kept",
                Num(t),
                Num(h)
            ));
        }
        self.time = t + h;
        // The states are written; the other outputs are computed when first read.
        self.outputs_stale = true;
        self.derivative_fresh.fill(false);
        if self.log_enabled_for("logStep") {
            let s = self.model.stats();
            self.log(
                Status::Ok,
                "logStep",
                &format!(
                    "t = {} s: {} steps, {} rejected, {} RHS and {} Jacobian evaluations, {} linear parts made",
                    self.time,
                    s.steps - before.steps,
                    s.rejected - before.rejected,
                    s.rhs_evals - before.rhs_evals,
                    s.jac_evals - before.jac_evals,
                    s.linear_parts - before.linear_parts
                ),
            );
        }
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Integrator work so far (for the tests and benchmarks).
    pub fn stats(&self) -> crate::integrator::Stats {
        self.model.stats()
    }

    /// The reply of every function this FMU does not support.
    pub fn unsupported(&self, f: Func, why: &str) -> FmiResult {
        self.error(&format!("{} is not supported by {}: {why}", f.name(), self.info.model_identifier))
    }

    // ----- model exchange ------------------------------------------------------------

    fn check_nx(&self, f: Func, n: usize) -> FmiResult {
        let nx = self.model.state_indices().len();
        if n == nx {
            Ok(())
        } else {
            self.error(&format!(
                "{}: nx = {n}, but {} has {nx} continuous states",
                f.name(),
                self.info.model_identifier
            ))
        }
    }

    pub fn set_time(&mut self, t: f64) -> FmiResult {
        if !t.is_finite() {
            return self.error(&format!("fmi2SetTime: time = {t} is not finite"));
        }
        // No stopTime check: a variable-step integrator (CVODE) may evaluate past it and
        // interpolate back.
        // The model is autonomous: time changes no value.
        self.time = t;
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmiResult {
        let f = Func::SetContinuousStates;
        self.check_nx(f, x.len())?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = self.info.variables[self.model.state_indices()[i]].name;
            return self.error(&format!("{}: state {i} ({name}) = {} is not finite; nothing was set", f.name(), x[i]));
        }
        // The ranges every other way in checks (fmi2SetReal, initialization, a state blob).
        if let Some(what) = state_out_of_range(self.info.variables, self.model.state_indices(), x) {
            return self.error(&format!("{}: {what}; nothing was set", f.name()));
        }
        self.model.set_states(x);
        for (&i, &v) in self.model.state_indices().iter().zip(x) {
            self.values[i] = v;
        }
        self.outputs_stale = true;
        Ok(())
    }

    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> FmiResult {
        let f = Func::GetContinuousStates;
        self.check_nx(f, out.len())?;
        self.refresh_state()?;
        self.model.states(out);
        Ok(())
    }

    pub fn get_derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        let f = Func::GetDerivatives;
        self.check_nx(f, out.len())?;
        self.refresh_state()?;
        // Into a stack buffer first (no allocation per evaluation, checked by
        // tests/no_alloc.rs): `out` is written only on success.
        let mut buf = [0.0; 64];
        let tmp = buf.get_mut(..out.len()).expect("no model has more than 64 states");
        self.model.derivatives(&self.values, tmp);
        if let Some(i) = tmp.iter().position(|v| !v.is_finite()) {
            let name = self.info.variables[self.model.derivative_indices()[i]].name;
            return self.error(&format!("{}: {name} = {} is not finite at the current state", f.name(), tmp[i]));
        }
        out.copy_from_slice(tmp);
        Ok(())
    }

    pub fn get_nominals(&self, out: &mut [f64]) -> FmiResult {
        let f = Func::GetNominalsOfContinuousStates;
        self.check_nx(f, out.len())?;
        out.copy_from_slice(self.model.nominals());
        Ok(())
    }

    pub fn get_event_indicators(&self, n: usize) -> FmiResult {
        let f = Func::GetEventIndicators;
        if n != 0 {
            return self.error(&format!(
                "{}: ni = {n}, but {} has no event indicators",
                f.name(),
                self.info.model_identifier
            ));
        }
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> FmiResult {
        self.state = State::EventMode;
        Ok(())
    }

    /// The model has no events: nothing is ever pending.
    pub fn new_discrete_states(&mut self, info: &mut Fmi2EventInfo) -> FmiResult {
        *info = Fmi2EventInfo {
            new_discrete_states_needed: FMI2_FALSE,
            terminate_simulation: FMI2_FALSE,
            nominals_of_continuous_states_changed: FMI2_FALSE,
            values_of_continuous_states_changed: FMI2_FALSE,
            next_event_time_defined: FMI2_FALSE,
            next_event_time: 0.0,
        };
        Ok(())
    }

    pub fn enter_continuous_time_mode(&mut self) -> FmiResult {
        self.state = State::ContinuousTimeMode;
        Ok(())
    }

    /// `(enterEventMode, terminateSimulation)`: never, without events.
    pub fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        Ok((false, false))
    }

    // ----- FMU state -----------------------------------------------------------------

    /// A complete copy of the instance's state.
    pub fn get_fmu_state(&self) -> FmuState {
        FmuState {
            info: self.info,
            fmu_type: self.fmu_type,
            state: self.state,
            time: self.time,
            stop_time: self.stop_time,
            tolerance: self.tolerance,
            outputs_stale: self.outputs_stale,
            values: self.values.clone(),
            derivative_fresh: self.derivative_fresh.clone(),
            model: self.model.clone_box(),
        }
    }

    fn check_state_fits(&self, f: Func, s: &FmuState) -> FmiResult {
        if s.info.guid != self.info.guid {
            return self.error(&format!(
                "{}: the FMU state is of model {} (GUID {}); this instance is {} (GUID {})",
                f.name(),
                s.info.model_identifier,
                s.info.guid,
                self.info.model_identifier,
                self.info.guid
            ));
        }
        if s.fmu_type != self.fmu_type {
            return self.error(&format!(
                "{}: the FMU state is of a {:?} instance; this instance is {:?}",
                f.name(),
                s.fmu_type,
                self.fmu_type
            ));
        }
        Ok(())
    }

    /// Restores `s` completely: the continuation is bit-for-bit that of the original.
    pub fn set_fmu_state(&mut self, s: &FmuState) -> FmiResult {
        self.check_state_fits(Func::SetFmuState, s)?;
        self.state = s.state;
        self.time = s.time;
        self.stop_time = s.stop_time;
        self.tolerance = s.tolerance;
        self.outputs_stale = s.outputs_stale;
        self.values.copy_from_slice(&s.values);
        self.model = s.model.clone_box();
        self.derivative_fresh.copy_from_slice(&s.derivative_fresh);
        Ok(())
    }

    /// Checks that `s` belongs to this instance's model before it is serialized.
    pub fn serialize_fmu_state(&self, f: Func, s: &FmuState) -> FmiResult<Vec<u8>> {
        self.check_state_fits(f, s)?;
        // Derived values of a state whose outputs are stale are recomputed before any get
        // reads them: a non-finite one left from earlier inputs (a get refused it) is no
        // part of the state, and goes out as 0.
        let stale = |i: usize| s.outputs_stale && self.derived[i];
        // fmi2DeSerializeFMUstate accepts only finite values: refuse here what it would.
        if let Some(i) = (0..s.values.len()).find(|&i| !s.values[i].is_finite() && !stale(i)) {
            return self.error(&format!(
                "{}: {} = {} is not finite in this FMU state, which therefore cannot be serialized",
                f.name(),
                self.name_of(i),
                s.values[i]
            ));
        }
        if s.values.iter().all(|v| v.is_finite()) {
            return Ok(s.serialize());
        }
        let mut clean = s.clone();
        for v in clean.values.iter_mut().filter(|v| !v.is_finite()) {
            *v = 0.0;
        }
        Ok(clean.serialize())
    }

    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> FmiResult<FmuState> {
        let f = "fmi2DeSerializeFMUstate";
        let s = FmuState::deserialize(bytes, self.info, self.fmu_type)
            .or_else(|e| self.error(&format!("{f}: rejected {} bytes: {e}", bytes.len())))?;
        // Only the states an instance of this interface is ever in: fmi2DoStep is
        // synchronous and a failed call keeps the state, so stepInProgress, stepFailed,
        // stepCanceled and error never occur, and the other interface's states not at all.
        let possible: &[State] = match self.fmu_type {
            FmuType::CoSimulation => {
                &[State::Instantiated, State::InitializationMode, State::StepComplete, State::Terminated]
            }
            FmuType::ModelExchange => &[
                State::Instantiated,
                State::InitializationMode,
                State::EventMode,
                State::ContinuousTimeMode,
                State::Terminated,
            ],
        };
        if !possible.contains(&s.state) {
            return self.error(&format!(
                "{f}: the state's call-sequence state {} is not one a {:?} instance is ever in",
                s.state.name(),
                self.fmu_type
            ));
        }
        // A state past initialization carries values that fmi2ExitInitializationMode
        // accepted: the same checks, so that an edited or corrupted blob with a valid
        // checksum cannot bring in what initialization would have refused.
        if !matches!(s.state, State::Instantiated | State::InitializationMode) {
            self.check_values(f, &s.values, !s.outputs_stale)?;
            // The integrator's own copy of the state too, which the values only mirror.
            if let Some(what) = self.states_out_of_range(&*s.model) {
                return self.error(&format!("{f}: the state's {what}"));
            }
        }
        // A time fmi2DoStep could have reached: not past the stopTime. (Model exchange's
        // time is the host's integrator's, which may evaluate past it.)
        let co_simulation = s.fmu_type == FmuType::CoSimulation;
        // fmi2SetupExperiment takes a stopTime of +inf (no end), never NaN or -inf.
        if let Some(stop) = s.stop_time.filter(|&stop| !(stop > f64::NEG_INFINITY)) {
            return self.error(&format!("{f}: stopTime = {stop} of the state is not a time"));
        }
        if let Some(stop) = s.stop_time.filter(|&stop| co_simulation && passes_stop(s.time, stop)) {
            return self.error(&format!(
                "{f}: stopTime = {} of the state is before its time {}",
                Num(stop),
                Num(s.time)
            ));
        }
        if let Some(tol) = s.tolerance.filter(|t| !(*t > 0.0 && *t < 1.0)) {
            return self.error(&format!("{f}: tolerance = {tol} of the state is not in (0, 1)"));
        }
        Ok(s)
    }

    // ----- directional and time derivatives ------------------------------------------

    fn name_of(&self, i: usize) -> &'static str {
        self.info.variables[i].name
    }

    /// `dvUnknown = d(unknowns)/d(knowns) dvKnown`, exact (dual numbers), at the current
    /// state and inputs. Knowns must be continuous states or inputs; in initialization
    /// mode, where the states are unknowns computed from the initial conditions, inputs or
    /// the initial-condition parameters `*_init` (the derivatives with respect to the
    /// vehicle's parameters are not provided).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        let f = Func::GetDirectionalDerivative;
        let init = self.state == State::InitializationMode;
        let mut k_idx = Vec::with_capacity(knowns.len());
        for (&vr, &d) in knowns.iter().zip(dv) {
            let i = self.lookup(f, BaseType::Real, vr)?;
            let v = &self.info.variables[i];
            let input = self.model.input_indices().contains(&i);
            if init && !input && !self.model.initial_value_indices().contains(&i) {
                return self.error(&format!(
                    "{}: known {} (value reference {vr}) is not an input or an initial condition (*_init) the initial state is computed from{}",
                    f.name(),
                    self.name_of(i),
                    if v.causality == Causality::Parameter {
                        " (derivatives with respect to the vehicle's parameters are not provided)"
                    } else {
                        ""
                    }
                ));
            }
            if !init && !self.model.state_indices().contains(&i) && !input {
                return self.error(&format!(
                    "{}: known {} (value reference {vr}) is neither a continuous state nor an input",
                    f.name(),
                    self.name_of(i)
                ));
            }
            if !d.is_finite() {
                return self.error(&format!("{}: dvKnown of {} = {d} is not finite", f.name(), self.name_of(i)));
            }
            k_idx.push(i);
        }
        let mut u_idx = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            u_idx.push(self.lookup(f, BaseType::Real, vr)?);
        }
        // No refresh of the cached outputs first: both paths compute from the states (or,
        // in initialization mode, from the start values) themselves, and a refused call
        // must leave even the cache as it was.
        let mut tmp = vec![0.0; unknowns.len()];
        let result = if init {
            self.model.initial_directional_derivative(&self.values, &k_idx, dv, &u_idx, &mut tmp)
        } else {
            self.model.directional_derivative(&self.values, &k_idx, dv, &u_idx, &mut tmp)
        };
        if let Err(k) = result {
            return self.error(&format!(
                "{}: unknown {} (value reference {}) is not computed from the states and inputs (it is not an output, state or state derivative)",
                f.name(),
                self.name_of(u_idx[k]),
                unknowns[k]
            ));
        }
        if let Some(k) = tmp.iter().position(|v| !v.is_finite()) {
            return self.error(&format!("{}: the derivative of {} is {}", f.name(), self.name_of(u_idx[k]), tmp[k]));
        }
        out.copy_from_slice(&tmp);
        Ok(())
    }

    /// First derivatives of continuous inputs, in force from the next fmi2DoStep on until
    /// set again. Every entry is checked first; on any error nothing is set. Higher
    /// orders, which the standard allows a master to send, are ignored with a warning:
    /// the inputs interpolate linearly.
    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], vals: &[f64]) -> FmiResult {
        let f = Func::SetRealInputDerivatives;
        for ((&vr, &order), &val) in vrs.iter().zip(orders).zip(vals) {
            let i = self.lookup(f, BaseType::Real, vr)?;
            if !self.model.input_indices().contains(&i) {
                return self.error(&format!(
                    "{}: {} (value reference {vr}) is not a continuous real input",
                    f.name(),
                    self.name_of(i)
                ));
            }
            if order < 1 {
                return self.error(&format!(
                    "{}: order {order} for {} is not a derivative order (>= 1); nothing was set",
                    f.name(),
                    self.name_of(i)
                ));
            }
            if !val.is_finite() {
                return self.error(&format!(
                    "{}: the derivative of {} = {val} is not finite; nothing was set",
                    f.name(),
                    self.name_of(i)
                ));
            }
        }
        let mut ignored = Vec::new();
        for ((&vr, &order), &val) in vrs.iter().zip(orders).zip(vals) {
            let i = self.lookup(f, BaseType::Real, vr)?;
            if order > 1 {
                ignored.push(format!("order {order} of {}", self.name_of(i)));
                continue;
            }
            let j = self.model.input_indices().iter().position(|&p| p == i).expect("checked above");
            self.model.set_input_derivative(j, val);
            self.derivative_fresh[j] = true;
        }
        if ignored.is_empty() {
            Ok(())
        } else {
            self.log(
                Status::Warning,
                "logStatusWarning",
                &format!(
                    "{}: ignored {} (the inputs interpolate linearly: first derivatives only)",
                    f.name(),
                    ignored.join(", ")
                ),
            );
            Err(Status::Warning)
        }
    }

    /// First time derivatives of outputs at the current time, exact: dy/dt = dy/dx dx/dt +
    /// dy/du du/dt with the input derivatives in force.
    pub fn get_real_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], out: &mut [f64]) -> FmiResult {
        let f = Func::GetRealOutputDerivatives;
        let mut idx = Vec::with_capacity(vrs.len());
        for (&vr, &order) in vrs.iter().zip(orders) {
            let i = self.lookup(f, BaseType::Real, vr)?;
            if self.info.variables[i].causality != Causality::Output {
                return self.error(&format!(
                    "{}: {} (value reference {vr}) is not an output",
                    f.name(),
                    self.name_of(i)
                ));
            }
            if order != 1 {
                return self.error(&format!(
                    "{}: order {order} for {} is not supported: maxOutputDerivativeOrder is 1",
                    f.name(),
                    self.name_of(i)
                ));
            }
            idx.push(i);
        }
        self.refresh_state()?;
        let mut tmp = vec![0.0; vrs.len()];
        if let Err(k) = self.model.output_derivatives(&self.values, &idx, &mut tmp) {
            return self.error(&format!(
                "{}: {} is not computed from the states and inputs",
                f.name(),
                self.name_of(idx[k])
            ));
        }
        if let Some(k) = tmp.iter().position(|v| !v.is_finite()) {
            return self.error(&format!("{}: the derivative of {} is {}", f.name(), self.name_of(idx[k]), tmp[k]));
        }
        out.copy_from_slice(&tmp);
        Ok(())
    }
}
