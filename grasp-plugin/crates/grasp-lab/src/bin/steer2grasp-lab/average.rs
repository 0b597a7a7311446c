//! `steer2grasp-lab average`: the parameter-wise mean of checkpoints of one run (weight averaging).

use std::path::PathBuf;

use clap::Args;
use grasp_priors::checkpoint::LearnedModel;
use grasp_priors::{Checkpoint, Discriminator, EpsNet, ScoreNet, training_device};
use grasp_train::average::average_checkpoints;

use crate::PriorChoice;

/// Arguments of `steer2grasp-lab average`.
#[derive(Args)]
pub struct AverageArgs {
    /// Which model the checkpoints hold.
    #[arg(long, value_enum)]
    prior: PriorChoice,
    /// Where the mean goes: FILE.bpk and FILE.json (any extension is replaced).
    #[arg(long)]
    out: PathBuf,
    /// The checkpoints (FILE.bpk + FILE.json each, e.g. copies of a run folder's `model` taken
    /// after different epochs), all of one configuration and best from one run.
    #[arg(required = true, num_args = 1.., value_name = "FILE")]
    inputs: Vec<PathBuf>,
}

/// Runs `steer2grasp-lab average`.
pub fn exec(args: &AverageArgs) -> Result<(), String> {
    let inputs: Vec<Checkpoint> = args.inputs.iter().map(Checkpoint::at).collect();
    match args.prior {
        PriorChoice::Graspgen => write_mean::<EpsNet>(&inputs, args),
        PriorChoice::Discriminator => write_mean::<Discriminator>(&inputs, args),
        PriorChoice::Dagdiff => write_mean::<ScoreNet>(&inputs, args),
    }
}

fn write_mean<M: LearnedModel>(inputs: &[Checkpoint], args: &AverageArgs) -> Result<(), String> {
    let (mean, config) =
        average_checkpoints::<M>(inputs, &training_device()).map_err(|e| e.to_string())?;
    let out = Checkpoint::at(&args.out);
    out.save(&mean, &config).map_err(|e| e.to_string())?;
    println!(
        "wrote the mean of {} checkpoints to {} (+ .json)",
        inputs.len(),
        out.weights.display()
    );
    Ok(())
}
