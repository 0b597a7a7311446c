//! Running the SMC engine for any prior: plain sampling (no events) or FK steering, with an
//! optional per-step progress hook, and the engine's diagnostics in the output's form.

use std::sync::Arc;

use rand::Rng;
use smc_core::{Potential, Prior, Rejuvenator, Schedule, Smc, SmcConfig, SmcOutput};

use super::config::SteerConfig;
use super::error::SteerError;
use super::output::{Diagnostics, StepRecord};

/// Called after every reverse step with `(steps done, steps in total)`; for progress bars.
pub type StepHook = Arc<dyn Fn(usize, usize) + Send + Sync>;

/// A prior that reports each reverse step to a hook and otherwise delegates.
struct Observed<'a, P> {
    inner: &'a P,
    hook: Option<&'a StepHook>,
}

impl<P: Prior> Prior for Observed<'_, P> {
    type State = P::State;
    fn num_steps(&self) -> usize {
        self.inner.num_steps()
    }
    fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<P::State> {
        self.inner.init(n, rng)
    }
    fn step(&self, t: usize, states: &mut [P::State], rng: &mut dyn Rng) {
        self.inner.step(t, states, rng);
        if let Some(h) = self.hook {
            let total = self.inner.num_steps();
            (**h)(total + 1 - t, total);
        }
    }
    fn denoise(&self, t: usize, states: &[P::State], out: &mut Vec<P::State>) {
        self.inner.denoise(t, states, out)
    }
    fn noise_scale(&self, t: usize) -> f64 {
        self.inner.noise_scale(t)
    }
}

/// What to run: `None` = plain sampling of `n` states; `Some` = FK steering under `config`.
pub(crate) fn sample<P, V, R>(
    prior: &P,
    potential: &V,
    n: usize,
    steering: Option<(&SteerConfig, R)>,
    hook: Option<&StepHook>,
    rng: &mut dyn Rng,
) -> Result<(Vec<P::State>, Diagnostics), SteerError>
where
    P: Prior,
    V: Potential<P::State>,
    R: Rejuvenator<P::State>,
{
    let observed = Observed { inner: prior, hook };
    let out = match steering {
        None => {
            let config = SmcConfig::new(n, 1.0, Schedule::never());
            Smc::new(&observed, potential, config).run(rng)?
        }
        Some((c, rejuvenator)) => {
            let mut config = SmcConfig::new(n, c.tau, c.schedule());
            config.scheme = c.resampling;
            Smc::new(&observed, potential, config)
                .with_rejuvenator(rejuvenator)
                .run(rng)?
        }
    };
    let diagnostics = diagnostics(&out);
    Ok((out.particles, diagnostics))
}

/// The engine's per-level diagnostics in the output's form.
pub(crate) fn diagnostics<S>(out: &SmcOutput<S>) -> Diagnostics {
    let mut founders = out.founders();
    founders.sort_unstable();
    founders.dedup();
    Diagnostics {
        steps: out
            .diagnostics
            .iter()
            .map(|d| StepRecord {
                level: d.level,
                event: d.event,
                ess: d.ess,
                resampled: d.resampled,
                unique_ancestors: d.unique_ancestors,
                mean_reward: d.mean_reward,
            })
            .collect(),
        resample_events: out.resample_count(),
        unique_founders: founders.len(),
        log_normalizer: out.log_normalizer,
        refine: None,
    }
}

/// Indices of the `n` largest `scores`, best first; ties keep the earlier index (so the choice
/// is deterministic).
pub(crate) fn top_n(scores: &[f64], n: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..scores.len()).collect();
    idx.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    idx.truncate(n);
    idx
}

/// Ranks by quality (missing last), then reward, then input index; returns the order, best first.
pub(crate) fn rank_order(quality: &[Option<f64>], reward: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..reward.len()).collect();
    let q = |i: usize| quality[i].unwrap_or(f64::NEG_INFINITY);
    idx.sort_by(|&a, &b| {
        q(b).total_cmp(&q(a))
            .then(reward[b].total_cmp(&reward[a]))
            .then(a.cmp(&b))
    });
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_n_and_ranking_are_deterministic() {
        assert_eq!(top_n(&[0.1, 0.5, 0.5, -1.0], 2), vec![1, 2]);
        assert_eq!(top_n(&[0.1], 3), vec![0]);
        let order = rank_order(
            &[Some(0.2), None, Some(0.9), Some(0.2)],
            &[1.0, 5.0, 0.0, 2.0],
        );
        assert_eq!(order, vec![2, 3, 0, 1]);
    }
}
