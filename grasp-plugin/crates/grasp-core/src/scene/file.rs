//! The scene file schema (TOML or JSON via serde) and its validation.
//!
//! Parsing is staged so that errors can name the field: the top level is read with each
//! section kept as a raw value, then every section is deserialized on its own and any error is
//! prefixed with its path (`obstacles[2]`). Numeric checks then walk the typed structure and
//! report exact paths such as `obstacles[2].shape.size[1]`. See `docs/scenes.md`.

use std::path::Path;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::error::SceneError;

mod robot_spec;
pub use robot_spec::RobotSpec;

/// Smallest size (box edge, cylinder radius or height, sphere radius) of an object or obstacle
/// primitive, in metres: below it a shape is far thinner than the robot's collision spheres and
/// the cloud spacing, and is almost certainly a unit mistake.
pub const MIN_DIMENSION: f64 = 1e-4;

/// Largest size of an object or obstacle primitive, in metres: a scene is a robot's workspace,
/// and a shape larger than this swallows the robot or the scene (a floor is a `plane`).
pub const MAX_DIMENSION: f64 = 100.0;

/// Largest coordinate of any pose's translation (robot bases, obstacles, the object, the
/// cloud's frame), in metres from the world origin.
pub const MAX_POSITION: f64 = 1000.0;

/// A whole scene file: robots, obstacles, the object and an optional observed point cloud.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Optional human-readable scene name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Optional free-text description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// One or two robots with their base poses.
    pub robots: Vec<RobotSpec>,
    /// Static obstacles (may be empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// The object to grasp.
    pub object: ObjectSpec,
    /// An optional observed point cloud of the object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_cloud: Option<PointCloudSpec>,
}

/// A rigid pose: translation `xyz` plus at most one of `rpy` (ROS convention: roll about X,
/// then pitch about Y, then yaw about Z, all in the fixed frame, i.e. `R = Rz(y) Ry(p) Rx(r)`)
/// or `quat_xyzw` (any non-zero quaternion, normalized on use).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation in metres.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw in radians.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
    /// Quaternion in ROS order `[x, y, z, w]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quat_xyzw: Option<[f64; 4]>,
}

impl PoseSpec {
    /// A pose with only a translation.
    pub fn from_xyz(xyz: [f64; 3]) -> Self {
        Self {
            xyz,
            ..Self::default()
        }
    }

    /// Converts to an isometry. Call after validation: an invalid spec (both rotations, zero
    /// quaternion) yields the identity rotation rather than panicking.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.xyz;
        let rotation = match (self.rpy, self.quat_xyzw) {
            (Some([r, p, yw]), None) => UnitQuaternion::from_euler_angles(r, p, yw),
            (None, Some([qx, qy, qz, qw])) => {
                UnitQuaternion::try_new(Quaternion::new(qw, qx, qy, qz), 1e-12)
                    .unwrap_or_else(UnitQuaternion::identity)
            }
            _ => UnitQuaternion::identity(),
        };
        Isometry3::from_parts(Translation3::new(x, y, z), rotation)
    }

    fn validate(&self, v: &mut Validator, path: &str) -> Result<(), SceneError> {
        v.position_slice(&format!("{path}.xyz"), &self.xyz)?;
        if let Some(rpy) = &self.rpy {
            v.finite_slice(&format!("{path}.rpy"), rpy)?;
        }
        if let Some(q) = &self.quat_xyzw {
            let qp = format!("{path}.quat_xyzw");
            v.finite_slice(&qp, q)?;
            let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            if norm < 1e-9 {
                return Err(v.invalid(&qp, "quaternion must be non-zero".into()));
            }
            if !norm.is_finite() {
                return Err(v.invalid(&qp, "quaternion is too large to normalise".into()));
            }
            if self.rpy.is_some() {
                return Err(v.invalid(path, "give either `rpy` or `quat_xyzw`, not both".into()));
            }
        }
        Ok(())
    }
}

/// A uniform (`0.001`) or per-axis (`[1, 1, 2]`) mesh scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Scale {
    /// The same factor on every axis.
    Uniform(f64),
    /// One factor per axis.
    PerAxis([f64; 3]),
}

impl Default for Scale {
    fn default() -> Self {
        Scale::Uniform(1.0)
    }
}

impl Scale {
    /// The factor per axis.
    pub fn to_vector(self) -> Vector3<f64> {
        match self {
            Scale::Uniform(s) => Vector3::repeat(s),
            Scale::PerAxis([x, y, z]) => Vector3::new(x, y, z),
        }
    }
}

