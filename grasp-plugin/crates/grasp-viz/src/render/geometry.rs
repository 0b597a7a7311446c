//! Scene contents as world-space primitives (faces, balls, dots, lines) for the painter's
//! algorithm in [`super::view`].

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use plotters::style::RGBColor;

use grasp_core::robot::BoxSolid;
use grasp_core::scene::{ObjectGeometry, Obstacle, ObstacleGeometry};

/// Segments used to approximate a cylinder's circle: enough to look round at panel sizes.
const CYLINDER_SIDES: usize = 24;

/// How a face is treated when it turns away from the viewer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Facing {
    /// Part of a closed solid: skip back faces, the front ones cover the solid.
    Cull,
    /// An open surface: draw both sides.
    TwoSided,
}

/// A drawable thing in world coordinates.
#[derive(Debug, Clone)]
pub(crate) enum Prim {
    /// A planar convex polygon with an outward normal.
    Face {
        /// Corners, in order around the polygon.
        corners: Vec<Point3<f64>>,
        /// Outward unit normal.
        normal: Vector3<f64>,
        /// Base colour before shading.
        colour: RGBColor,
        /// Opacity in `[0, 1]` (obstacles are see-through so the grasps inside stay visible).
        alpha: f64,
        /// Back-face treatment.
        facing: Facing,
    },
    /// A sphere; an exact disc under orthographic projection.
    Ball {
        /// Centre.
        centre: Point3<f64>,
        /// Radius (m).
        radius: f64,
        /// Colour.
        colour: RGBColor,
    },
    /// A point-cloud point, a fixed few pixels wide.
    Dot {
        /// Position.
        at: Point3<f64>,
        /// Colour.
        colour: RGBColor,
    },
    /// A line segment.
    Line {
        /// Start.
        a: Point3<f64>,
        /// End.
        b: Point3<f64>,
        /// Colour.
        colour: RGBColor,
        /// Width in pixels.
        width: u32,
        /// Drawn before everything else regardless of depth (floor grids).
        background: bool,
    },
}

impl Prim {
    /// The world points whose projections bound the primitive (for fitting views).
    pub fn extent(&self) -> Vec<(Point3<f64>, f64)> {
        match self {
            Prim::Face { corners, .. } => corners.iter().map(|c| (*c, 0.0)).collect(),
            Prim::Ball { centre, radius, .. } => vec![(*centre, *radius)],
            Prim::Dot { at, .. } => vec![(*at, 0.0)],
            Prim::Line {
                a, b, background, ..
            } => {
                if *background {
                    Vec::new()
                } else {
                    vec![(*a, 0.0), (*b, 0.0)]
                }
            }
        }
    }
}

/// The six faces of a box with half extents `half`, posed by `pose`.
pub(crate) fn box_faces(
    pose: &Isometry3<f64>,
    centre: &Vector3<f64>,
    half: &Vector3<f64>,
    colour: RGBColor,
    alpha: f64,
) -> Vec<Prim> {
    let corner = |sx: f64, sy: f64, sz: f64| {
        pose * Point3::from(centre + Vector3::new(sx * half.x, sy * half.y, sz * half.z))
    };
    let mut out = Vec::with_capacity(6);
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            // Two in-face axes ordered so the corners run anticlockwise seen from outside.
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut c = [0.0; 3];
            c[axis] = sign;
            let mut corners = Vec::with_capacity(4);
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                c[u] = a;
                c[v] = b * sign;
                corners.push(corner(c[0], c[1], c[2]));
            }
            let mut n = Vector3::zeros();
            n[axis] = sign;
            out.push(Prim::Face {
                corners,
                normal: pose.rotation * n,
                colour,
                alpha,
                facing: Facing::Cull,
            });
        }
    }
    out
}

