//! Point-cloud loading and saving: PLY (ASCII and `binary_little_endian`, `x y z [nx ny nz]`)
//! and NPY (`<f4`/`<f8`, C order, shape `(N, 3)`).
//!
//! Observed clouds feed the object-clearance term of the reward, so a cloud with no points or
//! with a NaN would silently poison every particle; [`PointCloud::new`] rejects both.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Vector3};

/// Errors from reading, writing or validating a point cloud.
#[derive(Debug, thiserror::Error)]
pub enum CloudError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The cloud file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The extension is neither `.ply` nor `.npy`.
    #[error("{}: unsupported point-cloud format (expected .ply or .npy)", path.display())]
    UnsupportedFormat {
        /// The cloud file.
        path: PathBuf,
    },
    /// The content is malformed or uses an unsupported variant of the format.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The cloud file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The array does not have shape `(N, 3)`.
    #[error("{}: expected an array of shape (N, 3), got {shape}", path.display())]
    WrongShape {
        /// The cloud file.
        path: PathBuf,
        /// The shape found, as written in the header.
        shape: String,
    },
    /// The cloud has no points.
    #[error("{}: point cloud is empty", path.display())]
    Empty {
        /// The cloud file (or `<memory>`).
        path: PathBuf,
    },
    /// A coordinate or normal component is NaN or infinite.
    #[error("{}: point {index} is not finite: ({}, {}, {})", path.display(), value[0], value[1], value[2])]
    NonFinite {
        /// The cloud file (or `<memory>`).
        path: PathBuf,
        /// Index of the offending point.
        index: usize,
        /// The offending coordinates (or normal).
        value: [f64; 3],
    },
    /// Normals were given for some but not all points.
    #[error("{}: {normals} normals for {points} points", path.display())]
    NormalCount {
        /// The cloud file (or `<memory>`).
        path: PathBuf,
        /// Number of points.
        points: usize,
        /// Number of normals.
        normals: usize,
    },
}

/// A validated, non-empty point cloud with finite coordinates and optional normals.
#[derive(Debug, Clone, PartialEq)]
pub struct PointCloud {
    points: Vec<Point3<f64>>,
    normals: Option<Vec<Vector3<f64>>>,
}

impl PointCloud {
    /// Builds a cloud, rejecting an empty one, non-finite values, or a normal count mismatch.
    pub fn new(
        points: Vec<Point3<f64>>,
        normals: Option<Vec<Vector3<f64>>>,
    ) -> Result<Self, CloudError> {
        Self::new_labelled(points, normals, Path::new("<memory>"))
    }

    fn new_labelled(
        points: Vec<Point3<f64>>,
        normals: Option<Vec<Vector3<f64>>>,
        path: &Path,
    ) -> Result<Self, CloudError> {
        if points.is_empty() {
            return Err(CloudError::Empty {
                path: path.to_path_buf(),
            });
        }
        let finite = |v: [f64; 3]| v.iter().all(|x| x.is_finite());
        for (index, p) in points.iter().enumerate() {
            let value = [p.x, p.y, p.z];
            if !finite(value) {
                return Err(CloudError::NonFinite {
                    path: path.to_path_buf(),
                    index,
                    value,
                });
            }
        }
        if let Some(n) = &normals {
            if n.len() != points.len() {
                return Err(CloudError::NormalCount {
                    path: path.to_path_buf(),
                    points: points.len(),
                    normals: n.len(),
                });
            }
            for (index, v) in n.iter().enumerate() {
                let value = [v.x, v.y, v.z];
                if !finite(value) {
                    return Err(CloudError::NonFinite {
                        path: path.to_path_buf(),
                        index,
                        value,
                    });
                }
            }
        }
        Ok(Self { points, normals })
    }

    /// The points.
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// The per-point normals, if the source had them.
    pub fn normals(&self) -> Option<&[Vector3<f64>]> {
        self.normals.as_deref()
    }

    /// Number of points (never zero).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always `false`: an empty cloud cannot be constructed. Present for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Returns the cloud expressed in another frame (`pose` maps cloud coordinates to world).
    pub fn transformed(&self, pose: &Isometry3<f64>) -> PointCloud {
        PointCloud {
            points: self.points.iter().map(|p| pose * p).collect(),
            normals: self
                .normals
                .as_ref()
                .map(|n| n.iter().map(|v| pose * v).collect()),
        }
    }
}

