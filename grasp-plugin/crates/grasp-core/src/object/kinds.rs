//! Parametric object kinds and their serde specs.
//!
//! Every kind is built in its own local frame: **the base rests on the plane z = 0, the axis of
//! symmetry (or the box centre line) is +Z, centred on x = y = 0**, so an object can be dropped
//! onto a table by placing its frame on the table top. All sizes are metres; `size` arrays are
//! full edge lengths, not half extents.
//!
//! Each parameter struct validates itself ([`ObjectSpec::validate`]); errors name the field as
//! `kind.field` (e.g. `mug.wall_thickness: must be less than radius (0.04), got 0.05`).

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::ObjectError;
use super::families::{
    BlobParams, ContainerParams, ExtrusionParams, HandledParams, RevolutionParams,
    SuperquadricParams,
};
use super::sweep::{SweepEnds, SweepLoop, append, finite_positive, sweep};
use crate::io::mesh::TriangleMesh;

/// A lathe profile: `(offset, z)` points.
type Profile = Vec<(f64, f64)>;

fn default_segments() -> usize {
    48
}

fn default_rings() -> usize {
    16
}

/// A solid box with full edge lengths `size = [x, y, z]`, resting on z = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxParams {
    /// Full edge lengths along X, Y, Z.
    pub size: [f64; 3],
}

/// A solid cylinder (regular `segments`-gon prism, vertices on the true circle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderParams {
    /// Circumradius of the polygonal cross-section.
    pub radius: f64,
    /// Height along Z.
    pub height: f64,
    /// Polygon segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

/// A UV sphere (vertices on the true sphere), resting on z = 0 (centre at z = radius).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereParams {
    /// Radius.
    pub radius: f64,
    /// Segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// Latitude bands from pole to pole (default 16, at least 3).
    #[serde(default = "default_rings")]
    pub rings: usize,
}

/// A capsule: a cylinder of `length` with hemispherical ends, total height `length + 2 radius`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CapsuleParams {
    /// Radius of the cylinder and hemispheres.
    pub radius: f64,
    /// Length of the cylindrical part (positive; use a sphere for zero).
    pub length: f64,
    /// Segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// Latitude bands per hemisphere (default 16).
    #[serde(default = "default_rings")]
    pub rings: usize,
}

/// A solid bottle: a cylindrical body, a cosine-blended shoulder and a cylindrical neck.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BottleParams {
    /// Body radius.
    pub body_radius: f64,
    /// Body height (from the base to the start of the shoulder).
    pub body_height: f64,
    /// Height over which the radius narrows from the body to the neck.
    pub shoulder_height: f64,
    /// Neck radius (less than the body radius).
    pub neck_radius: f64,
    /// Neck height.
    pub neck_height: f64,
    /// Segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

/// A mug: a hollow cylindrical cup with a floor, plus a rectangular handle frame on +X.
///
/// The handle is a **second closed shell** that touches the cup's outer wall along the vertical
/// line through the cup vertex at angle 0 (x = radius, y = 0); the shells share no vertices, so
/// each is watertight on its own and the volume is exactly cup + handle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MugParams {
    /// Outer (circum)radius of the cup.
    pub radius: f64,
    /// Height of the cup.
    pub height: f64,
    /// Horizontal wall thickness (less than `radius`).
    pub wall_thickness: f64,
    /// Floor thickness (less than `height`).
    pub bottom_thickness: f64,
    /// Outer vertical extent of the handle (at most `height`, more than `2 handle_width`).
    pub handle_height: f64,
    /// Outer horizontal extent of the handle from the wall (more than `2 handle_width`).
    pub handle_reach: f64,
    /// Width of the handle bar in the handle's plane.
    pub handle_width: f64,
    /// Thickness of the handle bar along Y.
    pub handle_thickness: f64,
    /// Segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

