#![warn(missing_docs)]

//! Robot arms for grasp steering: URDF kinematic chains, batch forward kinematics, the
//! world-frame geometric Jacobian, multi-start damped-least-squares IK, collision spheres and
//! parallel-jaw grippers. This is the embodiment the paper's Sec. IV works with: the damped
//! least-squares step of Eq. 10 ([`dls`]), which the IK solver ([`ik`]) iterates and the local
//! refinement of Sec. IV-B takes once, and the two things the reachability and collision
//! rewards of Sec. IV-C are computed from, the IK residual `e_IK` and the collision spheres
//! ([`spheres`]).
//!
//! May depend on [`crate::io`] (the link meshes spheres are fitted to) and `manifolds` (the
//! SO(3) logarithm); not on scenes, objects or rewards: the world reaches a robot only as a
//! base pose and IK targets.
//!
//! # Frames
//! * **World**: the scene frame. Each robot is placed by a *base pose* `T_world_base`, passed to
//!   every FK/IK call.
//! * **Base**: the chain's base link (`panda_link0`, UR5e `base` in the standard DH convention).
//! * **Flange**: the chain's tip link (`panda_link8`, `tool0`).
//! * **Gripper base**: `flange · mount`, the GraspGen gripper frame documented in [`gripper`]
//!   (+Z approach, X closing axis, origin where the gripper meets the flange).
//! * **Tool**: `flange · mount · tool`; IK drives this frame onto the target. `tool` is the
//!   identity for the shipped robots, so a GraspGen grasp pose is an IK target as-is; use
//!   [`Robot::with_tool`] with the gripper's TCP to target TCP poses instead.
//!
//! Joint values are radians (revolute) and metres (prismatic), in [`chain::Chain::variables`]
//! order. Poses are `Isometry3<f64>`; hot loops use [`frame::Frame`] (rotation matrix +
//! translation) to avoid quaternion conversions.
//!
//! # Example
//! ```
//! use grasp_core::robot::{builtin, ik::IkConfig};
//! use nalgebra::Isometry3;
//! let panda = builtin::panda();
//! let base = Isometry3::identity();
//! let target = panda.fk_tool(&base, panda.home()).unwrap();
//! let sol = panda.ik(&base, &target, &IkConfig::default()).unwrap();
//! assert!(sol.reachable);
//! ```

pub mod builtin;
pub mod chain;
pub mod cover;
pub mod dls;
mod error;
pub mod fk;
pub mod frame;
pub mod gripper;
pub mod ik;
pub mod jacobian;
pub mod meshes;
pub mod package_path;
pub mod primitive_mesh;
pub mod spheres;
pub mod srdf;
pub mod urdf;
pub mod user_robot;

use std::path::Path;
use std::sync::Arc;

use nalgebra::{Isometry3, Matrix6xX, Point3, Vector3, Vector6};
use rayon::prelude::*;

pub use chain::{Chain, ChainJoint, ChainLink, JointKind, JointVariable, MimicRelation};
pub use error::RobotError;
pub use frame::{Frame, so3_log};
pub use gripper::{BoxSolid, Gripper};
pub use ik::{DualAssignment, IkConfig, IkSolution, IkStart, dual_assign};
pub use spheres::{Sphere, SphereFile, SphereModel};
pub use user_robot::{CollisionDescription, UrdfRobotConfig};

/// A robot arm: kinematic chain, collision spheres, optional gripper and tool offset.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    name: String,
    chain: Chain,
    spheres: SphereModel,
    gripper: Option<Gripper>,
    mount: Isometry3<f64>,
    tool: Isometry3<f64>,
    home: Vec<f64>,
    /// `mount · tool` as a [`Frame`], cached because every FK call applies it.
    tool_frame: Frame,
    /// `mount` as a [`Frame`], for gripper spheres.
    mount_frame: Frame,
    /// Collision meshes and SRDF pairs of a robot loaded from a user's URDF; `None` for the
    /// built-in robots, whose meshes and lists are looked up by name.
    collision: Option<Arc<CollisionDescription>>,
}

