//! A [`Gripper`] as rapier bodies: a kinematic palm held fixed at the grasp pose and two dynamic
//! fingers, each on a prismatic joint along the closing axis driven by a force-capped velocity
//! motor.
//!
//! Why a velocity motor with a force cap rather than a constant force: a constant 70 N on a
//! 50 g finger accelerates it at 1400 m/s² and slams it into the object; the velocity motor
//! closes at a steady speed and, once the finger is blocked, saturates at the cap, so in contact
//! each finger presses with exactly the bounded force — a force-controlled grasp.
//!
//! # Mimic coupling
//! Real parallel grippers (Franka Hand, Robotiq 2F-85) couple their fingers mechanically, so the
//! midpoint between the jaws is fixed to the housing. Two independent force-capped motors would
//! not be: a 3 N pull along the closing axis would slide object and both fingers sideways until
//! one finger hit its stop. rapier has no gear/mimic joint, so [`GripperBody::apply_mimic`]
//! applies a stiff, critically damped centring force to the finger pair's midpoint every step
//! (natural frequency `0.5/dt`, the stiffest the explicit force stays stable at). A 3 N
//! imbalance shifts the midpoint by about 2 mm at `dt = 1/240 s`.
//!
//! # Torsional friction of the pads
//! Each finger pad is joined to the object by a free joint with a single velocity motor on the
//! rotation about the pad's contact normal: target spin 0, force cap
//! `HoldConfig::torsional_friction · N` (N = the pad's normal force). rapier solves it together
//! with the contacts, so it is Coulomb friction for the twist: it holds the object statically up
//! to the cap and can only slow the relative spin, never reverse it. Axis and cap are refreshed
//! before every step from the previous step's contact impulses ([`GripperBody::apply_twist_friction`]).

use nalgebra::{Isometry3, Translation3};
use rapier3d_f64::dynamics::{
    GenericJointBuilder, ImpulseJointHandle, JointAxesMask, JointAxis, PrismaticJointBuilder,
    RigidBodyBuilder, RigidBodyHandle,
};
use rapier3d_f64::geometry::{
    ColliderBuilder, ColliderHandle, Group, InteractionGroups, InteractionTestMode,
};
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::parry::query::intersection_test;
use rapier3d_f64::parry::shape::Cuboid;
use rapier3d_f64::pipeline::PhysicsWorld;

use super::convert::{iso_is_finite, pose_to, vec_to};
use super::{HoldConfig, HoldObject, PhysicsError};
use grasp_core::robot::Gripper;

/// Collision group of the object.
pub(crate) const OBJECT_GROUP: Group = Group::GROUP_1;
/// Collision group of every gripper part: grippers touch the object only, never each other or
/// themselves (closed fingers meeting at zero width are stopped by the joint limit instead).
pub(crate) const GRIPPER_GROUP: Group = Group::GROUP_2;

/// How many times the grip force the closing motor asks for when a finger is blocked.
///
/// rapier's (acceleration-based) velocity motor pushes with `factor · m · (v_target − v)`, capped
/// at the max force. With the factor fixed at 10⁴ /s, a blocked 50 g finger closing at 0.1 m/s
/// asked for only 10⁴ · 0.05 · 0.1 = 50 N, so the squeeze was 50 N, not the 70 N cap. The factor
/// is therefore derived from the config so that the demand is 20× the cap and the cap binds.
const MOTOR_DEMAND: f64 = 20.0;

/// Damping factor of the closing motor (1/s), see [`MOTOR_DEMAND`]; at least 10⁴.
fn motor_factor(cfg: &HoldConfig) -> f64 {
    (MOTOR_DEMAND * cfg.grip_force / (cfg.finger_mass * cfg.closing_speed)).max(1.0e4)
}

/// Damping factor of the twist-friction motor (1/s). Its softness is `1/(h·factor)` per substep
/// `h`: 0.4 % at 1/240 s with 16 substeps, so below the cap the twist is practically locked
/// (a residual spin of τ/(factor·I)).
const TWIST_FACTOR: f64 = 1.0e6;

