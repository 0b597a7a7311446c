//! One arm's share of the reward: IK, then every clearance at the IK configuration. Shared by the
//! single- and dual-arm evaluators so that both compute Eq. 14 in exactly one place.

use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::RewardConfig;
use super::error::RewardError;
use super::exact::{ExactArm, Judge, Judges};
use super::open_gripper::{ExactObject, OPEN_GRIPPER_TOLERANCE, OpenGripper};
use super::options::{EvaluatorOptions, IkChoice};
use super::self_collision::{SelfCollisionModel, robot_ignored_links, sphere_bodies};
use super::terms::{ArmMeasures, SingleArmTerms, single_arm_terms};
use crate::robot::{Frame, IkConfig, KinScratch, Robot, so3_log};
use crate::scene::{CloudIndex, PointCloud, Scene};

/// The binary feasibility verdicts of one arm (see `docs/rewards.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Verdicts {
    /// `e_pos ≤ reach_pos` and `e_rot ≤ reach_rot` of the [`IkConfig`] (1 cm / 2° by default).
    pub reachable: bool,
    /// `d_env > 0`: no moving sphere (arm links past the base frame, and the gripper) penetrates
    /// or touches an obstacle. True without obstacles.
    pub collision_free_env: bool,
    /// `d_self > 0` over the checked sphere pairs (see [`super::self_collision`]).
    pub collision_free_self: bool,
    /// `d_obj_min > 0`: no *arm* sphere (the robot's sphere model, i.e. every link sphere; the
    /// gripper's palm and finger spheres excluded, as in Eq. 12b) touches a cloud point; and the
    /// open gripper (palm and fingers at the approach opening) penetrates the object by at most
    /// [`OPEN_GRIPPER_TOLERANCE`]: judged on the object's solid when the scene has one (a
    /// primitive or a watertight mesh), else on the cloud (`d_grip`).
    pub collision_free_object: bool,
    /// All of the above.
    pub feasible: bool,
}

/// The raw quantities behind the terms, at the chosen joint configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspMeasures {
    /// `e_pos = ‖t − t_FK(q)‖` (m).
    pub e_pos: f64,
    /// `e_rot = ‖Log(R R_FK(q)ᵀ)‖` (rad).
    pub e_rot: f64,
    /// `e_IK = w_pos e_pos + w_rot e_rot` with the [`IkConfig`] weights.
    pub e_ik: f64,
    /// Whether IK met its early-exit tolerances (always false from `evaluate_at`, which runs no
    /// IK).
    pub ik_converged: bool,
    /// `d_env` (Eq. 11, m): every sphere that moves with `q` (all links but the base frame's, and
    /// the gripper) against every obstacle; `None` when the scene has no obstacles.
    pub d_env: Option<f64>,
    /// Name of the obstacle attaining `d_env`.
    pub env_obstacle: Option<String>,
    /// Index (in [`Robot::sphere_centres`] order) of the sphere attaining `d_env`.
    pub env_sphere: Option<usize>,
    /// `d_obj` (Eq. 12b): BottomKMean over arm spheres (gripper excluded) and cloud points (m).
    pub d_obj: f64,
    /// The smallest arm-sphere–cloud-point clearance (k = 1), used for the verdict.
    pub d_obj_min: f64,
    /// `d_grip` (m): the smallest signed distance from a cloud point to the open gripper's palm
    /// and fingers (negative inside); `None` for a robot without a gripper.
    pub d_grip: Option<f64>,
    /// Whether the open gripper penetrates the object's solid beyond the tolerance; `None` when
    /// the verdict was judged on the cloud (no solid, or no gripper).
    pub gripper_in_object_solid: Option<bool>,
    /// `d_self` (m); `None` when the robot has no checked sphere pair.
    pub d_self: Option<f64>,
    /// The sphere pair attaining `d_self`.
    pub self_pair: Option<(usize, usize)>,
}

