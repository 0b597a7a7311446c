//! Tweedie estimates and samplers against analytic stand-ins for the networks.

use grasp_priors::config::{DagDiffConfig, DdpmScheduleConfig};
use grasp_priors::dagdiff::Pair;
use grasp_priors::{
    DagDiffPrior, DdpmSchedule, GraspGenPrior, NoisePredictor, ObjectFrame, ScorePredictor,
};
use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{Vector3, Vector6};
use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::Prior;

/// The exact noise of a data distribution concentrated on one chart point `x*`:
/// `x_t = √ᾱ x* + √(1−ᾱ) ε` gives `ε = (x_t − √ᾱ x*) / √(1−ᾱ)`.
struct PointMass {
    target: Vector6<f64>,
    schedule: DdpmSchedule,
}

impl NoisePredictor for PointMass {
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
        out.clear();
        let ab = self.schedule.alpha_bar(t);
        out.extend(xs.iter().map(|x| {
            Vector6::from_fn(|d, _| (x[d] - ab[d].sqrt() * self.target[d]) / (1.0 - ab[d]).sqrt())
        }));
    }
}

/// The exact posterior-mean noise of data `N(0, s² I)`: `E[ε | x_t] = √(1−ᾱ) x_t / (ᾱ s² + 1 − ᾱ)`.
struct Gaussian {
    std: f64,
    schedule: DdpmSchedule,
}

impl NoisePredictor for Gaussian {
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
        out.clear();
        let ab = self.schedule.alpha_bar(t);
        let s2 = self.std * self.std;
        out.extend(xs.iter().map(|x| {
            Vector6::from_fn(|d, _| (1.0 - ab[d]).sqrt() * x[d] / (ab[d] * s2 + 1.0 - ab[d]))
        }));
    }
}

fn frame() -> ObjectFrame {
    ObjectFrame {
        centroid: Vector3::new(0.3, -0.1, 0.05),
        kappa: 5.0,
    }
}

/// The DDPM prior driven by the exact noise of data `N(0, std² I)`, with no fit steps.
fn gaussian_prior(std: f64, schedule: &DdpmSchedule) -> GraspGenPrior<Gaussian> {
    let data = Gaussian {
        std,
        schedule: schedule.clone(),
    };
    GraspGenPrior::with_predictor(data, schedule.clone(), frame())
}

#[test]
fn ddpm_tweedie_recovers_a_point_mass_at_every_level() {
    let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
    let target = Vector6::new(0.2, -0.4, 0.1, 0.3, -0.2, 0.5);
    let prior = GraspGenPrior::with_predictor(
        PointMass {
            target,
            schedule: schedule.clone(),
        },
        schedule,
        frame(),
    );
    let mut rng = StdRng::seed_from_u64(3);
    let states = prior.init(64, &mut rng);
    let mut out = Vec::new();
    for t in 1..=10 {
        prior.denoise(t, &states, &mut out);
        assert_eq!(out.len(), 64);
        for s in &out {
            assert!((s.chart - target).norm() < 1e-9, "t={t}: {:?}", s.chart);
        }
    }
    // Level 0 is the identity.
    prior.denoise(0, &states, &mut out);
    assert!(out.iter().zip(&states).all(|(a, b)| a.chart == b.chart));
    // The decoded pose is the frame's decoding of the target.
    let want = frame().decode(&target);
    assert!((out[0].pose.translation - states[0].pose.translation).norm() < 1e-12);
    prior.denoise(4, &states, &mut out);
    assert!((out[0].pose.translation - want.translation).norm() < 1e-9);
}

#[test]
fn ddpm_sampler_lands_on_the_point_mass() {
    let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
    let target = Vector6::new(-0.5, 0.25, 0.0, 0.1, 0.1, -0.3);
    let prior = GraspGenPrior::with_predictor(
        PointMass {
            target,
            schedule: schedule.clone(),
        },
        schedule,
        frame(),
    );
    let mut rng = StdRng::seed_from_u64(4);
    let mut states = prior.init(32, &mut rng);
    for t in (1..=10).rev() {
        prior.step(t, &mut states, &mut rng);
    }
    for s in &states {
        assert!((s.chart - target).norm() < 1e-9);
    }
}

