//! DAGDiff-style dual-arm prior: a variance-exploding score model over grasp pairs
//! `(H1, H2) ∈ SE(3)²`, sampled by annealed Langevin dynamics.
//!
//! ```text
//!   cloud [1, P, 3] ─ PointNet ───────────────────── object embedding [n, 256] ─┐
//!   log σ_t ─ sinusoidal(32) ─ Linear 32→64 ─ SiLU ─ noise embedding  [n, 64]  ─┼─ concat ─ MLP 256 → 256 → 12 ─ ÷ σ_t ─ score s
//!   pair features [n, 24] ─ Linear 24→128 ─ SiLU ── pair embedding   [n, 128] ─┘
//! ```
//! The score lives in the 12-vector chart `[t1, ω1, t2, ω2]`: translations in κ-scaled object
//! coordinates, rotations as left-trivialised tangents (a rotation moves by `R ← Exp(δω) R`).
//! The network predicts `σ·s` (the negated noise), so its output has unit scale at every level.
//!
//! Sampling (`T = 200 + 25`): `x_T` has translations `~ N(0, σ_max²)` and uniform rotations; each
//! step at level `t` moves `x ← x + η_t s(x, σ_t) + √(2η_t) z` with `η_t = step_scale · σ_t²`;
//! the last `noise_free_steps` levels stay at `σ_min` and drop `z`. Tweedie (paper Eq. 1b):
//! `x̂0 = x ⊕ σ_t² s`, i.e. `t̂ = t + σ_t² s_t` and `R̂ = Exp(σ_t² s_ω) R`.

use burn::nn::Linear;
use burn::prelude::*;
use burn::tensor::activation::silu;
use manifolds::{LieGroup, SE3, SO3};
use nalgebra::Vector3;
use rand::Rng;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use smc_core::Prior;

use super::config::DagDiffConfig;
use super::error::PriorError;
use super::frame::{ObjectFrame, POSE_FEATURES};
use super::graspgen::read_rows;
use super::layers::{Mlp, cloud_input, matrix, seeded_linear, sinusoidal_row};
use super::local::LocalGeometry;
use super::pointnet::PointNet;
use super::schedule::VeSchedule;

/// A pair state: the two grasps, world frame.
pub type Pair = [SE3; 2];

/// Width of the network's pair features (two [`ObjectFrame::pose_features`]).
const PAIR_FEATURES: usize = 2 * POSE_FEATURES;

/// The score network.
#[derive(Module, Debug)]
pub struct ScoreNet {
    /// Object encoder.
    pub encoder: PointNet,
    /// Sinusoidal features of `log σ` → noise embedding.
    pub time_embed: Linear,
    /// Pair features → pair embedding.
    pub sample_embed: Linear,
    /// Concatenated embeddings → `σ·s` (12).
    pub head: Mlp,
}

impl ScoreNet {
    /// A freshly initialised network; the same `seed` gives the same weights.
    pub fn new(config: &DagDiffConfig, seed: u64, device: &Device) -> Result<Self, PriorError> {
        config.validate()?;
        let mut rng = StdRng::seed_from_u64(seed);
        let encoder = PointNet::new(&config.pointnet, &mut rng, device);
        let time_embed = seeded_linear(config.time_features, config.time_dim, &mut rng, device);
        let sample_embed = seeded_linear(pair_width(config), config.sample_dim, &mut rng, device);
        let mut widths =
            vec![config.pointnet.embedding_dim() + config.time_dim + config.sample_dim];
        widths.extend_from_slice(&config.head);
        widths.push(12);
        Ok(Self {
            encoder,
            time_embed,
            sample_embed,
            head: Mlp::new(&widths, &mut rng, device),
        })
    }

    /// The scaled score `σ·s` `[n, 12]` for object embeddings `[n|1, E]`, noise features
    /// `[n|1, F]` and pair features `[n, W]` ([`pair_features`]).
    pub fn forward(&self, object: Tensor<2>, noise: Tensor<2>, pairs: Tensor<2>) -> Tensor<2> {
        let [n, _] = pairs.dims();
        let sample = silu(self.sample_embed.forward(pairs));
        let noise = silu(self.time_embed.forward(noise));
        let [_, td] = noise.dims();
        let [_, e] = object.dims();
        self.head.forward(Tensor::cat(
            vec![object.expand([n, e]), noise.expand([n, td]), sample],
            1,
        ))
    }
}

