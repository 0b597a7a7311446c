//! Collision-sphere model of a robot: spheres rigidly attached to chain links.
//!
//! # File format (TOML)
//! ```toml
//! robot = "panda"            # informative only
//!
//! [[link]]
//! name = "panda_link1"       # must be a link of the chain (see `Chain::links`)
//! spheres = [
//!   { center = [0.0, 0.0, -0.19], radius = 0.07 },   # centre in the link frame, metres
//! ]
//! ```
//! Unknown keys are rejected (typos would otherwise silently drop spheres), radii must be
//! positive and finite.
//!
//! Spheres can also be derived from a URDF's `<collision>` primitives
//! ([`SphereModel::from_urdf_collision`]): boxes and cylinders are covered conservatively by
//! spheres circumscribing a grid of cells, spheres are kept, capsules become a row of spheres,
//! and STL/OBJ meshes are covered by farthest-point sampling of their surface ([`cover_mesh`];
//! relative and `package://` file names are resolved against the URDF's folder by
//! [`SphereModel::from_urdf_collision_in`]). A hand-written file overrides all of these.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::RobotError;
use super::chain::Chain;
use super::frame::Frame;
use crate::io::mesh::{TriangleMesh, load_mesh};

/// One sphere as written in a sphere file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// Centre in the link frame (m).
    pub center: [f64; 3],
    /// Radius (m).
    pub radius: f64,
}

/// The spheres of one link in a sphere file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpheres {
    /// Link name.
    pub name: String,
    /// Spheres in that link's frame.
    pub spheres: Vec<SphereSpec>,
}

/// The whole sphere file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereFile {
    /// Robot name (informative).
    #[serde(default)]
    pub robot: String,
    /// Per-link sphere lists.
    #[serde(default, rename = "link")]
    pub links: Vec<LinkSpheres>,
}

impl SphereFile {
    /// Parses a sphere file's TOML text without binding it to a chain (unknown keys rejected).
    pub fn parse(text: &str, source: &str) -> Result<Self, RobotError> {
        toml::from_str(text).map_err(|e| spheres_err(source, e.to_string()))
    }
}

/// A sphere bound to a chain frame, ready for FK.
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    /// Link the sphere belongs to.
    pub link: String,
    /// Chain frame index the link is attached to.
    pub frame: usize,
    /// Centre in the link frame (as written).
    pub center_in_link: Vector3<f64>,
    /// Centre in the chain frame (link offset applied), what FK transforms.
    pub center_in_frame: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

/// All collision spheres of a robot arm.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SphereModel {
    spheres: Vec<Sphere>,
}

fn spheres_err(source: &str, message: String) -> RobotError {
    RobotError::Spheres {
        source_name: source.to_string(),
        message,
    }
}

impl SphereModel {
    /// A model without spheres.
    pub fn empty() -> Self {
        Self::default()
    }

    /// The spheres, in file order.
    pub fn spheres(&self) -> &[Sphere] {
        &self.spheres
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.spheres.len()
    }

