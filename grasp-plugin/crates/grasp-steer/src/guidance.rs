//! The gradient-guidance baseline (paper Sec. V-A, Eqs. 16–17).
//!
//! After every reverse step, each particle is nudged along `−s ∇f`, where `f` is a smooth cost
//! evaluated at the particle's Tweedie estimate `Ĥ_0`:
//!
//! * **single arm** (the baseline of `arm_aware`, augmented as in the paper):
//!   `f(H) = w_IK ρ_δ(e(H, q*)) + w_env c(d_env) + w_obj c(d_obj) + w_self c(d_self)` with
//!   `c(d) = softplus_β(m − d)` (zero well clear of the margin `m`, ≈ `m − d` in collision) and
//!   `ρ_δ(r) = √(r² + δ²) − δ`, `δ = 1/β`, a smooth (pseudo-Huber) IK residual
//!   `r² = (w_pos e_pos)² + (w_rot e_rot)²` whose gradient has unit scale far from the target;
//! * **dual arm**: `F = f^0 + f^1 + λ_inter f_inter` with `f_inter = c(softmin_β d_ij)`, the
//!   log-sum-exp soft minimum over all sphere pairs of the two arms, and the pair of IK
//!   solutions `(q^{0⋆}, q^{1⋆})` — and the assignment of poses to arms — chosen jointly to
//!   minimise `F` over small per-arm solution sets (Eq. 16).
//!
//! **The gradient** is taken by central finite differences in the 6-d (12-d) body tangent space
//! of the pose(s), `H ⊕ h e_i = H · Exp(h e_i)`. The IK solution is not differentiable (it
//! switches starts and branches), so around `Ĥ_0` the configuration follows the damped
//! pseudo-inverse linearisation `q(H') = q* + J⁺ (e(H', q*) − e(Ĥ_0, q*))` (the Jacobian of
//! Eq. 10 at `q*`, `J⁺ = Jᵀ(JJᵀ + η²I)⁻¹`), and the IK residual is taken at fixed `q*`, which by
//! the envelope theorem has the same first-order change as the optimal residual. The FD gradient
//! of this local cost is therefore exactly the chain rule of Eq. 17, `∇_H f + λ (J⁺)ᵀ ∇_q f_inter`,
//! without differentiating the SDFs, the k-d tree queries or the min/BottomKMean reductions by
//! hand. Cost: 12 (24 dual) local-cost evaluations, each one FK + sphere placement + scene and
//! cloud queries, plus the IK at `Ĥ_0` — honest and simple, and about as expensive as a dozen
//! reward evaluations without IK.
//!
//! **The move.** The tangent step `δ = −s g` (clipped to [`GuidanceConfig::max_move`]) is
//! chained back to the diffusion state to first order, treating `∂Ĥ_0/∂x` as the identity of
//! each prior's chart (the usual guidance approximation; the scale absorbs the rest):
//! single arm, the chart `[κ(t − c), Log(R)/π]` moves by `[κ R̂ δ_ρ, Jr⁻¹(Log R̂) δ_φ / π]`;
//! dual arm, each pose moves `t += R̂ δ_ρ`, `R ← Exp(R̂ δ_φ) R` (the prior's own world-frame
//! translation / left rotation chart).
//!
//! **Levels.** `step(t, …)` takes states from level `t` to `t − 1`; guidance then acts if
//! `t − 1` is in [`GuidanceConfig::levels`] (all levels by default), with the Tweedie estimate
//! at level `t − 1`.
//!
//! **Determinism.** Guidance draws no random numbers: IK starts are seeded from the pose bits
//! (single arm) or are a fixed set drawn once from [`GuidanceConfig::seed`] (dual arm), so a
//! guided run is exactly as deterministic as the prior.

use std::f64::consts::PI;
use std::sync::Arc;

