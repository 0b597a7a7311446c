//! Kinematics benchmarks: single-configuration FK / FK+Jacobian (target < 1 µs for the Panda) and
//! multi-start IK throughput on reachable random Panda targets (target ≥ 20,000 targets/s on
//! 2 cores).
//!
//! Run: `cargo bench -p grasp-core --features bench --bench kinematics -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use grasp_core::robot::{Frame, IkConfig, KinScratch, Robot, builtin};
use nalgebra::{Isometry3, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn random_qs(robot: &Robot, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            robot
                .chain()
                .variables()
                .iter()
                .map(|v| {
                    let (lo, hi) = v.sampling_range();
                    rng.random_range(lo..hi)
                })
                .collect()
        })
        .collect()
}

fn single_config(c: &mut Criterion) {
    for robot in [builtin::panda(), builtin::ur5e()] {
        let qs = random_qs(&robot, 256, 1);
        let base = Frame::identity();
        let mut jac = vec![Vector6::zeros(); robot.dof()];
        let mut i = 0usize;
        c.bench_function(&format!("{}/fk_tool", robot.name()), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(robot.fk_tool_frame(&base, black_box(&qs[i])).ok())
            })
        });
        c.bench_function(&format!("{}/fk_jacobian", robot.name()), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(
                    robot
                        .fk_tool_jacobian_into(&base, black_box(&qs[i]), &mut jac)
                        .ok(),
                );
                black_box(&jac);
            })
        });
        let mut scratch = KinScratch::new(&robot);
        let mut out = vec![Vector3::zeros(); robot.num_spheres()];
        c.bench_function(&format!("{}/sphere_centres", robot.name()), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(
                    robot
                        .sphere_centres_into(&base, black_box(&qs[i]), 0.04, &mut scratch, &mut out)
                        .ok(),
                );
                black_box(&out);
            })
        });
    }
}

fn ik_throughput(c: &mut Criterion) {
    let robot = builtin::panda();
    let base = Isometry3::identity();
    let n = 2000;
    let targets = robot
        .fk_tool_batch(&base, &random_qs(&robot, n, 2))
        .unwrap_or_default();
    let cfg = IkConfig::default();
    let mut group = c.benchmark_group("panda/ik_batch");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(10);
    group.bench_function("8_starts_2000_targets", |b| {
        b.iter(|| black_box(robot.ik_batch(&base, &targets, &cfg).ok()))
    });
    group.finish();
}

criterion_group!(benches, single_config, ik_throughput);
criterion_main!(benches);
