//! The object library: procedural graspable objects, user meshes, mass properties and
//! surface point clouds (full and partial views), for generating ACRONYM-style grasp data
//! without downloading any dataset. The objects stand in for the ACRONYM (single-arm) and
//! DG16M (dual-arm) objects of Sec. V-B and for the training objects of the Sec. III priors;
//! their clouds are what a prior conditions on and what the arm–object clearance of Eq. 12b is
//! measured against.
//!
//! May depend on [`crate::io`] (meshes and clouds) only, besides nalgebra, rand and serde; not
//! on scenes, robots, rewards or grasp geometry, which all build on objects.
//!
//! - [`sweep`]: the watertight mesh builder (a generalised lathe).
//! - [`kinds`]: parametric kinds ([`ObjectSpec`], tagged by `kind` in TOML/JSON).
//! - [`parts`]: the exact convex decomposition of every procedural kind ([`ConvexPart`]), for
//!   the physics judges.
//! - [`families`]: more shape families for training (superquadrics, blobs, extrusions,
//!   revolutions, containers, handled bodies, plates, rods, tools) and their seeded draws.
//! - [`random`]: seeded random instances at single-arm (4-25 cm) and dual-arm (30-100 cm) scale.
//! - [`sampling`]: area-weighted surface sampling with normals and Gaussian noise.
//! - [`visibility`]: partial views from camera positions (BVH ray casts).
//!
//! [`Object`] ties them together: a closed mesh plus density, with volume, mass, centre of mass
//! and the sampling API. [`load_object`] gives the same for a user STL/OBJ file.
//!
//! ```
//! use grasp_core::object::{Object, ObjectSpec, SampleOptions, random, random_camera};
//! use rand::{SeedableRng, rngs::StdRng};
//! let mut rng = StdRng::seed_from_u64(7);
//! let spec = random::random_single_arm(Some(random::SingleArmKind::Mug), &mut rng);
//! let mug = Object::from_spec(&spec, 500.0).unwrap();
//! assert!(mug.mass() > 0.0);
//! let cloud = mug.sample_surface(&SampleOptions::new(1024), &mut rng).unwrap();
//! assert_eq!(cloud.len(), 1024);
//!
//! // A noisy partial view from a random camera 0.5-0.8 m away, 10-60 degrees up.
//! let cam = random_camera(&mug.center_of_mass(), (0.5, 0.8), (0.17, 1.05), &mut rng).unwrap();
//! let opts = SampleOptions::new(512).with_noise(0.001);
//! let view = mug.sample_partial_view(&[cam], &opts, &mut rng).unwrap();
//! assert_eq!(view.normals().unwrap().len(), 512);
//!
//! // Specs are plain serde data, tagged by `kind`.
//! let spec: ObjectSpec = toml::from_str("kind = \"sphere\"\nradius = 0.05\n").unwrap();
//! assert_eq!(spec.kind(), "sphere");
//! ```
//!
//! See `docs/objects.md`.

#![warn(missing_docs)]

pub mod families;
pub mod kinds;
pub mod parts;
mod polygon;
pub mod random;
pub mod sampling;
pub mod sweep;
pub mod visibility;

use std::path::Path;

use nalgebra::{Matrix3, Point3, Vector3};
use rand::Rng;

pub use families::{
    BlobParams, ContainerParams, ExtrusionParams, HandledParams, RevolutionParams,
    SuperquadricParams, TrainingFamily, random_training_dual, random_training_single,
};
pub use kinds::{
    BottleParams, BowlParams, BoxParams, BucketParams, CapsuleParams, CrateParams, CylinderParams,
    MugParams, ObjectSpec, PipeParams, SphereParams, TubParams,
};
pub use parts::{ConvexPart, sweep_parts};
pub use random::{DualArmKind, SingleArmKind, random_dual_arm, random_single_arm};
pub use sampling::{SampleOptions, SurfaceSampler, sample_surface};
pub use visibility::{Occluder, random_camera, sample_partial_view};

