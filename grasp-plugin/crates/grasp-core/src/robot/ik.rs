//! Multi-start damped-least-squares inverse kinematics (paper Eq. 10) and dual-arm assignment
//! (paper Sec. IV-C).
//!
//! For a target tool pose `(R_c, t_c)` the residual is
//! `e(q) = [t_c − t(q); Log(R_c R(q)ᵀ)]` and each iteration takes
//! `Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e` with the world-frame Jacobian of [`super::jacobian`], scales the
//! step so that no joint moves more than `max_step`, and clamps to the joint limits.
//!
//! * **Damping.** With `adaptive_damping` (default) `λ` starts at `η²` and is adapted
//!   Levenberg–Marquardt style: a step that lowers `‖e‖²` is accepted and `λ` shrinks (fast,
//!   nearly Gauss–Newton convergence close to the target); a step that raises it is rejected and
//!   `λ` grows (shorter, gradient-like steps near singularities). Without it, `λ = η²` is fixed
//!   and every step is accepted (plain DLS).
//! * **Joint limits.** A joint resting on a limit whose step would push it further out is frozen
//!   for that iteration (its column dropped and the 6×6 system re-solved), so the other joints
//!   take up the motion instead of the clamp silently discarding part of the step. This roughly
//!   halves the iterations per target and lifts the recovery rate on limit-heavy Panda targets.
//! * **Cost.** Each iteration is one FK+Jacobian evaluation plus one or two 6×6 Cholesky solves
//!   on the stack.
//!
//! Starts are tried in a fixed order: an optional warm start, the robot's home configuration,
//! mid-range, two spread configurations (alternating quarter/three-quarter range), then uniform
//! random draws within the limits from a `StdRng` seeded by `(config.seed, target index)`. The
//! search stops at the first start that meets `tol_pos`/`tol_rot`; otherwise the best start by
//! weighted residual wins. Per-target seeding makes batch results independent of rayon's thread
//! scheduling: the same seed gives the same output.

use nalgebra::{Isometry3, Vector6};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::dls::{frame_residual, solve_columns};
use super::frame::Frame;
use super::{Robot, RobotError};

/// IK settings. All fields have defaults (`#[serde(default)]`), so a config file may set only
/// some of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IkConfig {
    /// Number of starts per target (≥ 1). Default 8.
    pub num_starts: usize,
    /// Iterations per start. Default 60.
    pub max_iters: usize,
    /// Damping η of the damped least-squares step (m-equivalent). Default 0.05.
    pub damping: f64,
    /// Largest change of any joint in one iteration (rad or m). Default 1.0 (large steps are
    /// safe because the adaptive damping rejects steps that increase the residual).
    pub max_step: f64,
    /// Position tolerance for early exit (m). Default 1e-4.
    pub tol_pos: f64,
    /// Rotation tolerance for early exit (rad). Default 1e-3.
    pub tol_rot: f64,
    /// Position threshold for `reachable` (m). Default 0.01.
    pub reach_pos: f64,
    /// Rotation threshold for `reachable` (rad). Default 2° = 0.0349.
    pub reach_rot: f64,
    /// Weight of the position residual in `e_IK` (1/m). Default 1.
    pub w_pos: f64,
    /// Weight of the rotation residual in `e_IK` (1/rad). Default 0.1: 1 rad counts like 10 cm.
    pub w_rot: f64,
    /// A start is abandoned when its weighted residual has not improved by 0.1% for this many
    /// iterations (saves time on starts stuck at joint limits). Default 10.
    pub stall_iters: usize,
    /// Levenberg–Marquardt style damping: start at `damping²`, shrink it (×¼) after a step that
    /// lowers ‖e‖², reject the step and grow it (×8) otherwise. Converges much faster near the
    /// solution and near singularities than a fixed η. `false` gives plain fixed-η DLS
    /// (every step accepted). Default true.
    pub adaptive_damping: bool,
    /// RNG seed for the random starts. Default 0.
    pub seed: u64,
}

