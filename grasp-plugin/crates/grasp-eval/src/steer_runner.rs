//! [`SteerRunner`]: the steering pipeline ([`grasp_steer`]) and its baselines as a
//! [`MethodRunner`], so the suite compares plain sampling, rejection, oversampling, gradient
//! guidance, FK steering and FK + LR of the learned priors on the same scenes.
//!
//! Each run is one [`Steer2Grasp`] call on the scene with the arm's default configuration (the
//! paper's `N`, `M`, `τ`, `𝒯_s`) and `n` particles; the returned grasps keep the pipeline's own
//! verdicts (the same evaluator the rewards use), its quality score (discriminator confidence or
//! dual force-closure) and its reward as the feasibility score. Generation time is the run's own
//! total minus nothing: the final verdicts are part of every method's output.

use grasp_core::grasp::dataset::rows_to_pose;
use grasp_physics::HoldConfig;
use grasp_priors::Weights;
use grasp_steer::{GraspRecord, Method, RunOutput, Steer2Grasp, SteerConfig};
use grasp_train::data::pipeline::ArmKind;

use super::ablation::{AblationOutput, AblationSetting, ConfiguredRunner};
use super::case::EvalScene;
use super::hold::HoldOracle;
use super::outcome::{CollisionFlags, GraspOutcome};
use super::runner::{MethodOutput, MethodRunner, SamplerRunner};

/// The learned-prior methods as a [`MethodRunner`]; method names are [`Method::name`].
#[derive(Debug, Clone)]
pub struct SteerRunner {
    /// Single-arm configuration (its `n` and `seed` are replaced per run).
    pub single: SteerConfig,
    /// Dual-arm configuration (its `n` and `seed` are replaced per run).
    pub dual: SteerConfig,
    /// Run the physics hold test on the returned grasps (SR_hold is "—" without it).
    pub hold: Option<HoldConfig>,
    /// Which methods `--methods all` means (default: every [`Method`]).
    pub methods: Vec<Method>,
    /// The single-arm prior's ε-network (default: shipped).
    pub single_prior: Weights,
    /// The dual-arm prior's score network (default: shipped).
    pub dual_prior: Weights,
}

impl Default for SteerRunner {
    fn default() -> Self {
        SteerRunner {
            single: SteerConfig::single_arm(),
            dual: SteerConfig::dual_arm(),
            hold: None,
            methods: Method::ALL.to_vec(),
            single_prior: Weights::Shipped,
            dual_prior: Weights::Shipped,
        }
    }
}

/// The method of a name, or an error listing the known ones.
pub fn parse_method(name: &str) -> Result<Method, String> {
    Method::ALL
        .into_iter()
        .find(|m| m.name() == name)
        .ok_or_else(|| {
            let known: Vec<_> = Method::ALL.iter().map(|m| m.name()).collect();
            format!("unknown method `{name}` (known: {})", known.join(", "))
        })
}

/// `[x, y, z, qx, qy, qz, qw]` of a 4×4 row-major pose.
fn pose7(rows: &[[f64; 4]; 4]) -> Result<[f64; 7], String> {
    let p = rows_to_pose(rows)?;
    let (t, q) = (p.translation.vector, p.rotation.coords);
    Ok([t.x, t.y, t.z, q.x, q.y, q.z, q.w])
}

/// One pipeline grasp record as the suite's outcome.
fn outcome(g: &GraspRecord) -> Result<GraspOutcome, String> {
    let v = &g.verdicts;
    Ok(GraspOutcome {
        reachable: v.reachable,
        collisions: CollisionFlags {
            env: !v.collision_free_env,
            object: !v.collision_free_object,
            self_collision: !v.collision_free_self,
            inter_arm: v.collision_free_inter == Some(false),
        },
        // A missing quality (no force closure computable) ranks last after min-max scaling.
        quality: g.quality.unwrap_or(0.0),
        feasibility: g.reward.total,
        hold: None,
        poses: g.poses.iter().map(pose7).collect::<Result<_, _>>()?,
    })
}

impl SteerRunner {
    /// Runs the pipeline; the record is returned for callers that want its diagnostics.
    pub fn run_record(
        &self,
        scene: &EvalScene,
        method: Method,
        n: usize,
        seed: u64,
    ) -> Result<RunOutput, String> {
        let out = match scene.arm {
            ArmKind::Single => {
                let config = SteerConfig {
                    n,
                    oversample_m: self.single.oversample_m.max(n),
                    ..self.single.clone()
                };
                Steer2Grasp::single(scene.scene.clone())
                    .prior(self.single_prior.clone())
                    .method(method)
                    .config(config)
                    .run(seed)
            }
            ArmKind::Dual => {
                let config = SteerConfig {
                    n,
                    oversample_m: self.dual.oversample_m.max(n),
                    ..self.dual.clone()
                };
                Steer2Grasp::dual(scene.scene.clone())
                    .prior(self.dual_prior.clone())
                    .method(method)
                    .config(config)
                    .run(seed)
            }
        };
        out.map_err(|e| format!("scene {}: {method}: {e}", scene.id))
    }
}

