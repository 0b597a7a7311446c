//! Building the rapier world of one hold test: the object and every gripper.

use nalgebra::{Isometry3, Point3};
use rapier3d_f64::dynamics::{
    FrictionModel, RigidBodyBuilder, RigidBodyHandle, SpringCoefficients,
};
use rapier3d_f64::geometry::{ColliderBuilder, Group, InteractionGroups, InteractionTestMode};
use rapier3d_f64::math::Vector;
use rapier3d_f64::pipeline::PhysicsWorld;

use super::config::FrictionModelChoice;
use super::convert::vec_from;
use super::gripper_body::{GripperBody, OBJECT_GROUP};
use super::{HoldConfig, HoldObject, PhysicsError};
use grasp_core::robot::Gripper;

/// A ready-to-step world: a free object at the origin of its frame plus the grippers.
pub struct HoldWorld {
    /// The rapier state.
    pub world: PhysicsWorld,
    /// The object's body.
    pub object: RigidBodyHandle,
    /// The grippers, in the order they were given.
    pub grippers: Vec<GripperBody>,
}

impl HoldWorld {
    /// Builds the world. Grippers and poses must already be validated; each opens at `width`.
    pub(crate) fn new(
        object: &HoldObject,
        grippers: &[(&Gripper, Isometry3<f64>, f64)],
        cfg: &HoldConfig,
    ) -> Result<Self, PhysicsError> {
        let mut world = PhysicsWorld::new();
        // Gravity is switched on per body (object only, pulls only) via its gravity scale.
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        let ip = &mut world.integration_parameters;
        ip.dt = cfg.dt;
        ip.num_solver_iterations = cfg.solver_iterations;
        ip.length_unit = cfg.length_unit;
        // No continuous collision detection. Rapier activates it for any body moving faster than
        // half its thinnest collider per step, and an exact decomposition has slivers near the
        // axis, so it ran on nearly every step and recomputed the mass properties of all the
        // compound's parts each time (half the hold test's time on a bowl). Nothing here moves
        // fast enough to tunnel: the jaws close at 0.1 m/s (0.4 mm per step), and an object
        // pulled off its grasp has failed the test long before it crosses a wall in one step.
        ip.max_ccd_substeps = 0;
        let softness = SpringCoefficients::new(cfg.contact_frequency, cfg.contact_damping_ratio);
        ip.contact_softness = softness;
        ip.static_contact_softness = softness;
        ip.friction_model = match cfg.friction_model {
            FrictionModelChoice::Coulomb => FrictionModel::Coulomb,
            FrictionModelChoice::Simplified => FrictionModel::Simplified,
        };

        let body = world.insert_body(
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(object.mass_properties())
                .gravity_scale(0.0)
                .can_sleep(false),
        );
        let groups = InteractionGroups::new(OBJECT_GROUP, Group::ALL, InteractionTestMode::And);
        for (pose, shape) in object.parts() {
            world.insert_collider(
                ColliderBuilder::new(shape.clone())
                    .position(*pose)
                    .density(0.0)
                    .friction(cfg.friction)
                    .collision_groups(groups),
                Some(body),
            );
        }
        let mut bodies = Vec::with_capacity(grippers.len());
        for (g, pose, width) in grippers {
            bodies.push(GripperBody::insert(&mut world, body, g, pose, *width, cfg)?);
        }
        Ok(Self {
            world,
            object: body,
            grippers: bodies,
        })
    }

    /// Advances one time step of `dt` (the integration parameters' step), applying the
    /// grippers' mimic coupling and refreshing their pads' torsional friction first.
    pub fn step(&mut self, dt: f64) {
        for g in &self.grippers {
            g.apply_mimic(&mut self.world, dt);
            g.apply_twist_friction(&mut self.world, dt);
        }
        self.world.step();
    }

    /// The object's centre of mass in the object (world) frame.
    pub fn object_com(&self) -> Point3<f64> {
        Point3::from(vec_from(self.world.bodies[self.object].center_of_mass()))
    }
}
