//! `steer2grasp`: the user command of the grasping plugin. Each command is one file under
//! [`commands`]: its argument struct and a short `exec` that calls the library crates. The
//! research diagnostics are in `steer2grasp-lab` (crate `grasp-lab`), not here.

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