/// Bounds on the adaptive damping λ (= η²): small enough for quadratic convergence, large
/// enough to keep the 6×6 system well conditioned at singular configurations.
const LAMBDA_MIN: f64 = 1e-8;
const LAMBDA_MAX: f64 = 1e2;

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            num_starts: 8,
            max_iters: 60,
            damping: 0.05,
            max_step: 1.0,
            tol_pos: 1e-4,
            tol_rot: 1e-3,
            reach_pos: 0.01,
            reach_rot: 2.0_f64.to_radians(),
            w_pos: 1.0,
            w_rot: 0.1,
            stall_iters: 10,
            adaptive_damping: true,
            seed: 0,
        }
    }
}

impl IkConfig {
    /// Checks that every field is usable.
    pub fn validate(&self) -> Result<(), RobotError> {
        let bad =
            |what: &'static str, message: String| Err(RobotError::InvalidConfig { what, message });
        if self.num_starts == 0 {
            return bad("ik num_starts", "must be ≥ 1".into());
        }
        for (what, v) in [
            ("ik damping", self.damping),
            ("ik tol_pos", self.tol_pos),
            ("ik tol_rot", self.tol_rot),
            ("ik reach_pos", self.reach_pos),
            ("ik reach_rot", self.reach_rot),
            ("ik w_pos", self.w_pos),
            ("ik w_rot", self.w_rot),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(what, format!("{v} must be finite and ≥ 0"));
            }
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return bad(
                "ik max_step",
                format!("{} must be finite and > 0", self.max_step),
            );
        }
        Ok(())
    }
}

/// Result of IK for one target.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Best configuration found (within joint limits).
    pub q: Vec<f64>,
    /// `‖t_target − t(q)‖` (m), measured at `q`.
    pub pos_err: f64,
    /// `‖Log(R_target R(q)ᵀ)‖` (rad), measured at `q`.
    pub rot_err: f64,
    /// `e_IK = w_pos · pos_err + w_rot · rot_err`.
    pub weighted: f64,
    /// `pos_err ≤ reach_pos && rot_err ≤ reach_rot` (1 cm / 2° by default).
    pub reachable: bool,
    /// Whether the early-exit tolerances were met.
    pub converged: bool,
    /// Total FK+Jacobian evaluations spent on this target.
    pub iterations: usize,
    /// Index of the start that produced `q`.
    pub start: usize,
}

/// The outcome of one IK start, handed to the visitor of [`Robot::ik_visit`]: the best iterate
/// that start reached (by weighted residual), before the next start overwrites it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkStart<'a> {
    /// Best configuration of this start (within joint limits).
    pub q: &'a [f64],
    /// Position residual at `q` (m).
    pub pos_err: f64,
    /// Rotation residual at `q` (rad).
    pub rot_err: f64,
    /// `w_pos · pos_err + w_rot · rot_err`.
    pub weighted: f64,
    /// `pos_err ≤ reach_pos && rot_err ≤ reach_rot`.
    pub reachable: bool,
    /// Whether this start met the early-exit tolerances.
    pub converged: bool,
    /// Index of the start (see the module docs for the order).
    pub start: usize,
}

/// SplitMix64 finaliser: decorrelates neighbouring target indices into independent RNG seeds.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// RNG seed of target `index` under `seed`.
pub fn target_seed(seed: u64, index: usize) -> u64 {
    mix(seed ^ mix(index as u64))
}

impl Robot {
    /// IK for one target tool pose in the world. Uses target index 0 for seeding.
    pub fn ik(
        &self,
        base: &Isometry3<f64>,
        target: &Isometry3<f64>,
        cfg: &IkConfig,
    ) -> Result<IkSolution, RobotError> {
        self.ik_indexed(base, target, cfg, 0, None)
    }

    /// IK with a warm start tried before the default starts (it counts towards `num_starts`).
    pub fn ik_from(
        &self,
        base: &Isometry3<f64>,
        target: &Isometry3<f64>,
        cfg: &IkConfig,
        initial: &[f64],
    ) -> Result<IkSolution, RobotError> {
        self.chain().check_q(initial)?;
        self.ik_indexed(base, target, cfg, 0, Some(initial))
    }

