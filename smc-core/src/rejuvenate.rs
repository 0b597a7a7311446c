//! Moves applied to the population after resampling.
//!
//! Resampling with replacement leaves duplicates; a rejuvenation move spreads them out. The
//! paper's move (Eq. 9) perturbs each duplicate in its tangent space by `γ σ_t ε`. Such a move is
//! not invariant for the target, so it trades a little bias for diversity; a move that is (an MCMC
//! kernel) or a local refinement are other implementations of the same trait.

use rand::Rng;

use crate::manifold::Manifold;

/// What a move is told about the event it follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveContext {
    /// The level of the event.
    pub level: usize,
    /// The prior's noise scale `σ_t` at that level.
    pub noise_scale: f64,
    /// Whether this is the last event of the run.
    pub is_last: bool,
}

/// A move applied to the population right after it was resampled.
pub trait Rejuvenator<S> {
    /// Moves `states` in place. `duplicate[i]` is true when particle `i` is a second or later
    /// offspring of its ancestor (the first offspring keeps the ancestor's state).
    fn rejuvenate(
        &self,
        ctx: &MoveContext,
        states: &mut [S],
        duplicate: &[bool],
        rng: &mut dyn Rng,
    );
}

/// Leaves every particle where it is.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoRejuvenation;

impl<S> Rejuvenator<S> for NoRejuvenation {
    fn rejuvenate(&self, _: &MoveContext, _: &mut [S], _: &[bool], _: &mut dyn Rng) {}
}

/// The paper's tangent-space perturbation of duplicates: `x ← x ⊕ (γ σ_t ε)`, `ε ~ N(0, I)`.
#[derive(Debug, Clone, Copy)]
pub struct TangentPerturbation<M> {
    /// The space the states live in.
    pub manifold: M,
    /// Perturbation size relative to the noise scale (`γ`).
    pub gamma: f64,
}

impl<M: Manifold> Rejuvenator<M::Point> for TangentPerturbation<M> {
    fn rejuvenate(
        &self,
        ctx: &MoveContext,
        states: &mut [M::Point],
        duplicate: &[bool],
        rng: &mut dyn Rng,
    ) {
        let std = self.gamma * ctx.noise_scale;
        if std <= 0.0 || !std.is_finite() {
            return;
        }
        for (x, _) in states.iter_mut().zip(duplicate).filter(|(_, d)| **d) {
            *x = self.manifold.perturb(x, std, rng);
        }
    }
}
