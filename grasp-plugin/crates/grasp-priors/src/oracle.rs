//! Exact denoisers of a finite set of grasps: the priors a network would be if it had learned
//! the smoothed empirical distribution of those grasps perfectly.
//!
//! They answer "how good can a learned prior be, through this sampler and this hold test?":
//! `steer2grasp-lab prior-quality` runs the same samplers with these predictors built from each
//! held-out object's own ground-truth grasps, which gives the ceiling the networks are measured
//! against (and separates a sampler or protocol problem from a network problem).
//!
//! * [`EmpiricalNoise`] (single arm): for data `x0_i` in the GraspGen chart and the DDPM noising
//!   `x_t = √ᾱ x0 + √(1−ᾱ) ε` (per dimension), the posterior over which `x0_i` produced `x_t`
//!   has weights `w_i ∝ exp(−Σ_d (x_d − √ᾱ_d x0_{i,d})² / 2(1−ᾱ_d))`; the exact ε prediction is
//!   `(x_t − √ᾱ Σ w_i x0_i) / √(1−ᾱ)`. With a kernel bandwidth `h`
//!   ([`EmpiricalNoise::with_bandwidth`]) the data are the Gaussian mixture `Σ_i N(x0_i, h²)`
//!   instead: the weights use the variance `ᾱh² + 1−ᾱ`, and each component's posterior mean
//!   moves from `x0_i` towards the state by the gain `√ᾱ h² / (ᾱh² + 1−ᾱ)`. That stands in for
//!   a network that has learned a smooth density rather than the data points, so it separates
//!   what the sampler loses on a smooth density from what a network loses by learning it badly.
//! * [`LevelSwitch`] drives the levels above a threshold with one predictor and the rest with
//!   another. With the network above and the oracle below it answers "at which levels does the
//!   network lose the samples?" (for the shipped single-arm prior: at the last one).
//! * [`EmpiricalScore`] (dual arm): for pairs `μ_i` and the VE noising of the chart
//!   `[t1, ω1, t2, ω2]`, with `δ_i` the tangent from the state to `μ_i` (κ-scaled translation
//!   difference, left rotation `Log(R_i Rᵀ)`), the score is `Σ w_i δ_i / σ²` with
//!   `w_i ∝ exp(−‖δ_i‖² / 2σ²)` (exact in the chart, to first order on the rotation group).

use manifolds::{LieGroup, SE3};
use nalgebra::Vector6;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};

use super::dagdiff::{Pair, ScorePredictor};
use super::error::PriorError;
use super::frame::ObjectFrame;
use super::graspgen::NoisePredictor;
use super::schedule::DdpmSchedule;

/// Softmax weights of log-weights (the largest subtracted first, so nothing overflows).
fn softmax(logw: &[f64]) -> Vec<f64> {
    let max = logw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = logw.iter().map(|l| (l - max).exp()).collect();
    let total: f64 = w.iter().sum();
    w.into_iter().map(|v| v / total).collect()
}

/// The exact ε predictor of the empirical distribution of some single-arm grasps.
#[derive(Clone, Debug)]
pub struct EmpiricalNoise {
    data: Vec<Vector6<f64>>,
    schedule: DdpmSchedule,
    /// Kernel standard deviation per chart dimension (zero: the data points themselves).
    bandwidth: [f64; 6],
}

impl EmpiricalNoise {
    /// The predictor for `grasps` (world frame) in `frame`'s chart under `schedule`.
    /// `None` when `grasps` is empty (the empirical distribution does not exist).
    pub fn new(grasps: &[SE3], frame: &ObjectFrame, schedule: DdpmSchedule) -> Option<Self> {
        Self::from_charts(grasps.iter().map(|g| frame.encode(g)).collect(), schedule)
    }

    /// The predictor for grasps already in the chart. `None` when `data` is empty.
    pub fn from_charts(data: Vec<Vector6<f64>>, schedule: DdpmSchedule) -> Option<Self> {
        (!data.is_empty()).then_some(Self {
            data,
            schedule,
            bandwidth: [0.0; 6],
        })
    }

    /// The same data smoothed by a Gaussian kernel: the predictor becomes the exact ε of the
    /// mixture `Σ_i N(x0_i, diag(bandwidth²))` (chart units per dimension: κ·metres for
    /// translation, radians/π for rotation). An entry that is negative or not finite is an error
    /// that names it.
    pub fn with_bandwidth(self, bandwidth: [f64; 6]) -> Result<Self, PriorError> {
        if let Some((d, h)) = bandwidth
            .iter()
            .enumerate()
            .find(|(_, h)| !h.is_finite() || **h < 0.0)
        {
            return Err(PriorError::InvalidConfig(format!(
                "kernel bandwidth of chart dimension {d} is {h}; it must be finite and ≥ 0"
            )));
        }
        Ok(Self { bandwidth, ..self })
    }

