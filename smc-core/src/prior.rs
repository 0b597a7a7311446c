//! The frozen diffusion model being steered.

use rand::Rng;

/// A frozen reverse diffusion over a population of states.
///
/// Time runs down: the initial draw is at level `T = num_steps()`, and [`Prior::step`] at level
/// `t` moves every state from `x_t` to a draw of `x_{t-1}`, so that after `T` steps the states are
/// clean samples `x_0`. The engine only ever calls the methods for whole populations, so a neural
/// prior can batch its network evaluations.
///
/// Between calls the engine may reorder, duplicate and move states (resampling and
/// rejuvenation), so a prior must not rely on state it cached from an earlier call.
pub trait Prior {
    /// One state of the diffusion (a vector, a pose, a pose pair, …).
    type State: Clone + Send + Sync;

    /// Number of reverse steps `T`.
    fn num_steps(&self) -> usize;

    /// Draws `n` states from the initial distribution at level `T`.
    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<Self::State>;

    /// One reverse step from level `t` to `t − 1` for the whole population, in place.
    fn step(&self, t: usize, states: &mut [Self::State], rng: &mut dyn Rng);

    /// The denoised (Tweedie) estimate `x̂_0(x_t)` of every state at level `t`, written into `out`
    /// (cleared first). At `t = 0` it is the identity.
    fn denoise(&self, t: usize, states: &[Self::State], out: &mut Vec<Self::State>);

    /// The noise scale `σ_t` at level `t`, used to size rejuvenation moves (paper Eq. 9).
    fn noise_scale(&self, t: usize) -> f64;
}

/// A borrowed prior is a prior: wrappers (an observed or guided prior) can hold `&P` and leave
/// the caller owning the network.
impl<P: Prior + ?Sized> Prior for &P {
    type State = P::State;

    fn num_steps(&self) -> usize {
        (**self).num_steps()
    }

    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<Self::State> {
        (**self).init(n, rng)
    }

    fn step(&self, t: usize, states: &mut [Self::State], rng: &mut dyn Rng) {
        (**self).step(t, states, rng)
    }

    fn denoise(&self, t: usize, states: &[Self::State], out: &mut Vec<Self::State>) {
        (**self).denoise(t, states, out)
    }

    fn noise_scale(&self, t: usize) -> f64 {
        (**self).noise_scale(t)
    }
}
