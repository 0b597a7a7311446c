//! The mesh builder: a generalised lathe.
//!
//! A 2-D profile of `(offset, z)` points is swept around a closed convex loop in the XY plane:
//!
//! * [`SweepLoop::Circle`]: offset `d` is the radius of a regular `segments`-gon (vertex 0 at
//!   angle 0, i.e. on +X). Offsets must be positive.
//! * [`SweepLoop::Rectangle`]: offset `d` gives the rectangle with half extents
//!   `(half_x + d, half_y + d)` (4 corners per ring), so a negative offset is an inner wall of
//!   constant thickness. Both half extents must stay positive.
//!
//! Each profile point becomes a ring of vertices at height `z`; consecutive rings are joined by
//! quads split into two triangles. The ends are closed by [`SweepEnds::Caps`] (a triangle fan
//! from a centre on the Z axis to the first and to the last ring; putting the centre at a
//! different height than the ring gives a pole, as spheres and capsules need) or the profile is
//! itself a closed polygon ([`SweepEnds::Closed`], no caps: pipes, rings, frames).
//!
//! Because every ring has the same vertex count and the caps use every ring edge once, the
//! result is closed by construction. Orientation is normalised afterwards: if the swept solid
//! has negative signed volume (the profile ran the "wrong" way), all triangles are flipped,
//! so callers need not care about the profile direction. A profile that crosses itself is
//! still closed but not a valid solid; the builder cannot detect that, so kinds only pass
//! simple profiles.

use nalgebra::{Point3, Vector3};

use super::ObjectError;
use crate::io::mesh::TriangleMesh;

/// Largest accepted number of circle segments (guards memory against absurd inputs).
pub const MAX_SEGMENTS: usize = 4096;

/// The closed convex loop the profile is swept around (in the XY plane, centred on Z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepLoop {
    /// A regular polygon with `segments` vertices; offset = circumradius.
    Circle {
        /// Number of vertices per ring (at least 3).
        segments: usize,
    },
    /// An axis-aligned rectangle; offset `d` gives half extents `(half_x + d, half_y + d)`.
    Rectangle {
        /// Half extent along X at offset 0.
        half_x: f64,
        /// Half extent along Y at offset 0.
        half_y: f64,
    },
}

/// How the ends of the profile are closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepEnds {
    /// Fan caps from `(0, 0, bottom)` to the first ring and from `(0, 0, top)` to the last.
    /// A centre at the ring's own height gives a flat cap; elsewhere a cone/pole.
    Caps {
        /// Height of the centre of the cap closing the first ring.
        bottom: f64,
        /// Height of the centre of the cap closing the last ring.
        top: f64,
    },
    /// The profile is a closed polygon (last point joins the first); no caps.
    Closed,
}

impl SweepLoop {
    /// Number of vertices per ring.
    pub fn ring_len(&self) -> usize {
        match self {
            SweepLoop::Circle { segments } => *segments,
            SweepLoop::Rectangle { .. } => 4,
        }
    }

    /// The ring at offset `d` and height `z`, counter-clockwise seen from +Z.
    fn ring(&self, d: f64, z: f64) -> Vec<Point3<f64>> {
        (0..self.ring_len())
            .map(|k| self.ring_vertex(k, d, z))
            .collect()
    }

    /// Vertex `k` (taken modulo [`SweepLoop::ring_len`]) of the ring at offset `d`, height `z`.
    /// The exact convex parts ([`super::parts`]) use this very formula, so their points are
    /// bit-identical to the mesh's vertices.
    pub(super) fn ring_vertex(&self, k: usize, d: f64, z: f64) -> Point3<f64> {
        match *self {
            SweepLoop::Circle { segments } => {
                let k = k % segments;
                let t = std::f64::consts::TAU * k as f64 / segments as f64;
                Point3::new(d * t.cos(), d * t.sin(), z)
            }
            SweepLoop::Rectangle { half_x, half_y } => {
                let (a, b) = (half_x + d, half_y + d);
                match k % 4 {
                    0 => Point3::new(a, -b, z),
                    1 => Point3::new(a, b, z),
                    2 => Point3::new(-a, b, z),
                    _ => Point3::new(-a, -b, z),
                }
            }
        }
    }

