//! The shipped robots' collision meshes (`grasp-plugin/robots/meshes/`, embedded) and the
//! sphere files derived from them.
//!
//! The meshes are robosuite 1.5.2's collision meshes (Franka's, Universal Robots' and Robotiq's
//! published descriptions; sources and licences in `grasp-plugin/robots/README.md`), moved into
//! this project's link frames by `tools/robot_meshes/import_meshes.py`, which checked that each
//! mesh-to-link transform is constant over random joint configurations. Arm meshes are in their
//! link's frame; gripper meshes in the gripper frame of [`super::gripper`].
//!
//! [`derived_sphere_file`] regenerates `panda_spheres.toml` and `ur5e_spheres.toml` from them
//! with [`super::cover`] (`steer2grasp-lab spheres`); a test checks the shipped files equal it.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use super::cover::{
    Ball, CoverConfig, Triangle, allocate, clip_halfspace, sphere_file_text, transform_triangles,
    triangles_of,
};
use super::frame::Frame;
use crate::io::mesh::{TriangleMesh, parse_stl};

macro_rules! mesh {
    ($path:literal) => {
        (
            $path,
            include_bytes!(concat!("../../../../robots/meshes/", $path)) as &[u8],
        )
    };
}

/// Panda arm meshes: (link, file).
const PANDA_LINKS: &[(&str, (&str, &[u8]))] = &[
    ("panda_link0", mesh!("panda/link0.stl")),
    ("panda_link1", mesh!("panda/link1.stl")),
    ("panda_link2", mesh!("panda/link2.stl")),
    ("panda_link3", mesh!("panda/link3.stl")),
    ("panda_link4", mesh!("panda/link4.stl")),
    ("panda_link5", mesh!("panda/link5.stl")),
    ("panda_link6", mesh!("panda/link6.stl")),
    ("panda_link7", mesh!("panda/link7.stl")),
];

/// UR5e arm meshes: (link, file).
const UR5E_LINKS: &[(&str, (&str, &[u8]))] = &[
    ("base", mesh!("ur5e/base.stl")),
    ("shoulder_link", mesh!("ur5e/shoulder.stl")),
    ("upper_arm_link", mesh!("ur5e/upperarm.stl")),
    ("forearm_link", mesh!("ur5e/forearm.stl")),
    ("wrist_1_link", mesh!("ur5e/wrist1.stl")),
    ("wrist_2_link", mesh!("ur5e/wrist2.stl")),
    ("wrist_3_link", mesh!("ur5e/wrist3.stl")),
];

const FRANKA_HAND: (&str, &[u8]) = mesh!("franka_hand/hand.stl");
const FRANKA_FINGER: (&str, &[u8]) = mesh!("franka_hand/finger.stl");
const ROBOTIQ_BASE: (&str, &[u8]) = mesh!("robotiq_2f85/base.stl");
const ROBOTIQ_COUPLING: (&str, &[u8]) = mesh!("robotiq_2f85/coupling.stl");
const ROBOTIQ_OPENINGS: &str = include_str!("../../../../robots/meshes/robotiq_2f85/openings.json");
const ROBOTIQ_FINGERS: &[(&str, &[u8])] = &[
    mesh!("robotiq_2f85/fingers_001mm.stl"),
    mesh!("robotiq_2f85/fingers_024mm.stl"),
    mesh!("robotiq_2f85/fingers_046mm.stl"),
    mesh!("robotiq_2f85/fingers_067mm.stl"),
    mesh!("robotiq_2f85/fingers_085mm.stl"),
];

/// Sphere budget of the derived Panda file (the hand-placed file had 34).
pub const PANDA_SPHERE_BUDGET: usize = 34;
/// Sphere budget of the derived UR5e file (the hand-placed file had 23).
pub const UR5E_SPHERE_BUDGET: usize = 23;

/// The Panda flange-to-gripper transform: 0.107 m past joint 7, then the mount `Rz(+π/4)`.
fn panda_gripper_in_link7() -> Frame {
    Frame::from_isometry(&nalgebra::Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.107),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4),
    ))
}

fn parse(file: (&str, &[u8])) -> TriangleMesh {
    // The embedded files are fixed at compile time and parsed by the test suite.
    parse_stl(file.1, Path::new(file.0)).expect("embedded robot mesh is valid STL")
}

/// The collision meshes of a shipped arm (`"panda"`, `"ur5e"`), one per link, each in its
/// link's frame (metres). The grippers' meshes are in [`gripper_meshes`].
pub fn link_meshes(robot: &str) -> Option<Vec<(String, TriangleMesh)>> {
    let table = match robot {
        "panda" => PANDA_LINKS,
        "ur5e" => UR5E_LINKS,
        _ => return None,
    };
    Some(
        table
            .iter()
            .map(|(link, file)| (link.to_string(), parse(*file)))
            .collect(),
    )
}

