//! Ablation drivers (paper Fig. 5 and Sec. V-D): a temperature (τ) sweep with constraint
//! satisfaction, effective sample size and diversity; reward-term removal (no collision term,
//! no reachability term) with Reach and Coll; particle count and schedule density against
//! CS@all and time. Each sweep runs a caller-supplied [`ConfiguredRunner`] over scenes, and
//! writes `<out>/<name>.md` (a table) and `<out>/<name>.csv` (for plots), both atomically.
//!
//! **Plots.** `main` has no plotting module yet (a colleague is adding
//! `grasp_viz::plot::{LinePlot, BarChart}` on branch `render`). Until it lands, the CSV is
//! the output and [`PlotHook`] is the hook: pass a closure that draws the CSV's columns, or
//! `None`.

use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;

use super::case::EvalScene;
use super::diversity::{distinct_modes, mean_pairwise_distance};
use super::error::{EvalError, io_err, write_atomic};
use super::metrics::{Mean, MeanMetrics, scene_metrics};
use super::runner::MethodOutput;
use super::suite::scene_seed;

/// One configuration of the method under ablation (always "Ours, O" in the paper).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum AblationSetting {
    /// Steering temperature τ.
    Temperature(f64),
    /// Which reward terms are on.
    RewardTerms {
        /// The collision terms (environment, object, self, inter-arm).
        collision: bool,
        /// The reachability (IK residual) term.
        reachability: bool,
    },
    /// Number of particles N (also the number of grasps returned).
    Particles(usize),
    /// Number of steering (resampling) steps in the schedule.
    ScheduleSteps(usize),
}

impl AblationSetting {
    /// A short label for tables.
    pub fn label(&self) -> String {
        match self {
            AblationSetting::Temperature(t) => format!("τ = {t}"),
            AblationSetting::RewardTerms {
                collision: true,
                reachability: true,
            } => "full reward".into(),
            AblationSetting::RewardTerms {
                collision: false,
                reachability: true,
            } => "no collision term".into(),
            AblationSetting::RewardTerms {
                collision: true,
                reachability: false,
            } => "no reachability term".into(),
            AblationSetting::RewardTerms { .. } => "no reward".into(),
            AblationSetting::Particles(n) => format!("N = {n}"),
            AblationSetting::ScheduleSteps(k) => format!("{k} steering steps"),
        }
    }
}

/// What the configured method returned, plus the SMC diagnostics it can report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AblationOutput {
    /// The grasps and timings.
    pub output: MethodOutput,
    /// Mean effective sample size over the run's resampling steps, as a fraction of N.
    pub ess_fraction: Option<f64>,
}

/// Runs the ablated method in one configuration.
pub trait ConfiguredRunner: Sync {
    /// Runs `setting` on `scene` for `n` grasps with `seed`.
    fn run(
        &self,
        scene: &EvalScene,
        setting: &AblationSetting,
        n: usize,
        seed: u64,
    ) -> Result<AblationOutput, String>;
}

/// Draws plots from a written CSV: `(csv path, sweep name)`.
pub type PlotHook<'a> = Option<&'a dyn Fn(&Path, &str) -> Result<(), EvalError>>;

/// One row of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AblationPoint {
    /// The configuration.
    pub setting: AblationSetting,
    /// Scene-averaged metrics.
    pub metrics: MeanMetrics,
    /// Mean ESS fraction.
    pub ess_fraction: Mean,
    /// Mean pairwise pose distance (m, rotation weighted by [`SweepOptions::rho`]).
    pub diversity: Mean,
    /// Mean number of distinct modes per scene.
    pub modes: Mean,
    /// Mean generation time per scene (s).
    pub seconds: Mean,
    /// Runs that failed.
    pub failed: usize,
}

/// Settings shared by the sweeps.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Grasps (pairs) per scene (ignored by [`AblationSetting::Particles`], which sets it).
    pub n: usize,
    /// Run seed (per-scene seeds as in the harness).
    pub seed: u64,
    /// Rotation weight of the pose distance, m/rad (default 0.1: 10 cm per radian, about a
    /// gripper's size per 57°).
    pub rho: f64,
    /// Distance below which two grasps are the same mode (default 0.05).
    pub mode_threshold: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            n: 50,
            seed: 0,
            rho: 0.1,
            mode_threshold: 0.05,
        }
    }
}

