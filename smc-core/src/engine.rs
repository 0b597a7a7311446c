//! The twisted-SMC loop.
//!
//! The model (a [`Prior`] and a [`Potential`]) is kept apart from the algorithm: the engine owns
//! the loop, the weights, the resampling and the bookkeeping, and calls the model only for whole
//! populations. One run:
//!
//! 1. draw `N` states at level `T`;
//! 2. for each level `t = T − 1, …, 0`: take one prior reverse step to `x_t` (or a
//!    [`Proposal`]'s step, whose log density ratio to the prior's kernel is added to the
//!    log-weights); at a steering event, score the particles with [`Potential::reward_at`] (the
//!    reward of `x̂_0`, or a twist of `t`, `x_t` and `x̂_0`), multiply each weight by its
//!    incremental potential (paper Eqs. 5, 7 and 8), accumulate the normalising-constant
//!    estimate, and resample (then rejuvenate duplicates) when the schedule says so;
//! 3. return the particles, their weights, the rewards of the last event, the genealogy and
//!    per-level diagnostics.
//!
//! Buffers are allocated once per run and reused; nothing in the loop allocates per particle.
//! [`SmcOutput::warnings`] flags runs whose weights collapsed early ([`crate::warnings`]).

use rand::Rng;

use crate::potential::{Potential, PotentialForm, RewardHistory};
use crate::prior::Prior;
use crate::proposal::Proposal;
use crate::rejuvenate::{MoveContext, NoRejuvenation, Rejuvenator};
use crate::resample::{Resampler, Scheme};
use crate::schedule::Schedule;
use crate::twist::TwistContext;
use crate::weights::LogWeights;

/// Everything that configures a run, apart from the model.
#[derive(Debug, Clone, PartialEq)]
pub struct SmcConfig {
    /// Number of particles `N`.
    pub n_particles: usize,
    /// Temperature `τ` of the tilt `exp(r/τ)`.
    pub temperature: f64,
    /// How rewards become potentials.
    pub potential: PotentialForm,
    /// When to reweight and resample.
    pub schedule: Schedule,
    /// The resampling scheme (overridable by [`Smc::with_resampler`]).
    pub scheme: Scheme,
}

impl SmcConfig {
    /// `n` particles, `τ = temperature`, the difference potential, systematic resampling and the
    /// given schedule.
    pub fn new(n_particles: usize, temperature: f64, schedule: Schedule) -> Self {
        SmcConfig {
            n_particles,
            temperature,
            potential: PotentialForm::Difference,
            schedule,
            scheme: Scheme::Systematic,
        }
    }
}

/// Why a run could not start or went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SmcError {
    /// `n_particles` was 0.
    #[error("n_particles must be at least 1, got 0")]
    NoParticles,
    /// The temperature was not a positive finite number.
    #[error("temperature must be positive and finite, got {0}")]
    BadTemperature(f64),
    /// The ESS threshold was outside `(0, 1]`.
    #[error("schedule.ess_threshold must lie in (0, 1], got {0}")]
    BadEssThreshold(f64),
    /// A listed level does not exist for this prior.
    #[error("schedule lists level {level}, but the prior only has levels 0..{num_steps}")]
    LevelOutOfRange {
        /// The offending level.
        level: usize,
        /// The prior's `T`.
        num_steps: usize,
    },
    /// The prior has no steps.
    #[error("the prior has 0 steps")]
    NoSteps,
    /// The prior or the potential returned a population of the wrong size.
    #[error("{what} returned {got} values for {expected} particles")]
    WrongLength {
        /// Which call.
        what: &'static str,
        /// What came back.
        got: usize,
        /// What was expected.
        expected: usize,
    },
}

/// One resampling event of the genealogy.
#[derive(Debug, Clone, PartialEq)]
pub struct ResampleEvent {
    /// The level at which it happened.
    pub level: usize,
    /// `ancestors[i]` is the index, in the population before resampling, of particle `i`'s parent.
    pub ancestors: Vec<usize>,
}

