//! Your own prior: grasp diffusion models trained elsewhere (PyTorch, JAX, another Rust crate)
//! steered by every method of the pipeline, in place of the shipped weights.
//!
//! The paper's steering (Sec. IV) needs of the frozen prior only its reverse step and its
//! Tweedie estimate (Eq. 1a for an ε-network, Eq. 1b for a score network); both come from one
//! batched network output per call, so a researcher implements that output and the schedule the
//! network was trained with, and the pipeline builds the sampler around it:
//!
//! * one arm: [`EpsModel`], the noise `ε̂(x_t, t)` of GraspGen's DDPM on the 6-d chart
//!   `[κ (t − c), Log(R)/π]`, sampled by the same [`GraspGenPrior`] as the shipped network;
//! * two arms: [`ScoreModel`], the score `s(x_t, σ_t)` of a pair in the 12-d left-trivialised
//!   tangent `[t1, ω1, t2, ω2]`, sampled by the same annealed Langevin [`DagDiffPrior`].
//!
//! Both are conditioned on the object cloud ([`ObjectCondition`]), the same cloud the shipped
//! network and the rewards see. Each call's output is checked (one row per state, every value
//! finite; a panic in the model is caught): the first bad output stops the model from being
//! called again and the run returns [`SteerError::CustomPrior`] naming the model, the level and
//! the row, rather than steering on garbage. `docs/steer.md`, "Your own prior", has a complete
//! example.
//!
//! May depend on `grasp-priors` (the samplers, schedules and object frame) and `manifolds`;
//! nothing here knows robots, scenes or rewards.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, Mutex, PoisonError};

use nalgebra::Vector6;

pub use grasp_priors::config::DdpmScheduleConfig;
pub use grasp_priors::{DagDiffConfig, DdpmSchedule, ObjectFrame};
pub use manifolds::SE3;

use super::error::SteerError;
use grasp_priors::{DagDiffPrior, GraspGenConfig, GraspGenPrior, NoisePredictor, ScorePredictor};

/// The object a model is conditioned on, in the frames the shipped networks use.
#[derive(Clone, Debug)]
pub struct ObjectCondition {
    /// The object frame: the cloud's centroid `c` and the model's translation scale `κ`.
    pub frame: ObjectFrame,
    /// The object cloud, world frame, metres (what the rewards see).
    pub cloud: Vec<[f32; 3]>,
    /// The same points in the object frame, centred and κ-scaled: `κ (p − c)`, the encoder
    /// input of the shipped networks.
    pub scaled_cloud: Vec<[f32; 3]>,
}

impl ObjectCondition {
    /// The condition for `cloud` (world frame, metres) under translation scale `kappa`.
    /// Refuses an empty or non-finite cloud.
    pub fn new(cloud: &[[f32; 3]], kappa: f64) -> Result<Self, SteerError> {
        let frame = ObjectFrame::of_cloud(cloud, kappa)?;
        let flat = frame.normalize_cloud(cloud);
        let scaled_cloud = flat.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        Ok(Self {
            frame,
            cloud: cloud.to_vec(),
            scaled_cloud,
        })
    }
}

/// A single-arm grasp diffusion model that predicts the DDPM noise, e.g. GraspGen's ε-network.
///
/// The state is GraspGen's 6-d chart `x = [κ (t − c), Log(R)/π]` of the gripper pose in the
/// object frame (translation relative to the centroid `c` and scaled by [`kappa`](Self::kappa),
/// rotation vector divided by π), with GraspGen's gripper frame: +Z the approach direction, X
/// the closing direction of the jaws, the origin at the gripper base. Noising is per dimension,
/// `x_t = √ᾱ_t ⊙ x_0 + √(1 − ᾱ_t) ⊙ ε`, with `ᾱ` from [`schedule`](Self::schedule).
pub trait EpsModel: Send + Sync {
    /// A name for the run record (`prior: {kind: "custom", name}`).
    fn name(&self) -> String;

    /// The DDPM schedule the model was trained with (its `num_steps` is the sampler's `T`).
    fn schedule(&self) -> DdpmScheduleConfig;

    /// The translation scale κ (1/m) of the chart the model was trained in.
    fn kappa(&self) -> f64;

    /// Noise-free fit steps after the last DDPM step (`grasp_priors::GraspGenConfig::fit_steps`;
    /// default 0, plain DDPM).
    fn fit_steps(&self) -> usize {
        0
    }

    /// `ε̂(x_t, t)` for every state of the batch (all particles at once), at level `t` in
    /// `1..=T`: exactly one finite row per state, in order. An `Err` stops the run with its
    /// message.
    fn eps(
        &self,
        t: usize,
        x_t: &[[f64; 6]],
        object: &ObjectCondition,
    ) -> Result<Vec<[f64; 6]>, String>;
}

