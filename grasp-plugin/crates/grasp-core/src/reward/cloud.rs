//! Where the object point cloud `P` of Eq. 12 comes from.
//!
//! The paper evaluates arm–object clearance against the *observed* cloud. Scene files may carry
//! one (`point_cloud`), but the shipped example scenes describe the object only by its primitive
//! geometry, so an evaluator can also sample the object's surface. Sampling is area-uniform and
//! seeded, so the same seed always gives the same cloud (and therefore the same rewards).

use std::f64::consts::TAU;

use nalgebra::{Point3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::error::RewardError;
use crate::object::sampling::SampleOptions;
use crate::scene::{ObjectGeometry, PointCloud, Scene, SceneObject};
use crate::weighted::draw_index;

/// Default number of surface samples when a cloud has to be synthesised: the paper's clouds are
/// of this order, and the k-d tree query cost grows only logarithmically with it.
pub const DEFAULT_SAMPLED_POINTS: usize = 2048;

/// The source of the object point cloud.
#[derive(Debug, Clone, PartialEq)]
pub enum CloudSource {
    /// The scene's `point_cloud`; construction fails with [`RewardError::MissingCloud`] without one.
    Scene,
    /// The scene's cloud if it has one, otherwise `points` samples of the object's surface
    /// (default, with [`DEFAULT_SAMPLED_POINTS`]).
    SceneOrSampled {
        /// Number of surface samples if the scene has no cloud.
        points: usize,
    },
    /// Always sample the object's surface, ignoring any cloud in the scene.
    Sampled {
        /// Number of surface samples.
        points: usize,
    },
    /// An explicit cloud in the world frame.
    Given(PointCloud),
}

impl Default for CloudSource {
    fn default() -> Self {
        CloudSource::SceneOrSampled {
            points: DEFAULT_SAMPLED_POINTS,
        }
    }
}

impl CloudSource {
    /// Resolves the source against a scene; `seed` drives surface sampling.
    pub fn resolve(&self, scene: &Scene, seed: u64) -> Result<PointCloud, RewardError> {
        match self {
            CloudSource::Scene => scene
                .point_cloud()
                .cloned()
                .ok_or(RewardError::MissingCloud),
            CloudSource::SceneOrSampled { points } => match scene.point_cloud() {
                Some(c) => Ok(c.clone()),
                None => sample_object_surface(scene.object(), *points, seed),
            },
            CloudSource::Sampled { points } => sample_object_surface(scene.object(), *points, seed),
            CloudSource::Given(c) => {
                if c.is_empty() {
                    Err(RewardError::EmptyCloud)
                } else {
                    Ok(c.clone())
                }
            }
        }
    }
}

/// `n` points distributed uniformly by area over the object's surface, in the world frame.
pub fn sample_object_surface(
    object: &SceneObject,
    n: usize,
    seed: u64,
) -> Result<PointCloud, RewardError> {
    if n == 0 {
        return Err(RewardError::EmptyCloud);
    }
    let dims: Vec<f64> = match &object.geometry {
        ObjectGeometry::Box { half_extents } => half_extents.iter().copied().collect(),
        ObjectGeometry::Cylinder { radius, height } => vec![*radius, *height],
        ObjectGeometry::Sphere { radius } => vec![*radius],
        ObjectGeometry::Mesh { .. } | ObjectGeometry::Procedural { .. } => Vec::new(),
    };
    // Scene files guarantee positive sizes, but a SceneObject can be built by hand; a zero or
    // negative size would make the samplers' ranges empty.
    if dims.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(RewardError::CloudSampling(format!(
            "object dimensions {dims:?} must be positive and finite"
        )));
    }
    let mut rng = StdRng::seed_from_u64(seed);
    let local: Vec<Point3<f64>> = match &object.geometry {
        ObjectGeometry::Box { half_extents } => sample_box(half_extents, n, &mut rng),
        ObjectGeometry::Cylinder { radius, height } => {
            sample_cylinder(*radius, *height, n, &mut rng)
        }
        ObjectGeometry::Sphere { radius } => (0..n)
            .map(|_| Point3::from(unit_vector(&mut rng) * *radius))
            .collect(),
        ObjectGeometry::Mesh { mesh, .. } | ObjectGeometry::Procedural { mesh, .. } => {
            // The object library's area-weighted sampler; its normals are not needed here.
            crate::object::sampling::sample_surface(mesh, &SampleOptions::new(n), &mut rng)
                .map_err(|e| RewardError::CloudSampling(format!("object mesh: {e}")))?
                .points()
                .to_vec()
        }
    };
    let world = local.iter().map(|p| object.pose * p).collect();
    PointCloud::new(world, None).map_err(|e| RewardError::CloudSampling(e.to_string()))
}

