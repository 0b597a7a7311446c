//! The integration tests of `grasp-priors`, one module per topic, linked into one test binary.

mod prior_checkpoint;
mod prior_networks;
mod prior_schedule;
mod prior_tweedie;
