//! glTF 2.0 triangle meshes (`.glb` binary containers and `.gltf` JSON), read with the `gltf`
//! crate (its image and import features off: only geometry is read).
//!
//! Every triangle primitive (modes `TRIANGLES`, `TRIANGLE_STRIP`, `TRIANGLE_FAN`) of every mesh
//! instanced by the default scene's nodes (or the first scene, or, without scenes, every mesh
//! once) is taken with its node's world transform and merged into one [`TriangleMesh`]. Buffers
//! come from the GLB binary chunk, `data:` URIs (base64) or files next to a `.gltf`. Point and
//! line primitives are skipped; malformed input is a [`MeshError`] naming the file.

use std::path::Path;

use gltf::buffer::Source;
use gltf::mesh::Mode;
use gltf::mesh::util::ReadIndices;
use nalgebra::{Matrix4, Point3};

use super::mesh::{MeshError, TriangleMesh};

fn parse_error(path: &Path, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        path: path.to_path_buf(),
        location: String::new(),
        message: message.into(),
    }
}

/// Loads a `.glb` or `.gltf` file (external buffers relative to its folder) and checks it.
pub fn load_gltf_mesh(path: &Path) -> Result<TriangleMesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_gltf_mesh(&bytes, path, path.parent())
}

/// Parses glTF or GLB bytes; `path` labels errors and `base_dir` resolves external buffer files
/// (`None`: external buffers are an error).
pub fn parse_gltf_mesh(
    bytes: &[u8],
    path: &Path,
    base_dir: Option<&Path>,
) -> Result<TriangleMesh, MeshError> {
    // The crate indexes buffers by the offsets the file declares; a file crafted to break
    // its bounds checks must still be an error, not a crash of the caller.
    let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        parse_unguarded(bytes, path, base_dir)
    }));
    let mesh = attempt.unwrap_or_else(|_| {
        Err(parse_error(
            path,
            "the glTF reader failed on inconsistent offsets or counts",
        ))
    })?;
    mesh.check(path)?;
    Ok(mesh)
}

fn parse_unguarded(
    bytes: &[u8],
    path: &Path,
    base_dir: Option<&Path>,
) -> Result<TriangleMesh, MeshError> {
    let gltf = gltf::Gltf::from_slice(bytes)
        .map_err(|e| parse_error(path, format!("not a valid glTF/GLB file: {e}")))?;
    let buffers = load_buffers(&gltf, path, base_dir)?;
    let mut mesh = TriangleMesh::default();
    let doc = &gltf.document;
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    match scene {
        Some(scene) => {
            for node in scene.nodes() {
                append_node(&node, &Matrix4::identity(), &buffers, path, &mut mesh, 0)?;
            }
        }
        None => {
            for m in doc.meshes() {
                append_mesh(&m, &Matrix4::identity(), &buffers, path, &mut mesh)?;
            }
        }
    }
    Ok(mesh)
}

