//! Signed distances of every obstacle type against analytic formulas, inside and outside.

use std::path::PathBuf;

use grasp_core::io::mesh::{self, TriangleMesh, box_mesh};
use grasp_core::scene::{Obstacle, ObstacleError, Scene, SceneError};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Deterministic pseudo-random numbers in [-1, 1) (no rand dependency needed).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn point(&mut self, scale: f64) -> Point3<f64> {
        Point3::new(
            self.next() * scale,
            self.next() * scale,
            self.next() * scale,
        )
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("s2g-scene-sdf-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn pose() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.3, -0.2, 0.5),
        UnitQuaternion::from_euler_angles(0.4, -0.3, 1.1),
    )
}

fn box_sdf(h: Vector3<f64>, p: Point3<f64>) -> f64 {
    let q = p.coords.abs() - h;
    let outside = q.map(|c| c.max(0.0)).norm();
    let inside = q.x.max(q.y).max(q.z).min(0.0);
    outside + inside
}

fn cylinder_sdf(r: f64, hh: f64, p: Point3<f64>) -> f64 {
    let dx = (p.x * p.x + p.y * p.y).sqrt() - r;
    let dz = p.z.abs() - hh;
    dx.max(dz).min(0.0) + (dx.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt()
}

/// Checks `o` against `analytic` (in the local frame) on random points around the obstacle,
/// and that both signs occur so that inside and outside are really exercised.
fn check(
    o: &Obstacle,
    pose: &Isometry3<f64>,
    analytic: impl Fn(Point3<f64>) -> f64,
    scale: f64,
    tol: f64,
) {
    let mut rng = Lcg(42);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..4000 {
        let local = rng.point(scale);
        let world = pose * local;
        let want = analytic(local);
        let got = o.signed_distance(&world);
        assert!(
            (got - want).abs() < tol,
            "{}: at local {local:?}: got {got}, want {want}",
            o.name()
        );
        if want < -1e-3 {
            inside += 1;
        } else if want > 1e-3 {
            outside += 1;
        }
    }
    assert!(
        inside > 100 && outside > 100,
        "inside {inside}, outside {outside}"
    );
}

#[test]
fn box_matches_analytic() {
    let h = Vector3::new(0.2, 0.1, 0.3);
    let o = Obstacle::new_box("b", h, pose()).unwrap();
    check(&o, &pose(), |p| box_sdf(h, p), 0.5, 1e-12);
    // Exactly at the centre: the nearest face is the y face.
    assert!((o.signed_distance(&(pose() * Point3::origin())) + 0.1).abs() < 1e-12);
}

#[test]
fn cylinder_axis_is_local_z_and_matches_analytic() {
    let o = Obstacle::new_cylinder("c", 0.15, 0.6, pose()).unwrap();
    check(&o, &pose(), |p| cylinder_sdf(0.15, 0.3, p), 0.5, 1e-12);
    // A point 0.29 along the local Z axis is inside; 0.29 along local X is outside.
    assert!(o.signed_distance(&(pose() * Point3::new(0.0, 0.0, 0.29))) < 0.0);
    assert!(o.signed_distance(&(pose() * Point3::new(0.29, 0.0, 0.0))) > 0.0);
}

#[test]
fn sphere_matches_analytic_including_centre() {
    let o = Obstacle::new_sphere("s", 0.25, pose()).unwrap();
    check(&o, &pose(), |p| p.coords.norm() - 0.25, 0.5, 1e-12);
    assert!((o.signed_distance(&(pose() * Point3::origin())) + 0.25).abs() < 1e-12);
}

#[test]
fn plane_is_a_half_space() {
    let n = Vector3::new(1.0, 2.0, -0.5);
    let o = Obstacle::new_half_space("p", n, pose()).unwrap();
    let u = n.normalize();
    check(&o, &pose(), |p| p.coords.dot(&u), 1.0, 1e-12);
    assert!(o.world_aabb().is_none());
    assert!(Obstacle::new_half_space("p", Vector3::zeros(), pose()).is_err());
}

#[test]
fn closed_box_mesh_from_stl_matches_analytic_box() {
    let h = Vector3::new(0.2, 0.1, 0.3);
    let mesh = box_mesh(h);
    for (name, ascii) in [("box_bin.stl", false), ("box_ascii.stl", true)] {
        let path = tmp(name);
        if ascii {
            mesh::save_stl_ascii(&mesh, &path).unwrap();
        } else {
            mesh::save_stl_binary(&mesh, &path).unwrap();
        }
        let loaded = mesh::load_mesh(&path).unwrap();
        assert_eq!(loaded.triangles.len(), 12);
        let o = Obstacle::new_mesh("m", &loaded, pose()).unwrap();
        // Binary STL stores f32, which rounds 0.2/0.1/0.3; allow for that rounding.
        let tol = if ascii { 1e-12 } else { 1e-7 };
        check(&o, &pose(), |p| box_sdf(h, p), 0.5, tol);
    }
}

#[test]
fn inward_wound_mesh_is_reoriented() {
    let h = Vector3::new(0.2, 0.2, 0.2);
    let mut mesh = box_mesh(h);
    mesh.flip_orientation();
    assert!(mesh.signed_volume() < 0.0);
    let o = Obstacle::new_mesh("m", &mesh, Isometry3::identity()).unwrap();
    assert!((o.signed_distance(&Point3::origin()) + 0.2).abs() < 1e-12);
    assert!((o.signed_distance(&Point3::new(0.5, 0.0, 0.0)) - 0.3).abs() < 1e-12);
}

#[test]
fn open_mesh_is_rejected_as_obstacle() {
    let mut mesh = box_mesh(Vector3::new(0.1, 0.1, 0.1));
    mesh.triangles.truncate(10);
    assert!(matches!(
        Obstacle::new_mesh("m", &mesh, Isometry3::identity()),
        Err(ObstacleError::NotWatertight(_))
    ));
    // Through a scene file, the error names the file and the field.
    let dir = tmp("open");
    std::fs::create_dir_all(&dir).unwrap();
    mesh::save_obj(&mesh, &dir.join("open.obj")).unwrap();
    let text = r#"
[[robots]]
name = "arm"
model = "panda"
[[obstacles]]
name = "bin"
pose = { xyz = [1.0, 0.0, 0.0] }
shape = { type = "mesh", file = "open.obj" }
[object]
shape = { type = "mesh", file = "open.obj" }
"#;
    let err = Scene::from_toml_str(text, "open.toml", Some(&dir)).unwrap_err();
    assert!(matches!(err, SceneError::NotWatertight { .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.starts_with("open.toml: obstacles[0].shape.file: mesh "),
        "{msg}"
    );
    assert!(msg.contains("not watertight"), "{msg}");
}

#[test]
fn octahedron_mesh_vertex_and_edge_regions_have_the_right_sign() {
    // Closest features of an octahedron are often vertices/edges: this is where inside tests
    // without pseudo-normals go wrong.
    let v = vec![
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(-1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(0.0, -1.0, 0.0),
        Point3::new(0.0, 0.0, 1.0),
        Point3::new(0.0, 0.0, -1.0),
    ];
    let t = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let mesh = TriangleMesh {
        vertices: v,
        triangles: t,
    };
    let o = Obstacle::new_mesh("oct", &mesh, pose()).unwrap();
    let mut rng = Lcg(7);
    for _ in 0..4000 {
        let local = rng.point(1.5);
        let l1 = local.x.abs() + local.y.abs() + local.z.abs();
        let got = o.signed_distance(&(pose() * local));
        if (l1 - 1.0).abs() > 1e-6 {
            assert_eq!(got < 0.0, l1 < 1.0, "local {local:?}: {got}");
        }
        // Inside, the distance to the faces is (1 - |x|_1)/sqrt(3) exactly.
        if l1 < 1.0 {
            assert!((got + (1.0 - l1) / 3f64.sqrt()).abs() < 1e-12);
        }
    }
}

#[test]
fn scene_min_clearance_reports_the_attaining_sphere_and_obstacle() {
    let text = include_str!("scenes/legacy_single_arm_shelf.toml");
    let s = grasp_core::scene::Scene::from_toml_str(text, "legacy", None).unwrap();
    let board = s.obstacle_index("board_mid").unwrap();
    // Sphere 5 cm above the middle board's top (z = 0.71), radius 2 cm -> clearance 3 cm.
    let centers = [Point3::new(0.0, 0.0, 2.0), Point3::new(0.6, -0.2, 0.76)];
    let c = s.min_clearance(&centers, &[0.05, 0.02]).unwrap();
    assert!((c.distance - 0.03).abs() < 1e-12, "{c:?}");
    assert_eq!((c.sphere, c.obstacle), (Some(1), Some(board)));
    let d = s.signed_distances(&centers[1]);
    assert_eq!(d.len(), s.obstacles().len());
    assert_eq!(s.nearest_obstacle(&centers[1]), Some((d[board], board)));
    let batch = s.nearest_obstacle_batch(&centers);
    assert_eq!(batch[1], Some((d[board], board)));
    let all = s.signed_distances_batch(&centers);
    let n = s.obstacles().len();
    assert_eq!(&all[n..2 * n], d.as_slice());
    assert_eq!(&all[..n], s.signed_distances(&centers[0]).as_slice());
}

#[test]
fn scenes_can_be_shared_across_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Scene>();
    assert_send_sync::<grasp_core::scene::CloudIndex>();
}
