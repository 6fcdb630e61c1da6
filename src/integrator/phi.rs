//! The phi functions of a small dense matrix, for the exponential integrator [`super::Etdrk4`].
//!
//! ```text
//! phi_0(Z) = e^Z,   phi_{k+1}(Z) = sum_j Z^j / (j + k + 1)!,   so   Z phi_{k+1}(Z) = phi_k(Z) - I/k!
//! ```
//!
//! Scaling and doubling (Skaflestad & Wright, Appl. Numer. Math. 59, 2009): `X = Z / 2^s`
//! with `||X||_inf <= 1/2`, `phi_3(X)` by its Taylor series (Horner, or Paterson and
//! Stockmeyer's scheme for blocks from 4 x 4 on; up to degree 10: the
//! first omitted term is below `(1/2)^11 / 14! < 6e-15` of `phi_3(0) = 1/6`; fewer terms
//! where `||X||` is smaller), `phi_2..0(X)` by the
//! recurrence above, then `s` times
//!
//! ```text
//! phi_k(2X) = 2^-k [phi_0(X) phi_k(X) + sum_{j=1..k} phi_j(X) / (k - j)!]
//! ```
//!
//! (from `e^{2X} = e^X e^X` and the integral form of `phi_k`). The step before the last
//! gives `phi(Z/2)`, which ETDRK4's half-step stages need. A 2 x 2 matrix with real,
//! separated eigenvalues (SingleTrack's wheel-slip block) takes the closed form from its
//! eigenvalues instead ([`phis`]; about 710 instructions against the series' 1,580 for a
//! 10 ms wheel-slip block). Fixed-size arrays: nothing is allocated.

/// A `K x K` matrix, row-major.
pub type Mat<const K: usize> = [[f64; K]; K];

/// `a b` for an `R x I` and an `I x C` matrix.
#[inline]
pub fn mul<const R: usize, const I: usize, const C: usize>(a: &[[f64; I]; R], b: &[[f64; C]; I]) -> [[f64; C]; R] {
    let mut c = [[0.0; C]; R];
    for i in 0..R {
        for l in 0..I {
            let ail = a[i][l];
            for j in 0..C {
                c[i][j] += ail * b[l][j];
            }
        }
    }
    c
}

/// `a v` for an `R x C` matrix.
#[inline]
pub fn mul_vec<const R: usize, const C: usize>(a: &[[f64; C]; R], v: &[f64; C]) -> [f64; R] {
    std::array::from_fn(|i| (0..C).map(|j| a[i][j] * v[j]).sum())
}

/// `a + x b`, element-wise, for two `R x C` matrices.
#[inline]
fn axpy<const R: usize, const C: usize>(a: &[[f64; C]; R], x: f64, b: &[[f64; C]; R]) -> [[f64; C]; R] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + x * b[i][j]))
}

/// `a + x b` for two vectors.
#[inline]
fn axpy_vec<const K: usize>(a: &[f64; K], x: f64, b: &[f64; K]) -> [f64; K] {
    std::array::from_fn(|i| a[i] + x * b[i])
}

/// The inverse of a `K x K` matrix, `None` if it is singular or not finite.
fn inverse<const K: usize>(a: &Mat<K>) -> Option<Mat<K>> {
    let m = nalgebra::SMatrix::<f64, K, K>::from_fn(|i, j| a[i][j]);
    let inv = m.try_inverse()?;
    let r: Mat<K> = std::array::from_fn(|i| std::array::from_fn(|j| inv[(i, j)]));
    r.iter().flatten().all(|x| x.is_finite()).then_some(r)
}

/// Largest absolute entry.
fn amax<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> f64 {
    a.iter().flatten().fold(0.0, |m, x| m.max(x.abs()))
}

/// `x a + y b + d I`, element-wise.
#[inline]
fn combine<const K: usize>(x: f64, a: &Mat<K>, y: f64, b: &Mat<K>, d: f64) -> Mat<K> {
    let mut c = [[0.0; K]; K];
    for i in 0..K {
        for j in 0..K {
            c[i][j] = x * a[i][j] + y * b[i][j];
        }
        c[i][i] += d;
    }
    c
}

/// `phi_0..3(Z)` and `phi_0..3(Z/2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phis<const K: usize> {
    pub full: [Mat<K>; 4],
    pub half: [Mat<K>; 4],
}

