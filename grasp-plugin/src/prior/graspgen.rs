//! GraspGen-style single-arm prior: a DDPM over the 6-vector chart `[κ (t − c), Log(R)/π]`.
//!
//! ```text
//!   cloud [1, P, 3] ─ PointNet ─────────────── object embedding  [n, 256] ─┐
//!   level t ─ sinusoidal(64) ─ Linear 64→128 ─ SiLU ─ time embedding [n, 128] ─┼─ concat ─ MLP 512 → 512 → 6 ─ ε̂
//!   x_t [n, 6] ─ Linear 6→128 ─ SiLU ──────── sample embedding [n, 128] ─┘
//! ```
//! With `fine_levels = k` in the configuration a second MLP of the same widths (the fine head)
//! takes the concatenated embeddings at the levels `1..=k`, where the sample is placed to
//! millimetres, and the main head keeps the levels above: each level runs exactly one head.
//! The encoder runs once per object; its embedding is broadcast to all of that object's grasps.
//! Sampling: `x_T ~ N(0, I)`, then for `t = T..1` the DDPM ancestral step with the clipped
//! prediction `x̂0 = clip((x_t − √(1−ᾱ_t) ε̂) / √ᾱ_t, −1, 1)` (paper Eq. 1a), per dimension.

use burn::module::Param;
use burn::nn::Linear;
use burn::prelude::*;
use burn::tensor::activation::silu;
use manifolds::SE3;
use nalgebra::Vector6;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use smc_core::{Manifold, Prior};

use super::batch::GraspBatch;
use super::config::GraspGenConfig;
use super::error::PriorError;
use super::frame::ObjectFrame;
use super::layers::{cloud_input, Mlp, matrix, repeat_rows, seeded_linear, sinusoidal_row, sinusoidal_rows};
use super::local::{LocalFeatureConfig, LocalGeometry};
use super::oracle::EmpiricalNoise;
use super::pointnet::PointNet;
use super::sampler_states::sampler_state;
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
    /// The same for the lowest levels, when the configuration has `fine_levels`
    /// ([`GraspGenConfig::fine_levels`]).
    pub fine_head: Option<Mlp>,
}

/// Which of an [`EpsNet`]'s heads a computation uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Head {
    /// The head of the levels above `fine_levels` (of every level without a fine head).
    Main,
    /// The fine head of the levels `1..=fine_levels`.
    Fine,
}

impl Head {
    /// The head that serves level `t` under `config`.
    pub fn at(config: &GraspGenConfig, t: usize) -> Self {
        if config.uses_fine_head(t) { Head::Fine } else { Head::Main }
    }
}

impl EpsNet {
    /// A freshly initialised network; the same `seed` gives the same weights.
    pub fn new(config: &GraspGenConfig, seed: u64, device: &Device) -> Result<Self, PriorError> {
        config.validate()?;
        let mut rng = StdRng::seed_from_u64(seed);
        let encoder = PointNet::new(&config.pointnet, &mut rng, device);
        let time_embed = seeded_linear(config.time_features, config.time_dim, &mut rng, device);
        let sample_embed = seeded_linear(sample_width(config), config.sample_dim, &mut rng, device);
        let mut widths = vec![config.pointnet.embedding_dim() + config.time_dim + config.sample_dim];
        widths.extend_from_slice(&config.head);
        widths.push(6);
        let head = Mlp::new(&widths, &mut rng, device);
        // Drawn after the main head, so a configuration without one keeps its weights.
        let fine_head = config.fine_levels.map(|_| Mlp::new(&widths, &mut rng, device));
        Ok(Self { encoder, time_embed, sample_embed, head, fine_head })
    }

