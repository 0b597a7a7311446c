//! A steering problem with a closed-form answer, to check the engine against and to copy from.
//!
//! The data distribution is a 1-D Gaussian mixture, noised by a variance-preserving DDPM
//! `x_t = √ᾱ_t x_0 + √(1 − ᾱ_t) ε`. Under each mixture component, every pair of levels is jointly
//! Gaussian, so the exact reverse kernel `p(x_{t−1} | x_t)`, the exact denoiser `E[x_0 | x_t]` and
//! the exact marginal at level `T` are all available in closed form: the prior is *perfect*, and
//! any error left in steered samples is the engine's. A quadratic reward keeps the tilted target
//! `p_0(x) · exp(r(x)/τ)` a Gaussian mixture with computable weights, means, variances and
//! normalising constant.

use std::f64::consts::PI;

use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};

use crate::potential::Potential;
use crate::prior::Prior;

/// A 1-D Gaussian mixture `Σ_k π_k N(μ_k, s_k²)`.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianMixture {
    weights: Vec<f64>,
    means: Vec<f64>,
    stds: Vec<f64>,
}

impl GaussianMixture {
    /// A mixture from its weights (normalised here), means and standard deviations.
    pub fn new(weights: &[f64], means: &[f64], stds: &[f64]) -> Result<Self, String> {
        let k = weights.len();
        if k == 0 || means.len() != k || stds.len() != k {
            return Err(format!(
                "mixture needs equal, non-zero numbers of weights, means and stds (got {}, {}, {})",
                k,
                means.len(),
                stds.len()
            ));
        }
        if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(format!(
                "mixture weight {w} must be finite and non-negative"
            ));
        }
        if let Some(s) = stds.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(format!("mixture std {s} must be finite and positive"));
        }
        if let Some(m) = means.iter().find(|m| !m.is_finite()) {
            return Err(format!("mixture mean {m} must be finite"));
        }
        let total: f64 = weights.iter().sum();
        if total <= 0.0 {
            return Err("mixture weights sum to zero".into());
        }
        Ok(GaussianMixture {
            weights: weights.iter().map(|w| w / total).collect(),
            means: means.to_vec(),
            stds: stds.to_vec(),
        })
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Always false: a mixture has at least one component.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Component weights `π_k` (summing to one).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Component means `μ_k`.
    pub fn means(&self) -> &[f64] {
        &self.means
    }

    /// Component standard deviations `s_k`.
    pub fn stds(&self) -> &[f64] {
        &self.stds
    }

    /// Mean of the mixture.
    pub fn mean(&self) -> f64 {
        self.weights
            .iter()
            .zip(&self.means)
            .map(|(w, m)| w * m)
            .sum()
    }

    /// Second moment `E[x²]` of the mixture.
    pub fn second_moment(&self) -> f64 {
        (0..self.len())
            .map(|k| self.weights[k] * (self.means[k].powi(2) + self.stds[k].powi(2)))
            .sum()
    }

    /// Posterior probability of each component given `x`, written into `out` (length `len()`).
    pub fn responsibilities(&self, x: f64, out: &mut [f64]) {
        let mut max = f64::NEG_INFINITY;
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.weights[k].ln() + log_normal(x, self.means[k], self.stds[k].powi(2));
            max = max.max(*o);
        }
        let mut sum = 0.0;
        for o in out.iter_mut() {
            *o = (*o - max).exp();
            sum += *o;
        }
        out.iter_mut().for_each(|o| *o /= sum);
    }

    /// One draw from the mixture.
    pub fn sample(&self, rng: &mut dyn Rng) -> f64 {
        let k = pick(self.weights.iter().copied(), rng.random::<f64>());
        let z: f64 = StandardNormal.sample(&mut *rng);
        self.means[k] + self.stds[k] * z
    }

    /// The tilt `p(x) · exp(r(x)/τ) / Z` by a quadratic reward, and `log Z`, in closed form.
    ///
    /// With `r(x) = −β (x − c)²` the factor `exp(r/τ)` is an unnormalised Gaussian in `x` with
    /// variance `σ_r² = τ / (2β)`; the product with each component is again Gaussian, and
    /// `E_k[exp(r/τ)] = √(σ_r² / (s_k² + σ_r²)) · exp(−(μ_k − c)² / (2 (s_k² + σ_r²)))`.
    pub fn tilted_by_quadratic(
        &self,
        reward: &QuadraticReward,
        temperature: f64,
    ) -> (GaussianMixture, f64) {
        let vr = temperature / (2.0 * reward.curvature);
        let c = reward.center;
        let mut z = 0.0;
        let mut weights = Vec::with_capacity(self.len());
        let mut means = Vec::with_capacity(self.len());
        let mut stds = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            let (m, v) = (self.means[k], self.stds[k].powi(2));
            let factor = (vr / (v + vr)).sqrt() * (-(m - c).powi(2) / (2.0 * (v + vr))).exp();
            z += self.weights[k] * factor;
            weights.push(self.weights[k] * factor);
            let precision = 1.0 / v + 1.0 / vr;
            means.push((m / v + c / vr) / precision);
            stds.push((1.0 / precision).sqrt());
        }
        let tilted = GaussianMixture::new(&weights, &means, &stds)
            .expect("a tilt of a valid mixture by a Gaussian factor is a valid mixture");
        (tilted, z.ln())
    }
}

