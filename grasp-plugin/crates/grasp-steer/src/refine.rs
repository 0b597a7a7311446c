//! Local refinement of near-feasible grasps (paper Sec. IV-B, "O+LR").
//!
//! Late in the reverse diffusion, the steering has put most particles in feasible modes, but
//! some sit a few millimetres from feasibility: a finger grazes a shelf board, a wrist sphere
//! touches the object. Those collisions are local, and a small se(3) move of the grasp fixes
//! them more cheaply than another round of resampling. For every *near-feasible* particle
//! (infeasible, with its worst violation at most [`RefineConfig::near_feasible`]) at an acting
//! level the move
//!
//! 1. evaluates the parent grasp (multi-start IK → configuration `q^a`, verdicts);
//! 2. draws `K` perturbations `H_c = H · Exp(ξ)`, `ξ ~ N(0, diag(σ_t² I₃, σ_R² I₃))` (body
//!    frame, tangent order [translation, rotation]);
//! 3. gets each candidate's configuration by one damped-Jacobian step from `q^a` (Eq. 10),
//!    `Δq = Jᵀ (J Jᵀ + η² I₆)⁻¹ [t_c − t(q^a); Log(R_c R(q^a)ᵀ)]`, clamped to the joint limits,
//!    which costs one FK+Jacobian instead of a full IK;
//! 4. screens the candidates at that configuration by their local clearances (worst
//!    penetration first, then the weighted env/object/self clearance terms of Eq. 14);
//! 5. puts the best [`RefineConfig::hard_checks`] through the hard checks — the evaluator's own
//!    full evaluation of the candidate pose (reachable, collision-free) — and rejects every
//!    candidate that breaks a verdict the parent satisfied or does not lower the parent's worst
//!    violation;
//! 6. keeps the best surviving candidate (feasible first, then the smaller violation, then the
//!    higher reward), or leaves the particle alone.
//!
//! **Why the hard check is a cold evaluation.** The potential and the final metrics evaluate a
//! pose with [`SingleArmEvaluator::evaluate_one`] (IK seeded by the pose bits, no warm start).
//! Judging a candidate by a warm-started IK instead could accept a pose whose feasibility the
//! pipeline would not reproduce; judging it by the same call makes "never made infeasible" a
//! statement about the numbers the rest of the pipeline sees.
//!
//! **Feasible particles** are left alone by default (the paper: refinement "leaves the
//! top-ranked grasps untouched"); with [`RefineConfig::refine_feasible`] they may move, but only
//! to feasible candidates with a higher reward.
//!
//! **Dual arm.** The pair is evaluated with the [`DualArmEvaluator`] (assignment of poses to arms
//! included); only the arms whose own verdicts fail are perturbed (both when only the inter-arm
//! clearance fails). Screening uses two per-arm [`SingleArmEvaluator`]s built from the dual
//! evaluator's robots, bases and reward config plus the inter-arm clearance; the hard check is
//! the dual evaluator itself. The screening evaluators use the default cloud options (the scene's
//! cloud, or 2,048 surface samples seeded 0): when the dual evaluator was built with another
//! cloud source only the ranking of candidates can differ, never the hard check.
//!
//! **Levels.** The engine calls a rejuvenator only after a resampling, and never after the last
//! event at level 0, so [`RefineConfig::levels`] acts only where the schedule resamples. To refine
//! the final population at level 0 (the paper's last LR level), call
//! [`LocalRefinement::refine`] on the output.
//!
//! **Determinism.** One `u64` is drawn from the move's rng per particle, in index order, whether
//! or not the particle is refined; each particle's candidates come from its own seeded `StdRng`,
//! and the evaluator's IK is seeded by the pose, so the result is the same for a seed whatever
//! the thread count.

use std::cmp::Ordering;
use std::sync::Arc;

