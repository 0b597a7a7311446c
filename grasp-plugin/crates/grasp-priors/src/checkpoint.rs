//! Saving and loading weights.
//!
//! A model is stored as two files side by side: `<name>.bpk`, burn's burnpack record of the
//! parameters, and `<name>.json`, which says which kind of model it is and holds the
//! configuration that fixes its architecture. Loading rebuilds the model from the JSON and
//! applies the record with burn's validation, so a weight file of another architecture or of
//! the other prior is refused with an error naming the file, not a shape panic later on.
//!
//! The JSON also holds `weights_sha256`, the SHA-256 ([`crate::sha256`]) of the `.bpk` file's
//! bytes, written by [`Checkpoint::save`] once the `.bpk` is on disk. Loading (from files or
//! from memory, the shipped weights included) recomputes it and refuses a tensor file whose
//! digest differs, giving both, before any tensor is read: a `.bpk` with flipped bytes, a
//! truncated copy or one from another run no longer loads as normal-looking weights. A JSON
//! without the field (written before checksums existed) is accepted with a warning on standard
//! error that gives the file's digest, to be pasted in as `"weights_sha256"`.

use std::fs;
use std::path::{Path, PathBuf};

use burn::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::batch::BatchContent;
use super::config::{DagDiffConfig, DiscriminatorConfig, GraspGenConfig};
use super::dagdiff::ScoreNet;
use super::discriminator::Discriminator;
use super::error::PriorError;
use super::graspgen::EpsNet;
use super::sha256::sha256_hex;
use burn::store::{ModuleRecord, RecordError};

/// The kinds of learned model this crate stores.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// [`EpsNet`], the single-arm ε-network.
    GraspGen,
    /// [`Discriminator`].
    Discriminator,
    /// [`ScoreNet`], the dual-arm score network.
    DagDiff,
}

impl ModelKind {
    /// A human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::GraspGen => "GraspGen ε-network",
            ModelKind::Discriminator => "grasp discriminator",
            ModelKind::DagDiff => "DAGDiff score network",
        }
    }
}

/// A network this crate can train, save and load.
pub trait LearnedModel: Module + Sized {
    /// Its serde configuration (the architecture and the data-set constants).
    type Config: Clone + PartialEq + std::fmt::Debug + Serialize + DeserializeOwned;
    /// Its kind, recorded beside the weights.
    const KIND: ModelKind;
    /// Which grasps its training batches hold.
    const CONTENT: BatchContent;
    /// A freshly initialised model.
    fn build(config: &Self::Config, seed: u64, device: &Device) -> Result<Self, PriorError>;
    /// Checks the configuration's ranges.
    fn validate(config: &Self::Config) -> Result<(), PriorError>;
    /// The translation scale κ its inputs use.
    fn kappa(config: &Self::Config) -> f64;
    /// Whether a run stored with `stored` may be resumed with `config`: by default only the
    /// same configuration; a model with training-only settings allows those to change.
    fn resumable(stored: &Self::Config, config: &Self::Config) -> bool {
        stored == config
    }
    /// The start of a new run with `config` from a trained model `init` of configuration
    /// `stored` (a warm start): by default `init` itself, when the run could resume from it;
    /// a model whose configuration can grow (the ε-network's fine head) grows it here.
    fn warm_start(
        init: Self,
        stored: &Self::Config,
        config: &Self::Config,
    ) -> Result<Self, PriorError> {
        if Self::resumable(stored, config) {
            Ok(init)
        } else {
            Err(PriorError::InvalidConfig(
                "the warm-start weights describe another model configuration than the run's".into(),
            ))
        }
    }
}

impl LearnedModel for EpsNet {
    type Config = GraspGenConfig;
    const KIND: ModelKind = ModelKind::GraspGen;
    const CONTENT: BatchContent = BatchContent::Positives;
    fn build(config: &GraspGenConfig, seed: u64, device: &Device) -> Result<Self, PriorError> {
        EpsNet::new(config, seed, device)
    }
    fn validate(config: &GraspGenConfig) -> Result<(), PriorError> {
        config.validate()
    }
    fn kappa(config: &GraspGenConfig) -> f64 {
        config.kappa
    }
    fn resumable(stored: &GraspGenConfig, config: &GraspGenConfig) -> bool {
        stored.architecture() == config.architecture()
    }
    /// Also accepts a network without a fine head for a configuration with one: the fine head
    /// starts as a copy of the main head ([`EpsNet::with_fine_head`]).
    fn warm_start(
        init: Self,
        stored: &GraspGenConfig,
        config: &GraspGenConfig,
    ) -> Result<Self, PriorError> {
        if Self::resumable(stored, config) {
            return Ok(init);
        }
        let grown = GraspGenConfig {
            fine_head: config.fine_head.clone(),
            ..stored.clone()
        };
        if stored.fine_head.is_none()
            && config.fine_head.is_some()
            && Self::resumable(&grown, config)
        {
            return Ok(init.with_fine_head(config));
        }
        Err(PriorError::InvalidConfig(
            "the warm-start weights describe another ε-network than the run's configuration (only \
             a fine_head may be added, and the training-only settings changed)"
                .into(),
        ))
    }
}

