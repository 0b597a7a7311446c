//! Serde configurations of the networks and samplers.
//!
//! A configuration fully determines a network's architecture, so it is stored beside every
//! weight file and checked on load: loading weights into a model built from another
//! configuration is refused with a clear error instead of a shape panic.

use serde::{Deserialize, Serialize};

use super::error::PriorError;
use super::local::LocalFeatureConfig;

/// PointNet object encoder: a shared per-point MLP followed by a max-pool over points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointNetConfig {
    /// Output widths of the shared per-point layers (the input width is 3); the last one is the
    /// embedding size. GraspGen's design: 64 → 128 → 256.
    pub widths: Vec<usize>,
}

impl Default for PointNetConfig {
    fn default() -> Self {
        Self {
            widths: vec![64, 128, 256],
        }
    }
}

impl PointNetConfig {
    /// The embedding size (the last width).
    pub fn embedding_dim(&self) -> usize {
        self.widths.last().copied().unwrap_or(0)
    }

    fn validate(&self) -> Result<(), PriorError> {
        if self.widths.is_empty() || self.widths.contains(&0) {
            return Err(PriorError::InvalidConfig(
                "PointNet widths must be non-empty and positive".into(),
            ));
        }
        Ok(())
    }
}

/// The DDPM compositional schedule: scaled-linear betas on translation dimensions, squared-cosine
/// on rotation dimensions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DdpmScheduleConfig {
    /// Number of diffusion steps `T`, for training and sampling alike.
    pub num_steps: usize,
    /// First translation beta (scaled-linear: linear in `√β`).
    pub beta_start: f64,
    /// Last translation beta.
    pub beta_end: f64,
    /// Offset `s` of the squared-cosine schedule (Nichol & Dhariwal use 0.008).
    pub cosine_offset: f64,
    /// Cap on the squared-cosine betas, so the last step stays invertible.
    pub max_beta: f64,
}

impl Default for DdpmScheduleConfig {
    fn default() -> Self {
        // With only 10 steps the last betas must be large for ᾱ_T to reach ~0 (ᾱ_10 ≈ 0.004 on
        // translations, ≈ 2e-5 on rotations), and the first one small: the sample is the
        // posterior mean E[x0 | x_1], blurred over √(1 − ᾱ_1). β_1 = 1e-4 blurs translations by
        // 0.01 scaled units (2 mm at κ = 5). The earlier β_1 = 0.05 blurred them by 4 cm, which
        // averaged neighbouring grasps into ones that miss: with the exact ε of the held-out
        // positives (`prior::oracle`) 65 % of samples held, against 88 % with these betas.
        Self {
            num_steps: 10,
            beta_start: 1e-4,
            beta_end: 0.9,
            cosine_offset: 0.008,
            max_beta: 0.999,
        }
    }
}

/// The most fit steps a [`GraspGenConfig`] may ask for (more suggests a typo: the steps converge
/// to a mode within a few).
pub const MAX_FIT_STEPS: usize = 100;

/// Upper bound on [`GraspGenConfig::sample_frequencies`]: at `2^16 π` the period is below the
/// `f32` resolution of a chart coordinate near 1, so more octaves would feed rounding noise.
pub const MAX_SAMPLE_FREQUENCIES: usize = 16;

