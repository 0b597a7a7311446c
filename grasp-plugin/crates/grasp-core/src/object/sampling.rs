//! Area-weighted surface sampling with per-point normals and optional Gaussian noise.
//!
//! A triangle is chosen with probability proportional to its area (binary search in the
//! cumulative areas), then a uniform point in it (two uniforms, reflected into the triangle).
//! Each point carries its triangle's unit normal (outward for an outward mesh). Noise, if
//! any, displaces the point by an isotropic Gaussian (σ per axis, metres); the normal stays the
//! true surface normal, as a depth sensor's estimated normals would approximate it.
//!
//! Everything draws from the caller's RNG in a fixed order, so the same seed gives the same
//! cloud. Cost: `O(T)` setup, `O(log T)` per point.

use nalgebra::{Point3, Vector3};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use super::ObjectError;
use crate::io::cloud::PointCloud;
use crate::io::mesh::TriangleMesh;

/// Largest accepted point count (guards memory against absurd inputs).
pub const MAX_POINTS: usize = 50_000_000;

/// How many points to draw and how noisy they are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleOptions {
    /// Number of points (at least 1).
    pub count: usize,
    /// Standard deviation of the isotropic Gaussian position noise, metres (0 = exact).
    #[serde(default)]
    pub noise_sigma: f64,
    /// Partial views only: give up after `count * max_candidates_factor` candidates
    /// (default 200, i.e. at least 0.5 % of the surface must be visible).
    #[serde(default = "default_factor")]
    pub max_candidates_factor: usize,
}

fn default_factor() -> usize {
    200
}

impl SampleOptions {
    /// `count` exact points (no noise).
    pub fn new(count: usize) -> Self {
        SampleOptions {
            count,
            noise_sigma: 0.0,
            max_candidates_factor: default_factor(),
        }
    }

    /// The same options with noise σ (metres).
    pub fn with_noise(mut self, sigma: f64) -> Self {
        self.noise_sigma = sigma;
        self
    }

