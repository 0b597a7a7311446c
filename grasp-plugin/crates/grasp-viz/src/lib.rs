//! Pictures, where people would rather look than read: charts of evaluation tables and loss
//! curves ([`plot`]), software renders of scenes and of the run records of Sec. V's methods
//! ([`render`]), and pictures of dataset files ([`data_picture`]).
//!
//! May depend on `grasp-core` (the geometry drawn), `grasp-steer` (the run-record schema) and
//! plotters; nothing below it depends on this crate, so a change in a picture rebuilds only the
//! pictures and the front ends.

pub mod data_picture;
pub mod plot;
pub mod render;
