//! The template for a research reward: add your own term to the feasibility reward and steer.
//!
//! Here the user term prefers top-down grasps: the gripper's approach axis (its local +Z)
//! should point down. Everything a researcher writes is the `reward_term` call.
//!
//! Run: `cargo run --release --example custom_reward [-- SEED]`

use grasp_plugin::steer::{Method, Steer2Grasp, load_scene};
use nalgebra::{Isometry3, Vector3};

fn main() {
    let seed = steer2grasp_examples::seed_from_args();
    let scene = load_scene("single_arm_shelf").unwrap_or_else(|e| steer2grasp_examples::fail(e));

    // cos of the angle between the approach axis and straight down: 1 top-down, -1 bottom-up.
    let top_down = |pose: &Isometry3<f64>| (pose.rotation * Vector3::z()).dot(&-Vector3::z());

    let plain = Steer2Grasp::single(scene.clone()).method(Method::Fk);
    // The weight sets the trade-off: the term competes with the feasibility terms, so a strong
    // preference buys more top-down grasps at the price of some feasible ones (both printed).
    let custom = plain.clone().reward_term("top_down", 3.0, top_down);

    for (name, run) in [("feasibility only", plain), ("+ top-down term", custom)] {
        let out = run
            .run(seed)
            .unwrap_or_else(|e| steer2grasp_examples::fail(e));
        let mean_down = out.grasps.iter().map(|g| {
            let m = g.poses[0];
            -m[2][2] // row-major: the world z component of the gripper's z axis, negated
        });
        let mean_down = mean_down.sum::<f64>() / out.grasps.len().max(1) as f64;
        println!(
            "{name:>18}: mean cos(approach, down) = {mean_down:+.2}, feasible {:.0}%",
            100.0 * out.summary.feasible
        );
    }
}