/// The ancestral sampler driven by the exact posterior-mean noise of Gaussian data is linear in
/// each dimension: `x_{t−1} = a_t x_t + √β̃_t z` with `a_t = c0·√ᾱ_t s²/v_t + ct`,
/// `v_t = ᾱ_t s² + 1 − ᾱ_t`. With T = 10 its output variance is *not* s² (the plug-in ignores
/// `Var(x0 | x_t)`), but it follows the recursion `V_{t−1} = a_t² V_t + β̃_t`, `V_T = 1`, computed
/// here from ᾱ alone.
#[test]
fn ddpm_sampler_matches_the_exact_variance_recursion_on_gaussian_data() {
    let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
    let std = 0.3;
    let prior = gaussian_prior(std, &schedule);
    let mut rng = StdRng::seed_from_u64(5);
    let n = 8000;
    let mut states = prior.init(n, &mut rng);
    for t in (1..=10).rev() {
        prior.step(t, &mut states, &mut rng);
    }
    for d in 0..6 {
        let mut var = 1.0;
        for t in (1..=10).rev() {
            let (ab, abp) = (schedule.alpha_bar(t)[d], schedule.alpha_bar(t - 1)[d]);
            let beta = 1.0 - ab / abp;
            let c0 = abp.sqrt() * beta / (1.0 - ab);
            let ct = (1.0 - beta).sqrt() * (1.0 - abp) / (1.0 - ab);
            let post = if t > 1 {
                beta * (1.0 - abp) / (1.0 - ab)
            } else {
                0.0
            };
            let a = c0 * ab.sqrt() * std * std / (ab * std * std + 1.0 - ab) + ct;
            var = a * a * var + post;
        }
        let mean = states.iter().map(|s| s.chart[d]).sum::<f64>() / n as f64;
        let got = (states
            .iter()
            .map(|s| (s.chart[d] - mean).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        assert!(mean.abs() < 0.02, "d={d} mean {mean}");
        assert!(
            (got - var.sqrt()).abs() < 0.01,
            "d={d} std {got} vs {}",
            var.sqrt()
        );
    }
}

/// The exact score of the VE-perturbed point mass on one pair: translations
/// `−(κ(t − c) − κ(t* − c))/σ²`, rotations `−Log(R R*⁻¹)/σ²` (left-trivialised).
struct PairPointMass {
    target: Pair,
    frame: ObjectFrame,
}

impl ScorePredictor for PairPointMass {
    fn predict_score(&self, _t: usize, sigma: f64, pairs: &[Pair], out: &mut Vec<[f64; 12]>) {
        out.clear();
        let s2 = sigma * sigma;
        out.extend(pairs.iter().map(|p| {
            let mut s = [0.0; 12];
            for a in 0..2 {
                let dt = (p[a].translation - self.target[a].translation) * self.frame.kappa;
                let dr = (p[a].rotation * self.target[a].rotation.inverse()).log();
                for d in 0..3 {
                    s[6 * a + d] = -dt[d] / s2;
                    s[6 * a + 3 + d] = -dr[d] / s2;
                }
            }
            s
        }));
    }
}

fn target_pair() -> Pair {
    [
        SE3::new(
            SO3::exp(&Vector3::new(0.3, -1.0, 0.2)),
            Vector3::new(0.45, -0.1, 0.05),
        ),
        SE3::new(
            SO3::exp(&Vector3::new(-0.2, 1.2, 0.4)),
            Vector3::new(0.15, -0.1, 0.02),
        ),
    ]
}

fn pair_error(a: &Pair, b: &Pair) -> (f64, f64) {
    let mut et: f64 = 0.0;
    let mut er: f64 = 0.0;
    for k in 0..2 {
        et = et.max((a[k].translation - b[k].translation).norm());
        er = er.max((a[k].rotation.inverse() * b[k].rotation).angle());
    }
    (et, er)
}

#[test]
fn score_tweedie_recovers_a_point_mass_at_every_level() {
    let config = DagDiffConfig::default();
    let target = target_pair();
    let prior = DagDiffPrior::with_predictor(
        PairPointMass {
            target,
            frame: frame(),
        },
        &config,
        frame(),
    )
    .unwrap();
    let mut rng = StdRng::seed_from_u64(6);
    let states = prior.init(16, &mut rng);
    let mut out = Vec::new();
    for t in [225, 200, 120, 26, 25, 1] {
        prior.denoise(t, &states, &mut out);
        for p in &out {
            let (et, er) = pair_error(p, &target);
            assert!(et < 1e-9 && er < 1e-9, "t={t}: {et} {er}");
        }
    }
}

#[test]
fn annealed_langevin_with_the_exact_score_concentrates_on_the_target() {
    let config = DagDiffConfig::default();
    let target = target_pair();
    let prior = DagDiffPrior::with_predictor(
        PairPointMass {
            target,
            frame: frame(),
        },
        &config,
        frame(),
    )
    .unwrap();
    assert_eq!(prior.num_steps(), 225);
    let mut rng = StdRng::seed_from_u64(7);
    let samples = prior.sample(50, &mut rng);
    for p in &samples {
        let (et, er) = pair_error(p, &target);
        // σ_min = 0.01 in κ-scaled units is 2 mm; the noise-free steps shrink it further.
        assert!(et < 0.003 && er < 0.02, "{et} {er}");
    }
    // The chain really moved: the initial population is spread out.
    let init = prior.init(50, &mut StdRng::seed_from_u64(7));
    assert!(init.iter().any(|p| pair_error(p, &target).1 > 1.0));
}

/// Fit steps are mean shift at level 1's bandwidth. For data `N(0, s² I)` the Tweedie estimate of
/// a noise-free level-1 state `√ᾱ x` is `ρ x` with `ρ = ᾱ s² / (ᾱ s² + 1 − ᾱ)` (per dimension,
/// ᾱ = ᾱ_1), so `k` steps shrink the plain DDPM sample towards the mode by exactly `ρᵏ`; for a
/// point mass one step lands on the point from anywhere.
#[test]
fn fit_steps_shift_samples_to_the_mode_as_in_closed_form() {
    let schedule = DdpmSchedule::new(&DdpmScheduleConfig::default());
    let std = 0.3;
    let plain = gaussian_prior(std, &schedule);
    assert_eq!(plain.fit_steps(), 0);
    let fitted = gaussian_prior(std, &schedule).with_fit_steps(3);
    let run = |prior: &GraspGenPrior<Gaussian>| {
        let mut rng = StdRng::seed_from_u64(9);
        let mut states = prior.init(16, &mut rng);
        for t in (1..=10).rev() {
            prior.step(t, &mut states, &mut rng);
        }
        states
    };
    let (a, b) = (run(&plain), run(&fitted));
    let ab = schedule.alpha_bar(1);
    for (x, y) in a.iter().zip(&b) {
        for (d, &abd) in ab.iter().enumerate() {
            let rho = abd * std * std / (abd * std * std + 1.0 - abd);
            let want = (rho.powi(3) * x.chart[d]).clamp(-1.0, 1.0);
            assert!(
                (y.chart[d] - want).abs() < 1e-12,
                "d={d}: {} vs {want}",
                y.chart[d]
            );
        }
    }
    // The rotation dimensions, whose last level is noisy, do shrink; translations barely move.
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| y.chart.fixed_rows::<3>(3).norm()
                < 0.99 * x.chart.fixed_rows::<3>(3).norm())
    );

    let target = Vector6::new(0.2, -0.4, 0.1, 0.3, -0.2, 0.5);
    let point = GraspGenPrior::with_predictor(
        PointMass {
            target,
            schedule: schedule.clone(),
        },
        schedule,
        frame(),
    )
    .with_fit_steps(1);
    let mut rng = StdRng::seed_from_u64(10);
    let mut states = point.init(8, &mut rng);
    // Only the last step: from pure noise, the fit lands on the point regardless.
    point.step(1, &mut states, &mut rng);
    assert!(states.iter().all(|s| (s.chart - target).norm() < 1e-9));
}
