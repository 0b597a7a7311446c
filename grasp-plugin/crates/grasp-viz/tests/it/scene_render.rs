//! Pictures of the built-in scenes for `docs/render.md` and `docs/scenes.md`: each scene's robots at the IK
//! solution of a grasp on the object, and a ring of candidate grasps around the object
//! coloured by their verdict (IK reachability, then sphere clearance against the obstacles).
//!
//! The normal test run renders into a temporary directory; set `S2G_RENDER_DOCS=1` to write
//! `docs/scenes/<name>.png`:
//!
//! ```text
//! S2G_RENDER_DOCS=1 cargo test -p grasp-viz --release --test it scene_render
//! ```

use std::path::{Path, PathBuf};

use grasp_core::robot::{Gripper, IkConfig, Robot, builtin};
use grasp_core::scene::{self, RobotSource, Scene};
use grasp_viz::render::{ARM_COLOUR, SceneRender, Verdict, grasp_pose};
use nalgebra::{Isometry3, Point3, Vector3};

fn out_dir() -> PathBuf {
    let d = if std::env::var_os("S2G_RENDER_DOCS").is_some() {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../docs/scenes")
    } else {
        std::env::temp_dir().join(format!("s2g-scene-render-{}", std::process::id()))
    };
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Candidate grasps: the TCP on the object centre, approached horizontally from eight
/// directions and once from above.
fn candidates(centre: Point3<f64>, gripper: &Gripper) -> Vec<Isometry3<f64>> {
    let mut dirs: Vec<Vector3<f64>> = (0..8)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 8.0;
            Vector3::new(a.cos(), a.sin(), 0.0)
        })
        .collect();
    dirs.push(-Vector3::z());
    dirs.iter()
        .filter_map(|d| {
            let closing = if d.z.abs() > 0.5 {
                Vector3::y()
            } else {
                Vector3::z().cross(d)
            };
            grasp_pose(centre - d * gripper.tcp_depth, *d, closing)
        })
        .collect()
}

/// The verdict of `pose` for `robot` on `base`, and the IK configuration when reachable.
fn judge(
    scene: &Scene,
    robot: &Robot,
    base: &Isometry3<f64>,
    pose: &Isometry3<f64>,
) -> (Verdict, Option<Vec<f64>>) {
    let sol = robot.ik(base, pose, &IkConfig::default()).unwrap();
    if !sol.reachable {
        return (Verdict::Unreachable, None);
    }
    let opening = robot.gripper().map(|g| g.max_opening).unwrap_or(0.0);
    let centres = robot.sphere_centres(base, &sol.q, opening).unwrap();
    let clear = scene
        .min_clearance(&centres, &robot.sphere_radii())
        .unwrap();
    (
        Verdict::from_checks(true, clear.distance >= 0.0),
        Some(sol.q),
    )
}

#[test]
fn render_builtin_scene_pictures() {
    let dir = out_dir();
    for name in scene::builtin::names() {
        let scene = scene::builtin::load(name).unwrap();
        let robots: Vec<(Robot, Isometry3<f64>)> = scene
            .robots()
            .iter()
            .map(|p| match &p.source {
                RobotSource::Model(m) => (builtin::by_name(m).unwrap(), p.base),
                RobotSource::Urdf(u) => {
                    panic!("built-in scenes use built-in robots, not {}", u.display())
                }
            })
            .collect();
        let centre = scene.object().pose * Point3::origin();
        let mut render = SceneRender::new(&scene).title(&format!("builtin scene {name}"));
        let mut counts = [0usize; 3];
        let mut arm_q: Vec<Option<(Vec<f64>, Verdict)>> = vec![None; robots.len()];
        for (i, (robot, base)) in robots.iter().enumerate() {
            let gripper = robot
                .gripper()
                .cloned()
                .unwrap_or_else(Gripper::franka_hand);
            for pose in candidates(centre, &gripper) {
                // Each robot judges the grasps on its own side of the object.
                let nearest = robots
                    .iter()
                    .enumerate()
                    .min_by(|a, b| {
                        let d = |r: &Isometry3<f64>| {
                            (r.translation.vector - pose.translation.vector).norm()
                        };
                        d(&a.1.1).total_cmp(&d(&b.1.1))
                    })
                    .map(|(k, _)| k);
                if nearest != Some(i) {
                    continue;
                }
                let (verdict, q) = judge(&scene, robot, base, &pose);
                counts[Verdict::ALL.iter().position(|v| *v == verdict).unwrap()] += 1;
                // Show the arm at its best grasp: feasible beats colliding.
                if let Some(q) = q {
                    let better = match &arm_q[i] {
                        None => true,
                        Some((_, v)) => *v != Verdict::Feasible && verdict == Verdict::Feasible,
                    };
                    if better {
                        arm_q[i] = Some((q, verdict));
                    }
                }
                render = render.grasp(pose, &gripper, verdict);
            }
        }
        for ((robot, base), q) in robots.iter().zip(&arm_q) {
            render = match q {
                Some((q, v)) => render.arm(robot, base, q, v.colour()),
                None => render.arm(robot, base, robot.home(), ARM_COLOUR),
            };
        }
        let path = dir.join(format!("{name}.png"));
        // Small enough for the repository (under 200 KB each), large enough to read.
        let report = render.save(&path, (760, 620)).unwrap();
        assert_eq!(report.warnings, Vec::<String>::new());
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"));
        eprintln!(
            "{name}: feasible/colliding/unreachable = {counts:?} -> {}",
            path.display()
        );
        assert_eq!(
            counts.iter().sum::<usize>(),
            9,
            "{name}: every candidate judged once"
        );
    }
}
