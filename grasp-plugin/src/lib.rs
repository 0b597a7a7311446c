//! Robotic grasping plugin for the steer2grasp engine: robots, scenes, objects, rewards, physics.

pub mod object;
pub mod physics;
pub mod reward;
pub mod robot;
pub mod scene;
