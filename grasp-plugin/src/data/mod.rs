//! Grasp data: antipodal sampling, contact-wrench quality, and (to come) dataset files and the
//! generation pipeline.

pub mod antipodal;
pub mod dataset;
pub mod generate;
pub mod labels;
pub mod pairs;
pub mod physics_labels;
pub mod picture;
pub mod pipeline;
pub mod quality;
pub mod training_set;
