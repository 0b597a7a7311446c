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
//! The boxes are collision proxies that enclose the grippers' published collision meshes
//! (`grasp-plugin/robots/meshes/`, tested by sampling the meshes' surfaces against the
//! gripper's spheres at several openings); each constructor names the source of every figure.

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

    /// Franka Hand (Franka's published collision meshes, `grasp-plugin/robots/meshes/franka_hand/`,
    /// posed as Franka's `franka_description` does; see `docs/robots.md` for every source):
    /// * opening 0–80 mm (Franka Hand datasheet: 80 mm stroke, 40 mm per finger, the
    ///   `panda_finger_joint` limit 0.04 m);
    /// * TCP 0.1034 m from the flange (Franka's documented flange-to-TCP distance);
    /// * fingers from 0.0584 m (the finger joints' origin in `franka_description`) to the
    ///   fingertip at 0.1122 m (0.0584 + the finger mesh's 53.8 mm), 26.4 × 21 mm in section;
    /// * palm box: the hand housing mesh from the flange plane on, 208 × 63.2 × 66.1 mm (the
    ///   housing's part behind the flange plane, down to −25.9 mm, is covered by the arm's
    ///   `panda_link7` spheres).
    ///
    /// Every box is the mesh's bounding box rounded up by ≤ 0.1 mm (tested).
    pub fn franka_hand() -> Self {
        let tip = 0.1122;
        let finger_half = Vector3::new(0.0133, 0.0106, 0.0269);
        Self::build(
            "franka_hand",
            BoxSolid {
                center: Vector3::new(0.0, 0.0, 0.03305),
                half_extents: Vector3::new(0.1041, 0.0317, 0.03305),
            },
            finger_half,
            tip - finger_half.z,
            0.0,
            0.08,
            tip,
            0.1034,
        )
    }

    /// Robotiq 2F-85 (Robotiq's published collision meshes as robosuite ships them,
    /// `grasp-plugin/robots/meshes/robotiq_2f85/`; see `docs/robots.md` for every source):
    /// * opening 0–85 mm (Robotiq datasheet stroke; the meshes posed at driver angle 0 give
    ///   85.4 mm between the pads);
    /// * coupling 10.8 mm between the flange and the gripper base (MuJoCo Menagerie's 2F-85:
    ///   base mount 7 mm + 3.8 mm), 75 mm across;
    /// * TCP 0.1558 m from the flange: Menagerie's pinch point, 0.145 m above the base (the pads'
    ///   centre when closed is at 0.155 m in the posed meshes);
    /// * fingers: the pads and the linkage above the palm box, at every opening: the pads move on
    ///   an arc from z 0.124–0.158 m (open) to 0.138–0.172 m (closed), the linkage reaches
    ///   0.174 m (the fingertip depth) and 31.7 mm outwards from the pad face, 39 mm wide;
    /// * palm box: the base housing, the coupling and the part of the linkage that swings into
    ///   the space between the pads (up to z 0.1245 m at mid openings), 149 × 75.6 × 125 mm.
    pub fn robotiq_2f85() -> Self {
        let tip = 0.174;
        let finger_half = Vector3::new(0.016, 0.0196, 0.025);
        Self::build(
            "robotiq_2f85",
            BoxSolid {
                center: Vector3::new(0.0, 0.0, 0.0625),
                half_extents: Vector3::new(0.0745, 0.0378, 0.0625),
            },
            finger_half,
            tip - finger_half.z,
            0.0,
            0.085,
            tip,
            0.1558,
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
        assert!((f.max_opening - 0.08).abs() < 1e-12 && (f.fingertip_depth - 0.1122).abs() < 1e-12);
        assert!((f.tcp_depth - 0.1034).abs() < 1e-12);
        let [l, r] = f.finger_boxes(0.08).unwrap();
        assert!((l.center.x - l.half_extents.x - 0.04).abs() < 1e-12);
        assert!((r.center.x + r.half_extents.x + 0.04).abs() < 1e-12);
        assert!((l.center.z + l.half_extents.z - 0.1122).abs() < 1e-12);
        assert!((l.center.z - l.half_extents.z - 0.0584).abs() < 1e-12);
        let g = Gripper::robotiq_2f85();
        assert!((g.max_opening - 0.085).abs() < 1e-12 && (g.fingertip_depth - 0.174).abs() < 1e-12);
        assert!((g.tcp_depth - 0.1558).abs() < 1e-12);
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
