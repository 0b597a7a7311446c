//! A user's own robot from a URDF file: the chain `base_link → tip_link`, its collision meshes
//! (for the exact judges), its collision spheres (a sphere file, or the conservative cover of
//! [`super::cover`] derived from the meshes), an SRDF's disabled collision pairs, a built-in
//! gripper on the tip link and a home configuration. This is what a scene's
//! `[[robots]] urdf = "…"` builds (`docs/robots.md`, "Your own robot").
//!
//! Frames follow ROS: the chain's base is the `base_link` frame, its flange the `tip_link`
//! frame; the gripper's base (GraspGen frame: +Z approach, X closing) is `tip_link · mount`.
//!
//! Mesh file names are resolved by [`PackageSearchPath::resolve`]; STL, OBJ, PLY and glTF are
//! read, Collada (`.dae`) is refused with a hint to convert it. Every problem is a
//! [`RobotError`] naming the file and the element; nothing here panics on user input.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::cover::{CoverConfig, Triangle, allocate, sphere_file_text, triangles_of};
use super::frame::Frame;
use super::gripper::Gripper;
use super::package_path::PackageSearchPath;
use super::primitive_mesh::{box_mesh, capsule_mesh, cylinder_mesh, sphere_mesh};
use super::spheres::SphereModel;
use super::urdf::{chain_from_model, parse_urdf_str};
use super::{Chain, Robot, RobotError, srdf};
use crate::io::mesh::{TriangleMesh, load_mesh};

/// Names of the built-in grippers a URDF robot can carry (`gripper = "…"` in a scene).
pub const GRIPPER_NAMES: &[&str] = &["franka_hand", "robotiq_2f85"];

/// Spheres per link with collision geometry when the spheres are derived from the meshes (the
/// shipped Panda file has 34 for 8 links, the UR5e's 23 for 7).
pub const SPHERES_PER_LINK: usize = 4;

/// A built-in gripper by name with its default mount on a tip link: the Franka Hand as on the
/// Panda's flange (`Rz(+π/4)`), the Robotiq 2F-85 as on the UR5e's `tool0` (identity).
pub fn gripper_by_name(name: &str) -> Option<(Gripper, Isometry3<f64>)> {
    match name {
        "franka_hand" => Some((
            Gripper::franka_hand(),
            Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4),
            ),
        )),
        "robotiq_2f85" => Some((Gripper::robotiq_2f85(), Isometry3::identity())),
        _ => None,
    }
}

/// The collision geometry of a user's URDF robot, carried by its [`Robot`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CollisionDescription {
    /// Collision meshes of the chain's links, one per `<collision>` element, each in its link's
    /// frame with the element's origin and scale applied (primitives as in
    /// [`super::primitive_mesh`]). Empty: the robot is judged on its spheres.
    pub link_meshes: Vec<(String, TriangleMesh)>,
    /// The SRDF's `<disable_collisions>` link pairs (validated link names).
    pub disabled_pairs: Vec<(String, String)>,
    /// The tip link and every URDF link below it: the gripper's spheres answer to these names in
    /// [`CollisionDescription::disabled_pairs`] (the gripper replaces the hand the URDF hangs
    /// there).
    pub gripper_links: Vec<String>,
}

/// Everything needed to build a robot from a URDF file (a scene's URDF robot keys, with paths
/// already resolved).
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfRobotConfig {
    /// The URDF file.
    pub urdf: PathBuf,
    /// The chain's base link (its frame is the robot's base frame).
    pub base_link: String,
    /// The chain's tip link (the flange the gripper is mounted on).
    pub tip_link: String,
    /// An SRDF whose `<disable_collisions>` pairs are not self-collision checked.
    pub srdf: Option<PathBuf>,
    /// A sphere file (format of [`super::spheres`]); `None`: derived from the collision meshes.
    pub spheres: Option<PathBuf>,
    /// A built-in gripper name ([`GRIPPER_NAMES`]); `None`: no gripper.
    pub gripper: Option<String>,
    /// The gripper-base pose in the tip-link frame; `None`: the gripper's default
    /// ([`gripper_by_name`]).
    pub gripper_mount: Option<Isometry3<f64>>,
    /// Home configuration (first IK seed); `None`: mid-range of every joint.
    pub home: Option<Vec<f64>>,
    /// Where `package://` mesh names are looked up.
    pub packages: PackageSearchPath,
}

fn description_error(source: &str, message: String) -> RobotError {
    RobotError::Description {
        source_name: source.to_string(),
        message,
    }
}

