//! Superquadrics: `|x/a|^(2/e₂) + |y/b|^(2/e₂)` raised to `e₂/e₁`, plus `|z/c|^(2/e₁)`, = 1,
//! meshed from their lat-long parametrisation (signed powers of sines and cosines, a vertex at
//! each pole). Exponent 1 gives ellipsoids, small exponents boxes with rounded edges, 2
//! octahedron-like double cones, above 2 pinched, concave shapes.
//!
//! Part of the training-object library of the Sec. III priors; depends on [`super::grid`] and
//! the parameter checks of [`super`].

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use super::{grid::lat_long_mesh, in_range, mesh_resolution};
use crate::io::mesh::TriangleMesh;
use crate::object::ObjectError;
use crate::object::sweep::finite_positive;

/// Accepted exponent range (inclusive).
pub const EXPONENT_RANGE: (f64, f64) = (0.1, 4.0);

fn default_segments() -> usize {
    48
}

fn default_rings() -> usize {
    24
}

/// A solid superquadric with full extents `size` and exponents `[e₁ (latitude), e₂ (longitude)]`,
/// resting on z = 0, centred on the Z axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuperquadricParams {
    /// Full extents `[2a, 2b, 2c]` along X, Y, Z (exact when `segments` is a multiple of 4 and
    /// `rings` even, since the axis points are then vertices).
    pub size: [f64; 3],
    /// `[e₁, e₂]`: the latitude (vertical) and longitude (horizontal) exponents, each in
    /// [`EXPONENT_RANGE`]; both at most 2 gives a convex solid.
    pub exponents: [f64; 2],
    /// Vertices per latitude ring (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// Latitude bands from pole to pole (default 24, at least 3).
    #[serde(default = "default_rings")]
    pub rings: usize,
}

/// `sign(v) |v|^e`.
fn signed_pow(v: f64, e: f64) -> f64 {
    v.signum() * v.abs().powf(e)
}

impl SuperquadricParams {
    /// Checks every field; errors are named `superquadric.<field>`.
    pub fn validate(&self) -> Result<(), ObjectError> {
        for (i, &s) in self.size.iter().enumerate() {
            finite_positive(&format!("superquadric.size[{i}]"), s)?;
        }
        for (i, &e) in self.exponents.iter().enumerate() {
            in_range(&format!("superquadric.exponents[{i}]"), e, EXPONENT_RANGE)?;
        }
        mesh_resolution("superquadric", self.segments, self.rings)
    }

    /// Whether the solid is convex (both exponents at most 2).
    pub fn is_convex(&self) -> bool {
        self.exponents.iter().all(|&e| e <= 2.0)
    }

    /// The closed, outward mesh (call [`Self::validate`] first).
    pub fn build(&self) -> Result<TriangleMesh, ObjectError> {
        let [a, b, c] = self.size.map(|s| 0.5 * s);
        let [e1, e2] = self.exponents;
        Ok(lat_long_mesh(self.rings, self.segments, |lat, lon| {
            let (cl, sl) = (signed_pow(lat.cos(), e1), signed_pow(lat.sin(), e1));
            Point3::new(
                a * cl * signed_pow(lon.cos(), e2),
                b * cl * signed_pow(lon.sin(), e2),
                c * sl,
            )
        }))
    }
}
