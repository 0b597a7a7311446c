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
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use smc_core::{Manifold, Prior};

use super::batch::GraspBatch;
use super::config::{FineHeadConfig, GraspGenConfig, Head};
use super::error::PriorError;
use super::frame::ObjectFrame;
use super::layers::{
    Mlp, cloud_input, matrix, repeat_rows, seeded_linear, sinusoidal_row, sinusoidal_rows,
};
use super::local::{LocalFeatureConfig, LocalGeometry};
use super::oracle::EmpiricalNoise;
use super::pointnet::PointNet;
use super::sampler_states::sampler_state;
use super::schedule::DdpmSchedule;
use crate::weighted::draw_index;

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
    fn forward_embedded(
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

    /// The ε-prediction loss on a batch: for each grasp a level `t ~ U{1..T}` (or drawn by
    /// [`GraspGenConfig::level_weights`]) and noise
    /// `ε ~ N(0, I)`, `x_t = √ᾱ_t x0 + √(1−ᾱ_t) ε` per dimension, loss `mean ‖ε̂ − ε‖²`
    /// (each dimension's term weighted by [`GraspGenConfig::min_snr_gamma`] and
    /// [`GraspGenConfig::rotation_weights`] when set).
    /// With [`GraspGenConfig::sampler_states`], that fraction of the examples drawn at its
    /// levels is a sampler state with its exact-denoiser target instead
    /// ([`super::sampler_states`]). With a fine head each example goes through the head of its
    /// level only.
    pub fn loss(
        &self,
        batch: &GraspBatch,
        config: &GraspGenConfig,
        schedule: &DdpmSchedule,
        rng: &mut StdRng,
        device: &Device,
    ) -> Tensor<1> {
        let n = batch.grasps.len();
        let locals = [
            LocalGeometry::for_batch(batch, config.local_of(Head::Main)),
            LocalGeometry::for_batch(batch, config.local_of(Head::Fine)),
        ];
        let mut rows = [HeadRows::default(), HeadRows::default()];
        let denoisers = sampler_state_denoisers(batch, config, schedule);
        for (i, pose) in batch.grasps.iter().enumerate() {
            let object = i / batch.grasps_per_object;
            let frame = &batch.frames[object];
            let x0 = frame.encode(pose);
            let t = draw_level(config.level_weights.as_deref(), schedule.num_steps(), rng);
            let head = config.head_at(t) as usize;
            let out = &mut rows[head];
            let exact = denoisers.get(object).and_then(Option::as_ref);
            let noisy = match (&config.sampler_states, exact) {
                (Some(states), Some(exact))
                    if t <= states.levels && rng.random_bool(states.fraction) =>
                {
                    let (state, target) = sampler_state(&x0, t, exact, schedule, rng);
                    out.eps.extend(target.iter().map(|&e| e as f32));
                    state
                }
                _ => {
                    let e = Vector6::from_fn(|_, _| StandardNormal.sample(&mut *rng));
                    out.eps.extend(e.iter().map(|&v| v as f32));
                    schedule.noised(t, &x0, &e)
                }
            };
            push_sample_input(
                frame,
                config.sample_frequencies,
                locals[head][object].as_ref(),
                &noisy,
                &mut out.xt,
            );
            if let Some(weights) = loss_weights(schedule, t, config) {
                out.weights.extend(weights);
            }
            out.levels.push(t as f64);
            out.objects.push(object);
        }
        // Training the fine head alone: the shared parts run without parameter gradients, so
        // autodiff records nothing upstream of the fine head. (Detaching their outputs instead
        // would leave the recorded encoder graph unreachable from the loss and never freed.)
        let frozen = config.fine_head_only;
        let object = if frozen {
            self.encoder
                .clone()
                .no_grad()
                .forward(batch.cloud_tensor(device))
        } else {
            self.encoder.forward(batch.cloud_tensor(device))
        };
        let [main, fine] = rows;
        if config.fine_head.is_none() {
            // One head: the rows are in batch order, each object's grasps in a run.
            let object = repeat_rows(object, batch.grasps_per_object);
            let time = sinusoidal_rows(&main.levels, config.time_features, device);
            let pred = self.forward(
                object,
                time,
                matrix(main.xt, n, sample_width(config, Head::Main), device),
            );
            let diff = pred - matrix(main.eps, n, 6, device);
            return weighted_squares(diff, main.weights, device).mean();
        }
        // The main head's rows (none, with the level weights that fine_head_only's validation
        // asks for) are left out when the fine head trains alone.
        let frozen_time_embed = frozen.then(|| self.time_embed.clone().no_grad());
        let time_embed = frozen_time_embed.as_ref().unwrap_or(&self.time_embed);
        let mut sum = Tensor::<1>::zeros([1], device);
        for (head, rows) in [(Head::Main, main), (Head::Fine, fine)] {
            let m = rows.levels.len();
            if m == 0 || (frozen && head == Head::Main) {
                continue;
            }
            let objects: Vec<i64> = rows.objects.iter().map(|&o| o as i64).collect();
            let object = object.clone().select(
                0,
                Tensor::<1, Int>::from_data(TensorData::new(objects, [m]), device),
            );
            let time = silu(time_embed.forward(sinusoidal_rows(
                &rows.levels,
                config.time_features,
                device,
            )));
            let x = matrix(rows.xt, m, sample_width(config, head), device);
            let diff =
                self.forward_embedded(head, object, time, x) - matrix(rows.eps, m, 6, device);
            sum = sum + weighted_squares(diff, rows.weights, device).sum();
        }
        sum / (n * 6) as f32
    }
}

