//! `steer2grasp-lab`: research diagnostics of the learned priors, kept out of the user
//! command. Each command is one file: its argument struct and `exec`.

mod average;
mod ceiling;
mod denoise;
mod import;
mod measure;
mod objects_dir;
mod quality;
mod spheres;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Which network a checkpoint holds.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PriorChoice {
    /// The single-arm GraspGen-style ε-network.
    Graspgen,
    /// The single-arm grasp discriminator.
    Discriminator,
    /// The dual-arm DAGDiff-style score network.
    Dagdiff,
}

/// Research diagnostics of the steer2grasp priors (not needed to steer or evaluate).
#[derive(Parser)]
#[command(name = "steer2grasp-lab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Measure the learned priors on held-out dataset objects: hold-test success of plain
    /// samples, coverage of the ground truth, discriminator AUC, dual-arm modes; with pictures.
    PriorQuality(quality::QualityArgs),
    /// Measure what the single-arm DDPM sampler itself loses: hold-test exact draws from
    /// kernel-smoothed densities of the held-out ground truth against DDPM samples driven by
    /// those densities' exact ε, with and without fit steps (of the ε-network's weights only the
    /// schedule and κ are used).
    SamplerCeiling(ceiling::CeilingArgs),
    /// Measure where the single-arm ε-network loses: the error of its Tweedie estimate at each
    /// level on noised held-out positives, against the exact ε of those positives.
    DenoiseError(denoise::DenoiseArgs),
    /// Average checkpoints of one training run parameter by parameter (weight averaging) into
    /// one weight file.
    Average(average::AverageArgs),
    /// Regenerate a shipped arm's collision-sphere file from its collision meshes (maintainers),
    /// or measure a sphere file against the meshes (--check).
    Spheres(spheres::SpheresArgs),
    /// Convert real object meshes shipped in Python wheels into the held-out test set
    /// (maintainers): weld, repair or skip, scale to a stated size, write OBJ + manifest.
    ImportObjects(import::ImportArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::PriorQuality(args) => quality::exec(args),
        Command::SamplerCeiling(args) => ceiling::exec(args),
        Command::DenoiseError(args) => denoise::exec(args),
        Command::Average(args) => average::exec(args),
        Command::Spheres(args) => spheres::exec(args),
        Command::ImportObjects(args) => import::exec(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
