//! When the engine reweights and when it resamples.
//!
//! Levels are the diffusion levels reached *after* a reverse step: with `T` steps the engine visits
//! levels `T − 1, …, 1, 0`, and an event at level `t` scores `x̂_0(x_t)`. Level 0 is the clean
//! sample, where the reward is exact.

use std::collections::BTreeSet;

/// A set of levels.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Levels {
    /// No level.
    #[default]
    None,
    /// Every level `T − 1, …, 0`.
    All,
    /// The listed levels.
    Only(BTreeSet<usize>),
}

impl Levels {
    /// The listed levels.
    pub fn only(levels: impl IntoIterator<Item = usize>) -> Self {
        Levels::Only(levels.into_iter().collect())
    }

    /// Whether `level` belongs to the set.
    pub fn contains(&self, level: usize) -> bool {
        match self {
            Levels::None => false,
            Levels::All => true,
            Levels::Only(set) => set.contains(&level),
        }
    }

    /// The largest listed level, if the set is an explicit list.
    pub fn max_listed(&self) -> Option<usize> {
        match self {
            Levels::Only(set) => set.last().copied(),
            _ => None,
        }
    }
}

/// The reweighting and resampling schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Levels at which rewards are evaluated and weights updated (steering events).
    pub events: Levels,
    /// Events at which the population is always resampled.
    pub resample_at: Levels,
    /// At any other event, resample when `ESS / N` falls below this threshold (in `(0, 1]`).
    pub ess_threshold: Option<f64>,
    /// Add an event at level 0 on the exact reward, and make it the last one.
    pub final_event: bool,
    /// Resample at the final event too, so the output is an unweighted population.
    pub resample_final: bool,
}

impl Schedule {
    /// Plain sampling: no event at all.
    pub fn never() -> Self {
        Schedule {
            events: Levels::None,
            resample_at: Levels::None,
            ess_threshold: None,
            final_event: false,
            resample_final: false,
        }
    }

    /// The paper's intermittent schedule `𝒯_s`: reweight and resample at the listed levels, then a
    /// final exact event at level 0 followed by resampling.
    pub fn intermittent(levels: impl IntoIterator<Item = usize>) -> Self {
        let set: BTreeSet<usize> = levels.into_iter().collect();
        Schedule {
            events: Levels::Only(set.clone()),
            resample_at: Levels::Only(set),
            ess_threshold: None,
            final_event: true,
            resample_final: true,
        }
    }

    /// Reweight at every level and resample when `ESS / N < threshold`.
    pub fn ess_triggered(threshold: f64) -> Self {
        Schedule {
            events: Levels::All,
            resample_at: Levels::None,
            ess_threshold: Some(threshold),
            final_event: true,
            resample_final: true,
        }
    }

    /// Reweight at every level, always resample at the listed levels and elsewhere when
    /// `ESS / N < threshold`.
    pub fn intermittent_and_ess(levels: impl IntoIterator<Item = usize>, threshold: f64) -> Self {
        Schedule {
            resample_at: Levels::only(levels),
            ..Schedule::ess_triggered(threshold)
        }
    }

    /// Leave the final population weighted instead of resampling it.
    pub fn weighted_output(self) -> Self {
        Schedule {
            resample_final: false,
            ..self
        }
    }

    /// Whether level `t` is a steering event.
    pub fn is_event(&self, t: usize) -> bool {
        self.events.contains(t) || (self.final_event && t == 0)
    }

    /// The last (lowest) event level, if there is any event.
    pub fn last_event(&self, num_steps: usize) -> Option<usize> {
        (0..num_steps).find(|&t| self.is_event(t))
    }

    /// Whether to resample at the event at level `t`, given the ESS ratio after reweighting.
    pub fn should_resample(&self, t: usize, is_last: bool, ess_ratio: f64) -> bool {
        if is_last {
            return self.resample_final;
        }
        self.resample_at.contains(t) || self.ess_threshold.is_some_and(|thr| ess_ratio < thr)
    }
}