    /// Checks that offset `d` gives a proper (non-degenerate) ring.
    fn check_offset(&self, d: f64, field: &str) -> Result<(), ObjectError> {
        match *self {
            SweepLoop::Circle { .. } => {
                if d > 0.0 {
                    Ok(())
                } else {
                    Err(ObjectError::invalid(
                        field,
                        format!("offset must be positive for a circle loop, got {d}"),
                    ))
                }
            }
            SweepLoop::Rectangle { half_x, half_y } => {
                if half_x + d > 0.0 && half_y + d > 0.0 {
                    Ok(())
                } else {
                    Err(ObjectError::invalid(
                        field,
                        format!(
                            "offset {d} collapses the rectangle ({half_x}, {half_y}); half extents plus offset must stay positive"
                        ),
                    ))
                }
            }
        }
    }
}

/// Sweeps `profile` (`(offset, z)` pairs) around `loop_shape` and closes it per `ends`.
///
/// Errors (naming `sweep.*` fields) for fewer than 2 points (3 when closed), non-finite
/// values, repeated consecutive points, bad segment counts and offsets that collapse a ring.
/// The result is watertight with positive signed volume.
pub fn sweep(
    loop_shape: SweepLoop,
    profile: &[(f64, f64)],
    ends: SweepEnds,
) -> Result<TriangleMesh, ObjectError> {
    validate_sweep(loop_shape, profile, ends)?;
    let closed = matches!(ends, SweepEnds::Closed);
    let n = loop_shape.ring_len();
    let m = profile.len();
    let mut mesh = TriangleMesh {
        vertices: Vec::with_capacity(n * m + 2),
        triangles: Vec::with_capacity(2 * n * m + 2 * n),
    };
    for &(d, z) in profile {
        mesh.vertices.extend(loop_shape.ring(d, z));
    }
    let idx = |ring: usize, k: usize| (ring * n + k % n) as u32;
    let bands = if closed { m } else { m - 1 };
    for i in 0..bands {
        let j = (i + 1) % m;
        for k in 0..n {
            // Quad (i,k) (i,k+1) (j,k+1) (j,k): outward when the profile rises on the outside.
            mesh.triangles
                .push([idx(i, k), idx(i, k + 1), idx(j, k + 1)]);
            mesh.triangles.push([idx(i, k), idx(j, k + 1), idx(j, k)]);
        }
    }
    if let SweepEnds::Caps { bottom, top } = ends {
        let cb = mesh.vertices.len() as u32;
        mesh.vertices.push(Point3::new(0.0, 0.0, bottom));
        let ct = cb + 1;
        mesh.vertices.push(Point3::new(0.0, 0.0, top));
        for k in 0..n {
            mesh.triangles.push([cb, idx(0, k + 1), idx(0, k)]);
            mesh.triangles.push([ct, idx(m - 1, k), idx(m - 1, k + 1)]);
        }
    }
    let volume = mesh.signed_volume();
    if volume.is_nan() || volume == 0.0 {
        return Err(ObjectError::invalid("sweep.profile", "encloses no volume"));
    }
    if volume < 0.0 {
        mesh.flip_orientation();
    }
    Ok(mesh)
}

/// The input checks of [`sweep`] (shared with [`super::parts::sweep_parts`], which must accept
/// exactly the sweeps that build).
pub(super) fn validate_sweep(
    loop_shape: SweepLoop,
    profile: &[(f64, f64)],
    ends: SweepEnds,
) -> Result<(), ObjectError> {
    match loop_shape {
        SweepLoop::Circle { segments } => {
            if !(3..=MAX_SEGMENTS).contains(&segments) {
                return Err(ObjectError::invalid(
                    "sweep.segments",
                    format!("must be between 3 and {MAX_SEGMENTS}, got {segments}"),
                ));
            }
        }
        SweepLoop::Rectangle { half_x, half_y } => {
            finite_positive("sweep.half_x", half_x)?;
            finite_positive("sweep.half_y", half_y)?;
        }
    }
    let closed = matches!(ends, SweepEnds::Closed);
    let min_points = if closed { 3 } else { 2 };
    if profile.len() < min_points {
        return Err(ObjectError::invalid(
            "sweep.profile",
            format!("needs at least {min_points} points, got {}", profile.len()),
        ));
    }
    for (i, &(d, z)) in profile.iter().enumerate() {
        let field = format!("sweep.profile[{i}]");
        if !(d.is_finite() && z.is_finite()) {
            return Err(ObjectError::invalid(
                &field,
                format!("must be finite, got ({d}, {z})"),
            ));
        }
        loop_shape.check_offset(d, &field)?;
        let next = if i + 1 < profile.len() {
            Some(profile[i + 1])
        } else if closed {
            Some(profile[0])
        } else {
            None
        };
        if next == Some((d, z)) {
            return Err(ObjectError::invalid(
                &field,
                "repeats the next profile point (degenerate band)",
            ));
        }
    }
    if let SweepEnds::Caps { bottom, top } = ends
        && !(bottom.is_finite() && top.is_finite())
    {
        return Err(ObjectError::invalid(
            "sweep.caps",
            format!("cap centres must be finite, got ({bottom}, {top})"),
        ));
    }

    Ok(())
}

