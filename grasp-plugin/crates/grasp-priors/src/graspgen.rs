//! GraspGen-style single-arm prior: a DDPM over the 6-vector chart `[κ (t − c), Log(R)/π]`.
//!
//! ```text
//!   cloud [1, P, 3] ─ PointNet ─────────────── object embedding  [n, 256] ─┐
//!   level t ─ sinusoidal(64) ─ Linear 64→128 ─ SiLU ─ time embedding [n, 128] ─┼─ concat ─ MLP 512 → 512 → 6 ─ ε̂
//!   x_t [n, 6] ─ Linear 6→128 ─ SiLU ──────── sample embedding [n, 128] ─┘
//! ```
//! With a `fine_head` of `levels = k` in the configuration, a second sample embedding (which
//! may add local surface features) and a second MLP of the same widths serve the levels
//! `1..=k`, where the sample is placed to millimetres; the main head keeps the levels above.
//! Each level runs exactly one head.
//! The encoder runs once per object; its embedding is broadcast to all of that object's grasps.
//! Sampling: `x_T ~ N(0, I)`, then for `t = T..1` the DDPM ancestral step with the clipped
//! prediction `x̂0 = clip((x_t − √(1−ᾱ_t) ε̂) / √ᾱ_t, −1, 1)` (paper Eq. 1a), per dimension.

use burn::module::Param;
use burn::nn::Linear;
use burn::prelude::*;
use burn::tensor::activation::silu;
use manifolds::SE3;
use nalgebra::Vector6;
use rand::Rng;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use smc_core::{Manifold, Prior};

use super::config::{FineHeadConfig, GraspGenConfig, Head};
use super::error::PriorError;
use super::frame::ObjectFrame;
use super::layers::{Mlp, cloud_input, matrix, seeded_linear, sinusoidal_row};
use super::local::{LocalFeatureConfig, LocalGeometry};
use super::pointnet::PointNet;
use super::schedule::DdpmSchedule;

/// Half-width of the chart box that samples and `x̂0` predictions are clipped to.
pub const CLIP: f64 = 1.0;

/// The ε-prediction network.
#[derive(Module, Debug)]
pub struct EpsNet {
    /// Object encoder.
    pub encoder: PointNet,
    /// Sinusoidal time features → time embedding.
    pub time_embed: Linear,
    /// Noisy sample → sample embedding.
    pub sample_embed: Linear,
    /// Concatenated embeddings → ε̂.
    pub head: Mlp,
    /// The lowest levels' own sample embedding and head, when the configuration has a
    /// [`GraspGenConfig::fine_head`].
    pub fine: Option<FineHead>,
}

/// The level expert of an [`EpsNet`] ([`GraspGenConfig::fine_head`]): its own sample embedding
/// (which may carry local surface features) and its own head; it shares the encoder and the
/// time embedding.
#[derive(Module, Debug)]
pub struct FineHead {
    /// Noisy sample (and its local features) → sample embedding.
    pub sample_embed: Linear,
    /// Concatenated embeddings → ε̂.
    pub head: Mlp,
}

/// A copy of a parameter with an id of its own: the optimiser keys gradients and moments by
/// id, so a plain clone would mix the updates of the original and the copy.
fn fresh_param<const D: usize>(p: &Param<Tensor<D>>) -> Param<Tensor<D>> {
    Param::from_tensor(p.val().detach())
}

impl EpsNet {
    /// A freshly initialised network; the same `seed` gives the same weights.
    pub fn new(config: &GraspGenConfig, seed: u64, device: &Device) -> Result<Self, PriorError> {
        config.validate()?;
        let mut rng = StdRng::seed_from_u64(seed);
        let encoder = PointNet::new(&config.pointnet, &mut rng, device);
        let time_embed = seeded_linear(config.time_features, config.time_dim, &mut rng, device);
        let sample_embed = seeded_linear(
            sample_width(config, Head::Main),
            config.sample_dim,
            &mut rng,
            device,
        );
        let widths = head_widths(config);
        let head = Mlp::new(&widths, &mut rng, device);
        // Drawn after the main head, so a configuration without one keeps its weights.
        let fine = config.fine_head.as_ref().map(|_| FineHead {
            sample_embed: seeded_linear(
                sample_width(config, Head::Fine),
                config.sample_dim,
                &mut rng,
                device,
            ),
            head: Mlp::new(&widths, &mut rng, device),
        });
        Ok(Self {
            encoder,
            time_embed,
            sample_embed,
            head,
            fine,
        })
    }

