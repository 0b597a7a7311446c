//! The weights shipped with the crate, embedded in the binary, and the choice between them and a
//! user's own files.
//!
//! `grasp-plugin/weights/` holds the three models trained on this project's default datasets
//! (see `docs/priors.md` for how, how long, and how good). They are compiled in with
//! `include_bytes!`, so every binary and example runs from any directory with no download. Each
//! `.json` holds the SHA-256 of its `.bpk`; the tests check the embedded pairs against it (a
//! user's files are checked at every load).

use std::path::{Path, PathBuf};

use super::checkpoint::{Checkpoint, LearnedModel, load_from_memory_checked};
use super::dagdiff::ScoreNet;
use super::discriminator::Discriminator;
use super::error::PriorError;
use super::foreign::{ForeignFormat, load_foreign_described};
use super::graspgen::EpsNet;

/// Where a model's weights come from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Weights {
    /// The weights shipped in `grasp-plugin/weights/` (embedded in the binary).
    #[default]
    Shipped,
    /// A `FILE.bpk` + `FILE.json` pair written by `steer2grasp train` (any extension of the
    /// path is replaced).
    File(PathBuf),
    /// A checkpoint trained elsewhere (`.pth`, `.pt` or `.safetensors`, see
    /// [`foreign`](super::foreign)), with `meta` the JSON description (kind + configuration, and
    /// optionally `"foreign"` loader options) that fixes the architecture it is loaded into.
    Foreign {
        /// The foreign weight file.
        path: PathBuf,
        /// Its model description.
        meta: PathBuf,
    },
}

impl Weights {
    /// `None` → shipped, `Some(path)` → that file (the usual `--weights` option). A `.pth`,
    /// `.pt` or `.safetensors` path is a foreign checkpoint described by the `.json` beside it
    /// (`model.pth` → `model.json`); any other path is a `train` checkpoint pair.
    pub fn from_option(path: Option<&Path>) -> Self {
        match path {
            None => Weights::Shipped,
            Some(p) if ForeignFormat::of_path(p).is_some() => Weights::Foreign {
                path: p.to_path_buf(),
                meta: p.with_extension("json"),
            },
            Some(p) => Weights::File(p.to_path_buf()),
        }
    }

    /// Loads a model of type `M` (on the inference device). A file of the other prior or of
    /// another architecture is refused with an error naming the file.
    pub fn load<M: Shipped>(&self) -> Result<(M, M::Config), PriorError> {
        let device = super::inference_device();
        match self {
            // The embedded bytes are fixed at build time and the test
            // `every_shipped_description_carries_its_tensor_files_checksum` checks them against
            // their descriptions' checksums, so hashing 25 MB again in every process (about a
            // third of a single-arm `generate`) would check nothing new.
            Weights::Shipped => load_from_memory_checked::<M>(
                M::SHIPPED_META,
                M::SHIPPED_WEIGHTS,
                Path::new(M::SHIPPED_NAME),
                &device,
                false,
            ),
            Weights::File(path) => Checkpoint::at(path).load::<M>(&device),
            Weights::Foreign { path, meta } => load_foreign_described::<M>(path, meta, &device),
        }
    }
}

/// A model that has shipped weights.
pub trait Shipped: LearnedModel {
    /// The embedded description (`<name>.json`).
    const SHIPPED_META: &'static str;
    /// The embedded burnpack record (`<name>.bpk`).
    const SHIPPED_WEIGHTS: &'static [u8];
    /// The file the embedded weights came from, for messages.
    const SHIPPED_NAME: &'static str;
}

impl Shipped for EpsNet {
    const SHIPPED_META: &'static str = include_str!("../../../weights/graspgen.json");
    const SHIPPED_WEIGHTS: &'static [u8] = include_bytes!("../../../weights/graspgen.bpk");
    const SHIPPED_NAME: &'static str = "grasp-plugin/weights/graspgen.bpk";
}

impl Shipped for Discriminator {
    const SHIPPED_META: &'static str = include_str!("../../../weights/discriminator.json");
    const SHIPPED_WEIGHTS: &'static [u8] = include_bytes!("../../../weights/discriminator.bpk");
    const SHIPPED_NAME: &'static str = "grasp-plugin/weights/discriminator.bpk";
}