use manifolds::{LieGroup, SE3};
use nalgebra::{Isometry3, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use smc_core::{MoveContext, Rejuvenator};

use grasp_core::reward::inter_arm::inter_arm_clearance;
use grasp_core::reward::{
    ArmPlacement, DualArmEvaluator, DualEvaluation, EvaluatorOptions, GraspEvaluation, RewardError,
    SingleArmEvaluator, Verdicts,
};
use grasp_core::robot::IkConfig;
use grasp_priors::{GraspGenState, ObjectFrame};

/// Settings of the local refinement. Missing keys take the single-arm defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RefineConfig {
    /// Engine levels (reached after a reverse step) at which the move acts. Single-arm default
    /// `[1, 0]`, dual-arm `[2, 1, 0]`: the paper's `𝒯_LR = {8, 9}` of 10 and `{223, 224, 225}` of
    /// 225 count reverse steps forward, and the last two (three) steps reach levels 1, 0
    /// (2, 1, 0). Level 0 is reached only through [`LocalRefinement::refine`] (see module docs).
    pub levels: Vec<usize>,
    /// Neighbourhood size `K`: candidates drawn per particle. Default 16: enough that a few
    /// candidates point away from a collision on any side, and cheap, since screening costs one
    /// FK+Jacobian and one sphere query per candidate.
    pub neighbours: usize,
    /// Standard deviation of the translational perturbation (m). Default 0.01: the penetrations
    /// worth fixing are a few millimetres; much larger moves leave the grasp the prior chose.
    pub sigma_trans: f64,
    /// Standard deviation of the rotational perturbation (rad). Default 0.05 (≈ 3°): at a hand
    /// length of ~0.1 m it moves the fingertips by ~5 mm, the same order as `sigma_trans`.
    pub sigma_rot: f64,
    /// A particle is near-feasible when it is infeasible and its worst violation (deepest
    /// penetration, or IK error beyond the reach thresholds, in m; rotation converted with the
    /// IK weights `w_rot / w_pos`) is at most this. Default 0.02 m: twice `sigma_trans`, the
    /// depth a neighbourhood of that size can still clear.
    pub near_feasible: f64,
    /// Damping `η` of the damped-Jacobian update (Eq. 10). Default 0.05, the IK solver's
    /// default: well conditioned near singular wrists, nearly Gauss–Newton for centimetre moves.
    pub damping: f64,
    /// How many of the best screened candidates get the hard check (a full evaluation each).
    /// Default 3: the paper checks the best one; a few more recover particles whose best local
    /// candidate fails the global IK, at one IK solve each.
    pub hard_checks: usize,
    /// Also refine feasible particles, only ever to feasible candidates with a higher reward.
    /// Default false, as in the paper.
    pub refine_feasible: bool,
}

impl Default for RefineConfig {
    /// [`RefineConfig::single_arm`].
    fn default() -> Self {
        Self::single_arm()
    }
}

impl RefineConfig {
    /// Defaults for the single-arm prior (`T = 10`): acts at levels 1 and 0.
    pub fn single_arm() -> Self {
        RefineConfig {
            levels: vec![1, 0],
            neighbours: 16,
            sigma_trans: 0.01,
            sigma_rot: 0.05,
            near_feasible: 0.02,
            damping: 0.05,
            hard_checks: 3,
            refine_feasible: false,
        }
    }

    /// Defaults for the dual-arm prior (`T = 225`): acts at levels 2, 1 and 0.
    pub fn dual_arm() -> Self {
        RefineConfig {
            levels: vec![2, 1, 0],
            ..Self::single_arm()
        }
    }

    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), RefineError> {
        let bad = |field, expected, value: String| {
            Err(RefineError::Config {
                field,
                expected,
                value,
            })
        };
        if self.neighbours == 0 {
            return bad("neighbours", "at least 1", "0".into());
        }
        if self.hard_checks == 0 {
            return bad("hard_checks", "at least 1", "0".into());
        }
        for (field, v) in [
            ("sigma_trans", self.sigma_trans),
            ("sigma_rot", self.sigma_rot),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, "finite and non-negative", v.to_string());
            }
        }
        if self.sigma_trans == 0.0 && self.sigma_rot == 0.0 {
            return bad("sigma_trans", "positive when sigma_rot is 0", "0".into());
        }
        if !(self.near_feasible.is_finite() && self.near_feasible >= 0.0) {
            return bad(
                "near_feasible",
                "finite and non-negative",
                self.near_feasible.to_string(),
            );
        }
        if !(self.damping.is_finite() && self.damping > 0.0) {
            return bad("damping", "positive and finite", self.damping.to_string());
        }
        Ok(())
    }
}

