//! The integration tests of `smc-core`, one module per topic, linked into one test binary.
//! [`allocations`] installs a counting global allocator for the whole binary; it counts only
//! the allocations of the thread it marks, so the other modules' tests do not disturb it.

mod allocations;
mod ess_warnings;
mod euclidean;
mod exact_tilt;
mod multinomial;
mod proposals;
mod resampling_reference;
mod twists;
mod weights_properties;
