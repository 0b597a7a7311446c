//! Steering a diffusion model whose answer is known in closed form.
//!
//! The template for steering a new diffusion model with `smc-core`: swap
//! [`GaussianMixtureDdpm`] for your prior (anything implementing `smc_core::Prior`) and
//! [`QuadraticReward`] for your reward (anything implementing `smc_core::Potential`, a closure
//! `|x: &State| -> f64` included). docs/mixture_steering.md walks through it line by line.
//!
//! Run: `cargo run --release --example mixture_steering [-- SEED]`

use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::exact::{GaussianMixture, GaussianMixtureDdpm, QuadraticReward, VpSchedule};
use smc_core::{Schedule, Smc, SmcConfig, SmcOutput};

fn main() {
    let seed: u64 = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 0,
        Some(Ok(s)) => s,
        Some(Err(e)) => {
            eprintln!("error: SEED must be a non-negative integer: {e}");
            std::process::exit(2);
        }
    };

    // The model: a three-mode data distribution behind a 50-step variance-preserving DDPM whose
    // reverse kernels are exact, and a reward that prefers x near 6.
    let prior = GaussianMixtureDdpm {
        data: GaussianMixture::new(&[0.5, 0.3, 0.2], &[-3.0, 0.0, 3.5], &[0.5, 0.7, 0.4])
            .expect("valid mixture"),
        schedule: VpSchedule::linear(50, 0.005, 0.25),
    };
    let reward = QuadraticReward {
        center: 6.0,
        curvature: 0.1,
    };
    let tau = 1.0;

    // The exact answer: p_0(x) exp(r(x)/τ) / Z.
    let (target, log_z) = prior.data.tilted_by_quadratic(&reward, tau);

    // The algorithm: 2,000 particles, the difference potential, the paper's intermittent schedule
    // plus a final event on the exact reward at t = 0.
    let schedule = Schedule::intermittent([45, 35, 25, 15, 8, 3]);
    let config = SmcConfig::new(2000, tau, schedule);
    let mut rng = StdRng::seed_from_u64(seed);
    let steered = Smc::new(&prior, &reward, config.clone())
        .run(&mut rng)
        .expect("valid configuration");
    let plain = Smc::new(
        &prior,
        &reward,
        SmcConfig {
            schedule: Schedule::never(),
            ..config
        },
    )
    .run(&mut rng)
    .expect("valid configuration");

    let steered_modes = mode_weights(&steered, &target);
    let plain_modes = mode_weights(&plain, &prior.data);
    println!("mode weights (seed {seed})");
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>10}",
        "mode", "prior", "plain", "tilted", "steered"
    );
    for k in 0..target.len() {
        println!(
            "{:>6} {:>10.4} {:>10.4} {:>10.4} {:>10.4}",
            k,
            prior.data.weights()[k],
            plain_modes[k],
            target.weights()[k],
            steered_modes[k]
        );
    }
    println!(
        "total variation, steered vs tilted: {:.4}",
        total_variation(&steered_modes, target.weights())
    );
    println!(
        "total variation, plain vs prior:    {:.4}",
        total_variation(&plain_modes, prior.data.weights())
    );
    println!(
        "log Z: estimated {:.4}, exact {:.4}",
        steered.log_normalizer, log_z
    );
    println!(
        "\nESS trace at the steering events (N = {})",
        steered.particles.len()
    );
    println!(
        "{:>6} {:>10} {:>10} {:>12}",
        "level", "ESS", "unique", "mean reward"
    );
    for d in steered.diagnostics.iter().filter(|d| d.event) {
        println!(
            "{:>6} {:>10.1} {:>10} {:>12.4}",
            d.level,
            d.ess,
            d.unique_ancestors,
            d.mean_reward.unwrap_or(f64::NAN)
        );
    }
}

/// Weighted mean of the responsibilities of `mixture`'s components: the estimate of its mode
/// weights from a population that targets it.
fn mode_weights(out: &SmcOutput<f64>, mixture: &GaussianMixture) -> Vec<f64> {
    let mut modes = vec![0.0; mixture.len()];
    let mut resp = vec![0.0; mixture.len()];
    for (x, w) in out.particles.iter().zip(out.log_weights.normalized()) {
        mixture.responsibilities(*x, &mut resp);
        modes.iter_mut().zip(&resp).for_each(|(m, r)| *m += w * r);
    }
    modes
}

fn total_variation(a: &[f64], b: &[f64]) -> f64 {
    0.5 * a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>()
}
