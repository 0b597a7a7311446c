//! The integration tests of `grasp-lab`, one module per topic, linked into one test binary.

mod eval_oracle_cube;
mod import_objects;