/// GraspGen-style ε-network and sampler.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspGenConfig {
    /// Object encoder.
    pub pointnet: PointNetConfig,
    /// Width of the sinusoidal time features.
    pub time_features: usize,
    /// Width of the learned time embedding.
    pub time_dim: usize,
    /// Width of the learned embedding of the noisy sample.
    pub sample_dim: usize,
    /// Octaves of Fourier features of the noisy chart fed beside it: `sin(2^k π x_d)` and
    /// `cos(2^k π x_d)` for `k < sample_frequencies` and each of the six coordinates
    /// ([`super::graspgen::push_sample_input`]). An MLP fed six raw coordinates is slow to fit
    /// functions that change over millimetres and degrees (its spectral bias), which is what ε is
    /// at the lowest levels; the features give it those scales as inputs. `0` (the default, and
    /// what older weight files describe) feeds the chart alone.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sample_frequencies: usize,
    /// Hidden widths of the head MLP that predicts ε (its output width is 6).
    pub head: Vec<usize>,
    /// Noise schedule.
    pub schedule: DdpmScheduleConfig,
    /// Translation scale κ (1/m): a data-set constant that maps object-centred translations
    /// into roughly [−1, 1]; points are scaled by the same κ.
    pub kappa: f64,
    /// Local surface features at the control points of the pose each noisy sample decodes to,
    /// fed beside the sample ([`super::local`]); `None` (the default, and what older weight
    /// files describe) feeds the sample alone.
    #[serde(default)]
    pub local: Option<LocalFeatureConfig>,
    /// Training only: teach the lowest levels on the states the sampler reaches there
    /// ([`super::sampler_states`]); `None` (the default, and what older weight files describe)
    /// trains on noised data alone. It does not change the architecture, so a run may be
    /// resumed with it changed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampler_states: Option<SamplerStateConfig>,
    /// A second head of the same widths for the lowest levels, where the sample is placed to
    /// millimetres and degrees (a level expert, as in eDiff-I's ensemble of denoisers); the
    /// main head serves the levels above. `None` (the default, and what older weight files
    /// describe): one head for every level.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fine_head: Option<FineHeadConfig>,
    /// Sampling only: noise-free fit steps after the last DDPM step, each a mean-shift step at
    /// the bandwidth of level 1, `x ← x̂0(√ᾱ_1 ⊙ x, t = 1)` (clipped). The DDPM sample is a
    /// posterior mean over the last level's noise (about 30° on rotations), which lands between
    /// nearby grasps; the fit steps move it uphill on the data density blurred at that level,
    /// towards the nearest mode (for data on one point, one step lands on it). It plays the part
    /// of the noise-free fit steps of the dual-arm sampler. `GraspGenPrior::denoise` applies the
    /// same steps to its Tweedie estimates, so steering rewards score the grasp the sampler will
    /// return. `0` (the default, and what older weight files describe) is GraspGen's plain DDPM
    /// sampler; each step costs one network call.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fit_steps: usize,
    /// Training only: the relative frequency of each level `1..=T` in the loss, one
    /// non-negative weight per level (`level_weights[t − 1]` for level `t`). `None` (the
    /// default, and what older weight files describe) draws `t ~ U{1..T}` as GraspGen does.
    /// With a fine head, weighting its levels up gives it more of each batch: with plain DDPM
    /// the sample is the fine head's level-1 posterior mean. It does not change the
    /// architecture, so a run may be resumed with it changed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level_weights: Option<Vec<f64>>,
    /// Training only: Min-SNR-γ loss weighting (Hang et al., 2023). Each dimension's ε error at
    /// level `t` is weighted by `min(SNR, γ) / SNR`, `SNR = ᾱ_t / (1 − ᾱ_t)` of that dimension,
    /// so levels and dimensions whose noise is tiny against the signal (translations at level 1
    /// carry 2 mm) stop filling the gradient with unpredictable noise. `None` (the default, and
    /// what older weight files describe) is GraspGen's unweighted ε loss. It does not change the
    /// architecture.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_snr_gamma: Option<f64>,
    /// Training only: a weight per level `1..=T` on the ε error of the three rotation
    /// dimensions (`rotation_weights[t − 1]` for level `t`; translations keep weight 1). At
    /// the lowest levels a rotation's ε error is what moves `x̂0` by degrees, while the
    /// translations' ε (2 mm of noise at level 1) is all but unpredictable and fills the
    /// unweighted loss; this weighs rotations up there without taking weight from
    /// translations, as Min-SNR-γ does. `None` (the default, and what older weight files
    /// describe) is GraspGen's unweighted ε loss. It does not change the architecture.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation_weights: Option<Vec<f64>>,
    /// Training only: train the fine head alone. The encoder and the time embedding run without
    /// parameter gradients and the main head's rows are left out of the loss, so
    /// every parameter but the fine head's keeps its value (used with `--init` to retrain the
    /// fine head of a trained network; the main head's levels then sample as before). Needs a
    /// [`GraspGenConfig::fine_head`] and `level_weights` that draw only its levels, so that no
    /// row of the batch is drawn and then discarded. `false` (the default) trains everything.
    /// It does not change the architecture.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fine_head_only: bool,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Checks a per-level weight list (`field` names it in errors, e.g.
