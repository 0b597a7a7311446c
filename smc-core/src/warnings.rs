//! Warnings about a finished run, read off its diagnostics.
//!
//! **Early ESS collapse.** At an early steering event (`t > T/2`) the Tweedie estimate `x̂_0(x_t)`
//! is still a blurred average of the modes the particle may end in, so the twist of Eq. 5 is far
//! from the optimal twist of Eq. 4. A sharp tilt (small `τ`) there puts nearly all the weight on a
//! few particles (Eq. 8), resampling keeps only their descendants, and the later, accurate events
//! can reweigh those descendants but cannot bring back a mode that lost every particle. The final
//! correction keeps the sampler consistent, but in practice the mode masses of the output are set
//! by the handful of early survivors: a bias that does not shrink over the `N` a run can afford.
//! The remedies are a milder `τ` at early events (a twist that tempers by the level, such as
//! [`crate::Tempered`]), later first events, or an ESS-triggered schedule.
//!
//! The engine flags an event as such a collapse when its ESS after reweighting falls below
//! [`EARLY_ESS_COLLAPSE_FRACTION`] `· N` (5 %, i.e. fewer than one effective particle in
//! twenty) at a level `t > T/2`. Later collapses are not flagged: near `t = 0` the estimate is
//! close to exact and a sharp tilt is what the target asks for.

use std::fmt;

use crate::engine::{SmcOutput, StepDiagnostics};

/// The ESS fraction below which an early event counts as a collapse: 5 % of `N`.
pub const EARLY_ESS_COLLAPSE_FRACTION: f64 = 0.05;

/// Something in a run's diagnostics worth a look before trusting its output.
#[derive(Debug, Clone, PartialEq)]
pub enum SmcWarning {
    /// At an early event (`level > T/2`) the ESS fell below
    /// [`EARLY_ESS_COLLAPSE_FRACTION`] of `N` (see the [module docs](self)).
    EarlyEssCollapse {
        /// The level of the event.
        level: usize,
        /// The prior's `T`.
        num_steps: usize,
        /// The ESS after the event's reweighting.
        ess: f64,
        /// The number of particles `N`.
        n_particles: usize,
    },
}

impl fmt::Display for SmcWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SmcWarning::EarlyEssCollapse {
                level,
                num_steps,
                ess,
                n_particles,
            } => write!(
                f,
                "ESS collapsed to {ess:.1} of {n_particles} particles at level {level} of \
                 {num_steps} (below {:.0} % at t > T/2): the output's mode masses may be biased; \
                 try a larger temperature or a later first event",
                100.0 * EARLY_ESS_COLLAPSE_FRACTION
            ),
        }
    }
}

impl StepDiagnostics {
    /// Whether this level is an early ESS collapse in a run of `n_particles` particles over
    /// `num_steps` levels: a steering event at `t > T/2` whose ESS is below
    /// [`EARLY_ESS_COLLAPSE_FRACTION`]` · N`.
    pub fn is_early_ess_collapse(&self, n_particles: usize, num_steps: usize) -> bool {
        self.event
            && 2 * self.level > num_steps
            && self.ess < EARLY_ESS_COLLAPSE_FRACTION * n_particles as f64
    }
}

impl<S> SmcOutput<S> {
    /// Every warning about this run, in level order (empty for a healthy run).
    pub fn warnings(&self) -> Vec<SmcWarning> {
        // One diagnostics entry per level, so T is their count.
        let (n, num_steps) = (self.particles.len(), self.diagnostics.len());
        self.diagnostics
            .iter()
            .filter(|d| d.is_early_ess_collapse(n, num_steps))
            .map(|d| SmcWarning::EarlyEssCollapse {
                level: d.level,
                num_steps,
                ess: d.ess,
                n_particles: n,
            })
            .collect()
    }
}
