//! [`HoldConfig`]: every number of the hold test, with its default and the reason for it.
//!
//! Units are SI (m, s, N, kg). The defaults reproduce the paper's protocol (3 N pulls, 5 cm
//! threshold, gravity off); the remaining values are simulation choices, justified per field and
//! in `docs/physics.md`.

use serde::{Deserialize, Serialize};

use super::PhysicsError;

/// Friction model of the contact solver.
///
/// Neither model gives a single contact point any torsional friction; the finite pad patch is
/// added separately (see [`HoldConfig::pad_patch_radius`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FrictionModelChoice {
    /// One Coulomb cone per contact point (default). A rigid manifold resists twisting through
    /// the spread of its contact points, `μ Σ Nᵢ rᵢ`, as a rigid patch contact does.
    #[default]
    Coulomb,
    /// rapier's simplified model: one friction constraint per manifold at its friction centre plus
    /// a "twist" constraint bounded by `μ Σ Nᵢ rᵢ` (rᵢ = distance of point i from the manifold's
    /// friction centre). The bound is the rigid point-spread one again, and zero for a
    /// one-point manifold: it is not a finite-patch model. Cheaper per contact.
    Simplified,
}

/// Effective lever arm of torsional friction per unit patch radius for a Hertzian (elliptical)
/// pressure distribution `p(r) ∝ √(1 − r²/a²)` on a disc of radius `a`:
/// `∫ μ p r dA / ∫ p dA = (3π/16) a`.
pub const HERTZ_TORSION_LEVER: f64 = 3.0 * std::f64::consts::PI / 16.0;

/// Largest accepted [`HoldConfig::pad_patch_radius`] (m): larger than any finger pad.
pub const MAX_PAD_PATCH_RADIUS: f64 = 0.02;

