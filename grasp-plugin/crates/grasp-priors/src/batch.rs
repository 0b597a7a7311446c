//! Training data: a small data-set trait and the batches that share object clouds across many
//! grasps.
//!
//! The encoder dominates the cost of a training step and scales with points per cloud, so a batch
//! holds a few objects, each with many grasps: the encoder runs once per object and its
//! embedding is broadcast to that object's grasps.

use std::borrow::Cow;

use burn::prelude::*;
use manifolds::{LieGroup, SE3, SO3};
use nalgebra::Vector3;
use rand::RngExt;
use rand::rngs::StdRng;

use super::error::PriorError;
use super::frame::ObjectFrame;

/// One object of a data set: its cloud and its annotated grasps.
#[derive(Clone, Debug, Default)]
pub struct ObjectGrasps {
    /// Object point cloud, world frame, metres.
    pub cloud: Vec<[f32; 3]>,
    /// Single-arm grasp poses (gripper frame in the world frame).
    pub grasps: Vec<SE3>,
    /// Success label of each grasp (`labels.len() == grasps.len()`).
    pub labels: Vec<bool>,
    /// Successful dual-arm grasp pairs.
    pub pairs: Vec<[SE3; 2]>,
}

impl ObjectGrasps {
    /// The single-arm grasps labelled successful, in order.
    pub fn positives(&self) -> impl Iterator<Item = &SE3> + '_ {
        self.grasps
            .iter()
            .zip(&self.labels)
            .filter(|(_, l)| **l)
            .map(|(g, _)| g)
    }
}

/// A source of objects with grasps. Kept minimal so a file-backed data set plugs in by
/// implementing two methods.
pub trait GraspDataset {
    /// Number of objects.
    fn num_objects(&self) -> usize;
    /// Object `i` (`i < num_objects()`); borrowed when in memory, owned when loaded lazily.
    fn object(&self, i: usize) -> Cow<'_, ObjectGrasps>;
}

/// The simplest data set: everything in memory.
#[derive(Clone, Debug, Default)]
pub struct InMemoryDataset {
    /// The objects.
    pub objects: Vec<ObjectGrasps>,
}

impl GraspDataset for InMemoryDataset {
    fn num_objects(&self) -> usize {
        self.objects.len()
    }

    fn object(&self, i: usize) -> Cow<'_, ObjectGrasps> {
        Cow::Borrowed(&self.objects[i])
    }
}

/// Which grasps a batch draws from each object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchContent {
    /// Successful single grasps only (generative training).
    Positives,
    /// All single grasps with their labels (discriminator training).
    Labelled,
    /// Dual-arm pairs (generative training of the pair prior).
    Pairs,
}

/// Shape of a batch.
#[derive(Clone, Copy, Debug)]
pub struct BatchShape {
    /// Objects per batch.
    pub objects: usize,
    /// Points sampled per cloud.
    pub points: usize,
    /// Grasps (or pairs) sampled per object.
    pub grasps_per_object: usize,
    /// Rotate each drawn object, its cloud and its grasps together by a random angle about the
    /// world z axis through the cloud centroid (objects rest upright, so yaw is the symmetry the
    /// priors must learn; GraspGen and DAGDiff augment the same way).
    pub yaw_augmentation: bool,
}

/// A training batch: `objects` clouds, each followed by `grasps_per_object` grasps.
#[derive(Clone, Debug)]
pub struct GraspBatch {
    /// Centred, κ-scaled clouds, `[objects · points · 3]` row-major.
    pub clouds: Vec<f32>,
    /// Points per cloud.
    pub points: usize,
    /// The object frame (centroid, κ) of every object in the batch.
    pub frames: Vec<ObjectFrame>,
    /// Grasps per object; grasp `i` belongs to object `i / grasps_per_object`.
    pub grasps_per_object: usize,
    /// World-frame grasps (empty for pair batches).
    pub grasps: Vec<SE3>,
    /// Labels of `grasps` (all true for positive batches).
    pub labels: Vec<bool>,
    /// World-frame pairs (pair batches only).
    pub pairs: Vec<[SE3; 2]>,
    /// Every object's whole cloud, world frame, after augmentation (for local surface queries,
    /// which need more points than the encoder's sample).
    pub surfaces: Vec<Vec<[f32; 3]>>,
    /// Every object's successful grasps, world frame, after augmentation (positive batches
    /// only; the exact denoiser of [`super::sampler_states`] is built from them).
    pub positives: Vec<Vec<SE3>>,
}