use crate::io::cloud::{CloudError, PointCloud};
use crate::io::mesh::{self, MeshError, TriangleMesh, WatertightDefect};

/// Default density, kg/m³: roughly dry wood or a dense plastic part.
pub const DEFAULT_DENSITY: f64 = 500.0;

/// Everything that can go wrong when building, loading or sampling an object.
#[derive(Debug, thiserror::Error)]
pub enum ObjectError {
    /// A parameter is out of range; `field` is e.g. `mug.wall_thickness` or `sweep.profile[2]`.
    #[error("{field}: {message}")]
    InvalidParameter {
        /// Dotted field path.
        field: String,
        /// What is wrong, with the offending value.
        message: String,
    },
    /// A mesh is not closed, so volume, mass and centre of mass are undefined.
    #[error(
        "{source_name}: mesh is not watertight ({defect}); mass and centre of mass need a closed surface"
    )]
    NotWatertight {
        /// The mesh file (or `<memory>`).
        source_name: String,
        /// The first open or inconsistent edge.
        defect: WatertightDefect,
    },
    /// A closed mesh encloses (numerically) no volume.
    #[error("{source_name}: mesh encloses no volume (signed volume {volume})")]
    NoVolume {
        /// The mesh file (or `<memory>`).
        source_name: String,
        /// The signed volume found.
        volume: f64,
    },
    /// A mesh file could not be read.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The sampled cloud was rejected (cannot happen for finite meshes; kept for safety).
    #[error(transparent)]
    Cloud(#[from] CloudError),
    /// Too few surface points were visible from the cameras.
    #[error(
        "partial view: only {found} of {wanted} points visible after {candidates} candidates (are the cameras outside the object and facing it?)"
    )]
    NotEnoughVisible {
        /// Requested number of points.
        wanted: usize,
        /// Visible points found.
        found: usize,
        /// Candidate surface points tried.
        candidates: usize,
    },
}

impl ObjectError {
    /// Shorthand for [`ObjectError::InvalidParameter`].
    pub(crate) fn invalid(field: &str, message: impl Into<String>) -> Self {
        ObjectError::InvalidParameter {
            field: field.to_string(),
            message: message.into(),
        }
    }
}

/// Volume, centre of mass and surface area of a closed, outward-oriented mesh.
///
/// The volume and first moment are sums over the tetrahedra (origin, a, b, c), exact for
/// any closed mesh; the origin choice cancels out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Enclosed volume, m³.
    pub volume: f64,
    /// Centre of the enclosed volume (uniform density), m.
    pub center_of_mass: Point3<f64>,
    /// Total surface area, m².
    pub surface_area: f64,
    /// Second moment of the volume about the centre of mass, `∫ (x − c)(x − c)ᵀ dV`, m⁵.
    /// Multiply by the density for the covariance of the mass distribution.
    pub second_moment: Matrix3<f64>,
}

impl MassProperties {
    /// Computes the properties of `mesh` (expects a closed, outward mesh; not checked here).
    pub fn of(mesh: &TriangleMesh) -> MassProperties {
        let mut volume = 0.0;
        let mut moment = Vector3::zeros();
        let mut area = 0.0;
        let mut second = Matrix3::zeros();
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords);
            let cross = b.cross(&c);
            let det = a.dot(&cross);
            let v = det / 6.0;
            volume += v;
            moment += v * (a + b + c) / 4.0;
            area += 0.5 * (b - a).cross(&(c - a)).norm();
            // ∫ x xᵀ over the tetrahedron (0, a, b, c) = det/120 · (Σ vᵢvᵢᵀ + s sᵀ), s = a+b+c.
            let s = a + b + c;
            second += det / 120.0
                * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
        }
        let center_of_mass = if volume != 0.0 {
            Point3::from(moment / volume)
        } else {
            Point3::origin()
        };
        // Parallel-axis shift from the origin to the centre of mass.
        let cm = center_of_mass.coords;
        let second_moment = second - volume * cm * cm.transpose();
        MassProperties {
            volume,
            center_of_mass,
            surface_area: area,
            second_moment,
        }
    }
}