use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{Isometry3, Matrix6xX, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use smc_core::Prior;

use grasp_core::reward::{
    ArmPlacement, DualArmEvaluator, EvaluatorOptions, RewardError, SingleArmEvaluator,
};
use grasp_core::robot::IkConfig;
use grasp_core::robot::dls::{damped_normal, pose_residual};
use grasp_priors::{GraspGenState, ObjectFrame};

/// Settings of the gradient guidance. Missing keys take the defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceConfig {
    /// Guidance scale `s`: a guided step moves the tangent by `−s ∇f`. Default 0.005: the
    /// clearance and IK costs have gradients of order 1 per metre, so one step moves ≈ 5 mm.
    pub scale: f64,
    /// Central finite-difference step in the body tangent space (m for translation, rad for
    /// rotation). Default 1e-3: small against the softplus width (1 cm) yet far above rounding.
    pub fd_step: f64,
    /// Softplus sharpness `β` (1/m) of the clearance costs, also `1/δ` of the IK pseudo-Huber.
    /// Default 100: the cost bends over ≈ 1 cm.
    pub sharpness: f64,
    /// Safety margin `m` (m): clearances below it start to cost. Default 0.01.
    pub margin: f64,
    /// Levels reached after a reverse step at which guidance acts; `None` (default): every one.
    pub levels: Option<Vec<usize>>,
    /// Weight of the IK residual cost. Default 1.
    pub w_ik: f64,
    /// Weight of the arm–environment clearance cost. Default 1.
    pub w_env: f64,
    /// Weight of the arm–object clearance cost. Default 1.
    pub w_obj: f64,
    /// Weight of the self-collision clearance cost. Default 0.5 (as in the reward).
    pub w_self: f64,
    /// `λ_inter`, weight of the inter-arm cost (dual arm). Default 1.
    pub w_inter: f64,
    /// Size of each per-arm IK solution set in the dual-arm joint selection: single-start
    /// solves from the home configuration, mid-range, then fixed random starts. Default 3.
    pub ik_candidates: usize,
    /// Damping `η` of the pseudo-inverse linearisation. Default 0.05 (the IK solver's).
    pub damping: f64,
    /// Largest norm of one guided tangent move (m and rad together). Default 0.02: a steep
    /// cost must not throw a particle out of the prior's support in one step.
    pub max_move: f64,
    /// Seed of the dual-arm random IK starts. Default 0.
    pub seed: u64,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        GuidanceConfig {
            scale: 0.005,
            fd_step: 1e-3,
            sharpness: 100.0,
            margin: 0.01,
            levels: None,
            w_ik: 1.0,
            w_env: 1.0,
            w_obj: 1.0,
            w_self: 0.5,
            w_inter: 1.0,
            ik_candidates: 3,
            damping: 0.05,
            max_move: 0.02,
            seed: 0,
        }
    }
}

impl GuidanceConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        let bad = |field, expected, value: f64| {
            Err(GuidanceError::Config {
                field,
                expected,
                value: value.to_string(),
            })
        };
        for (field, v) in [
            ("scale", self.scale),
            ("w_ik", self.w_ik),
            ("w_env", self.w_env),
            ("w_obj", self.w_obj),
            ("w_self", self.w_self),
            ("w_inter", self.w_inter),
            ("margin", self.margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, "finite and non-negative", v);
            }
        }
        for (field, v) in [
            ("fd_step", self.fd_step),
            ("sharpness", self.sharpness),
            ("damping", self.damping),
            ("max_move", self.max_move),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, "positive and finite", v);
            }
        }
        if self.ik_candidates == 0 {
            return bad("ik_candidates", "at least 1", 0.0);
        }
        Ok(())
    }

    /// Whether guidance acts after the step that reaches `level`.
    pub fn acts_at(&self, level: usize) -> bool {
        self.levels.as_ref().is_none_or(|l| l.contains(&level))
    }
}

/// Why guidance could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    /// A configuration value is unusable.
    #[error("guidance config: {field} must be {expected}, got {value}")]
    Config {
        /// The field.
        field: &'static str,
        /// What was required.
        expected: &'static str,
        /// What was there.
        value: String,
    },
    /// The per-arm evaluators of the dual-arm cost could not be built.
    #[error("guidance: building the per-arm evaluator failed: {0}")]
    Arm(RewardError),
}

