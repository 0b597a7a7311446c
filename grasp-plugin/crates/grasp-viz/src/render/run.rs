//! Pictures of run records ([`RunOutput`], written by `steer2grasp generate`): the scene's
//! obstacles and object, the object point cloud, every grasp's gripper(s) coloured by its
//! verdict, and the arm(s) of the best grasps at their joint configurations, as spheres.
//!
//! The record names its scene but does not contain it, so the scene is loaded again with
//! [`load_scene`] (a built-in name or a scene file path); [`RunPicture::load`] can be told
//! another scene instead, say when the record came from a file that has since moved.
//!
//! ```no_run
//! use grasp_viz::render::run::{RunPicture, RunRenderOptions};
//! let picture = RunPicture::load(std::path::Path::new("run.json"), None).unwrap();
//! let summary = picture.save(std::path::Path::new("scene.png"), &RunRenderOptions::default()).unwrap();
//! for w in &summary.warnings {
//!     eprintln!("warning: {w}");
//! }
//! ```
//!
//! Nothing here panics on bad input: unreadable files, malformed JSON, records of another
//! schema and unknown scenes are [`RunRenderError`]s that name the file and the field; grasps
//! and arms that cannot be drawn are left out with a warning.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3};

use super::{ARM_COLOUR, RenderError, RenderReport, SceneRender, Verdict, View};
use crate::plot::write_rgb_png;
use grasp_core::grasp::dataset::rows_to_pose;
use grasp_core::io::atomic::{check_writable, write_atomic_with};
use grasp_core::reward::CloudSource;
use grasp_core::robot::{Gripper, Robot, builtin};
use grasp_core::scene::Scene;
use grasp_steer::output::{GraspRecord, VerdictRecord};
use grasp_steer::{RunOutput, SCHEMA, load_scene};

/// Why a run record could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunRenderError {
    /// The record file could not be read.
    #[error("{path}: cannot read the run record: {message}")]
    Read {
        /// The record file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The file is not JSON, or not a run record (a field is missing or has the wrong type).
    #[error("{path}: not a valid run record: {message}")]
    Parse {
        /// The record file.
        path: PathBuf,
        /// The parser's message, which names the field and the line.
        message: String,
    },
    /// The record is of another schema (or has none).
    #[error(
        "{path}: field `schema` is {found}, expected \"{expected}\" (a record written by `steer2grasp generate`)"
    )]
    Schema {
        /// The record file.
        path: PathBuf,
        /// The value found, as JSON (`missing` when absent).
        found: String,
        /// [`SCHEMA`].
        expected: &'static str,
    },
    /// A field holds a value that cannot be drawn (say, a pose that is not a rigid transform).
    #[error("{path}: field `{field}`: {message}")]
    Field {
        /// The record file.
        path: PathBuf,
        /// The field, as a JSON path (`grasps[3].poses[0]`).
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// The scene could not be loaded.
    #[error(
        "{path}: scene {name:?} (field `scene.name`) cannot be loaded: {message}; pass the scene file with --scene"
    )]
    Scene {
        /// The record file.
        path: PathBuf,
        /// The scene name or path tried.
        name: String,
        /// Why it failed.
        message: String,
    },
    /// The picture could not be written.
    #[error("{path}: cannot write the picture: {message}")]
    Write {
        /// The picture file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Rendering failed (size too small, drawing error).
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// How to draw a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRenderOptions {
    /// Picture size in pixels.
    pub size: (u32, u32),
    /// The panels, in order (empty = all four).
    pub views: Vec<View>,
    /// Draw the arm(s) of this many grasps that have joint configurations, feasible grasps
    /// first, each verdict by rank (0 = no arms).
    pub arms: usize,
    /// Draw the object point cloud (the scene's own, or the surface sample the run used).
    pub cloud: bool,
    /// Picture title; `None` = scene, method and feasibility summary.
    pub title: Option<String>,
}

impl Default for RunRenderOptions {
    /// 1000 × 800 pixels, all four views, the best grasp's arm(s), with the cloud.
    fn default() -> Self {
        RunRenderOptions {
            size: (1000, 800),
            views: View::ALL.to_vec(),
            arms: 1,
            cloud: true,
            title: None,
        }
    }
}

/// What a saved picture holds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunRenderSummary {
    /// Grasps drawn per verdict, in [`Verdict::ALL`] order.
    pub grasps: [usize; 3],
    /// Arm configurations drawn.
    pub arms: usize,
    /// Cloud points drawn.
    pub cloud_points: usize,
    /// Everything left out, one line each.
    pub warnings: Vec<String>,
    /// The renderer's own report.
    pub report: RenderReport,
}