impl Shipped for ScoreNet {
    const SHIPPED_META: &'static str = include_str!("../../../weights/dagdiff.json");
    const SHIPPED_WEIGHTS: &'static [u8] = include_bytes!("../../../weights/dagdiff.bpk");
    const SHIPPED_NAME: &'static str = "grasp-plugin/weights/dagdiff.bpk";
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GraspGenConfig;
    use crate::checkpoint::load_from_memory;
    use crate::sha256::sha256_hex;

    /// A `.bpk` with 4 KB of flipped bytes used to load and give normal-looking grasps; it is
    /// refused now with the expected and the found checksum. A description from before
    /// checksums (no `weights_sha256`) still loads, with a warning.
    #[test]
    fn a_weight_file_with_flipped_bytes_is_refused_with_both_checksums() {
        let dir = std::env::temp_dir().join(format!("s2g-shipped-flip-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut bytes = EpsNet::SHIPPED_WEIGHTS.to_vec();
        let mid = bytes.len() / 2;
        for b in &mut bytes[mid..mid + 4096] {
            *b ^= 0xff;
        }
        std::fs::write(dir.join("w.bpk"), &bytes).unwrap();
        std::fs::write(dir.join("w.json"), EpsNet::SHIPPED_META).unwrap();
        let err = Weights::File(dir.join("w"))
            .load::<EpsNet>()
            .unwrap_err()
            .to_string();
        let expected = sha256_hex(EpsNet::SHIPPED_WEIGHTS);
        assert!(
            err.contains("checksum mismatch")
                && err.contains(&expected)
                && err.contains(&sha256_hex(&bytes))
                && err.contains("w.bpk"),
            "{err}"
        );
        let device = crate::inference_device();
        assert!(
            load_from_memory::<EpsNet>(EpsNet::SHIPPED_META, &bytes, Path::new("m"), &device)
                .is_err()
        );
        // The old format: no checksum field, the intact file loads.
        let mut meta: serde_json::Value =
            serde_json::from_str(Discriminator::SHIPPED_META).unwrap();
        meta.as_object_mut().unwrap().remove("weights_sha256");
        std::fs::write(dir.join("d.json"), meta.to_string()).unwrap();
        std::fs::write(dir.join("d.bpk"), Discriminator::SHIPPED_WEIGHTS).unwrap();
        Weights::File(dir.join("d"))
            .load::<Discriminator>()
            .unwrap();
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn every_shipped_description_carries_its_tensor_files_checksum() {
        for (meta, weights) in [
            (EpsNet::SHIPPED_META, EpsNet::SHIPPED_WEIGHTS),
            (Discriminator::SHIPPED_META, Discriminator::SHIPPED_WEIGHTS),
            (ScoreNet::SHIPPED_META, ScoreNet::SHIPPED_WEIGHTS),
        ] {
            let v: serde_json::Value = serde_json::from_str(meta).unwrap();
            assert_eq!(v["weights_sha256"], sha256_hex(weights));
        }
    }

    #[test]
    fn every_shipped_model_loads() {
        let (_, gg) = Weights::Shipped.load::<EpsNet>().unwrap();
        assert!(gg.kappa > 0.0);
        Weights::Shipped.load::<Discriminator>().unwrap();
        Weights::Shipped.load::<ScoreNet>().unwrap();
    }

    #[test]
    fn the_other_priors_embedded_file_is_refused_by_name() {
        let device = crate::inference_device();
        let err = load_from_memory::<EpsNet>(
            ScoreNet::SHIPPED_META,
            ScoreNet::SHIPPED_WEIGHTS,
            Path::new("dagdiff.bpk"),
            &device,
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("dagdiff.bpk") && err.contains("DAGDiff"),
            "{err}"
        );
    }

    #[test]
    fn a_missing_user_file_is_named() {
        let err = Weights::File("/no/such/weights".into())
            .load::<EpsNet>()
            .unwrap_err()
            .to_string();
        assert!(err.contains("/no/such/weights.json"), "{err}");
        let _ = GraspGenConfig::default();
    }
}