    /// The kernel bandwidth per chart dimension.
    pub fn bandwidth(&self) -> [f64; 6] {
        self.bandwidth
    }

    /// `n` exact draws from the (smoothed) data distribution in the chart: a data point chosen
    /// uniformly plus the kernel's noise. What a sampler with no discretisation error would
    /// return.
    pub fn sample_density(&self, n: usize, rng: &mut dyn Rng) -> Vec<Vector6<f64>> {
        (0..n)
            .map(|_| {
                let x0 = self.data[rng.random_range(0..self.data.len())];
                Vector6::from_fn(|d, _| {
                    let z: f64 = StandardNormal.sample(&mut *rng);
                    x0[d] + self.bandwidth[d] * z
                })
            })
            .collect()
    }

    /// The exact posterior mean `E[x0 | x_t = x]` of the (smoothed) data at level `t`.
    pub fn posterior_mean(&self, t: usize, x: &Vector6<f64>) -> Vector6<f64> {
        let ab = self.schedule.alpha_bar(t);
        let sa = ab.map(f64::sqrt);
        let h2 = self.bandwidth.map(|h| h * h);
        // Per dimension: the variance of x_t given the component, and the component
        // posterior's gain on the residual x − √ᾱ x0_i (zero without a kernel).
        let var: [f64; 6] = std::array::from_fn(|d| (ab[d] * h2[d] + 1.0 - ab[d]).max(1e-12));
        let gain: [f64; 6] = std::array::from_fn(|d| sa[d] * h2[d] / var[d]);
        let logw: Vec<f64> = self
            .data
            .iter()
            .map(|x0| {
                -(0..6)
                    .map(|d| (x[d] - sa[d] * x0[d]).powi(2) / var[d])
                    .sum::<f64>()
                    / 2.0
            })
            .collect();
        let w = softmax(&logw);
        self.data
            .iter()
            .zip(&w)
            .map(|(x0, w)| Vector6::from_fn(|d, _| x0[d] + gain[d] * (x[d] - sa[d] * x0[d])) * *w)
            .sum()
    }

    /// `(√ᾱ_t, √(1−ᾱ_t))` per dimension (the latter kept off zero).
    fn scales(&self, t: usize) -> ([f64; 6], [f64; 6]) {
        let ab = self.schedule.alpha_bar(t);
        (ab.map(f64::sqrt), ab.map(|a| (1.0 - a).max(1e-12).sqrt()))
    }

    /// The ε that maps `x` at level `t` to the estimate `x0`: `(x − √ᾱ_t x0) / √(1−ᾱ_t)`.
    pub fn noise_towards(&self, t: usize, x: &Vector6<f64>, x0: &Vector6<f64>) -> Vector6<f64> {
        let (sa, sv) = self.scales(t);
        Vector6::from_fn(|d, _| (x[d] - sa[d] * x0[d]) / sv[d])
    }
}

impl NoisePredictor for EmpiricalNoise {
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
        out.clear();
        out.extend(
            xs.iter()
                .map(|x| self.noise_towards(t, x, &self.posterior_mean(t, x))),
        );
    }
}

/// A noise predictor that hands levels `t > level` to `high` and levels `t ≤ level` to `low`.
#[derive(Debug)]
pub struct LevelSwitch<H, L> {
    /// Predictor of the noisy levels `t > level`.
    pub high: H,
    /// Predictor of the levels `t ≤ level`, nearest the data.
    pub low: L,
    /// The highest level `low` answers.
    pub level: usize,
}

impl<H: NoisePredictor, L: NoisePredictor> NoisePredictor for LevelSwitch<H, L> {
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
        if t <= self.level {
            self.low.predict_noise(t, xs, out);
        } else {
            self.high.predict_noise(t, xs, out);
        }
    }
}

/// The exact score of the σ-smoothed empirical distribution of some grasp pairs.
#[derive(Clone, Debug)]
pub struct EmpiricalScore {
    pairs: Vec<Pair>,
    frame: ObjectFrame,
}

