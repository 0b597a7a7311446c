//! Write-then-read round trips for STL, OBJ, PLY and NPY (identical data back).

use std::path::PathBuf;

use grasp_core::io::cloud::{self, PlyEncoding};
use grasp_core::io::mesh::{self, TriangleMesh, box_mesh};
use grasp_core::scene::{CloudError, MeshError, PointCloud};
use nalgebra::{Point3, Vector3};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("s2g-scene-io-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A mesh whose coordinates are not representable in f32, to catch precision loss.
fn awkward_mesh() -> TriangleMesh {
    let mut m = box_mesh(Vector3::new(0.1, 0.2, 0.3));
    for (i, v) in m.vertices.iter_mut().enumerate() {
        v.x += 1e-9 * i as f64;
        v.z *= std::f64::consts::PI;
    }
    m
}

/// Triangle soup as STL stores it: the vertex positions of each triangle, in order.
fn soup(m: &TriangleMesh) -> Vec<[Point3<f64>; 3]> {
    m.triangles
        .iter()
        .map(|t| t.map(|i| m.vertices[i as usize]))
        .collect()
}

#[test]
fn obj_round_trip_is_exact() {
    let m = awkward_mesh();
    let p = tmp("m.obj");
    mesh::save_obj(&m, &p).unwrap();
    assert_eq!(mesh::load_obj(&p).unwrap(), m);
    assert_eq!(mesh::load_mesh(&p).unwrap(), m);
}

#[test]
fn ascii_stl_round_trip_is_exact() {
    let m = awkward_mesh();
    let p = tmp("m_ascii.stl");
    mesh::save_stl_ascii(&m, &p).unwrap();
    let back = mesh::load_stl(&p).unwrap();
    assert_eq!(soup(&back), soup(&m));
    assert_eq!(back.welded().vertices.len(), 8);
}

#[test]
fn binary_stl_round_trip_is_exact_for_f32_values_and_rounds_others() {
    // Values exactly representable in f32 come back identical.
    let m = box_mesh(Vector3::new(0.5, 0.25, 1.5));
    let p = tmp("m_bin.stl");
    mesh::save_stl_binary(&m, &p).unwrap();
    let back = mesh::load_stl(&p).unwrap();
    assert_eq!(soup(&back), soup(&m));
    assert_eq!(std::fs::metadata(&p).unwrap().len(), 84 + 50 * 12);
    // Other values come back rounded to f32, not garbled.
    let m = awkward_mesh();
    mesh::save_stl_binary(&m, &p).unwrap();
    let back = mesh::load_stl(&p).unwrap();
    for (a, b) in soup(&back).iter().zip(soup(&m)) {
        for k in 0..3 {
            assert_eq!(a[k], b[k].map(|c| f64::from(c as f32)));
        }
    }
}

#[test]
fn binary_stl_whose_header_starts_with_solid_is_read_as_binary() {
    let m = box_mesh(Vector3::new(0.5, 0.5, 0.5));
    let p = tmp("solid_header.stl");
    mesh::save_stl_binary(&m, &p).unwrap();
    let mut bytes = std::fs::read(&p).unwrap();
    bytes[..5].copy_from_slice(b"solid");
    std::fs::write(&p, &bytes).unwrap();
    assert_eq!(soup(&mesh::load_stl(&p).unwrap()), soup(&m));
}

#[test]
fn mesh_errors_name_the_file() {
    let p = tmp("nope.obj");
    let e = mesh::load_mesh(&p).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }) && e.to_string().contains("nope.obj"));
    assert!(matches!(
        mesh::load_mesh(&tmp("x.dae")),
        Err(MeshError::UnsupportedFormat { .. })
    ));
}

fn cloud(with_normals: bool) -> PointCloud {
    let pts: Vec<_> = (0..257)
        .map(|i| {
            let t = i as f64 * 0.1;
            Point3::new(t.sin() * std::f64::consts::E, t.cos() / 3.0, 1e-7 * t - 0.5)
        })
        .collect();
    let normals = with_normals.then(|| pts.iter().map(|p| p.coords.normalize()).collect());
    PointCloud::new(pts, normals).unwrap()
}

#[test]
fn ply_round_trips_are_exact() {
    for normals in [false, true] {
        for (enc, name) in [
            (PlyEncoding::Ascii, "a"),
            (PlyEncoding::BinaryLittleEndian, "b"),
        ] {
            let c = cloud(normals);
            let p = tmp(&format!("c_{name}_{normals}.ply"));
            cloud::save_ply(&c, &p, enc).unwrap();
            assert_eq!(cloud::load_ply(&p).unwrap(), c, "{enc:?} normals={normals}");
            assert_eq!(cloud::load_cloud(&p).unwrap(), c);
        }
    }
}