/// Parameters of the physics hold test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HoldConfig {
    /// Coulomb friction coefficient between fingers and object (default 0.8).
    ///
    /// Rubberised finger pads on plastic, wood or cardboard measure roughly 0.5–1.0; 0.8 sits in
    /// that range, below MuJoCo's default of 1.0 so the metric does not flatter grasps that rely
    /// on friction alone. The palm uses the same value.
    pub friction: f64,
    /// Upper bound of the closing force of each jaw, in N (default 70 N).
    ///
    /// The Franka Hand's continuous grasp force is 70 N; the Robotiq 2F-85 is adjustable over
    /// 20–235 N. One value inside both ranges keeps SR_hold comparable across embodiments (a
    /// stronger motor should not turn a bad grasp into a pass). The motor pushes each finger with
    /// at most this force, so the squeeze on the object is at most this force.
    pub grip_force: f64,
    /// Closing speed of each finger, in m/s (default 0.1 m/s, the Franka Hand's top speed).
    ///
    /// Slow enough that the first finger to touch a free object pushes it gently instead of
    /// knocking it away.
    pub closing_speed: f64,
    /// Mass of each finger body, in kg (default 0.05 kg, an aluminium finger with pad).
    pub finger_mass: f64,
    /// Simulation time step, in s (default 1/240 s).
    ///
    /// Four times rapier's default rate: stiff 70 N squeezes on 0.1–1 kg objects stay stable and
    /// penetration stays well below a millimetre. Larger steps are faster but let thin walls
    /// (tray rims) be squeezed through.
    pub dt: f64,
    /// Solver iterations (substeps) per step (default 16; rapier's default is 4).
    ///
    /// Grasps far from the centre of mass (a 60 cm tray held at one rim) load the contacts
    /// through a long lever; with 4 substeps per 1/240 s step the solver does not converge there
    /// and the object creeps out of a grip that holds it (a 16 cm drift that drops to 3 mm with
    /// 16 substeps, and stays at 1–3 mm with 32 or with a 4× smaller step).
    pub solver_iterations: usize,
    /// Natural frequency of rapier's soft contacts, in Hz (default 1000 Hz; rapier's default is
    /// 30 Hz with damping ratio 10).
    ///
    /// rapier softens contacts in proportion to the bodies' masses. At 30 Hz a 70 N squeeze on a
    /// 50 g finger against a 0.2 kg box leaks through at ~0.4 m/s: the fingers sink through the
    /// object. At 1000 Hz the steady penetration under 70 N is a few hundredths of a millimetre.
    pub contact_frequency: f64,
    /// Damping ratio of the soft contacts (default 1).
    pub contact_damping_ratio: f64,
    /// Contact friction model (default [`FrictionModelChoice::Coulomb`]).
    pub friction_model: FrictionModelChoice,
    /// Radius `a` of the contact patch of each finger pad, in m (default 5 mm; 0 disables
    /// torsional friction, the rigid point-contact model).
    ///
    /// Rigid point contacts have no torsional friction, but a rubber pad pressed onto an object
    /// is a finite patch that resists twisting about its normal. Each pad gets a torsional
    /// friction torque about the direction of its net contact force, opposing the relative spin
    /// of object and finger and bounded by `τ_max = μ · (3π/16) · a · N` ([`HERTZ_TORSION_LEVER`],
    /// Hertzian pressure on a disc; N = the pad's normal force of the previous step). It is
    /// solved inside rapier's velocity solver, so it holds a twist statically up to `τ_max` and
    /// never reverses the spin. 5 mm: Hertz's contact radius `a = (3 N R / 4 E*)^⅓` for the
    /// 70 N grip on a rubber pad (E ≈ 3 MPa, ν = 0.5, E* = 4 MPa) is 5.1 mm against a 1 cm
    /// radius of curvature and 7–9 mm against 3–5 cm; pads are a few millimetres thick, which
    /// caps the patch below the half-space value, and a 2 cm wide finger caps it at 1 cm. So
    /// 5 mm is the low end: at 70 N, μ = 0.8, `τ_max` = 0.165 N·m per pad. See `docs/physics.md`.
    pub pad_patch_radius: f64,
    /// rapier's length unit, in m (default 0.1).
    ///
    /// rapier scales its tolerances by this: allowed penetration `0.005·L` and contact prediction
    /// distance `0.02·L`. With `L = 0.1` these are 0.5 mm and 2 mm, the right scale for objects of
    /// a few centimetres; with rapier's default of 1 m they would be 5 mm and 2 cm.
    pub length_unit: f64,
    /// Longest closing phase, in s (default 1.0 s: the 2F-85's 85 mm stroke at 0.1 m/s per finger
    /// takes 0.43 s, doubled for the object being pushed before the second finger touches).
    pub max_close_duration: f64,
    /// The jaws count as stalled when every finger moves slower than this for
    /// [`Self::stall_duration`], in m/s (default 2 mm/s, 2 % of the closing speed).
    pub stall_speed: f64,
    /// How long the fingers must stay below [`Self::stall_speed`] to end the closing phase, in s
    /// (default 0.05 s).
    pub stall_duration: f64,
    /// Time the grip is left to settle after stalling, before the first pull, in s
    /// (default 0.1 s).
    pub settle_duration: f64,
    /// Pull force on the object's centre of mass, in N (default 3 N, the paper's value).
    pub pull_force: f64,
    /// Duration of each pull, in s (default 0.5 s).
    ///
    /// A 0.2 kg object sliding freely under 3 N travels 5 cm in 0.08 s; 0.5 s detects any slip
    /// whose acceleration exceeds 0.4 m/s² (2·5 cm / 0.5² s²), i.e. any loss of more than a few
    /// percent of the pull for objects up to ~1 kg.
    pub pull_duration: f64,
    /// Largest allowed displacement of the centre of mass from the reference, in m
    /// (default 0.05 m, the paper's value). The maximum over the whole pull counts, not only the
    /// final value.
    pub success_threshold: f64,
    /// Apply gravity (object frame `−z`, 9.81 m/s²) during the pulls (default false: the paper's
    /// protocol is gravity-free so that the six pull directions are symmetric).
    ///
    /// Gravity is never applied while closing, since a free object would fall out before the
    /// jaws arrive; fingers are never subject to gravity (the hand holds them).
    pub gravity: bool,
    /// Default object density, in kg/m³, used by [`super::HoldObject`] constructors that take a
    /// density instead of a mass (default 500 kg/m³, between wood and water-filled plastic).
    pub default_density: f64,
    /// A jaw whose final width is within this of the gripper's minimum opening closed on
    /// nothing, in m (default 1 mm).
    pub empty_width: f64,
    /// The open gripper counts as colliding with the object if it penetrates it by more than
    /// this, in m (default 1 mm); such grasps fail, since they are not executable.
    pub open_collision_tolerance: f64,
    /// Stop at the first failed pull instead of running all six (default true: labelling
    /// throughput). Pulls that were not run are absent from [`super::HoldResult::pulls`].
    pub stop_at_first_failure: bool,
}

