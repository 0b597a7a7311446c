//! Per-scene metrics of one method (paper Sec. V-C) and their average over scenes.
//!
//! All rates are fractions in `[0, 1]` (the table prints percentages). A rate is `None` when it
//! is undefined: an empty grasp list (0/0), or a hold-based rate whose grasps were not all
//! hold-tested. Averages over scenes (the paper: "metrics are averaged across all scenes") skip
//! undefined scenes and report how many were defined, so a method that returns nothing in some
//! scenes is visible in `#grasps` and in the defined counts rather than silently scored 0 or 1.

use serde::{Deserialize, Serialize};

use super::error::EvalError;
use super::outcome::GraspOutcome;
use super::ranking::Ranking;

/// The k of CS@k in the paper's tables.
pub const TOP_K: usize = 10;

/// The metrics of one method in one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneMetrics {
    /// Number of grasps (pairs) returned.
    pub count: usize,
    /// Fraction reachable (dual arm: both arms).
    pub reach: Option<f64>,
    /// Fraction with any collision (environment, object, self, inter-arm).
    pub coll: Option<f64>,
    /// Fraction of the top-10 ranked grasps that are reachable and collision-free.
    pub cs_at_10: Option<f64>,
    /// Fraction of all grasps that are reachable and collision-free.
    pub cs_at_all: Option<f64>,
    /// Fraction of all grasps that pass the hold test (`None` unless all were tested).
    pub sr_hold: Option<f64>,
    /// Fraction of the top-10 that are constraint-satisfying and hold.
    pub sr_hold_cs_at_10: Option<f64>,
    /// Fraction of all grasps that are constraint-satisfying and hold.
    pub sr_hold_cs_at_all: Option<f64>,
}

/// Computes [`SceneMetrics`]; `context` (e.g. `scene s03 / method ours`) labels errors about
/// non-finite scores.
pub fn scene_metrics(outcomes: &[GraspOutcome], context: &str) -> Result<SceneMetrics, EvalError> {
    for (i, o) in outcomes.iter().enumerate() {
        o.validate(context, i)?;
    }
    let n = outcomes.len();
    let frac = |count: usize| (n > 0).then(|| count as f64 / n as f64);
    let ranking = Ranking::new(outcomes);
    let cs = |i: usize| Some(outcomes[i].constraint_satisfying());
    let cs_hold = |i: usize| outcomes[i].feasible_and_held();
    let sr_hold = if outcomes.iter().all(|o| o.hold.is_some()) {
        frac(outcomes.iter().filter(|o| o.hold == Some(true)).count())
    } else {
        None
    };
    Ok(SceneMetrics {
        count: n,
        reach: frac(outcomes.iter().filter(|o| o.reachable).count()),
        coll: frac(outcomes.iter().filter(|o| o.collisions.any()).count()),
        cs_at_10: ranking.top_k_fraction(TOP_K, cs),
        cs_at_all: ranking.top_k_fraction(n, cs),
        sr_hold,
        sr_hold_cs_at_10: ranking.top_k_fraction(TOP_K, cs_hold),
        sr_hold_cs_at_all: ranking.top_k_fraction(n, cs_hold),
    })
}

/// A mean over the scenes where a metric is defined.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Mean {
    /// The mean, `None` if no scene defined the metric.
    pub value: Option<f64>,
    /// Scenes that contributed.
    pub defined: usize,
}

impl Mean {
    /// The mean of the defined values.
    pub fn of(values: impl Iterator<Item = Option<f64>>) -> Mean {
        let (mut sum, mut defined) = (0.0, 0usize);
        for v in values.flatten() {
            sum += v;
            defined += 1;
        }
        Mean {
            value: (defined > 0).then(|| sum / defined as f64),
            defined,
        }
    }
}

/// [`SceneMetrics`] averaged over scenes (each scene weighs the same, as in the paper).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeanMetrics {
    /// Scenes averaged.
    pub scenes: usize,
    /// Mean number of grasps returned per scene.
    pub count: Mean,
    /// Mean Reach.
    pub reach: Mean,
    /// Mean Coll.
    pub coll: Mean,
    /// Mean CS@10.
    pub cs_at_10: Mean,
    /// Mean CS@all.
    pub cs_at_all: Mean,
    /// Mean SR_hold.
    pub sr_hold: Mean,
    /// Mean SR_hold + CS@10.
    pub sr_hold_cs_at_10: Mean,
    /// Mean SR_hold + CS@all.
    pub sr_hold_cs_at_all: Mean,
}

