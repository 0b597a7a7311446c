//! The integration tests of `grasp-train`, one module per topic, linked into one test binary.

mod prior_end_to_end;
mod prior_train;
