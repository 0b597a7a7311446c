//! Training examples at the states the sampler reaches, not only at noised data.
//!
//! A DDPM network is trained on `x_t = √ᾱ_t x0 + √(1−ᾱ_t) ε`: at `t = 1` those states lie within
//! a few millimetres of a data grasp. With only `T = 10` levels the sampler does not put its
//! states there. Its step from `t = 2` moves to the posterior mean over 2 cm of noise, which
//! averages neighbouring grasps on the curved shell of grasps around an object, and lands
//! *inside* the shell, a centimetre too deep (`docs/priors.md`). Such a state is five noise
//! widths away from every training state of level 1, so the network has never been told where
//! to move it. The exact denoiser of the data would move it onto the nearest grasp: the
//! posterior at level 1 concentrates there.
//!
//! A sampler state of level `t` is made from a data grasp `x0` the way the sampler makes it,
//! with the exact denoiser of the object's grasps ([`EmpiricalNoise`]) standing in for the
//! network one level up:
//!
//! 1. `x_{t+1} = √ᾱ_{t+1} x0 + √(1−ᾱ_{t+1}) ε` (noised data one level up);
//! 2. `x̂0 = E[x0 | x_{t+1}]` over the object's grasps, and the ancestral step
//!    `x_t = c0·x̂0 + ct·x_{t+1} + √β̃_{t+1} z`;
//! 3. the target is the ε of the exact denoiser at `x_t`: the noise that maps `x_t` to
//!    `E[x0 | x_t]`.
//!
//! For a single data grasp the exact denoiser returns it at every level, the ancestral step is
//! then exact, and `x_t` is distributed as noised data with the target ε its own noise: the
//! sampler states reduce to the usual training examples (tested below). With many grasps they
//! differ exactly where the coarse steps of the sampler leave the data.

use nalgebra::Vector6;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::oracle::EmpiricalNoise;
use super::schedule::DdpmSchedule;

/// One training example at level `t` (`1 ≤ t < T`) made from the data grasp `x0` (in the
/// chart) as the sampler would reach it: `(x_t, ε target)`. `grasps` is the exact denoiser of
/// the grasps of `x0`'s object.
pub fn sampler_state(
    x0: &Vector6<f64>,
    t: usize,
    grasps: &EmpiricalNoise,
    schedule: &DdpmSchedule,
    rng: &mut dyn Rng,
) -> (Vector6<f64>, Vector6<f64>) {
    let above = t + 1;
    let e = Vector6::from_fn(|_, _| StandardNormal.sample(&mut *rng));
    let x_above = schedule.noised(above, x0, &e);
    let mean = grasps.posterior_mean(above, &x_above);
    let (c0, ct) = schedule.posterior_mean_coefficients(above);
    let std = schedule.posterior_std(above);
    let x_t = Vector6::from_fn(|d, _| {
        let z: f64 = StandardNormal.sample(&mut *rng);
        c0[d] * mean[d] + ct[d] * x_above[d] + std[d] * z
    });
    let target = grasps.noise_towards(t, &x_t, &grasps.posterior_mean(t, &x_t));
    (x_t, target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::DdpmScheduleConfig;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn schedule() -> DdpmSchedule {
        DdpmSchedule::new(&DdpmScheduleConfig::default())
    }

    /// With one data grasp the sampler state of level `t` is noised data of level `t` and its
    /// target is that noise, so the targets are standard normal in every dimension. Over 4,000
    /// draws the sample mean has standard error 1/√4000 ≈ 0.016 and the sample variance
    /// √(2/4000) ≈ 0.022; the bounds are five of those.
    #[test]
    fn with_one_grasp_the_targets_are_the_usual_standard_normal_noise() {
        let x0 = Vector6::new(0.3, -0.2, 0.1, 0.4, -0.5, 0.2);
        let one = EmpiricalNoise::from_charts(vec![x0], schedule()).unwrap();
        let mut rng = StdRng::seed_from_u64(3);
        for t in [1, 2, 5] {
            let n = 4000;
            let targets: Vec<Vector6<f64>> = (0..n)
                .map(|_| sampler_state(&x0, t, &one, &schedule(), &mut rng).1)
                .collect();
            for d in 0..6 {
                let mean = targets.iter().map(|e| e[d]).sum::<f64>() / n as f64;
                let var =
                    targets.iter().map(|e| (e[d] - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
                assert!(mean.abs() < 0.08, "level {t}, dim {d}: mean {mean}");
                assert!(
                    (var - 1.0).abs() < 0.11,
                    "level {t}, dim {d}: variance {var}"
                );
            }
        }
    }

    /// With two grasps 2 cm apart (0.1 in the κ = 5 chart), level 2 averages them, so the state
    /// of level 1 starts between them; the target must move it onto one of the two, which the
    /// plain noising of level 1 (2 mm of noise) never asks for.
    #[test]
    fn between_two_grasps_the_target_snaps_onto_one_of_them() {
        let a = Vector6::new(0.0, 0.0, 0.0, 0.2, 0.0, 0.0);
        let b = Vector6::new(0.1, 0.0, 0.0, 0.2, 0.0, 0.0);
        let two = EmpiricalNoise::from_charts(vec![a, b], schedule()).unwrap();
        let s = schedule();
        let ab = s.alpha_bar(1);
        let mut rng = StdRng::seed_from_u64(4);
        let mut far_from_data = 0;
        for _ in 0..500 {
            let (x1, eps) = sampler_state(&a, 1, &two, &s, &mut rng);
            let x0 =
                Vector6::from_fn(|d, _| (x1[d] - (1.0 - ab[d]).sqrt() * eps[d]) / ab[d].sqrt());
            // Off the midpoint by more than one noise width of level 1 (0.01), the nearer grasp
            // outweighs the other by e^10: the target is that grasp to 1e-4.
            if (x1[0] - 0.05).abs() > 0.01 {
                let nearer = if x1[0] < 0.05 { a } else { b };
                assert!(
                    (x0 - nearer).norm() < 1e-4,
                    "state {x1:?}: target {x0:?} is not {nearer:?}"
                );
            }
            // More than 0.03 (6 mm) from both grasps along x: three noise widths of level 1,
            // which plain noising there reaches with probability 0.3 %.
            far_from_data += usize::from((x1[0] - a[0]).abs().min((x1[0] - b[0]).abs()) > 0.03);
        }
        assert!(
            far_from_data > 50,
            "only {far_from_data} of 500 states start between the grasps"
        );
    }
}