/// Reusable buffers for allocation-free per-configuration calls (sphere centres).
#[derive(Debug, Clone, Default)]
pub struct KinScratch {
    frames: Vec<Frame>,
}

impl KinScratch {
    /// Buffers sized for `robot`.
    pub fn new(robot: &Robot) -> Self {
        Self {
            frames: vec![Frame::identity(); robot.chain.num_frames()],
        }
    }
}

impl Robot {
    /// A bare robot from a chain: no spheres, no gripper, identity mount and tool, home at
    /// mid-range.
    pub fn new(name: &str, chain: Chain) -> Self {
        let home = chain.mid();
        Self {
            name: name.to_string(),
            chain,
            spheres: SphereModel::empty(),
            gripper: None,
            mount: Isometry3::identity(),
            tool: Isometry3::identity(),
            home,
            tool_frame: Frame::identity(),
            mount_frame: Frame::identity(),
            collision: None,
        }
    }

    /// Loads a robot from URDF XML, with collision spheres derived from the URDF's collision
    /// geometry (relative mesh names cannot be resolved from a string and are skipped; load the
    /// file with [`Robot::from_urdf_file`] to cover them). Replace them with a
    /// hand-written file through [`Robot::with_spheres`].
    pub fn from_urdf_str(
        xml: &str,
        source_name: &str,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Self, RobotError> {
        Self::from_urdf_in(xml, source_name, base_link, tip_link, None)
    }

    /// Shared by the string and file loaders; `urdf_dir` resolves mesh collision files.
    fn from_urdf_in(
        xml: &str,
        source_name: &str,
        base_link: &str,
        tip_link: &str,
        urdf_dir: Option<&Path>,
    ) -> Result<Self, RobotError> {
        let model = urdf::parse_urdf_str(xml, source_name)?;
        let chain = urdf::chain_from_model(&model, source_name, base_link, tip_link)?;
        let (spheres, _skipped) =
            SphereModel::from_urdf_collision_in(&model, source_name, &chain, urdf_dir)?;
        let name = if model.name.is_empty() {
            source_name.to_string()
        } else {
            model.name.clone()
        };
        Ok(Self::new(&name, chain).with_spheres(spheres))
    }

    /// Like [`Robot::from_urdf_str`] for a file.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Self, RobotError> {
        let name = path.as_ref().display().to_string();
        let xml = std::fs::read_to_string(path.as_ref()).map_err(|e| RobotError::Io {
            source_name: name.clone(),
            message: e.to_string(),
        })?;
        Self::from_urdf_in(&xml, &name, base_link, tip_link, path.as_ref().parent())
    }

    /// Attaches the collision description of a user's URDF robot: its collision meshes (for the
    /// exact judges) and SRDF pairs (for `d_self`) then replace any lookup by the robot's name.
    pub fn with_collision_description(mut self, description: CollisionDescription) -> Self {
        self.collision = Some(Arc::new(description));
        self
    }

    /// The collision description of a user's URDF robot (`None` for the built-in robots).
    pub fn collision_description(&self) -> Option<&CollisionDescription> {
        self.collision.as_deref()
    }

    /// Replaces the collision spheres.
    pub fn with_spheres(mut self, spheres: SphereModel) -> Self {
        self.spheres = spheres;
        self
    }

    /// Attaches a gripper; `mount` is the gripper-base pose in the flange (tip link) frame.
    pub fn with_gripper(mut self, gripper: Gripper, mount: Isometry3<f64>) -> Self {
        self.gripper = Some(gripper);
        self.mount = mount;
        self.refresh();
        self
    }

    /// Sets the tool pose in the gripper-base frame (identity by default).
    pub fn with_tool(mut self, tool: Isometry3<f64>) -> Self {
        self.tool = tool;
        self.refresh();
        self
    }

    /// Sets the home configuration (first IK seed). Must have the right length and be within limits.
    pub fn with_home(mut self, home: Vec<f64>) -> Result<Self, RobotError> {
        self.chain.check_q(&home)?;
        if !self.chain.within_limits(&home) {
            return Err(RobotError::InvalidConfig {
                what: "home configuration",
                message: "outside joint limits".into(),
            });
        }
        self.home = home;
        Ok(self)
    }

