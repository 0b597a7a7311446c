//! The library API: `Steer2Grasp::single(scene)` / `Steer2Grasp::dual(scene)`, a few setters,
//! and `run(seed)`. The prior is the shipped network, a weight file, or a user's model
//! ([`super::custom`]); everything after the prior is built is the same code for all three.

use grasp_core::reward::Judges;
use std::path::Path;
use std::time::Instant;

use manifolds::SE3;
use nalgebra::Point3;

use super::config::{MIN_CLOUD_POINTS, SteerConfig};
use super::custom::{self, EpsModel, ScoreModel};
use super::error::SteerError;
use super::extra::{PairTerm, PoseTerm, validate_terms};
use super::method::Method;
use super::output::{Arm, PriorRecord, RobotInfo, RunOutput, SCHEMA, SceneInfo, Summary, Timing};
use super::quality::DualQuality;
use super::sampling::StepHook;
use super::select::{population_warnings, ranked};
use super::single::{Generated, QualityTerm};
use super::{dual, single};
use grasp_core::grasp::dataset::pose_to_rows;
use grasp_core::reward::{
    ArmPlacement, CloudSource, DualArmEvaluator, DualPlacement, EvaluatorOptions,
    SingleArmEvaluator, resolve_cloud,
};
use grasp_core::robot::Gripper;
use grasp_core::scene::{PointCloud, RobotSource, Scene, builtin};
use grasp_priors::{
    ConditionedDiscriminator, DagDiffPrior, Discriminator, EpsNet, GraspGenPrior, NoisePredictor,
    ScoreNet, ScorePredictor, Weights,
};
use std::sync::Arc;

/// Entry point of the library API.
///
/// ```
/// use grasp_steer::{Method, Steer2Grasp, SteerConfig};
/// let scene = grasp_core::scene::builtin::load("single_arm_shelf").unwrap();
/// let config = SteerConfig { n: 6, ..SteerConfig::single_arm() };
/// let out = Steer2Grasp::single(scene).method(Method::Fk).config(config).run(7).unwrap();
/// assert_eq!(out.grasps.len(), 6);
/// assert_eq!(out.grasps[0].rank, 1);
/// assert_eq!(out.config.seed, 7);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Steer2Grasp;

impl Steer2Grasp {
    /// A single-arm run in `scene` (one robot placement, or choose one with
    /// [`SingleArm::placement`]), with the single-arm defaults and FK steering.
    pub fn single(scene: Scene) -> SingleArm {
        SingleArm {
            common: Common::new(scene, SteerConfig::single_arm()),
            custom: None,
            placement: ArmPlacement::Only,
            discriminator: Weights::Shipped,
            extra: Vec::new(),
        }
    }

    /// A dual-arm run in `scene` (exactly two robot placements), with the dual-arm defaults and
    /// FK steering.
    pub fn dual(scene: Scene) -> DualArm {
        DualArm {
            common: Common::new(scene, SteerConfig::dual_arm()),
            custom: None,
            extra: Vec::new(),
        }
    }
}

/// A scene given by file path, or by built-in name when no such file exists. A `spec` that
/// looks like a path (it has a `/` or ends in `.toml` or `.json`) is always read as a file, so
/// a missing file is reported as such, not as an unknown built-in scene.
pub fn load_scene(spec: &str) -> Result<Scene, SteerError> {
    let path = Path::new(spec);
    if path.is_file() || looks_like_path(spec) {
        Ok(Scene::load(path)?)
    } else {
        Ok(builtin::load(spec)?)
    }
}

/// Whether a scene spec names a file rather than a built-in scene (built-in names are plain
/// identifiers such as `single_arm_shelf`).
fn looks_like_path(spec: &str) -> bool {
    let lower = spec.to_ascii_lowercase();
    spec.contains('/')
        || spec.contains(std::path::MAIN_SEPARATOR)
        || lower.ends_with(".toml")
        || lower.ends_with(".json")
}

/// Settings shared by both arms.
#[derive(Clone)]
struct Common {
    scene: Scene,
    prior: Weights,
    method: Method,
    config: SteerConfig,
    cloud: Option<Vec<[f64; 3]>>,
    hook: Option<StepHook>,
}

impl Common {
    fn new(scene: Scene, config: SteerConfig) -> Self {
        Common {
            scene,
            prior: Weights::Shipped,
            method: Method::Fk,
            config,
            cloud: None,
            hook: None,
        }
    }

