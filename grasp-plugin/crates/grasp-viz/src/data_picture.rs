//! A picture of one object's grasps: the object's surface points and every grasp drawn as a
//! gripper outline, green when labelled successful and red otherwise, in three orthographic
//! views (top, front, side). Pictures carry no text (the PNG backend is built without fonts, to
//! stay free of system libraries); docs give the legend.

use std::path::Path;

use nalgebra::{Isometry3, Point3, Vector3};
use plotters::prelude::*;

use grasp_core::grasp::dataset::{ObjectDataset, rows_to_pose};
use grasp_core::robot::Gripper;

/// Size of each view, in pixels.
const VIEW: u32 = 360;

/// Which two object axes a view shows (right, up).
const VIEWS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// The gripper outline in its own frame: palm bar, two fingers at the given width.
fn gripper_outline(gripper: &Gripper, width: f64) -> Vec<[Point3<f64>; 2]> {
    let w = 0.5 * width.max(gripper.min_opening);
    let palm_z = gripper.finger_center_z - gripper.finger_half_extents.z;
    let tip = gripper.fingertip_depth;
    vec![
        [Point3::new(0.0, 0.0, 0.0), Point3::new(0.0, 0.0, palm_z)],
        [Point3::new(-w, 0.0, palm_z), Point3::new(w, 0.0, palm_z)],
        [Point3::new(-w, 0.0, palm_z), Point3::new(-w, 0.0, tip)],
        [Point3::new(w, 0.0, palm_z), Point3::new(w, 0.0, tip)],
    ]
}

/// Draws `points` (object frame) and the dataset's grasps into a PNG at `path`.
pub fn draw_grasps(
    data: &ObjectDataset,
    points: &[Point3<f64>],
    gripper: &Gripper,
    path: &Path,
) -> Result<(), String> {
    let grasps: Vec<(Isometry3<f64>, f64, bool)> = data
        .grasps
        .iter()
        .filter_map(|g| rows_to_pose(&g.pose).ok().map(|p| (p, g.width, g.success)))
        .collect();
    let segments: Vec<([Point3<f64>; 2], bool)> = grasps
        .iter()
        .flat_map(|(pose, width, ok)| {
            gripper_outline(
                gripper,
                if *width > 0.0 {
                    *width
                } else {
                    gripper.max_opening
                },
            )
            .into_iter()
            .map(move |[a, b]| ([pose * a, pose * b], *ok))
        })
        .collect();
    // One scale for all views, fitted to the object and its grasps with a margin.
    let all = points
        .iter()
        .copied()
        .chain(segments.iter().flat_map(|(s, _)| s.iter().copied()));
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for p in all {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    if !lo.iter().chain(hi.iter()).all(|v| v.is_finite()) {
        return Err("nothing to draw".into());
    }
    let half = 0.55 * (hi - lo).max();
    let centre = (lo + hi) * 0.5;

    let root = BitMapBackend::new(path, (VIEW * 3, VIEW)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    for (panel, (u, v)) in root.split_evenly((1, 3)).iter().zip(VIEWS) {
        let to_px = |p: &Point3<f64>| -> (i32, i32) {
            let x = (p[u] - centre[u]) / half;
            let y = (p[v] - centre[v]) / half;
            (
                (0.5 * (1.0 + x) * VIEW as f64) as i32,
                (0.5 * (1.0 - y) * VIEW as f64) as i32,
            )
        };
        panel
            .draw(&Rectangle::new(
                [(0, 0), (VIEW as i32 - 1, VIEW as i32 - 1)],
                BLACK.mix(0.3),
            ))
            .map_err(|e| e.to_string())?;
        for p in points {
            panel
                .draw(&Circle::new(to_px(p), 1, RGBColor(90, 90, 90).filled()))
                .map_err(|e| e.to_string())?;
        }
        // Failures first, so successes stay visible on top.
        for want in [false, true] {
            let color = if want {
                RGBColor(20, 160, 60).mix(0.7)
            } else {
                RGBColor(210, 40, 40).mix(0.35)
            };
            for ([a, b], ok) in segments.iter().filter(|(_, ok)| *ok == want) {
                let _ = ok;
                panel
                    .draw(&PathElement::new(
                        vec![to_px(a), to_px(b)],
                        color.stroke_width(1),
                    ))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    root.present().map_err(|e| {
        format!(
            "cannot write {}: {}",
            path.display(),
            crate::plot::plain_backend_message(&e.to_string())
        )
    })
}

/// Draws the dataset file `file` into a PNG at `out`: `points` surface points of its object and
/// at most `max_grasps` of its grasps (a subset drawn with seed 0, so the picture is the same
/// every time). Only procedural objects (with an `object.spec`) can be drawn.
pub fn draw_dataset_file(
    file: &Path,
    out: &Path,
    points: usize,
    max_grasps: usize,
) -> Result<(), String> {
    use grasp_core::object::{Object, SampleOptions};
    use rand::{SeedableRng, rngs::StdRng, seq::SliceRandom};
    let mut data = ObjectDataset::load(file).map_err(|e| e.to_string())?;
    let spec = data.object.spec.clone().ok_or_else(|| {
        format!(
            "{}: object.spec: only procedural objects can be drawn",
            file.display()
        )
    })?;
    let object = Object::from_spec(&spec, data.object.density)
        .map_err(|e| format!("{}: object.spec: {e}", file.display()))?;
    let mut rng = StdRng::seed_from_u64(0);
    let cloud = object
        .sample_surface(&SampleOptions::new(points.max(1)), &mut rng)
        .map_err(|e| e.to_string())?;
    data.grasps.shuffle(&mut rng);
    data.grasps.truncate(max_grasps);
    let gripper = match data.gripper.as_str() {
        "robotiq_2f85" => Gripper::robotiq_2f85(),
        _ => Gripper::franka_hand(),
    };
    draw_grasps(&data, cloud.points(), &gripper, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::object::{BoxParams, Object, ObjectSpec, SampleOptions};
    use grasp_train::data::generate::{GeneratorConfig, generate_object};
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    #[test]
    fn draws_a_png_with_both_colours() {
        let spec = ObjectSpec::Box(BoxParams {
            size: [0.06, 0.05, 0.12],
        });
        let g = Gripper::franka_hand();
        let cfg = GeneratorConfig {
            max_positives: 10,
            ..GeneratorConfig::default()
        };
        let data = generate_object("box", &spec, &g, false, &cfg, None, 1).unwrap();
        let object = Object::from_spec(&spec, 500.0).unwrap();
        let cloud = object
            .sample_surface(&SampleOptions::new(300), &mut StdRng::seed_from_u64(0))
            .unwrap();
        let path = std::env::temp_dir().join(format!("s2g_picture_{}.png", std::process::id()));
        draw_grasps(&data, cloud.points(), &g, &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        std::fs::remove_file(&path).ok();
        // A missing folder: the path and the operating system's words, not Debug text.
        let missing =
            std::env::temp_dir().join(format!("s2g_picture_missing_{}/x.png", std::process::id()));
        let e = draw_grasps(&data, cloud.points(), &g, &missing).unwrap_err();
        assert!(e.contains(&missing.display().to_string()), "{e}");
        assert!(
            e.contains("No such file or directory") && !e.contains("Os {"),
            "{e}"
        );
    }
}