/// What happened at one level.
#[derive(Debug, Clone, PartialEq)]
pub struct StepDiagnostics {
    /// The level reached by this step.
    pub level: usize,
    /// Whether this level was a steering event.
    pub event: bool,
    /// ESS of the weights after this level's reweighting (before any resampling).
    pub ess: f64,
    /// Whether the population was resampled here.
    pub resampled: bool,
    /// Distinct ancestors among the offspring when resampled, else `N`.
    pub unique_ancestors: usize,
    /// Running estimate of `log Z`, the log normalising constant of the tilt.
    pub log_normalizer: f64,
    /// Mean reward over the population at this event, if it was one (`None` when all were NaN).
    pub mean_reward: Option<f64>,
    /// Rewards that came back NaN here (each particle was given weight zero).
    pub nan_rewards: usize,
    /// Whether every weight was zero and uniform weights were used instead.
    pub fell_back_to_uniform: bool,
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct SmcOutput<S> {
    /// The final particles `x_0`.
    pub particles: Vec<S>,
    /// Their normalised log-weights (uniform if the run ended with resampling).
    pub log_weights: LogWeights,
    /// Each particle's reward at the last event, or `None` if the run had no event.
    pub rewards: Option<Vec<f64>>,
    /// Every resampling event, in order.
    pub genealogy: Vec<ResampleEvent>,
    /// One entry per level, from `T − 1` down to `0`.
    pub diagnostics: Vec<StepDiagnostics>,
    /// Estimate of `log Z = log E_prior[exp(r_last/τ)]`; 0 with no event and no proposal (with
    /// a proposal but no event it estimates `log 1`).
    pub log_normalizer: f64,
}

impl<S> SmcOutput<S> {
    /// Number of resampling events.
    pub fn resample_count(&self) -> usize {
        self.genealogy.len()
    }

    /// For every final particle, the index of its ancestor in the initial population.
    pub fn founders(&self) -> Vec<usize> {
        let mut lineage: Vec<usize> = (0..self.particles.len()).collect();
        for event in self.genealogy.iter().rev() {
            for l in lineage.iter_mut() {
                *l = event.ancestors[*l];
            }
        }
        lineage
    }
}

/// A steering run: a prior, a reward, a configuration, and optionally a resampler, a move and a
/// guided proposal.
pub struct Smc<'a, P: Prior, V> {
    prior: &'a P,
    potential: &'a V,
    config: SmcConfig,
    resampler: Box<dyn Resampler + 'a>,
    rejuvenator: Box<dyn Rejuvenator<P::State> + 'a>,
    proposal: Option<Box<dyn Proposal<P::State> + 'a>>,
}

impl<'a, P: Prior, V: Potential<P::State>> Smc<'a, P, V> {
    /// A run of `prior` steered by `potential` under `config`, with the configured resampling
    /// scheme, no rejuvenation and the prior's own reverse step.
    ///
    /// At each event the engine calls [`Potential::reward_at`]: the reward of `x̂_0` unless the
    /// potential overrides it with a twist that also reads `t` and `x_t` ([`crate::twist`]).
    pub fn new(prior: &'a P, potential: &'a V, config: SmcConfig) -> Self {
        let resampler = Box::new(config.scheme);
        Smc {
            prior,
            potential,
            config,
            resampler,
            rejuvenator: Box::new(NoRejuvenation),
            proposal: None,
        }
    }

    /// Moves particles with `proposal` instead of [`Prior::step`], adding its log density ratio
    /// `log p_θ(x_{t−1} | x_t) − log q(x_{t−1} | x_t)` to the log-weights at every level, so that
    /// the target stays the tilt of Eq. 3 ([`crate::proposal`]). The prior still supplies the
    /// initial draw, the denoiser and the noise scale.
    pub fn with_proposal(mut self, proposal: impl Proposal<P::State> + 'a) -> Self {
        self.proposal = Some(Box::new(proposal));
        self
    }

    /// Uses `resampler` instead of the configured scheme.
    pub fn with_resampler(mut self, resampler: impl Resampler + 'a) -> Self {
        self.resampler = Box::new(resampler);
        self
    }

