//! The JSON record of a run, and writing it atomically.
//!
//! Schema `steer2grasp/run-v1` (one object):
//!
//! | key | content |
//! |---|---|
//! | `schema` | `"steer2grasp/run-v1"` |
//! | `scene` | `name` and `robots` (`name`, `model`, `base` as a 4×4 row-major matrix) |
//! | `arm`, `method`, `prior` | `"single"`/`"dual"`, the method's CLI name, `"shipped"`, the weight file, or `{"kind": "custom", "name": …}` for a user's model ([`crate::custom`]) |
//! | `config` | the full [`SteerConfig`] used (seed included) |
//! | `requested`, `sampled` | `N`, and how many prior samples were drawn (`M` for oversampling) |
//! | `grasps` | one [`GraspRecord`] per grasp (dual: per pair), sorted by `rank` |
//! | `summary` | fractions reachable / collision-free / feasible, mean reward and quality |
//! | `diagnostics` | ESS per level, resampling events, unique ancestors (see [`Diagnostics`]) |
//! | `warnings` | plain-language warnings, e.g. "no grasp is reachable" |
//! | `timing` | milliseconds per stage ([`Timing`]); **varies between runs**, may be omitted |
//!
//! Everything but `timing` is a pure function of the inputs and the seed, and is written with a
//! fixed key order, so the same seed gives a byte-identical file when `timing` is omitted
//! ([`RunOutput::to_json`] with `with_timing = false`, the CLI's `--no-timing`).

use grasp_core::reward::Judges;
use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::config::SteerConfig;
use super::error::SteerError;
use super::method::Method;
use grasp_core::grasp::dataset::Pose4;
use grasp_core::reward::{SingleArmTerms, Verdicts};

/// Identifier of this schema, written as `schema`.
pub const SCHEMA: &str = "steer2grasp/run-v1";

/// Single or dual arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum Arm {
    /// One arm, GraspGen-style prior.
    Single,
    /// Two arms, DAGDiff-style prior.
    Dual,
}

/// Which prior produced the grasps. Weights are written as a plain string (`"shipped"` or the
/// weight file's path), so records of the shipped priors are unchanged by the custom variant.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PriorRecord {
    /// `"shipped"` or the path of the user's weight file.
    Weights(String),
    /// A user's model ([`crate::EpsModel`] or [`crate::ScoreModel`]).
    Custom {
        /// Always `"custom"`.
        kind: String,
        /// The model's own name.
        name: String,
    },
}

impl PriorRecord {
    /// The record of a user's model called `name`.
    pub fn custom(name: impl Into<String>) -> Self {
        PriorRecord::Custom {
            kind: "custom".into(),
            name: name.into(),
        }
    }
}

impl From<&str> for PriorRecord {
    fn from(weights: &str) -> Self {
        PriorRecord::Weights(weights.into())
    }
}

impl From<String> for PriorRecord {
    fn from(weights: String) -> Self {
        PriorRecord::Weights(weights)
    }
}

impl std::fmt::Display for PriorRecord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PriorRecord::Weights(w) => f.write_str(w),
            PriorRecord::Custom { name, .. } => write!(f, "custom prior {name}"),
        }
    }
}

/// The complete record of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutput {
    /// [`SCHEMA`].
    pub schema: String,
    /// The scene and its robots.
    pub scene: SceneInfo,
    /// Single or dual arm.
    pub arm: Arm,
    /// How the grasps were produced.
    pub method: Method,
    /// `"shipped"`, the path of the user's weight file, or `{kind: "custom", name}`.
    pub prior: PriorRecord,
    /// The configuration used, seed included.
    pub config: SteerConfig,
    /// `N`.
    pub requested: usize,
    /// Prior samples drawn (`N`, or `M` for oversampling).
    pub sampled: usize,
    /// The grasps (pairs), best first.
    pub grasps: Vec<GraspRecord>,
    /// Population statistics of `grasps`.
    pub summary: Summary,
    /// What the sampler did.
    pub diagnostics: Diagnostics,
    /// Warnings for the user (the run still succeeded).
    pub warnings: Vec<String>,
    /// Wall-clock time per stage; differs from run to run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<Timing>,
}

