//! The grasping core of steer2grasp: everything a steering run needs to know about the world,
//! and nothing about learning. It implements the embodiment side of the paper: the feasibility
//! rewards of Sec. IV-C (clearances, Eqs. 11–13; IK residual, Eq. 14's reach term; the single-
//! and dual-arm rewards, Eqs. 14–15), the damped least-squares step of Sec. IV-B (Eq. 10, in
//! [`robot::dls`]), and the scenes and objects of Sec. V-B.
//!
//! May depend on `smc-core` (for the [`smc_core::Potential`] trait the rewards implement),
//! `manifolds` and geometry crates (nalgebra, parry, urdf-rs); never on the priors, physics,
//! plotting or command-line crates.
//!
//! - [`io`]: mesh (STL/OBJ) and point-cloud (PLY/NPY) readers and writers.
//! - [`object`]: the procedural object library, surface sampling, visibility.
//! - [`scene`]: the scene file format, obstacles, signed distances, built-in scenes.
//! - [`robot`]: kinematic chains, URDF, FK, Jacobians, IK, collision spheres, grippers.
//! - [`reward`]: the embodiment rewards and the single/dual evaluators.
//! - [`grasp`]: grasp geometry: antipodal sampling, contact quality, closing the jaws, the
//!   dataset file format.

pub mod grasp;
pub mod io;
pub mod object;
pub mod reward;
pub mod robot;
pub mod scene;
pub mod weighted;