/// A grasp of the record, ready to draw.
#[derive(Debug, Clone)]
struct DrawnGrasp {
    /// Rank in the record.
    rank: usize,
    /// World gripper poses, in arm order.
    poses: Vec<Isometry3<f64>>,
    /// Joint configurations, in arm order (empty when the record has none).
    joints: Vec<Vec<f64>>,
    /// The verdict colouring the gripper(s).
    verdict: Verdict,
}

/// A run record with its scene and robots, ready to draw.
#[derive(Debug, Clone)]
pub struct RunPicture {
    run: RunOutput,
    scene: Scene,
    /// The robot of each arm of the record (`None` for a model the crate does not ship).
    robots: Vec<Option<Robot>>,
    /// The base of each arm, from the record.
    bases: Vec<Isometry3<f64>>,
    grasps: Vec<DrawnGrasp>,
    warnings: Vec<String>,
}

/// The verdict a record's verdicts colour a gripper with.
pub fn verdict_of(v: &VerdictRecord) -> Verdict {
    if v.feasible {
        return Verdict::Feasible;
    }
    let collision_free = v.collision_free_env
        && v.collision_free_self
        && v.collision_free_object
        && v.collision_free_inter.unwrap_or(true);
    // Infeasible but every listed check passed cannot happen in a record written by this
    // crate; colour it as colliding rather than claim it feasible.
    match Verdict::from_checks(v.reachable, collision_free) {
        Verdict::Feasible => Verdict::Colliding,
        other => other,
    }
}

