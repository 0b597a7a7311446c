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
//! use rand::{Rng, SeedableRng, rngs::StdRng};
//! use rand_distr::{Distribution, StandardNormal};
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
//! ```

#![warn(missing_docs)]

mod draws;
pub mod engine;
pub mod exact;
pub mod manifold;
pub mod potential;
pub mod prior;
pub mod rejuvenate;
pub mod resample;
pub mod schedule;
mod vexp;
pub mod weights;

pub use engine::{ResampleEvent, Smc, SmcConfig, SmcError, SmcOutput, StepDiagnostics};
pub use manifold::Manifold;
pub use potential::{Potential, PotentialForm, RewardHistory};
pub use prior::Prior;
pub use rejuvenate::{MoveContext, NoRejuvenation, Rejuvenator, TangentPerturbation};
pub use resample::{Resampler, Scheme};
pub use schedule::{Levels, Schedule};
pub use weights::LogWeights;
