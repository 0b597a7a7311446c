//! The one configuration of a steering run, with separate defaults for single and dual arm.
//!
//! Levels follow `smc-core`'s convention: level `t` is the state reached *after* a reverse step,
//! `T − 1, …, 0`, and level 0 is the clean sample. The paper's `𝒯_s ⊆ {1, …, T}` counts the same
//! levels; a final exact event at level 0 is always added by the engine.

use std::path::Path;

use serde::{Deserialize, Serialize};
use smc_core::{Schedule, Scheme};

use super::error::SteerError;
use super::guidance::GuidanceConfig;
use super::method::Method;
use super::refine::RefineConfig;
use grasp_core::reward::RewardConfig;

/// Fewest points an object cloud may have: the PointNet encoders max-pool over points, and with
/// fewer than this the embedding and the BottomKMean object clearance (k = 8) describe a
/// handful of points rather than an object.
pub const MIN_CLOUD_POINTS: usize = 32;

/// Smallest temperature `τ` a run accepts. The rewards are bounded by a few units, so at
/// `τ ≥ 1e-6` the log weights `r/τ` stay below ~1e7 and every log-space sum (and the run
/// record's `log_normalizer`) stays finite; below it the tilt `exp(r/τ)` is an argmax anyway,
/// and at subnormal `τ` the weights overflow.
pub const MIN_TAU: f64 = 1e-6;

/// Number of reverse steps of the single-arm (GraspGen-style) prior.
pub const SINGLE_ARM_STEPS: usize = 10;

/// Number of reverse steps of the dual-arm (DAGDiff-style) prior.
pub const DUAL_ARM_STEPS: usize = 225;

/// Everything that configures a run apart from the scene, the weights and the method.
///
/// Load a partial TOML file over an arm's defaults with [`SteerConfig::from_toml_str`]: missing
/// keys keep the defaults of that arm, unknown keys are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteerConfig {
    /// Number of grasps (particles) `N`.
    pub n: usize,
    /// Temperature `τ` of the tilt `exp(r/τ)` (paper Eq. 2): lower steers harder.
    pub tau: f64,
    /// The intermittent steering levels `𝒯_s` (reweight and resample there), strictly
    /// decreasing and each in `1..=T − 1` (level 0 is the final event, always added); may be
    /// empty when `ess_threshold` is set.
    pub steps: Vec<usize>,
    /// ESS-triggered option: reweight at *every* level and resample whenever `ESS/N` falls below
    /// this threshold (in `(0, 1]`), in addition to the levels of `steps`. `None`: only `steps`.
    /// Note that reweighting at every level evaluates the reward `T` times.
    pub ess_threshold: Option<f64>,
    /// `γ` of the tangent-perturbation rejuvenation `x ⊕ γ σ_t ε` of duplicates (paper Eq. 9).
    pub gamma: f64,
    /// Resampling scheme: `multinomial`, `stratified`, `systematic`, `residual` or `ssp`.
    #[serde(with = "scheme_name")]
    pub resampling: Scheme,
    /// `M` of the oversampling baseline: draw `M`, keep the best `N`. Only
    /// [`Method::Oversample`] reads it, and only that method needs `M ≥ N`
    /// ([`SteerConfig::validate_for`]); the other methods ignore it, whatever `n` is.
    pub oversample_m: usize,
    /// Points sampled on the object's surface when the scene carries no cloud (the same cloud
    /// conditions the prior and scores `d_obj`).
    pub cloud_points: usize,
    /// Reward weights and scales (paper Eqs. 14–15).
    pub reward: RewardConfig,
    /// Weight `w_q` of a grasp-quality term added to the single-arm steering reward,
    /// `w_q · (2c − 1)` with `c` the discriminator's confidence in the scored pose. Not in the
    /// paper's reward, whose terms are embodiment only: 0, the default, leaves it out. The dual
    /// arm has no such term, and there the value must stay 0.
    #[serde(default)]
    pub quality_weight: f64,
    /// Seed of the prior's noise, resampling, rejuvenation, IK starts and cloud sampling.
    pub seed: u64,
    /// Local refinement of [`super::Method::FkLr`] (paper Sec. IV-B).
    pub refine: RefineConfig,
    /// Gradient guidance of [`super::Method::Guidance`] (paper Sec. V-A, Eqs. 16–17).
    pub guidance: GuidanceConfig,
}