impl MethodRunner for SteerRunner {
    fn methods(&self) -> Vec<String> {
        self.methods.iter().map(|m| m.name().to_string()).collect()
    }

    fn run(
        &self,
        scene: &EvalScene,
        method: &str,
        n: usize,
        seed: u64,
    ) -> Result<MethodOutput, String> {
        let method = parse_method(method)?;
        let record = self.run_record(scene, method, n, seed)?;
        let mut grasps: Vec<GraspOutcome> = record
            .grasps
            .iter()
            .map(outcome)
            .collect::<Result<_, _>>()?;
        if let Some(cfg) = &self.hold {
            let gripper = grasp_core::reward::robot_for_placement(&scene.scene.robots()[0])
                .map_err(|e| e.to_string())?
                .gripper()
                .cloned()
                .ok_or("robot has no gripper")?;
            let oracle = HoldOracle::new(scene, gripper, cfg.clone()).map_err(|e| e.to_string())?;
            let poses: Vec<Vec<_>> = record
                .grasps
                .iter()
                .map(|g| {
                    g.poses
                        .iter()
                        .map(rows_to_pose)
                        .collect::<Result<Vec<_>, _>>()
                })
                .collect::<Result<_, _>>()?;
            let held = match scene.arm {
                ArmKind::Single => {
                    oracle.hold_single(&poses.iter().map(|p| p[0]).collect::<Vec<_>>())
                }
                ArmKind::Dual => {
                    oracle.hold_pairs(&poses.iter().map(|p| [p[0], p[1]]).collect::<Vec<_>>())
                }
            };
            for (g, h) in grasps.iter_mut().zip(held) {
                g.hold = Some(h);
            }
        }
        let generation_seconds = record.timing.as_ref().map(|t| t.total_ms / 1e3);
        Ok(MethodOutput {
            grasps,
            generation_seconds,
            peak_memory_bytes: None,
        })
    }
}

/// The suite's runner: the pipeline's methods (what `all` means, in the paper's table order)
/// and, by name, the analytic antipodal sampler baselines (`sampler-plain`, …) of
/// [`SamplerRunner`], a scene-blind reference without a learned prior.
#[derive(Debug, Clone, Default)]
pub struct SuiteRunner {
    /// The learned-prior methods.
    pub steer: SteerRunner,
    /// The antipodal-sampler baselines.
    pub sampler: SamplerRunner,
}

impl MethodRunner for SuiteRunner {
    fn methods(&self) -> Vec<String> {
        self.steer.methods()
    }

    /// The steering methods and, by name only, the `sampler-*` baselines.
    fn accepts(&self, method: &str) -> bool {
        SamplerRunner::METHODS.contains(&method) || self.steer.methods().iter().any(|m| m == method)
    }

    fn run(
        &self,
        scene: &EvalScene,
        method: &str,
        n: usize,
        seed: u64,
    ) -> Result<MethodOutput, String> {
        if SamplerRunner::METHODS.contains(&method) {
            self.sampler.run(scene, method, n, seed)
        } else {
            MethodRunner::run(&self.steer, scene, method, n, seed)
        }
    }
}

/// `k` steering levels spread evenly over `1..T` (highest first), for the schedule-density
/// ablation: `k = 4` of `T = 10` gives `[8, 6, 4, 2]`, the single-arm default.
pub fn even_levels(k: usize, num_steps: usize) -> Vec<usize> {
    let mut levels: Vec<usize> = (1..=k)
        .map(|i| ((i * num_steps) as f64 / (k + 1) as f64).round() as usize)
        .filter(|&l| l >= 1 && l < num_steps)
        .collect();
    levels.sort_unstable_by(|a, b| b.cmp(a));
    levels.dedup();
    levels
}

impl SteerRunner {
    /// The arm's configuration with one ablation setting applied.
    pub fn ablated(&self, arm: ArmKind, setting: &AblationSetting) -> SteerConfig {
        let (mut c, num_steps) = match arm {
            ArmKind::Single => (self.single.clone(), grasp_steer::SINGLE_ARM_STEPS),
            ArmKind::Dual => (self.dual.clone(), grasp_steer::DUAL_ARM_STEPS),
        };
        match *setting {
            AblationSetting::Temperature(tau) => c.tau = tau,
            AblationSetting::RewardTerms {
                collision,
                reachability,
            } => {
                let w = &mut c.reward.weights;
                if !collision {
                    (w.env, w.obj, w.self_, w.inter) = (0.0, 0.0, 0.0, 0.0);
                }
                if !reachability {
                    w.ik = 0.0;
                }
            }
            AblationSetting::Particles(_) => {}
            AblationSetting::ScheduleSteps(k) => c.steps = even_levels(k, num_steps),
        }
        c
    }
}

