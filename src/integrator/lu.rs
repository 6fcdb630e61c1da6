//! Fixed-size LU factorisation with partial pivoting for the iteration matrix of
//! RODAS4: one factorisation and six solves per step, on the stack.
//!
//! The same elimination as nalgebra's `lu()`, written for `const N` so that every loop has
//! a compile-time bound (no dynamic dimension checks, no `DimMin` bounds); the solves
//! multiply by reciprocals of the pivots instead of dividing, with `U` stored row-scaled so
//! that the back substitution's dependency chain is one multiply-subtract per row.

use nalgebra::{SMatrix, SVector};

/// `P A = L U` of a square matrix `A`, `L` unit lower triangular, `U` upper triangular,
/// computed by Gaussian elimination with partial pivoting:
///
/// ```text
/// for k = 0..N:
///     p = argmax_{i >= k} |a_ik|              (first of equal maxima)
///     swap rows k and p of a and of the permutation
///     l_ik = a_ik / a_kk                      (i > k; stored where a_ik was)
///     a_ij -= l_ik a_kj                       (i > k, j > k)
///     a_kj /= a_kk                            (j > k: row k of D^-1 U, D = diag(U))
/// solve A x = b:  y = P b,  L z = y (forward),  (D^-1 U) x = D^-1 z (backward)
/// ```
///
/// Both factors are packed into one matrix: `L` strictly below the diagonal (its unit
/// diagonal implied), `D^-1 U` strictly above it, `D^-1` separately. `L` and the pivots
/// are bit for bit those of nalgebra.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lu<const N: usize> {
    /// The packed factors by columns: `cols[j][i]` is the entry (i, j) (the diagonal
    /// keeps `u_kk`, unused). Column-major like nalgebra's storage (the input is copied as
    /// it lies), and column-major is the layout in which every inner loop runs down a
    /// column, contiguously: the pivot search, the scaling by the pivot, the rank-1 update
    /// `a_ij -= l_ik a_kj` (an axpy per column j), and both triangular solves in their axpy
    /// form. Only the row swap and the scaling of row k of U are strided, O(N) per column.
    cols: [[f64; N]; N],
    /// `1 / u_kk`, finite and non-zero.
    inv_pivot: [f64; N],
    /// `perm[i]`: the row of `A` that is row `i` of `P A`.
    perm: [usize; N],
}

// Index loops over ranges of the fixed-size arrays: with `N` a constant the bounds checks
// vanish and the loops vectorise; the same loops as zips of sub-slices cost ~35 % more
// instructions at N = 14 (callgrind, benches/lu.rs).
#[allow(clippy::needless_range_loop)]
impl<const N: usize> Lu<N> {
    /// Factorises `a`. `None` when `a` is singular or not finite: some pivot, the largest
    /// remaining entry of its column, is exactly 0, or not finite, or a factor entry is not
    /// finite (every non-finite entry of `a` ends up in the factors, as does an overflow).
    pub fn factor(a: &SMatrix<f64, N, N>) -> Option<Lu<N>> {
        let mut cols = a.data.0;
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        let mut inv_pivot = [0.0; N];
        for k in 0..N {
            let mut p = k;
            let mut best = cols[k][k].abs();
            for i in k + 1..N {
                let v = cols[k][i].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            // `best` is NaN only when the candidate on the diagonal is NaN.
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            if p != k {
                for col in cols.iter_mut() {
                    col.swap(k, p);
                }
                perm.swap(k, p);
            }
            let inv = 1.0 / cols[k][k];
            if !inv.is_finite() {
                return None;
            }
            inv_pivot[k] = inv;
            for i in k + 1..N {
                cols[k][i] *= inv;
            }
            let ck = cols[k];
            for cj in &mut cols[k + 1..] {
                let ukj = cj[k];
                for i in k + 1..N {
                    cj[i] -= ck[i] * ukj;
                }
                // Row k of U is final: store it divided by the pivot (see `solve`).
                cj[k] = ukj * inv;
            }
        }
        // 0 x is 0 when x is finite and NaN otherwise; one accumulator per row keeps the
        // check branch-free and vectorised.
        let mut acc = [0.0; N];
        for col in &cols {
            for (s, x) in acc.iter_mut().zip(col) {
                *s += x * 0.0;
            }
        }
        if acc.iter().any(|&s| s != 0.0) {
            return None;
        }
        Some(Lu { cols, inv_pivot, perm })
    }

    /// Solves `A x = b`.
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = [0.0; N];
        for (xi, &p) in x.iter_mut().zip(&self.perm) {
            *xi = b[p];
        }
        // Forward, unit lower triangle: subtract column j times x_j from the rows below.
        for j in 0..N {
            let xj = x[j];
            for i in j + 1..N {
                x[i] -= self.cols[j][i] * xj;
            }
        }
        // Backward with the rows of U divided by their pivots, D^-1 U x = D^-1 z: the
        // scaling is done for all rows at once, off the chain x_j -> x_{j-1}, which is
        // then one multiply and one subtraction per row.
        for (xi, d) in x.iter_mut().zip(&self.inv_pivot) {
            *xi *= d;
        }
        for j in (1..N).rev() {
            let xj = x[j];
            for i in 0..j {
                x[i] -= self.cols[j][i] * xj;
            }
        }
        SVector::from(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Const, DimMin};

    /// Deterministic LCG (Knuth's MMIX constants): uniform in [-1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    fn random_matrix<const N: usize>(rng: &mut Lcg) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|_, _| rng.next())
    }

