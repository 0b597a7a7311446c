//! Robotic grasping plugin for the steer2grasp engine: robots, scenes, objects, rewards.

pub mod object;
pub mod reward;
pub mod robot;
pub mod scene;
pub mod data;
