//! Exact convex decompositions of the procedural objects, derived from how they are swept.
//!
//! The SR_hold protocol of Sec. V (the physics hold test, and its MuJoCo cross-check) collides
//! convex pieces. A generic decomposition (VHACD, CoACD) of a 3–7 mm wall is fattened or
//! bridged, so the jaws stop on geometry that is not there. Every object of [`super::kinds`]
//! is a lathe sweep, and its cross-section decomposes exactly: this module returns, per
//! object, convex point sets whose hulls tile the faceted mesh solid without overlap, for the
//! judges to collide instead. It may depend on the sibling modules [`super::sweep`],
//! [`super::kinds`] and [`super::polygon`] only (nalgebra besides), and delegates the
//! training families to `super::families::parts`.
//!
//! # Why the parts are exact
//! Let `R` be the sweep's cross-section in the `(d, z)` half-plane: the profile itself for
//! [`SweepEnds::Closed`]; for [`SweepEnds::Caps`] the profile closed through the axis,
//! `(d_axis, bottom), profile…, (d_axis, top)`, with `d_axis = 0` for a circle loop and
//! `d_axis = −min(half_x, half_y)` for a rectangle loop (whose ring degenerates there to the
//! rectangle's mid segment). `R` is split into convex polygons `P` (ear clipping plus
//! Hertel–Mehlhorn, [`super::polygon`]); for each `P` and each loop edge `k → k+1` the part is
//! the hull of `{ring_k(d, z), ring_{k+1}(d, z) : (d, z) a vertex of P}`.
//!
//! * **Circle.** With `u_k` the ring's unit vertex directions, the mesh solid between the
//!   half-planes through `u_k` and `u_{k+1}` is `W(P) = {α u_k + β u_{k+1} + z e_z : α, β ≥ 0,
//!   (α + β, z) ∈ P}` over the pieces `P`: the point at offset `d`, fraction `s` along the
//!   ring edge is `(1−s) d u_k + s d u_{k+1}`, i.e. `α = (1−s) d`, `β = s d`. `W(P)` is the
//!   image, under the injective linear map `(α, β, z) ↦ α u_k + β u_{k+1} + z e_z`, of the
//!   convex set `{α, β ≥ 0, (α + β, z) ∈ P}` (a linear preimage of `P` cut by two
//!   half-spaces), so it is convex; its extreme points are `(d, 0, z)` and `(0, d, z)` for the
//!   vertices of `P` (needs `d ≥ 0` on `P`: offsets are positive, the axis is 0), so it is
//!   the hull of the listed points. Each mesh band quad between rings `i` and `j` is planar
//!   (`P11 − P00 = (d_j/d_i)(P10 − P00) + (P01 − P00)`) and is the image of the profile
//!   segment, and a cap fan triangle is the image of the segment to the axis, so the union of
//!   the wedges is the mesh solid. Different `k` meet only on the half-planes `β = 0` or
//!   `α = 0`; different `P` only on their shared edges (the map is injective).
//! * **Rectangle.** The `+x` edge's part is `{(half_x + d, y, z) : (d, z) ∈ P, |y| ≤ half_y +
//!   d}` (affine image of a set cut by linear constraints: convex; for each vertex of `P` the
//!   extreme `y` are `±(half_y + d)`, valid since `half_y + d ≥ 0` for `d ≥ d_axis`). A point
//!   of the filled ring at offset `D` lies on the ring at `d = max(|x| − half_x, |y| − half_y)
//!   ∈ [d_axis, D]`, and on the edge whose term attains the max; edges meet on the diagonals.
//!   Only flat caps (centre at the ring's own height, as [`super::kinds`] builds them) are a
//!   filled rectangle; a rectangle sweep with a cone cap has no such decomposition here and is
//!   an error.
//!
//! Convex kinds (box, cylinder, sphere, capsule: a convex `R` touching the axis, so the solid
//! is convex) are one part holding every mesh vertex, exact too. The mug is the cup's parts
//! plus the handle's (a rectangle-loop closed sweep), mapped into the mug frame like its mesh.

