//! The scalar type of the right-hand sides, and smooth helpers with exact limits.

use num_dual::DualNum;

/// A real number or a dual number over `f64`: what every right-hand side is generic over.
pub trait Real: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Real for T {}

/// The constant `x` as a scalar of type `T` (zero derivative).
#[inline(always)]
pub fn c<T: Real>(x: f64) -> T {
    T::from(x)
}

/// Threshold below which the series of [`sinc`] and [`atanc`] are used. At `|x| < 1e-3`
/// the first omitted series term is below `x^6/5040 < 2e-22`, far under f64 resolution of
/// the leading 1, and the derivative's omitted term below `6x^5/5040 < 1.2e-18`.
const SERIES_BELOW: f64 = 1e-3;

/// `sin(x)/x`, with its value 1 at `x = 0` and exact derivatives there.
///
/// ```text
/// sinc(x) = 1 - x^2/6 + x^4/120 - ...   for |x| < 1e-3
/// ```
#[inline]
pub fn sinc<T: Real>(x: T) -> T {
    if x.re().abs() < SERIES_BELOW {
        let x2 = x * x;
        c::<T>(1.0) - x2 * (c::<T>(1.0 / 6.0) - x2 * (1.0 / 120.0))
    } else {
        x.sin() / x
    }
}

/// `(sin(x), sinc(x))` from one sine: exactly `x.sin()` and [`sinc`]`(x)`.
#[inline]
pub fn sin_sinc<T: Real>(x: T) -> (T, T) {
    let s = x.sin();
    if x.re().abs() < SERIES_BELOW {
        (s, sinc(x))
    } else {
        (s, s / x)
    }
}

/// `atan(x)/x`, with its value 1 at `x = 0` and exact derivatives there.
///
/// ```text
/// atanc(x) = 1 - x^2/3 + x^4/5 - ...   for |x| < 1e-3
/// ```
#[inline]
pub fn atanc<T: Real>(x: T) -> T {
    if x.re().abs() < SERIES_BELOW {
        let x2 = x * x;
        c::<T>(1.0) - x2 * (c::<T>(1.0 / 3.0) - x2 * (1.0 / 5.0))
    } else {
        x.atan() / x
    }
}

/// `hypot(a, b)` with the f64 value of `f64::hypot` (bit for bit) and exact first
/// derivatives (0 at the origin, where the length has no derivative).
#[inline]
pub fn hypot<T: Real>(a: T, b: T) -> T {
    let (a0, b0) = (a.re(), b.re());
    let h = a0.hypot(b0);
    if h == 0.0 {
        return c(0.0);
    }
    // (a - a0) and (b - b0) have zero real part: the value is exactly h.
    c::<T>(h) + (a - a0) * (a0 / h) + (b - b0) * (b0 / h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use num_dual::{first_derivative, Dual64};

    #[test]
    fn sinc_and_atanc_are_continuous_across_the_series_threshold() {
        for &x in &[0.999e-3, 1.001e-3, -0.999e-3, 1e-5] {
            let xd: f64 = x;
            assert_relative_eq!(sinc(xd), xd.sin() / xd, max_relative = 1e-15);
            assert_relative_eq!(atanc(xd), xd.atan() / xd, max_relative = 1e-15);
        }
        assert_eq!(sinc(0.0f64), 1.0);
        assert_eq!(atanc(0.0f64), 1.0);
    }

    #[test]
    fn derivatives_match_the_closed_forms_on_both_sides_of_the_threshold() {
        for &x in &[0.5e-3, 2e-3, 0.3] {
            let (_, d) = first_derivative(|x: Dual64| sinc(x), x);
            let exact = (x * x.cos() - x.sin()) / (x * x);
            assert_relative_eq!(d, exact, max_relative = 1e-6, epsilon = 1e-12);
            let (_, d) = first_derivative(|x: Dual64| atanc(x), x);
            let exact = (x / (1.0 + x * x) - x.atan()) / (x * x);
            assert_relative_eq!(d, exact, max_relative = 1e-6, epsilon = 1e-12);
        }
        let (_, d0) = first_derivative(|x: Dual64| sinc(x), 0.0);
        assert_eq!(d0, 0.0);
    }
}
