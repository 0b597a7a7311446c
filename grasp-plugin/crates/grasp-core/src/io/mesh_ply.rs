//! PLY triangle meshes (ASCII and binary, either byte order), read with the `ply-rs-bw` crate.
//!
//! A mesh PLY has a `vertex` element with `x`, `y`, `z` (any numeric type) and a `face` element
//! with a list property `vertex_indices` (or `vertex_index`). Polygons are fan-triangulated;
//! other elements and properties (normals, colours, texture coordinates) are skipped. Every
//! malformed input is a [`MeshError`] naming the file; nothing here panics.
//!
//! [`save_ply_mesh`] writes ASCII or binary little-endian PLY with `f64` coordinates, so a mesh
//! round-trips exactly.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Point3;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};

use super::mesh::{MeshError, TriangleMesh};

/// How [`save_ply_mesh`] encodes the payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyMeshEncoding {
    /// Human-readable text.
    Ascii,
    /// Binary, little-endian.
    BinaryLittleEndian,
}

fn parse_error(path: &Path, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        path: path.to_path_buf(),
        location: String::new(),
        message: message.into(),
    }
}

/// Loads a PLY mesh file and checks it.
pub fn load_ply_mesh(path: &Path) -> Result<TriangleMesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_ply_mesh(&bytes, path)
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match p {
        Property::Char(v) => f64::from(*v),
        Property::UChar(v) => f64::from(*v),
        Property::Short(v) => f64::from(*v),
        Property::UShort(v) => f64::from(*v),
        Property::Int(v) => f64::from(*v),
        Property::UInt(v) => f64::from(*v),
        Property::Float(v) => f64::from(*v),
        Property::Double(v) => *v,
        _ => return None,
    })
}

fn index_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListUChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListUShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
        Property::ListUInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
        _ => return None,
    })
}

/// Parses PLY bytes into a mesh; `path` only labels errors.
pub fn parse_ply_mesh(bytes: &[u8], path: &Path) -> Result<TriangleMesh, MeshError> {
    let parser = Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(&mut &bytes[..])
        .map_err(|e| parse_error(path, format!("not a readable PLY file: {e}")))?;
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| parse_error(path, "no `vertex` element"))?;
    let mut mesh = TriangleMesh {
        vertices: Vec::with_capacity(vertices.len()),
        triangles: Vec::new(),
    };
    for (i, v) in vertices.iter().enumerate() {
        let coord = |name: &str| {
            v.get(name).and_then(scalar).ok_or_else(|| {
                parse_error(path, format!("vertex {i} has no numeric property `{name}`"))
            })
        };
        mesh.vertices
            .push(Point3::new(coord("x")?, coord("y")?, coord("z")?));
    }
    let faces = ply
        .payload
        .get("face")
        .ok_or_else(|| parse_error(path, "no `face` element (a point cloud, not a mesh?)"))?;
    let n = mesh.vertices.len() as i64;
    for (f, face) in faces.iter().enumerate() {
        let list = face
            .get("vertex_indices")
            .or_else(|| face.get("vertex_index"))
            .and_then(index_list)
            .ok_or_else(|| {
                parse_error(
                    path,
                    format!("face {f} has no integer list `vertex_indices`"),
                )
            })?;
        if list.len() < 3 {
            return Err(parse_error(
                path,
                format!("face {f} has {} vertices, expected at least 3", list.len()),
            ));
        }
        if let Some(bad) = list.iter().find(|&&k| k < 0 || k >= n) {
            return Err(parse_error(
                path,
                format!("face {f} has index {bad} out of range ({n} vertices)"),
            ));
        }
        for k in 1..list.len() - 1 {
            mesh.triangles
                .push([list[0] as u32, list[k] as u32, list[k + 1] as u32]);
        }
    }
    mesh.check(path)?;
    Ok(mesh)
}

/// Writes a PLY mesh (`double` coordinates, `uint` indices), so it round-trips exactly.
pub fn save_ply_mesh(
    mesh: &TriangleMesh,
    path: &Path,
    encoding: PlyMeshEncoding,
) -> Result<(), MeshError> {
    mesh.check(path)?;
    let format = match encoding {
        PlyMeshEncoding::Ascii => "ascii",
        PlyMeshEncoding::BinaryLittleEndian => "binary_little_endian",
    };
    let mut header = String::new();
    let _ = write!(
        header,
        "ply\nformat {format} 1.0\ncomment written by steer2grasp\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\nelement face {}\n\
         property list uchar uint vertex_indices\nend_header\n",
        mesh.vertices.len(),
        mesh.triangles.len()
    );
    let mut out = header.into_bytes();
    match encoding {
        PlyMeshEncoding::Ascii => {
            let mut body = String::new();
            for v in &mesh.vertices {
                let _ = writeln!(body, "{:?} {:?} {:?}", v.x, v.y, v.z);
            }
            for t in &mesh.triangles {
                let _ = writeln!(body, "3 {} {} {}", t[0], t[1], t[2]);
            }
            out.extend_from_slice(body.as_bytes());
        }
        PlyMeshEncoding::BinaryLittleEndian => {
            for v in &mesh.vertices {
                for c in [v.x, v.y, v.z] {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
            for t in &mesh.triangles {
                out.push(3);
                for k in t {
                    out.extend_from_slice(&k.to_le_bytes());
                }
            }
        }
    }
    std::fs::write(path, out).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })
}
