//! `cargo xtask fuzz [--seed N] [--calls M]`: the call-sequence fuzzer of the C ABI
//! (`tests/fuzz_abi.rs`) in release mode, for campaigns longer than the test's default run:
//! `cargo test --release --test fuzz_abi -- --nocapture` with `VEHICLE_FMU_FUZZ_SEED` and
//! `VEHICLE_FMU_FUZZ_CALLS` set. Without `--seed` the seed is random, and printed first so
//! that a failing campaign can be replayed (the run is deterministic for a seed).

use std::hash::{BuildHasher, Hasher};
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use crate::{run, Error, Result};

/// Calls of a campaign without `--calls`.
const DEFAULT_CALLS: u64 = 2_000_000;

/// A decimal or `0x` hexadecimal u64.
fn parse(flag: &str, s: &str) -> Result<u64> {
    let v = match s.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => s.parse(),
    };
    v.map_err(|e| Error::from(format!("{flag} {s:?}: {e}")))
}

/// A seed from the clock, the process id and the standard library's per-process keys.
fn random_seed() -> u64 {
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0));
    h.write_u32(std::process::id());
    h.finish()
}

pub fn fuzz(root: &Path, args: &[String]) -> Result<()> {
    let (mut seed, mut calls) = (None, DEFAULT_CALLS);
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        // `--seed N` and `--seed=N` alike.
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) => (f, Some(v.to_string())),
            None => (arg.as_str(), None),
        };
        let mut value = || {
            inline.clone().or_else(|| it.next().cloned()).ok_or_else(|| Error::from(format!("{flag} needs a value")))
        };
        match flag {
            "--seed" => seed = Some(parse(flag, &value()?)?),
            "--calls" => calls = parse(flag, &value()?)?,
            _ => {
                return Err(Error::from(format!(
                    "unexpected argument for fuzz: {arg:?} (usage: cargo xtask fuzz [--seed N] [--calls M])"
                )))
            }
        }
    }
    let seed = seed.unwrap_or_else(random_seed);
    println!("fuzz: seed {seed}, {calls} calls (replay with: cargo xtask fuzz --seed {seed} --calls {calls})");
    run(crate::cargo()
        .current_dir(root)
        .env("VEHICLE_FMU_FUZZ_SEED", seed.to_string())
        .env("VEHICLE_FMU_FUZZ_CALLS", calls.to_string())
        .args(["test", "--release", "--test", "fuzz_abi", "--", "--nocapture"]))
    .map_err(|e| {
        Error::with_code(
            format!(
                "{e}\nfuzz: seed {seed}, {calls} calls; replay with: cargo xtask fuzz --seed {seed} --calls {calls}"
            ),
            e.code,
        )
    })
}
