//! ETDRK4, the fourth-order exponential Runge-Kutta method of Cox & Matthews (J. Comput.
//! Phys. 176, 2002), with the Jacobian's block of the stiff states and the states they
//! couple to as its linear part.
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
//! with `phi_0(z) = e^z`, `phi_{k+1}(z) = (phi_k(z) - 1/k!)/z`. It is exact for `y' = A y +
//! b` with constant `b`: the wheel-slip transient that a held input's jump starts is
//! followed exactly at any step size, where a Rosenbrock method must resolve it in small
//! steps (`cargo bench --bench step_floor`).
//!
//! `A` is the leading block of `J = df/dy` over the states `0..K`, `K = S + W` (where the
//! block has a split, the matrix the split represents, within 1e-8 of the block: see
//! [`Split`]), which the model orders first: `S` slow states, then `W` stiff ones (for SingleTrack the body
//! velocities and the yaw rate, then the two wheel speeds). The Jacobian is taken once per
//! call; `A` is the previous call's where that one is within [`MAX_LINEAR_DRIFT`] of it
//! ([`drift`]; its split and phi functions then serve again), else the new block. `A` is
//! taken anew at a later point of the call where a step is rejected or the steps have
//! shrunk to a quarter of the first one tried with it. It is zero elsewhere: the other states
//! (the pose) are treated explicitly. With `Z` that block,
//!
//! ```text
//! A = [[Z, 0], [0, 0]]   and   phi_k(tau A) = [[phi_k(tau Z), 0], [0, I/k!]]
//! ```
//!
//! and `phi_k(tau Z)` from the split of `Z` into its slow and stiff invariant subspaces
//! ([`Split`]), which needs the phi functions of an `S x S` and a `W x W` matrix only; where
//! the split does not exist or its iterations converge too slowly (the wheel rates are not
//! stiff against the body's, as in sustained wheelspin), from the phi functions of the
//! whole `K x K` block. The block holds the wheel-slip mode together with its coupling into
//! the body's motion (`dv_x/dt` depends on the wheel speeds through the slip, and the wheel
//! speeds on `v_x`): on the benchmark's sine steer one 10 ms step per communication step is
//! off by 1.2e-5 of a signal's range, where the wheel-speed rows alone as `A` (scalar phi
//! functions, the design before this one) left 8.6e-4, because the slip couples the wheel
//! speeds into `dv_x/dt` with a large gain that the explicit part then carried (`cargo
//! bench --bench step_floor`, here and at commit afd536a). Only the block's `K` columns of
//! the Jacobian are taken ([`OdeSystem::jacobian_columns`]: `K` dual directions instead of
//! `N`). The states outside the block must stay within the reach of an explicit method at
//! the step size (for the vehicle models the pose, which has no rate of its own: their
//! tests check it on the Jacobian); where they do not, the steps shrink to the explicit
//! stability limit, and the call gives up after `max_steps`, leaving the state, so that
//! the caller takes an implicit method for it.
//!
//! A call divides its interval into equal steps, so that the phi functions are computed
//! once per call and step size (after a rejection, or where fewer steps would do, the rest
//! of the interval is divided anew). A call's last step proposes no smaller step than the
//! proposal the call was divided from, so that a tiny call does not shrink the next one's
//! steps; in one-step calls only a rejection lowers the proposal then.
//!
//! Error estimate: `y1 - c`, the difference to the last stage, a second-order approximation
//! of the same point; the step-size exponent is therefore 1/3. It overstates the error
//! where the solution is smooth (the benchmark takes 1.3 steps per communication step at
//! 1e-6 where one meets the bound), but it sees the error made inside the transient after
//! an input's jump. An embedded estimate from the FSAL stage, `h (4 phi3 - phi2)(hA)
//! (n(t + h, c) - n(t + h, y1))`, compares two points after the transient has decayed
//! (`e^{h lambda / 2}` is about 1e-2 at 10 ms) and misses it. Everything is fixed-size on
//! the stack: nothing is allocated per step.

use nalgebra::{SMatrix, SVector};

use super::phi::{mul_vec, phis, Mat, Phis, Split};
use super::rodas4::{error_norm, first_non_finite, non_finite_row, Failure, OdeSystem, Stats};

const INV_FACT: [f64; 4] = [1.0, 1.0, 0.5, 1.0 / 6.0];

/// The linear part: the Jacobian's leading `K x K` block (`K = S + W`) with its phi
/// functions for one step size, from its split where it has one (then the block the split
/// represents, within 1e-8 of the Jacobian's), else from the whole block.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Block<const S: usize, const W: usize, const K: usize> {
    Split(Split<S, W>),
    Whole { z: Mat<K>, phis: Option<(f64, Phis<K>)> },
}

