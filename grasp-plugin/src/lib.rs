//! Robotic grasping for the steer2grasp engine, as one facade over the crates in
//! `grasp-plugin/crates/` (see `docs/design.md` for which paper section each implements). This
//! file only re-exports, so `grasp_plugin::steer::…` and the other module paths stay as they
//! were when the plugin was one crate; a program that needs less can depend on the crates
//! themselves (steering needs only `grasp-steer` and `grasp-core`).

pub use grasp_core::{grasp, io, object, reward, robot, scene};
pub use grasp_eval as eval;
pub use grasp_physics as physics;
pub use grasp_priors as prior;
pub use grasp_steer as steer;
pub use grasp_train::data;
pub use grasp_viz::{plot, render};
