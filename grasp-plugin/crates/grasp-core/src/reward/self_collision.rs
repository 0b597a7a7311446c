//! Self-collision clearance `d_self`: the minimum pairwise clearance
//! `‖c_i − c_j‖ − ρ_i − ρ_j` among the collision spheres of one arm (gripper included), over the
//! sphere pairs that *can* separate.
//!
//! A sphere model covers each link conservatively, so neighbouring links' spheres overlap at the
//! joint between them in every configuration. Counting those pairs would make `d_self` negative
//! everywhere and the term useless. The ignored pairs are computed once per robot:
//!
//! 1. **Same body**: both spheres hang off the same chain frame (the gripper's spheres count as
//!    part of the last frame, the flange's). They never move relative to each other.
//! 2. **Adjacent bodies**: their chain frames are connected by exactly one joint (frame indices
//!    differ by one).
//! 3. **Overlapping at home**: the pair overlaps at the robot's home configuration, which is
//!    collision-free by construction for a real robot, so the overlap is a modelling artefact.
//! 4. **Almost always in contact**: the pair's clearance is below [`NEAR_CONTACT_MARGIN`] (1 cm)
//!    in at least [`ALWAYS_OVERLAP_FRACTION`] of [`RANDOM_CONFIGS`] uniform random
//!    configurations (seeded, so the set is deterministic). This is the "always in collision"
//!    pass of the MoveIt setup assistant with a margin: it catches pairs two joints apart on short
//!    links whose distance is fixed by the kinematic structure, e.g. the Panda's link-5 and
//!    link-7 spheres at the wrist, which sit 1.5 mm apart in every configuration and would
//!    otherwise pin `d_self` near zero for every grasp.
//! 5. **Invariant**: the pair's clearance varies by less than [`INVARIANT_RANGE`] (1 mm) over
//!    the same random configurations. Spheres on the axis of the joint between two bodies keep a
//!    fixed distance whatever `q` is; such a pair carries no information and would only cap
//!    `d_self` (hence `r_self`) at a constant.
//!
//! 6. **Listed link pairs**: pairs of links named in an explicit ignore list (the gripper's
//!    spheres go by the pseudo-link name [`GRIPPER_LINK`]). [`default_ignored_links`] ships the
//!    list for the built-in Panda: its sphere file over-covers the elbow and the wrist, so the
//!    link-5 spheres overlap link 3 in 47 % and link 7 in 26 % of random configurations — poses
//!    the real arm's joint-4 and joint-6 limits are designed to keep apart. Without the list,
//!    64 % of random Panda configurations would score as self-colliding (3.6 % with it).
//!
//! Every other pair is checked. The rule is applied with the evaluator's gripper opening.