/// The annealed Langevin schedule of a dual-arm score model (the fields of
/// [`DagDiffConfig`] that the sampler reads besides κ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LangevinSchedule {
    /// The largest noise level `σ_max` (translations start `~ N(0, σ_max²)` in scaled units).
    pub sigma_max: f64,
    /// The smallest noise level `σ_min`.
    pub sigma_min: f64,
    /// Levels with noise, geometric from `σ_max` down to `σ_min` (at least 2).
    pub langevin_steps: usize,
    /// Final levels at `σ_min` that add no noise.
    pub noise_free_steps: usize,
    /// `η_t = step_scale · σ_t²`, the Langevin step size.
    pub step_scale: f64,
}

impl Default for LangevinSchedule {
    /// The shipped prior's schedule (T = 225).
    fn default() -> Self {
        Self::from(&DagDiffConfig::default())
    }
}

impl From<&DagDiffConfig> for LangevinSchedule {
    fn from(c: &DagDiffConfig) -> Self {
        Self {
            sigma_max: c.sigma_max,
            sigma_min: c.sigma_min,
            langevin_steps: c.langevin_steps,
            noise_free_steps: c.noise_free_steps,
            step_scale: c.step_scale,
        }
    }
}

/// A dual-arm model that gives the score of grasp pairs, e.g. a DAGDiff-style score network.
///
/// A state is a pair of world gripper poses (GraspGen gripper frame, as for [`EpsModel`]);
/// `object.frame.pose_features(pose)` gives the `[κ (t − c), R]` features the shipped network
/// reads. The score is in the 12-d left-trivialised tangent `[t1, ω1, t2, ω2]`: translations in
/// κ-scaled object units, rotations moving by `R ← Exp(δω) R`. The sampler steps
/// `x ← x ⊕ (η_t s + √(2η_t) z)` and its Tweedie estimate is `x ⊕ σ_t² s`.
pub trait ScoreModel: Send + Sync {
    /// A name for the run record (`prior: {kind: "custom", name}`).
    fn name(&self) -> String;

    /// The noise levels the model was trained with, and the Langevin step size.
    fn schedule(&self) -> LangevinSchedule;

    /// The translation scale κ (1/m) of the tangent the model was trained in.
    fn kappa(&self) -> f64;

    /// `s(x_t, σ_t)` for every pair of the batch, at level `t` (noise level `sigma`): exactly
    /// one finite row per pair, in order. An `Err` stops the run with its message.
    fn score(
        &self,
        t: usize,
        sigma: f64,
        x_t: &[[SE3; 2]],
        object: &ObjectCondition,
    ) -> Result<Vec<[f64; 12]>, String>;
}

/// The first failure of a model's output, shared by the adapter and the run that checks it.
#[derive(Clone, Default)]
pub(crate) struct FailureSlot(Arc<Mutex<Option<String>>>);

impl FailureSlot {
    fn get(&self) -> Option<String> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    fn set(&self, message: String) {
        let mut slot = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        slot.get_or_insert(message);
    }

    /// `Err(SteerError::CustomPrior)` if the model failed during the run.
    pub(crate) fn check(&self, name: &str) -> Result<(), SteerError> {
        match self.get() {
            Some(message) => Err(SteerError::CustomPrior {
                name: name.to_string(),
                message,
            }),
            None => Ok(()),
        }
    }
}

/// Calls a model, turning a panic into an error and checking the batch's shape and values.
fn checked<const W: usize>(
    failure: &FailureSlot,
    what: &str,
    t: usize,
    rows: usize,
    call: impl FnOnce() -> Result<Vec<[f64; W]>, String>,
) -> Option<Vec<[f64; W]>> {
    if failure.get().is_some() {
        return None;
    }
    let result = catch_unwind(AssertUnwindSafe(call)).unwrap_or_else(|panic| {
        let text = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(format!("panicked: {text}"))
    });
    let problem = match result {
        Err(message) => format!("{what} failed at level {t}: {message}"),
        Ok(out) if out.len() != rows => format!(
            "{what} returned {} row(s) for {rows} state(s) at level {t} (one row per state)",
            out.len()
        ),
        Ok(out) => match out
            .iter()
            .enumerate()
            .find_map(|(i, r)| r.iter().position(|v| !v.is_finite()).map(|d| (i, d, r[d])))
        {
            Some((i, d, v)) => {
                format!("{what} returned {v} for state {i}, entry {d}, at level {t}")
            }
            None => return Some(out),
        },
    };
    failure.set(problem);
    None
}

/// An [`EpsModel`] conditioned on one object, as the sampler's [`NoisePredictor`]. After a bad
/// output it predicts zeros (finite, so the sampler finishes) and the run reports the failure.
pub(crate) struct CustomEps {
    model: Arc<dyn EpsModel>,
    object: ObjectCondition,
    failure: FailureSlot,
}

impl NoisePredictor for CustomEps {
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
        out.clear();
        let x_t: Vec<[f64; 6]> = xs.iter().map(|x| std::array::from_fn(|d| x[d])).collect();
        match checked(&self.failure, "eps", t, xs.len(), || {
            self.model.eps(t, &x_t, &self.object)
        }) {
            Some(eps) => out.extend(eps.iter().map(|e| Vector6::from_column_slice(e))),
            None => out.resize(xs.len(), Vector6::zeros()),
        }
    }
}