    /// Applies `rejuvenator` after every resampling.
    pub fn with_rejuvenator(mut self, rejuvenator: impl Rejuvenator<P::State> + 'a) -> Self {
        self.rejuvenator = Box::new(rejuvenator);
        self
    }

    /// The configuration.
    pub fn config(&self) -> &SmcConfig {
        &self.config
    }

    fn validate(&self) -> Result<(), SmcError> {
        let c = &self.config;
        let num_steps = self.prior.num_steps();
        if c.n_particles == 0 {
            return Err(SmcError::NoParticles);
        }
        if !(c.temperature.is_finite() && c.temperature > 0.0) {
            return Err(SmcError::BadTemperature(c.temperature));
        }
        if let Some(thr) = c.schedule.ess_threshold
            && !(thr > 0.0 && thr <= 1.0)
        {
            return Err(SmcError::BadEssThreshold(thr));
        }
        if num_steps == 0 {
            return Err(SmcError::NoSteps);
        }
        for levels in [&c.schedule.events, &c.schedule.resample_at] {
            if let Some(level) = levels.max_listed().filter(|&l| l >= num_steps) {
                return Err(SmcError::LevelOutOfRange { level, num_steps });
            }
        }
        Ok(())
    }

    /// Runs the sampler with the explicitly seeded `rng`; the same seed gives the same output.
    pub fn run(&self, rng: &mut dyn Rng) -> Result<SmcOutput<P::State>, SmcError> {
        self.validate()?;
        let n = self.config.n_particles;
        let tau = self.config.temperature;
        let form = self.config.potential;
        let schedule = &self.config.schedule;
        let num_steps = self.prior.num_steps();
        let last_event = schedule.last_event(num_steps);

        let mut states = self.prior.init(n, rng);
        check_len("Prior::init", states.len(), n)?;
        let mut histories = vec![RewardHistory::default(); n];
        let mut weights = LogWeights::uniform(n);
        let mut spare_weights = LogWeights::uniform(n);
        let mut log_z = 0.0;

        // Work buffers, reused at every level.
        let mut denoised: Vec<P::State> = Vec::with_capacity(n);
        let mut rewards = vec![0.0; n];
        let mut log_target = vec![0.0; n];
        let mut ancestors: Vec<usize> = Vec::with_capacity(n);
        let mut reordered_states: Vec<P::State> = Vec::with_capacity(n);
        let mut reordered_histories: Vec<RewardHistory> = Vec::with_capacity(n);
        let mut reordered_rewards: Vec<f64> = Vec::with_capacity(n);
        let mut seen = vec![false; n];
        let mut duplicate = vec![false; n];
        // Log density ratios of the proposal's step; empty (never read) without a proposal.
        let mut log_ratio = vec![0.0; if self.proposal.is_some() { n } else { 0 }];

        let mut genealogy = Vec::new();
        let mut diagnostics = Vec::with_capacity(num_steps);
        let mut scored = false;

        for t in (0..num_steps).rev() {
            let stepper = match &self.proposal {
                None => {
                    self.prior.step(t + 1, &mut states, rng);
                    "Prior::step"
                }
                Some(q) => {
                    q.propose(t + 1, &mut states, &mut log_ratio, rng);
                    "Proposal::propose"
                }
            };
            check_len(stepper, states.len(), n)?;
            let mut diag = StepDiagnostics {
                level: t,
                event: false,
                ess: weights.ess(),
                resampled: false,
                unique_ancestors: n,
                log_normalizer: log_z,
                mean_reward: None,
                nan_rewards: 0,
                fell_back_to_uniform: false,
            };
            if !schedule.is_event(t) {
                if self.proposal.is_some() {
                    // Only the proposal's correction: W_i ← W_i · p/q, normalised.
                    for ((l, w), r) in log_target
                        .iter_mut()
                        .zip(weights.log_normalized())
                        .zip(&log_ratio)
                    {
                        *l = w + r;
                    }
                    let updated = LogWeights::from_log_unnormalized_in(&log_target, spare_weights);
                    spare_weights = std::mem::replace(&mut weights, updated);
                    log_z += weights.log_sum();
                    diag.ess = weights.ess();
                    diag.log_normalizer = log_z;
                    diag.fell_back_to_uniform = weights.fell_back_to_uniform();
                }
                diagnostics.push(diag);
                continue;
            }
            let is_last = Some(t) == last_event;
            self.prior.denoise(t, &states, &mut denoised);
            check_len("Prior::denoise", denoised.len(), n)?;
            let ctx = TwistContext {
                level: t,
                num_steps,
                is_last,
                states: &states,
                denoised: &denoised,
            };
            self.potential.reward_at(&ctx, &mut rewards);
            scored = true;

            let (mut reward_sum, mut finite) = (0.0, 0usize);
            for i in 0..n {
                let r = rewards[i];
                let log_g = if r.is_nan() {
                    diag.nan_rewards += 1;
                    f64::NEG_INFINITY
                } else {
                    reward_sum += r;
                    finite += 1;
                    if is_last {
                        form.log_final(r, &mut histories[i], tau)
                    } else {
                        form.log_increment(r, &mut histories[i], tau)
                    }
                };
                log_target[i] = weights.log_normalized()[i] + log_g;
            }
            if self.proposal.is_some() {
                for (l, r) in log_target.iter_mut().zip(&log_ratio) {
                    *l += r;
                }
            }
            let updated = LogWeights::from_log_unnormalized_in(&log_target, spare_weights);
            spare_weights = std::mem::replace(&mut weights, updated);
            // The previous weights were normalised, so log Σ W_prev·G is this event's factor of Ẑ.
            log_z += weights.log_sum();
            diag.event = true;
            diag.ess = weights.ess();
            diag.log_normalizer = log_z;
            diag.mean_reward = (finite > 0).then(|| reward_sum / finite as f64);
            diag.fell_back_to_uniform = weights.fell_back_to_uniform();

            if schedule.should_resample(t, is_last, diag.ess / n as f64) {
                self.resampler.resample(&weights, n, rng, &mut ancestors);
                check_len("Resampler::resample", ancestors.len(), n)?;
                reordered_states.clear();
                reordered_states.extend(ancestors.iter().map(|&a| states[a].clone()));
                std::mem::swap(&mut states, &mut reordered_states);
                reordered_histories.clear();
                reordered_histories.extend(ancestors.iter().map(|&a| histories[a]));
                std::mem::swap(&mut histories, &mut reordered_histories);
                reordered_rewards.clear();
                reordered_rewards.extend(ancestors.iter().map(|&a| rewards[a]));
                std::mem::swap(&mut rewards, &mut reordered_rewards);

                seen.iter_mut().for_each(|s| *s = false);
                let mut unique = 0;
                for (d, &a) in duplicate.iter_mut().zip(&ancestors) {
                    *d = seen[a];
                    if !seen[a] {
                        seen[a] = true;
                        unique += 1;
                    }
                }
                diag.resampled = true;
                diag.unique_ancestors = unique;
                genealogy.push(ResampleEvent {
                    level: t,
                    ancestors: ancestors.clone(),
                });
                let uniform = LogWeights::uniform_in(n, spare_weights);
                spare_weights = std::mem::replace(&mut weights, uniform);
                // The final samples are the exact-reward ones: moving them after the final event
                // would break what was just weighed.
                if !(is_last && t == 0) {
                    let ctx = MoveContext {
                        level: t,
                        noise_scale: self.prior.noise_scale(t),
                        is_last,
                    };
                    self.rejuvenator
                        .rejuvenate(&ctx, &mut states, &duplicate, rng);
                }
            }
            diagnostics.push(diag);
        }

        Ok(SmcOutput {
            particles: states,
            log_weights: weights,
            rewards: scored.then_some(rewards),
            genealogy,
            diagnostics,
            log_normalizer: log_z,
        })
    }
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), SmcError> {
    if got == expected {
        Ok(())
    } else {
        Err(SmcError::WrongLength {
            what,
            got,
            expected,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::{GaussianMixture, GaussianMixtureDdpm, QuadraticReward, VpSchedule};
    use crate::schedule::Levels;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn prior() -> GaussianMixtureDdpm {
        GaussianMixtureDdpm {
            data: GaussianMixture::new(&[0.6, 0.4], &[-2.0, 2.0], &[0.5, 0.5]).unwrap(),
            schedule: VpSchedule::linear(20, 0.01, 0.3),
        }
    }

    fn run(config: SmcConfig, seed: u64) -> Result<SmcOutput<f64>, SmcError> {
        let q = QuadraticReward {
            center: 2.0,
            curvature: 0.5,
        };
        Smc::new(&prior(), &q, config).run(&mut StdRng::seed_from_u64(seed))
    }

    #[test]
    fn same_seed_same_output() {
        let config = SmcConfig::new(64, 1.0, Schedule::intermittent([15, 10, 5]));
        let (a, b) = (
            run(config.clone(), 3).unwrap(),
            run(config.clone(), 3).unwrap(),
        );
        assert_eq!(a.particles, b.particles);
        assert_eq!(a.genealogy, b.genealogy);
        assert_eq!(a.diagnostics, b.diagnostics);
        assert_ne!(a.particles, run(config, 4).unwrap().particles);
    }

    #[test]
    fn diagnostics_cover_every_level_and_record_events() {
        let out = run(SmcConfig::new(50, 1.0, Schedule::intermittent([15, 5])), 1).unwrap();
        let levels: Vec<usize> = out.diagnostics.iter().map(|d| d.level).collect();
        assert_eq!(levels, (0..20).rev().collect::<Vec<_>>());
        let events: Vec<usize> = out
            .diagnostics
            .iter()
            .filter(|d| d.event)
            .map(|d| d.level)
            .collect();
        assert_eq!(events, vec![15, 5, 0]);
        assert_eq!(
            out.genealogy.iter().map(|e| e.level).collect::<Vec<_>>(),
            vec![15, 5, 0]
        );
        for d in &out.diagnostics {
            assert!(
                d.ess >= 1.0 && d.ess <= 50.0 + 1e-9,
                "ESS {} out of [1, N]",
                d.ess
            );
            assert!(d.unique_ancestors >= 1 && d.unique_ancestors <= 50);
        }
        assert_eq!(
            out.log_weights.normalized(),
            LogWeights::uniform(50).normalized()
        );
        assert_eq!(out.rewards.as_ref().map(Vec::len), Some(50));
        assert!(out.founders().iter().all(|&f| f < 50));
    }

    #[test]
    fn rewards_follow_their_particles_through_resampling() {
        let out = run(SmcConfig::new(40, 0.5, Schedule::intermittent([10])), 2).unwrap();
        let q = QuadraticReward {
            center: 2.0,
            curvature: 0.5,
        };
        for (x, r) in out.particles.iter().zip(out.rewards.unwrap()) {
            assert!((q.value(*x) - r).abs() < 1e-12);
        }
    }

    #[test]
    fn plain_sampling_has_no_events_and_unit_normaliser() {
        let out = run(SmcConfig::new(10, 1.0, Schedule::never()), 1).unwrap();
        assert!(out.genealogy.is_empty() && out.rewards.is_none());
        assert_eq!(out.log_normalizer, 0.0);
        assert!(out.diagnostics.iter().all(|d| !d.event && !d.resampled));
    }

    #[test]
    fn all_nan_rewards_fall_back_to_uniform_and_are_reported() {
        let nan = |_: &f64| f64::NAN;
        let config = SmcConfig::new(8, 1.0, Schedule::intermittent([5]));
        let out = Smc::new(&prior(), &nan, config)
            .run(&mut StdRng::seed_from_u64(0))
            .unwrap();
        let event = out.diagnostics.iter().find(|d| d.level == 5).unwrap();
        assert!(event.fell_back_to_uniform);
        assert_eq!(event.nan_rewards, 8);
        assert_eq!(event.mean_reward, None);
        assert_eq!(out.log_normalizer, f64::NEG_INFINITY);
        assert!(out.particles.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn infeasible_particles_are_dropped() {
        // −∞ reward for x < 0: after the exact final event no negative particle survives.
        let feasible = |x: &f64| if *x >= 0.0 { 0.0 } else { f64::NEG_INFINITY };
        let config = SmcConfig::new(200, 1.0, Schedule::intermittent([10]));
        let out = Smc::new(&prior(), &feasible, config)
            .run(&mut StdRng::seed_from_u64(0))
            .unwrap();
        assert!(out.particles.iter().all(|x| *x >= 0.0));
        // log Ẑ estimates log P(x₀ ≥ 0) ≈ log 0.4.
        assert!(
            (out.log_normalizer - 0.4f64.ln()).abs() < 0.25,
            "{}",
            out.log_normalizer
        );
    }

    #[test]
    fn bad_configurations_are_rejected_with_a_reason() {
        let s = || Schedule::intermittent([5]);
        assert_eq!(
            run(SmcConfig::new(0, 1.0, s()), 0).unwrap_err(),
            SmcError::NoParticles
        );
        assert!(matches!(
            run(SmcConfig::new(4, 0.0, s()), 0),
            Err(SmcError::BadTemperature(_))
        ));
        assert!(matches!(
            run(SmcConfig::new(4, f64::NAN, s()), 0),
            Err(SmcError::BadTemperature(_))
        ));
        assert!(matches!(
            run(SmcConfig::new(4, 1.0, Schedule::ess_triggered(1.5)), 0),
            Err(SmcError::BadEssThreshold(_))
        ));
        let err = run(SmcConfig::new(4, 1.0, Schedule::intermittent([20])), 0).unwrap_err();
        assert_eq!(
            err,
            SmcError::LevelOutOfRange {
                level: 20,
                num_steps: 20
            }
        );
        assert!(err.to_string().contains("level 20"));
    }

    #[test]
    fn rejuvenation_moves_only_duplicates() {
        struct Mark;
        impl Rejuvenator<f64> for Mark {
            fn rejuvenate(&self, ctx: &MoveContext, xs: &mut [f64], dup: &[bool], _: &mut dyn Rng) {
                assert!(ctx.noise_scale > 0.0 && ctx.level == 10);
                for (x, d) in xs.iter_mut().zip(dup) {
                    if *d {
                        *x = 1e6;
                    }
                }
            }
        }
        // A flat reward keeps uniform weights; systematic resampling then copies each particle
        // exactly once, so there is no duplicate to move. A peaked one makes duplicates.
        let flat = |_: &f64| 0.0;
        let config = SmcConfig {
            schedule: Schedule {
                final_event: false,
                ..Schedule::intermittent([10])
            },
            ..SmcConfig::new(30, 1.0, Schedule::never())
        };
        let out = Smc::new(&prior(), &flat, config.clone())
            .with_rejuvenator(Mark)
            .run(&mut StdRng::seed_from_u64(0))
            .unwrap();
        assert!(out.particles.iter().all(|x| x.abs() < 100.0));
        let peaked = |x: &f64| -10.0 * (x - 2.0).powi(2);
        let config = SmcConfig {
            schedule: Schedule {
                events: Levels::only([10]),
                ..config.schedule
            },
            ..config
        };
        let out = Smc::new(&prior(), &peaked, config)
            .with_rejuvenator(Mark)
            .run(&mut StdRng::seed_from_u64(0))
            .unwrap();
        let moved = out.diagnostics.iter().find(|d| d.level == 10).unwrap();
        assert!(moved.unique_ancestors < 30);
        // The marked duplicates are pulled back by the remaining reverse steps but stay huge.
        let far = out.particles.iter().filter(|x| x.abs() > 100.0).count();
        assert_eq!(far, 30 - moved.unique_ancestors);
    }
}