/// Why a refinement could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RefineError {
    /// A configuration value is unusable.
    #[error("refine config: {field} must be {expected}, got {value}")]
    Config {
        /// The field.
        field: &'static str,
        /// What was required.
        expected: &'static str,
        /// What was there.
        value: String,
    },
    /// The per-arm screening evaluators of the dual-arm refinement could not be built.
    #[error("refine: building the per-arm screening evaluator failed: {0}")]
    Screen(RewardError),
}

/// What one refinement pass did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RefineStats {
    /// Particles looked at.
    pub particles: usize,
    /// Of those, the ones refinement tried to improve (near-feasible, plus feasible ones with
    /// [`RefineConfig::refine_feasible`]).
    pub attempted: usize,
    /// Particles whose state was replaced by a better candidate.
    pub moved: usize,
    /// Moved particles that were infeasible and became feasible.
    pub made_feasible: usize,
}

impl RefineStats {
    fn add(self, o: RefineStats) -> RefineStats {
        RefineStats {
            particles: self.particles + o.particles,
            attempted: self.attempted + o.attempted,
            moved: self.moved + o.moved,
            made_feasible: self.made_feasible + o.made_feasible,
        }
    }
}

/// The single-arm embodiment of [`LocalRefinement`]: the evaluator and the chart's frame.
#[derive(Debug, Clone)]
pub struct SingleArm {
    evaluator: Arc<SingleArmEvaluator>,
    frame: ObjectFrame,
}

/// The dual-arm embodiment of [`LocalRefinement`]: the evaluator and two per-arm screening
/// evaluators.
#[derive(Debug, Clone)]
pub struct DualArm {
    evaluator: Arc<DualArmEvaluator>,
    screens: [SingleArmEvaluator; 2],
}

/// The local refinement move for one embodiment `K` ([`SingleArm`] or [`DualArm`]); an
/// [`smc_core::Rejuvenator`] acting on every near-feasible particle at the configured levels.
#[derive(Debug, Clone)]
pub struct LocalRefinement<K> {
    kind: K,
    config: RefineConfig,
}

impl<K> LocalRefinement<K> {
    /// The configuration.
    pub fn config(&self) -> &RefineConfig {
        &self.config
    }

    /// Whether the move acts at `level` when the engine calls it.
    pub fn acts_at(&self, level: usize) -> bool {
        self.config.levels.contains(&level)
    }
}

