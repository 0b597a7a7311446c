//! Local surface features at gripper control points: what the object looks like right where the
//! fingers are.
//!
//! A network that sees only a global object embedding and a pose must recover from the
//! embedding where every rim and wall is to a centimetre, which a small network trained on a
//! few dozen objects does not manage (measured: `docs/priors.md`). SE(3)-DiffusionFields and
//! DAGDiff avoid this by querying the object at the gripper's control points `H·p_k`. This module
//! is that query for a point cloud: around each control point `q` it takes the cloud points
//! within `radius` with the smooth weights `w = (1 − d²/r²)²`, and returns
//!
//! * the weighted mean offset to them, `Σ w (p − q) / max(Σ w, 1) / r`, expressed in the
//!   **gripper frame** (so "the surface is just inside my left finger" reads the same for every
//!   pose), and
//! * how much surface there is, `tanh(Σ w / 4)`.
//!
//! Both are continuous in the pose (a point entering the ball enters with weight 0), which the
//! score and the noise prediction need, and independent of where the object is in the world.
//! A uniform grid with cells of side `radius` makes a query touch 27 cells.

use std::collections::HashMap;

use manifolds::{LieGroup, SE3, SO3};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::batch::GraspBatch;
use super::error::PriorError;
use super::frame::{ObjectFrame, POSE_FEATURES};

/// Features per control point (offset x, y, z and density).
pub const FEATURES_PER_POINT: usize = 4;

/// Which control points to query and how far to look.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalFeatureConfig {
    /// Control points in the gripper frame (m; GraspGen convention: +Z approach, X closing).
    pub control_points: Vec<[f64; 3]>,
    /// Query radius (m).
    pub radius: f64,
    /// Place the control points around the gripper's origin along the **world** axes instead of
    /// the gripper's own, and give the offsets in world axes too (`false`, the default and what
    /// every shipped network uses, is the gripper frame). Such features do not move when only
    /// the gripper's rotation changes: at the last DDPM levels the translation of a noisy
    /// sample is known to millimetres while its rotation is still off by tens of degrees, so
    /// gripper-frame points land on the wrong surface, but world-aligned probes around the
    /// origin still show where the object lies. See [`LocalFeatureConfig::around_origin`].
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub world_aligned: bool,
}

impl LocalFeatureConfig {
    /// The Franka Hand's control points: tip centre, grasp centre and palm face on the approach
    /// axis, and the inner faces of both fingers at their tips and roots with the jaws open
    /// (8 cm), with the given query radius.
    pub fn franka_hand(radius: f64) -> Self {
        let (tip, centre, root, palm, half) = (0.1034, 0.0784, 0.06, 0.0534, 0.04);
        Self {
            control_points: vec![
                [0.0, 0.0, tip],
                [0.0, 0.0, centre],
                [0.0, 0.0, palm],
                [half, 0.0, tip],
                [-half, 0.0, tip],
                [half, 0.0, root],
                [-half, 0.0, root],
            ],
            radius,
            world_aligned: false,
        }
    }

    /// World-aligned probes around the gripper's origin ([`LocalFeatureConfig::world_aligned`]):
    /// at each distance, the 6 axis directions and the 8 cube diagonals (14 points), with the
    /// given query radius.
    pub fn around_origin(distances: &[f64], radius: f64) -> Self {
        let diagonal = 1.0 / 3f64.sqrt();
        let mut directions: Vec<[f64; 3]> = Vec::with_capacity(14);
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut d = [0.0; 3];
                d[axis] = sign;
                directions.push(d);
            }
        }
        for sx in [1.0, -1.0] {
            for sy in [1.0, -1.0] {
                for sz in [1.0, -1.0] {
                    directions.push([sx * diagonal, sy * diagonal, sz * diagonal]);
                }
            }
        }
        let control_points = distances
            .iter()
            .flat_map(|r| {
                directions
                    .iter()
                    .map(move |d| [r * d[0], r * d[1], r * d[2]])
            })
            .collect();
        Self {
            control_points,
            radius,
            world_aligned: true,
        }
    }

    /// Features per pose.
    pub fn width(&self) -> usize {
        FEATURES_PER_POINT * self.control_points.len()
    }

    /// Checks the radius and that there is a control point.
    pub fn validate(&self) -> Result<(), PriorError> {
        if self.control_points.is_empty() {
            return Err(PriorError::InvalidConfig(
                "local features need at least one control point".into(),
            ));
        }
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(PriorError::InvalidConfig(format!(
                "local feature radius must be positive, got {}",
                self.radius
            )));
        }
        if self.control_points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(PriorError::InvalidConfig(
                "local feature control points must be finite".into(),
            ));
        }
        Ok(())
    }
}

