//! Seeded random object instances at two scales.
//!
//! * Single-arm: the largest bounding-box edge lies in [`SINGLE_ARM_EXTENT`] (4-25 cm).
//! * Dual-arm: the largest bounding-box edge lies in [`DUAL_ARM_EXTENT`] (30-100 cm).
//!
//! Every parameter is drawn uniformly from the range documented on each kind (and in
//! `docs/objects.md`); the ranges are chosen so that every draw is valid and within its band
//! (the tests check both over many seeds). The draw order is fixed, so the same RNG state gives
//! the same object. Segment counts are fixed (48 around, 16 rings) rather than random, so mesh
//! resolution does not vary between instances.

use rand::{Rng, RngExt};

use super::kinds::*;

pub use super::families::draw::{
    DUAL_ARM_FAMILY_EXTENT, Scale, TrainingFamily, random_family, random_training_dual,
    random_training_single,
};

/// Range of the largest bounding-box edge of single-arm objects, metres.
pub const SINGLE_ARM_EXTENT: (f64, f64) = (0.04, 0.25);
/// Range of the largest bounding-box edge of dual-arm objects, metres.
pub const DUAL_ARM_EXTENT: (f64, f64) = (0.30, 1.00);

const SEGMENTS: usize = 48;
const RINGS: usize = 16;

/// Kinds of single-arm objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SingleArmKind {
    /// Box, edges 4-25 cm.
    Box,
    /// Cylinder, radius 2-6 cm, height 4-25 cm.
    Cylinder,
    /// Sphere, radius 2-10 cm.
    Sphere,
    /// Capsule, radius 1.5-5 cm, cylindrical length 2-15 cm.
    Capsule,
    /// Bottle, body radius 2.5-5 cm, total height 8-22 cm.
    Bottle,
    /// Mug, radius 3-5.5 cm, height 6-13 cm.
    Mug,
    /// Bowl, radius 5-12 cm.
    Bowl,
}

impl SingleArmKind {
    /// Every single-arm kind, in the order [`random_single_arm`] picks from.
    pub const ALL: [SingleArmKind; 7] = [
        SingleArmKind::Box,
        SingleArmKind::Cylinder,
        SingleArmKind::Sphere,
        SingleArmKind::Capsule,
        SingleArmKind::Bottle,
        SingleArmKind::Mug,
        SingleArmKind::Bowl,
    ];
}

/// Kinds of dual-arm objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DualArmKind {
    /// Large box ([`ObjectSpec::Box`]), longest edge 30-100 cm.
    LargeBox,
    /// Crate: open box with walls.
    Crate,
    /// Tray: shallow crate with rims.
    Tray,
    /// Bucket: tapered, hollow.
    Bucket,
    /// Long solid cylinder ([`ObjectSpec::Cylinder`]).
    LongCylinder,
    /// Pipe: hollow cylinder open at both ends.
    Pipe,
    /// Tub: flared rectangular basin.
    Tub,
}

impl DualArmKind {
    /// Every dual-arm kind, in the order [`random_dual_arm`] picks from.
    pub const ALL: [DualArmKind; 7] = [
        DualArmKind::LargeBox,
        DualArmKind::Crate,
        DualArmKind::Tray,
        DualArmKind::Bucket,
        DualArmKind::LongCylinder,
        DualArmKind::Pipe,
        DualArmKind::Tub,
    ];
}

/// Uniform draw in `[lo, hi)`.
fn u(rng: &mut dyn Rng, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..hi)
}