/// The worst violation of one arm's evaluation in metres (0 when every clearance is
/// non-negative and the IK error is within the reach thresholds; `+∞` for an unusable pose).
fn arm_violation(e: &GraspEvaluation, ik: &IkConfig) -> f64 {
    let Some(m) = e.measures.as_ref().filter(|_| !e.non_finite) else {
        return f64::INFINITY;
    };
    // Rotation error counts like translation at the IK's own exchange rate (1 rad ≙ 10 cm by
    // default), so one threshold serves both.
    let rot_to_m = if ik.w_pos > 0.0 {
        ik.w_rot / ik.w_pos
    } else {
        0.0
    };
    [
        m.d_env.map_or(0.0, |d| -d),
        -m.d_obj_min,
        m.d_self.map_or(0.0, |d| -d),
        m.e_pos - ik.reach_pos,
        (m.e_rot - ik.reach_rot) * rot_to_m,
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// Penetration depth only (the clearances, not the IK error): what a one-step Jacobian
/// configuration can be screened on.
fn clearance_violation(e: &GraspEvaluation) -> f64 {
    let Some(m) = e.measures.as_ref().filter(|_| !e.non_finite) else {
        return f64::INFINITY;
    };
    [
        m.d_env.map_or(0.0, |d| -d),
        -m.d_obj_min,
        m.d_self.map_or(0.0, |d| -d),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// The local objective: the weighted clearance terms of Eq. 14 (no IK term: a one-step
/// configuration's residual says little about the pose's reachability).
fn local_score(e: &GraspEvaluation, ev: &SingleArmEvaluator) -> f64 {
    let w = &ev.config().weights;
    w.env * e.terms.env + w.obj * e.terms.obj + w.self_ * e.terms.self_
}

/// Whether `c` keeps every verdict `p` satisfied.
fn keeps_verdicts(p: &Verdicts, c: &Verdicts) -> bool {
    (!p.reachable || c.reachable)
        && (!p.collision_free_env || c.collision_free_env)
        && (!p.collision_free_self || c.collision_free_self)
        && (!p.collision_free_object || c.collision_free_object)
        && (!p.feasible || c.feasible)
}

/// One damped-Jacobian update (paper Eq. 10), owned by the robot module.
pub use grasp_core::robot::dls::damped_jacobian_step;

/// `pose · Exp(ξ)` with `ξ ~ N(0, diag(σ_t² I₃, σ_R² I₃))`.
fn perturb_pose(pose: &SE3, sigma_t: f64, sigma_r: f64, rng: &mut StdRng) -> SE3 {
    let xi = Vector6::from_fn(|d, _| {
        let z: f64 = StandardNormal.sample(rng);
        z * if d < 3 { sigma_t } else { sigma_r }
    });
    pose.compose(&SE3::exp(&xi))
}

/// Per-particle seeds, one per particle in index order, so that the draws of one particle do not
/// depend on the others (nor on which of them get refined).
fn particle_seeds(n: usize, rng: &mut dyn Rng) -> Vec<u64> {
    (0..n).map(|_| rng.next_u64()).collect()
}

/// Refines every particle in parallel, each with its own seed from [`particle_seeds`].
fn refine_all<S: Send>(
    states: &mut [S],
    rng: &mut dyn Rng,
    one: impl Fn(&mut S, u64) -> RefineStats + Sync,
) -> RefineStats {
    let seeds = particle_seeds(states.len(), rng);
    states
        .par_iter_mut()
        .zip(seeds.par_iter())
        .map(|(s, &seed)| one(s, seed))
        .reduce(RefineStats::default, RefineStats::add)
}

/// Ranks screened candidates: smaller local penetration first, then higher local score, then
/// draw order (a total order, so sorting is deterministic).
fn screen_order(a: &(usize, f64, f64), b: &(usize, f64, f64)) -> Ordering {
    a.1.total_cmp(&b.1)
        .then(b.2.total_cmp(&a.2))
        .then(a.0.cmp(&b.0))
}

/// How a hard-checked candidate compares: feasible first, smaller violation, higher reward.
fn better(a: (bool, f64, f64), b: (bool, f64, f64)) -> bool {
    match (a.0, b.0) {
        (true, false) => true,
        (false, true) => false,
        _ => a.1 < b.1 || (a.1 == b.1 && a.2 > b.2),
    }
}

impl LocalRefinement<SingleArm> {
    /// Refinement of single-arm grasps scored by `evaluator`; `frame` (the prior's
    /// [`ObjectFrame`]) re-encodes moved poses into the chart. Fails on a bad config.
    pub fn single(
        evaluator: Arc<SingleArmEvaluator>,
        frame: ObjectFrame,
        config: RefineConfig,
    ) -> Result<Self, RefineError> {
        config.validate()?;
        if !(frame.kappa.is_finite() && frame.kappa > 0.0) {
            return Err(RefineError::Config {
                field: "frame.kappa",
                expected: "positive and finite",
                value: frame.kappa.to_string(),
            });
        }
        Ok(LocalRefinement {
            kind: SingleArm { evaluator, frame },
            config,
        })
    }

    /// Refines every eligible particle of `states`, whatever the level (in parallel; the result
    /// depends only on the states and the rng). Moved states get `pose` and `chart` in sync.
    pub fn refine(&self, states: &mut [GraspGenState], rng: &mut dyn Rng) -> RefineStats {
        refine_all(states, rng, |s, seed| self.refine_one(s, seed))
    }

    /// The refined pose of one grasp, with its evaluation, or `None` when the grasp is not
    /// eligible or no candidate passed the hard checks. Exposed for inspection and tests.
    pub fn refine_pose(&self, pose: &SE3, seed: u64) -> Option<(SE3, GraspEvaluation)> {
        let parent = self.kind.evaluator.evaluate_one(&pose.to_isometry());
        if !self.eligible(&parent) {
            return None;
        }
        self.improve(pose, &parent, seed)
    }

    /// Steps 2–6 of the module docs for an eligible parent.
    fn improve(
        &self,
        pose: &SE3,
        parent: &GraspEvaluation,
        seed: u64,
    ) -> Option<(SE3, GraspEvaluation)> {
        let ev = &*self.kind.evaluator;
        let ik = ev.ik_config();
        let v_parent = arm_violation(parent, ik);
        let mut rng = StdRng::seed_from_u64(seed);
        let c = &self.config;
        let candidates: Vec<SE3> = (0..c.neighbours)
            .map(|_| perturb_pose(pose, c.sigma_trans, c.sigma_rot, &mut rng))
            .collect();
        let mut screened: Vec<(usize, f64, f64)> = candidates
            .iter()
            .enumerate()
            .filter_map(|(i, cand)| {
                let iso = cand.to_isometry();
                let q = damped_jacobian_step(ev.robot(), ev.base(), &parent.q, &iso, c.damping)?;
                let e = ev.evaluate_at(&iso, &q).ok()?;
                (!e.non_finite).then(|| (i, clearance_violation(&e), local_score(&e, ev)))
            })
            .collect();
        screened.sort_by(screen_order);
        let mut best: Option<(SE3, GraspEvaluation, (bool, f64, f64))> = None;
        for &(i, _, _) in screened.iter().take(c.hard_checks) {
            let e = ev.evaluate_one(&candidates[i].to_isometry());
            if e.non_finite || !keeps_verdicts(&parent.verdicts, &e.verdicts) {
                continue;
            }
            let v = arm_violation(&e, ik);
            let improves = if parent.verdicts.feasible {
                e.verdicts.feasible && e.reward > parent.reward
            } else {
                e.verdicts.feasible || v < v_parent
            };
            let key = (e.verdicts.feasible, v, e.reward);
            if improves && best.as_ref().is_none_or(|b| better(key, b.2)) {
                best = Some((candidates[i], e, key));
            }
        }
        best.map(|(p, e, _)| (p, e))
    }

    fn refine_one(&self, state: &mut GraspGenState, seed: u64) -> RefineStats {
        let mut stats = RefineStats {
            particles: 1,
            ..RefineStats::default()
        };
        let parent = self.kind.evaluator.evaluate_one(&state.pose.to_isometry());
        if !self.eligible(&parent) {
            return stats;
        }
        stats.attempted = 1;
        if let Some((pose, e)) = self.improve(&state.pose, &parent, seed) {
            stats.moved = 1;
            stats.made_feasible = usize::from(e.verdicts.feasible && !parent.verdicts.feasible);
            state.chart = self.kind.frame.encode(&pose);
            state.pose = pose;
        }
        stats
    }

    fn eligible(&self, e: &GraspEvaluation) -> bool {
        !e.non_finite
            && if e.verdicts.feasible {
                self.config.refine_feasible
            } else {
                arm_violation(e, self.kind.evaluator.ik_config()) <= self.config.near_feasible
            }
    }
}

/// The worst violation of a pair (both arms and the inter-arm clearance), in metres.
fn dual_violation(e: &DualEvaluation, iks: [&IkConfig; 2]) -> f64 {
    if e.non_finite {
        return f64::INFINITY;
    }
    let inter = e.d_inter.map_or(f64::INFINITY, |d| -d);
    arm_violation(&e.arms[0], iks[0])
        .max(arm_violation(&e.arms[1], iks[1]))
        .max(inter)
        .max(0.0)
}

/// Whether `c` keeps every verdict `p` satisfied, arm by arm (arms are physical, so a change of
/// assignment does not matter) and for the inter-arm clearance.
fn keeps_dual(p: &DualEvaluation, c: &DualEvaluation) -> bool {
    (0..2).all(|k| keeps_verdicts(&p.arms[k].verdicts, &c.arms[k].verdicts))
        && (!p.collision_free_inter || c.collision_free_inter)
        && (!p.feasible || c.feasible)
}

impl LocalRefinement<DualArm> {
    /// Refinement of dual-arm grasp pairs scored by `evaluator`. Builds the two per-arm
    /// screening evaluators (see module docs); fails on a bad config or if they cannot be built.
    pub fn dual(
        evaluator: Arc<DualArmEvaluator>,
        config: RefineConfig,
    ) -> Result<Self, RefineError> {
        config.validate()?;
        let options = EvaluatorOptions {
            reward: *evaluator.config(),
            ..EvaluatorOptions::default()
        };
        let screen = |k: usize| {
            SingleArmEvaluator::new(
                evaluator.robot(k).clone(),
                evaluator.scene(),
                ArmPlacement::Base(*evaluator.base(k)),
                &options,
            )
            .map_err(RefineError::Screen)
        };
        let screens = [screen(0)?, screen(1)?];
        Ok(LocalRefinement {
            kind: DualArm { evaluator, screens },
            config,
        })
    }

    /// Refines every eligible pair of `states`, whatever the level (in parallel; the result
    /// depends only on the states and the rng).
    pub fn refine(&self, states: &mut [[SE3; 2]], rng: &mut dyn Rng) -> RefineStats {
        refine_all(states, rng, |s, seed| self.refine_one(s, seed))
    }

    /// The refined pair with its evaluation, or `None` when the pair is not eligible or no
    /// candidate passed the hard checks.
    pub fn refine_pair(&self, pair: &[SE3; 2], seed: u64) -> Option<([SE3; 2], DualEvaluation)> {
        let parent = self
            .kind
            .evaluator
            .evaluate_one(&pair.map(|p| p.to_isometry()));
        if !self.eligible(&parent) {
            return None;
        }
        self.improve(pair, &parent, seed)
    }

    fn iks(&self) -> [&IkConfig; 2] {
        [
            self.kind.screens[0].ik_config(),
            self.kind.screens[1].ik_config(),
        ]
    }

    fn eligible(&self, e: &DualEvaluation) -> bool {
        !e.non_finite
            && if e.feasible {
                self.config.refine_feasible
            } else {
                dual_violation(e, self.iks()) <= self.config.near_feasible
            }
    }

    /// Local screen of a candidate pair: (penetration, local score), or `None` if unusable.
    fn screen(&self, poses: &[Isometry3<f64>; 2], qs: &[Vec<f64>; 2]) -> Option<(f64, f64)> {
        let mut viol = 0.0_f64;
        let mut score = 0.0;
        let mut centres: [Vec<Vector3<f64>>; 2] = [Vec::new(), Vec::new()];
        for k in 0..2 {
            let ev = &self.kind.screens[k];
            let e = ev.evaluate_at(&poses[k], &qs[k]).ok()?;
            if e.non_finite {
                return None;
            }
            viol = viol.max(clearance_violation(&e));
            score += local_score(&e, ev);
            centres[k] = ev
                .robot()
                .sphere_centres(ev.base(), &qs[k], ev.gripper_opening())
                .ok()?
                .into_iter()
                .map(|p| p.coords)
                .collect();
        }
        let radii = [
            self.kind.screens[0].robot().sphere_radii(),
            self.kind.screens[1].robot().sphere_radii(),
        ];
        let (d_inter, _) = inter_arm_clearance(&centres[0], &radii[0], &centres[1], &radii[1])?;
        let cfg = self.kind.evaluator.config();
        score += cfg.weights.inter * (d_inter / cfg.scales.inter).tanh();
        Some((viol.max(-d_inter), score))
    }

    fn improve(
        &self,
        pair: &[SE3; 2],
        parent: &DualEvaluation,
        seed: u64,
    ) -> Option<([SE3; 2], DualEvaluation)> {
        let c = &self.config;
        let v_parent = dual_violation(parent, self.iks());
        // Perturb only the arms that fail on their own: the other arm's grasp is already fine and
        // moving it could only cost. When only the inter-arm clearance fails, both may move.
        let arm_ok = [
            parent.arms[0].verdicts.feasible,
            parent.arms[1].verdicts.feasible,
        ];
        let moves: [bool; 2] = if arm_ok[0] && arm_ok[1] {
            [true, true]
        } else {
            [!arm_ok[0], !arm_ok[1]]
        };
        let mut rng = StdRng::seed_from_u64(seed);
        // `pair[pose_of_arm[k]]` is the pose arm k holds.
        let candidates: Vec<[SE3; 2]> = (0..c.neighbours)
            .map(|_| {
                let mut cand = *pair;
                for (k, &moved) in moves.iter().enumerate() {
                    if moved {
                        let i = parent.pose_of_arm[k];
                        cand[i] = perturb_pose(&pair[i], c.sigma_trans, c.sigma_rot, &mut rng);
                    }
                }
                cand
            })
            .collect();
        let mut screened: Vec<(usize, f64, f64)> = candidates
            .iter()
            .enumerate()
            .filter_map(|(i, cand)| {
                let poses: [Isometry3<f64>; 2] =
                    std::array::from_fn(|k| cand[parent.pose_of_arm[k]].to_isometry());
                let mut qs: [Vec<f64>; 2] = [parent.arms[0].q.clone(), parent.arms[1].q.clone()];
                for k in 0..2 {
                    if moves[k] {
                        let ev = &self.kind.screens[k];
                        qs[k] = damped_jacobian_step(
                            ev.robot(),
                            ev.base(),
                            &qs[k],
                            &poses[k],
                            c.damping,
                        )?;
                    }
                }
                let (v, s) = self.screen(&poses, &qs)?;
                Some((i, v, s))
            })
            .collect();
        screened.sort_by(screen_order);
        // The best pair so far, its evaluation and its ranking key.
        type Best = ([SE3; 2], DualEvaluation, (bool, f64, f64));
        let mut best: Option<Best> = None;
        for &(i, _, _) in screened.iter().take(c.hard_checks) {
            let e = self
                .kind
                .evaluator
                .evaluate_one(&candidates[i].map(|p| p.to_isometry()));
            if e.non_finite || !keeps_dual(parent, &e) {
                continue;
            }
            let v = dual_violation(&e, self.iks());
            let improves = if parent.feasible {
                e.feasible && e.reward > parent.reward
            } else {
                e.feasible || v < v_parent
            };
            let key = (e.feasible, v, e.reward);
            if improves && best.as_ref().is_none_or(|b| better(key, b.2)) {
                best = Some((candidates[i], e, key));
            }
        }
        best.map(|(p, e, _)| (p, e))
    }

    fn refine_one(&self, pair: &mut [SE3; 2], seed: u64) -> RefineStats {
        let mut stats = RefineStats {
            particles: 1,
            ..RefineStats::default()
        };
        let parent = self
            .kind
            .evaluator
            .evaluate_one(&pair.map(|p| p.to_isometry()));
        if !self.eligible(&parent) {
            return stats;
        }
        stats.attempted = 1;
        if let Some((cand, e)) = self.improve(pair, &parent, seed) {
            stats.moved = 1;
            stats.made_feasible = usize::from(e.feasible && !parent.feasible);
            *pair = cand;
        }
        stats
    }
}

impl Rejuvenator<GraspGenState> for LocalRefinement<SingleArm> {
    /// Refines every eligible particle (duplicates or not) when `ctx.level` is an acting level.
    fn rejuvenate(
        &self,
        ctx: &MoveContext,
        states: &mut [GraspGenState],
        _: &[bool],
        rng: &mut dyn Rng,
    ) {
        if self.acts_at(ctx.level) {
            self.refine(states, rng);
        }
    }
}

impl Rejuvenator<[SE3; 2]> for LocalRefinement<DualArm> {
    /// Refines every eligible pair (duplicates or not) when `ctx.level` is an acting level.
    fn rejuvenate(
        &self,
        ctx: &MoveContext,
        states: &mut [[SE3; 2]],
        _: &[bool],
        rng: &mut dyn Rng,
    ) {
        if self.acts_at(ctx.level) {
            self.refine(states, rng);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests;
