//! The one implementation of [`Model`] for every ODE model: a model implements
//! [`OdeModel`] (its states, inputs and a right-hand side generic over the scalar) and
//! [`OdeFmu`] gives it co-simulation (ETDRK4 for models with stiff states, RODAS4), model
//! exchange, FMU state snapshots and
//! serialization, exact directional derivatives and input/output derivatives.
//!
//! Dual numbers do all differentiation:
//! * `DualSVec64<N>` over the states: the Jacobian the integrator uses;
//! * `Dual64` seeded with a direction in (states, inputs): `fmi2GetDirectionalDerivative`;
//! * `Dual64` seeded with the input ramp: `df/dt` of the non-autonomous step;
//! * `Dual64` seeded with `(dx/dt, du/dt)`: `fmi2GetRealOutputDerivatives`.

use std::marker::PhantomData;

use nalgebra::{SMatrix, SVector};
use num_dual::{Derivative, Dual64, DualSVec64};

use super::wire::{Reader, Writer};
use super::Model;
use crate::fmi::variables::{state_out_of_range, VarInfo};
use crate::integrator::etd::{Keep, Linearizations};
use crate::integrator::{Etdrk4, OdeSystem, Rodas4, Stats};
use crate::physics::scalar::Real;

/// An ODE model `dx/dt = f(x, u)`, `y = g(x, u)` with `N` continuous states and `NU`
/// real inputs, described by positions in the FMU's value array (the order of
/// `modelDescription/<Model>.xml`). The value of `Self` is the model's parameters.
pub trait OdeModel<const N: usize, const NU: usize>: Clone + Send + 'static {
    /// Scale of each state: `atol_i = rtol * nominal_i`, and
    /// fmi2GetNominalsOfContinuousStates.
    const NOMINALS: [f64; N];
    /// Weight of the relative tolerance per state (default: 1 each). A state whose error
    /// matters in absolute terms only gets 0, e.g. a wheel speed, whose difference to the
    /// ground speed, the slip, is what the forces see.
    const RTOL_WEIGHTS: [f64; N] = [1.0; N];
    /// Value-array positions of the continuous states, in state order.
    const STATES: [usize; N];
    /// Value-array positions of the `der(...)` variables, in state order.
    const DERIVATIVES: [usize; N];
    /// Value-array positions of the continuous real inputs, in the order of `u`.
    const INPUTS: [usize; NU];
    /// The exponential integrator's linear block (in the integrator's basis): the first
    /// `LINEAR_SLOW` states, then `LINEAR_STIFF` states that carry the stiff modes; their
    /// block of the Jacobian is [`Etdrk4`]'s linear part, and the states after them must
    /// not be stiff. `LINEAR_STIFF = 0` (the default): co-simulation uses RODAS4 alone.
    const LINEAR_SLOW: usize = 0;
    /// See [`OdeModel::LINEAR_SLOW`].
    const LINEAR_STIFF: usize = 0;
    /// Value-array position of the Integer parameter `fixed_steps` (the fixed-step
    /// real-time mode of co-simulation: `n >= 1` ETDRK4 steps per communication step
    /// without error control; 0, the default, error control), if the model has it.
    const FIXED_STEPS: Option<usize> = None;

    /// The parameters as the value array holds them.
    fn from_values(values: &[f64]) -> Self;
    /// Checks the parameters and start values; the error names the culprit and its value.
    fn validate(&self, values: &[f64]) -> Result<(), String>;
    /// Value-array positions of the parameters the initial state is computed from (the
    /// initial conditions `*_init`): the knowns of initialization mode's directional
    /// derivatives besides the inputs.
    const INITIAL_VALUES: &'static [usize];
    /// The initial state from the initial-condition parameters and the inputs, read by `value(value_index)`
    /// (after [`OdeModel::validate`]). Generic over the scalar, so that dual numbers give
    /// its exact derivatives with respect to them (initialization mode's directional
    /// derivatives).
    fn initial_state<T: Real>(&self, value: impl Fn(usize) -> T) -> [T; N];
    /// `dx/dt`; with `Some(out)` every other computed variable `g_k(x, u)` (not the
    /// states, not the derivatives) goes to `out(value_index, value)`, and with `None`
    /// (the integrator) the output-only work is skipped. Generic over the scalar, so that
    /// one evaluation with dual numbers gives exact derivatives.
    fn eval<T: Real>(&self, x: &[T; N], u: &[T; NU], out: Option<&mut dyn FnMut(usize, T)>) -> [T; N];

    /// Linear change of variables `y = B x` in which the integrator works (default: the
    /// identity). Applied to states and, being linear, to their rates.
    fn to_basis<T: Real>(_x: &mut [T; N]) {}
    /// The inverse of [`OdeModel::to_basis`].
    fn from_basis<T: Real>(_y: &mut [T; N]) {}
}

