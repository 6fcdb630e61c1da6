//! Cost of the linear algebra of one RODAS4 step: one LU factorisation of the iteration
//! matrix `1/(gamma h) I - J` and six solves, nalgebra's `lu()` against the fixed-size
//! `integrator::lu::Lu`, for N = 8 (SingleTrack) and N = 14 (DoubleTrack), measured side
//! by side in one run. `J` is random with entries of magnitude 1..1000 (log-uniform,
//! random sign), `h` = 2 ms, `gamma` = 0.25.
//!
//! Run: `cargo bench --bench lu`. Reports CPU time per factorisation + 6 solves (process
//! CPU clock, median of repetitions) and the ratio; `-- 8` or `-- 14` runs one size only.
//! `-- once` runs each kernel once over the matrix set, for `valgrind --tool=callgrind`
//! (the kernels are the `#[inline(never)]` functions `kernel_nalgebra` and `kernel_ours`).

use std::hint::black_box;

use nalgebra::{Const, DimMin, SMatrix, SVector};
use vehicle_fmu::integrator::lu::Lu;

/// Matrices in the set (each timed once per repetition).
const SET: usize = 256;

fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Deterministic LCG: uniform in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

type Case<const N: usize> = (SMatrix<f64, N, N>, [SVector<f64, N>; 6]);

fn cases<const N: usize>(seed: u64) -> Vec<Case<N>> {
    let mut rng = Lcg(seed);
    let h = 2e-3;
    (0..SET)
        .map(|_| {
            let j = SMatrix::<f64, N, N>::from_fn(|_, _| {
                let sign = if rng.next() < 0.5 { -1.0 } else { 1.0 };
                sign * 10f64.powf(3.0 * rng.next())
            });
            let w = SMatrix::<f64, N, N>::identity() * (1.0 / (0.25 * h)) - j;
            let b = std::array::from_fn(|_| SVector::<f64, N>::from_fn(|_, _| rng.next() - 0.5));
            (w, b)
        })
        .collect()
}

/// Factorisation and six solves per case, as in one RODAS4 step: each right-hand side
/// depends on the previous solution (as the stages do), so the solves' latency counts.
/// Returns a checksum.
#[inline(never)]
fn kernel_nalgebra<const N: usize>(cases: &[Case<N>]) -> f64
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let mut sum = 0.0;
    for (w, bs) in cases {
        let lu = black_box(w).lu();
        assert!(lu.is_invertible());
        let mut x = SVector::<f64, N>::zeros();
        for b in bs {
            x = lu.solve(&(black_box(b) + x * 1e-3)).unwrap();
        }
        sum += x[N - 1];
    }
    sum
}

#[inline(never)]
fn kernel_ours<const N: usize>(cases: &[Case<N>]) -> f64 {
    let mut sum = 0.0;
    for (w, bs) in cases {
        let lu = Lu::factor(black_box(w)).unwrap();
        let mut x = SVector::<f64, N>::zeros();
        for b in bs {
            x = lu.solve(&(black_box(b) + x * 1e-3));
        }
        sum += x[N - 1];
    }
    sum
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn compare<const N: usize>(seed: u64, once: bool)
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let cs = cases::<N>(seed);
    let (a, b) = (kernel_nalgebra(&cs), kernel_ours(&cs));
    assert!((a - b).abs() <= 1e-12 * a.abs().max(1e-300), "N = {N}: checksums {a} vs {b}");
    if once {
        return;
    }
    // Interleaved repetitions: both kernels see the same machine load.
    let (reps, inner) = (51, 20);
    let (mut t_na, mut t_ours) = (Vec::new(), Vec::new());
    for _ in 0..reps {
        let t0 = cpu_seconds();
        for _ in 0..inner {
            black_box(kernel_nalgebra(black_box(&cs)));
        }
        let t1 = cpu_seconds();
        for _ in 0..inner {
            black_box(kernel_ours(black_box(&cs)));
        }
        let t2 = cpu_seconds();
        t_na.push(t1 - t0);
        t_ours.push(t2 - t1);
    }
    let per = 1e9 / (inner * SET) as f64;
    let (na, ours) = (median(t_na) * per, median(t_ours) * per);
    println!(
        "N = {N:2}: nalgebra lu + 6 solves {na:7.1} ns   Lu::factor + 6 solves {ours:7.1} ns   ratio {:.2}",
        na / ours
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let once = args.iter().any(|a| a == "once");
    let (n8, n14) = (args.iter().any(|a| a == "8"), args.iter().any(|a| a == "14"));
    if !once {
        println!("LU + 6 solves of 1/(0.25 h) I - J, h = 2 ms, |J_ij| in 1..1000, median of 51 (CPU):");
    }
    if n8 || !n14 {
        compare::<8>(1, once);
    }
    if n14 || !n8 {
        compare::<14>(2, once);
    }
}
