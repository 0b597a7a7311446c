//! The engine's own cost per particle per step, with a prior and a reward that do (almost)
//! nothing, so what is measured is the loop: reweighting, ESS, resampling, reordering, genealogy.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use smc_core::{Prior, Schedule, Smc, SmcConfig};

/// A 6-dimensional state whose reverse step is a fixed contraction: no randomness, no network.
struct Contraction {
    steps: usize,
}

impl Prior for Contraction {
    type State = [f64; 6];
    fn num_steps(&self) -> usize {
        self.steps
    }
    fn init(&self, n: usize, _: &mut dyn Rng) -> Vec<[f64; 6]> {
        (0..n).map(|i| [i as f64 / n as f64; 6]).collect()
    }
    fn step(&self, _: usize, xs: &mut [[f64; 6]], _: &mut dyn Rng) {
        for x in xs {
            x[0] *= 0.99;
        }
    }
    fn denoise(&self, _: usize, xs: &[[f64; 6]], out: &mut Vec<[f64; 6]>) {
        out.clear();
        out.extend_from_slice(xs);
    }
    fn noise_scale(&self, t: usize) -> f64 {
        t as f64 * 0.01
    }
}

fn engine_overhead(c: &mut Criterion) {
    let steps = 100;
    let mut group = c.benchmark_group("engine_overhead");
    let reward = |x: &[f64; 6]| -x[0];
    for n in [100usize, 10_000] {
        // Work units: particle-steps, so the reported time per element is per particle per step.
        group.throughput(Throughput::Elements((n * steps) as u64));
        for (name, schedule) in [
            ("every_step_resampled", Schedule::intermittent(0..steps)),
            ("ess_triggered", Schedule::ess_triggered(0.5)),
        ] {
            let prior = Contraction { steps };
            let config = SmcConfig::new(n, 1.0, schedule);
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                let smc = Smc::new(&prior, &reward, config.clone());
                let mut rng = StdRng::seed_from_u64(0);
                b.iter(|| black_box(smc.run(&mut rng).unwrap().log_normalizer));
            });
        }
    }
    group.finish();
}

criterion_group!(benches, engine_overhead);
criterion_main!(benches);
