//! Small building blocks shared by the networks: seeded linear layers, MLPs and sinusoidal
//! features.
//!
//! Layers are initialised from the caller's seeded RNG rather than burn's global one: burn's
//! generator is process-wide, so tests running in parallel threads would otherwise race for it
//! and "same seed → same network" would not hold.

use burn::module::Param;
use burn::nn::Linear;
use burn::prelude::*;
use burn::tensor::activation::silu;
use rand::RngExt;
use rand::rngs::StdRng;

use super::frame::ObjectFrame;

/// A linear layer `d_in → d_out` with PyTorch's default initialisation range
/// `U(−1/√d_in, 1/√d_in)` for weights and bias, drawn from `rng`.
pub fn seeded_linear(d_in: usize, d_out: usize, rng: &mut StdRng, device: &Device) -> Linear {
    let bound = 1.0 / (d_in.max(1) as f32).sqrt();
    let mut draw = |n: usize| -> Vec<f32> {
        (0..n)
            .map(|_| (rng.random::<f32>() * 2.0 - 1.0) * bound)
            .collect()
    };
    let weight = Tensor::<2>::from_data(TensorData::new(draw(d_in * d_out), [d_in, d_out]), device);
    let bias = Tensor::<1>::from_data(TensorData::new(draw(d_out), [d_out]), device);
    Linear {
        weight: Param::from_tensor(weight),
        bias: Some(Param::from_tensor(bias)),
    }
}

/// A multi-layer perceptron with SiLU between layers and a linear output.
#[derive(Module, Debug)]
pub struct Mlp {
    /// The layers, input first.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// An MLP through the given widths (`widths[0]` is the input width).
    pub fn new(widths: &[usize], rng: &mut StdRng, device: &Device) -> Self {
        let layers = widths
            .windows(2)
            .map(|w| seeded_linear(w[0], w[1], rng, device))
            .collect();
        Self { layers }
    }

    /// Applies the layers to the last dimension of `x`.
    pub fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        match self.layers.first() {
            Some(first) => self.forward_after_first(first.forward(x)),
            None => x,
        }
    }

    /// The rest of [`Mlp::forward`] given the first layer's output before its activation
    /// (`layers[0]` applied by the caller, e.g. split into parts that are computed once).
    pub fn forward_after_first<const D: usize>(&self, first: Tensor<D>) -> Tensor<D> {
        let last = self.layers.len().saturating_sub(1);
        let h = if last > 0 { silu(first) } else { first };
        self.layers
            .iter()
            .enumerate()
            .skip(1)
            .fold(h, |h, (i, layer)| {
                let h = layer.forward(h);
                if i < last { silu(h) } else { h }
            })
    }
}

/// Sinusoidal features `[sin(v·f_k), cos(v·f_k)]` of one scalar, with frequencies
/// `f_k = 10000^(−k/(dim/2))` (Transformer-style), as a `[1, dim]` row.
pub fn sinusoidal_row(value: f64, dim: usize, device: &Device) -> Tensor<2> {
    let half = dim / 2;
    let mut row = vec![0.0f32; 2 * half];
    for k in 0..half {
        let freq = (-(10000f64.ln()) * k as f64 / half.max(1) as f64).exp();
        row[k] = (value * freq).sin() as f32;
        row[half + k] = (value * freq).cos() as f32;
    }
    Tensor::from_data(TensorData::new(row, [1, 2 * half]), device)
}

/// Sinusoidal features of many scalars, one `[n, dim]` row per value.
pub fn sinusoidal_rows(values: &[f64], dim: usize, device: &Device) -> Tensor<2> {
    let half = dim / 2;
    let mut data = vec![0.0f32; values.len() * 2 * half];
    for (i, &value) in values.iter().enumerate() {
        let row = &mut data[i * 2 * half..(i + 1) * 2 * half];
        for k in 0..half {
            let freq = (-(10000f64.ln()) * k as f64 / half.max(1) as f64).exp();
            row[k] = (value * freq).sin() as f32;
            row[half + k] = (value * freq).cos() as f32;
        }
    }
    Tensor::from_data(TensorData::new(data, [values.len(), 2 * half]), device)
}

/// Uploads `n` rows of width `w` (row-major `f32`) as a `[n, w]` tensor.
pub fn matrix(data: Vec<f32>, n: usize, w: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(data, [n, w]), device)
}

/// Uploads one object cloud (world frame, metres), normalised by `frame`, as the encoder's
/// `[1, P, 3]` input.
pub fn cloud_input(frame: &ObjectFrame, cloud: &[[f32; 3]], device: &Device) -> Tensor<3> {
    Tensor::from_data(
        TensorData::new(frame.normalize_cloud(cloud), [1, cloud.len(), 3]),
        device,
    )
}

/// Repeats each of the `[b, e]` rows `g` times, giving `[b·g, e]`: every grasp of an object sees
/// that object's embedding without recomputing the encoder.
pub fn repeat_rows(x: Tensor<2>, g: usize) -> Tensor<2> {
    let [b, e] = x.dims();
    x.unsqueeze_dim::<3>(1)
        .expand([b, g, e])
        .reshape([b * g, e])
}