/// A graspable object: a closed, outward-oriented mesh in its local frame plus a density.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    mesh: TriangleMesh,
    density: f64,
    props: MassProperties,
    /// The exact convex decomposition of a procedural object; `None` for user meshes.
    convex_parts: Option<Vec<ConvexPart>>,
}

fn check_density(density: f64) -> Result<(), ObjectError> {
    sweep::finite_positive("density", density)
}

impl Object {
    /// Builds a procedural object (validating `spec`) with `density` in kg/m³.
    pub fn from_spec(spec: &ObjectSpec, density: f64) -> Result<Object, ObjectError> {
        check_density(density)?;
        let mesh = spec.mesh()?;
        let convex_parts = spec.convex_parts()?;
        let mut object = Self::from_mesh_named(mesh, density, "<memory>")?;
        object.convex_parts = convex_parts;
        Ok(object)
    }

    /// Wraps a user mesh: it is welded, must be watertight, and is re-oriented outward if it was
    /// wound inward (so that the volume and the sampled normals come out right).
    pub fn from_mesh(mesh: TriangleMesh, density: f64) -> Result<Object, ObjectError> {
        Self::from_mesh_named(mesh, density, "<memory>")
    }

    fn from_mesh_named(
        mesh: TriangleMesh,
        density: f64,
        source_name: &str,
    ) -> Result<Object, ObjectError> {
        check_density(density)?;
        mesh.check(Path::new(source_name))?;
        let mut mesh = mesh.welded();
        if let Some(defect) = mesh.watertight_defect() {
            return Err(ObjectError::NotWatertight {
                source_name: source_name.to_string(),
                defect,
            });
        }
        let mut props = MassProperties::of(&mesh);
        // A relative threshold: the volume scale is the cube of the bounding-box size.
        let (lo, hi) = aabb_of(&mesh);
        let extent = (hi - lo).amax();
        if props.volume.is_nan() || props.volume.abs() <= 1e-12 * extent.powi(3) {
            return Err(ObjectError::NoVolume {
                source_name: source_name.to_string(),
                volume: props.volume,
            });
        }
        if props.volume < 0.0 {
            mesh.flip_orientation();
            props = MassProperties::of(&mesh);
        }
        Ok(Object {
            mesh,
            density,
            props,
            convex_parts: None,
        })
    }

    /// The same object with another density (kg/m³).
    pub fn with_density(mut self, density: f64) -> Result<Object, ObjectError> {
        check_density(density)?;
        self.density = density;
        Ok(self)
    }

    /// The welded, outward-oriented mesh.
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// The exact convex decomposition (object frame): `Some` for procedural objects whose kind
    /// has one ([`ObjectSpec::convex_parts`]), `None` for user meshes. Their hulls tile the mesh
    /// solid, so a judge may collide them instead of approximating the mesh.
    pub fn convex_parts(&self) -> Option<&[ConvexPart]> {
        self.convex_parts.as_deref()
    }

    /// Density, kg/m³.
    pub fn density(&self) -> f64 {
        self.density
    }

    /// Enclosed volume, m³.
    pub fn volume(&self) -> f64 {
        self.props.volume
    }

    /// Mass = density × volume, kg.
    pub fn mass(&self) -> f64 {
        self.density * self.props.volume
    }

    /// Centre of mass (uniform density) in the object frame.
    pub fn center_of_mass(&self) -> Point3<f64> {
        self.props.center_of_mass
    }

    /// Inertia tensor about the centre of mass in object axes, kg·m²
    /// (`density · (tr(C) I − C)` with `C` the volume's second moment).
    pub fn inertia(&self) -> Matrix3<f64> {
        let c = self.props.second_moment;
        self.density * (Matrix3::identity() * c.trace() - c)
    }

    /// Volume, centre of mass, area and second moment.
    pub fn mass_properties(&self) -> &MassProperties {
        &self.props
    }

