//! The paper's ranking (Sec. V-C, CS@k): each grasp's quality and feasibility scores are min-max
//! normalised over all grasps the method returned in the scene, and grasps are ranked by the
//! harmonic mean of the two normalised values, best first.
//!
//! Edge cases, each chosen so that the ranking never invents information:
//! * **Constant score** (including a single grasp): the score cannot tell grasps apart, so every
//!   grasp gets the normalised value 1 and the ranking rests on the other score. (Mapping it to 0
//!   instead would make every harmonic mean 0 and discard the other score too.)
//! * **Harmonic mean of 0 and 0** is 0 (the limit along the diagonal), not NaN.
//! * **Ties** (exactly equal harmonic means) are not broken arbitrarily: top-k fractions are the
//!   expectation over a uniformly random order within each tied group
//!   ([`Ranking::top_k_fraction`]), so the metric does not depend on input order. With both
//!   scores constant the whole list is one group and CS@k equals CS@all in expectation.
//! * **Empty list**: an empty ranking; every top-k fraction is `None` (0/0).

use std::ops::Range;

use super::outcome::GraspOutcome;

/// Min-max normalises `values` to `[0, 1]`; a constant (or single-element) slice maps to all 1
/// (see the module docs). Values must be finite (checked by [`GraspOutcome::validate`]).
pub fn min_max_normalise(values: &[f64]) -> Vec<f64> {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    // NaN spans cannot occur (finite values are checked) but would also map to all 1.
    if span.is_nan() || span <= 0.0 {
        return vec![1.0; values.len()];
    }
    values
        .iter()
        .map(|v| ((v - lo) / span).clamp(0.0, 1.0))
        .collect()
}

/// Harmonic mean `2ab / (a + b)` of two values in `[0, 1]`, with `H(0, 0) = 0`.
pub fn harmonic_mean(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s > 0.0 { 2.0 * a * b / s } else { 0.0 }
}

/// A ranking of one method's grasps in one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    /// Harmonic-mean score of each grasp, in input order.
    pub scores: Vec<f64>,
    /// Grasp indices, best first; within a tied group by input index (for display only).
    pub order: Vec<usize>,
    /// Ranges of `order` holding exactly tied scores, best group first.
    pub groups: Vec<Range<usize>>,
}

impl Ranking {
    /// Ranks `outcomes` by the harmonic mean of normalised quality and feasibility.
    pub fn new(outcomes: &[GraspOutcome]) -> Ranking {
        let q = min_max_normalise(&outcomes.iter().map(|o| o.quality).collect::<Vec<_>>());
        let f = min_max_normalise(&outcomes.iter().map(|o| o.feasibility).collect::<Vec<_>>());
        let scores: Vec<f64> = q
            .iter()
            .zip(&f)
            .map(|(&a, &b)| harmonic_mean(a, b))
            .collect();
        Self::from_scores(scores)
    }

    /// A ranking from precomputed scores (higher is better); scores must not be NaN.
    pub fn from_scores(scores: Vec<f64>) -> Ranking {
        let mut order: Vec<usize> = (0..scores.len()).collect();
        // Descending score, ascending index: a total, input-independent order of the groups.
        order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
        let mut groups = Vec::new();
        let mut start = 0;
        for i in 1..=order.len() {
            if i == order.len() || scores[order[i]] != scores[order[start]] {
                groups.push(start..i);
                start = i;
            }
        }
        Ranking {
            scores,
            order,
            groups,
        }
    }

    /// Number of ranked grasps.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether nothing was ranked.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The expected fraction of the top `min(k, n)` grasps for which `value` holds, over a
    /// uniformly random order within tied groups. `value(i)` is 1 or 0 for grasp `i` (or
    /// `None` when unknown, e.g. a hold test that was not run); the result is `None` if any grasp
    /// that can enter the top k has an unknown value, or if the list is empty.
    pub fn top_k_fraction(&self, k: usize, value: impl Fn(usize) -> Option<bool>) -> Option<f64> {
        let k = k.min(self.len());
        if k == 0 {
            return None;
        }
        let mut hits = 0.0;
        let mut taken = 0;
        for g in &self.groups {
            if taken >= k {
                break;
            }
            let members = &self.order[g.clone()];
            let mut count = 0usize;
            for &i in members {
                count += value(i)? as usize;
            }
            let room = k - taken;
            let size = members.len();
            if size <= room {
                hits += count as f64;
                taken += size;
            } else {
                // Each member of the straddling group is in the top k with probability room/size.
                hits += count as f64 * room as f64 / size as f64;
                taken = k;
            }
        }
        Some(hits / k as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_and_harmonic_mean_edge_cases() {
        assert_eq!(min_max_normalise(&[2.0, 4.0, 3.0]), vec![0.0, 1.0, 0.5]);
        assert_eq!(min_max_normalise(&[5.0, 5.0]), vec![1.0, 1.0]);
        assert_eq!(min_max_normalise(&[-1.0]), vec![1.0]);
        assert!(min_max_normalise(&[]).is_empty());
        assert_eq!(harmonic_mean(0.0, 0.0), 0.0);
        assert_eq!(harmonic_mean(1.0, 0.0), 0.0);
        assert!((harmonic_mean(1.0, 0.5) - 2.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn ties_straddling_the_cut_count_in_expectation() {
        // Scores: one best, then a tied group of four of which two satisfy, then the rest.
        let r = Ranking::from_scores(vec![0.1, 0.9, 0.5, 0.5, 0.5, 0.5, 0.0]);
        assert_eq!(r.groups.len(), 4);
        let good = [false, true, true, false, true, false, true];
        // Top 3 = index 1 (good) + 2 of the 4 tied (expected 2 · 2/4 = 1 good) → 2/3.
        let f = r.top_k_fraction(3, |i| Some(good[i])).unwrap();
        assert!((f - 2.0 / 3.0).abs() < 1e-15, "{f}");
        // k beyond n uses n.
        let all = r.top_k_fraction(100, |i| Some(good[i])).unwrap();
        assert!((all - 4.0 / 7.0).abs() < 1e-15);
        // Unknown value outside the top k does not matter; inside, it does.
        assert!(
            r.top_k_fraction(1, |i| if i == 6 { None } else { Some(good[i]) })
                .is_some()
        );
        assert!(
            r.top_k_fraction(3, |i| if i == 3 { None } else { Some(good[i]) })
                .is_none()
        );
        assert!(
            Ranking::from_scores(vec![])
                .top_k_fraction(10, |_| Some(true))
                .is_none()
        );
    }
}
