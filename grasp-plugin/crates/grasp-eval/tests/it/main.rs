//! The integration tests of `grasp-eval`, one module per topic, linked into one test binary.

mod eval_tiny;
