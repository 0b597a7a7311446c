//! `steer2grasp`: the user command of the grasping plugin. It implements no paper section of
//! its own but puts the paper's pipeline in the user's hands: `generate` runs a steered prior
//! (Sec. IV) or a baseline (Sec. V-A) on a scene, `render` draws the result, `eval` runs the
//! scenes of Sec. V-B with the metrics of Sec. V-C (and, as `eval ablate`, the ablations of
//! Sec. V-D), and `data` and `train` make the priors of Sec. III. Each command is one file under
//! [`commands`]: its argument struct and a short `exec` that calls the library crates. The
//! research diagnostics are in `steer2grasp-lab` (crate `grasp-lab`), not here.
//!
//! May depend on the library crates (`grasp-core`, `grasp-priors`, `grasp-steer`,
//! `grasp-train`, `grasp-eval`, `grasp-viz`, and `smc-core` for one error type) and on clap;
//! never on `grasp-lab`. No algorithm lives here: parsing flags and calling the libraries is
//! all a command does, and nothing depends on this binary.

mod commands;
mod prelude;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use commands::{data, eval, generate, render, train};

/// Inference-time steering of grasp diffusion models with twisted SMC.
#[derive(Parser)]
#[command(name = "steer2grasp", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate grasps (or grasp pairs) for a scene with a steered prior or a baseline, as a
    /// JSON run record.
    Generate(generate::GenerateArgs),
    /// Draw a run record from `generate` as a PNG: scene, cloud, grippers by verdict, arms.
    Render(render::RenderArgs),
    /// Evaluate methods on large-scale or curated scenes (Table I/II metrics), resumable and
    /// shardable; `eval merge` joins shards, `eval ablate` runs the ablations.
    Eval(eval::EvalArgs),
    /// Generate grasp datasets on random procedural objects (antipodal sampling, analytic and
    /// physics labels), one JSON file per object; rerunning resumes. `data show` draws one file.
    Data(data::DataArgs),
    /// Train a learned prior (or the discriminator) on a dataset folder, with a progress bar,
    /// held-out loss, loss curve (CSV + PNG) and resumable checkpoints.
    Train(train::TrainArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Generate(args) => generate::exec(args),
        Command::Render(args) => render::exec(args),
        Command::Eval(args) => eval::exec(args),
        Command::Data(args) => data::exec(args),
        Command::Train(args) => train::exec(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
