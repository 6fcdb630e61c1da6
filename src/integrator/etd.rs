//! ETDRK4, the fourth-order exponential Runge-Kutta method of Cox & Matthews (J. Comput.
//! Phys. 176, 2002), with the stiff states' rows of the Jacobian as its linear part.
//!
//! For `y' = f(t, y)` split as `y' = A y + n(t, y)`, `n = f - A y`, one step is
//!
//! ```text
//! a = e^{hA/2} y + (h/2) phi1(hA/2) n(t, y)
//! b = e^{hA/2} y + (h/2) phi1(hA/2) n(t + h/2, a)
//! c = e^{hA/2} a + (h/2) phi1(hA/2) (2 n(t + h/2, b) - n(t, y))
//! y1 = e^{hA} y + h [(phi1 - 3 phi2 + 4 phi3) n(t, y)
//!                    + 2 (phi2 - 2 phi3) (n(t + h/2, a) + n(t + h/2, b))
//!                    + (4 phi3 - phi2) n(t + h, c)]                 (phi_k = phi_k(hA))
//! ```
//!
//! with `phi_0(z) = e^z`, `phi_{k+1}(z) = (phi_k(z) - 1/k!)/z`. It is exact for a linear
//! system whose stiff part `A` carries: the wheel-slip transient that a held input's jump
//! starts is followed exactly at any step size, where a Rosenbrock method must resolve it
//! in small steps (`cargo bench --bench step_floor`).
//!
//! `A` is the rows of `J = df/dy` that belong to the stiff states `w`, taken once per call,
//! and zero elsewhere. When no stiff state's derivative depends on another stiff state
//! (the block `J_ww` is diagonal, `c`), with the other states `s` and `B = J_ws`,
//!
//! ```text
//! A = [[0, 0], [B, diag(c)]]   and   phi_k(tau A) = [[I/k!, 0], [tau phi_{k+1}(tau c) B, phi_k(tau c)]]
//! ```
//!
//! (from `A^j = [[0, 0], [diag(c)^(j-1) B, diag(c)^j]]`), so only scalar phi functions are
//! needed. A coupled block is refused ([`Failure::CoupledStiffStates`]). The rest of the
//! system is treated explicitly, so its own eigenvalues must stay within the reach of an
//! explicit method at the step size; error control sees to that, and a caller falls back
//! to an implicit method when a call takes more than `max_steps`.
//!
//! Error estimate: `y1 - c`, the difference to the last stage, a second-order approximation
//! of the same point; the step-size exponent is therefore 1/3. In a stiff row whose forcing
//! changes in time (an input ramped by `fmi2SetRealInputDerivatives`), `c` lags the
//! quasi-steady value by about `n'/c_i^2` whatever the step size, so the estimate stays
//! above the true error there, and the steps are several times smaller than they need be
//! (a ramped drive torque); the results stay accurate, and at worst the call goes to
//! RODAS4. An embedded pair would fix this. Everything is fixed-size on the stack: nothing
//! is allocated per step.

use nalgebra::{SMatrix, SVector};

use super::rodas4::{error_norm, first_non_finite, non_finite_row, Failure, OdeSystem, Stats};

/// Largest `|J_ii| (t1 - t0)` over the explicitly treated states that a call accepts: well
/// inside the real stability interval of a fourth-order explicit method (-2.78).
pub const EXPLICIT_REACH: f64 = 1.0;

/// `phi_0(z) .. phi_5(z)`: by the recurrence for `|z| >= 1`, by the series below (where
/// the recurrence would cancel).
fn phis(z: f64) -> [f64; 6] {
    const INV_FACT: [f64; 6] = [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0];
    let mut p = [0.0; 6];
    if z.abs() < 1.0 {
        // phi_k(z) = sum_j z^j / (j + k)!; 25 terms leave < 1/25! relative.
        for (k, pk) in p.iter_mut().enumerate() {
            let (mut sum, mut term) = (0.0, INV_FACT[k]);
            for j in 0..25 {
                sum += term;
                term *= z / (j + k + 1) as f64;
            }
            *pk = sum;
        }
    } else {
        p[0] = z.exp();
        for k in 0..5 {
            p[k + 1] = (p[k] - INV_FACT[k]) / z;
        }
    }
    p
}

