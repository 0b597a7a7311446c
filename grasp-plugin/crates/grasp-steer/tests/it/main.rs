//! The integration tests of `grasp-steer`, one module per topic, linked into one test binary.

mod custom_analytic;
mod custom_errors;
mod custom_shipped;
mod models;