    /// This network with the fine head `config` describes, started as a copy of the main one
    /// (unchanged if it has a fine head): the warm start of a level expert. Its sample
    /// embedding copies the main one's rows for the chart and its Fourier features and gives its
    /// local features zero weight, so while the main input has no local features (the shipped
    /// case) the copy's outputs equal the network's own until training separates the two.
    pub fn with_fine_head(self, config: &GraspGenConfig) -> Self {
        if self.fine.is_some() || config.fine_head.is_none() {
            return self;
        }
        let main = &self.sample_embed;
        let weight = main.weight.val();
        let [_, sd] = weight.dims();
        let shared = chart_width(config);
        let extra = sample_width(config, Head::Fine) - shared;
        let device = weight.device();
        let mut rows = weight.slice([0..shared, 0..sd]);
        if extra > 0 {
            rows = Tensor::cat(vec![rows, Tensor::zeros([extra, sd], &device)], 0);
        }
        let sample_embed = Linear {
            weight: Param::from_tensor(rows.detach()),
            bias: main.bias.as_ref().map(fresh_param),
        };
        let layers = self
            .head
            .layers
            .iter()
            .map(|l| Linear {
                weight: fresh_param(&l.weight),
                bias: l.bias.as_ref().map(fresh_param),
            })
            .collect();
        Self {
            fine: Some(FineHead {
                sample_embed,
                head: Mlp { layers },
            }),
            ..self
        }
    }

    /// The head MLP of `head` (the main one when the network has no fine head).
    pub fn mlp(&self, head: Head) -> &Mlp {
        match (head, &self.fine) {
            (Head::Fine, Some(fine)) => &fine.head,
            _ => &self.head,
        }
    }

    /// The sample embedding of `head` (the main one when the network has no fine head).
    pub fn sample_embedding(&self, head: Head) -> &Linear {
        match (head, &self.fine) {
            (Head::Fine, Some(fine)) => &fine.sample_embed,
            _ => &self.sample_embed,
        }
    }

    /// ε̂ for `n` samples: `object` is `[n, E]` (or `[1, E]`, broadcast), `time` the sinusoidal
    /// features `[n, F]` (or `[1, F]`), `x` the noisy charts `[n, 6]`, each followed by its
    /// local surface features when the configuration has them ([`push_sample_input`]).
    pub fn forward(&self, object: Tensor<2>, time: Tensor<2>, x: Tensor<2>) -> Tensor<2> {
        self.forward_head(Head::Main, object, time, x)
    }

    /// [`EpsNet::forward`] through `head`, with `x` that head's sample input.
    pub fn forward_head(
        &self,
        head: Head,
        object: Tensor<2>,
        time: Tensor<2>,
        x: Tensor<2>,
    ) -> Tensor<2> {
        let time = silu(self.time_embed.forward(time));
        self.forward_embedded(head, object, time, x)
    }

    /// [`EpsNet::forward_head`] from the time embedding (`silu(time_embed(features))`) instead
    /// of the time features, so a caller may compute it without parameter gradients.
    pub fn forward_embedded(
        &self,
        head: Head,
        object: Tensor<2>,
        time: Tensor<2>,
        x: Tensor<2>,
    ) -> Tensor<2> {
        let [n, _] = x.dims();
        let sample = silu(self.sample_embedding(head).forward(x));
        let [_, td] = time.dims();
        let [_, e] = object.dims();
        let time = time.expand([n, td]);
        let object = object.expand([n, e]);
        self.mlp(head)
            .forward(Tensor::cat(vec![object, time, sample], 1))
    }

    /// The first layer of `head` split by the parts of its input in [`EpsNet::forward`]'s
    /// order (`[object, time, sample]`), with the object part multiplied out for one object
    /// embedding `[1, E]`: what stays the same for every particle and level is computed once.
    pub fn split_first_layer(&self, head: Head, object: Tensor<2>) -> SplitFirstLayer {
        let first = &self.mlp(head).layers[0];
        let weight = first.weight.val();
        let [_, hidden] = weight.dims();
        let [_, e] = object.dims();
        let [_, td] = self.time_embed.weight.val().dims();
        let [_, sd] = self.sample_embedding(head).weight.val().dims();
        let mut object_part = object.matmul(weight.clone().slice([0..e, 0..hidden]));
        if let Some(bias) = &first.bias {
            object_part = object_part + bias.val().reshape([1, hidden]);
        }
        SplitFirstLayer {
            head,
            object_part,
            time_weight: weight.clone().slice([e..e + td, 0..hidden]),
            sample_weight: weight.slice([e + td..e + td + sd, 0..hidden]),
        }
    }