/// [`GraspGenConfig::level_weights`]): one finite, non-negative weight per level, not all
/// zero.
fn validate_level_weights(
    field: &str,
    weights: &[f64],
    num_steps: usize,
) -> Result<(), PriorError> {
    if weights.len() != num_steps {
        return Err(PriorError::InvalidConfig(format!(
            "{field} has {} entries but the schedule has {num_steps} levels (one weight per level)",
            weights.len()
        )));
    }
    if let Some((i, w)) = weights
        .iter()
        .enumerate()
        .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
    {
        return Err(PriorError::InvalidConfig(format!(
            "{field}[{i}] (level {}) is {w} but must be finite and ≥ 0",
            i + 1
        )));
    }
    if weights.iter().sum::<f64>() <= 0.0 {
        return Err(PriorError::InvalidConfig(format!(
            "{field} are all 0: no level would be trained"
        )));
    }
    Ok(())
}

/// The fine head of [`GraspGenConfig::fine_head`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FineHeadConfig {
    /// It serves the levels `1..=levels` (`1 ≤ levels < T`).
    pub levels: usize,
    /// Local surface features for the fine head's own sample embedding ([`super::local`]). At
    /// its levels a noisy sample decodes to a pose within a few centimetres of a grasp, close
    /// enough for the surface around the gripper to say where the grasp is; `None`: the chart
    /// alone, through the fine head's copy of the main sample input.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub local: Option<LocalFeatureConfig>,
}

impl FineHeadConfig {
    /// Whether it serves level `t`.
    pub fn serves(&self, t: usize) -> bool {
        t <= self.levels
    }
}

/// Which of a GraspGen ε-network's heads serves a level ([`GraspGenConfig::head_at`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Head {
    /// The head of the levels above the fine head's (of every level without one).
    Main,
    /// The fine head of the levels `1..=fine_head.levels`.
    Fine,
}

/// Which training examples of [`GraspGenConfig::sampler_states`] are sampler states.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplerStateConfig {
    /// The levels `1..=levels` get sampler states (`1 ≤ levels < T`).
    pub levels: usize,
    /// Fraction of the training examples drawn at those levels that are sampler states, in
    /// `[0, 1]` (the rest are noised data as usual).
    pub fraction: f64,
}

impl SamplerStateConfig {
    fn validate(&self, num_steps: usize) -> Result<(), PriorError> {
        if self.levels == 0 || self.levels >= num_steps {
            return Err(PriorError::InvalidConfig(format!(
                "sampler_states.levels is {} but must lie in 1..{num_steps} (a level below the top one)",
                self.levels
            )));
        }
        if !(0.0..=1.0).contains(&self.fraction) {
            return Err(PriorError::InvalidConfig(format!(
                "sampler_states.fraction is {} but must lie in [0, 1]",
                self.fraction
            )));
        }
        Ok(())
    }
}

impl Default for GraspGenConfig {
    fn default() -> Self {
        Self {
            pointnet: PointNetConfig::default(),
            time_features: 64,
            time_dim: 128,
            sample_dim: 128,
            sample_frequencies: 0,
            head: vec![512, 512],
            schedule: DdpmScheduleConfig::default(),
            kappa: 5.0,
            local: None,
            sampler_states: None,
            fine_head: None,
            fit_steps: 0,
            level_weights: None,
            min_snr_gamma: None,
            rotation_weights: None,
            fine_head_only: false,
        }
    }
}

