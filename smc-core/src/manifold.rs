//! The geometry the engine needs to perturb particles, and nothing more.
//!
//! Conventions, stated once for every implementation in the workspace:
//!
//! * **Right-plus.** `retract(x, v) = x ⊕ v = x · Exp(v)` for Lie groups, `x + v` for vector
//!   spaces, and `local(x, y) = y ⊖ x = Log(x⁻¹ · y)`, so `retract(x, local(x, y)) == y`.
//!   The tangent vector lives in the body (local) frame of `x`.
//! * **Tangent order [translation, rotation].** For SE(3) and the R³×SO(3) chart the first three
//!   tangent coordinates are translational and the last three rotational, as in the paper's
//!   se(3) vectors. Products concatenate their factors' tangents in order.
//! * Tangent vectors are plain `f64` slices of length [`Manifold::tangent_dim`].

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// The largest tangent dimension [`Manifold::perturb`] handles without a heap allocation.
const STACK_TANGENT: usize = 32;

/// A smooth space whose points the engine can move along tangent directions.
///
/// Implementations are small value types describing the *space* (for example a dimension or a pair
/// of factor spaces); the points are the associated [`Manifold::Point`] type.
pub trait Manifold: Send + Sync {
    /// A point of the space.
    type Point: Clone + Send + Sync + std::fmt::Debug;

    /// Dimension of the tangent space (6 for SE(3), 12 for SE(3)×SE(3)).
    fn tangent_dim(&self) -> usize;

    /// `x ⊕ v`: move from `x` along the tangent vector `v` (length `tangent_dim`).
    fn retract(&self, x: &Self::Point, v: &[f64]) -> Self::Point;

    /// `y ⊖ x`: the tangent vector at `x` that `retract` maps to `y`, written into `out`
    /// (length `tangent_dim`).
    fn local(&self, x: &Self::Point, y: &Self::Point, out: &mut [f64]);

    /// `x ⊕ (std · ε)` with `ε ~ N(0, I)` in the tangent space at `x`: the paper's rejuvenation
    /// move, Eq. (9), when `std = γ σ_t`.
    fn perturb(&self, x: &Self::Point, std: f64, rng: &mut dyn Rng) -> Self::Point {
        let dim = self.tangent_dim();
        let mut fill = |v: &mut [f64]| {
            for vi in v.iter_mut() {
                let z: f64 = StandardNormal.sample(&mut *rng);
                *vi = std * z;
            }
        };
        if dim <= STACK_TANGENT {
            let mut buf = [0.0; STACK_TANGENT];
            fill(&mut buf[..dim]);
            self.retract(x, &buf[..dim])
        } else {
            let mut buf = vec![0.0; dim];
            fill(&mut buf);
            self.retract(x, &buf)
        }
    }
}
