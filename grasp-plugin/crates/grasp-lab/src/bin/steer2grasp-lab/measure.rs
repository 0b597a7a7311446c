//! What the single-arm measurement commands (`sampler-ceiling`, `denoise-error`) share: which
//! objects and ε-network they read, and their progress bar.

use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use grasp_priors::{EpsNet, GraspGenConfig, Weights};
use grasp_train::data::training_set::{LoadedObject, Split, load_folder};

/// The dataset objects and the ε-network a single-arm measurement reads.
#[derive(Args)]
pub struct SingleArmSource {
    /// Single-arm dataset folder (its `val` objects are used unless --on-training-objects).
    #[arg(long)]
    pub single: PathBuf,
    /// Surface points per object cloud (they also set the object frame).
    #[arg(long, default_value_t = 2048)]
    pub cloud_points: usize,
    /// GraspGen ε-network weights, FILE.bpk + FILE.json (default: shipped).
    #[arg(long)]
    pub graspgen_weights: Option<PathBuf>,
    /// Seed of clouds, draws and noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Use the training objects instead of the held-out ones (what the network fails on
    /// there, it has not fitted).
    #[arg(long)]
    pub on_training_objects: bool,
}

impl SingleArmSource {
    /// Creates the output folder `out`, then loads the objects and the ε-network.
    pub fn load(&self, out: &Path) -> Result<(Vec<LoadedObject>, EpsNet, GraspGenConfig), String> {
        std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
        let split = if self.on_training_objects {
            Split::Train
        } else {
            Split::Validation
        };
        let objects = load_folder(&self.single, split, self.cloud_points, self.seed)
            .map_err(|e| e.to_string())?;
        let (net, config) = Weights::from_option(self.graspgen_weights.as_deref())
            .load::<EpsNet>()
            .map_err(|e| e.to_string())?;
        Ok((objects, net, config))
    }
}

/// A progress bar over `n` steps counted in objects.
pub fn object_bar(n: usize) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{bar:40} {pos}/{len} objects [{elapsed_precise}<{eta_precise}]",
    ) {
        bar.set_style(style);
    }
    bar
}
