//! `steer2grasp-lab denoise-error`: the single-arm ε-network's Tweedie error per level against the
//! exact ε of each object's positives (`grasp_lab::denoise_error`).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::measure::{SingleArmSource, object_bar};
use grasp_eval::error::write_atomic;
use grasp_lab::denoise_error::{ErrorSummary, denoise_errors};
use grasp_viz::plot::line::{LinePlot, Series};

/// Arguments of `steer2grasp-lab denoise-error`.
#[derive(Args)]
pub struct DenoiseArgs {
    /// Dataset objects and ε-network.
    #[command(flatten)]
    source: SingleArmSource,
    /// Output folder: denoise_error.json and denoise_error.png.
    #[arg(long, default_value = "denoise_error")]
    out: PathBuf,
    /// Positives drawn (with replacement) and noised per object and level.
    #[arg(long, default_value_t = 200)]
    draws: usize,
}

/// Runs `steer2grasp-lab denoise-error`.
pub fn exec(args: &DenoiseArgs) -> Result<(), String> {
    if args.draws == 0 {
        return Err("--draws must be at least 1".into());
    }
    let (objects, net, config) = args.source.load(&args.out)?;
    let bar = object_bar(objects.len());
    let started = Instant::now();
    let result = denoise_errors(
        &objects,
        &net,
        &config,
        args.draws,
        args.source.seed,
        &mut || bar.inc(1),
    )
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    println!(
        "{} objects with a known grasp, {} noised positives each per level, {:.0} s",
        result.objects,
        result.draws_per_object,
        started.elapsed().as_secs_f64()
    );
    println!(
        "  level   network median (mm / deg)   oracle median (mm / deg)   network worse in rotation"
    );
    for l in &result.levels {
        println!(
            "  {:>5}   {:>9.1} / {:<9.1}         {:>8.1} / {:<8.1}         {:>5.1} %",
            l.level,
            l.network.median_translation_mm,
            l.network.median_rotation_deg,
            l.oracle.median_translation_mm,
            l.oracle.median_rotation_deg,
            100.0 * l.network_worse_in_rotation
        );
    }
    let json = args.out.join("denoise_error.json");
    let text = serde_json::to_string_pretty(&result).map_err(|e| e.to_string())?;
    write_atomic(&json, text.as_bytes()).map_err(|e| e.to_string())?;
    println!("wrote {}", json.display());
    let line = |f: &dyn Fn(&grasp_lab::denoise_error::LevelErrors) -> f64| {
        result
            .levels
            .iter()
            .map(|l| (l.level as f64, f(l)))
            .collect::<Vec<_>>()
    };
    let mm = |s: &ErrorSummary| s.median_translation_mm;
    let deg = |s: &ErrorSummary| s.median_rotation_deg;
    let png = args.out.join("denoise_error.png");
    LinePlot::new("Median error of the Tweedie estimate per level")
        .x_label("level t (1 = last DDPM step)")
        .y_label("median error (mm or degrees)")
        .add(
            Series::new("network, mm", line(&|l| mm(&l.network)))
                .markers(true)
                .width(2),
        )
        .add(Series::new("exact ε, mm", line(&|l| mm(&l.oracle))).markers(true))
        .add(
            Series::new("network, degrees", line(&|l| deg(&l.network)))
                .markers(true)
                .width(2),
        )
        .add(Series::new("exact ε, degrees", line(&|l| deg(&l.oracle))).markers(true))
        .save(&png, (900, 560))
        .map_err(|e| format!("{}: {e}", png.display()))?;
    println!("wrote {}", png.display());
    Ok(())
}
