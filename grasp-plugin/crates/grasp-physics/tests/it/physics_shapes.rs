//! Object shapes for the hold test: mass properties, meshes as convex hulls or convex
//! decompositions, and hold tests on a mesh-built non-convex object.

use std::f64::consts::PI;
use std::time::Instant;

use grasp_core::io::mesh::{TriangleMesh, box_mesh};
use grasp_core::robot::Gripper;
use grasp_physics::{
    DecompositionParams, HoldConfig, HoldObject, MeshMode, ObjectShape, hold_test_single,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// A U-shaped channel: the polygon below (x, z) extruded along y over `[−hy, hy]`. Walls of
/// thickness `t` at x = ±a, floor of thickness `t`, height `h`.
fn u_channel(a: f64, h: f64, t: f64, hy: f64) -> TriangleMesh {
    let poly = [
        (-a, 0.0),
        (a, 0.0),
        (a, h),
        (a - t, h),
        (a - t, t),
        (-a + t, t),
        (-a + t, h),
        (-a, h),
    ];
    // Triangulation of the U polygon by hand (6 = 8 − 2 triangles, all inside the U).
    let cap: [[u32; 3]; 6] = [
        [0, 1, 4],
        [1, 2, 3],
        [1, 3, 4],
        [0, 4, 5],
        [0, 5, 6],
        [0, 6, 7],
    ];
    let n = poly.len() as u32;
    let mut vertices = Vec::new();
    for y in [-hy, hy] {
        for (x, z) in poly {
            vertices.push(Point3::new(x, y, z));
        }
    }
    let mut triangles = Vec::new();
    for t in cap {
        // y = −hy cap faces −y, y = +hy cap faces +y; one of the two windings is flipped.
        triangles.push(t);
        triangles.push([t[0] + n, t[2] + n, t[1] + n]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        // The caps run i → j; the side quad runs the shared edges the other way.
        triangles.push([j, i, i + n]);
        triangles.push([j, i + n, j + n]);
    }
    let mut mesh = TriangleMesh {
        vertices,
        triangles,
    };
    if mesh.signed_volume() < 0.0 {
        mesh.flip_orientation();
    }
    mesh
}

#[test]
fn primitive_mass_properties() {
    let b = HoldObject::cuboid(Vector3::new(0.02, 0.03, 0.04), 0.5).unwrap();
    assert!((b.volume() - 8.0 * 0.02 * 0.03 * 0.04).abs() < 1e-12);
    assert!((b.mass() - 0.5).abs() < 1e-12 && b.com().coords.norm() < 1e-12);
    let s = HoldObject::sphere(0.05, 1.0).unwrap();
    assert!((s.volume() - 4.0 / 3.0 * PI * 0.05f64.powi(3)).abs() < 1e-9);
    let c = HoldObject::cylinder(0.05, 0.02, 1.0).unwrap();
    assert!((c.volume() - PI * 0.02 * 0.02 * 0.1).abs() < 1e-9);
    // Explicit centre of mass.
    let off = HoldObject::new(
        &ObjectShape::Cuboid {
            half_extents: Vector3::new(0.02, 0.02, 0.02),
        },
        0.3,
        Some(Point3::new(0.0, 0.0, 0.01)),
    )
    .unwrap();
    assert!((off.com() - Point3::new(0.0, 0.0, 0.01)).norm() < 1e-12);
}

#[test]
fn cylinder_axis_is_z() {
    // A 10 cm tall, 2 cm radius cylinder along z, grasped across its diameter at mid-height
    // from the side (approach along +x, closing along y), must leave a 4 cm jaw width.
    let g = Gripper::franka_hand();
    let c = HoldObject::cylinder(0.05, 0.02, 0.2).unwrap();
    // Gripper +Z → world +x, gripper X → world y: rotate about z by 90° then about y by 90°.
    let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI / 2.0)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI / 2.0);
    let approach = rot * Vector3::z();
    let closing = rot * Vector3::x();
    assert!((approach - Vector3::x()).norm() < 1e-12);
    assert!(closing.y.abs() > 0.999);
    let pose = Isometry3::from_parts(
        Translation3::from(-approach * (g.fingertip_depth - 0.01)),
        rot,
    );
    let r = hold_test_single(&c, &g, &pose, &HoldConfig::default()).unwrap();
    assert!(r.success, "{r:?}");
    assert!((r.grippers[0].closed_width - 0.04).abs() < 5e-4, "{r:?}");
}

