//! `steer2grasp render`: a picture of a run record written by `steer2grasp generate`.

use std::path::PathBuf;

use clap::Args;

use grasp_viz::render::View;
use grasp_viz::render::run::{RunPicture, RunRenderOptions};

/// Arguments of `steer2grasp render`.
#[derive(Args)]
pub struct RenderArgs {
    /// The run record (JSON from `steer2grasp generate`).
    run: PathBuf,
    /// Where the PNG goes (written atomically).
    #[arg(long)]
    out: PathBuf,
    /// Panels, comma-separated, from iso, top, front, side; or `all`.
    #[arg(long, default_value = "all")]
    views: String,
    /// Picture size, WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1000x800")]
    size: String,
    /// Draw the arm(s) of this many grasps, feasible ones first, then by rank (0 = none).
    #[arg(long, default_value_t = 1)]
    arms: usize,
    /// Leave the object point cloud out.
    #[arg(long)]
    no_cloud: bool,
    /// The scene to draw in (built-in name or file), instead of the record's `scene.name`.
    #[arg(long)]
    scene: Option<String>,
    /// Picture title (default: scene, method and feasibility).
    #[arg(long)]
    title: Option<String>,
}

/// Parses `WIDTHxHEIGHT`.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--size: expected WIDTHxHEIGHT such as 1000x800, got {text:?}");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

/// Runs `steer2grasp render`.
pub fn exec(args: &RenderArgs) -> Result<(), String> {
    let views = View::parse_list(&args.views).map_err(|e| format!("--views: {e}"))?;
    let size = parse_size(&args.size)?;
    let options = RunRenderOptions {
        size,
        views,
        arms: args.arms,
        cloud: !args.no_cloud,
        title: args.title.clone(),
    };
    let picture = RunPicture::load(&args.run, args.scene.as_deref()).map_err(|e| e.to_string())?;
    let summary = picture
        .save(&args.out, &options)
        .map_err(|e| e.to_string())?;
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    let [feasible, colliding, unreachable] = summary.grasps;
    println!(
        "{}: {feasible} feasible, {colliding} colliding, {unreachable} unreachable grasp(s), {} arm(s) -> {}",
        args.run.display(),
        summary.arms,
        args.out.display()
    );
    Ok(())
}