/// Width of the network's pair input: both arms' pose features, and their local surface
/// features when the configuration asks for them.
pub fn pair_width(config: &DagDiffConfig) -> usize {
    PAIR_FEATURES + config.local.as_ref().map_or(0, |l| 2 * l.width())
}

/// Appends the network input of one pair: for each arm its pose features
/// ([`ObjectFrame::pose_features`]), then for each arm its local surface features.
pub fn pair_features(
    frame: &ObjectFrame,
    local: Option<&LocalGeometry>,
    pair: &Pair,
    out: &mut Vec<f32>,
) {
    for arm in pair {
        out.extend(frame.pose_features(arm));
    }
    if let Some(local) = local {
        for arm in pair {
            local.push_features(arm, out);
        }
    }
}

/// Moves one arm by a tangent `v = [v_t, v_ω]`: the translation by `v_t` in κ-scaled units, the
/// rotation by left multiplication `Exp(v_ω) R`.
fn retract_arm(frame: &ObjectFrame, arm: &SE3, v: &[f64]) -> SE3 {
    let dt = Vector3::new(v[0], v[1], v[2]) / frame.kappa;
    let dr = SO3::exp(&Vector3::new(v[3], v[4], v[5]));
    SE3::new(dr * arm.rotation, arm.translation + dt)
}

pub fn perturb(frame: &ObjectFrame, arm: &SE3, e: &[f64; 6], sigma: f64) -> SE3 {
    let v: [f64; 6] = std::array::from_fn(|d| sigma * e[d]);
    retract_arm(frame, arm, &v)
}

/// Anything that gives the score of pairs at a level, already conditioned on one object.
pub trait ScorePredictor {
    /// `s(x, σ_t)` in the chart `[t1, ω1, t2, ω2]` for every pair, written into `out` (cleared
    /// first).
    fn predict_score(&self, t: usize, sigma: f64, pairs: &[Pair], out: &mut Vec<[f64; 12]>);
}

/// A [`ScoreNet`] conditioned on one object (the encoder has run once).
#[derive(Debug)]
pub struct ConditionedScoreNet {
    net: ScoreNet,
    embedding: Tensor<2>,
    frame: ObjectFrame,
    local: Option<LocalGeometry>,
    width: usize,
    time_features: usize,
    device: Device,
}

impl ScorePredictor for ConditionedScoreNet {
    fn predict_score(&self, _t: usize, sigma: f64, pairs: &[Pair], out: &mut Vec<[f64; 12]>) {
        out.clear();
        if pairs.is_empty() {
            return;
        }
        let mut feats = Vec::with_capacity(pairs.len() * self.width);
        for pair in pairs {
            pair_features(&self.frame, self.local.as_ref(), pair, &mut feats);
        }
        let x = matrix(feats, pairs.len(), self.width, &self.device);
        let noise = sinusoidal_row(sigma.ln(), self.time_features, &self.device);
        let scaled = self.net.forward(self.embedding.clone(), noise, x);
        out.extend(
            read_rows::<12>(scaled)
                .into_iter()
                .map(|r| r.map(|v| v / sigma)),
        );
    }
}

/// The dual-arm prior conditioned on one object, implementing [`smc_core::Prior`] over
/// `[SE3; 2]`.
#[derive(Debug)]
pub struct DagDiffPrior<S: ScorePredictor = ConditionedScoreNet> {
    predictor: S,
    schedule: VeSchedule,
    frame: ObjectFrame,
    step_scale: f64,
}

impl DagDiffPrior<ConditionedScoreNet> {
    /// Conditions a trained network on an object cloud (world frame, metres); the encoder runs
    /// here, once.
    pub fn new(
        net: &ScoreNet,
        config: &DagDiffConfig,
        cloud: &[[f32; 3]],
    ) -> Result<Self, PriorError> {
        config.validate()?;
        let frame = ObjectFrame::of_cloud(cloud, config.kappa)?;
        let device = super::inference_device();
        let net = net.valid().no_grad();
        let embedding = net.encoder.forward(cloud_input(&frame, cloud, &device));
        let local = config
            .local
            .as_ref()
            .map(|l| LocalGeometry::new(cloud, l))
            .transpose()?;
        let width = pair_width(config);
        let predictor = ConditionedScoreNet {
            net,
            embedding,
            frame,
            local,
            width,
            time_features: config.time_features,
            device,
        };
        Ok(Self {
            predictor,
            schedule: VeSchedule::new(config),
            frame,
            step_scale: config.step_scale,
        })
    }
}

