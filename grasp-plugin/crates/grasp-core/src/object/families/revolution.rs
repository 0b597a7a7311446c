//! Solids of revolution of a free `(radius, z)` profile whose heights strictly increase, so the
//! profile is monotone in z and the lathe ([`crate::object::sweep`]) can never cross itself;
//! flat caps at both ends. Knobs (a stem under a disc), screwdrivers (a thick handle and a thin
//! shaft), heavy-based bottles and random vases are all revolutions.
//!
//! Part of the training-object library of the Sec. III priors; depends on
//! [`crate::object::sweep`] and the parameter checks of [`super`].

use serde::{Deserialize, Serialize};

use super::segments_ok;
use crate::io::mesh::TriangleMesh;
use crate::object::ObjectError;
use crate::object::sweep::{MAX_SEGMENTS, SweepEnds, SweepLoop, sweep};

fn default_segments() -> usize {
    48
}

/// A solid of revolution about Z of `profile`, from z = `profile[0][1]` = 0 upwards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RevolutionParams {
    /// `[radius, z]` points from the base up: at least 2, radii positive, `z` strictly
    /// increasing and starting at 0. Flat caps close the first and last rings.
    pub profile: Vec<[f64; 2]>,
    /// Polygon segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

impl RevolutionParams {
    /// Checks every field; errors are named `revolution.<field>`.
    pub fn validate(&self) -> Result<(), ObjectError> {
        let p = &self.profile;
        if !(2..=MAX_SEGMENTS).contains(&p.len()) {
            return Err(ObjectError::invalid(
                "revolution.profile",
                format!("needs between 2 and {MAX_SEGMENTS} points, got {}", p.len()),
            ));
        }
        for (i, &[r, z]) in p.iter().enumerate() {
            let field = format!("revolution.profile[{i}]");
            if !(r.is_finite() && z.is_finite()) {
                return Err(ObjectError::invalid(
                    &field,
                    format!("must be finite, got [{r}, {z}]"),
                ));
            }
            if r <= 0.0 {
                return Err(ObjectError::invalid(
                    &field,
                    format!("radius must be positive, got {r}"),
                ));
            }
            if i == 0 && z != 0.0 {
                return Err(ObjectError::invalid(
                    &field,
                    format!("must start at z = 0 (the base), got {z}"),
                ));
            }
            if i > 0 && z <= p[i - 1][1] {
                return Err(ObjectError::invalid(
                    &field,
                    format!("z must increase strictly, got {z} after {}", p[i - 1][1]),
                ));
            }
        }
        segments_ok("revolution.segments", self.segments)
    }

    /// The lathe this revolution is: loop, profile and ends. The mesh and the exact convex
    /// parts are both built from it, so they cannot drift apart.
    pub(crate) fn sweep_inputs(&self) -> (SweepLoop, Vec<(f64, f64)>, SweepEnds) {
        let profile: Vec<(f64, f64)> = self.profile.iter().map(|p| (p[0], p[1])).collect();
        let top = profile.last().map_or(0.0, |p| p.1);
        let circle = SweepLoop::Circle {
            segments: self.segments,
        };
        (circle, profile, SweepEnds::Caps { bottom: 0.0, top })
    }

    /// The closed, outward mesh (call [`Self::validate`] first).
    pub fn build(&self) -> Result<TriangleMesh, ObjectError> {
        let (circle, profile, ends) = self.sweep_inputs();
        sweep(circle, &profile, ends)
    }
}
