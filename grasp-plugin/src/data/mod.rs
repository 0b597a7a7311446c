//! Grasp data: antipodal sampling, contact-wrench quality, and (to come) dataset files and the
//! generation pipeline.

pub mod antipodal;
pub mod quality;
pub mod pairs;
pub mod dataset;
pub mod labels;
pub mod generate;
pub mod physics_labels;
pub mod pipeline;
pub mod picture;
pub mod training_set;