/// The full evaluation of one grasp pose on one arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspEvaluation {
    /// `r_single` (Eq. 14), within `±RewardConfig::single_arm_bound()`.
    pub reward: f64,
    /// The four terms, each in `[−1, 1]`, and their weighted sum.
    pub terms: SingleArmTerms,
    /// Raw measures; `None` when `non_finite` is set.
    pub measures: Option<GraspMeasures>,
    /// The joint configuration the measures were taken at (empty when `non_finite`).
    pub q: Vec<f64>,
    /// Binary verdicts (all false when `non_finite`).
    pub verdicts: Verdicts,
    /// The pose (or a quantity computed from it) was not finite: the reward is the lowest
    /// possible, `−single_arm_bound()`, every term is −1 and every verdict false.
    pub non_finite: bool,
}

impl GraspEvaluation {
    /// The evaluation of an unusable pose (see [`GraspEvaluation::non_finite`]).
    pub fn worst(config: &RewardConfig) -> Self {
        GraspEvaluation {
            reward: -config.single_arm_bound(),
            terms: SingleArmTerms {
                ik: -1.0,
                env: -1.0,
                obj: -1.0,
                self_: -1.0,
                grip: -1.0,
                total: -config.single_arm_bound(),
            },
            measures: None,
            q: Vec::new(),
            verdicts: Verdicts::default(),
            non_finite: true,
        }
    }
}

/// Scene data shared by all arms of an evaluator.
#[derive(Debug)]
pub(crate) struct SceneContext {
    pub scene: Scene,
    pub cloud: CloudIndex,
    pub cloud_points: usize,
    pub config: RewardConfig,
    /// The object's solid for the exact open-gripper verdict, when it has one.
    pub exact_object: Option<ExactObject>,
}

/// Per-thread buffers so the hot path does not allocate sphere arrays.
#[derive(Debug, Clone)]
pub(crate) struct ArmScratch {
    kin: KinScratch,
    centres: Vec<Vector3<f64>>,
    points: Vec<Point3<f64>>,
    env_points: Vec<Point3<f64>>,
    /// The open-gripper measures of the last pose: they depend on the pose only, not on which
    /// IK start is being assessed.
    grip: Option<(Isometry3<f64>, GripperObject)>,
}

/// The open gripper against the object at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
struct GripperObject {
    d_grip: f64,
    in_solid: Option<bool>,
}

/// One robot at one base pose, with everything precomputed that does not depend on the grasp.
#[derive(Debug, Clone)]
pub(crate) struct ArmModel {
    pub robot: Robot,
    pub base: Isometry3<f64>,
    base_frame: Frame,
    pub opening: f64,
    /// The gripper's solids at `opening`; `None` for a robot without a gripper.
    open_gripper: Option<OpenGripper>,
    /// Link hulls and gripper boxes for the exact final verdicts; `None` for a robot without
    /// collision meshes.
    pub exact: Option<ExactArm>,
    radii: Vec<f64>,
    n_arm: usize,
    /// Indices of the spheres checked against obstacles: all but those on the base frame.
    env_spheres: Vec<usize>,
    env_radii: Vec<f64>,
    pub self_model: SelfCollisionModel,
    ik: IkConfig,
    choice: IkChoice,
    salt: u64,
}

/// The outcome of the IK search for one (arm, pose): the evaluation at the chosen configuration
/// plus what the dual-arm assignment rule needs from the residual-best start.
#[derive(Debug, Clone)]
pub(crate) struct ArmChoice {
    /// Eq. 14 and verdicts at the chosen configuration.
    pub eval: GraspEvaluation,
    /// Smallest weighted residual `e_IK` over the starts tried (the paper's assignment cost).
    pub weighted: f64,
    /// Whether any start met the early-exit tolerances.
    pub converged: bool,
}

impl GraspEvaluation {
    /// `min(d_env, d_obj_min, d_self)`: the clearance the IK choice maximises (m); `+inf` without
    /// obstacles or checked pairs, `−inf` for a non-finite evaluation.
    pub fn min_clearance(&self) -> f64 {
        match &self.measures {
            None => f64::NEG_INFINITY,
            Some(m) => m
                .d_env
                .unwrap_or(f64::INFINITY)
                .min(m.d_obj_min)
                .min(m.d_self.unwrap_or(f64::INFINITY)),
        }
    }
}

