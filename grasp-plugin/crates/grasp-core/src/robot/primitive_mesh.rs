//! Triangle meshes of URDF collision primitives, for the exact judges and the sphere cover of a
//! user's robot. Boxes are exact; cylinders, spheres and capsules are **circumscribed**
//! polyhedra (every face at least the primitive's radius from its axis or centre), so a clear
//! hull proves the primitive clear, as with the published meshes.

use std::f64::consts::PI;

use nalgebra::Point3;

use crate::io::mesh::TriangleMesh;

/// Segments around the axis of revolved primitives.
const SEGMENTS: usize = 16;
/// Latitude bands of a sphere (and of a capsule's two caps together).
const BANDS: usize = 8;

/// The box with half extents `half`, centred at the origin (12 triangles).
pub fn box_mesh(half: [f64; 3]) -> TriangleMesh {
    let [x, y, z] = half;
    let vertices = (0..8)
        .map(|i| {
            let s = |bit: usize, v: f64| if i & bit == 0 { -v } else { v };
            Point3::new(s(1, x), s(2, y), s(4, z))
        })
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    TriangleMesh {
        vertices,
        triangles,
    }
}

/// A solid of revolution about Z from a profile of `(z, radius)` rings, bottom to top; a ring of
/// radius 0 is a single pole vertex. Each ring's polygon circumscribes its circle.
fn revolved(profile: &[(f64, f64)]) -> TriangleMesh {
    let grow = 1.0 / (PI / SEGMENTS as f64).cos();
    let mut vertices = Vec::new();
    let mut rings: Vec<Vec<u32>> = Vec::new();
    for &(z, r) in profile {
        let start = vertices.len() as u32;
        if r == 0.0 {
            vertices.push(Point3::new(0.0, 0.0, z));
            rings.push(vec![start]);
            continue;
        }
        for k in 0..SEGMENTS {
            let a = 2.0 * PI * k as f64 / SEGMENTS as f64;
            vertices.push(Point3::new(r * grow * a.cos(), r * grow * a.sin(), z));
        }
        rings.push((start..start + SEGMENTS as u32).collect());
    }
    let mut triangles = Vec::new();
    for pair in rings.windows(2) {
        let (lo, hi) = (&pair[0], &pair[1]);
        for k in 0..SEGMENTS {
            let at =
                |ring: &Vec<u32>, i: usize| ring[if ring.len() == 1 { 0 } else { i % SEGMENTS }];
            let (a, b) = (at(lo, k), at(lo, k + 1));
            let (c, d) = (at(hi, k), at(hi, k + 1));
            if lo.len() > 1 {
                triangles.push([a, b, d]);
            }
            if hi.len() > 1 {
                triangles.push([a, d, c]);
            }
        }
    }
    TriangleMesh {
        vertices,
        triangles,
    }
}

/// A cylinder of `radius` along Z, `length` long, centred at the origin (URDF convention).
pub fn cylinder_mesh(radius: f64, length: f64) -> TriangleMesh {
    let h = 0.5 * length;
    revolved(&[(-h, 0.0), (-h, radius), (h, radius), (h, 0.0)])
}

/// Latitude rings of a circumscribed sphere of `radius`, the lower half shifted by `-shift` and
/// the upper half by `+shift` along Z (a capsule; `shift = 0` for a sphere).
fn rounded(radius: f64, shift: f64) -> TriangleMesh {
    let band = PI / BANDS as f64;
    let grow = 1.0 / (0.5 * band).cos();
    let mut profile = Vec::new();
    for k in 0..=BANDS {
        let phi = -0.5 * PI + band * k as f64;
        let (z, r) = (radius * grow * phi.sin(), radius * grow * phi.cos());
        let r = if k == 0 || k == BANDS { 0.0 } else { r };
        if 2 * k < BANDS {
            profile.push((z - shift, r));
        } else if 2 * k == BANDS {
            profile.push((z - shift, r));
            if shift > 0.0 {
                profile.push((z + shift, r));
            }
        } else {
            profile.push((z + shift, r));
        }
    }
    revolved(&profile)
}

/// A sphere of `radius` centred at the origin.
pub fn sphere_mesh(radius: f64) -> TriangleMesh {
    rounded(radius, 0.0)
}

/// A capsule of `radius` whose cylinder part runs `length` along Z, centred at the origin.
pub fn capsule_mesh(radius: f64, length: f64) -> TriangleMesh {
    rounded(radius, 0.5 * length)
}
