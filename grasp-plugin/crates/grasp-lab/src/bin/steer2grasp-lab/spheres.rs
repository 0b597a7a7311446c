//! `steer2grasp-lab spheres`: regenerates a shipped arm's sphere file from its collision meshes
//! (a maintainer command), or measures a sphere file against those meshes.

use std::path::PathBuf;

use clap::Args;
use grasp_core::robot::SphereFile;
use grasp_core::robot::cover::{CoverConfig, cost, depth_inside, sample_surface};
use grasp_core::robot::meshes::{cover_surfaces, derived_sphere_file};

/// Arguments of `steer2grasp-lab spheres`.
#[derive(Args)]
pub struct SpheresArgs {
    /// The shipped arm: panda or ur5e.
    #[arg(long)]
    robot: String,
    /// Where the derived sphere file goes (e.g. grasp-plugin/robots/panda_spheres.toml);
    /// without it, the file is printed.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Total sphere count over the links (default: the shipped budget).
    #[arg(long)]
    budget: Option<usize>,
    /// Depth (m) by which every mesh surface point must lie inside a sphere.
    #[arg(long, default_value_t = CoverConfig::default().margin)]
    margin: f64,
    /// Instead of deriving spheres, measure this sphere file against the meshes: the share of
    /// area-weighted surface samples outside every sphere of their link, per link.
    #[arg(long, value_name = "FILE")]
    check: Option<PathBuf>,
    /// Surface samples per link for --check.
    #[arg(long, default_value_t = 20_000)]
    samples: usize,
}

/// Runs `steer2grasp-lab spheres`.
pub fn exec(args: &SpheresArgs) -> Result<(), String> {
    if let Some(file) = &args.check {
        return check(args, file);
    }
    let config = CoverConfig {
        margin: args.margin,
        ..CoverConfig::default()
    };
    let text = derived_sphere_file(&args.robot, args.budget, &config)
        .ok_or_else(|| format!("unknown robot '{}' (panda, ur5e)", args.robot))?;
    match &args.out {
        Some(path) => {
            std::fs::write(path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
            println!("wrote {}", path.display());
        }
        None => print!("{text}"),
    }
    Ok(())
}

fn check(args: &SpheresArgs, file: &PathBuf) -> Result<(), String> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let spheres =
        SphereFile::parse(&text, &file.display().to_string()).map_err(|e| e.to_string())?;
    let surfaces = cover_surfaces(&args.robot)
        .ok_or_else(|| format!("unknown robot '{}' (panda, ur5e)", args.robot))?;
    println!("link | spheres | surface outside | deepest uncovered (mm) | union volume (l)");
    let mut volume = 0.0;
    let (mut outside, mut total, mut mean_share) = (0usize, 0usize, 0.0);
    for (k, (link, tris)) in surfaces.iter().enumerate() {
        let balls: Vec<_> = spheres
            .links
            .iter()
            .filter(|l| &l.name == link)
            .flat_map(|l| l.spheres.iter())
            .map(|s| (nalgebra::Vector3::from(s.center), s.radius))
            .collect();
        let pts = sample_surface(tris, args.samples, k as u64);
        let depths: Vec<f64> = pts.iter().map(|p| depth_inside(&balls, p)).collect();
        let out = depths.iter().filter(|d| **d < 0.0).count();
        let worst = depths.iter().copied().fold(f64::INFINITY, f64::min);
        outside += out;
        total += pts.len();
        mean_share += out as f64 / pts.len() as f64;
        let v = cost(&balls);
        volume += v;
        println!(
            "{link} | {} | {:.1} % | {:.1} | {:.2}",
            balls.len(),
            100.0 * out as f64 / pts.len() as f64,
            (-worst).max(0.0) * 1000.0,
            v * 1000.0
        );
    }
    println!(
        "all links: {:.1} % of samples outside (mean of links {:.1} %), union volume {:.2} l",
        100.0 * outside as f64 / total as f64,
        100.0 * mean_share / surfaces.len() as f64,
        volume * 1000.0
    );
    Ok(())
}
