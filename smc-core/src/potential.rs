//! Rewards and the Feynman–Kac potentials built from them.
//!
//! A [`Potential`] is a batch reward `r(x̂_0)` that need not be differentiable. The engine turns
//! rewards into incremental log-potentials `log G` with a temperature `τ` and one of the
//! [`PotentialForm`]s of FK steering. Whatever the form, the last event applies a correction so
//! that the product of potentials along every particle's ancestry equals `exp(r_last / τ)`: the
//! weighted population then targets `p_θ(x) · exp(r(x̂_0)/τ)` at the last event (paper Eq. 3),
//! which is exact when the last event is at `t = 0`.

use std::fmt;
use std::str::FromStr;

use crate::twist::TwistContext;

/// A batch reward, evaluated on denoised estimates, and optionally a twist of the level.
pub trait Potential<S> {
    /// Writes `r(x)` for every state into `out` (same length as `states`). Higher is better. A
    /// NaN reward is treated by the engine as an infeasible particle (weight zero) and counted in
    /// the diagnostics.
    fn reward(&self, states: &[S], out: &mut [f64]);

    /// The twist `r_t(t, x_t, x̂_0)` at a steering event, in reward units (`ψ_t = exp(r_t/τ)`),
    /// written into `out` (same length as `ctx.states`): what the engine calls at every event.
    ///
    /// The default is the paper's Tweedie twist (Eq. 5), [`Potential::reward`] of `ctx.denoised`.
    /// Override it for a twist that reads the level or the noisy state (a learned `r_φ(x_t, t)`,
    /// a look-ahead, a tempering; see [`crate::twist`]). With a final event at `t = 0` its values
    /// there define the target (Eq. 3), so at level 0 it should agree with `reward`.
    fn reward_at(&self, ctx: &TwistContext<'_, S>, out: &mut [f64]) {
        self.reward(ctx.denoised, out)
    }
}

impl<S, F> Potential<S> for F
where
    F: Fn(&S) -> f64,
{
    fn reward(&self, states: &[S], out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(states) {
            *o = self(s);
        }
    }
}

/// How rewards at successive events become incremental potentials (FK steering's choices).
///
/// `r_t` is the reward at the current event; the running quantities are inherited through the
/// particle's ancestry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PotentialForm {
    /// `G = exp((r_t − r_prev)/τ)` with `r_prev = 0` at the first event (paper Eq. 7). Needs no
    /// final correction: the product telescopes to `exp(r_last/τ)`.
    #[default]
    Difference,
    /// `G = exp(max(r_t, m_prev)/τ)`, the running maximum along the ancestry.
    Max,
    /// `G = exp((r_t + S_prev)/τ)`, the running sum along the ancestry.
    Sum,
    /// `G = exp(r_t/τ)`.
    Immediate,
}

impl PotentialForm {
    /// Every form, for tests that run over all of them.
    pub const ALL: [PotentialForm; 4] = [
        PotentialForm::Difference,
        PotentialForm::Max,
        PotentialForm::Sum,
        PotentialForm::Immediate,
    ];

    /// The form's lower-case name, as accepted by [`FromStr`].
    pub fn name(self) -> &'static str {
        match self {
            PotentialForm::Difference => "difference",
            PotentialForm::Max => "max",
            PotentialForm::Sum => "sum",
            PotentialForm::Immediate => "immediate",
        }
    }

    /// The incremental log-potential at an intermediate event.
    ///
    /// `history` is the particle's inherited record; it is updated in place with `reward`.
    pub fn log_increment(self, reward: f64, history: &mut RewardHistory, temperature: f64) -> f64 {
        let g = match self {
            PotentialForm::Difference => reward - history.last.unwrap_or(0.0),
            PotentialForm::Max => history.max.map_or(reward, |m| m.max(reward)),
            PotentialForm::Sum => reward + history.sum,
            PotentialForm::Immediate => reward,
        } / temperature;
        history.record(reward, g);
        g
    }

    /// The incremental log-potential at the last event: whatever makes the product along the
    /// ancestry equal `exp(r_last/τ)`, i.e. `r_last/τ − Σ previous log G`.
    pub fn log_final(self, reward: f64, history: &mut RewardHistory, temperature: f64) -> f64 {
        let g = reward / temperature - history.log_potential;
        history.record(reward, g);
        g
    }
}

impl fmt::Display for PotentialForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error of parsing an unknown potential form.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown potential form `{0}` (expected one of difference, max, sum, immediate)")]
pub struct UnknownPotentialForm(pub String);

impl FromStr for PotentialForm {
    type Err = UnknownPotentialForm;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        PotentialForm::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownPotentialForm(s.to_owned()))
    }
}

/// What a particle remembers of the rewards along its ancestry; copied to offspring on resampling.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardHistory {
    /// Reward at the most recent event, if any.
    pub last: Option<f64>,
    /// Largest reward so far, if any.
    pub max: Option<f64>,
    /// Sum of rewards so far.
    pub sum: f64,
    /// Sum of the incremental log-potentials applied so far.
    pub log_potential: f64,
}

impl RewardHistory {
    fn record(&mut self, reward: f64, log_g: f64) {
        self.last = Some(reward);
        self.max = Some(self.max.map_or(reward, |m| m.max(reward)));
        self.sum += reward;
        self.log_potential += log_g;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_telescopes_to_the_last_reward() {
        let rewards = [0.3, -1.2, 0.8, 0.1];
        let tau = 0.5;
        for form in PotentialForm::ALL {
            let mut h = RewardHistory::default();
            let mut total = 0.0;
            for &r in &rewards[..3] {
                total += form.log_increment(r, &mut h, tau);
            }
            total += form.log_final(rewards[3], &mut h, tau);
            assert!((total - rewards[3] / tau).abs() < 1e-12, "{form}: {total}");
            assert!((h.log_potential - total).abs() < 1e-12);
        }
    }

    #[test]
    fn difference_is_the_papers_eq_7() {
        let mut h = RewardHistory::default();
        assert_eq!(
            PotentialForm::Difference.log_increment(0.4, &mut h, 2.0),
            0.2
        );
        assert!((PotentialForm::Difference.log_increment(1.0, &mut h, 2.0) - 0.3).abs() < 1e-15);
        // The final correction for the difference form is the same increment.
        let mut g = h;
        let inc = PotentialForm::Difference.log_increment(0.5, &mut h, 2.0);
        let fin = PotentialForm::Difference.log_final(0.5, &mut g, 2.0);
        assert!((inc - fin).abs() < 1e-15);
    }

    #[test]
    fn max_sum_and_immediate_increments() {
        let mut h = RewardHistory::default();
        PotentialForm::Max.log_increment(2.0, &mut h, 1.0);
        assert_eq!(PotentialForm::Max.log_increment(1.0, &mut h, 1.0), 2.0);
        let mut h = RewardHistory::default();
        PotentialForm::Sum.log_increment(2.0, &mut h, 1.0);
        assert_eq!(PotentialForm::Sum.log_increment(1.0, &mut h, 1.0), 3.0);
        let mut h = RewardHistory::default();
        PotentialForm::Immediate.log_increment(2.0, &mut h, 1.0);
        assert_eq!(
            PotentialForm::Immediate.log_increment(1.0, &mut h, 1.0),
            1.0
        );
    }

    #[test]
    fn closures_are_potentials() {
        let r = |x: &f64| -x * x;
        let mut out = [0.0; 2];
        r.reward(&[1.0, 2.0], &mut out);
        assert_eq!(out, [-1.0, -4.0]);
    }
}