/// A bowl: the space between two half-ellipsoids (outer semi-axes `radius`, `depth`; inner ones
/// reduced by `wall_thickness`), open at the top, resting on its pole at z = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BowlParams {
    /// Outer radius at the rim.
    pub radius: f64,
    /// Outer depth (height of the rim above the base).
    pub depth: f64,
    /// Wall thickness at the rim (horizontal) and the pole (vertical).
    pub wall_thickness: f64,
    /// Segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// Latitude bands from the pole to the rim (default 16).
    #[serde(default = "default_rings")]
    pub rings: usize,
}

/// An open-top box with walls and a floor (also used for trays: a shallow crate).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrateParams {
    /// Outer full edge lengths `[x, y, z]`.
    pub size: [f64; 3],
    /// Horizontal wall thickness (less than half the smaller of x and y).
    pub wall_thickness: f64,
    /// Floor thickness (less than z).
    pub floor_thickness: f64,
}

/// A bucket: a hollow, tapered (frustum) container with a floor, open at the top.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BucketParams {
    /// Outer radius at the base.
    pub bottom_radius: f64,
    /// Outer radius at the rim (at least `bottom_radius`).
    pub top_radius: f64,
    /// Height.
    pub height: f64,
    /// Horizontal wall thickness (less than `bottom_radius`).
    pub wall_thickness: f64,
    /// Floor thickness (less than `height`).
    pub bottom_thickness: f64,
    /// Segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

/// A pipe: a hollow cylinder, open at both ends (closed-profile sweep, no caps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeParams {
    /// Outer radius.
    pub outer_radius: f64,
    /// Inner radius (less than `outer_radius`).
    pub inner_radius: f64,
    /// Length along Z.
    pub length: f64,
    /// Segments around the axis (default 48).
    #[serde(default = "default_segments")]
    pub segments: usize,
}

/// A tub: a rectangular, outward-flared basin with a floor, open at the top.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubParams {
    /// Outer full edge lengths `[x, y]` at the base.
    pub bottom_size: [f64; 2],
    /// How far each side moves outward from the base to the rim (>= 0).
    pub flare: f64,
    /// Height.
    pub height: f64,
    /// Horizontal wall thickness (less than half the smaller base edge).
    pub wall_thickness: f64,
    /// Floor thickness (less than `height`).
    pub floor_thickness: f64,
}

/// A procedural object, tagged by `kind` in TOML/JSON, e.g.
/// `{ kind = "mug", radius = 0.04, height = 0.1, ... }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ObjectSpec {
    /// A solid box (single-arm or, with a larger size, a dual-arm "large box").
    Box(BoxParams),
    /// A solid cylinder (a long one is the dual-arm "long cylinder").
    Cylinder(CylinderParams),
    /// A solid sphere.
    Sphere(SphereParams),
    /// A solid capsule.
    Capsule(CapsuleParams),
    /// A solid bottle.
    Bottle(BottleParams),
    /// A hollow mug with a handle.
    Mug(MugParams),
    /// A hollow bowl.
    Bowl(BowlParams),
    /// An open-top box with walls.
    Crate(CrateParams),
    /// A flat tray with rims (same geometry as a crate, shallow).
    Tray(CrateParams),
    /// A hollow tapered bucket.
    Bucket(BucketParams),
    /// A hollow pipe open at both ends.
    Pipe(PipeParams),
    /// A hollow flared rectangular tub.
    Tub(TubParams),
    /// A solid superquadric (training family, `object::families::superquadric`).
    Superquadric(SuperquadricParams),
    /// A sphere displaced by low-order harmonics (training family).
    Blob(BlobParams),
    /// A straight or drafted extrusion of a simple polygon (training family).
    Extrusion(ExtrusionParams),
    /// A solid of revolution of a monotone-in-z profile (training family).
    Revolution(RevolutionParams),
    /// A hollow container of revolution with a rim lip and optional foot (training family).
    Container(ContainerParams),
    /// A cylindrical body with one or two handle shells (training family).
    Handled(HandledParams),
}

