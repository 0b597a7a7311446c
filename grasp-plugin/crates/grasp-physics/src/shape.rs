//! Object shapes → rapier colliders, with mass and centre of mass.
//!
//! A [`HoldObject`] is prepared once (hulls and decompositions are the expensive part) and then
//! shared by every simulation of that object: its parts are reference-counted shapes, so
//! cloning them into a fresh world per grasp costs a pointer copy.
//!
//! # Cost of the mesh modes
//! * Primitives (box, sphere, cylinder): exact and fastest in the narrow phase.
//! * [`MeshMode::ConvexHull`]: one hull, computed in well under a millisecond for a few thousand
//!   vertices; correct only for convex objects (a mug becomes a solid cylinder).
//! * [`MeshMode::Decompose`]: parry's VHACD. It voxelises the mesh (`resolution³` voxels), so
//!   preparation costs ~30 ms at the default resolution 64 for a simple non-convex object and
//!   grows steeply with it; every part is one more convex collider in each simulation.
//! * [`ObjectShape::Compound`]: parts given directly, e.g. a tray as a plate plus four walls —
//!   exact and cheap when the object is built procedurally.
//! * [`ObjectShape::ConvexParts`]: convex hulls of given point sets, the exact decomposition of
//!   a procedural object ([`HoldObject::from_object`]); a 48-segment bowl has 768 parts, but
//!   only the few near a finger enter the narrow phase.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Matrix, Pose, Rotation, Vector};
use rapier3d_f64::parry::mass_properties::MassProperties;
use rapier3d_f64::parry::shape::SharedShape;
use rapier3d_f64::parry::transformation::vhacd::{VHACD, VHACDParameters};
use serde::{Deserialize, Serialize};

use super::PhysicsError;
use super::convert::{iso_is_finite, point_to, pose_to, vec_from};
use grasp_core::io::mesh::TriangleMesh;
use grasp_core::object::Object;

/// VHACD parameters exposed by the hold test (the rest keep parry's defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DecompositionParams {
    /// Voxel grid resolution along the longest axis (default 64, parry's default).
    ///
    /// Measured on a 30 cm U channel with 1 cm walls: at 32 the wall's part comes out 2.1 cm
    /// thick and wedge-shaped (a gripper on it slips under a 3 N pull); at 64 it is 1.15 cm and
    /// holds, prepared in ~30 ms; 128 costs ~3× more without a better wall. Walls thinner than
    /// about two voxels are fattened: give procedural objects as [`ObjectShape::Compound`].
    pub resolution: u32,
    /// Largest allowed concavity of a part, relative to the object size (default 0.01).
    pub concavity: f64,
    /// Most convex parts (default 16): each part is one collider per simulation, so this bounds
    /// the narrow-phase cost.
    pub max_convex_hulls: u32,
}

impl Default for DecompositionParams {
    fn default() -> Self {
        Self {
            resolution: 64,
            concavity: 0.01,
            max_convex_hulls: 16,
        }
    }
}

/// How a triangle mesh becomes colliders.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MeshMode {
    /// Convex hull if the mesh is closed and fills at least 98 % of its hull's volume,
    /// otherwise a convex decomposition with default parameters.
    #[default]
    Auto,
    /// The convex hull of the vertices.
    ConvexHull,
    /// A VHACD convex decomposition.
    Decompose(DecompositionParams),
}

/// An object's geometry in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectShape {
    /// A box centred at the origin.
    Cuboid {
        /// Half extents along x, y, z (m).
        half_extents: Vector3<f64>,
    },
    /// A sphere centred at the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder centred at the origin with its axis along `z` (object frame).
    Cylinder {
        /// Half of the height (m).
        half_height: f64,
        /// Radius (m).
        radius: f64,
    },
    /// A triangle mesh (vertices in the object frame).
    Mesh {
        /// The mesh.
        mesh: TriangleMesh,
        /// How it becomes colliders.
        mode: MeshMode,
    },
    /// Several shapes, each placed in the object frame. Parts must not overlap (their volumes
    /// are added to compute the density).
    Compound(Vec<(Isometry3<f64>, ObjectShape)>),
    /// Convex parts, each the convex hull of its points (object frame), e.g. the exact
    /// decomposition of a procedural object ([`grasp_core::object::Object::convex_parts`]).
    /// Parts must not overlap (their volumes and inertias are added).
    ConvexParts(Vec<Vec<Point3<f64>>>),
}

/// A prepared object: convex collider parts plus mass properties, ready to be put into worlds.
#[derive(Clone)]
pub struct HoldObject {
    parts: Vec<(Pose, SharedShape)>,
    mass_properties: MassProperties,
    volume: f64,
    /// Convex pieces in `parts` (differs from `parts.len()` when they are one compound).
    num_convex: usize,
}

