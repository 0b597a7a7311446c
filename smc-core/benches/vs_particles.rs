//! Normalise + resample timings for the comparison with Chopin's `particles`
//! (`tools/bench-resampling/run.py` drives this and the Python side in alternation).
//!
//! Not a criterion bench: one invocation is one round, so that the runner can interleave rounds
//! of both languages under the same machine load. Each case (scheme × size) is timed `--reps`
//! times after one warm-up call and printed as `rust <scheme> <n> <seconds> …` (one line per
//! case, every repetition's time). Input: `n` log-weights `−5 U`, `U ~ U[0, 1)`, the same as the
//! Python side; the work timed is `LogWeights::from_log_unnormalized_in` (normalised log and
//! linear weights) followed by the scheme, `n` offspring, buffers reused.
//!
//! ```text
//! cargo bench -p smc-core --features bench --bench vs_particles -- --reps 5 --sizes 10000,1000000 --schemes ssp,systematic
//! ```

use std::hint::black_box;
use std::time::Instant;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use smc_core::{LogWeights, Resampler, Scheme};

fn main() {
    let mut reps = 5usize;
    let mut sizes = vec![10_000usize, 1_000_000];
    let mut schemes = Scheme::ALL.to_vec();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--reps" => reps = args.next().and_then(|v| v.parse().ok()).expect("--reps N"),
            "--sizes" => {
                sizes = args
                    .next()
                    .expect("--sizes N,N")
                    .split(',')
                    .map(|s| s.parse().expect("a size"))
                    .collect()
            }
            "--schemes" => {
                schemes = args
                    .next()
                    .expect("--schemes NAME,NAME")
                    .split(',')
                    .map(|s| s.parse().expect("a scheme name"))
                    .collect()
            }
            // `cargo bench` passes `--bench`; ignore it and anything else.
            _ => {}
        }
    }
    for &n in &sizes {
        let mut rng = StdRng::seed_from_u64(1);
        let raw: Vec<f64> = (0..n).map(|_| -5.0 * rng.random::<f64>()).collect();
        // Small inputs are repeated inside one timing so that a timing is at least ~1 ms.
        let inner = (1_000_000 / n).clamp(1, 1000);
        for &scheme in &schemes {
            let mut rng = StdRng::seed_from_u64(2);
            let mut ancestors = Vec::with_capacity(n + 8);
            let mut spare = LogWeights::uniform(n);
            let mut once = |spare: &mut LogWeights| {
                let w = LogWeights::from_log_unnormalized_in(
                    black_box(&raw),
                    std::mem::replace(spare, LogWeights::uniform(0)),
                );
                scheme.resample(&w, n, &mut rng, &mut ancestors);
                black_box(ancestors.len());
                *spare = w;
            };
            once(&mut spare);
            let times: Vec<String> = (0..reps)
                .map(|_| {
                    let t = Instant::now();
                    for _ in 0..inner {
                        once(&mut spare);
                    }
                    format!("{:.9}", t.elapsed().as_secs_f64() / inner as f64)
                })
                .collect();
            println!("rust {} {n} {}", scheme.name(), times.join(" "));
        }
    }
}
