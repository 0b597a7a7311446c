//! `steer2grasp-lab sampler-ceiling`: what the single-arm DDPM sampler loses on smoothed densities
//! of the held-out objects' ground-truth grasps (`grasp_lab::sampler_ceiling`).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::measure::{SingleArmSource, object_bar};
use grasp_core::robot::Gripper;
use grasp_eval::error::write_atomic;
use grasp_lab::sampler_ceiling::{CeilingRow, bandwidths, sampler_ceiling, sweep_axis};
use grasp_priors::DdpmSchedule;
use grasp_viz::plot::line::{LinePlot, Series};

/// Arguments of `steer2grasp-lab sampler-ceiling`.
#[derive(Args)]
pub struct CeilingArgs {
    /// Dataset objects and ε-network.
    #[command(flatten)]
    source: SingleArmSource,
    /// Output folder: sampler_ceiling.json and sampler_ceiling.png.
    #[arg(long, default_value = "sampler_ceiling")]
    out: PathBuf,
    /// Kernel standard deviations of translation, millimetres per axis, one per sweep point.
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 2.5, 5.0, 7.5, 10.0, 15.0])]
    translation_mm: Vec<f64>,
    /// Kernel standard deviations of rotation, degrees per rotation-vector component, paired
    /// with --translation-mm in order.
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 2.5, 5.0, 7.5, 10.0, 15.0])]
    rotation_deg: Vec<f64>,
    /// Samples hold-tested per object and sample set.
    #[arg(long, default_value_t = 50)]
    samples: usize,
    /// Fit steps of the third sample set (default: those of the ε-network's configuration).
    #[arg(long)]
    fit_steps: Option<usize>,
}

/// Runs `steer2grasp-lab sampler-ceiling`.
pub fn exec(args: &CeilingArgs) -> Result<(), String> {
    let bandwidths = bandwidths(&args.translation_mm, &args.rotation_deg)?;
    if args.samples == 0 {
        return Err("--samples must be at least 1".into());
    }
    let (objects, _, config) = args.source.load(&args.out)?;
    let fit_steps = args.fit_steps.unwrap_or(config.fit_steps);
    let schedule = DdpmSchedule::new(&config.schedule);
    let bar = object_bar(bandwidths.len() * objects.len());
    let started = Instant::now();
    let result = sampler_ceiling(
        &objects,
        &schedule,
        config.kappa,
        &Gripper::franka_hand(),
        &bandwidths,
        fit_steps,
        args.samples,
        args.source.seed,
        &mut || bar.inc(1),
    )
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    println!(
        "{} objects with a known grasp ({} without left out), {} samples each, T = {}, {} fit step(s), {:.0} s",
        result.objects,
        result.objects_without_positives,
        result.samples_per_object,
        result.num_steps,
        result.fit_steps,
        started.elapsed().as_secs_f64()
    );
    println!("  kernel (mm / deg)   exact draws   plain DDPM   DDPM + fit");
    for row in &result.rows {
        println!(
            "  {:>6.1} / {:<6.1}     {:>8.1} %   {:>8.1} %   {:>8.1} %",
            1e3 * row.bandwidth.translation_m,
            row.bandwidth.rotation_rad.to_degrees(),
            100.0 * row.density_hold_rate,
            100.0 * row.ddpm_hold_rate,
            100.0 * row.fit_hold_rate
        );
    }
    let json = args.out.join("sampler_ceiling.json");
    let text = serde_json::to_string_pretty(&result).map_err(|e| e.to_string())?;
    write_atomic(&json, text.as_bytes()).map_err(|e| e.to_string())?;
    println!("wrote {}", json.display());
    let (x_label, xs) = sweep_axis(&args.translation_mm, &args.rotation_deg);
    let line = |f: fn(&CeilingRow) -> f64| {
        xs.iter()
            .zip(&result.rows)
            .map(|(x, r)| (*x, 100.0 * f(r)))
            .collect::<Vec<_>>()
    };
    let png = args.out.join("sampler_ceiling.png");
    LinePlot::new("Hold rate on the smoothed ground truth")
        .x_label(x_label)
        .y_label("samples that hold (%)")
        .add(
            Series::new("exact draws", line(|r| r.density_hold_rate))
                .markers(true)
                .width(2),
        )
        .add(
            Series::new("plain DDPM", line(|r| r.ddpm_hold_rate))
                .markers(true)
                .width(2),
        )
        .add(
            Series::new("DDPM + fit step", line(|r| r.fit_hold_rate))
                .markers(true)
                .width(2),
        )
        .save(&png, (900, 560))
        .map_err(|e| format!("{}: {e}", png.display()))?;
    println!("wrote {}", png.display());
    Ok(())
}
