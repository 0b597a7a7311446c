//! PointNet object encoder.
//!
//! ```text
//! points [B, P, 3] ─ shared MLP 3→64→128→256 (ReLU after each) ─ max over P ─ embedding [B, 256]
//! ```
//! The max-pool makes the embedding invariant to point order and defined for any point count.

use burn::nn::Linear;
use burn::prelude::*;
use burn::tensor::activation::relu;
use rand::rngs::StdRng;

use super::config::PointNetConfig;
use super::layers::seeded_linear;

/// Shared per-point MLP + max-pool.
#[derive(Module, Debug)]
pub struct PointNet {
    /// The shared per-point layers.
    pub layers: Vec<Linear>,
}

impl PointNet {
    /// A freshly initialised encoder.
    pub fn new(config: &PointNetConfig, rng: &mut StdRng, device: &Device) -> Self {
        let mut d_in = 3;
        let mut layers = Vec::with_capacity(config.widths.len());
        for &w in &config.widths {
            layers.push(seeded_linear(d_in, w, rng, device));
            d_in = w;
        }
        Self { layers }
    }

    /// Embeds a batch of clouds `[B, P, 3]` (already centred and scaled) into `[B, E]`.
    pub fn forward(&self, points: Tensor<3>) -> Tensor<2> {
        let h = self
            .layers
            .iter()
            .fold(points, |h, layer| relu(layer.forward(h)));
        let [b, _, e] = h.dims();
        h.max_dim(1).reshape([b, e])
    }
}