/// Runs every setting on every scene and averages.
pub fn sweep(
    settings: &[AblationSetting],
    scenes: &[EvalScene],
    runner: &dyn ConfiguredRunner,
    options: &SweepOptions,
) -> Vec<AblationPoint> {
    settings
        .iter()
        .map(|setting| {
            let n = match setting {
                AblationSetting::Particles(p) => *p,
                _ => options.n,
            };
            let runs: Vec<Result<(super::SceneMetrics, AblationOutput), String>> = scenes
                .par_iter()
                .map(|s| {
                    let out = runner.run(s, setting, n, scene_seed(options.seed, &s.id))?;
                    let m = scene_metrics(
                        &out.output.grasps,
                        &format!("scene {} / {}", s.id, setting.label()),
                    )
                    .map_err(|e| e.to_string())?;
                    Ok((m, out))
                })
                .collect();
            let ok: Vec<_> = runs.iter().filter_map(|r| r.as_ref().ok()).collect();
            let metrics: Vec<&super::SceneMetrics> = ok.iter().map(|(m, _)| m).collect();
            AblationPoint {
                setting: setting.clone(),
                metrics: MeanMetrics::of(&metrics),
                ess_fraction: Mean::of(ok.iter().map(|(_, o)| o.ess_fraction)),
                diversity: Mean::of(
                    ok.iter()
                        .map(|(_, o)| mean_pairwise_distance(&o.output.grasps, options.rho)),
                ),
                modes: Mean::of(ok.iter().map(|(_, o)| {
                    (!o.output.grasps.is_empty()).then(|| {
                        distinct_modes(&o.output.grasps, options.rho, options.mode_threshold) as f64
                    })
                })),
                seconds: Mean::of(ok.iter().map(|(_, o)| o.output.generation_seconds)),
                failed: runs.len() - ok.len(),
            }
        })
        .collect()
}

const COLUMNS: [&str; 9] = [
    "setting",
    "reach",
    "coll",
    "cs_at_10",
    "cs_at_all",
    "ess_fraction",
    "diversity",
    "modes",
    "seconds",
];

fn values(p: &AblationPoint) -> [Option<f64>; 8] {
    let m = &p.metrics;
    [
        m.reach.value,
        m.coll.value,
        m.cs_at_10.value,
        m.cs_at_all.value,
        p.ess_fraction.value,
        p.diversity.value,
        p.modes.value,
        p.seconds.value,
    ]
}

/// Writes `<out>/<name>.csv` and `<out>/<name>.md` and calls `plot` on the CSV.
pub fn write_sweep(
    name: &str,
    title: &str,
    points: &[AblationPoint],
    out: &Path,
    plot: PlotHook,
) -> Result<(), EvalError> {
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let num = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    let mut csv = COLUMNS.join(",") + "\n";
    let mut md = format!(
        "## {title}\n\n| Setting | Reach % | Coll % | CS@10 % | CS@all % | ESS/N | Diversity | Modes | Time s | Failed |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
    );
    for p in points {
        let v = values(p);
        csv.push_str(&format!(
            "\"{}\",{}\n",
            p.setting.label(),
            v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(",")
        ));
        let pct = |x: Option<f64>| x.map_or("—".into(), |x| format!("{:.2}", 100.0 * x));
        let f3 = |x: Option<f64>| x.map_or("—".into(), |x| format!("{x:.3}"));
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            p.setting.label(),
            pct(v[0]),
            pct(v[1]),
            pct(v[2]),
            pct(v[3]),
            f3(v[4]),
            f3(v[5]),
            f3(v[6]),
            f3(v[7]),
            p.failed
        ));
    }
    let csv_path = out.join(format!("{name}.csv"));
    write_atomic(&csv_path, csv.as_bytes())?;
    write_atomic(&out.join(format!("{name}.md")), md.as_bytes())?;
    if let Some(f) = plot {
        f(&csv_path, name)?;
    }
    Ok(())
}

/// The τ sweep of Fig. 5a.
pub fn temperature_sweep(
    taus: &[f64],
    scenes: &[EvalScene],
    runner: &dyn ConfiguredRunner,
    options: &SweepOptions,
    out: &Path,
    plot: PlotHook,
) -> Result<Vec<AblationPoint>, EvalError> {
    let settings: Vec<_> = taus
        .iter()
        .map(|&t| AblationSetting::Temperature(t))
        .collect();
    let points = sweep(&settings, scenes, runner, options);
    write_sweep(
        "tau",
        "Temperature sweep (CS, ESS, diversity)",
        &points,
        out,
        plot,
    )?;
    Ok(points)
}