/// A geometric primitive or mesh in its own local frame: primitives are centred at the local
/// origin, meshes keep their file's origin, procedural objects rest on local z = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// An axis-aligned box (in the local frame): give exactly one of `size` (full edge
    /// lengths) or `half_extents`. A thin box is the way to write a finite wall.
    Box {
        /// Full edge lengths in metres.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        size: Option<[f64; 3]>,
        /// Half edge lengths in metres.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        half_extents: Option<[f64; 3]>,
    },
    /// An infinite half-space: the solid is `{ x_local : normal · x_local <= 0 }`, so the
    /// plane passes through the pose origin and `normal` (local frame, default `+Z`) points
    /// into free space. Obstacles only.
    Plane {
        /// Outward normal in the local frame (need not be unit length).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        normal: Option<[f64; 3]>,
    },
    /// A solid cylinder whose axis is the local Z axis (URDF convention), centred at the origin.
    Cylinder {
        /// Radius in metres.
        radius: f64,
        /// Full length along the axis in metres.
        height: f64,
    },
    /// A solid sphere centred at the origin.
    Sphere {
        /// Radius in metres.
        radius: f64,
    },
    /// A triangle mesh from an STL or OBJ file (path relative to the scene file), scaled
    /// about its own origin. As an obstacle it must be closed (watertight).
    Mesh {
        /// Mesh file path relative to the scene file.
        file: String,
        /// Scale applied to the vertices (default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        scale: Option<Scale>,
    },
    /// A procedural object from the object library, e.g.
    /// `{ type = "procedural", object = { kind = "mug", radius = 0.04, ... } }`. It is built in
    /// the library's frame (resting face on local z = 0, axis +Z; see `object::kinds`), **not**
    /// centred like the other shapes. Objects only: an obstacle has no use for a procedural
    /// mug, and keeping obstacles to closed primitives and watertight files keeps their signed
    /// distance well defined.
    Procedural {
        /// The object spec, tagged by `kind` (see [`crate::object::ObjectSpec`]).
        object: crate::object::ObjectSpec,
    },
}

impl ShapeSpec {
    /// The `type` tag as written in the file.
    pub fn type_name(&self) -> &'static str {
        match self {
            ShapeSpec::Box { .. } => "box",
            ShapeSpec::Plane { .. } => "plane",
            ShapeSpec::Cylinder { .. } => "cylinder",
            ShapeSpec::Sphere { .. } => "sphere",
            ShapeSpec::Mesh { .. } => "mesh",
            ShapeSpec::Procedural { .. } => "procedural",
        }
    }

    /// Box half extents, if this is a (validated) box.
    pub fn box_half_extents(&self) -> Option<Vector3<f64>> {
        match self {
            ShapeSpec::Box {
                size: Some(s),
                half_extents: None,
            } => Some(Vector3::new(s[0], s[1], s[2]) * 0.5),
            ShapeSpec::Box {
                size: None,
                half_extents: Some(h),
            } => Some(Vector3::new(h[0], h[1], h[2])),
            _ => None,
        }
    }

    fn validate(&self, v: &mut Validator, path: &str) -> Result<(), SceneError> {
        match self {
            ShapeSpec::Box { size, half_extents } => match (size, half_extents) {
                (Some(s), None) => v.dimension_slice(&format!("{path}.size"), s, 1.0),
                (None, Some(h)) => v.dimension_slice(&format!("{path}.half_extents"), h, 0.5),
                (Some(_), Some(_)) => Err(v.invalid(
                    path,
                    "give either `size` or `half_extents`, not both".into(),
                )),
                (None, None) => Err(v.invalid(path, "a box needs `size` or `half_extents`".into())),
            },
            ShapeSpec::Plane { normal } => {
                if let Some(n) = normal {
                    let np = format!("{path}.normal");
                    v.finite_slice(&np, n)?;
                    let norm = n.iter().map(|c| c * c).sum::<f64>().sqrt();
                    if norm < 1e-12 {
                        return Err(v.invalid(&np, "normal must be non-zero".into()));
                    }
                    if !norm.is_finite() {
                        return Err(v.invalid(&np, "normal is too large to normalise".into()));
                    }
                }
                Ok(())
            }
            ShapeSpec::Cylinder { radius, height } => {
                v.dimension(&format!("{path}.radius"), *radius, 1.0)?;
                v.dimension(&format!("{path}.height"), *height, 1.0)
            }
            ShapeSpec::Sphere { radius } => v.dimension(&format!("{path}.radius"), *radius, 1.0),
            ShapeSpec::Mesh { file, scale } => {
                if file.trim().is_empty() {
                    return Err(v.invalid(&format!("{path}.file"), "must not be empty".into()));
                }
                match scale {
                    Some(Scale::Uniform(s)) => v.positive(&format!("{path}.scale"), *s),
                    Some(Scale::PerAxis(s)) => v.positive_slice(&format!("{path}.scale"), s),
                    None => Ok(()),
                }
            }
            ShapeSpec::Procedural { object } => object
                .validate()
                .map_err(|e| procedural_error(v.file, path, e)),
        }
    }
}

