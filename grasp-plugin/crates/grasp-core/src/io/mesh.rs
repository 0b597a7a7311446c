//! Triangle-mesh loading and saving: STL (binary and ASCII) and Wavefront OBJ (`v`/`f` lines)
//! here, PLY in [`super::mesh_ply`] and glTF/GLB in [`super::mesh_gltf`]; [`load_mesh`]
//! dispatches on the extension.
//!
//! The parsers are deliberately small: scenes need vertex positions and triangles only, so
//! normals, texture coordinates, materials and groups are skipped (OBJ `v/vt/vn` faces,
//! polygons, negative indices and several `o`/`g` groups are read as one mesh). Every malformed input gives
//! a [`MeshError`] that names the file (and the line for text formats); nothing here panics.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};

/// Errors from reading or writing a mesh file.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The mesh file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The extension is none of [`MESH_EXTENSIONS`].
    #[error("{}: unsupported mesh format (expected .stl, .obj, .ply, .glb or .gltf)", path.display())]
    UnsupportedFormat {
        /// The mesh file.
        path: PathBuf,
    },
    /// The content is malformed.
    #[error("{}: {location}{message}", path.display())]
    Parse {
        /// The mesh file.
        path: PathBuf,
        /// `line N: ` for text formats, empty otherwise.
        location: String,
        /// What is wrong.
        message: String,
    },
    /// The mesh has no triangles.
    #[error("{}: mesh has no triangles", path.display())]
    Empty {
        /// The mesh file.
        path: PathBuf,
    },
}

/// An indexed triangle mesh with `f64` vertices.
///
/// Triangles are counter-clockwise seen from outside (outward normals) when the mesh is used
/// as a solid; [`TriangleMesh::is_watertight`] and [`TriangleMesh::signed_volume`] check that.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub vertices: Vec<Point3<f64>>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// Why a mesh is not a closed, consistently oriented surface.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WatertightDefect {
    /// The mesh has no (non-degenerate) triangles.
    Empty,
    /// An edge is used by fewer or more than two triangles.
    OpenEdge {
        /// First vertex index of the edge (after welding).
        a: u32,
        /// Second vertex index of the edge.
        b: u32,
        /// How many triangles use the edge.
        uses: usize,
    },
    /// Two triangles sharing an edge traverse it in the same direction.
    Inconsistent {
        /// First vertex index of the edge (after welding).
        a: u32,
        /// Second vertex index of the edge.
        b: u32,
    },
}

impl std::fmt::Display for WatertightDefect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Empty => write!(f, "no triangles"),
            Self::OpenEdge { a, b, uses } => {
                write!(
                    f,
                    "edge ({a}, {b}) is used by {uses} triangle(s), expected 2"
                )
            }
            Self::Inconsistent { a, b } => write!(
                f,
                "edge ({a}, {b}) is traversed in the same direction by two triangles (inconsistent orientation)"
            ),
        }
    }
}

