//! RODAS4: the 6-stage, order 4(3), L-stable and stiffly accurate Rosenbrock method of
//! Hairer & Wanner (Solving ODEs II, 2nd ed., Sec. IV.7, coefficients of their `rodas.f`).
//!
//! For a system `y' = f(t, y)` with Jacobian `J = f_y(t_n, y_n)` and time derivative
//! `f_t = f_t(t_n, y_n)` each step solves
//!
//! ```text
//! (1/(gamma h) I - J) k_i = f(t_n + alpha_i h, y_n + sum_j a_ij k_j) + sum_j (c_ij / h) k_j
//!                           + gamma_i h f_t,                                   i = 1..6
//! y_{n+1} = y_n + sum_{j<6} a_6j k_j + k_6,   error estimate = k_6
//! ```
//!
//! with one LU factorisation per step. `alpha_i` and `gamma_i` are Hairer's `C_i` and
//! `D_i`; for an autonomous system (`f_t = None`) the time terms vanish and cost nothing.
//! The Jacobian is exact (dual numbers), which the
//! method's order conditions assume. Everything is fixed-size on the stack: nothing is
//! allocated per step. The state of the integrator is its two step-size proposals, so a
//! clone of the struct is a complete snapshot.
//!
//! Two step-size proposals are carried between calls. Inside a call the usual one
//! (Hairer's controller) proposes the next step from the last. The first step of a call is
//! different: a co-simulation master changes held inputs at every communication point, and
//! each jump starts a fast transient (the wheel-slip mode) that the step ending the
//! previous call did not see, so that step's proposal is far too large for it and is
//! rejected, often several times. The first step of a call therefore starts from the
//! controller's proposal after the first accepted step of the previous call
//! ([`Rodas4::h_first`]), which has seen the same kind of jump: on the 10 s sine steer of
//! `cargo bench --bench sine_steer` this cuts the rejected steps from 3,396 to 79 and the
//! right-hand-side evaluations by 38 %.

use nalgebra::{SMatrix, SVector};

use super::lu::Lu;

/// A system `y' = f(t, y)` with an exact Jacobian.
pub trait OdeSystem<const N: usize> {
    /// `f(t, y)`.
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
    /// `(f(t, y), df/dy(t, y))`.
    fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>);
    /// `f(t, y)` and the first `K` columns of `df/dy(t, y)`, the derivatives with respect
    /// to the first `K` states (default: from [`OdeSystem::jacobian`]; a system can give
    /// them at the cost of `K` directions instead of `N`).
    fn jacobian_columns<const K: usize>(&self, t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, K>) {
        let (f, j) = self.jacobian(t, y);
        (f, j.fixed_columns::<K>(0).into_owned())
    }
    /// `df/dt(t, y)`, or `None` when the system is autonomous (the default).
    fn time_derivative(&self, _t: f64, _y: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        None
    }
}

/// Work counters, accumulated over the integrator's life.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error too large, or a non-finite stage).
    pub rejected: u64,
    /// Evaluations of `f` alone.
    pub rhs_evals: u64,
    /// Evaluations of the Jacobian (each also yields `f`).
    pub jac_evals: u64,
    /// LU factorisations.
    pub lu: u64,
    /// Evaluations of `df/dt` (non-autonomous systems only).
    pub time_derivative_evals: u64,
    /// Linear parts made from a new Jacobian block (the exponential integrator's splits
    /// with their phi functions; a kept one that serves again costs none).
    pub linear_parts: u64,
    /// Sets of phi functions made (the exponential integrator's, one per linear part and
    /// step size; a step of the size they were last made for costs none).
    pub phi_sets: u64,
    /// Calls the exponential integrator gave back to RODAS4 (counted by the model that
    /// combines them; 0 for either integrator alone).
    pub fallbacks: u64,
}

