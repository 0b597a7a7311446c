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
//! A uniform grid with cells of side `radius` makes a query touch 27 cells; the grid
//! ([`CellGrid`]) is an array over the cloud's bounding box, not a hash map, and visits them as
//! 9 contiguous runs of points in the same order as a cell-by-cell scan.

use manifolds::{LieGroup, SE3, SO3};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::batch::GraspBatch;
use super::cell_grid::CellGrid;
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

/// A cloud (world frame, metres) indexed for radius queries.
#[derive(Clone, Debug)]
pub struct LocalGeometry {
    grid: CellGrid,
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
        let grid = CellGrid::new(&points, radius);
        let control_points = config
            .control_points
            .iter()
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect();
        Ok(Self {
            grid,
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
        let [xs, ys, zs] = self.grid.coords();
        for c in &self.control_points {
            let q = rotation.act(c) + pose.translation;
            let (mut sum, mut weight) = (Vector3::zeros(), 0.0);
            // Cell by cell and by input index inside a cell, as a cell-by-cell scan would: the
            // sums are rounded in this order.
            self.grid.for_each_run(&q, |run| {
                let mut start = run.start;
                while start < run.end {
                    let end = run.end.min(start + CHUNK);
                    let mut near =
                        near_mask(&xs[start..end], &ys[start..end], &zs[start..end], &q, r2);
                    // The exact test and weights on the candidates, in order.
                    while near != 0 {
                        let k = start + near.trailing_zeros() as usize;
                        near &= near - 1;
                        let d = Vector3::new(xs[k], ys[k], zs[k]) - q;
                        let d2 = d.norm_squared();
                        if d2 < r2 {
                            let w = (1.0 - d2 / r2).powi(2);
                            sum += d * w;
                            weight += w;
                        }
                    }
                    start = end;
                }
            });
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

/// Points tested at once by [`near_mask`] (one bit each).
const CHUNK: usize = 64;

/// Bit `j` set when point `j` of the (at most [`CHUNK`]) coordinates may lie within `√r2` of
/// `q`: a branch-free pre-test that the compiler vectorises, so that the exact test runs only
/// on candidates. The bound is widened by a relative `1e-9`, far above any difference of
/// rounding between this sum of squares and nalgebra's, so no point the exact test would keep
/// is dropped.
#[inline]
fn near_mask(xs: &[f64], ys: &[f64], zs: &[f64], q: &Vector3<f64>, r2: f64) -> u64 {
    let bound = r2 * (1.0 + 1e-9);
    let mut mask = 0u64;
    for (j, ((x, y), z)) in xs.iter().zip(ys).zip(zs).enumerate() {
        let (dx, dy, dz) = (x - q.x, y - q.y, z - q.z);
        mask |= u64::from(dx * dx + dy * dy + dz * dz < bound) << j;
    }
    mask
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

    /// The features as computed before the cell grid (a `HashMap` of cells), for comparing bit
    /// for bit.
    fn hashed_features(cloud: &[[f32; 3]], config: &LocalFeatureConfig, pose: &SE3) -> Vec<f32> {
        use std::collections::HashMap;
        let cell = |p: &Vector3<f64>| {
            let c = crate::cell_grid::cell_of(p, config.radius);
            (c[0], c[1], c[2])
        };
        let points: Vec<Vector3<f64>> = cloud
            .iter()
            .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .collect();
        let mut cells: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            cells.entry(cell(p)).or_default().push(i as u32);
        }
        let r2 = config.radius * config.radius;
        let rotation = if config.world_aligned {
            SO3::identity()
        } else {
            pose.rotation
        };
        let mut out = Vec::new();
        for c in &config.control_points {
            let q = rotation.act(&Vector3::from(*c)) + pose.translation;
            let (cx, cy, cz) = cell(&q);
            let (mut sum, mut weight) = (Vector3::zeros(), 0.0);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        for &i in cells
                            .get(&(cx + dx, cy + dy, cz + dz))
                            .into_iter()
                            .flatten()
                        {
                            let d = points[i as usize] - q;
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
            let offset = rotation.inverse().act(&(sum / weight.max(1.0))) / config.radius;
            out.extend([
                offset.x as f32,
                offset.y as f32,
                offset.z as f32,
                (weight / 4.0).tanh() as f32,
            ]);
        }
        out
    }

    #[test]
    fn the_features_are_bit_identical_to_a_hashed_cell_scan() {
        use rand::rngs::StdRng;
        use rand::{RngExt, SeedableRng};
        let mut rng = StdRng::seed_from_u64(11);
        let cloud = crate::synthetic::box_dataset(1, 1024, 4, 5).objects[0]
            .cloud
            .clone();
        let configs = [
            LocalFeatureConfig::franka_hand(0.04),
            LocalFeatureConfig::franka_hand(0.03),
            LocalFeatureConfig::around_origin(&[0.05, 0.09], 0.04),
        ];
        let centre: Vector3<f64> = cloud
            .iter()
            .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .sum::<Vector3<f64>>()
            / cloud.len() as f64;
        for config in &configs {
            let geo = LocalGeometry::new(&cloud, config).unwrap();
            for _ in 0..300 {
                let rotation = SO3::exp(&Vector3::from_fn(|_, _| rng.random_range(-3.0..3.0)));
                let t = centre + Vector3::from_fn(|_, _| rng.random_range(-0.15..0.15));
                let pose = SE3::new(rotation, t);
                let mut f = Vec::new();
                geo.push_features(&pose, &mut f);
                let want = hashed_features(&cloud, config, &pose);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&f), bits(&want), "{pose:?}");
            }
        }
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