impl<const K: usize> Phis<K> {
    /// `self` if every entry is finite.
    fn finite(self) -> Option<Self> {
        // A NaN or infinity makes the sum non-finite (as may an overflow of finite
        // entries, which the entry-by-entry check then clears).
        let entries = || self.full.iter().chain(self.half.iter()).flatten().flatten();
        let finite = entries().fold(0.0, |a, &x| a + x).is_finite() || entries().all(|x| x.is_finite());
        finite.then_some(self)
    }
}

/// Most Taylor terms of `phi_3(X)`, those for `||X||_inf = 1/2` (module docs).
const TERMS: usize = 10;

/// `1/(j+3)!` for `j = 0..17`: the Taylor coefficients of `phi_3` (matrices use the first
/// `TERMS + 2`, scalars 17).
const INV_FACT3: [f64; 17] = {
    let mut inv = [0.0; 17];
    let mut f = 6.0;
    let mut j = 0;
    while j < 17 {
        inv[j] = 1.0 / f;
        f *= (j + 4) as f64;
        j += 1;
    }
    inv
};

/// `phi_0..3` of `Z` and of `Z/2`, or `None` if `Z` is not finite.
pub fn phis<const K: usize>(z: &Mat<K>) -> Option<Phis<K>> {
    if z.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    if K == 2 {
        if let Some(p) = phis_2x2(z) {
            return Some(p);
        }
    }
    phis_taylor(z)
}

