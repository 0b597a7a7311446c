//! The multinomial scheme (exponential spacings + one merge): each call returns `n` sorted
//! indices of positive-weight particles, and over many calls every particle's offspring count
//! has the Binomial(n, W_i) mean and variance.
//!
//! Tolerances: over `R` independent calls the mean count has standard error `σ_i / √R` with
//! `σ_i² = n W_i (1 − W_i)`, and the sample variance has standard error `√((μ4 − σ⁴) / R)`, with
//! the binomial fourth central moment `μ4 = σ² (1 + 3 (n − 2) W (1 − W))` (plus an `O(1/R)` term
//! from estimating the mean, negligible here). Each check fails beyond 5 standard errors, which a
//! correct sampler does with probability about 6e-7 per check (under 2e-5 over the 24 checks).
//! A scheme with systematic's variance (`frac(n W)(1 − frac(n W))`, at most 1/4) fails the
//! variance check by hundreds of standard errors.

use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::resample::multinomial;
use smc_core::{LogWeights, Resampler, Scheme};

#[test]
fn offspring_counts_are_binomial_and_output_is_sorted() {
    let raw = [
        0.21, 0.0, 0.04, 0.13, 0.002, 0.09, 0.17, 0.0, 0.11, 0.06, 0.128, 0.06,
    ];
    let total: f64 = raw.iter().sum();
    let logs: Vec<f64> = raw.iter().map(|w: &f64| (w / total).ln()).collect();
    let weights = LogWeights::from_log_unnormalized(&logs);
    let w = weights.normalized();
    let n = 40;
    let reps = 20_000;
    let mut rng = StdRng::seed_from_u64(17);
    let mut ancestors = Vec::new();
    let mut sum = vec![0.0; w.len()];
    let mut sum_sq = vec![0.0; w.len()];
    let mut counts = vec![0usize; w.len()];
    for _ in 0..reps {
        multinomial(&weights, n, &mut rng, &mut ancestors);
        assert_eq!(ancestors.len(), n);
        assert!(
            ancestors.windows(2).all(|p| p[0] <= p[1]),
            "not sorted: {ancestors:?}"
        );
        counts.iter_mut().for_each(|c| *c = 0);
        for &a in &ancestors {
            assert!(
                a < w.len() && w[a] > 0.0,
                "ancestor {a} out of range or of weight 0"
            );
            counts[a] += 1;
        }
        for i in 0..w.len() {
            sum[i] += counts[i] as f64;
            sum_sq[i] += (counts[i] * counts[i]) as f64;
        }
    }
    let (nf, r) = (n as f64, reps as f64);
    for i in 0..w.len() {
        let mean = sum[i] / r;
        let var = (sum_sq[i] - r * mean * mean) / (r - 1.0);
        let sigma2 = nf * w[i] * (1.0 - w[i]);
        let mu4 = sigma2 * (1.0 + 3.0 * (nf - 2.0) * w[i] * (1.0 - w[i]));
        let mean_tol = 5.0 * (sigma2 / r).sqrt() + 1e-12;
        let var_tol = 5.0 * ((mu4 - sigma2 * sigma2).max(0.0) / r).sqrt() + 1e-12;
        assert!(
            (mean - nf * w[i]).abs() <= mean_tol,
            "particle {i}: mean {mean}, expected {} ± {mean_tol}",
            nf * w[i]
        );
        assert!(
            (var - sigma2).abs() <= var_tol,
            "particle {i}: variance {var}, expected {sigma2} ± {var_tol}"
        );
    }
}

/// Large populations, including more offspring than particles and the reverse.
#[test]
fn large_populations_give_sorted_live_indices() {
    let mut rng = StdRng::seed_from_u64(3);
    let mut ancestors = Vec::new();
    for (len, n) in [(100_000, 100_000), (1000, 50_000), (50_000, 1000)] {
        let logs: Vec<f64> = (0..len)
            .map(|i| {
                if i % 10 == 0 {
                    f64::NEG_INFINITY
                } else {
                    -((i % 97) as f64) / 9.0
                }
            })
            .collect();
        let weights = LogWeights::from_log_unnormalized(&logs);
        Scheme::Multinomial.resample(&weights, n, &mut rng, &mut ancestors);
        assert_eq!(ancestors.len(), n);
        assert!(ancestors.windows(2).all(|p| p[0] <= p[1]));
        assert!(
            ancestors
                .iter()
                .all(|&a| a < len && weights.normalized()[a] > 0.0)
        );
    }
}
