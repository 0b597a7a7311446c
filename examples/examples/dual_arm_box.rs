//! Two Pandas, a large object inside an open box (the curated dual-arm S3 Box scene, built-in
//! `dual_arm_box`): plain sampling, oversampling, FK steering and FK steering + local refinement.
//!
//! Run: `cargo run --release --example dual_arm_box [-- SEED]`

use grasp_plugin::steer::{Method, Steer2Grasp, SteerConfig, load_scene};

fn main() {
    let seed = steer2grasp_examples::seed_from_args();
    let scene = load_scene("dual_arm_box").unwrap_or_else(|e| steer2grasp_examples::fail(e));
    let config = SteerConfig::dual_arm();
    let run = |m: Method| {
        Steer2Grasp::dual(scene.clone())
            .method(m)
            .config(config.clone())
            .run(seed)
    };
    steer2grasp_examples::table(
        "dual_arm_box",
        &[Method::Plain, Method::Oversample, Method::Fk, Method::FkLr],
        run,
    );
}
