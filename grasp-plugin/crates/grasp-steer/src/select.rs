//! Evaluated candidates, the selection rules of the baselines, and ranked output records.

use std::collections::BTreeMap;

use nalgebra::Isometry3;

use super::method::Method;
use super::output::{GraspRecord, RewardRecord, VerdictRecord};
use super::sampling::{rank_order, top_n};
use grasp_core::grasp::dataset::pose_to_rows;
use grasp_core::reward::{DualEvaluation, GraspEvaluation};

/// One evaluated grasp (or pair) before ranking.
#[derive(Debug, Clone)]
pub(crate) struct Candidate {
    /// Poses in arm order.
    pub poses: Vec<Isometry3<f64>>,
    pub joints: Vec<Vec<f64>>,
    pub reward: RewardRecord,
    pub verdicts: VerdictRecord,
}

impl Candidate {
    /// A single-arm candidate from its evaluation and user terms.
    pub fn single(pose: Isometry3<f64>, e: GraspEvaluation, extra: BTreeMap<String, f64>) -> Self {
        let v = e.verdicts;
        Candidate {
            poses: vec![pose],
            joints: vec![e.q],
            reward: RewardRecord {
                total: e.reward + extra.values().sum::<f64>(),
                arms: vec![e.terms],
                inter: None,
                extra,
            },
            verdicts: VerdictRecord {
                reachable: v.reachable,
                collision_free_env: v.collision_free_env,
                collision_free_self: v.collision_free_self,
                collision_free_object: v.collision_free_object,
                collision_free_inter: None,
                feasible: v.feasible,
                arms: vec![v],
            },
        }
    }

    /// A dual-arm candidate; poses are reordered into arm order by the evaluation's assignment.
    pub fn dual(
        pair: [Isometry3<f64>; 2],
        e: DualEvaluation,
        extra: BTreeMap<String, f64>,
    ) -> Self {
        let [a0, a1] = e.arms;
        let (v0, v1) = (a0.verdicts, a1.verdicts);
        Candidate {
            poses: vec![pair[e.pose_of_arm[0]], pair[e.pose_of_arm[1]]],
            joints: vec![a0.q, a1.q],
            reward: RewardRecord {
                total: e.reward + extra.values().sum::<f64>(),
                arms: vec![a0.terms, a1.terms],
                inter: Some(e.r_inter),
                extra,
            },
            verdicts: VerdictRecord {
                reachable: v0.reachable && v1.reachable,
                collision_free_env: v0.collision_free_env && v1.collision_free_env,
                collision_free_self: v0.collision_free_self && v1.collision_free_self,
                collision_free_object: v0.collision_free_object && v1.collision_free_object,
                collision_free_inter: Some(e.collision_free_inter),
                feasible: e.feasible,
                arms: vec![v0, v1],
            },
        }
    }
}

/// Applies the baseline selection of `method` to evaluated candidates: rejection keeps the
/// feasible ones, oversampling the `n` best by reward; every other method keeps all.
pub(crate) fn select(method: Method, candidates: Vec<Candidate>, n: usize) -> Vec<Candidate> {
    match method {
        Method::Rejection => candidates
            .into_iter()
            .filter(|c| c.verdicts.feasible)
            .collect(),
        Method::Oversample => {
            let rewards: Vec<f64> = candidates.iter().map(|c| c.reward.total).collect();
            let keep = top_n(&rewards, n);
            let mut slots: Vec<Option<Candidate>> = candidates.into_iter().map(Some).collect();
            keep.into_iter().filter_map(|i| slots[i].take()).collect()
        }
        _ => candidates,
    }
}

/// Ranked records, best first; non-finite qualities become `None`.
pub(crate) fn ranked(candidates: Vec<Candidate>, quality: Vec<Option<f64>>) -> Vec<GraspRecord> {
    let quality: Vec<Option<f64>> = quality
        .into_iter()
        .map(|q| q.filter(|v| v.is_finite()))
        .collect();
    let rewards: Vec<f64> = candidates.iter().map(|c| c.reward.total).collect();
    let order = rank_order(&quality, &rewards);
    let mut slots: Vec<Option<Candidate>> = candidates.into_iter().map(Some).collect();
    order
        .into_iter()
        .enumerate()
        .filter_map(|(rank, i)| {
            let c = slots[i].take()?;
            Some(GraspRecord {
                rank: rank + 1,
                poses: c.poses.iter().map(pose_to_rows).collect(),
                joints: c.joints,
                reward: c.reward,
                verdicts: c.verdicts,
                quality: quality[i],
            })
        })
        .collect()
}

/// Warnings about the population a run returns.
pub(crate) fn population_warnings(
    method: Method,
    records: &[GraspRecord],
    sampled: usize,
    bad_extra: usize,
) -> Vec<String> {
    let mut w = Vec::new();
    if records.is_empty() {
        w.push(format!(
            "{method}: no grasp kept out of {sampled} sampled (none satisfies every constraint)"
        ));
    } else if !records.iter().any(|r| r.verdicts.reachable) {
        w.push(format!(
            "no grasp is reachable from the robot base(s) ({} returned with their verdicts); check the robot placement",
            records.len()
        ));
    } else if !records.iter().any(|r| r.verdicts.feasible) {
        w.push("no grasp satisfies every constraint".to_string());
    }
    if bad_extra > 0 {
        w.push(format!(
            "user reward terms returned {bad_extra} non-finite value(s), scored as -1"
        ));
    }
    w
}
