//! Guided proposals (`Smc::with_proposal`): moving particles by another kernel `q` and weighing
//! by `p_θ/q` must leave the target unchanged.
//!
//! The prior is a Gaussian random walk, `x_T ~ N(0, s_T²)`, `x_{t−1} = x_t + σ ε`, so
//! `x_0 ~ N(0, s_T² + T σ²)` and `E[x_0 | x_t] = x_t` (the denoiser is the identity). The proposal
//! adds a drift `δ` to every step, `q(x_{t−1} | x_t) = N(x_t + δ, σ²)`: unweighted, its samples
//! are off by `T δ`.
//!
//! Tolerances. Without events the run is plain importance sampling, and the self-normalised
//! estimate `Σ W_i f(x_i)` of `E[f]` has, by the delta method, standard error
//! `√(Σ W_i² (f(x_i) − Σ W_j f(x_j))²)`, which is `sd(f)/√ESS` when the weights and `f` are
//! unrelated: the ESS sets the tolerance. We fail a two-sided z-test at `|z| > 4.5`, a level of
//! 7e-6 per statistic. With steering events the estimates are checked over repeated runs with
//! the Student-t test of `exact_tilt`.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use smc_core::exact::{GaussianMixture, QuadraticReward};
use smc_core::proposal::gaussian_log_density;
use smc_core::{Prior, Proposal, Schedule, Smc, SmcConfig};

use crate::exact_tilt::{REPEATS, T_LIMIT, estimates_of, exact_values, worst_t_of};

const STEPS: usize = 20;
const TOP_STD: f64 = 1.0;
const STEP_STD: f64 = 0.3;
const Z_LIMIT: f64 = 4.5;

struct RandomWalk;

impl RandomWalk {
    fn data(&self) -> GaussianMixture {
        let var = TOP_STD.powi(2) + STEPS as f64 * STEP_STD.powi(2);
        GaussianMixture::new(&[1.0], &[0.0], &[var.sqrt()]).unwrap()
    }
}

impl Prior for RandomWalk {
    type State = f64;
    fn num_steps(&self) -> usize {
        STEPS
    }
    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<f64> {
        (0..n)
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut *rng);
                TOP_STD * z
            })
            .collect()
    }
    fn step(&self, _t: usize, xs: &mut [f64], rng: &mut dyn Rng) {
        for x in xs {
            let z: f64 = StandardNormal.sample(&mut *rng);
            *x += STEP_STD * z;
        }
    }
    fn denoise(&self, _t: usize, xs: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(xs);
    }
    fn noise_scale(&self, t: usize) -> f64 {
        STEP_STD * (t as f64).sqrt()
    }
}

/// The random walk's step with a drift `delta`, and (if `weigh`) its log ratio to the prior.
struct Drifted {
    delta: f64,
    weigh: bool,
}

impl Proposal<f64> for Drifted {
    fn propose(&self, _t: usize, xs: &mut [f64], log_ratio: &mut [f64], rng: &mut dyn Rng) {
        for (x, lr) in xs.iter_mut().zip(log_ratio) {
            let z: f64 = StandardNormal.sample(&mut *rng);
            let next = *x + self.delta + STEP_STD * z;
            *lr = if self.weigh {
                gaussian_log_density(next, *x, STEP_STD)
                    - gaussian_log_density(next, *x + self.delta, STEP_STD)
            } else {
                0.0
            };
            *x = next;
        }
    }
}