impl LearnedModel for Discriminator {
    type Config = DiscriminatorConfig;
    const KIND: ModelKind = ModelKind::Discriminator;
    const CONTENT: BatchContent = BatchContent::Labelled;
    fn build(config: &DiscriminatorConfig, seed: u64, device: &Device) -> Result<Self, PriorError> {
        Discriminator::new(config, seed, device)
    }
    fn validate(config: &DiscriminatorConfig) -> Result<(), PriorError> {
        config.validate()
    }
    fn kappa(config: &DiscriminatorConfig) -> f64 {
        config.kappa
    }
}

impl LearnedModel for ScoreNet {
    type Config = DagDiffConfig;
    const KIND: ModelKind = ModelKind::DagDiff;
    const CONTENT: BatchContent = BatchContent::Pairs;
    fn build(config: &DagDiffConfig, seed: u64, device: &Device) -> Result<Self, PriorError> {
        ScoreNet::new(config, seed, device)
    }
    fn validate(config: &DagDiffConfig) -> Result<(), PriorError> {
        config.validate()
    }
    fn kappa(config: &DagDiffConfig) -> f64 {
        config.kappa
    }
}

/// The JSON written beside a weight file.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct ModelMeta<C> {
    kind: ModelKind,
    config: C,
    /// SHA-256 of the `.bpk` file (absent in files written before checksums existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    weights_sha256: Option<String>,
}

/// Paths of a stored model: `<stem>.bpk` (weights) and `<stem>.json` (kind + configuration).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Checkpoint {
    /// The weight file.
    pub weights: PathBuf,
    /// The configuration file.
    pub meta: PathBuf,
}

impl Checkpoint {
    /// The two files of `stem` (any extension of `stem` is replaced).
    pub fn at(stem: impl AsRef<Path>) -> Self {
        let stem = stem.as_ref();
        Self {
            weights: stem.with_extension("bpk"),
            meta: stem.with_extension("json"),
        }
    }

    /// Writes `model`'s weights and `config`.
    pub fn save<M: LearnedModel>(&self, model: &M, config: &M::Config) -> Result<(), PriorError> {
        // The tensors first, then the description with their digest: a save interrupted in
        // between leaves a pair whose checksum no longer matches, which loading refuses.
        model
            .clone()
            .into_record()
            .save(&self.weights)
            .map_err(|e| io_error(&self.weights, e))?;
        let bytes = fs::read(&self.weights).map_err(|e| io_error(&self.weights, e))?;
        let meta = ModelMeta {
            kind: M::KIND,
            config: config.clone(),
            weights_sha256: Some(sha256_hex(&bytes)),
        };
        write_json(&self.meta, &meta)
    }

    /// Rebuilds the model from the stored configuration and loads its weights onto `device`.
    pub fn load<M: LearnedModel>(&self, device: &Device) -> Result<(M, M::Config), PriorError> {
        let text = fs::read_to_string(&self.meta).map_err(|e| io_error(&self.meta, e))?;
        let config = parse_meta::<M>(&text, &self.meta)?;
        if !self.weights.is_file() {
            return Err(PriorError::Io {
                path: self.weights.clone(),
                message: "no such weight file".into(),
            });
        }
        let bytes = fs::read(&self.weights).map_err(|e| io_error(&self.weights, e))?;
        verify_checksum::<M>(&text, &self.meta, &bytes, &self.weights)?;
        let record = ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes));
        let model = apply_record::<M>(record, &config, &self.weights, device)?;
        Ok((model, config))
    }
}

/// Loads a model from its two files held in memory (e.g. embedded with `include_bytes!`);
/// `label` names the pair in errors, as [`Checkpoint::load`] names the files.
pub fn load_from_memory<M: LearnedModel>(
    meta: &str,
    weights: &[u8],
    label: &Path,
    device: &Device,
) -> Result<(M, M::Config), PriorError> {
    load_from_memory_checked(meta, weights, label, device, true)
}

/// [`load_from_memory`], verifying the checksum only if `verify` (the shipped weights are
/// verified by the crate's tests instead, see `shipped.rs`).
pub(crate) fn load_from_memory_checked<M: LearnedModel>(
    meta: &str,
    weights: &[u8],
    label: &Path,
    device: &Device,
    verify: bool,
) -> Result<(M, M::Config), PriorError> {
    let config = parse_meta::<M>(meta, label)?;
    if verify {
        verify_checksum::<M>(meta, label, weights, label)?;
    }
    let record = ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(weights.to_vec()));
    let model = apply_record::<M>(record, &config, label, device)?;
    Ok((model, config))
}