/// The most particles (`n`, or `oversample_m` for oversampling) one run may use. Memory and time
/// grow linearly with it (the network's activations for the whole population, one IK per
/// particle per level): the paper uses 50–500, and 10,000 already takes minutes and gigabytes here.
/// Larger populations: several runs with different seeds.
pub const MAX_PARTICLES: usize = 10_000;

fn too_many() -> String {
    format!(
        "at most {MAX_PARTICLES} (for more grasps, run several seeds with --seed and combine them)"
    )
}

impl SteerConfig {
    /// Defaults for one arm with the GraspGen-style prior (`T = 10`), and why:
    /// * `n = 50`, `oversample_m = 150`: the paper's single-arm (N, M) (Sec. V-A).
    /// * `tau = 0.25`: the paper's temperature ablation finds constraint satisfaction saturating
    ///   at `τ ≈ 0.25` for single arm while diversity keeps falling below it.
    /// * `steps = [8, 6, 4, 2]` (+ the final exact event at 0): with only ten levels, steering at
    ///   every other level leaves one unmodified prior step between events, so the prior can
    ///   repair what resampling and rejuvenation did, while the population is still reallocated
    ///   four times before it is clean. Level 9 is skipped: its Tweedie estimate is the clipped
    ///   first guess and says little about the final grasp.
    /// * `gamma = 0.5`: duplicates move by half the prior's own per-step noise `σ_t` — enough to
    ///   separate them, small against the prior's spread so they stay on its modes.
    /// * systematic resampling: the lowest-variance common scheme, the engine's default.
    /// * `cloud_points = 2048`: the size of the paper's clouds and of the reward's default.
    pub fn single_arm() -> Self {
        SteerConfig {
            n: 50,
            tau: 0.25,
            steps: vec![8, 6, 4, 2],
            ess_threshold: None,
            gamma: 0.5,
            resampling: Scheme::Systematic,
            oversample_m: 150,
            cloud_points: 2048,
            reward: RewardConfig::default(),
            quality_weight: 0.0,
            seed: 0,
            refine: RefineConfig::single_arm(),
            guidance: GuidanceConfig::default(),
        }
    }

    /// Defaults for two arms with the DAGDiff-style prior (`T = 225`), and why:
    /// * `n = 100`, `oversample_m = 500`: the paper's dual-arm (N, M).
    /// * `tau = 0.33`: where the paper's ablation sees dual-arm constraint satisfaction saturate.
    /// * `steps = [200, 175, …, 25]`: every 25 levels of the 200 annealed (noisy) Langevin levels,
    ///   eight events. A dual reward costs two IK solves per pair, so steering at every level
    ///   would multiply the run time by ~25 for little gain: between events Langevin dynamics
    ///   mixes locally anyway. The last event is at 25, where the 25 noise-free levels begin;
    ///   after that only the final exact event at 0 reweights.
    /// * `gamma = 0.5`: as for single arm, half the per-step Langevin noise (which is `σ_t`).
    /// * systematic resampling, 2,048 cloud points: as for single arm.
    pub fn dual_arm() -> Self {
        SteerConfig {
            n: 100,
            tau: 0.33,
            steps: vec![200, 175, 150, 125, 100, 75, 50, 25],
            oversample_m: 500,
            refine: RefineConfig::dual_arm(),
            ..Self::single_arm()
        }
    }

