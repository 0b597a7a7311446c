//! `steer2grasp eval ablate`: the ablations of paper Fig. 5 on large-scale scenes — a τ sweep,
//! the reward-term ablation, the particle count and the steering-schedule density — each as a
//! markdown table, a CSV and a PNG plot in the output folder.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use grasp_eval::ablation::{
    AblationPoint, SweepOptions, particle_sweep, reward_term_ablation, schedule_sweep,
    temperature_sweep,
};
use grasp_eval::large_scale::{LargeScaleConfig, generate};
use grasp_eval::steer_runner::SteerRunner;
use grasp_train::data::pipeline::ArmKind;
use grasp_viz::plot::{BarChart, LinePlot};

use crate::prelude::ArmChoice;

/// One ablation.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Ablation {
    /// Temperature τ against constraint satisfaction, ESS and diversity (Fig. 5a).
    Tau,
    /// Without the collision terms, without the reachability term (Fig. 5b).
    Reward,
    /// Number of particles N against CS@all and time.
    Particles,
    /// Number of steering levels against CS@all and time.
    Schedule,
}

/// Arguments of `steer2grasp eval ablate`.
#[derive(Args)]
pub struct AblateArgs {
    /// Single or dual arm.
    #[arg(long, value_enum, default_value = "single")]
    arm: ArmChoice,
    /// Which ablations, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "tau,reward,particles,schedule"
    )]
    which: Vec<Ablation>,
    /// Large-scale objects.
    #[arg(long, default_value_t = 4)]
    objects: usize,
    /// Kept scenes per object.
    #[arg(long, default_value_t = 3)]
    scenes: usize,
    /// Grasps (pairs) per scene (paper: 50 single, 100 dual); the particle sweep sets its own.
    #[arg(long)]
    n: Option<usize>,
    /// Run seed (scenes and methods).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "ablation")]
    out: PathBuf,
}

fn pct(v: Option<f64>) -> f64 {
    100.0 * v.unwrap_or(f64::NAN)
}

/// `(x, CS@all %)`, `(x, ESS/N %)`, `(x, modes)` series of a sweep.
fn line_plot(
    title: &str,
    x_label: &str,
    xs: &[f64],
    points: &[AblationPoint],
    path: &std::path::Path,
) -> Result<(), String> {
    let series = |f: &dyn Fn(&AblationPoint) -> f64| {
        xs.iter()
            .copied()
            .zip(points.iter().map(f))
            .filter(|(_, y)| y.is_finite())
            .collect::<Vec<_>>()
    };
    LinePlot::new(title)
        .x_label(x_label)
        .y_label("%")
        .series("CS (all) %", series(&|p| pct(p.metrics.cs_at_all.value)))
        .series("Coll %", series(&|p| pct(p.metrics.coll.value)))
        .series("ESS/N %", series(&|p| pct(p.ess_fraction.value)))
        .series(
            "modes (count)",
            series(&|p| p.modes.value.unwrap_or(f64::NAN)),
        )
        .save(path, (760, 480))
        .map(|_| ())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the chosen ablations.
pub fn exec(a: &AblateArgs) -> Result<(), String> {
    let arm = a.arm.kind();
    let n = a.n.unwrap_or(match arm {
        ArmKind::Single => 50,
        ArmKind::Dual => 100,
    });
    let config = LargeScaleConfig {
        objects: a.objects,
        scenes_per_object: a.scenes,
        ..LargeScaleConfig::paper(arm, a.seed)
    };
    eprintln!("generating {} scene slots ...", config.slots().len());
    let (kept, _) =
        generate(&config, &config.slots(), &a.out.join("scenes")).map_err(|e| e.to_string())?;
    let scenes: Vec<_> = kept.into_iter().map(|(_, c)| c).collect();
    if scenes.is_empty() {
        return Err("no feasible scene was generated; raise --objects or --scenes".into());
    }
    let runner = SteerRunner::default();
    let options = SweepOptions {
        n,
        seed: a.seed,
        ..SweepOptions::default()
    };
    let out = &a.out;
    let e = |e: grasp_eval::EvalError| e.to_string();
    for which in &a.which {
        match which {
            Ablation::Tau => {
                let taus = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0];
                let pts =
                    temperature_sweep(&taus, &scenes, &runner, &options, out, None).map_err(e)?;
                line_plot(
                    "Temperature sweep (FK steering)",
                    "tau",
                    &taus,
                    &pts,
                    &out.join("tau.png"),
                )?;
            }
            Ablation::Reward => {
                let pts = reward_term_ablation(&scenes, &runner, &options, out, None).map_err(e)?;
                let path = out.join("reward_terms.png");
                BarChart::new("Reward-term ablation (FK steering)")
                    .y_label("%")
                    .groups(pts.iter().map(|p| p.setting.label()))
                    .series("Reach %", pts.iter().map(|p| pct(p.metrics.reach.value)))
                    .series("Coll %", pts.iter().map(|p| pct(p.metrics.coll.value)))
                    .series(
                        "CS (all) %",
                        pts.iter().map(|p| pct(p.metrics.cs_at_all.value)),
                    )
                    .value_labels(true)
                    .decimals(0)
                    .save(&path, (760, 480))
                    .map_err(|e| format!("{}: {e}", path.display()))?;
            }
            Ablation::Particles => {
                let counts: Vec<usize> = match arm {
                    ArmKind::Single => vec![10, 25, 50, 100, 200],
                    ArmKind::Dual => vec![25, 50, 100, 200],
                };
                let pts =
                    particle_sweep(&counts, &scenes, &runner, &options, out, None).map_err(e)?;
                let xs: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
                line_plot(
                    "Particles N (FK steering)",
                    "N",
                    &xs,
                    &pts,
                    &out.join("particles.png"),
                )?;
                let path = out.join("particles_time.png");
                LinePlot::new("Particles N: time per scene")
                    .x_label("N")
                    .y_label("s")
                    .series(
                        "time s",
                        xs.iter()
                            .copied()
                            .zip(pts.iter().map(|p| p.seconds.value.unwrap_or(f64::NAN)))
                            .filter(|(_, y)| y.is_finite()),
                    )
                    .save(&path, (760, 480))
                    .map_err(|e| format!("{}: {e}", path.display()))?;
            }
            Ablation::Schedule => {
                let steps: Vec<usize> = match arm {
                    ArmKind::Single => vec![1, 2, 4, 6, 9],
                    ArmKind::Dual => vec![2, 4, 8, 16, 32],
                };
                let pts =
                    schedule_sweep(&steps, &scenes, &runner, &options, out, None).map_err(e)?;
                let xs: Vec<f64> = steps.iter().map(|&c| c as f64).collect();
                line_plot(
                    "Steering levels (FK steering)",
                    "steering levels",
                    &xs,
                    &pts,
                    &out.join("schedule.png"),
                )?;
            }
        }
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}
