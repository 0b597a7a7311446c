//! One training job as the `train` command runs it: load a dataset folder's training and
//! held-out objects, settle κ, train the chosen network (fresh, resumed or warm-started) and save
//! its weights. The command line only fills in a [`TrainJob`].
//!
//! May depend on [`crate::data`] (the folder reader), [`crate::train`](mod@crate::train) (the
//! loop) and the networks of `grasp-priors`.

use std::path::{Path, PathBuf};

use grasp_priors::{
    Checkpoint, DagDiffConfig, Discriminator, DiscriminatorConfig, EpsNet, GraspDataset,
    GraspGenConfig, InMemoryDataset, ModelKind, ScoreNet,
};

use crate::data::training_set::{Split, load_folder, suggest_kappa, training_set};
use crate::loss::TrainingLoss;
use crate::train::{TrainConfig, TrainReport, train_validated, train_warm_started};

/// What to train, on what, and where the results go.
#[derive(Clone, Debug)]
pub struct TrainJob {
    /// Which network.
    pub model: ModelKind,
    /// A dataset folder written by the data pipeline (with its `manifest.json`).
    pub data: PathBuf,
    /// Where the trained weights go: `FILE.bpk` and `FILE.json`.
    pub out: PathBuf,
    /// The run folder (checkpoints, optimiser state, loss history); default `FILE.run`.
    pub run_dir: Option<PathBuf>,
    /// A JSON model configuration; default: the built-in one. Its `kappa`, if it has one, must
    /// be a positive number, and the run uses [`TrainJob::kappa`] (or the derived κ) in its
    /// place.
    pub config: Option<PathBuf>,
    /// Trained weights to start a new run from (fine-tuning).
    pub init: Option<PathBuf>,
    /// Translation scale κ (1/m); default: derived from the training grasps.
    pub kappa: Option<f64>,
    /// Surface points stored per object.
    pub cloud_points: usize,
    /// The training loop's settings (`validation_batches` is set from the held-out split).
    pub run: TrainConfig,
}

/// A job's data, loaded and ready to train on.
pub struct LoadedJob {
    job: TrainJob,
    train_set: InMemoryDataset,
    val_set: InMemoryDataset,
    /// The translation scale the run uses.
    pub kappa: f64,
}

impl TrainJob {
    /// Loads the training and held-out objects and settles κ.
    pub fn load(&self) -> Result<LoadedJob, String> {
        let load = |split| {
            load_folder(&self.data, split, self.cloud_points, self.run.seed)
                .map_err(|e| e.to_string())
        };
        let train_set = training_set(&load(Split::Train)?);
        let val_set = training_set(&load(Split::Validation)?);
        if train_set.objects.is_empty() {
            return Err(format!(
                "{}: no training objects with grasps",
                self.data.display()
            ));
        }
        let kappa = match self.kappa {
            Some(k) => k,
            None => suggest_kappa(&train_set).ok_or_else(|| {
                format!(
                    "{}: no positive grasp to derive κ from",
                    self.data.display()
                )
            })?,
        };
        Ok(LoadedJob {
            job: self.clone(),
            train_set,
            val_set,
            kappa,
        })
    }

    /// The run folder: the one given, else `FILE.run` beside the weights.
    pub fn run_dir(&self) -> PathBuf {
        self.run_dir
            .clone()
            .unwrap_or_else(|| self.out.with_extension("run"))
    }
}

impl LoadedJob {
    /// Objects in the training split.
    pub fn train_objects(&self) -> usize {
        self.train_set.objects.len()
    }

    /// Objects in the held-out split.
    pub fn held_out_objects(&self) -> usize {
        self.val_set.objects.len()
    }

    /// Trains the job's network and saves its weights at the job's `out`.
    pub fn fit(&self) -> Result<TrainReport, String> {
        let job = &self.job;
        let kappa = self.kappa;
        match job.model {
            ModelKind::GraspGen => {
                let config = GraspGenConfig {
                    kappa,
                    ..read_config(job.config.as_deref())?
                };
                self.fit_model::<EpsNet>(&config)
            }
            ModelKind::Discriminator => {
                let config = DiscriminatorConfig {
                    kappa,
                    ..read_config(job.config.as_deref())?
                };
                self.fit_model::<Discriminator>(&config)
            }
            ModelKind::DagDiff => {
                let config = DagDiffConfig {
                    kappa,
                    ..read_config(job.config.as_deref())?
                };
                self.fit_model::<ScoreNet>(&config)
            }
        }
    }

    fn fit_model<M: TrainingLoss>(&self, config: &M::Config) -> Result<TrainReport, String> {
        let job = &self.job;
        let validation: Option<&dyn GraspDataset> = if self.val_set.objects.is_empty() {
            None
        } else {
            Some(&self.val_set)
        };
        let run = TrainConfig {
            validation_batches: if validation.is_some() { 4 } else { 0 },
            ..job.run.clone()
        };
        let run_dir = job.run_dir();
        let (model, report) = match &job.init {
            Some(init) => train_warm_started::<M>(
                &self.train_set,
                validation,
                config,
                &run,
                &run_dir,
                &Checkpoint::at(init),
            ),
            None => train_validated::<M>(&self.train_set, validation, config, &run, &run_dir),
        }
        .map_err(|e| e.to_string())?;
        Checkpoint::at(&job.out)
            .save(&model, config)
            .map_err(|e| e.to_string())?;
        Ok(report)
    }
}

/// The model configuration in the JSON file at `path`, or the default one. The job replaces
/// the file's κ, so a `kappa` that no model could use is refused here rather than dropped.
fn read_config<C: serde::de::DeserializeOwned + Default>(path: Option<&Path>) -> Result<C, String> {
    let Some(path) = path else {
        return Ok(C::default());
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let config = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if let Some(kappa) = value.get("kappa")
        && !kappa.as_f64().is_some_and(|k| k > 0.0 && k.is_finite())
    {
        return Err(format!(
            "{}: kappa must be a positive, finite number (1/m), got {kappa}",
            path.display()
        ));
    }
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_config_kappa_that_no_model_can_use_is_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("s2g-job-kappa-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("graspgen.json");
        let base = serde_json::to_value(GraspGenConfig::default()).unwrap();
        for bad in [serde_json::json!(-5.0), serde_json::json!(0)] {
            let mut v = base.clone();
            v["kappa"] = bad;
            std::fs::write(&path, v.to_string()).unwrap();
            match read_config::<GraspGenConfig>(Some(&path)) {
                Ok(c) => panic!("accepted kappa {}", c.kappa),
                Err(e) => assert!(e.contains("graspgen.json") && e.contains("kappa"), "{e}"),
            }
        }
        // A valid κ still reads (the job replaces it, as before).
        let mut v = base.clone();
        v["kappa"] = serde_json::json!(4.0);
        std::fs::write(&path, v.to_string()).unwrap();
        assert_eq!(
            read_config::<GraspGenConfig>(Some(&path)).unwrap().kappa,
            4.0
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
