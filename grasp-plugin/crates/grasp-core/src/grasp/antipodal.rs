//! Antipodal grasp sampling for a parallel-jaw gripper, the way ACRONYM-style datasets are made.
//!
//! For a surface point `p₁` with outward normal `n₁`, a ray is cast into the object along a
//! direction drawn inside the friction cone around `−n₁`; where it leaves the object is the
//! opposite contact `p₂`. The pair is antipodal when the closing line `p₁ → p₂` lies inside both
//! friction cones (half-angle `atan μ`) and the gripper can span it (`width ≤ max opening −
//! margin`). Each pair yields grasps with the closing axis (gripper X) along the line, the
//! contact midpoint between the finger pads at a few depths, and the approach (gripper +Z)
//! rotated about the closing axis; a grasp is kept only if the open gripper (palm and both
//! fingers at the largest opening) does not intersect the object.
//!
//! Poses are of the gripper base frame in the GraspGen convention (`robot::gripper`): origin
//! where the gripper mounts, +Z approach, X closing.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use parry3d_f64::shape::{Cuboid, TriMesh};
use rand::{Rng, RngExt};

use super::quality::Contact;
use crate::robot::Gripper;
use crate::scene::TriangleMesh;
use crate::scene::obstacle::{ObstacleError, solid_trimesh, to_dvec, to_pose};

/// Settings of the sampler.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AntipodalConfig {
    /// Coulomb friction coefficient μ of the antipodal test. Default 0.5.
    pub friction: f64,
    /// Ray directions are drawn within this fraction of the friction cone's half-angle, so that
    /// pairs are not all exactly normal-to-normal. Default 0.5.
    pub cone_fraction: f64,
    /// Approach directions per contact pair, evenly spaced about the closing axis with a random
    /// offset. Default 8.
    pub approaches: usize,
    /// Depths of the contact midpoint between the finger pads per approach. Default 2.
    pub depths: usize,
    /// Opening kept free beyond the contact width (m). Default 0.01.
    pub width_margin: f64,
}

impl Default for AntipodalConfig {
    fn default() -> Self {
        AntipodalConfig {
            friction: 0.5,
            cone_fraction: 0.5,
            approaches: 8,
            depths: 2,
            width_margin: 0.01,
        }
    }
}

/// A sampled grasp and the contacts it was built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntipodalGrasp {
    /// Gripper-base pose in the object frame.
    pub pose: Isometry3<f64>,
    /// Distance between the two contacts (m): the width the jaws close to.
    pub width: f64,
    /// The two contacts, on the −X and +X finger sides.
    pub contacts: [Contact; 2],
}

/// An object as a closed surface that rays and boxes can be tested against.
pub struct SolidObject {
    mesh: TriMesh,
}

impl SolidObject {
    /// Wraps a watertight mesh (welded and oriented outward here).
    pub fn new(mesh: &TriangleMesh) -> Result<Self, ObstacleError> {
        Ok(SolidObject {
            mesh: solid_trimesh(mesh)?,
        })
    }

    /// Where a ray from just inside `p` along `dir` leaves the object, with the outward normal
    /// there; `None` if it never does (a degenerate start).
    pub fn exit(&self, p: &Point3<f64>, dir: &Vector3<f64>, max_len: f64) -> Option<Contact> {
        let ray = Ray::new(to_dvec(&(p + dir * 1e-7)), to_dvec(&Point3::from(*dir)));
        let hit = self
            .mesh
            .cast_local_ray_and_get_normal(&ray, max_len, false)?;
        let n = Vector3::new(hit.normal.x, hit.normal.y, hit.normal.z);
        // Leaving the solid, the outward normal points along the ray whatever side parry reports.
        let n = if n.dot(dir) < 0.0 { -n } else { n };
        let point = p + dir * (1e-7 + hit.time_of_impact);
        Some(Contact {
            point,
            normal: n.normalize(),
        })
    }

    /// The first point where a ray from outside the object, from `origin` along the unit `dir`,
    /// enters it, within `max_len`; with the outward normal there.
    pub fn entry(&self, origin: &Point3<f64>, dir: &Vector3<f64>, max_len: f64) -> Option<Contact> {
        let ray = Ray::new(to_dvec(origin), to_dvec(&Point3::from(*dir)));
        let hit = self
            .mesh
            .cast_local_ray_and_get_normal(&ray, max_len, true)?;
        let n = Vector3::new(hit.normal.x, hit.normal.y, hit.normal.z);
        // Entering the solid, the outward normal points against the ray.
        let n = if n.dot(dir) > 0.0 { -n } else { n };
        Some(Contact {
            point: origin + dir * hit.time_of_impact,
            normal: n.normalize(),
        })
    }