use nalgebra::Point3;

use super::ObjectError;
use super::kinds::{
    ObjectSpec, bottle_profile, bowl_profiles, mug_cup_profile, mug_handle_frame, mug_handle_to_mug,
};
use super::polygon::convex_pieces;
use super::sweep::{SweepEnds, SweepLoop, validate_sweep};

/// One convex piece of an object: its solid is exactly the convex hull of `points`
/// (object frame, metres). The parts of one object tile it: hulls meet only on faces.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPart {
    /// The hull's generating points (no duplicates; some may lie inside a hull face).
    pub points: Vec<Point3<f64>>,
}

/// The exact convex parts of `sweep(loop_shape, profile, ends)` (see the module docs).
///
/// Accepts exactly the inputs [`super::sweep::sweep`] accepts (same errors), except that a
/// rectangle loop needs flat caps (`bottom`/`top` at the first/last profile point's height),
/// and the cross-section must be a simple polygon (`sweep.profile` error otherwise).
pub fn sweep_parts(
    loop_shape: SweepLoop,
    profile: &[(f64, f64)],
    ends: SweepEnds,
) -> Result<Vec<ConvexPart>, ObjectError> {
    validate_sweep(loop_shape, profile, ends)?;
    let d_axis = match loop_shape {
        SweepLoop::Circle { .. } => 0.0,
        SweepLoop::Rectangle { half_x, half_y } => -half_x.min(half_y),
    };
    let mut section: Vec<(f64, f64)> = Vec::with_capacity(profile.len() + 2);
    if let SweepEnds::Caps { bottom, top } = ends {
        let (first, last) = (profile[0], profile[profile.len() - 1]);
        if matches!(loop_shape, SweepLoop::Rectangle { .. }) && (bottom != first.1 || top != last.1)
        {
            return Err(ObjectError::invalid(
                "sweep.caps",
                format!(
                    "exact parts of a rectangle sweep need flat caps (centres at z = {} and {}), got ({bottom}, {top})",
                    first.1, last.1
                ),
            ));
        }
        section.push((d_axis, bottom));
        section.extend_from_slice(profile);
        section.push((d_axis, top));
        // A profile that starts or ends on the axis would repeat the axis point.
        section.dedup();
        if section.len() > 1 && section[0] == section[section.len() - 1] {
            section.pop();
        }
    } else {
        section.extend_from_slice(profile);
    }
    let pieces = convex_pieces(&section, "sweep.profile")?;
    let n = loop_shape.ring_len();
    let mut parts = Vec::with_capacity(pieces.len() * n);
    for piece in &pieces {
        for k in 0..n {
            let mut points: Vec<Point3<f64>> = Vec::with_capacity(2 * piece.len());
            for &(d, z) in piece {
                for corner in [k, k + 1] {
                    let p = loop_shape.ring_vertex(corner, d, z);
                    // On the axis (or a rectangle's degenerate mid segment) both corners coincide.
                    if !points.contains(&p) {
                        points.push(p);
                    }
                }
            }
            parts.push(ConvexPart { points });
        }
    }
    Ok(parts)
}

/// Flat caps at the first and last profile heights, as [`super::kinds`] builds them.
fn flat_cap_parts(l: SweepLoop, profile: &[(f64, f64)]) -> Result<Vec<ConvexPart>, ObjectError> {
    let bottom = profile.first().map_or(0.0, |p| p.1);
    let top = profile.last().map_or(0.0, |p| p.1);
    sweep_parts(l, profile, SweepEnds::Caps { bottom, top })
}