    /// Whether there are no spheres.
    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty()
    }

    /// Parses a TOML sphere file and binds it to `chain`.
    pub fn from_toml_str(text: &str, source: &str, chain: &Chain) -> Result<Self, RobotError> {
        let file: SphereFile =
            toml::from_str(text).map_err(|e| spheres_err(source, e.to_string()))?;
        Self::from_spec(&file, source, chain)
    }

    /// Binds a parsed sphere file to `chain`, validating links, centres and radii.
    pub fn from_spec(file: &SphereFile, source: &str, chain: &Chain) -> Result<Self, RobotError> {
        let mut spheres = Vec::new();
        for ls in &file.links {
            let li = chain.link_index(&ls.name).ok_or_else(|| {
                spheres_err(
                    source,
                    format!("link '{}' is not part of the chain", ls.name),
                )
            })?;
            for (k, s) in ls.spheres.iter().enumerate() {
                if !s.center.iter().all(|x| x.is_finite()) || !s.radius.is_finite() {
                    return Err(RobotError::NonFinite {
                        source_name: source.into(),
                        element: format!("link '{}' sphere {k}", ls.name),
                        field: "center/radius".into(),
                    });
                }
                if s.radius <= 0.0 {
                    return Err(spheres_err(
                        source,
                        format!(
                            "link '{}' sphere {k}: radius {} must be > 0",
                            ls.name, s.radius
                        ),
                    ));
                }
                spheres.push(bind(chain, li, Vector3::from(s.center), s.radius));
            }
        }
        Ok(Self { spheres })
    }

    /// Derives spheres from the `<collision>` primitives of every chain link in `robot`.
    /// Mesh collisions are covered only when their file name is an absolute path; use
    /// [`SphereModel::from_urdf_collision_in`] to resolve relative and `package://` names.
    /// Returns the model and a list of skipped elements, so callers can warn.
    pub fn from_urdf_collision(
        robot: &urdf_rs::Robot,
        source: &str,
        chain: &Chain,
    ) -> Result<(Self, Vec<String>), RobotError> {
        Self::from_urdf_collision_in(robot, source, chain, None)
    }

    /// As [`SphereModel::from_urdf_collision`], resolving mesh file names against `urdf_dir`
    /// (the URDF file's folder): relative names directly, and `package://PKG/rest` by looking
    /// for a folder `PKG` in `urdf_dir` and its ancestors (ROS packages usually keep `urdf/` and
    /// `meshes/` side by side). Meshes (STL or OBJ) are covered by [`cover_mesh`]; a mesh that
    /// cannot be found or read is skipped and listed, not an error, so that a robot whose meshes
    /// are missing still loads with its primitive spheres.
    pub fn from_urdf_collision_in(
        robot: &urdf_rs::Robot,
        source: &str,
        chain: &Chain,
        urdf_dir: Option<&Path>,
    ) -> Result<(Self, Vec<String>), RobotError> {
        let by_name: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut spheres = Vec::new();
        let mut skipped = Vec::new();
        for (li, cl) in chain.links().iter().enumerate() {
            let Some(link) = by_name.get(cl.name.as_str()) else {
                continue;
            };
            for (ci, col) in link.collision.iter().enumerate() {
                let element = format!("link '{}' collision {ci}", cl.name);
                if !col
                    .origin
                    .xyz
                    .0
                    .iter()
                    .chain(col.origin.rpy.0.iter())
                    .all(|x| x.is_finite())
                {
                    return Err(RobotError::NonFinite {
                        source_name: source.into(),
                        element,
                        field: "origin".into(),
                    });
                }
                let pose = Frame::from_xyz_rpy(col.origin.xyz.0, col.origin.rpy.0);
                let covered = match &col.geometry {
                    urdf_rs::Geometry::Box { size } => {
                        let h = Vector3::from(size.0) * 0.5;
                        check_dims(source, &element, h.as_slice())?;
                        cover_box(&h, &pose)
                    }
                    urdf_rs::Geometry::Cylinder { radius, length } => {
                        check_dims(source, &element, &[*radius, *length])?;
                        cover_cylinder(*radius, *length, &pose)
                    }
                    urdf_rs::Geometry::Capsule { radius, length } => {
                        check_dims(source, &element, &[*radius, *length])?;
                        cover_capsule(*radius, *length, &pose)
                    }
                    urdf_rs::Geometry::Sphere { radius } => {
                        check_dims(source, &element, &[*radius])?;
                        vec![(pose.pos, *radius)]
                    }
                    urdf_rs::Geometry::Mesh { filename, scale } => {
                        let scale = scale.map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0));
                        check_dims(source, &element, scale.as_slice())?;
                        match resolve_mesh(filename, urdf_dir).map(|p| load_mesh(&p)) {
                            Some(Ok(mesh)) => cover_mesh(&mesh, &scale, &pose),
                            Some(Err(e)) => {
                                skipped.push(format!("{element}: mesh '{filename}': {e}"));
                                Vec::new()
                            }
                            None => {
                                skipped.push(format!("{element}: mesh '{filename}' not found"));
                                Vec::new()
                            }
                        }
                    }
                };
                spheres.extend(covered.into_iter().map(|(c, r)| bind(chain, li, c, r)));
            }
        }
        Ok((Self { spheres }, skipped))
    }

    /// Writes world sphere centres (given all chain frames) into `out` (length `len()`).
    #[inline]
    pub(crate) fn centres_into(&self, frames: &[Frame], out: &mut [Vector3<f64>]) {
        for (o, s) in out.iter_mut().zip(&self.spheres) {
            *o = frames[s.frame].transform_vec(&s.center_in_frame);
        }
    }
}

