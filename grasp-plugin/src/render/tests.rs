//! Tests of the scene renderer.

use super::*;
use crate::plot::test_util::{png_size, temp_png};
use crate::robot::builtin;
use crate::scene::builtin as scenes;

/// A grasp in front of the shelf's can, approaching along +x, closing along y.
fn can_grasp() -> Isometry3<f64> {
    grasp_pose(Point3::new(0.58, 0.05, 0.77), Vector3::x(), Vector3::y()).unwrap()
}

fn is_green(px: &[u8]) -> bool {
    let (r, g, b) = (px[0] as i32, px[1] as i32, px[2] as i32);
    g > r + 40 && g > b + 40
}

fn count_where(rgb: &[u8], size: (u32, u32), rect: (i32, i32, i32, i32), pred: impl Fn(&[u8]) -> bool) -> usize {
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

#[test]
fn a_green_gripper_appears_where_the_grasp_is_in_the_top_view() {
    let scene = scenes::load("single_arm_shelf").unwrap();
    let size = (600, 500);
    let pose = can_grasp();
    let render = SceneRender::new(&scene).grasp(pose, &Gripper::franka_hand(), Verdict::Feasible);
    let (rgb, _) = render.render_rgb(size).unwrap();
    let top = render.layout(size).unwrap().into_iter().find(|p| p.view == View::Top).unwrap();
    // The palm centre, a few centimetres along the approach from the grasp origin.
    let palm = pose * Point3::new(0.0, 0.0, 0.06);
    let (x, y) = top.to_pixel(&palm);
    let near = count_where(&rgb, size, (x - 6, y - 6, x + 7, y + 7), is_green);
    assert!(near > 10, "only {near} green pixels around ({x}, {y})");
    // Without the grasp there is no green there: the pixels come from the gripper.
    let (bare, _) = SceneRender::new(&scene).render_rgb(size).unwrap();
    assert_eq!(count_where(&bare, size, (x - 6, y - 6, x + 7, y + 7), is_green), 0);
    // And nowhere far from the grasp in that panel.
    let (l, t, w, h) = top.panel;
    let all = count_where(&rgb, size, (l, t, l + w, t + h), is_green);
    let around = count_where(&rgb, size, (x - 40, y - 40, x + 40, y + 40), is_green);
    assert_eq!(all, around, "green pixels away from the grasp");
}

#[test]
fn near_things_cover_far_things() {
    // A red (unreachable) gripper above a green one, both under the top view's eye: the top
    // view must show red at the shared spot, the upper gripper being nearer.
    let scene = scenes::load("single_arm_shelf").unwrap();
    let size = (600, 500);
    let down = |z: f64| grasp_pose(Point3::new(0.2, -0.6, z), -Vector3::z(), Vector3::x()).unwrap();
    let g = Gripper::franka_hand();
    let render = SceneRender::new(&scene).grasp(down(0.5), &g, Verdict::Unreachable).grasp(down(0.3), &g, Verdict::Feasible);
    let (rgb, _) = render.render_rgb(size).unwrap();
    let top = render.layout(size).unwrap().into_iter().find(|p| p.view == View::Top).unwrap();
    let (x, y) = top.to_pixel(&(down(0.5) * Point3::new(0.0, 0.0, 0.06)));
    let red = |p: &[u8]| p[0] as i32 > p[1] as i32 + 80 && p[0] as i32 > p[2] as i32 + 80;
    assert!(count_where(&rgb, size, (x - 3, y - 3, x + 4, y + 4), red) > 10);
    assert_eq!(count_where(&rgb, size, (x - 3, y - 3, x + 4, y + 4), is_green), 0);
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
        .arm(&panda, &Isometry3::identity(), &vec![f64::INFINITY; panda.dof()], ARM_COLOUR)
        .cloud(&[Point3::new(0.7, 0.0, 0.8), Point3::new(f64::NAN, 0.0, 0.0)]);
    let (_, report) = render.render_rgb((300, 300)).unwrap();
    assert_eq!((report.skipped_grasps, report.skipped_arms, report.skipped_points), (1, 2, 1));
    assert_eq!(report.warnings.len(), 3);
    assert!(report.warnings[0].starts_with("grasp 0"), "{:?}", report.warnings);
    assert!(report.warnings[1].contains("panda"), "{:?}", report.warnings);
    let err = render.save(&temp_png("render_small"), (100, 400)).unwrap_err();
    assert!(matches!(err, RenderError::Size { width: 100, .. }), "{err}");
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
        assert!(count_where(&rgb, size, (l, t, l + w, t + h), purple) > 50, "{:?}", proj.view);
    }
}