/// Checks `weights` (the bytes of the file `weights_path`) against the `weights_sha256` of the
/// description `meta_text` read from `meta_path` (see the module docs).
pub(crate) fn verify_checksum<M: LearnedModel>(
    meta_text: &str,
    meta_path: &Path,
    weights: &[u8],
    weights_path: &Path,
) -> Result<(), PriorError> {
    let mismatch = |message: String| PriorError::Mismatch {
        path: weights_path.to_path_buf(),
        expected: M::KIND.name().into(),
        message,
    };
    let probe: serde_json::Value = serde_json::from_str(meta_text).map_err(|e| {
        mismatch(format!(
            "{}: not a model description: {e}",
            meta_path.display()
        ))
    })?;
    let found = sha256_hex(weights);
    match probe.get("weights_sha256") {
        None => {
            eprintln!(
                "warning: {} has no weights_sha256, so {} is loaded unverified; its SHA-256 is \
                 {found} (add \"weights_sha256\": \"{found}\" to check it from now on)",
                meta_path.display(),
                weights_path.display()
            );
            Ok(())
        }
        Some(serde_json::Value::String(expected)) if expected.eq_ignore_ascii_case(&found) => {
            Ok(())
        }
        Some(serde_json::Value::String(expected)) => Err(mismatch(format!(
            "checksum mismatch: {} expects weights_sha256 {expected}, the file has {found} \
             (the tensor file is corrupt, truncated, or not the one this description was \
             written with)",
            meta_path.display()
        ))),
        Some(other) => Err(mismatch(format!(
            "{}: weights_sha256 must be a string of 64 hex digits, got {other}",
            meta_path.display()
        ))),
    }
}

/// Reads a model description, checking that it is of kind `M` and usable.
pub(crate) fn parse_meta<M: LearnedModel>(
    text: &str,
    path: &Path,
) -> Result<M::Config, PriorError> {
    let mismatch = |message: String| PriorError::Mismatch {
        path: path.to_path_buf(),
        expected: M::KIND.name().into(),
        message,
    };
    let probe: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| mismatch(format!("not a model description: {e}")))?;
    let found: Option<ModelKind> = probe
        .get("kind")
        .and_then(|k| serde_json::from_value(k.clone()).ok());
    if found != Some(M::KIND) {
        return Err(mismatch(format!(
            "it describes {}",
            found.map_or("no known model", |k| k.name())
        )));
    }
    let meta: ModelMeta<M::Config> = serde_json::from_value(probe)
        .map_err(|e| mismatch(format!("unreadable configuration: {e}")))?;
    M::validate(&meta.config)
        .map_err(|e| mismatch(format!("the stored configuration is unusable: {e}")))?;
    Ok(meta.config)
}

/// Loads a bare weight file into a model built from `config`. A missing file, a corrupt one, or
/// one whose tensors do not match this architecture (names or shapes) is an error naming the
/// file.
pub fn load_weights<M: LearnedModel>(
    path: &Path,
    config: &M::Config,
    device: &Device,
) -> Result<M, PriorError> {
    if !path.is_file() {
        return Err(PriorError::Io {
            path: path.to_path_buf(),
            message: "no such weight file".into(),
        });
    }
    apply_record::<M>(ModuleRecord::load(path), config, path, device)
}

/// Builds `M` from `config` and applies a record read from `path` (a file or a label).
fn apply_record<M: LearnedModel>(
    record: Result<ModuleRecord, RecordError>,
    config: &M::Config,
    path: &Path,
    device: &Device,
) -> Result<M, PriorError> {
    let record = record.map_err(|e| PriorError::Mismatch {
        path: path.to_path_buf(),
        expected: M::KIND.name().into(),
        message: format!("not a readable burnpack record ({e})"),
    })?;
    // Seed 0: every parameter is overwritten by the record, so the initial draw is irrelevant.
    let model = M::build(config, 0, device)?;
    model
        .try_load_record(record)
        .map_err(|e| PriorError::Mismatch {
            path: path.to_path_buf(),
            expected: M::KIND.name().into(),
            message: match e {
                RecordError::Validation(m) => {
                    format!("wrong architecture or other model's weights ({m})")
                }
                RecordError::Io(m) => m,
            },
        })
}

/// Writes `value` as pretty JSON to `path` (used for weights' `.json` and training state).
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), PriorError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| io_error(path, e))?;
    fs::write(path, text).map_err(|e| io_error(path, e))
}

/// A [`PriorError::Io`] naming `path`.
pub fn io_error(path: &Path, e: impl std::fmt::Display) -> PriorError {
    PriorError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}
