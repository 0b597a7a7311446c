//! Single-arm generation: the GraspGen-style prior, the Eq. 14 reward, and every method.

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::Isometry3;
use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::{NoRejuvenation, Potential, TangentPerturbation};

use super::config::SteerConfig;
use super::error::SteerError;
use super::extra::{ExtraTerm, PoseTerm, extra_breakdown, extra_total};
use super::guidance::{GuidedPrior, SingleArmCost};
use super::method::Method;
use super::output::Diagnostics;
use super::refine::LocalRefinement;
use super::sampling::{StepHook, sample};
use super::select::{Candidate, select};
use grasp_core::reward::SingleArmEvaluator;
use grasp_priors::{ConditionedDiscriminator, GraspGenPrior, GraspGenState, NoisePredictor};

/// The steering reward on single-arm prior states: Eq. 14 of the decoded pose (the Tweedie
/// estimate's, when the engine scores denoised states) plus the user terms and, when asked for,
/// the grasp-quality term.
pub struct SingleReward<'a> {
    /// The feasibility evaluator.
    pub evaluator: &'a SingleArmEvaluator,
    /// User terms.
    pub extra: &'a [PoseTerm],
    /// The grasp-quality term ([`super::SteerConfig::quality_weight`]), if any.
    pub quality: Option<QualityTerm<'a>>,
}

/// The grasp-quality term of the single-arm steering reward, `weight · (2c − 1)` with `c` the
/// discriminator's confidence: in `[−weight, weight]` like the built-in terms, and one batched
/// network call per scoring.
#[derive(Clone, Copy)]
pub struct QualityTerm<'a> {
    /// Its weight `w_q` (positive).
    pub weight: f64,
    /// The discriminator, conditioned on the scene's object cloud.
    pub discriminator: &'a ConditionedDiscriminator,
}

impl Potential<GraspGenState> for SingleReward<'_> {
    fn reward(&self, states: &[GraspGenState], out: &mut [f64]) {
        let poses: Vec<Isometry3<f64>> = states.iter().map(|s| s.pose.to_isometry()).collect();
        self.evaluator.rewards_into(&poses, out);
        if !self.extra.is_empty() {
            for (o, p) in out.iter_mut().zip(&poses) {
                *o += extra_total(self.extra, p).0;
            }
        }
        if let Some(q) = &self.quality {
            let grasps: Vec<_> = states.iter().map(|s| s.pose).collect();
            for (o, c) in out.iter_mut().zip(q.discriminator.confidence(&grasps)) {
                *o += q.weight * (2.0 * c - 1.0);
            }
        }
    }
}

/// What a single-arm generation produced, before quality scoring and ranking.
pub(crate) struct Generated {
    pub candidates: Vec<Candidate>,
    pub diagnostics: Diagnostics,
    pub sampled: usize,
    pub bad_extra: usize,
    /// Wall-clock milliseconds of the final evaluation (IK, clearances, verdicts, user terms)
    /// and the baseline selection, part of the generation's total.
    pub evaluation_ms: f64,
}

impl Generated {
    /// The final population's candidates (evaluation plus user terms, built by `candidate`),
    /// after `method`'s selection; `evaluation` is when the final evaluation began.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn assemble<G, E>(
        grasps: Vec<G>,
        evaluations: Vec<E>,
        extra: &[ExtraTerm<G>],
        candidate: impl Fn(G, E, BTreeMap<String, f64>) -> Candidate,
        method: Method,
        n: usize,
        diagnostics: Diagnostics,
        evaluation: std::time::Instant,
    ) -> Generated {
        let sampled = grasps.len();
        let mut bad_extra = 0;
        let candidates = grasps
            .into_iter()
            .zip(evaluations)
            .map(|(g, e)| {
                let (terms, bad) = extra_breakdown(extra, &g);
                bad_extra += bad;
                candidate(g, e, terms)
            })
            .collect();
        let candidates = select(method, candidates, n);
        let evaluation_ms = evaluation.elapsed().as_secs_f64() * 1e3;
        Generated {
            candidates,
            diagnostics,
            sampled,
            bad_extra,
            evaluation_ms,
        }
    }
}

