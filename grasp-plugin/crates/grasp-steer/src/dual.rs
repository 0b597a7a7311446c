//! Dual-arm generation: the DAGDiff-style prior over `[SE3; 2]`, the Eq. 15 reward, and every
//! method.

use std::sync::Arc;

use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{Isometry3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::{Manifold, NoRejuvenation, Potential, TangentPerturbation};

use super::config::SteerConfig;
use super::error::SteerError;
use super::extra::{PairTerm, extra_total};
use super::guidance::{DualArmCost, GuidedPrior};
use super::method::Method;
use super::refine::LocalRefinement;
use super::sampling::{StepHook, sample};
use super::select::Candidate;
use super::single::Generated;
use grasp_core::reward::DualArmEvaluator;
use grasp_priors::dagdiff::Pair;
use grasp_priors::{DagDiffPrior, ScorePredictor};

/// `(R³ × SO(3))²` in the dual prior's own coordinates, for the rejuvenation move (Eq. 9 on
/// `SE(3) × SE(3)`, 12-d tangent `[t₁, ω₁, t₂, ω₂]`).
///
/// Translations move additively in κ-scaled object units and rotations by left multiplication
/// `R ← Exp(ω) R` — exactly how the DAGDiff-style prior adds its noise — because the move's size
/// `γ σ_t` is measured in those units: σ_t is the prior's noise level in the κ-scaled chart, so a
/// move in metres would be κ times too large.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairChartSpace {
    /// Translation scale κ of the prior (1/m).
    pub kappa: f64,
}

impl Manifold for PairChartSpace {
    type Point = Pair;

    fn tangent_dim(&self) -> usize {
        12
    }

    fn retract(&self, x: &Pair, v: &[f64]) -> Pair {
        std::array::from_fn(|a| {
            let g = |d: usize| v.get(6 * a + d).copied().unwrap_or(0.0);
            let dt = Vector3::new(g(0), g(1), g(2)) / self.kappa;
            let dr = SO3::exp(&Vector3::new(g(3), g(4), g(5)));
            SE3::new(dr * x[a].rotation, x[a].translation + dt)
        })
    }

    fn local(&self, x: &Pair, y: &Pair, out: &mut [f64]) {
        for a in 0..2 {
            let dt = (y[a].translation - x[a].translation) * self.kappa;
            let dr = (y[a].rotation * x[a].rotation.inverse()).log();
            for d in 0..3 {
                if let Some(o) = out.get_mut(6 * a + d) {
                    *o = dt[d];
                }
                if let Some(o) = out.get_mut(6 * a + 3 + d) {
                    *o = dr[d];
                }
            }
        }
    }
}

/// The steering reward on pairs: Eq. 15 plus the user pair terms.
pub struct DualReward<'a> {
    /// The dual-arm feasibility evaluator.
    pub evaluator: &'a DualArmEvaluator,
    /// User terms.
    pub extra: &'a [PairTerm],
}

impl Potential<Pair> for DualReward<'_> {
    fn reward(&self, states: &[Pair], out: &mut [f64]) {
        let pairs: Vec<[Isometry3<f64>; 2]> = states.iter().map(to_isometries).collect();
        self.evaluator.rewards_into(&pairs, out);
        if !self.extra.is_empty() {
            for (o, p) in out.iter_mut().zip(&pairs) {
                *o += extra_total(self.extra, p).0;
            }
        }
    }
}

fn to_isometries(p: &Pair) -> [Isometry3<f64>; 2] {
    [p[0].to_isometry(), p[1].to_isometry()]
}

/// Runs `method` with any dual-arm prior. Deterministic in `config.seed`.
pub(crate) fn generate<S: ScorePredictor>(
    prior: &DagDiffPrior<S>,
    evaluator: &Arc<DualArmEvaluator>,
    extra: &[PairTerm],
    method: Method,
    config: &SteerConfig,
    hook: Option<&StepHook>,
) -> Result<Generated, SteerError> {
    let mut rng = StdRng::seed_from_u64(config.seed);
    let reward = DualReward {
        evaluator: evaluator.as_ref(),
        extra,
    };
    let plain = None::<(&SteerConfig, NoRejuvenation)>;
    let (states, diagnostics) = match method {
        Method::Plain | Method::Rejection => {
            sample(prior, &reward, config.n, plain, hook, &mut rng)?
        }
        Method::Oversample => sample(prior, &reward, config.oversample_m, plain, hook, &mut rng)?,
        Method::Fk => {
            let move_ = TangentPerturbation {
                manifold: PairChartSpace {
                    kappa: prior.frame().kappa,
                },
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
            let cost = DualArmCost::new(Arc::clone(evaluator), config.guidance.clone())?;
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
            // As for single arm: FK steering, then refinement of the clean population.
            let move_ = TangentPerturbation {
                manifold: PairChartSpace {
                    kappa: prior.frame().kappa,
                },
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
            let refine = LocalRefinement::dual(Arc::clone(evaluator), config.refine.clone())?;
            diagnostics.refine = Some(refine.refine(&mut states, &mut rng));
            (states, diagnostics)
        }
    };
    let evaluation = std::time::Instant::now();
    let pairs: Vec<[Isometry3<f64>; 2]> = states.iter().map(to_isometries).collect();
    let evaluations = evaluator.evaluate_final(&pairs);
    Ok(Generated::assemble(
        pairs,
        evaluations,
        extra,
        Candidate::dual,
        method,
        config.n,
        diagnostics,
        evaluation,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn pair_chart_retract_and_local_are_inverse_and_scaled() {
        let space = PairChartSpace { kappa: 5.0 };
        let x: Pair = [
            SE3::new(
                SO3::exp(&Vector3::new(0.1, -0.2, 0.3)),
                Vector3::new(0.5, 0.0, 0.4),
            ),
            SE3::new(
                SO3::exp(&Vector3::new(-0.4, 0.1, 0.0)),
                Vector3::new(0.6, 0.2, 0.5),
            ),
        ];
        let v = [
            0.5, 0.0, -0.5, 0.01, 0.02, -0.03, 0.0, 1.0, 0.0, 0.1, 0.0, 0.0,
        ];
        let y = space.retract(&x, &v);
        // 0.5 scaled units = 0.1 m at κ = 5.
        assert!(
            ((y[0].translation - x[0].translation) - Vector3::new(0.1, 0.0, -0.1)).norm() < 1e-12
        );
        let mut back = [0.0; 12];
        space.local(&x, &y, &mut back);
        for (a, b) in back.iter().zip(&v) {
            assert!((a - b).abs() < 1e-9, "{back:?}");
        }
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let moved = space.perturb(&x, 0.0, &mut rng);
        assert!((moved[1].translation - x[1].translation).norm() < 1e-15);
    }
}