impl GraspGenConfig {
    /// Checks ranges the network and schedule rely on.
    pub fn validate(&self) -> Result<(), PriorError> {
        self.pointnet.validate()?;
        positive_widths(
            &[self.time_features, self.time_dim, self.sample_dim],
            &self.head,
        )?;
        if !self.time_features.is_multiple_of(2) {
            return Err(PriorError::InvalidConfig(
                "time_features must be even (sin and cos halves)".into(),
            ));
        }
        let s = &self.schedule;
        if s.num_steps == 0 {
            return Err(PriorError::InvalidConfig(
                "num_steps must be at least 1".into(),
            ));
        }
        let betas_ok = |b: f64| b > 0.0 && b < 1.0;
        if !betas_ok(s.beta_start)
            || !betas_ok(s.beta_end)
            || !betas_ok(s.max_beta)
            || s.cosine_offset < 0.0
        {
            return Err(PriorError::InvalidConfig(
                "betas must lie in (0, 1) and the cosine offset be ≥ 0".into(),
            ));
        }
        if let Some(local) = &self.local {
            local.validate()?;
        }
        if let Some(states) = &self.sampler_states {
            states.validate(s.num_steps)?;
        }
        if let Some(fine) = &self.fine_head {
            if fine.levels == 0 || fine.levels >= s.num_steps {
                return Err(PriorError::InvalidConfig(format!(
                    "fine_head.levels is {} but must lie in 1..{} (the main head keeps the levels above)",
                    fine.levels, s.num_steps
                )));
            }
            if let Some(local) = &fine.local {
                local.validate()?;
            }
        }
        if self.sample_frequencies > MAX_SAMPLE_FREQUENCIES {
            return Err(PriorError::InvalidConfig(format!(
                "sample_frequencies is {} but at most {MAX_SAMPLE_FREQUENCIES} octaves are allowed (finer ones fall below f32 resolution)",
                self.sample_frequencies
            )));
        }
        if self.fit_steps > MAX_FIT_STEPS {
            return Err(PriorError::InvalidConfig(format!(
                "fit_steps is {} but at most {MAX_FIT_STEPS} are allowed (each is one network call per sample)",
                self.fit_steps
            )));
        }
        if let Some(weights) = &self.level_weights {
            validate_level_weights("level_weights", weights, s.num_steps)?;
        }
        if let Some(weights) = &self.rotation_weights {
            validate_level_weights("rotation_weights", weights, s.num_steps)?;
        }
        if self.fine_head_only {
            self.validate_fine_head_only()?;
        }
        if let Some(gamma) = self.min_snr_gamma
            && !(gamma.is_finite() && gamma > 0.0)
        {
            return Err(PriorError::InvalidConfig(format!(
                "min_snr_gamma is {gamma} but must be a finite number > 0"
            )));
        }
        positive_scale(self.kappa)
    }

    /// [`GraspGenConfig::fine_head_only`] needs a fine head and level weights on its levels only.
    fn validate_fine_head_only(&self) -> Result<(), PriorError> {
        let Some(fine) = &self.fine_head else {
            return Err(PriorError::InvalidConfig(
                "fine_head_only is set but there is no fine_head to train".into(),
            ));
        };
        let outside = self
            .level_weights
            .as_ref()
            .map_or(Some(fine.levels + 1), |w| {
                w.iter()
                    .enumerate()
                    .find(|(k, w)| *k >= fine.levels && **w > 0.0)
                    .map(|(k, _)| k + 1)
            });
        match outside {
            None => Ok(()),
            Some(level) => Err(PriorError::InvalidConfig(format!(
                "fine_head_only trains levels 1..={} alone, but {} level {level}: set \
                 level_weights to 0 above level {} so no row is drawn and discarded",
                fine.levels,
                if self.level_weights.is_some() {
                    "level_weights gives weight to"
                } else {
                    "without level_weights the loss also draws"
                },
                fine.levels
            ))),
        }
    }