/// A uniformly distributed unit vector (normalised Gaussian, rejecting the measure-zero origin).
fn unit_vector(rng: &mut StdRng) -> Vector3<f64> {
    loop {
        let v: Vector3<f64> = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n2 = v.norm_squared();
        // Rejection from the cube to the ball keeps the direction uniform.
        if n2 > 1e-12 && n2 <= 1.0 {
            return v / n2.sqrt();
        }
    }
}

fn sample_box(h: &Vector3<f64>, n: usize, rng: &mut StdRng) -> Vec<Point3<f64>> {
    // Face pairs normal to X, Y, Z with areas 4 h_y h_z etc.
    let areas = [h.y * h.z, h.x * h.z, h.x * h.y];
    let total: f64 = areas.iter().sum();
    (0..n)
        .map(|_| {
            let axis = draw_index(&areas, total, rng);
            let mut p = Vector3::new(
                rng.random_range(-h.x..=h.x),
                rng.random_range(-h.y..=h.y),
                rng.random_range(-h.z..=h.z),
            );
            p[axis] = if rng.random_bool(0.5) {
                h[axis]
            } else {
                -h[axis]
            };
            Point3::from(p)
        })
        .collect()
}

fn sample_cylinder(r: f64, height: f64, n: usize, rng: &mut StdRng) -> Vec<Point3<f64>> {
    let half = 0.5 * height;
    // Side area 2πrh versus two caps of πr² each.
    let areas = [TAU * r * height, TAU * 0.5 * r * r];
    let total = areas[0] + areas[1];
    (0..n)
        .map(|_| {
            let a = rng.random_range(0.0..TAU);
            if draw_index(&areas, total, rng) == 0 {
                Point3::new(r * a.cos(), r * a.sin(), rng.random_range(-half..=half))
            } else {
                // sqrt keeps the cap samples uniform in area.
                let rho = r * rng.random_range(0.0f64..=1.0).sqrt();
                let z = if rng.random_bool(0.5) { half } else { -half };
                Point3::new(rho * a.cos(), rho * a.sin(), z)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    fn object(geometry: ObjectGeometry) -> SceneObject {
        SceneObject {
            name: None,
            pose: Isometry3::translation(1.0, 2.0, 3.0),
            geometry,
        }
    }

    #[test]
    fn samples_lie_on_the_surface_and_are_seeded() {
        let h = Vector3::new(0.1, 0.05, 0.02);
        let o = object(ObjectGeometry::Box { half_extents: h });
        let c = sample_object_surface(&o, 500, 7).unwrap();
        assert_eq!(c.len(), 500);
        for p in c.points() {
            let l = p - Vector3::new(1.0, 2.0, 3.0);
            let on_face = (0..3).any(|i| (l[i].abs() - h[i]).abs() < 1e-12);
            assert!(
                on_face && (0..3).all(|i| l[i].abs() <= h[i] + 1e-12),
                "{l:?}"
            );
        }
        assert_eq!(c, sample_object_surface(&o, 500, 7).unwrap());
        assert_ne!(c, sample_object_surface(&o, 500, 8).unwrap());

        let o = object(ObjectGeometry::Cylinder {
            radius: 0.03,
            height: 0.1,
        });
        for p in sample_object_surface(&o, 300, 1).unwrap().points() {
            let l = p.coords - Vector3::new(1.0, 2.0, 3.0);
            let rho = l.xy().norm();
            assert!((rho - 0.03).abs() < 1e-12 || (l.z.abs() - 0.05).abs() < 1e-12);
        }
        let o = object(ObjectGeometry::Sphere { radius: 0.2 });
        for p in sample_object_surface(&o, 100, 1).unwrap().points() {
            assert!(((p - Point3::new(1.0, 2.0, 3.0)).norm() - 0.2).abs() < 1e-12);
        }
        assert_eq!(
            sample_object_surface(&o, 0, 1).unwrap_err(),
            RewardError::EmptyCloud
        );
    }
}