/// A [`ScoreModel`] conditioned on one object, as the sampler's [`ScorePredictor`]; after a bad
/// output it predicts zeros and the run reports the failure.
pub(crate) struct CustomScore {
    model: Arc<dyn ScoreModel>,
    object: ObjectCondition,
    failure: FailureSlot,
}

impl ScorePredictor for CustomScore {
    fn predict_score(&self, t: usize, sigma: f64, pairs: &[[SE3; 2]], out: &mut Vec<[f64; 12]>) {
        out.clear();
        match checked(&self.failure, "score", t, pairs.len(), || {
            self.model.score(t, sigma, pairs, &self.object)
        }) {
            Some(scores) => out.extend(scores),
            None => out.resize(pairs.len(), [0.0; 12]),
        }
    }
}

/// The single-arm sampler of a user's model conditioned on `cloud` (world frame), and the slot
/// its failures land in. The schedule, κ and fit steps are checked as a shipped configuration's.
pub(crate) fn single_arm_prior(
    model: &Arc<dyn EpsModel>,
    cloud: &[[f32; 3]],
) -> Result<(GraspGenPrior<CustomEps>, FailureSlot), SteerError> {
    let config = GraspGenConfig {
        schedule: model.schedule(),
        kappa: model.kappa(),
        fit_steps: model.fit_steps(),
        ..GraspGenConfig::default()
    };
    config.validate().map_err(|e| invalid(&model.name(), e))?;
    let object = ObjectCondition::new(cloud, config.kappa)?;
    let frame = object.frame;
    let failure = FailureSlot::default();
    let predictor = CustomEps {
        model: Arc::clone(model),
        object,
        failure: failure.clone(),
    };
    let prior =
        GraspGenPrior::with_predictor(predictor, DdpmSchedule::new(&config.schedule), frame)
            .with_fit_steps(config.fit_steps);
    Ok((prior, failure))
}

/// The dual-arm sampler of a user's model conditioned on `cloud` (world frame), and the slot
/// its failures land in. The schedule and κ are checked as a shipped configuration's.
pub(crate) fn dual_arm_prior(
    model: &Arc<dyn ScoreModel>,
    cloud: &[[f32; 3]],
) -> Result<(DagDiffPrior<CustomScore>, FailureSlot), SteerError> {
    let s = model.schedule();
    let config = DagDiffConfig {
        sigma_max: s.sigma_max,
        sigma_min: s.sigma_min,
        langevin_steps: s.langevin_steps,
        noise_free_steps: s.noise_free_steps,
        step_scale: s.step_scale,
        kappa: model.kappa(),
        ..DagDiffConfig::default()
    };
    config.validate().map_err(|e| invalid(&model.name(), e))?;
    let object = ObjectCondition::new(cloud, config.kappa)?;
    let frame = object.frame;
    let failure = FailureSlot::default();
    let predictor = CustomScore {
        model: Arc::clone(model),
        object,
        failure: failure.clone(),
    };
    let prior = DagDiffPrior::with_predictor(predictor, &config, frame)
        .map_err(|e| invalid(&model.name(), e))?;
    Ok((prior, failure))
}

fn invalid(name: &str, e: grasp_priors::PriorError) -> SteerError {
    SteerError::CustomPrior {
        name: name.to_string(),
        message: format!("unusable schedule or κ: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checked_names_the_row_entry_and_level_of_a_bad_output() {
        let failure = FailureSlot::default();
        assert!(checked::<2>(&failure, "eps", 3, 2, || Ok(vec![[0.0; 2]; 2])).is_some());
        assert!(checked::<2>(&failure, "eps", 3, 2, || Ok(vec![[0.0, f64::NAN]; 2])).is_none());
        let e = failure.check("m").unwrap_err().to_string();
        assert!(
            e.contains("`m`") && e.contains("NaN for state 0, entry 1, at level 3"),
            "{e}"
        );
        // The first failure is kept; the model is not called again.
        assert!(checked::<2>(&failure, "eps", 2, 2, || panic!("called")).is_none());
        assert_eq!(failure.check("m").unwrap_err().to_string(), e);

        let failure = FailureSlot::default();
        assert!(checked::<2>(&failure, "eps", 5, 3, || Ok(vec![[0.0; 2]; 2])).is_none());
        let e = failure.check("m").unwrap_err().to_string();
        assert!(e.contains("2 row(s) for 3 state(s) at level 5"), "{e}");

        let failure = FailureSlot::default();
        assert!(checked::<2>(&failure, "score", 1, 1, || panic!("boom")).is_none());
        let e = failure.check("m").unwrap_err().to_string();
        assert!(e.contains("score failed at level 1: panicked: boom"), "{e}");
    }
}
