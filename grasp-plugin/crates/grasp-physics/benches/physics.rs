//! Physics hold-test throughput: single-arm hold tests per second on a box, in parallel over
//! grasps (target ≥ 20 per second on 2 cores), plus one sequential test for the per-test cost.
//!
//! Run: `cargo bench -p grasp-physics --features bench --bench physics -- --warm-up-time 1 --measurement-time 5`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use grasp_core::robot::Gripper;
use grasp_physics::{HoldConfig, HoldObject, hold_test_batch, hold_test_single};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Grasps across a 4 cm box with small, deterministic offsets and yaw: all of them hold, so
/// every test runs the full protocol (closing plus six pulls), the expensive case.
fn box_grasps(g: &Gripper, n: usize) -> Vec<Isometry3<f64>> {
    (0..n)
        .map(|i| {
            let t = i as f64 / n as f64;
            Isometry3::from_parts(
                Translation3::new(0.006 * (t - 0.5), 0.004 * (0.5 - t), -g.finger_center_z),
                UnitQuaternion::from_euler_angles(0.0, 0.0, 0.5 * t),
            )
        })
        .collect()
}

fn hold_tests(c: &mut Criterion) {
    let g = Gripper::franka_hand();
    let object = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).expect("valid box");
    let n = 16;
    let poses = box_grasps(&g, n);
    let default = HoldConfig::default();
    // A cheaper setting for comparison: half the substeps and shorter pulls.
    let fast = HoldConfig {
        solver_iterations: 8,
        pull_duration: 0.25,
        ..HoldConfig::default()
    };
    let mut group = c.benchmark_group("physics_hold_box");
    group.sample_size(10);
    group.throughput(Throughput::Elements(n as u64));
    for (name, cfg) in [("parallel_default", &default), ("parallel_fast", &fast)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let out = hold_test_batch(&object, &g, black_box(&poses), cfg);
                assert!(out.iter().all(|r| r.as_ref().is_ok_and(|r| r.success)));
                out
            })
        });
    }
    group.throughput(Throughput::Elements(1));
    group.bench_function("sequential_default", |b| {
        b.iter(|| hold_test_single(&object, &g, black_box(&poses[0]), &default))
    });
    group.finish();
}

criterion_group!(benches, hold_tests);
criterion_main!(benches);