/// [`phis`] by scaling, Taylor series and doubling (module docs), for a finite `Z`.
fn phis_taylor<const K: usize>(z: &Mat<K>) -> Option<Phis<K>> {
    let norm = z.iter().map(|row| row.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    // s >= 1 doublings, so that the one before the last gives Z/2.
    // scale = 2^-s, exactly (powers of two).
    let (mut s, mut scale) = (1, 0.5);
    while norm * scale > 0.5 {
        s += 1;
        scale *= 0.5;
    }
    let x: Mat<K> = z.map(|row| row.map(|v| v * scale));
    let inv = &INV_FACT3;
    // Fewer terms where X is smaller: the first omitted one, ||X||^(m+1)/(m+4)!, below
    // 1e-16 (= inv[m + 1] ||X||^(m+1)).
    let xn = norm * scale;
    let mut terms = 1;
    let mut xp = xn * xn; // ||X||^(terms + 1)
    while terms < TERMS && inv[terms + 1] * xp > 1e-16 {
        terms += 1;
        xp *= xn;
    }
    let zero = [[0.0; K]; K];
    // p3 = sum_{j <= terms} X^j / (j + 3)!: by Paterson and Stockmeyer's scheme, Horner in
    // X^3 over blocks c_3k I + c_3k+1 X + c_3k+2 X^2, where it takes fewer products (2 +
    // terms/3 instead of terms, from 4 terms on) and the products dominate the blocks'
    // sums (K >= 4: DoubleTrack's 7 x 7 and 4 x 4 blocks, 160 to 145 million instructions
    // on the sine steer; SingleTrack's 3 x 3 one was 0.4 % slower), else by Horner in X.
    let mut p3;
    if terms >= 4 && K >= 4 {
        let x2 = mul(&x, &x);
        let x3 = mul(&x2, &x);
        let c = |j: usize| if j <= terms { inv[j] } else { 0.0 };
        let block = |k: usize| combine(c(3 * k + 1), &x, c(3 * k + 2), &x2, c(3 * k));
        p3 = block(terms / 3);
        for k in (0..terms / 3).rev() {
            p3 = axpy(&mul(&p3, &x3), 1.0, &block(k));
        }
    } else {
        p3 = combine(0.0, &zero, 0.0, &zero, inv[terms]);
        for j in (0..terms).rev() {
            p3 = combine(1.0, &mul(&x, &p3), 0.0, &zero, inv[j]);
        }
    }
    let p2 = combine(1.0, &mul(&x, &p3), 0.0, &zero, 0.5);
    let p1 = combine(1.0, &mul(&x, &p2), 0.0, &zero, 1.0);
    let p0 = combine(1.0, &mul(&x, &p1), 0.0, &zero, 1.0);
    let mut p = [p0, p1, p2, p3];
    let mut half = p;
    for step in 0..s {
        if step + 1 == s {
            half = p;
        }
        let [p0, p1, p2, p3] = p;
        let q0 = mul(&p0, &p0);
        let q1 = combine(0.5, &mul(&p0, &p1), 0.5, &p1, 0.0);
        let q2 = combine(0.25, &mul(&p0, &p2), 0.25, &combine(1.0, &p1, 1.0, &p2, 0.0), 0.0);
        let q3 = combine(0.125, &mul(&p0, &p3), 0.125, &combine(0.5, &p1, 1.0, &p2, 0.0), 0.0);
        let q3 = combine(1.0, &q3, 0.125, &p3, 0.0);
        p = [q0, q1, q2, q3];
    }
    Phis { full: p, half }.finite()
}

/// `phi_0..3(z)` of a real scalar: the recurrence from `e^z` where it cancels little
/// (`|z| >= 1`: within about 6 ulps, worst for phi_3 just above z = 1), else `phi_3` by its Taylor series
/// (17 terms: the first omitted one is below `1/20! < 5e-19` of the leading `1/3!`) and
/// `phi_k = z phi_{k+1} + 1/k!`.
fn scalar_phis(z: f64) -> [f64; 4] {
    if z.abs() >= 1.0 {
        let e = libm::exp(z);
        let p1 = (e - 1.0) / z;
        let p2 = (p1 - 1.0) / z;
        [e, p1, p2, (p2 - 0.5) / z]
    } else {
        let mut p3 = INV_FACT3[16];
        for j in (0..16).rev() {
            p3 = p3 * z + INV_FACT3[j];
        }
        let p2 = p3 * z + 0.5;
        let p1 = p2 * z + 1.0;
        [p1 * z + 1.0, p1, p2, p3]
    }
}

/// The phi functions of a 2 x 2 matrix from its eigenvalues, where they are real and
/// apart: for any function `f` analytic there, by Cayley-Hamilton and interpolation at
/// the eigenvalues `l1 != l2`,
///
/// ```text
/// f(Z) = c1 Z + c0 I,   c1 = (f(l1) - f(l2)) / (l1 - l2),   c0 = (l1 f(l2) - l2 f(l1)) / (l1 - l2)
/// ```
///
/// `None` (the caller takes Taylor and doubling) where the eigenvalues are complex or
/// closer than 1e-2 of their size or of the coupling `|b| + |c|` (up to 1), where the
/// divided difference would cancel: a random sweep of 9,500 matrices against a 90-digit
/// reference found the closed form within 1.2e-13 of each matrix's size where Taylor and
/// doubling are accurate (independent review).
fn phis_2x2<const K: usize>(z: &Mat<K>) -> Option<Phis<K>> {
    if K != 2 {
        return None;
    }
    let (a, b, c, d) = (z[0][0], z[0][1], z[1][0], z[1][1]);
    let half_tr = 0.5 * (a + d);
    let disc = 0.25 * (a - d) * (a - d) + b * c;
    if !(disc > 0.0) {
        return None;
    }
    let root = disc.sqrt();
    // The larger root without cancellation, the other from the determinant.
    let l1 = half_tr + root.copysign(half_tr);
    let det = a * d - b * c;
    let l2 = if l1 != 0.0 { det / l1 } else { half_tr - root.copysign(half_tr) };
    // The divided difference's error is about eps |f| / gap, and a non-normal block carries
    // it into the result as eps |b + c| / gap: the gap must be large against the coupling
    // too (up to 1, where the eigenvalues' size takes over).
    let size = l1.abs().max(l2.abs()).max((b.abs() + c.abs()).min(1.0));
    if !(2.0 * root > 1e-2 * size) || !l2.is_finite() {
        return None;
    }
    let gap = l1 - l2;
    let of = |scale: f64| -> [Mat<K>; 4] {
        let (f1, f2) = (scalar_phis(l1 * scale), scalar_phis(l2 * scale));
        std::array::from_fn(|k| {
            let c1 = (f1[k] - f2[k]) / (gap * scale);
            let c0 = (l1 * f2[k] - l2 * f1[k]) / gap;
            std::array::from_fn(|i| std::array::from_fn(|j| c1 * z[i][j] * scale + if i == j { c0 } else { 0.0 }))
        })
    };
    Phis { full: of(1.0), half: of(0.5) }.finite()
}

/// A matrix `Z = [[D, E], [B, C]]` whose last `W` states are stiff (`C`) and whose first
/// `S` are slow (`D`), split into its two invariant subspaces and their phi functions.
///
/// ```text
/// Z = T U diag(P, Q) U^-1 T^-1,   T = [[I, 0], [L, I]],   U = [[I, M], [0, I]]
/// B + C L - L D - L E L = 0       (Riccati: T^-1 Z T is block upper triangular)
/// P = D + E L,  Q = C - L E
/// P M - M Q + E = 0               (Sylvester: U^-1 (T^-1 Z T) U is block diagonal)
/// ```
///
/// (multiply out `T U diag(P, Q) U^-1 T^-1` to check.) Both equations are solved by the
/// fixed-point iterations `L <- C^-1 (L D + L E L - B)` from `L = -C^-1 B` and
/// `M <- (P M + E) Q^-1` from `M = E Q^-1`, which contract when the slow rates are small
/// against the stiff ones (`||D|| / ||C||` is 0.03 for the vehicle at 20 m/s; the
/// contraction itself can be slower where the couplings are strong). Then `phi_k(Z) = T U
/// diag(phi_k(P), phi_k(Q)) U^-1 T^-1`, with the phi functions of two small blocks: `P` of
/// small norm (no doubling beyond the one to `Z/2`) and the stiff `W x W` block `Q`, whose
/// doublings are then products of `W x W` matrices only. Where the iterations do not
/// converge within `SPLIT_ITERATIONS` (40), [`Split::new`] gives `None` and the caller takes
/// the phi functions of the whole block.
///
/// The iterations stop where a step changes `L` (or `M`) by less than `SPLIT_TOLERANCE`
/// (1e-8) of its size, not at rounding level: the split then represents
///
/// ```text
/// Z' = T U diag(P, Q) U^-1 T^-1 = Z - T U [[-M R, S - M R M], [R, R M]] U^-1 T^-1
/// R = B + C L - L D - L E L,   S = P M - M Q + E   (the residuals, O(1e-8 ||Z||))
/// ```
///
/// (from `U^-1 T^-1 Z T U = [[P - M R, S - M R M], [R, Q + R M]]`), and `Z'`, not `Z`, is
/// the linear part everywhere: [`Split::apply_z`] multiplies by `Z'` and [`Split::apply`]
/// by `phi_k(h Z')`, so that the method stays exact for `y' = Z' y + b`, and `Z - Z'`,
/// about 1e-8 of the block, is part of the remainder `f - Z' y` that the caller treats
/// explicitly, where its rate (about 1e-5 1/s for the vehicle) is far inside the explicit
/// stability limit and its contribution to a step's error (the fourth-order quadrature of
/// a remainder that small) far below the tolerance. Iterating to rounding level (1e-15)
/// instead cost 3 % more instructions on SingleTrack's sine steer and 7 % more on
/// DoubleTrack's (`cargo bench --bench sine_steer -- once`, `once-double`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split<const S: usize, const W: usize> {
    l: [[f64; S]; W],
    m: [[f64; W]; S],
    p: Mat<S>,
    q: Mat<W>,
    /// The step size `h` and `phi_0..3` of `h P` and `h Q` (and of half of them).
    phis: Option<(f64, Phis<S>, Phis<W>)>,
}

