//! A model written against rand 0.9 steered by `smc-core`, which is built on rand 0.10.
//!
//! The two `rand`s are different crates with different `Rng` traits. The model names the
//! engine's RNG only through `smc_core::rand` (the re-export), and keeps rand 0.9 for its own
//! sampling: each batch call seeds a rand 0.9 `SmallRng` from the engine's RNG, so a run is still
//! a pure function of the one seed given to `Smc::run`.

use rand::rngs::SmallRng;
use rand::{Rng as _, SeedableRng as _};
use smc_core::Prior;
use smc_core::rand::Rng as EngineRng;

/// A random walk on the line, `x_T ~ U(−1, 1)`, `x_{t−1} = x_t + U(−0.1, 0.1)`, whose noise is
/// drawn with rand 0.9.
pub struct Rand09Walk {
    /// Number of reverse steps `T`.
    pub steps: usize,
}

/// A rand 0.9 generator seeded from the engine's (rand 0.10) generator.
fn own_rng(engine: &mut dyn EngineRng) -> SmallRng {
    SmallRng::seed_from_u64(engine.next_u64())
}

impl Prior for Rand09Walk {
    type State = f64;

    fn num_steps(&self) -> usize {
        self.steps
    }

    fn init(&self, n: usize, rng: &mut dyn EngineRng) -> Vec<f64> {
        let mut own = own_rng(rng);
        (0..n).map(|_| own.random_range(-1.0..1.0)).collect()
    }

    fn step(&self, _t: usize, states: &mut [f64], rng: &mut dyn EngineRng) {
        let mut own = own_rng(rng);
        for x in states {
            *x += own.random_range(-0.1..0.1);
        }
    }

    fn denoise(&self, _t: usize, states: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(states);
    }

    fn noise_scale(&self, t: usize) -> f64 {
        0.06 * (t as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use smc_core::rand::SeedableRng as _;
    use smc_core::rand::rngs::StdRng;
    use smc_core::{Schedule, Smc, SmcConfig};

    fn run(seed: u64) -> smc_core::SmcOutput<f64> {
        let reward = |x: &f64| -(x - 0.5).powi(2);
        let config = SmcConfig::new(500, 0.05, Schedule::intermittent([15, 10, 5]));
        Smc::new(&Rand09Walk { steps: 20 }, &reward, config)
            .run(&mut StdRng::seed_from_u64(seed))
            .unwrap()
    }

    #[test]
    fn a_rand_0_9_model_runs_under_the_engine_and_is_steered() {
        let out = run(1);
        assert_eq!(out.particles.len(), 500);
        let mean = out.particles.iter().sum::<f64>() / 500.0;
        // The walk alone has mean 0; the reward pulls it towards 0.5.
        assert!(mean > 0.25, "mean {mean}");
        assert!(out.log_normalizer.is_finite());
        // The one engine seed fixes the run, rand 0.9 draws included.
        assert_eq!(run(1).particles, out.particles);
        assert_ne!(run(2).particles, out.particles);
    }
}
