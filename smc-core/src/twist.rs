//! Twists: rewards that may read the level `t` and the noisy state `x_t`, not only `x̂_0`.
//!
//! The paper's twist (Eq. 5) is `ψ_t(x_t) ≈ exp(r(x̂_0(x_t))/τ)`: a reward of the Tweedie
//! estimate alone, which is what [`Potential::reward`] computes. Learned or look-ahead twists,
//! such as FK steering's `r_φ(x_t, t)` or a reward tempered by the level, need `t` and `x_t` as
//! well. At every event the engine calls [`Potential::reward_at`] with a [`TwistContext`] holding
//! `(t, x_t, x̂_0)`; its default is `reward(x̂_0)`, so every existing potential keeps its meaning,
//! and a twist overrides it. The values `r_t` become incremental potentials exactly as rewards do
//! (the [`PotentialForm`](crate::PotentialForm)s of Eq. 7, normalised as in Eq. 8), so that
//! `ψ_t = exp(r_t/τ)`.
//!
//! The twist is a provided method of [`Potential`] rather than a trait of its own so that any
//! type, generic or not, can be a twist: a blanket impl "every potential is a twist" would forbid
//! generic twist types by coherence. `reward` stays the reward of clean samples (what a twist
//! should agree with at `t = 0`); [`Tempered`] is an example.
//!
//! **What the target is.** The final correction makes the potentials along every ancestry
//! multiply to `exp(r_last/τ)`, where `r_last` is the twist's value at the last event. With the
//! last event at `t = 0` (the default schedules) the weighted population therefore targets
//! `p_θ(x_0) · exp(r_0(x_0)/τ)` (Eq. 3) with `r_0` the twist at level 0, whatever it does at the
//! earlier levels: a twist that agrees with the reward at `t = 0` changes only the variance.

use crate::potential::Potential;

/// What a twist ([`Potential::reward_at`]) is shown at one steering event.
#[derive(Debug)]
pub struct TwistContext<'a, S> {
    /// The level `t` of the event (`0` is the clean sample).
    pub level: usize,
    /// The prior's number of steps `T`.
    pub num_steps: usize,
    /// Whether this is the run's last event, whose values define the target (Eq. 3).
    pub is_last: bool,
    /// The particles `x_t`.
    pub states: &'a [S],
    /// Their denoised (Tweedie) estimates `x̂_0(x_t)`, in the same order; at `t = 0` these equal
    /// `states`.
    pub denoised: &'a [S],
}

impl<S> Clone for TwistContext<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for TwistContext<'_, S> {}

impl<S> TwistContext<'_, S> {
    /// `t / T`, the fraction of the diffusion still ahead of the clean sample (1 at the initial
    /// noise, 0 at `x_0`).
    pub fn noise_fraction(&self) -> f64 {
        self.level as f64 / self.num_steps as f64
    }
}

/// The reward `r(x̂_0)` of a potential scaled by `1 − t/T`: zero at the initial noise, the full
/// reward at `x_0`. A level-dependent twist that keeps early, unreliable Tweedie estimates from
/// steering hard, and whose target (final event at `t = 0`) is still the exact tilt of Eq. 3.
#[derive(Debug, Clone, Copy)]
pub struct Tempered<V>(pub V);

impl<S, V: Potential<S>> Potential<S> for Tempered<V> {
    /// The reward of clean samples, unscaled.
    fn reward(&self, states: &[S], out: &mut [f64]) {
        self.0.reward(states, out)
    }

    fn reward_at(&self, ctx: &TwistContext<'_, S>, out: &mut [f64]) {
        self.0.reward_at(ctx, out);
        let scale = 1.0 - ctx.noise_fraction();
        out.iter_mut().for_each(|r| *r *= scale);
    }
}
