//! The shipped sphere files against the shipped collision meshes: every sampled surface point of
//! every link (and of each gripper at several openings) lies inside that part's spheres.

use grasp_core::robot::cover::{
    CoverConfig, Triangle, cover_triangles, depth_inside, is_covered, sample_surface, subdivide,
};
use grasp_core::robot::meshes::{cover_surfaces, derived_sphere_file, gripper_meshes};
use grasp_core::robot::{Frame, Gripper, Robot, builtin};
use nalgebra::Vector3;

/// Surface samples per link (area-weighted, seeded).
const SAMPLES: usize = 4000;

fn link_spheres(robot: &Robot, link: &str) -> Vec<(Vector3<f64>, f64)> {
    robot
        .spheres()
        .spheres()
        .iter()
        .filter(|s| s.link == link)
        .map(|s| (s.center_in_link, s.radius))
        .collect()
}

/// Samples plus every vertex of the surface.
fn probe_points(tris: &[Triangle], seed: u64) -> Vec<Vector3<f64>> {
    let mut pts = sample_surface(tris, SAMPLES, seed);
    pts.extend(tris.iter().flat_map(|t| t.iter().copied()));
    pts
}

#[test]
fn every_link_surface_is_inside_its_spheres_with_the_margin() {
    let margin = CoverConfig::default().margin;
    for (name, robot) in [("panda", builtin::panda()), ("ur5e", builtin::ur5e())] {
        for (k, (link, tris)) in cover_surfaces(name).unwrap().iter().enumerate() {
            let spheres = link_spheres(&robot, link);
            assert!(!spheres.is_empty(), "{name} {link}: no spheres");
            for p in probe_points(tris, k as u64) {
                let d = depth_inside(&spheres, &p);
                assert!(d >= margin - 1e-9, "{name} {link}: {p:?} only {d} m inside");
            }
        }
    }
}

#[test]
fn convex_link_solids_are_inside_their_spheres() {
    // The shipped link meshes are convex hulls, so points inside every face plane are inside the
    // solid: a seeded grid of interior points is covered too (no margin claimed here).
    for (name, robot) in [("panda", builtin::panda()), ("ur5e", builtin::ur5e())] {
        for (link, mesh) in grasp_core::robot::meshes::link_meshes(name).unwrap() {
            let tris = grasp_core::robot::cover::triangles_of(&mesh);
            let spheres = link_spheres(&robot, &link);
            let (mut lo, mut hi) = (tris[0][0], tris[0][0]);
            for v in tris.iter().flatten() {
                lo = lo.inf(v);
                hi = hi.sup(v);
            }
            let inside = |p: &Vector3<f64>| {
                tris.iter().all(|t| {
                    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
                    n.dot(&(p - t[0])) <= 1e-12
                })
            };
            let n = 14;
            let mut checked = 0;
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let f = |a: usize, lo: f64, hi: f64| {
                            lo + (a as f64 + 0.5) / n as f64 * (hi - lo)
                        };
                        let p = Vector3::new(f(i, lo.x, hi.x), f(j, lo.y, hi.y), f(k, lo.z, hi.z));
                        if inside(&p) {
                            checked += 1;
                            assert!(depth_inside(&spheres, &p) >= 0.0, "{name} {link}: {p:?}");
                        }
                    }
                }
            }
            assert!(checked > 100, "{name} {link}: {checked} interior points");
        }
    }
}

#[test]
fn gripper_meshes_are_inside_the_gripper_spheres_at_every_opening() {
    let panda = builtin::panda();
    // The Franka Hand's housing behind the flange plane belongs to panda_link7's spheres:
    // express them in the gripper frame.
    let link7 = link_spheres(&panda, "panda_link7");
    let gripper_in_link7 = Frame::from_isometry(&nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 0.107),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4),
    ));
    let link7_in_gripper: Vec<(Vector3<f64>, f64)> = link7
        .iter()
        .map(|(c, r)| (gripper_in_link7.inverse().transform_vec(c), *r))
        .collect();
    for (g, arm) in [
        (Gripper::franka_hand(), link7_in_gripper),
        (Gripper::robotiq_2f85(), Vec::new()),
    ] {
        let poses = gripper_meshes(&g.name).unwrap();
        assert!(poses.len() >= 5);
        for (i, (w, tris)) in poses.iter().enumerate() {
            let width = w.clamp(g.min_opening, g.max_opening);
            let mut spheres = g.spheres(width).unwrap();
            spheres.extend(arm.iter().copied());
            for p in probe_points(tris, 100 + i as u64) {
                let d = depth_inside(&spheres, &p);
                assert!(d >= -1e-9, "{} at {w}: {p:?} outside by {}", g.name, -d);
            }
        }
    }
}

#[test]
fn shipped_sphere_files_are_the_derived_covers() {
    let config = CoverConfig::default();
    assert_eq!(
        derived_sphere_file("panda", None, &config).unwrap(),
        builtin::PANDA_SPHERES,
        "regenerate with: steer2grasp-lab spheres --robot panda --out grasp-plugin/robots/panda_spheres.toml"
    );
    assert_eq!(
        derived_sphere_file("ur5e", None, &config).unwrap(),
        builtin::UR5E_SPHERES,
        "regenerate with: steer2grasp-lab spheres --robot ur5e --out grasp-plugin/robots/ur5e_spheres.toml"
    );
}

#[test]
fn cover_holds_whole_triangles_not_just_samples() {
    // One long thin triangle: the cover must hold all of it, including its edges' midpoints.
    let tri: Triangle = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.5, 0.0, 0.0),
        Vector3::new(0.25, 0.01, 0.0),
    ];
    let config = CoverConfig::default();
    for k in [1, 3, 8] {
        let spheres = cover_triangles(&[tri], k, &config);
        assert!(!spheres.is_empty() && spheres.len() <= k);
        let sub = subdivide(&[tri], config.max_edge);
        assert!(is_covered(&spheres, &sub, config.margin - 1e-12));
        for s in 0..=100 {
            let p = tri[0] + (tri[1] - tri[0]) * (s as f64 / 100.0);
            assert!(
                depth_inside(&spheres, &p) >= config.margin - 1e-12,
                "k={k} s={s}"
            );
        }
    }
}