impl<const S: usize, const W: usize, const K: usize> Block<S, W, K> {
    /// From the Jacobian's first `K` columns (or more).
    #[cfg(test)]
    fn new<const N: usize, const C: usize>(j: &SMatrix<f64, N, C>) -> Self {
        Self::from_block(&std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)])))
    }

    /// From the Jacobian's leading `K x K` block (a pure function of it: a linearization
    /// rebuilt from a serialized block is the same, bit for bit).
    fn from_block(z: &Mat<K>) -> Self {
        let (d, e, b, c) = Self::quarters(z);
        match Split::new(&d, &e, &b, &c) {
            Some(split) => Block::Split(split),
            None => Block::Whole { z: *z, phis: None },
        }
    }

    /// Makes `self` [`Block::from_block`]`(z)` in place: where it is of the same kind
    /// already, only the parts are written, not the whole block with the storage of its
    /// phi functions (about 9 kB for DoubleTrack, whose copy cost 9,700 instructions per
    /// linearization).
    fn rebuild(&mut self, z: &Mat<K>) {
        let (d, e, b, c) = Self::quarters(z);
        match self {
            Block::Split(split) => {
                if !split.rebuild(&d, &e, &b, &c) {
                    *self = Block::Whole { z: *z, phis: None };
                }
            }
            Block::Whole { z: zz, phis } => match Split::new(&d, &e, &b, &c) {
                Some(split) => *self = Block::Split(split),
                None => (*zz, *phis) = (*z, None),
            },
        }
    }

    /// `Z = [[d, e], [b, c]]`: the slow, coupling and stiff quarters.
    #[allow(clippy::type_complexity)]
    fn quarters(z: &Mat<K>) -> (Mat<S>, [[f64; W]; S], [[f64; S]; W], Mat<W>) {
        (
            std::array::from_fn(|r| std::array::from_fn(|c| z[r][c])),
            std::array::from_fn(|r| std::array::from_fn(|c| z[r][S + c])),
            std::array::from_fn(|r| std::array::from_fn(|c| z[S + r][c])),
            std::array::from_fn(|r| std::array::from_fn(|c| z[S + r][S + c])),
        )
    }

    fn parts<const N: usize>(v: &SVector<f64, N>) -> ([f64; S], [f64; W]) {
        (std::array::from_fn(|i| v[i]), std::array::from_fn(|i| v[S + i]))
    }

    /// `r` with the block's rows set to `(u_s, u_w)`.
    fn with_parts<const N: usize>(mut r: SVector<f64, N>, (u_s, u_w): ([f64; S], [f64; W])) -> SVector<f64, N> {
        for i in 0..S {
            r[i] = u_s[i];
        }
        for i in 0..W {
            r[S + i] = u_w[i];
        }
        r
    }

    /// `r` with the block's rows set to `u`.
    fn with_block<const N: usize>(mut r: SVector<f64, N>, u: [f64; K]) -> SVector<f64, N> {
        for i in 0..K {
            r[i] = u[i];
        }
        r
    }

    fn head<const N: usize>(v: &SVector<f64, N>) -> [f64; K] {
        std::array::from_fn(|i| v[i])
    }

    /// `A v`.
    fn apply<const N: usize>(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        match self {
            Block::Split(split) => {
                let (v_s, v_w) = Self::parts(v);
                Self::with_parts(SVector::zeros(), split.apply_z(&v_s, &v_w))
            }
            Block::Whole { z, .. } => Self::with_block(SVector::zeros(), mul_vec(z, &Self::head(v))),
        }
    }

    /// Makes the phi functions those of `h`; `false` if they are not finite.
    fn set_step(&mut self, h: f64) -> bool {
        match self {
            Block::Split(split) => split.set_step(h),
            Block::Whole { z, phis: ph } => {
                if ph.is_some_and(|(hp, _)| hp == h) {
                    return true;
                }
                *ph = phis(&z.map(|r| r.map(|x| x * h))).map(|p| (h, p));
                ph.is_some()
            }
        }
    }

    /// The step size the phi functions are made for, if any.
    fn phi_step(&self) -> Option<f64> {
        match self {
            Block::Split(split) => split.phi_step(),
            Block::Whole { phis, .. } => phis.as_ref().map(|(h, _)| *h),
        }
    }

    /// `phi_k(tau A) v`, `tau = h/2` (`half`) or `h`, for the step size of [`Block::set_step`].
    fn phi<const N: usize>(&self, k: usize, half: bool, v: &SVector<f64, N>) -> SVector<f64, N> {
        match self {
            Block::Split(split) => {
                let (v_s, v_w) = Self::parts(v);
                Self::with_parts(v * INV_FACT[k], split.apply(k, half, &v_s, &v_w))
            }
            Block::Whole { phis: ph, .. } => {
                let Some((_, p)) = ph else { unreachable!("set_step comes first") };
                let m = if half { &p.half[k] } else { &p.full[k] };
                Self::with_block(v * INV_FACT[k], mul_vec(m, &Self::head(v)))
            }
        }
    }

    /// Where the block has a split: `base` with the block's rows set to `f(split, v_s,
    /// v_w)` of `v`'s; else `whole()`.
    // Inlined, so that the closures become the direct calls they stand for (otherwise 0.3 %
    // more instructions on the sine steers).
    #[allow(clippy::type_complexity)]
    #[inline(always)]
    fn by_split<const N: usize>(
        &self,
        v: &SVector<f64, N>,
        base: SVector<f64, N>,
        f: impl FnOnce(&Split<S, W>, &[f64; S], &[f64; W]) -> ([f64; S], [f64; W]),
        whole: impl FnOnce() -> SVector<f64, N>,
    ) -> SVector<f64, N> {
        match self {
            Block::Split(split) => {
                let (v_s, v_w) = Self::parts(v);
                Self::with_parts(base, f(split, &v_s, &v_w))
            }
            Block::Whole { .. } => whole(),
        }
    }

    /// `v` in the block's coordinates: the split's (in which the block is `diag(P, Q)`)
    /// where it has one, else the states' own; the rows outside the block as they are.
    fn coords_of<const N: usize>(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        self.by_split(v, *v, Split::coords_of, || *v)
    }

    /// Back from the block's coordinates ([`Block::coords_of`]).
    fn states_of<const N: usize>(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        self.by_split(x, *x, Split::states_of, || *x)
    }

    /// `A x` in the block's coordinates.
    fn apply_in_coords<const N: usize>(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        self.by_split(x, SVector::zeros(), Split::apply_in_coords, || self.apply(x))
    }

    /// `phi_k(tau A) x` in the block's coordinates, as [`Block::phi`].
    fn phi_in_coords<const N: usize>(&self, k: usize, half: bool, x: &SVector<f64, N>) -> SVector<f64, N> {
        self.by_split(x, x * INV_FACT[k], |split, s, w| split.phi_in_coords(k, half, s, w), || self.phi(k, half, x))
    }

    /// Whether the block has its split (for the tests).
    #[cfg(test)]
    fn is_split(&self) -> bool {
        matches!(self, Block::Split(_))
    }
}

/// The integrator: tolerances, the step-size proposal carried between calls, counters.
/// Small: the linear part a caller keeps across calls lives beside it, in
/// [`Linearizations`], so that a caller can work on a copy of the integrator and commit it
/// on success without copying the kept block and its phi functions.
#[derive(Debug, Clone, PartialEq)]
pub struct Etdrk4<const N: usize, const S: usize, const W: usize, const K: usize> {
    /// Relative tolerance (default: `1e-6`).
    pub rtol: f64,
    /// Absolute tolerance per component (default: `1e-6` each).
    pub atol: SVector<f64, N>,
    /// Weight of the relative tolerance per component (default: `1.0` each).
    pub rtol_weight: SVector<f64, N>,
    /// Most steps in one call before it gives up, leaving the state unchanged (default:
    /// `24`): the caller's signal to use an implicit method for this interval. Not applied
    /// to [`Etdrk4::fixed_steps`], whose count the caller bounds.
    pub max_steps: u64,
    /// Proposed size of the next step; 0 lets the first call choose (default: `0.0` s).
    pub h: f64,
    /// Proposed size of the first step of the next call, as [`super::Rodas4::h_first`]
    /// (default: `0.0` s, none yet).
    pub h_first: f64,
    /// Work counters.
    pub stats: Stats,
    /// `n > 0`: every call takes exactly `n` equal steps with one linear part taken at its
    /// start, accepted without error control (a bounded, constant cost per call for
    /// real-time use); nothing is kept for the next call, and the step-size proposals are
    /// left as they are. `0` (the default): error control.
    pub fixed_steps: u64,
    /// A call keeps the previous call's linear part while its [`drift`] from the Jacobian
    /// at the call's start is below this (default: [`MAX_LINEAR_DRIFT`]; 0: never): see
    /// [`Etdrk4::integrate_with`].
    pub max_drift: f64,
}

/// The default of [`Etdrk4::max_drift`]: the bound on `h |J - A|` (scaled by the states'
/// error weights, [`drift`]) below which a kept linear part is used instead of the one at
/// the call's start. Measured on the benchmark's manoeuvres (`cargo xtask bench`,
/// docs/performance.md).
pub const MAX_LINEAR_DRIFT: f64 = 0.05;

/// A linearization: the Jacobian block it was made from (what is serialized: the split and
/// the phi functions are pure functions of it and of the step size, so a restored instance
/// rebuilds the same ones), the block with its phi functions cached for the last step size,
/// and the first step size tried with it (the reference of the rule that takes `A` anew
/// where the steps have shrunk to a quarter).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Linearization<const S: usize, const W: usize, const K: usize> {
    z: Mat<K>,
    block: Block<S, W, K>,
    first_h: f64,
}

/// The linear part kept from one call of [`Etdrk4::integrate_with`] to the next, and a
/// second slot for the linearizations a call takes: integrator state, owned by the caller
/// beside the integrator and serialized with the FMU state (its Jacobian block and first
/// step size, [`Linearizations::kept_block`] and [`Linearizations::set_kept`]).
///
/// A call reads the kept slot without changing what it represents (it only caches phi
/// functions for a step size there, a pure function of the block), writes new
/// linearizations into the other slot, and returns a [`Keep`] that the caller commits
/// where the step as a whole succeeds: a failed step leaves the kept linearization as it
/// was, and nothing of the several kilobytes is copied per call.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Linearizations<const S: usize, const W: usize, const K: usize> {
    slots: [Option<Linearization<S, W, K>>; 2],
    /// The slot of the kept linearization (None: none; the next call makes its linear part
    /// from its own Jacobian).
    kept: Option<usize>,
}

/// What a call of [`Etdrk4::integrate_with`] leaves to keep: the slot holding the linear
/// part it ended with, or none. Committed by [`Linearizations::commit`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[must_use]
pub struct Keep(Option<usize>);

impl<const S: usize, const W: usize, const K: usize> Linearizations<S, W, K> {
    /// The kept linearization's Jacobian block and first step size, for the serialized FMU
    /// state.
    pub fn kept_block(&self) -> Option<(Mat<K>, f64)> {
        let l = self.slots[self.kept?].as_ref()?;
        Some((l.z, l.first_h))
    }

