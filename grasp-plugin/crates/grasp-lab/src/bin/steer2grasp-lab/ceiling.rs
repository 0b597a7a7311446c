//! `steer2grasp-lab sampler-ceiling`: what the single-arm DDPM sampler loses on smoothed densities
//! of the held-out objects' ground-truth grasps (`grasp_lab::sampler_ceiling`).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::measure::{SingleArmSource, object_bar};
use grasp_core::robot::Gripper;
use grasp_eval::error::write_atomic;
use grasp_lab::sampler_ceiling::{Bandwidth, CeilingRow, sampler_ceiling};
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

/// The picture's x axis: the kernel size when one number describes every sweep point (both
/// parts equal, or one part zero throughout), else the sweep point's index.
fn sweep_axis(translation_mm: &[f64], rotation_deg: &[f64]) -> (&'static str, Vec<f64>) {
    if translation_mm == rotation_deg {
        (
            "kernel: mm per axis = degrees per component",
            translation_mm.to_vec(),
        )
    } else if rotation_deg.iter().all(|r| *r == 0.0) {
        (
            "kernel: translation, mm per axis (no rotation kernel)",
            translation_mm.to_vec(),
        )
    } else if translation_mm.iter().all(|t| *t == 0.0) {
        (
            "kernel: rotation, degrees per component (no translation kernel)",
            rotation_deg.to_vec(),
        )
    } else {
        (
            "sweep point (kernels in the order given)",
            (0..translation_mm.len()).map(|i| i as f64).collect(),
        )
    }
}

/// Pairs the two lists into bandwidths; their lengths must match and every entry must be a
/// finite, non-negative number.
fn bandwidths(translation_mm: &[f64], rotation_deg: &[f64]) -> Result<Vec<Bandwidth>, String> {
    if translation_mm.len() != rotation_deg.len() {
        return Err(format!(
            "--translation-mm has {} entries and --rotation-deg {}; they are paired, so give as many of each",
            translation_mm.len(),
            rotation_deg.len()
        ));
    }
    if translation_mm.is_empty() {
        return Err("give at least one bandwidth (--translation-mm and --rotation-deg)".into());
    }
    for (flag, values) in [
        ("--translation-mm", translation_mm),
        ("--rotation-deg", rotation_deg),
    ] {
        if let Some(v) = values.iter().find(|v| !v.is_finite() || **v < 0.0) {
            return Err(format!("{flag}: {v} is not a finite number ≥ 0"));
        }
    }
    Ok(translation_mm
        .iter()
        .zip(rotation_deg)
        .map(|(t, r)| Bandwidth {
            translation_m: t * 1e-3,
            rotation_rad: r.to_radians(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bandwidth_lists_must_pair_and_be_non_negative() {
        assert!(
            bandwidths(&[1.0, 2.0], &[1.0])
                .unwrap_err()
                .contains("paired")
        );
        assert!(bandwidths(&[], &[]).is_err());
        assert!(
            bandwidths(&[1.0], &[-2.0])
                .unwrap_err()
                .contains("--rotation-deg: -2")
        );
        let b = bandwidths(&[5.0], &[180.0]).unwrap();
        assert!((b[0].translation_m - 0.005).abs() < 1e-15);
        assert!((b[0].rotation_rad - std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn the_picture_uses_one_kernel_size_where_one_describes_the_sweep() {
        assert_eq!(sweep_axis(&[1.0, 2.0], &[1.0, 2.0]).1, vec![1.0, 2.0]);
        assert_eq!(sweep_axis(&[1.0, 2.0], &[0.0, 0.0]).1, vec![1.0, 2.0]);
        assert_eq!(sweep_axis(&[0.0, 0.0], &[3.0, 4.0]).1, vec![3.0, 4.0]);
        assert_eq!(sweep_axis(&[0.0, 5.0], &[5.0, 0.0]).1, vec![0.0, 1.0]);
    }
}