impl MeanMetrics {
    /// Averages per-scene metrics.
    pub fn of(items: &[&SceneMetrics]) -> MeanMetrics {
        let m = |f: fn(&SceneMetrics) -> Option<f64>| Mean::of(items.iter().map(|s| f(s)));
        MeanMetrics {
            scenes: items.len(),
            count: m(|s| Some(s.count as f64)),
            reach: m(|s| s.reach),
            coll: m(|s| s.coll),
            cs_at_10: m(|s| s.cs_at_10),
            cs_at_all: m(|s| s.cs_at_all),
            sr_hold: m(|s| s.sr_hold),
            sr_hold_cs_at_10: m(|s| s.sr_hold_cs_at_10),
            sr_hold_cs_at_all: m(|s| s.sr_hold_cs_at_all),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::outcome::CollisionFlags;
    use super::*;

    fn g(
        reachable: bool,
        coll: bool,
        quality: f64,
        feasibility: f64,
        hold: Option<bool>,
    ) -> GraspOutcome {
        GraspOutcome {
            reachable,
            collisions: CollisionFlags {
                env: coll,
                ..Default::default()
            },
            quality,
            feasibility,
            hold,
            poses: vec![],
        }
    }

    #[test]
    fn hand_built_population_gives_known_answers() {
        // 12 grasps. Feasibility and quality both increase with the index, so the ranking is
        // 11, 10, ..., 0 and the top 10 are indices 2..=11.
        let mut v = Vec::new();
        for i in 0..12 {
            let cs = i % 3 != 0; // 0, 3, 6, 9 fail: 8 of 12 satisfy
            let reachable = i != 0 && i != 3; // 0, 3 unreachable (and in collision below)
            let coll = !cs;
            v.push(g(
                reachable,
                coll,
                i as f64,
                10.0 * i as f64,
                Some(i % 2 == 0),
            ));
        }
        let m = scene_metrics(&v, "t").unwrap();
        assert_eq!(m.count, 12);
        assert_eq!(m.reach, Some(10.0 / 12.0));
        assert_eq!(m.coll, Some(4.0 / 12.0));
        assert_eq!(m.cs_at_all, Some(8.0 / 12.0));
        // Top 10 = 2..=11; failing among them: 3, 6, 9 → 7/10.
        assert_eq!(m.cs_at_10, Some(0.7));
        // Holds: even indices, 6 of 12.
        assert_eq!(m.sr_hold, Some(0.5));
        // CS and even: 2, 4, 8, 10 → 4/12 overall; in the top 10 the same four → 4/10.
        assert_eq!(m.sr_hold_cs_at_all, Some(4.0 / 12.0));
        assert_eq!(m.sr_hold_cs_at_10, Some(0.4));
    }

    #[test]
    fn ranking_uses_the_harmonic_mean_not_either_score_alone() {
        // a: quality best, feasibility worst → H = 0. b: both middling → H = 0.5.
        // c: feasibility best, quality worst → H = 0. Only b satisfies: CS@1 must be 1.
        let v = vec![
            g(false, true, 1.0, 0.0, None),
            g(true, false, 0.5, 0.5, None),
            g(false, true, 0.0, 1.0, None),
        ];
        let r = Ranking::new(&v);
        assert_eq!(r.order[0], 1);
        let top1 = r.top_k_fraction(1, |i| Some(v[i].constraint_satisfying()));
        assert_eq!(top1, Some(1.0));
    }

    #[test]
    fn single_constant_and_empty_lists() {
        let one = scene_metrics(&[g(true, false, 3.0, -2.0, Some(true))], "t").unwrap();
        assert_eq!(
            (one.cs_at_10, one.cs_at_all, one.sr_hold_cs_at_10),
            (Some(1.0), Some(1.0), Some(1.0))
        );
        // Constant scores: one tied group; CS@10 is the expectation over random order = CS@all.
        let v: Vec<_> = (0..20).map(|i| g(true, i < 5, 1.0, 1.0, None)).collect();
        let m = scene_metrics(&v, "t").unwrap();
        assert_eq!(m.cs_at_all, Some(0.75));
        assert!((m.cs_at_10.unwrap() - 0.75).abs() < 1e-15);
        // No hold results: hold rates undefined, CS rates still defined.
        assert_eq!((m.sr_hold, m.sr_hold_cs_at_all), (None, None));
        let empty = scene_metrics(&[], "t").unwrap();
        assert_eq!(empty.count, 0);
        assert!(empty.reach.is_none() && empty.cs_at_10.is_none() && empty.sr_hold.is_none());
    }

    #[test]
    fn hold_only_needed_for_constraint_satisfying_grasps() {
        // The failing grasp was not hold-tested; SR_hold+CS is still defined, SR_hold is not.
        let v = vec![
            g(true, false, 1.0, 1.0, Some(true)),
            g(false, true, 0.0, 0.0, None),
        ];
        let m = scene_metrics(&v, "t").unwrap();
        assert_eq!(m.sr_hold, None);
        assert_eq!(m.sr_hold_cs_at_all, Some(0.5));
    }

    #[test]
    fn non_finite_score_is_a_clear_error() {
        let e = scene_metrics(
            &[g(true, false, f64::NAN, 0.0, None)],
            "scene s1 / method m",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "scene s1 / method m: grasps[0].quality must be finite, got NaN"
        );
    }

    #[test]
    fn means_skip_undefined_scenes() {
        let a = scene_metrics(&[g(true, false, 0.0, 0.0, None)], "a").unwrap();
        let b = scene_metrics(&[], "b").unwrap();
        let mm = MeanMetrics::of(&[&a, &b]);
        assert_eq!(mm.scenes, 2);
        assert_eq!(
            mm.reach,
            Mean {
                value: Some(1.0),
                defined: 1
            }
        );
        assert_eq!(
            mm.count,
            Mean {
                value: Some(0.5),
                defined: 2
            }
        );
    }
}