impl std::ops::Add for Stats {
    type Output = Stats;
    fn add(self, o: Stats) -> Stats {
        Stats {
            steps: self.steps + o.steps,
            rejected: self.rejected + o.rejected,
            rhs_evals: self.rhs_evals + o.rhs_evals,
            jac_evals: self.jac_evals + o.jac_evals,
            lu: self.lu + o.lu,
            time_derivative_evals: self.time_derivative_evals + o.time_derivative_evals,
            linear_parts: self.linear_parts + o.linear_parts,
            phi_sets: self.phi_sets + o.phi_sets,
            fallbacks: self.fallbacks + o.fallbacks,
        }
    }
}

/// Why an integration stopped short of the stop time. The state passed in is unchanged.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The step size fell below the resolution of the time axis.
    StepTooSmall { t: f64, h: f64 },
    /// The right-hand side or its Jacobian is not finite at the current state.
    NonFinite { t: f64, component: usize },
    /// `1/(gamma h) I - J` is singular.
    Singular { t: f64, h: f64 },
    /// More steps than `max_steps` in one call.
    TooManySteps { t: f64, steps: u64 },
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::StepTooSmall { t, h } => write!(f, "step size {h:e} s too small at t = {t} s"),
            Failure::NonFinite { t, component } => {
                write!(f, "the derivative of state {component} is not finite at t = {t} s")
            }
            Failure::Singular { t, h } => write!(f, "singular iteration matrix at t = {t} s, h = {h:e} s"),
            Failure::TooManySteps { t, steps } => {
                write!(f, "more than {steps} steps in one call, stopped at t = {t} s")
            }
        }
    }
}

const GAMMA: f64 = 0.25;
// Time nodes alpha_i (Hairer's C2..C4; alpha_5 = alpha_6 = 1) and time-derivative
// weights gamma_i (Hairer's D1..D4; gamma_5 = gamma_6 = 0, the method is stiffly accurate).
const ALPHA2: f64 = 0.386;
const ALPHA3: f64 = 0.21;
const ALPHA4: f64 = 0.63;
const GAMMA1: f64 = 0.25;
const GAMMA2: f64 = -0.1043;
const GAMMA3: f64 = 0.1035;
const GAMMA4: f64 = -0.036_200_000_000_000_23;
const A21: f64 = 1.544;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 3.314_825_187_068_521;
const A42: f64 = 2.896_124_015_972_201;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 1.221_224_509_226_641;
const A52: f64 = 6.019_134_481_288_629;
const A53: f64 = 12.537_083_329_320_87;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -5.6688;
const C31: f64 = -2.430_093_356_833_875;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -9.594_562_251_023_355;
const C43: f64 = -20.470_286_148_096_16;
const C51: f64 = 7.496_443_313_967_647;
const C52: f64 = -10.246_804_314_643_52;
const C53: f64 = -33.999_903_528_199_05;
const C54: f64 = 11.708_908_932_061_6;
const C61: f64 = 8.083_246_795_921_522;
const C62: f64 = -7.981_132_988_064_893;
const C63: f64 = -31.521_594_328_743_71;
const C64: f64 = 16.319_305_431_231_36;
const C65: f64 = -6.058_818_238_834_054;

/// `f`, `df/dy` and `df/dt` (where the system has one) at a point.
type Linearisation<const N: usize> = (SVector<f64, N>, SMatrix<f64, N, N>, Option<SVector<f64, N>>);

/// The integrator: tolerances, the step-size proposal carried between calls, counters.
#[derive(Debug, Clone, PartialEq)]
pub struct Rodas4<const N: usize> {
    /// Relative tolerance (default: `1e-6`).
    pub rtol: f64,
    /// Absolute tolerance per component (default: `1e-6` each).
    pub atol: SVector<f64, N>,
    /// Weight of the relative tolerance per component (default: `1.0` each). A component
    /// whose error matters in absolute terms only, like a wheel speed whose difference
    /// to the ground speed is the slip, gets 0.
    pub rtol_weight: SVector<f64, N>,
    /// Largest step size (default: `f64::INFINITY` s).
    pub h_max: f64,
    /// Most steps in one call of [`Rodas4::integrate`] (default: `1_000_000`, about 2 s of
    /// CPU for SingleTrack: a call that needs more fails with a message instead of
    /// blocking the master).
    pub max_steps: u64,
    /// Proposed size of the next step; 0 lets the first call choose (default: `0.0` s).
    pub h: f64,
    /// Proposed size of the first step of the next call, from the first accepted step of
    /// the last call; 0: none yet (default: `0.0` s). The first step is the smaller of
    /// this and [`Rodas4::h`].
    pub h_first: f64,
    /// Work counters.
    pub stats: Stats,
}