/// A cylinder along local Z (sides and caps), posed by `pose`.
pub(crate) fn cylinder_faces(
    pose: &Isometry3<f64>,
    radius: f64,
    half_height: f64,
    colour: RGBColor,
    alpha: f64,
) -> Vec<Prim> {
    let ring = |z: f64| -> Vec<Point3<f64>> {
        (0..CYLINDER_SIDES)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / CYLINDER_SIDES as f64;
                pose * Point3::new(radius * a.cos(), radius * a.sin(), z)
            })
            .collect()
    };
    let (low, high) = (ring(-half_height), ring(half_height));
    let mut out = Vec::with_capacity(CYLINDER_SIDES + 2);
    for k in 0..CYLINDER_SIDES {
        let j = (k + 1) % CYLINDER_SIDES;
        let mid = std::f64::consts::TAU * (k as f64 + 0.5) / CYLINDER_SIDES as f64;
        let normal = pose.rotation * Vector3::new(mid.cos(), mid.sin(), 0.0);
        out.push(Prim::Face {
            corners: vec![low[k], low[j], high[j], high[k]],
            normal,
            colour,
            alpha,
            facing: Facing::Cull,
        });
    }
    let up = pose.rotation * Vector3::z();
    out.push(Prim::Face {
        corners: high,
        normal: up,
        colour,
        alpha,
        facing: Facing::Cull,
    });
    out.push(Prim::Face {
        corners: low.into_iter().rev().collect(),
        normal: -up,
        colour,
        alpha,
        facing: Facing::Cull,
    });
    out
}

/// Triangles of a mesh (world vertices), each with its own normal; degenerate ones are dropped.
pub(crate) fn triangle_faces(
    triangles: impl Iterator<Item = [Point3<f64>; 3]>,
    colour: RGBColor,
    alpha: f64,
    facing: Facing,
) -> Vec<Prim> {
    triangles
        .filter_map(|[a, b, c]| {
            let normal = (b - a).cross(&(c - a)).try_normalize(1e-18)?;
            Some(Prim::Face {
                corners: vec![a, b, c],
                normal,
                colour,
                alpha,
                facing,
            })
        })
        .collect()
}

/// A grid of lines over the plane through `origin` with unit `normal`, covering the given
/// points' projections onto the plane (snapped outward to the grid step).
pub(crate) fn plane_grid(
    origin: &Point3<f64>,
    normal: &Unit<Vector3<f64>>,
    cover: &[Point3<f64>],
    colour: RGBColor,
) -> Vec<Prim> {
    let helper = if normal.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = normal.cross(&helper).normalize();
    let v = normal.cross(&u);
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in cover {
        let d = p - origin;
        let (a, b) = (d.dot(&u), d.dot(&v));
        lo = (lo.0.min(a), lo.1.min(b));
        hi = (hi.0.max(a), hi.1.max(b));
    }
    if !(lo.0.is_finite() && hi.0.is_finite()) {
        lo = (-1.0, -1.0);
        hi = (1.0, 1.0);
    }
    let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-3);
    // About ten to twenty lines whatever the scene size: 10 cm for a table top, 1 m for a hall.
    let step = [0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
        .into_iter()
        .find(|s| span / s <= 20.0)
        .unwrap_or(10.0);
    let snap = |x: f64, up: bool| {
        if up {
            (x / step).ceil() * step
        } else {
            (x / step).floor() * step
        }
    };
    let (a0, a1, b0, b1) = (
        snap(lo.0 - 0.1 * span, false),
        snap(hi.0 + 0.1 * span, true),
        snap(lo.1 - 0.1 * span, false),
        snap(hi.1 + 0.1 * span, true),
    );
    let at = |a: f64, b: f64| origin + u * a + v * b;
    let mut out = Vec::new();
    let n_a = ((a1 - a0) / step).round() as i64;
    let n_b = ((b1 - b0) / step).round() as i64;
    for k in 0..=n_a {
        let a = a0 + k as f64 * step;
        out.push(Prim::Line {
            a: at(a, b0),
            b: at(a, b1),
            colour,
            width: 1,
            background: true,
        });
    }
    for k in 0..=n_b {
        let b = b0 + k as f64 * step;
        out.push(Prim::Line {
            a: at(a0, b),
            b: at(a1, b),
            colour,
            width: 1,
            background: true,
        });
    }
    out
}