/// Turns an object-library error into a scene error whose path continues into the spec:
/// the library names fields `kind.field` (`mug.wall_thickness`), the scene file spells the same
/// field `object.shape.object.wall_thickness`.
pub(crate) fn procedural_error(
    file: &str,
    path: &str,
    e: crate::object::ObjectError,
) -> SceneError {
    let base = format!("{path}.object");
    match e {
        crate::object::ObjectError::InvalidParameter { field, message } => {
            let rest = field.split_once('.').map_or(field.as_str(), |(_, r)| r);
            SceneError::Invalid {
                file: file.to_string(),
                path: format!("{base}.{rest}"),
                message,
            }
        }
        other => SceneError::Invalid {
            file: file.to_string(),
            path: base,
            message: other.to_string(),
        },
    }
}

/// A named static obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name, unique among obstacles (used in reports).
    pub name: String,
    /// Pose of the shape's local frame in the world.
    #[serde(default)]
    pub pose: PoseSpec,
    /// The geometry.
    pub shape: ShapeSpec,
}

/// The object to grasp: a primitive (box/cylinder/sphere), a mesh file, or a procedural
/// object-library spec (`type = "procedural"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Optional name (e.g. `"mug"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Pose of the object's local frame in the world.
    #[serde(default)]
    pub pose: PoseSpec,
    /// The geometry (`plane` is not allowed for objects).
    pub shape: ShapeSpec,
}

/// An observed point cloud (PLY or NPY), path relative to the scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointCloudSpec {
    /// Cloud file path relative to the scene file.
    pub file: String,
    /// Pose of the cloud's frame in the world (e.g. the camera pose); default identity.
    #[serde(default)]
    pub pose: PoseSpec,
}

/// The top level with every section kept raw, so that each can be deserialized on its own and
/// its error given a path. `V` is `toml::Value` or `serde_json::Value`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, bound(deserialize = "V: Deserialize<'de>"))]
struct RawScene<V> {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    robots: Vec<V>,
    #[serde(default)]
    obstacles: Vec<V>,
    object: V,
    #[serde(default)]
    point_cloud: Option<V>,
}

/// A raw section value that can be deserialized into a typed section.
trait RawValue: Clone {
    fn into_typed<T: DeserializeOwned>(self) -> Result<T, String>;
    fn field(&self, key: &str) -> Option<Self>;
}

impl RawValue for toml::Value {
    fn into_typed<T: DeserializeOwned>(self) -> Result<T, String> {
        self.try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())
    }
    fn field(&self, key: &str) -> Option<Self> {
        self.get(key).cloned()
    }
}

impl RawValue for serde_json::Value {
    fn into_typed<T: DeserializeOwned>(self) -> Result<T, String> {
        serde_json::from_value(self).map_err(|e| e.to_string())
    }
    fn field(&self, key: &str) -> Option<Self> {
        self.get(key).cloned()
    }
}

/// Deserializes one section; on failure, re-tries its nested pose/shape sub-sections on their
/// own so that the error can name the deeper path (`robots[0].base` rather than `robots[0]`).
/// Checks that a raw sub-section deserializes into its typed form.
type SubCheck<V> = fn(V) -> Result<(), String>;

fn section<V: RawValue, T: DeserializeOwned>(
    value: V,
    path: &str,
    file: &str,
    nested: &[(&str, SubCheck<V>)],
) -> Result<T, SceneError> {
    value.clone().into_typed().map_err(|message| {
        for (key, check) in nested {
            if let Some(sub) = value.field(key)
                && let Err(m) = check(sub)
            {
                return SceneError::Schema {
                    file: file.to_string(),
                    path: format!("{path}.{key}"),
                    message: m,
                };
            }
        }
        SceneError::Schema {
            file: file.to_string(),
            path: path.to_string(),
            message,
        }
    })
}