    /// Evaluator options, with the object cloud checked.
    fn options(&self, config: &SteerConfig) -> Result<EvaluatorOptions, SteerError> {
        let cloud = match &self.cloud {
            Some(points) => {
                for (index, p) in points.iter().enumerate() {
                    if !p.iter().all(|v| v.is_finite()) {
                        return Err(SteerError::CloudNonFinite { index, value: *p });
                    }
                }
                if points.len() < MIN_CLOUD_POINTS {
                    return Err(SteerError::CloudTooSmall {
                        points: points.len(),
                        min: MIN_CLOUD_POINTS,
                    });
                }
                let pts = points
                    .iter()
                    .map(|p| Point3::new(p[0], p[1], p[2]))
                    .collect();
                CloudSource::Given(
                    PointCloud::new(pts, None)
                        .map_err(|e| SteerError::config("cloud", "a usable point cloud", e))?,
                )
            }
            None => CloudSource::SceneOrSampled {
                points: config.cloud_points,
            },
        };
        Ok(EvaluatorOptions {
            reward: config.reward,
            seed: config.seed,
            cloud,
            ..EvaluatorOptions::default()
        })
    }

    /// The run's configuration (seeded) and evaluator options, after the checks every run
    /// makes first: at least one particle, well-formed user terms, a usable cloud.
    fn prepare<G>(
        &self,
        seed: u64,
        extra: &[super::extra::ExtraTerm<G>],
    ) -> Result<(SteerConfig, EvaluatorOptions), SteerError> {
        let config = SteerConfig {
            seed,
            ..self.config.clone()
        };
        if config.n == 0 {
            return Err(SteerError::config("n", "at least 1", 0));
        }
        validate_terms(extra)?;
        let options = self.options(&config)?;
        Ok((config, options))
    }

    /// The cloud the evaluator uses, as the networks' `f32` input.
    fn network_cloud(&self, options: &EvaluatorOptions) -> Result<Vec<[f32; 3]>, SteerError> {
        let cloud = resolve_cloud(&self.scene, options)?;
        if cloud.len() < MIN_CLOUD_POINTS {
            return Err(SteerError::CloudTooSmall {
                points: cloud.len(),
                min: MIN_CLOUD_POINTS,
            });
        }
        Ok(cloud
            .points()
            .iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect())
    }

    fn robot_info(&self, indices: &[usize], judges: &[Judges]) -> Vec<RobotInfo> {
        indices
            .iter()
            .filter_map(|&i| self.scene.robots().get(i))
            .zip(judges)
            .map(|(r, j)| RobotInfo {
                name: r.name.clone(),
                model: match &r.source {
                    RobotSource::Model(m) => m.clone(),
                    RobotSource::Urdf(p) => p.display().to_string(),
                },
                base: pose_to_rows(&r.base),
                judges: Some(*j),
            })
            .collect()
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        arm: Arm,
        config: SteerConfig,
        robots: Vec<RobotInfo>,
        generated: Generated,
        quality: Vec<Option<f64>>,
        mut warnings: Vec<String>,
        mut timing: Timing,
        start: Instant,
    ) -> RunOutput {
        let Generated {
            candidates,
            diagnostics,
            sampled,
            bad_extra,
            ..
        } = generated;
        let grasps = ranked(candidates, quality);
        warnings.extend(population_warnings(
            self.method,
            &grasps,
            sampled,
            bad_extra,
        ));
        timing.total_ms = ms(start);
        RunOutput {
            schema: SCHEMA.to_string(),
            scene: SceneInfo {
                name: self
                    .scene
                    .spec()
                    .name
                    .clone()
                    .unwrap_or_else(|| "unnamed".into()),
                robots,
            },
            arm,
            method: self.method,
            prior: PriorRecord::Weights(match &self.prior {
                Weights::Shipped => "shipped".into(),
                Weights::File(p) => p.display().to_string(),
                Weights::Foreign { path, .. } => path.display().to_string(),
            }),
            requested: config.n,
            config,
            sampled,
            summary: Summary::of(&grasps),
            grasps,
            diagnostics,
            warnings,
            timing: Some(timing),
        }
    }
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

macro_rules! common_setters {
    () => {
        /// Where the prior's weights come from (default: shipped). Replaces a model given
        /// with `custom_prior`.
        pub fn prior(mut self, weights: Weights) -> Self {
            self.common.prior = weights;
            self.custom = None;
            self
        }
        /// The generation method (default: [`Method::Fk`]).
        pub fn method(mut self, method: Method) -> Self {
            self.common.method = method;
            self
        }
        /// The whole configuration (its `seed` is replaced by the one given to `run`).
        pub fn config(mut self, config: SteerConfig) -> Self {
            self.common.config = config;
            self
        }
        /// An observed object cloud (world frame, metres) instead of the scene's or a sampled one.
        pub fn cloud(mut self, points: Vec<[f64; 3]>) -> Self {
            self.common.cloud = Some(points);
            self
        }
        /// A hook called after every reverse step with `(done, total)`, e.g. for a progress bar.
        pub fn on_step(mut self, hook: StepHook) -> Self {
            self.common.hook = Some(hook);
            self
        }
        /// The configuration as it stands.
        pub fn current_config(&self) -> &SteerConfig {
            &self.common.config
        }
    };
}

/// A single-arm run being configured; see [`Steer2Grasp`].
#[derive(Clone)]
pub struct SingleArm {
    common: Common,
    /// A user's model in place of `common.prior` (set by `custom_prior`, cleared by `prior`).
    custom: Option<Arc<dyn EpsModel>>,
    placement: ArmPlacement,
    discriminator: Weights,
    extra: Vec<PoseTerm>,
}

impl SingleArm {
    common_setters!();