/// The surface each link's spheres must cover, in the link's frame: the link's mesh, and for the
/// Panda's `panda_link7` also the part of the Franka Hand housing behind the flange plane
/// (`z < 0` in the gripper frame), which the gripper's palm box (from the flange on) leaves out.
pub fn cover_surfaces(robot: &str) -> Option<Vec<(String, Vec<Triangle>)>> {
    let mut out: Vec<(String, Vec<Triangle>)> = link_meshes(robot)?
        .into_iter()
        .map(|(l, m)| (l, triangles_of(&m)))
        .collect();
    if robot == "panda" {
        let hand = triangles_of(&parse(FRANKA_HAND));
        let behind = clip_halfspace(&hand, &Vector3::z(), 0.0);
        let extra = transform_triangles(&behind, &panda_gripper_in_link7());
        if let Some((_, t)) = out.iter_mut().find(|(l, _)| l == "panda_link7") {
            t.extend(extra);
        }
    }
    Some(out)
}

/// The shipped grippers' collision meshes (`"franka_hand"`, `"robotiq_2f85"`) posed at a few
/// opening widths: (opening in m, every part's triangles in the gripper frame). The Franka
/// Hand's fingers translate; the Robotiq 2F-85's linkage was posed by MuJoCo at the listed
/// driver angles, and the opening is measured between its pads.
pub fn gripper_meshes(name: &str) -> Option<Vec<(f64, Vec<Triangle>)>> {
    match name {
        "franka_hand" => {
            let hand = triangles_of(&parse(FRANKA_HAND));
            let finger = triangles_of(&parse(FRANKA_FINGER));
            let flip = Frame::from_isometry(&nalgebra::Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
            ));
            Some(
                [0.0, 0.02, 0.04, 0.06, 0.08]
                    .iter()
                    .map(|&w| {
                        let shift = Vector3::new(0.5 * w, 0.0, 0.0);
                        let left: Vec<Triangle> =
                            finger.iter().map(|t| t.map(|v| v + shift)).collect();
                        let right = transform_triangles(&left, &flip);
                        (w, [hand.clone(), left, right].concat())
                    })
                    .collect(),
            )
        }
        "robotiq_2f85" => {
            let base = [
                triangles_of(&parse(ROBOTIQ_BASE)),
                triangles_of(&parse(ROBOTIQ_COUPLING)),
            ]
            .concat();
            let widths: BTreeMap<String, f64> =
                serde_json::from_str(ROBOTIQ_OPENINGS).expect("embedded openings are valid JSON");
            Some(
                ROBOTIQ_FINGERS
                    .iter()
                    .map(|file| {
                        let key = file.0.rsplit('/').next().unwrap_or(file.0);
                        let w = widths
                            .get(key)
                            .copied()
                            .expect("every posed mesh has an opening");
                        (w, [base.clone(), triangles_of(&parse(*file))].concat())
                    })
                    .collect(),
            )
        }
        _ => None,
    }
}

/// The covers of a shipped arm's links (see [`cover_surfaces`]) for a total sphere `budget`.
pub fn derived_covers(
    robot: &str,
    budget: usize,
    config: &CoverConfig,
) -> Option<Vec<(String, Vec<Ball>)>> {
    let surfaces = cover_surfaces(robot)?;
    let tris: Vec<Vec<Triangle>> = surfaces.iter().map(|(_, t)| t.clone()).collect();
    let covers = allocate(&tris, budget, config);
    Some(surfaces.into_iter().map(|(l, _)| l).zip(covers).collect())
}

/// The sphere file of a shipped arm derived from its meshes, as `steer2grasp-lab spheres`
/// writes it (`budget` `None`: the shipped budget). The shipped files are this text for
/// [`CoverConfig::default`].
pub fn derived_sphere_file(
    robot: &str,
    budget: Option<usize>,
    config: &CoverConfig,
) -> Option<String> {
    let budget = budget.unwrap_or(match robot {
        "panda" => PANDA_SPHERE_BUDGET,
        "ur5e" => UR5E_SPHERE_BUDGET,
        _ => return None,
    });
    let covers = derived_covers(robot, budget, config)?;
    let n: usize = covers.iter().map(|(_, c)| c.len()).sum();
    let extra = if robot == "panda" {
        "\n`panda_link7` also covers the Franka Hand's housing behind the flange plane."
    } else {
        ""
    };
    let header = format!(
        "Collision spheres for the {robot} arm ({robot}.urdf link frames, metres), derived from the\n\
         shipped collision meshes (grasp-plugin/robots/meshes/, see README.md there) by\n\
         `steer2grasp-lab spheres --robot {robot}` (grasp-core robot/cover.rs): {n} spheres, budget\n\
         {budget}, margin {margin} m, max edge {edge} m.\n\
         Guarantee: every point of each link's mesh surface lies at least the margin deep inside\n\
         one of that link's spheres (each subdivided triangle's three vertices are inside one\n\
         sphere shrunk by the margin, and balls are convex).{extra}\n\
         Do not edit by hand: regenerate with the command above. Format: docs/robots.md.",
        margin = config.margin,
        edge = config.max_edge,
    );
    let header: Vec<String> = header.lines().map(str::to_string).collect();
    Some(sphere_file_text(robot, &header, &covers))
}