/// SplitMix64 finaliser: turns structured input (pose bits, arm index) into independent seeds.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A hash of a pose's exact bits. Seeding IK by it makes the reward a pure function of the pose:
/// the same pose gets the same reward wherever it sits in a batch and however rayon schedules it.
fn pose_hash(p: &Isometry3<f64>) -> u64 {
    let t = &p.translation.vector;
    let q = &p.rotation.coords;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
        .iter()
        .fold(0x243F_6A88_85A3_08D3, |h, x| mix(h ^ x.to_bits()))
}

/// Whether every component of a pose is finite.
pub(crate) fn pose_is_finite(p: &Isometry3<f64>) -> bool {
    p.translation
        .vector
        .iter()
        .chain(p.rotation.coords.iter())
        .all(|x| x.is_finite())
}

impl ArmModel {
    pub fn new(
        robot: Robot,
        base: Isometry3<f64>,
        options: &EvaluatorOptions,
        salt: u64,
        what: &'static str,
    ) -> Result<Self, RewardError> {
        if !pose_is_finite(&base) {
            return Err(RewardError::NonFiniteBase { what });
        }
        if robot.num_spheres() == 0 {
            return Err(RewardError::NoSpheres(robot.name().to_string()));
        }
        if robot.spheres().is_empty() {
            return Err(RewardError::NoArmSpheres(robot.name().to_string()));
        }
        options.ik.validate().map_err(RewardError::Ik)?;
        options.ik_choice.validate()?;
        let opening = match (options.gripper_opening, robot.gripper()) {
            (Some(w), Some(g)) => {
                g.spheres(w).map_err(RewardError::Opening)?;
                w
            }
            // Approaching with the gripper open is what a grasp execution does.
            (None, Some(g)) => g.max_opening,
            (_, None) => 0.0,
        };
        let ignore = options
            .self_collision_ignore
            .clone()
            .unwrap_or_else(|| robot_ignored_links(&robot));
        let self_model = SelfCollisionModel::with_ignored_links(&robot, opening, &ignore)
            .map_err(RewardError::Opening)?;
        let open_gripper = robot
            .gripper()
            .map(|g| OpenGripper::new(g, opening))
            .transpose()
            .map_err(RewardError::Opening)?;
        let exact = ExactArm::new(&robot, opening).map_err(RewardError::Opening)?;
        let radii = robot.sphere_radii();
        // Base-frame spheres do not move with q: their obstacle clearance is a property of where
        // the robot is mounted (a base sphere dips into the floor or table it stands on), a
        // constant that would otherwise mask the grasp-dependent signal.
        let env_spheres: Vec<usize> = sphere_bodies(&robot)
            .iter()
            .enumerate()
            .filter(|(_, b)| **b != 0)
            .map(|(i, _)| i)
            .collect();
        let env_radii = env_spheres.iter().map(|&i| radii[i]).collect();
        Ok(Self {
            env_spheres,
            env_radii,
            radii,
            n_arm: robot.spheres().len(),
            base_frame: Frame::from_isometry(&base),
            base,
            opening,
            open_gripper,
            exact,
            self_model,
            ik: options.ik.clone(),
            choice: options.ik_choice,
            salt: mix(options.seed ^ mix(salt)),
            robot,
        })
    }

    pub fn scratch(&self) -> ArmScratch {
        ArmScratch {
            kin: KinScratch::new(&self.robot),
            centres: vec![Vector3::zeros(); self.robot.num_spheres()],
            points: vec![Point3::origin(); self.robot.num_spheres()],
            env_points: vec![Point3::origin(); self.env_spheres.len()],
            grip: None,
        }
    }

