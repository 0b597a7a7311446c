//! Handled bodies: a cylindrical body (solid, or a cup with a floor) with one or two
//! rectangular handle frames, built like the mug's handle: each handle is a **separate closed
//! shell** whose inner-most face is the plane through a vertical vertex line of the polygonal
//! body wall (angle 0, and angle π for the second handle), so it touches the body along that
//! line only — no shared vertices, no overlap, no internal faces. Jugs, pots and pans with
//! side handles.
//!
//! Part of the training-object library of the Sec. III priors; depends on
//! [`crate::object::sweep`] and the parameter checks of [`super`].

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::{less_than, non_negative, segments_ok};
use crate::io::mesh::TriangleMesh;
use crate::object::ObjectError;
use crate::object::sweep::{SweepEnds, SweepLoop, append, finite_positive, sweep};

fn default_segments() -> usize {
    48
}

/// A cylindrical body with `handles` (1: on +X; 2: on +X and −X) rectangular handle frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandledParams {
    /// Outer circumradius of the body.
    pub radius: f64,
    /// Height of the body.
    pub height: f64,
    /// Horizontal wall thickness of a hollow body (less than `radius`); 0 makes it solid.
    #[serde(default)]
    pub wall_thickness: f64,
    /// Floor thickness of a hollow body (less than `height`; ignored when solid).
    #[serde(default)]
    pub bottom_thickness: f64,
    /// Number of handles: 1 or 2.
    pub handles: usize,
    /// Outer vertical extent of a handle (more than `2 handle_width`).
    pub handle_height: f64,
    /// Outer horizontal extent of a handle from the wall (more than `2 handle_width`).
    pub handle_reach: f64,
    /// Width of the handle bar in the handle's plane.
    pub handle_width: f64,
    /// Thickness of the handle bar along Y (less than `radius`).
    pub handle_thickness: f64,
    /// Height of the handle's centre; the handle must lie within `[0, height]`.
    pub handle_center: f64,
    /// Segments around the axis (default 48; even for two handles).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

impl HandledParams {
    /// Checks every field; errors are named `handled.<field>`.
    pub fn validate(&self) -> Result<(), ObjectError> {
        let f = |n: &str| format!("handled.{n}");
        finite_positive(&f("radius"), self.radius)?;
        finite_positive(&f("height"), self.height)?;
        non_negative(&f("wall_thickness"), self.wall_thickness)?;
        if self.wall_thickness > 0.0 {
            less_than(
                &f("wall_thickness"),
                self.wall_thickness,
                "radius",
                self.radius,
            )?;
            finite_positive(&f("bottom_thickness"), self.bottom_thickness)?;
            less_than(
                &f("bottom_thickness"),
                self.bottom_thickness,
                "height",
                self.height,
            )?;
        }
        if !(1..=2).contains(&self.handles) {
            return Err(ObjectError::invalid(
                &f("handles"),
                format!("must be 1 or 2, got {}", self.handles),
            ));
        }
        finite_positive(&f("handle_height"), self.handle_height)?;
        finite_positive(&f("handle_reach"), self.handle_reach)?;
        finite_positive(&f("handle_width"), self.handle_width)?;
        finite_positive(&f("handle_thickness"), self.handle_thickness)?;
        let two_w = 2.0 * self.handle_width;
        for (name, v) in [
            ("handle_height", self.handle_height),
            ("handle_reach", self.handle_reach),
        ] {
            if v <= two_w {
                return Err(ObjectError::invalid(
                    &f(name),
                    format!("must exceed 2 * handle_width ({two_w}) to leave an opening, got {v}"),
                ));
            }
        }
        less_than(
            &f("handle_thickness"),
            self.handle_thickness,
            "radius",
            self.radius,
        )?;
        let half = 0.5 * self.handle_height;
        let c = self.handle_center;
        if !(c.is_finite() && c - half >= 0.0 && c + half <= self.height) {
            return Err(ObjectError::invalid(
                &f("handle_center"),
                format!(
                    "the handle ({c} ± {half}) must lie within the body's height [0, {}]",
                    self.height
                ),
            ));
        }
        segments_ok(&f("segments"), self.segments)?;
        if self.handles == 2 && !self.segments.is_multiple_of(2) {
            return Err(ObjectError::invalid(
                &f("segments"),
                format!(
                    "must be even for two handles (a wall vertex at angle π), got {}",
                    self.segments
                ),
            ));
        }
        Ok(())
    }

    /// The body's lathe: loop, profile and ends (a solid cylinder or a cup with a floor).
    pub(crate) fn body_sweep(&self) -> (SweepLoop, Vec<(f64, f64)>, SweepEnds) {
        let (r, h, t, tb) = (
            self.radius,
            self.height,
            self.wall_thickness,
            self.bottom_thickness,
        );
        let circle = SweepLoop::Circle {
            segments: self.segments,
        };
        if t > 0.0 {
            (
                circle,
                vec![(r, 0.0), (r, h), (r - t, h), (r - t, tb)],
                SweepEnds::Caps {
                    bottom: 0.0,
                    top: tb,
                },
            )
        } else {
            (
                circle,
                vec![(r, 0.0), (r, h)],
                SweepEnds::Caps {
                    bottom: 0.0,
                    top: h,
                },
            )
        }
    }

    /// The handle frame in its local frame: a closed rectangular-loop sweep (loop, profile).
    pub(crate) fn handle_frame(&self) -> (SweepLoop, Vec<(f64, f64)>) {
        let w = self.handle_width;
        let th = 0.5 * self.handle_thickness;
        (
            SweepLoop::Rectangle {
                half_x: 0.5 * self.handle_height - 0.5 * w,
                half_y: 0.5 * self.handle_reach - 0.5 * w,
            },
            vec![
                (-0.5 * w, -th),
                (0.5 * w, -th),
                (0.5 * w, th),
                (-0.5 * w, th),
            ],
        )
    }

    /// Maps a point of the local handle frame to handle `which` (0: +X, 1: −X) in the object
    /// frame. Local (x, y, z) -> (y, z, x) is a cyclic permutation (a proper rotation), then a
    /// shift puts the frame's inner face on the plane x = `radius`; the second handle is
    /// turned half a turn about Z. Orientation is kept.
    pub(crate) fn handle_to_object(&self, v: &Point3<f64>, which: usize) -> Point3<f64> {
        let p = Point3::new(v.y, v.z, v.x)
            + Vector3::new(
                self.radius + 0.5 * self.handle_reach,
                0.0,
                self.handle_center,
            );
        if which == 0 {
            p
        } else {
            Point3::new(-p.x, -p.y, p.z)
        }
    }

    /// The closed, outward mesh: body plus handle shells (call [`Self::validate`] first).
    pub fn build(&self) -> Result<TriangleMesh, ObjectError> {
        let (body_loop, body_profile, body_ends) = self.body_sweep();
        let mut mesh = sweep(body_loop, &body_profile, body_ends)?;
        let (frame_loop, frame_profile) = self.handle_frame();
        let frame = sweep(frame_loop, &frame_profile, SweepEnds::Closed)?;
        for which in 0..self.handles {
            let handle = TriangleMesh {
                vertices: frame
                    .vertices
                    .iter()
                    .map(|v| self.handle_to_object(v, which))
                    .collect(),
                triangles: frame.triangles.clone(),
            };
            append(&mut mesh, &handle);
        }
        Ok(mesh)
    }
}