/// The ablations run FK steering ("Ours, O") with the setting applied to the arm's defaults.
impl ConfiguredRunner for SteerRunner {
    fn run(
        &self,
        scene: &EvalScene,
        setting: &AblationSetting,
        n: usize,
        seed: u64,
    ) -> Result<AblationOutput, String> {
        let config = self.ablated(scene.arm, setting);
        let runner = SteerRunner {
            single: config.clone(),
            dual: config,
            ..self.clone()
        };
        let record = runner.run_record(scene, Method::Fk, n, seed)?;
        let events: Vec<f64> = record
            .diagnostics
            .steps
            .iter()
            .filter(|s| s.event)
            .map(|s| s.ess / n.max(1) as f64)
            .collect();
        let ess_fraction =
            (!events.is_empty()).then(|| events.iter().sum::<f64>() / events.len() as f64);
        let grasps = record
            .grasps
            .iter()
            .map(outcome)
            .collect::<Result<_, _>>()?;
        let generation_seconds = record.timing.as_ref().map(|t| t.total_ms / 1e3);
        Ok(AblationOutput {
            output: MethodOutput {
                grasps,
                generation_seconds,
                peak_memory_bytes: None,
            },
            ess_fraction,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::scene::builtin;

    #[test]
    fn names_round_trip_and_unknown_ones_list_the_known() {
        for m in Method::ALL {
            assert_eq!(parse_method(m.name()).unwrap(), m);
        }
        let e = parse_method("magic").unwrap_err();
        assert!(e.contains("magic") && e.contains("fk-lr"), "{e}");
    }

    #[test]
    fn even_levels_reproduce_the_single_arm_default_and_stay_inside() {
        assert_eq!(even_levels(4, 10), vec![8, 6, 4, 2]);
        assert_eq!(even_levels(1, 10), vec![5]);
        assert_eq!(even_levels(20, 10), (1..10).rev().collect::<Vec<_>>());
        assert!(even_levels(8, 225).iter().all(|&l| (1..225).contains(&l)));
        assert_eq!(even_levels(0, 10), Vec::<usize>::new());
    }

    #[test]
    fn ablated_configs_change_only_their_knob() {
        let r = SteerRunner::default();
        let base = SteerConfig::single_arm();
        let c = r.ablated(ArmKind::Single, &AblationSetting::Temperature(0.7));
        assert_eq!(
            SteerConfig {
                tau: base.tau,
                ..c.clone()
            },
            base
        );
        assert_eq!(c.tau, 0.7);
        let c = r.ablated(
            ArmKind::Single,
            &AblationSetting::RewardTerms {
                collision: false,
                reachability: true,
            },
        );
        assert_eq!(
            (
                c.reward.weights.env,
                c.reward.weights.obj,
                c.reward.weights.ik
            ),
            (0.0, 0.0, base.reward.weights.ik)
        );
        let c = r.ablated(ArmKind::Dual, &AblationSetting::ScheduleSteps(2));
        assert_eq!(c.steps, vec![150, 75]);
    }

    /// The built-in single-arm shelf scene as an evaluation case.
    fn shelf_case() -> EvalScene {
        let scene = builtin::load("single_arm_shelf").unwrap();
        EvalScene::from_scene(
            "shelf",
            ArmKind::Single,
            scene,
            grasp_core::object::DEFAULT_DENSITY,
        )
        .unwrap()
    }

    #[test]
    fn the_runner_steers_with_the_prior_weights_it_is_given() {
        let case = shelf_case();
        let shipped = SteerRunner::default();
        assert!(shipped.run_record(&case, Method::Plain, 2, 3).is_ok());
        // A file that does not exist reaches the pipeline: the run fails naming it. The
        // dual-arm weights are not read for a single-arm scene.
        let missing = SteerRunner {
            single_prior: Weights::File("/nonexistent/eps".into()),
            ..SteerRunner::default()
        };
        let err = missing.run_record(&case, Method::Plain, 2, 3).unwrap_err();
        assert!(err.contains("/nonexistent/eps"), "{err}");
        let other_arm = SteerRunner {
            dual_prior: Weights::File("/nonexistent/score".into()),
            ..SteerRunner::default()
        };
        assert!(other_arm.run_record(&case, Method::Plain, 2, 3).is_ok());
    }

    #[test]
    fn outcomes_carry_the_pipelines_verdicts() {
        let case = shelf_case();
        let runner = SteerRunner::default();
        let record = runner.run_record(&case, Method::Plain, 6, 3).unwrap();
        let out = MethodRunner::run(&runner, &case, "plain", 6, 3).unwrap();
        assert_eq!(out.grasps.len(), 6);
        for (o, g) in out.grasps.iter().zip(&record.grasps) {
            assert_eq!(o.constraint_satisfying(), g.verdicts.feasible);
            assert_eq!(o.feasibility, g.reward.total);
            let p = rows_to_pose(&g.poses[0]).unwrap();
            assert!((o.poses[0][2] - p.translation.z).abs() < 1e-12);
        }
    }
}
