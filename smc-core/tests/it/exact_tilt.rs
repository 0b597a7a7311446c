//! The decisive correctness test: steering a perfect prior must reproduce the exact tilted target.
//!
//! The prior is the closed-form reverse diffusion of a Gaussian mixture (`smc_core::exact`), the
//! reward is quadratic, so `p_0(x) · exp(r(x)/τ)` is again a Gaussian mixture known in closed form.
//! No neural network is involved: any discrepancy is the engine's.
//!
//! Tolerances. Each configuration is run `R` times with independent seeds. A run's estimate of a
//! statistic (a mode weight, a moment, `Ẑ`) is a random variable whose mean is the exact value up
//! to an `O(1/N)` SMC bias (zero for `Ẑ`, which is unbiased). By the CLT the mean over `R` runs
//! has standard error `sd/√R`, with `sd` the spread across runs, so `|mean − exact| / (sd/√R)`
//! follows a Student t with `R − 1` degrees of freedom. We fail above 5, which a correct engine
//! exceeds with probability about 1e-5 per statistic (so about 1e-3 over the whole file); the
//! `O(1/N)` bias is at most a few tenths of a standard error at `N = 1000`, `R = 40`. A wrong
//! temperature moves the mode weights by tens of standard errors, and the test checks that it is
//! caught.

use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::exact::{GaussianMixture, GaussianMixtureDdpm, QuadraticReward, VpSchedule};
use smc_core::{PotentialForm, Schedule, Scheme, Smc, SmcConfig, SmcOutput};

pub(crate) const N: usize = 1000;
pub(crate) const REPEATS: usize = 40;
pub(crate) const T_LIMIT: f64 = 5.0;
pub(crate) const TAU: f64 = 1.0;

pub(crate) fn prior() -> GaussianMixtureDdpm {
    GaussianMixtureDdpm {
        data: GaussianMixture::new(&[0.5, 0.3, 0.2], &[-3.0, 0.0, 3.5], &[0.5, 0.7, 0.4]).unwrap(),
        schedule: VpSchedule::linear(50, 0.005, 0.25),
    }
}

pub(crate) fn reward() -> QuadraticReward {
    QuadraticReward {
        center: 6.0,
        curvature: 0.1,
    }
}

/// Per-run estimates: the mode weights (as the weighted mean of the target's responsibilities,
/// whose expectation under the target is exactly the mode weight), the mean, the second moment
/// and `Ẑ`.
fn estimates(config: &SmcConfig, target: &GaussianMixture, seed: u64) -> Vec<f64> {
    let p = prior();
    let q = reward();
    let out = Smc::new(&p, &q, config.clone())
        .run(&mut StdRng::seed_from_u64(seed))
        .unwrap();
    estimates_of(&out, target)
}

/// The estimates of [`estimates`] read off one run's output.
pub(crate) fn estimates_of(out: &SmcOutput<f64>, target: &GaussianMixture) -> Vec<f64> {
    let w = out.log_weights.normalized();
    let mut modes = vec![0.0; target.len()];
    let mut resp = vec![0.0; target.len()];
    for (x, wi) in out.particles.iter().zip(w) {
        target.responsibilities(*x, &mut resp);
        for (m, r) in modes.iter_mut().zip(&resp) {
            *m += wi * r;
        }
    }
    let mean: f64 = out.particles.iter().zip(w).map(|(x, wi)| wi * x).sum();
    let second: f64 = out.particles.iter().zip(w).map(|(x, wi)| wi * x * x).sum();
    modes.extend([mean, second, out.log_normalizer.exp()]);
    modes
}

/// The exact values of [`estimates`] for `target` and normaliser `z`.
pub(crate) fn exact_values(target: &GaussianMixture, z: f64) -> Vec<f64> {
    let mut v = target.weights().to_vec();
    v.extend([target.mean(), target.second_moment(), z]);
    v
}

/// The largest |t| statistic over all estimates, and the estimates' means, for `REPEATS` runs.
fn worst_t(
    config: &SmcConfig,
    target: &GaussianMixture,
    exact: &[f64],
    seed: u64,
) -> (f64, Vec<f64>) {
    let runs: Vec<Vec<f64>> = (0..REPEATS as u64)
        .map(|r| estimates(config, target, seed * 1000 + r))
        .collect();
    worst_t_of(&runs, exact)
}

