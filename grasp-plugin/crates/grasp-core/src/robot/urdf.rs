//! Building a [`Chain`] from a URDF description (parsed by `urdf-rs`).
//!
//! The URDF tree is validated as a whole (unique names, every joint's links exist, at most one
//! parent per link, no cycles) and then only the path from the chosen base link to the chosen tip
//! link is turned into a chain. Fixed joints on the path are folded into the next moving joint's
//! constant origin; links hanging off the path through fixed joints are kept as attached links.
//! All failures are reported as [`RobotError`] values naming the source and the element; nothing
//! here panics on malformed input.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::Vector3;

use super::RobotError;
use super::chain::{
    AxisKind, Chain, ChainJoint, ChainLink, JointKind, JointVariable, MimicRelation,
};
use super::frame::Frame;

/// Parses URDF XML with urdf-rs, mapping its error to [`RobotError::Urdf`].
pub fn parse_urdf_str(xml: &str, source_name: &str) -> Result<urdf_rs::Robot, RobotError> {
    urdf_rs::read_from_string(xml).map_err(|e| RobotError::Urdf {
        source_name: source_name.to_string(),
        message: e.to_string(),
    })
}

/// Reads and parses a URDF file.
pub fn parse_urdf_file(path: impl AsRef<Path>) -> Result<(urdf_rs::Robot, String), RobotError> {
    let name = path.as_ref().display().to_string();
    let xml = std::fs::read_to_string(path.as_ref()).map_err(|e| RobotError::Io {
        source_name: name.clone(),
        message: e.to_string(),
    })?;
    Ok((parse_urdf_str(&xml, &name)?, name))
}

/// Builds the chain `base_link → tip_link` from URDF XML. `source_name` labels errors (use the
/// file name, or something like `"<inline>"`).
pub fn chain_from_urdf_str(
    xml: &str,
    source_name: &str,
    base_link: &str,
    tip_link: &str,
) -> Result<Chain, RobotError> {
    let robot = parse_urdf_str(xml, source_name)?;
    chain_from_model(&robot, source_name, base_link, tip_link)
}

/// Builds the chain `base_link → tip_link` from a URDF file.
pub fn chain_from_urdf_file(
    path: impl AsRef<Path>,
    base_link: &str,
    tip_link: &str,
) -> Result<Chain, RobotError> {
    let (robot, name) = parse_urdf_file(path)?;
    chain_from_model(&robot, &name, base_link, tip_link)
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn non_finite(source: &str, element: String, field: &str) -> RobotError {
    RobotError::NonFinite {
        source_name: source.to_string(),
        element,
        field: field.to_string(),
    }
}

/// Validated tree structure: link name → index, child link → parent joint index.
pub(crate) struct Tree<'a> {
    pub(crate) robot: &'a urdf_rs::Robot,
    pub(crate) parent_joint: HashMap<&'a str, usize>,
    pub(crate) link_set: HashSet<&'a str>,
}

