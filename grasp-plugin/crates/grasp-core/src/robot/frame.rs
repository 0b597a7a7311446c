//! A rigid transform stored as a rotation matrix and a translation, plus the SO(3) logarithm.
//!
//! Kinematics composes many transforms per configuration; a `Matrix3` product is cheaper than a
//! quaternion product followed by conversions, and the Jacobian needs the rotation's columns
//! directly (they are the joint axes). Public APIs convert to `Isometry3<f64>` at the boundary.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A rigid transform `x ↦ rot · x + pos` (rotation matrix + translation).
///
/// `rot` is kept orthonormal by construction (products of exact rotations); it is not
/// re-orthonormalised, which is fine for chains of tens of joints in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Rotation part (columns are the frame's axes expressed in the parent frame).
    pub rot: Matrix3<f64>,
    /// Translation part (the frame's origin expressed in the parent frame).
    pub pos: Vector3<f64>,
}

impl Default for Frame {
    fn default() -> Self {
        Self::identity()
    }
}

impl Frame {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
        }
    }

    /// A pure translation.
    pub fn translation(x: f64, y: f64, z: f64) -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::new(x, y, z),
        }
    }

    /// Builds a frame from an URDF `<origin xyz rpy>`: fixed-axis roll-pitch-yaw,
    /// `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (the URDF convention).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rot = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
        Self {
            rot,
            pos: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// Converts from a nalgebra isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Self {
            rot: iso.rotation.to_rotation_matrix().into_inner(),
            pos: iso.translation.vector,
        }
    }

    /// Converts to a nalgebra isometry (the rotation is converted to a unit quaternion).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rot));
        Isometry3::from_parts(Translation3::from(self.pos), q)
    }

    /// Composition `self · other` (apply `other` first).
    #[inline(always)]
    pub fn mul(&self, other: &Frame) -> Frame {
        Frame {
            rot: self.rot * other.rot,
            pos: self.pos + self.rot * other.pos,
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Frame {
        let rt = self.rot.transpose();
        Frame {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// Transforms a point given as a vector.
    #[inline(always)]
    pub fn transform_vec(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.pos + self.rot * p
    }

    /// Transforms a point.
    pub fn transform_point(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.transform_vec(&p.coords))
    }
}

/// SO(3) logarithm of a rotation matrix as a rotation vector (axis · angle, angle in `[0, π]`),
/// robust near π: the one implementation in `manifolds`, re-exported here because kinematics
/// works on matrices.
pub use manifolds::so3::log_matrix as so3_log;

/// Rotation residual `Log(R_target · R(q)ᵀ)` and its norm (the angle between the two
/// orientations), the rotational half of the paper's Eq. (10) residual.
#[inline]
pub fn rotation_residual(target: &Matrix3<f64>, current: &Matrix3<f64>) -> Vector3<f64> {
    so3_log(&(target * current.transpose()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_matches_axis_angle_including_near_pi() {
        for &(axis, angle) in &[
            (Vector3::new(1.0, 2.0, 3.0), 0.3),
            (Vector3::new(0.0, 0.0, 1.0), 1e-9),
            (Vector3::new(-1.0, 0.5, 0.2), std::f64::consts::PI - 1e-7),
            (Vector3::new(0.3, -1.0, 0.2), 2.5),
        ] {
            let a = nalgebra::Unit::new_normalize(axis);
            let r = Rotation3::from_axis_angle(&a, angle).into_inner();
            let log = so3_log(&r);
            assert!((log - a.into_inner() * angle).norm() < 1e-9, "{log:?}");
        }
        assert_eq!(so3_log(&Matrix3::identity()), Vector3::zeros());
    }

    #[test]
    fn rpy_is_fixed_axis_zyx() {
        let f = Frame::from_xyz_rpy([0.0; 3], [0.1, 0.2, 0.3]);
        let expect = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), 0.2)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
        assert!((f.rot - expect.into_inner()).norm() < 1e-12);
    }

    #[test]
    fn isometry_roundtrip_and_inverse() {
        let f = Frame::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 0.6]);
        let g = Frame::from_isometry(&f.to_isometry());
        assert!((f.rot - g.rot).norm() < 1e-12 && (f.pos - g.pos).norm() < 1e-15);
        let id = f.mul(&f.inverse());
        assert!((id.rot - Matrix3::identity()).norm() < 1e-12 && id.pos.norm() < 1e-12);
    }
}
