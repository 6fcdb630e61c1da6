//! Cost of one right-hand side and one Jacobian as the integrator calls them
//! (`Ramp::rhs`, `Ramp::jacobian`), for SingleTrack and DoubleTrack at a typical state:
//! 20 m/s, 0.02 rad of steer, some side-slip, yaw rate, heading and wheel slip.
//!
//! Run: `cargo bench --bench rhs [-- st|dt rhs|jac CALLS]`. Without arguments, times all
//! four (CPU clock). For repeatable instruction counts run the built binary under
//! `valgrind --tool=callgrind` with two call counts and take the difference per call.

use std::hint::black_box;

use nalgebra::SVector;
use vehicle_fmu::integrator::OdeSystem;
use vehicle_fmu::models::double_track::{self as dtm, DoubleTrack};
use vehicle_fmu::models::ode::{OdeModel, Ramp};
use vehicle_fmu::models::single_track::{self as stm, SingleTrack};

fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// The start values of the description, with `v`, `beta`, `r` and the steer set.
fn values(vars: &[vehicle_fmu::fmi::variables::VarInfo], set: &[(usize, f64)]) -> Vec<f64> {
    let mut v: Vec<f64> = vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
    for &(i, x) in set {
        v[i] = x;
    }
    v
}

/// `calls` evaluations of `sys` at `y`; `jac` picks the Jacobian.
fn run<const N: usize>(sys: &impl OdeSystem<N>, y: &SVector<f64, N>, jac: bool, calls: u64) -> f64 {
    let mut acc = 0.0;
    for _ in 0..calls {
        let y = black_box(y);
        acc += if jac { black_box(sys.jacobian(0.0, y)).1[(0, 0)] } else { black_box(sys.rhs(0.0, y))[0] };
    }
    acc
}

fn bench<M: OdeModel<N, NU>, const N: usize, const NU: usize>(
    values: &[f64],
    omega: std::ops::Range<usize>,
    jac: bool,
    calls: u64,
) -> f64 {
    let model = M::from_values(values);
    model.validate(values).unwrap();
    let mut x = model.initial_state(|i| values[i]);
    // Some wheel slip, off the series branch of the tire curves.
    for (k, i) in omega.enumerate() {
        x[i] *= 1.0 + 0.004 * (k + 1) as f64;
    }
    M::to_basis(&mut x);
    let sys = Ramp { model: &model, t0: 0.0, u0: M::INPUTS.map(|i| values[i]), du: [0.0; NU] };
    run(&sys, &SVector::from(x), jac, calls)
}

fn one(model: &str, kind: &str, calls: u64) -> f64 {
    let jac = match kind {
        "rhs" => false,
        "jac" => true,
        _ => panic!("kind is rhs or jac, not {kind}"),
    };
    match model {
        "st" => {
            use stm::md::{idx, VARIABLES};
            let v = values(
                &VARIABLES,
                &[(idx::V, 20.0), (idx::BETA, 0.01), (idx::R, 0.1), (idx::PSI, 0.3), (idx::DELTA_F, 0.02)],
            );
            bench::<SingleTrack, 8, 7>(&v, 3..5, jac, calls)
        }
        "dt" => {
            use dtm::md::{idx, VARIABLES};
            let v = values(
                &VARIABLES,
                &[
                    (idx::V, 20.0),
                    (idx::BETA, 0.01),
                    (idx::R, 0.1),
                    (idx::PSI, 0.3),
                    (idx::PHI, 0.01),
                    (idx::THETA, -0.002),
                    (idx::DELTA_FL, 0.02),
                    (idx::DELTA_FR, 0.02),
                ],
            );
            bench::<DoubleTrack, 14, 16>(&v, 7..11, jac, calls)
        }
        _ => panic!("model is st or dt, not {model}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    if let [model, kind, calls] = &args[..] {
        black_box(one(model, kind, calls.parse().expect("CALLS is a count")));
        return;
    }
    let calls = 200_000;
    for model in ["st", "dt"] {
        for kind in ["rhs", "jac"] {
            let mut t = Vec::new();
            for _ in 0..5 {
                let t0 = cpu_seconds();
                black_box(one(model, kind, calls));
                t.push(cpu_seconds() - t0);
            }
            t.sort_by(f64::total_cmp);
            println!("{model} {kind}: {:8.1} ns/call (median of 5)", t[2] / calls as f64 * 1e9);
        }
    }
}