    /// Whether the gripper at `pose` with its jaws `width` apart intersects the object (touching
    /// surfaces or a gripper box inside the object).
    pub fn collides_with(&self, gripper: &Gripper, pose: &Isometry3<f64>, width: f64) -> bool {
        let Ok(solids) = gripper.solids(width) else {
            return true;
        };
        solids.iter().any(|b| {
            let box_pose = pose * Translation3::from(b.center);
            let cuboid = Cuboid::new(to_dvec(&Point3::from(b.half_extents)));
            let inside = self
                .mesh
                .contains_local_point(to_dvec(&Point3::from(box_pose.translation.vector)));
            let touching = parry3d_f64::query::intersection_test(
                &to_pose(&box_pose),
                &cuboid,
                &to_pose(&Isometry3::identity()),
                &self.mesh,
            )
            .map_or(true, |i| i.intersecting);
            inside || touching
        })
    }

    /// Unsigned distance from `p` to the surface.
    pub fn surface_distance(&self, p: &Point3<f64>) -> f64 {
        self.mesh.distance_to_local_point(to_dvec(p), false)
    }
}

/// Angle between two vectors (rad).
fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// A unit vector within `half_angle` of the unit vector `axis`, uniform in solid angle.
fn within_cone(axis: &Vector3<f64>, half_angle: f64, rng: &mut dyn Rng) -> Vector3<f64> {
    let cos_max = half_angle.cos();
    let c = 1.0 - rng.random::<f64>() * (1.0 - cos_max);
    let s = (1.0 - c * c).max(0.0).sqrt();
    let phi = 2.0 * std::f64::consts::PI * rng.random::<f64>();
    let (t1, t2) = perpendiculars(axis);
    (axis * c + (t1 * phi.cos() + t2 * phi.sin()) * s).normalize()
}

/// Two unit vectors perpendicular to the unit `v` and to each other.
fn perpendiculars(v: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = v.cross(&helper).normalize();
    (t1, v.cross(&t1))
}

/// The antipodal contact pair starting at surface point `p` (outward normal `n`), if any.
pub fn contact_pair(
    object: &SolidObject,
    p: &Point3<f64>,
    n: &Vector3<f64>,
    gripper: &Gripper,
    config: &AntipodalConfig,
    rng: &mut dyn Rng,
) -> Option<[Contact; 2]> {
    let cone = config.friction.atan();
    let inward = -n.normalize();
    let dir = within_cone(&inward, config.cone_fraction * cone, rng);
    let far = object.exit(p, &dir, gripper.max_opening + 1.0)?;
    let width = (far.point - p).norm();
    if width > gripper.max_opening - config.width_margin || width < gripper.min_opening {
        return None;
    }
    let line = (far.point - p) / width;
    // Finger 1 pushes along the line into the object, finger 2 against it.
    if angle(&line, &inward) > cone || angle(&-line, &-far.normal) > cone {
        return None;
    }
    Some([
        Contact {
            point: *p,
            normal: inward * -1.0,
        },
        far,
    ])
}

/// Grasp poses for one antipodal pair: approaches about the closing axis × pad depths, keeping
/// those whose open gripper does not touch the object.
pub fn grasps_for_pair(
    object: &SolidObject,
    pair: [Contact; 2],
    gripper: &Gripper,
    config: &AntipodalConfig,
    rng: &mut dyn Rng,
    out: &mut Vec<AntipodalGrasp>,
) {
    let [c1, c2] = pair;
    let width = (c2.point - c1.point).norm();
    let x = (c2.point - c1.point) / width;
    let mid = c1.point + (c2.point - c1.point) * 0.5;
    let (b1, b2) = perpendiculars(&x);
    // The finger pads span z ∈ [centre − half, fingertip]; keep the contacts on the pads.
    let pad_top = gripper.fingertip_depth - 0.005;
    let pad_bottom = (gripper.finger_center_z - 0.5 * gripper.finger_half_extents.z).min(pad_top);
    let offset: f64 = rng.random();
    for k in 0..config.approaches {
        let theta = 2.0 * std::f64::consts::PI * (k as f64 + offset) / config.approaches as f64;
        let z = b1 * theta.cos() + b2 * theta.sin();
        let y = z.cross(&x);
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            Matrix3::from_columns(&[x, y, z]),
        ));
        for j in 0..config.depths {
            let frac = if config.depths > 1 {
                j as f64 / (config.depths - 1) as f64
            } else {
                0.5
            };
            let depth = pad_bottom + frac * (pad_top - pad_bottom);
            let origin = mid - z * depth;
            let pose = Isometry3::from_parts(Translation3::from(origin.coords), rotation);
            if !object.collides_with(gripper, &pose, gripper.max_opening) {
                out.push(AntipodalGrasp {
                    pose,
                    width,
                    contacts: pair,
                });
            }
        }
    }
}