/// The scene a run used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneInfo {
    /// The scene's name (or its file name).
    pub name: String,
    /// The robots used, in arm order.
    pub robots: Vec<RobotInfo>,
}

/// One robot of the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotInfo {
    /// Placement name in the scene.
    pub name: String,
    /// Model name (`panda`, `ur5e`, …).
    pub model: String,
    /// Base pose in the world, 4×4 row-major.
    pub base: Pose4,
    /// What decided this arm's verdicts in `grasps` (exact meshes, spheres, solid or cloud); absent
    /// in records written before the exact judges.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub judges: Option<Judges>,
}

/// One grasp (single arm) or grasp pair (dual arm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspRecord {
    /// 1 = best by `quality` (ties by reward).
    pub rank: usize,
    /// World poses of the gripper base, 4×4 row-major, in arm order (one, or two for dual).
    pub poses: Vec<Pose4>,
    /// The chosen IK configuration of each arm, in arm order (empty for a non-finite pose).
    pub joints: Vec<Vec<f64>>,
    /// The reward and every term.
    pub reward: RewardRecord,
    /// Binary feasibility verdicts.
    pub verdicts: VerdictRecord,
    /// Final quality: discriminator confidence in `[0, 1]` (single arm) or the analytic dual
    /// force-closure ε-quality, 0 without closure (dual arm); `None` if it could not be computed.
    pub quality: Option<f64>,
}

/// A reward with its breakdown.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RewardRecord {
    /// The total used for steering and ranking: Eq. 14 (single) or Eq. 15 (dual), plus any
    /// user terms.
    pub total: f64,
    /// Each arm's Eq. 14 terms (`ik`, `env`, `obj`, `self`, `total`), in arm order.
    pub arms: Vec<SingleArmTerms>,
    /// `r_inter` (dual arm only).
    pub inter: Option<f64>,
    /// User terms by name: the weighted contribution to `total`.
    pub extra: BTreeMap<String, f64>,
}

/// The verdicts of a grasp (pair).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerdictRecord {
    /// Every arm reachable (IK within 1 cm / 2° by default).
    pub reachable: bool,
    /// No arm touches an obstacle.
    pub collision_free_env: bool,
    /// No arm collides with itself.
    pub collision_free_self: bool,
    /// No arm link touches the object cloud.
    pub collision_free_object: bool,
    /// The two arms are apart (dual arm only).
    pub collision_free_inter: Option<bool>,
    /// All of the above.
    pub feasible: bool,
    /// Each arm's own verdicts, in arm order.
    pub arms: Vec<Verdicts>,
}

/// Fractions over the returned grasps (0 when there are none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of grasps returned.
    pub count: usize,
    /// Fraction reachable.
    pub reachable: f64,
    /// Fraction collision-free of every kind.
    pub collision_free: f64,
    /// Fraction satisfying every constraint.
    pub feasible: f64,
    /// Mean reward total (`None` without grasps).
    pub mean_reward: Option<f64>,
    /// Mean quality over the grasps that have one.
    pub mean_quality: Option<f64>,
}

/// What the sampler did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// One entry per level visited, from `T − 1` down to 0.
    pub steps: Vec<StepRecord>,
    /// Number of resampling events.
    pub resample_events: usize,
    /// Distinct initial particles among the final population's ancestors.
    pub unique_founders: usize,
    /// Estimate of `log Z` of the tilt (0 without steering events).
    pub log_normalizer: f64,
    /// What the local refinement did (FK + LR only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine: Option<super::refine::RefineStats>,
}

/// One level of the reverse diffusion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// The level reached.
    pub level: usize,
    /// Whether the population was reweighted here.
    pub event: bool,
    /// ESS after reweighting, in `[1, N]`.
    pub ess: f64,
    /// Whether it was resampled here.
    pub resampled: bool,
    /// Distinct parents when resampled, else `N`.
    pub unique_ancestors: usize,
    /// Mean reward of the Tweedie estimates at an event.
    pub mean_reward: Option<f64>,
}