    fn refresh(&mut self) {
        self.mount_frame = Frame::from_isometry(&self.mount);
        self.tool_frame = Frame::from_isometry(&(self.mount * self.tool));
    }

    /// Robot name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The kinematic chain (base link → flange).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// Number of joint variables.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }
    /// Arm collision spheres.
    pub fn spheres(&self) -> &SphereModel {
        &self.spheres
    }
    /// The gripper, if any.
    pub fn gripper(&self) -> Option<&Gripper> {
        self.gripper.as_ref()
    }
    /// Gripper-base pose in the flange frame.
    pub fn mount(&self) -> &Isometry3<f64> {
        &self.mount
    }
    /// Tool pose in the gripper-base frame.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }
    /// Tool pose in the flange frame (`mount · tool`).
    pub fn tool_offset(&self) -> Isometry3<f64> {
        self.mount * self.tool
    }
    /// Home configuration.
    pub fn home(&self) -> &[f64] {
        &self.home
    }
    pub(crate) fn tool_frame(&self) -> &Frame {
        &self.tool_frame
    }

    /// Tool pose in the world.
    pub fn fk_tool(&self, base: &Isometry3<f64>, q: &[f64]) -> Result<Isometry3<f64>, RobotError> {
        Ok(self
            .fk_tool_frame(&Frame::from_isometry(base), q)?
            .to_isometry())
    }

    /// Tool frame in the world as a [`Frame`]. Allocation-free.
    pub fn fk_tool_frame(&self, base: &Frame, q: &[f64]) -> Result<Frame, RobotError> {
        self.chain.fk_frame(base, q, &self.tool_frame)
    }