impl Default for HoldConfig {
    fn default() -> Self {
        Self {
            friction: 0.8,
            grip_force: 70.0,
            closing_speed: 0.1,
            finger_mass: 0.05,
            dt: 1.0 / 240.0,
            solver_iterations: 16,
            friction_model: FrictionModelChoice::Coulomb,
            pad_patch_radius: 0.005,
            contact_frequency: 1000.0,
            contact_damping_ratio: 1.0,
            length_unit: 0.1,
            max_close_duration: 1.0,
            stall_speed: 0.002,
            stall_duration: 0.05,
            settle_duration: 0.1,
            pull_force: 3.0,
            pull_duration: 0.5,
            success_threshold: 0.05,
            gravity: false,
            default_density: 500.0,
            empty_width: 0.001,
            open_collision_tolerance: 0.001,
            stop_at_first_failure: true,
        }
    }
}

impl HoldConfig {
    /// Checks every field; returns the first problem found.
    pub fn validate(&self) -> Result<(), PhysicsError> {
        let positive: [(&'static str, f64); 13] = [
            ("contact_frequency", self.contact_frequency),
            ("friction", self.friction),
            ("grip_force", self.grip_force),
            ("closing_speed", self.closing_speed),
            ("finger_mass", self.finger_mass),
            ("dt", self.dt),
            ("length_unit", self.length_unit),
            ("max_close_duration", self.max_close_duration),
            ("stall_speed", self.stall_speed),
            ("pull_force", self.pull_force),
            ("pull_duration", self.pull_duration),
            ("success_threshold", self.success_threshold),
            ("default_density", self.default_density),
        ];
        for (field, v) in positive {
            if !v.is_finite() || v <= 0.0 {
                return Err(PhysicsError::InvalidConfig {
                    field,
                    message: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        let non_negative: [(&'static str, f64); 6] = [
            ("pad_patch_radius", self.pad_patch_radius),
            ("contact_damping_ratio", self.contact_damping_ratio),
            ("stall_duration", self.stall_duration),
            ("settle_duration", self.settle_duration),
            ("empty_width", self.empty_width),
            ("open_collision_tolerance", self.open_collision_tolerance),
        ];
        for (field, v) in non_negative {
            if !v.is_finite() || v < 0.0 {
                return Err(PhysicsError::InvalidConfig {
                    field,
                    message: format!("must be finite and >= 0, got {v}"),
                });
            }
        }
        if self.pad_patch_radius > MAX_PAD_PATCH_RADIUS {
            return Err(PhysicsError::InvalidConfig {
                field: "pad_patch_radius",
                message: format!(
                    "must be at most {MAX_PAD_PATCH_RADIUS} m (a finger pad, not a plate), got {}",
                    self.pad_patch_radius
                ),
            });
        }
        if self.solver_iterations == 0 || self.solver_iterations > 64 {
            return Err(PhysicsError::InvalidConfig {
                field: "solver_iterations",
                message: format!("must be in 1..=64, got {}", self.solver_iterations),
            });
        }
        // Guard against configs that would run for hours: at most ~10⁶ steps per test.
        let total = self.max_close_duration + self.settle_duration + 6.0 * self.pull_duration;
        if total / self.dt > 1.0e6 {
            return Err(PhysicsError::InvalidConfig {
                field: "dt",
                message: format!(
                    "{total} s of simulation at dt = {} is over 10^6 steps",
                    self.dt
                ),
            });
        }
        Ok(())
    }

    /// Torsional friction coefficient of a pad, in m: `μ · (3π/16) · a`, so that a pad pressed
    /// with normal force N resists twisting up to `N` times this (N·m). The same quantity as
    /// MuJoCo's second `friction` coefficient (with `condim` ≥ 4).
    pub fn torsional_friction(&self) -> f64 {
        self.friction * HERTZ_TORSION_LEVER * self.pad_patch_radius
    }

    /// Number of steps covering `duration` (at least one for a positive duration).
    pub(crate) fn steps(&self, duration: f64) -> usize {
        if duration <= 0.0 {
            0
        } else {
            ((duration / self.dt).round() as usize).max(1)
        }
    }
}