/// The reward `r(x) = −β (x − c)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadraticReward {
    /// Where the reward peaks (`c`).
    pub center: f64,
    /// How sharply it falls off (`β > 0`).
    pub curvature: f64,
}

impl QuadraticReward {
    /// `r(x)`.
    pub fn value(&self, x: f64) -> f64 {
        -self.curvature * (x - self.center).powi(2)
    }
}

impl Potential<f64> for QuadraticReward {
    fn reward(&self, states: &[f64], out: &mut [f64]) {
        for (o, &x) in out.iter_mut().zip(states) {
            *o = self.value(x);
        }
    }
}

/// A variance-preserving noise schedule with linearly spaced `β_t`, `t = 1..=T`.
#[derive(Debug, Clone, PartialEq)]
pub struct VpSchedule {
    /// `ᾱ_t` for `t = 0..=T` (`ᾱ_0 = 1`).
    alpha_bar: Vec<f64>,
}

impl VpSchedule {
    /// `T` steps with `β` from `beta_start` to `beta_end`.
    pub fn linear(num_steps: usize, beta_start: f64, beta_end: f64) -> Self {
        let mut alpha_bar = Vec::with_capacity(num_steps + 1);
        alpha_bar.push(1.0);
        for t in 1..=num_steps {
            let frac = if num_steps > 1 {
                (t - 1) as f64 / (num_steps - 1) as f64
            } else {
                0.0
            };
            let beta = beta_start + frac * (beta_end - beta_start);
            alpha_bar.push(alpha_bar[t - 1] * (1.0 - beta));
        }
        VpSchedule { alpha_bar }
    }

    /// Number of steps `T`.
    pub fn num_steps(&self) -> usize {
        self.alpha_bar.len() - 1
    }

    /// `ᾱ_t`.
    pub fn alpha_bar(&self, t: usize) -> f64 {
        self.alpha_bar[t]
    }
}

/// The exact reverse diffusion of a Gaussian mixture under a [`VpSchedule`].
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianMixtureDdpm {
    /// The data distribution `p_0`.
    pub data: GaussianMixture,
    /// The noise schedule.
    pub schedule: VpSchedule,
}

impl GaussianMixtureDdpm {
    /// Variance of component `k` at level `t`: `ᾱ_t s_k² + 1 − ᾱ_t`.
    fn var(&self, k: usize, t: usize) -> f64 {
        let ab = self.schedule.alpha_bar(t);
        ab * self.data.stds[k].powi(2) + 1.0 - ab
    }

    /// Log of `π_k N(x; √ᾱ_t μ_k, v_{t,k})`: the unnormalised posterior of component `k`.
    fn log_joint(&self, k: usize, t: usize, x: f64) -> f64 {
        let ab = self.schedule.alpha_bar(t);
        self.data.weights[k].ln() + log_normal(x, ab.sqrt() * self.data.means[k], self.var(k, t))
    }

    /// The marginal distribution of `x_t`.
    pub fn marginal(&self, t: usize) -> GaussianMixture {
        let r = self.schedule.alpha_bar(t).sqrt();
        let means: Vec<f64> = self.data.means.iter().map(|m| r * m).collect();
        let stds: Vec<f64> = (0..self.data.len())
            .map(|k| self.var(k, t).sqrt())
            .collect();
        GaussianMixture::new(&self.data.weights, &means, &stds)
            .expect("marginal of a valid mixture")
    }

    /// `E[x_0 | x_t]`, the exact denoiser.
    pub fn posterior_mean(&self, t: usize, x: f64) -> f64 {
        let ab = self.schedule.alpha_bar(t);
        let k_count = self.data.len();
        let max = (0..k_count)
            .map(|k| self.log_joint(k, t, x))
            .fold(f64::NEG_INFINITY, f64::max);
        let (mut num, mut den) = (0.0, 0.0);
        for k in 0..k_count {
            let p = (self.log_joint(k, t, x) - max).exp();
            let (m, v0) = (self.data.means[k], self.data.stds[k].powi(2));
            num += p * (m + ab.sqrt() * v0 / self.var(k, t) * (x - ab.sqrt() * m));
            den += p;
        }
        num / den
    }
}

impl Prior for GaussianMixtureDdpm {
    type State = f64;

    fn num_steps(&self) -> usize {
        self.schedule.num_steps()
    }

    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<f64> {
        let top = self.marginal(self.num_steps());
        (0..n).map(|_| top.sample(rng)).collect()
    }

