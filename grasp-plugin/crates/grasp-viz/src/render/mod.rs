//! Software rendering of a grasping scene to PNG: obstacles, the object and its point cloud,
//! grippers at grasp poses coloured by verdict, and robot arms as their collision spheres, in
//! four orthographic views (iso, top, front, side) on a 2×2 grid, or a chosen subset of them.
//! [`run`] draws the run records of `steer2grasp generate`. The pictures show the scenes of
//! Sec. V-B and the grasps of the methods of Secs. IV and V-A, coloured by the reachability and
//! collision verdicts that the Reach and Coll metrics of Sec. V-C count.
//!
//! May depend on [`crate::plot`] (PNG writing, the font), `grasp-core` (scenes, robots,
//! grippers, the object's cloud), `grasp-steer` (the run-record schema, in [`run`] only) and
//! plotters; not on the priors, physics or evaluation.
//!
//! Rendering is a painter's algorithm on flat-shaded primitives: every face, sphere, cloud
//! point and line is projected, sorted far to near and drawn with plotters, so near things
//! cover far ones. Obstacles are drawn see-through (α = [`OBSTACLE_ALPHA`]) because shelves
//! and walls would otherwise hide the grasps the picture is about; planes become floor grids.
//!
//! ```no_run
//! use grasp_viz::render::{SceneRender, Verdict};
//! use grasp_core::robot::{Gripper, builtin};
//! use grasp_core::scene;
//! use nalgebra::Isometry3;
//! let scene = scene::builtin::load("single_arm_shelf").unwrap();
//! let panda = builtin::panda();
//! let q = vec![0.0; panda.dof()];
//! let grasp = Isometry3::translation(0.6, 0.05, 0.77);
//! SceneRender::new(&scene)
//!     .grasp(grasp, &Gripper::franka_hand(), Verdict::Feasible)
//!     .arm(&panda, &scene.robots()[0].base, &q, Verdict::Feasible.colour())
//!     .title("single_arm_shelf")
//!     .save(std::path::Path::new("scene.png"), (1000, 800))
//!     .unwrap();
//! ```
//!
//! Bad inputs never panic: grasps with non-finite poses, arms whose configuration does not
//! fit the robot and non-finite cloud points are left out and counted in the [`RenderReport`].

#![warn(missing_docs)]

pub mod geometry;
pub mod run;
pub mod view;

use std::path::Path;

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
pub use plotters::style::RGBColor;

use crate::plot::font::{Anchor, TextStyle, draw_text, text_size};
use crate::plot::{PlotError, write_rgb_png};
use geometry::{Prim, gripper_prims, object_prims, obstacle_prims, plane_grid};
use grasp_core::robot::{Gripper, Robot};
use grasp_core::scene::{ObstacleGeometry, Scene};
pub use view::{Projection, View};

/// Opacity of obstacle faces.
pub const OBSTACLE_ALPHA: f64 = 0.45;
/// Obstacle colour (before shading).
pub const OBSTACLE_COLOUR: RGBColor = RGBColor(150, 155, 165);
/// Object colour.
pub const OBJECT_COLOUR: RGBColor = RGBColor(70, 110, 200);
/// Point-cloud colour.
pub const CLOUD_COLOUR: RGBColor = RGBColor(40, 40, 40);
/// Floor-grid colour.
pub const GRID_COLOUR: RGBColor = RGBColor(205, 205, 205);
/// Default colour of arms added without a verdict in mind.
pub const ARM_COLOUR: RGBColor = RGBColor(120, 120, 200);
/// Smallest accepted picture side; below it the four panels are too small to read.
pub const MIN_SIDE: u32 = 160;
/// Largest accepted picture side.
pub const MAX_SIDE: u32 = 8192;
/// Largest accepted picture area in pixels (40 megapixels: a 120 MB RGB buffer).
pub const MAX_PIXELS: u64 = 40_000_000;