fn lt(field: &str, v: f64, bound_name: &str, bound: f64) -> Result<(), ObjectError> {
    if v < bound {
        Ok(())
    } else {
        Err(ObjectError::invalid(
            field,
            format!("must be less than {bound_name} ({bound}), got {v}"),
        ))
    }
}

fn segments_ok(field: &str, n: usize, min: usize) -> Result<(), ObjectError> {
    if (min..=super::sweep::MAX_SEGMENTS).contains(&n) {
        Ok(())
    } else {
        Err(ObjectError::invalid(
            field,
            format!(
                "must be between {min} and {}, got {n}",
                super::sweep::MAX_SEGMENTS
            ),
        ))
    }
}

fn size_ok(field: &str, s: &[f64]) -> Result<(), ObjectError> {
    for (i, &v) in s.iter().enumerate() {
        finite_positive(&format!("{field}[{i}]"), v)?;
    }
    Ok(())
}

fn circle(segments: usize) -> SweepLoop {
    SweepLoop::Circle { segments }
}

/// Builds the sweep mesh; validated parameters never make the sweep fail, but a failure would
/// be reported (with its `sweep.*` field) rather than panicking.
fn flat_caps(l: SweepLoop, profile: &[(f64, f64)]) -> Result<TriangleMesh, ObjectError> {
    let bottom = profile.first().map_or(0.0, |p| p.1);
    let top = profile.last().map_or(0.0, |p| p.1);
    sweep(l, profile, SweepEnds::Caps { bottom, top })
}