/// Fixed-point iterations before [`Split::new`] gives up.
const SPLIT_ITERATIONS: usize = 40;

/// A change of `L` or `M` below this fraction of its largest entry ends the iterations.
const SPLIT_TOLERANCE: f64 = 1e-8;

/// Iterates `x <- next(x)` until the change is below `SPLIT_TOLERANCE` of `x`'s largest
/// entry.
fn fixed_point<const R: usize, const C: usize>(
    mut x: [[f64; C]; R],
    next: impl Fn(&[[f64; C]; R]) -> [[f64; C]; R],
) -> Option<[[f64; C]; R]> {
    for _ in 0..SPLIT_ITERATIONS {
        let n = next(&x);
        let change = amax(&axpy(&n, -1.0, &x));
        x = n;
        if !change.is_finite() {
            return None;
        }
        if change <= SPLIT_TOLERANCE * amax(&x) {
            return Some(x);
        }
    }
    None
}

impl<const S: usize, const W: usize> Split<S, W> {
    /// The split of `Z = [[d, e], [b, c]]`, or `None` where `C` or `Q` is singular or the
    /// iterations do not converge (the stiff and slow rates are not separated). Scaling `Z` by `h` leaves `L` and `M`
    /// as they are, so one split serves every step size ([`Split::set_step`]).
    pub fn new(d: &Mat<S>, e: &[[f64; W]; S], b: &[[f64; S]; W], c: &Mat<W>) -> Option<Self> {
        let (l, m, p, q) = Self::parts(d, e, b, c)?;
        Some(Split { l, m, p, q, phis: None })
    }