    /// Whether a linearization is kept.
    pub fn is_kept(&self) -> bool {
        self.kept.is_some()
    }

    /// Restores a kept linearization from [`Linearizations::kept_block`] (None: none, the
    /// next call makes its linear part anew). `Err`, leaving `self` unchanged, where the block is not
    /// finite or the step size not > 0.
    pub fn set_kept(&mut self, kept: Option<(Mat<K>, f64)>) -> Result<(), String> {
        let Some((z, first_h)) = kept else {
            self.kept = None;
            return Ok(());
        };
        if z.iter().flatten().any(|x| !x.is_finite()) {
            return Err("the kept Jacobian block is not finite".into());
        }
        if !(first_h > 0.0) {
            return Err(format!("the kept linearization's step size {first_h} is not > 0"));
        }
        self.slots[0] = Some(Linearization { z, block: Block::from_block(&z), first_h });
        self.kept = Some(0);
        Ok(())
    }

    /// Drops the kept linearization: the next call makes its linear part from the Jacobian
    /// where it starts (after the state was set from outside, at initialization, after a
    /// fallback to RODAS4).
    pub fn forget(&mut self) {
        self.kept = None;
    }

    /// Makes what a successful call left the kept linearization.
    pub fn commit(&mut self, keep: Keep) {
        self.kept = keep.0;
    }
}

/// Makes `slot` the linearization of the Jacobian block `z` (no step tried with it yet),
/// in place where the slot has been used before (every call after the first), and gives
/// its block.
fn install<'a, const S: usize, const W: usize, const K: usize>(
    slot: &'a mut Option<Linearization<S, W, K>>,
    z: &Mat<K>,
) -> &'a Block<S, W, K> {
    let l = match slot {
        Some(l) => {
            (l.z, l.first_h) = (*z, f64::INFINITY);
            l.block.rebuild(z);
            l
        }
        None => slot.insert(Linearization { z: *z, block: Block::from_block(z), first_h: f64::INFINITY }),
    };
    &l.block
}

/// The size of the equal steps, at most `h` (up to rounding), that `span` is divided into.
fn equal_step(span: f64, h: f64) -> f64 {
    span / (span / h * (1.0 - 1e-12)).ceil().max(1.0)
}

/// How far the linear part `a` is from the Jacobian block `z` over a step of `h`, in the
/// states' error scales `scale` (rtol's and atol's weights of each state):
///
/// ```text
/// drift = h ||D^-1 (z - a) D||_inf,  D = diag(scale)
/// ```
///
/// the largest rate, per unit of the scaled state, that the explicit remainder takes on
/// because `A` is not the Jacobian, times the step: ETDRK4 is consistent with any `A` (what
/// `A` misses goes to the remainder) and stays stable and accurate while this is small.
/// The norm, not a bound of the spectral radius such as `||M^4||^(1/4)`: that one let the
/// wheels' changing coupling to the body speed (a large `d(omega')/d v_x` that moves no
/// eigenvalue) pass, and the last-stage estimate then missed the error (the 10 ms sine
/// steer 7.2e-6 off at rtol 1e-6 instead of 3.2e-7; docs/performance.md).
pub fn drift<const K: usize>(z: &Mat<K>, a: &Mat<K>, scale: &[f64; K], h: f64) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..K {
        let row: f64 = (0..K).map(|j| (z[i][j] - a[i][j]).abs() * scale[j]).sum();
        let rate = row / scale[i];
        // A row that is not a number (a zero or NaN scale) is no evidence of a small drift.
        if rate.is_nan() {
            return f64::INFINITY;
        }
        worst = worst.max(rate);
    }
    h * worst
}

impl<const N: usize, const S: usize, const W: usize, const K: usize> Default for Etdrk4<N, S, W, K> {
    fn default() -> Self {
        Etdrk4 {
            rtol: 1e-6,
            atol: SVector::repeat(1e-6),
            rtol_weight: SVector::repeat(1.0),
            max_steps: 24,
            h: 0.0,
            h_first: 0.0,
            stats: Stats::default(),
            fixed_steps: 0,
            max_drift: MAX_LINEAR_DRIFT,
        }
    }
}

