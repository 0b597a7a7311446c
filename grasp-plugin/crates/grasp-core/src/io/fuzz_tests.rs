//! Property tests of every parser of `grasp-core` on arbitrary and on mutated input: STL (binary
//! and ASCII), OBJ, PLY, NPY, the cloud loader's format choice (`.pcd` has no reader and must be
//! refused by name), scene TOML and JSON, URDF, collision-sphere TOML, dataset files and run
//! fingerprints. Each must return an error or a value, never panic, and each case must finish
//! in under a second (checked per case; a hang would stop the whole test, which CI's time limit
//! catches). Mutations start from the shipped files so that they get past the syntax checks into
//! validation.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;

use super::cloud::{load_cloud, parse_npy, parse_ply};
use super::mesh::{parse_obj, parse_stl};
use crate::grasp::dataset::ObjectDataset;
use crate::robot::Robot;
use crate::robot::builtin::{PANDA_SPHERES, PANDA_URDF};
use crate::robot::spheres::SphereFile;
use crate::scene::Scene;

const SCENE_TOML: &str = include_str!("../../../../scenes/single_shelf_top.toml");
const LIMIT: Duration = Duration::from_secs(1);

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 96,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// `text` with the bytes at the given positions replaced by characters that make numbers huge,
/// negative, non-finite or malformed, or break the structure.
fn mutate(text: &str, edits: &[(usize, u8)]) -> String {
    const ALPHABET: &[u8] = b"0123456789e-+.9,[]{}\"=\n x";
    let mut bytes = text.as_bytes().to_vec();
    for &(pos, pick) in edits {
        let i = pos % bytes.len().max(1);
        if i < bytes.len() {
            bytes[i] = ALPHABET[pick as usize % ALPHABET.len()];
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn timed<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    let start = Instant::now();
    let out = f();
    let took = start.elapsed();
    prop_assert!(took < LIMIT, "{what} took {took:?}");
    Ok(out)
}

/// A small valid binary STL (one triangle) as a base for mutations.
fn stl_triangle() -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&1u32.to_le_bytes());
    for v in [
        0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
    ] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&[0, 0]);
    b
}

/// A small valid NPY (2 × 3 little-endian f64) as a base for mutations.
fn npy_points() -> Vec<u8> {
    let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";
    let mut h = header.to_string();
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    for v in [0.0f64, 0.1, 0.2, 0.3, 0.4, 0.5] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

const PLY_ASCII: &str = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n\
property float y\nproperty float z\nend_header\n0 0 0\n0.1 0.2 0.3\n";

const OBJ_TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

const DATASET: &str =
    r#"{"format_version": 1, "object": {"id": "x", "spec": null}, "grasps": [], "pairs": []}"#;

fn edits() -> impl Strategy<Value = Vec<(usize, u8)>> {
    prop::collection::vec((any::<usize>(), any::<u8>()), 1..6)
}

fn write_tmp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!(
        "s2g-fuzz-{}-{:?}-{name}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::write(&p, bytes).unwrap();
    p
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn meshes_from_arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        let p = Path::new("fuzz.stl");
        timed("stl", || parse_stl(&bytes, p).map(|_| ()).ok())?;
        let text = String::from_utf8_lossy(&bytes);
        timed("obj", || parse_obj(&text, Path::new("fuzz.obj")).map(|_| ()).ok())?;
        // An ASCII STL header in front of arbitrary text.
        let ascii = format!("solid x\n{text}");
        timed("ascii stl", || parse_stl(ascii.as_bytes(), p).map(|_| ()).ok())?;
    }

    #[test]
    fn mutated_meshes_never_panic(e in edits(), cut in any::<usize>()) {
        let mut stl = stl_triangle();
        for &(pos, v) in &e {
            let i = pos % stl.len();
            stl[i] = v;
        }
        stl.truncate(cut % (stl.len() + 1) + 1);
        timed("stl", || parse_stl(&stl, Path::new("m.stl")).map(|_| ()).ok())?;
        let obj = mutate(OBJ_TRIANGLE, &e);
        timed("obj", || parse_obj(&obj, Path::new("m.obj")).map(|_| ()).ok())?;
    }

    #[test]
    fn clouds_from_arbitrary_and_mutated_bytes_never_panic(
        bytes in prop::collection::vec(any::<u8>(), 0..1024),
        e in edits(),
    ) {
        timed("ply", || parse_ply(&bytes, Path::new("f.ply")).map(|_| ()).ok())?;
        timed("npy", || parse_npy(&bytes, Path::new("f.npy")).map(|_| ()).ok())?;
        let ply = mutate(PLY_ASCII, &e);
        timed("ply", || parse_ply(ply.as_bytes(), Path::new("m.ply")).map(|_| ()).ok())?;
        let mut npy = npy_points();
        for &(pos, v) in &e {
            let i = pos % npy.len();
            npy[i] = v;
        }
        timed("npy", || parse_npy(&npy, Path::new("m.npy")).map(|_| ()).ok())?;
    }

    #[test]
    fn scenes_from_arbitrary_and_mutated_text_never_panic(text in ".{0,400}", e in edits()) {
        timed("toml", || Scene::from_toml_str(&text, "f.toml", None).map(|_| ()).ok())?;
        timed("json", || Scene::from_json_str(&text, "f.json", None).map(|_| ()).ok())?;
        let mutated = mutate(SCENE_TOML, &e);
        timed("mutated toml", || Scene::from_toml_str(&mutated, "m.toml", None).map(|_| ()).ok())?;
    }

    #[test]
    fn robots_from_arbitrary_and_mutated_text_never_panic(text in ".{0,400}", e in edits()) {
        timed("urdf", || Robot::from_urdf_str(&text, "f.urdf", "a", "b").map(|_| ()).ok())?;
        let urdf = mutate(PANDA_URDF, &e);
        timed("mutated urdf", || {
            Robot::from_urdf_str(&urdf, "m.urdf", "panda_link0", "panda_link8").map(|_| ()).ok()
        })?;
        let spheres = mutate(PANDA_SPHERES, &e);
        timed("spheres", || SphereFile::parse(&spheres, "m.toml").map(|_| ()).ok())?;
    }

    #[test]
    fn dataset_files_and_fingerprints_never_panic(text in ".{0,300}", e in edits()) {
        for (name, body) in [("a.json", text.clone()), ("m.json", mutate(DATASET, &e))] {
            let path = write_tmp(name, body.as_bytes());
            timed("dataset", || ObjectDataset::load(&path).map(|_| ()).ok())?;
            std::fs::remove_file(&path).ok();
        }
        let dir = write_tmp("fingerprint-dir", b"");
        std::fs::remove_file(&dir).ok();
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(super::run_folder::INPUTS_FILE), &text).unwrap();
        timed("inputs.json", || super::run_folder::Inputs::load(&dir).map(|_| ()).ok())?;
        std::fs::remove_dir_all(&dir).ok();
    }
}

#[test]
fn a_pcd_cloud_is_refused_as_an_unsupported_format() {
    let path = write_tmp("cloud.pcd", b"VERSION .7\nFIELDS x y z\n");
    let e = load_cloud(&path).unwrap_err().to_string();
    assert!(e.contains("cloud.pcd"), "{e}");
    std::fs::remove_file(&path).ok();
}
