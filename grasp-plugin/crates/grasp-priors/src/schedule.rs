//! Noise schedules: the DDPM compositional schedule of the single-arm prior and the
//! variance-exploding σ(t) of the dual-arm prior.

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector6;

use super::config::{DagDiffConfig, DdpmScheduleConfig};

/// Per-dimension DDPM schedule over the 6-vector grasp chart.
///
/// GraspGen diffuses translations and rotations at different rates, so `ᾱ_t` is a 6-vector:
/// dimensions 0–2 (translation) follow scaled-linear betas, dimensions 3–5 (rotation) the
/// squared-cosine schedule. Levels are `0..=T`; level 0 is clean data (`ᾱ_0 = 1`).
#[derive(Clone, Debug)]
pub struct DdpmSchedule {
    betas: Vec<[f64; 6]>,
    alpha_bars: Vec<[f64; 6]>,
}

impl DdpmSchedule {
    /// Builds the schedule from its configuration (validated by the caller's config).
    pub fn new(config: &DdpmScheduleConfig) -> Self {
        let t_max = config.num_steps.max(1);
        let mut betas = vec![[0.0; 6]; t_max + 1];
        let mut alpha_bars = vec![[1.0; 6]; t_max + 1];
        let (s0, s1) = (config.beta_start.sqrt(), config.beta_end.sqrt());
        let cosine = |t: usize| {
            let u = (t as f64 / t_max as f64 + config.cosine_offset) / (1.0 + config.cosine_offset);
            (u * FRAC_PI_2).cos().powi(2)
        };
        for t in 1..=t_max {
            // Scaled-linear: linear in √β from β_start at t = 1 to β_end at t = T.
            let frac = if t_max == 1 {
                0.0
            } else {
                (t - 1) as f64 / (t_max - 1) as f64
            };
            let b_trans = (s0 + frac * (s1 - s0)).powi(2);
            // Squared-cosine: β_t = 1 − f(t)/f(t−1), capped so that ᾱ_T stays positive.
            let b_rot = (1.0 - cosine(t) / cosine(t - 1)).min(config.max_beta);
            for d in 0..6 {
                let b = if d < 3 { b_trans } else { b_rot };
                betas[t][d] = b;
                alpha_bars[t][d] = alpha_bars[t - 1][d] * (1.0 - b);
            }
        }
        Self { betas, alpha_bars }
    }

    /// Number of steps `T`.
    pub fn num_steps(&self) -> usize {
        self.betas.len() - 1
    }

    /// `β_t` per dimension (`t ≥ 1`; `t` is clamped to `0..=T`).
    pub fn beta(&self, t: usize) -> [f64; 6] {
        self.betas[t.min(self.num_steps())]
    }

    /// `ᾱ_t` per dimension (`t` is clamped to `0..=T`).
    pub fn alpha_bar(&self, t: usize) -> [f64; 6] {
        self.alpha_bars[t.min(self.num_steps())]
    }

    /// The forward process `x_t = √ᾱ_t ⊙ x0 + √(1 − ᾱ_t) ⊙ ε`: the clean chart `x0` noised to
    /// level `t` with the unit noise `eps` (what the ε-network is trained to recover).
    pub fn noised(&self, t: usize, x0: &Vector6<f64>, eps: &Vector6<f64>) -> Vector6<f64> {
        let ab = self.alpha_bar(t);
        Vector6::from_fn(|d, _| ab[d].sqrt() * x0[d] + (1.0 - ab[d]).sqrt() * eps[d])
    }

    /// Standard deviation of the ancestral step from `t` to `t − 1`, per dimension: the square
    /// root of the posterior variance `β̃_t = β_t (1 − ᾱ_{t−1}) / (1 − ᾱ_t)`; zero at `t ≤ 1`.
    pub fn posterior_std(&self, t: usize) -> [f64; 6] {
        let mut out = [0.0; 6];
        if t < 1 || t > self.num_steps() {
            return out;
        }
        let (ab, ab_prev, b) = (self.alpha_bar(t), self.alpha_bar(t - 1), self.beta(t));
        for d in 0..6 {
            out[d] = (b[d] * (1.0 - ab_prev[d]) / (1.0 - ab[d])).max(0.0).sqrt();
        }
        out
    }

    /// Coefficients `(c0, ct)` of the posterior mean `μ = c0·x̂0 + ct·x_t`, per dimension.
    pub fn posterior_mean_coefficients(&self, t: usize) -> ([f64; 6], [f64; 6]) {
        let (mut c0, mut ct) = ([1.0; 6], [0.0; 6]);
        if t < 1 || t > self.num_steps() {
            return (c0, ct);
        }
        let (ab, ab_prev, b) = (self.alpha_bar(t), self.alpha_bar(t - 1), self.beta(t));
        for d in 0..6 {
            c0[d] = ab_prev[d].sqrt() * b[d] / (1.0 - ab[d]);
            ct[d] = (1.0 - b[d]).sqrt() * (1.0 - ab_prev[d]) / (1.0 - ab[d]);
        }
        (c0, ct)
    }

    /// One scalar noise scale for level `t`: the root mean square over dimensions of the
    /// ancestral step's standard deviation, i.e. how far the prior itself moves a state at
    /// this step (what rejuvenation moves should be sized against).
    pub fn noise_scale(&self, t: usize) -> f64 {
        let s = self.posterior_std(t);
        (s.iter().map(|v| v * v).sum::<f64>() / 6.0).sqrt()
    }
}

/// Variance-exploding noise levels of the annealed Langevin sampler.
///
/// Level `t` runs from `T = langevin_steps + noise_free_steps` down to 1. The first
/// `langevin_steps` levels (from the top) have geometrically spaced `σ_t` from `σ_max` down to
/// `σ_min`; the last `noise_free_steps` levels stay at `σ_min` and add no noise.
#[derive(Clone, Debug)]
pub struct VeSchedule {
    sigma_max: f64,
    sigma_min: f64,
    langevin_steps: usize,
    noise_free_steps: usize,
}

impl VeSchedule {
    /// Builds the schedule from the dual-arm configuration (validated by the caller).
    pub fn new(config: &DagDiffConfig) -> Self {
        Self {
            sigma_max: config.sigma_max,
            sigma_min: config.sigma_min,
            langevin_steps: config.langevin_steps.max(2),
            noise_free_steps: config.noise_free_steps,
        }
    }

    /// Total number of levels `T`.
    pub fn num_steps(&self) -> usize {
        self.langevin_steps + self.noise_free_steps
    }

    /// Whether the step at level `t` injects noise.
    pub fn is_noisy(&self, t: usize) -> bool {
        t > self.noise_free_steps
    }

    /// `σ_t`; `t` is clamped to `1..=T` (level 0, clean data, has the smallest level too).
    pub fn sigma(&self, t: usize) -> f64 {
        let t = t.clamp(1, self.num_steps());
        if t <= self.noise_free_steps {
            return self.sigma_min;
        }
        let k = (t - self.noise_free_steps - 1) as f64 / (self.langevin_steps - 1) as f64;
        self.sigma_min * (self.sigma_max / self.sigma_min).powf(k)
    }

    /// The smallest and largest noise levels.
    pub fn range(&self) -> (f64, f64) {
        (self.sigma_min, self.sigma_max)
    }
}
