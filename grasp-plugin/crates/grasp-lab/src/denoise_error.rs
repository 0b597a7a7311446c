//! Where a single-arm ε-network loses: the error of its Tweedie estimate at each level.
//!
//! A DDPM sample is decided by the estimates `x̂0` of its last levels, so a network that samples
//! worse than the exact ε of the data (the oracle of [`prior_quality`](super::prior_quality))
//! must denoise worse somewhere. This measures where. For each object with ground-truth
//! positives, grasps are drawn from its positives, noised to every level `t` with the training
//! noise `x_t = √ᾱ_t ⊙ x0 + √(1 − ᾱ_t) ⊙ ε`, and denoised by the network and by the exact ε of
//! those positives ([`EmpiricalNoise`]), on the same `x0` and `ε` (paired). The error is the
//! distance of the clipped estimate's pose from the grasp that was noised: millimetres between
//! the translations and degrees of the relative rotation.
//!
//! The oracle knows every positive of the object, so on held-out objects it bounds what any
//! network could do from the cloud alone; on the training objects the gap is what the network
//! has not fitted. The oracle's own error is not zero: where positives lie within the noise of
//! each other its posterior mean averages them.

use nalgebra::Vector6;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use super::prior_quality::object_rng;
use grasp_priors::{
    EmpiricalNoise, EpsNet, GraspGenConfig, GraspGenPrior, NoisePredictor, PriorError,
};
use grasp_train::data::training_set::LoadedObject;
use manifolds::{LieGroup, SE3};
use smc_core::Prior;

/// The distance of an estimated grasp from the true one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoseError {
    /// Distance between the translations, millimetres.
    pub translation_mm: f64,
    /// Angle of the relative rotation, degrees.
    pub rotation_deg: f64,
}

impl PoseError {
    /// The error of `estimate` against `truth`.
    pub fn between(estimate: &SE3, truth: &SE3) -> Self {
        Self {
            translation_mm: 1e3 * (estimate.translation - truth.translation).norm(),
            rotation_deg: truth
                .rotation
                .between(&estimate.rotation)
                .angle()
                .to_degrees(),
        }
    }
}

/// Medians and means of a set of [`PoseError`]s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ErrorSummary {
    /// Median translation error, millimetres.
    pub median_translation_mm: f64,
    /// Median rotation error, degrees.
    pub median_rotation_deg: f64,
    /// Mean translation error, millimetres.
    pub mean_translation_mm: f64,
    /// Mean rotation error, degrees.
    pub mean_rotation_deg: f64,
}

impl ErrorSummary {
    /// The summary of `errors`; `None` when there are none.
    pub fn of(errors: &[PoseError]) -> Option<Self> {
        if errors.is_empty() {
            return None;
        }
        let parts = |f: fn(&PoseError) -> f64| {
            let mut v: Vec<f64> = errors.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            (median_of_sorted(&v), mean)
        };
        let (median_translation_mm, mean_translation_mm) = parts(|e| e.translation_mm);
        let (median_rotation_deg, mean_rotation_deg) = parts(|e| e.rotation_deg);
        Some(Self {
            median_translation_mm,
            median_rotation_deg,
            mean_translation_mm,
            mean_rotation_deg,
        })
    }
}

/// The median of a sorted, non-empty list (the mean of the middle two for an even length).
fn median_of_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The errors at one level.
#[derive(Clone, Debug, Serialize)]
pub struct LevelErrors {
    /// The level `t` (1 is the last DDPM step).
    pub level: usize,
    /// The network's Tweedie estimates.
    pub network: ErrorSummary,
    /// The exact ε of the object's positives on the same draws.
    pub oracle: ErrorSummary,
    /// Share of draws on which the network's estimate is farther in rotation than the oracle's.
    pub network_worse_in_rotation: f64,
}

/// The measurement over all levels.
#[derive(Clone, Debug, Serialize)]
pub struct DenoiseErrors {
    /// Objects with at least one positive (the others have no oracle and are left out).
    pub objects: usize,
    /// Grasps drawn from each object's positives and noised at every level.
    pub draws_per_object: usize,
    /// One entry per level, from 1 up to `T`.
    pub levels: Vec<LevelErrors>,
}