fn check_dims(source: &str, element: &str, dims: &[f64]) -> Result<(), RobotError> {
    if dims.iter().any(|d| !d.is_finite()) {
        return Err(RobotError::NonFinite {
            source_name: source.into(),
            element: element.into(),
            field: "size".into(),
        });
    }
    if dims.iter().any(|d| *d < 0.0) {
        return Err(spheres_err(source, format!("{element}: negative size")));
    }
    Ok(())
}

fn bind(chain: &Chain, link_index: usize, center: Vector3<f64>, radius: f64) -> Sphere {
    let l = &chain.links()[link_index];
    Sphere {
        link: l.name.clone(),
        frame: l.frame,
        center_in_link: center,
        center_in_frame: l.offset.transform_vec(&center),
        radius,
    }
}

/// Most cells per axis when covering a primitive; bounds the sphere count of thin, wide plates
/// (which then get fatter spheres instead of thousands of small ones).
const MAX_CELLS_PER_AXIS: usize = 6;

/// Covers an axis-aligned box (half extents `half`, placed by `pose`) with spheres: the box is cut
/// into near-cubic cells and each cell gets its circumscribed sphere, so the union contains the
/// box. Returns (centre, radius) pairs in the parent frame of `pose`.
pub fn cover_box(half: &Vector3<f64>, pose: &Frame) -> Vec<(Vector3<f64>, f64)> {
    let ext = half * 2.0;
    let longest = ext.max();
    if longest <= 0.0 {
        return vec![(pose.pos, 0.0)];
    }
    let cell = ext.min().max(longest / MAX_CELLS_PER_AXIS as f64);
    let n: [usize; 3] = std::array::from_fn(|i| {
        ((ext[i] / cell - 1e-9).ceil() as usize).clamp(1, MAX_CELLS_PER_AXIS)
    });
    let size = Vector3::new(
        ext.x / n[0] as f64,
        ext.y / n[1] as f64,
        ext.z / n[2] as f64,
    );
    let r = 0.5 * size.norm();
    let mut out = Vec::with_capacity(n[0] * n[1] * n[2]);
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let local = Vector3::new(
                    -half.x + (i as f64 + 0.5) * size.x,
                    -half.y + (j as f64 + 0.5) * size.y,
                    -half.z + (k as f64 + 0.5) * size.z,
                );
                out.push((pose.transform_vec(&local), r));
            }
        }
    }
    out
}

/// Covers a cylinder (URDF convention: axis along local Z, centred) with spheres on its axis,
/// each circumscribing a slice of the cylinder.
pub fn cover_cylinder(radius: f64, length: f64, pose: &Frame) -> Vec<(Vector3<f64>, f64)> {
    let n = if radius > 0.0 {
        ((length / (2.0 * radius) - 1e-9).ceil() as usize).clamp(1, 4 * MAX_CELLS_PER_AXIS)
    } else {
        1
    };
    let slice = length / n as f64;
    let r = (radius * radius + 0.25 * slice * slice).sqrt();
    (0..n)
        .map(|i| {
            (
                pose.transform_vec(&Vector3::new(
                    0.0,
                    0.0,
                    -0.5 * length + (i as f64 + 0.5) * slice,
                )),
                r,
            )
        })
        .collect()
}

/// Covers a capsule (axis along local Z, `length` between the cap centres) with equal spheres of
/// the capsule's radius, spaced at most one radius apart so the waist between spheres stays
/// within 13% of the radius.
pub fn cover_capsule(radius: f64, length: f64, pose: &Frame) -> Vec<(Vector3<f64>, f64)> {
    let n = if radius > 0.0 {
        ((length / radius).ceil() as usize).clamp(1, 8 * MAX_CELLS_PER_AXIS)
    } else {
        1
    };
    (0..=n)
        .map(|i| {
            (
                pose.transform_vec(&Vector3::new(
                    0.0,
                    0.0,
                    -0.5 * length + i as f64 * length / n as f64,
                )),
                radius,
            )
        })
        .collect()
}

/// Largest number of spheres [`cover_mesh`] places on one mesh.
const MAX_MESH_SPHERES: usize = 32;

