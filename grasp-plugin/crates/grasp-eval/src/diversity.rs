//! Diversity of a returned population for the τ ablation: the mean pairwise pose distance and a
//! count of distinct modes (greedy leader clustering at a distance threshold).
//!
//! The pose distance is `‖t_a − t_b‖ + ρ · θ(R_a, R_b)` with `θ` the rotation angle between the
//! two orientations and `ρ` a length (m/rad) that puts rotation on the scale of translation;
//! for grasp pairs it is the mean over the two arms' poses. A gripper's approach and its 180°
//! roll about the approach axis are different poses here (the jaws are symmetric, but the arm
//! configuration is not, and feasibility is what is being steered).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::outcome::GraspOutcome;

/// Distance between two `[x, y, z, qx, qy, qz, qw]` poses with rotation weight `rho` (m/rad).
pub fn pose_distance(a: &[f64; 7], b: &[f64; 7], rho: f64) -> f64 {
    let t = (Vector3::new(a[0], a[1], a[2]) - Vector3::new(b[0], b[1], b[2])).norm();
    let qa = UnitQuaternion::from_quaternion(Quaternion::new(a[6], a[3], a[4], a[5]));
    let qb = UnitQuaternion::from_quaternion(Quaternion::new(b[6], b[3], b[4], b[5]));
    t + rho * qa.angle_to(&qb)
}

/// Distance between two outcomes (mean over arms); `None` if either lacks poses or the arm
/// counts differ.
pub fn outcome_distance(a: &GraspOutcome, b: &GraspOutcome, rho: f64) -> Option<f64> {
    if a.poses.is_empty() || a.poses.len() != b.poses.len() {
        return None;
    }
    let sum: f64 = a
        .poses
        .iter()
        .zip(&b.poses)
        .map(|(p, q)| pose_distance(p, q, rho))
        .sum();
    Some(sum / a.poses.len() as f64)
}

/// Mean distance over all unordered pairs; `None` for fewer than two posed outcomes.
pub fn mean_pairwise_distance(outcomes: &[GraspOutcome], rho: f64) -> Option<f64> {
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..outcomes.len() {
        for j in i + 1..outcomes.len() {
            if let Some(d) = outcome_distance(&outcomes[i], &outcomes[j], rho) {
                sum += d;
                count += 1;
            }
        }
    }
    (count > 0).then(|| sum / count as f64)
}

/// Number of modes: each outcome joins the first existing leader within `threshold`, or becomes
/// a new leader. Order-dependent in general, deterministic for a given list; outcomes without
/// poses are ignored.
pub fn distinct_modes(outcomes: &[GraspOutcome], rho: f64, threshold: f64) -> usize {
    let mut leaders: Vec<&GraspOutcome> = Vec::new();
    for o in outcomes.iter().filter(|o| !o.poses.is_empty()) {
        if !leaders
            .iter()
            .any(|l| outcome_distance(l, o, rho).is_some_and(|d| d <= threshold))
        {
            leaders.push(o);
        }
    }
    leaders.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, yaw: f64) -> GraspOutcome {
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        GraspOutcome {
            reachable: true,
            collisions: Default::default(),
            quality: 0.0,
            feasibility: 0.0,
            hold: None,
            poses: vec![[x, 0.0, 0.0, q.i, q.j, q.k, q.w]],
        }
    }

    #[test]
    fn distances_and_modes_on_a_known_layout() {
        let v = vec![
            at(0.0, 0.0),
            at(0.01, 0.0),
            at(1.0, 0.0),
            at(1.0, std::f64::consts::PI),
        ];
        assert!(
            (pose_distance(&v[2].poses[0], &v[3].poses[0], 0.1) - 0.1 * std::f64::consts::PI).abs()
                < 1e-12
        );
        // Pairs: 0.01, 1, 1+0.1π, 0.99, 0.99+0.1π, 0.1π → mean.
        let pi = 0.1 * std::f64::consts::PI;
        let expect = (0.01 + 1.0 + (1.0 + pi) + 0.99 + (0.99 + pi) + pi) / 6.0;
        assert!((mean_pairwise_distance(&v, 0.1).unwrap() - expect).abs() < 1e-12);
        assert_eq!(distinct_modes(&v, 0.1, 0.05), 3);
        assert_eq!(distinct_modes(&v, 0.1, 2.0), 1);
        assert_eq!(mean_pairwise_distance(&v[..1], 0.1), None);
    }
}
