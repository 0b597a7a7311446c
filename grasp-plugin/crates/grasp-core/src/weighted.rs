//! One draw from a discrete distribution given by unnormalised weights, shared by the modules
//! that need it (surface sampling of box faces, training levels of the ε-network).

use rand::{Rng, RngExt};

/// An index `i` drawn with probability `weights[i] / total`, where `total` is the weights'
/// sum and positive (callers check it). Rounding can leave the draw just past the last
/// positive weight; that index is returned then, never one of weight 0.
pub fn draw_index<R: Rng + ?Sized>(weights: &[f64], total: f64, rng: &mut R) -> usize {
    let mut u = rng.random_range(0.0..total);
    for (i, &w) in weights.iter().enumerate() {
        if u < w {
            return i;
        }
        u -= w;
    }
    weights
        .iter()
        .rposition(|&w| w > 0.0)
        .unwrap_or(weights.len() - 1)
}