/// The linear part: the stiff rows of the Jacobian, and the phi values for one step size.
#[derive(Clone, Copy)]
struct StiffRows<const N: usize> {
    /// Number of stiff states.
    k: usize,
    idx: [usize; N],
    /// Row `i` of `B` (the stiff state's row of J, its stiff entries zeroed).
    b: [SVector<f64, N>; N],
    /// Diagonal `J_ww`.
    c: [f64; N],
    /// `phi_0..5(tau c_i)` for `tau = h/2` ([0]) and `h` ([1]).
    ph: [[[f64; 6]; N]; 2],
    h: f64,
}

impl<const N: usize> StiffRows<N> {
    fn new(j: &SMatrix<f64, N, N>, stiff: &[usize], t: f64) -> Result<StiffRows<N>, Failure> {
        let mut r = StiffRows { k: stiff.len(), idx: [0; N], b: [SVector::zeros(); N], c: [0.0; N], ph: [[[0.0; 6]; N]; 2], h: f64::NAN };
        for (i, &w) in stiff.iter().enumerate() {
            r.idx[i] = w;
            r.b[i] = j.row(w).transpose();
            r.c[i] = j[(w, w)];
            for &o in stiff {
                if o != w && r.b[i][o] != 0.0 {
                    return Err(Failure::CoupledStiffStates { t, row: w, column: o });
                }
                r.b[i][o] = 0.0;
            }
        }
        Ok(r)
    }

    fn set_step(&mut self, h: f64) {
        if h != self.h {
            for i in 0..self.k {
                self.ph[0][i] = phis(0.5 * h * self.c[i]);
                self.ph[1][i] = phis(h * self.c[i]);
            }
            self.h = h;
        }
    }

    /// `A v`.
    fn apply(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        let mut r = SVector::zeros();
        for i in 0..self.k {
            let w = self.idx[i];
            r[w] = self.c[i] * v[w] + self.b[i].dot(v);
        }
        r
    }

    /// `phi_k(tau A) v`, `tau = h/2` (`half`) or `h`.
    fn phi(&self, k: usize, half: bool, v: &SVector<f64, N>) -> SVector<f64, N> {
        const INV_FACT: [f64; 5] = [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0];
        let tau = if half { 0.5 * self.h } else { self.h };
        let ph = &self.ph[if half { 0 } else { 1 }];
        let mut r = v * INV_FACT[k];
        for i in 0..self.k {
            let w = self.idx[i];
            r[w] = ph[i][k] * v[w] + ph[i][k + 1] * tau * self.b[i].dot(v);
        }
        r
    }
}

/// The integrator: tolerances, the step-size proposal carried between calls, counters.
#[derive(Debug, Clone, PartialEq)]
pub struct Etdrk4<const N: usize> {
    /// Relative tolerance (default: `1e-6`).
    pub rtol: f64,
    /// Absolute tolerance per component (default: `1e-6` each).
    pub atol: SVector<f64, N>,
    /// Weight of the relative tolerance per component (default: `1.0` each).
    pub rtol_weight: SVector<f64, N>,
    /// Most steps in one call before it gives up, leaving the state unchanged (default:
    /// `24`): the caller's signal to use an implicit method for this interval.
    pub max_steps: u64,
    /// Proposed size of the next step; 0 lets the first call choose (default: `0.0` s).
    pub h: f64,
    /// Proposed size of the first step of the next call, as [`super::Rodas4::h_first`]
    /// (default: `0.0` s, none yet).
    pub h_first: f64,
    /// Work counters.
    pub stats: Stats,
}

impl<const N: usize> Default for Etdrk4<N> {
    fn default() -> Self {
        Etdrk4 { rtol: 1e-6, atol: SVector::repeat(1e-6), rtol_weight: SVector::repeat(1.0), max_steps: 24, h: 0.0, h_first: 0.0, stats: Stats::default() }
    }
}

impl<const N: usize> Etdrk4<N> {
    /// `(f, J)` at `(t, y)`, counted, or the component that is not finite.
    fn checked_jacobian<S: OdeSystem<N>>(&mut self, sys: &S, t: f64, y: &SVector<f64, N>) -> Result<(SVector<f64, N>, SMatrix<f64, N, N>), Failure> {
        let (f, j) = sys.jacobian(t, y);
        self.stats.jac_evals += 1;
        match non_finite_row(&f, &j) {
            Some(component) => Err(Failure::NonFinite { t, component }),
            None => Ok((f, j)),
        }
    }

