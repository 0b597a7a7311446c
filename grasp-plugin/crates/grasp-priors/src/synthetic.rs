//! Small synthetic grasp data for tests, examples and benchmarks (the real data sets come from
//! the data pipeline and plug in through [`GraspDataset`](super::GraspDataset)).
//!
//! Each object is a box-surface cloud; its successful grasps sit on three fixed modes (top-down
//! and from both sides along x) with small jitter, its failed grasps are random poses near the
//! object, and its dual-arm pairs combine the two side modes.

use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{Unit, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::FRAC_PI_2;

use super::batch::{InMemoryDataset, ObjectGrasps};

/// The three grasp modes of a box of half-extents `h` centred at `c`: standoff poses whose
/// approach axis (gripper z) points at the box.
pub fn box_modes(c: &Vector3<f64>, h: &Vector3<f64>) -> [SE3; 3] {
    let standoff = 0.1;
    let top = SE3::new(
        SO3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        c + Vector3::new(0.0, 0.0, h.z + standoff),
    );
    let plus_x = SE3::new(
        SO3::from_axis_angle(&Vector3::y_axis(), -FRAC_PI_2),
        c + Vector3::new(h.x + standoff, 0.0, 0.0),
    );
    let minus_x = SE3::new(
        SO3::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
        c - Vector3::new(h.x + standoff, 0.0, 0.0),
    );
    [top, plus_x, minus_x]
}

/// Points on the surface of a box (uniform over faces by area).
pub fn box_cloud(c: &Vector3<f64>, h: &Vector3<f64>, n: usize, rng: &mut StdRng) -> Vec<[f32; 3]> {
    let areas = [h.y * h.z, h.x * h.z, h.x * h.y];
    let total: f64 = areas.iter().sum();
    (0..n)
        .map(|_| {
            let mut u = rng.random::<f64>() * total;
            let mut axis = 0;
            while axis < 2 && u > areas[axis] {
                u -= areas[axis];
                axis += 1;
            }
            let mut p = Vector3::from_fn(|d, _| (rng.random::<f64>() * 2.0 - 1.0) * h[d]);
            p[axis] = if rng.random::<bool>() {
                h[axis]
            } else {
                -h[axis]
            };
            let q = c + p;
            [q.x as f32, q.y as f32, q.z as f32]
        })
        .collect()
}

fn jitter(pose: &SE3, trans_std: f64, rot_std: f64, rng: &mut StdRng) -> SE3 {
    let dt = Vector3::from_fn(|_, _| {
        trans_std * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut *rng)
    });
    let dr = Vector3::from_fn(|_, _| {
        rot_std * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut *rng)
    });
    SE3::new(SO3::exp(&dr) * pose.rotation, pose.translation + dt)
}

/// A data set of `objects` boxes with `grasps` labelled grasps (about 3/4 successful) and
/// `grasps / 2` pairs each, deterministic in `seed`.
pub fn box_dataset(objects: usize, points: usize, grasps: usize, seed: u64) -> InMemoryDataset {
    let mut rng = StdRng::seed_from_u64(seed);
    let objects = (0..objects)
        .map(|_| {
            let c = Vector3::from_fn(|_, _| rng.random::<f64>() * 0.2 - 0.1);
            let h = Vector3::from_fn(|_, _| 0.03 + rng.random::<f64>() * 0.05);
            let modes = box_modes(&c, &h);
            let cloud = box_cloud(&c, &h, points, &mut rng);
            let mut out = ObjectGrasps {
                cloud,
                ..Default::default()
            };
            for _ in 0..grasps {
                if rng.random::<f64>() < 0.75 {
                    let m = modes[rng.random_range(0..3)];
                    out.grasps.push(jitter(&m, 0.005, 0.05, &mut rng));
                    out.labels.push(true);
                } else {
                    let axis = Unit::new_normalize(Vector3::from_fn(|_, _| {
                        StandardNormal.sample(&mut rng)
                    }));
                    let rot =
                        SO3::from_axis_angle(&axis, rng.random::<f64>() * std::f64::consts::PI);
                    let t = c + Vector3::from_fn(|_, _| rng.random::<f64>() * 0.3 - 0.15);
                    out.grasps.push(SE3::new(rot, t));
                    out.labels.push(false);
                }
            }
            for _ in 0..grasps / 2 {
                out.pairs.push([
                    jitter(&modes[1], 0.005, 0.05, &mut rng),
                    jitter(&modes[2], 0.005, 0.05, &mut rng),
                ]);
            }
            out
        })
        .collect();
    InMemoryDataset { objects }
}