/// Checks that a gripper's dimensions describe a real parallel-jaw gripper.
///
/// `Gripper`'s fields are public, so a hand-edited or deserialised gripper may violate the
/// invariants its constructor checks.
pub fn validate_gripper(g: &Gripper) -> Result<(), PhysicsError> {
    let bad = |message: String| PhysicsError::InvalidGripper {
        name: g.name.clone(),
        message,
    };
    let nums = [
        g.finger_center_z,
        g.min_opening,
        g.max_opening,
        g.fingertip_depth,
        g.tcp_depth,
    ];
    let vecs = [g.palm.center, g.palm.half_extents, g.finger_half_extents];
    if nums.iter().any(|x| !x.is_finite()) || vecs.iter().any(|v| v.iter().any(|x| !x.is_finite()))
    {
        return Err(PhysicsError::NonFinite {
            what: "gripper dimension",
        });
    }
    if !(0.0 <= g.min_opening && g.min_opening <= g.max_opening) {
        return Err(bad(format!(
            "opening range [{}, {}] is empty or negative",
            g.min_opening, g.max_opening
        )));
    }
    if g.max_opening > 1.0 {
        return Err(bad(format!(
            "stroke {} m is over 1 m (units must be metres)",
            g.max_opening
        )));
    }
    if g.palm
        .half_extents
        .iter()
        .chain(g.finger_half_extents.iter())
        .any(|h| *h <= 0.0)
    {
        return Err(bad("box half extents must be > 0".into()));
    }
    Ok(())
}

/// Whether the gripper, open at `width` and placed at `pose` (object frame), already penetrates
/// the object by more than `tolerance`. Each gripper box is shrunk by the tolerance and tested
/// for intersection against every object part.
pub fn open_collision(
    object: &HoldObject,
    gripper: &Gripper,
    pose: &Isometry3<f64>,
    width: f64,
    tolerance: f64,
) -> Result<bool, PhysicsError> {
    if !iso_is_finite(pose) {
        return Err(PhysicsError::NonFinite { what: "grasp pose" });
    }
    let gripper_pose = pose_to(pose);
    for solid in gripper.solids(width)? {
        let h = solid.half_extents.map(|x| (x - tolerance).max(1e-6));
        let cuboid = Cuboid::new(vec_to(&h));
        let box_pose = gripper_pose * Pose::from_translation(vec_to(&solid.center));
        for (part_pose, part) in object.parts() {
            // Unsupported shape pairs cannot occur for convex parts vs a cuboid; if one did,
            // leaving the decision to the simulation is the safe fallback.
            if let Ok(hit) = intersection_test(part_pose, part.as_ref(), &box_pose, &cuboid)
                && hit.intersecting
            {
                return Ok(true);
            }
        }
    }
    Ok(false)
}

/// Handles of one gripper inside a rapier world.
#[derive(Debug, Clone)]
pub struct GripperBody {
    /// The kinematic palm (never moved).
    pub palm: RigidBodyHandle,
    /// Left (+X) and right (−X) fingers.
    pub fingers: [RigidBodyHandle; 2],
    /// The two prismatic joints palm → finger.
    pub joints: [ImpulseJointHandle; 2],
    /// The pads' colliders (left, right).
    pub pads: [ColliderHandle; 2],
    /// The twist-friction joints finger → object (left, right); `None` when
    /// [`HoldConfig::pad_patch_radius`] is 0.
    pub twist_joints: Option<[ImpulseJointHandle; 2]>,
    /// Torsional friction coefficient `μ·(3π/16)·a` (m), see [`HoldConfig::torsional_friction`].
    torsional_friction: f64,
    /// Gripper frame in the world (= object) frame.
    pose: Pose,
    /// Smallest opening of the gripper (m).
    min_opening: f64,
    /// Mass of one finger (kg), for the mimic gains.
    finger_mass: f64,
}

