//! Robotic grasping for the steer2grasp engine, as one facade over the crates in
//! `grasp-plugin/crates/` (see `docs/design.md` for which paper section each implements). This
//! file only re-exports, so `grasp_plugin::steer::…` and the other module paths stay as they
//! were when the plugin was one crate; a program that needs less can depend on the crates
//! themselves (steering needs only `grasp-steer` and `grasp-core`). Together they cover the
//! grasping side of the paper: the priors of Sec. III, the steering, refinement and rewards of
//! Sec. IV, and the baselines, scenes, metrics and ablations of Sec. V.
//!
//! May depend on the crates it re-exports (`grasp-core`, `grasp-priors`, `grasp-steer`,
//! `grasp-physics`, `grasp-train`, `grasp-eval`, `grasp-viz`) and nothing else; none of them
//! depends on it, and `grasp-lab` and `grasp-cli` are not part of it.

pub use grasp_core::{grasp, io, object, reward, robot, scene};
pub use grasp_eval as eval;
pub use grasp_physics as physics;
pub use grasp_priors as prior;
pub use grasp_steer as steer;
pub use grasp_train::data;
pub use grasp_viz::{plot, render};