    /// Sphere radii in [`Robot::sphere_centres`] order.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    pub fn ik_config(&self) -> &IkConfig {
        &self.ik
    }

    /// The IK config for `pose`: seeded by (evaluator seed, arm, pose bits).
    fn ik_for(&self, pose: &Isometry3<f64>) -> IkConfig {
        let mut cfg = self.ik.clone();
        cfg.seed = mix(self.salt ^ pose_hash(pose));
        cfg
    }

    /// IK for a finite pose, then Eq. 14 at the configuration chosen by [`IkChoice`]:
    ///
    /// * [`IkChoice::Residual`]: the first start meeting the IK tolerances (else the smallest
    ///   residual), as plain multi-start IK returns it.
    /// * [`IkChoice::Clearance`]: every start that ends *reachable* is assessed, and the one with
    ///   the largest [`GraspEvaluation::min_clearance`] wins (ties: the earlier start). The search
    ///   stops early once a reachable start clears everything by more than `stop_margin`, so a
    ///   grasp whose first solution is already collision-free costs what it did before, and
    ///   once the gripper itself (not an arm link) is the sphere in an obstacle, which no
    ///   other configuration can change; a pose no start reaches falls back to the smallest
    ///   residual.
    ///
    /// The sphere centres left in `scratch` may belong to another start than the chosen one;
    /// call [`ArmModel::restore_centres`] before using them. `None` only if the robot module
    /// rejects the input.
    pub fn search(
        &self,
        ctx: &SceneContext,
        pose: &Isometry3<f64>,
        warm: Option<&[f64]>,
        scratch: &mut ArmScratch,
    ) -> Option<ArmChoice> {
        let cfg = self.ik_for(pose);
        let stop_margin = match self.choice {
            IkChoice::Residual => {
                let sol = match warm {
                    None => self.robot.ik(&self.base, pose, &cfg).ok()?,
                    Some(q) => self.robot.ik_from(&self.base, pose, &cfg, q).ok()?,
                };
                let eval = self.assess(ctx, pose, &sol.q, sol.converged, scratch);
                return Some(ArmChoice {
                    eval,
                    weighted: sol.weighted,
                    converged: sol.converged,
                });
            }
            IkChoice::Clearance { stop_margin } => stop_margin,
        };
        let mut best: Option<(f64, GraspEvaluation)> = None;
        let sol = self
            .robot
            .ik_visit(&self.base, pose, &cfg, warm, |start| {
                if !start.reachable {
                    return true;
                }
                let e = self.assess(ctx, pose, start.q, start.converged, scratch);
                let c = e.min_clearance();
                let good_enough = c > stop_margin;
                // The gripper's spheres sit where the pose puts them, whatever the arm does: if
                // the gripper itself is in an obstacle, no other start can clear it.
                let gripper_blocked = e.measures.as_ref().is_some_and(|m| {
                    m.d_env.is_some_and(|d| d <= 0.0)
                        && m.env_sphere.is_some_and(|i| i >= self.n_arm)
                });
                if best.as_ref().is_none_or(|(b, _)| c > *b) {
                    best = Some((c, e));
                }
                !(good_enough || gripper_blocked)
            })
            .ok()?;
        let eval = match best {
            Some((_, e)) => e,
            None => self.assess(ctx, pose, &sol.q, sol.converged, scratch),
        };
        Some(ArmChoice {
            eval,
            weighted: sol.weighted,
            converged: sol.converged,
        })
    }

    /// The open gripper against the object at `pose`, cached in `scratch` across IK starts.
    fn gripper_object(
        &self,
        ctx: &SceneContext,
        pose: &Isometry3<f64>,
        scratch: &mut ArmScratch,
    ) -> Option<GripperObject> {
        let gripper = self.open_gripper.as_ref()?;
        if let Some((p, g)) = &scratch.grip
            && p == pose
        {
            return Some(*g);
        }
        let g = GripperObject {
            d_grip: gripper.cloud_clearance(&ctx.cloud, pose),
            in_solid: ctx
                .exact_object
                .as_ref()
                .map(|o| o.penetrated_by(gripper, pose, OPEN_GRIPPER_TOLERANCE)),
        };
        scratch.grip = Some((*pose, g));
        Some(g)
    }

    /// Recomputes the world sphere centres of configuration `q` into `scratch` (after a
    /// [`ArmModel::search`] that may have left another start's centres there). `false` if `q`
    /// cannot be evaluated.
    pub fn restore_centres(&self, q: &[f64], scratch: &mut ArmScratch) -> bool {
        self.robot
            .sphere_centres_into(
                &self.base_frame,
                q,
                self.opening,
                &mut scratch.kin,
                &mut scratch.centres,
            )
            .is_ok()
    }

    /// Evaluates Eq. 14 at configuration `q` for target `pose`. Leaves the world sphere centres in
    /// `scratch` (for the inter-arm clearance). Returns the worst evaluation if anything is not
    /// finite.
    pub fn assess(
        &self,
        ctx: &SceneContext,
        pose: &Isometry3<f64>,
        q: &[f64],
        ik_converged: bool,
        scratch: &mut ArmScratch,
    ) -> GraspEvaluation {
        let worst = || GraspEvaluation::worst(&ctx.config);
        if !pose_is_finite(pose) || !q.iter().all(|x| x.is_finite()) {
            return worst();
        }
        // Residuals are recomputed from FK so that they describe exactly the returned q.
        let Ok(fk) = self.robot.fk_tool_frame(&self.base_frame, q) else {
            return worst();
        };
        let target = Frame::from_isometry(pose);
        let e_pos = (target.pos - fk.pos).norm();
        let e_rot = so3_log(&(target.rot * fk.rot.transpose())).norm();
        let e_ik = self.ik.w_pos * e_pos + self.ik.w_rot * e_rot;

        if self
            .robot
            .sphere_centres_into(
                &self.base_frame,
                q,
                self.opening,
                &mut scratch.kin,
                &mut scratch.centres,
            )
            .is_err()
        {
            return worst();
        }
        for (p, c) in scratch.points.iter_mut().zip(&scratch.centres) {
            *p = Point3::from(*c);
        }
        for (p, &i) in scratch.env_points.iter_mut().zip(&self.env_spheres) {
            *p = scratch.points[i];
        }
        let env = match ctx
            .scene
            .min_clearance(&scratch.env_points, &self.env_radii)
        {
            Ok(env) if !env.distance.is_nan() => env,
            _ => return worst(),
        };
        let arm_points = &scratch.points[..self.n_arm];
        let arm_radii = &self.radii[..self.n_arm];
        let (Ok(d_obj), Ok(d_obj_min)) = (
            ctx.cloud
                .bottom_k_mean(arm_points, arm_radii, ctx.config.bottom_k),
            ctx.cloud.bottom_k_mean(arm_points, arm_radii, 1),
        ) else {
            return worst();
        };
        let self_min = self.self_model.min_clearance(&scratch.centres, &self.radii);
        let grip = self.gripper_object(ctx, pose, scratch);
        let d_grip = grip.map(|g| g.d_grip);

        let d_env = env.obstacle.map(|_| env.distance);
        let d_self = self_min.map(|(d, _)| d);
        let finite = [e_pos, e_rot, d_obj, d_obj_min]
            .into_iter()
            .chain(d_env)
            .chain(d_self)
            .chain(d_grip)
            .all(f64::is_finite);
        if !finite {
            return worst();
        }
        let m = ArmMeasures {
            ik_residual: e_ik,
            env_clearance: d_env.unwrap_or(f64::INFINITY),
            obj_clearance: d_obj,
            self_clearance: d_self.unwrap_or(f64::INFINITY),
            grip_clearance: d_grip.unwrap_or(f64::INFINITY),
        };
        let terms = single_arm_terms(&m, &ctx.config);
        let reachable = e_pos <= self.ik.reach_pos && e_rot <= self.ik.reach_rot;
        let collision_free_env = d_env.is_none_or(|d| d > 0.0);
        let collision_free_self = d_self.is_none_or(|d| d > 0.0);
        let collision_free_object =
            d_obj_min > 0.0 && gripper_free(grip.and_then(|g| g.in_solid), d_grip);
        GraspEvaluation {
            reward: terms.total,
            terms,
            measures: Some(GraspMeasures {
                e_pos,
                e_rot,
                e_ik,
                ik_converged,
                d_env,
                env_obstacle: env
                    .obstacle
                    .and_then(|j| ctx.scene.obstacles().get(j))
                    .map(|o| o.name().to_string()),
                env_sphere: env.sphere.and_then(|k| self.env_spheres.get(k).copied()),
                d_obj,
                d_obj_min,
                d_grip,
                gripper_in_object_solid: grip.and_then(|g| g.in_solid),
                d_self,
                self_pair: self_min.map(|(_, p)| p),
            }),
            q: q.to_vec(),
            verdicts: Verdicts {
                reachable,
                collision_free_env,
                collision_free_self,
                collision_free_object,
                feasible: reachable
                    && collision_free_env
                    && collision_free_self
                    && collision_free_object,
            },
            non_finite: false,
        }
    }

    /// [`ArmModel::search`] (IK and the configuration choice) and its evaluation.
    pub fn evaluate(
        &self,
        ctx: &SceneContext,
        pose: &Isometry3<f64>,
        warm: Option<&[f64]>,
        scratch: &mut ArmScratch,
    ) -> GraspEvaluation {
        if !pose_is_finite(pose) {
            return GraspEvaluation::worst(&ctx.config);
        }
        match self.search(ctx, pose, warm, scratch) {
            Some(choice) => choice.eval,
            None => GraspEvaluation::worst(&ctx.config),
        }
    }

    /// The final verdicts of `eval` (this arm's evaluation of `pose`): exact geometry where the
    /// arm has collision meshes and the scene a solid object, the sphere verdicts otherwise
    /// ([`ArmModel::judges`] says which). Also returns the posed exact model for the inter-arm
    /// test.
    pub fn final_verdicts(
        &self,
        ctx: &SceneContext,
        eval: &GraspEvaluation,
    ) -> (Verdicts, Option<super::exact::PosedArm>) {
        let (Some(exact), Some(m), false) = (&self.exact, &eval.measures, eval.non_finite) else {
            return (eval.verdicts, None);
        };
        let Ok(posed) = exact.pose(&self.robot, &self.base, &eval.q) else {
            return (Verdicts::default(), None);
        };
        let v = eval.verdicts;
        let collision_free_env = !exact.hits_obstacles(&posed, ctx.scene.obstacles());
        let collision_free_self = !exact.hits_itself(&posed);
        let links_free = match &ctx.exact_object {
            Some(object) => !exact.links_hit_object(&posed, object),
            None => m.d_obj_min > 0.0,
        };
        let collision_free_object = links_free && gripper_free(m.gripper_in_object_solid, m.d_grip);
        let verdicts = Verdicts {
            reachable: v.reachable,
            collision_free_env,
            collision_free_self,
            collision_free_object,
            feasible: v.reachable
                && collision_free_env
                && collision_free_self
                && collision_free_object,
        };
        (verdicts, Some(posed))
    }

    /// Which judge decides each final verdict of this arm in `ctx`.
    pub fn judges(&self, ctx: &SceneContext) -> Judges {
        let mesh = if self.exact.is_some() {
            Judge::MeshHulls
        } else {
            Judge::Spheres
        };
        let solid = ctx.exact_object.is_some();
        Judges {
            env: mesh,
            self_collision: mesh,
            object_links: match (self.exact.is_some(), solid) {
                (true, true) => Judge::MeshHulls,
                _ => Judge::SpheresVsCloud,
            },
            object_gripper: match (self.open_gripper.is_some(), solid) {
                (false, _) => Judge::NoGripper,
                (true, true) => Judge::GripperBoxesVsSolid,
                (true, false) => Judge::GripperBoxesVsCloud,
            },
            inter: None,
        }
    }

    /// World sphere centres left in `scratch` by the last [`ArmModel::assess`].
    pub fn centres<'a>(&self, scratch: &'a ArmScratch) -> &'a [Vector3<f64>] {
        &scratch.centres
    }
}