/// A smooth cost on denoised states whose descent direction nudges the diffusion.
pub trait GuidanceCost<S>: Send + Sync {
    /// The configuration.
    fn config(&self) -> &GuidanceConfig;
    /// Moves `state` along `−scale ∇f`, the gradient taken at its Tweedie estimate `tweedie`.
    /// Leaves `state` alone when the cost or its gradient is not finite.
    fn guide(&self, tweedie: &S, state: &mut S);
}

/// `softplus_β(x) = ln(1 + e^{βx}) / β`, overflow-free.
pub fn softplus(x: f64, beta: f64) -> f64 {
    let z = beta * x;
    if z > 30.0 { x } else { z.exp().ln_1p() / beta }
}

/// The log-sum-exp soft minimum `−ln Σ exp(−β d_i) / β` (≤ min d), stable for any `β > 0`;
/// `+∞` for an empty input.
pub fn soft_min(ds: impl Iterator<Item = f64> + Clone, beta: f64) -> f64 {
    let m = ds.clone().fold(f64::INFINITY, f64::min);
    if !m.is_finite() {
        return m;
    }
    let s: f64 = ds.map(|d| (-beta * (d - m)).exp()).sum();
    m - s.ln() / beta
}

/// Central finite-difference gradient of `f` at `pose` in the body tangent space
/// (`pose · Exp(h e_i)`, order [translation, rotation]); `None` if any value is not finite.
pub fn tangent_gradient(
    pose: &SE3,
    h: f64,
    f: impl Fn(&SE3) -> Option<f64>,
) -> Option<Vector6<f64>> {
    let mut g = Vector6::zeros();
    for i in 0..6 {
        let mut e = Vector6::zeros();
        e[i] = h;
        let plus = f(&pose.compose(&SE3::exp(&e)))?;
        let minus = f(&pose.compose(&SE3::exp(&-e)))?;
        g[i] = (plus - minus) / (2.0 * h);
    }
    g.iter().all(|v| v.is_finite()).then_some(g)
}

/// The linearised IK map of one arm around an anchor configuration `q*` (module docs).
#[derive(Debug, Clone)]
struct LinearIk {
    q: Vec<f64>,
    tool: Isometry3<f64>,
    /// `J⁺ = Jᵀ (J Jᵀ + η² I)⁻¹`, n × 6.
    pinv: nalgebra::MatrixXx6<f64>,
    e0: Vector6<f64>,
}

impl LinearIk {
    fn new(
        ev: &SingleArmEvaluator,
        q: &[f64],
        anchor: &Isometry3<f64>,
        damping: f64,
    ) -> Option<Self> {
        let (tool, j): (Isometry3<f64>, Matrix6xX<f64>) =
            ev.robot().fk_tool_jacobian(ev.base(), q).ok()?;
        let pinv = j.transpose() * damped_normal(&j, damping)?.inverse();
        Some(LinearIk {
            q: q.to_vec(),
            tool,
            e0: pose_residual(anchor, &tool),
            pinv,
        })
    }

    /// `(q(H'), e(H', q*))`.
    fn at(&self, ev: &SingleArmEvaluator, pose: &Isometry3<f64>) -> (Vec<f64>, Vector6<f64>) {
        let e = pose_residual(pose, &self.tool);
        let dq = &self.pinv * (e - self.e0);
        let mut q: Vec<f64> = self.q.iter().zip(dq.iter()).map(|(a, b)| a + b).collect();
        ev.robot().chain().clamp(&mut q);
        (q, e)
    }
}