impl<S: ScorePredictor> DagDiffPrior<S> {
    /// A prior from any score predictor (e.g. an analytic stand-in).
    pub fn with_predictor(
        predictor: S,
        config: &DagDiffConfig,
        frame: ObjectFrame,
    ) -> Result<Self, PriorError> {
        config.validate()?;
        Ok(Self {
            predictor,
            schedule: VeSchedule::new(config),
            frame,
            step_scale: config.step_scale,
        })
    }

    /// The score predictor the prior samples with (conditioned on its object).
    pub fn predictor(&self) -> &S {
        &self.predictor
    }

    /// The noise levels.
    pub fn schedule(&self) -> &VeSchedule {
        &self.schedule
    }

    /// The object frame (centroid and κ).
    pub fn frame(&self) -> &ObjectFrame {
        &self.frame
    }

    /// Runs the whole chain and returns `n` clean pairs.
    pub fn sample(&self, n: usize, rng: &mut dyn Rng) -> Vec<Pair> {
        let mut states = self.init(n, rng);
        for t in (1..=self.num_steps()).rev() {
            self.step(t, &mut states, rng);
        }
        states
    }
}

impl<S: ScorePredictor> Prior for DagDiffPrior<S> {
    type State = Pair;

    fn num_steps(&self) -> usize {
        self.schedule.num_steps()
    }

    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<Pair> {
        let (_, sigma_max) = self.schedule.range();
        (0..n)
            .map(|_| {
                std::array::from_fn(|_| {
                    let s = Vector3::from_fn(|_, _| {
                        sigma_max
                            * <StandardNormal as Distribution<f64>>::sample(
                                &StandardNormal,
                                &mut *rng,
                            )
                    });
                    let rotation = SO3::random_uniform(&mut *rng);
                    SE3::new(rotation, self.frame.unscale_translation(&s))
                })
            })
            .collect()
    }

    fn step(&self, t: usize, states: &mut [Pair], rng: &mut dyn Rng) {
        if t == 0 || t > self.num_steps() || states.is_empty() {
            return;
        }
        let sigma = self.schedule.sigma(t);
        let eta = self.step_scale * sigma * sigma;
        let noise = if self.schedule.is_noisy(t) {
            (2.0 * eta).sqrt()
        } else {
            0.0
        };
        let mut scores = Vec::with_capacity(states.len());
        self.predictor.predict_score(t, sigma, states, &mut scores);
        for (pair, s) in states.iter_mut().zip(&scores) {
            for (a, arm) in pair.iter_mut().enumerate() {
                let v: [f64; 6] = std::array::from_fn(|d| {
                    let z: f64 = if noise > 0.0 {
                        StandardNormal.sample(&mut *rng)
                    } else {
                        0.0
                    };
                    eta * s[6 * a + d] + noise * z
                });
                *arm = retract_arm(&self.frame, arm, &v);
            }
        }
    }

    fn denoise(&self, t: usize, states: &[Pair], out: &mut Vec<Pair>) {
        out.clear();
        if t == 0 || states.is_empty() {
            out.extend_from_slice(states);
            return;
        }
        let sigma = self.schedule.sigma(t);
        let mut scores = Vec::with_capacity(states.len());
        self.predictor.predict_score(t, sigma, states, &mut scores);
        out.extend(states.iter().zip(&scores).map(|(pair, s)| {
            std::array::from_fn(|a| {
                let v: [f64; 6] = std::array::from_fn(|d| sigma * sigma * s[6 * a + d]);
                retract_arm(&self.frame, &pair[a], &v)
            })
        }));
    }

    fn noise_scale(&self, t: usize) -> f64 {
        self.schedule.sigma(t)
    }
}