    /// The configuration without its training-only and sampling-only settings: what fixes the
    /// network.
    pub fn architecture(&self) -> Self {
        Self {
            sampler_states: None,
            fit_steps: 0,
            level_weights: None,
            min_snr_gamma: None,
            rotation_weights: None,
            fine_head_only: false,
            ..self.clone()
        }
    }

    /// The head that serves level `t` ([`GraspGenConfig::fine_head`]).
    pub fn head_at(&self, t: usize) -> Head {
        match &self.fine_head {
            Some(fine) if fine.serves(t) => Head::Fine,
            _ => Head::Main,
        }
    }

    /// The local surface features the sample input of `head` carries.
    pub fn local_of(&self, head: Head) -> Option<&LocalFeatureConfig> {
        match head {
            Head::Main => self.local.as_ref(),
            Head::Fine => self.fine_head.as_ref().and_then(|f| f.local.as_ref()),
        }
    }
}

/// Grasp discriminator: object embedding + pose embedding → logit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscriminatorConfig {
    /// Object encoder (the discriminator has its own).
    pub pointnet: PointNetConfig,
    /// Width of the pose embedding.
    pub pose_dim: usize,
    /// Hidden widths of the head MLP (its output width is 1).
    pub head: Vec<usize>,
    /// Translation scale κ, as for [`GraspGenConfig::kappa`].
    pub kappa: f64,
    /// Local surface features at the control points, fed beside the pose ([`super::local`]);
    /// `None` (the default, and what older weight files describe) feeds the pose alone.
    #[serde(default)]
    pub local: Option<LocalFeatureConfig>,
}

impl Default for DiscriminatorConfig {
    fn default() -> Self {
        Self {
            pointnet: PointNetConfig::default(),
            pose_dim: 128,
            head: vec![256, 256],
            kappa: 5.0,
            local: None,
        }
    }
}

impl DiscriminatorConfig {
    /// Checks ranges the network relies on.
    pub fn validate(&self) -> Result<(), PriorError> {
        self.pointnet.validate()?;
        positive_widths(&[self.pose_dim], &self.head)?;
        if let Some(local) = &self.local {
            local.validate()?;
        }
        positive_scale(self.kappa)
    }
}

/// DAGDiff-style dual-arm score network and annealed Langevin sampler.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DagDiffConfig {
    /// Object encoder.
    pub pointnet: PointNetConfig,
    /// Width of the sinusoidal noise-level features.
    pub time_features: usize,
    /// Width of the learned noise-level embedding.
    pub time_dim: usize,
    /// Width of the learned embedding of the noisy pair.
    pub sample_dim: usize,
    /// Hidden widths of the score head (its output width is 12).
    pub head: Vec<usize>,
    /// Largest noise level σ_max (translations in κ-scaled units, rotations in radians).
    pub sigma_max: f64,
    /// Smallest noise level σ_min, also used by the noise-free steps.
    pub sigma_min: f64,
    /// Number of annealed (noisy) Langevin steps.
    pub langevin_steps: usize,
    /// Number of noise-free steps at σ_min that finish the chain.
    pub noise_free_steps: usize,
    /// Langevin step size as a fraction of σ_t²: `η_t = step_scale · σ_t²`.
    pub step_scale: f64,
    /// Translation scale κ, as for [`GraspGenConfig::kappa`].
    pub kappa: f64,
    /// Local surface features at each arm's control points, fed to the network beside the pose
    /// ([`super::local`]); `None` (the default, and what older weight files describe) feeds
    /// the pose alone.
    #[serde(default)]
    pub local: Option<LocalFeatureConfig>,
}

impl Default for DagDiffConfig {
    fn default() -> Self {
        Self {
            pointnet: PointNetConfig::default(),
            time_features: 32,
            time_dim: 64,
            sample_dim: 128,
            head: vec![256, 256],
            sigma_max: 1.0,
            sigma_min: 0.01,
            langevin_steps: 200,
            noise_free_steps: 25,
            step_scale: 0.5,
            kappa: 5.0,
            local: None,
        }
    }
}