/// Checks a requested render size against [`MIN_SIDE`], [`MAX_SIDE`] and [`MAX_PIXELS`] before
/// anything is allocated for it.
fn check_size((width, height): (u32, u32)) -> Result<(), RenderError> {
    if width < MIN_SIDE || height < MIN_SIDE {
        return Err(RenderError::Size {
            width,
            height,
            min: MIN_SIDE,
        });
    }
    if width > MAX_SIDE || height > MAX_SIDE || width as u64 * height as u64 > MAX_PIXELS {
        return Err(RenderError::TooLarge {
            width,
            height,
            max_side: MAX_SIDE,
            max_pixels: MAX_PIXELS,
        });
    }
    Ok(())
}

/// The outcome of a grasp, which picks its gripper's colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// Reachable and collision-free: green.
    Feasible,
    /// Reachable, but the arm or gripper collides: orange.
    Colliding,
    /// No IK solution: red.
    Unreachable,
}

impl Verdict {
    /// All verdicts, in legend order.
    pub const ALL: [Verdict; 3] = [Verdict::Feasible, Verdict::Colliding, Verdict::Unreachable];

    /// The verdict's colour.
    pub fn colour(self) -> RGBColor {
        match self {
            Verdict::Feasible => RGBColor(30, 170, 60),
            Verdict::Colliding => RGBColor(245, 150, 20),
            Verdict::Unreachable => RGBColor(215, 35, 35),
        }
    }

    /// The legend label.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Feasible => "feasible",
            Verdict::Colliding => "reachable, colliding",
            Verdict::Unreachable => "unreachable",
        }
    }

    /// The verdict from an IK result and a collision check: unreachability wins.
    pub fn from_checks(reachable: bool, collision_free: bool) -> Verdict {
        match (reachable, collision_free) {
            (false, _) => Verdict::Unreachable,
            (true, false) => Verdict::Colliding,
            (true, true) => Verdict::Feasible,
        }
    }
}

/// What a render left out.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RenderReport {
    /// Grasps skipped (non-finite pose or opening).
    pub skipped_grasps: usize,
    /// Arms skipped (configuration of the wrong length or non-finite, non-finite base).
    pub skipped_arms: usize,
    /// Cloud points skipped for being non-finite.
    pub skipped_points: usize,
    /// One line per skipped grasp or arm, saying which and why.
    pub warnings: Vec<String>,
}

/// Why a render failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The picture is too small.
    #[error("render size {width}x{height} is too small (at least {min}x{min} pixels)")]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Minimum side.
        min: u32,
    },
    /// The picture is too large to hold in memory.
    #[error(
        "render size {width}x{height} is too large (at most {max_side} pixels a side and {max_pixels} pixels in all, e.g. 1000x800 or 4000x3000); ask for a smaller size"
    )]
    TooLarge {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// [`MAX_SIDE`].
        max_side: u32,
        /// [`MAX_PIXELS`].
        max_pixels: u64,
    },
    /// Drawing or writing failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// A gripper to draw.
#[derive(Debug, Clone)]
struct GraspItem {
    pose: Isometry3<f64>,
    gripper: Gripper,
    width: Option<f64>,
    verdict: Verdict,
}

/// An arm to draw.
#[derive(Debug, Clone)]
struct ArmItem<'a> {
    robot: &'a Robot,
    base: Isometry3<f64>,
    q: Vec<f64>,
    colour: RGBColor,
}

/// A scene picture under construction; see the [module docs](self).
#[derive(Debug, Clone)]
pub struct SceneRender<'a> {
    scene: &'a Scene,
    cloud: Vec<Point3<f64>>,
    scene_cloud: bool,
    grasps: Vec<GraspItem>,
    arms: Vec<ArmItem<'a>>,
    title: String,
    views: Vec<View>,
}

impl<'a> SceneRender<'a> {
    /// A render of `scene`'s obstacles and object (and its point cloud, if it has one).
    pub fn new(scene: &'a Scene) -> Self {
        SceneRender {
            scene,
            cloud: Vec::new(),
            scene_cloud: true,
            grasps: Vec::new(),
            arms: Vec::new(),
            title: String::new(),
            views: View::ALL.to_vec(),
        }
    }