/// A random single-arm object of `kind` (or of a uniformly chosen kind when `None`).
pub fn random_single_arm(kind: Option<SingleArmKind>, rng: &mut dyn Rng) -> ObjectSpec {
    let kind =
        kind.unwrap_or_else(|| SingleArmKind::ALL[rng.random_range(0..SingleArmKind::ALL.len())]);
    match kind {
        SingleArmKind::Box => ObjectSpec::Box(BoxParams {
            size: [u(rng, 0.04, 0.25), u(rng, 0.04, 0.25), u(rng, 0.04, 0.25)],
        }),
        SingleArmKind::Cylinder => ObjectSpec::Cylinder(CylinderParams {
            radius: u(rng, 0.02, 0.06),
            height: u(rng, 0.04, 0.25),
            segments: SEGMENTS,
        }),
        SingleArmKind::Sphere => ObjectSpec::Sphere(SphereParams {
            radius: u(rng, 0.02, 0.10),
            segments: SEGMENTS,
            rings: RINGS,
        }),
        SingleArmKind::Capsule => ObjectSpec::Capsule(CapsuleParams {
            radius: u(rng, 0.015, 0.05),
            length: u(rng, 0.02, 0.15),
            segments: SEGMENTS,
            rings: RINGS / 2,
        }),
        SingleArmKind::Bottle => {
            let body_radius = u(rng, 0.025, 0.05);
            ObjectSpec::Bottle(BottleParams {
                body_radius,
                body_height: u(rng, 0.06, 0.14),
                shoulder_height: u(rng, 0.01, 0.04),
                neck_radius: u(rng, 0.3, 0.6) * body_radius,
                neck_height: u(rng, 0.01, 0.04),
                segments: SEGMENTS,
            })
        }
        SingleArmKind::Mug => {
            let radius = u(rng, 0.03, 0.055);
            let height = u(rng, 0.06, 0.13);
            let handle_width = u(rng, 0.006, 0.012);
            ObjectSpec::Mug(MugParams {
                radius,
                height,
                wall_thickness: u(rng, 0.003, 0.008),
                bottom_thickness: u(rng, 0.004, 0.01),
                handle_height: u(rng, 0.6, 0.9) * height,
                handle_reach: u(rng, 2.5, 4.0) * handle_width,
                handle_width,
                handle_thickness: u(rng, 0.008, 0.015),
                segments: SEGMENTS,
            })
        }
        SingleArmKind::Bowl => {
            let radius = u(rng, 0.05, 0.12);
            ObjectSpec::Bowl(BowlParams {
                radius,
                depth: u(rng, 0.35, 0.7) * radius,
                wall_thickness: u(rng, 0.003, 0.008),
                segments: SEGMENTS,
                rings: RINGS,
            })
        }
    }
}

/// A random dual-arm object of `kind` (or of a uniformly chosen kind when `None`).
pub fn random_dual_arm(kind: Option<DualArmKind>, rng: &mut dyn Rng) -> ObjectSpec {
    let kind =
        kind.unwrap_or_else(|| DualArmKind::ALL[rng.random_range(0..DualArmKind::ALL.len())]);
    match kind {
        DualArmKind::LargeBox => ObjectSpec::Box(BoxParams {
            size: [u(rng, 0.30, 1.00), u(rng, 0.20, 0.70), u(rng, 0.20, 0.60)],
        }),
        DualArmKind::Crate => ObjectSpec::Crate(CrateParams {
            size: [u(rng, 0.30, 0.80), u(rng, 0.24, 0.60), u(rng, 0.15, 0.40)],
            wall_thickness: u(rng, 0.01, 0.03),
            floor_thickness: u(rng, 0.01, 0.03),
        }),
        DualArmKind::Tray => ObjectSpec::Tray(CrateParams {
            size: [u(rng, 0.30, 0.80), u(rng, 0.20, 0.60), u(rng, 0.02, 0.06)],
            wall_thickness: u(rng, 0.005, 0.015),
            floor_thickness: u(rng, 0.005, 0.012),
        }),
        DualArmKind::Bucket => {
            let bottom_radius = u(rng, 0.10, 0.16);
            ObjectSpec::Bucket(BucketParams {
                bottom_radius,
                top_radius: bottom_radius + u(rng, 0.02, 0.06),
                height: u(rng, 0.30, 0.50),
                wall_thickness: u(rng, 0.004, 0.01),
                bottom_thickness: u(rng, 0.005, 0.012),
                segments: SEGMENTS,
            })
        }
        DualArmKind::LongCylinder => ObjectSpec::Cylinder(CylinderParams {
            radius: u(rng, 0.03, 0.10),
            height: u(rng, 0.30, 1.00),
            segments: SEGMENTS,
        }),
        DualArmKind::Pipe => {
            let outer_radius = u(rng, 0.03, 0.10);
            ObjectSpec::Pipe(PipeParams {
                outer_radius,
                inner_radius: outer_radius - u(rng, 0.003, 0.015),
                length: u(rng, 0.30, 1.00),
                segments: SEGMENTS,
            })
        }
        DualArmKind::Tub => ObjectSpec::Tub(TubParams {
            bottom_size: [u(rng, 0.30, 0.70), u(rng, 0.20, 0.50)],
            flare: u(rng, 0.01, 0.06),
            height: u(rng, 0.15, 0.35),
            wall_thickness: u(rng, 0.004, 0.01),
            floor_thickness: u(rng, 0.005, 0.012),
        }),
    }
}