impl ObjectSpec {
    /// The `kind` tag, e.g. `"mug"`.
    pub fn kind(&self) -> &'static str {
        match self {
            ObjectSpec::Box(_) => "box",
            ObjectSpec::Cylinder(_) => "cylinder",
            ObjectSpec::Sphere(_) => "sphere",
            ObjectSpec::Capsule(_) => "capsule",
            ObjectSpec::Bottle(_) => "bottle",
            ObjectSpec::Mug(_) => "mug",
            ObjectSpec::Bowl(_) => "bowl",
            ObjectSpec::Crate(_) => "crate",
            ObjectSpec::Tray(_) => "tray",
            ObjectSpec::Bucket(_) => "bucket",
            ObjectSpec::Pipe(_) => "pipe",
            ObjectSpec::Tub(_) => "tub",
            ObjectSpec::Superquadric(_) => "superquadric",
            ObjectSpec::Blob(_) => "blob",
            ObjectSpec::Extrusion(_) => "extrusion",
            ObjectSpec::Revolution(_) => "revolution",
            ObjectSpec::Container(_) => "container",
            ObjectSpec::Handled(_) => "handled",
        }
    }

    /// Checks every parameter; the error names the first bad field as `kind.field`.
    pub fn validate(&self) -> Result<(), ObjectError> {
        let k = self.kind();
        let f = |name: &str| format!("{k}.{name}");
        match self {
            ObjectSpec::Box(p) => size_ok(&f("size"), &p.size),
            ObjectSpec::Cylinder(p) => {
                finite_positive(&f("radius"), p.radius)?;
                finite_positive(&f("height"), p.height)?;
                segments_ok(&f("segments"), p.segments, 3)
            }
            ObjectSpec::Sphere(p) => {
                finite_positive(&f("radius"), p.radius)?;
                segments_ok(&f("segments"), p.segments, 3)?;
                // Two bands would leave a single ring, which a lathe cannot cap twice.
                segments_ok(&f("rings"), p.rings, 3)
            }
            ObjectSpec::Capsule(p) => {
                finite_positive(&f("radius"), p.radius)?;
                finite_positive(&f("length"), p.length)?;
                segments_ok(&f("segments"), p.segments, 3)?;
                segments_ok(&f("rings"), p.rings, 1)
            }
            ObjectSpec::Bottle(p) => {
                finite_positive(&f("body_radius"), p.body_radius)?;
                finite_positive(&f("body_height"), p.body_height)?;
                finite_positive(&f("shoulder_height"), p.shoulder_height)?;
                finite_positive(&f("neck_radius"), p.neck_radius)?;
                finite_positive(&f("neck_height"), p.neck_height)?;
                lt(
                    &f("neck_radius"),
                    p.neck_radius,
                    "body_radius",
                    p.body_radius,
                )?;
                segments_ok(&f("segments"), p.segments, 3)
            }
            ObjectSpec::Mug(p) => {
                finite_positive(&f("radius"), p.radius)?;
                finite_positive(&f("height"), p.height)?;
                finite_positive(&f("wall_thickness"), p.wall_thickness)?;
                finite_positive(&f("bottom_thickness"), p.bottom_thickness)?;
                finite_positive(&f("handle_height"), p.handle_height)?;
                finite_positive(&f("handle_reach"), p.handle_reach)?;
                finite_positive(&f("handle_width"), p.handle_width)?;
                finite_positive(&f("handle_thickness"), p.handle_thickness)?;
                lt(&f("wall_thickness"), p.wall_thickness, "radius", p.radius)?;
                lt(
                    &f("bottom_thickness"),
                    p.bottom_thickness,
                    "height",
                    p.height,
                )?;
                if p.handle_height > p.height {
                    return Err(ObjectError::invalid(
                        &f("handle_height"),
                        format!(
                            "must be at most height ({}), got {}",
                            p.height, p.handle_height
                        ),
                    ));
                }
                let two_w = 2.0 * p.handle_width;
                if p.handle_height <= two_w {
                    return Err(ObjectError::invalid(
                        &f("handle_height"),
                        format!(
                            "must exceed 2 * handle_width ({two_w}) to leave an opening, got {}",
                            p.handle_height
                        ),
                    ));
                }
                if p.handle_reach <= two_w {
                    return Err(ObjectError::invalid(
                        &f("handle_reach"),
                        format!(
                            "must exceed 2 * handle_width ({two_w}) to leave an opening, got {}",
                            p.handle_reach
                        ),
                    ));
                }
                lt(
                    &f("handle_thickness"),
                    p.handle_thickness,
                    "radius",
                    p.radius,
                )?;
                segments_ok(&f("segments"), p.segments, 3)
            }
            ObjectSpec::Bowl(p) => {
                finite_positive(&f("radius"), p.radius)?;
                finite_positive(&f("depth"), p.depth)?;
                finite_positive(&f("wall_thickness"), p.wall_thickness)?;
                lt(&f("wall_thickness"), p.wall_thickness, "radius", p.radius)?;
                lt(&f("wall_thickness"), p.wall_thickness, "depth", p.depth)?;
                segments_ok(&f("segments"), p.segments, 3)?;
                segments_ok(&f("rings"), p.rings, 1)
            }
            ObjectSpec::Crate(p) | ObjectSpec::Tray(p) => {
                size_ok(&f("size"), &p.size)?;
                finite_positive(&f("wall_thickness"), p.wall_thickness)?;
                finite_positive(&f("floor_thickness"), p.floor_thickness)?;
                let half_min = 0.5 * p.size[0].min(p.size[1]);
                lt(
                    &f("wall_thickness"),
                    p.wall_thickness,
                    "half the smaller of size[0] and size[1]",
                    half_min,
                )?;
                lt(
                    &f("floor_thickness"),
                    p.floor_thickness,
                    "size[2]",
                    p.size[2],
                )
            }
            ObjectSpec::Bucket(p) => {
                finite_positive(&f("bottom_radius"), p.bottom_radius)?;
                finite_positive(&f("top_radius"), p.top_radius)?;
                finite_positive(&f("height"), p.height)?;
                finite_positive(&f("wall_thickness"), p.wall_thickness)?;
                finite_positive(&f("bottom_thickness"), p.bottom_thickness)?;
                if p.top_radius < p.bottom_radius {
                    return Err(ObjectError::invalid(
                        &f("top_radius"),
                        format!(
                            "must be at least bottom_radius ({}), got {}",
                            p.bottom_radius, p.top_radius
                        ),
                    ));
                }
                lt(
                    &f("wall_thickness"),
                    p.wall_thickness,
                    "bottom_radius",
                    p.bottom_radius,
                )?;
                lt(
                    &f("bottom_thickness"),
                    p.bottom_thickness,
                    "height",
                    p.height,
                )?;
                segments_ok(&f("segments"), p.segments, 3)
            }
            ObjectSpec::Pipe(p) => {
                finite_positive(&f("outer_radius"), p.outer_radius)?;
                finite_positive(&f("inner_radius"), p.inner_radius)?;
                finite_positive(&f("length"), p.length)?;
                lt(
                    &f("inner_radius"),
                    p.inner_radius,
                    "outer_radius",
                    p.outer_radius,
                )?;
                segments_ok(&f("segments"), p.segments, 3)
            }
            ObjectSpec::Tub(p) => {
                size_ok(&f("bottom_size"), &p.bottom_size)?;
                if !(p.flare.is_finite() && p.flare >= 0.0) {
                    return Err(ObjectError::invalid(
                        &f("flare"),
                        format!("must be finite and non-negative, got {}", p.flare),
                    ));
                }
                finite_positive(&f("height"), p.height)?;
                finite_positive(&f("wall_thickness"), p.wall_thickness)?;
                finite_positive(&f("floor_thickness"), p.floor_thickness)?;
                let half_min = 0.5 * p.bottom_size[0].min(p.bottom_size[1]);
                lt(
                    &f("wall_thickness"),
                    p.wall_thickness,
                    "half the smaller of bottom_size",
                    half_min,
                )?;
                lt(&f("floor_thickness"), p.floor_thickness, "height", p.height)
            }
            ObjectSpec::Superquadric(p) => p.validate(),
            ObjectSpec::Blob(p) => p.validate(),
            ObjectSpec::Extrusion(p) => p.validate(),
            ObjectSpec::Revolution(p) => p.validate(),
            ObjectSpec::Container(p) => p.validate(),
            ObjectSpec::Handled(p) => p.validate(),
        }
    }

    /// Validates and builds the watertight, outward-oriented mesh (local frame, base on z = 0).
    pub fn mesh(&self) -> Result<TriangleMesh, ObjectError> {
        self.validate()?;
        // Valid parameters only fail the sweep through floating-point extremes (sizes whose
        // volume underflows or overflows); prefix the kind so the message still says which
        // object was at fault.
        self.build().map_err(|e| match e {
            ObjectError::InvalidParameter { field, message } => ObjectError::InvalidParameter {
                field: format!("{}.{field}", self.kind()),
                message,
            },
            other => other,
        })
    }

    fn build(&self) -> Result<TriangleMesh, ObjectError> {
        match self {
            ObjectSpec::Box(p) => {
                let [x, y, z] = p.size;
                let l = SweepLoop::Rectangle {
                    half_x: 0.5 * x,
                    half_y: 0.5 * y,
                };
                flat_caps(l, &[(0.0, 0.0), (0.0, z)])
            }
            ObjectSpec::Cylinder(p) => {
                flat_caps(circle(p.segments), &[(p.radius, 0.0), (p.radius, p.height)])
            }
            ObjectSpec::Sphere(p) => {
                let r = p.radius;
                let profile: Vec<_> = (1..p.rings)
                    .map(|j| {
                        let phi = std::f64::consts::PI * j as f64 / p.rings as f64;
                        (r * phi.sin(), r - r * phi.cos())
                    })
                    .collect();
                sweep(
                    circle(p.segments),
                    &profile,
                    SweepEnds::Caps {
                        bottom: 0.0,
                        top: 2.0 * r,
                    },
                )
            }
            ObjectSpec::Capsule(p) => {
                let (r, l, h) = (p.radius, p.length, p.rings);
                let half_pi = std::f64::consts::FRAC_PI_2;
                let mut profile = Vec::with_capacity(2 * h);
                for j in 1..=h {
                    let phi = half_pi * j as f64 / h as f64;
                    profile.push((r * phi.sin(), r - r * phi.cos()));
                }
                for j in (1..=h).rev() {
                    let phi = half_pi * j as f64 / h as f64;
                    profile.push((r * phi.sin(), r + l + r * phi.cos()));
                }
                sweep(
                    circle(p.segments),
                    &profile,
                    SweepEnds::Caps {
                        bottom: 0.0,
                        top: 2.0 * r + l,
                    },
                )
            }
            ObjectSpec::Bottle(p) => flat_caps(circle(p.segments), &bottle_profile(p)),
            ObjectSpec::Mug(p) => mug_mesh(p),
            ObjectSpec::Bowl(p) => {
                let (outer, inner) = bowl_profiles(p);
                let mut profile = outer;
                profile.extend(inner.iter().rev());
                sweep(
                    circle(p.segments),
                    &profile,
                    SweepEnds::Caps {
                        bottom: 0.0,
                        top: p.wall_thickness,
                    },
                )
            }
            ObjectSpec::Crate(p) | ObjectSpec::Tray(p) => {
                let [x, y, z] = p.size;
                let (t, tf) = (p.wall_thickness, p.floor_thickness);
                let l = SweepLoop::Rectangle {
                    half_x: 0.5 * x,
                    half_y: 0.5 * y,
                };
                flat_caps(l, &[(0.0, 0.0), (0.0, z), (-t, z), (-t, tf)])
            }
            ObjectSpec::Bucket(p) => {
                let (rb, rt, h) = (p.bottom_radius, p.top_radius, p.height);
                let (t, tb) = (p.wall_thickness, p.bottom_thickness);
                let outer_at = |z: f64| rb + (rt - rb) * z / h;
                flat_caps(
                    circle(p.segments),
                    &[(rb, 0.0), (rt, h), (rt - t, h), (outer_at(tb) - t, tb)],
                )
            }
            ObjectSpec::Pipe(p) => {
                let (ro, ri, l) = (p.outer_radius, p.inner_radius, p.length);
                sweep(
                    circle(p.segments),
                    &[(ri, 0.0), (ro, 0.0), (ro, l), (ri, l)],
                    SweepEnds::Closed,
                )
            }
            ObjectSpec::Tub(p) => {
                let [x, y] = p.bottom_size;
                let (f, h, t, tf) = (p.flare, p.height, p.wall_thickness, p.floor_thickness);
                let l = SweepLoop::Rectangle {
                    half_x: 0.5 * x,
                    half_y: 0.5 * y,
                };
                flat_caps(l, &[(0.0, 0.0), (f, h), (f - t, h), (f * tf / h - t, tf)])
            }
            ObjectSpec::Superquadric(p) => p.build(),
            ObjectSpec::Blob(p) => p.build(),
            ObjectSpec::Extrusion(p) => p.build(),
            ObjectSpec::Revolution(p) => p.build(),
            ObjectSpec::Container(p) => p.build(),
            ObjectSpec::Handled(p) => p.build(),
        }
    }
}