    /// This network with a fine head that starts as a copy of the main head (unchanged if it
    /// has one): the warm start of a level expert, whose outputs equal the network's own until
    /// training separates the two.
    pub fn with_fine_head(self) -> Self {
        if self.fine_head.is_some() {
            return self;
        }
        // A copy with parameters of their own: a plain clone would keep the head's parameter
        // ids, and the optimiser, which keys gradients and moments by id, would then mix the
        // two heads' updates.
        let copy = |p: &Param<Tensor<2>>| Param::from_tensor(p.val().detach());
        let layers = self
            .head
            .layers
            .iter()
            .map(|l| Linear {
                weight: copy(&l.weight),
                bias: l.bias.as_ref().map(|b| Param::from_tensor(b.val().detach())),
            })
            .collect();
        Self { fine_head: Some(Mlp { layers }), ..self }
    }

    /// The MLP of `head` (the main one when the network has no fine head).
    pub fn mlp(&self, head: Head) -> &Mlp {
        match (head, &self.fine_head) {
            (Head::Fine, Some(fine)) => fine,
            _ => &self.head,
        }
    }

    /// ε̂ for `n` samples: `object` is `[n, E]` (or `[1, E]`, broadcast), `time` the sinusoidal
    /// features `[n, F]` (or `[1, F]`), `x` the noisy charts `[n, 6]`, each followed by its
    /// local surface features when the configuration has them ([`push_sample_input`]).
    pub fn forward(&self, object: Tensor<2>, time: Tensor<2>, x: Tensor<2>) -> Tensor<2> {
        self.forward_head(Head::Main, object, time, x)
    }

    /// [`EpsNet::forward`] through `head`.
    pub fn forward_head(&self, head: Head, object: Tensor<2>, time: Tensor<2>, x: Tensor<2>) -> Tensor<2> {
        let [n, _] = x.dims();
        let sample = silu(self.sample_embed.forward(x));
        let time = silu(self.time_embed.forward(time));
        let [_, td] = time.dims();
        let [_, e] = object.dims();
        let time = time.expand([n, td]);
        let object = object.expand([n, e]);
        self.mlp(head).forward(Tensor::cat(vec![object, time, sample], 1))
    }