/// Reads a run record, checking its schema before its fields.
pub fn load_run(path: &Path) -> Result<RunOutput, RunRenderError> {
    let text = std::fs::read_to_string(path).map_err(|e| RunRenderError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_run(&text, path)
}

/// Parses the text of a run record; `path` is only used in messages.
pub fn parse_run(text: &str, path: &Path) -> Result<RunOutput, RunRenderError> {
    let parse = |e: serde_json::Error| RunRenderError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let value: serde_json::Value = serde_json::from_str(text).map_err(parse)?;
    let schema = value.as_object().map(|o| o.get("schema"));
    match schema {
        None => {
            return Err(RunRenderError::Parse {
                path: path.to_path_buf(),
                message: "the top level is not a JSON object".into(),
            });
        }
        Some(Some(serde_json::Value::String(s))) if s == SCHEMA => {}
        Some(found) => {
            let found = found.map_or_else(|| "missing".to_string(), |v| v.to_string());
            return Err(RunRenderError::Schema {
                path: path.to_path_buf(),
                found,
                expected: SCHEMA,
            });
        }
    }
    // Parsing the text again (rather than the value) keeps line and column in messages.
    serde_json::from_str(text).map_err(parse)
}

/// Whether a record's scene name is a file path rather than a built-in name.
fn path_like(name: &str) -> bool {
    name.contains('/') || name.contains('\\') || name.ends_with(".toml") || name.ends_with(".json")
}

impl RunPicture {
    /// Reads the record at `path` and loads its scene: `scene` if given (a built-in name or a
    /// scene file), else the record's `scene.name`.
    pub fn load(path: &Path, scene: Option<&str>) -> Result<Self, RunRenderError> {
        let run = load_run(path)?;
        let name = scene.unwrap_or(&run.scene.name).to_string();
        if scene.is_none() && path_like(&name) && !Path::new(&name).is_file() {
            return Err(RunRenderError::Scene {
                path: path.to_path_buf(),
                name,
                message: "no such scene file".into(),
            });
        }
        let loaded = load_scene(&name).map_err(|e| RunRenderError::Scene {
            path: path.to_path_buf(),
            name: name.clone(),
            message: e.to_string(),
        })?;
        Self::new(run, loaded, path)
    }

    /// A record with an already loaded scene; `path` names the record in messages.
    ///
    /// Checks every grasp's poses (rigid transforms, one per arm of the record); grasps whose
    /// joint configurations do not fit their robot are still drawn, without arms.
    pub fn new(run: RunOutput, scene: Scene, path: &Path) -> Result<Self, RunRenderError> {
        let field = |field: String, message: String| RunRenderError::Field {
            path: path.to_path_buf(),
            field,
            message,
        };
        let mut warnings = Vec::new();
        if run.scene.robots.is_empty() {
            return Err(field("scene.robots".into(), "no robot listed".into()));
        }
        let mut robots = Vec::new();
        let mut bases = Vec::new();
        for (k, r) in run.scene.robots.iter().enumerate() {
            bases.push(
                rows_to_pose(&r.base).map_err(|e| field(format!("scene.robots[{k}].base"), e))?,
            );
            let robot = builtin::by_name(&r.model);
            if robot.is_none() {
                warnings.push(format!("scene.robots[{k}].model: {:?} is not a built-in robot (panda, ur5e); its arm is not drawn", r.model));
            }
            robots.push(robot);
        }
        let arms = run.scene.robots.len();
        let mut grasps = Vec::with_capacity(run.grasps.len());
        for (i, g) in run.grasps.iter().enumerate() {
            grasps.push(Self::grasp(i, g, arms).map_err(|(f, m)| field(f, m))?);
        }
        Ok(RunPicture {
            run,
            scene,
            robots,
            bases,
            grasps,
            warnings,
        })
    }

    fn grasp(i: usize, g: &GraspRecord, arms: usize) -> Result<DrawnGrasp, (String, String)> {
        if g.poses.len() != arms {
            return Err((
                format!("grasps[{i}].poses"),
                format!("{} poses for {arms} arm(s)", g.poses.len()),
            ));
        }
        let poses = g
            .poses
            .iter()
            .enumerate()
            .map(|(k, p)| rows_to_pose(p).map_err(|e| (format!("grasps[{i}].poses[{k}]"), e)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(DrawnGrasp {
            rank: g.rank,
            poses,
            joints: g.joints.clone(),
            verdict: verdict_of(&g.verdicts),
        })
    }

    /// The record.
    pub fn run(&self) -> &RunOutput {
        &self.run
    }

    /// The scene the record was drawn in.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The default title: scene, method, grasp count and feasible fraction.
    pub fn default_title(&self) -> String {
        let s = &self.run.summary;
        format!(
            "{} - {} - {} grasps, {:.0}% feasible",
            self.run.scene.name,
            self.run.method,
            s.count,
            100.0 * s.feasible
        )
    }

    /// The cloud to draw: the scene's own (drawn by the renderer) or, if it has none, the
    /// object surface sample the run's evaluator used (same size and seed).
    fn extra_cloud(&self, warnings: &mut Vec<String>) -> Vec<Point3<f64>> {
        if self.scene.point_cloud().is_some() {
            return Vec::new();
        }
        let source = CloudSource::SceneOrSampled {
            points: self.run.config.cloud_points,
        };
        match source.resolve(&self.scene, self.run.config.seed) {
            Ok(c) => c.points().to_vec(),
            Err(e) => {
                warnings.push(format!("object cloud not drawn: {e}"));
                Vec::new()
            }
        }
    }

    /// The picture as a [`SceneRender`], with the warnings about what is left out.
    pub fn scene_render(&self, options: &RunRenderOptions) -> (SceneRender<'_>, RunRenderSummary) {
        let mut summary = RunRenderSummary {
            warnings: self.warnings.clone(),
            ..RunRenderSummary::default()
        };
        let title = options
            .title
            .clone()
            .unwrap_or_else(|| self.default_title());
        let mut render = SceneRender::new(&self.scene)
            .views(&options.views)
            .title(&title)
            .scene_cloud(options.cloud);
        if options.cloud {
            let cloud = self.extra_cloud(&mut summary.warnings);
            summary.cloud_points =
                cloud.len() + self.scene.point_cloud().map_or(0, |c| c.points().len());
            render = render.cloud(&cloud);
        }
        // Worst first, so feasible grippers are painted last where they tie in depth.
        let mut order: Vec<&DrawnGrasp> = self.grasps.iter().collect();
        order.sort_by_key(|g| {
            (
                std::cmp::Reverse(Verdict::ALL.iter().position(|v| *v == g.verdict)),
                std::cmp::Reverse(g.rank),
            )
        });
        for g in order {
            for (k, pose) in g.poses.iter().enumerate() {
                let gripper = self.robots[k]
                    .as_ref()
                    .and_then(|r| r.gripper().cloned())
                    .unwrap_or_else(Gripper::franka_hand);
                render = render.grasp(*pose, &gripper, g.verdict);
            }
            summary.grasps[Verdict::ALL
                .iter()
                .position(|v| *v == g.verdict)
                .unwrap_or(0)] += 1;
        }
        // Arms of the best grasps that have configurations: feasible ones first, then
        // colliding, then unreachable, each by rank.
        let mut ranked: Vec<&DrawnGrasp> = self
            .grasps
            .iter()
            .filter(|g| !g.joints.is_empty())
            .collect();
        ranked.sort_by_key(|g| (Verdict::ALL.iter().position(|v| *v == g.verdict), g.rank));
        for g in ranked.into_iter().take(options.arms) {
            for (k, q) in g.joints.iter().enumerate() {
                match (
                    self.robots.get(k).and_then(|r| r.as_ref()),
                    self.bases.get(k),
                ) {
                    (Some(robot), Some(base)) if q.len() == robot.dof() => {
                        render = render.arm(robot, base, q, ARM_COLOUR);
                        summary.arms += 1;
                    }
                    (Some(robot), Some(_)) => summary.warnings.push(format!(
                        "grasp rank {}: arm {k} has {} joint values, {} has {}; not drawn",
                        g.rank,
                        q.len(),
                        robot.name(),
                        robot.dof()
                    )),
                    _ => {}
                }
            }
        }
        (render, summary)
    }

    /// Renders into a row-major RGB buffer (`3 * w * h` bytes).
    pub fn render_rgb(
        &self,
        options: &RunRenderOptions,
    ) -> Result<(Vec<u8>, RunRenderSummary), RunRenderError> {
        let (render, mut summary) = self.scene_render(options);
        let (rgb, report) = render.render_rgb(options.size)?;
        summary.warnings.extend(report.warnings.iter().cloned());
        summary.report = report;
        Ok((rgb, summary))
    }

    /// Renders and writes a PNG atomically: into a temporary file beside `out`, then renamed
    /// over it, so a failed or interrupted render never leaves a partial picture.
    pub fn save(
        &self,
        out: &Path,
        options: &RunRenderOptions,
    ) -> Result<RunRenderSummary, RunRenderError> {
        let write_error = |e: grasp_core::io::atomic::AtomicWriteError| RunRenderError::Write {
            path: out.to_path_buf(),
            message: e.reason(),
        };
        // Before the render: a folder that is missing or a link in the way fails at once.
        check_writable(out).map_err(write_error)?;
        let (rgb, summary) = self.render_rgb(options)?;
        // The temporary ends in .png: the PNG encoder picks the format from the extension.
        write_atomic_with(out, ".png", |tmp: &Path| {
            write_rgb_png(tmp, options.size, &rgb)
        })
        .map_err(write_error)?;
        Ok(summary)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_and_json_errors_name_the_file_and_field() {
        let p = Path::new("runs/a.json");
        let e = parse_run("{ not json", p).unwrap_err();
        assert!(
            matches!(e, RunRenderError::Parse { .. }) && e.to_string().contains("runs/a.json"),
            "{e}"
        );
        let e = parse_run("[1, 2]", p).unwrap_err();
        assert!(e.to_string().contains("not a JSON object"), "{e}");
        let e = parse_run(r#"{"schema": "steer2grasp/eval-v1"}"#, p).unwrap_err();
        assert!(
            matches!(e, RunRenderError::Schema { .. }) && e.to_string().contains("eval-v1"),
            "{e}"
        );
        let e = parse_run(r#"{"grasps": []}"#, p).unwrap_err();
        assert!(e.to_string().contains("`schema` is missing"), "{e}");
        let e = parse_run(
            &format!(r#"{{"schema": "{SCHEMA}", "scene": {{"name": "x"}}}}"#),
            p,
        )
        .unwrap_err();
        assert!(
            matches!(e, RunRenderError::Parse { .. }) && e.to_string().contains("robots"),
            "{e}"
        );
    }

    #[test]
    fn verdict_colours_follow_the_record() {
        let v = VerdictRecord {
            reachable: true,
            collision_free_env: true,
            collision_free_self: true,
            collision_free_object: false,
            collision_free_inter: None,
            feasible: false,
            arms: Vec::new(),
        };
        assert_eq!(verdict_of(&v), Verdict::Colliding);
        assert_eq!(
            verdict_of(&VerdictRecord {
                reachable: false,
                ..v.clone()
            }),
            Verdict::Unreachable
        );
        assert_eq!(
            verdict_of(&VerdictRecord {
                collision_free_object: true,
                feasible: true,
                ..v.clone()
            }),
            Verdict::Feasible
        );
        assert_eq!(
            verdict_of(&VerdictRecord {
                collision_free_object: true,
                ..v
            }),
            Verdict::Colliding
        );
        assert!(
            path_like("scenes/a.toml") && path_like("x.json") && !path_like("single_shelf_top")
        );
    }
}
