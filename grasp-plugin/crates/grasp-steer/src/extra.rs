//! User reward terms added to the feasibility reward: the hook for researchers.
//!
//! A term is a name, a weight and a function of the grasp (single arm: the gripper-base pose in
//! the world; dual arm: the pair as the prior produced it, before the arms are assigned, so a
//! pair term should not depend on the order of the two poses). Its value is clamped to `[−1, 1]`
//! like the built-in terms, so `weight` keeps its meaning; a non-finite value counts as −1 (the
//! worst) and is reported in the run's warnings rather than passed on as NaN.

use std::fmt;
use std::sync::Arc;

use nalgebra::Isometry3;

/// A named, weighted user term on grasps of type `G`.
#[derive(Clone)]
pub struct ExtraTerm<G> {
    /// Name, used as the key in the output's `reward.extra`.
    pub name: String,
    /// Weight of the term in the total reward.
    pub weight: f64,
    score: Arc<dyn Fn(&G) -> f64 + Send + Sync>,
}

/// A single-arm user term.
pub type PoseTerm = ExtraTerm<Isometry3<f64>>;

/// A dual-arm user term.
pub type PairTerm = ExtraTerm<[Isometry3<f64>; 2]>;

impl<G> fmt::Debug for ExtraTerm<G> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ExtraTerm")
            .field("name", &self.name)
            .field("weight", &self.weight)
            .finish_non_exhaustive()
    }
}

impl<G> ExtraTerm<G> {
    /// A term `weight · clamp(score(g), −1, 1)`.
    pub fn new(
        name: impl Into<String>,
        weight: f64,
        score: impl Fn(&G) -> f64 + Send + Sync + 'static,
    ) -> Self {
        ExtraTerm {
            name: name.into(),
            weight,
            score: Arc::new(score),
        }
    }

    /// The clamped score and whether the raw value was finite.
    pub fn value(&self, g: &G) -> (f64, bool) {
        let v = (self.score)(g);
        if v.is_finite() {
            (v.clamp(-1.0, 1.0), true)
        } else {
            (-1.0, false)
        }
    }
}

/// The weighted sum of `terms` on `g`, and the number of non-finite raw values.
pub(crate) fn extra_total<G>(terms: &[ExtraTerm<G>], g: &G) -> (f64, usize) {
    let mut total = 0.0;
    let mut bad = 0;
    for t in terms {
        let (v, ok) = t.value(g);
        total += t.weight * v;
        bad += usize::from(!ok);
    }
    (total, bad)
}

/// Checks names (non-empty, distinct) and weights (finite, non-negative).
/// Each term's weighted contribution by name, and how many values were not finite.
pub(crate) fn extra_breakdown<G>(
    terms: &[ExtraTerm<G>],
    g: &G,
) -> (std::collections::BTreeMap<String, f64>, usize) {
    let mut bad = 0;
    let named = terms
        .iter()
        .map(|t| {
            let (v, ok) = t.value(g);
            bad += usize::from(!ok);
            (t.name.clone(), t.weight * v)
        })
        .collect();
    (named, bad)
}

pub(crate) fn validate_terms<G>(terms: &[ExtraTerm<G>]) -> Result<(), super::SteerError> {
    for (i, t) in terms.iter().enumerate() {
        if t.name.is_empty() || terms[..i].iter().any(|o| o.name == t.name) {
            return Err(super::SteerError::config(
                format!("extra[{i}].name"),
                "non-empty and unique",
                format!("{:?}", t.name),
            ));
        }
        if !(t.weight.is_finite() && t.weight >= 0.0) {
            return Err(super::SteerError::config(
                format!("extra.{}.weight", t.name),
                "finite and non-negative",
                t.weight,
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_clamped_and_nan_is_the_worst() {
        let t = PoseTerm::new("up", 2.0, |p: &Isometry3<f64>| p.translation.z * 10.0);
        assert_eq!(t.value(&Isometry3::translation(0.0, 0.0, 1.0)), (1.0, true));
        let nan = PoseTerm::new("nan", 1.0, |_: &Isometry3<f64>| f64::NAN);
        assert_eq!(nan.value(&Isometry3::identity()), (-1.0, false));
        let (total, bad) = extra_total(&[t, nan], &Isometry3::translation(0.0, 0.0, 0.05));
        assert!((total - (2.0 * 0.5 - 1.0)).abs() < 1e-12);
        assert_eq!(bad, 1);
    }

    #[test]
    fn duplicate_names_and_bad_weights_are_refused() {
        let a = PoseTerm::new("a", 1.0, |_: &Isometry3<f64>| 0.0);
        assert!(
            validate_terms(&[a.clone(), a.clone()])
                .unwrap_err()
                .to_string()
                .contains("extra[1].name")
        );
        let b = PoseTerm::new("b", -1.0, |_: &Isometry3<f64>| 0.0);
        assert!(
            validate_terms(&[a, b])
                .unwrap_err()
                .to_string()
                .contains("extra.b.weight")
        );
    }
}
