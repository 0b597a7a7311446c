//! `steer2grasp data`: generate the grasp datasets (resumable); `steer2grasp data show`: draw one
//! dataset file.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use grasp_core::robot::Gripper;
use grasp_train::data::generate::{GeneratorConfig, HoldTest, ObjectDraw};
use grasp_train::data::mesh_folder::MeshFolder;
use grasp_train::data::physics_labels::PhysicsHoldTest;
use grasp_train::data::pipeline::{self, ArmKind, DatasetPlan};

#[derive(Args)]
struct ShowDataArgs {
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
enum DrawChoice {
    /// The twelve kinds of the evaluation suites (boxes, cylinders, mugs, bowls, crates, …).
    Classic,
    /// Those kinds and the training families: superquadrics, blobs, extrusions, revolutions,
    /// knobs, tools, containers, handled bodies, plates, rods (docs/objects.md).
    Families,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum GripperChoice {
    /// Franka Hand (Panda), 0–80 mm.
    FrankaHand,
    /// Robotiq 2F-85 (UR5e), 0–85 mm.
    Robotiq2f85,
}

/// Arguments of `steer2grasp data`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct DataArgs {
    #[command(subcommand)]
    command: Option<DataCommand>,
    #[command(flatten)]
    run: DataRunArgs,
}

#[derive(Subcommand)]
enum DataCommand {
    /// Draw one dataset file's object and grasps (green: success, red: failure) as a PNG with
    /// top, front and side views.
    Show(ShowDataArgs),
}

/// Runs `steer2grasp data` or `steer2grasp data show`.
pub fn exec(args: &DataArgs) -> Result<(), String> {
    match &args.command {
        Some(DataCommand::Show(a)) => show(a),
        None => generate(&args.run),
    }
}

#[derive(Args)]
struct DataRunArgs {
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
    /// Which procedural objects to draw (ignored with --objects-dir).
    #[arg(long, value_enum, default_value = "families")]
    draw: DrawChoice,
    /// Start afresh in a folder holding a run of other settings: move its files to OUT.old-K.
    #[arg(long)]
    force_new: bool,
    /// Generate grasps for every mesh file (.stl, .obj, .ply, .glb, .gltf; metres, watertight)
    /// in DIR, sorted by name, instead of random procedural objects; needs --arm single or dual.
    #[arg(long, value_name = "DIR")]
    objects_dir: Option<PathBuf>,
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

fn generate(args: &DataRunArgs) -> Result<(), String> {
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
        draw: match args.draw {
            DrawChoice::Classic => ObjectDraw::Classic,
            DrawChoice::Families => ObjectDraw::Families,
        },
        ..GeneratorConfig::default()
    };
    let meshes = match &args.objects_dir {
        Some(_) if args.arm == ArmChoice::Both => {
            return Err("--objects-dir needs --arm single or --arm dual (one dataset)".into());
        }
        Some(dir) => Some(MeshFolder::scan(dir)?),
        None => None,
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
            force_new: args.force_new,
        };
        let bar = progress(
            meshes.as_ref().map_or(objects, |m| m.files.len()),
            arm.name(),
        );
        let start = Instant::now();
        let summary = pipeline::run_with_objects(&plan, meshes.as_ref(), &gripper, hold, &|e| {
            bar.set_message(format!("last: {} ({})", e.id, e.kind));
            bar.inc(1);
        })
        .map_err(|e| e.to_string())?;
        bar.finish_and_clear();
        if let Some(old) = &summary.moved_aside {
            println!(
                "moved the previous run in {} to {}",
                out.display(),
                old.display()
            );
        }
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

fn show(args: &ShowDataArgs) -> Result<(), String> {
    grasp_viz::data_picture::draw_dataset_file(
        &args.file,
        &args.out,
        args.points,
        args.max_grasps,
    )?;
    println!("wrote {}", args.out.display());
    Ok(())
}
