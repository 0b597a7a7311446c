//! Parallel-jaw grippers modelled as simple solids (a palm box and two finger boxes).
//!
//! # Gripper frame (GraspGen convention)
//! * Origin at the gripper base: the face that mounts to the robot flange.
//! * `+Z` is the approach direction (from the palm towards the fingertips).
//! * `X` is the closing axis: the fingers move symmetrically along ±X.
//! * `Y = Z × X` (right-handed).
//! * The TCP is at `(0, 0, tcp_depth)`.
//!
//! A grasp pose from GraspGen-style models is a pose of this frame, so IK targets are given for
//! it directly (see [`super::Robot::tool_offset`]).
//!
//! # Finger motion
//! The opening width `w` (distance between the inner finger faces) drives both fingers like a
//! URDF mimic pair with multipliers `+½` and `−½`: the left finger's inner face is at
//! `x = +w/2`, the right finger's at `x = −w/2`. Widths outside `[min_opening, max_opening]` are
//! rejected.
//!
//! Dimensions are rounded published figures (stroke, base-to-fingertip length) with box sizes
//! that enclose the real housings; they are collision proxies, not CAD.

use nalgebra::{Isometry3, Translation3, Vector3};

use super::RobotError;
use super::frame::Frame;
use super::spheres::cover_box;

/// An axis-aligned box in the gripper frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxSolid {
    /// Centre (m).
    pub center: Vector3<f64>,
    /// Half extents along X, Y, Z (m).
    pub half_extents: Vector3<f64>,
}

impl BoxSolid {
    /// Whether a point (gripper frame) lies inside or on the box.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        let d = p - self.center;
        (0..3).all(|i| d[i].abs() <= self.half_extents[i] + 1e-12)
    }
}

/// A parallel-jaw gripper.
#[derive(Debug, Clone, PartialEq)]
pub struct Gripper {
    /// Name, e.g. `"franka_hand"`.
    pub name: String,
    /// Palm (housing) box, fixed in the gripper frame.
    pub palm: BoxSolid,
    /// Half extents of each finger box (X = thickness along the closing axis).
    pub finger_half_extents: Vector3<f64>,
    /// Z of the finger boxes' centres.
    pub finger_center_z: f64,
    /// Smallest opening width (m).
    pub min_opening: f64,
    /// Largest opening width (m).
    pub max_opening: f64,
    /// Distance from the gripper base to the fingertips along +Z (m).
    pub fingertip_depth: f64,
    /// Distance from the gripper base to the TCP along +Z (m).
    pub tcp_depth: f64,
    palm_spheres: Vec<(Vector3<f64>, f64)>,
    finger_spheres: Vec<(Vector3<f64>, f64)>,
}

