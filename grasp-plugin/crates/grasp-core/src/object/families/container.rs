//! Hollow containers of revolution: a wall whose outer radius runs linearly from
//! `bottom_radius` to `top_radius` plus a `belly` bulge, an outward lip at the rim, a cavity of
//! constant horizontal wall thickness down to a floor, and an optional narrower foot ring under
//! the base. One closed lathe profile ([`crate::object::sweep`]): the outer chain rises, the
//! inner one falls, and the inner radius is always below the outer one, so it never crosses
//! itself.
//!
//! Part of the training-object library of the Sec. III priors; depends on
//! [`crate::object::sweep`] and the parameter checks of [`super`].

use serde::{Deserialize, Serialize};

use super::{less_than, non_negative, segments_ok};
use crate::io::mesh::TriangleMesh;
use crate::object::ObjectError;
use crate::object::sweep::{SweepEnds, SweepLoop, finite_positive, sweep};

/// Profile points per wall section (outer and inner).
const WALL_STEPS: usize = 12;

fn default_segments() -> usize {
    48
}

/// An open-top container (pot, vase, jar, cup) with a rim lip and an optional foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContainerParams {
    /// Outer wall radius at the base line (before the belly).
    pub bottom_radius: f64,
    /// Outer wall radius at the rim line (before the belly).
    pub top_radius: f64,
    /// Outward bulge added at mid height, `belly · sin(π z / height)` (>= 0).
    pub belly: f64,
    /// Total height, foot and lip included.
    pub height: f64,
    /// Horizontal wall thickness (less than the smaller of `bottom_radius` and `top_radius`).
    pub wall_thickness: f64,
    /// Height of the cavity floor above z = 0 (more than `foot_height`, less than
    /// `height − lip_height`).
    pub floor_thickness: f64,
    /// How far the lip sticks out of the wall (> 0).
    pub lip_width: f64,
    /// Vertical thickness of the lip (less than `height`).
    pub lip_height: f64,
    /// Height of the foot ring (0: no foot, the wall starts at z = 0).
    #[serde(default)]
    pub foot_height: f64,
    /// How far the foot is inset from the wall (positive when there is a foot, less than
    /// `bottom_radius`).
    #[serde(default)]
    pub foot_inset: f64,
    /// Polygon segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

impl ContainerParams {
    /// Checks every field; errors are named `container.<field>`.
    pub fn validate(&self) -> Result<(), ObjectError> {
        let f = |n: &str| format!("container.{n}");
        finite_positive(&f("bottom_radius"), self.bottom_radius)?;
        finite_positive(&f("top_radius"), self.top_radius)?;
        non_negative(&f("belly"), self.belly)?;
        finite_positive(&f("height"), self.height)?;
        finite_positive(&f("wall_thickness"), self.wall_thickness)?;
        finite_positive(&f("floor_thickness"), self.floor_thickness)?;
        finite_positive(&f("lip_width"), self.lip_width)?;
        finite_positive(&f("lip_height"), self.lip_height)?;
        non_negative(&f("foot_height"), self.foot_height)?;
        non_negative(&f("foot_inset"), self.foot_inset)?;
        let r_min = self.bottom_radius.min(self.top_radius);
        less_than(
            &f("wall_thickness"),
            self.wall_thickness,
            "the smaller of bottom_radius and top_radius",
            r_min,
        )?;
        less_than(&f("lip_height"), self.lip_height, "height", self.height)?;
        less_than(
            &f("floor_thickness"),
            self.floor_thickness,
            "height - lip_height",
            self.height - self.lip_height,
        )?;
        if self.foot_height > 0.0 {
            if self.floor_thickness <= self.foot_height {
                return Err(ObjectError::invalid(
                    &f("floor_thickness"),
                    format!(
                        "must exceed foot_height ({}), got {}",
                        self.foot_height, self.floor_thickness
                    ),
                ));
            }
            if self.foot_inset <= 0.0 {
                return Err(ObjectError::invalid(
                    &f("foot_inset"),
                    format!(
                        "must be positive when there is a foot, got {}",
                        self.foot_inset
                    ),
                ));
            }
            less_than(
                &f("foot_inset"),
                self.foot_inset,
                "bottom_radius",
                self.bottom_radius,
            )?;
        }
        segments_ok(&f("segments"), self.segments)
    }

    /// Outer wall radius at height `z` (without lip and foot).
    pub fn wall_radius(&self, z: f64) -> f64 {
        let s = z / self.height;
        self.bottom_radius
            + (self.top_radius - self.bottom_radius) * s
            + self.belly * (std::f64::consts::PI * s).sin()
    }

    /// The closed lathe profile `(radius, z)`: outer chain up, lip, inner chain down to the
    /// floor (capped at `floor_thickness`). The inner chain samples the wall radius minus the
    /// thickness on its own grid (floor to just below the lip, then straight to the rim), so
    /// the faceted wall is `wall_thickness` thick to within the facet error.
    pub fn profile(&self) -> Vec<(f64, f64)> {
        let (h, t, tb) = (self.height, self.wall_thickness, self.floor_thickness);
        let z_lip = h - self.lip_height;
        let mut p = Vec::with_capacity(2 * WALL_STEPS + 8);
        let z_wall = if self.foot_height > 0.0 {
            let r_foot = self.bottom_radius - self.foot_inset;
            p.push((r_foot, 0.0));
            p.push((r_foot, self.foot_height));
            self.foot_height
        } else {
            0.0
        };
        for k in 0..=WALL_STEPS {
            let z = z_wall + (z_lip - z_wall) * k as f64 / WALL_STEPS as f64;
            p.push((self.wall_radius(z), z));
        }
        let r_lip = self.wall_radius(z_lip);
        p.push((r_lip + self.lip_width, z_lip));
        p.push((r_lip + self.lip_width, h));
        p.push((r_lip - t, h));
        // The inner wall rises straight from its last sample below the rim to the rim, so no
        // inner vertex sits at the lip's height (three collinear vertices there would be legal
        // but are a needless degenerate case for the convex decomposition).
        for k in (0..WALL_STEPS).rev() {
            let z = tb + (z_lip - tb) * k as f64 / WALL_STEPS as f64;
            p.push((self.wall_radius(z) - t, z));
        }
        p
    }

    /// The closed, outward mesh (call [`Self::validate`] first).
    pub fn build(&self) -> Result<TriangleMesh, ObjectError> {
        sweep(
            SweepLoop::Circle {
                segments: self.segments,
            },
            &self.profile(),
            SweepEnds::Caps {
                bottom: 0.0,
                top: self.floor_thickness,
            },
        )
    }
}
