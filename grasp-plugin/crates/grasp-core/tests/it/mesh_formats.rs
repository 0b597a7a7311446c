//! PLY and glTF/GLB meshes (round trips through writers of these tests or of the crate), the OBJ
//! features real files use, and bad inputs of each format: errors naming the file, no panics.

use std::path::{Path, PathBuf};

use grasp_core::io::mesh::{self, MeshError, TriangleMesh, box_mesh};
use grasp_core::io::mesh_gltf::parse_gltf_mesh;
use grasp_core::io::mesh_ply::{PlyMeshEncoding, parse_ply_mesh, save_ply_mesh};
use nalgebra::{Point3, Vector3};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("s2g-mesh-formats-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A closed box whose coordinates need `f64` (PLY is written in doubles).
fn odd_box() -> TriangleMesh {
    let mut m = box_mesh(Vector3::new(0.1, 0.2, 0.3));
    for v in &mut m.vertices {
        v.x += 1.0 / 3.0;
    }
    m
}

#[test]
fn ply_round_trips_exactly_in_ascii_and_binary() {
    let m = odd_box();
    for (name, enc) in [
        ("a.ply", PlyMeshEncoding::Ascii),
        ("b.ply", PlyMeshEncoding::BinaryLittleEndian),
    ] {
        let p = tmp(name);
        save_ply_mesh(&m, &p, enc).unwrap();
        let back = mesh::load_mesh(&p).unwrap();
        assert_eq!(back, m, "{name}");
        assert!(back.is_watertight());
    }
}

#[test]
fn ply_reads_float_vertices_quads_and_extra_properties() {
    let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
                property float z\nproperty uchar red\nelement face 1\n\
                property list uchar int vertex_index\nend_header\n\
                0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n4 0 1 2 3\n";
    let m = parse_ply_mesh(text.as_bytes(), Path::new("quad.ply")).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.vertices[2], Point3::new(1.0, 1.0, 0.0));
}

#[test]
fn bad_ply_files_are_errors_naming_the_file() {
    let p = tmp("good.ply");
    save_ply_mesh(&odd_box(), &p, PlyMeshEncoding::BinaryLittleEndian).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n\
                  property double y\nproperty double z\n";
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated", bytes[..bytes.len() - 7].to_vec()),
        ("empty", Vec::new()),
        (
            "no faces",
            format!("{header}end_header\n0 0 0\n1 0 0\n0 1 0\n").into_bytes(),
        ),
        (
            "two-vertex face",
            format!(
                "{header}element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                 0 0 0\n1 0 0\n0 1 0\n2 0 1\n"
            )
            .into_bytes(),
        ),
        (
            "index out of range",
            format!(
                "{header}element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                 0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"
            )
            .into_bytes(),
        ),
        (
            "NaN vertex",
            format!(
                "{header}element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                 nan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
            )
            .into_bytes(),
        ),
    ];
    for (what, b) in cases {
        let e = parse_ply_mesh(&b, Path::new("bad.ply"));
        let msg = e.expect_err(what).to_string();
        assert!(msg.contains("bad.ply"), "{what}: {msg}");
    }
}

/// A minimal GLB writer: one node (with `translation`) instancing one indexed triangle mesh.
fn glb(m: &TriangleMesh, translation: [f64; 3], mode: u32) -> Vec<u8> {
    let mut bin = Vec::new();
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for v in &m.vertices {
        for k in 0..3 {
            let c = v[k] as f32;
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let positions_len = bin.len();
    for t in &m.triangles {
        for k in t {
            bin.extend_from_slice(&k.to_le_bytes());
        }
    }
    let indices_len = bin.len() - positions_len;
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": translation}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": mode}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": m.vertices.len(), "type": "VEC3",
             "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5125, "count": 3 * m.triangles.len(), "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": positions_len},
            {"buffer": 0, "byteOffset": positions_len, "byteLength": indices_len}
        ],
        "buffers": [{"byteLength": bin.len()}]
    });
    let mut json = serde_json::to_vec(&json).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

