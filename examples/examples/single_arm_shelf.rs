//! Single arm, an object on the top board of a shelf (the curated S3 Shelf Top scene): every
//! method side by side.
//!
//! Run: `cargo run --release --example single_arm_shelf [-- SEED]`

use grasp_plugin::steer::{Method, Steer2Grasp, SteerConfig, load_scene};

fn main() {
    let seed = steer2grasp_examples::seed_from_args();
    let scene = load_scene("single_arm_shelf").unwrap_or_else(|e| steer2grasp_examples::fail(e));
    let config = SteerConfig::single_arm();
    let run = |m: Method| {
        Steer2Grasp::single(scene.clone())
            .method(m)
            .config(config.clone())
            .run(seed)
    };
    steer2grasp_examples::table("single_arm_shelf", &Method::ALL, run);
}
