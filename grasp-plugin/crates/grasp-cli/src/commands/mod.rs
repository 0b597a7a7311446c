//! One module per `steer2grasp` command: the argument struct (clap derive) and `exec`. The
//! paper sections they reach are those of the library calls they make: [`generate`] the
//! steering methods and baselines (Secs. IV and V-A), [`render`] pictures of its run records,
//! [`eval`] and [`ablate`] the suites, metrics and ablations (Secs. V-B to V-D), [`data`] and
//! [`train`] the priors (Sec. III).
//!
//! May depend on the library crates and on `crate::prelude` (the flags several commands share);
//! a command does not use another command, except that [`eval`] hands `eval ablate` to
//! [`ablate`].

pub mod ablate;
pub mod data;
pub mod eval;
pub mod generate;
pub mod render;
pub mod train;