type Cell = (i64, i64, i64);

/// A cloud (world frame, metres) indexed for radius queries.
#[derive(Clone, Debug)]
pub struct LocalGeometry {
    points: Vec<Vector3<f64>>,
    cells: HashMap<Cell, Vec<u32>>,
    radius: f64,
    control_points: Vec<Vector3<f64>>,
    world_aligned: bool,
}

impl LocalGeometry {
    /// Indexes `cloud` for the queries of `config` (validated first).
    pub fn new(cloud: &[[f32; 3]], config: &LocalFeatureConfig) -> Result<Self, PriorError> {
        config.validate()?;
        let points: Vec<Vector3<f64>> = cloud
            .iter()
            .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .collect();
        if points.iter().any(|p| !p.iter().all(|v| v.is_finite())) {
            return Err(PriorError::InvalidCloud(
                "the object cloud has a non-finite point".into(),
            ));
        }
        let radius = config.radius;
        let mut cells: HashMap<Cell, Vec<u32>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            cells.entry(cell_of(p, radius)).or_default().push(i as u32);
        }
        let control_points = config
            .control_points
            .iter()
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect();
        Ok(Self {
            points,
            cells,
            radius,
            control_points,
            world_aligned: config.world_aligned,
        })
    }

    /// Features per pose.
    pub fn width(&self) -> usize {
        FEATURES_PER_POINT * self.control_points.len()
    }

    /// One index per object of a training batch (over its whole cloud, after augmentation), or
    /// none at all when `config` is `None`.
    ///
    /// # Panics
    /// If `config` is invalid or a batch cloud has a non-finite point: the networks validate
    /// their configuration when they are built and batches are drawn from validated clouds, so
    /// either would be a bug here, not bad input.
    pub fn for_batch(batch: &GraspBatch, config: Option<&LocalFeatureConfig>) -> Vec<Option<Self>> {
        batch
            .surfaces
            .iter()
            .map(|c| {
                config.map(|l| {
                    Self::new(c, l).expect("the config was validated when the network was built, and batch clouds are finite")
                })
            })
            .collect()
    }

    /// Appends the features of `pose` (gripper frame in the world) to `out`.
    pub fn push_features(&self, pose: &SE3, out: &mut Vec<f32>) {
        let r2 = self.radius * self.radius;
        // World-aligned probes ignore the gripper's rotation, for the points and the offsets.
        let rotation = if self.world_aligned {
            SO3::identity()
        } else {
            pose.rotation
        };
        let to_gripper = rotation.inverse();
        for c in &self.control_points {
            let q = rotation.act(c) + pose.translation;
            let (cx, cy, cz) = cell_of(&q, self.radius);
            let (mut sum, mut weight) = (Vector3::zeros(), 0.0);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let Some(ids) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) else {
                            continue;
                        };
                        for &i in ids {
                            let d = self.points[i as usize] - q;
                            let d2 = d.norm_squared();
                            if d2 < r2 {
                                let w = (1.0 - d2 / r2).powi(2);
                                sum += d * w;
                                weight += w;
                            }
                        }
                    }
                }
            }
            let offset = to_gripper.act(&(sum / weight.max(1.0))) / self.radius;
            out.extend([
                offset.x as f32,
                offset.y as f32,
                offset.z as f32,
                (weight / 4.0).tanh() as f32,
            ]);
        }
    }
}