/// Faces of a bounded obstacle (half-spaces are drawn as grids elsewhere).
pub(crate) fn obstacle_prims(obstacle: &Obstacle, colour: RGBColor, alpha: f64) -> Vec<Prim> {
    let pose = obstacle.pose();
    match obstacle.geometry() {
        ObstacleGeometry::Box { half_extents } => {
            box_faces(pose, &Vector3::zeros(), half_extents, colour, alpha)
        }
        ObstacleGeometry::Cylinder {
            radius,
            half_height,
        } => cylinder_faces(pose, *radius, *half_height, colour, alpha),
        ObstacleGeometry::Sphere { radius } => vec![Prim::Ball {
            centre: pose * Point3::origin(),
            radius: *radius,
            colour,
        }],
        ObstacleGeometry::Mesh { .. } => {
            // The obstacle keeps its mesh only as a parry shape, in parry's own pose type.
            let (shape, shape_pose) = obstacle.parry_shape();
            let Some(mesh) = shape.as_trimesh() else {
                return Vec::new();
            };
            let world: Vec<Point3<f64>> = mesh
                .vertices()
                .iter()
                .map(|v| {
                    let w = shape_pose.transform_point(*v);
                    Point3::new(w.x, w.y, w.z)
                })
                .collect();
            let tris = mesh.indices().iter().map(|t| t.map(|i| world[i as usize]));
            triangle_faces(tris, colour, alpha, Facing::Cull)
        }
        ObstacleGeometry::HalfSpace { .. } => Vec::new(),
    }
}

/// Faces of the object to grasp, opaque.
pub(crate) fn object_prims(
    pose: &Isometry3<f64>,
    geometry: &ObjectGeometry,
    colour: RGBColor,
) -> Vec<Prim> {
    match geometry {
        ObjectGeometry::Box { half_extents } => {
            box_faces(pose, &Vector3::zeros(), half_extents, colour, 1.0)
        }
        ObjectGeometry::Cylinder { radius, height } => {
            cylinder_faces(pose, *radius, 0.5 * height, colour, 1.0)
        }
        ObjectGeometry::Sphere { radius } => vec![Prim::Ball {
            centre: pose * Point3::origin(),
            radius: *radius,
            colour,
        }],
        // Object meshes need not be closed, so both sides of every triangle are drawn.
        ObjectGeometry::Mesh { mesh, .. } | ObjectGeometry::Procedural { mesh, .. } => {
            let tris = mesh
                .triangles
                .iter()
                .map(|t| t.map(|i| pose * mesh.vertices[i as usize]));
            triangle_faces(tris, colour, 1.0, Facing::TwoSided)
        }
    }
}

/// A gripper's palm and fingers as boxes, plus its approach stem (origin to palm), at `pose`.
pub(crate) fn gripper_prims(
    pose: &Isometry3<f64>,
    solids: &[BoxSolid],
    palm_bottom_z: f64,
    colour: RGBColor,
) -> Vec<Prim> {
    let mut out: Vec<Prim> = solids
        .iter()
        .flat_map(|b| box_faces(pose, &b.center, &b.half_extents, colour, 1.0))
        .collect();
    out.push(Prim::Line {
        a: pose * Point3::origin(),
        b: pose * Point3::new(0.0, 0.0, palm_bottom_z),
        colour,
        width: 2,
        background: false,
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_faces_point_outward_and_wind_anticlockwise() {
        let pose = Isometry3::translation(1.0, 2.0, 3.0);
        let faces = box_faces(
            &pose,
            &Vector3::zeros(),
            &Vector3::new(0.1, 0.2, 0.3),
            RGBColor(0, 0, 0),
            1.0,
        );
        assert_eq!(faces.len(), 6);
        for f in faces {
            let Prim::Face {
                corners, normal, ..
            } = f
            else {
                panic!("not a face")
            };
            let centroid = corners.iter().fold(Vector3::zeros(), |a, c| a + c.coords) / 4.0;
            assert!((centroid - Vector3::new(1.0, 2.0, 3.0)).dot(&normal) > 0.0);
            let wound = (corners[1] - corners[0]).cross(&(corners[2] - corners[0]));
            assert!(
                wound.dot(&normal) > 0.0,
                "winding disagrees with the normal"
            );
        }
    }

    #[test]
    fn grid_covers_the_points() {
        let lines = plane_grid(
            &Point3::origin(),
            &Vector3::z_axis(),
            &[Point3::new(-0.3, -0.2, 0.0), Point3::new(0.9, 0.4, 0.5)],
            RGBColor(0, 0, 0),
        );
        let xs: Vec<f64> = lines
            .iter()
            .filter_map(|l| {
                if let Prim::Line { a, .. } = l {
                    Some(a.x)
                } else {
                    None
                }
            })
            .collect();
        let (lo, hi) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        assert!(
            lo <= -0.3 && hi >= 0.9 && lines.len() < 60,
            "{lo} {hi} {}",
            lines.len()
        );
    }
}
