//! Labels for an arbitrary gripper pose without physics: where would the closing jaws touch, and
//! would those two contacts hold by friction?
//!
//! The fingers start fully open; rays from a grid over each finger's pad along the closing axis
//! find the first point of the object the finger would reach. The grasp is *analytically successful*
//! when the open gripper does not intersect the object, both fingers reach it within the
//! stroke, each pushing direction lies inside its contact's friction cone, and the two contacts
//! are in (soft-finger) force closure. The physics hold test refines this label where it is run.

use nalgebra::{Isometry3, Point3, Vector3};

use super::antipodal::SolidObject;
use super::quality::{Contact, QualityModel, grasp_quality};
use crate::robot::Gripper;

/// Where on a finger pad rays are cast, as fractions of its half extents (y across the pad, z
/// along the approach): the centre, the four edge midpoints and the four corners.
const PAD_GRID: [(f64, f64); 9] = [
    (0.0, 0.0),
    (0.9, 0.0),
    (-0.9, 0.0),
    (0.0, 0.9),
    (0.0, -0.9),
    (0.9, 0.9),
    (-0.9, 0.9),
    (0.9, -0.9),
    (-0.9, -0.9),
];

/// What closing the jaws at a pose would do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosingOutcome {
    /// The two contacts (−X finger side first), if both fingers reach the object.
    pub contacts: Option<[Contact; 2]>,
    /// Width between the contacts (m), 0 if they do not both exist.
    pub width: f64,
    /// The open gripper intersects the object.
    pub collides: bool,
    /// Both pushing directions lie inside their friction cones.
    pub friction_ok: bool,
    /// ε-quality of the contacts (0 without contacts or closure).
    pub quality: f64,
}

impl ClosingOutcome {
    /// The analytic success label.
    pub fn success(&self) -> bool {
        !self.collides && self.contacts.is_some() && self.friction_ok && self.quality > 0.0
    }
}

/// Closes the gripper at `pose` (object frame) on `object`; `com`/`rho` scale the quality.
pub fn close_jaws(
    object: &SolidObject,
    gripper: &Gripper,
    pose: &Isometry3<f64>,
    com: &Point3<f64>,
    rho: f64,
    friction: f64,
    model: &QualityModel,
) -> ClosingOutcome {
    let collides = object.collides_with(gripper, pose, gripper.max_opening);
    let x = pose.rotation * Vector3::x();
    let half = 0.5 * gripper.max_opening;
    let reach = gripper.max_opening - gripper.min_opening;
    // Each finger's inner face is a pad; the finger stops at the first point of the object any
    // part of the pad meets, so cast a grid of rays over the pad and keep the nearest hit.
    let (hy, hz) = (gripper.finger_half_extents.y, gripper.finger_half_extents.z);
    let first_touch = |side: f64| {
        let dir = x * -side;
        let mut best: Option<(f64, Contact)> = None;
        for (fy, fz) in PAD_GRID {
            let start = Point3::new(side * half, fy * hy, gripper.finger_center_z + fz * hz);
            let origin = pose * start;
            if let Some(c) = object.entry(&origin, &dir, reach) {
                let travel = (c.point - origin).norm();
                if best.is_none_or(|(t, _)| travel < t) {
                    best = Some((travel, c));
                }
            }
        }
        best.map(|(_, c)| c)
    };
    // The −X finger moves towards +X and the +X finger towards −X.
    let from_minus = first_touch(-1.0);
    let from_plus = first_touch(1.0);
    let (Some(a), Some(b)) = (from_minus, from_plus) else {
        return ClosingOutcome {
            contacts: None,
            width: 0.0,
            collides,
            friction_ok: false,
            quality: 0.0,
        };
    };
    let width = (b.point - a.point).dot(&x);
    if width <= 0.0 {
        // The rays crossed inside a thin part: the fingers would meet before both touch.
        return ClosingOutcome {
            contacts: None,
            width: 0.0,
            collides,
            friction_ok: false,
            quality: 0.0,
        };
    }
    let cone = friction.atan();
    let within = |push: Vector3<f64>, c: &Contact| push.angle(&-c.normal) <= cone;
    let friction_ok = within(x, &a) && within(-x, &b);
    let contacts = [a, b];
    let quality = if friction_ok {
        grasp_quality(&contacts, com, rho, model)
    } else {
        0.0
    };
    ClosingOutcome {
        contacts: Some(contacts),
        width,
        collides,
        friction_ok,
        quality,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::mesh::box_mesh;
    use nalgebra::{Rotation3, Translation3, UnitQuaternion};

    fn top_down(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
        // Approach straight down (+Z of the gripper = −Z of the object), closing along yaw.
        let r = Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0)
            * Rotation3::from_euler_angles(0.0, 0.0, yaw);
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }

    #[test]
    fn closing_across_a_box_succeeds_and_on_air_fails() {
        let h = Vector3::new(0.03, 0.02, 0.05);
        let object = SolidObject::new(&box_mesh(h)).unwrap();
        let g = Gripper::franka_hand();
        let m = QualityModel::default();
        // Pad centre 1 cm below the top face.
        let z = h.z + g.finger_center_z - 0.01;
        let good = close_jaws(
            &object,
            &g,
            &top_down(0.0, 0.0, z, 0.0),
            &Point3::origin(),
            0.05,
            0.5,
            &m,
        );
        assert!(good.success(), "{good:?}");
        assert!((good.width - 0.06).abs() < 1e-9);
        // Beside the box: the jaws close on air.
        let air = close_jaws(
            &object,
            &g,
            &top_down(0.2, 0.0, z, 0.0),
            &Point3::origin(),
            0.05,
            0.5,
            &m,
        );
        assert!(!air.success() && air.contacts.is_none());
        // Straight through the box: the open gripper collides.
        let inside = close_jaws(
            &object,
            &g,
            &top_down(0.0, 0.0, 0.0, 0.0),
            &Point3::origin(),
            0.05,
            0.5,
            &m,
        );
        assert!(inside.collides && !inside.success());
        // Rotated 60° about the approach: the faces are hit obliquely, outside the cone of μ = 0.5.
        let oblique = close_jaws(
            &object,
            &g,
            &top_down(0.0, 0.0, z, 1.05),
            &Point3::origin(),
            0.05,
            0.5,
            &m,
        );
        assert!(!oblique.friction_ok && !oblique.success(), "{oblique:?}");
    }
}