/// |z| of the weighted mean and variance against the exact ones, and the ESS.
fn z_scores(drift: Drifted, seed: u64) -> ([f64; 2], f64) {
    let n = 20_000;
    let out = Smc::new(
        &RandomWalk,
        &|_: &f64| 0.0,
        SmcConfig::new(n, 1.0, Schedule::never()),
    )
    .with_proposal(drift)
    .run(&mut StdRng::seed_from_u64(seed))
    .unwrap();
    let w = out.log_weights.normalized();
    let xs = &out.particles;
    let weighted = |f: &dyn Fn(f64) -> f64| -> (f64, f64) {
        let mean: f64 = xs.iter().zip(w).map(|(x, wi)| wi * f(*x)).sum();
        let se2: f64 = xs
            .iter()
            .zip(w)
            .map(|(x, wi)| (wi * (f(*x) - mean)).powi(2))
            .sum();
        (mean, se2.sqrt())
    };
    let data = RandomWalk.data();
    let (mean, se_mean) = weighted(&|x| x);
    let (var, se_var) = weighted(&|x| (x - data.mean()).powi(2));
    let exact_var = data.stds()[0].powi(2);
    (
        [
            (mean - data.mean()).abs() / se_mean,
            (var - exact_var).abs() / se_var,
        ],
        out.log_weights.ess(),
    )
}

#[test]
fn a_drifted_proposal_weighed_by_its_ratio_recovers_the_prior() {
    let (z, ess) = z_scores(
        Drifted {
            delta: 0.05,
            weigh: true,
        },
        1,
    );
    eprintln!("drifted proposal: |z| = {z:.2?}, ESS = {ess:.0}");
    assert!(ess > 5_000.0, "ESS {ess}");
    assert!(z.iter().all(|z| *z < Z_LIMIT), "|z| = {z:.2?}");
}

#[test]
fn a_drifted_proposal_without_its_ratio_is_detected() {
    let (z, _) = z_scores(
        Drifted {
            delta: 0.05,
            weigh: false,
        },
        2,
    );
    assert!(
        z[0] > 10.0 * Z_LIMIT,
        "a drift of T·δ = 1 was missed: {z:.2?}"
    );
}

#[test]
fn a_drifted_proposal_with_fk_steering_matches_the_exact_tilt() {
    let reward = QuadraticReward {
        center: 2.0,
        curvature: 0.25,
    };
    let (target, log_z) = RandomWalk.data().tilted_by_quadratic(&reward, 1.0);
    let exact = exact_values(&target, log_z.exp());
    let config = SmcConfig::new(1000, 1.0, Schedule::intermittent([15, 10, 5]));
    let runs: Vec<Vec<f64>> = (0..REPEATS as u64)
        .map(|r| {
            let out = Smc::new(&RandomWalk, &reward, config.clone())
                .with_proposal(Drifted {
                    delta: 0.05,
                    weigh: true,
                })
                .run(&mut StdRng::seed_from_u64(40_000 + r))
                .unwrap();
            assert!(out.diagnostics.iter().all(|d| d.ess.is_finite()));
            estimates_of(&out, &target)
        })
        .collect();
    let (t, means) = worst_t_of(&runs, &exact);
    eprintln!("drifted proposal + FK: worst t = {t:.2}");
    assert!(
        t < T_LIMIT,
        "worst t = {t:.2}; estimated {means:.4?}, exact {exact:.4?}"
    );
}

#[test]
fn without_a_proposal_the_weights_only_change_at_events() {
    let out = Smc::new(
        &RandomWalk,
        &|x: &f64| -x * x,
        SmcConfig::new(100, 1.0, Schedule::intermittent([10]).weighted_output()),
    )
    .run(&mut StdRng::seed_from_u64(3))
    .unwrap();
    let before: Vec<f64> = out
        .diagnostics
        .iter()
        .filter(|d| d.level > 10)
        .map(|d| d.ess)
        .collect();
    assert!(before.iter().all(|e| *e == 100.0), "{before:?}");
    let guided = Smc::new(
        &RandomWalk,
        &|x: &f64| -x * x,
        SmcConfig::new(100, 1.0, Schedule::intermittent([10]).weighted_output()),
    )
    .with_proposal(Drifted {
        delta: 0.05,
        weigh: true,
    })
    .run(&mut StdRng::seed_from_u64(3))
    .unwrap();
    // With a proposal every level reweighs, so the ESS drops before the first event too.
    assert!(guided.diagnostics[1].ess < 100.0);
}