fn check_as<V: RawValue, T: DeserializeOwned>(v: V) -> Result<(), String> {
    v.into_typed::<T>().map(|_| ())
}

fn typed_sections<V: RawValue>(raw: RawScene<V>, file: &str) -> Result<SceneFile, SceneError> {
    let pose = check_as::<V, PoseSpec>;
    let shape = check_as::<V, ShapeSpec>;
    let robots = raw
        .robots
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            section(
                r,
                &format!("robots[{i}]"),
                file,
                &[("base", pose), ("gripper_mount", pose)],
            )
        })
        .collect::<Result<_, _>>()?;
    let obstacles = raw
        .obstacles
        .into_iter()
        .enumerate()
        .map(|(i, o)| {
            section(
                o,
                &format!("obstacles[{i}]"),
                file,
                &[("pose", pose), ("shape", shape)],
            )
        })
        .collect::<Result<_, _>>()?;
    let object = section(
        raw.object,
        "object",
        file,
        &[("pose", pose), ("shape", shape)],
    )?;
    let point_cloud = raw
        .point_cloud
        .map(|c| section(c, "point_cloud", file, &[("pose", pose)]))
        .transpose()?;
    Ok(SceneFile {
        name: raw.name,
        description: raw.description,
        robots,
        obstacles,
        object,
        point_cloud,
    })
}

impl SceneFile {
    /// Parses and validates TOML text; `file` labels errors (usually the path).
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, SceneError> {
        let raw: RawScene<toml::Value> = toml::from_str(text).map_err(|e| SceneError::Syntax {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let scene = typed_sections(raw, file)?;
        scene.validate(file)?;
        Ok(scene)
    }

    /// Parses and validates JSON text; `file` labels errors (usually the path).
    pub fn from_json_str(text: &str, file: &str) -> Result<Self, SceneError> {
        let raw: RawScene<serde_json::Value> =
            serde_json::from_str(text).map_err(|e| SceneError::Syntax {
                file: file.to_string(),
                message: e.to_string(),
            })?;
        let scene = typed_sections(raw, file)?;
        scene.validate(file)?;
        Ok(scene)
    }

    /// Reads, parses and validates a `.toml` or `.json` file (chosen by extension).
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let file = path.display().to_string();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let text = |file: &str| {
            std::fs::read_to_string(path).map_err(|source| SceneError::Io {
                file: file.to_string(),
                source,
            })
        };
        match ext.as_deref() {
            Some("toml") => Self::from_toml_str(&text(&file)?, &file),
            Some("json") => Self::from_json_str(&text(&file)?, &file),
            _ => Err(SceneError::UnsupportedFormat { file }),
        }
    }

    /// Serializes to TOML.
    pub fn to_toml_string(&self) -> Result<String, SceneError> {
        toml::to_string(self).map_err(|e| SceneError::Serialize(e.to_string()))
    }

    /// Serializes to pretty-printed JSON.
    pub fn to_json_string(&self) -> Result<String, SceneError> {
        serde_json::to_string_pretty(self).map_err(|e| SceneError::Serialize(e.to_string()))
    }

    /// Checks counts, names, signs and finiteness of every field; the first problem found is
    /// returned with its field path. File references are checked later, by
    /// [`super::Scene::from_spec`], which knows the scene directory.
    pub fn validate(&self, file: &str) -> Result<(), SceneError> {
        let mut v = Validator { file };
        if self.robots.is_empty() || self.robots.len() > 2 {
            return Err(v.invalid(
                "robots",
                format!("expected one or two robots, got {}", self.robots.len()),
            ));
        }
        for (i, r) in self.robots.iter().enumerate() {
            let p = format!("robots[{i}]");
            if r.name.trim().is_empty() {
                return Err(v.invalid(&format!("{p}.name"), "must not be empty".into()));
            }
            if self.robots[..i].iter().any(|o| o.name == r.name) {
                return Err(v.invalid(
                    &format!("{p}.name"),
                    format!("duplicate robot name `{}`", r.name),
                ));
            }
            r.validate(&mut v, &p)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let p = format!("obstacles[{i}]");
            if o.name.trim().is_empty() {
                return Err(v.invalid(&format!("{p}.name"), "must not be empty".into()));
            }
            if self.obstacles[..i].iter().any(|q| q.name == o.name) {
                return Err(v.invalid(
                    &format!("{p}.name"),
                    format!("duplicate obstacle name `{}`", o.name),
                ));
            }
            o.pose.validate(&mut v, &format!("{p}.pose"))?;
            if matches!(o.shape, ShapeSpec::Procedural { .. }) {
                return Err(v.invalid(
                    &format!("{p}.shape.type"),
                    "`procedural` shapes are for the object only; write an obstacle as a \
                     box, plane, cylinder, sphere or watertight mesh"
                        .into(),
                ));
            }
            o.shape.validate(&mut v, &format!("{p}.shape"))?;
        }
        self.object.pose.validate(&mut v, "object.pose")?;
        if matches!(self.object.shape, ShapeSpec::Plane { .. }) {
            return Err(v.invalid("object.shape.type", "the object cannot be a plane".into()));
        }
        self.object.shape.validate(&mut v, "object.shape")?;
        if let Some(c) = &self.point_cloud {
            if c.file.trim().is_empty() {
                return Err(v.invalid("point_cloud.file", "must not be empty".into()));
            }
            c.pose.validate(&mut v, "point_cloud.pose")?;
        }
        Ok(())
    }
}

/// Builds errors that carry the file name.
struct Validator<'a> {
    file: &'a str,
}