    /// [`EpsNet::forward_head`] for the object and head `split` was made for, at one level
    /// (`time` is `[1, F]`): the same outputs up to float rounding, without the object part of
    /// the first layer.
    pub fn forward_split(
        &self,
        split: &SplitFirstLayer,
        time: Tensor<2>,
        x: Tensor<2>,
    ) -> Tensor<2> {
        let [n, _] = x.dims();
        let time = silu(self.time_embed.forward(time));
        let shared = split.object_part.clone() + time.matmul(split.time_weight.clone());
        let [_, hidden] = shared.dims();
        let sample = silu(self.sample_embedding(split.head).forward(x));
        self.mlp(split.head).forward_after_first(
            sample.matmul(split.sample_weight.clone()) + shared.expand([n, hidden]),
        )
    }
}

/// Widths of a head MLP: the concatenated embeddings in, the hidden widths, ε̂ (6) out.
fn head_widths(config: &GraspGenConfig) -> Vec<usize> {
    let mut widths = vec![config.pointnet.embedding_dim() + config.time_dim + config.sample_dim];
    widths.extend_from_slice(&config.head);
    widths.push(6);
    widths
}

/// Width of the part of the sample input every head shares: the chart (6) and its Fourier
/// features (12 per octave, [`GraspGenConfig::sample_frequencies`]).
fn chart_width(config: &GraspGenConfig) -> usize {
    6 + 12 * config.sample_frequencies
}

/// Width of the sample input of `head`: the chart and its Fourier features, then the local
/// surface features of the pose it decodes to when the configuration gives that head some.
pub fn sample_width(config: &GraspGenConfig, head: Head) -> usize {
    chart_width(config) + config.local_of(head).map_or(0, LocalFeatureConfig::width)
}

/// Appends the network input of one noisy chart vector `x`: `x` itself, then its Fourier
/// features over `frequencies` octaves (octave by octave, each `sin` of the six coordinates
/// then their `cos`), then (with `local`) the local surface features of the pose `x` decodes to.
pub fn push_sample_input(
    frame: &ObjectFrame,
    frequencies: usize,
    local: Option<&LocalGeometry>,
    x: &Vector6<f64>,
    out: &mut Vec<f32>,
) {
    out.extend(x.iter().map(|&v| v as f32));
    push_fourier_features(x, frequencies, out);
    if let Some(local) = local {
        local.push_features(&frame.decode(x), out);
    }
}

/// `sin(2^k π x_d)`, then `cos(2^k π x_d)`, for `k = 0..octaves`. Computed in `f64`: the finest
/// octave multiplies `x` by up to `2^15 π`.
fn push_fourier_features(x: &Vector6<f64>, octaves: usize, out: &mut Vec<f32>) {
    for k in 0..octaves {
        let w = std::f64::consts::PI * f64::from(1u32 << k);
        out.extend(x.iter().map(|&v| (w * v).sin() as f32));
        out.extend(x.iter().map(|&v| (w * v).cos() as f32));
    }
}

/// Anything that predicts the noise of chart vectors at a level, already conditioned on one
/// object: the trained network, or an analytic stand-in in tests.
pub trait NoisePredictor {
    /// ε̂(x, t) for every `x` in `xs`, written into `out` (cleared first).
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>);
}

/// The head's first layer of an [`EpsNet`] for one object ([`EpsNet::split_first_layer`]).
#[derive(Clone, Debug)]
pub struct SplitFirstLayer {
    /// The head it belongs to.
    head: Head,
    /// `embedding · W_object + b`, `[1, H]`.
    object_part: Tensor<2>,
    /// Rows of the first weight matrix that multiply the time embedding, `[time_dim, H]`.
    time_weight: Tensor<2>,
    /// Rows that multiply the sample embedding, `[sample_dim, H]`.
    sample_weight: Tensor<2>,
}