    /// Checks the count, the noise and the candidate factor.
    pub fn validate(&self) -> Result<(), ObjectError> {
        if !(1..=MAX_POINTS).contains(&self.count) {
            return Err(ObjectError::invalid(
                "sample.count",
                format!("must be between 1 and {MAX_POINTS}, got {}", self.count),
            ));
        }
        if !(self.noise_sigma.is_finite() && self.noise_sigma >= 0.0) {
            return Err(ObjectError::invalid(
                "sample.noise_sigma",
                format!("must be finite and non-negative, got {}", self.noise_sigma),
            ));
        }
        if self.max_candidates_factor == 0 {
            return Err(ObjectError::invalid(
                "sample.max_candidates_factor",
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// One sampled surface point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Position on the triangle (before noise).
    pub point: Point3<f64>,
    /// The triangle's unit normal.
    pub normal: Vector3<f64>,
    /// Index of the triangle in the mesh.
    pub triangle: usize,
}

/// Precomputed area distribution over a mesh's triangles.
#[derive(Debug, Clone)]
pub struct SurfaceSampler {
    corners: Vec<[Point3<f64>; 3]>,
    normals: Vec<Vector3<f64>>,
    /// Cumulative areas; `cumulative[i]` = area of triangles `0..=i`.
    cumulative: Vec<f64>,
}

impl SurfaceSampler {
    /// Prepares `mesh`; errors if it has no triangle of positive area or a bad index.
    pub fn new(mesh: &TriangleMesh) -> Result<SurfaceSampler, ObjectError> {
        let n = mesh.vertices.len();
        let mut corners = Vec::with_capacity(mesh.triangles.len());
        let mut normals = Vec::with_capacity(mesh.triangles.len());
        let mut cumulative = Vec::with_capacity(mesh.triangles.len());
        let mut total = 0.0;
        for (i, t) in mesh.triangles.iter().enumerate() {
            if t.iter().any(|&k| k as usize >= n) {
                return Err(ObjectError::invalid(
                    &format!("mesh.triangles[{i}]"),
                    format!("index out of range ({t:?}, {n} vertices)"),
                ));
            }
            let c = t.map(|k| mesh.vertices[k as usize]);
            let cross = (c[1] - c[0]).cross(&(c[2] - c[0]));
            let area = 0.5 * cross.norm();
            // Zero-area triangles get weight 0 and are never drawn, so their (undefined)
            // normal never reaches a cloud.
            let normal = cross.try_normalize(0.0).unwrap_or_else(Vector3::z);
            if !area.is_finite() {
                return Err(ObjectError::invalid(
                    &format!("mesh.triangles[{i}]"),
                    "has non-finite area",
                ));
            }
            total += area;
            corners.push(c);
            normals.push(normal);
            cumulative.push(total);
        }
        if total.is_nan() || total <= 0.0 {
            return Err(ObjectError::invalid(
                "mesh",
                "has no triangle with positive area",
            ));
        }
        Ok(SurfaceSampler {
            corners,
            normals,
            cumulative,
        })
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// Draws one uniform surface point (three uniforms from `rng`).
    pub fn sample(&self, rng: &mut dyn Rng) -> SurfacePoint {
        let total = self.area();
        let r = rng.random::<f64>() * total;
        // First triangle whose cumulative area exceeds r (skips zero-area triangles).
        let triangle = self
            .cumulative
            .partition_point(|&c| c <= r)
            .min(self.cumulative.len() - 1);
        let [a, b, c] = self.corners[triangle];
        let (mut s, mut t) = (rng.random::<f64>(), rng.random::<f64>());
        if s + t > 1.0 {
            // Reflect the upper half of the unit square onto the triangle: still uniform.
            (s, t) = (1.0 - s, 1.0 - t);
        }
        SurfacePoint {
            point: a + s * (b - a) + t * (c - a),
            normal: self.normals[triangle],
            triangle,
        }
    }
}

/// One standard normal variate (Box-Muller; two uniforms, the second output discarded so the
/// draw count per call is fixed).
pub(crate) fn standard_normal(rng: &mut dyn Rng) -> f64 {
    let u1 = 1.0 - rng.random::<f64>(); // (0, 1]: ln is finite
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Isotropic Gaussian displacement with σ per axis (no draws when σ = 0).
pub(crate) fn noise(rng: &mut dyn Rng, sigma: f64) -> Vector3<f64> {
    if sigma == 0.0 {
        return Vector3::zeros();
    }
    Vector3::new(
        standard_normal(rng),
        standard_normal(rng),
        standard_normal(rng),
    ) * sigma
}

/// Samples `options.count` points uniformly over the surface of `mesh`, with normals.
pub fn sample_surface(
    mesh: &TriangleMesh,
    options: &SampleOptions,
    rng: &mut dyn Rng,
) -> Result<PointCloud, ObjectError> {
    options.validate()?;
    let sampler = SurfaceSampler::new(mesh)?;
    let mut points = Vec::with_capacity(options.count);
    let mut normals = Vec::with_capacity(options.count);
    for _ in 0..options.count {
        let s = sampler.sample(rng);
        points.push(s.point + noise(rng, options.noise_sigma));
        normals.push(s.normal);
    }
    Ok(PointCloud::new(points, Some(normals))?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    #[test]
    fn normal_variates_have_unit_variance() {
        let mut rng = StdRng::seed_from_u64(1);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
        assert!(mean.abs() < 0.011, "{mean}");
        assert!((var - 1.0).abs() < 0.016, "{var}");
    }

    #[test]
    fn zero_area_triangles_are_never_drawn() {
        let mesh = TriangleMesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(2.0, 0.0, 0.0),
            ],
            triangles: vec![[0, 1, 3], [0, 1, 2], [0, 3, 1]],
        };
        let s = SurfaceSampler::new(&mesh).unwrap();
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..1000 {
            assert_eq!(s.sample(&mut rng).triangle, 1);
        }
    }

    #[test]
    fn bad_options_are_errors() {
        assert!(SampleOptions::new(0).validate().is_err());
        let e = SampleOptions::new(5)
            .with_noise(f64::NAN)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(e.contains("noise_sigma"), "{e}");
        assert!(SampleOptions::new(5).with_noise(-1.0).validate().is_err());
    }
}
