//! Grasp geometry, shared by data generation, steering and evaluation: antipodal sampling of
//! candidate grasps on a solid object ([`antipodal`]), the contact-wrench ε-quality of a grasp
//! ([`quality`], the analytic score of Sec. V-C's ranking), closing the open jaws on an object
//! ([`labels`]), grasp pairs for two arms ([`pairs`]) and the dataset file format
//! ([`dataset`]).
//!
//! May depend on [`crate::io`], [`crate::object`] (object specs in dataset files),
//! [`crate::robot`] (the gripper) and [`crate::scene`] (parry conversions); not on rewards or
//! anything learned.

pub mod antipodal;
pub mod dataset;
pub mod labels;
pub mod pairs;
pub mod quality;
