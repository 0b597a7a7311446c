//! Forward kinematics of a [`Chain`].
//!
//! The hot path (`Chain::tip_frame_unchecked`, behind [`Chain::fk_frame`]) walks the joints once with `Matrix3`/`Vector3`
//! arithmetic and no allocation. Axis-aligned joint axes (all shipped robots) rotate two columns
//! with one `sin_cos` instead of building a Rodrigues matrix.

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::RobotError;
use super::chain::{AxisKind, Chain, ChainJoint, JointKind};
use super::frame::Frame;

/// `rot · R_axis(θ)` for a unit axis given in the joint frame.
#[inline(always)]
fn rotate_about(rot: &Matrix3<f64>, joint: &ChainJoint, theta: f64) -> Matrix3<f64> {
    let mut r = *rot;
    match joint.axis_kind {
        AxisKind::Z(s) => {
            let (sn, cs) = (s * theta).sin_cos();
            let (c0, c1) = (rot.column(0).into_owned(), rot.column(1).into_owned());
            r.set_column(0, &(c0 * cs + c1 * sn));
            r.set_column(1, &(c1 * cs - c0 * sn));
        }
        AxisKind::X(s) => {
            let (sn, cs) = (s * theta).sin_cos();
            let (c1, c2) = (rot.column(1).into_owned(), rot.column(2).into_owned());
            r.set_column(1, &(c1 * cs + c2 * sn));
            r.set_column(2, &(c2 * cs - c1 * sn));
        }
        AxisKind::Y(s) => {
            let (sn, cs) = (s * theta).sin_cos();
            let (c0, c2) = (rot.column(0).into_owned(), rot.column(2).into_owned());
            r.set_column(0, &(c0 * cs - c2 * sn));
            r.set_column(2, &(c2 * cs + c0 * sn));
        }
        AxisKind::General => {
            let a = joint.axis;
            let (sn, cs) = theta.sin_cos();
            let k = a.cross_matrix();
            let rr = Matrix3::identity() + k * sn + k * k * (1.0 - cs);
            r = rot * rr;
        }
    }
    r
}

/// Advances `cur` through one moving joint with joint value `theta`. Returns the new frame and,
/// for the Jacobian, the joint origin and the world-frame unit axis.
#[inline(always)]
pub(crate) fn step(
    cur: &Frame,
    joint: &ChainJoint,
    theta: f64,
) -> (Frame, Vector3<f64>, Vector3<f64>) {
    let r0 = cur.rot * joint.origin.rot;
    let p0 = cur.pos + cur.rot * joint.origin.pos;
    let axis_w = match joint.axis_kind {
        AxisKind::X(s) => r0.column(0) * s,
        AxisKind::Y(s) => r0.column(1) * s,
        AxisKind::Z(s) => r0.column(2) * s,
        AxisKind::General => r0 * joint.axis,
    };
    match joint.kind {
        JointKind::Prismatic => (
            Frame {
                rot: r0,
                pos: p0 + axis_w * theta,
            },
            p0,
            axis_w,
        ),
        _ => (
            Frame {
                rot: rotate_about(&r0, joint, theta),
                pos: p0,
            },
            p0,
            axis_w,
        ),
    }
}

/// Value of a chain joint given the configuration (applies mimic multiplier/offset).
#[inline(always)]
pub(crate) fn joint_value(joint: &ChainJoint, q: &[f64]) -> f64 {
    joint.multiplier * q[joint.variable] + joint.offset
}

impl Chain {
    /// Tip-link frame (times `tool`) relative to `base`, without checking `q`. `q.len()` must be
    /// [`Chain::dof`]; shorter slices panic on indexing, so public callers go through the checked
    /// functions.
    #[inline]
    pub(crate) fn tip_frame_unchecked(&self, base: &Frame, q: &[f64], tool: &Frame) -> Frame {
        let mut cur = *base;
        for j in &self.joints {
            cur = step(&cur, j, joint_value(j, q)).0;
        }
        cur.mul(&self.tip_offset).mul(tool)
    }

