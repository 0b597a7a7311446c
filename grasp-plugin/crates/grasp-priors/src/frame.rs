//! The object-centric frame shared by the priors: the chart lives around the cloud's centroid,
//! with translations (and points) scaled by the data-set constant κ.

use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{Vector3, Vector6};
use std::f64::consts::PI;

use super::error::PriorError;

/// Centroid `c` of an object cloud and the translation scale `κ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectFrame {
    /// Mean of the object's points (world frame, metres).
    pub centroid: Vector3<f64>,
    /// Translation scale κ (1/m).
    pub kappa: f64,
}

impl ObjectFrame {
    /// The frame of a cloud: its mean, with the given κ. Refuses empty or non-finite clouds.
    pub fn of_cloud(cloud: &[[f32; 3]], kappa: f64) -> Result<Self, PriorError> {
        if cloud.is_empty() {
            return Err(PriorError::InvalidCloud(
                "the object cloud has no points".into(),
            ));
        }
        let mut sum = Vector3::zeros();
        for p in cloud {
            if !p.iter().all(|v| v.is_finite()) {
                return Err(PriorError::InvalidCloud(format!("non-finite point {p:?}")));
            }
            sum += Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        }
        Ok(Self {
            centroid: sum / cloud.len() as f64,
            kappa,
        })
    }

    /// The cloud centred and scaled by κ, flattened row-major (`f32`, network input).
    pub fn normalize_cloud(&self, cloud: &[[f32; 3]]) -> Vec<f32> {
        let mut out = Vec::with_capacity(cloud.len() * 3);
        for p in cloud {
            for (d, &v) in p.iter().enumerate() {
                out.push(((v as f64 - self.centroid[d]) * self.kappa) as f32);
            }
        }
        out
    }

    /// Object-centric, scaled translation `κ (t − c)`.
    pub fn scale_translation(&self, t: &Vector3<f64>) -> Vector3<f64> {
        (t - self.centroid) * self.kappa
    }

    /// World translation `c + s / κ` of a scaled one.
    pub fn unscale_translation(&self, s: &Vector3<f64>) -> Vector3<f64> {
        self.centroid + s / self.kappa
    }

    /// GraspGen's 6-vector chart `[κ (t − c), Log(R)/π]` of a world pose.
    pub fn encode(&self, pose: &SE3) -> Vector6<f64> {
        let t = self.scale_translation(&pose.translation);
        let r = pose.rotation.log() / PI;
        Vector6::new(t[0], t[1], t[2], r[0], r[1], r[2])
    }

    /// The world pose of a 6-vector chart (inverse of [`ObjectFrame::encode`] for rotation
    /// parts of norm < 1; larger ones wrap to the same rotation).
    pub fn decode(&self, x: &Vector6<f64>) -> SE3 {
        let t = self.unscale_translation(&Vector3::new(x[0], x[1], x[2]));
        let r = SO3::exp(&(Vector3::new(x[3], x[4], x[5]) * PI));
        SE3::new(r, t)
    }
}

/// Width of [`ObjectFrame::pose_features`].
pub const POSE_FEATURES: usize = 12;

impl ObjectFrame {
    /// Network features of a world pose: `[κ (t − c), R]` with the rotation matrix flattened
    /// row-major. Unlike `Log(R)` the matrix is continuous everywhere (no jump at angle π), which
    /// suits networks that read poses rather than diffuse them.
    pub fn pose_features(&self, pose: &SE3) -> [f32; POSE_FEATURES] {
        let t = self.scale_translation(&pose.translation);
        let r = pose.rotation.to_matrix();
        let mut f = [0.0f32; POSE_FEATURES];
        for d in 0..3 {
            f[d] = t[d] as f32;
        }
        for i in 0..3 {
            for j in 0..3 {
                f[3 + 3 * i + j] = r[(i, j)] as f32;
            }
        }
        f
    }
}
