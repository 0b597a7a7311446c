//! Extrusions: a simple 2-D outline in the XY plane swept straight up along Z, optionally with a
//! draft (the top outline is the bottom one scaled about the Z axis by `top_scale`). The caps
//! are ear-clipped ([`super::polygon::ear_clip`]); every section is a scaled copy of the outline,
//! so a simple outline gives a solid without self-intersections for any positive scale. Plates,
//! T/L/U/cross bars, stars and flat tools (hammers, spatulas) are all extrusions.
//!
//! Part of the training-object library of the Sec. III priors; depends on [`super::polygon`],
//! [`crate::io::mesh`] and the parameter checks of [`super`].

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use super::in_range;
use super::polygon::{ear_clip, first_crossing, signed_area2};
use crate::io::mesh::TriangleMesh;
use crate::object::ObjectError;
use crate::object::sweep::{MAX_SEGMENTS, finite_positive};

/// Accepted range of `top_scale` (inclusive).
pub const TOP_SCALE_RANGE: (f64, f64) = (0.05, 2.0);

fn default_top_scale() -> f64 {
    1.0
}

/// A straight (or drafted) extrusion of a simple polygon, from z = 0 to z = `height`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtrusionParams {
    /// The outline `[x, y]`, either orientation, at least 3 points, simple (no two edges cross
    /// or touch), not closed (the last point joins the first).
    pub outline: Vec<[f64; 2]>,
    /// Extrusion height along Z.
    pub height: f64,
    /// Scale of the top outline about the Z axis (default 1: straight walls; below 1: a draft
    /// narrowing upwards), in [`TOP_SCALE_RANGE`].
    #[serde(default = "default_top_scale")]
    pub top_scale: f64,
}

impl ExtrusionParams {
    /// Checks every field; errors are named `extrusion.<field>`.
    pub fn validate(&self) -> Result<(), ObjectError> {
        validate_outline("extrusion.outline", &self.outline)?;
        finite_positive("extrusion.height", self.height)?;
        in_range("extrusion.top_scale", self.top_scale, TOP_SCALE_RANGE)
    }

    /// The closed, outward mesh (call [`Self::validate`] first).
    pub fn build(&self) -> Result<TriangleMesh, ObjectError> {
        let mut outline = self.outline.clone();
        if signed_area2(&outline) < 0.0 {
            outline.reverse();
        }
        let caps = ear_clip(&outline).ok_or_else(|| {
            ObjectError::invalid(
                "outline",
                "could not be triangulated (not a simple polygon)",
            )
        })?;
        let n = outline.len();
        let s = self.top_scale;
        let mut vertices: Vec<Point3<f64>> = outline
            .iter()
            .map(|p| Point3::new(p[0], p[1], 0.0))
            .collect();
        vertices.extend(
            outline
                .iter()
                .map(|p| Point3::new(s * p[0], s * p[1], self.height)),
        );
        let mut triangles = Vec::with_capacity(4 * n);
        for i in 0..n {
            let j = (i + 1) % n;
            let (bi, bj, ti, tj) = (i as u32, j as u32, (n + i) as u32, (n + j) as u32);
            triangles.push([bi, bj, tj]);
            triangles.push([bi, tj, ti]);
        }
        for t in caps {
            let [a, b, c] = t.map(|i| i as u32);
            triangles.push([a, c, b]); // bottom faces −Z
            triangles.push([a + n as u32, b + n as u32, c + n as u32]);
        }
        Ok(TriangleMesh {
            vertices,
            triangles,
        })
    }
}

/// Checks a simple-polygon outline: 3..=4096 finite points, no repeated neighbours, no crossing
/// or touching edges, non-zero area.
pub fn validate_outline(field: &str, outline: &[[f64; 2]]) -> Result<(), ObjectError> {
    if !(3..=MAX_SEGMENTS).contains(&outline.len()) {
        return Err(ObjectError::invalid(
            field,
            format!(
                "needs between 3 and {MAX_SEGMENTS} points, got {}",
                outline.len()
            ),
        ));
    }
    for (i, p) in outline.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(ObjectError::invalid(
                &format!("{field}[{i}]"),
                format!("must be finite, got {p:?}"),
            ));
        }
        if outline[(i + 1) % outline.len()] == *p {
            return Err(ObjectError::invalid(
                &format!("{field}[{i}]"),
                "repeats the next point",
            ));
        }
    }
    if let Some((i, j)) = first_crossing(outline) {
        return Err(ObjectError::invalid(
            field,
            format!("is not a simple polygon: edges {i} and {j} cross or touch"),
        ));
    }
    let area = 0.5 * signed_area2(outline).abs();
    if !(area.is_normal()) {
        return Err(ObjectError::invalid(
            field,
            format!("encloses no area (area {area})"),
        ));
    }
    Ok(())
}
