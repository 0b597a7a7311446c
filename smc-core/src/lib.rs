//! Feynman–Kac / twisted sequential Monte Carlo steering of frozen diffusion models: the
//! inference-time reward alignment of paper Sec. IV-A. It implements the reward-tilted target
//! (Eq. 3), the Tweedie twist (Eq. 5), the difference potential and its alternatives (Eq. 7),
//! normalised weights and resampling (Eq. 8) and the rejuvenation of duplicates (Eq. 9), over
//! any prior's reverse step (Eq. 6, [`Prior::step`]) and Tweedie estimate (Sec. III, Eq. 1,
//! [`Prior::denoise`]).
//!
//! May depend on rand, rand_distr and thiserror only: no other crate of the workspace, no
//! geometry and no grasps; `manifolds` and the grasp crates build on it.
//!
//! The crate knows nothing about grasps or geometry. A *model* is a [`Prior`] (the frozen reverse
//! diffusion), a [`Potential`] (a reward on denoised estimates, differentiable or not) and, for
//! rejuvenation, a [`Manifold`]. The *algorithm* is [`Smc`]: it reweights particles by
//! incremental potentials at the steering events of a [`Schedule`], resamples with a
//! [`Resampler`], moves duplicates with a [`Rejuvenator`], and reports weights ([`LogWeights`],
//! always in log space), genealogy and diagnostics. With a final event at `t = 0` the weighted
//! population targets `p_θ(x_0) · exp(r(x_0)/τ)` (paper Eq. 3) whatever the intermediate twists.
//!
//! ```
//! use smc_core::rand::{Rng, SeedableRng, rngs::StdRng};
//! use smc_core::rand_distr::{Distribution, StandardNormal};
//! use smc_core::{Prior, Schedule, Smc, SmcConfig};
//!
//! /// A "diffusion" whose every step adds a little noise around 0: enough to show the shape.
//! struct Jitter;
//! impl Prior for Jitter {
//!     type State = f64;
//!     fn num_steps(&self) -> usize { 10 }
//!     fn init(&self, n: usize, rng: &mut dyn Rng) -> Vec<f64> {
//!         (0..n).map(|_| StandardNormal.sample(&mut *rng)).collect()
//!     }
//!     fn step(&self, _t: usize, xs: &mut [f64], rng: &mut dyn Rng) {
//!         for x in xs {
//!             let z: f64 = StandardNormal.sample(&mut *rng);
//!             *x = 0.9 * *x + 0.1 * z;
//!         }
//!     }
//!     fn denoise(&self, _t: usize, xs: &[f64], out: &mut Vec<f64>) { out.clear(); out.extend_from_slice(xs) }
//!     fn noise_scale(&self, t: usize) -> f64 { 0.1 * t as f64 }
//! }
//!
//! let reward = |x: &f64| -(x - 1.0).powi(2); // prefer states near 1
//! let config = SmcConfig::new(256, 0.5, Schedule::intermittent([8, 5, 2]));
//! let out = Smc::new(&Jitter, &reward, config).run(&mut StdRng::seed_from_u64(0)).unwrap();
//! assert_eq!(out.particles.len(), 256);
//! assert!(out.log_normalizer.is_finite());
//! assert!(out.warnings().is_empty());
//! ```
//!
//! # For your own model
//!
//! * **One `rand` for the engine.** Random calls take `&mut dyn smc_core::rand::Rng`, the `rand`
//!   this crate is built on, re-exported as [`rand`] (and [`rand_distr`]). Use
//!   `smc_core::rand::rngs::StdRng` (and `smc_core::rand::Rng` in your `Prior`), whatever `rand`
//!   your crate uses: a model on another `rand` major version keeps it for its own sampling and
//!   only names the engine's RNG through this re-export (the workspace's `tests/rand09-compat`
//!   does exactly that with rand 0.9).
//! * **Twists of `t` and `x_t`.** [`Potential::reward`] scores `x̂_0` only (Eq. 5). Overriding
//!   [`Potential::reward_at`] gives a twist of `(t, x_t, x̂_0)` (a [`TwistContext`]), for learned
//!   or look-ahead twists such as FK steering's `r_φ(x_t, t)` or [`Tempered`]. Its values
//!   go through the same potential forms (Eq. 7) and normalisation (Eq. 8), and with a final event
//!   at `t = 0` the target is still Eq. 3 ([`twist`]).
//! * **Guided proposals.** [`Smc::with_proposal`] replaces the prior's step (Eq. 6) by a
//!   [`Proposal`] `q` that also returns `log p_θ(x_{t−1}|x_t) − log q(x_{t−1}|x_t)`; the engine
//!   adds it to the log-weights, so gradient guidance plus FK steering still targets Eq. 3
//!   ([`proposal`]).
//! * **Flat states.** [`Euclidean`] (`[f64; D]`, `[f32; D]`) and [`EuclideanVec`] (`Vec<f64>`,
//!   `Vec<f32>`) are ready-made [`Manifold`]s for the rejuvenation move (Eq. 9).
//! * **Warnings.** [`SmcOutput::warnings`] reports an ESS collapse below 5 % of `N` at an event
//!   with `t > T/2`, where a sharp tilt leaves a bias that more particles do not remove
//!   ([`warnings`]).

#![warn(missing_docs)]

/// The `rand` this crate is built on (0.10): name the engine's RNG through it
/// (`smc_core::rand::rngs::StdRng`, `smc_core::rand::Rng` in a [`Prior`]), whatever `rand` your
/// own crate depends on.
pub use rand;
/// The `rand_distr` this crate is built on, matching [`rand`](mod@rand).
pub use rand_distr;

mod draws;
pub mod engine;
pub mod euclidean;
pub mod exact;
pub mod manifold;
pub mod potential;
pub mod prior;
pub mod proposal;
pub mod rejuvenate;
pub mod resample;
pub mod schedule;
pub mod twist;
mod vexp;
pub mod warnings;
pub mod weights;

/// The README's example ("Steering your own diffusion model"), compiled and run as a doc-test.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
mod readme {}

pub use engine::{ResampleEvent, Smc, SmcConfig, SmcError, SmcOutput, StepDiagnostics};
pub use euclidean::{Coordinate, Euclidean, EuclideanVec};
pub use manifold::Manifold;
pub use potential::{Potential, PotentialForm, RewardHistory};
pub use prior::Prior;
pub use proposal::Proposal;
pub use rejuvenate::{MoveContext, NoRejuvenation, Rejuvenator, TangentPerturbation};
pub use resample::{Resampler, Scheme};
pub use schedule::{Levels, Schedule};
pub use twist::{Tempered, TwistContext};
pub use warnings::{EARLY_ESS_COLLAPSE_FRACTION, SmcWarning};
pub use weights::LogWeights;
