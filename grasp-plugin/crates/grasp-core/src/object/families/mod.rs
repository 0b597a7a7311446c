//! More shape families for training the Sec. III priors on objects nobody here designed
//! (issue 27): superquadrics, harmonic blobs, extrusions of simple polygons (plates, T/L/U/cross
//! bars, stars, flat tools), revolutions of monotone profiles (knobs, screwdrivers, heavy-based
//! bottles, vases), hollow containers with rims and feet, and bodies with handles. Each family
//! is a parameter struct (an [`crate::object::ObjectSpec`] variant) that validates itself with
//! errors naming the field (`extrusion.outline: ...`) and builds a closed, outward-oriented
//! mesh in the object frame (base on z = 0, centred on the Z axis); [`draw`] gives seeded
//! random instances of every family at single-arm and dual-arm scale.
//!
//! May depend on [`crate::io`] and the rest of [`crate::object`] (the lathe
//! [`crate::object::sweep`]), besides nalgebra, rand and serde; nothing outside `object`.

pub mod blob;
pub mod container;
pub mod draw;
pub mod extrusion;
pub mod grid;
pub mod handled;
pub mod outlines;
pub mod parts;
pub mod polygon;
pub mod revolution;
pub mod superquadric;

pub use blob::BlobParams;
pub use container::ContainerParams;
pub use draw::{TrainingFamily, random_training_dual, random_training_single};
pub use extrusion::ExtrusionParams;
pub use handled::HandledParams;
pub use revolution::RevolutionParams;
pub use superquadric::SuperquadricParams;

use super::ObjectError;
use super::sweep::MAX_SEGMENTS;

/// `v` finite and within `[lo, hi]`.
pub(crate) fn in_range(field: &str, v: f64, (lo, hi): (f64, f64)) -> Result<(), ObjectError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(ObjectError::invalid(
            field,
            format!("must be between {lo} and {hi}, got {v}"),
        ))
    }
}

/// `v` finite and `>= 0`.
pub(crate) fn non_negative(field: &str, v: f64) -> Result<(), ObjectError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ObjectError::invalid(
            field,
            format!("must be finite and non-negative, got {v}"),
        ))
    }
}

/// `v < bound`.
pub(crate) fn less_than(
    field: &str,
    v: f64,
    bound_name: &str,
    bound: f64,
) -> Result<(), ObjectError> {
    if v < bound {
        Ok(())
    } else {
        Err(ObjectError::invalid(
            field,
            format!("must be less than {bound_name} ({bound}), got {v}"),
        ))
    }
}

/// A polygon segment count in `3..=MAX_SEGMENTS`.
pub(crate) fn segments_ok(field: &str, n: usize) -> Result<(), ObjectError> {
    if (3..=MAX_SEGMENTS).contains(&n) {
        Ok(())
    } else {
        Err(ObjectError::invalid(
            field,
            format!("must be between 3 and {MAX_SEGMENTS}, got {n}"),
        ))
    }
}

/// `segments` in `3..=MAX_SEGMENTS` and `rings` in `3..=MAX_SEGMENTS` for a lat-long mesh.
pub(crate) fn mesh_resolution(
    kind: &str,
    segments: usize,
    rings: usize,
) -> Result<(), ObjectError> {
    segments_ok(&format!("{kind}.segments"), segments)?;
    segments_ok(&format!("{kind}.rings"), rings)
}
