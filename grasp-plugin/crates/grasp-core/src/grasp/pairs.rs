//! Dual-arm grasp pairs on large objects, the way DG16M-style datasets are made: two single
//! antipodal grasps far enough apart, whose grippers do not collide with each other, labelled by
//! dual force closure of their four contacts.

use nalgebra::{Isometry3, Point3, Translation3};
use parry3d_f64::shape::Cuboid;
use rand::{Rng, RngExt};

use super::antipodal::AntipodalGrasp;
use super::quality::{QualityModel, grasp_quality};
use crate::robot::Gripper;
use crate::scene::obstacle::{to_dvec, to_pose};

/// Settings of the pair sampler.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PairConfig {
    /// Smallest distance between the two grasps' contact midpoints (m). Default 0.2: two arms
    /// need room, and close pairs add little torque resistance over a single grasp.
    pub min_separation: f64,
    /// Random pairs tried per call. Default 2000.
    pub attempts: usize,
}

impl Default for PairConfig {
    fn default() -> Self {
        PairConfig {
            min_separation: 0.2,
            attempts: 2000,
        }
    }
}

/// A dual-arm grasp pair and its labels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspPair {
    /// The two single grasps.
    pub grasps: [AntipodalGrasp; 2],
    /// ε-quality of the four contacts together (0 = no dual force closure).
    pub quality: f64,
}

impl GraspPair {
    /// Whether the four contacts are in force closure.
    pub fn force_closure(&self) -> bool {
        self.quality > 0.0
    }
}

fn midpoint(g: &AntipodalGrasp) -> Point3<f64> {
    Point3::from((g.contacts[0].point.coords + g.contacts[1].point.coords) * 0.5)
}

/// Whether two grippers, each with its jaws at `width`, intersect.
pub fn grippers_collide(
    gripper: &Gripper,
    a: &Isometry3<f64>,
    b: &Isometry3<f64>,
    width: f64,
) -> bool {
    let (Ok(sa), Ok(sb)) = (gripper.solids(width), gripper.solids(width)) else {
        return true;
    };
    sa.iter().any(|ba| {
        let pa = to_pose(&(a * Translation3::from(ba.center)));
        let ca = Cuboid::new(to_dvec(&Point3::from(ba.half_extents)));
        sb.iter().any(|bb| {
            let pb = to_pose(&(b * Translation3::from(bb.center)));
            let cb = Cuboid::new(to_dvec(&Point3::from(bb.half_extents)));
            parry3d_f64::query::intersection_test(&pa, &ca, &pb, &cb)
                .map_or(true, |i| i.intersecting)
        })
    })
}

/// Draws pairs from `singles` (grasps on one object), keeping those far enough apart whose open
/// grippers do not collide; each kept pair is labelled with the dual ε-quality about `com`
/// (torques scaled by `rho`). Pairs are not deduplicated: the same two grasps can be drawn twice.
pub fn sample_pairs(
    singles: &[AntipodalGrasp],
    gripper: &Gripper,
    com: &Point3<f64>,
    rho: f64,
    model: &QualityModel,
    config: &PairConfig,
    rng: &mut dyn Rng,
) -> Vec<GraspPair> {
    let mut out = Vec::new();
    if singles.len() < 2 {
        return out;
    }
    for _ in 0..config.attempts {
        let i = rng.random_range(0..singles.len());
        let j = rng.random_range(0..singles.len());
        let (a, b) = (singles[i], singles[j]);
        if (midpoint(&a) - midpoint(&b)).norm() < config.min_separation {
            continue;
        }
        if grippers_collide(gripper, &a.pose, &b.pose, gripper.max_opening) {
            continue;
        }
        let contacts = [a.contacts[0], a.contacts[1], b.contacts[0], b.contacts[1]];
        out.push(GraspPair {
            grasps: [a, b],
            quality: grasp_quality(&contacts, com, rho, model),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::quality::Contact;
    use nalgebra::{UnitQuaternion, Vector3};
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    /// A top-down pinch of a 4 cm wide rim at (x, 0, 0): closing along ±y.
    fn rim_grasp(x: f64) -> AntipodalGrasp {
        let c1 = Contact {
            point: Point3::new(x, -0.02, 0.0),
            normal: -Vector3::y(),
        };
        let c2 = Contact {
            point: Point3::new(x, 0.02, 0.0),
            normal: Vector3::y(),
        };
        // X along +y (closing), Z down (approach from above).
        let rot =
            UnitQuaternion::from_basis_unchecked(&[Vector3::y(), Vector3::x(), -Vector3::z()]);
        let pose = Isometry3::from_parts(Translation3::new(x, 0.0, 0.09), rot);
        AntipodalGrasp {
            pose,
            width: 0.04,
            contacts: [c1, c2],
        }
    }

    #[test]
    fn opposite_rims_make_a_force_closure_pair_and_close_grasps_are_skipped() {
        let singles = [rim_grasp(-0.3), rim_grasp(0.3), rim_grasp(-0.28)];
        let mut rng = StdRng::seed_from_u64(0);
        let pairs = sample_pairs(
            &singles,
            &Gripper::franka_hand(),
            &Point3::origin(),
            0.3,
            &QualityModel::default(),
            &PairConfig {
                attempts: 200,
                ..PairConfig::default()
            },
            &mut rng,
        );
        assert!(!pairs.is_empty());
        for p in &pairs {
            let d = (midpoint(&p.grasps[0]) - midpoint(&p.grasps[1])).norm();
            assert!(d >= 0.2, "pair only {d} m apart");
            assert!(p.force_closure());
        }
    }

    #[test]
    fn coincident_grippers_collide_and_distant_ones_do_not() {
        let g = Gripper::franka_hand();
        let a = rim_grasp(0.0).pose;
        assert!(grippers_collide(&g, &a, &a, g.max_opening));
        assert!(!grippers_collide(
            &g,
            &a,
            &rim_grasp(0.5).pose,
            g.max_opening
        ));
    }
}
