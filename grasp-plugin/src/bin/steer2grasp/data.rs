//! `steer2grasp data` and `steer2grasp show-data`: dataset generation and pictures.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use grasp_plugin::data::generate::{GeneratorConfig, HoldTest};
use grasp_plugin::data::physics_labels::PhysicsHoldTest;
use grasp_plugin::data::pipeline::{self, ArmKind, DatasetPlan};
use grasp_plugin::robot::Gripper;

#[derive(Args)]
pub struct ShowDataArgs {
    /// A dataset file written by `steer2grasp data`.
    file: PathBuf,
    /// The PNG to write.
    #[arg(long, default_value = "grasps.png")]
    out: PathBuf,
    /// Surface points drawn for the object.
    #[arg(long, default_value_t = 1500)]
    points: usize,
    /// Draw at most this many grasps (a seeded random subset keeps the picture readable).
    #[arg(long, default_value_t = 60)]
    max_grasps: usize,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ArmChoice {
    /// Single grasps on 4–25 cm objects.
    Single,
    /// Grasp pairs on 30–100 cm objects.
    Dual,
    /// Both datasets, in OUT/single and OUT/dual.
    Both,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum GripperChoice {
    /// Franka Hand (Panda), 0–80 mm.
    FrankaHand,
    /// Robotiq 2F-85 (UR5e), 0–85 mm.
    Robotiq2f85,
}

#[derive(Args)]
pub struct DataArgs {
    /// Output folder.
    #[arg(long, default_value = "data")]
    out: PathBuf,
    /// Which dataset(s).
    #[arg(long, value_enum, default_value = "both")]
    arm: ArmChoice,
    /// Objects in the single-arm dataset.
    #[arg(long, default_value_t = 120)]
    single_objects: usize,
    /// Objects in the dual-arm dataset.
    #[arg(long, default_value_t = 160)]
    dual_objects: usize,
    /// Every N-th object is held out for validation (0: none).
    #[arg(long, default_value_t = 6)]
    holdout_every: usize,
    /// Seed of the whole run; the same seed writes the same files.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Gripper.
    #[arg(long, value_enum, default_value = "franka-hand")]
    gripper: GripperChoice,
    /// Positive grasps kept per object.
    #[arg(long, default_value_t = 80)]
    max_positives: usize,
    /// Pairs kept per dual-arm object.
    #[arg(long, default_value_t = 100)]
    max_pairs: usize,
    /// Skip the physics hold test and label by the analytic closing test only (much faster).
    #[arg(long)]
    no_physics: bool,
}

fn progress(len: usize, label: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>7} [{bar:40}] {pos}/{len} objects, {elapsed} elapsed, ETA {eta} {msg}",
        )
        .expect("valid progress template")
        .progress_chars("=> "),
    );
    bar.set_prefix(label.to_owned());
    bar
}

pub fn data(args: &DataArgs) -> Result<(), String> {
    let gripper = match args.gripper {
        GripperChoice::FrankaHand => Gripper::franka_hand(),
        GripperChoice::Robotiq2f85 => Gripper::robotiq_2f85(),
    };
    let physics = PhysicsHoldTest::default();
    let hold: Option<&dyn HoldTest> = if args.no_physics {
        None
    } else {
        Some(&physics)
    };
    let config = GeneratorConfig {
        max_positives: args.max_positives,
        max_pairs: args.max_pairs,
        ..GeneratorConfig::default()
    };
    let mut runs = Vec::new();
    if args.arm != ArmChoice::Dual {
        runs.push((ArmKind::Single, args.single_objects));
    }
    if args.arm != ArmChoice::Single {
        runs.push((ArmKind::Dual, args.dual_objects));
    }
    for (arm, objects) in runs {
        let out = if args.arm == ArmChoice::Both {
            args.out.join(arm.name())
        } else {
            args.out.clone()
        };
        let plan = DatasetPlan {
            out: out.clone(),
            arm,
            objects,
            holdout_every: args.holdout_every,
            seed: args.seed,
            config,
        };
        let bar = progress(objects, arm.name());
        let start = Instant::now();
        let summary = pipeline::run(&plan, &gripper, hold, &|e| {
            bar.set_message(format!("last: {} ({})", e.id, e.kind));
            bar.inc(1);
        })
        .map_err(|e| e.to_string())?;
        bar.finish_and_clear();
        println!(
            "{} dataset in {} ({:.0} s):",
            arm.name(),
            out.display(),
            start.elapsed().as_secs_f64()
        );
        println!("{summary}");
        for f in &summary.failures {
            eprintln!("warning: {f}");
        }
    }
    Ok(())
}

pub fn show_data(args: &ShowDataArgs) -> Result<(), String> {
    use grasp_plugin::data::dataset::ObjectDataset;
    use grasp_plugin::object::{Object, SampleOptions};
    use rand::{SeedableRng, rngs::StdRng, seq::SliceRandom};
    let mut data = ObjectDataset::load(&args.file).map_err(|e| e.to_string())?;
    let spec = data.object.spec.clone().ok_or_else(|| {
        format!(
            "{}: object.spec: only procedural objects can be drawn",
            args.file.display()
        )
    })?;
    let object = Object::from_spec(&spec, data.object.density)
        .map_err(|e| format!("{}: object.spec: {e}", args.file.display()))?;
    let mut rng = StdRng::seed_from_u64(0);
    let cloud = object
        .sample_surface(&SampleOptions::new(args.points.max(1)), &mut rng)
        .map_err(|e| e.to_string())?;
    data.grasps.shuffle(&mut rng);
    data.grasps.truncate(args.max_grasps);
    let gripper = match data.gripper.as_str() {
        "robotiq_2f85" => Gripper::robotiq_2f85(),
        _ => Gripper::franka_hand(),
    };
    grasp_plugin::data::picture::draw_grasps(&data, cloud.points(), &gripper, &args.out)?;
    println!("wrote {}", args.out.display());
    Ok(())
}