impl ObjectSpec {
    /// The object's exact convex decomposition (object frame, same frame as [`ObjectSpec::mesh`]),
    /// or `Ok(None)` for a kind that has none. Validates the spec first.
    ///
    /// Invariant (checked by the tests for every kind): the parts' hull volumes add up to the
    /// mesh volume, and a point is inside the mesh iff it is inside some part.
    pub fn convex_parts(&self) -> Result<Option<Vec<ConvexPart>>, ObjectError> {
        self.validate()?;
        let circle = |segments| SweepLoop::Circle { segments };
        let rectangle = |x: f64, y: f64| SweepLoop::Rectangle {
            half_x: 0.5 * x,
            half_y: 0.5 * y,
        };
        let parts = match self {
            // Convex solids: the hull of the mesh is the solid.
            ObjectSpec::Box(_)
            | ObjectSpec::Cylinder(_)
            | ObjectSpec::Sphere(_)
            | ObjectSpec::Capsule(_) => vec![ConvexPart {
                points: self.mesh()?.vertices,
            }],
            ObjectSpec::Bottle(p) => flat_cap_parts(circle(p.segments), &bottle_profile(p))?,
            ObjectSpec::Mug(p) => {
                let mut parts = flat_cap_parts(circle(p.segments), &mug_cup_profile(p))?;
                let (frame_loop, profile) = mug_handle_frame(p);
                let handle = sweep_parts(frame_loop, &profile, SweepEnds::Closed)?;
                parts.extend(handle.into_iter().map(|part| {
                    ConvexPart {
                        points: part
                            .points
                            .iter()
                            .map(|v| mug_handle_to_mug(p, v))
                            .collect(),
                    }
                }));
                parts
            }
            ObjectSpec::Bowl(p) => {
                let (outer, inner) = bowl_profiles(p);
                let mut profile = outer;
                profile.extend(inner.iter().rev());
                let ends = SweepEnds::Caps {
                    bottom: 0.0,
                    top: p.wall_thickness,
                };
                sweep_parts(circle(p.segments), &profile, ends)?
            }
            ObjectSpec::Crate(p) | ObjectSpec::Tray(p) => {
                let [x, y, z] = p.size;
                let (t, tf) = (p.wall_thickness, p.floor_thickness);
                flat_cap_parts(rectangle(x, y), &[(0.0, 0.0), (0.0, z), (-t, z), (-t, tf)])?
            }
            ObjectSpec::Bucket(p) => {
                let (rb, rt, h) = (p.bottom_radius, p.top_radius, p.height);
                let (t, tb) = (p.wall_thickness, p.bottom_thickness);
                let outer_at = |z: f64| rb + (rt - rb) * z / h;
                flat_cap_parts(
                    circle(p.segments),
                    &[(rb, 0.0), (rt, h), (rt - t, h), (outer_at(tb) - t, tb)],
                )?
            }
            ObjectSpec::Pipe(p) => {
                let (ro, ri, l) = (p.outer_radius, p.inner_radius, p.length);
                let profile = [(ri, 0.0), (ro, 0.0), (ro, l), (ri, l)];
                sweep_parts(circle(p.segments), &profile, SweepEnds::Closed)?
            }
            ObjectSpec::Tub(p) => {
                let [x, y] = p.bottom_size;
                let (f, h, t, tf) = (p.flare, p.height, p.wall_thickness, p.floor_thickness);
                flat_cap_parts(
                    rectangle(x, y),
                    &[(0.0, 0.0), (f, h), (f - t, h), (f * tf / h - t, tf)],
                )?
            }
            // The training families decompose in `families::parts` (`None` for a non-convex
            // superquadric or blob).
            ObjectSpec::Superquadric(_)
            | ObjectSpec::Blob(_)
            | ObjectSpec::Extrusion(_)
            | ObjectSpec::Revolution(_)
            | ObjectSpec::Container(_)
            | ObjectSpec::Handled(_) => return super::families::parts::family_parts(self),
            // Kinds without an exact decomposition (yet): the judges fall back to their own.
            #[allow(unreachable_patterns)]
            _ => return Ok(None),
        };
        Ok(Some(parts))
    }
}