    /// Checks every value that all methods read; `num_steps` is the prior's `T` (levels must lie
    /// below it). `oversample_m` is checked by [`SteerConfig::validate_for`], for the one
    /// method that reads it.
    pub fn validate(&self, num_steps: usize) -> Result<(), SteerError> {
        if self.n == 0 {
            return Err(SteerError::config("n", "at least 1", 0));
        }
        if self.n > MAX_PARTICLES {
            return Err(SteerError::config("n", too_many(), self.n));
        }
        if !(self.tau.is_finite() && self.tau >= MIN_TAU) {
            return Err(SteerError::config(
                "tau",
                format!("positive, finite and at least {MIN_TAU:e}"),
                // Scientific for extremes, so that a subnormal τ does not print 320 digits.
                if self.tau != 0.0 && !(1e-3..1e6).contains(&self.tau.abs()) {
                    format!("{:e}", self.tau)
                } else {
                    self.tau.to_string()
                },
            ));
        }
        if !(self.gamma.is_finite() && self.gamma >= 0.0) {
            return Err(SteerError::config(
                "gamma",
                "finite and non-negative",
                self.gamma,
            ));
        }
        if let Some(t) = self.ess_threshold
            && !(t > 0.0 && t <= 1.0)
        {
            return Err(SteerError::config("ess_threshold", "in (0, 1]", t));
        }
        if let Some(&bad) = self.steps.iter().find(|&&l| l == 0 || l >= num_steps) {
            return Err(SteerError::config(
                "steps",
                format!(
                    "levels in 1..={} (T = {num_steps}; level 0 is the final event, always added)",
                    num_steps.saturating_sub(1)
                ),
                bad,
            ));
        }
        if self.steps.windows(2).any(|w| w[0] <= w[1]) {
            return Err(SteerError::config(
                "steps",
                "strictly decreasing levels (each once, from high to low, e.g. 8,6,4,2)",
                format!("{:?}", self.steps),
            ));
        }
        if self.steps.is_empty() && self.ess_threshold.is_none() {
            return Err(SteerError::config(
                "steps",
                "non-empty unless ess_threshold is set",
                "[]",
            ));
        }
        if self.cloud_points < MIN_CLOUD_POINTS {
            return Err(SteerError::config(
                "cloud_points",
                format!("at least {MIN_CLOUD_POINTS}"),
                self.cloud_points,
            ));
        }
        if !(self.quality_weight.is_finite() && self.quality_weight >= 0.0) {
            return Err(SteerError::config(
                "quality_weight",
                "finite and non-negative",
                self.quality_weight,
            ));
        }
        self.refine.validate()?;
        self.guidance.validate()?;
        self.reward
            .validate()
            .map_err(|e| SteerError::config(format!("reward.{}", e.field), e.expected, e.value))
    }

    /// [`SteerConfig::validate`], plus the checks of what only `method` reads: the
    /// oversampling baseline draws `oversample_m` samples to keep `n`, so it needs
    /// `oversample_m ≥ n`.
    pub fn validate_for(&self, method: Method, num_steps: usize) -> Result<(), SteerError> {
        self.validate(num_steps)?;
        if method == Method::Oversample && self.oversample_m > MAX_PARTICLES {
            return Err(SteerError::config(
                "oversample_m",
                too_many(),
                self.oversample_m,
            ));
        }
        if method == Method::Oversample && self.oversample_m < self.n {
            return Err(SteerError::config(
                "oversample_m",
                format!(
                    "at least n = {} for the oversample method, which keeps the best n of \
                     oversample_m draws (raise oversample_m, e.g. --oversample-m)",
                    self.n
                ),
                self.oversample_m,
            ));
        }
        Ok(())
    }

    /// The engine schedule: `steps` alone, the ESS trigger alone, or both.
    pub fn schedule(&self) -> Schedule {
        match (self.steps.is_empty(), self.ess_threshold) {
            (_, None) => Schedule::intermittent(self.steps.iter().copied()),
            (true, Some(t)) => Schedule::ess_triggered(t),
            (false, Some(t)) => Schedule::intermittent_and_ess(self.steps.iter().copied(), t),
        }
    }