    /// Adds world-frame cloud points (drawn dark grey, on top of the scene's own cloud).
    pub fn cloud(mut self, points: &[Point3<f64>]) -> Self {
        self.cloud.extend_from_slice(points);
        self
    }

    /// Whether to draw the scene file's point cloud (default: yes).
    pub fn scene_cloud(mut self, on: bool) -> Self {
        self.scene_cloud = on;
        self
    }

    /// Adds a gripper, fully open, at a world grasp pose (GraspGen frame: +Z approach, X closing).
    pub fn grasp(self, pose: Isometry3<f64>, gripper: &Gripper, verdict: Verdict) -> Self {
        self.grasp_with_width(pose, gripper, None, verdict)
    }

    /// Adds a gripper at a given opening width (clamped to the gripper's range; `None` = open).
    pub fn grasp_with_width(
        mut self,
        pose: Isometry3<f64>,
        gripper: &Gripper,
        width: Option<f64>,
        verdict: Verdict,
    ) -> Self {
        self.grasps.push(GraspItem {
            pose,
            gripper: gripper.clone(),
            width,
            verdict,
        });
        self
    }

    /// Adds an arm at joint configuration `q` on `base`, drawn as its collision spheres (the
    /// robot's gripper spheres included, fully open) in `colour`.
    pub fn arm(
        mut self,
        robot: &'a Robot,
        base: &Isometry3<f64>,
        q: &[f64],
        colour: RGBColor,
    ) -> Self {
        self.arms.push(ArmItem {
            robot,
            base: *base,
            q: q.to_vec(),
            colour,
        });
        self
    }

    /// Chooses the panels, in order (duplicates dropped; empty = all four). One view fills the
    /// picture, two sit side by side, three or four share a 2×2 grid.
    pub fn views(mut self, views: &[View]) -> Self {
        let mut chosen = Vec::new();
        for v in views {
            if !chosen.contains(v) {
                chosen.push(*v);
            }
        }
        self.views = if chosen.is_empty() {
            View::ALL.to_vec()
        } else {
            chosen
        };
        self
    }

    /// Sets the title drawn over the panels.
    pub fn title(mut self, title: &str) -> Self {
        self.title = title.to_string();
        self
    }

