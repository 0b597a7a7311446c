//! The latitude-longitude mesh builder shared by the star-shaped training families
//! (superquadrics and blobs): a ring per latitude band and a vertex at each pole.
//!
//! Part of the training-object library of the Sec. III priors; depends on [`crate::io::mesh`]
//! only.

use nalgebra::{Point3, Vector3};

use crate::io::mesh::TriangleMesh;

/// A closed lat-long mesh of `surface(latitude, longitude)`: `rings` bands from the south pole
/// (latitude −π/2) to the north pole (+π/2), `segments` vertices per ring (longitude 0 on +X).
///
/// Needs `rings >= 2` and `segments >= 3` (the callers validate). The triangles are
/// reoriented outward (positive signed volume) and the mesh is moved into the object frame
/// ([`place_in_object_frame`]). For a surface that is star-shaped about the origin along the grid
/// directions the result has no self-intersections.
pub fn lat_long_mesh(
    rings: usize,
    segments: usize,
    surface: impl Fn(f64, f64) -> Point3<f64>,
) -> TriangleMesh {
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    let mut vertices = Vec::with_capacity((rings - 1) * segments + 2);
    vertices.push(surface(-FRAC_PI_2, 0.0));
    for j in 1..rings {
        let lat = -FRAC_PI_2 + PI * j as f64 / rings as f64;
        for k in 0..segments {
            vertices.push(surface(lat, TAU * k as f64 / segments as f64));
        }
    }
    vertices.push(surface(FRAC_PI_2, 0.0));
    let north = (vertices.len() - 1) as u32;
    let at = |ring: usize, k: usize| (1 + ring * segments + k % segments) as u32;
    let mut triangles = Vec::with_capacity(2 * rings * segments);
    for k in 0..segments {
        triangles.push([0, at(0, k + 1), at(0, k)]);
        triangles.push([north, at(rings - 2, k), at(rings - 2, k + 1)]);
    }
    for j in 0..rings - 2 {
        for k in 0..segments {
            triangles.push([at(j, k), at(j, k + 1), at(j + 1, k + 1)]);
            triangles.push([at(j, k), at(j + 1, k + 1), at(j + 1, k)]);
        }
    }
    let mut mesh = TriangleMesh {
        vertices,
        triangles,
    };
    if mesh.signed_volume() < 0.0 {
        mesh.flip_orientation();
    }
    place_in_object_frame(&mut mesh);
    mesh
}

/// Translates `mesh` so that its bounding box is centred on the Z axis and its lowest vertex
/// is on z = 0 (the object frame of every kind).
pub fn place_in_object_frame(mesh: &mut TriangleMesh) {
    let Some(first) = mesh.vertices.first().copied() else {
        return;
    };
    let (lo, hi) = mesh
        .vertices
        .iter()
        .fold((first, first), |(lo, hi), v| (lo.inf(v), hi.sup(v)));
    let shift = Vector3::new(-0.5 * (lo.x + hi.x), -0.5 * (lo.y + hi.y), -lo.z);
    for v in &mut mesh.vertices {
        *v += shift;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_sphere_grid_is_closed_and_outward() {
        let m = lat_long_mesh(8, 12, |lat, lon| {
            Point3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin())
        });
        assert_eq!(m.welded().watertight_defect(), None);
        let v = m.signed_volume();
        assert!(v > 3.0 && v < 4.0 * std::f64::consts::PI / 3.0, "{v}");
        assert!(m.vertices.iter().all(|p| p.z >= 0.0));
    }
}
