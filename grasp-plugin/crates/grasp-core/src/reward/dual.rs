//! The dual-arm evaluator: pose pairs → [`DualEvaluation`]s (Eq. 15 with both arms' breakdowns).

use std::sync::Arc;

use nalgebra::Isometry3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::RewardConfig;
use super::arm::{
    ArmModel, ArmScratch, GraspEvaluation, SceneContext, pose_is_finite, scene_context,
};
use super::error::RewardError;
use super::evaluator::robot_for_placement;
use super::exact::{Judge, Judges};
use super::inter_arm::inter_arm_clearance;
use super::options::EvaluatorOptions;
use super::terms::{clearance_score, dual_arm_total};
use crate::robot::Robot;
use crate::scene::Scene;

/// Where the two arms stand.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DualPlacement {
    /// The scene's two placements, in file order; an error unless the scene has exactly two.
    #[default]
    Scene,
    /// These two scene placement indices (arm 0, arm 1).
    Indices([usize; 2]),
    /// Explicit base poses (arm 0, arm 1), ignoring the scene's placements.
    Bases([Isometry3<f64>; 2]),
}

/// The full evaluation of one pose pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DualEvaluation {
    /// `r_dual = w_inter r_inter + min(r_single^0, r_single^1)` (Eq. 15), within
    /// `±RewardConfig::dual_arm_bound()`.
    pub reward: f64,
    /// `r_inter = tanh(d_inter / s_inter)` (−1 when `non_finite`).
    pub r_inter: f64,
    /// `d_inter` (Eq. 13, both arms incl. grippers, m); `None` when `non_finite`.
    pub d_inter: Option<f64>,
    /// Sphere pair attaining `d_inter`: (arm 0 sphere, arm 1 sphere).
    pub inter_pair: Option<(usize, usize)>,
    /// `pose_of_arm[k]` is the index (0 or 1) in the input pair of the pose arm `k` grasps.
    pub pose_of_arm: [usize; 2],
    /// Whether the poses were swapped (`pose_of_arm == [1, 0]`).
    pub swapped: bool,
    /// Sum of the two IK residuals `e_IK` of the chosen assignment.
    pub ik_total: f64,
    /// The same sum for the assignment not chosen; `None` when it was not solved because the
    /// first assignment tried already converged for both arms (see [`DualArmEvaluator`]).
    pub other_ik_total: Option<f64>,
    /// `arms[k]`: arm `k`'s evaluation of its assigned pose (Eq. 14 breakdown and verdicts).
    pub arms: [GraspEvaluation; 2],
    /// `d_inter > 0`.
    pub collision_free_inter: bool,
    /// Both arms feasible and `collision_free_inter`.
    pub feasible: bool,
    /// A pose (or a computed quantity) was not finite: lowest reward `−dual_arm_bound()`, all
    /// verdicts false.
    pub non_finite: bool,
}

impl DualEvaluation {
    /// The evaluation of an unusable pair.
    pub fn worst(config: &RewardConfig) -> Self {
        DualEvaluation {
            reward: -config.dual_arm_bound(),
            r_inter: -1.0,
            d_inter: None,
            inter_pair: None,
            pose_of_arm: [0, 1],
            swapped: false,
            ik_total: f64::MAX,
            other_ik_total: None,
            arms: [
                GraspEvaluation::worst(config),
                GraspEvaluation::worst(config),
            ],
            collision_free_inter: false,
            feasible: false,
            non_finite: true,
        }
    }
}

/// The dual-arm feasibility reward (paper Eq. 15).
///
/// For a pair `(H_0, H_1)` it assigns the poses to the arms by the lower total `e_IK` (the
/// paper's rule), then evaluates each arm at its IK configuration (Eq. 14), the inter-arm
/// clearance over all sphere pairs (Eq. 13) and `w_inter r_inter + min over arms of r_single`.
///
/// **Assignment.** The assignment sending each pose to the nearer base is solved first. If IK
/// converges for both arms (`e_pos ≤ tol_pos`, `e_rot ≤ tol_rot`: 0.1 mm / 0.06° by default), it
/// is kept without solving the other one — the other could only win by less than the
/// convergence tolerance (`e_IK ≤ 2·10⁻⁴` per arm by default), and skipping its two solves,
/// which are the expensive ones when a pose is out of the far arm's reach, halves the cost.
/// Otherwise (or with [`DualArmEvaluator::with_exhaustive_assignment`]) both assignments are
/// solved and the lower total wins; a tie keeps the first one.
///
/// IK is seeded per (seed, arm, pose bits) and the first assignment depends only on geometry, so
/// swapping a pair yields the same assignment of poses to arms and the same reward.
#[derive(Debug, Clone)]
pub struct DualArmEvaluator {
    arms: [ArmModel; 2],
    ctx: Arc<SceneContext>,
    exhaustive: bool,
}

type PairScratch = [ArmScratch; 2];