/// Noises the clean charts `x0` to level `t` with the unit noises `noise`, denoises them with
/// `prior` (its clipped Tweedie estimate, and its fit steps if it has any) and returns each
/// estimate's error against its own `x0`.
pub fn tweedie_errors<P: NoisePredictor>(
    prior: &GraspGenPrior<P>,
    t: usize,
    x0: &[Vector6<f64>],
    noise: &[Vector6<f64>],
) -> Vec<PoseError> {
    let states: Vec<_> = x0
        .iter()
        .zip(noise)
        .map(|(x, e)| prior.state(prior.schedule().noised(t, x, e)))
        .collect();
    let mut estimates = Vec::with_capacity(states.len());
    prior.denoise(t, &states, &mut estimates);
    estimates
        .iter()
        .zip(x0)
        .map(|(s, x)| PoseError::between(&s.pose, &prior.frame().decode(x)))
        .collect()
}

/// Measures the network `net` (configuration `config`, no fit steps: the Tweedie estimate
/// itself) against the exact ε of each object's positives, `draws` noised positives per object
/// and level. `on_object` is called after each object (a progress hook). Same `seed`, same
/// result.
pub fn denoise_errors(
    objects: &[LoadedObject],
    net: &EpsNet,
    config: &GraspGenConfig,
    draws: usize,
    seed: u64,
    on_object: &mut dyn FnMut(),
) -> Result<DenoiseErrors, PriorError> {
    if draws == 0 {
        return Err(PriorError::InvalidConfig(
            "denoising errors need at least one draw per object".into(),
        ));
    }
    let num_steps = config.schedule.num_steps;
    let mut network: Vec<Vec<PoseError>> = vec![Vec::new(); num_steps];
    let mut oracle: Vec<Vec<PoseError>> = vec![Vec::new(); num_steps];
    let mut graspable = 0;
    for (k, o) in objects.iter().enumerate() {
        let learned = GraspGenPrior::new(net, config, &o.grasps.cloud)?.with_fit_steps(0);
        let positives: Vec<SE3> = o.grasps.positives().copied().collect();
        let (frame, schedule) = (*learned.frame(), learned.schedule().clone());
        let Some(exact) = EmpiricalNoise::new(&positives, &frame, schedule.clone()) else {
            on_object();
            continue;
        };
        let exact = GraspGenPrior::with_predictor(exact, schedule, frame);
        graspable += 1;
        let mut rng = object_rng(seed, k);
        let x0: Vec<Vector6<f64>> = (0..draws)
            .map(|_| frame.encode(&positives[rng.random_range(0..positives.len())]))
            .collect();
        for t in 1..=num_steps {
            let noise = unit_noise(draws, &mut rng);
            network[t - 1].extend(tweedie_errors(&learned, t, &x0, &noise));
            oracle[t - 1].extend(tweedie_errors(&exact, t, &x0, &noise));
        }
        on_object();
    }
    let levels = (1..=num_steps)
        .filter_map(|t| {
            let (n, o) = (&network[t - 1], &oracle[t - 1]);
            let worse = n
                .iter()
                .zip(o)
                .filter(|(n, o)| n.rotation_deg > o.rotation_deg)
                .count();
            Some(LevelErrors {
                level: t,
                network: ErrorSummary::of(n)?,
                oracle: ErrorSummary::of(o)?,
                network_worse_in_rotation: worse as f64 / n.len() as f64,
            })
        })
        .collect();
    Ok(DenoiseErrors {
        objects: graspable,
        draws_per_object: draws,
        levels,
    })
}

