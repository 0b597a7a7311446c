//! Readers and writers of the geometry the project takes in: triangle meshes ([`mesh`]: STL,
//! OBJ) and point clouds ([`cloud`]: PLY, NPY). They serve scenes (Sec. V-B), objects and the
//! robots' collision meshes alike, so they sit below all three. [`atomic`] is the one writer of
//! output files (temporary sibling, flush, rename; never over a link or a non-regular file).
//!
//! May depend on nalgebra and the standard library only; every error names the file and what is
//! wrong.

pub mod atomic;
pub mod cloud;
pub mod mesh;
