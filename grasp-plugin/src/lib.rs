//! Robotic grasping plugin for the steer2grasp engine: robots, scenes, objects, grasp data,
//! physics, rewards, learned priors.

pub mod data;
pub mod eval;
pub mod object;
pub mod physics;
pub mod plot;
pub mod prior;
pub mod render;
pub mod reward;
pub mod robot;
pub mod scene;
pub mod steer;
mod weighted;