fn read_text(path: &Path) -> Result<String, RobotError> {
    std::fs::read_to_string(path).map_err(|e| RobotError::Io {
        source_name: path.display().to_string(),
        message: e.to_string(),
    })
}

impl UrdfRobotConfig {
    /// A config with only the required keys (no SRDF, derived spheres, no gripper, mid-range
    /// home, an empty package search path).
    pub fn new(urdf: impl Into<PathBuf>, base_link: &str, tip_link: &str) -> Self {
        Self {
            urdf: urdf.into(),
            base_link: base_link.to_string(),
            tip_link: tip_link.to_string(),
            srdf: None,
            spheres: None,
            gripper: None,
            gripper_mount: None,
            home: None,
            packages: PackageSearchPath::default(),
        }
    }

    /// Builds the robot.
    pub fn load(&self) -> Result<Robot, RobotError> {
        let source = self.urdf.display().to_string();
        let gripper = match &self.gripper {
            None => None,
            Some(g) => Some(gripper_by_name(g).ok_or_else(|| {
                description_error(
                    &source,
                    format!(
                        "unknown gripper '{g}' (built-in grippers: {})",
                        GRIPPER_NAMES.join(", ")
                    ),
                )
            })?),
        };
        let model = parse_urdf_str(&read_text(&self.urdf)?, &source)?;
        let chain = chain_from_model(&model, &source, &self.base_link, &self.tip_link)?;
        let gripper_links = links_below(&model, &self.tip_link);
        let urdf_dir = self.urdf.parent().unwrap_or(Path::new("."));
        // With a built-in gripper, the gripper model replaces the hand links below the tip.
        let skip: HashSet<&str> = match self.gripper {
            Some(_) => gripper_links[1..].iter().map(String::as_str).collect(),
            None => HashSet::new(),
        };
        let link_meshes =
            collision_meshes(&model, &chain, &source, urdf_dir, &self.packages, &skip)?;
        let spheres = match &self.spheres {
            Some(path) => {
                SphereModel::from_toml_str(&read_text(path)?, &path.display().to_string(), &chain)?
            }
            None => derived_spheres(&link_meshes, &chain, &source)?,
        };
        let name = if model.name.trim().is_empty() {
            source.clone()
        } else {
            model.name.clone()
        };
        let mut robot = Robot::new(&name, chain).with_spheres(spheres);
        if let Some((gripper, default_mount)) = gripper {
            robot = robot.with_gripper(gripper, self.gripper_mount.unwrap_or(default_mount));
        }
        if let Some(home) = &self.home {
            let dof = robot.dof();
            robot = robot.with_home(home.clone()).map_err(|e| {
                description_error(
                    &source,
                    format!("home {home:?}: {e} (the chain has {dof} joint variable(s))"),
                )
            })?;
        }
        let disabled_pairs = match &self.srdf {
            Some(path) => {
                let srdf_source = path.display().to_string();
                let pairs = srdf::parse_disabled_pairs(&read_text(path)?, &srdf_source)?;
                let links: HashSet<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
                srdf::check_links(&pairs, &links, &srdf_source, &source)?;
                pairs.into_iter().map(|p| (p.link1, p.link2)).collect()
            }
            None => Vec::new(),
        };
        Ok(robot.with_collision_description(CollisionDescription {
            link_meshes,
            disabled_pairs,
            gripper_links,
        }))
    }
}

/// `tip` and every URDF link below it, in breadth-first order (`tip` first).
fn links_below(model: &urdf_rs::Robot, tip: &str) -> Vec<String> {
    let mut out = vec![tip.to_string()];
    let mut i = 0;
    // The tree was validated (no cycles) when the chain was built; the bound is a second guard.
    while i < out.len() && out.len() <= model.links.len() {
        let parent = out[i].clone();
        out.extend(
            model
                .joints
                .iter()
                .filter(|j| j.parent.link == parent)
                .map(|j| j.child.link.clone()),
        );
        i += 1;
    }
    out
}