/// The bottle's `(radius, z)` profile from the base to the top of the neck.
pub(super) fn bottle_profile(p: &BottleParams) -> Vec<(f64, f64)> {
    const SHOULDER_STEPS: usize = 8;
    let (rb, rn) = (p.body_radius, p.neck_radius);
    let mut profile = vec![(rb, 0.0), (rb, p.body_height)];
    for j in 1..SHOULDER_STEPS {
        let s = j as f64 / SHOULDER_STEPS as f64;
        // Cosine blend: tangent to both the body and the neck, like a blown bottle.
        let r = rn + (rb - rn) * 0.5 * (1.0 + (std::f64::consts::PI * s).cos());
        profile.push((r, p.body_height + p.shoulder_height * s));
    }
    let z_neck = p.body_height + p.shoulder_height;
    profile.push((rn, z_neck));
    profile.push((rn, z_neck + p.neck_height));
    profile
}

/// The bowl's outer profile (pole to rim) and inner profile (pole to rim), without poles.
pub(super) fn bowl_profiles(p: &BowlParams) -> (Profile, Profile) {
    let (r, h, t) = (p.radius, p.depth, p.wall_thickness);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut outer = Vec::with_capacity(p.rings);
    let mut inner = Vec::with_capacity(p.rings);
    for j in 1..=p.rings {
        let phi = half_pi * j as f64 / p.rings as f64;
        outer.push((r * phi.sin(), h - h * phi.cos()));
        inner.push(((r - t) * phi.sin(), h - (h - t) * phi.cos()));
    }
    (outer, inner)
}