impl std::fmt::Debug for HoldObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HoldObject")
            .field("parts", &self.num_convex)
            .field("mass", &self.mass())
            .field("com", &self.com())
            .field("volume", &self.volume)
            .finish()
    }
}

impl HoldObject {
    /// Prepares an object of total `mass` (kg). The density is uniform unless `com` (object
    /// frame) is given; then the centre of mass is moved there and the inertia is taken about
    /// the new point (parallel-axis theorem), the best estimate without the true distribution.
    pub fn new(
        shape: &ObjectShape,
        mass: f64,
        com: Option<Point3<f64>>,
    ) -> Result<Self, PhysicsError> {
        if !mass.is_finite() || mass <= 0.0 {
            return Err(PhysicsError::InvalidObject(format!(
                "mass must be finite and > 0, got {mass}"
            )));
        }
        if let Some(c) = com
            && !c.iter().all(|x| x.is_finite())
        {
            return Err(PhysicsError::NonFinite {
                what: "object centre of mass",
            });
        }
        let mut parts = Vec::new();
        collect_parts(shape, &Pose::IDENTITY, &mut parts)?;
        let num_convex = parts.len();
        // Unit-density mass properties: their mass is the volume.
        let unit: MassProperties = parts
            .iter()
            .map(|(pose, s)| s.mass_properties(1.0).transform_by(pose))
            .sum();
        let volume = unit.mass();
        if !volume.is_finite() || volume <= 1e-12 {
            return Err(PhysicsError::InvalidObject(format!(
                "object volume {volume} m³ is not positive"
            )));
        }
        let density = mass / volume;
        let inertia_com = unit.reconstruct_inertia_matrix() * density;
        let mut mprops = MassProperties::with_inertia_matrix(unit.local_com, mass, inertia_com);
        if let Some(c) = com {
            let d = point_to(&c) - unit.local_com;
            let shift = (Matrix::IDENTITY * d.length_squared()
                - Matrix::from_cols(d * d.x, d * d.y, d * d.z))
                * mass;
            mprops = MassProperties::with_inertia_matrix(point_to(&c), mass, inertia_com + shift);
        }
        // Exact decompositions have hundreds of parts (768 for a 48 × 16 bowl). As separate
        // colliders each is a broad-phase entry updated every step (a 3,264-part bowl took
        // 5.7 s per grasp); one compound collider keeps its own static BVH over them, so a step
        // costs one AABB update and the narrow phase only visits the parts near a finger.
        if matches!(shape, ObjectShape::ConvexParts(_)) && parts.len() > 1 {
            parts = vec![(Pose::IDENTITY, SharedShape::compound(parts))];
        }
        Ok(Self {
            parts,
            mass_properties: mprops,
            volume,
            num_convex,
        })
    }

    /// A box of half extents `h` (m) and `mass` (kg).
    pub fn cuboid(half_extents: Vector3<f64>, mass: f64) -> Result<Self, PhysicsError> {
        Self::new(&ObjectShape::Cuboid { half_extents }, mass, None)
    }

    /// A sphere of `radius` (m) and `mass` (kg).
    pub fn sphere(radius: f64, mass: f64) -> Result<Self, PhysicsError> {
        Self::new(&ObjectShape::Sphere { radius }, mass, None)
    }

    /// A cylinder along `z` of `half_height` and `radius` (m) and `mass` (kg).
    pub fn cylinder(half_height: f64, radius: f64, mass: f64) -> Result<Self, PhysicsError> {
        Self::new(
            &ObjectShape::Cylinder {
                half_height,
                radius,
            },
            mass,
            None,
        )
    }

    /// A triangle mesh of `mass` (kg), converted as `mode` says, with an optional centre of mass.
    pub fn from_mesh(
        mesh: &TriangleMesh,
        mode: MeshMode,
        mass: f64,
        com: Option<Point3<f64>>,
    ) -> Result<Self, PhysicsError> {
        Self::new(
            &ObjectShape::Mesh {
                mesh: mesh.clone(),
                mode,
            },
            mass,
            com,
        )
    }

    /// The hold body of an object of `mass` (kg) with an optional centre of mass: its exact
    /// convex parts when it has them ([`Object::convex_parts`], every procedural kind), else its
    /// mesh through [`MeshMode::Auto`] (user meshes). Every judge builds its body here, so the
    /// rapier test and the MuJoCo export collide the same geometry.
    pub fn from_object(
        object: &Object,
        mass: f64,
        com: Option<Point3<f64>>,
    ) -> Result<Self, PhysicsError> {
        match object.convex_parts() {
            Some(parts) => Self::new(
                &ObjectShape::ConvexParts(parts.iter().map(|p| p.points.clone()).collect()),
                mass,
                com,
            ),
            None => Self::from_mesh(object.mesh(), MeshMode::Auto, mass, com),
        }
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass_properties.mass()
    }

