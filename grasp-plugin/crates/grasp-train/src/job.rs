//! One training job as the `train` command runs it: load a dataset folder's training and
//! held-out objects, settle κ, train the chosen network (fresh, resumed or warm-started) and save
//! its weights. The command line only fills in a [`TrainJob`].
//!
//! The run folder is a [`RunFolder`]: one process trains into it at a time, and its
//! `inputs.json` records the job's inputs ([`LoadedJob::inputs`]: the model, the dataset's
//! identity, the config file's content, the init weights, κ, the cloud size and every training
//! setting but the epoch count). A resume with other inputs is refused, naming them, unless
//! [`TrainJob::force_new`] moves the old run aside.
//!
//! May depend on [`crate::data`] (the folder reader), [`crate::train`](mod@crate::train) (the
//! loop) and the networks of `grasp-priors`.

use std::path::{Path, PathBuf};

use grasp_core::io::run_folder::{Inputs, RunFolder, fnv1a64_hex};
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
    /// Start afresh in a run folder that holds a run of other inputs: move its files into
    /// `<run_dir>.old-<k>`. Without it such a folder is refused.
    pub force_new: bool,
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

    /// What the run's results depend on: the fingerprint of its run folder.
    pub fn inputs(&self) -> Result<Inputs, String> {
        let job = &self.job;
        let file_id = |p: &Option<PathBuf>| -> Result<String, String> {
            match p {
                None => Ok("none".into()),
                Some(p) => std::fs::read(p)
                    .map(|b| format!("{} (fnv1a64 {})", p.display(), fnv1a64_hex(&b)))
                    .map_err(|e| format!("{}: {e}", p.display())),
            }
        };
        let init = job.init.as_ref().map(|p| Checkpoint::at(p).meta);
        let r = &job.run;
        Ok(Inputs::new()
            .with("model", format!("{:?}", job.model))
            .with("dataset", dataset_identity(&job.data)?)
            .with("config", file_id(&job.config)?)
            .with("init", file_id(&init)?)
            .with("kappa", self.kappa)
            .with("cloud_points", job.cloud_points)
            .with("seed", r.seed)
            .with("steps_per_epoch", r.steps_per_epoch)
            .with("objects_per_batch", r.objects_per_batch)
            .with("points_per_cloud", r.points_per_cloud)
            .with("grasps_per_object", r.grasps_per_object)
            .with("learning_rate", r.learning_rate)
            .with("yaw_augmentation", r.yaw_augmentation)
            .with("cosine_decay", r.cosine_decay))
    }

    /// Trains the job's network and saves its weights at the job's `out`.
    pub fn fit(&self) -> Result<TrainReport, String> {
        let folder = RunFolder::open(&self.job.run_dir(), &self.inputs()?, self.job.force_new)
            .map_err(|e| e.to_string())?;
        let mut report = self.fit_locked()?;
        report.moved_aside = folder.moved_to().map(Path::to_path_buf);
        Ok(report)
    }

    fn fit_locked(&self) -> Result<TrainReport, String> {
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

/// A dataset folder's identity: its arm and seed from `manifest.json` and an FNV-1a hash of the
/// manifest's object list (ids, splits and counts), which does not change when a finished
/// dataset is rerun but does when any object's file does.
fn dataset_identity(data: &Path) -> Result<String, String> {
    let path = data.join("manifest.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let objects = v.get("objects").cloned().unwrap_or_default();
    Ok(format!(
        "{} seed {} with {} objects (fnv1a64 {})",
        v.get("arm").and_then(|a| a.as_str()).unwrap_or("?"),
        v.get("seed").map_or("?".into(), |s| s.to_string()),
        objects.as_array().map_or(0, Vec::len),
        fnv1a64_hex(objects.to_string().as_bytes())
    ))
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

    /// `train` resumed with another `--lr` or `--seed` used to mix the settings into one run;
    /// it is refused now, naming the setting, and `force_new` starts afresh beside the old run.
    #[test]
    fn a_resume_with_other_training_settings_is_refused_unless_forced_new() {
        use crate::data::generate::GeneratorConfig;
        use crate::data::pipeline::{ArmKind, DatasetPlan, run};
        let dir = std::env::temp_dir().join(format!("s2g-job-resume-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = DatasetPlan {
            out: dir.join("data"),
            arm: ArmKind::Single,
            objects: 2,
            holdout_every: 0,
            seed: 3,
            config: GeneratorConfig {
                max_positives: 10,
                surface_points: 200,
                ..GeneratorConfig::default()
            },
            force_new: false,
        };
        run(
            &plan,
            &grasp_core::robot::Gripper::franka_hand(),
            None,
            &|_| {},
        )
        .unwrap();
        let small = GraspGenConfig {
            pointnet: grasp_priors::PointNetConfig {
                widths: vec![8, 16],
            },
            head: vec![16],
            time_dim: 8,
            sample_dim: 8,
            time_features: 4,
            ..GraspGenConfig::default()
        };
        let config = dir.join("small.json");
        std::fs::write(&config, serde_json::to_string(&small).unwrap()).unwrap();
        let job = |lr: f64, seed: u64, force_new: bool| TrainJob {
            model: ModelKind::GraspGen,
            data: plan.out.clone(),
            out: dir.join("w"),
            run_dir: None,
            config: Some(config.clone()),
            init: None,
            kappa: Some(5.0),
            cloud_points: 100,
            run: TrainConfig {
                seed,
                epochs: 1,
                steps_per_epoch: 1,
                objects_per_batch: 2,
                points_per_cloud: 32,
                grasps_per_object: 4,
                learning_rate: lr,
                progress: false,
                ..TrainConfig::default()
            },
            force_new,
        };
        job(1e-3, 0, false).load().unwrap().fit().unwrap();
        let e = match job(2e-3, 0, false).load().unwrap().fit() {
            Ok(_) => panic!("resumed under another learning rate"),
            Err(e) => e,
        };
        assert!(e.contains("learning_rate: was 0.001, now 0.002"), "{e}");
        let e = job(1e-3, 5, false).load().unwrap().fit().err().unwrap();
        assert!(e.contains("seed: was 0, now 5"), "{e}");
        let r = job(2e-3, 0, true).load().unwrap().fit().unwrap();
        let old = r.moved_aside.expect("the old run was moved aside");
        assert!(old.join("state.json").is_file(), "{}", old.display());
        std::fs::remove_dir_all(&dir).ok();
        std::fs::remove_dir_all(&old).ok();
    }
}
