//! `steer2grasp`: the command-line front end of the grasping plugin. One file per subcommand.

mod ablate;
mod average;
mod ceiling;
mod data;
mod denoise;
mod eval;
mod generate;
mod measure;
mod quality;
mod render;
mod train;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Inference-time steering of grasp diffusion models with twisted SMC.
#[derive(Parser)]
#[command(name = "steer2grasp", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate grasp datasets on random procedural objects (antipodal sampling, analytic and
    /// physics labels), one JSON file per object; rerunning resumes.
    Data(data::DataArgs),
    /// Draw one dataset file's object and grasps (green: success, red: failure) as a PNG with
    /// top, front and side views.
    ShowData(data::ShowDataArgs),
    /// Train a learned prior (or the discriminator) on a dataset folder, with a progress bar,
    /// held-out loss, loss curve (CSV + PNG) and resumable checkpoints.
    Train(train::TrainArgs),
    /// Average checkpoints of one training run parameter by parameter (weight averaging) into
    /// one weight file.
    Average(average::AverageArgs),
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
    /// Generate grasps (or grasp pairs) for a scene with a steered prior or a baseline, as a
    /// JSON run record.
    Generate(generate::GenerateArgs),
    /// Evaluate methods on large-scale or curated scenes (Table I/II metrics), resumable and
    /// shardable; `eval merge` joins shards.
    Eval(eval::EvalArgs),
    /// Draw a run record from `generate` as a PNG: scene, cloud, grippers by verdict, arms.
    Render(render::RenderArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Data(args) => data::data(args),
        Command::ShowData(args) => data::show_data(args),
        Command::Train(args) => train::train(args),
        Command::Average(args) => average::average(args),
        Command::PriorQuality(args) => quality::quality(args),
        Command::SamplerCeiling(args) => ceiling::ceiling(args),
        Command::DenoiseError(args) => denoise::denoise(args),
        Command::Generate(args) => generate::generate(args),
        Command::Eval(args) => eval::eval(args),
        Command::Render(args) => render::render(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