    /// Multi-start IK that reports every start to `visit` as it finishes, so that a caller can
    /// choose among several converged configurations by a criterion of its own (e.g. collision
    /// clearance). `visit` returns `true` to go on with the next start and `false` to stop;
    /// [`Robot::ik`] is this with "stop at the first converged start". Starts, their order and
    /// their seeding are those of [`Robot::ik`] (target index 0; `initial`, if given, is tried
    /// first). Returns the best configuration by weighted residual over the starts tried;
    /// its `converged` says whether any start converged.
    pub fn ik_visit(
        &self,
        base: &Isometry3<f64>,
        target: &Isometry3<f64>,
        cfg: &IkConfig,
        initial: Option<&[f64]>,
        visit: impl FnMut(&IkStart<'_>) -> bool,
    ) -> Result<IkSolution, RobotError> {
        cfg.validate()?;
        if let Some(q) = initial {
            self.chain().check_q(q)?;
        }
        let b = check_pose(base, "base pose")?;
        let t = check_pose(target, "IK target")?;
        Ok(self.solve_visit(
            &b.inverse().mul(&t),
            cfg,
            target_seed(cfg.seed, 0),
            initial,
            visit,
        ))
    }

    /// IK for a batch of targets, parallel over targets; target `i` is seeded from
    /// `(cfg.seed, i)`, so results do not depend on the number of threads.
    pub fn ik_batch(
        &self,
        base: &Isometry3<f64>,
        targets: &[Isometry3<f64>],
        cfg: &IkConfig,
    ) -> Result<Vec<IkSolution>, RobotError> {
        cfg.validate()?;
        let b = check_pose(base, "base pose")?;
        for t in targets {
            check_pose(t, "IK target")?;
        }
        let binv = b.inverse();
        Ok(targets
            .par_iter()
            .enumerate()
            .map(|(i, t)| {
                self.solve(
                    &binv.mul(&Frame::from_isometry(t)),
                    cfg,
                    target_seed(cfg.seed, i),
                    None,
                )
            })
            .collect())
    }

    fn ik_indexed(
        &self,
        base: &Isometry3<f64>,
        target: &Isometry3<f64>,
        cfg: &IkConfig,
        index: usize,
        initial: Option<&[f64]>,
    ) -> Result<IkSolution, RobotError> {
        cfg.validate()?;
        let b = check_pose(base, "base pose")?;
        let t = check_pose(target, "IK target")?;
        Ok(self.solve(
            &b.inverse().mul(&t),
            cfg,
            target_seed(cfg.seed, index),
            initial,
        ))
    }

    /// Fills `q` with start number `s` (see module docs).
    fn start_config(&self, s: usize, initial: Option<&[f64]>, rng: &mut StdRng, q: &mut [f64]) {
        let vars = self.chain().variables();
        let s = match initial {
            Some(init) if s == 0 => {
                q.copy_from_slice(init);
                self.chain().clamp(q);
                return;
            }
            Some(_) => s - 1,
            None => s,
        };
        match s {
            0 => q.copy_from_slice(self.home()),
            1 => {
                for (x, v) in q.iter_mut().zip(vars) {
                    *x = v.mid();
                }
            }
            2 | 3 => {
                for (i, (x, v)) in q.iter_mut().zip(vars).enumerate() {
                    let (lo, hi) = v.sampling_range();
                    let f = if (i + s) % 2 == 0 { 0.25 } else { 0.75 };
                    *x = lo + f * (hi - lo);
                }
            }
            _ => {
                for (x, v) in q.iter_mut().zip(vars) {
                    let (lo, hi) = v.sampling_range();
                    *x = if hi > lo {
                        rng.random_range(lo..hi)
                    } else {
                        lo
                    };
                }
            }
        }
    }

    /// Core solver; `target` is the tool pose in the base frame, inputs already validated.
    /// Stops at the first converged start.
    fn solve(
        &self,
        target: &Frame,
        cfg: &IkConfig,
        rng_seed: u64,
        initial: Option<&[f64]>,
    ) -> IkSolution {
        self.solve_visit(target, cfg, rng_seed, initial, |s| !s.converged)
    }

    /// [`Robot::solve`] with a per-start visitor deciding whether to go on (see
    /// [`Robot::ik_visit`]).
    fn solve_visit(
        &self,
        target: &Frame,
        cfg: &IkConfig,
        rng_seed: u64,
        initial: Option<&[f64]>,
        mut visit: impl FnMut(&IkStart<'_>) -> bool,
    ) -> IkSolution {
        let chain = self.chain();
        let n = chain.dof();
        let tool = self.tool_frame();
        let ident = Frame::identity();
        let mut rng = StdRng::seed_from_u64(rng_seed);
        let mut q = vec![0.0; n];
        let mut jac = vec![Vector6::zeros(); n];
        let mut dq = vec![0.0; n];
        let mut best = IkSolution {
            q: self.home().to_vec(),
            pos_err: f64::INFINITY,
            rot_err: f64::INFINITY,
            weighted: f64::INFINITY,
            reachable: false,
            converged: false,
            iterations: 0,
            start: 0,
        };
        let eta2 = cfg.damping * cfg.damping;
        let mut iterations = 0usize;
        let mut q_new = vec![0.0; n];
        let mut jac_new = vec![Vector6::zeros(); n];
        // This start's best iterate, reported to `visit` when the start ends.
        let mut start_q = vec![0.0; n];
        for s in 0..cfg.num_starts {
            self.start_config(s, initial, &mut rng, &mut q);
            // State at the current (accepted) iterate.
            let t = chain.fk_jacobian_unchecked(&ident, &q, tool, &mut jac);
            iterations += 1;
            let (mut e, mut pe, mut re) = frame_residual(target, &t);
            let mut merit = e.norm_squared();
            let mut lambda = eta2;
            let mut since_improve = 0usize;
            let mut evals = 1usize;
            let (mut start_pe, mut start_re, mut start_w) =
                (f64::INFINITY, f64::INFINITY, f64::INFINITY);
            let mut start_converged = false;
            loop {
                let w = cfg.w_pos * pe + cfg.w_rot * re;
                if w < start_w || !start_w.is_finite() {
                    start_q.copy_from_slice(&q);
                    (start_pe, start_re, start_w) = (pe, re, w);
                }
                if w < best.weighted || !best.weighted.is_finite() {
                    best.q.copy_from_slice(&q);
                    best.pos_err = pe;
                    best.rot_err = re;
                    best.weighted = w;
                    best.start = s;
                }
                if pe <= cfg.tol_pos && re <= cfg.tol_rot {
                    best.converged = true;
                    start_converged = true;
                    // The converged iterate is this start's answer even if an earlier iterate
                    // had a (marginally) lower weighted residual.
                    start_q.copy_from_slice(&q);
                    (start_pe, start_re, start_w) = (pe, re, w);
                    break;
                }
                if evals >= cfg.max_iters.max(1) || since_improve >= cfg.stall_iters.max(1) {
                    break;
                }
                // (J Jᵀ + λ I) y = e, then Δq = Jᵀ y. Joints resting on a limit and pushed
                // further out are then frozen (their column dropped) and the step recomputed,
                // so the remaining joints compensate instead of the clamp silently eating the step.
                let lam = if cfg.adaptive_damping { lambda } else { eta2 };
                let Some(y) = solve_columns(&jac, &e, lam, |_| true) else {
                    break;
                };
                let mut frozen = false;
                for (((d, c), x), v) in dq.iter_mut().zip(&jac).zip(&q).zip(chain.variables()) {
                    *d = c.dot(&y);
                    if (*x <= v.lower && *d < 0.0) || (*x >= v.upper && *d > 0.0) {
                        frozen = true;
                    }
                }
                if frozen {
                    // Mark frozen joints in `dq` itself (NaN) to avoid another buffer.
                    for ((d, x), v) in dq.iter_mut().zip(&q).zip(chain.variables()) {
                        if (*x <= v.lower && *d < 0.0) || (*x >= v.upper && *d > 0.0) {
                            *d = f64::NAN;
                        }
                    }
                    let Some(y2) = solve_columns(&jac, &e, lam, |i| !dq[i].is_nan()) else {
                        break;
                    };
                    for (d, c) in dq.iter_mut().zip(&jac) {
                        *d = if d.is_nan() { 0.0 } else { c.dot(&y2) };
                    }
                }
                let max_abs = dq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
                if !max_abs.is_finite() {
                    break;
                }
                let scale = if max_abs > cfg.max_step {
                    cfg.max_step / max_abs
                } else {
                    1.0
                };
                for (((xn, x), d), v) in q_new.iter_mut().zip(&q).zip(&dq).zip(chain.variables()) {
                    *xn = (*x + scale * d).clamp(v.lower, v.upper);
                }
                let t_new = chain.fk_jacobian_unchecked(&ident, &q_new, tool, &mut jac_new);
                iterations += 1;
                evals += 1;
                let (e_new, pe_new, re_new) = frame_residual(target, &t_new);
                let merit_new = e_new.norm_squared();
                if merit_new < merit * 0.999 {
                    since_improve = 0;
                } else {
                    since_improve += 1;
                }
                if !cfg.adaptive_damping || merit_new < merit {
                    // Accept; trust the linear model more next time.
                    std::mem::swap(&mut q, &mut q_new);
                    std::mem::swap(&mut jac, &mut jac_new);
                    (e, pe, re, merit) = (e_new, pe_new, re_new, merit_new);
                    lambda = (lambda * 0.25).max(LAMBDA_MIN);
                } else {
                    // Reject: stay at q and damp harder (shorter, more gradient-like step).
                    lambda = (lambda * 8.0).min(LAMBDA_MAX);
                }
            }
            let report = IkStart {
                q: &start_q,
                pos_err: start_pe,
                rot_err: start_re,
                weighted: start_w,
                reachable: start_pe <= cfg.reach_pos && start_re <= cfg.reach_rot,
                converged: start_converged,
                start: s,
            };
            if !visit(&report) {
                break;
            }
        }
        best.iterations = iterations;
        best.reachable = best.pos_err <= cfg.reach_pos && best.rot_err <= cfg.reach_rot;
        best
    }
}

fn check_pose(p: &Isometry3<f64>, what: &'static str) -> Result<Frame, RobotError> {
    let ok = p.translation.vector.iter().all(|x| x.is_finite())
        && p.rotation.coords.iter().all(|x| x.is_finite());
    if !ok {
        return Err(RobotError::NonFiniteInput { what });
    }
    Ok(Frame::from_isometry(p))
}

/// Outcome of [`dual_assign`].
#[derive(Debug, Clone, PartialEq)]
pub struct DualAssignment {
    /// `false`: robot 0 → target 0 and robot 1 → target 1; `true`: robot 0 → target 1 and
    /// robot 1 → target 0.
    pub swapped: bool,
    /// `solutions[k]` is robot `k`'s IK solution for the target it was assigned.
    pub solutions: [IkSolution; 2],
    /// Sum of the two weighted residuals of the chosen assignment.
    pub total: f64,
    /// Sum for the assignment that was not chosen.
    pub other_total: f64,
}

/// Two-arm target assignment (paper Sec. IV-C): solves IK for both assignments of two target
/// poses to two robots (each with its base pose) and keeps the one with the lower total weighted
/// IK residual (ties keep the unswapped assignment). The four solves run in parallel with fixed
/// target indices 0–3 for seeding, so the result is deterministic.
pub fn dual_assign(
    robots: [(&Robot, &Isometry3<f64>); 2],
    targets: [&Isometry3<f64>; 2],
    cfg: &IkConfig,
) -> Result<DualAssignment, RobotError> {
    let solve = |r: usize, t: usize| {
        robots[r]
            .0
            .ik_indexed(robots[r].1, targets[t], cfg, 2 * r + t, None)
    };
    let ((a00, a11), (a01, a10)) = rayon::join(
        || rayon::join(|| solve(0, 0), || solve(1, 1)),
        || rayon::join(|| solve(0, 1), || solve(1, 0)),
    );
    let (a00, a11, a01, a10) = (a00?, a11?, a01?, a10?);
    let straight = a00.weighted + a11.weighted;
    let swapped = a01.weighted + a10.weighted;
    Ok(if swapped < straight {
        DualAssignment {
            swapped: true,
            solutions: [a01, a10],
            total: swapped,
            other_total: straight,
        }
    } else {
        DualAssignment {
            swapped: false,
            solutions: [a00, a11],
            total: straight,
            other_total: swapped,
        }
    })
}
