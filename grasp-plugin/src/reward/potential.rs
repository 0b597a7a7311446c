//! The evaluators as steering potentials: `r(x̂_0)` is the evaluation's total reward.
//!
//! Rewards are never NaN (non-finite poses get the lowest reward), so the engine's NaN path —
//! weight zero — is never triggered by this module; an infeasible grasp keeps a small weight and
//! can still be improved by later denoising steps.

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
