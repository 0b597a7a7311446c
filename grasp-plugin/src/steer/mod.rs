//! Steering add-ons for the grasp priors: local refinement (paper Sec. IV-B) and the gradient-guidance baseline (Sec. V-A).

pub mod guidance;
pub mod refine;
