//! Exact convex parts of the training families, for the physics hold test (see
//! [`crate::object::parts`], whose `ObjectSpec::convex_parts` delegates the families here).
//!
//! * Extrusions: the outline's convex pieces ([`crate::object::polygon`]: ear clipping plus
//!   Hertel–Mehlhorn), each swept into a prism — or, with a draft, the hull of the piece at
//!   z = 0 and the piece scaled by `top_scale` at the top, which is exact because the drafted
//!   solid over a convex piece is a slab of a cone over it.
//! * Revolutions and handled bodies: lathe sweeps, decomposed by
//!   [`crate::object::parts::sweep_parts`] (the handles' frames too, mapped like the mesh).
//! * Containers: `None` for now — `sweep_parts` of their hollow profile does not tile the mesh
//!   volume to 1e-9 (up to ~1 % short), see `family_parts`.
//! * Superquadrics and blobs: one part of every mesh vertex when the faceted mesh is convex
//!   (every vertex on or below every face plane, to `1e-12` of the size), else `None` (the
//!   judges fall back to their own decomposition).
//!
//! Part of the training-object library of the Sec. III priors; depends on the rest of
//! [`crate::object`] only.

use nalgebra::Point3;

use super::{ExtrusionParams, HandledParams};
use crate::io::mesh::TriangleMesh;
use crate::object::ObjectError;
use crate::object::kinds::ObjectSpec;
use crate::object::parts::{ConvexPart, sweep_parts};
use crate::object::polygon::convex_pieces;
use crate::object::sweep::SweepEnds;

/// The exact parts of a family's spec (already validated), `Ok(None)` when there are none,
/// or for a spec that is not a family.
pub(crate) fn family_parts(spec: &ObjectSpec) -> Result<Option<Vec<ConvexPart>>, ObjectError> {
    let parts = match spec {
        ObjectSpec::Superquadric(_) | ObjectSpec::Blob(_) => {
            return Ok(convex_mesh_part(&spec.mesh()?).map(|p| vec![p]));
        }
        ObjectSpec::Extrusion(p) => extrusion_parts(p)?,
        ObjectSpec::Revolution(p) => {
            let (circle, profile, ends) = p.sweep_inputs();
            sweep_parts(circle, &profile, ends)?
        }
        // `sweep_parts` of the container's hollow profile loses up to ~1 % of the volume (the
        // 2-D pieces tile the section exactly, the swept hulls do not: seed 10 with 4 segments
        // loses 1.9 %), so containers fall back until that is understood.
        ObjectSpec::Container(_) => return Ok(None),
        ObjectSpec::Handled(p) => handled_parts(p)?,
        _ => return Ok(None),
    };
    Ok(Some(parts))
}

/// One part holding every vertex if the closed, outward `mesh` is convex, else `None`.
pub(crate) fn convex_mesh_part(mesh: &TriangleMesh) -> Option<ConvexPart> {
    let size = mesh
        .vertices
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.coords.amax()));
    let tol = 1e-12 * size;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let n = (b - a).cross(&(c - a));
        let norm = n.norm();
        if norm == 0.0 {
            continue;
        }
        let n = n / norm;
        if mesh.vertices.iter().any(|v| n.dot(&(v - a)) > tol) {
            return None;
        }
    }
    let mut points: Vec<Point3<f64>> = Vec::with_capacity(mesh.vertices.len());
    for v in &mesh.vertices {
        if !points.contains(v) {
            points.push(*v);
        }
    }
    Some(ConvexPart { points })
}

fn extrusion_parts(p: &ExtrusionParams) -> Result<Vec<ConvexPart>, ObjectError> {
    let outline: Vec<(f64, f64)> = p.outline.iter().map(|q| (q[0], q[1])).collect();
    let pieces = convex_pieces(&outline, "extrusion.outline")?;
    let s = p.top_scale;
    Ok(pieces
        .iter()
        .map(|piece| {
            let bottom = piece.iter().map(|&(x, y)| Point3::new(x, y, 0.0));
            let top = piece
                .iter()
                .map(|&(x, y)| Point3::new(s * x, s * y, p.height));
            ConvexPart {
                points: bottom.chain(top).collect(),
            }
        })
        .collect())
}

fn handled_parts(p: &HandledParams) -> Result<Vec<ConvexPart>, ObjectError> {
    let (body_loop, body_profile, body_ends) = p.body_sweep();
    let mut parts = sweep_parts(body_loop, &body_profile, body_ends)?;
    let (frame_loop, frame_profile) = p.handle_frame();
    let frame = sweep_parts(frame_loop, &frame_profile, SweepEnds::Closed)?;
    for which in 0..p.handles {
        parts.extend(frame.iter().map(|part| {
            ConvexPart {
                points: part
                    .points
                    .iter()
                    .map(|v| p.handle_to_object(v, which))
                    .collect(),
            }
        }));
    }
    Ok(parts)
}