/// An [`EpsNet`] conditioned on one object: the encoder has run once, and the part of each
/// head's first layer that sees its embedding is multiplied out ([`EpsNet::split_first_layer`]),
/// so each step pays only for the sample part (tested against [`EpsNet::forward_head`]).
#[derive(Debug)]
pub struct ConditionedEpsNet {
    net: EpsNet,
    main: ConditionedHead,
    /// The fine head and its configuration (which levels it serves), when the network has one.
    fine: Option<(ConditionedHead, FineHeadConfig)>,
    frame: ObjectFrame,
    time_features: usize,
    /// [`GraspGenConfig::sample_frequencies`]: octaves of Fourier features of the chart.
    sample_frequencies: usize,
    device: Device,
}

/// One head of a [`ConditionedEpsNet`]: its split first layer and what its sample input needs.
#[derive(Debug)]
struct ConditionedHead {
    split: SplitFirstLayer,
    local: Option<LocalGeometry>,
    width: usize,
}

impl ConditionedEpsNet {
    /// Runs the encoder once on `cloud` (world frame) normalised by `frame`, and indexes the
    /// cloud for the local features when the configuration has them.
    pub fn new(
        net: EpsNet,
        config: &GraspGenConfig,
        frame: ObjectFrame,
        cloud: &[[f32; 3]],
        device: &Device,
    ) -> Result<Self, PriorError> {
        let embedding = net.encoder.forward(cloud_input(&frame, cloud, device));
        let condition = |head: Head| -> Result<ConditionedHead, PriorError> {
            Ok(ConditionedHead {
                split: net.split_first_layer(head, embedding.clone()),
                local: config
                    .local_of(head)
                    .map(|l| LocalGeometry::new(cloud, l))
                    .transpose()?,
                width: sample_width(config, head),
            })
        };
        let main = condition(Head::Main)?;
        let fine = match (&net.fine, &config.fine_head) {
            (Some(_), Some(fine)) => Some((condition(Head::Fine)?, fine.clone())),
            _ => None,
        };
        Ok(Self {
            net,
            main,
            fine,
            frame,
            time_features: config.time_features,
            sample_frequencies: config.sample_frequencies,
            device: device.clone(),
        })
    }

    /// The head that serves level `t`.
    fn head_at(&self, t: usize) -> &ConditionedHead {
        match &self.fine {
            Some((head, fine)) if fine.serves(t) => head,
            _ => &self.main,
        }
    }

    /// The sample input `[n, width]` of `head` for the charts `xs`.
    fn input(&self, head: &ConditionedHead, xs: &[Vector6<f64>]) -> Tensor<2> {
        let mut flat = Vec::with_capacity(xs.len() * head.width);
        for x in xs {
            push_sample_input(
                &self.frame,
                self.sample_frequencies,
                head.local.as_ref(),
                x,
                &mut flat,
            );
        }
        matrix(flat, xs.len(), head.width, &self.device)
    }
}

impl NoisePredictor for ConditionedEpsNet {
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
        out.clear();
        if xs.is_empty() {
            return;
        }
        let head = self.head_at(t);
        let time = sinusoidal_row(t as f64, self.time_features, &self.device);
        let eps = self
            .net
            .forward_split(&head.split, time, self.input(head, xs));
        out.extend(read_rows::<6>(eps).into_iter().map(Vector6::from));
    }
}

/// Reads a `[n, W]` tensor back as rows of `f64`.
///
/// Read-back from the CPU backend of an `f32` tensor the crate itself built cannot fail short of
/// a backend bug, so failure is an internal invariant violation rather than a user error.
pub(crate) fn read_rows<const W: usize>(t: Tensor<2>) -> Vec<[f64; W]> {
    let data = t
        .try_into_vec_as::<f32>()
        .expect("reading an f32 tensor back from the CPU backend");
    data.chunks_exact(W)
        .map(|c| {
            let mut row = [0.0; W];
            for (r, &v) in row.iter_mut().zip(c) {
                *r = v as f64;
            }
            row
        })
        .collect()
}

/// One particle of the single-arm prior: the diffusion's own 6-vector and its world pose.
///
/// The DDPM state lives in the Euclidean chart and, while noisy, often has a rotation part of
/// norm > 1 (angle > π) and translations far outside the object. Storing only an [`SE3`] would
/// wrap those angles at every step and change the diffusion, so the chart vector is the state
/// and `pose` is its decoding, kept in sync, for rewards to read.
#[derive(Clone, Copy, Debug)]
pub struct GraspGenState {
    /// The chart vector `[κ (t − c), Log(R)/π]` the diffusion runs on.
    pub chart: Vector6<f64>,
    /// The world-frame pose the chart decodes to.
    pub pose: SE3,
}

