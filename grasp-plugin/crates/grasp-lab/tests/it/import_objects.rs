//! `import-objects` end to end on a small wheel made here: a millimetre, Y-up box with
//! duplicated vertices and one face missing is welded, closed, turned Z-up, scaled to its stated
//! size and placed on z = 0; a flat sheet is skipped with the reason; the manifest records
//! what was written, with the file's sha256.

use std::io::Write;
use std::path::Path;

use grasp_core::io::mesh::{box_mesh, load_mesh};
use grasp_lab::import_objects::{import_objects, load_manifest};
use grasp_priors::sha256::sha256_hex;
use nalgebra::Vector3;

fn obj_text(m: &grasp_core::io::mesh::TriangleMesh, skip_last: usize) -> String {
    // Every triangle with its own three vertices (an unwelded soup), in millimetres.
    let mut s = String::from("o soup\n");
    let keep = m.triangles.len() - skip_last;
    for t in &m.triangles[..keep] {
        for &i in t {
            let v = m.vertices[i as usize] * 1000.0;
            s.push_str(&format!("v {} {} {}\n", v.x, v.y, v.z));
        }
    }
    for k in 0..keep {
        s.push_str(&format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3));
    }
    s
}

fn write_wheel(path: &Path, files: &[(&str, String)]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, text) in files {
        zip.start_file(*name, options).unwrap();
        zip.write_all(text.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
}

#[test]
fn a_wheel_is_converted_into_placed_scaled_closed_objects_with_a_manifest() {
    let dir = std::env::temp_dir().join(format!("s2g_import_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // 20 x 60 x 40 mm with Y up: 60 mm is the height once turned Z-up.
    let brick = box_mesh(Vector3::new(0.01, 0.03, 0.02));
    let mut sheet = box_mesh(Vector3::new(0.01, 0.01, 0.01));
    sheet.triangles.truncate(2); // one face only: a sheet, not a solid
    let wheel = dir.join("toys-1.0-py3-none-any.whl");
    write_wheel(
        &wheel,
        &[
            ("toys-1.0.dist-info/LICENSE", "MIT licence text".into()),
            ("toys/brick.obj", obj_text(&brick, 2)), // top face missing: a hole
            ("toys/sheet.obj", obj_text(&sheet, 0)),
        ],
    );
    let manifest = dir.join("m.toml");
    std::fs::write(
        &manifest,
        "[package.toys]\nlicence = \"MIT\"\nlicence_file = \"toys-1.0.dist-info/LICENSE\"\n\
         [[object]]\nname = \"brick\"\nfrom = \"toys\"\npath = \"toys/brick.obj\"\nup = \"y\"\n\
         longest_edge = 0.12\n\
         [[object]]\nname = \"sheet\"\nfrom = \"toys\"\npath = \"toys/sheet.obj\"\nlongest_edge = 0.1\n",
    )
    .unwrap();
    let out = dir.join("out");
    let report = import_objects(&load_manifest(&manifest).unwrap(), &[wheel], &out).unwrap();
    assert_eq!(report.objects.len(), 1);
    assert_eq!(report.skipped.len(), 1);
    let reason = &report.skipped[0].reason;
    assert!(reason.contains("no volume"), "{reason}");
    let brick = &report.objects[0];
    assert_eq!(
        (brick.package.as_str(), brick.version.as_str()),
        ("toys", "1.0")
    );
    assert!((brick.scale_factor - 0.002).abs() < 1e-12, "60 mm → 12 cm");
    assert!(brick.repairs.iter().any(|r| r.contains("hole")));
    let written = std::fs::read(out.join("brick.obj")).unwrap();
    assert_eq!(brick.sha256, sha256_hex(&written));
    let m = load_mesh(&out.join("brick.obj")).unwrap();
    assert!(m.is_watertight() && m.signed_volume() > 0.0);
    let (mut lo, mut hi) = (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN));
    for v in &m.vertices {
        lo = lo.inf(&v.coords);
        hi = hi.sup(&v.coords);
    }
    assert!(lo.z.abs() < 1e-12 && (lo.x + hi.x).abs() < 1e-12 && (lo.y + hi.y).abs() < 1e-12);
    assert!((hi.z - 0.12).abs() < 1e-9, "Y-up turned Z-up: {hi}");
    assert!(((hi - lo).x - 0.04).abs() < 1e-9);
    let licence = std::fs::read_to_string(out.join("LICENSE-toys.txt")).unwrap();
    assert_eq!(licence, "MIT licence text");
    assert!(
        std::fs::read_to_string(out.join("README.md"))
            .unwrap()
            .contains("brick.obj")
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(json["objects"][0]["source_path"], "toys/brick.obj");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn manifests_with_sizes_outside_the_band_or_unknown_packages_are_refused() {
    let dir = std::env::temp_dir().join(format!("s2g_import_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("m.toml");
    let head = "[package.a]\nlicence = \"MIT\"\nlicence_file = \"L\"\n[[object]]\nname = \"x\"\n";
    for (body, expected) in [
        (
            "from = \"a\"\npath = \"x.obj\"\nlongest_edge = 0.5\n",
            "outside",
        ),
        (
            "from = \"b\"\npath = \"x.obj\"\nlongest_edge = 0.1\n",
            "no [package]",
        ),
        (
            "from = \"a\"\npath = \"x.obj\"\nlongest_edge = 0.1\nup = \"w\"\n",
            "up must be",
        ),
    ] {
        std::fs::write(&p, format!("{head}{body}")).unwrap();
        let e = load_manifest(&p).unwrap_err();
        assert!(e.contains(expected) && e.contains("m.toml"), "{e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