/// `f` in the integrator's basis: `dy/dt = B f(B^-1 y, u)`.
fn eval_in_basis<M: OdeModel<N, NU>, T: Real, const N: usize, const NU: usize>(
    model: &M,
    y: &[T; N],
    u: &[T; NU],
) -> [T; N] {
    let mut x = *y;
    M::from_basis(&mut x);
    let mut f = model.eval(&x, u, None);
    M::to_basis(&mut f);
    f
}

/// The model over one communication step, inputs ramped linearly from `t0`.
pub struct Ramp<'a, M, const NU: usize> {
    pub model: &'a M,
    pub t0: f64,
    pub u0: [f64; NU],
    pub du: [f64; NU],
}

impl<M, const NU: usize> Ramp<'_, M, NU> {
    fn ramped(&self) -> bool {
        self.du.iter().any(|&d| d != 0.0)
    }
    /// The inputs at `t` (exactly `u0` when nothing ramps).
    fn u_at(&self, t: f64) -> [f64; NU] {
        if !self.ramped() {
            return self.u0;
        }
        let dt = t - self.t0;
        std::array::from_fn(|j| self.u0[j] + self.du[j] * dt)
    }
}

fn lift<T: Real, const K: usize>(a: &[f64; K]) -> [T; K] {
    a.map(T::from)
}

impl<M: OdeModel<N, NU>, const N: usize, const NU: usize> OdeSystem<N> for Ramp<'_, M, NU> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from(eval_in_basis(self.model, &(*y).into(), &self.u_at(t)))
    }
    fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
        self.jacobian_columns::<N>(t, y)
    }
    fn jacobian_columns<const K: usize>(&self, t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, K>) {
        // num_dual::jacobian's seeding over the first K states (the others are constants of
        // the evaluation), with the result read straight into (f, J).
        let u: [DualSVec64<K>; NU] = lift(&self.u_at(t));
        let x: [DualSVec64<K>; N] = std::array::from_fn(|i| {
            if i < K {
                DualSVec64::new(y[i], Derivative::some(SVector::from_fn(|r, _| if r == i { 1.0 } else { 0.0 })))
            } else {
                DualSVec64::from(y[i])
            }
        });
        let fx = eval_in_basis(self.model, &x, &u);
        let mut j = SMatrix::<f64, N, K>::zeros();
        for (i, fi) in fx.iter().enumerate() {
            if let Some(row) = &fi.eps.0 {
                for (k, &d) in row.iter().enumerate() {
                    j[(i, k)] = d;
                }
            }
        }
        (SVector::from(fx.map(|fi| fi.re)), j)
    }
    fn time_derivative(&self, t: f64, y: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        if !self.ramped() {
            return None;
        }
        // df/dt = df/du du/dt along the ramp, exactly, by one dual evaluation.
        let ut = self.u_at(t);
        let u: [Dual64; NU] = std::array::from_fn(|j| Dual64::new(ut[j], self.du[j]));
        let x: [Dual64; N] = std::array::from_fn(|i| Dual64::from(y[i]));
        let f = eval_in_basis(self.model, &x, &u);
        Some(SVector::from(f.map(|d| d.eps)))
    }
}

/// Below this relative tolerance co-simulation uses RODAS4 alone: the exponential
/// integrator's second-order error estimate makes its step count grow as `rtol^(-1/3)`
/// (at 1e-10 it tries 20 to 24 steps per 10 ms and gives up on many communication steps;
/// `cargo bench --bench step_floor`).
pub const EXPONENTIAL_MIN_RTOL: f64 = 1e-8;