impl GraspBatch {
    /// Draws a batch: objects uniformly among those that have the requested grasps, points and
    /// grasps uniformly with replacement (so small objects and few grasps still fill the shape).
    pub fn sample(
        dataset: &dyn GraspDataset,
        content: BatchContent,
        shape: BatchShape,
        kappa: f64,
        rng: &mut StdRng,
    ) -> Result<Self, PriorError> {
        if shape.objects == 0 || shape.points == 0 || shape.grasps_per_object == 0 {
            return Err(PriorError::InvalidConfig(
                "batch dimensions must be positive".into(),
            ));
        }
        let usable: Vec<usize> = (0..dataset.num_objects())
            .filter(|&i| {
                let o = dataset.object(i);
                !o.cloud.is_empty()
                    && match content {
                        BatchContent::Positives => o.labels.iter().zip(&o.grasps).any(|(l, _)| *l),
                        BatchContent::Labelled => {
                            !o.grasps.is_empty() && o.labels.len() == o.grasps.len()
                        }
                        BatchContent::Pairs => !o.pairs.is_empty(),
                    }
            })
            .collect();
        if usable.is_empty() {
            return Err(PriorError::InvalidDataset(format!(
                "no object has grasps usable for {content:?} batches"
            )));
        }
        let g = shape.grasps_per_object;
        let mut batch = GraspBatch {
            clouds: Vec::with_capacity(shape.objects * shape.points * 3),
            points: shape.points,
            frames: Vec::with_capacity(shape.objects),
            grasps_per_object: g,
            grasps: Vec::new(),
            labels: Vec::new(),
            pairs: Vec::new(),
            surfaces: Vec::with_capacity(shape.objects),
            positives: Vec::new(),
        };
        for _ in 0..shape.objects {
            let drawn = dataset.object(usable[rng.random_range(0..usable.len())]);
            let obj = if shape.yaw_augmentation {
                Cow::Owned(rotated_about_z(
                    &drawn,
                    rng.random_range(0.0..std::f64::consts::TAU),
                ))
            } else {
                drawn
            };
            let frame = ObjectFrame::of_cloud(&obj.cloud, kappa)?;
            let picked: Vec<[f32; 3]> = (0..shape.points)
                .map(|_| obj.cloud[rng.random_range(0..obj.cloud.len())])
                .collect();
            batch.clouds.extend(frame.normalize_cloud(&picked));
            batch.frames.push(frame);
            batch.surfaces.push(obj.cloud.clone());
            match content {
                BatchContent::Positives => {
                    let pos: Vec<&SE3> = obj.positives().collect();
                    for _ in 0..g {
                        batch.grasps.push(*pos[rng.random_range(0..pos.len())]);
                        batch.labels.push(true);
                    }
                    batch.positives.push(pos.into_iter().copied().collect());
                }
                BatchContent::Labelled => {
                    for _ in 0..g {
                        let k = rng.random_range(0..obj.grasps.len());
                        batch.grasps.push(obj.grasps[k]);
                        batch.labels.push(obj.labels[k]);
                    }
                }
                BatchContent::Pairs => {
                    for _ in 0..g {
                        batch
                            .pairs
                            .push(obj.pairs[rng.random_range(0..obj.pairs.len())]);
                    }
                }
            }
        }
        Ok(batch)
    }

    /// Number of objects.
    pub fn num_objects(&self) -> usize {
        self.frames.len()
    }

    /// The clouds as a `[objects, points, 3]` tensor.
    pub fn cloud_tensor(&self, device: &Device) -> Tensor<3> {
        Tensor::from_data(
            TensorData::new(self.clouds.clone(), [self.num_objects(), self.points, 3]),
            device,
        )
    }
}

/// `obj` rotated by `angle` about the z axis through its cloud centroid (cloud, grasps, pairs).
fn rotated_about_z(obj: &ObjectGrasps, angle: f64) -> ObjectGrasps {
    let n = obj.cloud.len().max(1) as f64;
    let c = obj
        .cloud
        .iter()
        .fold(Vector3::zeros(), |acc: Vector3<f64>, p| {
            acc + Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) / n
        });
    let yaw = SO3::exp(&Vector3::new(0.0, 0.0, angle));
    let turn = |g: &SE3| SE3::new(yaw * g.rotation, c + yaw.act(&(g.translation - c)));
    ObjectGrasps {
        cloud: obj
            .cloud
            .iter()
            .map(|p| {
                let q = c + yaw.act(&(Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) - c));
                [q.x as f32, q.y as f32, q.z as f32]
            })
            .collect(),
        grasps: obj.grasps.iter().map(turn).collect(),
        labels: obj.labels.clone(),
        pairs: obj.pairs.iter().map(|[a, b]| [turn(a), turn(b)]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use manifolds::LieGroup;

    #[test]
    fn yaw_rotation_keeps_grasps_attached_to_the_cloud() {
        let obj = ObjectGrasps {
            cloud: vec![
                [1.0, 0.0, 0.0],
                [-1.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.0, -2.0, 0.0],
            ],
            grasps: vec![SE3::new(SO3::identity(), Vector3::new(1.0, 0.0, 0.5))],
            labels: vec![true],
            pairs: vec![],
        };
        let r = rotated_about_z(&obj, std::f64::consts::FRAC_PI_2);
        // The point (1,0,0) goes to (0,1,0); the grasp above it follows, and turns by the same yaw.
        assert!((r.cloud[0][0]).abs() < 1e-6 && (r.cloud[0][1] - 1.0).abs() < 1e-6);
        let g = r.grasps[0];
        assert!((g.translation - Vector3::new(0.0, 1.0, 0.5)).norm() < 1e-12);
        assert!(
            (g.rotation.log() - Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).norm() < 1e-12
        );
    }
}