/// The mug: hollow cup plus a rectangular handle frame touching the wall at x = radius.
fn mug_mesh(p: &MugParams) -> Result<TriangleMesh, ObjectError> {
    let mut cup = flat_caps(circle(p.segments), &mug_cup_profile(p))?;
    let handle = mug_handle(p)?;
    append(&mut cup, &handle);
    Ok(cup)
}

/// The cup's `(radius, z)` profile (flat caps): outer wall up, rim, inner wall down to the floor.
pub(super) fn mug_cup_profile(p: &MugParams) -> Profile {
    let (r, h, t, tb) = (p.radius, p.height, p.wall_thickness, p.bottom_thickness);
    vec![(r, 0.0), (r, h), (r - t, h), (r - t, tb)]
}

/// The handle frame in its own local frame: a rectangle loop and a closed square profile.
pub(super) fn mug_handle_frame(p: &MugParams) -> (SweepLoop, Profile) {
    let w = p.handle_width;
    // Centre-line half extents of the frame: local x is vertical, local y is the reach.
    let a = 0.5 * p.handle_height - 0.5 * w;
    let b = 0.5 * p.handle_reach - 0.5 * w;
    let th = 0.5 * p.handle_thickness;
    let profile = vec![
        (-0.5 * w, -th),
        (0.5 * w, -th),
        (0.5 * w, th),
        (-0.5 * w, th),
    ];
    (
        SweepLoop::Rectangle {
            half_x: a,
            half_y: b,
        },
        profile,
    )
}