/// Covers a triangle mesh (scaled per axis by `scale`, placed by `pose`) with spheres.
///
/// The surface is represented by its vertices, edge midpoints and face centroids. Centres are
/// chosen among those points by farthest-point sampling until every point lies within the target
/// radius of a centre (half the mesh's smallest bounding-box extent, but no smaller than its
/// longest extent over `MAX_MESH_SPHERES`) or the sphere budget is spent; each sphere's radius
/// is then the distance to the farthest point assigned to it. The union contains every sample
/// point, hence the surface up to the sampling spacing; for a solid whose thickness is at most
/// twice the radius it contains the interior too, which holds for arm links.
pub fn cover_mesh(
    mesh: &TriangleMesh,
    scale: &Vector3<f64>,
    pose: &Frame,
) -> Vec<(Vector3<f64>, f64)> {
    let vertex = |i: u32| -> Vector3<f64> { mesh.vertices[i as usize].coords.component_mul(scale) };
    let mut points: Vec<Vector3<f64>> = (0..mesh.vertices.len() as u32).map(vertex).collect();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(vertex);
        points.extend([
            (a + b) * 0.5,
            (b + c) * 0.5,
            (c + a) * 0.5,
            (a + b + c) / 3.0,
        ]);
    }
    if points.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in &points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let extent = hi - lo;
    let target = (0.5 * extent.min()).max(extent.max() / MAX_MESH_SPHERES as f64);
    // Farthest-point sampling: `nearest[i]` is point i's distance to its closest centre so far.
    let mut centres = vec![(lo + hi) * 0.5];
    let mut nearest: Vec<f64> = points.iter().map(|p| (p - centres[0]).norm()).collect();
    while centres.len() < MAX_MESH_SPHERES {
        let (far, &d) = nearest
            .iter()
            .enumerate()
            .fold((0, &0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if d <= target {
            break;
        }
        let c = points[far];
        for (n, p) in nearest.iter_mut().zip(&points) {
            *n = n.min((p - c).norm());
        }
        centres.push(c);
    }
    let mut radii = vec![0.0f64; centres.len()];
    for p in &points {
        let (k, d) = centres.iter().map(|c| (p - c).norm()).enumerate().fold(
            (0, f64::INFINITY),
            |acc, x| if x.1 < acc.1 { x } else { acc },
        );
        radii[k] = radii[k].max(d);
    }
    centres
        .into_iter()
        .zip(radii)
        .filter(|(_, r)| *r > 0.0)
        .map(|(c, r)| (pose.transform_vec(&c), r))
        .collect()
}

/// Finds the file a URDF mesh name refers to (see [`SphereModel::from_urdf_collision_in`]).
fn resolve_mesh(filename: &str, urdf_dir: Option<&Path>) -> Option<PathBuf> {
    let name = filename.strip_prefix("file://").unwrap_or(filename);
    if let Some(rest) = name.strip_prefix("package://") {
        let (package, relative) = rest.split_once('/')?;
        let mut dir = urdf_dir;
        while let Some(d) = dir {
            for candidate in [d.join(package).join(relative), d.join(relative)] {
                if candidate.is_file() {
                    return Some(candidate);
                }
            }
            if d.file_name().is_some_and(|n| n == package) {
                let candidate = d.join(relative);
                if candidate.is_file() {
                    return Some(candidate);
                }
            }
            dir = d.parent();
        }
        return None;
    }
    let path = Path::new(name);
    if path.is_absolute() {
        return path.is_file().then(|| path.to_path_buf());
    }
    let candidate = urdf_dir?.join(path);
    candidate.is_file().then_some(candidate)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn covered(spheres: &[(Vector3<f64>, f64)], p: &Vector3<f64>) -> bool {
        spheres.iter().any(|(c, r)| (p - c).norm() <= r + 1e-12)
    }

    #[test]
    fn mesh_cover_contains_the_surface_of_a_box_mesh() {
        let half = Vector3::new(0.12, 0.04, 0.03);
        let mesh = crate::io::mesh::box_mesh(half);
        let scale = Vector3::new(1.0, 2.0, 1.0);
        let pose = Frame::from_xyz_rpy([0.1, -0.2, 0.3], [0.3, 0.2, -0.1]);
        let spheres = cover_mesh(&mesh, &scale, &pose);
        assert!(!spheres.is_empty() && spheres.len() <= MAX_MESH_SPHERES);
        let h = half.component_mul(&scale);
        // Every sample point of the scaled box's surface lies inside some sphere.
        let n = 12;
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (
                    2.0 * i as f64 / n as f64 - 1.0,
                    2.0 * j as f64 / n as f64 - 1.0,
                );
                for p in [
                    Vector3::new(h.x, u * h.y, v * h.z),
                    Vector3::new(-h.x, u * h.y, v * h.z),
                    Vector3::new(u * h.x, h.y, v * h.z),
                    Vector3::new(u * h.x, -h.y, v * h.z),
                    Vector3::new(u * h.x, v * h.y, h.z),
                    Vector3::new(u * h.x, v * h.y, -h.z),
                ] {
                    let w = pose.transform_vec(&p);
                    // A box face is sampled at its corners, edge midpoints and the two triangle
                    // centroids, so allow the sampling gap: the farthest a face point lies from
                    // those samples is under a quarter of the face diagonal.
                    let slack = 0.25 * (2.0 * h).norm();
                    assert!(
                        spheres.iter().any(|(c, r)| (w - c).norm() <= r + slack),
                        "{p:?} uncovered"
                    );
                }
            }
        }
        // No sphere is wildly larger than the box.
        assert!(spheres.iter().all(|(_, r)| *r <= (2.0 * h).norm()));
    }

    #[test]
    fn urdf_mesh_collisions_are_found_relative_to_the_urdf_and_covered() {
        let dir = std::env::temp_dir().join(format!("s2g_mesh_spheres_{}", std::process::id()));
        let meshes = dir.join("my_robot").join("meshes");
        std::fs::create_dir_all(&meshes).unwrap();
        let urdf_dir = dir.join("my_robot").join("urdf");
        std::fs::create_dir_all(&urdf_dir).unwrap();
        let mesh = crate::io::mesh::box_mesh(Vector3::new(0.05, 0.05, 0.2));
        crate::io::mesh::save_stl_binary(&mesh, &meshes.join("link1.stl")).unwrap();
        let xml = r#"<robot name="r">
          <link name="base"/>
          <link name="l1"><collision><geometry><mesh filename="package://my_robot/meshes/link1.stl"/></geometry></collision></link>
          <link name="l2"><collision><geometry><mesh filename="package://my_robot/meshes/missing.stl"/></geometry></collision></link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        </robot>"#;
        let model = crate::robot::urdf::parse_urdf_str(xml, "r.urdf").unwrap();
        let chain = crate::robot::urdf::chain_from_model(&model, "r.urdf", "base", "l2").unwrap();
        let (spheres, skipped) =
            SphereModel::from_urdf_collision_in(&model, "r.urdf", &chain, Some(&urdf_dir)).unwrap();
        assert!(spheres.spheres().iter().all(|s| s.link == "l1") && !spheres.is_empty());
        assert_eq!(skipped.len(), 1, "{skipped:?}");
        assert!(skipped[0].contains("missing.stl"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn box_cover_contains_corners_and_faces() {
        let half = Vector3::new(0.1, 0.03, 0.02);
        let pose = Frame::from_xyz_rpy([0.5, 0.0, 0.1], [0.2, 0.3, 0.4]);
        let s = cover_box(&half, &pose);
        for sx in [-1.0, -0.3, 0.0, 0.7, 1.0] {
            for sy in [-1.0, 0.0, 1.0] {
                for sz in [-1.0, 0.5, 1.0] {
                    let p =
                        pose.transform_vec(&Vector3::new(sx * half.x, sy * half.y, sz * half.z));
                    assert!(covered(&s, &p), "{sx} {sy} {sz}");
                }
            }
        }
        assert!(s.len() <= MAX_CELLS_PER_AXIS.pow(3));
    }

    #[test]
    fn cylinder_cover_contains_rim() {
        let pose = Frame::identity();
        let s = cover_cylinder(0.05, 0.3, &pose);
        for z in [-0.15, -0.07, 0.0, 0.149] {
            for a in [0.0f64, 1.0, 2.0, 4.0] {
                assert!(covered(
                    &s,
                    &Vector3::new(0.05 * a.cos(), 0.05 * a.sin(), z)
                ));
            }
        }
    }
}