#[test]
fn binary_ply_with_float_properties_and_a_face_element_first() {
    // Build by hand: a `face` element (with a list property) precedes the float32 vertices.
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement face 2\nproperty list uchar int vertex_indices\n\
element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nend_header\n"
        .to_vec();
    for face in [[0i32, 1, 0], [1, 0, 1]] {
        b.push(3);
        for i in face {
            b.extend_from_slice(&i.to_le_bytes());
        }
    }
    for (p, red) in [([1.5f32, -2.0, 0.25], 7u8), ([3.0, 4.0, 5.0], 9)] {
        for v in p {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.push(red);
    }
    let c = cloud::parse_ply(&b, std::path::Path::new("hand.ply")).unwrap();
    assert_eq!(
        c.points(),
        &[Point3::new(1.5, -2.0, 0.25), Point3::new(3.0, 4.0, 5.0)]
    );
}

#[test]
fn npy_round_trip_is_exact_and_aligned() {
    let c = cloud(false);
    let p = tmp("c.npy");
    cloud::save_npy(&c, &p).unwrap();
    assert_eq!(cloud::load_npy(&p).unwrap(), c);
    assert_eq!(cloud::load_cloud(&p).unwrap(), c);
    let bytes = std::fs::read(&p).unwrap();
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!(
        (10 + header_len) % 64,
        0,
        "numpy expects 64-byte aligned data"
    );
    assert_eq!(bytes.len(), 10 + header_len + 257 * 24);
}

#[test]
fn cloud_constructor_rejects_bad_data() {
    assert!(matches!(
        PointCloud::new(vec![], None),
        Err(CloudError::Empty { .. })
    ));
    assert!(matches!(
        PointCloud::new(vec![Point3::new(0.0, f64::INFINITY, 0.0)], None),
        Err(CloudError::NonFinite { index: 0, .. })
    ));
    assert!(matches!(
        PointCloud::new(vec![Point3::origin()], Some(vec![])),
        Err(CloudError::NormalCount { .. })
    ));
    assert!(matches!(
        PointCloud::new(
            vec![Point3::origin()],
            Some(vec![Vector3::new(f64::NAN, 0.0, 0.0)])
        ),
        Err(CloudError::NonFinite { .. })
    ));
}

/// Byte-level mutations of valid files must give `Ok` or `Err`, never a panic or a hang.
#[test]
fn mutated_files_never_panic() {
    let mut state = 0x9e3779b97f4a7c15u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mesh = box_mesh(Vector3::new(0.5, 0.25, 1.5));
    let c = cloud(true);
    let (stl_b, stl_a, obj, ply_a, ply_b, npy) = (
        tmp("f.stl"),
        tmp("fa.stl"),
        tmp("f.obj"),
        tmp("fa.ply"),
        tmp("fb.ply"),
        tmp("f.npy"),
    );
    mesh::save_stl_binary(&mesh, &stl_b).unwrap();
    mesh::save_stl_ascii(&mesh, &stl_a).unwrap();
    mesh::save_obj(&mesh, &obj).unwrap();
    cloud::save_ply(&c, &ply_a, PlyEncoding::Ascii).unwrap();
    cloud::save_ply(&c, &ply_b, PlyEncoding::BinaryLittleEndian).unwrap();
    cloud::save_npy(&c, &npy).unwrap();
    let originals: Vec<(Vec<u8>, &str)> = [
        (&stl_b, "stl"),
        (&stl_a, "stl"),
        (&obj, "obj"),
        (&ply_a, "ply"),
        (&ply_b, "ply"),
        (&npy, "npy"),
    ]
    .into_iter()
    .map(|(p, e)| (std::fs::read(p).unwrap(), e))
    .collect();
    let label = std::path::Path::new("fuzz");
    for (orig, ext) in &originals {
        for _ in 0..300 {
            let mut b = orig.clone();
            match rnd() % 3 {
                0 => {
                    let n = (rnd() % 8 + 1) as usize;
                    for _ in 0..n {
                        let i = (rnd() as usize) % b.len();
                        b[i] = rnd() as u8;
                    }
                }
                1 => b.truncate((rnd() as usize) % b.len()),
                _ => {
                    // Overwrite a header-ish region, where counts and types live.
                    let i = (rnd() as usize) % b.len().min(200);
                    b[i] = b"0123456789 -\n"[(rnd() % 13) as usize];
                }
            }
            match *ext {
                "stl" => drop(mesh::parse_stl(&b, label)),
                "obj" => drop(mesh::parse_obj(&String::from_utf8_lossy(&b), label)),
                "ply" => drop(cloud::parse_ply(&b, label)),
                _ => drop(cloud::parse_npy(&b, label)),
            }
        }
    }
}
