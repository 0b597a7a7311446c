//! What the single-arm measurement commands (`sampler-ceiling`, `denoise-error`) share: the
//! objects they read, the ε-network they load and their progress bar.

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use grasp_plugin::data::training_set::{LoadedObject, Split, load_folder};
use grasp_plugin::prior::{EpsNet, GraspGenConfig, Weights};

/// The training objects with `on_training_objects`, else the held-out ones.
pub fn split(on_training_objects: bool) -> Split {
    if on_training_objects {
        Split::Train
    } else {
        Split::Validation
    }
}

/// Creates the output folder `out`, then loads the objects of `split` from the dataset folder
/// `data` (clouds of `cloud_points`, seeded) and the ε-network `weights` (default: shipped).
pub fn load_single_arm(
    data: &Path,
    split: Split,
    cloud_points: usize,
    seed: u64,
    out: &Path,
    weights: Option<&PathBuf>,
) -> Result<(Vec<LoadedObject>, EpsNet, GraspGenConfig), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let objects = load_folder(data, split, cloud_points, seed).map_err(|e| e.to_string())?;
    let (net, config) = Weights::from_option(weights.map(PathBuf::as_path))
        .load::<EpsNet>()
        .map_err(|e| e.to_string())?;
    Ok((objects, net, config))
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