/// The network input of one grasp: its pose features ([`ObjectFrame::pose_features`]) followed
/// by its local surface features when `local` is given.
pub fn push_pose_input(
    frame: &ObjectFrame,
    local: Option<&LocalGeometry>,
    pose: &SE3,
    out: &mut Vec<f32>,
) {
    out.extend(frame.pose_features(pose));
    if let Some(local) = local {
        local.push_features(pose, out);
    }
}

/// Width of [`push_pose_input`]'s output.
pub fn pose_input_width(local: Option<&LocalFeatureConfig>) -> usize {
    POSE_FEATURES + local.map_or(0, LocalFeatureConfig::width)
}

fn cell_of(p: &Vector3<f64>, side: f64) -> Cell {
    (
        (p.x / side).floor() as i64,
        (p.y / side).floor() as i64,
        (p.z / side).floor() as i64,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> LocalFeatureConfig {
        LocalFeatureConfig {
            control_points: vec![[0.0, 0.0, 0.1]],
            radius: 0.03,
            world_aligned: false,
        }
    }

    /// A dense patch of the plane z = 0 around the origin.
    fn plane() -> Vec<[f32; 3]> {
        let mut v = Vec::new();
        for i in -20..=20 {
            for j in -20..=20 {
                v.push([i as f32 * 0.005, j as f32 * 0.005, 0.0]);
            }
        }
        v
    }

    #[test]
    fn a_control_point_above_a_plane_sees_it_below_along_its_own_axes() {
        let geo = LocalGeometry::new(&plane(), &config()).unwrap();
        // The control point is 10 cm along the gripper's +Z; put it 1 cm above the plane with
        // the gripper pointing down (+Z → −z world): the surface is ahead, along gripper +Z.
        let down = SO3::exp(&Vector3::new(std::f64::consts::PI, 0.0, 0.0));
        let pose = SE3::new(down, Vector3::new(0.0, 0.0, 0.11));
        let mut f = Vec::new();
        geo.push_features(&pose, &mut f);
        assert_eq!(f.len(), 4);
        // Mean offset: straight ahead 1 cm (= r/3), no sideways part (the patch is symmetric).
        assert!(f[0].abs() < 1e-3 && f[1].abs() < 1e-3, "{f:?}");
        assert!((f[2] - 1.0 / 3.0).abs() < 1e-3, "{f:?}");
        assert!(f[3] > 0.99, "dense surface: {f:?}");
        // Turning the whole scene (cloud and gripper) by a yaw leaves the features unchanged.
        let yaw = SO3::exp(&Vector3::new(0.0, 0.0, 0.7));
        let turned: Vec<[f32; 3]> = plane()
            .iter()
            .map(|p| {
                let q = yaw.act(&Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64));
                [q.x as f32, q.y as f32, q.z as f32]
            })
            .collect();
        let geo2 = LocalGeometry::new(&turned, &config()).unwrap();
        let mut g = Vec::new();
        geo2.push_features(&SE3::new(yaw * down, yaw.act(&pose.translation)), &mut g);
        for (a, b) in f.iter().zip(&g) {
            assert!((a - b).abs() < 1e-4, "{f:?} vs {g:?}");
        }
    }

    #[test]
    fn far_from_the_cloud_the_features_vanish_and_they_fade_in_continuously() {
        let geo = LocalGeometry::new(&plane(), &config()).unwrap();
        let at = |h: f64| {
            let mut f = Vec::new();
            geo.push_features(
                &SE3::new(SO3::identity(), Vector3::new(0.0, 0.0, h - 0.1)),
                &mut f,
            );
            f
        };
        assert!(at(0.2).iter().all(|v| *v == 0.0));
        // Just inside the radius a point has almost no weight: features are near zero.
        let edge = at(0.0299);
        assert!(edge.iter().all(|v| v.abs() < 1e-2), "{edge:?}");
        assert!(at(0.02)[3] > edge[3]);
    }

    #[test]
    fn bad_configs_and_clouds_are_refused() {
        let bad = LocalFeatureConfig {
            radius: 0.0,
            ..config()
        };
        assert!(matches!(
            LocalGeometry::new(&plane(), &bad),
            Err(PriorError::InvalidConfig(_))
        ));
        let none = LocalFeatureConfig {
            control_points: vec![],
            ..config()
        };
        assert!(none.validate().is_err());
        assert!(LocalGeometry::new(&[[f32::NAN, 0.0, 0.0]], &config()).is_err());
    }

    #[test]
    fn world_aligned_probes_ignore_the_rotation_and_gripper_frame_points_do_not() {
        // A probe 10 cm below the origin along world −z, the origin 11 cm above the plane:
        // the probe sits 1 cm above it and sees the surface 1 cm below, along world −z.
        let probe = LocalFeatureConfig {
            control_points: vec![[0.0, 0.0, -0.1]],
            world_aligned: true,
            ..config()
        };
        let gripper = LocalFeatureConfig {
            control_points: vec![[0.0, 0.0, -0.1]],
            ..config()
        };
        let (probe, gripper) = (
            LocalGeometry::new(&plane(), &probe).unwrap(),
            LocalGeometry::new(&plane(), &gripper).unwrap(),
        );
        let features = |geo: &LocalGeometry, r: SO3| {
            let mut f = Vec::new();
            geo.push_features(&SE3::new(r, Vector3::new(0.0, 0.0, 0.11)), &mut f);
            f
        };
        let tilted = SO3::exp(&Vector3::new(0.5, -0.3, 0.9));
        let (level, turned) = (features(&probe, SO3::identity()), features(&probe, tilted));
        assert!((level[2] + 1.0 / 3.0).abs() < 1e-3, "{level:?}");
        assert!(level[3] > 0.99, "{level:?}");
        for (a, b) in level.iter().zip(&turned) {
            assert!((a - b).abs() < 1e-6, "{level:?} vs {turned:?}");
        }
        // In the gripper frame the same tilt moves the point off the plane's patch near it.
        assert_eq!(features(&gripper, SO3::identity()), level);
        let moved = features(&gripper, tilted);
        assert!((moved[3] - level[3]).abs() > 0.1, "{moved:?} vs {level:?}");
    }

    #[test]
    fn probes_around_the_origin_are_unit_directions_at_each_distance() {
        let c = LocalFeatureConfig::around_origin(&[0.05, 0.09], 0.04);
        assert!(c.world_aligned);
        assert_eq!(c.control_points.len(), 28);
        assert_eq!(c.width(), 28 * FEATURES_PER_POINT);
        for (k, p) in c.control_points.iter().enumerate() {
            let r = Vector3::from(*p).norm();
            let want = if k < 14 { 0.05 } else { 0.09 };
            assert!((r - want).abs() < 1e-12, "{k}: {p:?}");
        }
        // Each shell is symmetric: its directions sum to zero.
        let sum: Vector3<f64> = c.control_points[..14]
            .iter()
            .map(|p| Vector3::from(*p))
            .sum();
        assert!(sum.norm() < 1e-12, "{sum:?}");
        // The flag round-trips, and configurations written without it read as gripper-frame.
        let back: LocalFeatureConfig =
            serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
        let old: LocalFeatureConfig =
            serde_json::from_str(r#"{"control_points": [[0, 0, 0.1]], "radius": 0.03}"#).unwrap();
        assert!(!old.world_aligned);
        assert!(
            !serde_json::to_string(&old)
                .unwrap()
                .contains("world_aligned")
        );
    }
}
