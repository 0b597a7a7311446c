//! Surface point clouds: points on the surface, outward unit normals, area weighting, noise,
//! partial views with occlusion, determinism, and user meshes.

use std::path::PathBuf;

use grasp_core::io::mesh::{self, TriangleMesh};
use grasp_core::object::*;
use grasp_core::scene::Obstacle;
use nalgebra::{Isometry3, Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("s2g-object-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Independent oracle: parry's signed distance to the mesh (negative inside).
fn oracle(mesh: &TriangleMesh) -> Obstacle {
    Obstacle::new_mesh("o", mesh, Isometry3::identity()).unwrap()
}

fn all_kinds(seed: u64) -> Vec<ObjectSpec> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut v: Vec<_> = SingleArmKind::ALL
        .iter()
        .map(|k| random_single_arm(Some(*k), &mut rng))
        .collect();
    v.extend(
        DualArmKind::ALL
            .iter()
            .map(|k| random_dual_arm(Some(*k), &mut rng)),
    );
    v
}

#[test]
fn points_lie_on_the_surface_with_outward_unit_normals() {
    for seed in 0..3 {
        for spec in all_kinds(seed) {
            let o = Object::from_spec(&spec, DEFAULT_DENSITY).unwrap();
            let sd = oracle(o.mesh());
            let cloud = o
                .sample_surface(&SampleOptions::new(400), &mut StdRng::seed_from_u64(seed))
                .unwrap();
            let normals = cloud.normals().unwrap();
            for (p, n) in cloud.points().iter().zip(normals) {
                let d = sd.signed_distance(p);
                assert!(
                    d.abs() < 1e-9,
                    "{}: {p} is {d} from the surface",
                    spec.kind()
                );
                assert!((n.norm() - 1.0).abs() < 1e-12);
                // Outward: a step along the normal leaves the solid, a step against enters it.
                // (1e-8 keeps clear of the mug's handle/wall contact line; see MugParams.)
                let out = sd.signed_distance(&(p + 1e-8 * n));
                let inn = sd.signed_distance(&(p - 1e-8 * n));
                assert!(
                    out > 0.0 && inn < 0.0,
                    "{}: {p} n {n}: {out} {inn}",
                    spec.kind()
                );
            }
        }
    }
}

/// Which face of an axis-aligned box a normal belongs to: 0..6 = -x, +x, -y, +y, -z, +z.
fn face(n: &Vector3<f64>) -> usize {
    let axis = n.iamax();
    2 * axis + usize::from(n[axis] > 0.0)
}

#[test]
fn counts_per_face_follow_the_area_fractions() {
    let size = [0.2, 0.1, 0.05];
    let o = Object::from_spec(&ObjectSpec::Box(BoxParams { size }), 1.0).unwrap();
    let n = 40_000;
    let cloud = o
        .sample_surface(&SampleOptions::new(n), &mut StdRng::seed_from_u64(9))
        .unwrap();
    let mut counts = [0usize; 6];
    for nrm in cloud.normals().unwrap() {
        counts[face(nrm)] += 1;
    }
    let areas = [size[1] * size[2], size[0] * size[2], size[0] * size[1]];
    let total = 2.0 * areas.iter().sum::<f64>();
    for (f, &c) in counts.iter().enumerate() {
        let p = areas[f / 2] / total;
        let mean = n as f64 * p;
        // Each count is Binomial(n, p); 5 standard deviations gives a false alarm rate < 1e-6.
        let tol = 5.0 * (n as f64 * p * (1.0 - p)).sqrt();
        assert!(
            (c as f64 - mean).abs() < tol,
            "face {f}: {c} vs {mean} ± {tol}"
        );
    }
}

#[test]
fn noise_has_the_requested_sigma() {
    let o = Object::from_spec(
        &ObjectSpec::Box(BoxParams {
            size: [1.0, 1.0, 1.0],
        }),
        1.0,
    )
    .unwrap();
    let sd = oracle(o.mesh());
    let sigma = 1e-3;
    let n = 20_000;
    let cloud = o
        .sample_surface(
            &SampleOptions::new(n).with_noise(sigma),
            &mut StdRng::seed_from_u64(4),
        )
        .unwrap();
    let d: Vec<f64> = cloud
        .points()
        .iter()
        .map(|p| sd.signed_distance(p))
        .collect();
    let mean = d.iter().sum::<f64>() / n as f64;
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    // Away from edges the signed distance is the normal component of the noise, N(0, σ²).
    assert!(mean.abs() < 5.0 * sigma / (n as f64).sqrt(), "{mean}");
    assert!((rms / sigma - 1.0).abs() < 0.05, "{rms}");
}

#[test]
fn same_seed_same_cloud() {
    for spec in all_kinds(1) {
        let o = Object::from_spec(&spec, 1.0).unwrap();
        let opts = SampleOptions::new(300).with_noise(0.002);
        let a = o
            .sample_surface(&opts, &mut StdRng::seed_from_u64(5))
            .unwrap();
        let b = o
            .sample_surface(&opts, &mut StdRng::seed_from_u64(5))
            .unwrap();
        let c = o
            .sample_surface(&opts, &mut StdRng::seed_from_u64(6))
            .unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        let cam = [Point3::new(1.0, 0.5, 1.5)];
        let a = o
            .sample_partial_view(&cam, &opts, &mut StdRng::seed_from_u64(5))
            .unwrap();
        let b = o
            .sample_partial_view(&cam, &opts, &mut StdRng::seed_from_u64(5))
            .unwrap();
        assert_eq!(a, b);
    }
}

#[test]
fn camera_above_a_box_sees_only_the_top_face() {
    let o = Object::from_spec(
        &ObjectSpec::Box(BoxParams {
            size: [0.2, 0.1, 0.05],
        }),
        1.0,
    )
    .unwrap();
    let cloud = o
        .sample_partial_view(
            &[Point3::new(0.03, -0.02, 1.0)],
            &SampleOptions::new(2000),
            &mut StdRng::seed_from_u64(2),
        )
        .unwrap();
    assert_eq!(cloud.len(), 2000);
    for (p, n) in cloud.points().iter().zip(cloud.normals().unwrap()) {
        assert!((p.z - 0.05).abs() < 1e-15, "{p}");
        assert_eq!(face(n), 5);
    }
    // Cameras above and below: both caps, no sides, about half each.
    let cloud = o
        .sample_partial_view(
            &[Point3::new(0.0, 0.0, 1.0), Point3::new(0.0, 0.0, -1.0)],
            &SampleOptions::new(2000),
            &mut StdRng::seed_from_u64(2),
        )
        .unwrap();
    let top = cloud
        .normals()
        .unwrap()
        .iter()
        .filter(|n| face(n) == 5)
        .count();
    let bottom = cloud
        .normals()
        .unwrap()
        .iter()
        .filter(|n| face(n) == 4)
        .count();
    assert_eq!(top + bottom, 2000);
    assert!((top as f64 - 1000.0).abs() < 5.0 * 500f64.sqrt(), "{top}");
}

#[test]
fn occluded_front_faces_are_dropped() {
    // From the side, below the rim, a crate shows only its near outer wall: the far inner
    // wall, the inner side walls and the floor face the camera but are hidden by that wall.
    let o = Object::from_spec(
        &ObjectSpec::Crate(CrateParams {
            size: [0.4, 0.3, 0.2],
            wall_thickness: 0.02,
            floor_thickness: 0.02,
        }),
        1.0,
    )
    .unwrap();
    let cloud = o
        .sample_partial_view(
            &[Point3::new(2.0, 0.0, 0.1)],
            &SampleOptions::new(1500),
            &mut StdRng::seed_from_u64(8),
        )
        .unwrap();
    for (p, n) in cloud.points().iter().zip(cloud.normals().unwrap()) {
        assert!((p.x - 0.2).abs() < 1e-15 && face(n) == 1, "{p} {n}");
    }
    // From above, the floor and the inner walls do appear.
    let cloud = o
        .sample_partial_view(
            &[Point3::new(0.0, 0.0, 2.0)],
            &SampleOptions::new(1500),
            &mut StdRng::seed_from_u64(8),
        )
        .unwrap();
    let floor = cloud
        .points()
        .iter()
        .filter(|p| (p.z - 0.02).abs() < 1e-12)
        .count();
    // Visible areas: floor 0.0936, rim 0.0264, inner walls 0.2232 m², so the floor holds
    // 27.3 % of the points (409 of 1500, binomial σ ≈ 17) and the inner walls 65 %.
    assert!((floor as f64 - 409.0).abs() < 90.0, "{floor}");
    let walls = cloud
        .points()
        .iter()
        .filter(|p| (p.x.abs() - 0.18).abs() < 1e-12 || (p.y.abs() - 0.13).abs() < 1e-12)
        .count();
    assert!((walls as f64 - 976.0).abs() < 100.0, "{walls}");
    assert!(
        cloud.points().iter().all(|p| p.z > 0.01),
        "the outer bottom is never visible"
    );
}

#[test]
fn partial_view_points_are_visible_by_brute_force() {
    // Cross-check the BVH path against brute-force ray casting on a mug.
    let spec = random_single_arm(Some(SingleArmKind::Mug), &mut StdRng::seed_from_u64(1));
    let o = Object::from_spec(&spec, 1.0).unwrap();
    let occ = Occluder::new(o.mesh()).unwrap();
    let cam = Point3::new(0.3, 0.2, 0.25);
    let cloud = o
        .sample_partial_view(
            &[cam],
            &SampleOptions::new(500),
            &mut StdRng::seed_from_u64(3),
        )
        .unwrap();
    for p in cloud.points() {
        // Stop just short of the point so its own triangle does not count.
        let q = cam + (p - cam) * (1.0 - 1e-7);
        assert!(!occ.segment_blocked_brute_force(&cam, &q, None), "{p}");
    }
}

#[test]
fn camera_inside_sees_nothing_and_reports_it() {
    let o = Object::from_spec(
        &ObjectSpec::Box(BoxParams {
            size: [0.2, 0.2, 0.2],
        }),
        1.0,
    )
    .unwrap();
    let e = o
        .sample_partial_view(
            &[Point3::new(0.0, 0.0, 0.1)],
            &SampleOptions::new(10),
            &mut StdRng::seed_from_u64(0),
        )
        .unwrap_err();
    assert!(
        matches!(e, ObjectError::NotEnoughVisible { found: 0, .. }),
        "{e}"
    );
}

#[test]
fn user_meshes_load_scale_and_sample() {
    let spec = random_single_arm(Some(SingleArmKind::Mug), &mut StdRng::seed_from_u64(2));
    let o = Object::from_spec(&spec, DEFAULT_DENSITY).unwrap();
    let path = tmp("mug.obj");
    mesh::save_obj(o.mesh(), &path).unwrap();
    let loaded = load_object(&path, 2.0).unwrap();
    assert!((loaded.volume() / o.volume() - 8.0).abs() < 1e-12);
    assert!((loaded.mass() - DEFAULT_DENSITY * loaded.volume()).abs() < 1e-12);
    assert!((loaded.center_of_mass() - o.center_of_mass() * 2.0).norm() < 1e-12);
    let cloud = loaded
        .sample_surface(&SampleOptions::new(100), &mut StdRng::seed_from_u64(0))
        .unwrap();
    assert_eq!(cloud.len(), 100);

    // STL soup (every triangle with its own vertices, f32) welds back into a closed mesh.
    let stl = tmp("mug.stl");
    mesh::save_stl_binary(o.mesh(), &stl).unwrap();
    let from_stl = load_object(&stl, 1.0).unwrap();
    assert!((from_stl.volume() / o.volume() - 1.0).abs() < 1e-5);

    // An open mesh is rejected with the file name and the reason.
    let mut open = o.mesh().clone();
    open.triangles.truncate(open.triangles.len() - 1);
    let path = tmp("open.obj");
    mesh::save_obj(&open, &path).unwrap();
    let e = load_object(&path, 1.0).unwrap_err().to_string();
    assert!(
        e.contains("open.obj") && e.contains("not watertight"),
        "{e}"
    );
    let e = load_object(&tmp("missing.stl"), 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.stl"), "{e}");
    let e = load_object(&tmp("mug.obj"), -1.0).unwrap_err().to_string();
    assert!(e.contains("scale"), "{e}");
}
