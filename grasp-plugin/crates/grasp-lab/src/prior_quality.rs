//! How good the learned priors are on their own, on held-out objects (before any steering).
//!
//! * Single arm: the share of plain samples that pass the physics hold test; coverage, the
//!   share of held-out ground-truth positive grasps within 2 cm and 20° of some sample; the
//!   discriminator's ROC AUC on the held-out labelled grasps.
//! * Dual arm: the share of sampled pairs that pass the two-gripper hold test, and how many
//!   distinct modes the samples of one object spread over.
//!
//! Hold rates are over the held-out objects with at least one ground-truth positive (grasp or
//! pair). On an object where none of the data generator's candidates held, no grasp of this
//! gripper is known to hold, so a failure there measures the gripper, not the prior; the
//! oracle ceiling cannot run there either. The rate over all held-out objects is reported
//! beside it.
//!
//! Grasps are compared in the object frame the datasets use. A parallel-jaw gripper is
//! symmetric under a half turn about its approach axis (+Z in the GraspGen frame: the jaws swap),
//! so a sample matches a ground-truth grasp if either it or its half-turned twin is close.

use burn::module::Module;
use manifolds::{LieGroup, SE3, SO3};
use nalgebra::{Isometry3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::Serialize;

use grasp_core::robot::Gripper;
use grasp_physics::{HoldConfig, HoldObject, hold_test_batch, hold_test_batch_dual};
use grasp_priors::graspgen::ConditionedEpsNet;
use grasp_priors::{
    DagDiffConfig, DagDiffPrior, Discriminator, DiscriminatorConfig, EmpiricalNoise,
    EmpiricalScore, EpsNet, GraspGenConfig, GraspGenPrior, LevelSwitch, PriorError,
    inference_device,
};
use grasp_train::data::pipeline::ArmKind;
use grasp_train::data::training_set::LoadedObject;

/// Checks that the dataset folder `dir` holds the `expected` arm's dataset (the `arm` of its
/// `manifest.json`), so that `prior-quality --dual` on a single-arm folder (which has no pairs)
/// is refused instead of reporting a figure; `flag` names the option in the error.
pub fn require_dataset_arm(
    dir: &std::path::Path,
    expected: ArmKind,
    flag: &str,
) -> Result<(), String> {
    let path = dir.join("manifest.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let arm = v.get("arm").and_then(|a| a.as_str()).unwrap_or("(none)");
    if arm != expected.name() {
        return Err(format!(
            "{flag} {}: {} says arm = \"{arm}\", but {flag} needs a {} dataset (written by \
             `steer2grasp data --arm {}`)",
            dir.display(),
            path.display(),
            expected.name(),
            expected.name()
        ));
    }
    Ok(())
}

/// Translation tolerance of coverage and of mode clustering (m).
pub const MATCH_DISTANCE: f64 = 0.02;
/// Rotation tolerance of coverage and of mode clustering (rad, 20°).
pub const MATCH_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// What the single-arm figures were measured on.
#[derive(Clone, Debug, Serialize)]
pub struct SingleArmQuality {
    /// Held-out objects used.
    pub objects: usize,
    /// Samples drawn per object for coverage.
    pub samples_per_object: usize,
    /// Samples per object that went through the hold test.
    pub hold_tested_per_object: usize,
    /// Objects with at least one ground-truth positive grasp (those the hold rates are over).
    pub graspable_objects: usize,
    /// Share of the tested samples on graspable objects that hold.
    pub hold_rate: f64,
    /// Share of the tested samples on all held-out objects that hold.
    pub hold_rate_all_objects: f64,
    /// The ceiling: the same share for the same sampler driven by the exact ε of each object's
    /// own positives ([`EmpiricalNoise`]), i.e. a network that had learned them perfectly.
    pub oracle_hold_rate: f64,
    /// The same share with the network at every level but the last and the oracle at the last
    /// (`t = 1`, [`LevelSwitch`]): how much of the gap to the ceiling the final step alone loses.
    pub oracle_last_step_hold_rate: f64,
    /// Held-out positive grasps.
    pub positives: usize,
    /// Share of them within [`MATCH_DISTANCE`] and [`MATCH_ANGLE`] of a sample.
    pub coverage: f64,
    /// Held-out labelled grasps the discriminator scored.
    pub labelled: usize,
    /// The discriminator's ROC AUC on them.
    pub auc: f64,
    /// Per object: id, hold rate, coverage.
    pub per_object: Vec<(String, f64, f64)>,
}

/// The dual-arm figures.
#[derive(Clone, Debug, Serialize)]
pub struct DualArmQuality {
    /// Held-out objects used.
    pub objects: usize,
    /// Pairs sampled per object.
    pub samples_per_object: usize,
    /// Objects with at least one ground-truth positive pair (those the hold rates are over).
    pub graspable_objects: usize,
    /// Share of the pairs sampled on graspable objects that hold with both grippers.
    pub hold_rate: f64,
    /// Share of the pairs sampled on all held-out objects that hold.
    pub hold_rate_all_objects: f64,
    /// The ceiling: the same share for the same sampler driven by the exact score of each
    /// object's own positive pairs ([`EmpiricalScore`]).
    pub oracle_hold_rate: f64,
    /// Mean number of modes holding at least 5 % of an object's samples.
    pub mean_modes: f64,
    /// Mean number of distinct modes among an object's *holding* pairs (clusters of any size,
    /// the same clustering): how many different ways of holding the object the samples found.
    pub mean_holding_modes: f64,
    /// Per object: id, hold rate, modes (≥ 5 %), distinct holding modes.
    pub per_object: Vec<(String, f64, usize, usize)>,
}

/// The single-arm figures on `objects` (held out from training).
#[allow(clippy::too_many_arguments)]
pub fn single_arm_quality(
    objects: &[LoadedObject],
    net: &EpsNet,
    config: &GraspGenConfig,
    discriminator: &Discriminator,
    disc_config: &DiscriminatorConfig,
    gripper: &Gripper,
    samples: usize,
    hold_samples: usize,
    seed: u64,
) -> Result<SingleArmQuality, PriorError> {
    let hold = HoldConfig::default();
    let (mut covered, mut positives) = (0usize, 0usize);
    let (mut oracle_held, mut last_step_held) = (0usize, 0usize);
    let mut rates = Rates::default();
    let mut scored: Vec<(f64, bool)> = Vec::new();
    let mut per_object = Vec::new();
    for (k, o) in objects.iter().enumerate() {
        let prior = GraspGenPrior::new(net, config, &o.grasps.cloud)?;
        let mut rng = object_rng(seed, k);
        let drawn = prior.sample(samples, &mut rng);
        let body = hold_body(o);
        let count_held = |drawn: &[SE3]| {
            count_holding(
                body.as_ref(),
                gripper,
                &drawn[..drawn.len().min(hold_samples)],
                &hold,
            )
        };
        let poses = drawn.len().min(hold_samples);
        let passed = count_held(&drawn);
        let gt: Vec<SE3> = o.grasps.positives().copied().collect();
        if let Some(oracle) = EmpiricalNoise::new(&gt, prior.frame(), prior.schedule().clone()) {
            let network = ConditionedEpsNet::new(
                net.valid().no_grad(),
                config,
                *prior.frame(),
                &o.grasps.cloud,
                &inference_device(),
            )?;
            let last_step = LevelSwitch {
                high: network,
                low: oracle.clone(),
                level: 1,
            };
            // The same sampler as the network's, fit steps included, with the exact ε.
            let oracle =
                GraspGenPrior::with_predictor(oracle, prior.schedule().clone(), *prior.frame())
                    .with_fit_steps(prior.fit_steps());
            oracle_held += count_held(&oracle.sample(hold_samples.min(samples), &mut rng));
            let last_step =
                GraspGenPrior::with_predictor(last_step, prior.schedule().clone(), *prior.frame())
                    .with_fit_steps(prior.fit_steps());
            last_step_held += count_held(&last_step.sample(hold_samples.min(samples), &mut rng));
        }
        let hit = gt
            .iter()
            .filter(|g| drawn.iter().any(|s| grasps_match(g, s)))
            .count();
        rates.add(passed, poses, !gt.is_empty());
        covered += hit;
        positives += gt.len();
        let conf = discriminator.confidence(disc_config, &o.grasps.cloud, &o.grasps.grasps)?;
        scored.extend(conf.into_iter().zip(o.grasps.labels.iter().copied()));
        per_object.push((o.id.clone(), ratio(passed, poses), ratio(hit, gt.len())));
    }
    Ok(SingleArmQuality {
        objects: objects.len(),
        samples_per_object: samples,
        hold_tested_per_object: hold_samples.min(samples),
        graspable_objects: rates.graspable,
        hold_rate: ratio(rates.held, rates.tested),
        hold_rate_all_objects: ratio(rates.held_all, rates.tested_all),
        oracle_hold_rate: ratio(oracle_held, rates.tested),
        oracle_last_step_hold_rate: ratio(last_step_held, rates.tested),
        positives,
        coverage: ratio(covered, positives),
        labelled: scored.len(),
        auc: roc_auc(&scored),
        per_object,
    })
}

/// Hold counts over the graspable objects (those with a ground-truth positive) and over all.
#[derive(Default)]
struct Rates {
    held: usize,
    tested: usize,
    held_all: usize,
    tested_all: usize,
    graspable: usize,
}

impl Rates {
    fn add(&mut self, held: usize, tested: usize, graspable: bool) {
        self.held_all += held;
        self.tested_all += tested;
        if graspable {
            self.held += held;
            self.tested += tested;
            self.graspable += 1;
        }
    }
}

/// The dual-arm figures on `objects` (held out from training).
pub fn dual_arm_quality(
    objects: &[LoadedObject],
    net: &grasp_priors::ScoreNet,
    config: &DagDiffConfig,
    gripper: &Gripper,
    samples: usize,
    seed: u64,
) -> Result<DualArmQuality, PriorError> {
    if !objects.is_empty() && objects.iter().all(|o| o.grasps.pairs.is_empty()) {
        return Err(PriorError::InvalidDataset(format!(
            "none of the {} objects (first: {}) has a grasp pair: the dual-arm figures need a \
             dual-arm dataset (`steer2grasp data --arm dual`)",
            objects.len(),
            objects[0].file.display()
        )));
    }
    let hold = HoldConfig::default();
    let mut oracle_held = 0usize;
    let mut rates = Rates::default();
    let (mut modes_sum, mut ways_sum) = (0usize, 0usize);
    let mut per_object = Vec::new();
    for (k, o) in objects.iter().enumerate() {
        let prior = DagDiffPrior::new(net, config, &o.grasps.cloud)?;
        let mut rng = object_rng(seed, k);
        let pairs = prior.sample(samples, &mut rng);
        let body = hold_body(o);
        let holds = |pairs: &[[SE3; 2]]| -> Vec<bool> {
            let isos: Vec<[Isometry3<f64>; 2]> = pairs
                .iter()
                .map(|[a, b]| [a.to_isometry(), b.to_isometry()])
                .collect();
            match &body {
                Some(b) => hold_test_batch_dual(b, [gripper, gripper], &isos, &hold)
                    .into_iter()
                    .map(|r| r.is_ok_and(|h| h.success))
                    .collect(),
                None => vec![false; pairs.len()],
            }
        };
        let holding: Vec<[SE3; 2]> = pairs
            .iter()
            .zip(holds(&pairs))
            .filter(|(_, h)| *h)
            .map(|(p, _)| *p)
            .collect();
        if let Some(oracle) = EmpiricalScore::new(&o.grasps.pairs, *prior.frame()) {
            let oracle = DagDiffPrior::with_predictor(oracle, config, *prior.frame())?;
            oracle_held += holds(&oracle.sample(samples, &mut rng))
                .into_iter()
                .filter(|h| *h)
                .count();
        }
        let modes = count_pair_modes(&pairs, 0.05);
        let ways = count_pair_modes(&holding, 0.0);
        rates.add(holding.len(), pairs.len(), !o.grasps.pairs.is_empty());
        modes_sum += modes;
        ways_sum += ways;
        per_object.push((o.id.clone(), ratio(holding.len(), pairs.len()), modes, ways));
    }
    Ok(DualArmQuality {
        objects: objects.len(),
        samples_per_object: samples,
        graspable_objects: rates.graspable,
        hold_rate: ratio(rates.held, rates.tested),
        hold_rate_all_objects: ratio(rates.held_all, rates.tested_all),
        oracle_hold_rate: ratio(oracle_held, rates.tested),
        mean_modes: if objects.is_empty() {
            0.0
        } else {
            modes_sum as f64 / objects.len() as f64
        },
        mean_holding_modes: if objects.is_empty() {
            0.0
        } else {
            ways_sum as f64 / objects.len() as f64
        },
        per_object,
    })
}

/// The random stream of the `k`-th object of a measurement seeded `seed`: one stream per
/// object, so adding a sample set to one object leaves the others' samples as they were.
pub(crate) fn object_rng(seed: u64, k: usize) -> StdRng {
    StdRng::seed_from_u64(seed ^ (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// How many of the single-arm `poses` pass the hold test on `body` (none without a body).
pub(crate) fn count_holding(
    body: Option<&HoldObject>,
    gripper: &Gripper,
    poses: &[SE3],
    hold: &HoldConfig,
) -> usize {
    let Some(body) = body else {
        return 0;
    };
    let isos: Vec<Isometry3<f64>> = poses.iter().map(SE3::to_isometry).collect();
    hold_test_batch(body, gripper, &isos, hold)
        .into_iter()
        .filter(|r| r.as_ref().is_ok_and(|h| h.success))
        .count()
}

/// The object as a physics body for the hold test; `None` when its mesh cannot be built.
pub(crate) fn hold_body(o: &LoadedObject) -> Option<HoldObject> {
    HoldObject::from_object(&o.object, o.object.mass(), Some(o.object.center_of_mass())).ok()
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// The grasp turned half-way about its approach axis (the jaws swapped): the same physical grasp.
pub fn half_turned(g: &SE3) -> SE3 {
    SE3::new(
        g.rotation * SO3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::PI)),
        g.translation,
    )
}

/// Whether two grasps are within [`MATCH_DISTANCE`] and [`MATCH_ANGLE`], up to the jaw swap.
pub fn grasps_match(a: &SE3, b: &SE3) -> bool {
    if (a.translation - b.translation).norm() > MATCH_DISTANCE {
        return false;
    }
    let angle = |x: &SE3, y: &SE3| (x.rotation.inverse() * y.rotation).log().norm();
    angle(a, b) <= MATCH_ANGLE || angle(a, &half_turned(b)) <= MATCH_ANGLE
}

/// ROC AUC of scores against labels: the probability that a random positive outscores a random
/// negative (ties count half), by the rank-sum formula. 0.5 when a class is missing.
pub fn roc_auc(scored: &[(f64, bool)]) -> f64 {
    let mut v: Vec<(f64, bool)> = scored
        .iter()
        .copied()
        .filter(|(s, _)| s.is_finite())
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pos = v.iter().filter(|(_, l)| *l).count() as f64;
    let neg = v.len() as f64 - pos;
    if pos == 0.0 || neg == 0.0 {
        return 0.5;
    }
    // Average ranks (1-based) over runs of tied scores.
    let mut rank_sum = 0.0;
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1].0 == v[i].0 {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        rank_sum += v[i..=j].iter().filter(|(_, l)| *l).count() as f64 * avg;
        i = j + 1;
    }
    (rank_sum - pos * (pos + 1.0) / 2.0) / (pos * neg)
}

/// Number of modes among grasp pairs holding at least `min_share` of them: pairs are clustered
/// greedily (each joins the first cluster whose founder matches it arm by arm, either arm order,
/// within [`MATCH_DISTANCE`]·2.5 and [`MATCH_ANGLE`]·1.5 — modes are coarser than coverage).
pub fn count_pair_modes(pairs: &[[SE3; 2]], min_share: f64) -> usize {
    let close = |a: &SE3, b: &SE3| {
        let angle = |x: &SE3, y: &SE3| (x.rotation.inverse() * y.rotation).log().norm();
        (a.translation - b.translation).norm() <= 2.5 * MATCH_DISTANCE
            && (angle(a, b) <= 1.5 * MATCH_ANGLE || angle(a, &half_turned(b)) <= 1.5 * MATCH_ANGLE)
    };
    let same = |p: &[SE3; 2], q: &[SE3; 2]| {
        (close(&p[0], &q[0]) && close(&p[1], &q[1])) || (close(&p[0], &q[1]) && close(&p[1], &q[0]))
    };
    let mut founders: Vec<([SE3; 2], usize)> = Vec::new();
    for p in pairs {
        match founders.iter_mut().find(|(f, _)| same(f, p)) {
            Some((_, n)) => *n += 1,
            None => founders.push((*p, 1)),
        }
    }
    let need = (min_share * pairs.len() as f64).ceil().max(1.0) as usize;
    founders.iter().filter(|(_, n)| *n >= need).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `prior-quality --dual` on a single-arm dataset used to report a figure; the folder's arm
    /// is checked now, and the library refuses objects that have no pair at all.
    #[test]
    fn dual_arm_figures_on_a_single_arm_dataset_are_refused() {
        use grasp_train::data::generate::GeneratorConfig;
        use grasp_train::data::pipeline::{DatasetPlan, run};
        use grasp_train::data::training_set::{Split, load_folder};
        let dir =
            std::env::temp_dir().join(format!("s2g-lab-dual-on-single-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = DatasetPlan {
            out: dir.clone(),
            arm: ArmKind::Single,
            objects: 1,
            holdout_every: 0,
            seed: 2,
            config: GeneratorConfig {
                max_positives: 5,
                surface_points: 100,
                ..GeneratorConfig::default()
            },
            force_new: false,
        };
        run(&plan, &Gripper::franka_hand(), None, &|_| {}).unwrap();
        let e = require_dataset_arm(&dir, ArmKind::Dual, "--dual").unwrap_err();
        assert!(
            e.contains("arm = \"single\"") && e.contains("--dual"),
            "{e}"
        );
        require_dataset_arm(&dir, ArmKind::Single, "--single").unwrap();
        let objects = load_folder(&dir, Split::All, 100, 0).unwrap();
        let (net, config) = grasp_priors::Weights::Shipped
            .load::<grasp_priors::ScoreNet>()
            .unwrap();
        let e = dual_arm_quality(&objects, &net, &config, &Gripper::franka_hand(), 4, 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("has a grasp pair"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    fn at(x: f64, yaw: f64) -> SE3 {
        SE3::new(
            SO3::exp(&Vector3::new(0.0, 0.0, yaw)),
            Vector3::new(x, 0.0, 0.0),
        )
    }

    #[test]
    fn auc_of_perfect_inverted_and_tied_scores() {
        let perfect = [(0.9, true), (0.8, true), (0.2, false), (0.1, false)];
        assert_eq!(roc_auc(&perfect), 1.0);
        let inverted: Vec<(f64, bool)> = perfect.iter().map(|&(s, l)| (-s, l)).collect();
        assert_eq!(roc_auc(&inverted), 0.0);
        assert_eq!(roc_auc(&[(0.5, true), (0.5, false)]), 0.5);
        // One of the four positive–negative orderings is wrong: AUC 3/4.
        assert_eq!(
            roc_auc(&[(0.9, true), (0.3, true), (0.5, false), (0.1, false)]),
            0.75
        );
        assert_eq!(roc_auc(&[(0.9, true)]), 0.5);
    }

    #[test]
    fn matching_respects_both_tolerances_and_the_jaw_swap() {
        let g = at(0.0, 0.0);
        assert!(grasps_match(&g, &at(0.019, 0.0)));
        assert!(!grasps_match(&g, &at(0.021, 0.0)));
        assert!(grasps_match(&g, &at(0.0, MATCH_ANGLE * 0.95)));
        assert!(!grasps_match(&g, &at(0.0, MATCH_ANGLE * 1.05)));
        // A half turn about the approach axis is the same grasp.
        assert!(grasps_match(&g, &at(0.0, std::f64::consts::PI)));
    }

    #[test]
    fn modes_count_clusters_above_the_share() {
        let a = [at(0.0, 0.0), at(0.5, 0.0)];
        let b = [at(0.2, 1.0), at(0.7, 1.0)];
        let mut pairs = vec![a; 10];
        pairs.extend(vec![b; 9]);
        // Arm order does not make another mode.
        pairs.push([a[1], a[0]]);
        assert_eq!(count_pair_modes(&pairs, 0.05), 2);
        assert_eq!(count_pair_modes(&pairs, 0.5), 1);
    }
}
