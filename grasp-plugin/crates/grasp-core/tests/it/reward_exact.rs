//! The exact judge (issue 26, item 2): on every built-in scene, no configuration it calls free of
//! obstacles puts a point of a real collision mesh inside an obstacle, checked against an
//! independent reference (surface samples of the published meshes against the obstacles'
//! analytic signed distances); and it is not vacuous (it calls some configurations free and some
//! not).

use grasp_core::reward::exact::ExactArm;
use grasp_core::reward::robot_for_placement;
use grasp_core::robot::cover::{sample_surface, triangles_of};
use grasp_core::robot::meshes::link_meshes;
use grasp_core::scene::builtin;
use nalgebra::Point3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

#[test]
fn no_configuration_called_free_puts_a_real_mesh_into_an_obstacle() {
    let mut totals = (0usize, 0usize, 0usize);
    for name in builtin::names() {
        let scene = builtin::load(name).unwrap();
        for (k, placement) in scene.robots().iter().enumerate() {
            let robot = robot_for_placement(placement).unwrap();
            let opening = robot.gripper().map_or(0.0, |g| g.max_opening);
            let exact = ExactArm::new(&robot, opening)
                .unwrap()
                .expect("shipped meshes");
            let meshes = link_meshes(robot.name()).unwrap();
            let chain = robot.chain();
            // Surface samples and vertices of every moving link, in its link frame.
            let samples: Vec<(usize, Vec<Point3<f64>>)> = meshes
                .iter()
                .filter_map(|(link, mesh)| {
                    let i = chain.link_index(link)?;
                    if chain.links()[i].frame == 0 {
                        return None;
                    }
                    let mut pts: Vec<Point3<f64>> = sample_surface(&triangles_of(mesh), 400, 11)
                        .into_iter()
                        .map(Point3::from)
                        .collect();
                    pts.extend(mesh.vertices.iter().copied());
                    Some((i, pts))
                })
                .collect();
            let (lo, hi) = (chain.lower(), chain.upper());
            let mut rng = StdRng::seed_from_u64(k as u64 + 17);
            let (mut free, mut hit) = (0, 0);
            for _ in 0..150 {
                let q: Vec<f64> = lo
                    .iter()
                    .zip(&hi)
                    .map(|(l, h)| rng.random_range(l.max(-3.2)..h.min(3.2)))
                    .collect();
                let posed = exact.pose(&robot, &placement.base, &q).unwrap();
                if exact.hits_obstacles(&posed, scene.obstacles()) {
                    hit += 1;
                    continue;
                }
                free += 1;
                let links = robot.link_poses(&placement.base, &q).unwrap();
                for (i, pts) in &samples {
                    for p in pts {
                        let w = links[*i] * p;
                        for o in scene.obstacles() {
                            let d = o.signed_distance(&w);
                            assert!(
                                d >= -1e-9,
                                "{name}/{}: q {q:?} judged free but {} is {d} m inside {}",
                                placement.name,
                                chain.links()[*i].name,
                                o.name()
                            );
                        }
                    }
                }
            }
            assert!(free > 0 && hit > 0, "{name}: {free} free, {hit} hit");
            totals.0 += free;
            totals.1 += hit;
            totals.2 += 1;
        }
    }
    assert!(totals.2 >= 3, "{totals:?}");
}
