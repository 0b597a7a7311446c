//! Lie groups and product spaces for steering; see the crate README in docs/design.md.