/// Samples antipodal grasps from surface points with outward normals (e.g. an area-weighted
/// surface sample), trying one ray per point.
pub fn sample_grasps(
    object: &SolidObject,
    surface: &[(Point3<f64>, Vector3<f64>)],
    gripper: &Gripper,
    config: &AntipodalConfig,
    rng: &mut dyn Rng,
) -> Vec<AntipodalGrasp> {
    let mut out = Vec::new();
    for (p, n) in surface {
        if let Some(pair) = contact_pair(object, p, n, gripper, config, rng) {
            grasps_for_pair(object, pair, gripper, config, rng, &mut out);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::mesh::box_mesh;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    /// Points on every face of a box with half extents `h`, with outward normals.
    fn box_surface(
        h: &Vector3<f64>,
        per_face: usize,
        rng: &mut StdRng,
    ) -> Vec<(Point3<f64>, Vector3<f64>)> {
        let mut out = Vec::new();
        for axis in 0..3 {
            for s in [1.0, -1.0] {
                for _ in 0..per_face {
                    let mut p = Vector3::new(
                        h.x * (2.0 * rng.random::<f64>() - 1.0),
                        h.y * (2.0 * rng.random::<f64>() - 1.0),
                        h.z * (2.0 * rng.random::<f64>() - 1.0),
                    );
                    p[axis] = s * h[axis];
                    let mut n = Vector3::zeros();
                    n[axis] = s;
                    out.push((Point3::from(p), n));
                }
            }
        }
        out
    }

    #[test]
    fn box_grasps_span_the_narrow_faces_and_stay_clear() {
        let h = Vector3::new(0.03, 0.02, 0.05);
        let object = SolidObject::new(&box_mesh(h)).unwrap();
        let gripper = Gripper::franka_hand();
        let mut rng = StdRng::seed_from_u64(3);
        let surface = box_surface(&h, 40, &mut rng);
        let grasps = sample_grasps(
            &object,
            &surface,
            &gripper,
            &AntipodalConfig::default(),
            &mut rng,
        );
        assert!(grasps.len() > 50, "only {} grasps", grasps.len());
        let cone = 0.5f64.atan();
        let mut widths = std::collections::BTreeSet::new();
        for g in &grasps {
            // 10 cm across z exceeds the 8 cm stroke; only the 6 and 4 cm spans are possible,
            // give or take the tilt allowed inside the friction cone.
            assert!(g.width <= 0.08 - 0.01 + 1e-9);
            widths.insert((g.width * 100.0).round() as i64);
            for c in &g.contacts {
                assert!(object.surface_distance(&c.point) < 1e-6);
            }
            let line = (g.contacts[1].point - g.contacts[0].point).normalize();
            assert!(angle(&line, &-g.contacts[0].normal) <= cone + 1e-9);
            assert!(angle(&-line, &-g.contacts[1].normal) <= cone + 1e-9);
            // The closing axis is the gripper's X.
            assert!((g.pose.rotation * Vector3::x()).cross(&line).norm() < 1e-9);
            assert!(!object.collides_with(&gripper, &g.pose, gripper.max_opening));
        }
        assert!(widths.iter().all(|w| (4..=7).contains(w)), "{widths:?}");
    }

    #[test]
    fn a_box_wider_than_the_stroke_gives_nothing() {
        let h = Vector3::new(0.06, 0.06, 0.06);
        let object = SolidObject::new(&box_mesh(h)).unwrap();
        let mut rng = StdRng::seed_from_u64(1);
        let surface = box_surface(&h, 20, &mut rng);
        assert!(
            sample_grasps(
                &object,
                &surface,
                &Gripper::franka_hand(),
                &AntipodalConfig::default(),
                &mut rng
            )
            .is_empty()
        );
    }

    #[test]
    fn a_gripper_inside_or_through_the_object_collides() {
        let h = Vector3::new(0.03, 0.02, 0.05);
        let object = SolidObject::new(&box_mesh(h)).unwrap();
        let gripper = Gripper::franka_hand();
        // Gripper base at the box centre: the palm is inside.
        assert!(object.collides_with(&gripper, &Isometry3::identity(), gripper.max_opening));
        // Far away: free.
        let far = Isometry3::translation(1.0, 0.0, 0.0);
        assert!(!object.collides_with(&gripper, &far, gripper.max_opening));
    }

    #[test]
    fn same_seed_same_grasps() {
        let h = Vector3::new(0.03, 0.02, 0.05);
        let object = SolidObject::new(&box_mesh(h)).unwrap();
        let run = || {
            let mut rng = StdRng::seed_from_u64(9);
            let surface = box_surface(&h, 10, &mut rng);
            sample_grasps(
                &object,
                &surface,
                &Gripper::franka_hand(),
                &AntipodalConfig::default(),
                &mut rng,
            )
        };
        assert_eq!(run(), run());
    }
}