    /// Frames of all chain frames (`num_frames()` entries, see the module docs of
    /// [`super::chain`]) written into `out`, unchecked.
    pub(crate) fn frames_unchecked(&self, base: &Frame, q: &[f64], out: &mut [Frame]) {
        out[0] = *base;
        for (k, j) in self.joints.iter().enumerate() {
            out[k + 1] = step(&out[k], j, joint_value(j, q)).0;
        }
    }

    /// Pose of the tip link in the base-link frame.
    pub fn fk(&self, q: &[f64]) -> Result<Isometry3<f64>, RobotError> {
        self.check_q(q)?;
        Ok(self
            .tip_frame_unchecked(&Frame::identity(), q, &Frame::identity())
            .to_isometry())
    }

    /// Tip-link frame (as a [`Frame`]) given the base pose and an extra constant `tool` transform
    /// applied after the tip link. Allocation-free.
    pub fn fk_frame(&self, base: &Frame, q: &[f64], tool: &Frame) -> Result<Frame, RobotError> {
        self.check_q(q)?;
        Ok(self.tip_frame_unchecked(base, q, tool))
    }

    /// Writes all chain frames into `out` (length [`Chain::num_frames`]). Allocation-free.
    pub fn frames_into(
        &self,
        base: &Frame,
        q: &[f64],
        out: &mut [Frame],
    ) -> Result<(), RobotError> {
        self.check_q(q)?;
        if out.len() != self.num_frames() {
            return Err(RobotError::InvalidConfig {
                what: "frame buffer",
                message: format!("length {} != num_frames {}", out.len(), self.num_frames()),
            });
        }
        self.frames_unchecked(base, q, out);
        Ok(())
    }

    /// Poses of every link in [`Chain::links`] (same order) given the base pose.
    pub fn link_poses(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<Vec<Isometry3<f64>>, RobotError> {
        self.check_q(q)?;
        let mut frames = vec![Frame::identity(); self.num_frames()];
        self.frames_unchecked(&Frame::from_isometry(base), q, &mut frames);
        Ok(self
            .links
            .iter()
            .map(|l| frames[l.frame].mul(&l.offset).to_isometry())
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::super::urdf::chain_from_urdf_str;
    use super::*;

    const GENERAL_AXIS: &str = r#"<robot name="g">
      <link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="1 1 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;

    #[test]
    fn general_axis_matches_nalgebra_axis_angle() {
        let c = chain_from_urdf_str(GENERAL_AXIS, "g", "a", "b").unwrap();
        let t = c.fk(&[0.7]).unwrap();
        let o = Frame::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -0.2, 0.1]);
        let axis = nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 1.0));
        let expect = o.rot * nalgebra::Rotation3::from_axis_angle(&axis, 0.7).into_inner();
        let got = t.rotation.to_rotation_matrix().into_inner();
        assert!((got - expect).norm() < 1e-12);
        assert!((t.translation.vector - o.pos).norm() < 1e-15);
    }

    #[test]
    fn signed_axes_match_general_path() {
        for axis in ["0 0 -1", "0 -1 0", "-1 0 0", "0 1 0", "1 0 0"] {
            let xml = GENERAL_AXIS.replace("1 1 1", axis);
            let c = chain_from_urdf_str(&xml, "g", "a", "b").unwrap();
            let t = c.fk(&[0.7]).unwrap();
            let v: Vec<f64> = axis.split(' ').map(|s| s.parse().unwrap()).collect();
            let a = nalgebra::Unit::new_normalize(Vector3::new(v[0], v[1], v[2]));
            let o = Frame::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -0.2, 0.1]);
            let expect = o.rot * nalgebra::Rotation3::from_axis_angle(&a, 0.7).into_inner();
            assert!(
                (t.rotation.to_rotation_matrix().into_inner() - expect).norm() < 1e-12,
                "{axis}"
            );
        }
    }
}