/// The gripper part of `collision_free_object`: judged on the object's solid when there is one,
/// else on the cloud; true without a gripper.
fn gripper_free(in_solid: Option<bool>, d_grip: Option<f64>) -> bool {
    match (in_solid, d_grip) {
        (Some(hit), _) => !hit,
        (None, Some(d)) => d > -OPEN_GRIPPER_TOLERANCE,
        (None, None) => true,
    }
}

/// Builds the shared scene context: resolves the cloud and indexes it.
pub(crate) fn scene_context(
    scene: &Scene,
    options: &EvaluatorOptions,
) -> Result<Arc<SceneContext>, RewardError> {
    options.reward.validate()?;
    let cloud = resolve_cloud(scene, options)?;
    Ok(Arc::new(SceneContext {
        scene: scene.clone(),
        cloud: CloudIndex::new(&cloud),
        cloud_points: cloud.len(),
        config: options.reward,
        exact_object: ExactObject::new(scene.object()),
    }))
}

/// The object cloud an evaluator would use for `scene` under `options` (for inspection and
/// plotting).
pub fn resolve_cloud(scene: &Scene, options: &EvaluatorOptions) -> Result<PointCloud, RewardError> {
    options.cloud.resolve(scene, mix(options.seed ^ 0xC10D))
}