/// One arm's cost `f^a(H, q)` with the IK residual `e` given (module docs).
fn arm_cost(
    ev: &SingleArmEvaluator,
    cfg: &GuidanceConfig,
    pose: &Isometry3<f64>,
    q: &[f64],
    e: &Vector6<f64>,
) -> Option<f64> {
    let ik: &IkConfig = ev.ik_config();
    let eval = ev.evaluate_at(pose, q).ok()?;
    let m = eval.measures.as_ref().filter(|_| !eval.non_finite)?;
    let b = cfg.sharpness;
    let r2 = (ik.w_pos * e.fixed_rows::<3>(0).norm()).powi(2)
        + (ik.w_rot * e.fixed_rows::<3>(3).norm()).powi(2);
    let delta = 1.0 / b;
    let c = |d: f64| softplus(cfg.margin - d, b);
    let f = cfg.w_ik * ((r2 + delta * delta).sqrt() - delta)
        + m.d_env.map_or(0.0, |d| cfg.w_env * c(d))
        + cfg.w_obj * c(m.d_obj)
        + m.d_self.map_or(0.0, |d| cfg.w_self * c(d));
    f.is_finite().then_some(f)
}

/// Clips a tangent move to norm `max`.
fn clip<const N: usize>(v: &mut [f64; N], max: f64) {
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > max {
        v.iter_mut().for_each(|x| *x *= max / n);
    }
}

/// The single-arm cost: IK residual plus softplus clearance costs, at the evaluator's IK solution.
#[derive(Debug, Clone)]
pub struct SingleArmCost {
    evaluator: Arc<SingleArmEvaluator>,
    frame: ObjectFrame,
    config: GuidanceConfig,
}

impl SingleArmCost {
    /// The cost for grasps scored by `evaluator`; `frame` (the prior's) chains moves into the
    /// chart. Fails on a bad config or a non-positive κ.
    pub fn new(
        evaluator: Arc<SingleArmEvaluator>,
        frame: ObjectFrame,
        config: GuidanceConfig,
    ) -> Result<Self, GuidanceError> {
        config.validate()?;
        if !(frame.kappa.is_finite() && frame.kappa > 0.0) {
            return Err(GuidanceError::Config {
                field: "frame.kappa",
                expected: "positive and finite",
                value: frame.kappa.to_string(),
            });
        }
        Ok(SingleArmCost {
            evaluator,
            frame,
            config,
        })
    }

    fn linearise(&self, anchor: &SE3) -> Option<LinearIk> {
        let iso = anchor.to_isometry();
        let e = self.evaluator.evaluate_one(&iso);
        if e.non_finite {
            return None;
        }
        LinearIk::new(&self.evaluator, &e.q, &iso, self.config.damping)
    }

    fn local(&self, lin: &LinearIk, pose: &SE3) -> Option<f64> {
        let iso = pose.to_isometry();
        let (q, e) = lin.at(&self.evaluator, &iso);
        arm_cost(&self.evaluator, &self.config, &iso, &q, &e)
    }

    /// The cost at `pose` of the local model built around `anchor` (IK solved once at `anchor`,
    /// linearised configuration at `pose`); at `pose == anchor` it is the cost itself.
    pub fn local_cost(&self, anchor: &SE3, pose: &SE3) -> Option<f64> {
        self.local(&self.linearise(anchor)?, pose)
    }

    /// The cost `f(pose)` and its body-tangent gradient (FD of the local model at `pose`).
    pub fn cost_and_gradient(&self, pose: &SE3) -> Option<(f64, Vector6<f64>)> {
        let lin = self.linearise(pose)?;
        let f = self.local(&lin, pose)?;
        let g = tangent_gradient(pose, self.config.fd_step, |p| self.local(&lin, p))?;
        Some((f, g))
    }

    /// The tangent move `−s g` of one guided step at `pose`, clipped; `None` when the cost is not
    /// finite there.
    pub fn descent_move(&self, pose: &SE3) -> Option<Vector6<f64>> {
        let (_, g) = self.cost_and_gradient(pose)?;
        let mut v: [f64; 6] = std::array::from_fn(|i| -self.config.scale * g[i]);
        clip(&mut v, self.config.max_move);
        Some(Vector6::from(v))
    }
}

impl GuidanceCost<GraspGenState> for SingleArmCost {
    fn config(&self) -> &GuidanceConfig {
        &self.config
    }