/// Checks names, link references, single parents and acyclicity of the whole URDF tree.
pub(crate) fn validate_tree<'a>(
    robot: &'a urdf_rs::Robot,
    source: &str,
) -> Result<Tree<'a>, RobotError> {
    let mut link_set = HashSet::new();
    for l in &robot.links {
        if !link_set.insert(l.name.as_str()) {
            return Err(RobotError::DuplicateName {
                source_name: source.into(),
                kind: "link",
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names = HashSet::new();
    let mut parent_joint: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if !joint_names.insert(j.name.as_str()) {
            return Err(RobotError::DuplicateName {
                source_name: source.into(),
                kind: "joint",
                name: j.name.clone(),
            });
        }
        for (link, role) in [(&j.parent.link, "parent"), (&j.child.link, "child")] {
            if !link_set.contains(link.as_str()) {
                return Err(RobotError::MissingLink {
                    source_name: source.into(),
                    link: link.clone(),
                    context: format!("{role} of joint '{}'", j.name),
                });
            }
        }
        if let Some(&prev) = parent_joint.get(j.child.link.as_str()) {
            return Err(RobotError::MultipleParents {
                source_name: source.into(),
                link: j.child.link.clone(),
                first: robot.joints[prev].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint.insert(j.child.link.as_str(), i);
    }
    // With at most one parent per link, a cycle is a parent walk that never reaches a root.
    // Links already proven to reach a root are memoised so the check is linear overall.
    let mut reaches_root: HashSet<&str> = HashSet::new();
    for l in &robot.links {
        let mut walk: Vec<&str> = Vec::new();
        let mut seen: HashSet<&str> = HashSet::new();
        let mut cur = l.name.as_str();
        loop {
            if reaches_root.contains(cur) {
                break;
            }
            if !seen.insert(cur) {
                return Err(RobotError::Cycle {
                    source_name: source.into(),
                    link: cur.to_string(),
                });
            }
            walk.push(cur);
            match parent_joint.get(cur) {
                Some(&ji) => cur = robot.joints[ji].parent.link.as_str(),
                None => break,
            }
        }
        reaches_root.extend(walk);
    }
    Ok(Tree {
        robot,
        parent_joint,
        link_set,
    })
}

/// Joint path from `base` to `tip` (base-side first), as indices into `robot.joints`.
pub(crate) fn joint_path(
    tree: &Tree<'_>,
    source: &str,
    base: &str,
    tip: &str,
) -> Result<Vec<usize>, RobotError> {
    for (link, role) in [(base, "base link"), (tip, "tip link")] {
        if !tree.link_set.contains(link) {
            return Err(RobotError::MissingLink {
                source_name: source.into(),
                link: link.into(),
                context: role.into(),
            });
        }
    }
    let mut path = Vec::new();
    let mut cur = tip;
    while cur != base {
        match tree.parent_joint.get(cur) {
            Some(&ji) => {
                path.push(ji);
                cur = tree.robot.joints[ji].parent.link.as_str();
            }
            None => {
                return Err(RobotError::NotDownstream {
                    source_name: source.into(),
                    base: base.into(),
                    tip: tip.into(),
                });
            }
        }
    }
    path.reverse();
    Ok(path)
}

fn classify_axis(a: &Vector3<f64>) -> AxisKind {
    const EPS: f64 = 1e-12;
    for (i, make) in [
        (0usize, AxisKind::X as fn(f64) -> AxisKind),
        (1, AxisKind::Y),
        (2, AxisKind::Z),
    ] {
        let others = (0..3).filter(|&k| k != i).all(|k| a[k].abs() < EPS);
        if others && (a[i].abs() - 1.0).abs() < EPS {
            return make(a[i].signum());
        }
    }
    AxisKind::General
}

/// Builds a chain from an already parsed URDF model.
pub fn chain_from_model(
    robot: &urdf_rs::Robot,
    source: &str,
    base_link: &str,
    tip_link: &str,
) -> Result<Chain, RobotError> {
    let tree = validate_tree(robot, source)?;
    let path = joint_path(&tree, source, base_link, tip_link)?;
    let joint_by_name: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.name.as_str(), j)).collect();

    // Mimic relations of the whole file (kept for grippers), validated for unknown drivers.
    let mut mimics = Vec::new();
    for j in &robot.joints {
        if let Some(m) = &j.mimic {
            if !joint_by_name.contains_key(m.joint.as_str()) {
                return Err(RobotError::UnknownMimicDriver {
                    source_name: source.into(),
                    joint: j.name.clone(),
                    driver: m.joint.clone(),
                });
            }
            let multiplier = m.multiplier.unwrap_or(1.0);
            let offset = m.offset.unwrap_or(0.0);
            if !multiplier.is_finite() || !offset.is_finite() {
                return Err(non_finite(source, format!("joint '{}'", j.name), "mimic"));
            }
            mimics.push(MimicRelation {
                joint: j.name.clone(),
                driver: m.joint.clone(),
                multiplier,
                offset,
            });
        }
    }

    let moving_on_path: HashSet<&str> = path
        .iter()
        .map(|&ji| &robot.joints[ji])
        .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .map(|j| j.name.as_str())
        .collect();

    let mut joints: Vec<ChainJoint> = Vec::new();
    let mut variables: Vec<JointVariable> = Vec::new();
    let mut links = vec![ChainLink {
        name: base_link.to_string(),
        frame: 0,
        offset: Frame::identity(),
    }];
    let mut pending = Frame::identity();
    // Mimic joints on the path whose driver is also a moving path joint: resolved after all
    // independent variables are known. (joint index in `joints`, driver name, mult, offset)
    let mut dependent: Vec<(usize, String, f64, f64)> = Vec::new();

    for &ji in &path {
        let j = &robot.joints[ji];
        let element = || format!("joint '{}'", j.name);
        if !finite3(&j.origin.xyz.0) {
            return Err(non_finite(source, element(), "origin xyz"));
        }
        if !finite3(&j.origin.rpy.0) {
            return Err(non_finite(source, element(), "origin rpy"));
        }
        let origin = Frame::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending = pending.mul(&origin);
                links.push(ChainLink {
                    name: j.child.link.clone(),
                    frame: joints.len(),
                    offset: pending,
                });
                continue;
            }
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(RobotError::UnsupportedJoint {
                    source_name: source.into(),
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        if !finite3(&j.axis.xyz.0) {
            return Err(non_finite(source, element(), "axis"));
        }
        let axis = Vector3::from(j.axis.xyz.0);
        let norm = axis.norm();
        if norm < 1e-9 {
            return Err(RobotError::ZeroAxis {
                source_name: source.into(),
                joint: j.name.clone(),
            });
        }
        let axis = axis / norm;
        let (lower, upper) = if kind == JointKind::Continuous {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            let (lo, hi) = (j.limit.lower, j.limit.upper);
            // ±∞ is how urdf-rs reports an omitted limit in URDF ≥ 1.2; anything else must be finite.
            if lo.is_nan() || lo == f64::INFINITY {
                return Err(non_finite(source, element(), "limit lower"));
            }
            if hi.is_nan() || hi == f64::NEG_INFINITY {
                return Err(non_finite(source, element(), "limit upper"));
            }
            if lo > hi {
                return Err(RobotError::InvalidLimits {
                    source_name: source.into(),
                    joint: j.name.clone(),
                    lower: lo,
                    upper: hi,
                });
            }
            (lo, hi)
        };
        for (v, field) in [
            (j.limit.velocity, "limit velocity"),
            (j.limit.effort, "limit effort"),
        ] {
            if v.is_nan() {
                return Err(non_finite(source, element(), field));
            }
        }
        let joint_origin = pending.mul(&origin);
        pending = Frame::identity();
        let idx = joints.len();
        let mut variable = usize::MAX;
        match &j.mimic {
            Some(m) if moving_on_path.contains(m.joint.as_str()) && m.joint != j.name => {
                dependent.push((
                    idx,
                    m.joint.clone(),
                    m.multiplier.unwrap_or(1.0),
                    m.offset.unwrap_or(0.0),
                ));
            }
            _ => {
                // Independent joint (a mimic joint whose driver is off the chain is its own variable).
                variable = variables.len();
                variables.push(JointVariable {
                    name: j.name.clone(),
                    kind,
                    lower,
                    upper,
                    velocity: j.limit.velocity,
                    effort: j.limit.effort,
                });
            }
        }
        joints.push(ChainJoint {
            name: j.name.clone(),
            kind,
            origin: joint_origin,
            axis,
            variable,
            multiplier: 1.0,
            offset: 0.0,
            axis_kind: classify_axis(&axis),
        });
        links.push(ChainLink {
            name: j.child.link.clone(),
            frame: joints.len(),
            offset: Frame::identity(),
        });
    }

    // Resolve mimic chains (a mimic of a mimic composes); bounded so a mimic loop cannot hang.
    for _ in 0..=dependent.len() {
        let mut progress = false;
        for (idx, driver, mult, off) in &dependent {
            if joints[*idx].variable != usize::MAX {
                continue;
            }
            if let Some(d) = joints.iter().find(|c| &c.name == driver)
                && d.variable != usize::MAX
            {
                let (dv, dm, doff) = (d.variable, d.multiplier, d.offset);
                let c = &mut joints[*idx];
                c.variable = dv;
                c.multiplier = mult * dm;
                c.offset = mult * doff + off;
                progress = true;
            }
        }
        if !progress {
            break;
        }
    }
    if let Some(c) = joints.iter().find(|c| c.variable == usize::MAX) {
        // Only a mimic loop among path joints gets here.
        return Err(RobotError::Cycle {
            source_name: source.into(),
            link: format!("mimic loop at joint '{}'", c.name),
        });
    }
    if variables.is_empty() {
        return Err(RobotError::NoActuatedJoints {
            source_name: source.into(),
            base: base_link.into(),
            tip: tip_link.into(),
        });
    }

    // Links attached rigidly to path links through fixed joints (breadth-first).
    let on_path: HashSet<String> = links.iter().map(|l| l.name.clone()).collect();
    let mut queue: Vec<ChainLink> = links.clone();
    while let Some(parent) = queue.pop() {
        for j in &robot.joints {
            if j.parent.link != parent.name
                || !matches!(j.joint_type, urdf_rs::JointType::Fixed)
                || on_path.contains(&j.child.link)
            {
                continue;
            }
            if !finite3(&j.origin.xyz.0) || !finite3(&j.origin.rpy.0) {
                return Err(non_finite(source, format!("joint '{}'", j.name), "origin"));
            }
            let offset = parent
                .offset
                .mul(&Frame::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
            let l = ChainLink {
                name: j.child.link.clone(),
                frame: parent.frame,
                offset,
            };
            links.push(l.clone());
            queue.push(l);
        }
    }

    Ok(Chain {
        name: robot.name.clone(),
        source: source.to_string(),
        base_link: base_link.to_string(),
        tip_link: tip_link.to_string(),
        joints,
        variables,
        links,
        tip_offset: pending,
        mimics,
    })
}