#[test]
fn glb_round_trips_with_the_node_transform_applied() {
    let m = box_mesh(Vector3::new(0.5, 0.25, 1.0));
    let p = tmp("box.glb");
    std::fs::write(&p, glb(&m, [0.0, 0.0, 2.0], 4)).unwrap();
    let back = mesh::load_mesh(&p).unwrap();
    assert_eq!(back.triangles, m.triangles);
    for (a, b) in back.vertices.iter().zip(&m.vertices) {
        assert_eq!(*a, b + Vector3::new(0.0, 0.0, 2.0));
    }
    assert!(back.is_watertight());
}

#[test]
fn gltf_json_with_a_base64_buffer_loads() {
    // One triangle: three f32 positions (36 bytes), no indices.
    let mut bin = Vec::new();
    for c in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut b64 = String::new();
    for chunk in bin.chunks(3) {
        let n = chunk.len();
        let v = (u32::from(chunk[0]) << 16)
            | (u32::from(*chunk.get(1).unwrap_or(&0)) << 8)
            | u32::from(*chunk.get(2).unwrap_or(&0));
        for k in 0..4 {
            b64.push(if k <= n {
                ALPHABET[((v >> (18 - 6 * k)) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": format!("data:application/octet-stream;base64,{b64}")}]
    });
    let m = parse_gltf_mesh(json.to_string().as_bytes(), Path::new("tri.gltf"), None).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.vertices[1], Point3::new(1.0, 0.0, 0.0));
}

#[test]
fn bad_glb_files_are_errors_naming_the_file() {
    let m = box_mesh(Vector3::new(0.5, 0.5, 0.5));
    let good = glb(&m, [0.0; 3], 4);
    let mut nan = m.clone();
    nan.vertices[3].y = f64::NAN;
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated", good[..good.len() - 40].to_vec()),
        ("header only", good[..12].to_vec()),
        ("not glTF", b"hello world, not a mesh".to_vec()),
        ("points only, no triangles", glb(&m, [0.0; 3], 0)),
        ("NaN vertex", glb(&nan, [0.0; 3], 4)),
    ];
    for (what, b) in cases {
        let e = parse_gltf_mesh(&b, Path::new("bad.glb"), None);
        let msg = e.expect_err(what).to_string();
        assert!(msg.contains("bad.glb"), "{what}: {msg}");
    }
    let empty = parse_gltf_mesh(&glb(&m, [0.0; 3], 0), Path::new("bad.glb"), None);
    assert!(matches!(empty, Err(MeshError::Empty { .. })));
}

#[test]
fn obj_reads_groups_texture_normal_indices_polygons_and_negative_indices() {
    // Two objects (`o`, `g`), `v/vt/vn` and `v//vn` faces, a quad, a pentagon and a face with
    // negative (relative) indices, as exported by Blender-like tools.
    let text = "mtllib x.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\n\
                vt 1 1\nvn 0 0 1\ng part\nusemtl m\ns off\nf 1/1/1 2/2/1 3/3/1 4/1/1\n\
                o second\nv 0 0 1\nv 1 0 1\nv 2 1 1\nv 1 2 1\nv 0 1 1\nf -5//1 -4//1 -3//1 -2//1 -1//1\n\
                f -3/1 -2/2 -1/3\n";
    let m = mesh::parse_obj(text, Path::new("groups.obj")).unwrap();
    assert_eq!(m.vertices.len(), 9);
    assert_eq!(
        m.triangles,
        vec![
            [0, 1, 2],
            [0, 2, 3],
            [4, 5, 6],
            [4, 6, 7],
            [4, 7, 8],
            [6, 7, 8]
        ]
    );
}

#[test]
fn load_mesh_dispatches_every_extension_case_insensitively() {
    let m = box_mesh(Vector3::new(0.5, 0.5, 0.5));
    let p = tmp("UPPER.GLB");
    std::fs::write(&p, glb(&m, [0.0; 3], 4)).unwrap();
    assert_eq!(mesh::load_mesh(&p).unwrap().triangles.len(), 12);
    let p = tmp("UPPER.PLY");
    save_ply_mesh(&m, &p, PlyMeshEncoding::Ascii).unwrap();
    assert_eq!(mesh::load_mesh(&p).unwrap(), m);
    for name in ["a.stl", "a.obj", "a.ply", "a.glb", "a.gltf", "A.Obj"] {
        assert!(mesh::is_mesh_file(Path::new(name)), "{name}");
    }
    assert!(!mesh::is_mesh_file(Path::new("a.dae")));
    assert!(!mesh::is_mesh_file(Path::new("README")));
}