/// `n` standard normal 6-vectors.
fn unit_noise(n: usize, rng: &mut impl Rng) -> Vec<Vector6<f64>> {
    (0..n)
        .map(|_| Vector6::from_fn(|_, _| StandardNormal.sample(&mut *rng)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_priors::{DdpmSchedule, ObjectFrame, config::DdpmScheduleConfig};
    use manifolds::SO3;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    /// A predictor that returns the same ε for every state.
    struct ConstantNoise(Vector6<f64>);

    impl NoisePredictor for ConstantNoise {
        fn predict_noise(&self, _t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
            out.clear();
            out.extend(xs.iter().map(|_| self.0));
        }
    }

    fn frame() -> ObjectFrame {
        ObjectFrame::of_cloud(&[[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], 5.0).unwrap()
    }

    fn schedule() -> DdpmSchedule {
        DdpmSchedule::new(&DdpmScheduleConfig::default())
    }

    #[test]
    fn pose_errors_are_millimetres_and_degrees() {
        let a = SE3::new(SO3::identity(), Vector3::new(0.0, 0.0, 0.0));
        let b = SE3::new(
            SO3::exp(&Vector3::new(0.0, 0.0, 30f64.to_radians())),
            Vector3::new(0.003, 0.004, 0.0),
        );
        let e = PoseError::between(&b, &a);
        assert!((e.translation_mm - 5.0).abs() < 1e-9, "{e:?}");
        assert!((e.rotation_deg - 30.0).abs() < 1e-9, "{e:?}");
    }

    #[test]
    fn summaries_take_medians_and_means() {
        let e = |t: f64, r: f64| PoseError {
            translation_mm: t,
            rotation_deg: r,
        };
        let s = ErrorSummary::of(&[e(1.0, 10.0), e(9.0, 2.0), e(2.0, 3.0), e(4.0, 1.0)]).unwrap();
        assert_eq!(s.median_translation_mm, 3.0);
        assert_eq!(s.median_rotation_deg, 2.5);
        assert_eq!(s.mean_translation_mm, 4.0);
        assert_eq!(s.mean_rotation_deg, 4.0);
        assert!(ErrorSummary::of(&[]).is_none());
    }

    #[test]
    fn the_exact_noise_of_one_point_denoises_it_exactly_at_every_level() {
        // With a single data point its posterior is that point at every level, so the oracle's
        // estimate is the point itself up to rounding, whatever the noise was.
        let x0 = Vector6::new(0.2, -0.1, 0.3, 0.1, 0.05, -0.2);
        let truth = frame().decode(&x0);
        let oracle = EmpiricalNoise::new(&[truth], &frame(), schedule()).unwrap();
        let prior = GraspGenPrior::with_predictor(oracle, schedule(), frame());
        let noise = unit_noise(20, &mut StdRng::seed_from_u64(3));
        for t in 1..=prior.schedule().num_steps() {
            for e in tweedie_errors(&prior, t, &vec![x0; 20], &noise) {
                assert!(
                    e.translation_mm < 1e-6 && e.rotation_deg < 1e-6,
                    "t {t}: {e:?}"
                );
            }
        }
    }

    #[test]
    fn a_predictor_that_ignores_the_state_is_off_by_the_noise_it_missed() {
        // Predicting ε̂ = 0 leaves x̂0 = x_t / √ᾱ: the error is √((1−ᾱ)/ᾱ) times the true
        // noise in each dimension (no clipping with these small values).
        let (t, x0) = (2, Vector6::zeros());
        let prior =
            GraspGenPrior::with_predictor(ConstantNoise(Vector6::zeros()), schedule(), frame());
        let ab = prior.schedule().alpha_bar(t);
        let noise = vec![Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.02)];
        let e = tweedie_errors(&prior, t, &[x0], &noise)[0];
        let gain = |d: usize| ((1.0 - ab[d]) / ab[d]).sqrt();
        let kappa = 5.0;
        let expected_mm = 1e3 * gain(0) * 0.1 / kappa;
        let expected_deg = (gain(5) * 0.02 * std::f64::consts::PI).to_degrees();
        assert!(
            (e.translation_mm - expected_mm).abs() < 1e-9,
            "{e:?} vs {expected_mm}"
        );
        assert!(
            (e.rotation_deg - expected_deg).abs() < 1e-9,
            "{e:?} vs {expected_deg}"
        );
        // The exact prediction of that noise removes the error.
        let exact = GraspGenPrior::with_predictor(ConstantNoise(noise[0]), schedule(), frame());
        let e = tweedie_errors(&exact, t, &[x0], &noise)[0];
        assert!(e.translation_mm < 1e-9 && e.rotation_deg < 1e-9, "{e:?}");
    }
}
