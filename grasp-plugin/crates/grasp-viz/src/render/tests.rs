//! Tests of the scene renderer.

use super::*;
use crate::plot::test_util::{png_size, temp_png};
use grasp_core::robot::builtin;
use grasp_core::scene::Scene;
use grasp_core::scene::builtin as scenes;

/// A grasp in front of the shelf's can, approaching along +x, closing along y.
fn can_grasp() -> Isometry3<f64> {
    grasp_pose(Point3::new(0.58, 0.05, 0.77), Vector3::x(), Vector3::y()).unwrap()
}

fn is_green(px: &[u8]) -> bool {
    let (r, g, b) = (px[0] as i32, px[1] as i32, px[2] as i32);
    g > r + 40 && g > b + 40
}

fn count_where(
    rgb: &[u8],
    size: (u32, u32),
    rect: (i32, i32, i32, i32),
    pred: impl Fn(&[u8]) -> bool,
) -> usize {
    let (x0, y0, x1, y1) = rect;
    let mut n = 0;
    for y in y0.max(0)..y1.min(size.1 as i32) {
        for x in x0.max(0)..x1.min(size.0 as i32) {
            let k = 3 * (y as usize * size.0 as usize + x as usize);
            if pred(&rgb[k..k + 3]) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn shelf_scene_with_a_panda_writes_a_png() {
    let scene = scenes::load("single_arm_shelf").unwrap();
    let panda = builtin::panda();
    let q = vec![0.0; panda.dof()];
    let path = temp_png("render_shelf");
    let report = SceneRender::new(&scene)
        .arm(&panda, &scene.robots()[0].base, &q, ARM_COLOUR)
        .grasp(can_grasp(), &Gripper::franka_hand(), Verdict::Feasible)
        .title("single_arm_shelf")
        .save(&path, (640, 520))
        .unwrap();
    assert_eq!(report, RenderReport::default());
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), Some((640, 520)));
    std::fs::remove_file(&path).ok();
}

/// A grasp from the front (+x approach, closing along world y) whose fingertips straddle the
/// scene object's centre, as it stands in the scene file.
fn front_grasp(scene: &Scene, gripper: &Gripper) -> Isometry3<f64> {
    let centre = scene.object().pose * object_centre_offset(scene);
    grasp_pose(
        centre - Vector3::x() * (gripper.tcp_depth - 0.01),
        Vector3::x(),
        Vector3::y(),
    )
    .unwrap()
}

/// The object's geometric centre in its own frame (procedural objects stand on their origin).
fn object_centre_offset(scene: &Scene) -> Point3<f64> {
    match &scene.object().geometry {
        grasp_core::scene::ObjectGeometry::Procedural { mesh, .. }
        | grasp_core::scene::ObjectGeometry::Mesh { mesh, .. } => {
            let (mut lo, mut hi) = (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            );
            for v in &mesh.vertices {
                lo = lo.inf(&v.coords);
                hi = hi.sup(&v.coords);
            }
            Point3::from(0.5 * (lo + hi))
        }
        _ => Point3::origin(),
    }
}

#[test]
fn a_green_gripper_appears_where_the_grasp_is_in_the_top_view() {
    let scene = scenes::load("single_arm_shelf").unwrap();
    let size = (600, 500);
    let gripper = Gripper::franka_hand();
    let pose = front_grasp(&scene, &gripper);
    let render = SceneRender::new(&scene).grasp(pose, &gripper, Verdict::Feasible);
    let (rgb, _) = render.render_rgb(size).unwrap();
    let (bare, _) = SceneRender::new(&scene).render_rgb(size).unwrap();
    let top = render
        .layout(size)
        .unwrap()
        .into_iter()
        .find(|p| p.view == View::Top)
        .unwrap();
    assert_eq!(
        top,
        SceneRender::new(&scene).layout(size).unwrap()[1],
        "the small gripper must not change the fit"
    );
    // The palm centre, from the gripper's own palm box. The shelf's upper board and roof are
    // over it in the top view, each see-through (α = OBSTACLE_ALPHA), so the pixel is a muted
    // green: compare against the same pixel of the render without the grasp.
    let palm = pose * Point3::from(gripper.palm.center);
    let (x, y) = top.to_pixel(&palm);
    let window = (x - 6, y - 6, x + 7, y + 7);
    let near = count_greener(&rgb, &bare, size, window);
    assert!(near > 100, "only {near} greener pixels around ({x}, {y})");
    // The bare scene has no green of its own in any panel (the legend's swatch is below them).
    for p in render.layout(size).unwrap() {
        let (l, t, w, h) = p.panel;
        assert_eq!(
            count_where(&bare, size, (l, t, l + w, t + h), is_green),
            0,
            "{:?}",
            p.view
        );
    }
    // And nowhere far from the grasp in that panel: the gripper is 20 cm across its closing
    // axis (70 px at this scale), 10 cm along its approach.
    let (l, t, w, h) = top.panel;
    let all = count_greener(&rgb, &bare, size, (l, t, l + w, t + h));
    let around = count_greener(&rgb, &bare, size, (x - 45, y - 45, x + 45, y + 45));
    assert!(all > 500, "{all}");
    assert_eq!(all, around, "green pixels away from the grasp");
}

/// Pixels of `rgb` in `rect` that the render made distinctly greener than `bare`: green
/// gained at least 25 levels on both red and blue.
fn count_greener(rgb: &[u8], bare: &[u8], size: (u32, u32), rect: (i32, i32, i32, i32)) -> usize {
    let (x0, y0, x1, y1) = rect;
    let mut n = 0;
    for y in y0.max(0)..y1.min(size.1 as i32) {
        for x in x0.max(0)..x1.min(size.0 as i32) {
            let k = 3 * (y as usize * size.0 as usize + x as usize);
            let d = |c: usize| rgb[k + c] as i32 - bare[k + c] as i32;
            if d(1) - d(0) >= 25 && d(1) - d(2) >= 25 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn near_things_cover_far_things() {
    // A red (unreachable) gripper above a green one, both under the top view's eye: the top
    // view must show red at the shared spot, the upper gripper being nearer.
    let scene = scenes::load("single_arm_shelf").unwrap();
    let size = (600, 500);
    let down = |z: f64| grasp_pose(Point3::new(0.2, -0.6, z), -Vector3::z(), Vector3::x()).unwrap();
    let g = Gripper::franka_hand();
    let render = SceneRender::new(&scene)
        .grasp(down(0.5), &g, Verdict::Unreachable)
        .grasp(down(0.3), &g, Verdict::Feasible);
    let (rgb, _) = render.render_rgb(size).unwrap();
    let top = render
        .layout(size)
        .unwrap()
        .into_iter()
        .find(|p| p.view == View::Top)
        .unwrap();
    let (x, y) = top.to_pixel(&(down(0.5) * Point3::new(0.0, 0.0, 0.06)));
    let red = |p: &[u8]| p[0] as i32 > p[1] as i32 + 80 && p[0] as i32 > p[2] as i32 + 80;
    assert!(count_where(&rgb, size, (x - 3, y - 3, x + 4, y + 4), red) > 10);
    assert_eq!(
        count_where(&rgb, size, (x - 3, y - 3, x + 4, y + 4), is_green),
        0
    );
}

#[test]
fn bad_inputs_are_skipped_with_warnings() {
    let scene = scenes::load("single_arm_shelf").unwrap();
    let panda = builtin::panda();
    let mut nan_pose = can_grasp();
    nan_pose.translation.vector.x = f64::NAN;
    let render = SceneRender::new(&scene)
        .grasp(nan_pose, &Gripper::franka_hand(), Verdict::Colliding)
        .grasp(can_grasp(), &Gripper::franka_hand(), Verdict::Feasible)
        .arm(&panda, &Isometry3::identity(), &[0.0; 3], ARM_COLOUR)
        .arm(
            &panda,
            &Isometry3::identity(),
            &vec![f64::INFINITY; panda.dof()],
            ARM_COLOUR,
        )
        .cloud(&[Point3::new(0.7, 0.0, 0.8), Point3::new(f64::NAN, 0.0, 0.0)]);
    let (_, report) = render.render_rgb((300, 300)).unwrap();
    assert_eq!(
        (
            report.skipped_grasps,
            report.skipped_arms,
            report.skipped_points
        ),
        (1, 2, 1)
    );
    assert_eq!(report.warnings.len(), 3);
    assert!(
        report.warnings[0].starts_with("grasp 0"),
        "{:?}",
        report.warnings
    );
    assert!(
        report.warnings[1].contains("panda"),
        "{:?}",
        report.warnings
    );
    let err = render
        .save(&temp_png("render_small"), (100, 400))
        .unwrap_err();
    assert!(matches!(err, RenderError::Size { width: 100, .. }), "{err}");
}

/// `render --size 100000x100000` asked for a 30 GB buffer and aborted the process: sizes beyond
/// the limits are errors that state them, before anything is allocated.
#[test]
fn huge_sizes_are_refused_with_the_limits_before_allocating() {
    let scene = scenes::load("single_arm_shelf").unwrap();
    let render = SceneRender::new(&scene);
    for size in [
        (100_000, 100_000),
        (MAX_SIDE + 1, 400),
        (400, u32::MAX),
        (8000, 8000),
    ] {
        let err = render.layout(size).unwrap_err();
        assert!(
            matches!(err, RenderError::TooLarge { .. }),
            "{size:?}: {err}"
        );
        let text = err.to_string();
        assert!(
            text.contains("8192 pixels a side") && text.contains("40000000 pixels"),
            "{text}"
        );
        assert!(matches!(
            render.render_rgb(size).unwrap_err(),
            RenderError::TooLarge { .. }
        ));
    }
    let path = temp_png("render_huge");
    let err = render.save(&path, (100_000, 100_000)).unwrap_err();
    assert!(err.to_string().contains("100000x100000"), "{err}");
    assert!(!path.exists());
    // The limits themselves are accepted (only laid out here, not drawn).
    assert!(render.layout((MAX_SIDE, 4000)).is_ok());
    assert!(render.layout((MAX_SIDE, 160)).is_ok());
}

#[test]
fn verdicts_have_distinct_colours_and_follow_the_checks() {
    let c: Vec<_> = Verdict::ALL.iter().map(|v| v.colour()).collect();
    assert!(c[0] != c[1] && c[1] != c[2] && c[0] != c[2]);
    assert!(c[0].1 > c[0].0, "feasible is green");
    assert_eq!(Verdict::from_checks(false, true), Verdict::Unreachable);
    assert_eq!(Verdict::from_checks(true, false), Verdict::Colliding);
    assert_eq!(Verdict::from_checks(true, true), Verdict::Feasible);
    assert!(grasp_pose(Point3::origin(), Vector3::x(), Vector3::x()).is_none());
}

#[test]
fn arms_draw_their_spheres() {
    // Both UR5e arms of the dual-arm scene at home: arm-coloured pixels in every panel.
    let scene = scenes::load("dual_arm_box").unwrap();
    let ur5e = builtin::ur5e();
    let colour = RGBColor(200, 0, 200);
    let mut render = SceneRender::new(&scene);
    for r in scene.robots() {
        render = render.arm(&ur5e, &r.base, ur5e.home(), colour);
    }
    let size = (500, 400);
    let (rgb, report) = render.render_rgb(size).unwrap();
    assert_eq!(report.skipped_arms, 0);
    let purple = |p: &[u8]| p[0] > 100 && p[2] > 100 && p[1] < 60;
    for proj in render.layout(size).unwrap() {
        let (l, t, w, h) = proj.panel;
        assert!(
            count_where(&rgb, size, (l, t, l + w, t + h), purple) > 50,
            "{:?}",
            proj.view
        );
    }
}
