//! The serial kinematic chain type.
//!
//! A [`Chain`] is what remains of a URDF tree after choosing a base and a tip link: the moving
//! joints on the path in order, each with the constant transform from the previous moving joint's
//! frame (all fixed joints in between are folded in), its axis and its limits.
//!
//! # Frames
//! * Frame 0 is the base link's frame.
//! * Frame `k` (1 ≤ k ≤ n) is the child-link frame of the `k`-th moving joint, i.e.
//!   `F_k = F_{k-1} · origin_k · motion_k(θ_k)`, where `origin_k` is the joint's `<origin>` with any
//!   preceding fixed joints folded in and `motion_k` is a rotation about (revolute) or translation
//!   along (prismatic) the joint's unit axis, expressed in the joint frame as URDF defines it.
//! * The tip link's frame is `F_n · tip_offset`.
//! * Every other link that hangs rigidly (through fixed joints only) off a chain link is also
//!   listed in [`Chain::links`], so collision spheres may be attached to it.

use nalgebra::Vector3;

use super::frame::Frame;

/// Kind of a moving joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis with finite limits.
    Revolute,
    /// Rotation about the axis without limits (limits are ±∞).
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

/// One independent joint variable (an entry of the configuration vector `q`).
#[derive(Debug, Clone, PartialEq)]
pub struct JointVariable {
    /// Name of the URDF joint that defines this variable.
    pub name: String,
    /// Joint kind.
    pub kind: JointKind,
    /// Lower limit (rad or m); `-∞` for continuous joints.
    pub lower: f64,
    /// Upper limit (rad or m); `+∞` for continuous joints.
    pub upper: f64,
    /// Velocity limit from the URDF (rad/s or m/s; 0 if absent).
    pub velocity: f64,
    /// Effort limit from the URDF (N·m or N; 0 if absent).
    pub effort: f64,
}

impl JointVariable {
    /// A finite range to sample seeds from: the limits where finite, `[-π, π]` for an unbounded
    /// revolute side, `[-1 m, 1 m]` for an unbounded prismatic side.
    pub fn sampling_range(&self) -> (f64, f64) {
        let wide = match self.kind {
            JointKind::Prismatic => 1.0,
            _ => std::f64::consts::PI,
        };
        let lo = if self.lower.is_finite() {
            self.lower
        } else {
            -wide
        };
        let hi = if self.upper.is_finite() {
            self.upper
        } else {
            wide
        };
        if lo <= hi { (lo, hi) } else { (hi, hi) }
    }

    /// Mid-point of [`Self::sampling_range`].
    pub fn mid(&self) -> f64 {
        let (lo, hi) = self.sampling_range();
        0.5 * (lo + hi)
    }
}

/// How a joint's axis is stored: axis-aligned axes take a cheaper rotation path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum AxisKind {
    /// ±X (sign folded into the angle).
    X(f64),
    /// ±Y.
    Y(f64),
    /// ±Z.
    Z(f64),
    /// Any other unit axis.
    General,
}

/// A moving joint on the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    /// URDF joint name.
    pub name: String,
    /// Joint kind.
    pub kind: JointKind,
    /// Constant transform from the previous moving joint's child frame (or the base link) to this
    /// joint's frame at zero motion, with intermediate fixed joints folded in.
    pub origin: Frame,
    /// Unit axis in this joint's frame.
    pub axis: Vector3<f64>,
    /// Index of the variable in `q` that drives this joint.
    pub variable: usize,
    /// Joint value is `multiplier · q[variable] + offset` (1 and 0 unless the joint mimics another).
    pub multiplier: f64,
    /// See `multiplier`.
    pub offset: f64,
    pub(crate) axis_kind: AxisKind,
}

/// A link whose pose the chain can report.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainLink {
    /// URDF link name.
    pub name: String,
    /// Index of the chain frame the link is rigidly attached to (0 = base link frame, k = child
    /// frame of the k-th moving joint).
    pub frame: usize,
    /// Constant transform from that chain frame to the link frame.
    pub offset: Frame,
}

/// A `<mimic>` relation found anywhere in the URDF (e.g. gripper fingers following a driver):
/// `joint = multiplier · driver + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct MimicRelation {
    /// The following joint.
    pub joint: String,
    /// The joint it follows.
    pub driver: String,
    /// Multiplier (URDF default 1).
    pub multiplier: f64,
    /// Offset (URDF default 0).
    pub offset: f64,
}

impl MimicRelation {
    /// The following joint's value for a given driver value.
    pub fn follow(&self, driver_value: f64) -> f64 {
        self.multiplier * driver_value + self.offset
    }
}

/// A serial kinematic chain from a base link to a tip link.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub(crate) name: String,
    pub(crate) source: String,
    pub(crate) base_link: String,
    pub(crate) tip_link: String,
    pub(crate) joints: Vec<ChainJoint>,
    pub(crate) variables: Vec<JointVariable>,
    pub(crate) links: Vec<ChainLink>,
    pub(crate) tip_offset: Frame,
    pub(crate) mimics: Vec<MimicRelation>,
}

impl Chain {
    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// File path or label the chain was loaded from.
    pub fn source(&self) -> &str {
        &self.source
    }
    /// Base link name.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }
    /// Tip link name.
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }
    /// Number of independent joint variables (length of `q`).
    pub fn dof(&self) -> usize {
        self.variables.len()
    }
    /// The independent joint variables in `q` order (base to tip).
    pub fn variables(&self) -> &[JointVariable] {
        &self.variables
    }
    /// Moving joints on the chain, base to tip (mimic joints on the chain included).
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }
    /// Number of chain frames (`joints().len() + 1`).
    pub fn num_frames(&self) -> usize {
        self.joints.len() + 1
    }
    /// Links whose pose the chain reports: the links on the path, then links rigidly attached.
    pub fn links(&self) -> &[ChainLink] {
        &self.links
    }
    /// Index of a link in [`Self::links`].
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }
    /// Constant transform from the last moving joint's frame to the tip link.
    pub fn tip_offset(&self) -> &Frame {
        &self.tip_offset
    }
    /// All `<mimic>` relations in the URDF.
    pub fn mimics(&self) -> &[MimicRelation] {
        &self.mimics
    }
    /// Lower limits in `q` order.
    pub fn lower(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.lower).collect()
    }
    /// Upper limits in `q` order.
    pub fn upper(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.upper).collect()
    }
    /// Mid-range configuration (see [`JointVariable::mid`]).
    pub fn mid(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.mid()).collect()
    }
    /// Clamps `q` into the joint limits in place (continuous joints untouched).
    pub fn clamp(&self, q: &mut [f64]) {
        for (x, v) in q.iter_mut().zip(&self.variables) {
            *x = x.clamp(v.lower, v.upper);
        }
    }
    /// Whether every entry of `q` is within its limits (inclusive) and `q` has the right length.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof()
            && q.iter()
                .zip(&self.variables)
                .all(|(x, v)| *x >= v.lower && *x <= v.upper)
    }

    /// Checks the length and finiteness of a configuration.
    pub(crate) fn check_q(&self, q: &[f64]) -> Result<(), super::RobotError> {
        if q.len() != self.dof() {
            return Err(super::RobotError::DofMismatch {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if q.iter().any(|x| !x.is_finite()) {
            return Err(super::RobotError::NonFiniteInput {
                what: "joint value",
            });
        }
        Ok(())
    }
}