    /// The head's first layer split by the parts of its input in [`EpsNet::forward`]'s order
    /// (`[object, time, sample]`), with the object part multiplied out for one object
    /// embedding `[1, E]`: what stays the same for every particle and level is computed once.
    pub fn split_first_layer(&self, head: Head, object: Tensor<2>) -> SplitFirstLayer {
        let first = &self.mlp(head).layers[0];
        let weight = first.weight.val();
        let [_, hidden] = weight.dims();
        let [_, e] = object.dims();
        let [_, td] = self.time_embed.weight.val().dims();
        let [_, sd] = self.sample_embed.weight.val().dims();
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
    pub fn forward_split(&self, split: &SplitFirstLayer, time: Tensor<2>, x: Tensor<2>) -> Tensor<2> {
        let [n, _] = x.dims();
        let time = silu(self.time_embed.forward(time));
        let shared = split.object_part.clone() + time.matmul(split.time_weight.clone());
        let [_, hidden] = shared.dims();
        let sample = silu(self.sample_embed.forward(x));
        self.mlp(split.head).forward_after_first(sample.matmul(split.sample_weight.clone()) + shared.expand([n, hidden]))
    }

    /// The ε-prediction loss on a batch: for each grasp a level `t ~ U{1..T}` and noise
    /// `ε ~ N(0, I)`, `x_t = √ᾱ_t x0 + √(1−ᾱ_t) ε` per dimension, loss `mean ‖ε̂ − ε‖²`.
    /// With [`GraspGenConfig::sampler_states`], that fraction of the examples drawn at its
    /// levels is a sampler state with its exact-denoiser target instead
    /// ([`super::sampler_states`]).
    pub fn loss(
        &self,
        batch: &GraspBatch,
        config: &GraspGenConfig,
        schedule: &DdpmSchedule,
        rng: &mut StdRng,
        device: &Device,
    ) -> Tensor<1> {
        let n = batch.grasps.len();
        let width = sample_width(config);
        let locals = LocalGeometry::for_batch(batch, config.local.as_ref());
        let mut xt = Vec::with_capacity(n * width);
        let mut eps = Vec::with_capacity(n * 6);
        let mut levels = Vec::with_capacity(n);
        let denoisers = sampler_state_denoisers(batch, config, schedule);
        for (i, pose) in batch.grasps.iter().enumerate() {
            let object = i / batch.grasps_per_object;
            let frame = &batch.frames[object];
            let x0 = frame.encode(pose);
            let t = rng.random_range(1..=schedule.num_steps());
            let exact = denoisers.get(object).and_then(Option::as_ref);
            let noisy = match (&config.sampler_states, exact) {
                (Some(states), Some(exact)) if t <= states.levels && rng.random_bool(states.fraction) => {
                    let (state, target) = sampler_state(&x0, t, exact, schedule, rng);
                    eps.extend(target.iter().map(|&e| e as f32));
                    state
                }
                _ => {
                    let ab = schedule.alpha_bar(t);
                    Vector6::from_fn(|d, _| {
                        let e: f64 = StandardNormal.sample(&mut *rng);
                        eps.push(e as f32);
                        ab[d].sqrt() * x0[d] + (1.0 - ab[d]).sqrt() * e
                    })
                }
            };
            push_sample_input(frame, locals[object].as_ref(), &noisy, &mut xt);
            levels.push(t as f64);
        }
        let object = self.encoder.forward(batch.cloud_tensor(device));
        let time = sinusoidal_rows(&levels, config.time_features, device);
        let x = matrix(xt, n, width, device);
        let eps = matrix(eps, n, 6, device);
        if self.fine_head.is_none() || config.fine_levels.is_none() {
            let object = repeat_rows(object, batch.grasps_per_object);
            let diff = self.forward(object, time, x) - eps;
            return (diff.clone() * diff).mean();
        }
        // Each example goes through the head of its level only: the rows of each head are
        // gathered, and the squared errors of both summed over all n × 6 numbers.
        let mut sum = Tensor::<1>::zeros([1], device);
        for head in [Head::Main, Head::Fine] {
            let rows: Vec<usize> = (0..n).filter(|&i| Head::at(config, levels[i] as usize) == head).collect();
            if rows.is_empty() {
                continue;
            }
            let pick = |rows: &[usize]| index_tensor(rows, device);
            let objects: Vec<usize> = rows.iter().map(|i| i / batch.grasps_per_object).collect();
            let pred = self.forward_head(
                head,
                object.clone().select(0, pick(&objects)),
                time.clone().select(0, pick(&rows)),
                x.clone().select(0, pick(&rows)),
            );
            let diff = pred - eps.clone().select(0, pick(&rows));
            sum = sum + (diff.clone() * diff).sum();
        }
        sum / (n * 6) as f32
    }
}

/// Row indices as the integer tensor `select` takes.
fn index_tensor(rows: &[usize], device: &Device) -> Tensor<1, Int> {
    let rows: Vec<i64> = rows.iter().map(|&r| r as i64).collect();
    let len = rows.len();
    Tensor::from_data(TensorData::new(rows, [len]), device)
}

/// The exact denoiser of each batch object's positives, in that object's chart, when the
/// configuration trains on sampler states (empty otherwise).
fn sampler_state_denoisers(
    batch: &GraspBatch,
    config: &GraspGenConfig,
    schedule: &DdpmSchedule,
) -> Vec<Option<EmpiricalNoise>> {
    if config.sampler_states.is_none() {
        return Vec::new();
    }
    batch
        .positives
        .iter()
        .zip(&batch.frames)
        .map(|(grasps, frame)| EmpiricalNoise::new(grasps, frame, schedule.clone()))
        .collect()
}

/// Width of the network's sample input: the chart (6), then the local surface features of the
/// pose it decodes to when the configuration asks for them.
pub fn sample_width(config: &GraspGenConfig) -> usize {
    6 + config.local.as_ref().map_or(0, LocalFeatureConfig::width)
}

/// Appends the network input of one noisy chart vector `x`: `x` itself, then (with `local`) the
/// local surface features of the pose `x` decodes to.
pub fn push_sample_input(frame: &ObjectFrame, local: Option<&LocalGeometry>, x: &Vector6<f64>, out: &mut Vec<f32>) {
    out.extend(x.iter().map(|&v| v as f32));
    if let Some(local) = local {
        local.push_features(&frame.decode(x), out);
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

/// An [`EpsNet`] conditioned on one object: the encoder has run once, and the part of the
/// head's first layer that sees its embedding is multiplied out ([`EpsNet::split_first_layer`]),
/// so each step pays only for the sample part (tested against [`EpsNet::forward`]).
#[derive(Debug)]
pub struct ConditionedEpsNet {
    net: EpsNet,
    split: SplitFirstLayer,
    /// The fine head's split and the levels it serves, when the network has one.
    fine: Option<(SplitFirstLayer, usize)>,
    frame: ObjectFrame,
    local: Option<LocalGeometry>,
    width: usize,
    time_features: usize,
    device: Device,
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
        let local = config.local.as_ref().map(|l| LocalGeometry::new(cloud, l)).transpose()?;
        let width = sample_width(config);
        let split = net.split_first_layer(Head::Main, embedding.clone());
        let fine = match (&net.fine_head, config.fine_levels) {
            (Some(_), Some(levels)) => Some((net.split_first_layer(Head::Fine, embedding), levels)),
            _ => None,
        };
        Ok(Self { net, split, fine, frame, local, width, time_features: config.time_features, device: device.clone() })
    }
}

impl NoisePredictor for ConditionedEpsNet {
    fn predict_noise(&self, t: usize, xs: &[Vector6<f64>], out: &mut Vec<Vector6<f64>>) {
        out.clear();
        if xs.is_empty() {
            return;
        }
        let mut flat = Vec::with_capacity(xs.len() * self.width);
        for x in xs {
            push_sample_input(&self.frame, self.local.as_ref(), x, &mut flat);
        }
        let x = matrix(flat, xs.len(), self.width, &self.device);
        let time = sinusoidal_row(t as f64, self.time_features, &self.device);
        let split = match &self.fine {
            Some((fine, levels)) if t <= *levels => fine,
            _ => &self.split,
        };
        let eps = self.net.forward_split(split, time, x);
        out.extend(read_rows::<6>(eps).into_iter().map(Vector6::from));
    }
}

/// Reads a `[n, W]` tensor back as rows of `f64`.
///
/// Read-back from the CPU backend of an `f32` tensor the crate itself built cannot fail short of
/// a backend bug, so failure is an internal invariant violation rather than a user error.
pub(crate) fn read_rows<const W: usize>(t: Tensor<2>) -> Vec<[f64; W]> {
    let data = t.try_into_vec_as::<f32>().expect("reading an f32 tensor back from the CPU backend");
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
}

impl GraspGenPrior<ConditionedEpsNet> {
    /// Conditions a trained network on an object cloud (world frame, metres). The network is
    /// switched to inference mode; the encoder runs here, once.
    pub fn new(net: &EpsNet, config: &GraspGenConfig, cloud: &[[f32; 3]]) -> Result<Self, PriorError> {
        config.validate()?;
        let frame = ObjectFrame::of_cloud(cloud, config.kappa)?;
        let device = super::inference_device();
        let net = net.valid().no_grad();
        let predictor = ConditionedEpsNet::new(net, config, frame, cloud, &device)?;
        Ok(Self { predictor, schedule: DdpmSchedule::new(&config.schedule), frame })
    }
}

impl<P: NoisePredictor> GraspGenPrior<P> {
    /// A prior from any noise predictor (e.g. an analytic stand-in).
    pub fn with_predictor(predictor: P, schedule: DdpmSchedule, frame: ObjectFrame) -> Self {
        Self { predictor, schedule, frame }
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
        GraspGenState { chart, pose: self.frame.decode(&chart) }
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
                Vector6::from_fn(|d, _| ((x[d] - (1.0 - ab[d]).sqrt() * e[d]) / ab[d].sqrt()).clamp(-CLIP, CLIP))
            })
            .collect()
    }
}