impl TriangleMesh {
    /// Returns the mesh with bit-identical vertices merged and degenerate triangles dropped.
    ///
    /// STL stores every triangle with its own three vertices, so welding is needed before any
    /// topological test (watertightness, pseudo-normals).
    pub fn welded(&self) -> TriangleMesh {
        let mut map: HashMap<[u64; 3], u32> = HashMap::new();
        let mut vertices = Vec::new();
        let mut remap = Vec::with_capacity(self.vertices.len());
        for v in &self.vertices {
            // Normalise -0.0 to 0.0 so that they weld together.
            let key = [v.x + 0.0, v.y + 0.0, v.z + 0.0].map(f64::to_bits);
            let id = *map.entry(key).or_insert_with(|| {
                vertices.push(*v);
                (vertices.len() - 1) as u32
            });
            remap.push(id);
        }
        let triangles = self
            .triangles
            .iter()
            .filter_map(|t| {
                let t = [
                    *remap.get(t[0] as usize)?,
                    *remap.get(t[1] as usize)?,
                    *remap.get(t[2] as usize)?,
                ];
                (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]).then_some(t)
            })
            .collect();
        TriangleMesh {
            vertices,
            triangles,
        }
    }

    /// Checks that every edge is shared by exactly two triangles traversing it in opposite
    /// directions (a closed, consistently oriented surface). Call on a [`welded`](Self::welded) mesh.
    pub fn watertight_defect(&self) -> Option<WatertightDefect> {
        if self.triangles.is_empty() {
            return Some(WatertightDefect::Empty);
        }
        // Count each directed edge; a closed oriented surface has every directed edge once
        // and its reverse once.
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                *directed.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        let mut edges: Vec<_> = directed.iter().map(|(&e, &n)| (e, n)).collect();
        edges.sort_unstable(); // deterministic error messages
        for ((a, b), n) in edges {
            let reverse = directed.get(&(b, a)).copied().unwrap_or(0);
            if n > 1 {
                return Some(WatertightDefect::Inconsistent { a, b });
            }
            if reverse == 0 {
                return Some(WatertightDefect::OpenEdge { a, b, uses: n });
            }
        }
        None
    }

    /// `true` if the mesh is closed and consistently oriented (see [`Self::watertight_defect`]).
    pub fn is_watertight(&self) -> bool {
        self.watertight_defect().is_none()
    }

    /// Signed enclosed volume (positive for outward-facing triangles of a closed mesh).
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .filter_map(|t| {
                let a = self.vertices.get(t[0] as usize)?.coords;
                let b = self.vertices.get(t[1] as usize)?.coords;
                let c = self.vertices.get(t[2] as usize)?.coords;
                Some(a.dot(&b.cross(&c)) / 6.0)
            })
            .sum()
    }

    /// Reverses the winding of every triangle (flips all normals).
    pub fn flip_orientation(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// Scales every vertex component-wise about the mesh origin.
    pub fn scale(&mut self, s: Vector3<f64>) {
        for v in &mut self.vertices {
            v.coords.component_mul_assign(&s);
        }
    }

    /// Checks that indices are in range and coordinates finite; `path` only labels the error.
    pub fn check(&self, path: &Path) -> Result<(), MeshError> {
        if self.triangles.is_empty() {
            return Err(MeshError::Empty {
                path: path.to_path_buf(),
            });
        }
        let n = self.vertices.len();
        for (i, v) in self.vertices.iter().enumerate() {
            if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
                return Err(parse_err(
                    path,
                    None,
                    format!("vertex {i} is not finite: {v:?}"),
                ));
            }
        }
        for (i, t) in self.triangles.iter().enumerate() {
            if t.iter().any(|&k| k as usize >= n) {
                return Err(parse_err(
                    path,
                    None,
                    format!("triangle {i} has an index out of range ({t:?}, {n} vertices)"),
                ));
            }
        }
        Ok(())
    }
}

fn parse_err(path: &Path, line: Option<usize>, message: String) -> MeshError {
    MeshError::Parse {
        path: path.to_path_buf(),
        location: line.map(|l| format!("line {l}: ")).unwrap_or_default(),
        message,
    }
}

fn io_err(path: &Path, source: std::io::Error) -> MeshError {
    MeshError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default()
}

/// The file extensions [`load_mesh`] reads (lower case; the match ignores case).
pub const MESH_EXTENSIONS: [&str; 5] = ["stl", "obj", "ply", "glb", "gltf"];

/// `true` if [`load_mesh`] reads files with this path's extension.
pub fn is_mesh_file(path: &Path) -> bool {
    MESH_EXTENSIONS.contains(&extension(path).as_str())
}