    /// Which scene placement is the arm (default: the scene's only one).
    pub fn placement(mut self, placement: ArmPlacement) -> Self {
        self.placement = placement;
        self
    }

    /// Where the discriminator that ranks the grasps comes from (default: shipped).
    pub fn discriminator(mut self, weights: Weights) -> Self {
        self.discriminator = weights;
        self
    }

    /// Adds a user term `weight · clamp(score(pose), −1, 1)` to the reward (see [`PoseTerm`]).
    pub fn reward_term(
        mut self,
        name: &str,
        weight: f64,
        score: impl Fn(&nalgebra::Isometry3<f64>) -> f64 + Send + Sync + 'static,
    ) -> Self {
        self.extra.push(PoseTerm::new(name, weight, score));
        self
    }

    /// A user's ε-prediction model in place of the weights, with every method (see
    /// [`EpsModel`] and `docs/steer.md`, "Your own prior"). The grasps are still ranked by the
    /// discriminator ([`discriminator`](Self::discriminator)).
    pub fn custom_prior(mut self, model: Arc<dyn EpsModel>) -> Self {
        self.custom = Some(model);
        self
    }

    /// Runs with `seed`; the same seed gives the same output (apart from `timing`).
    pub fn run(&self, seed: u64) -> Result<RunOutput, SteerError> {
        let start = Instant::now();
        let c = &self.common;
        let (config, options) = c.prepare(seed, &self.extra)?;
        let evaluator = Arc::new(SingleArmEvaluator::from_scene(
            &c.scene,
            self.placement,
            &options,
        )?);
        let cloud = c.network_cloud(&options)?;
        match &self.custom {
            Some(model) => {
                let (prior, failure) = custom::single_arm_prior(model, &cloud)?;
                let out = self.run_prior(&prior, start, config, evaluator, &cloud);
                failure.check(&model.name())?;
                Ok(RunOutput {
                    prior: PriorRecord::custom(model.name()),
                    ..out?
                })
            }
            None => {
                let (net, net_config) = c.prior.load::<EpsNet>()?;
                let prior = GraspGenPrior::new(&net, &net_config, &cloud)?;
                self.run_prior(&prior, start, config, evaluator, &cloud)
            }
        }
    }

    /// The run after the prior is conditioned: the same for every prior.
    fn run_prior<P: NoisePredictor>(
        &self,
        prior: &GraspGenPrior<P>,
        start: Instant,
        config: SteerConfig,
        evaluator: Arc<SingleArmEvaluator>,
        cloud: &[[f32; 3]],
    ) -> Result<RunOutput, SteerError> {
        let c = &self.common;
        config.validate_for(c.method, smc_core::Prior::num_steps(prior))?;
        // The discriminator always ranks the grasps at the end; it joins the steering reward
        // only when asked for, and is then loaded and conditioned once for both.
        let condition = || -> Result<ConditionedDiscriminator, SteerError> {
            let (disc, disc_config) = self.discriminator.load::<Discriminator>()?;
            Ok(ConditionedDiscriminator::new(&disc, &disc_config, cloud)?)
        };
        let scorer = if config.quality_weight > 0.0 {
            Some(condition()?)
        } else {
            None
        };
        let mut timing = Timing {
            setup_ms: ms(start),
            ..Timing::default()
        };

        let t = Instant::now();
        let generated = single::generate(
            prior,
            &evaluator,
            &self.extra,
            scorer.as_ref().map(|d| QualityTerm {
                weight: config.quality_weight,
                discriminator: d,
            }),
            c.method,
            &config,
            c.hook.as_ref(),
        )?;
        timing.evaluation_ms = generated.evaluation_ms;
        timing.sampling_ms = (ms(t) - generated.evaluation_ms).max(0.0);

        let t = Instant::now();
        let scorer = match scorer {
            Some(scorer) => scorer,
            None => condition()?,
        };
        let poses: Vec<SE3> = generated
            .candidates
            .iter()
            .map(|g| SE3::from_isometry(&g.poses[0]))
            .collect();
        let quality = scorer.confidence(&poses).into_iter().map(Some).collect();
        timing.quality_ms = ms(t);

        let robots = c.robot_info(
            &evaluator.placement().into_iter().collect::<Vec<_>>(),
            &[evaluator.judges()],
        );
        Ok(c.finish(
            Arm::Single,
            config,
            robots,
            generated,
            quality,
            Vec::new(),
            timing,
            start,
        ))
    }
}

/// A dual-arm run being configured; see [`Steer2Grasp`].
#[derive(Clone)]
pub struct DualArm {
    common: Common,
    /// A user's model in place of `common.prior` (set by `custom_prior`, cleared by `prior`).
    custom: Option<Arc<dyn ScoreModel>>,
    extra: Vec<PairTerm>,
}

impl DualArm {
    common_setters!();