/// A training level in `1..=num_steps`: uniform without weights, else level `t` with
/// probability `weights[t − 1] / Σ weights` (checked by [`GraspGenConfig::validate`]). The
/// uniform draw is kept as it was, so runs without weights see the same random stream.
fn draw_level(weights: Option<&[f64]>, num_steps: usize, rng: &mut StdRng) -> usize {
    match weights {
        None => rng.random_range(1..=num_steps),
        Some(weights) => draw_index(weights, weights.iter().sum(), rng) + 1,
    }
}

/// The squared errors `diff²`, each multiplied by its entry of `weights` (row-major like
/// `diff`); no weights, no multiplication (the unweighted loss).
fn weighted_squares(diff: Tensor<2>, weights: Vec<f32>, device: &Device) -> Tensor<2> {
    let squares = diff.clone() * diff;
    if weights.is_empty() {
        return squares;
    }
    let [rows, cols] = squares.dims();
    squares * matrix(weights, rows, cols, device)
}

/// Per-dimension weights of level `t`'s ε error: the Min-SNR-γ weight times the rotation
/// weight ([`min_snr_weights`], [`GraspGenConfig::rotation_weights`]). `None` when neither
/// is set: the unweighted loss, which builds no weight tensor.
fn loss_weights(schedule: &DdpmSchedule, t: usize, config: &GraspGenConfig) -> Option<[f32; 6]> {
    if config.min_snr_gamma.is_none() && config.rotation_weights.is_none() {
        return None;
    }
    let mut weights = min_snr_weights(schedule, t, config.min_snr_gamma);
    if let Some(rotation) = &config.rotation_weights {
        for w in &mut weights[3..] {
            *w *= rotation[t - 1] as f32;
        }
    }
    Some(weights)
}

/// Per-dimension Min-SNR-γ weights of level `t`: 1 without `gamma`, else
/// `min(SNR, γ) / SNR` with `SNR = ᾱ_t / (1 − ᾱ_t)` (Hang et al., 2023). For ε
/// prediction that weighs the error of `x̂0` by `min(SNR, γ)`: near the data, where `ᾱ → 1`,
/// every dimension's `x̂0` error counts alike instead of in proportion to an SNR that reaches
/// 10⁴ on translations at level 1, whose 2 mm of noise no network can predict.
fn min_snr_weights(schedule: &DdpmSchedule, t: usize, gamma: Option<f64>) -> [f32; 6] {
    let Some(gamma) = gamma else {
        return [1.0; 6];
    };
    schedule.alpha_bar(t).map(|ab| {
        let snr = ab / (1.0 - ab).max(1e-12);
        (snr.min(gamma) / snr.max(1e-12)) as f32
    })
}