    /// Makes `self` the split of `Z = [[d, e], [b, c]]` in place (as [`Split::new`], the
    /// phi functions dropped), without moving the whole struct with its phi functions'
    /// storage (several kilobytes for DoubleTrack's blocks); `false` where there is none
    /// (`self` is then unchanged).
    pub fn rebuild(&mut self, d: &Mat<S>, e: &[[f64; W]; S], b: &[[f64; S]; W], c: &Mat<W>) -> bool {
        let Some((l, m, p, q)) = Self::parts(d, e, b, c) else { return false };
        (self.l, self.m, self.p, self.q, self.phis) = (l, m, p, q, None);
        true
    }

    /// `L`, `M`, `P`, `Q` of the split (see [`Split::new`]).
    #[allow(clippy::type_complexity)]
    fn parts(
        d: &Mat<S>,
        e: &[[f64; W]; S],
        b: &[[f64; S]; W],
        c: &Mat<W>,
    ) -> Option<([[f64; S]; W], [[f64; W]; S], Mat<S>, Mat<W>)> {
        let ci = inverse(c)?;
        let l0 = mul(&ci, b).map(|r| r.map(|x| -x));
        let l = fixed_point(l0, |l| mul(&ci, &axpy(&axpy(&mul(l, d), 1.0, &mul(&mul(l, e), l)), -1.0, b)))?;
        let p = axpy(d, 1.0, &mul(e, &l));
        let q = axpy(c, -1.0, &mul(&l, e));
        let qi = inverse(&q)?;
        let m = fixed_point(mul(e, &qi), |m| mul(&axpy(&mul(&p, m), 1.0, e), &qi))?;
        Some((l, m, p, q))
    }

    /// `U^-1 T^-1 (v_s, v_w)`: the split's coordinates, in which the matrix it represents is
    /// `diag(P, Q)`.
    pub fn coords_of(&self, v_s: &[f64; S], v_w: &[f64; W]) -> ([f64; S], [f64; W]) {
        let a_w = axpy_vec(v_w, -1.0, &mul_vec(&self.l, v_s));
        (axpy_vec(v_s, -1.0, &mul_vec(&self.m, &a_w)), a_w)
    }

    /// `T U (x_s, x_w)`: back from the split's coordinates.
    pub fn states_of(&self, x_s: &[f64; S], x_w: &[f64; W]) -> ([f64; S], [f64; W]) {
        let d_s = axpy_vec(x_s, 1.0, &mul_vec(&self.m, x_w));
        let d_w = axpy_vec(x_w, 1.0, &mul_vec(&self.l, &d_s));
        (d_s, d_w)
    }

    /// `diag(P, Q) (x_s, x_w)`, in the split's coordinates.
    pub fn apply_in_coords(&self, x_s: &[f64; S], x_w: &[f64; W]) -> ([f64; S], [f64; W]) {
        (mul_vec(&self.p, x_s), mul_vec(&self.q, x_w))
    }

    /// `diag(phi_k(h P), phi_k(h Q)) (x_s, x_w)` (`half`: of `h/2`), in the split's
    /// coordinates, for the `h` of [`Split::set_step`].
    pub fn phi_in_coords(&self, k: usize, half: bool, x_s: &[f64; S], x_w: &[f64; W]) -> ([f64; S], [f64; W]) {
        let Some((_, ph_p, ph_q)) = &self.phis else { unreachable!("set_step comes first") };
        let (p, q) = if half { (&ph_p.half[k], &ph_q.half[k]) } else { (&ph_p.full[k], &ph_q.full[k]) };
        (mul_vec(p, x_s), mul_vec(q, x_w))
    }

    /// `Z' v`, the product with the matrix the split represents (see [`Split`]).
    pub fn apply_z(&self, v_s: &[f64; S], v_w: &[f64; W]) -> ([f64; S], [f64; W]) {
        let (x_s, x_w) = self.coords_of(v_s, v_w);
        let (y_s, y_w) = self.apply_in_coords(&x_s, &x_w);
        self.states_of(&y_s, &y_w)
    }

    /// The step size the phi functions are made for, if any.
    pub fn phi_step(&self) -> Option<f64> {
        self.phis.as_ref().map(|(h, _, _)| *h)
    }