impl DualArmEvaluator {
    /// An evaluator for `robots[k]` placed by `placement` in `scene`.
    pub fn new(
        robots: [Robot; 2],
        scene: &Scene,
        placement: DualPlacement,
        options: &EvaluatorOptions,
    ) -> Result<Self, RewardError> {
        let bases = Self::bases(scene, placement)?;
        let ctx = scene_context(scene, options)?;
        let [r0, r1] = robots;
        let arms = [
            ArmModel::new(r0, bases[0], options, 1, "arm 0")?,
            ArmModel::new(r1, bases[1], options, 2, "arm 1")?,
        ];
        Ok(Self {
            arms,
            ctx,
            exhaustive: false,
        })
    }

    /// Always solve both assignments (the paper's rule verbatim, at twice the IK cost).
    pub fn with_exhaustive_assignment(mut self, exhaustive: bool) -> Self {
        self.exhaustive = exhaustive;
        self
    }

    /// Like [`DualArmEvaluator::new`] with both robots built from the scene placements' model
    /// names. `placement` must not be [`DualPlacement::Bases`].
    pub fn from_scene(
        scene: &Scene,
        placement: DualPlacement,
        options: &EvaluatorOptions,
    ) -> Result<Self, RewardError> {
        let idx = match placement {
            DualPlacement::Scene => {
                Self::bases(scene, placement)?;
                [0, 1]
            }
            DualPlacement::Indices(i) => i,
            DualPlacement::Bases(_) => {
                return Err(RewardError::UnknownRobot {
                    placement: "<explicit bases>".into(),
                    message: "explicit base poses name no robot model; use DualArmEvaluator::new"
                        .into(),
                });
            }
        };
        Self::bases(scene, DualPlacement::Indices(idx))?;
        let robots = [
            robot_for_placement(&scene.robots()[idx[0]])?,
            robot_for_placement(&scene.robots()[idx[1]])?,
        ];
        Self::new(robots, scene, DualPlacement::Indices(idx), options)
    }

    fn bases(scene: &Scene, placement: DualPlacement) -> Result<[Isometry3<f64>; 2], RewardError> {
        let found = scene.robots().len();
        match placement {
            DualPlacement::Bases(b) => Ok(b),
            DualPlacement::Scene if found == 2 => {
                Ok([scene.robots()[0].base, scene.robots()[1].base])
            }
            DualPlacement::Scene => Err(RewardError::PlacementCount {
                evaluator: "dual-arm",
                expected: 2,
                found,
                hint: "; choose two with DualPlacement::Indices",
            }),
            DualPlacement::Indices([a, b]) => {
                if a == b {
                    return Err(RewardError::SamePlacement(a));
                }
                let get = |i: usize| {
                    scene
                        .robots()
                        .get(i)
                        .map(|r| r.base)
                        .ok_or(RewardError::PlacementIndex { index: i, found })
                };
                Ok([get(a)?, get(b)?])
            }
        }
    }

    fn scratch(&self) -> PairScratch {
        [self.arms[0].scratch(), self.arms[1].scratch()]
    }

    fn evaluate_with(&self, pair: &[Isometry3<f64>; 2], s: &mut PairScratch) -> DualEvaluation {
        let config = &self.ctx.config;
        if !pair.iter().all(pose_is_finite) {
            return DualEvaluation::worst(config);
        }
        // Try first the assignment that sends each pose to the nearer base: it depends on the
        // geometry only, not on the input order, which keeps the result swap-invariant.
        let dist = |a: usize, p: usize| {
            (pair[p].translation.vector - self.arms[a].base.translation.vector).norm()
        };
        let first: [usize; 2] = if dist(0, 0) + dist(1, 1) <= dist(0, 1) + dist(1, 0) {
            [0, 1]
        } else {
            [1, 0]
        };
        let second = [first[1], first[0]];
        // Each (arm, pose) search also picks that arm's configuration by clearance (see
        // `ArmModel::search`); the assignment itself stays the paper's residual rule.
        let [s0, s1] = s;
        let (Some(f0), Some(f1)) = (
            self.arms[0].search(&self.ctx, &pair[first[0]], None, s0),
            self.arms[1].search(&self.ctx, &pair[first[1]], None, s1),
        ) else {
            return DualEvaluation::worst(config);
        };
        let first_total = f0.weighted + f1.weighted;
        let early = !self.exhaustive && f0.converged && f1.converged;
        let (pose_of_arm, choices, ik_total, other_ik_total) = if early {
            (first, [f0, f1], first_total, None)
        } else {
            let (Some(g0), Some(g1)) = (
                self.arms[0].search(&self.ctx, &pair[second[0]], None, s0),
                self.arms[1].search(&self.ctx, &pair[second[1]], None, s1),
            ) else {
                return DualEvaluation::worst(config);
            };
            let second_total = g0.weighted + g1.weighted;
            // Ties keep the geometric first choice (again for swap invariance).
            if second_total < first_total {
                (second, [g0, g1], second_total, Some(first_total))
            } else {
                (first, [f0, f1], first_total, Some(second_total))
            }
        };
        let swapped = pose_of_arm == [1, 0];
        let [c0, c1] = choices;
        let (e0, e1) = (c0.eval, c1.eval);
        // The searches may have left another start's (or the other assignment's) spheres in the
        // scratch buffers; the inter-arm clearance needs the chosen configurations' spheres.
        if e0.non_finite
            || e1.non_finite
            || !self.arms[0].restore_centres(&e0.q, s0)
            || !self.arms[1].restore_centres(&e1.q, s1)
        {
            return DualEvaluation::worst(config);
        }
        let Some((d_inter, inter_pair)) = inter_arm_clearance(
            self.arms[0].centres(s0),
            self.arms[0].radii(),
            self.arms[1].centres(s1),
            self.arms[1].radii(),
        ) else {
            return DualEvaluation::worst(config);
        };
        if !d_inter.is_finite() {
            return DualEvaluation::worst(config);
        }
        let (r_inter, reward) = dual_arm_total(&e0.terms, &e1.terms, d_inter, config);
        debug_assert!((r_inter - clearance_score(d_inter, config.scales.inter)).abs() < 1e-15);
        let collision_free_inter = d_inter > 0.0;
        let feasible = collision_free_inter && e0.verdicts.feasible && e1.verdicts.feasible;
        DualEvaluation {
            reward,
            r_inter,
            d_inter: Some(d_inter),
            inter_pair: Some(inter_pair),
            pose_of_arm,
            swapped,
            ik_total,
            other_ik_total,
            arms: [e0, e1],
            collision_free_inter,
            feasible,
            non_finite: false,
        }
    }