impl DagDiffConfig {
    /// Checks ranges the network and sampler rely on.
    pub fn validate(&self) -> Result<(), PriorError> {
        self.pointnet.validate()?;
        positive_widths(
            &[self.time_features, self.time_dim, self.sample_dim],
            &self.head,
        )?;
        if !self.time_features.is_multiple_of(2) {
            return Err(PriorError::InvalidConfig(
                "time_features must be even (sin and cos halves)".into(),
            ));
        }
        if !(self.sigma_min > 0.0 && self.sigma_max > self.sigma_min && self.sigma_max.is_finite())
        {
            return Err(PriorError::InvalidConfig(
                "need 0 < sigma_min < sigma_max".into(),
            ));
        }
        if self.langevin_steps < 2 {
            return Err(PriorError::InvalidConfig(
                "need at least 2 Langevin steps".into(),
            ));
        }
        if !(self.step_scale > 0.0 && self.step_scale.is_finite()) {
            return Err(PriorError::InvalidConfig(
                "step_scale must be positive".into(),
            ));
        }
        if let Some(local) = &self.local {
            local.validate()?;
        }
        positive_scale(self.kappa)
    }
}

fn positive_widths(widths: &[usize], head: &[usize]) -> Result<(), PriorError> {
    if widths.contains(&0) || head.contains(&0) {
        return Err(PriorError::InvalidConfig(
            "layer widths must be positive".into(),
        ));
    }
    Ok(())
}

