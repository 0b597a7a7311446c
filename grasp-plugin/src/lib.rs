//! Robotic grasping plugin for the steer2grasp engine (robots, scenes, rewards, priors).

pub mod robot;
pub mod scene;
pub mod prior;