impl<P: NoisePredictor> Prior for GraspGenPrior<P> {
    type State = GraspGenState;

    fn num_steps(&self) -> usize {
        self.schedule.num_steps()
    }

    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<GraspGenState> {
        (0..n).map(|_| self.state(Vector6::from_fn(|_, _| StandardNormal.sample(&mut *rng)))).collect()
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
        for ((state, x), x0) in states.iter_mut().zip(&xs).zip(&x0) {
            let next = Vector6::from_fn(|d, _| {
                let z: f64 = if t > 1 { StandardNormal.sample(&mut *rng) } else { 0.0 };
                c0[d] * x0[d] + ct[d] * x[d] + std[d] * z
            });
            *state = self.state(next);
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
        out.extend(self.predict_x0(t, &xs, &eps).into_iter().map(|x| self.state(x)));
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
        GraspGenState { chart, pose: self.frame.decode(&chart) }
    }

    fn local(&self, x: &GraspGenState, y: &GraspGenState, out: &mut [f64]) {
        for (d, o) in out.iter_mut().enumerate().take(6) {
            *o = y.chart[d] - x.chart[d];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prior::inference_device;
    use crate::prior::local::LocalFeatureConfig;
    use crate::prior::synthetic::box_dataset;

    /// The conditioned predictor splits the head's first layer; it must agree with the plain
    /// forward pass over the concatenated embeddings.
    fn split_first_layer_matches_forward(config: &GraspGenConfig) {
        let device = inference_device();
        let net = EpsNet::new(config, 3, &device).unwrap();
        let cloud = box_dataset(1, 256, 4, 0).objects[0].cloud.clone();
        let frame = ObjectFrame::of_cloud(&cloud, config.kappa).unwrap();
        let cond = ConditionedEpsNet::new(net.clone(), config, frame, &cloud, &device).unwrap();
        let mut rng = StdRng::seed_from_u64(5);
        let xs: Vec<Vector6<f64>> =
            (0..9).map(|_| Vector6::from_fn(|_, _| StandardNormal.sample(&mut rng))).collect();
        for t in [1, 4, config.schedule.num_steps] {
            let mut split = Vec::new();
            cond.predict_noise(t, &xs, &mut split);
            let mut flat = Vec::new();
            for x in &xs {
                push_sample_input(&frame, cond.local.as_ref(), x, &mut flat);
            }
            let whole = net.forward_head(
                Head::at(config, t),
                net.encoder.forward(cloud_input(&frame, &cloud, &device)),
                sinusoidal_row(t as f64, config.time_features, &device),
                matrix(flat, xs.len(), sample_width(config), &device),
            );
            for (a, b) in split.iter().zip(read_rows::<6>(whole)) {
                for d in 0..6 {
                    assert!((a[d] - b[d]).abs() < 1e-4, "level {t}, dim {d}: split {} vs forward {}", a[d], b[d]);
                }
            }
        }
    }

    #[test]
    fn conditioned_predictor_matches_the_plain_forward_pass() {
        split_first_layer_matches_forward(&GraspGenConfig::default());
    }

    #[test]
    fn conditioned_predictor_matches_with_one_hidden_layer_and_local_features() {
        let config = GraspGenConfig {
            head: vec![32],
            local: Some(LocalFeatureConfig::franka_hand(0.03)),
            ..GraspGenConfig::default()
        };
        split_first_layer_matches_forward(&config);
    }

    #[test]
    fn conditioned_predictor_matches_with_a_fine_head() {
        let config = GraspGenConfig { head: vec![32, 32], fine_levels: Some(2), ..GraspGenConfig::default() };
        split_first_layer_matches_forward(&config);
    }

    /// The two heads of a network with a fine head are drawn independently, and each level
    /// reaches the head it belongs to: at the levels of the fine head the conditioned predictor
    /// differs from the main head's output, above them it equals it.
    #[test]
    fn levels_reach_their_own_head() {
        let device = inference_device();
        let config = GraspGenConfig { head: vec![32, 32], fine_levels: Some(2), ..GraspGenConfig::default() };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let cloud = box_dataset(1, 256, 4, 0).objects[0].cloud.clone();
        let frame = ObjectFrame::of_cloud(&cloud, config.kappa).unwrap();
        let with_fine = ConditionedEpsNet::new(net.clone(), &config, frame, &cloud, &device).unwrap();
        let main_only = GraspGenConfig { fine_levels: None, ..config.clone() };
        let without = ConditionedEpsNet::new(net, &main_only, frame, &cloud, &device).unwrap();
        let xs = vec![Vector6::from_fn(|d, _| 0.1 * d as f64 - 0.2); 3];
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for t in 1..=config.schedule.num_steps {
            with_fine.predict_noise(t, &xs, &mut a);
            without.predict_noise(t, &xs, &mut b);
            let gap = (a[0] - b[0]).norm();
            if t <= 2 {
                assert!(gap > 1e-3, "level {t} should use the fine head (gap {gap})");
            } else {
                assert!(gap < 1e-6, "level {t} should use the main head (gap {gap})");
            }
        }
    }

    /// A fine head copied from the main head ([`EpsNet::with_fine_head`]) leaves the training
    /// loss where it was: the gathered per-head rows add up to the one-head loss.
    #[test]
    fn a_copied_fine_head_leaves_the_loss_unchanged() {
        let device = inference_device();
        let config = GraspGenConfig { head: vec![32, 32], ..GraspGenConfig::default() };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let fine_config = GraspGenConfig { fine_levels: Some(3), ..config.clone() };
        let fine = net.clone().with_fine_head();
        let data = box_dataset(3, 128, 20, 1);
        let shape = crate::prior::batch::BatchShape { objects: 3, points: 64, grasps_per_object: 16, yaw_augmentation: false };
        let batch = GraspBatch::sample(&data, crate::prior::batch::BatchContent::Positives, shape, config.kappa, &mut StdRng::seed_from_u64(2)).unwrap();
        let schedule = DdpmSchedule::new(&config.schedule);
        let one = net.loss(&batch, &config, &schedule, &mut StdRng::seed_from_u64(9), &device).into_scalar::<f32>();
        let two = fine.loss(&batch, &fine_config, &schedule, &mut StdRng::seed_from_u64(9), &device).into_scalar::<f32>();
        assert!((one - two).abs() < 1e-5 * one.abs().max(1.0), "one head {one}, copied fine head {two}");
        // The copy's parameters are its own (the optimiser keys its updates by parameter id).
        let copied = fine.fine_head.as_ref().unwrap();
        for (a, b) in fine.head.layers.iter().zip(&copied.layers) {
            assert_ne!(a.weight.id, b.weight.id);
            assert_ne!(a.bias.as_ref().unwrap().id, b.bias.as_ref().unwrap().id);
        }
        // A fine head of its own changes it: the split is not a no-op.
        let own = EpsNet::new(&fine_config, 3, &device).unwrap();
        let other = own.loss(&batch, &fine_config, &schedule, &mut StdRng::seed_from_u64(9), &device).into_scalar::<f32>();
        assert!((one - other).abs() > 1e-4, "an independent fine head gave the same loss {other}");
    }
}
