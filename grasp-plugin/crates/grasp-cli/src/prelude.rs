//! Flags shared by several commands, defined once so that their names, values and help read
//! the same everywhere.

use clap::ValueEnum;
use grasp_train::data::pipeline::ArmKind;

/// `--arm` of `eval` and `eval ablate`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ArmChoice {
    /// One arm, single grasps.
    Single,
    /// Two arms, grasp pairs.
    Dual,
}

impl ArmChoice {
    /// The library's arm kind.
    pub fn kind(self) -> ArmKind {
        match self {
            ArmChoice::Single => ArmKind::Single,
            ArmChoice::Dual => ArmKind::Dual,
        }
    }
}
