//! The evaluators as steering potentials: `r(x̂_0)` is the evaluation's total reward.
//!
//! Rewards are never NaN (non-finite poses get the lowest reward), so the engine's NaN path —
//! weight zero — is never triggered by this module; an infeasible grasp keeps a small weight and
//! can still be improved by later denoising steps.

use manifolds::SE3;
use nalgebra::Isometry3;
use smc_core::Potential;

use super::dual::DualArmEvaluator;
use super::evaluator::SingleArmEvaluator;

impl Potential<Isometry3<f64>> for SingleArmEvaluator {
    fn reward(&self, states: &[Isometry3<f64>], out: &mut [f64]) {
        self.rewards_into(states, out);
    }
}

impl Potential<[Isometry3<f64>; 2]> for DualArmEvaluator {
    fn reward(&self, states: &[[Isometry3<f64>; 2]], out: &mut [f64]) {
        self.rewards_into(states, out);
    }
}

/// Grasp states on `manifolds::SE3` (the state of `SE3Space` and `R3xSO3`): converted losslessly
/// to `Isometry3` and scored like them.
impl Potential<SE3> for SingleArmEvaluator {
    fn reward(&self, states: &[SE3], out: &mut [f64]) {
        let poses: Vec<Isometry3<f64>> = states.iter().map(SE3::to_isometry).collect();
        self.rewards_into(&poses, out);
    }
}

/// Grasp pairs on `manifolds::SE3` (the state of `Power<SE3Space, 2>` and friends).
impl Potential<[SE3; 2]> for DualArmEvaluator {
    fn reward(&self, states: &[[SE3; 2]], out: &mut [f64]) {
        let pairs: Vec<[Isometry3<f64>; 2]> = states
            .iter()
            .map(|[a, b]| [a.to_isometry(), b.to_isometry()])
            .collect();
        self.rewards_into(&pairs, out);
    }
}