impl Gripper {
    /// Builds a gripper from its solids; collision spheres are derived by covering the boxes.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: &str,
        palm: BoxSolid,
        finger_half_extents: Vector3<f64>,
        finger_center_z: f64,
        min_opening: f64,
        max_opening: f64,
        fingertip_depth: f64,
        tcp_depth: f64,
    ) -> Result<Self, RobotError> {
        let nums = [
            finger_center_z,
            min_opening,
            max_opening,
            fingertip_depth,
            tcp_depth,
        ];
        let vecs = [palm.center, palm.half_extents, finger_half_extents];
        if nums.iter().any(|x| !x.is_finite())
            || vecs.iter().any(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err(RobotError::NonFiniteInput {
                what: "gripper dimension",
            });
        }
        if !(0.0 <= min_opening && min_opening <= max_opening) {
            return Err(RobotError::InvalidConfig {
                what: "gripper opening range",
                message: format!("[{min_opening}, {max_opening}]"),
            });
        }
        if palm
            .half_extents
            .iter()
            .chain(finger_half_extents.iter())
            .any(|h| *h <= 0.0)
        {
            return Err(RobotError::InvalidConfig {
                what: "gripper box",
                message: "half extents must be > 0".into(),
            });
        }
        Ok(Self::build(
            name,
            palm,
            finger_half_extents,
            finger_center_z,
            min_opening,
            max_opening,
            fingertip_depth,
            tcp_depth,
        ))
    }

    /// Infallible constructor for dimensions already known to be valid.
    #[allow(clippy::too_many_arguments)]
    fn build(
        name: &str,
        palm: BoxSolid,
        finger_half_extents: Vector3<f64>,
        finger_center_z: f64,
        min_opening: f64,
        max_opening: f64,
        fingertip_depth: f64,
        tcp_depth: f64,
    ) -> Self {
        let palm_spheres = cover_box(
            &palm.half_extents,
            &Frame {
                pos: palm.center,
                ..Frame::identity()
            },
        );
        let finger_spheres = cover_box(&finger_half_extents, &Frame::identity());
        Self {
            name: name.to_string(),
            palm,
            finger_half_extents,
            finger_center_z,
            min_opening,
            max_opening,
            fingertip_depth,
            tcp_depth,
            palm_spheres,
            finger_spheres,
        }
    }

    /// Franka Hand: 0–80 mm opening, fingers ≈ 50 mm long, base to fingertip 0.1034 m (Franka's
    /// documented flange-to-TCP distance). Palm ≈ 204 × 63 × 53 mm.
    pub fn franka_hand() -> Self {
        let tip = 0.1034;
        let finger_half = Vector3::new(0.009, 0.010, 0.025);
        Self::build(
            "franka_hand",
            BoxSolid {
                center: Vector3::new(0.0, 0.0, 0.0267),
                half_extents: Vector3::new(0.102, 0.0315, 0.0267),
            },
            finger_half,
            tip - finger_half.z,
            0.0,
            0.08,
            tip,
            tip,
        )
    }

    /// Robotiq 2F-85: 0–85 mm opening, base (coupling face) to fingertip ≈ 0.15 m.
    /// Housing ≈ 95 × 64 × 100 mm, finger pads ≈ 18 × 22 × 50 mm.
    pub fn robotiq_2f85() -> Self {
        let tip = 0.15;
        let finger_half = Vector3::new(0.009, 0.011, 0.025);
        Self::build(
            "robotiq_2f85",
            BoxSolid {
                center: Vector3::new(0.0, 0.0, 0.05),
                half_extents: Vector3::new(0.0475, 0.032, 0.05),
            },
            finger_half,
            tip - finger_half.z,
            0.0,
            0.085,
            tip,
            tip,
        )
    }

    fn check_opening(&self, width: f64) -> Result<(), RobotError> {
        if !width.is_finite() {
            return Err(RobotError::NonFiniteInput {
                what: "gripper opening",
            });
        }
        if width < self.min_opening - 1e-12 || width > self.max_opening + 1e-12 {
            return Err(RobotError::InvalidConfig {
                what: "gripper opening",
                message: format!(
                    "{width} outside [{}, {}]",
                    self.min_opening, self.max_opening
                ),
            });
        }
        Ok(())
    }

    /// Finger joint values (displacement of each inner face from the centre along +X / −X) for an
    /// opening width: both are `w/2` (the mimic relation of a parallel gripper).
    pub fn finger_positions(&self, width: f64) -> Result<[f64; 2], RobotError> {
        self.check_opening(width)?;
        Ok([0.5 * width, 0.5 * width])
    }

    /// Left (+X) and right (−X) finger boxes at an opening width.
    pub fn finger_boxes(&self, width: f64) -> Result<[BoxSolid; 2], RobotError> {
        self.check_opening(width)?;
        let cx = 0.5 * width + self.finger_half_extents.x;
        let mk = |x: f64| BoxSolid {
            center: Vector3::new(x, 0.0, self.finger_center_z),
            half_extents: self.finger_half_extents,
        };
        Ok([mk(cx), mk(-cx)])
    }

    /// Palm, left finger, right finger at an opening width.
    pub fn solids(&self, width: f64) -> Result<[BoxSolid; 3], RobotError> {
        let [l, r] = self.finger_boxes(width)?;
        Ok([self.palm, l, r])
    }

    /// Number of collision spheres ([`Self::spheres`] length).
    pub fn num_spheres(&self) -> usize {
        self.palm_spheres.len() + 2 * self.finger_spheres.len()
    }

    /// Collision spheres (centre in the gripper frame, radius) at an opening width: palm spheres,
    /// then left-finger spheres, then right-finger spheres.
    pub fn spheres(&self, width: f64) -> Result<Vec<(Vector3<f64>, f64)>, RobotError> {
        let mut out = Vec::with_capacity(self.num_spheres());
        self.spheres_into(width, &mut |c, r| out.push((c, r)))?;
        Ok(out)
    }

    /// Streams the spheres of [`Self::spheres`] to `sink` without allocating.
    pub(crate) fn spheres_into(
        &self,
        width: f64,
        sink: &mut dyn FnMut(Vector3<f64>, f64),
    ) -> Result<(), RobotError> {
        let [l, r] = self.finger_boxes(width)?;
        for (c, rad) in &self.palm_spheres {
            sink(*c, *rad);
        }
        for b in [l, r] {
            for (c, rad) in &self.finger_spheres {
                sink(b.center + c, *rad);
            }
        }
        Ok(())
    }

    /// Transform from the gripper frame to the TCP (`+Z · tcp_depth`).
    pub fn tcp(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.0, 0.0, self.tcp_depth),
            Default::default(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_grippers_match_published_figures() {
        let f = Gripper::franka_hand();
        assert_eq!(f.name, "franka_hand");
        assert!((f.max_opening - 0.08).abs() < 1e-12 && (f.fingertip_depth - 0.1034).abs() < 1e-12);
        let [l, r] = f.finger_boxes(0.08).unwrap();
        assert!((l.center.x - l.half_extents.x - 0.04).abs() < 1e-12);
        assert!((r.center.x + r.half_extents.x + 0.04).abs() < 1e-12);
        assert!((l.center.z + l.half_extents.z - 0.1034).abs() < 1e-12);
        assert!((2.0 * l.half_extents.z - 0.05).abs() < 1e-12);
        let g = Gripper::robotiq_2f85();
        assert!((g.max_opening - 0.085).abs() < 1e-12 && (g.fingertip_depth - 0.15).abs() < 1e-12);
        assert!(f.finger_boxes(0.09).is_err() && f.finger_boxes(f64::NAN).is_err());
    }

    #[test]
    fn spheres_cover_solids() {
        for g in [Gripper::franka_hand(), Gripper::robotiq_2f85()] {
            for w in [0.0, 0.03, g.max_opening] {
                let s = g.spheres(w).unwrap();
                assert_eq!(s.len(), g.num_spheres());
                for b in g.solids(w).unwrap() {
                    for corner in 0..8 {
                        let sign = |bit: usize| if corner & (1 << bit) != 0 { 1.0 } else { -1.0 };
                        let p = b.center
                            + Vector3::new(
                                sign(0) * b.half_extents.x,
                                sign(1) * b.half_extents.y,
                                sign(2) * b.half_extents.z,
                            );
                        assert!(
                            s.iter().any(|(c, r)| (p - c).norm() <= r + 1e-9),
                            "{} w={w}",
                            g.name
                        );
                    }
                }
            }
        }
    }
}