    /// Makes the phi functions those of `h Z'` (the matrix the split represents, see
    /// [`Split`]); `false` if they are not finite.
    pub fn set_step(&mut self, h: f64) -> bool {
        if self.phis.is_some_and(|(hp, _, _)| hp == h) {
            return true;
        }
        let scaled = |a: &Mat<S>| a.map(|r| r.map(|x| x * h));
        self.phis = match (phis(&scaled(&self.p)), phis(&self.q.map(|r| r.map(|x| x * h)))) {
            (Some(p), Some(q)) => Some((h, p, q)),
            _ => None,
        };
        self.phis.is_some()
    }

    /// `phi_k(h Z') (v_s, v_w)` (`half`: of `h Z'/2`) for the `h` of [`Split::set_step`].
    pub fn apply(&self, k: usize, half: bool, v_s: &[f64; S], v_w: &[f64; W]) -> ([f64; S], [f64; W]) {
        let (x_s, x_w) = self.coords_of(v_s, v_w);
        let (y_s, y_w) = self.phi_in_coords(k, half, &x_s, &x_w);
        self.states_of(&y_s, &y_w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    fn closed_phis(z: f64) -> [f64; 4] {
        // Closed forms; they cancel little for these arguments (|z| >= 0.35).
        let e = z.exp();
        [e, (e - 1.0) / z, (e - 1.0 - z) / (z * z), (e - 1.0 - z - z * z / 2.0) / (z * z * z)]
    }

    #[test]
    fn the_2x2_closed_form_agrees_with_taylor_and_doubling() {
        // Stiff, near-diagonal (the wheel-slip block at 10 ms and its tenth), coupled,
        // non-normal, small, mixed-sign and positive eigenvalues: the interpolation at the
        // eigenvalues against the series, entry by entry relative to each matrix's size.
        let cases: [Mat<2>; 8] = [
            [[-8.0, 0.3], [0.2, -9.1]],
            [[-0.8, 0.03], [0.02, -0.91]],
            [[-20.0, 15.0], [1.0, -30.0]],
            [[-5.0, 400.0], [0.0, -1.0]],
            [[-0.01, 0.002], [0.001, -0.3]],
            [[-3.0, 1.0], [2.0, 0.5]],
            [[0.7, 0.1], [0.0, 1.9]],
            [[-60.0, 0.0], [0.0, -1.2]],
        ];
        for z in &cases {
            let closed = phis_2x2(z).unwrap_or_else(|| panic!("{z:?} has real, separated eigenvalues"));
            let taylor = phis_taylor(z).unwrap();
            for (c, t) in closed.full.iter().zip(&taylor.full).chain(closed.half.iter().zip(&taylor.half)) {
                let size = amax(t);
                assert!(amax(&axpy(c, -1.0, t)) <= 2e-14 * size, "{z:?}: {c:?} vs {t:?}");
            }
        }
        // Complex or nearly equal eigenvalues: no closed form (the series instead).
        assert!(phis_2x2(&[[-8.0, 3.0], [-2.0, -8.5]]).is_none());
        assert!(phis_2x2(&[[-8.0, 0.0], [0.0, -8.01]]).is_none());
        // Small eigenvalues 1 % apart under a coupling a thousand times larger: the divided
        // difference would cancel to eps |b| / gap = 2e-11 (the review's reproduction:
        // 7.2e-12 off where the series is within 1e-16); and eigenvalues that lose digits to
        // a cancelling discriminant (1.2e-6 and 1.04e-6: 5.5e-10 off). Both take the series.
        assert!(phis_2x2(&[[-1e-3, 1.0], [0.0, -1.0102e-3]]).is_none());
        assert!(phis_2x2(&[[-0.0708398, -0.0075849], [0.661634, 0.0708421]]).is_none());
        for z in [[[-1e-3, 1.0], [0.0, -1.0102e-3]], [[-0.0708398, -0.0075849], [0.661634, 0.0708421]]] {
            let (p, t) = (phis(&z).unwrap(), phis_taylor(&z).unwrap());
            assert_eq!(p, t);
        }
    }

    #[test]
    fn scalar_phi_functions_are_continuous_across_the_series_threshold() {
        for &z in &[-1.0 - 1e-12, -1.0 + 1e-12, 1.0 - 1e-12, 1.0 + 1e-12] {
            let (a, b) = (closed_phis(z), scalar_phis(z));
            for k in 0..4 {
                assert!((a[k] - b[k]).abs() <= 1e-14 * a[k].abs(), "phi_{k}({z}): {} vs {}", a[k], b[k]);
            }
        }
        for &z in &[-0.999, -0.3, -1e-6, 0.0, 0.5] {
            let p = scalar_phis(z);
            let mut m = SMatrix::<f64, 1, 1>::new(z).exp()[(0, 0)];
            assert!((p[0] - m).abs() <= 1e-15 * m, "exp({z})");
            // phi_1 = (e^z - 1)/z, by the series: against its definition where it is exact.
            if z.abs() > 0.25 {
                m = (m - 1.0) / z;
                assert!((p[1] - m).abs() <= 1e-14 * m, "phi_1({z})");
            }
        }
        assert_eq!(scalar_phis(0.0), [1.0, 1.0, 0.5, 1.0 / 6.0]);
    }

    #[test]
    fn a_diagonal_matrix_gives_the_scalar_functions() {
        let d = [-900.0 * 0.01, -0.7, 0.9];
        let mut z = [[0.0; 3]; 3];
        for i in 0..3 {
            z[i][i] = d[i];
        }
        let p = phis(&z).unwrap();
        for (i, &di) in d.iter().enumerate() {
            let (f, h) = (closed_phis(di), closed_phis(di / 2.0));
            for k in 0..4 {
                assert!((p.full[k][i][i] - f[k]).abs() <= 1e-13 * f[k].abs(), "phi_{k}({di})");
                assert!((p.half[k][i][i] - h[k]).abs() <= 1e-13 * h[k].abs(), "phi_{k}({di}/2)");
            }
        }
    }

    /// A non-normal matrix like the vehicle's 10 ms Jacobian block: two stiff rates, large
    /// couplings, a slow oscillatory part.
    fn vehicle_like() -> Mat<5> {
        [
            [-0.03, 0.02, 0.1, 0.01, 0.012],
            [0.0, -0.08, -0.2, 0.004, 0.003],
            [0.0, 0.03, -0.09, 0.002, -0.001],
            [12.5, 0.8, 0.3, -9.1, 0.0],
            [12.0, -0.5, 0.2, 0.0, -8.0],
        ]
    }

    #[test]
    fn the_recurrence_holds_for_a_non_normal_matrix() {
        // Z phi_{k+1}(Z) = phi_k(Z) - I/k!, at Z and Z/2: each relation ties two outputs
        // the algorithm computes by different routes (Taylor series, then doublings).
        let z = vehicle_like();
        let p = phis(&z).unwrap();
        let zh = z.map(|r| r.map(|v| v / 2.0));
        let inv_fact = [1.0, 1.0, 0.5];
        for (zz, ph) in [(&z, &p.full), (&zh, &p.half)] {
            for k in 0..3 {
                let lhs = mul(zz, &ph[k + 1]);
                for i in 0..5 {
                    for j in 0..5 {
                        let rhs = ph[k][i][j] - if i == j { inv_fact[k] } else { 0.0 };
                        // Rounding of the doublings: ||Z|| ~ 20 times a few ulps of entries <= 1.
                        assert!((lhs[i][j] - rhs).abs() <= 1e-12, "k = {k}, ({i}, {j}): {} vs {rhs}", lhs[i][j]);
                    }
                }
            }
        }
    }

    #[test]
    fn phi0_is_the_matrix_exponential() {
        let z = vehicle_like();
        let p = phis(&z).unwrap();
        let m = SMatrix::<f64, 5, 5>::from_fn(|i, j| z[i][j]);
        let e = m.exp();
        let eh = (m / 2.0).exp();
        for i in 0..5 {
            for j in 0..5 {
                assert!((p.full[0][i][j] - e[(i, j)]).abs() <= 1e-12, "e^Z ({i}, {j})");
                assert!((p.half[0][i][j] - eh[(i, j)]).abs() <= 1e-12, "e^(Z/2) ({i}, {j})");
            }
        }
    }

    /// The blocks of [`vehicle_like`]: slow 0..3, stiff 3..5.
    fn blocks(z: &Mat<5>) -> (Mat<3>, [[f64; 2]; 3], [[f64; 3]; 2], Mat<2>) {
        (
            std::array::from_fn(|i| std::array::from_fn(|j| z[i][j])),
            std::array::from_fn(|i| std::array::from_fn(|j| z[i][3 + j])),
            std::array::from_fn(|i| std::array::from_fn(|j| z[3 + i][j])),
            std::array::from_fn(|i| std::array::from_fn(|j| z[3 + i][3 + j])),
        )
    }

    #[test]
    fn the_split_gives_the_phi_functions_of_the_whole_block() {
        // Two routes to phi_k(Z) v: the 5 x 5 Taylor series with six doublings, and the
        // invariant-subspace split with two small blocks, which is exact for the matrix Z'
        // it represents (next test) and Z' is within 1e-8 of Z: they agree to that.
        let z = vehicle_like();
        let (d, e, b, c) = blocks(&z);
        // Split at Z / 2 and phi functions at h = 2: the split does not depend on the scale.
        let half_z = |a: &[[f64; 3]; 3]| a.map(|r| r.map(|x| x / 2.0));
        let mut split = Split::<3, 2>::new(
            &half_z(&d),
            &e.map(|r| r.map(|x| x / 2.0)),
            &b.map(|r| r.map(|x| x / 2.0)),
            &c.map(|r| r.map(|x| x / 2.0)),
        )
        .unwrap();
        assert!(split.set_step(2.0));
        split_applies(&split, &phis(&z).unwrap(), 1e-7);
    }

    /// `split.apply` against `phi_k(Z) v` from `whole`, for three vectors, both step
    /// sizes and every k, to `tol` per entry.
    fn split_applies(split: &Split<3, 2>, whole: &Phis<5>, tol: f64) {
        for v in [[1.0, 0.0, 0.0, 0.0, 0.0], [0.3, -1.2, 0.5, 2.0, -0.7], [0.0, 0.0, 0.0, 0.0, 1.0]] {
            for half in [false, true] {
                for k in 0..4 {
                    let (u_s, u_w) = split.apply(k, half, &[v[0], v[1], v[2]], &[v[3], v[4]]);
                    let want = mul_vec(if half { &whole.half[k] } else { &whole.full[k] }, &v);
                    for (i, got) in u_s.iter().chain(&u_w).enumerate() {
                        assert!(
                            (got - want[i]).abs() <= tol,
                            "phi_{k} (half: {half}) of {v:?}, row {i}: {got} vs {}",
                            want[i]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_split_s_phi_functions_are_those_of_the_matrix_it_multiplies_by() {
        // The split stops its iterations at a residual of about 1e-8: it represents Z'
        // close to Z, and its phi functions must be those of Z' itself (the method's
        // exactness rests on A v and phi_k(h A) using one A). Strong couplings slow the
        // contraction, so that Z' - Z is well above rounding here.
        let mut z = vehicle_like();
        z[3][0] = 60.0;
        z[0][3] = 0.05;
        z[1][4] = 0.04;
        let (d, e, b, c) = blocks(&z);
        let mut split = Split::<3, 2>::new(&d, &e, &b, &c).unwrap();
        assert!(split.set_step(1.0));
        // Z' column by column from apply_z.
        let mut zp = [[0.0; 5]; 5];
        for j in 0..5 {
            let mut v = [0.0; 5];
            v[j] = 1.0;
            let (u_s, u_w) = split.apply_z(&[v[0], v[1], v[2]], &[v[3], v[4]]);
            for (i, x) in u_s.iter().chain(&u_w).enumerate() {
                zp[i][j] = *x;
            }
        }
        let size = amax(&z);
        let off = amax(&axpy(&zp, -1.0, &z));
        // The residual after a change below 1e-8: about that change over 1 - contraction,
        // where rounding would leave 1e-14 of the block.
        assert!(off <= 1e-7 * size && off > 1e-12, "Z' - Z = {off:e} of {size}");
        split_applies(&split, &phis(&zp).unwrap(), 1e-13 * size);
    }

    #[test]
    fn a_stiff_block_that_is_not_stiff_gives_no_split() {
        // Stiff rates as slow as the slow block's and a strong coupling: no separation,
        // the Riccati iteration diverges.
        let mut z = vehicle_like();
        z[3][3] = -0.02;
        z[4][4] = 0.05;
        let (d, e, b, c) = blocks(&z);
        assert!(Split::<3, 2>::new(&d, &e, &b, &c).is_none());
    }

    #[test]
    fn a_non_finite_matrix_or_result_gives_none() {
        let mut z = vehicle_like();
        z[3][3] = f64::NAN;
        assert!(phis(&z).is_none());
        // e^800 overflows.
        let mut z = [[0.0; 2]; 2];
        z[0][0] = 800.0;
        assert!(phis(&z).is_none());
    }
}
