//! Guided proposals: a reverse step other than the prior's, with its importance correction.
//!
//! By default every particle moves by the frozen prior's own kernel `p_θ(x_{t−1} | x_t)` (Eq. 6),
//! so the incremental weight at an event is the potential alone (Eqs. 7–8). A [`Proposal`]
//! replaces [`Prior::step`](crate::Prior::step) for the whole population by another kernel `q`
//! (gradient guidance, a learned proposal, a Langevin correction, …) and reports, per particle,
//!
//! `log p_θ(x_{t−1} | x_t) − log q(x_{t−1} | x_t)`,
//!
//! which the engine adds to the log-weights at every level, before the event's potentials. The
//! product of these ratios along a path turns the proposal's path density back into the prior's,
//! so the weighted population still targets `p_θ(x_0) · exp(r(x_0)/τ)` (Eq. 3) and `Ẑ` stays
//! an unbiased estimate of `Z`: gradient guidance combined with FK steering remains a correct
//! importance sampler, and the better `q` matches the tilted kernel, the less the weights spread.
//!
//! Install one with [`Smc::with_proposal`](crate::Smc::with_proposal). Without one the engine
//! calls the prior's step and its output is unchanged, bit for bit.

use rand::Rng;

/// A reverse step `x_t → x_{t−1}` drawn from a proposal `q` instead of the prior, with its log
/// density ratio to the prior's kernel.
pub trait Proposal<S> {
    /// Moves every state from level `t` to `t − 1` by a draw from `q(· | x_t)`, in place, and
    /// writes `log p_θ(x_{t−1} | x_t) − log q(x_{t−1} | x_t)` for each particle into `log_ratio`
    /// (same length as `states`). A NaN or `−∞` ratio gives that particle weight zero.
    ///
    /// `t` runs from `T` down to `1`, as for [`Prior::step`](crate::Prior::step). Between calls
    /// the engine may reorder and duplicate states (resampling), as it does for a prior.
    fn propose(&self, t: usize, states: &mut [S], log_ratio: &mut [f64], rng: &mut dyn Rng);
}

/// `log N(x; mean, std²)`, for the log ratios of Gaussian proposals:
/// `log_ratio = gaussian_log_density(x, μ_p, σ_p) − gaussian_log_density(x, μ_q, σ_q)`.
pub fn gaussian_log_density(x: f64, mean: f64, std: f64) -> f64 {
    let z = (x - mean) / std;
    -0.5 * z * z - std.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
}
