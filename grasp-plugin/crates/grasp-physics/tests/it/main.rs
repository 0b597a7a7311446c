//! The integration tests of `grasp-physics`, one module per topic, linked into one test binary.

mod physics_exact_parts;
mod physics_hold;
mod physics_inputs;
mod physics_shapes;
mod physics_torsion;
