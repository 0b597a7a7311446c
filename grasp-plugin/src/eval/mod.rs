//! Evaluation: how good priors and steering methods are, with the paper's metrics.

pub mod prior_quality;