/// The single-arm prior conditioned on one object, implementing [`smc_core::Prior`].
#[derive(Debug)]
pub struct GraspGenPrior<P: NoisePredictor = ConditionedEpsNet> {
    predictor: P,
    schedule: DdpmSchedule,
    frame: ObjectFrame,
    fit_steps: usize,
}

impl GraspGenPrior<ConditionedEpsNet> {
    /// Conditions a trained network on an object cloud (world frame, metres). The network is
    /// switched to inference mode; the encoder runs here, once.
    pub fn new(
        net: &EpsNet,
        config: &GraspGenConfig,
        cloud: &[[f32; 3]],
    ) -> Result<Self, PriorError> {
        config.validate()?;
        let frame = ObjectFrame::of_cloud(cloud, config.kappa)?;
        let device = super::inference_device();
        let net = net.valid().no_grad();
        let predictor = ConditionedEpsNet::new(net, config, frame, cloud, &device)?;
        Ok(Self {
            predictor,
            schedule: DdpmSchedule::new(&config.schedule),
            frame,
            fit_steps: config.fit_steps,
        })
    }
}

impl<P: NoisePredictor> GraspGenPrior<P> {
    /// A prior from any noise predictor (e.g. an analytic stand-in), sampled by plain DDPM (no
    /// fit steps; see [`with_fit_steps`](Self::with_fit_steps)).
    pub fn with_predictor(predictor: P, schedule: DdpmSchedule, frame: ObjectFrame) -> Self {
        Self {
            predictor,
            schedule,
            frame,
            fit_steps: 0,
        }
    }

    /// The same prior with `fit_steps` noise-free fit steps after the last DDPM step
    /// ([`GraspGenConfig::fit_steps`]).
    pub fn with_fit_steps(self, fit_steps: usize) -> Self {
        Self { fit_steps, ..self }
    }

    /// The noise predictor the prior samples with (conditioned on its object).
    pub fn predictor(&self) -> &P {
        &self.predictor
    }

    /// The number of fit steps after the last DDPM step.
    pub fn fit_steps(&self) -> usize {
        self.fit_steps
    }

    /// The noise schedule.
    pub fn schedule(&self) -> &DdpmSchedule {
        &self.schedule
    }

    /// The object frame (centroid and κ).
    pub fn frame(&self) -> &ObjectFrame {
        &self.frame
    }

    /// A state from a chart vector (decodes the pose).
    pub fn state(&self, chart: Vector6<f64>) -> GraspGenState {
        GraspGenState {
            chart,
            pose: self.frame.decode(&chart),
        }
    }

    /// A state from a world pose (encodes the chart).
    pub fn state_of_pose(&self, pose: &SE3) -> GraspGenState {
        self.state(self.frame.encode(pose))
    }

    /// The chart space of this prior's states, for rejuvenation moves.
    pub fn chart_space(&self) -> GraspChartSpace {
        GraspChartSpace { frame: self.frame }
    }

    /// Runs the whole reverse diffusion and returns `n` clean world poses.
    pub fn sample(&self, n: usize, rng: &mut dyn Rng) -> Vec<SE3> {
        let mut states = self.init(n, rng);
        for t in (1..=self.num_steps()).rev() {
            self.step(t, &mut states, rng);
        }
        states.into_iter().map(|s| s.pose).collect()
    }

    /// Clipped Tweedie estimates `x̂0` for level `t ≥ 1`, given the predicted noise.
    fn predict_x0(&self, t: usize, xs: &[Vector6<f64>], eps: &[Vector6<f64>]) -> Vec<Vector6<f64>> {
        let ab = self.schedule.alpha_bar(t);
        xs.iter()
            .zip(eps)
            .map(|(x, e)| {
                Vector6::from_fn(|d, _| {
                    ((x[d] - (1.0 - ab[d]).sqrt() * e[d]) / ab[d].sqrt()).clamp(-CLIP, CLIP)
                })
            })
            .collect()
    }