    /// Centre of mass in the object frame (m).
    pub fn com(&self) -> Point3<f64> {
        Point3::from(vec_from(self.mass_properties.local_com))
    }

    /// Volume of the collider parts (m³).
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Number of convex parts (one collider each per simulation, except for
    /// [`ObjectShape::ConvexParts`], whose parts form one compound collider).
    pub fn num_parts(&self) -> usize {
        self.num_convex
    }

    pub(crate) fn parts(&self) -> &[(Pose, SharedShape)] {
        &self.parts
    }

    pub(crate) fn mass_properties(&self) -> MassProperties {
        self.mass_properties
    }
}

fn positive(what: &str, v: f64) -> Result<(), PhysicsError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(PhysicsError::InvalidObject(format!(
            "{what} must be finite and > 0, got {v}"
        )))
    }
}

/// Flattens `shape` (placed at `at`) into convex parts.
fn collect_parts(
    shape: &ObjectShape,
    at: &Pose,
    out: &mut Vec<(Pose, SharedShape)>,
) -> Result<(), PhysicsError> {
    match shape {
        ObjectShape::Cuboid { half_extents: h } => {
            for (i, v) in h.iter().enumerate() {
                positive(["half extent x", "half extent y", "half extent z"][i], *v)?;
            }
            out.push((*at, SharedShape::cuboid(h.x, h.y, h.z)));
        }
        ObjectShape::Sphere { radius } => {
            positive("sphere radius", *radius)?;
            out.push((*at, SharedShape::ball(*radius)));
        }
        ObjectShape::Cylinder {
            half_height,
            radius,
        } => {
            positive("cylinder half height", *half_height)?;
            positive("cylinder radius", *radius)?;
            // rapier's cylinder axis is y; rotate it onto z (+90° about x maps y to z).
            let to_z = Pose::from_rotation(Rotation::from_axis_angle(
                Vector::X,
                std::f64::consts::FRAC_PI_2,
            ));
            out.push((*at * to_z, SharedShape::cylinder(*half_height, *radius)));
        }
        ObjectShape::Mesh { mesh, mode } => mesh_parts(mesh, *mode, at, out)?,
        ObjectShape::ConvexParts(parts) => {
            if parts.is_empty() {
                return Err(PhysicsError::InvalidObject("no convex parts".into()));
            }
            for (i, points) in parts.iter().enumerate() {
                if !points.iter().all(|p| p.iter().all(|x| x.is_finite())) {
                    return Err(PhysicsError::NonFinite {
                        what: "convex part point",
                    });
                }
                let pts: Vec<Vector> = points.iter().map(point_to).collect();
                let hull = SharedShape::convex_hull(&pts).ok_or_else(|| {
                    PhysicsError::InvalidObject(format!(
                        "convex part {i} ({} points) has no 3D convex hull",
                        points.len()
                    ))
                })?;
                out.push((*at, hull));
            }
        }
        ObjectShape::Compound(children) => {
            if children.is_empty() {
                return Err(PhysicsError::InvalidObject("empty compound".into()));
            }
            for (iso, child) in children {
                if !iso_is_finite(iso) {
                    return Err(PhysicsError::NonFinite {
                        what: "compound part pose",
                    });
                }
                // Re-normalise: a slightly non-unit quaternion from user data would skew parts.
                let iso = Isometry3::from_parts(
                    iso.translation,
                    UnitQuaternion::new_normalize(*iso.rotation.quaternion()),
                );
                collect_parts(child, &(*at * pose_to(&iso)), out)?;
            }
        }
    }
    Ok(())
}