/// The collision meshes of the chain's links (minus `skip`), in each link's frame.
fn collision_meshes(
    model: &urdf_rs::Robot,
    chain: &Chain,
    source: &str,
    urdf_dir: &Path,
    packages: &PackageSearchPath,
    skip: &HashSet<&str>,
) -> Result<Vec<(String, TriangleMesh)>, RobotError> {
    let mut out = Vec::new();
    for chain_link in chain.links() {
        if skip.contains(chain_link.name.as_str()) {
            continue;
        }
        let Some(link) = model.links.iter().find(|l| l.name == chain_link.name) else {
            continue;
        };
        for (ci, col) in link.collision.iter().enumerate() {
            let element = format!("link '{}' collision {ci}", link.name);
            let error = |m: String| description_error(source, format!("{element}: {m}"));
            let (xyz, rpy) = (col.origin.xyz.0, col.origin.rpy.0);
            if !xyz.iter().chain(rpy.iter()).all(|v| v.is_finite()) {
                return Err(error("origin is not finite".into()));
            }
            let (mesh, scale) = element_mesh(&col.geometry, urdf_dir, packages).map_err(error)?;
            if !scale.iter().all(|s| s.is_finite() && *s > 0.0) {
                return Err(error(format!(
                    "scale {scale:?} must be positive and finite"
                )));
            }
            let frame = Frame::from_xyz_rpy(xyz, rpy);
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| frame.transform_point(&v.coords.component_mul(&scale).into()))
                .collect();
            out.push((
                link.name.clone(),
                TriangleMesh {
                    vertices,
                    triangles: mesh.triangles,
                },
            ));
        }
    }
    Ok(out)
}

/// The mesh of one collision geometry (before its origin) and the scale to apply to it.
fn element_mesh(
    geometry: &urdf_rs::Geometry,
    urdf_dir: &Path,
    packages: &PackageSearchPath,
) -> Result<(TriangleMesh, Vector3<f64>), String> {
    let positive = |dims: &[f64]| {
        if dims.iter().all(|d| d.is_finite() && *d > 0.0) {
            Ok(())
        } else {
            Err(format!("sizes {dims:?} must be positive and finite"))
        }
    };
    let one = Vector3::repeat(1.0);
    Ok(match geometry {
        urdf_rs::Geometry::Box { size } => {
            positive(&size.0)?;
            (box_mesh(size.0.map(|s| 0.5 * s)), one)
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            positive(&[*radius, *length])?;
            (cylinder_mesh(*radius, *length), one)
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            positive(&[*radius, *length])?;
            (capsule_mesh(*radius, *length), one)
        }
        urdf_rs::Geometry::Sphere { radius } => {
            positive(&[*radius])?;
            (sphere_mesh(*radius), one)
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let path = packages.resolve(filename, urdf_dir)?;
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            if ext.as_deref() == Some("dae") {
                return Err(format!(
                    "Collada meshes are not supported yet: convert {} to STL or OBJ",
                    path.display()
                ));
            }
            if !path.is_file() {
                return Err(format!(
                    "mesh file not found: {} (from '{filename}')",
                    path.display()
                ));
            }
            let mesh = load_mesh(&path).map_err(|e| e.to_string())?;
            (mesh, scale.map_or(one, |s| Vector3::from(s.0)))
        }
    })
}

/// Spheres covering the collision meshes with the conservative cover of `steer2grasp-lab
/// spheres` ([`CoverConfig::default`], [`SPHERES_PER_LINK`] per link).
fn derived_spheres(
    link_meshes: &[(String, TriangleMesh)],
    chain: &Chain,
    source: &str,
) -> Result<SphereModel, RobotError> {
    let mut links: Vec<(String, Vec<Triangle>)> = Vec::new();
    for (name, mesh) in link_meshes {
        let tris = triangles_of(mesh);
        match links.iter_mut().find(|(l, _)| l == name) {
            Some((_, t)) => t.extend(tris),
            None => links.push((name.clone(), tris)),
        }
    }
    links.retain(|(_, t)| !t.is_empty());
    if links.is_empty() {
        return Err(description_error(
            source,
            format!(
                "no collision geometry on the links of the chain {} → {}: the collision spheres \
                 cannot be derived; add <collision> meshes to the URDF or give a `spheres` file",
                chain.base_link(),
                chain.tip_link()
            ),
        ));
    }
    let config = CoverConfig::default();
    let tris: Vec<Vec<Triangle>> = links.iter().map(|(_, t)| t.clone()).collect();
    let covers = allocate(&tris, SPHERES_PER_LINK * links.len(), &config);
    let named: Vec<(String, Vec<_>)> = links.into_iter().map(|(l, _)| l).zip(covers).collect();
    let header = [format!("derived from the collision meshes of {source}")];
    let text = sphere_file_text(chain.name(), &header, &named);
    SphereModel::from_toml_str(&text, &format!("{source} (derived spheres)"), chain)
}