impl GripperBody {
    /// Inserts a validated gripper at `pose`, jaws open at `width`, motors closing; with
    /// torsional friction on, each pad gets a twist joint to `object`.
    pub(crate) fn insert(
        world: &mut PhysicsWorld,
        object: RigidBodyHandle,
        gripper: &Gripper,
        pose: &Isometry3<f64>,
        width: f64,
        cfg: &HoldConfig,
    ) -> Result<Self, PhysicsError> {
        let [palm_box, left_box, _] = gripper.solids(width)?;
        let groups = InteractionGroups::new(GRIPPER_GROUP, OBJECT_GROUP, InteractionTestMode::And);
        let gripper_pose = pose_to(pose);

        let palm = world.insert_body(
            RigidBodyBuilder::kinematic_position_based()
                .pose(gripper_pose)
                .can_sleep(false),
        );
        world.insert_collider(
            ColliderBuilder::cuboid(
                palm_box.half_extents.x,
                palm_box.half_extents.y,
                palm_box.half_extents.z,
            )
            .translation(vec_to(&palm_box.center))
            .friction(cfg.friction)
            .collision_groups(groups),
            Some(palm),
        );

        let h = left_box.half_extents;
        let anchor_palm = Vector::new(0.0, 0.0, gripper.finger_center_z);
        let mut fingers = Vec::with_capacity(2);
        let mut joints = Vec::with_capacity(2);
        let mut pads = Vec::with_capacity(2);
        let mut twists = Vec::with_capacity(2);
        // side = +1: left finger, inner face at x = +w/2; side = −1: right finger at x = −w/2.
        for side in [1.0, -1.0] {
            let axis = Vector::X * side;
            let face = Isometry3::from_parts(
                Translation3::new(side * 0.5 * width, 0.0, gripper.finger_center_z),
                Default::default(),
            );
            let finger = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(pose_to(&(pose * face)))
                    .gravity_scale(0.0)
                    .can_sleep(false),
            );
            // The finger body's origin is its inner face; the box extends outwards from it.
            let pad = world.insert_collider(
                ColliderBuilder::cuboid(h.x, h.y, h.z)
                    .translation(Vector::new(side * h.x, 0.0, 0.0))
                    .friction(cfg.friction)
                    .mass(cfg.finger_mass)
                    .collision_groups(groups),
                Some(finger),
            );
            // Joint coordinate = displacement of the inner face from the centre along ±X = w/2.
            let joint = PrismaticJointBuilder::new(axis)
                .local_anchor1(anchor_palm)
                .local_anchor2(Vector::ZERO)
                .limits([0.5 * gripper.min_opening, 0.5 * gripper.max_opening])
                .motor_velocity(-cfg.closing_speed, motor_factor(cfg))
                .motor_max_force(cfg.grip_force)
                .contacts_enabled(false);
            joints.push(world.insert_impulse_joint(palm, finger, joint));
            if cfg.pad_patch_radius > 0.0 {
                // No locked axis: only the motor row exists. Its axis (local X of frame 1) is
                // set to the contact normal and its cap to μ·a_eff·N before every step.
                let twist = GenericJointBuilder::new(JointAxesMask::empty())
                    .local_axis1(Vector::X)
                    .motor_velocity(JointAxis::AngX, 0.0, TWIST_FACTOR)
                    .motor_max_force(JointAxis::AngX, 0.0)
                    .contacts_enabled(true)
                    .build();
                twists.push(world.insert_impulse_joint(finger, object, twist));
            }
            fingers.push(finger);
            pads.push(pad);
        }
        Ok(Self {
            palm,
            fingers: [fingers[0], fingers[1]],
            joints: [joints[0], joints[1]],
            pads: [pads[0], pads[1]],
            twist_joints: (twists.len() == 2).then(|| [twists[0], twists[1]]),
            torsional_friction: cfg.torsional_friction(),
            pose: gripper_pose,
            min_opening: gripper.min_opening,
            finger_mass: cfg.finger_mass,
        })
    }

    /// Net contact force of the object on pad `i` during the last step: unit direction (world)
    /// and magnitude (N), from the contact impulses the solver applied over the step `dt`.
    fn pad_force(&self, world: &PhysicsWorld, i: usize, dt: f64) -> (Vector, f64) {
        let pad = self.pads[i];
        let mut sum = Vector::ZERO;
        for pair in world.contact_pairs_with(pad) {
            let impulse = pair.total_impulse();
            sum += if pair.collider1 == pad {
                impulse
            } else {
                -impulse
            };
        }
        let n = sum.length();
        if n.is_finite() && n > 0.0 {
            (sum / n, n / dt)
        } else {
            (Vector::X, 0.0)
        }
    }

    /// Normal (net contact) force on each pad during the last step of length `dt` (N).
    pub fn pad_forces(&self, world: &PhysicsWorld, dt: f64) -> [f64; 2] {
        [
            self.pad_force(world, 0, dt).1,
            self.pad_force(world, 1, dt).1,
        ]
    }

    /// Refreshes the twist-friction joints for the next step: axis = direction of each pad's net
    /// contact force in the last step (in the finger's frame), cap = torsional coefficient × its
    /// magnitude. No-op when torsional friction is off.
    pub fn apply_twist_friction(&self, world: &mut PhysicsWorld, dt: f64) {
        let Some(twists) = self.twist_joints else {
            return;
        };
        for (i, handle) in twists.iter().enumerate() {
            let (normal, force) = self.pad_force(world, i, dt);
            let local = world.bodies[self.fingers[i]].rotation().inverse() * normal;
            if let Some(joint) = world.impulse_joints.get_mut(*handle, false) {
                joint
                    .data
                    .set_local_axis1(local)
                    .set_motor_max_force(JointAxis::AngX, self.torsional_friction * force);
            }
        }
    }

    /// Signed position of each finger's inner face along its own closing direction (m); their
    /// sum is the opening width.
    fn face_offsets(&self, world: &PhysicsWorld) -> [f64; 2] {
        let mut out = [0.0; 2];
        for (i, (h, side)) in self.fingers.iter().zip([1.0, -1.0]).enumerate() {
            let p = self
                .pose
                .inverse_transform_point(world.bodies[*h].translation());
            out[i] = side * p.x;
        }
        out
    }

    /// Current opening width: distance between the inner finger faces along the closing axis (m).
    pub fn width(&self, world: &PhysicsWorld) -> f64 {
        let [a, b] = self.face_offsets(world);
        a + b
    }

    /// Whether the jaws closed on nothing: the width is within `tolerance` of the minimum opening.
    pub fn is_empty(&self, world: &PhysicsWorld, tolerance: f64) -> bool {
        self.width(world) <= self.min_opening + tolerance
    }

    /// Largest finger speed along the closing axis (m/s), used to detect the stall.
    pub fn max_finger_speed(&self, world: &PhysicsWorld) -> f64 {
        let axis = self.pose.rotation * Vector::X;
        self.fingers
            .iter()
            .map(|h| world.bodies[*h].linvel().dot(axis).abs())
            .fold(0.0, f64::max)
    }

    /// Applies the mimic coupling for the next step: replaces the fingers' user forces with a
    /// centring force `−k·e − c·ė` along the closing axis on each finger, where `e` is the jaw
    /// midpoint's offset from the gripper's centre plane (see the module docs).
    pub fn apply_mimic(&self, world: &mut PhysicsWorld, dt: f64) {
        let axis = self.pose.rotation * Vector::X;
        let [l, r] = self.fingers;
        let x = |h: RigidBodyHandle| {
            self.pose
                .inverse_transform_point(world.bodies[h].translation())
                .x
        };
        let mid = 0.5 * (x(l) + x(r));
        let mid_vel = 0.5 * (world.bodies[l].linvel() + world.bodies[r].linvel()).dot(axis);
        // The midpoint carries both fingers: effective mass 2m, ω = 0.5/dt, critical damping.
        let m_eff = 2.0 * self.finger_mass;
        let omega = 0.5 / dt;
        let k = m_eff * omega * omega;
        let c = 2.0 * m_eff * omega;
        // Half the total centring force on each finger.
        let f = axis * (0.5 * (-k * mid - c * mid_vel));
        for h in [l, r] {
            let b = &mut world.bodies[h];
            b.reset_forces(false);
            b.add_force(f, false);
        }
    }
}
