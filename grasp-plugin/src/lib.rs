//! Robotic grasping plugin for the steer2grasp engine (robots, scenes, rewards, priors).

pub mod object;
pub mod robot;
pub mod scene;