/// The reward-term ablation of Fig. 5b: full, no collision term, no reachability term.
pub fn reward_term_ablation(
    scenes: &[EvalScene],
    runner: &dyn ConfiguredRunner,
    options: &SweepOptions,
    out: &Path,
    plot: PlotHook,
) -> Result<Vec<AblationPoint>, EvalError> {
    let settings = [
        AblationSetting::RewardTerms {
            collision: true,
            reachability: true,
        },
        AblationSetting::RewardTerms {
            collision: false,
            reachability: true,
        },
        AblationSetting::RewardTerms {
            collision: true,
            reachability: false,
        },
    ];
    let points = sweep(&settings, scenes, runner, options);
    write_sweep(
        "reward_terms",
        "Reward-term ablation (Reach, Coll)",
        &points,
        out,
        plot,
    )?;
    Ok(points)
}

/// Particle count N against CS@all and time.
pub fn particle_sweep(
    counts: &[usize],
    scenes: &[EvalScene],
    runner: &dyn ConfiguredRunner,
    options: &SweepOptions,
    out: &Path,
    plot: PlotHook,
) -> Result<Vec<AblationPoint>, EvalError> {
    let settings: Vec<_> = counts
        .iter()
        .map(|&n| AblationSetting::Particles(n))
        .collect();
    let points = sweep(&settings, scenes, runner, options);
    write_sweep(
        "particles",
        "Particles N vs CS@all and time",
        &points,
        out,
        plot,
    )?;
    Ok(points)
}

/// Steering-schedule density against CS@all and time.
pub fn schedule_sweep(
    steps: &[usize],
    scenes: &[EvalScene],
    runner: &dyn ConfiguredRunner,
    options: &SweepOptions,
    out: &Path,
    plot: PlotHook,
) -> Result<Vec<AblationPoint>, EvalError> {
    let settings: Vec<_> = steps
        .iter()
        .map(|&k| AblationSetting::ScheduleSteps(k))
        .collect();
    let points = sweep(&settings, scenes, runner, options);
    write_sweep(
        "schedule",
        "Schedule density vs CS@all and time",
        &points,
        out,
        plot,
    )?;
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::super::outcome::{CollisionFlags, GraspOutcome};
    use super::super::suite::tests::fake_scenes;
    use super::*;

    /// A fake whose CS rate is `1 − τ` and whose population collapses (fewer distinct x) as τ
    /// falls: the sweep must report both trends.
    struct TauFake;
    impl ConfiguredRunner for TauFake {
        fn run(
            &self,
            _: &EvalScene,
            s: &AblationSetting,
            n: usize,
            _: u64,
        ) -> Result<AblationOutput, String> {
            let AblationSetting::Temperature(tau) = *s else {
                return Err("only τ".into());
            };
            let good = ((1.0 - tau) * n as f64).round() as usize;
            let spread = (tau * 10.0).round().max(1.0) as usize;
            let grasps = (0..n)
                .map(|i| GraspOutcome {
                    reachable: true,
                    collisions: CollisionFlags {
                        env: i >= good,
                        ..Default::default()
                    },
                    quality: 1.0,
                    feasibility: if i < good { 1.0 } else { 0.0 },
                    hold: None,
                    poses: vec![[(i % spread) as f64, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]],
                })
                .collect();
            Ok(AblationOutput {
                output: MethodOutput {
                    grasps,
                    generation_seconds: Some(tau),
                    peak_memory_bytes: None,
                },
                ess_fraction: Some(tau),
            })
        }
    }

    #[test]
    fn tau_sweep_reports_cs_ess_and_diversity_and_writes_files() {
        let dir = std::env::temp_dir().join(format!("s2g_ablation_{}", std::process::id()));
        let scenes = fake_scenes(2);
        let opts = SweepOptions {
            n: 20,
            ..SweepOptions::default()
        };
        let pts =
            temperature_sweep(&[0.2, 0.5, 1.0], &scenes, &TauFake, &opts, &dir, None).unwrap();
        let cs: Vec<f64> = pts
            .iter()
            .map(|p| p.metrics.cs_at_all.value.unwrap())
            .collect();
        assert_eq!(cs, vec![0.8, 0.5, 0.0]);
        let modes: Vec<f64> = pts.iter().map(|p| p.modes.value.unwrap()).collect();
        assert_eq!(modes, vec![2.0, 5.0, 10.0]);
        assert_eq!(pts[1].ess_fraction.value, Some(0.5));
        let csv = std::fs::read_to_string(dir.join("tau.csv")).unwrap();
        assert_eq!(csv.lines().count(), 4);
        assert!(
            std::fs::read_to_string(dir.join("tau.md"))
                .unwrap()
                .contains("| τ = 0.5 | 100.00 | 50.00 |")
        );
        // Reward-term settings are not handled by this fake: recorded as failures, not panics.
        let r = reward_term_ablation(&scenes, &TauFake, &opts, &dir, None).unwrap();
        assert!(r.iter().all(|p| p.failed == 2));
        std::fs::remove_dir_all(&dir).ok();
    }
}
