//! Clearance queries as the steering calls them once per particle:
//! - `min_clearance`: 60 collision spheres vs. 4 walls + a table + a floor (paper Eq. 11);
//! - `bottom_k_mean`: 60 spheres vs. a 2,048-point observed cloud (paper Eq. 12b), with the
//!   k-d tree and with brute force for comparison.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::scene::{CloudIndex, PointCloud, Scene};
use nalgebra::Point3;

const SCENE: &str = r#"
[[robots]]
name = "arm"
model = "panda"

[[obstacles]]
name = "floor"
pose = { xyz = [0.0, 0.0, -0.001] }
shape = { type = "plane" }

[[obstacles]]
name = "table"
pose = { xyz = [0.6, 0.0, 0.375] }
shape = { type = "box", size = [0.8, 0.8, 0.05] }

[[obstacles]]
name = "wall_n"
pose = { xyz = [0.6, 1.0, 1.0] }
shape = { type = "box", size = [2.0, 0.05, 2.0] }

[[obstacles]]
name = "wall_s"
pose = { xyz = [0.6, -1.0, 1.0] }
shape = { type = "box", size = [2.0, 0.05, 2.0] }

[[obstacles]]
name = "wall_e"
pose = { xyz = [1.6, 0.0, 1.0] }
shape = { type = "box", size = [0.05, 2.0, 2.0] }

[[obstacles]]
name = "wall_w"
pose = { xyz = [-0.4, 0.0, 1.0], rpy = [0.0, 0.0, 0.1] }
shape = { type = "box", size = [0.05, 2.0, 2.0] }

[object]
pose = { xyz = [0.6, 0.0, 0.45] }
shape = { type = "cylinder", radius = 0.04, height = 0.1 }
"#;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// 60 spheres spread like an arm + gripper reaching from the base to above the object.
fn spheres(rng: &mut Lcg) -> (Vec<Point3<f64>>, Vec<f64>) {
    let centers = (0..60)
        .map(|i| {
            let t = i as f64 / 59.0;
            Point3::new(
                0.6 * t + 0.02 * rng.next(),
                0.1 * (t * 6.0).sin() + 0.02 * rng.next(),
                0.3 + 0.4 * t * (1.0 - t) + 0.15,
            )
        })
        .collect();
    let radii = (0..60).map(|_| 0.02 + 0.04 * rng.next()).collect();
    (centers, radii)
}

fn bench(c: &mut Criterion) {
    let scene = Scene::from_toml_str(SCENE, "bench.toml", None).expect("bench scene is valid");
    let mut rng = Lcg(1);
    let (centers, radii) = spheres(&mut rng);
    c.bench_function("min_clearance/60_spheres_4_walls_table_floor", |b| {
        b.iter(|| scene.min_clearance(black_box(&centers), black_box(&radii)))
    });

    let pts: Vec<_> = (0..2048)
        .map(|_| {
            let z = 2.0 * rng.next() - 1.0;
            let phi = std::f64::consts::TAU * rng.next();
            let s = (1.0 - z * z).sqrt();
            Point3::new(
                0.6 + 0.04 * s * phi.cos(),
                0.04 * s * phi.sin(),
                0.45 + 0.05 * z,
            )
        })
        .collect();
    let cloud = PointCloud::new(pts.clone(), None).expect("finite cloud");
    let index = CloudIndex::new(&cloud);
    // Spheres near the object, as in the final grasp approach.
    let near: Vec<_> = centers
        .iter()
        .map(|p| Point3::new(0.45 + 0.25 * (p.x / 0.6), p.y, p.z))
        .collect();
    for k in [1, 32] {
        c.bench_function(
            &format!("bottom_k_mean/60_spheres_2048_points_k{k}/kdtree"),
            |b| b.iter(|| index.bottom_k_mean(black_box(&near), black_box(&radii), k)),
        );
    }
    c.bench_function(
        "bottom_k_mean/60_spheres_2048_points_k32/brute_force",
        |b| {
            b.iter(|| {
                let mut v: Vec<f64> = Vec::with_capacity(60 * 2048);
                for (c, r) in near.iter().zip(&radii) {
                    v.extend(pts.iter().map(|p| (p - c).norm() - r));
                }
                v.select_nth_unstable_by(31, f64::total_cmp);
                v[..32].iter().sum::<f64>() / 32.0
            })
        },
    );
    c.bench_function("cloud_index/build_2048", |b| {
        b.iter(|| CloudIndex::new(black_box(&cloud)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
