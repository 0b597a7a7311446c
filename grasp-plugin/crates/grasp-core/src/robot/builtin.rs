//! Shipped robots: Franka Emika Panda + Franka Hand, UR5e + Robotiq 2F-85.
//!
//! The URDF and sphere files under `grasp-plugin/robots/` are embedded with `include_str!`, so
//! these constructors work from any working directory and need no files at run time.
//!
//! # Panda
//! Chain `panda_link0` → `panda_link8` (flange, 0.107 m past joint 7). Gripper mount
//! `Rz(+π/4)`: Franka mounts the hand at `Rz(−π/4)` with its fingers moving along the hand's Y,
//! and a further `Rz(+π/2)` turns that into the GraspGen X closing axis. Home
//! `[0, −π/4, 0, −3π/4, 0, π/2, π/4]` (Franka's "ready" pose).
//!
//! # UR5e
//! Chain `base` (standard DH base frame) → `tool0`. Gripper mount is the identity (the 2F-85's
//! coupling face sits on the flange; closing axis along `tool0`'s X). Home
//! `[0, −π/2, π/2, −π/2, −π/2, 0]` (forearm horizontal, tool pointing down).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::gripper::Gripper;
use super::spheres::SphereModel;
use super::urdf::chain_from_urdf_str;
use super::{Robot, RobotError};

/// The embedded Panda URDF text.
pub const PANDA_URDF: &str = include_str!("../../../../robots/panda.urdf");
/// The embedded Panda sphere file.
pub const PANDA_SPHERES: &str = include_str!("../../../../robots/panda_spheres.toml");
/// The embedded UR5e URDF text.
pub const UR5E_URDF: &str = include_str!("../../../../robots/ur5e.urdf");
/// The embedded UR5e sphere file.
pub const UR5E_SPHERES: &str = include_str!("../../../../robots/ur5e_spheres.toml");

/// Builds the Panda, reporting any problem with the embedded files.
pub fn try_panda() -> Result<Robot, RobotError> {
    let chain = chain_from_urdf_str(PANDA_URDF, "panda.urdf", "panda_link0", "panda_link8")?;
    let spheres = SphereModel::from_toml_str(PANDA_SPHERES, "panda_spheres.toml", &chain)?;
    let mount = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_4),
    );
    Robot::new("panda", chain)
        .with_spheres(spheres)
        .with_gripper(Gripper::franka_hand(), mount)
        .with_home(vec![
            0.0,
            -FRAC_PI_4,
            0.0,
            -3.0 * FRAC_PI_4,
            0.0,
            FRAC_PI_2,
            FRAC_PI_4,
        ])
}

/// Builds the UR5e, reporting any problem with the embedded files.
pub fn try_ur5e() -> Result<Robot, RobotError> {
    let chain = chain_from_urdf_str(UR5E_URDF, "ur5e.urdf", "base", "tool0")?;
    let spheres = SphereModel::from_toml_str(UR5E_SPHERES, "ur5e_spheres.toml", &chain)?;
    Robot::new("ur5e", chain)
        .with_spheres(spheres)
        .with_gripper(Gripper::robotiq_2f85(), Isometry3::identity())
        .with_home(vec![
            0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0,
        ])
}

/// Names accepted by [`by_name`] (the scene files' `model` values).
pub const NAMES: &[&str] = &["panda", "ur5e"];

/// The built-in robot with this model name (`"panda"`, `"ur5e"`), as scene files name them.
pub fn by_name(name: &str) -> Option<Robot> {
    match name {
        "panda" => try_panda().ok(),
        "ur5e" => try_ur5e().ok(),
        _ => None,
    }
}

/// Franka Emika Panda with the Franka Hand (see module docs for frames).
pub fn panda() -> Robot {
    // The embedded files are fixed at compile time and parsed by the test suite, so this cannot
    // fail for any user input.
    try_panda().expect("embedded Panda description is valid")
}

/// UR5e with a Robotiq 2F-85 (see module docs for frames).
pub fn ur5e() -> Robot {
    try_ur5e().expect("embedded UR5e description is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count_spheres(text: &str) -> usize {
        text.lines()
            .filter(|l| l.trim_start().starts_with("{ center"))
            .count()
    }

    #[test]
    fn builtins_load() {
        let p = try_panda().unwrap();
        assert_eq!(p.dof(), 7);
        assert_eq!(p.spheres().len(), count_spheres(PANDA_SPHERES));
        // The hand and its fingers' mimic relation are recorded from the URDF.
        assert!(p.chain().link_index("panda_hand").is_some());
        assert_eq!(p.chain().mimics().len(), 1);
        assert_eq!(p.chain().mimics()[0].driver, "panda_finger_joint1");
        assert_eq!(p.chain().mimics()[0].follow(0.03), 0.03);
        let u = try_ur5e().unwrap();
        assert_eq!(u.dof(), 6);
        assert_eq!(u.spheres().len(), count_spheres(UR5E_SPHERES));
    }
}