/// The largest |t| statistic of per-run estimates `runs` against `exact`, and their means.
pub(crate) fn worst_t_of(runs: &[Vec<f64>], exact: &[f64]) -> (f64, Vec<f64>) {
    let repeats = runs.len();
    let mut worst: f64 = 0.0;
    let mut means = Vec::new();
    for (j, &e) in exact.iter().enumerate() {
        let xs: Vec<f64> = runs.iter().map(|r| r[j]).collect();
        let mean = xs.iter().sum::<f64>() / repeats as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (repeats - 1) as f64;
        let se = (var / repeats as f64).sqrt();
        let t = if se > 0.0 {
            (mean - e).abs() / se
        } else if (mean - e).abs() < 1e-12 {
            0.0
        } else {
            f64::INFINITY
        };
        worst = worst.max(t);
        means.push(mean);
    }
    (worst, means)
}

pub(crate) fn tilted(temperature: f64) -> (GaussianMixture, f64) {
    let (target, log_z) = prior().data.tilted_by_quadratic(&reward(), temperature);
    (target, log_z.exp())
}

/// Checks a run against the exact tilt at the run's own temperature.
fn assert_matches(name: &str, config: SmcConfig, seed: u64) {
    let (target, z) = tilted(config.temperature);
    let exact = exact_values(&target, z);
    let (t, means) = worst_t(&config, &target, &exact, seed);
    eprintln!("{name}: worst t = {t:.2}");
    assert!(
        t < T_LIMIT,
        "{name}: worst t = {t:.2}; estimated {means:.4?}, exact {exact:.4?}"
    );
}

fn intermittent() -> Schedule {
    Schedule::intermittent([45, 35, 25, 15, 8, 3])
}

#[test]
fn difference_potential_intermittent_schedule_matches_the_tilt() {
    assert_matches(
        "difference/intermittent",
        SmcConfig::new(N, TAU, intermittent()),
        1,
    );
}

#[test]
fn difference_potential_ess_schedule_matches_the_tilt() {
    assert_matches(
        "difference/ess",
        SmcConfig::new(N, TAU, Schedule::ess_triggered(0.5)),
        2,
    );
}

#[test]
fn both_schedules_together_and_a_weighted_output_match_the_tilt() {
    let schedule = Schedule::intermittent_and_ess([40, 20], 0.3).weighted_output();
    assert_matches(
        "difference/both/weighted",
        SmcConfig::new(N, TAU, schedule),
        3,
    );
}

/// The max, sum and immediate forms are consistent only thanks to the final correction, but
/// their intermediate twists over-tilt (the sum form weighs early rewards once per later event),
/// so at τ = 1 with six events they starve whole modes at N = 1000: a variance problem, not a
/// bias. They are therefore checked at a milder τ = 4 with two intermediate events, where every
/// mode keeps particles and the exact answer still differs clearly from both the prior and τ = 1.
#[test]
fn every_potential_form_and_scheme_matches_the_tilt_after_the_final_correction() {
    for (i, form) in PotentialForm::ALL.into_iter().enumerate() {
        let scheme = Scheme::ALL[i % Scheme::ALL.len()];
        let schedule = Schedule::intermittent([30, 10]);
        let config = SmcConfig {
            potential: form,
            scheme,
            ..SmcConfig::new(N, 4.0, schedule)
        };
        assert_matches(&format!("{form}/{scheme}"), config, 10 + i as u64);
    }
    let config = SmcConfig {
        scheme: Scheme::Ssp,
        ..SmcConfig::new(N, TAU, intermittent())
    };
    assert_matches("difference/ssp", config, 20);
}

#[test]
fn unsteered_sampling_matches_the_untilted_mixture() {
    let data = prior().data;
    let mut exact = exact_values(&data, 1.0);
    // With no event Ẑ is reported as exp(0) = 1, the normaliser of the untilted prior.
    exact[data.len() + 2] = 1.0;
    let (t, means) = worst_t(&SmcConfig::new(N, TAU, Schedule::never()), &data, &exact, 4);
    assert!(
        t < T_LIMIT,
        "plain: worst t = {t:.2}; estimated {means:.4?}, exact {exact:.4?}"
    );
}

#[test]
fn a_wrong_temperature_is_detected() {
    let (target, z) = tilted(TAU);
    let exact = exact_values(&target, z);
    let wrong = SmcConfig::new(N, 2.0 * TAU, intermittent());
    let (t, means) = worst_t(&wrong, &target, &exact, 5);
    eprintln!("wrong temperature: worst t = {t:.2}");
    assert!(
        t > 4.0 * T_LIMIT,
        "τ = 2 was not told apart from τ = 1: t = {t:.2}, {means:.4?}"
    );
}