fn positive_scale(kappa: f64) -> Result<(), PriorError> {
    if kappa > 0.0 && kappa.is_finite() {
        Ok(())
    } else {
        Err(PriorError::InvalidConfig(format!(
            "kappa must be positive and finite, got {kappa}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A misspelt or stale field in a configuration file is an error naming it, not silently
    /// ignored (an ignored `local` once trained a network without the features it asked for).
    #[test]
    fn unknown_fields_are_refused_by_name() {
        let mut value = serde_json::to_value(DagDiffConfig::default()).unwrap();
        value["locale"] = serde_json::json!(null);
        let err = serde_json::from_value::<DagDiffConfig>(value)
            .unwrap_err()
            .to_string();
        assert!(err.contains("locale"), "{err}");
        let mut value = serde_json::to_value(GraspGenConfig::default()).unwrap();
        value["schedule"]["beta_begin"] = serde_json::json!(0.1);
        let err = serde_json::from_value::<GraspGenConfig>(value)
            .unwrap_err()
            .to_string();
        assert!(err.contains("beta_begin"), "{err}");
        // Files written before the `local` field existed still load.
        let mut value = serde_json::to_value(DiscriminatorConfig::default()).unwrap();
        value.as_object_mut().unwrap().remove("local");
        assert_eq!(
            serde_json::from_value::<DiscriminatorConfig>(value).unwrap(),
            DiscriminatorConfig::default()
        );
    }

    #[test]
    fn sampler_state_settings_are_checked_and_left_out_of_the_architecture() {
        let with = |levels, fraction| GraspGenConfig {
            sampler_states: Some(SamplerStateConfig { levels, fraction }),
            ..GraspGenConfig::default()
        };
        assert!(with(1, 0.5).validate().is_ok());
        assert!(with(9, 1.0).validate().is_ok());
        for (levels, fraction, named) in [
            (0, 0.5, "levels"),
            (10, 0.5, "levels"),
            (1, 1.5, "fraction"),
            (1, f64::NAN, "fraction"),
        ] {
            let err = with(levels, fraction).validate().unwrap_err().to_string();
            assert!(err.contains(named), "{levels} / {fraction}: {err}");
        }
        assert_eq!(with(2, 0.25).architecture(), GraspGenConfig::default());
        // Weight files without the setting do not mention it, so they stay as they were.
        let json = serde_json::to_value(GraspGenConfig::default()).unwrap();
        assert!(json.get("sampler_states").is_none());
    }

    /// A per-level weight list set by `with` (its field `field`): validated, named in errors,
    /// left out of the architecture and of files that do not set it.
    fn check_per_level_weights(field: &str, with: impl Fn(Vec<f64>) -> GraspGenConfig) {
        let num_steps = GraspGenConfig::default().schedule.num_steps;
        let mut weights = vec![1.0; num_steps];
        weights[0] = 4.0;
        assert!(with(weights.clone()).validate().is_ok());
        assert_eq!(with(weights).architecture(), GraspGenConfig::default());
        let mut nan = vec![1.0; num_steps];
        nan[2] = f64::NAN;
        let mut negative = vec![1.0; num_steps];
        negative[1] = -1.0;
        let mut infinite = vec![1.0; num_steps];
        infinite[4] = f64::INFINITY;
        for (weights, named) in [
            (vec![1.0; num_steps - 1], format!("{field} has 9 entries")),
            (vec![1.0; num_steps + 1], format!("{field} has 11 entries")),
            (nan, format!("{field}[2] (level 3)")),
            (negative, format!("{field}[1] (level 2)")),
            (infinite, format!("{field}[4] (level 5)")),
            (vec![0.0; num_steps], format!("{field} are all 0")),
        ] {
            let err = with(weights).validate().unwrap_err().to_string();
            assert!(err.contains(&named), "{named}: {err}");
        }
        let json = serde_json::to_value(GraspGenConfig::default()).unwrap();
        assert!(json.get(field).is_none());
    }

    #[test]
    fn level_weights_are_checked_and_left_out_of_the_architecture() {
        check_per_level_weights("level_weights", |weights| GraspGenConfig {
            level_weights: Some(weights),
            ..GraspGenConfig::default()
        });
    }

    #[test]
    fn min_snr_gamma_is_checked_and_left_out_of_the_architecture() {
        let with = |gamma| GraspGenConfig {
            min_snr_gamma: Some(gamma),
            ..GraspGenConfig::default()
        };
        assert!(with(5.0).validate().is_ok());
        assert_eq!(with(5.0).architecture(), GraspGenConfig::default());
        for gamma in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = with(gamma).validate().unwrap_err().to_string();
            assert!(err.contains("min_snr_gamma"), "{gamma}: {err}");
        }
        let json = serde_json::to_value(GraspGenConfig::default()).unwrap();
        assert!(json.get("min_snr_gamma").is_none());
    }

    #[test]
    fn rotation_weights_are_checked_and_left_out_of_the_architecture() {
        check_per_level_weights("rotation_weights", |weights| GraspGenConfig {
            rotation_weights: Some(weights),
            ..GraspGenConfig::default()
        });
    }

    #[test]
    fn fit_steps_are_checked_optional_in_files_and_left_out_of_the_architecture() {
        let with = |fit_steps| GraspGenConfig {
            fit_steps,
            ..GraspGenConfig::default()
        };
        assert!(with(MAX_FIT_STEPS).validate().is_ok());
        let err = with(MAX_FIT_STEPS + 1).validate().unwrap_err().to_string();
        assert!(err.contains("fit_steps"), "{err}");
        assert_eq!(with(2).architecture(), GraspGenConfig::default());
        // Files without the field (older weights) read as plain DDPM, and plain DDPM writes none.
        let json = serde_json::to_value(GraspGenConfig::default()).unwrap();
        assert!(json.get("fit_steps").is_none());
        let mut value = json.clone();
        value["fit_steps"] = serde_json::json!(3);
        let read: GraspGenConfig = serde_json::from_value(value).unwrap();
        assert_eq!(read.fit_steps, 3);
        assert_eq!(
            serde_json::from_value::<GraspGenConfig>(json)
                .unwrap()
                .fit_steps,
            0
        );
    }
}
