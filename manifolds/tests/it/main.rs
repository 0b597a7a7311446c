//! The integration tests of `manifolds`, one module per topic, linked into one test binary.

mod common;
mod conversions;
mod groups;
mod spaces;
