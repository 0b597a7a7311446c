//! # smc-core
//!
//! Feynman–Kac / twisted sequential Monte Carlo steering of frozen diffusion models.
//! The crate knows nothing about grasps or geometry: a model is a [`Manifold`] plus a prior and a
//! reward; the algorithm is the engine.

pub mod manifold;

pub use manifold::Manifold;