    /// The fit steps of [`GraspGenConfig::fit_steps`] on clean charts: each sees `x` as the
    /// noise-free level-1 state `√ᾱ_1 ⊙ x` and replaces it by that state's Tweedie estimate,
    /// the mean of the data weighted by a Gaussian of level 1's width around `x` (mean shift).
    fn fit(&self, mut xs: Vec<Vector6<f64>>) -> Vec<Vector6<f64>> {
        if self.fit_steps == 0 || xs.is_empty() {
            return xs;
        }
        let root_ab = self.schedule.alpha_bar(1).map(f64::sqrt);
        let mut eps = Vec::with_capacity(xs.len());
        for _ in 0..self.fit_steps {
            let at_level_1: Vec<Vector6<f64>> = xs
                .iter()
                .map(|x| Vector6::from_fn(|d, _| root_ab[d] * x[d]))
                .collect();
            self.predictor.predict_noise(1, &at_level_1, &mut eps);
            xs = self.predict_x0(1, &at_level_1, &eps);
        }
        xs
    }
}

impl<P: NoisePredictor> Prior for GraspGenPrior<P> {
    type State = GraspGenState;

    fn num_steps(&self) -> usize {
        self.schedule.num_steps()
    }

    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<GraspGenState> {
        (0..n)
            .map(|_| self.state(Vector6::from_fn(|_, _| StandardNormal.sample(&mut *rng))))
            .collect()
    }

    fn step(&self, t: usize, states: &mut [GraspGenState], rng: &mut dyn Rng) {
        if t == 0 || t > self.num_steps() || states.is_empty() {
            return;
        }
        let xs: Vec<Vector6<f64>> = states.iter().map(|s| s.chart).collect();
        let mut eps = Vec::with_capacity(xs.len());
        self.predictor.predict_noise(t, &xs, &mut eps);
        let x0 = self.predict_x0(t, &xs, &eps);
        let (c0, ct) = self.schedule.posterior_mean_coefficients(t);
        let std = self.schedule.posterior_std(t);
        let mut next: Vec<Vector6<f64>> = xs
            .iter()
            .zip(&x0)
            .map(|(x, x0)| {
                Vector6::from_fn(|d, _| {
                    let z: f64 = if t > 1 {
                        StandardNormal.sample(&mut *rng)
                    } else {
                        0.0
                    };
                    c0[d] * x0[d] + ct[d] * x[d] + std[d] * z
                })
            })
            .collect();
        if t == 1 {
            next = self.fit(next);
        }
        for (state, x) in states.iter_mut().zip(next) {
            *state = self.state(x);
        }
    }

    fn denoise(&self, t: usize, states: &[GraspGenState], out: &mut Vec<GraspGenState>) {
        out.clear();
        if t == 0 || states.is_empty() {
            out.extend_from_slice(states);
            return;
        }
        let t = t.min(self.num_steps());
        let xs: Vec<Vector6<f64>> = states.iter().map(|s| s.chart).collect();
        let mut eps = Vec::with_capacity(xs.len());
        self.predictor.predict_noise(t, &xs, &mut eps);
        // With fit steps the sampler does not return a Tweedie estimate but its fitted
        // version, so rewards see that: from level 1 this is exactly the sample.
        let x0 = self.fit(self.predict_x0(t, &xs, &eps));
        out.extend(x0.into_iter().map(|x| self.state(x)));
    }

    fn noise_scale(&self, t: usize) -> f64 {
        self.schedule.noise_scale(t)
    }
}

/// The single-arm state space for rejuvenation: moves are additive in the 6-vector chart (the
/// space the diffusion and its noise scale live in), and the pose is re-decoded.
#[derive(Clone, Copy, Debug)]
pub struct GraspChartSpace {
    frame: ObjectFrame,
}

impl Manifold for GraspChartSpace {
    type Point = GraspGenState;

    fn tangent_dim(&self) -> usize {
        6
    }

    fn retract(&self, x: &GraspGenState, v: &[f64]) -> GraspGenState {
        let chart = Vector6::from_fn(|d, _| x.chart[d] + v.get(d).copied().unwrap_or(0.0));
        GraspGenState {
            chart,
            pose: self.frame.decode(&chart),
        }
    }

    fn local(&self, x: &GraspGenState, y: &GraspGenState, out: &mut [f64]) {
        for (d, o) in out.iter_mut().enumerate().take(6) {
            *o = y.chart[d] - x.chart[d];
        }
    }
}

#[cfg(test)]
mod tests;