    fn inf_norm<const N: usize>(a: &SMatrix<f64, N, N>) -> f64 {
        (0..N).map(|i| a.row(i).iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max)
    }

    /// Random well-conditioned matrices: a small backward error, and agreement with
    /// nalgebra to within the condition number times a few ulps.
    fn matches_nalgebra<const N: usize>(seed: u64)
    where
        Const<N>: DimMin<Const<N>, Output = Const<N>>,
    {
        let mut rng = Lcg(seed);
        let mut tested = 0;
        for trial in 0..200 {
            // Half plain random, half like the iteration matrix 1/(gamma h) I - J.
            let mut a = random_matrix::<N>(&mut rng);
            if trial % 2 == 1 {
                a *= 1000.0;
                for i in 0..N {
                    a[(i, i)] += 1.0 / (0.25 * 2e-3);
                }
            }
            let b = SVector::<f64, N>::from_fn(|_, _| rng.next());
            let ours = Lu::factor(&a).expect("random matrix is regular");
            let x = ours.solve(&b);
            let na = a.lu();
            let xn = na.solve(&b).unwrap();
            let a_inv = na.try_inverse().unwrap();
            let cond = inf_norm(&a) * inf_norm(&a_inv);
            if cond > 1e6 {
                continue; // not well-conditioned: skip
            }
            let residual = (a * x - b).amax();
            assert!(residual <= 1e-13 * inf_norm(&a) * x.amax(), "N = {N}, trial {trial}: residual {residual:e}");
            let tol = 8.0 * N as f64 * f64::EPSILON * cond;
            assert_relative_eq!(x, xn, epsilon = tol * xn.amax(), max_relative = tol);
            tested += 1;
        }
        assert!(tested >= 180, "N = {N}: only {tested} of 200 well-conditioned");
    }

    #[test]
    fn random_matrices_solve_like_nalgebra() {
        matches_nalgebra::<3>(1);
        matches_nalgebra::<8>(2);
        matches_nalgebra::<14>(3);
    }

    #[test]
    fn factors_are_those_of_nalgebra() {
        // Same pivots, same operations in the factorisation: bit for bit (U divided by
        // the pivots as 1 / u_ii is applied).
        let mut rng = Lcg(7);
        let a = random_matrix::<8>(&mut rng);
        let ours = Lu::factor(&a).unwrap();
        let (p, l, u) = a.lu().unpack();
        let mut pa = a;
        p.permute_rows(&mut pa);
        for j in 0..8 {
            for i in 0..8 {
                let want = if i > j {
                    l[(i, j)]
                } else if i < j {
                    u[(i, j)] * (1.0 / u[(i, i)])
                } else {
                    u[(i, j)]
                };
                assert_eq!(ours.cols[j][i], want);
                assert_eq!(a[(ours.perm[i], j)], pa[(i, j)]);
            }
        }
    }

    #[test]
    fn zero_on_the_diagonal_needs_pivoting() {
        let a = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 0.0, 3.0, 4.0, 1.0, 0.0);
        let x = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
        let lu = Lu::factor(&a).unwrap();
        assert_ne!(lu.perm, [0, 1, 2]);
        assert_relative_eq!(lu.solve(&(a * x)), x, epsilon = 1e-15);
        // A permutation matrix: every column needs a swap, and the solve is exact.
        let p = SMatrix::<f64, 3, 3>::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0);
        assert_eq!(Lu::factor(&p).unwrap().solve(&x), p.transpose() * x);
    }

    #[test]
    fn singular_and_non_finite_matrices_give_none() {
        let mut rng = Lcg(11);
        let mut a = random_matrix::<8>(&mut rng);
        for j in 0..8 {
            a[(5, j)] = a[(2, j)];
        }
        assert!(Lu::factor(&a).is_none());
        assert!(Lu::factor(&SMatrix::<f64, 4, 4>::zeros()).is_none());
        for (i, j) in [(0, 0), (3, 0), (0, 7), (7, 7), (4, 2)] {
            let mut a = random_matrix::<8>(&mut rng);
            a[(i, j)] = f64::NAN;
            assert!(Lu::factor(&a).is_none(), "NaN at ({i}, {j})");
            a[(i, j)] = f64::INFINITY;
            assert!(Lu::factor(&a).is_none(), "inf at ({i}, {j})");
        }
        // Finite entries whose elimination overflows.
        let a = SMatrix::<f64, 2, 2>::new(1.0, f64::MAX, -1.0, f64::MAX);
        assert!(Lu::factor(&a).is_none());
    }
}
