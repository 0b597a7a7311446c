//! Readers and writers of the geometry the project takes in: triangle meshes ([`mesh`]: STL,
//! OBJ; [`mesh_ply`]: PLY; [`mesh_gltf`]: glTF/GLB) and point clouds ([`cloud`]: PLY, NPY). They serve scenes (Sec. V-B), objects and the
//! robots' collision meshes alike, so they sit below all three. [`atomic`] is the one writer of
//! output files (temporary sibling, flush, rename; never over a link or a non-regular file);
//! [`run_folder`] locks the folders of resumable runs and refuses a resume with other inputs.
//!
//! May depend on nalgebra, serde_json (the run fingerprint), the mesh-format crates `ply-rs-bw`
//! and `gltf`, and the standard library only;
//! every error names the file and what is wrong.

pub mod atomic;
pub mod cloud;
pub mod mesh;
pub mod mesh_gltf;
pub mod mesh_ply;
pub mod run_folder;

#[cfg(test)]
mod fuzz_tests;