fn mesh_parts(
    mesh: &TriangleMesh,
    mode: MeshMode,
    at: &Pose,
    out: &mut Vec<(Pose, SharedShape)>,
) -> Result<(), PhysicsError> {
    if mesh.vertices.len() < 4 || mesh.triangles.is_empty() {
        return Err(PhysicsError::InvalidObject(format!(
            "mesh needs ≥ 4 vertices and ≥ 1 triangle, has {} and {}",
            mesh.vertices.len(),
            mesh.triangles.len()
        )));
    }
    if !mesh
        .vertices
        .iter()
        .all(|p| p.iter().all(|x| x.is_finite()))
    {
        return Err(PhysicsError::NonFinite {
            what: "mesh vertex",
        });
    }
    let n = mesh.vertices.len();
    if let Some(t) = mesh
        .triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(PhysicsError::InvalidObject(format!(
            "triangle {t:?} indexes past the {n} vertices"
        )));
    }
    let points: Vec<Vector> = mesh.vertices.iter().map(point_to).collect();
    let hull = || {
        SharedShape::convex_hull(&points).ok_or_else(|| {
            PhysicsError::InvalidObject("mesh vertices are degenerate (no 3D convex hull)".into())
        })
    };
    let params = match mode {
        MeshMode::ConvexHull => {
            out.push((*at, hull()?));
            return Ok(());
        }
        MeshMode::Auto => {
            let h = hull()?;
            let hull_volume = h.mass_properties(1.0).mass();
            let mesh_volume = mesh.signed_volume().abs();
            if mesh.is_watertight() && mesh_volume >= 0.98 * hull_volume {
                out.push((*at, h));
                return Ok(());
            }
            DecompositionParams::default()
        }
        MeshMode::Decompose(p) => p,
    };
    if params.resolution < 4 || params.resolution > 256 {
        return Err(PhysicsError::InvalidObject(format!(
            "decomposition resolution must be in 4..=256, got {}",
            params.resolution
        )));
    }
    if !(params.concavity.is_finite() && (0.0..=1.0).contains(&params.concavity))
        || params.max_convex_hulls == 0
    {
        return Err(PhysicsError::InvalidObject(format!(
            "decomposition parameters out of range: {params:?}"
        )));
    }
    // parry's V-HACD can fail on one voxelisation (see [`decompose`]); a slightly finer grid of
    // the same object almost always succeeds. The cap at 256 can make grids coincide, and a
    // repeated grid would fail again, so each is tried once.
    let mut resolutions: Vec<u32> = [0, 8, 16]
        .iter()
        .map(|extra| (params.resolution + extra).min(256))
        .collect();
    resolutions.dedup();
    let parts = resolutions
        .iter()
        .find_map(|&resolution| {
            decompose(
                &points,
                &mesh.triangles,
                &DecompositionParams {
                    resolution,
                    ..params
                },
            )
        })
        .ok_or_else(|| {
            PhysicsError::InvalidObject(format!(
                "convex decomposition produced no parts at voxel resolutions {resolutions:?}"
            ))
        })?;
    out.extend(parts.into_iter().map(|part| (*at, part)));
    Ok(())
}

/// Convex parts of a mesh by V-HACD, or `None` if the decomposition failed.
///
/// parry 0.31's V-HACD unwraps the result of an internal convex hull that can fail on
/// degenerate voxel clusters ("exiting an unfinished work"), which panics. That is a property of
/// one voxelisation of one mesh, not of the caller's input, so the panic is caught here and
/// reported as a failed attempt (the caller tries another grid, then returns an error naming
/// the mesh problem) instead of taking down a whole data-generation run.
fn decompose(
    points: &[Vector],
    triangles: &[[u32; 3]],
    params: &DecompositionParams,
) -> Option<Vec<SharedShape>> {
    let vhacd_params = VHACDParameters {
        resolution: params.resolution,
        concavity: params.concavity,
        max_convex_hulls: params.max_convex_hulls,
        ..VHACDParameters::default()
    };
    quiet_catch_unwind(|| {
        let decomposition = VHACD::decompose(&vhacd_params, points, triangles, true);
        decomposition
            .compute_exact_convex_hulls(points, triangles)
            .into_iter()
            .filter_map(|(vertices, _)| SharedShape::convex_hull(&vertices))
            .collect::<Vec<_>>()
    })
    .filter(|parts| !parts.is_empty())
}

thread_local! {
    /// Set while this thread runs a call whose panics are expected and handled.
    static PANIC_EXPECTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `catch_unwind` that keeps the panic hook quiet for a panic it handles: without this every
/// retried V-HACD grid printed a panic message (and, with `RUST_BACKTRACE` set, a backtrace)
/// although the run went on. The hook is wrapped once per process; panics on other threads, or
/// outside `f`, still reach the previous hook unchanged.
fn quiet_catch_unwind<T>(f: impl FnOnce() -> T) -> Option<T> {
    static WRAP_HOOK: std::sync::Once = std::sync::Once::new();
    WRAP_HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !PANIC_EXPECTED.with(std::cell::Cell::get) {
                previous(info);
            }
        }));
    });
    let was = PANIC_EXPECTED.with(|flag| flag.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    PANIC_EXPECTED.with(|flag| flag.set(was));
    result.ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_catch_unwind_returns_the_value_or_none_and_clears_its_flag() {
        assert_eq!(quiet_catch_unwind(|| 7), Some(7));
        assert_eq!(
            quiet_catch_unwind(|| -> i32 { panic!("expected in this test") }),
            None
        );
        // Nested: the inner call restores the outer call's flag, the outer one clears it.
        let outer = quiet_catch_unwind(|| {
            let inner = quiet_catch_unwind(|| -> i32 { panic!("expected in this test") });
            (inner, PANIC_EXPECTED.with(std::cell::Cell::get))
        });
        assert_eq!(outer, Some((None, true)));
        assert!(
            !PANIC_EXPECTED.with(std::cell::Cell::get),
            "the flag must not outlive the call"
        );
    }
}