#[test]
fn convex_mesh_becomes_one_hull() {
    let mesh = box_mesh(Vector3::new(0.02, 0.02, 0.02));
    let auto = HoldObject::from_mesh(&mesh, MeshMode::Auto, 0.2, None).unwrap();
    assert_eq!(auto.num_parts(), 1);
    assert!((auto.volume() - 6.4e-5).abs() < 1e-9);
    // Same grasp, same outcome as the primitive box.
    let g = Gripper::franka_hand();
    let pose = Isometry3::translation(0.0, 0.0, -g.finger_center_z);
    let r = hold_test_single(&auto, &g, &pose, &HoldConfig::default()).unwrap();
    assert!(r.success && (r.grippers[0].closed_width - 0.04).abs() < 5e-4);
}

#[test]
fn non_convex_mesh_is_decomposed_and_held_by_its_wall() {
    // A 30 cm U channel (1 cm walls, 4 cm high, 10 cm deep), 0.4 kg.
    let mesh = u_channel(0.15, 0.04, 0.01, 0.05);
    assert!(mesh.is_watertight());
    let exact_volume = mesh.signed_volume();
    let t = Instant::now();
    let object = HoldObject::from_mesh(&mesh, MeshMode::Auto, 0.4, None).unwrap();
    let prep = t.elapsed();
    // Auto rejects the hull (the channel fills a fraction of it) and decomposes.
    assert!(object.num_parts() >= 3, "{object:?}");
    assert!(
        (object.volume() - exact_volume).abs() < 0.25 * exact_volume,
        "{object:?} vs {exact_volume}"
    );
    eprintln!("decomposition: {} parts in {prep:?}", object.num_parts());
    // The hull would put a solid block between the walls; the decomposition leaves the channel
    // empty, so a gripper can reach down onto one wall from above and hold it.
    let hull = HoldObject::from_mesh(&mesh, MeshMode::ConvexHull, 0.4, None).unwrap();
    assert_eq!(hull.num_parts(), 1);
    assert!(hull.volume() > 2.0 * exact_volume);

    let g = Gripper::franka_hand();
    let pose = Isometry3::from_parts(
        Translation3::new(0.145, 0.0, 0.015 + g.fingertip_depth),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    );
    let cfg = HoldConfig::default();
    let r = hold_test_single(&object, &g, &pose, &cfg).unwrap();
    assert!(r.success, "{r:?}");
    // VHACD fattens the 1 cm wall slightly (≈ 1.15 cm at resolution 64).
    assert!((r.grippers[0].closed_width - 0.01).abs() < 3e-3, "{r:?}");
    // Against the hull the open finger sits inside the solid block: an open collision.
    let r = hold_test_single(&hull, &g, &pose, &cfg).unwrap();
    assert!(r.grippers[0].open_collision && !r.success);
}

#[test]
fn bad_meshes_are_errors() {
    let mut mesh = box_mesh(Vector3::new(0.02, 0.02, 0.02));
    mesh.triangles.push([0, 1, 99]);
    assert!(HoldObject::from_mesh(&mesh, MeshMode::Auto, 1.0, None).is_err());
    let mut mesh = box_mesh(Vector3::new(0.02, 0.02, 0.02));
    mesh.vertices[0].x = f64::NAN;
    assert!(HoldObject::from_mesh(&mesh, MeshMode::ConvexHull, 1.0, None).is_err());
    // Flat: all vertices in one plane, no 3D hull and no volume.
    let flat = TriangleMesh {
        vertices: vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [1, 3, 2]],
    };
    assert!(HoldObject::from_mesh(&flat, MeshMode::ConvexHull, 1.0, None).is_err());
    assert!(HoldObject::from_mesh(&TriangleMesh::default(), MeshMode::Auto, 1.0, None).is_err());
    let params = DecompositionParams {
        resolution: 0,
        ..DecompositionParams::default()
    };
    assert!(
        HoldObject::from_mesh(
            &box_mesh(Vector3::new(0.02, 0.02, 0.02)),
            MeshMode::Decompose(params),
            1.0,
            None
        )
        .is_err()
    );
    assert!(HoldObject::new(&ObjectShape::Compound(vec![]), 1.0, None).is_err());
}