    fn guide(&self, tweedie: &GraspGenState, state: &mut GraspGenState) {
        let Some(v) = self.descent_move(&tweedie.pose) else {
            return;
        };
        let r = tweedie.pose.rotation;
        let dt = r.to_matrix() * Vector3::new(v[0], v[1], v[2]) * self.frame.kappa;
        let dphi = SO3::right_jacobian_inverse(&r.log()) * Vector3::new(v[3], v[4], v[5]) / PI;
        let mut chart = state.chart;
        for d in 0..3 {
            chart[d] += dt[d];
            chart[3 + d] += dphi[d];
        }
        if chart.iter().all(|x| x.is_finite()) {
            state.chart = chart;
            state.pose = self.frame.decode(&chart);
        }
    }
}

/// The dual-arm cost: both arms' costs, the inter-arm soft-min term and the joint selection of
/// the two IK solutions and of the pose-to-arm assignment (Eq. 16).
#[derive(Debug, Clone)]
pub struct DualArmCost {
    evaluator: Arc<DualArmEvaluator>,
    arms: [SingleArmEvaluator; 2],
    starts: [Vec<Vec<f64>>; 2],
    radii: [Vec<f64>; 2],
    config: GuidanceConfig,
}

/// The jointly selected linearisation of a pair: `lin[k]` for arm `k`, which holds pose
/// `pose_of_arm[k]`.
#[derive(Debug, Clone)]
struct PairModel {
    lin: [LinearIk; 2],
    pose_of_arm: [usize; 2],
}

impl DualArmCost {
    /// The cost for pairs scored by `evaluator`. The per-arm costs use evaluators built from its
    /// robots, bases and reward config with default cloud and IK options.
    pub fn new(
        evaluator: Arc<DualArmEvaluator>,
        config: GuidanceConfig,
    ) -> Result<Self, GuidanceError> {
        config.validate()?;
        let options = EvaluatorOptions {
            reward: *evaluator.config(),
            ..EvaluatorOptions::default()
        };
        let arm = |k: usize| {
            SingleArmEvaluator::new(
                evaluator.robot(k).clone(),
                evaluator.scene(),
                ArmPlacement::Base(*evaluator.base(k)),
                &options,
            )
            .map_err(GuidanceError::Arm)
        };
        let arms = [arm(0)?, arm(1)?];
        let mut rng = StdRng::seed_from_u64(config.seed);
        let starts = std::array::from_fn(|k| {
            let robot = arms[k].robot();
            let mut s = vec![robot.home().to_vec(), robot.chain().mid()];
            while s.len() < config.ik_candidates {
                s.push(
                    robot
                        .chain()
                        .variables()
                        .iter()
                        .map(|v| {
                            let (lo, hi) = v.sampling_range();
                            rng.random_range(lo..=hi)
                        })
                        .collect(),
                );
            }
            s.truncate(config.ik_candidates);
            s
        });
        let radii = std::array::from_fn(|k| arms[k].robot().sphere_radii());
        Ok(DualArmCost {
            evaluator,
            arms,
            starts,
            radii,
            config,
        })
    }

    /// The dual evaluator the cost was built from.
    pub fn evaluator(&self) -> &DualArmEvaluator {
        &self.evaluator
    }

    /// `f_inter(q^0, q^1) = softplus_β(m − softmin_β d_ij)` over all sphere pairs.
    fn inter_cost(&self, qs: [&[f64]; 2]) -> Option<f64> {
        let mut centres: [Vec<Vector3<f64>>; 2] = [Vec::new(), Vec::new()];
        for k in 0..2 {
            let ev = &self.arms[k];
            centres[k] = ev
                .robot()
                .sphere_centres(ev.base(), qs[k], ev.gripper_opening())
                .ok()?
                .into_iter()
                .map(|p| p.coords)
                .collect();
        }
        let pairs = centres[0].iter().zip(&self.radii[0]).flat_map(|(a, ra)| {
            centres[1]
                .iter()
                .zip(&self.radii[1])
                .map(move |(b, rb)| (a - b).norm() - ra - rb)
        });
        let d = soft_min(pairs, self.config.sharpness);
        let f = self.config.w_inter * softplus(self.config.margin - d, self.config.sharpness);
        f.is_finite().then_some(f)
    }