impl<const N: usize, const S: usize, const W: usize, const K: usize> Etdrk4<N, S, W, K> {
    /// `f` and the Jacobian's block columns at `(t, y)`, counted, or the component that is
    /// not finite.
    fn checked_jacobian<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        t: f64,
        y: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, SMatrix<f64, N, K>), Failure> {
        let (f, j) = sys.jacobian_columns::<K>(t, y);
        self.stats.jac_evals += 1;
        match non_finite_row(&f, &j) {
            Some(component) => Err(Failure::NonFinite { t, component }),
            None => Ok((f, j)),
        }
    }

    /// The linear part `A` taken at `(t, y)` into `slot` (with the Jacobian block it was
    /// made from), and `n(t, y) = f - A y` there.
    fn linearize<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        t: f64,
        y: &SVector<f64, N>,
        slot: &mut Option<Linearization<S, W, K>>,
    ) -> Result<SVector<f64, N>, Failure> {
        let (f, z) = self.block_jacobian(sys, t, y)?;
        self.stats.linear_parts += 1;
        Ok(f - install(slot, &z).apply(y))
    }

    /// As [`Etdrk4::linearize`], with the call's start `(t0, f0, z0)` (its right-hand side
    /// and Jacobian block): at `t = t0` the linear part is made from them, the state being
    /// the call's first, instead of taking the same Jacobian again.
    fn relinearize<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        t: f64,
        y: &SVector<f64, N>,
        (t0, f0, z0): (f64, &SVector<f64, N>, &Mat<K>),
        slot: &mut Option<Linearization<S, W, K>>,
    ) -> Result<SVector<f64, N>, Failure> {
        if t != t0 {
            return self.linearize(sys, t, y, slot);
        }
        self.stats.linear_parts += 1;
        Ok(f0 - install(slot, z0).apply(y))
    }

    /// `f` and the Jacobian's leading `K x K` block at `(t, y)`, counted.
    fn block_jacobian<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        t: f64,
        y: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, Mat<K>), Failure> {
        let (f, j) = self.checked_jacobian(sys, t, y)?;
        Ok((f, std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)]))))
    }

    /// Integrates `y` from `t0` to exactly `t1` with the Jacobian's block over the states
    /// `0..S + W` (`W` stiff ones last) as the linear part, taken at `t0`. On success `y`
    /// holds the state at `t1`; on failure `y` and the step-size proposals are unchanged,
    /// and the counters include the work spent.
    pub fn integrate<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        y: &mut SVector<f64, N>,
        t0: f64,
        t1: f64,
    ) -> Result<(), Failure> {
        let mut lin = Linearizations::default();
        self.integrate_with(sys, y, t0, t1, &mut lin, false).map(|_| ())
    }

    /// As [`Etdrk4::integrate`], with `lin`'s kept linear part where `reuse` is true, it
    /// has one and it is close to the Jacobian at `t0`: within [`Etdrk4::max_drift`] by
    /// [`drift`] over the first step. The Jacobian is taken at `t0` either way; a kept
    /// linear part saves its split and phi functions (the phi functions where the step
    /// size is the one they were last made for). The [`Keep`] returned names the linear
    /// part this call ended with; the caller commits it with [`Linearizations::commit`]
    /// where its step as a whole succeeds.
    pub fn integrate_with<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        y: &mut SVector<f64, N>,
        t0: f64,
        t1: f64,
        lin: &mut Linearizations<S, W, K>,
        reuse: bool,
    ) -> Result<Keep, Failure> {
        const { assert!(K == S + W && K <= N, "the linear block is S + W states of the state") };
        if t1 <= t0 {
            return Ok(Keep(lin.kept));
        }
        if self.fixed_steps > 0 {
            return self.fixed(sys, y, t0, t1, lin).map(|()| Keep(None));
        }
        let span = t1 - t0;
        // New linearizations go to the slot that is not the kept one, which stays as it
        // was for the caller to keep where this call fails.
        let fresh = if lin.kept == Some(0) { 1 } else { 0 };
        let (mut t, mut yn) = (t0, *y);
        // A proposal below the time's resolution here (left by a tiny first call) is
        // no proposal: it could only fail as too small a step.
        let usable = |p: f64| p > 64.0 * f64::EPSILON * t0.abs().max(1.0);
        let mut h = if usable(self.h) { self.h } else { (span * 0.1).min(1e-3) };
        if usable(self.h_first) {
            h = h.min(self.h_first);
        }
        // The Jacobian block at t0, and A: the kept linear part where the caller allows it
        // and it has drifted less than max_drift from that block over the first step
        // (then its split and phi functions serve again), else that block's. The slot of
        // A (and of the block it was made from), where A was taken (NaN: in an earlier
        // call; a rejected step then takes it anew, as the steps' shrinking does) and the
        // first step tried with it in this call (infinite: none yet).
        let (f0, z0) = self.block_jacobian(sys, t0, y)?;
        let first_step = equal_step(span, h);
        let scale: [f64; K] = std::array::from_fn(|i| self.rtol * self.rtol_weight[i] * y[i].abs() + self.atol[i]);
        let kept = lin.kept.filter(|&k| {
            reuse && lin.slots[k].as_ref().is_some_and(|l| drift(&z0, &l.z, &scale, first_step) < self.max_drift)
        });
        // `snap`: the kept linear part's first step size, whose phi functions it holds.
        let (mut a_at, mut a_h, mut cur, snap) = match kept {
            Some(k) => (f64::NAN, f64::INFINITY, k, lin.slots[k].as_ref().map_or(f64::NAN, |l| l.first_h)),
            None => {
                install(&mut lin.slots[fresh], &z0);
                self.stats.linear_parts += 1;
                (t0, f64::INFINITY, fresh, f64::NAN)
            }
        };
        let Some(l) = &lin.slots[cur] else { unreachable!("A's slot holds a linearization") };
        let mut fn0 = f0 - l.block.apply(y);
        let mut h_first = None;
        let mut attempts = 0u64;
        let mut hs = 0.0; // the equal steps the rest of the interval is divided into; 0: divide
        loop {
            let remaining = t1 - t;
            if hs == 0.0 {
                hs = equal_step(remaining, h);
            }
            // The last step ends exactly at t1, its size hs (what the phi functions are
            // for) differing from the rest by rounding only. A rest that would leave a
            // sliver below 1e-12 t1 after hs is the last step too: of size hs where it
            // differs from it by a few ulps of t1 only, else taken whole (new phi
            // functions).
            let mut last = hs >= remaining * (1.0 - 1e-12);
            if !last && remaining - hs < 1e-12 * t1.abs().max(1.0) {
                last = true;
                if remaining - hs > 4.0 * f64::EPSILON * t1.abs().max(1.0) {
                    hs = remaining;
                }
            }
            // The last step of a call whose length differs from the first step tried with a
            // kept linear part by rounding only (a master passing t(k+1) - t(k) for h: a
            // few ulps of t) is of that size, whose phi functions it holds: the same work,
            // and the same trajectory, whichever way the master computes its step size.
            if last && a_at.is_nan() && (hs - snap).abs() <= 1e-10 * snap + 8.0 * f64::EPSILON * t1.abs() {
                hs = snap;
            }
            if attempts >= self.max_steps {
                return Err(Failure::TooManySteps { t, steps: attempts });
            }
            if hs <= 16.0 * f64::EPSILON * t.abs().max(1.0) && !last {
                return Err(Failure::StepTooSmall { t, h: hs });
            }
            // Steps shrunk to a quarter of the first one tried with A, where A was not
            // taken: the rates have moved away from A (an explicit remainder that grows
            // stiff keeps the steps at its stability limit without a rejection). A anew.
            if a_at != t && a_h.is_finite() && hs * 4.0 < a_h {
                fn0 = self.relinearize(sys, t, &yn, (t0, &f0, &z0), &mut lin.slots[fresh])?;
                (a_at, a_h, cur) = (t, f64::INFINITY, fresh);
            }
            if a_h == f64::INFINITY {
                a_h = hs;
            }
            attempts += 1;
            let t_end = if last { t1 } else { t + hs };
            let Some(l) = &mut lin.slots[cur] else { unreachable!("A's slot holds a linearization") };
            let err = match self.stages(sys, &mut l.block, t, t_end, hs, &yn, &fn0) {
                Ok((y_new, sc)) => {
                    let e = error_norm(&(y_new - sc), &yn, &y_new, self.rtol, &self.atol, &self.rtol_weight);
                    if e <= 1.0 {
                        yn = y_new;
                    }
                    e
                }
                Err(_) => f64::INFINITY,
            };
            if err <= 1.0 {
                self.stats.steps += 1;
                // Safety 0.9, exponent 1/3 (second-order estimate), factor limits [1/5, 6].
                let fac = (libm::cbrt(err) / 0.9).clamp(1.0 / 6.0, 5.0);
                // A call's last step proposes no smaller step than the proposal it was
                // divided from: its size may be the interval's, not the estimate's (a tiny
                // call must not shrink the next), and in one-step calls only a rejection
                // lowers the proposal, the last-stage estimate overstating the error.
                h = if last { h.max(hs / fac) } else { hs / fac };
                h_first.get_or_insert(h);
                t = t_end;
                if last {
                    break;
                }
                // Keep the division (and the phi functions) unless the steps must shrink or
                // a new division takes fewer steps.
                let rest = t1 - t;
                if h < hs || (rest / h * (1.0 - 1e-12)).ceil() < (rest / hs).round() {
                    hs = 0.0;
                }
                fn0 = sys.rhs(t, &yn) - l.block.apply(&yn);
                self.stats.rhs_evals += 1;
            } else {
                self.stats.rejected += 1;
                let fac = if err.is_finite() { (libm::cbrt(err) / 0.9).clamp(1.0, 5.0) } else { 4.0 };
                let tried = hs;
                h = hs / fac;
                hs = 0.0;
                // A taken at an earlier point may have missed a change of the stiff
                // rates (a wheel that starts to stick): take it anew here.
                if a_at != t {
                    // One kept from an earlier call (a_at NaN) takes the blame: the same
                    // step again with the fresh one. Lowering the proposal here would cost
                    // more than the retry: the last-stage estimate overstates the error of
                    // smooth steps, so the calls after it stayed at two steps each where
                    // one was enough (the brake-in-turn: 120 calls, 519 steps against 390;
                    // docs/performance.md).
                    if a_at.is_nan() {
                        h = tried;
                    }
                    fn0 = self.relinearize(sys, t, &yn, (t0, &f0, &z0), &mut lin.slots[fresh])?;
                    (a_at, a_h, cur) = (t, f64::INFINITY, fresh);
                }
            }
        }
        self.h = h;
        if let Some(hf) = h_first {
            self.h_first = hf;
        }
        *y = yn;
        if let Some(l) = &mut lin.slots[cur] {
            l.first_h = a_h;
        }
        Ok(Keep(Some(cur)))
    }

    /// One ETDRK4 step of size `hs` from `(t, yn)` to `t_end` with the linear part `a`
    /// (its phi functions made those of `hs`) and `fn0 = n(t, yn)`: the new state and the
    /// last stage `c` (the error estimate is their difference), or `Err` where the phi
    /// functions (`None`) or the new state (the first component that is not) are not
    /// finite. Three right-hand sides, counted.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn stages<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        a: &mut Block<S, W, K>,
        t: f64,
        t_end: f64,
        hs: f64,
        yn: &SVector<f64, N>,
        fn0: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), Option<usize>> {
        let made = a.phi_step() != Some(hs);
        if !a.set_step(hs) {
            return Err(None);
        }
        self.stats.phi_sets += made as u64;
        let a = &*a;
        // The stages' linear algebra in the block's coordinates, where A and its phi
        // functions are block-diagonal (`diag(P, Q)` for a split block): a vector crosses
        // into them once (the state, n0 and each right-hand side) and back once (each
        // stage's increment), instead of twice per product with A or a phi function
        // (about half the split's products per step). The stages themselves stay in the
        // states' coordinates as increments of `yn`, so that no round trip rounds the state.
        let y_c = a.coords_of(yn);
        let n0 = a.coords_of(fn0);
        // n(v) in the coordinates: the right-hand side's, less A v (given v's coordinates).
        let n = |tt: f64, v: &SVector<f64, N>, av_c: &SVector<f64, N>| a.coords_of(&sys.rhs(tt, v)) - av_c;
        // tau phi_1(tau A) (A v + w): the increment of e^{tau A} v + tau phi_1(tau A) w over v.
        let half = |av_w: &SVector<f64, N>| a.phi_in_coords(1, true, av_w) * (0.5 * hs);
        let th = t + 0.5 * hs;
        let ay = a.apply_in_coords(&y_c);
        let ay_n0 = ay + n0;
        let inc_a = half(&ay_n0);
        let sa = yn + a.states_of(&inc_a);
        let aa = ay + a.apply_in_coords(&inc_a);
        let na = n(th, &sa, &aa);
        let inc_b = half(&(ay + na));
        let sb = yn + a.states_of(&inc_b);
        let nb = n(th, &sb, &(ay + a.apply_in_coords(&inc_b)));
        let inc_c = half(&(aa + (nb * 2.0 - n0)));
        let sc = sa + a.states_of(&inc_c);
        let nc = n(t_end, &sc, &(aa + a.apply_in_coords(&inc_c)));
        self.stats.rhs_evals += 3;
        let p = |k: usize, v: &SVector<f64, N>| a.phi_in_coords(k, false, v);
        let nab = na + nb;
        // y1 = y + h [phi1 (A y + n0) + phi2 (2 (na + nb) - 3 n0 - nc) + 4 phi3 (n0 - (na + nb) + nc)]
        let inc = (p(1, &ay_n0) + p(2, &(nab * 2.0 - n0 * 3.0 - nc)) + p(3, &((n0 - nab + nc) * 4.0))) * hs;
        let y_new = yn + a.states_of(&inc);
        if let Some(component) = first_non_finite(&y_new) {
            return Err(Some(component));
        }
        Ok((y_new, sc))
    }

    /// [`Etdrk4::fixed_steps`] equal steps from `t0` to exactly `t1`, every one accepted,
    /// with one linear part taken at `t0` (into `lin`'s free slot; the kept one is left as
    /// it was): a Jacobian, a split and one set of phi functions, `3 n + (n - 1)` right-hand
    /// sides. `Err` where a stage or the state is not finite (nothing falls back), or the
    /// steps are below the time's resolution; `y` is then unchanged. The proposals `h`,
    /// `h_first` are left as they are, for error control where the caller returns to it.
    fn fixed<Sys: OdeSystem<N>>(
        &mut self,
        sys: &Sys,
        y: &mut SVector<f64, N>,
        t0: f64,
        t1: f64,
        lin: &mut Linearizations<S, W, K>,
    ) -> Result<(), Failure> {
        let n = self.fixed_steps;
        let hs = (t1 - t0) / n as f64;
        if hs <= 16.0 * f64::EPSILON * t1.abs().max(1.0) {
            return Err(Failure::StepTooSmall { t: t0, h: hs });
        }
        let fresh = if lin.kept == Some(0) { 1 } else { 0 };
        let mut fn0 = self.linearize(sys, t0, y, &mut lin.slots[fresh])?;
        let Some(l) = &mut lin.slots[fresh] else { unreachable!("linearize fills its slot") };
        let mut yn = *y;
        for k in 0..n {
            let t = t0 + k as f64 * hs;
            let t_end = if k + 1 == n { t1 } else { t0 + (k + 1) as f64 * hs };
            let (y_new, _) = self
                .stages(sys, &mut l.block, t, t_end, hs, &yn, &fn0)
                .map_err(|c| Failure::NonFinite { t, component: c.unwrap_or(0) })?;
            yn = y_new;
            self.stats.steps += 1;
            if k + 1 < n {
                fn0 = sys.rhs(t_end, &yn) - l.block.apply(&yn);
                self.stats.rhs_evals += 1;
            }
        }
        *y = yn;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    /// y' = J y + b with constant J.
    struct Linear<const N: usize> {
        j: SMatrix<f64, N, N>,
        b: SVector<f64, N>,
    }
    impl<const N: usize> OdeSystem<N> for Linear<N> {
        fn rhs(&self, _t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
            self.j * y + self.b
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
            (self.rhs(t, y), self.j)
        }
    }

    /// y0' = -0.5 y0 + 1 (slow); y1' = -a y1 + 3 y0 + 1 and y2' = -b y2 - y0 (stiff, each
    /// driven by the slow state), y3' = y0 (outside the block: a position integrating a
    /// velocity).
    fn linear(a: f64, b: f64) -> Linear<4> {
        #[rustfmt::skip]
        let j = SMatrix::<f64, 4, 4>::new(
            -0.5, 0.0, 0.0, 0.0,
            3.0, -a, 0.0, 0.0,
            -1.0, 0.0, -b, 0.0,
            1.0, 0.0, 0.0, 0.0,
        );
        Linear { j, b: SVector::<f64, 4>::new(1.0, 1.0, 0.0, 0.0) }
    }

    /// The solution from y = (1, 0, 0, 0): y0 = 2 - e^{-t/2}, each stiff state by variation
    /// of constants against the two exponentials, y3 as the integral of y0.
    fn exact(a: f64, b: f64, t: f64) -> SVector<f64, 4> {
        let l = 0.5;
        let (el, ea, eb) = ((-l * t).exp(), (-a * t).exp(), (-b * t).exp());
        let y0 = 2.0 - el;
        // y1' = -a y1 + 7 - 3 e^{-lt}; y2' = -b y2 - 2 + e^{-lt}; both from 0.
        let y1 = 7.0 / a * (1.0 - ea) - 3.0 / (a - l) * (el - ea);
        let y2 = -2.0 / b * (1.0 - eb) + 1.0 / (b - l) * (el - eb);
        SVector::<f64, 4>::new(y0, y1, y2, 2.0 * t - (1.0 - el) / l)
    }

    /// 50 calls of 10 ms with the block 0..3 (state 0 slow, 1 and 2 stiff): (worst error against the exact solution
    /// relative to the solution's size, attempted steps).
    fn linear_run(a: f64, b: f64) -> (f64, u64) {
        let sys = linear(a, b);
        let mut ig = Etdrk4::<4, 1, 2, 3> { rtol: 1e-8, atol: SVector::repeat(1e-10), ..Default::default() };
        let mut y = SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0);
        let mut worst: f64 = 0.0;
        for k in 0..50 {
            let t = k as f64 * 0.01;
            ig.integrate(&sys, &mut y, t, t + 0.01).unwrap();
            let x = exact(a, b, t + 0.01);
            worst = worst.max((y - x).amax() / x.amax());
        }
        assert_eq!(ig.stats.jac_evals, 50);
        (worst, ig.stats.steps + ig.stats.rejected)
    }

    #[test]
    fn a_linear_block_costs_no_steps_whatever_its_stiffness() {
        // h a = 20 and 200: a Rosenbrock method keeps 16 % of such a transient per step
        // (RODAS4's R(-20)) and must resolve it. Here the block is the exact linear part:
        // its stages are exact, and the steps are those the explicit state y3 needs (the
        // integral of y0 by the stages' quadrature), the same for 10 times the stiff rates.
        let (e1, n1) = linear_run(2000.0, 900.0);
        let (e2, n2) = linear_run(20000.0, 9000.0);
        assert!(e1 < 1e-9 && e2 < 1e-9, "errors {e1:e}, {e2:e}");
        assert_eq!(n1, n2, "{n2} steps at 10 times the stiff rates vs {n1}");
    }

    /// y0' = -y0^2 (nonlinear, slow), y1' = -50 y1 + y0 (stiff).
    struct Nonlinear;
    impl OdeSystem<2> for Nonlinear {
        fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            SVector::<f64, 2>::new(-y[0] * y[0], -50.0 * y[1] + y[0])
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 2>) -> (SVector<f64, 2>, SMatrix<f64, 2, 2>) {
            (self.rhs(t, y), SMatrix::<f64, 2, 2>::new(-2.0 * y[0], 0.0, 1.0, -50.0))
        }
    }

    /// Error at t = 1 of y0 = 1/(1 + t) after `n` fixed steps.
    fn nonlinear_run(n: usize) -> f64 {
        let mut ig = Etdrk4::<2, 1, 1, 2> { rtol: 1e9, atol: SVector::repeat(1e9), ..Default::default() };
        let mut y = SVector::<f64, 2>::new(1.0, 0.0);
        let h = 1.0 / n as f64;
        for k in 0..n {
            (ig.h, ig.h_first) = (h, h);
            ig.integrate(&Nonlinear, &mut y, k as f64 * h, (k + 1) as f64 * h).unwrap();
        }
        (y[0] - 0.5).abs()
    }

    #[test]
    fn fixed_steps_converge_at_fourth_order_on_a_nonlinear_problem() {
        let (e1, e2) = (nonlinear_run(10), nonlinear_run(20));
        let order = (e1 / e2).log2();
        assert!((3.6..4.6).contains(&order), "observed order {order} ({e1:e}, {e2:e})");
    }

    /// `e^{tJ} y + int_0^t e^{sJ} ds b` for a constant linear system, from nalgebra's
    /// exponential of the augmented matrix `[[J, b], [0, 0]]`.
    fn linear_exact(sys: &Linear<4>, y: &SVector<f64, 4>, t: f64) -> SVector<f64, 4> {
        let mut m = SMatrix::<f64, 5, 5>::zeros();
        for r in 0..4 {
            for c in 0..4 {
                m[(r, c)] = sys.j[(r, c)] * t;
            }
            m[(r, 4)] = sys.b[r] * t;
        }
        let e = m.exp();
        SVector::<f64, 4>::from_fn(|r, _| (0..4).map(|c| e[(r, c)] * y[c]).sum::<f64>() + e[(r, 4)])
    }

    #[test]
    fn a_coupled_block_is_integrated_exactly_split_or_whole() {
        // The slow state driven by the stiff ones (E != 0, the wheel speeds' pull on v_x):
        // the split's Sylvester part is then at work. And a block whose "stiff" state is
        // slower than the slow one: no split, the whole block's phi functions. Both exact
        // (one 10 ms call, one step) against the exponential of the augmented matrix, and
        // the explicit state with them.
        let mut coupled = linear(2000.0, 900.0);
        coupled.j[(0, 1)] = 30.0;
        coupled.j[(0, 2)] = -20.0;
        let mut unseparated = linear(0.1, 900.0);
        unseparated.j[(0, 1)] = 2.0;
        unseparated.j[(2, 2)] = 0.0; // outside the block 0..2 here: no rate of its own
        assert!(Block::<1, 2, 3>::new(&coupled.j).is_split());
        assert!(!Block::<1, 1, 2>::new(&unseparated.j).is_split());
        one_call_is_exact::<1, 2, 3>(&coupled, "split");
        one_call_is_exact::<1, 1, 2>(&unseparated, "whole");
    }

    /// One 10 ms call, one step, from y0 = 1 with the stiff states on their quasi-steady
    /// values (so that y0 is smooth), with the block 0..K: against the exponential of the
    /// augmented matrix.
    fn one_call_is_exact<const S: usize, const W: usize, const K: usize>(sys: &Linear<4>, what: &str) {
        let y = SVector::<f64, 4>::new(1.0, 4.0 / 2000.0, -1.0 / 900.0, 0.0);
        let mut ig = Etdrk4::<4, S, W, K> { rtol: 1e9, atol: SVector::repeat(1e9), h: 0.01, ..Default::default() };
        let mut y1 = y;
        ig.integrate(sys, &mut y1, 0.0, 0.01).unwrap();
        assert_eq!(ig.stats.steps, 1);
        let x = linear_exact(sys, &y, 0.01);
        for r in 0..K {
            assert!((y1[r] - x[r]).abs() <= 1e-13 * x[r].abs().max(1.0), "{what}, state {r}: {} vs {}", y1[r], x[r]);
        }
        // State 3 (y3' = y0) from the stages' quadrature, fourth order in the smooth part
        // of y0 (about h^5/2880 |y0''''| = 3.5e-14 |y0''''|); the start on the first-order
        // quasi-steady values leaves a transient of about 1e-6 in the stiff states, which
        // reaches y0 through E (30 of it) and costs ~1e-11 more. The stages' half-step phi
        // functions decide it (the full-step ones in their place: 1e-6 off).
        assert!((y1[3] - x[3]).abs() <= 1e-10, "{what}, state 3: {} vs {}", y1[3], x[3]);
    }

    /// y0' = -0.5 y0 + 1 (slow), y1' = -5e4 y1 + y0 (stiff), whose first Jacobian comes
    /// without the stiff rate: a linear part that is wrong where it was taken.
    struct WrongFirst(std::cell::Cell<u32>);
    impl OdeSystem<2> for WrongFirst {
        fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            SVector::<f64, 2>::new(-0.5 * y[0] + 1.0, -5e4 * y[1] + y[0])
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 2>) -> (SVector<f64, 2>, SMatrix<f64, 2, 2>) {
            self.0.set(self.0.get() + 1);
            let rate = if self.0.get() == 1 { 0.0 } else { -5e4 };
            (self.rhs(t, y), SMatrix::<f64, 2, 2>::new(-0.5, 0.0, 1.0, rate))
        }
    }

    /// y0' = -0.5 y0 + 1 (slow) and y1' = -2000 (1 + c t) y1 + y0 (stiff, its rate growing
    /// by the fraction c per second).
    struct Drifting(f64);
    impl OdeSystem<2> for Drifting {
        fn rhs(&self, t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            SVector::<f64, 2>::new(-0.5 * y[0] + 1.0, -2000.0 * (1.0 + self.0 * t) * y[1] + y[0])
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 2>) -> (SVector<f64, 2>, SMatrix<f64, 2, 2>) {
            (self.rhs(t, y), SMatrix::<f64, 2, 2>::new(-0.5, 0.0, 1.0, -2000.0 * (1.0 + self.0 * t)))
        }
    }

    #[test]
    fn a_drift_without_a_scale_is_infinite() {
        // A zero or NaN error scale leaves its row 0/0 or NaN: no evidence of a small drift.
        let (z, a) = ([[0.0, 0.0], [0.0, 1.0]], [[0.0; 2]; 2]);
        assert_eq!(drift(&z, &a, &[1.0, 0.0], 0.01), f64::INFINITY);
        assert_eq!(drift(&z, &a, &[1.0, f64::NAN], 0.01), f64::INFINITY);
        assert!((drift(&z, &a, &[1.0, 2.0], 0.01) - 0.01).abs() < 1e-15);
    }

    #[test]
    fn a_kept_linear_part_serves_until_it_drifts_past_the_bound() {
        // 50 calls of 10 ms, one step each. The kept A's drift after k calls is the stiff
        // rate's change times the step: 0.01 * 2000 * c * 0.01 k = 0.2 c k (the one entry
        // that changes is on the diagonal, so the scales cancel). With c = 0 one linear
        // part serves every call; with c = 0.01 the drift passes 0.05 after 25 calls, so
        // A is made at the calls from t = 0 and t = 0.26; with c = 1 (0.2 per call) at
        // every call; max_drift = 0 never keeps one.
        for (c, max_drift, parts) in
            [(0.0, MAX_LINEAR_DRIFT, 1), (0.01, MAX_LINEAR_DRIFT, 2), (1.0, MAX_LINEAR_DRIFT, 50), (0.0, 0.0, 50)]
        {
            let sys = Drifting(c);
            let mut ig = Etdrk4::<2, 1, 1, 2> {
                rtol: 1e-4,
                atol: SVector::repeat(1e-6),
                max_drift,
                h: 0.01,
                ..Default::default()
            };
            let mut lin = Linearizations::default();
            let mut y = SVector::<f64, 2>::new(1.0, 0.0);
            for k in 0..50 {
                let t = k as f64 * 0.01;
                let keep = ig.integrate_with(&sys, &mut y, t, t + 0.01, &mut lin, true).expect("a step");
                lin.commit(keep);
            }
            assert_eq!((ig.stats.steps, ig.stats.rejected), (50, 0), "c = {c}: {:?}", ig.stats);
            assert_eq!(ig.stats.jac_evals, 50, "c = {c}: one Jacobian per call, for the drift: {:?}", ig.stats);
            assert_eq!(ig.stats.linear_parts, parts, "c = {c}, max_drift = {max_drift}: {:?}", ig.stats);
        }
    }

    /// y0' = -0.5 y0 + 1 + g(t) and y1' = -2000 y1 + y0, with a fast forcing g = 50 sin(300 t)
    /// from t = 0.05 on: a constant Jacobian, so a kept linear part never drifts, but a 10 ms
    /// step into the forcing is far off.
    struct Forced;
    impl OdeSystem<2> for Forced {
        fn rhs(&self, t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            let g = if t > 0.05 { 50.0 * (300.0 * (t - 0.05)).sin() } else { 0.0 };
            SVector::<f64, 2>::new(-0.5 * y[0] + 1.0 + g, -2000.0 * y[1] + y[0])
        }
        fn jacobian(&self, t: f64, y: &SVector<f64, 2>) -> (SVector<f64, 2>, SMatrix<f64, 2, 2>) {
            (self.rhs(t, y), SMatrix::<f64, 2, 2>::new(-0.5, 0.0, 1.0, -2000.0))
        }
    }

    #[test]
    fn a_kept_linear_part_rejected_at_the_start_is_remade_from_the_start_s_jacobian() {
        // Five 10 ms calls keep one linear part; the sixth starts into the forcing, its first
        // step (with the kept part) is rejected and retried with a fresh one, made from the
        // Jacobian the call took at its start instead of the same Jacobian taken again.
        let mut ig = Etdrk4::<2, 1, 1, 2> {
            rtol: 1e-6,
            atol: SVector::repeat(1e-8),
            h: 0.01,
            max_steps: 1000,
            ..Default::default()
        };
        let mut lin = Linearizations::default();
        let mut y = SVector::<f64, 2>::new(1.0, 0.0);
        for k in 0..5 {
            let t = k as f64 * 0.01;
            let keep = ig.integrate_with(&Forced, &mut y, t, t + 0.01, &mut lin, true).expect("a step");
            lin.commit(keep);
        }
        assert_eq!((ig.stats.linear_parts, ig.stats.rejected), (1, 0), "{:?}", ig.stats);
        let before = ig.stats;
        let keep = ig.integrate_with(&Forced, &mut y, 0.05, 0.06, &mut lin, true).expect("a step");
        lin.commit(keep);
        assert!(ig.stats.rejected > before.rejected, "the first step was not rejected: {:?}", ig.stats);
        // Measured: 2 linear parts and 2 Jacobians in the call (the start's, shared by the
        // retry there, and one where a later step was rejected); 3 Jacobians if the retry
        // took its own.
        let (jacobians, parts) = (ig.stats.jac_evals - before.jac_evals, ig.stats.linear_parts - before.linear_parts);
        assert!(parts >= 1 && jacobians == parts, "{jacobians} Jacobians for {parts} linear parts: {:?}", ig.stats);
    }

    #[test]
    fn a_rejected_or_shrunk_step_takes_a_new_linear_part_and_is_not_kept() {
        // With the wrong A the 5e4 1/s rate is explicit: steps are rejected down to its
        // stability limit (about 6e-5 s), so the one 10 ms call would need more than
        // max_steps. A is taken anew at the first point past t0 where a step is rejected or
        // has shrunk to a quarter of the first tried; with the right A the rest of the call
        // is a few steps, and the result is exact up to the steps' local errors.
        let sys = WrongFirst(std::cell::Cell::new(0));
        let mut ig = Etdrk4::<2, 1, 1, 2> { rtol: 1e-8, atol: SVector::repeat(1e-12), h: 0.01, ..Default::default() };
        let mut y = SVector::<f64, 2>::new(1.0, 0.0);
        if let Err(e) = ig.integrate(&sys, &mut y, 0.0, 0.01) {
            panic!("{e:?} {:?}", ig.stats);
        }
        assert_eq!(ig.stats.jac_evals, 2, "{:?}", ig.stats);
        assert!(ig.stats.rejected >= 1 && ig.stats.steps + ig.stats.rejected <= 24, "{:?}", ig.stats);
        // Exact, from the exponential of the augmented matrix [[J, b], [0, 0]] t.
        let m = SMatrix::<f64, 3, 3>::new(-0.5, 0.0, 1.0, 1.0, -5e4, 0.0, 0.0, 0.0, 0.0) * 0.01;
        let e = m.exp();
        let x = SVector::<f64, 2>::new(e[(0, 0)] + e[(0, 2)], e[(1, 0)] + e[(1, 2)]);
        let bound = (ig.stats.steps as f64) * (1e-8 * x.amax() + 1e-12);
        assert!((y - x).amax() <= bound, "{y:?} vs {x:?}: {:?}", ig.stats);
    }

    #[test]
    fn a_tiny_call_does_not_shrink_the_proposal_and_lands_on_its_end() {
        // Between two 10 ms calls, one of 1e-9 s at t = 1e4: it proposes no smaller step
        // than before, so the next 10 ms call is one step again; and a call of 5e-9 s there
        // (below 1e-12 t1 after a step of its proposal) is one step of its whole length.
        let sys = linear(2000.0, 900.0);
        let mut ig = Etdrk4::<4, 1, 2, 3> { rtol: 1e-6, atol: SVector::repeat(1e-8), ..Default::default() };
        let mut y = SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0);
        let t0 = 1e4;
        for k in 0..5 {
            ig.integrate(&sys, &mut y, t0 + k as f64 * 0.01, t0 + (k + 1) as f64 * 0.01).unwrap();
        }
        let before = ig.stats.steps;
        let t = t0 + 0.05;
        ig.integrate(&sys, &mut y, t, t + 1e-9).unwrap();
        ig.integrate(&sys, &mut y, t + 1e-9, t + 1e-9 + 0.01).unwrap();
        assert_eq!(ig.stats.steps - before, 2, "{:?}", ig.stats);
        // A first call of 1e-16 s leaves proposals no step could use; the next call does
        // not take them.
        let first = |tiny: bool| {
            let mut ig = Etdrk4::<4, 1, 2, 3> { rtol: 1e-6, atol: SVector::repeat(1e-8), ..Default::default() };
            let mut z = SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0);
            let t = if tiny { 1e-16 } else { 0.0 };
            if tiny {
                ig.integrate(&sys, &mut z, 0.0, t).unwrap();
            }
            ig.integrate(&sys, &mut z, t, 0.01).unwrap();
            ig.stats
        };
        let (fresh, after_tiny) = (first(false), first(true));
        assert_eq!(after_tiny.steps, fresh.steps + 1, "{after_tiny:?} vs {fresh:?}");
        // The clock y3 (y3' = y0, y0 ~ 1.03 here) advances by 5e-9 y0, not by one small step.
        ig.h = 6e-10;
        let (t, y3, y0) = (t + 1e-9 + 0.01, y[3], y[0]);
        let dt = (t + 5e-9) - t; // 5e-9 to the resolution of t ~ 1e4 (2e-12)
        ig.integrate(&sys, &mut y, t, t + 5e-9).unwrap();
        assert!(((y[3] - y3) / (dt * y0) - 1.0).abs() < 1e-6, "advanced {:e} for {dt:e} s", y[3] - y3);
    }

    #[test]
    fn a_stiff_state_outside_the_block_costs_steps_or_gives_the_call_up_leaving_the_state() {
        // Block 0..2 of linear() (state 0 slow, 1 stiff); state 2 is then explicit. At
        // -900 1/s over 10 ms (9 times what a fourth-order explicit method is stable for in
        // one step, 2.78) the steps shrink towards that limit and the result is still
        // within the tolerance; at -9000 1/s the limit (0.3 ms) needs more than max_steps,
        // and the call gives up, leaving the state and the proposals as they were.
        let sys = linear(2000.0, 900.0);
        let mut ig = Etdrk4::<4, 1, 1, 2>::default();
        let mut y = SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0);
        ig.integrate(&sys, &mut y, 0.0, 0.01).unwrap();
        let x = exact(2000.0, 900.0, 0.01);
        // Each step's local error within its tolerance (1e-6 absolute and relative).
        let bound = ig.stats.steps as f64 * 1e-6 * (1.0 + x.amax());
        assert!(ig.stats.steps > 4 && (y - x).amax() < bound, "{y:?} vs {x:?}: {:?}", ig.stats);
        let sys = linear(2000.0, 9000.0);
        let mut ig = Etdrk4::<4, 1, 1, 2>::default();
        let mut y = SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0);
        let r = ig.integrate(&sys, &mut y, 0.0, 0.01);
        assert!(matches!(r, Err(Failure::TooManySteps { .. })), "{r:?} {:?}", ig.stats);
        assert_eq!(y, SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0));
        assert_eq!((ig.h, ig.h_first), (0.0, 0.0));
    }

    #[test]
    fn a_call_divides_its_interval_into_equal_steps() {
        // A proposal of 4 ms for a 10 ms call: the interval is divided into three steps of
        // 10/3 ms, not 4 + 4 + 2. The linear problem's estimate is zero, so each accepted
        // step proposes 6 times itself (the growth limit): after the first, the remaining
        // 20/3 ms are one step. The proposals tell the step sizes: 6 * 10/3 ms for the
        // first step of the next call, 6 * 20/3 ms for the next.
        let sys = linear(2000.0, 900.0);
        let mut ig = Etdrk4::<4, 1, 2, 3> { rtol: 1e9, atol: SVector::repeat(1e9), h: 0.004, ..Default::default() };
        let mut y = SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0);
        ig.integrate(&sys, &mut y, 0.0, 0.01).unwrap();
        assert_eq!((ig.stats.steps, ig.stats.rejected), (2, 0));
        // 3 stages per step, and n at the inner step end.
        assert_eq!(ig.stats.rhs_evals, 3 * 2 + 1);
        assert!((ig.h_first - 0.02).abs() < 1e-15 && (ig.h - 0.04).abs() < 1e-15, "{} {}", ig.h_first, ig.h);
        let x = exact(2000.0, 900.0, 0.01);
        assert!((y - x).amax() < 1e-9 * x.amax());
    }
}

