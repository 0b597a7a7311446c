//! The integration tests of `grasp-core`, one module per topic, linked into one test binary.

mod mesh_formats;
mod object_errors;
mod object_families;
mod object_kinds;
mod object_parts;
mod object_sampling;
mod reward_dual;
mod reward_exact;
mod reward_ik_choice;
mod reward_open_gripper;
mod reward_scenes;
mod reward_single;
mod robot_builtin;
mod robot_cover;
mod robot_errors;
mod robot_planar;
mod robot_random_chains;
mod robot_spheres;
mod scene_cloud;
mod scene_curated;
mod scene_file;
mod scene_io;
mod scene_procedural;
mod scene_sdf;