    /// Single-start IK solutions of arm `k` for `pose`: the reachable ones, or the best one when
    /// none is (so the IK cost can still pull the grasp into reach).
    fn solutions(&self, k: usize, pose: &Isometry3<f64>) -> Vec<Vec<f64>> {
        let ev = &self.arms[k];
        let cfg = IkConfig {
            num_starts: 1,
            ..ev.ik_config().clone()
        };
        let mut sols: Vec<(Vec<f64>, f64, bool)> = self.starts[k]
            .iter()
            .filter_map(|s| ev.robot().ik_from(ev.base(), pose, &cfg, s).ok())
            .map(|s| (s.q, s.weighted, s.reachable))
            .collect();
        if sols.iter().any(|s| s.2) {
            sols.retain(|s| s.2);
        } else {
            sols.sort_by(|a, b| a.1.total_cmp(&b.1));
            sols.truncate(1);
        }
        sols.into_iter().map(|s| s.0).collect()
    }

    /// Eq. 16: the assignment and IK pair minimising `F` at `pair`.
    fn select(&self, pair: &[SE3; 2]) -> Option<PairModel> {
        let iso = pair.map(|p| p.to_isometry());
        let sets: [[Vec<Vec<f64>>; 2]; 2] =
            std::array::from_fn(|k| std::array::from_fn(|p| self.solutions(k, &iso[p])));
        let mut best: Option<(f64, [usize; 2], [Vec<f64>; 2])> = None;
        for pose_of_arm in [[0, 1], [1, 0]] {
            for q0 in &sets[0][pose_of_arm[0]] {
                for q1 in &sets[1][pose_of_arm[1]] {
                    let tool = |k: usize, q: &[f64]| {
                        self.arms[k].robot().fk_tool(self.arms[k].base(), q).ok()
                    };
                    let (Some(t0), Some(t1)) = (tool(0, q0), tool(1, q1)) else {
                        continue;
                    };
                    let e0 = pose_residual(&iso[pose_of_arm[0]], &t0);
                    let e1 = pose_residual(&iso[pose_of_arm[1]], &t1);
                    let f = arm_cost(&self.arms[0], &self.config, &iso[pose_of_arm[0]], q0, &e0)
                        .zip(arm_cost(
                            &self.arms[1],
                            &self.config,
                            &iso[pose_of_arm[1]],
                            q1,
                            &e1,
                        ))
                        .zip(self.inter_cost([q0, q1]))
                        .map(|((a, b), c)| a + b + c);
                    if let Some(f) = f
                        && best.as_ref().is_none_or(|b| f < b.0)
                    {
                        best = Some((f, pose_of_arm, [q0.clone(), q1.clone()]));
                    }
                }
            }
        }
        let (_, pose_of_arm, qs) = best?;
        let lin0 = LinearIk::new(
            &self.arms[0],
            &qs[0],
            &iso[pose_of_arm[0]],
            self.config.damping,
        )?;
        let lin1 = LinearIk::new(
            &self.arms[1],
            &qs[1],
            &iso[pose_of_arm[1]],
            self.config.damping,
        )?;
        Some(PairModel {
            lin: [lin0, lin1],
            pose_of_arm,
        })
    }

    fn local(&self, model: &PairModel, pair: &[SE3; 2]) -> Option<f64> {
        let mut total = 0.0;
        let mut qs: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        for k in 0..2 {
            let iso = pair[model.pose_of_arm[k]].to_isometry();
            let (q, e) = model.lin[k].at(&self.arms[k], &iso);
            total += arm_cost(&self.arms[k], &self.config, &iso, &q, &e)?;
            qs[k] = q;
        }
        Some(total + self.inter_cost([&qs[0], &qs[1]])?)
    }

    /// The cost at `pair` of the local model built around `anchor` (joint selection at `anchor`).
    pub fn local_cost(&self, anchor: &[SE3; 2], pair: &[SE3; 2]) -> Option<f64> {
        self.local(&self.select(anchor)?, pair)
    }

