//! One module per `steer2grasp` command: the argument struct (clap derive) and `exec`.

pub mod ablate;
pub mod data;
pub mod eval;
pub mod generate;
pub mod render;
pub mod train;