    /// Parses a (partial) TOML config over `base`: keys in the text replace those of `base`,
    /// nested tables (`[reward.weights]`) key by key; unknown keys are errors.
    pub fn from_toml_str(text: &str, base: &SteerConfig, path: &Path) -> Result<Self, SteerError> {
        let syntax = |message: String| SteerError::ConfigSyntax {
            path: path.to_path_buf(),
            message,
        };
        let overlay: toml::Table = toml::from_str(text).map_err(|e| syntax(e.to_string()))?;
        let toml::Value::Table(mut merged) =
            toml::Value::try_from(base).map_err(|e| syntax(e.to_string()))?
        else {
            return Err(syntax("the base configuration is not a table".into()));
        };
        merge(&mut merged, overlay);
        toml::Value::Table(merged)
            .try_into()
            .map_err(|e: toml::de::Error| syntax(e.to_string()))
    }

    /// Reads a (partial) TOML config file over `base`.
    pub fn load(path: &Path, base: &SteerConfig) -> Result<Self, SteerError> {
        let text = std::fs::read_to_string(path).map_err(|e| SteerError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, base, path)
    }
}

/// Recursive table merge: tables merge key by key, anything else is replaced.
fn merge(base: &mut toml::Table, overlay: toml::Table) {
    for (k, v) in overlay {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Serialises a [`Scheme`] by its name (smc-core keeps serde out of its public types).
mod scheme_name {
    use serde::{Deserialize, Deserializer, Serializer};
    use smc_core::Scheme;

    pub fn serialize<S: Serializer>(scheme: &Scheme, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(scheme.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Scheme, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_defaults_are_valid_for_their_priors() {
        SteerConfig::single_arm()
            .validate(SINGLE_ARM_STEPS)
            .unwrap();
        SteerConfig::dual_arm().validate(DUAL_ARM_STEPS).unwrap();
        // The dual levels do not exist in the single-arm prior.
        let e = SteerConfig::dual_arm()
            .validate(SINGLE_ARM_STEPS)
            .unwrap_err()
            .to_string();
        assert!(e.contains("steps") && e.contains("200"), "{e}");
    }

    #[test]
    fn bad_values_name_their_field() {
        type Case = (fn(&mut SteerConfig), &'static str);
        let cases: [Case; 6] = [
            (|c| c.n = 0, "n must"),
            (|c| c.tau = f64::NAN, "tau"),
            (|c| c.gamma = -1.0, "gamma"),
            (|c| c.ess_threshold = Some(1.5), "ess_threshold"),
            (|c| c.oversample_m = 10, "oversample_m"),
            (|c| c.reward.scales.obj = 0.0, "reward.scales.obj"),
        ];
        for (mutate, field) in cases {
            let mut c = SteerConfig::single_arm();
            mutate(&mut c);
            let e = c
                .validate_for(Method::Oversample, SINGLE_ARM_STEPS)
                .unwrap_err()
                .to_string();
            assert!(e.contains(field), "{e}");
        }
    }

    #[test]
    fn particle_counts_are_bounded() {
        let mut c = SteerConfig::single_arm();
        c.n = MAX_PARTICLES + 1;
        let e = c.validate(100).unwrap_err().to_string();
        assert!(e.contains("n must be at most 10000"), "{e}");
        c.n = 50;
        c.oversample_m = 1_000_000_000;
        assert!(c.validate_for(Method::Fk, 100).is_ok());
        let e = c
            .validate_for(Method::Oversample, 100)
            .unwrap_err()
            .to_string();
        assert!(e.contains("oversample_m must be at most 10000"), "{e}");
    }

    #[test]
    fn oversample_m_binds_only_the_oversample_method() {
        // `generate --n 151` with the default M = 150: every other method runs.
        let c = SteerConfig {
            n: 151,
            ..SteerConfig::single_arm()
        };
        c.validate(SINGLE_ARM_STEPS).unwrap();
        for method in Method::ALL {
            let checked = c.validate_for(method, SINGLE_ARM_STEPS);
            if method == Method::Oversample {
                let e = checked.unwrap_err().to_string();
                assert!(
                    e.contains("oversample_m must be at least n = 151") && e.contains("150"),
                    "{e}"
                );
            } else {
                checked.unwrap_or_else(|e| panic!("{method}: {e}"));
            }
        }
    }

    #[test]
    fn tau_must_be_at_least_the_stated_bound() {
        for tau in [-1.0, 0.0, 1e-320, 1e-7, f64::INFINITY] {
            let c = SteerConfig {
                tau,
                ..SteerConfig::single_arm()
            };
            let e = c.validate(SINGLE_ARM_STEPS).unwrap_err().to_string();
            assert!(
                e.contains("tau must be") && e.contains("1e-6") && e.len() < 120,
                "{tau}: {e}"
            );
        }
        let c = SteerConfig {
            tau: MIN_TAU,
            ..SteerConfig::single_arm()
        };
        c.validate(SINGLE_ARM_STEPS).unwrap();
    }

    #[test]
    fn steps_must_strictly_decrease_inside_the_prior() {
        for (steps, shown) in [
            (vec![8, 8, 8], "[8, 8, 8]"),
            (vec![2, 8, 4], "[2, 8, 4]"),
            (vec![2, 4, 6, 8], "[2, 4, 6, 8]"),
            (vec![8, 6, 0], "got 0"),
            (vec![10, 6], "got 10"),
        ] {
            let c = SteerConfig {
                steps,
                ..SteerConfig::single_arm()
            };
            let e = c.validate(SINGLE_ARM_STEPS).unwrap_err().to_string();
            assert!(e.contains("steps must be") && e.contains(shown), "{e}");
        }
        for steps in [vec![9, 1], vec![5], vec![9, 8, 7, 6, 5, 4, 3, 2, 1]] {
            let c = SteerConfig {
                steps,
                ..SteerConfig::single_arm()
            };
            c.validate(SINGLE_ARM_STEPS).unwrap();
        }
    }

    #[test]
    fn partial_toml_keeps_the_arms_defaults() {
        let text = "tau = 0.5\nresampling = \"ssp\"\n[reward.weights]\nik = 3.0\n";
        let c = SteerConfig::from_toml_str(text, &SteerConfig::dual_arm(), Path::new("x.toml"))
            .unwrap();
        assert_eq!(c.tau, 0.5);
        assert_eq!(c.resampling, Scheme::Ssp);
        assert_eq!(c.reward.weights.ik, 3.0);
        assert_eq!(c.reward.weights.env, RewardConfig::default().weights.env);
        assert_eq!(c.n, 100);
        assert_eq!(c.steps, SteerConfig::dual_arm().steps);
        let e = SteerConfig::from_toml_str(
            "bogus = 1\n",
            &SteerConfig::single_arm(),
            Path::new("x.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("x.toml") && e.contains("bogus"), "{e}");
        let e = SteerConfig::from_toml_str(
            "resampling = \"nope\"\n",
            &SteerConfig::single_arm(),
            Path::new("y"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("nope"), "{e}");
    }

    #[test]
    fn schedules_follow_the_steps_and_the_ess_option() {
        let mut c = SteerConfig::single_arm();
        assert_eq!(c.schedule(), Schedule::intermittent([8, 6, 4, 2]));
        c.ess_threshold = Some(0.5);
        assert_eq!(
            c.schedule(),
            Schedule::intermittent_and_ess([8, 6, 4, 2], 0.5)
        );
        c.steps.clear();
        assert_eq!(c.schedule(), Schedule::ess_triggered(0.5));
    }
}