    /// Evaluates a batch of pose pairs, in parallel; output in input order.
    pub fn evaluate(&self, pairs: &[[Isometry3<f64>; 2]]) -> Vec<DualEvaluation> {
        pairs
            .par_iter()
            .map_init(|| self.scratch(), |s, p| self.evaluate_with(p, s))
            .collect()
    }

    /// [`Self::evaluate`] for pairs a run returns, with the final verdicts of each arm
    /// ([`SingleArmEvaluator::evaluate_final`](super::SingleArmEvaluator::evaluate_final)) and
    /// `collision_free_inter` judged on both arms' link hulls and gripper boxes when both have
    /// collision meshes ([`Self::judges`]).
    pub fn evaluate_final(&self, pairs: &[[Isometry3<f64>; 2]]) -> Vec<DualEvaluation> {
        pairs
            .par_iter()
            .map_init(
                || self.scratch(),
                |s, p| {
                    let mut e = self.evaluate_with(p, s);
                    if e.non_finite {
                        return e;
                    }
                    let (v0, p0) = self.arms[0].final_verdicts(&self.ctx, &e.arms[0]);
                    let (v1, p1) = self.arms[1].final_verdicts(&self.ctx, &e.arms[1]);
                    if let (Some(a), Some(b), Some(p0), Some(p1)) =
                        (&self.arms[0].exact, &self.arms[1].exact, &p0, &p1)
                    {
                        e.collision_free_inter = !a.hits_other(p0, b, p1);
                    }
                    e.arms[0].verdicts = v0;
                    e.arms[1].verdicts = v1;
                    e.feasible = e.collision_free_inter && v0.feasible && v1.feasible;
                    e
                },
            )
            .collect()
    }

    /// The judges of each arm's final verdicts, and of `collision_free_inter`.
    pub fn judges(&self) -> [Judges; 2] {
        let inter = if self.arms.iter().all(|a| a.exact.is_some()) {
            Judge::MeshHulls
        } else {
            Judge::Spheres
        };
        self.arms.each_ref().map(|a| Judges {
            inter: Some(inter),
            ..a.judges(&self.ctx)
        })
    }

    /// Evaluates one pair.
    pub fn evaluate_one(&self, pair: &[Isometry3<f64>; 2]) -> DualEvaluation {
        self.evaluate_with(pair, &mut self.scratch())
    }

    /// Only the rewards (Eq. 15) of a batch, in parallel, into `out`.
    pub fn rewards_into(&self, pairs: &[[Isometry3<f64>; 2]], out: &mut [f64]) {
        out.par_iter_mut().zip(pairs.par_iter()).for_each_init(
            || self.scratch(),
            |s, (o, p)| *o = self.evaluate_with(p, s).reward,
        );
    }

    /// Arm `k`'s robot (`k` is 0 or 1; anything else gives arm 1).
    pub fn robot(&self, k: usize) -> &Robot {
        &self.arms[k.min(1)].robot
    }
    /// Arm `k`'s base pose.
    pub fn base(&self, k: usize) -> &Isometry3<f64> {
        &self.arms[k.min(1)].base
    }
    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.ctx.scene
    }
    /// The reward configuration.
    pub fn config(&self) -> &RewardConfig {
        &self.ctx.config
    }
    /// Number of points in the object cloud.
    pub fn cloud_len(&self) -> usize {
        self.ctx.cloud_points
    }
    /// `w_inter + single_arm_bound()`: rewards lie in `[−bound, bound]`.
    pub fn bound(&self) -> f64 {
        self.ctx.config.dual_arm_bound()
    }
}
