//! The integration tests of `grasp-viz`, one module per topic, linked into one test binary.

mod object_families_render;
mod object_render;
mod run_render;
mod scene_render;