/// The training examples of one head in [`EpsNet::loss`].
#[derive(Default)]
struct HeadRows {
    xt: Vec<f32>,
    eps: Vec<f32>,
    /// Loss weight of each `eps` entry; empty for the unweighted loss.
    weights: Vec<f32>,
    levels: Vec<f64>,
    objects: Vec<usize>,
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
mod tests {
    use super::*;
    use crate::prior::batch::{BatchContent, BatchShape};
    use crate::prior::config::MAX_SAMPLE_FREQUENCIES;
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
        let xs: Vec<Vector6<f64>> = (0..9)
            .map(|_| Vector6::from_fn(|_, _| StandardNormal.sample(&mut rng)))
            .collect();
        for t in [1, 4, config.schedule.num_steps] {
            let mut split = Vec::new();
            cond.predict_noise(t, &xs, &mut split);
            let whole = net.forward_head(
                config.head_at(t),
                net.encoder.forward(cloud_input(&frame, &cloud, &device)),
                sinusoidal_row(t as f64, config.time_features, &device),
                cond.input(cond.head_at(t), &xs),
            );
            for (a, b) in split.iter().zip(read_rows::<6>(whole)) {
                for d in 0..6 {
                    assert!(
                        (a[d] - b[d]).abs() < 1e-4,
                        "level {t}, dim {d}: split {} vs forward {}",
                        a[d],
                        b[d]
                    );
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

    /// A small network with a fine head for levels 1–2 that reads local features.
    fn with_a_fine_head(sample_frequencies: usize) -> GraspGenConfig {
        GraspGenConfig {
            head: vec![32, 32],
            sample_frequencies,
            fine_head: Some(FineHeadConfig {
                levels: 2,
                local: Some(LocalFeatureConfig::franka_hand(0.03)),
            }),
            ..GraspGenConfig::default()
        }
    }

    #[test]
    fn conditioned_predictor_matches_with_a_fine_head() {
        split_first_layer_matches_forward(&with_a_fine_head(0));
    }

    #[test]
    fn conditioned_predictor_matches_with_fourier_features_and_a_fine_head() {
        split_first_layer_matches_forward(&with_a_fine_head(3));
    }

    /// The Fourier features of a chart, at coordinates where every octave has a known value:
    /// `x = 1/4` gives `sin(2^k π/4)` = √½, 1, 0, 0 and `cos` = √½, 0, −1, 1 for `k = 0..4`.
    #[test]
    fn fourier_features_have_their_closed_form_values_and_width() {
        let config = GraspGenConfig {
            sample_frequencies: 4,
            ..GraspGenConfig::default()
        };
        let frame = ObjectFrame::of_cloud(&box_dataset(1, 64, 2, 0).objects[0].cloud, 5.0).unwrap();
        let x = Vector6::from_fn(|d, _| if d == 2 { 0.25 } else { 0.0 });
        let mut out = Vec::new();
        push_sample_input(&frame, config.sample_frequencies, None, &x, &mut out);
        assert_eq!(out.len(), sample_width(&config, Head::Main));
        assert_eq!(out.len(), 6 + 12 * 4);
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let (sin, cos) = ([h, 1.0, 0.0, 0.0], [h, 0.0, -1.0, 1.0]);
        for k in 0..4 {
            let at = 6 + 12 * k;
            for d in 0..6 {
                let (s, c) = if d == 2 { (sin[k], cos[k]) } else { (0.0, 1.0) };
                assert!(
                    (out[at + d] - s).abs() < 1e-6,
                    "sin, octave {k}, dim {d}: {}",
                    out[at + d]
                );
                assert!(
                    (out[at + 6 + d] - c).abs() < 1e-6,
                    "cos, octave {k}, dim {d}: {}",
                    out[at + 6 + d]
                );
            }
        }
        let too_many = GraspGenConfig {
            sample_frequencies: MAX_SAMPLE_FREQUENCIES + 1,
            ..GraspGenConfig::default()
        };
        let err = too_many.validate().unwrap_err().to_string();
        assert!(err.contains("sample_frequencies is 17"), "{err}");
    }

    /// The two heads of a network with a fine head are drawn independently, and each level
    /// reaches the head it belongs to: at the levels of the fine head the conditioned predictor
    /// differs from the main head's output, above them it equals it.
    #[test]
    fn levels_reach_their_own_head() {
        let device = inference_device();
        let fine_head = Some(FineHeadConfig {
            levels: 2,
            local: None,
        });
        let config = GraspGenConfig {
            head: vec![32, 32],
            fine_head,
            ..GraspGenConfig::default()
        };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let cloud = box_dataset(1, 256, 4, 0).objects[0].cloud.clone();
        let frame = ObjectFrame::of_cloud(&cloud, config.kappa).unwrap();
        let with_fine =
            ConditionedEpsNet::new(net.clone(), &config, frame, &cloud, &device).unwrap();
        let main_only = GraspGenConfig {
            fine_head: None,
            ..config.clone()
        };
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

    /// Three synthetic boxes, 16 positives each, 64 cloud points: a batch for loss checks.
    fn tiny_batch(kappa: f64) -> GraspBatch {
        let data = box_dataset(3, 128, 20, 1);
        let shape = BatchShape {
            objects: 3,
            points: 64,
            grasps_per_object: 16,
            yaw_augmentation: false,
        };
        GraspBatch::sample(
            &data,
            BatchContent::Positives,
            shape,
            kappa,
            &mut StdRng::seed_from_u64(2),
        )
        .unwrap()
    }

    /// A small ε-network's configuration and its loss on [`tiny_batch`] under a variant of that
    /// configuration, with the same draws (seed 9) for every variant.
    fn small_net_loss() -> (GraspGenConfig, impl Fn(&GraspGenConfig) -> f32) {
        let device = inference_device();
        let config = GraspGenConfig {
            head: vec![32, 32],
            ..GraspGenConfig::default()
        };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let batch = tiny_batch(config.kappa);
        let schedule = DdpmSchedule::new(&config.schedule);
        let loss = move |variant: &GraspGenConfig| {
            net.loss(
                &batch,
                variant,
                &schedule,
                &mut StdRng::seed_from_u64(9),
                &device,
            )
            .into_scalar::<f32>()
        };
        (config, loss)
    }

    /// Every parameter value of `layers`, weights then biases, in order.
    fn values(layers: &[&Linear]) -> Vec<f32> {
        layers
            .iter()
            .flat_map(|l| {
                let mut v = l.weight.val().try_into_vec_as::<f32>().unwrap();
                if let Some(b) = &l.bias {
                    v.extend(b.val().try_into_vec_as::<f32>().unwrap());
                }
                v
            })
            .collect()
    }

    /// The parameters of an ε-network with a fine head, in four groups: encoder, time
    /// embedding, main sample embedding and head, fine sample embedding and head.
    fn parameter_groups(net: &EpsNet) -> [Vec<f32>; 4] {
        let fine = net.fine.as_ref().expect("the network has a fine head");
        let mut main = vec![&net.sample_embed];
        main.extend(&net.head.layers);
        let mut fine_layers = vec![&fine.sample_embed];
        fine_layers.extend(&fine.head.layers);
        [
            values(&net.encoder.layers.iter().collect::<Vec<_>>()),
            values(&[&net.time_embed]),
            values(&main),
            values(&fine_layers),
        ]
    }

    /// One Adam step on [`tiny_batch`] from the same network, with and without
    /// `fine_head_only`: which parameter groups moved.
    fn moved_after_one_step(fine_head_only: bool) -> [bool; 4] {
        use burn::optim::{AdamConfig, GradientsParams};
        let device = crate::prior::training_device();
        let mut level_weights = vec![0.0; 10];
        level_weights[..2].fill(1.0);
        let config = GraspGenConfig {
            head: vec![32, 32],
            fine_head: Some(FineHeadConfig {
                levels: 2,
                local: Some(LocalFeatureConfig::franka_hand(0.03)),
            }),
            level_weights: Some(level_weights),
            fine_head_only,
            ..GraspGenConfig::default()
        };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let before = parameter_groups(&net);
        let schedule = DdpmSchedule::new(&config.schedule);
        let batch = tiny_batch(config.kappa);
        let loss = net.loss(
            &batch,
            &config,
            &schedule,
            &mut StdRng::seed_from_u64(9),
            &device,
        );
        let grads = GradientsParams::from_grads(loss.backward(), &net);
        let after = parameter_groups(&AdamConfig::new().init().step(1e-2, net, grads));
        std::array::from_fn(|k| before[k] != after[k])
    }

    #[test]
    fn training_the_fine_head_alone_moves_only_its_parameters() {
        // encoder, time embedding, main head, fine head
        assert_eq!(moved_after_one_step(true), [false, false, false, true]);
        // Without the flag the same rows (all at the fine head's levels) move the shared
        // encoder and time embedding too, which is what the flag prevents.
        assert_eq!(moved_after_one_step(false), [true, true, false, true]);
    }

    #[test]
    fn fine_head_only_needs_a_fine_head_and_level_weights_on_its_levels() {
        let with_fine = GraspGenConfig {
            fine_head: Some(FineHeadConfig {
                levels: 2,
                local: None,
            }),
            fine_head_only: true,
            ..GraspGenConfig::default()
        };
        let why = |c: &GraspGenConfig| match c.validate() {
            Err(PriorError::InvalidConfig(why)) => why,
            other => panic!("expected a config error, got {other:?}"),
        };
        assert!(
            why(&with_fine).contains("without level_weights"),
            "{}",
            why(&with_fine)
        );
        let mut weights = vec![0.0; 10];
        weights[..2].fill(1.0);
        weights[4] = 0.5;
        let leaky = GraspGenConfig {
            level_weights: Some(weights.clone()),
            ..with_fine.clone()
        };
        assert!(why(&leaky).contains("level 5"), "{}", why(&leaky));
        weights[4] = 0.0;
        let good = GraspGenConfig {
            level_weights: Some(weights),
            ..with_fine.clone()
        };
        assert!(good.validate().is_ok());
        assert_eq!(
            good.architecture(),
            GraspGenConfig {
                level_weights: None,
                fine_head_only: false,
                ..good.clone()
            }
        );
        let no_fine = GraspGenConfig {
            fine_head: None,
            ..good
        };
        assert!(why(&no_fine).contains("no fine_head"), "{}", why(&no_fine));
    }

    /// A fine head copied from the main head ([`EpsNet::with_fine_head`]) leaves the training
    /// loss where it was, local features included (they start with zero weight): the gathered
    /// per-head rows add up to the one-head loss.
    #[test]
    fn a_copied_fine_head_leaves_the_loss_unchanged() {
        copied_fine_head_leaves_the_loss_unchanged(0);
    }

    #[test]
    fn a_copied_fine_head_leaves_the_loss_unchanged_with_fourier_features() {
        copied_fine_head_leaves_the_loss_unchanged(3);
    }

    fn copied_fine_head_leaves_the_loss_unchanged(sample_frequencies: usize) {
        let device = inference_device();
        let config = GraspGenConfig {
            head: vec![32, 32],
            sample_frequencies,
            ..GraspGenConfig::default()
        };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let fine_head = Some(FineHeadConfig {
            levels: 3,
            local: Some(LocalFeatureConfig::franka_hand(0.03)),
        });
        let fine_config = GraspGenConfig {
            fine_head,
            ..config.clone()
        };
        let fine = net.clone().with_fine_head(&fine_config);
        let batch = tiny_batch(config.kappa);
        let schedule = DdpmSchedule::new(&config.schedule);
        let loss = |net: &EpsNet, config: &GraspGenConfig| {
            net.loss(
                &batch,
                config,
                &schedule,
                &mut StdRng::seed_from_u64(9),
                &device,
            )
            .into_scalar::<f32>()
        };
        let (one, two) = (loss(&net, &config), loss(&fine, &fine_config));
        assert!(
            (one - two).abs() < 1e-5 * one.abs().max(1.0),
            "one head {one}, copied fine head {two}"
        );
        // The copy's parameters are its own (the optimiser keys its updates by parameter id).
        let copied = fine.fine.as_ref().unwrap();
        for (a, b) in fine.head.layers.iter().zip(&copied.head.layers) {
            assert_ne!(a.weight.id, b.weight.id);
            assert_ne!(a.bias.as_ref().unwrap().id, b.bias.as_ref().unwrap().id);
        }
        assert_ne!(fine.sample_embed.weight.id, copied.sample_embed.weight.id);
        // A fine head of its own changes the loss: the split is not a no-op.
        let own = EpsNet::new(&fine_config, 3, &device).unwrap();
        let other = loss(&own, &fine_config);
        assert!(
            (one - other).abs() > 1e-4,
            "an independent fine head gave the same loss {other}"
        );
    }

    /// Min-SNR-γ weights: 1 where the SNR is below γ, `γ / SNR` above it (per dimension); a γ
    /// above every SNR gives the unweighted loss, value for value, and a small γ a smaller one.
    #[test]
    fn min_snr_weights_have_their_closed_form_and_reach_the_loss() {
        let schedule = DdpmSchedule::new(&GraspGenConfig::default().schedule);
        assert_eq!(min_snr_weights(&schedule, 1, None), [1.0; 6]);
        for t in 1..=schedule.num_steps() {
            let w = min_snr_weights(&schedule, t, Some(5.0));
            for (d, ab) in schedule.alpha_bar(t).iter().enumerate() {
                let snr = ab / (1.0 - ab);
                let expected = if snr > 5.0 { 5.0 / snr } else { 1.0 };
                assert!(
                    (w[d] as f64 - expected).abs() < 1e-6,
                    "t {t}, dim {d}: {w:?}"
                );
            }
        }
        // Level 1's translations (SNR ≈ 10⁴) are all but left out.
        assert!(min_snr_weights(&schedule, 1, Some(5.0))[0] < 1e-3);
        let (config, seeded_loss) = small_net_loss();
        let loss = |gamma| {
            seeded_loss(&GraspGenConfig {
                min_snr_gamma: gamma,
                ..config.clone()
            })
        };
        let (plain, huge, small) = (loss(None), loss(Some(1e15)), loss(Some(1.0)));
        assert!((plain - huge).abs() < 1e-6 * plain, "{plain} vs {huge}");
        assert!(
            small < 0.9 * plain,
            "γ = 1 gave {small}, unweighted {plain}"
        );
    }

    /// Rotation weights scale the rotation dimensions of their level only, compose with
    /// Min-SNR-γ, and enter the loss linearly: with every level's weight `w` the loss is the
    /// translation part plus `w` times the rotation part, so `L(3) = L(0) + 3 (L(1) − L(0))`
    /// on the same draws.
    #[test]
    fn rotation_weights_scale_the_rotation_terms_of_their_level() {
        let schedule = DdpmSchedule::new(&GraspGenConfig::default().schedule);
        let num_steps = schedule.num_steps();
        let mut per_level = vec![1.0; num_steps];
        per_level[1] = 4.0;
        let config = GraspGenConfig {
            rotation_weights: Some(per_level),
            min_snr_gamma: Some(5.0),
            ..GraspGenConfig::default()
        };
        for t in 1..=num_steps {
            let snr = min_snr_weights(&schedule, t, Some(5.0));
            let w = loss_weights(&schedule, t, &config).expect("weights are set");
            let factor = if t == 2 { 4.0 } else { 1.0 };
            assert_eq!(&w[..3], &snr[..3], "t {t}: translations changed");
            for d in 3..6 {
                assert!(
                    (w[d] - factor * snr[d]).abs() < 1e-6,
                    "t {t}, dim {d}: {w:?}"
                );
            }
        }
        let (config, seeded_loss) = small_net_loss();
        let loss = |w: f64| {
            seeded_loss(&GraspGenConfig {
                rotation_weights: Some(vec![w; num_steps]),
                ..config.clone()
            })
        };
        let (zero, one, three) = (loss(0.0), loss(1.0), loss(3.0));
        let unweighted = seeded_loss(&config);
        assert!(
            (one - unweighted).abs() < 1e-6 * unweighted,
            "{one} vs {unweighted}"
        );
        assert!(zero < one, "the rotation part is empty: {zero} vs {one}");
        let expected = zero + 3.0 * (one - zero);
        assert!(
            (three - expected).abs() < 1e-4 * expected,
            "{three} vs {expected}"
        );
    }

    #[test]
    fn weighted_levels_are_drawn_in_proportion_and_unweighted_ones_as_before() {
        // Without weights the draw is the uniform one, value for value.
        let (mut a, mut b) = (StdRng::seed_from_u64(3), StdRng::seed_from_u64(3));
        for _ in 0..200 {
            assert_eq!(draw_level(None, 10, &mut a), b.random_range(1..=10));
        }
        // Weights 4, 0, 1, 3: level 2 never, the others with probability p = w / 8. Each count
        // is Binomial(n, p); 5 standard deviations bound a miss by about 6e-7 per level.
        let weights = [4.0, 0.0, 1.0, 3.0];
        let n = 40_000;
        let mut counts = [0usize; 4];
        for _ in 0..n {
            counts[draw_level(Some(&weights), 4, &mut a) - 1] += 1;
        }
        assert_eq!(counts[1], 0, "a level of weight 0 was drawn");
        for (level, (&w, &count)) in weights.iter().zip(&counts).enumerate() {
            let p = w / 8.0;
            let sd = (n as f64 * p * (1.0 - p)).sqrt();
            assert!(
                (count as f64 - n as f64 * p).abs() <= 5.0 * sd,
                "level {}: {count} of {n}, expected {}",
                level + 1,
                n as f64 * p
            );
        }
    }
}
