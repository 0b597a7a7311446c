//! Errors raised while loading, validating and querying scenes.
//!
//! Every scene-file error names the file and the field path (for example
//! `scenes/x.toml: obstacles[2].shape.size[1]: must be positive, got -0.1`) so
//! that a user can fix the file without reading the code.

use std::path::PathBuf;

use crate::io::cloud::CloudError;
use crate::io::mesh::MeshError;

/// Everything that can go wrong when turning a scene file into a [`super::Scene`].
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file itself could not be read.
    #[error("{file}: cannot read scene file: {source}")]
    Io {
        /// The scene file.
        file: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The extension of the scene file is neither `.toml` nor `.json`.
    #[error("{file}: unsupported scene file extension (expected .toml or .json)")]
    UnsupportedFormat {
        /// The scene file.
        file: String,
    },
    /// The text is not valid TOML/JSON, or the top level has an unknown key or a wrong type.
    #[error("{file}: {message}")]
    Syntax {
        /// The scene file.
        file: String,
        /// The parser's message (with line/column where the parser gives one).
        message: String,
    },
    /// A section has an unknown key, a missing key or a value of the wrong type.
    #[error("{file}: {path}: {message}")]
    Schema {
        /// The scene file.
        file: String,
        /// Field path of the offending section, e.g. `obstacles[2]`.
        path: String,
        /// The deserializer's message.
        message: String,
    },
    /// A number is NaN or infinite.
    #[error("{file}: {path}: must be finite, got {value}")]
    NonFinite {
        /// The scene file.
        file: String,
        /// Field path of the number, e.g. `robots[0].base.xyz[2]`.
        path: String,
        /// The offending value.
        value: f64,
    },
    /// A size (extent, radius, height, scale) is zero or negative.
    #[error("{file}: {path}: must be positive, got {value}")]
    NotPositive {
        /// The scene file.
        file: String,
        /// Field path of the number.
        path: String,
        /// The offending value.
        value: f64,
    },
    /// Any other semantic problem with a field (conflicting keys, bad counts, duplicate names...).
    #[error("{file}: {path}: {message}")]
    Invalid {
        /// The scene file.
        file: String,
        /// Field path of the offending field.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A referenced mesh or point-cloud file does not exist.
    #[error("{file}: {path}: file not found: {}", target.display())]
    MissingFile {
        /// The scene file.
        file: String,
        /// Field path of the file reference.
        path: String,
        /// The resolved path that was looked up.
        target: PathBuf,
    },
    /// A mesh used as an obstacle is not closed, so inside/outside is undefined.
    #[error(
        "{file}: {path}: mesh {} is not watertight ({detail}); obstacle meshes must be closed so that inside/outside is defined",
        mesh.display()
    )]
    NotWatertight {
        /// The scene file.
        file: String,
        /// Field path of the mesh reference.
        path: String,
        /// The mesh file.
        mesh: PathBuf,
        /// Which edge is open or inconsistently oriented.
        detail: String,
    },
    /// A referenced mesh file could not be parsed.
    #[error("{file}: {path}: {source}")]
    Mesh {
        /// The scene file.
        file: String,
        /// Field path of the mesh reference.
        path: String,
        /// The mesh loader's error (names the mesh file).
        #[source]
        source: MeshError,
    },
    /// A referenced point-cloud file could not be parsed or is invalid.
    #[error("{file}: {path}: {source}")]
    Cloud {
        /// The scene file.
        file: String,
        /// Field path of the cloud reference.
        path: String,
        /// The cloud loader's error (names the cloud file).
        #[source]
        source: CloudError,
    },
    /// The object overlaps an obstacle (its centre is inside it, or it penetrates it).
    #[error("{file}: object: lies inside obstacles[{index}] (`{name}`): {detail}")]
    ObjectInsideObstacle {
        /// The scene file.
        file: String,
        /// Index of the obstacle in `obstacles`.
        index: usize,
        /// Name of the obstacle.
        name: String,
        /// Centre signed distance or penetration depth.
        detail: String,
    },
    /// `builtin::load` was asked for a scene it does not know.
    #[error("unknown built-in scene `{name}` (known: {known})")]
    UnknownBuiltin {
        /// The requested name.
        name: String,
        /// Comma-separated list of known names.
        known: String,
    },
    /// Serializing a scene file failed (should not happen for validated scenes).
    #[error("cannot serialize scene: {0}")]
    Serialize(String),
}
