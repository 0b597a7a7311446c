//! Noise-displaced blobs: a sphere whose radius in direction `u` is
//! `radius · (1 + Σₖ cₖ Yₖ(u))`, with `Yₖ` the 15 real spherical harmonics of degrees 1-3
//! (Cartesian polynomials scaled so that `max |Yₖ| = 1` on the unit sphere). Requiring
//! `Σ |cₖ| <= 0.8` keeps the radius at least `0.2 radius`, so the blob is star-shaped about its
//! centre and the lat-long mesh never folds.
//!
//! Part of the training-object library of the Sec. III priors; depends on [`super::grid`] and
//! the parameter checks of [`super`].

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::{grid::lat_long_mesh, mesh_resolution};
use crate::io::mesh::TriangleMesh;
use crate::object::ObjectError;
use crate::object::sweep::finite_positive;

/// Number of harmonic terms (degrees 1, 2, 3: 3 + 5 + 7).
pub const BLOB_TERMS: usize = 15;
/// Largest accepted `Σ |cₖ|` (the radius stays at least `1 − MAX_DISPLACEMENT` of `radius`).
pub const MAX_DISPLACEMENT: f64 = 0.8;

fn default_segments() -> usize {
    48
}

fn default_rings() -> usize {
    24
}

/// A star-shaped blob: a sphere of `radius` displaced by low-order harmonics, resting on z = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlobParams {
    /// Radius of the undisplaced sphere.
    pub radius: f64,
    /// Up to [`BLOB_TERMS`] coefficients, in the order of [`harmonics`] (missing ones are 0);
    /// `Σ |cₖ| <= MAX_DISPLACEMENT`.
    pub coefficients: Vec<f64>,
    /// Vertices per latitude ring (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// Latitude bands from pole to pole (default 24, at least 3).
    #[serde(default = "default_rings")]
    pub rings: usize,
}

/// The 15 harmonics at the unit vector `u`: x, y, z; 2xy, 2yz, 2zx, x²−y², (3z²−1)/2;
/// x(x²−3y²), y(3x²−y²), z(x²−y²)·3√3/2, xyz·3√3, x(5z²−1)·3√15/16, y(5z²−1)·3√15/16,
/// z(5z²−3)/2. Each has maximum magnitude 1 on the sphere.
pub fn harmonics(u: &Vector3<f64>) -> [f64; BLOB_TERMS] {
    let (x, y, z) = (u.x, u.y, u.z);
    let s3 = 3.0_f64.sqrt();
    let k5 = 3.0 * 15.0_f64.sqrt() / 16.0;
    [
        x,
        y,
        z,
        2.0 * x * y,
        2.0 * y * z,
        2.0 * z * x,
        x * x - y * y,
        0.5 * (3.0 * z * z - 1.0),
        x * (x * x - 3.0 * y * y),
        y * (3.0 * x * x - y * y),
        1.5 * s3 * z * (x * x - y * y),
        3.0 * s3 * x * y * z,
        k5 * x * (5.0 * z * z - 1.0),
        k5 * y * (5.0 * z * z - 1.0),
        0.5 * z * (5.0 * z * z - 3.0),
    ]
}

impl BlobParams {
    /// Checks every field; errors are named `blob.<field>`.
    pub fn validate(&self) -> Result<(), ObjectError> {
        finite_positive("blob.radius", self.radius)?;
        if self.coefficients.len() > BLOB_TERMS {
            return Err(ObjectError::invalid(
                "blob.coefficients",
                format!(
                    "at most {BLOB_TERMS} terms, got {}",
                    self.coefficients.len()
                ),
            ));
        }
        for (i, c) in self.coefficients.iter().enumerate() {
            if !c.is_finite() {
                return Err(ObjectError::invalid(
                    &format!("blob.coefficients[{i}]"),
                    format!("must be finite, got {c}"),
                ));
            }
        }
        let total: f64 = self.coefficients.iter().map(|c| c.abs()).sum();
        if total > MAX_DISPLACEMENT {
            return Err(ObjectError::invalid(
                "blob.coefficients",
                format!(
                    "sum of magnitudes must be at most {MAX_DISPLACEMENT} (keeps the radius positive), got {total}"
                ),
            ));
        }
        mesh_resolution("blob", self.segments, self.rings)
    }

    /// The radius in the unit direction `u`.
    pub fn radius_at(&self, u: &Vector3<f64>) -> f64 {
        let y = harmonics(u);
        let d: f64 = self.coefficients.iter().zip(y).map(|(c, y)| c * y).sum();
        self.radius * (1.0 + d)
    }

    /// The closed, outward mesh (call [`Self::validate`] first).
    pub fn build(&self) -> Result<TriangleMesh, ObjectError> {
        Ok(lat_long_mesh(self.rings, self.segments, |lat, lon| {
            let u = Vector3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
            Point3::from(self.radius_at(&u) * u)
        }))
    }
}