impl<const N: usize> Default for Rodas4<N> {
    fn default() -> Self {
        Rodas4 {
            rtol: 1e-6,
            atol: SVector::repeat(1e-6),
            rtol_weight: SVector::repeat(1.0),
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            h: 0.0,
            h_first: 0.0,
            stats: Stats::default(),
        }
    }
}

/// Position of the first non-finite component of `v`, if any.
pub(crate) fn first_non_finite<const N: usize>(v: &SVector<f64, N>) -> Option<usize> {
    v.as_slice().iter().position(|x| !x.is_finite())
}

/// The state component whose derivative or Jacobian row is not finite, if any.
pub(crate) fn non_finite_row<const N: usize, const C: usize>(
    f: &SVector<f64, N>,
    j: &SMatrix<f64, N, C>,
) -> Option<usize> {
    // A NaN or infinity makes the sum NaN or infinite; a finite sum clears all (the search
    // runs only when the sum is not finite, which an overflow alone may also cause).
    // Plain slice sums: nalgebra's iterators cost about 5 times the instructions here.
    let sum = |s: &[f64]| s.iter().fold(0.0, |a, &x| a + x);
    if (sum(f.as_slice()) + sum(j.as_slice())).is_finite() {
        return None;
    }
    first_non_finite(f).or_else(|| j.iter().position(|x| !x.is_finite()).map(|p| p % N))
}

/// Weighted max norm of the error estimate `e` of a step from `y0` to `y1`: every
/// component within its own tolerance `atol_i + rtol w_i max(|y0_i|, |y1_i|)`. (An RMS
/// norm lets one component carry sqrt(N) times its tolerance, which the wheel-slip outputs
/// magnify.) Shared by both integrators.
pub(crate) fn error_norm<const N: usize>(
    e: &SVector<f64, N>,
    y0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
    rtol: f64,
    atol: &SVector<f64, N>,
    rtol_weight: &SVector<f64, N>,
) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..N {
        let sk = atol[i] + rtol * rtol_weight[i] * y0[i].abs().max(y1[i].abs());
        worst = worst.max((e[i] / sk).abs());
    }
    worst
}

impl<const N: usize> Rodas4<N> {
    fn error_norm(&self, e: &SVector<f64, N>, y0: &SVector<f64, N>, y1: &SVector<f64, N>) -> f64 {
        error_norm(e, y0, y1, self.rtol, &self.atol, &self.rtol_weight)
    }