/// Communication steps for which the exponential integrator rests after it gave a call
/// back to RODAS4: this doubles with each further fallback up to
/// [`EXPONENTIAL_MAX_BACKOFF`], and is 0 again after a success.
const EXPONENTIAL_MAX_BACKOFF: u64 = 64;

/// RODAS4 steps one fmi2DoStep may take: a base for the steps after an input jump plus a
/// rate per simulated second, so that a call's cost is bounded and proportional to the
/// step asked for. The FMU's own work stays far below it: 100 to 700 steps per simulated
/// second, up to 80 in a 10 ms call after an input jump (`cargo bench --bench call_bounds`).
///
/// ```text
/// budget(h) = STEP_BUDGET_BASE + STEP_BUDGET_PER_SECOND * h
/// ```
pub const STEP_BUDGET_BASE: u64 = 1_000;
/// See [`STEP_BUDGET_BASE`].
pub const STEP_BUDGET_PER_SECOND: u64 = 2_000;
/// The largest communication step: the budget stays at most 121,000 steps per call.
pub const MAX_COMMUNICATION_STEP: f64 = 60.0;

/// The step budget of a communication step of `h` seconds (`h <= MAX_COMMUNICATION_STEP`).
pub fn step_budget(h: f64) -> u64 {
    STEP_BUDGET_BASE + (STEP_BUDGET_PER_SECOND as f64 * h.clamp(0.0, MAX_COMMUNICATION_STEP)).ceil() as u64
}

/// The largest work counter a state may carry: 2^53 steps are centuries of CPU, so a
/// larger one is corrupt, and the counters' additions can never overflow.
const MAX_COUNTER: u64 = 1 << 53;

fn read_counter(r: &mut Reader, what: &str) -> Result<u64, String> {
    let v = r.u64(what)?;
    if v > MAX_COUNTER {
        return Err(format!("{what} = {v} exceeds {MAX_COUNTER}, more work than any run does"));
    }
    Ok(v)
}

/// An integrator's work counters, in the serialized FMU state.
fn write_stats(w: &mut Writer, s: &Stats) {
    for c in [s.steps, s.rejected, s.rhs_evals, s.jac_evals, s.lu, s.time_derivative_evals, s.linear_parts, s.phi_sets]
    {
        w.u64(c);
    }
}

fn read_stats(r: &mut Reader, whose: &str) -> Result<Stats, String> {
    let mut c = [0u64; 8];
    for (i, v) in c.iter_mut().enumerate() {
        *v = read_counter(r, &format!("{whose} counter {i}"))?;
    }
    Ok(Stats {
        steps: c[0],
        rejected: c[1],
        rhs_evals: c[2],
        jac_evals: c[3],
        lu: c[4],
        time_derivative_evals: c[5],
        linear_parts: c[6],
        phi_sets: c[7],
        fallbacks: 0,
    })
}

/// Any [`OdeModel`] behind the FMI layer.
pub struct OdeFmu<M, const N: usize, const NU: usize, const S: usize, const W: usize, const K: usize> {
    x: [f64; N],
    integrator: Rodas4<N>,
    /// The exponential integrator of co-simulation, for models with a linear block
    /// (`S`, `W` = [`OdeModel::LINEAR_SLOW`], [`OdeModel::LINEAR_STIFF`], `W > 0`, `K = S +
    /// W`). Small: `do_step` works on a copy of it and commits the copy on success.
    exponential: Etdrk4<N, S, W, K>,
    /// Its linear part kept across communication steps (and the slot a call linearizes
    /// into), beside it so that nothing of it is copied per call: a call reads the kept
    /// one and `do_step` commits what the call leaves where the step succeeds.
    lin: Linearizations<S, W, K>,
    /// Calls given back to RODAS4, communication steps left to rest, the current rest.
    fallbacks: u64,
    rest_left: u64,
    backoff: u64,
    /// First time derivatives of the inputs (0: held), in force until set again.
    du: [f64; NU],
    _model: PhantomData<fn() -> M>,
}