impl Validator<'_> {
    fn invalid(&self, path: &str, message: String) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_string(),
            path: path.to_string(),
            message,
        }
    }

    fn finite(&self, path: &str, value: f64) -> Result<(), SceneError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(SceneError::NonFinite {
                file: self.file.to_string(),
                path: path.to_string(),
                value,
            })
        }
    }

    fn finite_slice(&self, path: &str, values: &[f64]) -> Result<(), SceneError> {
        values
            .iter()
            .enumerate()
            .try_for_each(|(i, &x)| self.finite(&format!("{path}[{i}]"), x))
    }

    fn positive(&self, path: &str, value: f64) -> Result<(), SceneError> {
        self.finite(path, value)?;
        if value > 0.0 {
            Ok(())
        } else {
            Err(SceneError::NotPositive {
                file: self.file.to_string(),
                path: path.to_string(),
                value,
            })
        }
    }

    fn positive_slice(&self, path: &str, values: &[f64]) -> Result<(), SceneError> {
        values
            .iter()
            .enumerate()
            .try_for_each(|(i, &x)| self.positive(&format!("{path}[{i}]"), x))
    }

    /// A primitive's size: positive, and within [`MIN_DIMENSION`, `MAX_DIMENSION`] scaled by
    /// `factor` (0.5 for half extents).
    fn dimension(&self, path: &str, value: f64, factor: f64) -> Result<(), SceneError> {
        self.positive(path, value)?;
        let (lo, hi) = (MIN_DIMENSION * factor, MAX_DIMENSION * factor);
        if (lo..=hi).contains(&value) {
            return Ok(());
        }
        let what = if factor == 1.0 {
            ""
        } else {
            " (half of a size)"
        };
        Err(self.invalid(
            path,
            format!(
                "must be between {lo} and {hi} m{what} for an object or obstacle, got {} m",
                metres(value)
            ),
        ))
    }

    fn dimension_slice(&self, path: &str, values: &[f64], factor: f64) -> Result<(), SceneError> {
        values
            .iter()
            .enumerate()
            .try_for_each(|(i, &x)| self.dimension(&format!("{path}[{i}]"), x, factor))
    }

    /// A translation coordinate: finite and within [`MAX_POSITION`] of the origin.
    fn position_slice(&self, path: &str, values: &[f64]) -> Result<(), SceneError> {
        values.iter().enumerate().try_for_each(|(i, &x)| {
            let p = format!("{path}[{i}]");
            self.finite(&p, x)?;
            if x.abs() <= MAX_POSITION {
                Ok(())
            } else {
                Err(self.invalid(
                    &p,
                    format!(
                        "must be within {MAX_POSITION} m of the world origin, got {} m",
                        metres(x)
                    ),
                ))
            }
        })
    }
}

/// A length for an error message: plain for everyday magnitudes, scientific otherwise (so
/// that `1e300` does not print as 301 digits).
fn metres(value: f64) -> String {
    if value != 0.0 && !(1e-3..1e4).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

#[cfg(test)]
mod tests;