    /// Adds a user term on the pose pair (see [`PairTerm`]).
    pub fn reward_term(
        mut self,
        name: &str,
        weight: f64,
        score: impl Fn(&[nalgebra::Isometry3<f64>; 2]) -> f64 + Send + Sync + 'static,
    ) -> Self {
        self.extra.push(PairTerm::new(name, weight, score));
        self
    }

    /// A user's score model in place of the weights, with every method (see [`ScoreModel`]
    /// and `docs/steer.md`, "Your own prior").
    pub fn custom_prior(mut self, model: Arc<dyn ScoreModel>) -> Self {
        self.custom = Some(model);
        self
    }

    /// Runs with `seed`; the same seed gives the same output (apart from `timing`).
    pub fn run(&self, seed: u64) -> Result<RunOutput, SteerError> {
        let start = Instant::now();
        let c = &self.common;
        let (config, options) = c.prepare(seed, &self.extra)?;
        let evaluator = Arc::new(DualArmEvaluator::from_scene(
            &c.scene,
            DualPlacement::Scene,
            &options,
        )?);
        let cloud = c.network_cloud(&options)?;
        match &self.custom {
            Some(model) => {
                let (prior, failure) = custom::dual_arm_prior(model, &cloud)?;
                let out = self.run_prior(&prior, start, config, evaluator);
                failure.check(&model.name())?;
                Ok(RunOutput {
                    prior: PriorRecord::custom(model.name()),
                    ..out?
                })
            }
            None => {
                let (net, net_config) = c.prior.load::<ScoreNet>()?;
                let prior = DagDiffPrior::new(&net, &net_config, &cloud)?;
                self.run_prior(&prior, start, config, evaluator)
            }
        }
    }

    /// The run after the prior is conditioned: the same for every prior.
    fn run_prior<S: ScorePredictor>(
        &self,
        prior: &DagDiffPrior<S>,
        start: Instant,
        config: SteerConfig,
        evaluator: Arc<DualArmEvaluator>,
    ) -> Result<RunOutput, SteerError> {
        let c = &self.common;
        config.validate_for(c.method, smc_core::Prior::num_steps(prior))?;
        if config.quality_weight != 0.0 {
            return Err(SteerError::config(
                "quality_weight",
                "0 for two arms (the dual-arm reward has no quality term)",
                config.quality_weight,
            ));
        }
        let mut timing = Timing {
            setup_ms: ms(start),
            ..Timing::default()
        };

        let t = Instant::now();
        let generated = dual::generate(
            prior,
            &evaluator,
            &self.extra,
            c.method,
            &config,
            c.hook.as_ref(),
        )?;
        timing.evaluation_ms = generated.evaluation_ms;
        timing.sampling_ms = (ms(t) - generated.evaluation_ms).max(0.0);

        let t = Instant::now();
        let mut warnings = Vec::new();
        let gripper = evaluator
            .robot(0)
            .gripper()
            .cloned()
            .unwrap_or_else(Gripper::franka_hand);
        let quality = match DualQuality::for_scene(&c.scene, gripper) {
            Ok(q) => {
                let pairs: Vec<_> = generated
                    .candidates
                    .iter()
                    .map(|g| [g.poses[0], g.poses[1]])
                    .collect();
                q.scores(&pairs).into_iter().map(Some).collect()
            }
            Err(e) => {
                warnings.push(format!("no dual force-closure quality: {e}"));
                vec![None; generated.candidates.len()]
            }
        };
        timing.quality_ms = ms(t);

        let robots = c.robot_info(&[0, 1], &evaluator.judges());
        Ok(c.finish(
            Arm::Dual,
            config,
            robots,
            generated,
            quality,
            warnings,
            timing,
            start,
        ))
    }
}

#[cfg(test)]
mod tests;