    /// Surface area, m².
    pub fn surface_area(&self) -> f64 {
        self.props.surface_area
    }

    /// Axis-aligned bounding box `(min, max)` in the object frame.
    pub fn aabb(&self) -> (Point3<f64>, Point3<f64>) {
        aabb_of(&self.mesh)
    }

    /// Samples the whole surface (see [`sample_surface`]).
    pub fn sample_surface(
        &self,
        options: &SampleOptions,
        rng: &mut dyn Rng,
    ) -> Result<PointCloud, ObjectError> {
        sample_surface(&self.mesh, options, rng)
    }

    /// Samples the surface seen from `cameras` (see [`sample_partial_view`]).
    pub fn sample_partial_view(
        &self,
        cameras: &[Point3<f64>],
        options: &SampleOptions,
        rng: &mut dyn Rng,
    ) -> Result<PointCloud, ObjectError> {
        sample_partial_view(&self.mesh, cameras, options, rng)
    }
}

/// Bounding box of the vertices (the origin for an empty mesh).
fn aabb_of(mesh: &TriangleMesh) -> (Point3<f64>, Point3<f64>) {
    let mut it = mesh.vertices.iter();
    let Some(first) = it.next() else {
        return (Point3::origin(), Point3::origin());
    };
    it.fold((*first, *first), |(lo, hi), v| (lo.inf(v), hi.sup(v)))
}

/// Loads a user mesh (STL, OBJ, PLY, glTF/GLB), scales it uniformly by `scale` (e.g. 0.001 for millimetres) and
/// wraps it as an [`Object`] of [`DEFAULT_DENSITY`] (change it with [`Object::with_density`]).
///
/// The mesh must be watertight, because mass and centre of mass are undefined otherwise;
/// the error names the file and the first open edge.
pub fn load_object(path: &Path, scale: f64) -> Result<Object, ObjectError> {
    sweep::finite_positive("scale", scale)?;
    let mut mesh = mesh::load_mesh(path)?;
    mesh.scale(Vector3::repeat(scale));
    Object::from_mesh_named(mesh, DEFAULT_DENSITY, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::mesh::box_mesh;

    #[test]
    fn box_mass_properties() {
        let mut m = box_mesh(Vector3::new(0.1, 0.2, 0.3));
        for v in &mut m.vertices {
            v.x += 1.0;
        }
        let o = Object::from_mesh(m, 1000.0).unwrap();
        assert!((o.volume() - 0.048).abs() < 1e-15);
        assert!((o.mass() - 48.0).abs() < 1e-12);
        assert!((o.center_of_mass() - Point3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((o.surface_area() - 8.0 * (0.02 + 0.06 + 0.03)).abs() < 1e-12);
        // Box inertia m (b² + c²) / 12 etc. with full edges 0.2, 0.4, 0.6; off-diagonals zero
        // (the offset along x checks the parallel-axis shift).
        let (a2, b2, c2) = (0.04, 0.16, 0.36);
        let expected =
            Matrix3::from_diagonal(&Vector3::new(b2 + c2, a2 + c2, a2 + b2)) * (48.0 / 12.0);
        assert!((o.inertia() - expected).norm() < 1e-12, "{}", o.inertia());
    }

    #[test]
    fn inward_mesh_is_flipped_and_open_mesh_rejected() {
        let mut m = box_mesh(Vector3::new(1.0, 1.0, 1.0));
        m.flip_orientation();
        let o = Object::from_mesh(m.clone(), 1.0).unwrap();
        assert!(o.volume() > 0.0);
        m.triangles.pop();
        let e = Object::from_mesh(m, 1.0).unwrap_err().to_string();
        assert!(e.contains("not watertight"), "{e}");
        let e = Object::from_mesh(box_mesh(Vector3::repeat(1.0)), f64::NAN)
            .unwrap_err()
            .to_string();
        assert!(e.contains("density"), "{e}");
    }
}