/// Maps a point of the handle frame's local frame into the mug frame.
///
/// Local (x, y, z) -> mug (y, z, x): a cyclic permutation, so a proper rotation that keeps
/// the outward orientation. The frame's inner-most face (local y = -(b + w/2)) lands on
/// x = radius, touching the cup's vertex line at angle 0.
pub(super) fn mug_handle_to_mug(p: &MugParams, v: &Point3<f64>) -> Point3<f64> {
    Point3::new(v.y, v.z, v.x) + Vector3::new(p.radius + 0.5 * p.handle_reach, 0.0, 0.5 * p.height)
}

/// The handle shell alone (in the mug frame).
fn mug_handle(p: &MugParams) -> Result<TriangleMesh, ObjectError> {
    let (frame_loop, profile) = mug_handle_frame(p);
    let frame = sweep(frame_loop, &profile, SweepEnds::Closed)?;
    Ok(TriangleMesh {
        vertices: frame
            .vertices
            .iter()
            .map(|v| mug_handle_to_mug(p, v))
            .collect(),
        triangles: frame.triangles,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_ish_kind_builds() {
        let specs: Vec<ObjectSpec> = vec![
            ObjectSpec::Sphere(SphereParams {
                radius: 1.0,
                segments: 6,
                rings: 3,
            }),
            ObjectSpec::Capsule(CapsuleParams {
                radius: 1.0,
                length: 1.0,
                segments: 5,
                rings: 1,
            }),
        ];
        for s in specs {
            let m = s.mesh().unwrap();
            assert_eq!(m.welded().watertight_defect(), None, "{s:?}");
            assert!(m.signed_volume() > 0.0);
        }
    }
}