/// Appends `other` to `mesh` as a separate shell (indices shifted).
pub fn append(mesh: &mut TriangleMesh, other: &TriangleMesh) {
    let base = mesh.vertices.len() as u32;
    mesh.vertices.extend_from_slice(&other.vertices);
    mesh.triangles
        .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
}

/// Translates every vertex by `t`.
pub fn translate(mesh: &mut TriangleMesh, t: Vector3<f64>) {
    for v in &mut mesh.vertices {
        *v += t;
    }
}

pub(crate) fn finite_positive(field: &str, v: f64) -> Result<(), ObjectError> {
    if !v.is_finite() {
        Err(ObjectError::invalid(
            field,
            format!("must be finite, got {v}"),
        ))
    } else if v <= 0.0 {
        Err(ObjectError::invalid(
            field,
            format!("must be positive, got {v}"),
        ))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(m: &TriangleMesh) {
        assert_eq!(m.welded().watertight_defect(), None);
        assert!(m.signed_volume() > 0.0);
    }

    #[test]
    fn cylinder_prism_volume_is_exact() {
        let n = 7;
        let m = sweep(
            SweepLoop::Circle { segments: n },
            &[(0.5, 0.0), (0.5, 2.0)],
            SweepEnds::Caps {
                bottom: 0.0,
                top: 2.0,
            },
        )
        .unwrap();
        check(&m);
        let nf = n as f64;
        let expected = nf / 2.0 * 0.25 * (std::f64::consts::TAU / nf).sin() * 2.0;
        assert!((m.signed_volume() - expected).abs() < 1e-12);
    }

    #[test]
    fn reversed_profile_is_reoriented() {
        let m = sweep(
            SweepLoop::Rectangle {
                half_x: 1.0,
                half_y: 2.0,
            },
            &[(0.0, 3.0), (0.0, 0.0)],
            SweepEnds::Caps {
                bottom: 3.0,
                top: 0.0,
            },
        )
        .unwrap();
        check(&m);
        assert!((m.signed_volume() - 24.0).abs() < 1e-12);
    }

    #[test]
    fn closed_profile_ring_volume() {
        // Square annulus frame: outer 2x2 (offset +0.5 on a 1.5 half square), inner 1x1.
        let m = sweep(
            SweepLoop::Rectangle {
                half_x: 0.75,
                half_y: 0.75,
            },
            &[(-0.25, 0.0), (0.25, 0.0), (0.25, 1.0), (-0.25, 1.0)],
            SweepEnds::Closed,
        )
        .unwrap();
        check(&m);
        assert!((m.signed_volume() - (4.0 - 1.0)).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let c = SweepLoop::Circle { segments: 8 };
        let caps = SweepEnds::Caps {
            bottom: 0.0,
            top: 1.0,
        };
        let e = sweep(c, &[(1.0, 0.0)], caps).unwrap_err().to_string();
        assert!(e.contains("sweep.profile"), "{e}");
        let e = sweep(c, &[(1.0, 0.0), (0.0, 1.0)], caps)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sweep.profile[1]"), "{e}");
        let e = sweep(c, &[(1.0, 0.0), (f64::NAN, 1.0)], caps)
            .unwrap_err()
            .to_string();
        assert!(e.contains("finite"), "{e}");
        let e = sweep(c, &[(1.0, 0.0), (1.0, 0.0)], caps)
            .unwrap_err()
            .to_string();
        assert!(e.contains("repeats"), "{e}");
        let e = sweep(
            SweepLoop::Circle { segments: 2 },
            &[(1.0, 0.0), (1.0, 1.0)],
            caps,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("sweep.segments"), "{e}");
        let r = SweepLoop::Rectangle {
            half_x: 1.0,
            half_y: 0.1,
        };
        assert!(sweep(r, &[(-0.2, 0.0), (-0.2, 1.0)], caps).is_err());
        // Flat profile: no volume.
        assert!(
            sweep(
                c,
                &[(1.0, 0.0), (2.0, 0.0)],
                SweepEnds::Caps {
                    bottom: 0.0,
                    top: 0.0
                }
            )
            .is_err()
        );
    }
}