    /// Flange (tip link) pose in the world.
    pub fn fk_flange(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<Isometry3<f64>, RobotError> {
        Ok(self
            .chain
            .fk_frame(&Frame::from_isometry(base), q, &Frame::identity())?
            .to_isometry())
    }

    /// Gripper TCP pose in the world (`flange · mount · tcp`); `None` without a gripper.
    pub fn tcp_pose(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<Option<Isometry3<f64>>, RobotError> {
        match &self.gripper {
            None => Ok(None),
            Some(g) => Ok(Some(self.fk_flange(base, q)? * self.mount * g.tcp())),
        }
    }

    /// Tool pose and its 6×n world-frame Jacobian `[linear; angular]` (see [`jacobian`]).
    pub fn fk_tool_jacobian(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<(Isometry3<f64>, Matrix6xX<f64>), RobotError> {
        let mut cols = vec![Vector6::zeros(); self.dof()];
        let t = self.fk_tool_jacobian_into(&Frame::from_isometry(base), q, &mut cols)?;
        Ok((t.to_isometry(), Matrix6xX::from_columns(&cols)))
    }

    /// Tool frame and Jacobian columns into `jac` (length `dof()`). Allocation-free.
    pub fn fk_tool_jacobian_into(
        &self,
        base: &Frame,
        q: &[f64],
        jac: &mut [Vector6<f64>],
    ) -> Result<Frame, RobotError> {
        self.chain.fk_jacobian_into(base, q, &self.tool_frame, jac)
    }

    /// World poses of every chain link ([`Chain::links`] order).
    pub fn link_poses(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<Vec<Isometry3<f64>>, RobotError> {
        self.chain.link_poses(base, q)
    }

    /// Total number of collision spheres: arm spheres then gripper spheres.
    pub fn num_spheres(&self) -> usize {
        self.spheres.len() + self.gripper.as_ref().map_or(0, |g| g.num_spheres())
    }

    /// Radii of all collision spheres, in the order of [`Robot::sphere_centres`].
    pub fn sphere_radii(&self) -> Vec<f64> {
        let mut r: Vec<f64> = self.spheres.spheres().iter().map(|s| s.radius).collect();
        if let Some(g) = &self.gripper {
            // Radii do not depend on the opening; any valid width gives them.
            let _ = g.spheres_into(g.min_opening, &mut |_, rad| r.push(rad));
        }
        r
    }

    /// World centres of all collision spheres (arm, then gripper at `opening` metres) in one
    /// configuration. Allocation-free given `scratch` and `out` of length [`Robot::num_spheres`].
    pub fn sphere_centres_into(
        &self,
        base: &Frame,
        q: &[f64],
        opening: f64,
        scratch: &mut KinScratch,
        out: &mut [Vector3<f64>],
    ) -> Result<(), RobotError> {
        self.chain.check_q(q)?;
        if out.len() != self.num_spheres() {
            return Err(RobotError::InvalidConfig {
                what: "sphere buffer",
                message: format!("length {} != num_spheres {}", out.len(), self.num_spheres()),
            });
        }
        scratch
            .frames
            .resize(self.chain.num_frames(), Frame::identity());
        self.chain.frames_unchecked(base, q, &mut scratch.frames);
        let n_arm = self.spheres.len();
        self.spheres
            .centres_into(&scratch.frames, &mut out[..n_arm]);
        if let Some(g) = &self.gripper {
            let n = scratch.frames.len() - 1;
            let gripper_base = scratch.frames[n]
                .mul(self.chain.tip_offset())
                .mul(&self.mount_frame);
            let mut k = n_arm;
            g.spheres_into(opening, &mut |c, _| {
                out[k] = gripper_base.transform_vec(&c);
                k += 1;
            })?;
        }
        Ok(())
    }

    /// World centres of all collision spheres in one configuration.
    pub fn sphere_centres(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
        opening: f64,
    ) -> Result<Vec<Point3<f64>>, RobotError> {
        let mut out = vec![Vector3::zeros(); self.num_spheres()];
        let mut scratch = KinScratch::new(self);
        self.sphere_centres_into(
            &Frame::from_isometry(base),
            q,
            opening,
            &mut scratch,
            &mut out,
        )?;
        Ok(out.into_iter().map(Point3::from).collect())
    }

    /// Tool poses for a batch of configurations (parallel; output in input order).
    pub fn fk_tool_batch<Q: AsRef<[f64]> + Sync>(
        &self,
        base: &Isometry3<f64>,
        qs: &[Q],
    ) -> Result<Vec<Isometry3<f64>>, RobotError> {
        let b = Frame::from_isometry(base);
        qs.par_iter()
            .map(|q| Ok(self.fk_tool_frame(&b, q.as_ref())?.to_isometry()))
            .collect()
    }

    /// Link poses for a batch of configurations (parallel; output in input order).
    pub fn link_poses_batch<Q: AsRef<[f64]> + Sync>(
        &self,
        base: &Isometry3<f64>,
        qs: &[Q],
    ) -> Result<Vec<Vec<Isometry3<f64>>>, RobotError> {
        qs.par_iter()
            .map(|q| self.link_poses(base, q.as_ref()))
            .collect()
    }

    /// Sphere centres for a batch of configurations, flattened: configuration `i`'s spheres are
    /// `out[i * num_spheres() .. (i + 1) * num_spheres()]` (parallel; deterministic order).
    pub fn sphere_centres_batch<Q: AsRef<[f64]> + Sync>(
        &self,
        base: &Isometry3<f64>,
        qs: &[Q],
        opening: f64,
    ) -> Result<Vec<Point3<f64>>, RobotError> {
        let stride = self.num_spheres();
        if stride == 0 {
            for q in qs {
                self.chain.check_q(q.as_ref())?;
            }
            return Ok(Vec::new());
        }
        let b = Frame::from_isometry(base);
        let mut out = vec![Vector3::zeros(); stride * qs.len()];
        out.par_chunks_mut(stride)
            .zip(qs.par_iter())
            .try_for_each_init(
                || KinScratch::new(self),
                |scratch, (chunk, q)| {
                    self.sphere_centres_into(&b, q.as_ref(), opening, scratch, chunk)
                },
            )?;
        Ok(out.into_iter().map(Point3::from).collect())
    }
}
