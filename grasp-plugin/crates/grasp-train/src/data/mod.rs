//! The grasp datasets the priors are trained on: random procedural objects (or a folder of mesh
//! files, [`mesh_folder`]), antipodal
//! candidates, analytic labels and (optionally) physics hold-test labels, written one JSON file
//! per object by a resumable pipeline ([`pipeline`]), and read back as training sets
//! ([`training_set`]).
//!
//! May depend on `grasp-core` (objects, the gripper, grasp geometry and the dataset format),
//! `grasp-physics` (labels) and `grasp-priors` (the in-memory training set type).

pub mod generate;
pub mod mesh_folder;
pub mod physics_labels;
pub mod pipeline;
pub mod training_set;

// The grasp geometry and the dataset file format live in `grasp-core`; they are re-exported
// here under the paths they had when the data code was one module.
pub use grasp_core::grasp::{antipodal, dataset, labels, pairs, quality};