    /// `F(pair)` and its 12-d body-tangent gradient `[g_0; g_1]` (pose order of the input).
    pub fn cost_and_gradient(&self, pair: &[SE3; 2]) -> Option<(f64, [f64; 12])> {
        let model = self.select(pair)?;
        let f = self.local(&model, pair)?;
        let mut g = [0.0; 12];
        for p in 0..2 {
            let gp = tangent_gradient(&pair[p], self.config.fd_step, |h| {
                let mut moved = *pair;
                moved[p] = *h;
                self.local(&model, &moved)
            })?;
            g[6 * p..6 * p + 6].copy_from_slice(gp.as_slice());
        }
        Some((f, g))
    }

    /// The 12-d tangent move `−s g` of one guided step, clipped.
    pub fn descent_move(&self, pair: &[SE3; 2]) -> Option<[f64; 12]> {
        let (_, g) = self.cost_and_gradient(pair)?;
        let mut v = g.map(|x| -self.config.scale * x);
        clip(&mut v, self.config.max_move);
        Some(v)
    }
}

impl GuidanceCost<[SE3; 2]> for DualArmCost {
    fn config(&self) -> &GuidanceConfig {
        &self.config
    }

    fn guide(&self, tweedie: &[SE3; 2], state: &mut [SE3; 2]) {
        let Some(v) = self.descent_move(tweedie) else {
            return;
        };
        for p in 0..2 {
            let r = tweedie[p].rotation.to_matrix();
            let dt = r * Vector3::new(v[6 * p], v[6 * p + 1], v[6 * p + 2]);
            let dphi = r * Vector3::new(v[6 * p + 3], v[6 * p + 4], v[6 * p + 5]);
            let moved = SE3::new(
                SO3::exp(&dphi).compose(&state[p].rotation),
                state[p].translation + dt,
            );
            if moved.translation.iter().all(|x| x.is_finite()) {
                state[p] = moved;
            }
        }
    }
}

/// A prior whose reverse steps are each followed by a gradient-guidance nudge (the baseline of
/// paper Sec. V-A); same states, levels and noise scales as the wrapped prior.
#[derive(Debug)]
pub struct GuidedPrior<P, C> {
    inner: P,
    cost: C,
}

impl<P, C> GuidedPrior<P, C> {
    /// Wraps `inner`, guiding by `cost`.
    pub fn new(inner: P, cost: C) -> Self {
        GuidedPrior { inner, cost }
    }
    /// The wrapped prior.
    pub fn inner(&self) -> &P {
        &self.inner
    }
    /// The cost.
    pub fn cost(&self) -> &C {
        &self.cost
    }
}

impl<P: Prior, C: GuidanceCost<P::State>> Prior for GuidedPrior<P, C> {
    type State = P::State;

    fn num_steps(&self) -> usize {
        self.inner.num_steps()
    }

    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<Self::State> {
        self.inner.init(n, rng)
    }

    /// The inner step, then (at acting levels) one guided move per particle from its Tweedie
    /// estimate at the level reached. Parallel over particles; no randomness is used.
    fn step(&self, t: usize, states: &mut [Self::State], rng: &mut dyn Rng) {
        self.inner.step(t, states, rng);
        if t == 0 || t > self.inner.num_steps() || !self.cost.config().acts_at(t - 1) {
            return;
        }
        let mut tweedie = Vec::with_capacity(states.len());
        self.inner.denoise(t - 1, states, &mut tweedie);
        if tweedie.len() != states.len() {
            return;
        }
        // Borrow only the cost into the parallel loop: the wrapped prior need not be `Sync`.
        let cost = &self.cost;
        states
            .par_iter_mut()
            .zip(tweedie.par_iter())
            .for_each(|(s, x0)| cost.guide(x0, s));
    }

    fn denoise(&self, t: usize, states: &[Self::State], out: &mut Vec<Self::State>) {
        self.inner.denoise(t, states, out)
    }

    fn noise_scale(&self, t: usize) -> f64 {
        self.inner.noise_scale(t)
    }
}

#[cfg(test)]
mod tests;