#[cfg(test)]
mod estimate_tests {
    use super::*;
    use crate::integrator::Rodas4;
    use crate::models::single_track::{System, NOMINALS, RTOL_WEIGHTS};
    use crate::physics::single_track::{initial_state, Inputs, Params};

    /// Per 10 ms step of SingleTrack from the points of a tight reference (RODAS4 at 1e-12)
    /// along `steer(t)` for 3 s: the true local error of one ETDRK4 step with the linear
    /// part taken there, the last-stage estimate `y1 - c` and the one from the right-hand
    /// side at the new state, `h (4 phi3 - phi2)(hA) (n(t + h, c) - n(t + h, y1))`, all in
    /// the error norm at rtol 1e-6.
    fn estimates(steer: impl Fn(f64) -> f64) -> Vec<(f64, f64, f64, f64)> {
        let (p, rtol, h) = (Params::default(), 1e-6, 0.01);
        let atol = SVector::from(NOMINALS) * rtol;
        let w = SVector::from(RTOL_WEIGHTS);
        let mut x =
            SVector::from(initial_state(&p, &Inputs { mu: 1.0, ..Default::default() }, 20.0, 0.0, 0.0, [0.0; 3]));
        let tight = SVector::from(NOMINALS) * 1e-12;
        let mut reference =
            Rodas4::<8> { rtol: 1e-12, atol: tight, rtol_weight: w, max_steps: u64::MAX, ..Default::default() };
        let mut ig = Etdrk4::<8, 3, 2, 5> { rtol, atol, rtol_weight: w, ..Default::default() };
        let mut rows = Vec::new();
        for k in 0..300 {
            let t = k as f64 * h;
            let sys = System { p, u: Inputs { delta_f: steer(t), mu: 1.0, ..Default::default() } };
            let mut slot = None;
            let fn0 = ig.linearize(&sys, t, &x, &mut slot).expect("a linear part");
            let a = &mut slot.as_mut().expect("filled").block;
            let (y1, c) = ig.stages(&sys, a, t, t + h, h, &x, &fn0).expect("a step");
            let n = |v: &SVector<f64, 8>| OdeSystem::rhs(&sys, t + h, v) - a.apply(v);
            let d = n(&c) - n(&y1);
            let fsal = (a.phi(3, false, &d) * 4.0 - a.phi(2, false, &d)) * h;
            let mut exact = x;
            reference.integrate(&sys, &mut exact, t, t + h).expect("the reference integrates");
            let norm = |e: &SVector<f64, 8>| error_norm(e, &x, &exact, rtol, &atol, &w);
            rows.push((t, norm(&(y1 - exact)), norm(&(y1 - c)), norm(&fsal)));
            x = exact;
        }
        rows
    }