/// Runs `method` with any single-arm prior (the trained network or an analytic stand-in).
/// Deterministic in `config.seed`.
pub(crate) fn generate<P: NoisePredictor>(
    prior: &GraspGenPrior<P>,
    evaluator: &Arc<SingleArmEvaluator>,
    extra: &[PoseTerm],
    quality: Option<QualityTerm<'_>>,
    method: Method,
    config: &SteerConfig,
    hook: Option<&StepHook>,
) -> Result<Generated, SteerError> {
    let mut rng = StdRng::seed_from_u64(config.seed);
    let reward = SingleReward {
        evaluator: evaluator.as_ref(),
        extra,
        quality,
    };
    let plain = None::<(&SteerConfig, NoRejuvenation)>;
    let (states, diagnostics) = match method {
        Method::Plain | Method::Rejection => {
            sample(prior, &reward, config.n, plain, hook, &mut rng)?
        }
        Method::Oversample => sample(prior, &reward, config.oversample_m, plain, hook, &mut rng)?,
        Method::Fk => {
            // Eq. 9 in the prior's own 6-d chart, where σ_t is measured.
            let move_ = TangentPerturbation {
                manifold: prior.chart_space(),
                gamma: config.gamma,
            };
            sample(
                prior,
                &reward,
                config.n,
                Some((config, move_)),
                hook,
                &mut rng,
            )?
        }
        Method::Guidance => {
            let cost = SingleArmCost::new(
                Arc::clone(evaluator),
                *prior.frame(),
                config.guidance.clone(),
            )?;
            sample(
                &GuidedPrior::new(prior, cost),
                &reward,
                config.n,
                plain,
                hook,
                &mut rng,
            )?
        }
        Method::FkLr => {
            // FK steering, then the local refinement of the clean population (the last of the
            // paper's 𝒯_LR levels; the engine calls rejuvenators only after resampling events).
            let move_ = TangentPerturbation {
                manifold: prior.chart_space(),
                gamma: config.gamma,
            };
            let (mut states, mut diagnostics) = sample(
                prior,
                &reward,
                config.n,
                Some((config, move_)),
                hook,
                &mut rng,
            )?;
            let refine = LocalRefinement::single(
                Arc::clone(evaluator),
                *prior.frame(),
                config.refine.clone(),
            )?;
            diagnostics.refine = Some(refine.refine(&mut states, &mut rng));
            (states, diagnostics)
        }
    };
    let evaluation = std::time::Instant::now();
    let poses: Vec<Isometry3<f64>> = states.iter().map(|s| s.pose.to_isometry()).collect();
    let evaluations = evaluator.evaluate_final(&poses);
    Ok(Generated::assemble(
        poses,
        evaluations,
        extra,
        Candidate::single,
        method,
        config.n,
        diagnostics,
        evaluation,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::reward::{ArmPlacement, EvaluatorOptions};
    use grasp_core::scene::builtin;
    use grasp_priors::{DdpmSchedule, GraspGenConfig, ObjectFrame};
    use nalgebra::{Vector3, Vector6};

    /// The exact noise predictor of Gaussian data `N(μ, s² I)` in the chart:
    /// `ε̂ = √(1−ᾱ) (x − √ᾱ μ) / (ᾱ s² + 1 − ᾱ)` per dimension.
    struct GaussianData {
        schedule: DdpmSchedule,
        mean: Vector6<f64>,
        std: f64,
    }

    impl NoisePredictor for GaussianData {
        fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
            let ab = self.schedule.alpha_bar(t);
            out.clear();
            out.extend(xs.iter().map(|x| {
                Vector6::from_fn(|d, _| {
                    let (a, s2) = (ab[d], self.std * self.std);
                    (1.0 - a).sqrt() * (x[d] - a.sqrt() * self.mean[d]) / (a * s2 + 1.0 - a)
                })
            }));
        }
    }

    fn analytic_prior(scene: &grasp_core::scene::Scene) -> GraspGenPrior<GaussianData> {
        let config = GraspGenConfig::default();
        let schedule = DdpmSchedule::new(&config.schedule);
        let c = scene.object().pose.translation.vector;
        let frame = ObjectFrame {
            centroid: Vector3::new(c.x, c.y, c.z),
            kappa: config.kappa,
        };
        let data = GaussianData {
            schedule: schedule.clone(),
            mean: Vector6::zeros(),
            std: 0.5,
        };
        GraspGenPrior::with_predictor(data, schedule, frame)
    }

    fn setup() -> (GraspGenPrior<GaussianData>, Arc<SingleArmEvaluator>) {
        let scene = builtin::load("single_arm_shelf").unwrap();
        let eval = Arc::new(
            SingleArmEvaluator::from_scene(
                &scene,
                ArmPlacement::Only,
                &EvaluatorOptions::default(),
            )
            .unwrap(),
        );
        (analytic_prior(&scene), eval)
    }

    #[test]
    fn the_quality_term_adds_its_weight_times_2c_minus_1_to_each_reward() {
        use grasp_priors::{Discriminator, DiscriminatorConfig, inference_device};
        use rand::RngExt;
        let (prior, eval) = setup();
        let scene = builtin::load("single_arm_shelf").unwrap();
        let c = scene.object().pose.translation.vector;
        let mut rng = StdRng::seed_from_u64(3);
        let cloud: Vec<[f32; 3]> = (0..256)
            .map(|_| {
                let d = |rng: &mut StdRng| rng.random_range(-0.04..0.04);
                [
                    (c.x + d(&mut rng)) as f32,
                    (c.y + d(&mut rng)) as f32,
                    (c.z + d(&mut rng)) as f32,
                ]
            })
            .collect();
        let config = DiscriminatorConfig::default();
        let net = Discriminator::new(&config, 7, &inference_device()).unwrap();
        let disc = ConditionedDiscriminator::new(&net, &config, &cloud).unwrap();
        let states: Vec<GraspGenState> = prior
            .sample(12, &mut rng)
            .iter()
            .map(|p| prior.state_of_pose(p))
            .collect();
        let plain = SingleReward {
            evaluator: &eval,
            extra: &[],
            quality: None,
        };
        let weight = 1.5;
        let with = SingleReward {
            quality: Some(QualityTerm {
                weight,
                discriminator: &disc,
            }),
            ..plain
        };
        let (mut a, mut b) = (vec![0.0; 12], vec![0.0; 12]);
        plain.reward(&states, &mut a);
        with.reward(&states, &mut b);
        let grasps: Vec<_> = states.iter().map(|s| s.pose).collect();
        let conf = disc.confidence(&grasps);
        for i in 0..12 {
            assert!((0.0..=1.0).contains(&conf[i]), "{}", conf[i]);
            let expected = a[i] + weight * (2.0 * conf[i] - 1.0);
            assert!(
                (b[i] - expected).abs() < 1e-12,
                "{i}: {} vs {expected}",
                b[i]
            );
        }
        // A random network still gives poses different confidences, so the term is not a
        // constant shift that resampling would ignore.
        let spread = conf.iter().cloned().fold(f64::MIN, f64::max)
            - conf.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread > 1e-6, "{conf:?}");
    }

    fn mean_reward(g: &Generated) -> f64 {
        g.candidates.iter().map(|c| c.reward.total).sum::<f64>() / g.candidates.len() as f64
    }

    #[test]
    fn fk_raises_the_reward_over_plain_sampling_on_an_analytic_prior() {
        let (prior, eval) = setup();
        let mut cfg = SteerConfig::single_arm();
        cfg.n = 64;
        let (mut plain, mut fk) = (0.0, 0.0);
        for seed in 0..3 {
            cfg.seed = seed;
            plain += mean_reward(
                &generate(&prior, &eval, &[], None, Method::Plain, &cfg, None).unwrap(),
            );
            let g = generate(&prior, &eval, &[], None, Method::Fk, &cfg, None).unwrap();
            assert_eq!(g.candidates.len(), 64);
            assert_eq!(
                g.diagnostics.resample_events, 5,
                "four steering events and the final one"
            );
            fk += mean_reward(&g);
        }
        assert!(
            fk > plain + 0.3,
            "FK mean reward {fk} vs plain {plain} (sums over 3 seeds)"
        );
    }

    #[test]
    fn baselines_keep_what_they_promise() {
        let (prior, eval) = setup();
        let mut cfg = SteerConfig::single_arm();
        cfg.n = 20;
        cfg.oversample_m = 60;
        let rej = generate(&prior, &eval, &[], None, Method::Rejection, &cfg, None).unwrap();
        assert!(rej.candidates.len() <= 20);
        assert!(rej.candidates.iter().all(|c| c.verdicts.feasible));
        let over = generate(&prior, &eval, &[], None, Method::Oversample, &cfg, None).unwrap();
        assert_eq!((over.candidates.len(), over.sampled), (20, 60));
        // The kept 20 are the best 20 of the 60: compare with the plain run of the same 60 draws.
        let mut all_cfg = cfg.clone();
        all_cfg.n = 60;
        let all = generate(&prior, &eval, &[], None, Method::Plain, &all_cfg, None).unwrap();
        let mut rewards: Vec<f64> = all.candidates.iter().map(|c| c.reward.total).collect();
        rewards.sort_by(|a, b| b.total_cmp(a));
        let kept: Vec<f64> = over.candidates.iter().map(|c| c.reward.total).collect();
        assert_eq!(kept, rewards[..20].to_vec());
    }

    #[test]
    fn user_terms_enter_the_total_and_the_breakdown() {
        let (prior, eval) = setup();
        let mut cfg = SteerConfig::single_arm();
        cfg.n = 8;
        let up = PoseTerm::new("high", 1.0, |p: &Isometry3<f64>| p.translation.z);
        let g = generate(&prior, &eval, &[up], None, Method::Plain, &cfg, None).unwrap();
        for c in &g.candidates {
            let v = c.reward.extra["high"];
            assert!((v - c.poses[0].translation.z.clamp(-1.0, 1.0)).abs() < 1e-12);
            assert!((c.reward.total - c.reward.arms[0].total - v).abs() < 1e-12);
        }
    }

    fn feasible(g: &Generated) -> usize {
        g.candidates.iter().filter(|c| c.verdicts.feasible).count()
    }

    /// FK-LR runs FK with the same rng stream and then refines, so its population before the
    /// refinement is FK's. With the default config feasible particles are left alone and a moved
    /// particle keeps every (sphere) verdict its parent had, so FK-LR has FK's feasible grasps plus
    /// the ones the refinement made feasible, up to the moved particles whose exact final verdict
    /// differs from their sphere verdict. Measured (N = 64, seeds 0, 1, 2, exact final verdicts,
    /// 2026-12-20): feasible FK 62, 33, 59; FK-LR 62, 39, 59 (seed 1: 11 attempted, moved and made
    /// feasible).
    #[test]
    fn fk_lr_never_loses_feasible_grasps_to_fk() {
        let (prior, eval) = setup();
        let mut cfg = SteerConfig::single_arm();
        cfg.n = 64;
        let mut attempted = 0;
        for seed in 0..3 {
            cfg.seed = seed;
            let fk = generate(&prior, &eval, &[], None, Method::Fk, &cfg, None).unwrap();
            let lr = generate(&prior, &eval, &[], None, Method::FkLr, &cfg, None).unwrap();
            assert_eq!(lr.candidates.len(), 64);
            assert!(fk.diagnostics.refine.is_none());
            let stats = lr.diagnostics.refine.expect("FK-LR records its refinement");
            assert_eq!(stats.particles, 64, "{stats:?}");
            assert!(
                stats.made_feasible <= stats.moved && stats.moved <= stats.attempted,
                "{stats:?}"
            );
            assert!(stats.attempted <= stats.particles, "{stats:?}");
            let (f_fk, f_lr) = (feasible(&fk), feasible(&lr));
            eprintln!("seed {seed}: feasible FK {f_fk}, FK-LR {f_lr}, {stats:?}");
            assert!(
                f_lr >= f_fk,
                "seed {seed}: FK-LR {f_lr} feasible < FK {f_fk}"
            );
            // The refinement decides on the steering's sphere verdicts, the counts are of the
            // final (exact) verdicts: they match up to the particles it moved.
            assert!(
                f_lr.abs_diff(f_fk + stats.made_feasible) <= stats.moved,
                "seed {seed}: {stats:?}"
            );
            attempted += stats.attempted;
        }
        // Otherwise the checks above would hold for a refinement that does nothing.
        assert!(
            attempted > 0,
            "no near-feasible particle in three seeds: the test says nothing"
        );
    }

    /// Measured (N = 64, seeds 0, 1, 2): plain mean reward −0.277, −0.604, −0.245 (feasible 3,
    /// 7, 5), guidance −0.019, −0.285, −0.014 (feasible 6, 8, 10); 3-seed means −0.375 vs
    /// −0.106, per-seed reward spreads 1.26–1.45.
    #[test]
    fn guidance_returns_finite_grasps_and_does_not_lose_reward_to_plain_sampling() {
        let (prior, eval) = setup();
        let mut cfg = SteerConfig::single_arm();
        cfg.n = 64;
        let (mut plain, mut guided) = (Vec::new(), Vec::new());
        // Per-seed sample standard deviations of the rewards.
        let (mut plain_sd, mut guided_sd) = (Vec::new(), Vec::new());
        for seed in 0..3 {
            cfg.seed = seed;
            let p = generate(&prior, &eval, &[], None, Method::Plain, &cfg, None).unwrap();
            let g = generate(&prior, &eval, &[], None, Method::Guidance, &cfg, None).unwrap();
            assert_eq!(g.candidates.len(), 64);
            assert!(g.candidates.iter().all(|c| c.reward.total.is_finite()));
            let sd = |x: &Generated| {
                let m = mean_reward(x);
                (x.candidates
                    .iter()
                    .map(|c| (c.reward.total - m).powi(2))
                    .sum::<f64>()
                    / 63.0)
                    .sqrt()
            };
            eprintln!(
                "seed {seed}: plain mean {:.4} sd {:.4} feasible {}; guidance mean {:.4} sd {:.4} feasible {}",
                mean_reward(&p),
                sd(&p),
                feasible(&p),
                mean_reward(&g),
                sd(&g),
                feasible(&g)
            );
            plain.push(mean_reward(&p));
            guided.push(mean_reward(&g));
            plain_sd.push(sd(&p));
            guided_sd.push(sd(&g));
        }
        let (mp, mg) = (
            plain.iter().sum::<f64>() / 3.0,
            guided.iter().sum::<f64>() / 3.0,
        );
        // Margin: two standard errors of the difference of the two 3-seed means, treating the
        // 3 × 64 rewards of each method as independent draws (no credit taken for the shared
        // seeds): 2 √((s_p² + s_g²) / 192) with the measured spreads s ≈ 1.35, i.e. ≈ 0.28.
        let spread = |sds: &[f64]| sds.iter().map(|x| x * x).sum::<f64>() / sds.len() as f64;
        let margin = 2.0 * ((spread(&plain_sd) + spread(&guided_sd)) / 192.0).sqrt();
        eprintln!("plain {mp:.4} guidance {mg:.4} margin {margin:.4}");
        assert!(
            mg >= mp - margin,
            "guidance mean reward {mg} below plain {mp} by more than {margin}"
        );
    }
}