impl<M, const N: usize, const NU: usize, const S: usize, const W: usize, const K: usize> Clone
    for OdeFmu<M, N, NU, S, W, K>
{
    fn clone(&self) -> Self {
        OdeFmu {
            x: self.x,
            integrator: self.integrator.clone(),
            exponential: self.exponential.clone(),
            lin: self.lin.clone(),
            fallbacks: self.fallbacks,
            rest_left: self.rest_left,
            backoff: self.backoff,
            du: self.du,
            _model: PhantomData,
        }
    }
}

impl<M: OdeModel<N, NU>, const N: usize, const NU: usize, const S: usize, const W: usize, const K: usize>
    OdeFmu<M, N, NU, S, W, K>
{
    /// A model at rest with the given relative tolerance.
    pub fn new(rtol: f64) -> Self {
        const {
            assert!(
                S == M::LINEAR_SLOW && W == M::LINEAR_STIFF && K == S + W,
                "S, W and K are the model's linear block"
            )
        };
        let rtol_weight = SVector::from(M::RTOL_WEIGHTS);
        let integrator = Rodas4 { rtol_weight, ..Default::default() };
        let exponential = Etdrk4 { rtol_weight, ..Default::default() };
        let mut fmu = OdeFmu {
            x: [0.0; N],
            integrator,
            exponential,
            lin: Linearizations::default(),
            fallbacks: 0,
            rest_left: 0,
            backoff: 0,
            du: [0.0; NU],
            _model: PhantomData,
        };
        fmu.set_tolerances(rtol, SVector::from(M::NOMINALS) * rtol);
        fmu
    }

    /// Both integrators' relative and absolute tolerances.
    fn set_tolerances(&mut self, rtol: f64, atol: SVector<f64, N>) {
        (self.integrator.rtol, self.integrator.atol) = (rtol, atol);
        (self.exponential.rtol, self.exponential.atol) = (rtol, atol);
    }

    /// The continuous state.
    pub fn state(&self) -> [f64; N] {
        self.x
    }

    fn inputs(values: &[f64]) -> [f64; NU] {
        M::INPUTS.map(|i| values[i])
    }

    /// Every computed variable at `(x, u)`: the states, `g(x, u)` and the derivatives.
    fn evaluate<T: Real>(model: &M, x: &[T; N], u: &[T; NU], mut emit: impl FnMut(usize, T)) {
        for (&vr, &xi) in M::STATES.iter().zip(x) {
            emit(vr, xi);
        }
        let dx = model.eval(x, u, Some(&mut emit));
        for (&vr, &dxi) in M::DERIVATIVES.iter().zip(&dx) {
            emit(vr, dxi);
        }
    }

    /// Writes into `values[unknowns[k]]`-order `out[k]` the eps part of every unknown
    /// for the dual evaluation at `(x, u)`; `Err(k)` names an unknown not computed.
    fn pick(model: &M, x: &[Dual64; N], u: &[Dual64; NU], unknowns: &[usize], out: &mut [f64]) -> Result<(), usize> {
        let mut found = vec![false; unknowns.len()];
        Self::evaluate(model, x, u, |i, v| {
            for (k, &want) in unknowns.iter().enumerate() {
                if want == i {
                    out[k] = v.eps;
                    found[k] = true;
                }
            }
        });
        match found.iter().position(|f| !f) {
            Some(k) => Err(k),
            None => Ok(()),
        }
    }
}