    /// Everything as world primitives, with the report of what was skipped.
    fn primitives(&self) -> (Vec<Prim>, RenderReport) {
        let mut report = RenderReport::default();
        let mut prims = Vec::new();
        for o in self.scene.obstacles() {
            prims.extend(obstacle_prims(o, OBSTACLE_COLOUR, OBSTACLE_ALPHA));
        }
        let object = self.scene.object();
        prims.extend(object_prims(&object.pose, &object.geometry, OBJECT_COLOUR));
        let scene_points = self
            .scene
            .point_cloud()
            .filter(|_| self.scene_cloud)
            .map(|c| c.points())
            .unwrap_or(&[]);
        for p in scene_points.iter().chain(&self.cloud) {
            if p.iter().all(|c| c.is_finite()) {
                prims.push(Prim::Dot {
                    at: *p,
                    colour: CLOUD_COLOUR,
                });
            } else {
                report.skipped_points += 1;
            }
        }
        for (i, g) in self.grasps.iter().enumerate() {
            let finite = g
                .pose
                .translation
                .vector
                .iter()
                .chain(g.pose.rotation.coords.iter())
                .all(|v| v.is_finite());
            if !finite || g.width.is_some_and(|w| !w.is_finite()) {
                report.skipped_grasps += 1;
                report
                    .warnings
                    .push(format!("grasp {i}: non-finite pose or width, not drawn"));
                continue;
            }
            let gr = &g.gripper;
            let width = g
                .width
                .unwrap_or(gr.max_opening)
                .clamp(gr.min_opening, gr.max_opening);
            match gr.solids(width) {
                Ok(solids) => {
                    let palm_bottom = gr.palm.center.z - gr.palm.half_extents.z;
                    prims.extend(gripper_prims(
                        &g.pose,
                        &solids,
                        palm_bottom,
                        g.verdict.colour(),
                    ));
                }
                Err(e) => {
                    report.skipped_grasps += 1;
                    report.warnings.push(format!("grasp {i}: {e}"));
                }
            }
        }
        for (i, a) in self.arms.iter().enumerate() {
            let opening = a.robot.gripper().map(|g| g.max_opening).unwrap_or(0.0);
            let base_ok = a
                .base
                .translation
                .vector
                .iter()
                .chain(a.base.rotation.coords.iter())
                .all(|v| v.is_finite());
            let centres = if base_ok {
                a.robot
                    .sphere_centres(&a.base, &a.q, opening)
                    .map_err(|e| e.to_string())
            } else {
                Err("non-finite base pose".to_string())
            };
            match centres {
                Ok(centres) => {
                    for (c, r) in centres.into_iter().zip(a.robot.sphere_radii()) {
                        prims.push(Prim::Ball {
                            centre: c,
                            radius: r,
                            colour: a.colour,
                        });
                    }
                }
                Err(e) => {
                    report.skipped_arms += 1;
                    report
                        .warnings
                        .push(format!("arm {i} ({}): {e}, not drawn", a.robot.name()));
                }
            }
        }
        // Planes last: their grids cover the bounded content.
        let cover: Vec<Point3<f64>> = prims
            .iter()
            .flat_map(|p| p.extent())
            .map(|(p, _)| p)
            .collect();
        for o in self.scene.obstacles() {
            if let ObstacleGeometry::HalfSpace { normal } = o.geometry() {
                let n = Unit::new_normalize(o.pose().rotation * normal.into_inner());
                prims.extend(plane_grid(
                    &(o.pose() * Point3::origin()),
                    &n,
                    &cover,
                    GRID_COLOUR,
                ));
            }
        }
        (prims, report)
    }

    /// The panel layout for a picture of `size`: one [`Projection`] per chosen [`View`] (all
    /// four by default, see [`SceneRender::views`]), fitted to the scene's bounded contents (so
    /// callers can annotate or check pixels).
    pub fn layout(&self, size: (u32, u32)) -> Result<Vec<Projection>, RenderError> {
        let (prims, _) = self.primitives();
        self.layout_of(&prims, size)
    }

