//! The system libm against the libm crate (musl's kernels) for the transcendental
//! functions of the right-hand sides, on the arguments they see: `sin` of `C atan(...)`
//! (|x| < 2.9) and of slip angles, `atan` of `B s` and of the Magic Formula's phi (|x| < 10).
//! Side by side in one run, CPU time per call, median of repetitions.
//!
//! Run: `cargo bench --bench transcendentals`. Instruction counts, which do not depend on
//! the machine's load: `valgrind --tool=callgrind` on the binary with the argument `std` or
//! `libm` (one pass of each function).

use std::hint::black_box;

fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

const N: usize = 200_000;

fn args(scale: f64) -> Vec<f64> {
    (0..N).map(|i| scale * (2.0 * (i as f64 + 0.5) / N as f64 - 1.0)).collect()
}

fn pass(f: impl Fn(f64) -> f64, xs: &[f64]) -> f64 {
    xs.iter().map(|&x| f(black_box(x))).sum()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let (s, a) = (args(2.9), args(10.0));
    let which = std::env::args().nth(1);
    match which.as_deref() {
        Some("std") => {
            println!("{}", pass(f64::sin, &s) + pass(f64::atan, &a) + pass(|x| x.sin_cos().0, &s));
            return;
        }
        Some("libm") => {
            println!("{}", pass(libm::sin, &s) + pass(libm::atan, &a) + pass(|x| libm::sincos(x).0, &s));
            return;
        }
        _ => {}
    }
    // Both agree to an ulp or two (musl's and glibc's are both within one ulp).
    for (&x, &y) in s.iter().zip(&a) {
        assert!((x.sin() - libm::sin(x)).abs() <= 2.0 * f64::EPSILON * x.sin().abs().max(f64::MIN_POSITIVE));
        assert!((y.atan() - libm::atan(y)).abs() <= 2.0 * f64::EPSILON * y.atan().abs());
    }
    let mut t = [(); 6].map(|_| Vec::new());
    for _ in 0..15 {
        let fs: [&dyn Fn() -> f64; 6] = [
            &|| pass(f64::sin, &s),
            &|| pass(libm::sin, &s),
            &|| pass(f64::atan, &a),
            &|| pass(libm::atan, &a),
            &|| pass(|x| x.sin_cos().0, &s),
            &|| pass(|x| libm::sincos(x).0, &s),
        ];
        for (k, f) in fs.iter().enumerate() {
            let t0 = cpu_seconds();
            black_box(f());
            t[k].push(cpu_seconds() - t0);
        }
    }
    let ns: Vec<f64> = t.into_iter().map(|v| median(v) / N as f64 * 1e9).collect();
    println!("CPU ns per call, median of 15 passes of {N}:");
    for (k, name) in ["sin", "atan", "sin_cos"].iter().enumerate() {
        let (a, b) = (ns[2 * k], ns[2 * k + 1]);
        println!("  {name:8} system libm {a:6.2}   libm crate {b:6.2}   ratio {:.2}", a / b);
    }
}