fn load_buffers(
    gltf: &gltf::Gltf,
    path: &Path,
    base_dir: Option<&Path>,
) -> Result<Vec<Vec<u8>>, MeshError> {
    let mut out = Vec::new();
    for buffer in gltf.document.buffers() {
        let data = match buffer.source() {
            Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| parse_error(path, "buffer refers to a missing GLB binary chunk"))?,
            Source::Uri(uri) if uri.starts_with("data:") => {
                let encoded = uri
                    .split_once(";base64,")
                    .map(|(_, d)| d)
                    .ok_or_else(|| parse_error(path, "a data: buffer URI that is not base64"))?;
                decode_base64(encoded)
                    .ok_or_else(|| parse_error(path, "a data: buffer URI with invalid base64"))?
            }
            Source::Uri(uri) => {
                let dir = base_dir.ok_or_else(|| {
                    parse_error(path, format!("external buffer `{uri}` cannot be resolved"))
                })?;
                let file = dir.join(uri);
                std::fs::read(&file).map_err(|e| {
                    parse_error(path, format!("buffer file {}: {e}", file.display()))
                })?
            }
        };
        if data.len() < buffer.length() {
            return Err(parse_error(
                path,
                format!(
                    "buffer {} declares {} bytes but has {}",
                    buffer.index(),
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Deepest node hierarchy followed (glTF forbids cycles; this bounds a malformed file).
const MAX_NODE_DEPTH: usize = 64;

fn append_node(
    node: &gltf::Node,
    parent: &Matrix4<f64>,
    buffers: &[Vec<u8>],
    path: &Path,
    mesh: &mut TriangleMesh,
    depth: usize,
) -> Result<(), MeshError> {
    if depth > MAX_NODE_DEPTH {
        return Err(parse_error(
            path,
            format!("node hierarchy deeper than {MAX_NODE_DEPTH}"),
        ));
    }
    let local = node.transform().matrix();
    let local = Matrix4::from_fn(|r, c| f64::from(local[c][r])); // glTF is column-major
    let world = parent * local;
    if let Some(m) = node.mesh() {
        append_mesh(&m, &world, buffers, path, mesh)?;
    }
    for child in node.children() {
        append_node(&child, &world, buffers, path, mesh, depth + 1)?;
    }
    Ok(())
}

fn append_mesh(
    m: &gltf::Mesh,
    world: &Matrix4<f64>,
    buffers: &[Vec<u8>],
    path: &Path,
    mesh: &mut TriangleMesh,
) -> Result<(), MeshError> {
    for (p, primitive) in m.primitives().enumerate() {
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            continue;
        }
        let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let label = format!("mesh {} primitive {p}", m.index());
        let positions = reader
            .read_positions()
            .ok_or_else(|| parse_error(path, format!("{label}: no readable POSITION data")))?;
        let base = mesh.vertices.len();
        for q in positions {
            let v = world.transform_point(&Point3::new(
                f64::from(q[0]),
                f64::from(q[1]),
                f64::from(q[2]),
            ));
            mesh.vertices.push(v);
        }
        let count = mesh.vertices.len() - base;
        let indices: Vec<u32> = match reader.read_indices() {
            Some(ReadIndices::U8(it)) => it.map(u32::from).collect(),
            Some(ReadIndices::U16(it)) => it.map(u32::from).collect(),
            Some(ReadIndices::U32(it)) => it.collect(),
            None => (0..count as u32).collect(),
        };
        if let Some(bad) = indices.iter().find(|&&i| i as usize >= count) {
            return Err(parse_error(
                path,
                format!("{label}: index {bad} out of range ({count} vertices)"),
            ));
        }
        let offset = base as u32;
        let tri = |a: u32, b: u32, c: u32| [a + offset, b + offset, c + offset];
        match mode {
            Mode::Triangles => {
                if !indices.len().is_multiple_of(3) {
                    return Err(parse_error(
                        path,
                        format!("{label}: {} indices, not a multiple of 3", indices.len()),
                    ));
                }
                for t in indices.chunks_exact(3) {
                    mesh.triangles.push(tri(t[0], t[1], t[2]));
                }
            }
            Mode::TriangleStrip => {
                for k in 2..indices.len() {
                    let (a, b, c) = (indices[k - 2], indices[k - 1], indices[k]);
                    // Every other triangle of a strip is wound the other way.
                    mesh.triangles.push(if k % 2 == 0 {
                        tri(a, b, c)
                    } else {
                        tri(b, a, c)
                    });
                }
            }
            _ => {
                for k in 2..indices.len() {
                    mesh.triangles
                        .push(tri(indices[0], indices[k - 1], indices[k]));
                }
            }
        }
    }
    Ok(())
}

/// Decodes standard base64 (with or without `=` padding); `None` on any other character.
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        })
    };
    let digits = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        if chunk.len() == 1 {
            return None;
        }
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        let bytes = acc.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::decode_base64;

    #[test]
    fn base64_decodes_padded_and_unpadded_text() {
        assert_eq!(decode_base64("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(decode_base64("aGVsbG8").unwrap(), b"hello");
        assert_eq!(decode_base64("AAECAw==").unwrap(), [0, 1, 2, 3]);
        assert!(decode_base64("a").is_none());
        assert!(decode_base64("a*bc").is_none());
    }
}