impl EmpiricalScore {
    /// The score of `pairs` (world frame) in `frame`'s chart. Both arm orders of every pair are
    /// included (the two arms are interchangeable). `None` when `pairs` is empty.
    pub fn new(pairs: &[Pair], frame: ObjectFrame) -> Option<Self> {
        if pairs.is_empty() {
            return None;
        }
        let pairs = pairs
            .iter()
            .flat_map(|[a, b]| [[*a, *b], [*b, *a]])
            .collect();
        Some(Self { pairs, frame })
    }

    /// The chart tangent `[κ(t_i − t), Log(R_i Rᵀ)]` from `from` to `to`.
    fn tangent(&self, from: &SE3, to: &SE3) -> [f64; 6] {
        let dt = (to.translation - from.translation) * self.frame.kappa;
        let dr = (to.rotation * from.rotation.inverse()).log();
        [dt.x, dt.y, dt.z, dr.x, dr.y, dr.z]
    }
}

impl ScorePredictor for EmpiricalScore {
    fn predict_score(&self, _t: usize, sigma: f64, pairs: &[Pair], out: &mut Vec<[f64; 12]>) {
        out.clear();
        let var = sigma * sigma;
        for x in pairs {
            let deltas: Vec<[f64; 12]> = self
                .pairs
                .iter()
                .map(|mu| {
                    let (a, b) = (self.tangent(&x[0], &mu[0]), self.tangent(&x[1], &mu[1]));
                    std::array::from_fn(|d| if d < 6 { a[d] } else { b[d - 6] })
                })
                .collect();
            let logw: Vec<f64> = deltas
                .iter()
                .map(|d| -d.iter().map(|v| v * v).sum::<f64>() / (2.0 * var))
                .collect();
            let w = softmax(&logw);
            let mut s = [0.0; 12];
            for (d, w) in deltas.iter().zip(&w) {
                for k in 0..12 {
                    s[k] += w * d[k] / var;
                }
            }
            out.push(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{DagDiffConfig, DdpmScheduleConfig};
    use crate::{DagDiffPrior, GraspGenPrior};
    use manifolds::SO3;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn frame() -> ObjectFrame {
        ObjectFrame::of_cloud(&[[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], 5.0).unwrap()
    }

    fn grasp(x: f64, yaw: f64) -> SE3 {
        SE3::new(
            SO3::exp(&Vector3::new(0.0, 0.0, yaw)),
            Vector3::new(x, 0.02, 0.1),
        )
    }

    fn error(a: &SE3, b: &SE3) -> f64 {
        (a.translation - b.translation).norm() + (a.rotation.inverse() * b.rotation).log().norm()
    }

    /// The DDPM chain driven by the exact ε of two grasps ends on one of them (its last step is
    /// noise-free and the posterior is then a point mass), and reaches both over many samples.
    #[test]
    fn ddpm_with_the_empirical_noise_lands_on_the_data() {
        let data = [grasp(0.0, 0.3), grasp(0.08, -1.0)];
        let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
        let oracle = EmpiricalNoise::new(&data, &frame(), schedule.clone()).unwrap();
        let prior = GraspGenPrior::with_predictor(oracle, schedule, frame());
        let samples = prior.sample(200, &mut StdRng::seed_from_u64(1));
        let mut hits = [0usize; 2];
        for s in &samples {
            let (e0, e1) = (error(s, &data[0]), error(s, &data[1]));
            assert!(
                e0.min(e1) < 1e-3,
                "sample {s:?} is {e0} / {e1} from the data"
            );
            hits[usize::from(e1 < e0)] += 1;
        }
        // Each mode has prior mass 1/2: below 50 of 200 would be a > 7 σ binomial deviation.
        assert!(hits.iter().all(|&h| h > 50), "{hits:?}");
    }

    /// Annealed Langevin with the exact score of one pair ends within the σ_min blur of it, in
    /// either arm order.
    #[test]
    fn langevin_with_the_empirical_score_lands_on_the_pair() {
        let pair = [grasp(-0.3, 0.2), grasp(0.3, 2.5)];
        let config = DagDiffConfig {
            kappa: 5.0,
            ..DagDiffConfig::default()
        };
        let oracle = EmpiricalScore::new(&[pair], frame()).unwrap();
        let prior = DagDiffPrior::with_predictor(oracle, &config, frame()).unwrap();
        for s in prior.sample(20, &mut StdRng::seed_from_u64(2)) {
            let straight = error(&s[0], &pair[0]) + error(&s[1], &pair[1]);
            let swapped = error(&s[0], &pair[1]) + error(&s[1], &pair[0]);
            // σ_min = 0.01: the chain's last noise is a few σ_min, far below 0.05.
            assert!(straight.min(swapped) < 0.05, "{straight} / {swapped}");
        }
    }

    /// A predictor that answers a constant, to see who was asked.
    struct Constant(f64);
    impl NoisePredictor for Constant {
        fn predict_noise(&self, _t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
            out.clear();
            out.extend(xs.iter().map(|_| Vector6::repeat(self.0)));
        }
    }

    #[test]
    fn the_level_switch_hands_the_low_levels_to_the_low_predictor() {
        let switch = LevelSwitch {
            high: Constant(1.0),
            low: Constant(-1.0),
            level: 2,
        };
        let mut out = Vec::new();
        for t in 1..=10 {
            switch.predict_noise(t, &[Vector6::zeros(); 3], &mut out);
            assert_eq!(out.len(), 3);
            let expected = if t <= 2 { -1.0 } else { 1.0 };
            assert!(
                out.iter().all(|e| *e == Vector6::repeat(expected)),
                "level {t}"
            );
        }
    }

    /// The posterior mean is the regression of `x0` on `x_t`: with the kernel, its residual has
    /// mean zero and is uncorrelated with the state in every dimension, over draws from the
    /// smoothed density noised to a middle level. The kernel-free mean of the same data points
    /// misses the kernel's share of `x_t` and fails the same check, so the check has power.
    #[test]
    fn the_smoothed_posterior_mean_is_the_regression_of_the_data_on_the_state() {
        let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
        let data = vec![
            Vector6::repeat(0.3),
            Vector6::from_fn(|d, _| if d % 2 == 0 { -0.4 } else { 0.2 }),
        ];
        let smooth = EmpiricalNoise::from_charts(data.clone(), schedule.clone())
            .unwrap()
            .with_bandwidth([0.1; 6])
            .unwrap();
        let sharp = EmpiricalNoise::from_charts(data, schedule.clone()).unwrap();
        let t = 3;
        let ab = schedule.alpha_bar(t);
        let mut rng = StdRng::seed_from_u64(7);
        let n = 20_000;
        let pairs: Vec<(Vector6<f64>, Vector6<f64>)> = smooth
            .sample_density(n, &mut rng)
            .into_iter()
            .map(|x0| {
                let xt = Vector6::from_fn(|d, _| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    ab[d].sqrt() * x0[d] + (1.0 - ab[d]).sqrt() * z
                });
                (x0, xt)
            })
            .collect();
        // Mean of a sample of products in units of its standard error.
        let z_score = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
            m / (var / v.len() as f64).sqrt()
        };
        for (name, oracle, exact) in [("smoothed", &smooth, true), ("sharp", &sharp, false)] {
            let residuals: Vec<(Vector6<f64>, Vector6<f64>)> = pairs
                .iter()
                .map(|(x0, xt)| (x0 - oracle.posterior_mean(t, xt), *xt))
                .collect();
            for d in 0..6 {
                let plain: Vec<f64> = residuals.iter().map(|(r, _)| r[d]).collect();
                let moment: Vec<f64> = residuals.iter().map(|(r, x)| r[d] * x[d]).collect();
                let (z0, z1) = (z_score(&plain), z_score(&moment));
                if exact {
                    // 12 checks at 5 standard errors: a false alarm has probability < 1e-5.
                    assert!(
                        z0.abs() < 5.0 && z1.abs() < 5.0,
                        "{name}, dim {d}: {z0}, {z1}"
                    );
                } else {
                    assert!(z1.abs() > 5.0, "{name}, dim {d}: residual·state at {z1} SE");
                }
            }
        }
    }

    #[test]
    fn a_bad_bandwidth_is_named() {
        let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
        let oracle = EmpiricalNoise::from_charts(vec![Vector6::zeros()], schedule).unwrap();
        let err = oracle
            .clone()
            .with_bandwidth([0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0])
            .unwrap_err()
            .to_string();
        assert!(err.contains("dimension 2") && err.contains("NaN"), "{err}");
        assert!(
            oracle
                .with_bandwidth([0.0, 0.0, 0.0, -0.1, 0.0, 0.0])
                .is_err()
        );
    }

    #[test]
    fn empty_data_has_no_oracle() {
        let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
        assert!(EmpiricalNoise::new(&[], &frame(), schedule).is_none());
        assert!(EmpiricalScore::new(&[], frame()).is_none());
    }
}