    #[test]
    fn the_last_stage_estimate_bounds_the_error_the_sharper_one_does_not() {
        // Measured: the last-stage estimate is 14 to 8,000 times the true error (14 at the
        // start's transient and 19 at the step's jump, where the true error is largest,
        // 0.27 and 2.8), the one from the right-hand side at the new state 0.004 to 5
        // times it (0.004 at the start, 0.29 at the jump). So the last-stage one is
        // the step's bound, and the sharper one alone would accept steps too large right
        // after a jump (docs/performance.md, "The error estimate").
        let sine = estimates(|t| 2f64.to_radians() * (std::f64::consts::PI * t).sin());
        let step = estimates(|t| if t >= 0.5 { 2f64.to_radians() } else { 0.0 });
        for (what, rows) in [("sine", &sine), ("step", &step)] {
            for &(t, exact, last, _) in rows.iter().filter(|r| r.1 > 1e-3) {
                assert!(last >= 10.0 * exact, "{what} at t = {t}: last-stage {last:e} vs the true {exact:e}");
            }
        }
        let at = |rows: &[(f64, f64, f64, f64)], t: f64| {
            *rows.iter().find(|r| (r.0 - t).abs() < 1e-9).expect("a step there")
        };
        let (_, exact, _, sharp) = at(&step, 0.5);
        assert!(exact > 1.0 && sharp < 0.5 * exact, "the jump at 0.5 s: true {exact:e}, sharper estimate {sharp:e}");
        let (_, exact, _, sharp) = at(&sine, 0.0);
        assert!(exact > 0.1 && sharp < 0.01 * exact, "the start: true {exact:e}, sharper estimate {sharp:e}");
    }
}