/// Loads an STL, OBJ, PLY or glTF/GLB mesh, chosen by the file extension, and checks it.
pub fn load_mesh(path: &Path) -> Result<TriangleMesh, MeshError> {
    match extension(path).as_str() {
        "stl" => load_stl(path),
        "obj" => load_obj(path),
        "ply" => super::mesh_ply::load_ply_mesh(path),
        "glb" | "gltf" => super::mesh_gltf::load_gltf_mesh(path),
        _ => Err(MeshError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Parses mesh bytes in the format `path`'s extension names (the file need not exist: `path`
/// chooses the parser and labels errors; a `.gltf` with external buffers is refused).
pub fn parse_mesh(bytes: &[u8], path: &Path) -> Result<TriangleMesh, MeshError> {
    match extension(path).as_str() {
        "stl" => parse_stl(bytes, path),
        "obj" => {
            let text = std::str::from_utf8(bytes)
                .map_err(|_| parse_err(path, None, "OBJ is not valid UTF-8".into()))?;
            parse_obj(text, path)
        }
        "ply" => super::mesh_ply::parse_ply_mesh(bytes, path),
        "glb" | "gltf" => super::mesh_gltf::parse_gltf_mesh(bytes, path, None),
        _ => Err(MeshError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Loads a binary or ASCII STL file.
pub fn load_stl(path: &Path) -> Result<TriangleMesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    parse_stl(&bytes, path)
}

/// Parses STL bytes; `path` only labels errors.
///
/// A file is binary when its length matches the triangle count in its header, even if it
/// starts with `solid` (many exporters write that into the binary header).
pub fn parse_stl(bytes: &[u8], path: &Path) -> Result<TriangleMesh, MeshError> {
    let binary_len = bytes
        .get(80..84)
        .map(|c| 84 + 50 * u64::from(u32::from_le_bytes([c[0], c[1], c[2], c[3]])));
    let looks_ascii = bytes.trim_ascii_start().starts_with(b"solid");
    let mesh = if binary_len == Some(bytes.len() as u64) || !looks_ascii {
        parse_stl_binary(bytes, path)?
    } else {
        let text = std::str::from_utf8(bytes)
            .map_err(|_| parse_err(path, None, "ASCII STL is not valid UTF-8".into()))?;
        parse_stl_ascii(text, path)?
    };
    mesh.check(path)?;
    Ok(mesh)
}

fn parse_stl_binary(bytes: &[u8], path: &Path) -> Result<TriangleMesh, MeshError> {
    let count_bytes = bytes.get(80..84).ok_or_else(|| {
        parse_err(
            path,
            None,
            "binary STL shorter than its 84-byte header".into(),
        )
    })?;
    let count = u32::from_le_bytes([
        count_bytes[0],
        count_bytes[1],
        count_bytes[2],
        count_bytes[3],
    ]) as usize;
    let needed = 84 + 50 * count as u64;
    if (bytes.len() as u64) < needed {
        return Err(parse_err(
            path,
            None,
            format!(
                "binary STL declares {count} triangles ({needed} bytes) but has {} bytes",
                bytes.len()
            ),
        ));
    }
    let mut mesh = TriangleMesh {
        vertices: Vec::with_capacity(3 * count),
        triangles: Vec::with_capacity(count),
    };
    for rec in bytes[84..84 + 50 * count].chunks_exact(50) {
        let f = |o: usize| {
            f64::from(f32::from_le_bytes([
                rec[o],
                rec[o + 1],
                rec[o + 2],
                rec[o + 3],
            ]))
        };
        let base = mesh.vertices.len() as u32;
        for k in 0..3 {
            let o = 12 + 12 * k; // skip the stored facet normal
            mesh.vertices.push(Point3::new(f(o), f(o + 4), f(o + 8)));
        }
        mesh.triangles.push([base, base + 1, base + 2]);
    }
    Ok(mesh)
}

fn parse_stl_ascii(text: &str, path: &Path) -> Result<TriangleMesh, MeshError> {
    let mut mesh = TriangleMesh::default();
    let mut pending: Vec<Point3<f64>> = Vec::with_capacity(3);
    for (lineno, line) in text.lines().enumerate() {
        let mut tok = line.split_whitespace();
        match tok.next() {
            Some("vertex") => {
                let p = parse_xyz(&mut tok).ok_or_else(|| {
                    parse_err(path, Some(lineno + 1), "expected `vertex x y z`".into())
                })?;
                pending.push(p);
            }
            Some("endloop") => {
                if pending.len() != 3 {
                    return Err(parse_err(
                        path,
                        Some(lineno + 1),
                        format!("facet has {} vertices, expected 3", pending.len()),
                    ));
                }
                let base = mesh.vertices.len() as u32;
                mesh.vertices.append(&mut pending);
                mesh.triangles.push([base, base + 1, base + 2]);
            }
            _ => {} // solid/facet/outer/endfacet/endsolid carry nothing we need
        }
    }
    if !pending.is_empty() {
        return Err(parse_err(
            path,
            None,
            "unterminated facet at end of file".into(),
        ));
    }
    Ok(mesh)
}

fn parse_xyz<'a>(tok: &mut impl Iterator<Item = &'a str>) -> Option<Point3<f64>> {
    let x = tok.next()?.parse().ok()?;
    let y = tok.next()?.parse().ok()?;
    let z = tok.next()?.parse().ok()?;
    Some(Point3::new(x, y, z))
}

/// Writes a binary STL (vertices are stored as `f32`, as the format requires).
pub fn save_stl_binary(mesh: &TriangleMesh, path: &Path) -> Result<(), MeshError> {
    mesh.check(path)?;
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    let mut header = [b' '; 80];
    header[..19].copy_from_slice(b"binary STL steer2gr");
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let n = (b - a)
            .cross(&(c - a))
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros);
        for v in [n.x, n.y, n.z, a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z] {
            out.extend_from_slice(&(v as f32).to_le_bytes());
        }
        out.extend_from_slice(&[0, 0]);
    }
    std::fs::write(path, out).map_err(|e| io_err(path, e))
}

/// Writes an ASCII STL with full `f64` precision (round-trips exactly).
pub fn save_stl_ascii(mesh: &TriangleMesh, path: &Path) -> Result<(), MeshError> {
    mesh.check(path)?;
    let mut s = String::from("solid steer2grasp\n");
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let n = (b - a)
            .cross(&(c - a))
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros);
        let _ = writeln!(
            s,
            "  facet normal {:?} {:?} {:?}\n    outer loop",
            n.x, n.y, n.z
        );
        for v in [a, b, c] {
            let _ = writeln!(s, "      vertex {:?} {:?} {:?}", v.x, v.y, v.z);
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid steer2grasp\n");
    std::fs::write(path, s).map_err(|e| io_err(path, e))
}

/// Loads a Wavefront OBJ file (`v` and `f` lines; polygons are fan-triangulated).
pub fn load_obj(path: &Path) -> Result<TriangleMesh, MeshError> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    parse_obj(&text, path)
}

/// Parses OBJ text; `path` only labels errors.
pub fn parse_obj(text: &str, path: &Path) -> Result<TriangleMesh, MeshError> {
    let mut mesh = TriangleMesh::default();
    for (lineno, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let mut tok = line.split_whitespace();
        match tok.next() {
            Some("v") => {
                let p = parse_xyz(&mut tok).ok_or_else(|| {
                    parse_err(path, Some(lineno + 1), "expected `v x y z`".into())
                })?;
                mesh.vertices.push(p);
            }
            Some("f") => {
                let mut idx = Vec::with_capacity(4);
                for t in tok {
                    // `v`, `v/vt`, `v//vn`, `v/vt/vn`: only the position index matters.
                    let first = t.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| {
                        parse_err(path, Some(lineno + 1), format!("bad face index `{t}`"))
                    })?;
                    let n = mesh.vertices.len() as i64;
                    // OBJ indices are 1-based; negative ones count back from the last vertex.
                    let resolved = if i > 0 { i - 1 } else { n + i };
                    if i == 0 || resolved < 0 || resolved >= n {
                        return Err(parse_err(
                            path,
                            Some(lineno + 1),
                            format!("face index {i} out of range ({n} vertices so far)"),
                        ));
                    }
                    idx.push(resolved as u32);
                }
                if idx.len() < 3 {
                    return Err(parse_err(
                        path,
                        Some(lineno + 1),
                        "face with fewer than 3 vertices".into(),
                    ));
                }
                for k in 1..idx.len() - 1 {
                    mesh.triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {} // vn, vt, o, g, s, usemtl, mtllib, comments, blank lines
        }
    }
    mesh.check(path)?;
    Ok(mesh)
}

/// Writes an OBJ file with full `f64` precision (round-trips exactly).
pub fn save_obj(mesh: &TriangleMesh, path: &Path) -> Result<(), MeshError> {
    mesh.check(path)?;
    let mut s = String::from("# written by steer2grasp\n");
    for v in &mesh.vertices {
        let _ = writeln!(s, "v {:?} {:?} {:?}", v.x, v.y, v.z);
    }
    for t in &mesh.triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(path, s).map_err(|e| io_err(path, e))
}

/// A closed axis-aligned box mesh centred at the origin with outward-facing triangles.
///
/// Useful as a reference solid in tests and as a stand-in geometry.
pub fn box_mesh(half_extents: Vector3<f64>) -> TriangleMesh {
    let h = half_extents;
    let vertices = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    // Each face as a quad (counter-clockwise seen from outside), split into two triangles.
    let quads: [[u32; 4]; 6] = [
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    TriangleMesh {
        vertices,
        triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_mesh_is_closed_and_outward() {
        let m = box_mesh(Vector3::new(1.0, 2.0, 3.0));
        assert!(m.is_watertight(), "{:?}", m.watertight_defect());
        assert!((m.signed_volume() - 48.0).abs() < 1e-12);
    }

    #[test]
    fn open_and_inconsistent_meshes_are_detected() {
        let mut m = box_mesh(Vector3::new(1.0, 1.0, 1.0));
        m.triangles.pop();
        assert!(matches!(
            m.watertight_defect(),
            Some(WatertightDefect::OpenEdge { .. })
        ));
        let mut m = box_mesh(Vector3::new(1.0, 1.0, 1.0));
        m.triangles[0].swap(1, 2);
        assert!(m.watertight_defect().is_some());
    }

    #[test]
    fn welding_merges_stl_style_duplicates() {
        let m = box_mesh(Vector3::new(1.0, 1.0, 1.0));
        // Expand to STL-style soup: three private vertices per triangle.
        let soup = TriangleMesh {
            vertices: m
                .triangles
                .iter()
                .flat_map(|t| t.map(|i| m.vertices[i as usize]))
                .collect(),
            triangles: (0..m.triangles.len() as u32)
                .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
                .collect(),
        };
        assert!(!soup.is_watertight());
        let w = soup.welded();
        assert_eq!(w.vertices.len(), 8);
        assert!(w.is_watertight());
    }

    #[test]
    fn obj_parses_polygons_slashes_and_negative_indices() {
        let text = "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 -2\n";
        let m = parse_obj(text, Path::new("q.obj")).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
    }

    #[test]
    fn malformed_inputs_give_errors_not_panics() {
        let p = Path::new("bad.obj");
        assert!(parse_obj("v 0 0\n", p).is_err());
        assert!(parse_obj("v 0 0 0\nf 1 2 3\n", p).is_err());
        assert!(parse_obj("v 0 0 0\nf 0 0 0\n", p).is_err());
        assert!(matches!(
            parse_obj("v 0 0 0\n", p),
            Err(MeshError::Empty { .. })
        ));
        assert!(parse_obj("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", p).is_err());
        let s = Path::new("bad.stl");
        assert!(parse_stl(b"", s).is_err());
        let mut b = vec![0u8; 84];
        b[80] = 5; // claims 5 triangles, has none
        assert!(parse_stl(&b, s).is_err());
        assert!(
            parse_stl(
                b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\n",
                s
            )
            .is_err()
        );
        let e = parse_obj("v 0 0 0\nf 1 2 x\n", p).unwrap_err().to_string();
        assert!(e.contains("bad.obj") && e.contains("line 2"), "{e}");
    }
}