    /// Integrates `y` from `t0` to exactly `t1`. On success `y` holds the state at `t1`;
    /// on failure `y` is unchanged.
    pub fn integrate<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        y: &mut SVector<f64, N>,
        t0: f64,
        t1: f64,
    ) -> Result<(), Failure> {
        if t1 <= t0 {
            return Ok(());
        }
        let span = t1 - t0;
        let mut t = t0;
        let mut yn = *y;
        // A proposal below the time's resolution here (left by a tiny first call) is
        // no proposal: it could only fail as too small a step.
        let usable = |p: f64| p > 64.0 * f64::EPSILON * t0.abs().max(1.0);
        let mut h = if usable(self.h) { self.h } else { (span * 0.1).min(1e-3) };
        if usable(self.h_first) {
            h = h.min(self.h_first);
        }
        h = h.min(self.h_max);
        let mut h_first = None;
        let mut steps_here = 0u64;
        let mut reject_streak = 0u32;
        // The Jacobian (and df/dt) at yn stays valid across rejections at the same point.
        let mut jac: Option<Linearisation<N>> = None;
        loop {
            let remaining = t1 - t;
            // Land exactly on t1: take the remaining interval whole when it is close.
            let last = h >= remaining * (1.0 - 1e-12) || remaining - h < 1e-12 * t1.abs().max(1.0);
            let h_step = if last { remaining } else { h };
            if h_step <= 16.0 * f64::EPSILON * t.abs().max(1.0) && !last {
                return Err(Failure::StepTooSmall { t, h: h_step });
            }
            if steps_here >= self.max_steps {
                return Err(Failure::TooManySteps { t, steps: steps_here });
            }
            let (f0, j, ft) = match &jac {
                Some(fj) => *fj,
                None => {
                    let (f0, j) = sys.jacobian(t, &yn);
                    self.stats.jac_evals += 1;
                    if let Some(i) = non_finite_row(&f0, &j) {
                        return Err(Failure::NonFinite { t, component: i });
                    }
                    let ft = sys.time_derivative(t, &yn);
                    if let Some(ft) = &ft {
                        self.stats.time_derivative_evals += 1;
                        if let Some(i) = first_non_finite(ft) {
                            return Err(Failure::NonFinite { t, component: i });
                        }
                    }
                    jac = Some((f0, j, ft));
                    (f0, j, ft)
                }
            };
            let inv = 1.0 / (GAMMA * h_step);
            let mut w = -j;
            for i in 0..N {
                w[(i, i)] += inv;
            }
            let lu = Lu::factor(&w);
            self.stats.lu += 1;
            let Some(lu) = lu else {
                return Err(Failure::Singular { t, h: h_step });
            };
            let solve = |b: SVector<f64, N>| lu.solve(&b);
            let ih = 1.0 / h_step;
            // gamma_i h f_t, or nothing for an autonomous system.
            let tt = |g: f64, b: SVector<f64, N>| match &ft {
                Some(ft) => b + ft * (g * h_step),
                None => b,
            };
            let t_end = if last { t1 } else { t + h_step };
            let k1 = solve(tt(GAMMA1, f0));
            let f2 = sys.rhs(t + ALPHA2 * h_step, &(yn + k1 * A21));
            let k2 = solve(tt(GAMMA2, f2 + k1 * (C21 * ih)));
            let f3 = sys.rhs(t + ALPHA3 * h_step, &(yn + k1 * A31 + k2 * A32));
            let k3 = solve(tt(GAMMA3, f3 + (k1 * C31 + k2 * C32) * ih));
            let f4 = sys.rhs(t + ALPHA4 * h_step, &(yn + k1 * A41 + k2 * A42 + k3 * A43));
            let k4 = solve(tt(GAMMA4, f4 + (k1 * C41 + k2 * C42 + k3 * C43) * ih));
            let y5 = yn + k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54;
            let f5 = sys.rhs(t_end, &y5);
            let k5 = solve(f5 + (k1 * C51 + k2 * C52 + k3 * C53 + k4 * C54) * ih);
            let y6 = y5 + k5;
            let f6 = sys.rhs(t_end, &y6);
            let k6 = solve(f6 + (k1 * C61 + k2 * C62 + k3 * C63 + k4 * C64 + k5 * C65) * ih);
            let y_new = y6 + k6;
            self.stats.rhs_evals += 5;
            steps_here += 1;

            let err =
                if first_non_finite(&y_new).is_some() { f64::INFINITY } else { self.error_norm(&k6, &yn, &y_new) };
            if err <= 1.0 {
                self.stats.steps += 1;
                let after_rejection = reject_streak > 0;
                reject_streak = 0;
                t = t_end;
                yn = y_new;
                jac = None;
                // Step-size proposal, Hairer's safety 0.9 and factor limits [0.2, 6].
                let fac = (libm::pow(err, 0.25) / 0.9).clamp(1.0 / 6.0, 5.0);
                // Keep the proposal of the last full-size step when the final step was
                // only the remainder of the interval.
                let mut h_next = (h_step / fac).min(self.h_max);
                // What the first step of the next call may be: this proposal, before the
                // no-growth rule below (which would only ever let it shrink), and not
                // below the full-size proposal when this step was only the remainder of
                // the interval (a tiny communication step must not shrink the next one's
                // first step).
                h_first.get_or_insert(if last { h.max(h_next).min(self.h_max) } else { h_next });
                // As rodas.f: right after a rejection the step does not grow.
                if after_rejection {
                    h_next = h_next.min(h_step);
                }
                h = if last { h.max(h_next).min(self.h_max) } else { h_next };
                if last {
                    break;
                }
            } else {
                self.stats.rejected += 1;
                reject_streak += 1;
                let fac = if err.is_finite() { (libm::pow(err, 0.25) / 0.9).clamp(1.0, 5.0) } else { 4.0 };
                h = h_step / fac;
                if reject_streak > 50 {
                    return Err(Failure::StepTooSmall { t, h });
                }
            }
        }
        self.h = h;
        if let Some(hf) = h_first {
            self.h_first = hf;
        }
        *y = yn;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Linear test system y' = A y with a stiff and an oscillatory mode.
    struct Linear(SMatrix<f64, 3, 3>);
    impl OdeSystem<3> for Linear {
        fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
            self.0 * y
        }
        fn jacobian(&self, _t: f64, y: &SVector<f64, 3>) -> (SVector<f64, 3>, SMatrix<f64, 3, 3>) {
            (self.0 * y, self.0)
        }
    }

    fn system() -> Linear {
        // Eigenvalues -1e5 (stiff, like the wheel-slip mode) and -0.5 +- 2i.
        Linear(SMatrix::<f64, 3, 3>::new(-1e5, 0.0, 0.0, 0.0, -0.5, 2.0, 0.0, -2.0, -0.5))
    }

    fn exact(t: f64) -> SVector<f64, 3> {
        let e = (-0.5 * t).exp();
        SVector::<f64, 3>::new((-1e5 * t).exp(), e * (2.0 * t).cos(), -e * (2.0 * t).sin())
    }

    #[test]
    fn lands_exactly_on_every_stop_time_and_meets_the_tolerance() {
        let sys = system();
        for &rtol in &[1e-4, 1e-7, 1e-10] {
            let mut ig = Rodas4::<3> { rtol, atol: SVector::repeat(rtol), ..Default::default() };
            let mut y = SVector::<f64, 3>::new(1.0, 1.0, 0.0);
            let mut t = 0.0;
            // Irregular communication steps, including tiny ones.
            for (i, &dt) in [0.013, 1e-6, 0.25, 0.1, 1e-9, 0.7].iter().cycle().take(30).enumerate() {
                let t1 = t + dt;
                ig.integrate(&sys, &mut y, t, t1).unwrap_or_else(|e| panic!("step {i}: {e}"));
                t = t1;
            }
            let err = (y - exact(t)).amax();
            // Global error of a tolerance-proportional method: a small multiple of rtol.
            assert!(err < 20.0 * rtol, "rtol {rtol}: error {err:e}");
        }
    }

    #[test]
    fn fixed_step_convergence_is_fourth_order() {
        // Non-stiff part only, fixed steps (huge tolerance): error ratio at h and h/2.
        let sys = Linear(SMatrix::<f64, 3, 3>::new(-1.0, 0.0, 0.0, 0.0, -0.5, 2.0, 0.0, -2.0, -0.5));
        let run = |n: usize| {
            let mut y = SVector::<f64, 3>::new(1.0, 1.0, 0.0);
            let mut ig = Rodas4::<3> { rtol: 1e10, atol: SVector::repeat(1e10), ..Default::default() };
            let h = 1.0 / n as f64;
            for k in 0..n {
                ig.h = h;
                ig.integrate(&sys, &mut y, k as f64 * h, (k + 1) as f64 * h).unwrap();
            }
            let e1 = (-1.0f64).exp();
            let e = (-0.5f64).exp();
            (y - SVector::<f64, 3>::new(e1, e * 2f64.cos(), -e * 2f64.sin())).amax()
        };
        let (e1, e2) = (run(20), run(40));
        let order = (e1 / e2).log2();
        assert!((3.7..4.6).contains(&order), "observed order {order}");
    }

    #[test]
    fn l_stable_on_the_stiff_mode_with_huge_steps() {
        // h * lambda = -1e5: the stiff component must be damped to (almost) zero.
        let sys = system();
        let mut ig = Rodas4::<3> { rtol: 1e10, atol: SVector::repeat(1e10), ..Default::default() };
        ig.h = 1.0;
        let mut y = SVector::<f64, 3>::new(1.0, 0.0, 0.0);
        ig.integrate(&sys, &mut y, 0.0, 1.0).unwrap();
        // RODAS4's stability function vanishes at infinity; at z = -1e5 it is O(1/z).
        assert!(y[0].abs() < 1e-4, "stiff component {}", y[0]);
        assert_eq!((ig.stats.steps, ig.stats.rhs_evals, ig.stats.jac_evals, ig.stats.lu), (1, 5, 1, 1));
    }

    #[test]
    fn failure_leaves_the_state_unchanged() {
        struct Blowup;
        impl OdeSystem<1> for Blowup {
            fn rhs(&self, _t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
                SVector::<f64, 1>::new(if y[0] > 1.5 { f64::NAN } else { 1.0 })
            }
            fn jacobian(&self, t: f64, y: &SVector<f64, 1>) -> (SVector<f64, 1>, SMatrix<f64, 1, 1>) {
                (self.rhs(t, y), SMatrix::<f64, 1, 1>::zeros())
            }
        }
        let mut ig = Rodas4::<1>::default();
        let mut y = SVector::<f64, 1>::new(1.0);
        let r = ig.integrate(&Blowup, &mut y, 0.0, 2.0);
        assert!(r.is_err());
        assert_eq!(y[0], 1.0);
        assert_relative_eq!(y[0], 1.0);
    }

    #[test]
    fn a_call_past_its_step_budget_gives_up_leaving_the_state_and_proposals() {
        // The oscillatory mode of system() over 100 s at rtol 1e-10 needs thousands of
        // steps; with a budget of 50 the call stops after 50, with the state and the
        // step-size proposals as they were, so that the caller can report it.
        let sys = system();
        let mut ig = Rodas4::<3> {
            rtol: 1e-10,
            atol: SVector::repeat(1e-10),
            max_steps: 50,
            h: 1e-3,
            h_first: 1e-3,
            ..Default::default()
        };
        let mut y = SVector::<f64, 3>::new(1.0, 1.0, 0.0);
        let r = ig.integrate(&sys, &mut y, 0.0, 100.0);
        assert!(matches!(r, Err(Failure::TooManySteps { steps: 50, .. })), "{r:?}");
        assert!(r.unwrap_err().to_string().contains("more than 50 steps"));
        assert_eq!(y, SVector::<f64, 3>::new(1.0, 1.0, 0.0));
        assert_eq!((ig.h, ig.h_first), (1e-3, 1e-3));
        assert_eq!(ig.stats.steps + ig.stats.rejected, 50);
    }

    /// y' = -1000 (y - u): a stiff mode driven by a held input `u`.
    struct Held(f64);
    impl OdeSystem<1> for Held {
        fn rhs(&self, _t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
            SVector::<f64, 1>::new(-1000.0 * (y[0] - self.0))
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 1>) -> (SVector<f64, 1>, SMatrix<f64, 1, 1>) {
            (self.rhs(t, y), SMatrix::<f64, 1, 1>::new(-1000.0))
        }
    }

    /// 200 communication steps of 10 ms, the held input jumping at each (a sampled sine);
    /// returns (worst error against the exact solution, integrator counters).
    fn held_input_run(keep_first_step_proposal: bool) -> (f64, Stats) {
        let mut ig = Rodas4::<1> { rtol: 1e-6, atol: SVector::repeat(1e-6), ..Default::default() };
        let (mut y, mut exact, mut worst) = (SVector::<f64, 1>::new(0.0), 0.0f64, 0.0f64);
        for k in 0..200 {
            let u = (0.2 * k as f64).sin();
            if !keep_first_step_proposal {
                ig.h_first = 0.0;
            }
            ig.integrate(&Held(u), &mut y, k as f64 * 0.01, (k + 1) as f64 * 0.01).unwrap();
            // Exact: the deviation from u decays by exp(-1000 * 0.01) over the step.
            exact = u + (exact - u) * (-10.0f64).exp();
            worst = worst.max((y[0] - exact).abs());
        }
        (worst, ig.stats)
    }

    #[test]
    fn first_step_after_an_input_jump_starts_from_the_last_first_step() {
        let (err, with) = held_input_run(true);
        let (err_without, without) = held_input_run(false);
        // Each call starts a transient of size |u_k - u_{k-1}| <= 0.2; the last step of a
        // call proposes a step far too large for it. Starting from the last call's
        // first-step proposal leaves a rejection only where the jump grows a lot.
        // Without it, the first attempt of nearly every call is rejected (433 here); with
        // it only where the jump has grown much since the last call (35), for fewer
        // evaluations and the same accuracy.
        assert!(without.rejected >= 200, "{without:?}");
        assert!(with.rejected * 5 < without.rejected, "{with:?} vs {without:?}");
        assert!(with.rhs_evals < without.rhs_evals, "{with:?} vs {without:?}");
        // Both meet the tolerance. The mode decays by exp(-10) per call, so local errors do
        // not accumulate: the global error stays within one local tolerance,
        // atol + rtol max|y| <= 1e-6 + 1e-6 * 1 (|y| <= max|u| <= 1).
        assert!(err < 2e-6 && err_without < 2e-6, "{err:e}, {err_without:e}");
    }

    #[test]
    fn a_tiny_call_does_not_shrink_the_first_step_of_the_next() {
        // A master's tiny communication step (2e-15 s, then 1e-9 s) between 10 ms steps:
        // the first-step proposal keeps the size the last full step proposed, so the next
        // 10 ms call neither fails nor takes more steps than without the tiny ones.
        let run = |tiny: &[f64]| {
            let mut ig = Rodas4::<1> { rtol: 1e-6, atol: SVector::repeat(1e-6), ..Default::default() };
            let mut y = SVector::<f64, 1>::new(0.0);
            let mut t = 0.0;
            for k in 0..100 {
                let sys = Held((0.2 * k as f64).sin());
                if k == 50 {
                    for &dt in tiny {
                        ig.integrate(&sys, &mut y, t, t + dt).unwrap();
                        t += dt;
                    }
                }
                ig.integrate(&sys, &mut y, t, t + 0.01).unwrap();
                t += 0.01;
            }
            ig.stats
        };
        let plain = run(&[]);
        let with_tiny = run(&[2e-15, 1e-9]);
        // The tiny calls themselves take one step each.
        assert_eq!(with_tiny.steps, plain.steps + 2, "{with_tiny:?} vs {plain:?}");
        assert_eq!(with_tiny.rejected, plain.rejected, "{with_tiny:?} vs {plain:?}");
        // A first call of 1e-16 s leaves proposals no step could use (below the time's
        // resolution at the next call): the next call starts afresh instead of failing.
        let first = |tiny: bool| {
            let mut ig = Rodas4::<1> { rtol: 1e-6, atol: SVector::repeat(1e-6), ..Default::default() };
            let mut y = SVector::<f64, 1>::new(0.0);
            let t = if tiny { 1e-16 } else { 0.0 };
            if tiny {
                ig.integrate(&Held(1.0), &mut y, 0.0, t).unwrap();
            }
            ig.integrate(&Held(1.0), &mut y, t, 0.01).unwrap();
            ig.stats
        };
        let (fresh, after_tiny) = (first(false), first(true));
        assert_eq!(after_tiny.steps, fresh.steps + 1, "{after_tiny:?} vs {fresh:?}");
    }

    /// y' = A y + b(t) with b polynomial in t: exercises the time nodes and f_t terms.
    struct Forced {
        a: SMatrix<f64, 2, 2>,
        /// b(t) = b0 + b1 t
        b0: SVector<f64, 2>,
        b1: SVector<f64, 2>,
    }
    impl OdeSystem<2> for Forced {
        fn rhs(&self, t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            self.a * y + self.b0 + self.b1 * t
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 2>) -> (SVector<f64, 2>, SMatrix<f64, 2, 2>) {
            (self.rhs(t, y), self.a)
        }
        fn time_derivative(&self, _t: f64, _y: &SVector<f64, 2>) -> Option<SVector<f64, 2>> {
            Some(self.b1)
        }
    }

    #[test]
    fn non_autonomous_ramp_is_integrated_to_fourth_order_and_exactly_when_linear_in_t() {
        // y1' = -y1 + t, y2' = -1e4 (y2 - t): exact y1 = t - 1 + 2 e^{-t} from y1(0) = 1,
        // and the stiff y2 follows t - 1e-4 (1 - e^{-1e4 t}).
        let sys = Forced {
            a: SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 0.0, -1e4),
            b0: SVector::<f64, 2>::zeros(),
            b1: SVector::<f64, 2>::new(1.0, 1e4),
        };
        let exact = |t: f64| SVector::<f64, 2>::new(t - 1.0 + 2.0 * (-t).exp(), t - 1e-4 * (1.0 - (-1e4 * t).exp()));
        let run = |n: usize| {
            let mut y = SVector::<f64, 2>::new(1.0, 0.0);
            let mut ig = Rodas4::<2> { rtol: 1e10, atol: SVector::repeat(1e10), ..Default::default() };
            let h = 1.0 / n as f64;
            for k in 0..n {
                ig.h = h;
                ig.integrate(&sys, &mut y, k as f64 * h, (k + 1) as f64 * h).unwrap();
            }
            assert_eq!(ig.stats.time_derivative_evals, n as u64);
            (y[0] - exact(1.0)[0]).abs()
        };
        let (e1, e2) = (run(20), run(40));
        let order = (e1 / e2).log2();
        assert!((3.7..4.6).contains(&order), "observed order {order} ({e1:e}, {e2:e})");
        // Error-controlled run: meets the tolerance on both components.
        let mut ig = Rodas4::<2> { rtol: 1e-8, atol: SVector::repeat(1e-10), ..Default::default() };
        let mut y = SVector::<f64, 2>::new(1.0, 0.0);
        ig.integrate(&sys, &mut y, 0.0, 2.0).unwrap();
        let err = (y - exact(2.0)).amax();
        assert!(err < 1e-7, "error {err:e}");
        // Without the f_t terms (the autonomous formula applied to a ramp) the method is
        // only first order in the forcing: the same fixed steps are far less accurate.
        struct NoFt<'a>(&'a Forced);
        impl OdeSystem<2> for NoFt<'_> {
            fn rhs(&self, t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
                self.0.rhs(t, y)
            }
            fn jacobian(&self, t: f64, y: &SVector<f64, 2>) -> (SVector<f64, 2>, SMatrix<f64, 2, 2>) {
                self.0.jacobian(t, y)
            }
        }
        let mut y = SVector::<f64, 2>::new(1.0, 0.0);
        let mut ig = Rodas4::<2> { rtol: 1e10, atol: SVector::repeat(1e10), ..Default::default() };
        for k in 0..20 {
            ig.h = 0.05;
            ig.integrate(&NoFt(&sys), &mut y, k as f64 * 0.05, (k + 1) as f64 * 0.05).unwrap();
        }
        let e_no_ft = (y[0] - exact(1.0)[0]).abs();
        assert!(e_no_ft > 100.0 * e1, "without f_t {e_no_ft:e} vs with {e1:e}");
    }
}