fn perr(path: &Path, message: impl Into<String>) -> CloudError {
    CloudError::Parse {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn io_err(path: &Path, source: std::io::Error) -> CloudError {
    CloudError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Loads a PLY or NPY cloud, chosen by the file extension.
pub fn load_cloud(path: &Path) -> Result<PointCloud, CloudError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "ply" => load_ply(path),
        "npy" => load_npy(path),
        _ => Err(CloudError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

// ---------------------------------------------------------------------------------------------
// PLY

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    /// Reads one little-endian value; `None` if `b` is too short.
    fn read_le(self, b: &[u8]) -> Option<f64> {
        let b = b.get(..self.size())?;
        Some(match self {
            Self::I8 => f64::from(b[0] as i8),
            Self::U8 => f64::from(b[0]),
            Self::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
            Self::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
            Self::I32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Self::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Self::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Self::F64 => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        })
    }
}

#[derive(Debug, Clone)]
enum Property {
    Scalar { name: String, ty: Scalar },
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum PlyFormat {
    Ascii,
    BinaryLe,
}

/// Loads a PLY cloud from the `vertex` element (`x y z`, optional `nx ny nz`).
pub fn load_ply(path: &Path) -> Result<PointCloud, CloudError> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    parse_ply(&bytes, path)
}

/// Parses PLY bytes; `path` only labels errors.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<PointCloud, CloudError> {
    // The header is ASCII lines up to and including `end_header\n`.
    let marker = b"end_header";
    let end = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .ok_or_else(|| perr(path, "no `end_header` line"))?;
    let mut body_start = end + marker.len();
    // Skip the rest of the end_header line (`\r\n` or `\n`).
    while let Some(&c) = bytes.get(body_start) {
        body_start += 1;
        if c == b'\n' {
            break;
        }
    }
    let header =
        std::str::from_utf8(&bytes[..end]).map_err(|_| perr(path, "header is not ASCII"))?;
    let mut lines = header.lines();
    if lines.next().map(str::trim) != Some("ply") {
        return Err(perr(path, "missing `ply` magic line"));
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    for line in lines {
        let tok: Vec<&str> = line.split_whitespace().collect();
        match tok.as_slice() {
            ["format", "ascii", _] => format = Some(PlyFormat::Ascii),
            ["format", "binary_little_endian", _] => format = Some(PlyFormat::BinaryLe),
            ["format", other, ..] => {
                return Err(perr(path, format!("unsupported PLY format `{other}`")));
            }
            ["element", name, count] => {
                let count = count
                    .parse()
                    .map_err(|_| perr(path, format!("bad element count `{count}`")))?;
                elements.push(Element {
                    name: (*name).to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            ["property", "list", count, item, _name] => {
                let (Some(count), Some(item)) = (Scalar::parse(count), Scalar::parse(item)) else {
                    return Err(perr(path, format!("bad list property `{line}`")));
                };
                let el = elements
                    .last_mut()
                    .ok_or_else(|| perr(path, "property before any element"))?;
                el.props.push(Property::List { count, item });
            }
            ["property", ty, name] => {
                let ty = Scalar::parse(ty)
                    .ok_or_else(|| perr(path, format!("unknown property type `{ty}`")))?;
                let el = elements
                    .last_mut()
                    .ok_or_else(|| perr(path, "property before any element"))?;
                el.props.push(Property::Scalar {
                    name: (*name).to_string(),
                    ty,
                });
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            _ => return Err(perr(path, format!("unrecognised header line `{line}`"))),
        }
    }
    let format = format.ok_or_else(|| perr(path, "missing `format` line"))?;
    let vidx = elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| perr(path, "no `vertex` element"))?;
    let vertex = &elements[vidx];
    let col = |n: &str| {
        vertex
            .props
            .iter()
            .position(|p| matches!(p, Property::Scalar { name, .. } if name == n))
    };
    let (Some(ix), Some(iy), Some(iz)) = (col("x"), col("y"), col("z")) else {
        return Err(perr(path, "vertex element lacks x, y, z properties"));
    };
    let normal_cols = match (col("nx"), col("ny"), col("nz")) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        (None, None, None) => None,
        _ => return Err(perr(path, "vertex element has only some of nx, ny, nz")),
    };
    if vertex
        .props
        .iter()
        .any(|p| matches!(p, Property::List { .. }))
    {
        return Err(perr(
            path,
            "list properties in the vertex element are not supported",
        ));
    }
    let body = &bytes[body_start.min(bytes.len())..];
    // Bound allocations by what the body could possibly hold, so a lying header cannot
    // make us allocate gigabytes.
    let cap = vertex.count.min(body.len());
    let mut points = Vec::with_capacity(cap);
    let mut normals = normal_cols.map(|_| Vec::with_capacity(cap));
    let mut row = vec![0.0f64; vertex.props.len()];
    let mut push_row = |row: &[f64]| {
        points.push(Point3::new(row[ix], row[iy], row[iz]));
        if let (Some(n), Some(c)) = (normals.as_mut(), normal_cols) {
            n.push(Vector3::new(row[c[0]], row[c[1]], row[c[2]]));
        }
    };
    match format {
        PlyFormat::Ascii => {
            let text =
                std::str::from_utf8(body).map_err(|_| perr(path, "ASCII body is not UTF-8"))?;
            let mut lines = text.lines().filter(|l| !l.trim().is_empty());
            // In ASCII PLY each element instance is one line, so earlier elements are skipped
            // line by line.
            for el in &elements[..vidx] {
                for _ in 0..el.count {
                    lines
                        .next()
                        .ok_or_else(|| perr(path, format!("truncated `{}` element", el.name)))?;
                }
            }
            for i in 0..vertex.count {
                let line = lines.next().ok_or_else(|| {
                    perr(
                        path,
                        format!("expected {} vertices, found {i}", vertex.count),
                    )
                })?;
                let mut tok = line.split_whitespace();
                for slot in row.iter_mut() {
                    let t = tok
                        .next()
                        .ok_or_else(|| perr(path, format!("vertex {i}: too few values")))?;
                    *slot = parse_ply_number(t)
                        .ok_or_else(|| perr(path, format!("vertex {i}: bad number `{t}`")))?;
                }
                push_row(&row);
            }
        }
        PlyFormat::BinaryLe => {
            let mut off = 0usize;
            let short = || perr(path, "binary body is truncated");
            for el in &elements[..vidx] {
                if el.props.is_empty() {
                    // Zero bytes per instance: nothing to skip (and a huge count must not spin).
                    continue;
                }
                for _ in 0..el.count {
                    for p in &el.props {
                        match p {
                            Property::Scalar { ty, .. } => off += ty.size(),
                            Property::List { count, item } => {
                                let n = count
                                    .read_le(body.get(off..).ok_or_else(short)?)
                                    .ok_or_else(short)?;
                                if !(0.0..=1e9).contains(&n) {
                                    return Err(perr(path, "bad list length"));
                                }
                                off += count.size() + n as usize * item.size();
                            }
                        }
                    }
                    if off > body.len() {
                        return Err(short());
                    }
                }
            }
            for _ in 0..vertex.count {
                for (slot, p) in row.iter_mut().zip(&vertex.props) {
                    let Property::Scalar { ty, .. } = p else {
                        return Err(short());
                    };
                    *slot = ty
                        .read_le(body.get(off..).ok_or_else(short)?)
                        .ok_or_else(short)?;
                    off += ty.size();
                }
                push_row(&row);
            }
        }
    }
    PointCloud::new_labelled(points, normals, path)
}

fn parse_ply_number(t: &str) -> Option<f64> {
    // `f64::from_str` also accepts `nan`/`inf`, which we want to reach the finiteness check
    // so that the error says "not finite" rather than "bad number".
    t.parse::<f64>().ok()
}

/// Which PLY encoding [`save_ply`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Human-readable text, full `f64` precision.
    Ascii,
    /// `binary_little_endian` with `double` properties.
    BinaryLittleEndian,
}

/// Writes a PLY cloud with `double` `x y z` (and `nx ny nz` if the cloud has normals).
pub fn save_ply(cloud: &PointCloud, path: &Path, encoding: PlyEncoding) -> Result<(), CloudError> {
    let mut header = String::from("ply\n");
    header.push_str(match encoding {
        PlyEncoding::Ascii => "format ascii 1.0\n",
        PlyEncoding::BinaryLittleEndian => "format binary_little_endian 1.0\n",
    });
    header.push_str("comment written by steer2grasp\n");
    let _ = writeln!(header, "element vertex {}", cloud.len());
    let names: &[&str] = if cloud.normals.is_some() {
        &["x", "y", "z", "nx", "ny", "nz"]
    } else {
        &["x", "y", "z"]
    };
    for n in names {
        let _ = writeln!(header, "property double {n}");
    }
    header.push_str("end_header\n");
    let mut out = header.into_bytes();
    for (i, p) in cloud.points.iter().enumerate() {
        let mut vals = vec![p.x, p.y, p.z];
        if let Some(n) = cloud.normals.as_ref().and_then(|n| n.get(i)) {
            vals.extend_from_slice(&[n.x, n.y, n.z]);
        }
        match encoding {
            PlyEncoding::Ascii => {
                let line: Vec<String> = vals.iter().map(|v| format!("{v:?}")).collect();
                out.extend_from_slice(line.join(" ").as_bytes());
                out.push(b'\n');
            }
            PlyEncoding::BinaryLittleEndian => {
                for v in vals {
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
    }
    std::fs::write(path, out).map_err(|e| io_err(path, e))
}

// ---------------------------------------------------------------------------------------------
// NPY

/// Loads an NPY array of shape `(N, 3)` (`<f4` or `<f8`, C order) as a cloud.
pub fn load_npy(path: &Path) -> Result<PointCloud, CloudError> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    parse_npy(&bytes, path)
}

/// Parses NPY bytes; `path` only labels errors.
pub fn parse_npy(bytes: &[u8], path: &Path) -> Result<PointCloud, CloudError> {
    if bytes.get(..6) != Some(b"\x93NUMPY".as_slice()) {
        return Err(perr(path, "missing NPY magic"));
    }
    let major = *bytes
        .get(6)
        .ok_or_else(|| perr(path, "truncated NPY preamble"))?;
    let (header_len, header_start) = match major {
        1 => {
            let b = bytes
                .get(8..10)
                .ok_or_else(|| perr(path, "truncated NPY preamble"))?;
            (u16::from_le_bytes([b[0], b[1]]) as usize, 10)
        }
        2 | 3 => {
            let b = bytes
                .get(8..12)
                .ok_or_else(|| perr(path, "truncated NPY preamble"))?;
            (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize, 12)
        }
        v => return Err(perr(path, format!("unsupported NPY version {v}"))),
    };
    let header = bytes
        .get(header_start..header_start + header_len)
        .ok_or_else(|| perr(path, "truncated NPY header"))?;
    let header = std::str::from_utf8(header).map_err(|_| perr(path, "NPY header is not text"))?;
    let descr =
        dict_value(header, "descr").ok_or_else(|| perr(path, "NPY header lacks 'descr'"))?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    let width = match descr {
        "<f8" | "float64" => 8,
        "<f4" | "float32" => 4,
        other => {
            return Err(perr(
                path,
                format!("unsupported dtype `{other}` (expected little-endian float32/float64)"),
            ));
        }
    };
    let fortran = dict_value(header, "fortran_order")
        .ok_or_else(|| perr(path, "NPY header lacks 'fortran_order'"))?;
    if fortran != "False" {
        return Err(perr(
            path,
            "Fortran-ordered arrays are not supported (save with C order)",
        ));
    }
    let shape_text =
        dict_value(header, "shape").ok_or_else(|| perr(path, "NPY header lacks 'shape'"))?;
    let dims: Vec<usize> = shape_text
        .trim_start_matches('(')
        .trim_end_matches(')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| perr(path, format!("bad shape `{shape_text}`")))?;
    let n = match dims.as_slice() {
        [n, 3] => *n,
        _ => {
            return Err(CloudError::WrongShape {
                path: path.to_path_buf(),
                shape: shape_text.to_string(),
            });
        }
    };
    let data = &bytes[(header_start + header_len).min(bytes.len())..];
    let needed = n
        .checked_mul(3 * width)
        .ok_or_else(|| perr(path, "shape too large"))?;
    if data.len() < needed {
        return Err(perr(
            path,
            format!("data has {} bytes, shape needs {needed}", data.len()),
        ));
    }
    let read = |i: usize| -> f64 {
        let b = &data[i * width..(i + 1) * width];
        if width == 8 {
            f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]])
        } else {
            f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        }
    };
    let points = (0..n)
        .map(|i| Point3::new(read(3 * i), read(3 * i + 1), read(3 * i + 2)))
        .collect();
    PointCloud::new_labelled(points, None, path)
}

/// Extracts the raw text of `'key': value` from a Python dict literal (the NPY header).
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let pat_single = format!("'{key}'");
    let pat_double = format!("\"{key}\"");
    let at = header
        .find(&pat_single)
        .or_else(|| header.find(&pat_double))?;
    let rest = header[at + key.len() + 2..]
        .trim_start()
        .strip_prefix(':')?
        .trim_start();
    let end = if rest.starts_with('(') {
        rest.find(')')? + 1
    } else if let Some(stripped) = rest.strip_prefix('\'') {
        stripped.find('\'')? + 2
    } else {
        rest.find([',', '}']).unwrap_or(rest.len())
    };
    Some(rest[..end].trim())
}

/// Writes the points (not normals) as an NPY v1.0 `<f8` array of shape `(N, 3)`.
pub fn save_npy(cloud: &PointCloud, path: &Path) -> Result<(), CloudError> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, 3), }}",
        cloud.len()
    );
    // Pad so that the data starts on a 64-byte boundary, as numpy does.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 24 * cloud.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for p in &cloud.points {
        for v in [p.x, p.y, p.z] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(path, out).map_err(|e| io_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(descr: &str, fortran: &str, shape: &str, data: &[u8]) -> Vec<u8> {
        let h = format!("{{'descr': '{descr}', 'fortran_order': {fortran}, 'shape': {shape}, }}\n");
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(h.len() as u16).to_le_bytes());
        out.extend_from_slice(h.as_bytes());
        out.extend_from_slice(data);
        out
    }

    #[test]
    fn npy_float32_is_read() {
        let data: Vec<u8> = [1.0f32, 2.0, 3.0, -4.5, 0.25, 8.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let c = parse_npy(&npy("<f4", "False", "(2, 3)", &data), Path::new("a.npy")).unwrap();
        assert_eq!(c.points()[1], Point3::new(-4.5, 0.25, 8.0));
    }

    #[test]
    fn npy_bad_inputs_are_rejected() {
        let p = Path::new("a.npy");
        let d = vec![0u8; 48];
        assert!(matches!(
            parse_npy(&npy("<f8", "False", "(2, 2)", &d), p),
            Err(CloudError::WrongShape { .. })
        ));
        assert!(matches!(
            parse_npy(&npy("<f8", "False", "(6,)", &d), p),
            Err(CloudError::WrongShape { .. })
        ));
        assert!(matches!(
            parse_npy(&npy("<f8", "False", "(0, 3)", &d), p),
            Err(CloudError::Empty { .. })
        ));
        assert!(parse_npy(&npy(">f8", "False", "(2, 3)", &d), p).is_err());
        assert!(parse_npy(&npy("<i8", "False", "(2, 3)", &d), p).is_err());
        assert!(parse_npy(&npy("<f8", "True", "(2, 3)", &d), p).is_err());
        assert!(parse_npy(&npy("<f8", "False", "(3, 3)", &d), p).is_err()); // truncated data
        assert!(parse_npy(b"\x93NUMPY", p).is_err());
        let nan: Vec<u8> = [0.0f64, f64::NAN, 0.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        assert!(matches!(
            parse_npy(&npy("<f8", "False", "(1, 3)", &nan), p),
            Err(CloudError::NonFinite { index: 0, .. })
        ));
    }

    #[test]
    fn ply_skips_preceding_elements_and_extra_properties() {
        let text = "ply\nformat ascii 1.0\nelement camera 1\nproperty float fx\nelement vertex 2\n\
                    property float x\nproperty float y\nproperty float z\nproperty uchar red\n\
                    element face 0\nproperty list uchar int vertex_indices\nend_header\n\
                    500\n1 2 3 255\n4 5 6 0\n";
        let c = parse_ply(text.as_bytes(), Path::new("a.ply")).unwrap();
        assert_eq!(
            c.points(),
            &[Point3::new(1.0, 2.0, 3.0), Point3::new(4.0, 5.0, 6.0)]
        );
        assert!(c.normals().is_none());
    }

    #[test]
    fn ply_huge_empty_element_does_not_spin() {
        let text = "ply\nformat binary_little_endian 1.0\nelement junk 18446744073709551615\n\
                    element vertex 1\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
        let mut b = text.as_bytes().to_vec();
        for v in [1.0f64, 2.0, 3.0] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(
            parse_ply(&b, Path::new("j.ply")).unwrap().points(),
            &[Point3::new(1.0, 2.0, 3.0)]
        );
        let huge = "ply\nformat binary_little_endian 1.0\nelement junk 18446744073709551615\nproperty uchar a\n\
                    element vertex 1\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
        assert!(parse_ply(huge.as_bytes(), Path::new("j.ply")).is_err());
    }

    #[test]
    fn ply_bad_inputs_are_rejected() {
        let p = Path::new("a.ply");
        let head = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        assert!(parse_ply(format!("{head}1 2\n").as_bytes(), p).is_err());
        assert!(parse_ply(head.as_bytes(), p).is_err());
        assert!(matches!(
            parse_ply(format!("{head}1 nan 2\n").as_bytes(), p),
            Err(CloudError::NonFinite { .. })
        ));
        let empty = head.replace("vertex 1", "vertex 0");
        assert!(matches!(
            parse_ply(empty.as_bytes(), p),
            Err(CloudError::Empty { .. })
        ));
        let be = head.replace("ascii", "binary_big_endian");
        assert!(parse_ply(be.as_bytes(), p).is_err());
        let bin = head.replace("ascii", "binary_little_endian");
        assert!(parse_ply(format!("{bin}\x00\x00").as_bytes(), p).is_err()); // truncated
        assert!(parse_ply(b"not a ply", p).is_err());
    }
}