use nalgebra::{Isometry3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use crate::robot::{Frame, KinScratch, Robot, RobotError};

/// Number of random configurations of rule 4.
pub const RANDOM_CONFIGS: usize = 1000;
/// Fraction of random configurations from which a pair counts as always in contact (rule 4).
pub const ALWAYS_OVERLAP_FRACTION: f64 = 0.95;
/// Clearance (m) below which a pair counts as in contact for rule 4.
pub const NEAR_CONTACT_MARGIN: f64 = 0.01;
/// Clearance range (m) under which a pair counts as invariant (rule 5).
pub const INVARIANT_RANGE: f64 = 1e-3;
/// The pseudo-link name of the gripper's spheres in ignore lists.
pub const GRIPPER_LINK: &str = "gripper";

/// The link pairs of rule 6 for a robot by name: the built-in Panda's elbow and wrist pairs,
/// nothing for other robots (the UR5e's long links need no list).
pub fn default_ignored_links(robot_name: &str) -> Vec<(String, String)> {
    let pairs: &[(&str, &str)] = match robot_name {
        "panda" => &[
            ("panda_link3", "panda_link5"),
            ("panda_link5", "panda_link7"),
            ("panda_link5", GRIPPER_LINK),
        ],
        _ => &[],
    };
    pairs
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

/// The rule-6 link pairs of `robot`: a user's URDF robot's SRDF pairs
/// ([`Robot::collision_description`]), each name that is the tip link or a link below it also
/// standing for the gripper's spheres ([`GRIPPER_LINK`]); [`default_ignored_links`] for a built-in
/// robot.
pub fn robot_ignored_links(robot: &Robot) -> Vec<(String, String)> {
    let Some(d) = robot.collision_description() else {
        return default_ignored_links(robot.name());
    };
    let names = |link: &String| {
        let mut v = vec![link.clone()];
        if d.gripper_links.contains(link) {
            v.push(GRIPPER_LINK.to_string());
        }
        v
    };
    let mut out: Vec<(String, String)> = Vec::new();
    for (a, b) in &d.disabled_pairs {
        for x in names(a) {
            for y in names(b) {
                if !out.contains(&(x.clone(), y.clone())) {
                    out.push((x.clone(), y));
                }
            }
        }
    }
    out
}

/// Fixed seed of rule 4: the ignore set is a property of the robot, not of an evaluator's seed.
const IGNORE_SEED: u64 = 0x5e1f_c011;

/// Why a sphere pair is not checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum IgnoreReason {
    /// Rule 1.
    SameBody,
    /// Rule 2.
    AdjacentBodies,
    /// Rule 3.
    OverlapAtHome,
    /// Rule 4.
    AlwaysInContact,
    /// Rule 5.
    Invariant,
    /// Rule 6.
    Listed,
}

/// The checked sphere pairs of one robot, computed once.
#[derive(Debug, Clone, PartialEq)]
pub struct SelfCollisionModel {
    /// Pairs `(i, j)`, `i < j`, in [`Robot::sphere_centres`] order, that are checked.
    pairs: Vec<(u32, u32)>,
    /// How many pairs each rule removed, in [`IgnoreReason`] order.
    ignored: [usize; 6],
    /// Chain-frame index ("body") of every sphere.
    bodies: Vec<usize>,
}

/// The body (chain frame) of every sphere of `robot`: arm spheres' frames, then the last frame for
/// the gripper's spheres.
pub fn sphere_bodies(robot: &Robot) -> Vec<usize> {
    let last = robot.chain().num_frames().saturating_sub(1);
    let mut b: Vec<usize> = robot.spheres().spheres().iter().map(|s| s.frame).collect();
    b.resize(robot.num_spheres(), last);
    b
}

impl SelfCollisionModel {
    /// Applies rules 1–6 to `robot` with the gripper at `opening` metres, with the default link
    /// list of [`robot_ignored_links`].
    pub fn new(robot: &Robot, opening: f64) -> Result<Self, RobotError> {
        Self::with_ignored_links(robot, opening, &robot_ignored_links(robot))
    }

    /// Like [`SelfCollisionModel::new`] with an explicit rule-6 list of link-name pairs (either
    /// order; names that match no sphere are ignored).
    pub fn with_ignored_links(
        robot: &Robot,
        opening: f64,
        links: &[(String, String)],
    ) -> Result<Self, RobotError> {
        let n = robot.num_spheres();
        let names: Vec<&str> = robot
            .spheres()
            .spheres()
            .iter()
            .map(|s| s.link.as_str())
            .chain(std::iter::repeat(GRIPPER_LINK))
            .take(n)
            .collect();
        let listed = |i: usize, j: usize| {
            links
                .iter()
                .any(|(a, b)| (names[i] == a && names[j] == b) || (names[i] == b && names[j] == a))
        };
        let bodies = sphere_bodies(robot);
        let radii = robot.sphere_radii();
        let base = Frame::from_isometry(&Isometry3::identity());
        let mut scratch = KinScratch::new(robot);
        let mut c = vec![Vector3::zeros(); n];
        let overlap =
            |c: &[Vector3<f64>], i: usize, j: usize| (c[i] - c[j]).norm() < radii[i] + radii[j];

        robot.sphere_centres_into(&base, robot.home(), opening, &mut scratch, &mut c)?;
        let mut reason: Vec<Option<IgnoreReason>> = Vec::with_capacity(n * n.saturating_sub(1) / 2);
        let mut candidates = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let r = if bodies[i] == bodies[j] {
                    Some(IgnoreReason::SameBody)
                } else if bodies[i].abs_diff(bodies[j]) == 1 {
                    Some(IgnoreReason::AdjacentBodies)
                } else if listed(i, j) {
                    Some(IgnoreReason::Listed)
                } else if overlap(&c, i, j) {
                    Some(IgnoreReason::OverlapAtHome)
                } else {
                    candidates.push((reason.len(), i, j));
                    None
                };
                reason.push(r);
            }
        }
        let mut counts = vec![0usize; candidates.len()];
        let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); candidates.len()];
        let mut rng = StdRng::seed_from_u64(IGNORE_SEED);
        let mut q = vec![0.0; robot.dof()];
        for _ in 0..RANDOM_CONFIGS {
            for (x, v) in q.iter_mut().zip(robot.chain().variables()) {
                let (lo, hi) = v.sampling_range();
                *x = if hi > lo {
                    rng.random_range(lo..hi)
                } else {
                    lo
                };
            }
            robot.sphere_centres_into(&base, &q, opening, &mut scratch, &mut c)?;
            for (k, &(_, i, j)) in candidates.iter().enumerate() {
                let d = (c[i] - c[j]).norm() - radii[i] - radii[j];
                if d < NEAR_CONTACT_MARGIN {
                    counts[k] += 1;
                }
                range[k] = (range[k].0.min(d), range[k].1.max(d));
            }
        }
        let threshold = (ALWAYS_OVERLAP_FRACTION * RANDOM_CONFIGS as f64).ceil() as usize;
        for (k, &(slot, _, _)) in candidates.iter().enumerate() {
            if counts[k] >= threshold {
                reason[slot] = Some(IgnoreReason::AlwaysInContact);
            } else if range[k].1 - range[k].0 < INVARIANT_RANGE {
                reason[slot] = Some(IgnoreReason::Invariant);
            }
        }
        let mut pairs = Vec::new();
        let mut ignored = [0usize; 6];
        let mut slot = 0;
        for i in 0..n {
            for j in i + 1..n {
                match reason[slot] {
                    None => pairs.push((i as u32, j as u32)),
                    Some(r) => ignored[r as usize] += 1,
                }
                slot += 1;
            }
        }
        Ok(Self {
            pairs,
            ignored,
            bodies,
        })
    }

    /// The checked pairs `(i, j)`, `i < j`, indices into [`Robot::sphere_centres`].
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// How many pairs were ignored for `reason`.
    pub fn ignored(&self, reason: IgnoreReason) -> usize {
        self.ignored[reason as usize]
    }

    /// The body (chain frame) of every sphere, as used by rules 1 and 2.
    pub fn bodies(&self) -> &[usize] {
        &self.bodies
    }

    /// Whether the pair `(i, j)` (any order) is checked.
    pub fn is_checked(&self, i: usize, j: usize) -> bool {
        let (a, b) = (i.min(j) as u32, i.max(j) as u32);
        self.pairs.binary_search(&(a, b)).is_ok()
    }

    /// `d_self` and the pair attaining it, from world sphere centres and radii (both in
    /// [`Robot::sphere_centres`] order, one per sphere of the robot); `None` when no pair is
    /// checked (the term is then vacuous and scores +1, like Eq. 11 with no obstacles) or when the
    /// slices do not have one entry per sphere.
    pub fn min_clearance(
        &self,
        centres: &[Vector3<f64>],
        radii: &[f64],
    ) -> Option<(f64, (usize, usize))> {
        if centres.len() != self.bodies.len() || radii.len() != self.bodies.len() {
            return None;
        }
        let mut best: Option<(f64, (usize, usize))> = None;
        for &(i, j) in &self.pairs {
            let (i, j) = (i as usize, j as usize);
            let d = (centres[i] - centres[j]).norm() - radii[i] - radii[j];
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, (i, j)));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin;

    #[test]
    fn home_is_self_collision_free_and_rules_apply() {
        for robot in [builtin::panda(), builtin::ur5e()] {
            let g = robot.gripper().map_or(0.0, |g| g.max_opening);
            let m = SelfCollisionModel::new(&robot, g).unwrap();
            let n = robot.num_spheres();
            let total: usize = m.pairs().len()
                + [
                    IgnoreReason::SameBody,
                    IgnoreReason::AdjacentBodies,
                    IgnoreReason::OverlapAtHome,
                    IgnoreReason::AlwaysInContact,
                    IgnoreReason::Invariant,
                    IgnoreReason::Listed,
                ]
                .iter()
                .map(|r| m.ignored(*r))
                .sum::<usize>();
            assert_eq!(total, n * (n - 1) / 2);
            assert!(!m.pairs().is_empty(), "{}", robot.name());
            let c: Vec<Vector3<f64>> = robot
                .sphere_centres(&Isometry3::identity(), robot.home(), g)
                .unwrap()
                .into_iter()
                .map(|p| p.coords)
                .collect();
            let (d, _) = m.min_clearance(&c, &robot.sphere_radii()).unwrap();
            assert!(d > 0.0, "{}: home d_self {d}", robot.name());
            for &(i, j) in m.pairs() {
                assert!(m.bodies()[i as usize].abs_diff(m.bodies()[j as usize]) >= 2);
            }
        }
    }
}
