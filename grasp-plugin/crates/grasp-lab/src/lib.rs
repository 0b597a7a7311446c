//! Research diagnostics: measurements that explain the priors rather than use them. They ask
//! how good the learned priors of Sec. III are on held-out objects ([`prior_quality`]), what the
//! DDPM sampler itself loses on a smoothed ground truth ([`sampler_ceiling`]) and where an
//! ε-network's Tweedie estimates go wrong ([`denoise_error`]); [`import_objects`] turns real
//! meshes shipped in packages into the held-out test set. The `steer2grasp-lab` binary runs
//! them (and weight averaging); the user command `steer2grasp` does not list them.
//!
//! May depend on every other grasp crate; nothing depends on this one.

pub mod denoise_error;
pub mod import_objects;
pub mod prior_quality;
pub mod sampler_ceiling;
