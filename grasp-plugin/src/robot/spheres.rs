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
//! spheres circumscribing a grid of cells, spheres are kept, capsules become a row of spheres.
//! Mesh geometry is not converted yet (it is skipped and reported), so a robot whose URDF only
//! has meshes needs a hand-written sphere file.

use std::collections::HashMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::RobotError;
use super::chain::Chain;
use super::frame::Frame;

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
    /// Returns the model and a list of skipped elements (meshes), so callers can warn.
    pub fn from_urdf_collision(
        robot: &urdf_rs::Robot,
        source: &str,
        chain: &Chain,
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
                    urdf_rs::Geometry::Mesh { filename, .. } => {
                        skipped.push(format!(
                            "{element}: mesh '{filename}' (mesh → spheres not implemented)"
                        ));
                        Vec::new()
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

#[cfg(test)]
mod tests {
    use super::*;

    fn covered(spheres: &[(Vector3<f64>, f64)], p: &Vector3<f64>) -> bool {
        spheres.iter().any(|(c, r)| (p - c).norm() <= r + 1e-12)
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