impl<M: OdeModel<N, NU>, const N: usize, const NU: usize, const S: usize, const W: usize, const K: usize> Model
    for OdeFmu<M, N, NU, S, W, K>
{
    fn set_tolerance(&mut self, rtol: f64) {
        self.set_tolerances(rtol, SVector::from(M::NOMINALS) * rtol);
    }

    fn initialize(&mut self, values: &mut [f64]) -> Result<(), String> {
        let model = M::from_values(values);
        model.validate(values)?;
        let x0 = model.initial_state(|i| values[i]);
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(format!("the initial value of state {i} is {}", x0[i]));
        }
        self.x = x0;
        self.integrator.h = 0.0;
        self.integrator.h_first = 0.0;
        self.exponential.h = 0.0;
        self.exponential.h_first = 0.0;
        self.lin.forget();
        (self.rest_left, self.backoff) = (0, 0);
        // The input derivatives stay: a master may set them in initialization mode (a
        // fresh or reset instance has none).
        self.update_outputs(values);
        Ok(())
    }

    fn validate(&self, values: &[f64]) -> Result<(), String> {
        M::from_values(values).validate(values)
    }

    fn update_outputs(&mut self, values: &mut [f64]) {
        let model = M::from_values(values);
        let u = Self::inputs(values);
        Self::evaluate(&model, &self.x, &u, |i, v| values[i] = v);
    }

    fn do_step(&mut self, values: &mut [f64], vars: &[VarInfo], t: f64, h: f64) -> Result<(), String> {
        let model = M::from_values(values);
        let sys = Ramp { model: &model, t0: t, u0: Self::inputs(values), du: self.du };
        let mut y = self.x;
        M::to_basis(&mut y);
        let mut y = SVector::from(y);
        // The exponential integrator first, where the model has one and the tolerance
        // suits it; RODAS4 for the call when it gives up (the state is then unchanged).
        // Everything below works on copies and is committed only when the step succeeded,
        // so that a failed step leaves the instance as it was: the integrator's copy is
        // small, and its kept linearization (self.lin) is only read by the call, which
        // writes a new one into the other slot and says which one to keep.
        let mut exponential = self.exponential.clone();
        // The fixed-step real-time mode: exactly `fixed` ETDRK4 steps, no error control,
        // no fallback, a fresh linearization per call (a constant cost).
        let fixed = M::FIXED_STEPS.map_or(0, |i| values[i] as u64);
        exponential.fixed_steps = fixed;
        let (mut fallbacks, mut rest_left, mut backoff) = (self.fallbacks, self.rest_left, self.backoff);
        let mut done = false;
        let mut keep = Keep::default();
        if W > 0 && fixed > 0 {
            // Within the per-call step budget (the parameter's range keeps it so: at most
            // 1,000 against a budget of at least 1,000).
            if fixed > step_budget(h) {
                return Err(format!(
                    "fixed_steps = {fixed} exceeds the budget of {} steps for a communication step of {h} s",
                    step_budget(h)
                ));
            }
            keep = exponential
                .integrate_with(&sys, &mut y, t, t + h, &mut self.lin, false)
                .map_err(|e| format!("integration failed in the fixed-step mode (fixed_steps = {fixed}): {e}"))?;
            done = true;
        } else if W > 0 && exponential.rtol >= EXPONENTIAL_MIN_RTOL {
            if rest_left > 0 {
                rest_left -= 1;
            } else {
                let mut ye = y;
                match exponential.integrate_with(&sys, &mut ye, t, t + h, &mut self.lin, true) {
                    Ok(k) => (y, done, backoff, keep) = (ye, true, 0, k),
                    // Gave up: RODAS4 for this call, and a rest for the next ones.
                    Err(_) => {
                        fallbacks += 1;
                        backoff = (backoff * 2).clamp(1, EXPONENTIAL_MAX_BACKOFF);
                        rest_left = backoff;
                    }
                }
                // On failure its proposals are as before (integrate's contract) and its
                // counters include the work spent.
            }
        }
        let mut ig = self.integrator.clone();
        ig.max_steps = ig.max_steps.min(step_budget(h));
        if !done {
            ig.integrate(&sys, &mut y, t, t + h).map_err(|e| match e {
                crate::integrator::rodas4::Failure::TooManySteps { .. } => format!(
                    "integration failed: {e}, the budget of {} + {} per simulated second for this step; a motion this hard to follow is outside the model's range",
                    STEP_BUDGET_BASE, STEP_BUDGET_PER_SECOND
                ),
                e => format!("integration failed: {e}"),
            })?;
        }
        let mut x: [f64; N] = y.into();
        M::from_basis(&mut x);
        // A state outside its declared range would be refused by fmi2SetReal,
        // initialization and deserialization alike: the step that reaches it fails.
        if let Some(what) = state_out_of_range(vars, &M::STATES, &x) {
            return Err(format!("the state leaves the model's range at t + h = {} s: {what}", t + h));
        }
        self.x = x;
        self.integrator = ig;
        self.exponential = exponential;
        // Where RODAS4 moved the state, or the mode is fixed-step, nothing is kept: the next
        // call makes its linear part afresh.
        self.lin.commit(keep);
        (self.fallbacks, self.rest_left, self.backoff) = (fallbacks, rest_left, backoff);
        // A ramped input ends the step at its ramp's end value, and keeps ramping with
        // the same derivative until the master sets a new value or derivative.
        if sys.ramped() {
            for j in 0..NU {
                values[M::INPUTS[j]] = sys.u0[j] + sys.du[j] * h;
            }
        }
        for i in 0..N {
            values[M::STATES[i]] = self.x[i];
        }
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.integrator.stats + self.exponential.stats + Stats { fallbacks: self.fallbacks, ..Stats::default() }
    }

    fn state_indices(&self) -> &'static [usize] {
        &M::STATES
    }

    fn derivative_indices(&self) -> &'static [usize] {
        &M::DERIVATIVES
    }

    fn input_indices(&self) -> &'static [usize] {
        &M::INPUTS
    }

    fn initial_value_indices(&self) -> &'static [usize] {
        M::INITIAL_VALUES
    }

    fn nominals(&self) -> &'static [f64] {
        &M::NOMINALS
    }

    fn states(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.x);
    }

    fn set_states(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
        self.lin.forget();
    }

    fn derivatives(&self, values: &[f64], out: &mut [f64]) {
        let model = M::from_values(values);
        out.copy_from_slice(&model.eval(&self.x, &Self::inputs(values), None));
    }

    fn directional_derivative(
        &self,
        values: &[f64],
        knowns: &[usize],
        seed: &[f64],
        unknowns: &[usize],
        out: &mut [f64],
    ) -> Result<(), usize> {
        let model = M::from_values(values);
        let u0 = Self::inputs(values);
        let mut x: [Dual64; N] = self.x.map(Dual64::from);
        let mut u: [Dual64; NU] = u0.map(Dual64::from);
        for (&k, &s) in knowns.iter().zip(seed) {
            if let Some(i) = M::STATES.iter().position(|&p| p == k) {
                x[i].eps += s;
            } else if let Some(j) = M::INPUTS.iter().position(|&p| p == k) {
                u[j].eps += s;
            }
        }
        Self::pick(&model, &x, &u, unknowns, out)
    }

    fn initial_directional_derivative(
        &self,
        values: &[f64],
        knowns: &[usize],
        seed: &[f64],
        unknowns: &[usize],
        out: &mut [f64],
    ) -> Result<(), usize> {
        let model = M::from_values(values);
        let mut dv = vec![0.0; values.len()];
        for (&k, &s) in knowns.iter().zip(seed) {
            dv[k] += s;
        }
        let value = |i: usize| Dual64::new(values[i], dv[i]);
        let x = model.initial_state(value);
        let u = M::INPUTS.map(value);
        Self::pick(&model, &x, &u, unknowns, out)
    }

    fn set_input_derivative(&mut self, input: usize, value: f64) {
        self.du[input] = value;
    }

    fn input_derivatives(&self) -> &[f64] {
        &self.du
    }

    fn output_derivatives(&self, values: &[f64], unknowns: &[usize], out: &mut [f64]) -> Result<(), usize> {
        let model = M::from_values(values);
        let u0 = Self::inputs(values);
        let dx = model.eval(&self.x, &u0, None);
        let x: [Dual64; N] = std::array::from_fn(|i| Dual64::new(self.x[i], dx[i]));
        let u: [Dual64; NU] = std::array::from_fn(|j| Dual64::new(u0[j], self.du[j]));
        Self::pick(&model, &x, &u, unknowns, out)
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn write(&self, w: &mut Writer) {
        // The kept linearization first: present or not, its Jacobian block and the first
        // step size tried with it.
        match self.lin.kept_block() {
            Some((z, first_h)) => {
                w.u8(1);
                w.f64s(z.as_flattened());
                w.f64(first_h);
            }
            None => w.u8(0),
        }
        w.f64s(&self.x);
        let ig = &self.integrator;
        w.f64(ig.rtol);
        w.f64s(ig.atol.as_slice());
        w.f64(ig.h_max);
        w.u64(ig.max_steps);
        w.f64(ig.h);
        w.f64(ig.h_first);
        write_stats(w, &ig.stats);
        let e = &self.exponential;
        w.f64(e.h);
        w.f64(e.h_first);
        write_stats(w, &e.stats);
        for c in [self.fallbacks, self.rest_left, self.backoff] {
            w.u64(c);
        }
        w.f64s(&self.du);
    }

    fn read(&mut self, r: &mut Reader) -> Result<(), String> {
        let kept = match r.u8("kept linearization flag")? {
            0 => None,
            1 => {
                let mut z = [[0.0; K]; K];
                r.f64s_into(z.as_flattened_mut(), "kept Jacobian block")?;
                Some((z, r.finite("kept linearization's step size")?))
            }
            v => return Err(format!("kept linearization flag = {v} is neither 0 nor 1")),
        };
        let mut lin = Linearizations::default();
        lin.set_kept(kept)?;
        let mut x = [0.0; N];
        r.f64s_into(&mut x, "continuous states")?;
        let rtol = r.finite("relative tolerance")?;
        if !(rtol > 0.0 && rtol < 1.0) {
            return Err(format!("relative tolerance = {rtol} is not in (0, 1)"));
        }
        let mut atol = [0.0; N];
        r.f64s_into(&mut atol, "absolute tolerances")?;
        let h_max = r.f64("largest step size")?;
        if !(h_max > 0.0) {
            return Err(format!("largest step size = {h_max} is not > 0"));
        }
        let max_steps = r.u64("most steps per call")?;
        if max_steps > Rodas4::<N>::default().max_steps {
            return Err(format!(
                "most steps per call = {max_steps} exceeds the integrator's cap {}",
                Rodas4::<N>::default().max_steps
            ));
        }
        let h = r.finite("proposed step size")?;
        if h < 0.0 {
            return Err(format!("proposed step size = {h} is negative"));
        }
        let h_first = r.finite("proposed first step size")?;
        if h_first < 0.0 {
            return Err(format!("proposed first step size = {h_first} is negative"));
        }
        let stats = read_stats(r, "integrator")?;
        let eh = r.finite("exponential integrator's proposed step size")?;
        let eh_first = r.finite("exponential integrator's proposed first step size")?;
        if eh < 0.0 || eh_first < 0.0 {
            return Err(format!("exponential integrator's proposed step sizes {eh}, {eh_first} are negative"));
        }
        let estats = read_stats(r, "exponential integrator")?;
        let fallbacks = read_counter(r, "fallbacks")?;
        let rest_left = r.u64("exponential integrator's rest")?;
        let backoff = r.u64("exponential integrator's backoff")?;
        if rest_left > EXPONENTIAL_MAX_BACKOFF || backoff > EXPONENTIAL_MAX_BACKOFF {
            return Err(format!(
                "exponential integrator's rest {rest_left} or backoff {backoff} exceeds {EXPONENTIAL_MAX_BACKOFF}"
            ));
        }
        let mut du = [0.0; NU];
        r.f64s_into(&mut du, "input derivatives")?;
        self.x = x;
        // Settings not listed here are the model's constant configuration, as constructed.
        self.set_tolerances(rtol, SVector::from(atol));
        let ig = &mut self.integrator;
        ig.h_max = h_max;
        ig.max_steps = max_steps;
        ig.h = h;
        ig.h_first = h_first;
        ig.stats = stats;
        let e = &mut self.exponential;
        e.h = eh;
        e.h_first = eh_first;
        e.stats = estats;
        self.lin = lin;
        (self.fallbacks, self.rest_left, self.backoff) = (fallbacks, rest_left, backoff);
        self.du = du;
        Ok(())
    }
}
