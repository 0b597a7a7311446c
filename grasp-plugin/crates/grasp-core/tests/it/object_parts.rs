//! Exact convex parts of the procedural objects: for every kind over several seeds the parts'
//! hulls add up to the mesh volume (so no hull holds volume the tiling does not account for,
//! i.e. each part is exactly convex and none overlap), and random points are inside the mesh
//! iff they are inside some part.

use grasp_core::object::sweep::{SweepEnds, SweepLoop, sweep};
use grasp_core::object::*;
use nalgebra::Point3;
use parry3d_f64::glamx::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{ConvexPolyhedron, Shape, TriMesh, TriMeshFlags};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn dvec(p: &Point3<f64>) -> DVec3 {
    DVec3::new(p.x, p.y, p.z)
}

/// A part's hull with its bounding box (to skip far parts cheaply in point tests).
struct Hull {
    shape: ConvexPolyhedron,
    lo: Point3<f64>,
    hi: Point3<f64>,
}

fn hulls(parts: &[ConvexPart]) -> Vec<Hull> {
    parts
        .iter()
        .enumerate()
        .map(|(i, part)| {
            let pts: Vec<DVec3> = part.points.iter().map(dvec).collect();
            let shape = ConvexPolyhedron::from_convex_hull(&pts)
                .unwrap_or_else(|| panic!("part {i} has no 3-D hull: {:?}", part.points));
            let lo = part.points.iter().fold(part.points[0], |a, p| a.inf(p));
            let hi = part.points.iter().fold(part.points[0], |a, p| a.sup(p));
            Hull { shape, lo, hi }
        })
        .collect()
}

/// Checks volume tiling and point membership for one object; returns the number of parts.
fn check_object(spec: &ObjectSpec, rng: &mut StdRng, points: usize) -> usize {
    let object = Object::from_spec(spec, 500.0).unwrap();
    let parts = object
        .convex_parts()
        .unwrap_or_else(|| panic!("{}: no exact parts", spec.kind()));
    assert_eq!(Some(parts.to_vec()), spec.convex_parts().unwrap());
    let hulls = hulls(parts);
    let hull_volume: f64 = hulls
        .iter()
        .map(|h| h.shape.mass_properties(1.0).mass())
        .sum();
    let mesh_volume = object.volume();
    assert!(
        (hull_volume - mesh_volume).abs() <= 1e-9 * mesh_volume,
        "{}: parts {hull_volume} vs mesh {mesh_volume} ({} parts)",
        spec.kind(),
        parts.len()
    );

    let mesh = object.mesh();
    let vertices: Vec<DVec3> = mesh.vertices.iter().map(dvec).collect();
    let solid = TriMesh::with_flags(vertices, mesh.triangles.clone(), TriMeshFlags::ORIENTED)
        .expect("trimesh");
    let (lo, hi) = object.aabb();
    let mut inside_count = 0;
    for _ in 0..points {
        let p = Point3::new(
            rng.random_range(lo.x..hi.x),
            rng.random_range(lo.y..hi.y),
            rng.random_range(lo.z..hi.z),
        );
        let q = dvec(&p);
        let in_mesh = solid.contains_local_point(q);
        let in_part = hulls.iter().any(|h| {
            (0..3).all(|a| p[a] >= h.lo[a] - 1e-12 && p[a] <= h.hi[a] + 1e-12)
                && h.shape.contains_local_point(q)
        });
        if in_mesh != in_part {
            // A point within a hair of a face may be classified either way by either test.
            let depth = solid.project_local_point(q, true).point - q;
            assert!(
                depth.length() < 1e-9,
                "{}: point {p} inside mesh {in_mesh}, inside a part {in_part}",
                spec.kind()
            );
        }
        inside_count += usize::from(in_mesh);
    }
    assert!(inside_count > 0, "{}: no sample fell inside", spec.kind());
    parts.len()
}

#[test]
fn every_single_arm_kind_is_tiled_exactly_by_its_parts() {
    for kind in SingleArmKind::ALL {
        for seed in 0..3 {
            let mut rng = StdRng::seed_from_u64(2600 + seed);
            let spec = random_single_arm(Some(kind), &mut rng);
            let n = check_object(&spec, &mut rng, 2000);
            if seed == 0 {
                println!("{}: {n} parts", spec.kind());
            }
        }
    }
}

#[test]
fn every_dual_arm_kind_is_tiled_exactly_by_its_parts() {
    for kind in DualArmKind::ALL {
        for seed in 0..3 {
            let mut rng = StdRng::seed_from_u64(2700 + seed);
            let spec = random_dual_arm(Some(kind), &mut rng);
            let n = check_object(&spec, &mut rng, 2000);
            if seed == 0 {
                println!("{}: {n} parts", spec.kind());
            }
        }
    }
}

#[test]
fn convex_kinds_are_one_part_and_user_meshes_have_none() {
    let mut rng = StdRng::seed_from_u64(1);
    let sphere = random_single_arm(Some(SingleArmKind::Sphere), &mut rng);
    assert_eq!(sphere.convex_parts().unwrap().unwrap().len(), 1);
    let mesh = sphere.mesh().unwrap();
    assert!(
        Object::from_mesh(mesh, 500.0)
            .unwrap()
            .convex_parts()
            .is_none()
    );
}

#[test]
fn a_rectangle_sweep_with_a_cone_cap_has_no_exact_parts() {
    let l = SweepLoop::Rectangle {
        half_x: 1.0,
        half_y: 2.0,
    };
    let profile = [(0.0, 0.0), (0.0, 1.0)];
    let cone = SweepEnds::Caps {
        bottom: 0.0,
        top: 2.0,
    };
    assert!(sweep(l, &profile, cone).is_ok());
    let e = sweep_parts(l, &profile, cone).unwrap_err().to_string();
    assert!(e.contains("sweep.caps") && e.contains("flat caps"), "{e}");
    // Bad input gives the sweep's own error.
    let e = sweep_parts(SweepLoop::Circle { segments: 2 }, &profile, cone)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sweep.segments"), "{e}");
}

#[test]
fn a_circle_sweep_with_a_cone_cap_is_tiled_exactly() {
    // A cone pole (cap centre above the last ring) on a non-convex profile.
    let l = SweepLoop::Circle { segments: 7 };
    let profile = [(1.0, 0.0), (0.4, 1.0), (1.0, 2.0)];
    let ends = SweepEnds::Caps {
        bottom: -0.5,
        top: 3.0,
    };
    let mesh = sweep(l, &profile, ends).unwrap();
    let parts = sweep_parts(l, &profile, ends).unwrap();
    let volume: f64 = hulls(&parts)
        .iter()
        .map(|h| h.shape.mass_properties(1.0).mass())
        .sum();
    assert!((volume - mesh.signed_volume()).abs() < 1e-12, "{volume}");
}