    /// Integrates `y` from `t0` to exactly `t1` with the rows of `stiff` as the linear part.
    /// On success `y` holds the state at `t1`; on failure `y` and the step-size proposals
    /// are unchanged, and the counters include the work spent.
    pub fn integrate<S: OdeSystem<N>>(&mut self, sys: &S, y: &mut SVector<f64, N>, t0: f64, t1: f64, stiff: &[usize]) -> Result<(), Failure> {
        if t1 <= t0 {
            return Ok(());
        }
        let (f0, j) = self.checked_jacobian(sys, t0, y)?;
        // The explicit part must stay within an explicit method's reach over the interval,
        // or the steps shrink to its stability limit (at low speed, the floored slip
        // denominators make the body's own rates stiff): a cheap refusal instead.
        let span = t1 - t0;
        let rate = (0..N).filter(|i| !stiff.contains(i)).map(|i| j[(i, i)].abs()).fold(0.0, f64::max);
        if rate * span > EXPLICIT_REACH {
            return Err(Failure::ExplicitPartStiff { t: t0, rate });
        }
        let mut a = StiffRows::new(&j, stiff, t0)?;
        let (mut t, mut yn) = (t0, *y);
        let mut h = if self.h > 0.0 { self.h } else { (span * 0.1).min(1e-3) };
        if self.h_first > 0.0 {
            h = h.min(self.h_first);
        }
        let mut h_first = None;
        let mut attempts = 0u64;
        let mut fn0 = f0 - a.apply(&yn); // n(t, yn), valid for the current yn
        let mut a_at = t0; // where A was taken
        loop {
            let remaining = t1 - t;
            let last = h >= remaining * (1.0 - 1e-12) || remaining - h < 1e-12 * t1.abs().max(1.0);
            let hs = if last { remaining } else { h };
            if attempts >= self.max_steps {
                return Err(Failure::TooManySteps { t, steps: attempts });
            }
            if hs <= 16.0 * f64::EPSILON * t.abs().max(1.0) && !last {
                return Err(Failure::StepTooSmall { t, h: hs });
            }
            attempts += 1;
            a.set_step(hs);
            let n = |tt: f64, v: &SVector<f64, N>| sys.rhs(tt, v) - a.apply(v);
            // e^{tau A} v + tau phi_1(tau A) w = v + tau phi_1(tau A) (A v + w).
            let half = |v: &SVector<f64, N>, w: &SVector<f64, N>| v + a.phi(1, true, &(a.apply(v) + w)) * (0.5 * hs);
            let th = t + 0.5 * hs;
            let sa = half(&yn, &fn0);
            let na = n(th, &sa);
            let sb = half(&yn, &na);
            let nb = n(th, &sb);
            let sc = half(&sa, &(nb * 2.0 - fn0));
            let t_end = if last { t1 } else { t + hs };
            let nc = n(t_end, &sc);
            self.stats.rhs_evals += 3;
            let p = |k: usize, v: &SVector<f64, N>| a.phi(k, false, v);
            let nab = na + nb;
            // y1 = y + h [phi1 (A y + n0) + phi2 (2 (na + nb) - 3 n0 - nc) + 4 phi3 (n0 - (na + nb) + nc)]
            let y_new = yn + (p(1, &(a.apply(&yn) + fn0)) + p(2, &(nab * 2.0 - fn0 * 3.0 - nc)) + p(3, &((fn0 - nab + nc) * 4.0))) * hs;
            let err = if first_non_finite(&y_new).is_some() {
                f64::INFINITY
            } else {
                error_norm(&(y_new - sc), &yn, &y_new, self.rtol, &self.atol, &self.rtol_weight)
            };
            if err <= 1.0 {
                self.stats.steps += 1;
                // Safety 0.9, exponent 1/3 (second-order estimate), factor limits [1/5, 6].
                let fac = (err.cbrt() / 0.9).clamp(1.0 / 6.0, 5.0);
                let h_next = hs / fac;
                h = if last { h.max(h_next) } else { h_next };
                h_first.get_or_insert(h);
                t = t_end;
                yn = y_new;
                if last {
                    break;
                }
                fn0 = sys.rhs(t, &yn) - a.apply(&yn);
                self.stats.rhs_evals += 1;
            } else {
                self.stats.rejected += 1;
                let fac = if err.is_finite() { (err.cbrt() / 0.9).clamp(1.0, 5.0) } else { 4.0 };
                h = hs / fac;
                // A taken at an earlier point may have missed a change of the stiff
                // rates (a wheel that starts to stick): take it anew here.
                if a_at != t {
                    let (f, j) = self.checked_jacobian(sys, t, &yn)?;
                    a = StiffRows::new(&j, stiff, t)?;
                    fn0 = f - a.apply(&yn);
                    a_at = t;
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
    use nalgebra::SMatrix;

    #[test]
    fn phi_functions_match_their_closed_forms_on_both_sides_of_the_switch() {
        for &z in &[-50.0, -3.0, -1.0 - 1e-12, -1.0 + 1e-12, -0.3, 1e-9, 0.0, 0.5] {
            let p = phis(z);
            if z == 0.0 {
                assert_eq!(p, [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0]);
                continue;
            }
            // phi_1..3 from their definitions where they do not cancel badly (|z| >= 0.3);
            // near the switch both sides agree with each other.
            let e = z.exp();
            let closed = [e, (e - 1.0) / z, (e - 1.0 - z) / (z * z), (e - 1.0 - z - z * z / 2.0) / (z * z * z)];
            for k in 0..4 {
                let tol = if z.abs() >= 0.3 { 1e-12 * closed[k].abs().max(1e-3) } else { f64::INFINITY };
                assert!((p[k] - closed[k]).abs() <= tol, "phi_{k}({z}) = {} vs {}", p[k], closed[k]);
            }
        }
        let (below, above) = (phis(-1.0 + 1e-12), phis(-1.0 - 1e-12));
        for k in 0..6 {
            // The arguments differ by 2e-12, so may the values (relative, |phi_k'/phi_k| < 1).
            assert!((below[k] - above[k]).abs() <= 1e-11 * below[k].abs(), "phi_{k} jumps at |z| = 1");
        }
    }

    /// y' = J y + b with constant J whose stiff rows (1, 2) are uncoupled, and a slow part.
    struct Linear {
        j: SMatrix<f64, 3, 3>,
        b: SVector<f64, 3>,
    }
    impl OdeSystem<3> for Linear {
        fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
            self.j * y + self.b
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 3>) -> (SVector<f64, 3>, SMatrix<f64, 3, 3>) {
            (self.rhs(t, y), self.j)
        }
    }

    /// y0' = -0.5 y0 + 1 (slow, explicit); y1' = -a y1 + 3 y0 + 1 and y2' = -b y2 - y0
    /// (stiff rows, each depending on the slow state only).
    fn linear(a: f64, b: f64) -> Linear {
        Linear { j: SMatrix::<f64, 3, 3>::new(-0.5, 0.0, 0.0, 3.0, -a, 0.0, -1.0, 0.0, -b), b: SVector::<f64, 3>::new(1.0, 1.0, 0.0) }
    }

    /// The solution from y = (1, 0, 0): y0 = 2 - e^{-t/2}, and each stiff state by
    /// variation of constants against the two exponentials.
    fn exact(a: f64, b: f64, t: f64) -> SVector<f64, 3> {
        let l = 0.5;
        let y0 = 2.0 - (-l * t).exp();
        // y1' = -a y1 + 7 - 3 e^{-lt}; y2' = -b y2 - 2 + e^{-lt}; both from 0.
        let y1 = 7.0 / a * (1.0 - (-a * t).exp()) - 3.0 / (a - l) * ((-l * t).exp() - (-a * t).exp());
        let y2 = -2.0 / b * (1.0 - (-b * t).exp()) + 1.0 / (b - l) * ((-l * t).exp() - (-b * t).exp());
        SVector::<f64, 3>::new(y0, y1, y2)
    }

    /// 50 calls of 10 ms: (worst error against the exact solution, attempted steps).
    fn linear_run(a: f64, b: f64) -> (f64, u64) {
        let sys = linear(a, b);
        let mut ig = Etdrk4::<3> { rtol: 1e-8, atol: SVector::repeat(1e-10), ..Default::default() };
        let mut y = SVector::<f64, 3>::new(1.0, 0.0, 0.0);
        let mut worst: f64 = 0.0;
        for k in 0..50 {
            let t = k as f64 * 0.01;
            ig.integrate(&sys, &mut y, t, t + 0.01, &[1, 2]).unwrap();
            worst = worst.max((y - exact(a, b, t + 0.01)).amax());
        }
        assert_eq!(ig.stats.jac_evals, 50);
        (worst, ig.stats.steps + ig.stats.rejected)
    }

    #[test]
    fn the_stiff_rates_cost_no_steps() {
        // h a = 20 and 200: a Rosenbrock method keeps 16 % of such a transient per step
        // (RODAS4's R(-20)) and must resolve it; here the stiff part is exact, so the steps
        // are those the slow part needs, whatever the stiff rates.
        let (e1, n1) = linear_run(2000.0, 900.0);
        let (e2, n2) = linear_run(20000.0, 9000.0);
        assert!(e1 < 1e-7 && e2 < 1e-7, "errors {e1:e}, {e2:e}");
        assert!(n2 <= n1 + n1 / 10, "{n2} steps at 10 times the stiff rates vs {n1}");
    }

    #[test]
    fn fixed_steps_converge_at_fourth_order_on_the_slow_part() {
        // Non-stiff nonlinear: y0' = -y0^2 (explicit), y1' = -y1 + y0 (linear part -1).
        struct Nonlinear;
        impl OdeSystem<2> for Nonlinear {
            fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
                SVector::<f64, 2>::new(-y[0] * y[0], -y[1] + y[0])
            }
            fn jacobian(&self, t: f64, y: &SVector<f64, 2>) -> (SVector<f64, 2>, SMatrix<f64, 2, 2>) {
                (self.rhs(t, y), SMatrix::<f64, 2, 2>::new(-2.0 * y[0], 0.0, 1.0, -1.0))
            }
        }
        let run = |n: usize| {
            let mut ig = Etdrk4::<2> { rtol: 1e9, atol: SVector::repeat(1e9), ..Default::default() };
            let mut y = SVector::<f64, 2>::new(1.0, 0.0);
            let h = 1.0 / n as f64;
            for k in 0..n {
                (ig.h, ig.h_first) = (h, h);
                ig.integrate(&Nonlinear, &mut y, k as f64 * h, (k + 1) as f64 * h, &[1]).unwrap();
            }
            // y0 = 1/(1 + t): at t = 1, 1/2 exactly.
            (y[0] - 0.5).abs()
        };
        let (e1, e2) = (run(10), run(20));
        let order = (e1 / e2).log2();
        assert!((3.6..4.6).contains(&order), "observed order {order} ({e1:e}, {e2:e})");
    }

    #[test]
    fn coupled_stiff_states_and_a_stiff_explicit_part_are_refused_leaving_the_state() {
        let mut sys = linear(2000.0, 900.0);
        sys.j[(1, 2)] = 5.0; // stiff state 1 now depends on stiff state 2
        let mut ig = Etdrk4::<3>::default();
        let mut y = SVector::<f64, 3>::new(1.0, 0.0, 0.0);
        let r = ig.integrate(&sys, &mut y, 0.0, 0.01, &[1, 2]);
        assert_eq!(r, Err(Failure::CoupledStiffStates { t: 0.0, row: 1, column: 2 }));
        assert_eq!(y, SVector::<f64, 3>::new(1.0, 0.0, 0.0));
        // State 0 at -500 1/s over 10 ms: 5 times the explicit reach.
        let mut sys = linear(2000.0, 900.0);
        sys.j[(0, 0)] = -500.0;
        let r = ig.integrate(&sys, &mut y, 0.0, 0.01, &[1, 2]);
        assert_eq!(r, Err(Failure::ExplicitPartStiff { t: 0.0, rate: 500.0 }));
        assert_eq!(y, SVector::<f64, 3>::new(1.0, 0.0, 0.0));
        assert_eq!((ig.h, ig.h_first, ig.stats.steps), (0.0, 0.0, 0));
    }
}