    fn step(&self, t: usize, states: &mut [f64], rng: &mut dyn Rng) {
        let (ab_t, ab_prev) = (self.schedule.alpha_bar(t), self.schedule.alpha_bar(t - 1));
        let alpha = ab_t / ab_prev;
        let k_count = self.data.len();
        for x in states.iter_mut() {
            let max = (0..k_count)
                .map(|k| self.log_joint(k, t, *x))
                .fold(f64::NEG_INFINITY, f64::max);
            let u: f64 = rng.random();
            let k = pick(
                (0..k_count).map(|k| (self.log_joint(k, t, *x) - max).exp()),
                u,
            );
            // (x_{t−1}, x_t) | k is jointly Gaussian: condition x_{t−1} on x_t.
            let (v_prev, v_t) = (self.var(k, t - 1), self.var(k, t));
            let m = self.data.means[k];
            let gain = alpha.sqrt() * v_prev / v_t;
            let mean = ab_prev.sqrt() * m + gain * (*x - ab_t.sqrt() * m);
            let var = v_prev - gain * alpha.sqrt() * v_prev;
            let z: f64 = StandardNormal.sample(&mut *rng);
            *x = mean + var.max(0.0).sqrt() * z;
        }
    }

    fn denoise(&self, t: usize, states: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            states
                .iter()
                .map(|&x| if t == 0 { x } else { self.posterior_mean(t, x) }),
        );
    }

    fn noise_scale(&self, t: usize) -> f64 {
        (1.0 - self.schedule.alpha_bar(t)).sqrt()
    }
}

fn log_normal(x: f64, mean: f64, var: f64) -> f64 {
    -0.5 * ((x - mean).powi(2) / var + (2.0 * PI * var).ln())
}

/// Index drawn from unnormalised probabilities by inverting one uniform `u ∈ [0, 1)`.
fn pick(probs: impl Iterator<Item = f64> + Clone, u: f64) -> usize {
    let total: f64 = probs.clone().sum();
    let target = u * total;
    let mut acc = 0.0;
    let mut last = 0;
    for (k, p) in probs.enumerate() {
        acc += p;
        if p > 0.0 {
            last = k;
        }
        if target < acc {
            return k;
        }
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn problem() -> GaussianMixtureDdpm {
        GaussianMixtureDdpm {
            data: GaussianMixture::new(&[0.5, 0.3, 0.2], &[-3.0, 0.0, 3.5], &[0.5, 0.7, 0.4])
                .unwrap(),
            schedule: VpSchedule::linear(50, 0.005, 0.25),
        }
    }

    #[test]
    fn tilt_normaliser_matches_quadrature() {
        let p = problem();
        let q = QuadraticReward {
            center: 6.0,
            curvature: 0.1,
        };
        let (tilted, log_z) = p.data.tilted_by_quadratic(&q, 1.0);
        // Trapezoid rule on a fine grid.
        let (a, b, m) = (-15.0, 15.0, 200_000);
        let h = (b - a) / m as f64;
        let dens = |x: f64| -> f64 {
            (0..3)
                .map(|k| {
                    p.data.weights[k] * log_normal(x, p.data.means[k], p.data.stds[k].powi(2)).exp()
                })
                .sum()
        };
        let mut z = 0.0;
        let mut mean = 0.0;
        for i in 0..=m {
            let x = a + i as f64 * h;
            let f = dens(x) * q.value(x).exp() * if i == 0 || i == m { 0.5 } else { 1.0 } * h;
            z += f;
            mean += x * f;
        }
        assert!((z.ln() - log_z).abs() < 1e-8, "{} vs {}", z.ln(), log_z);
        assert!((mean / z - tilted.mean()).abs() < 1e-8);
    }

    #[test]
    fn denoiser_at_level_zero_is_identity_and_marginal_at_zero_is_data() {
        let p = problem();
        assert!((p.posterior_mean(0, 1.234) - 1.234).abs() < 1e-12);
        let m0 = p.marginal(0);
        for k in 0..3 {
            assert_eq!(m0.weights()[k], p.data.weights()[k]);
            assert_eq!(m0.means()[k], p.data.means()[k]);
            assert!((m0.stds()[k] - p.data.stds()[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn exact_reverse_process_reproduces_the_data_moments() {
        let p = problem();
        let mut rng = StdRng::seed_from_u64(11);
        let n = 40_000;
        let mut xs = p.init(n, &mut rng);
        for t in (1..=p.num_steps()).rev() {
            p.step(t, &mut xs, &mut rng);
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var_true = p.data.second_moment() - p.data.mean().powi(2);
        // Five standard errors of an i.i.d. sample mean.
        assert!(
            (mean - p.data.mean()).abs() < 5.0 * (var_true / n as f64).sqrt(),
            "mean {mean}"
        );
    }
}