/// Wall-clock milliseconds per stage. Not deterministic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Timing {
    /// Loading weights and conditioning the prior on the cloud (encoder run).
    pub setup_ms: f64,
    /// The reverse diffusion, with steering and rejuvenation if any.
    pub sampling_ms: f64,
    /// The full evaluation (IK, clearances, verdicts) of the final grasps, and selection.
    pub evaluation_ms: f64,
    /// Final quality scores.
    pub quality_ms: f64,
    /// Everything.
    pub total_ms: f64,
}

impl RunOutput {
    /// The record as pretty JSON; `with_timing = false` drops `timing`, making the text a pure
    /// function of the inputs and the seed.
    pub fn to_json(&self, with_timing: bool) -> String {
        let mut copy;
        let out = if with_timing || self.timing.is_none() {
            self
        } else {
            copy = self.clone();
            copy.timing = None;
            &copy
        };
        // Serialising plain data with string keys cannot fail.
        let mut s = serde_json::to_string_pretty(out).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Writes [`RunOutput::to_json`] to `path` atomically: into a temporary file beside it, then
    /// renamed over it, so a reader never sees half a file.
    pub fn write(&self, path: &Path, with_timing: bool) -> Result<(), SteerError> {
        write_atomically(path, self.to_json(with_timing).as_bytes())
    }

    /// Reads a record back.
    pub fn load(path: &Path) -> Result<Self, SteerError> {
        let io = |message: String| SteerError::Io {
            path: path.to_path_buf(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| io(e.to_string()))?;
        serde_json::from_str(&text).map_err(|e| io(e.to_string()))
    }
}

/// Writes `bytes` to `path` through a temporary sibling and a rename
/// ([`grasp_core::io::atomic::write_atomic`]): only a regular file or a new path is written;
/// a symbolic link, a directory or a device is refused.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SteerError> {
    grasp_core::io::atomic::write_atomic(path, bytes).map_err(|e| SteerError::Io {
        path: path.to_path_buf(),
        message: e.reason(),
    })
}

impl Summary {
    /// The statistics of `grasps`.
    pub fn of(grasps: &[GraspRecord]) -> Self {
        let n = grasps.len();
        let frac = |f: &dyn Fn(&GraspRecord) -> bool| {
            if n == 0 {
                0.0
            } else {
                grasps.iter().filter(|g| f(g)).count() as f64 / n as f64
            }
        };
        let qualities: Vec<f64> = grasps.iter().filter_map(|g| g.quality).collect();
        Summary {
            count: n,
            reachable: frac(&|g| g.verdicts.reachable),
            collision_free: frac(&|g| {
                let v = &g.verdicts;
                v.collision_free_env
                    && v.collision_free_self
                    && v.collision_free_object
                    && v.collision_free_inter.unwrap_or(true)
            }),
            feasible: frac(&|g| g.verdicts.feasible),
            mean_reward: (n > 0)
                .then(|| grasps.iter().map(|g| g.reward.total).sum::<f64>() / n as f64),
            mean_quality: (!qualities.is_empty())
                .then(|| qualities.iter().sum::<f64>() / qualities.len() as f64),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("steer-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.json");
        write_atomically(&p, b"one").unwrap();
        write_atomically(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        let e = write_atomically(&dir.join("missing/x.json"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `generate --out` a symlink or a non-regular file: refused, and the target is untouched.
    #[cfg(unix)]
    #[test]
    fn atomic_write_refuses_links_and_non_regular_files() {
        let dir = std::env::temp_dir().join(format!("steer-out-refuse-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let real = dir.join("real.json");
        std::fs::write(&real, b"old").unwrap();
        let link = dir.join("link.json");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let e = write_atomically(&link, b"new").unwrap_err().to_string();
        assert!(
            e.starts_with(&link.display().to_string()) && e.contains("symbolic link"),
            "{e}"
        );
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&real).unwrap(), b"old");
        let sub = dir.join("sub.json");
        std::fs::create_dir(&sub).unwrap();
        let e = write_atomically(&sub, b"new").unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        assert!(sub.is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn summary_of_nothing_is_zero_not_nan() {
        let s = Summary::of(&[]);
        assert_eq!((s.count, s.reachable, s.feasible), (0, 0.0, 0.0));
        assert!(s.mean_reward.is_none());
    }
}