    fn layout_of(
        &self,
        prims: &[Prim],
        (w, h): (u32, u32),
    ) -> Result<Vec<Projection>, RenderError> {
        check_size((w, h))?;
        let s = text_scale((w, h));
        let top = if self.title.is_empty() {
            0
        } else {
            text_size(&self.title, s + 1).1 as i32 + 8 * s as i32
        };
        let bottom = legend_height(s);
        let n = self.views.len().max(1) as i32;
        let cols = if n == 1 { 1 } else { 2 };
        let rows = (n + cols - 1) / cols;
        let (pw, ph) = (w as i32 / cols, (h as i32 - top - bottom) / rows);
        let extent: Vec<(Point3<f64>, f64)> = prims.iter().flat_map(|p| p.extent()).collect();
        Ok(self
            .views
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let panel = ((k as i32 % cols) * pw, top + (k as i32 / cols) * ph, pw, ph);
                Projection::fit(*v, panel, &extent)
            })
            .collect())
    }

    /// Draws the picture onto `area` (whose full size is used).
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<RenderReport, RenderError> {
        let size = area.dim_in_pixel();
        let (prims, report) = self.primitives();
        let layout = self.layout_of(&prims, size)?;
        let s = text_scale(size);
        area.fill(&WHITE)
            .map_err(|e| PlotError::Draw(e.to_string()))?;
        for proj in &layout {
            view::draw_panel(area, proj, &prims, s)?;
        }
        if !self.title.is_empty() {
            draw_text(
                area,
                &self.title,
                (size.0 as i32 / 2, 4 * s as i32),
                &TextStyle::new(s + 1).anchor(Anchor::TopCentre),
            )?;
        }
        self.draw_legend(area, size, s)?;
        Ok(report)
    }

    /// The colour key along the bottom edge: verdicts, then object, cloud and obstacles.
    fn draw_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        size: (u32, u32),
        s: u32,
    ) -> Result<(), PlotError> {
        let si = s as i32;
        let y = size.1 as i32 - legend_height(s) + 4 * si;
        let mut x = 6 * si;
        let mut entries: Vec<(&str, RGBColor)> = Verdict::ALL
            .iter()
            .map(|v| (v.label(), v.colour()))
            .collect();
        entries.extend([
            ("object", OBJECT_COLOUR),
            ("cloud", CLOUD_COLOUR),
            ("obstacle", OBSTACLE_COLOUR),
        ]);
        let mut arm_colours: Vec<RGBColor> = Vec::new();
        for a in &self.arms {
            if !arm_colours.contains(&a.colour)
                && !Verdict::ALL.iter().any(|v| v.colour() == a.colour)
            {
                arm_colours.push(a.colour);
            }
        }
        if let Some(c) = arm_colours.first() {
            entries.push(("arm", *c));
        }
        // One line: at a smaller text scale if the labels would run off the right edge.
        let width = |s: u32| {
            entries
                .iter()
                .map(|(l, _)| text_size("A", s).1 as i32 + 13 * s as i32 + text_size(l, s).0 as i32)
                .sum::<i32>()
        };
        let s = if s > 1 && x + width(s) > size.0 as i32 {
            s - 1
        } else {
            s
        };
        let si = s as i32;
        let box_h = text_size("A", s).1 as i32;
        for (label, colour) in entries {
            area.draw(&Rectangle::new(
                [(x, y), (x + box_h, y + box_h - 2 * si)],
                colour.filled(),
            ))
            .map_err(|e| PlotError::Draw(e.to_string()))?;
            x += box_h + 3 * si;
            draw_text(area, label, (x, y), &TextStyle::new(s))?;
            x += text_size(label, s).0 as i32 + 10 * si;
        }
        Ok(())
    }

    /// Renders into a row-major RGB buffer of `size` (`3 * w * h` bytes).
    pub fn render_rgb(&self, size: (u32, u32)) -> Result<(Vec<u8>, RenderReport), RenderError> {
        check_size(size)?;
        let mut buf = vec![255u8; 3 * size.0 as usize * size.1 as usize];
        let report = {
            let area = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            let r = self.draw(&area)?;
            area.present().map_err(|e| PlotError::Draw(e.to_string()))?;
            r
        };
        Ok((buf, report))
    }

    /// Renders into a PNG file of `size` pixels.
    pub fn save(&self, path: &Path, size: (u32, u32)) -> Result<RenderReport, RenderError> {
        // Rendering into memory first means a failed render never leaves a half-drawn file.
        let (rgb, report) = self.render_rgb(size)?;
        write_rgb_png(path, size, &rgb)?;
        Ok(report)
    }
}

/// Label scale for a render of this size.
fn text_scale((w, h): (u32, u32)) -> u32 {
    if w.min(h) >= 700 { 2 } else { 1 }
}

/// Height of the legend strip.
fn legend_height(s: u32) -> i32 {
    text_size("A", s).1 as i32 + 8 * s as i32
}

/// A grasp pose from a position, an approach direction (the gripper's +Z) and a closing
/// direction (its +X, made perpendicular to the approach); `None` if either is zero or they
/// are parallel.
pub fn grasp_pose(
    position: Point3<f64>,
    approach: Vector3<f64>,
    closing: Vector3<f64>,
) -> Option<Isometry3<f64>> {
    let z = approach.try_normalize(1e-12)?;
    let x = (closing - z * closing.dot(&z)).try_normalize(1e-12)?;
    let y = z.cross(&x);
    let m = nalgebra::Matrix3::from_columns(&[x, y, z]);
    let rot = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(m),
    );
    Some(Isometry3::from_parts(position.coords.into(), rot))
}

#[cfg(test)]
mod tests;
