//! Weights and scales of the feasibility reward (paper Sec. IV-C), in one serde struct.
//!
//! Every clearance `d` (metres, negative when penetrating) becomes `tanh(d / s)` and the IK
//! residual `e` becomes `tanh(−e / s_IK)`, so each term lies in `[−1, 1]`; the single-arm reward is
//! the weighted sum of the terms (Eq. 14) and the dual-arm reward is `w_inter r_inter + min over
//! arms of the single-arm rewards` (Eq. 15).

use serde::{Deserialize, Serialize};

/// One weight per reward term. Missing keys in a config file take the defaults of
/// [`RewardConfig::default`], so a file may override a single weight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TermWeights {
    /// IK reachability `w_IK`.
    pub ik: f64,
    /// Arm–environment clearance `w_env`.
    pub env: f64,
    /// Arm–object clearance `w_obj`.
    pub obj: f64,
    /// Self-collision clearance `w_self`.
    #[serde(rename = "self")]
    pub self_: f64,
    /// Inter-arm clearance `w_inter` (dual arm only).
    pub inter: f64,
    /// Open gripper inside the object `w_grip` (not in the paper; see
    /// [`super::open_gripper`]).
    pub grip: f64,
}

/// One characteristic scale per term (metres for clearances, the IK residual's unit for IK).
/// Missing keys take the defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TermScales {
    /// `s_IK`: the weighted IK residual at which `r_IK = tanh(−1) ≈ −0.76`.
    pub ik: f64,
    /// `s_env` (m).
    pub env: f64,
    /// `s_obj` (m).
    pub obj: f64,
    /// `s_self` (m).
    #[serde(rename = "self")]
    pub self_: f64,
    /// `s_inter` (m).
    pub inter: f64,
    /// `s_grip` (m): the penetration of the open gripper into the object at which
    /// `r_grip = tanh(−1) ≈ −0.76`.
    pub grip: f64,
}

/// The whole reward configuration (the `[weights]` and `[scales]` tables and `bottom_k` of a TOML
/// file; see `docs/rewards.md`). Missing keys take the defaults; unknown keys are errors, because a
/// misspelt weight would otherwise silently keep its default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// Term weights.
    pub weights: TermWeights,
    /// Term scales.
    pub scales: TermScales,
    /// `k` of the BottomKMean arm–object clearance (Eq. 12b).
    pub bottom_k: usize,
}

impl Default for RewardConfig {
    /// Defaults, and why:
    /// * IK carries the largest weight: an unreachable grasp is useless whatever its clearances.
    /// * `s_IK = 0.02`: with `e_IK = e_pos + 0.1·e_rot` (m, rad), the 1 cm / 2° reachability
    ///   threshold sits at `e ≈ 0.0135`, where `r_IK ≈ −0.59`; a grasp 10 cm off scores ≈ −1, so the
    ///   term still ranks far-off grasps but saturates well before the prior's spread.
    /// * clearance scales of 2–5 cm: the difference between touching and clearing by a finger's
    ///   width; beyond that clearance stops mattering.
    /// * `s_grip = 5 mm`, `w_grip = 1`: a finger or the palm 1 mm inside the object (cloud noise,
    ///   the physics hold test's tolerance) costs 0.2, 5 mm costs 0.76, as much as an arm link
    ///   touching an obstacle; a clear gripper costs nothing, however close the object sits to
    ///   the inner faces.
    /// * `k = 8`: averaging the 8 closest sphere–point distances makes the object term robust to
    ///   a single noisy cloud point.
    fn default() -> Self {
        RewardConfig {
            weights: TermWeights {
                ik: 2.0,
                env: 1.0,
                obj: 1.0,
                self_: 0.5,
                inter: 1.0,
                grip: 1.0,
            },
            scales: TermScales {
                ik: 0.02,
                env: 0.03,
                obj: 0.02,
                self_: 0.02,
                inter: 0.05,
                grip: 0.005,
            },
            bottom_k: 8,
        }
    }
}

impl Default for TermWeights {
    fn default() -> Self {
        RewardConfig::default().weights
    }
}

impl Default for TermScales {
    fn default() -> Self {
        RewardConfig::default().scales
    }
}

/// A reward configuration value that cannot be used, with the field that holds it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("reward config: {field} must be {expected}, got {value}")]
pub struct RewardConfigError {
    /// Dotted path of the field, e.g. `scales.env`.
    pub field: &'static str,
    /// What was required.
    pub expected: &'static str,
    /// What was there.
    pub value: f64,
}

impl RewardConfig {
    /// Checks that weights are finite and non-negative, scales positive and finite, `k ≥ 1`.
    pub fn validate(&self) -> Result<(), RewardConfigError> {
        let w = &self.weights;
        for (field, value) in [
            ("weights.ik", w.ik),
            ("weights.env", w.env),
            ("weights.obj", w.obj),
            ("weights.self", w.self_),
            ("weights.inter", w.inter),
            ("weights.grip", w.grip),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(RewardConfigError {
                    field,
                    expected: "finite and non-negative",
                    value,
                });
            }
        }
        let s = &self.scales;
        for (field, value) in [
            ("scales.ik", s.ik),
            ("scales.env", s.env),
            ("scales.obj", s.obj),
            ("scales.self", s.self_),
            ("scales.inter", s.inter),
            ("scales.grip", s.grip),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(RewardConfigError {
                    field,
                    expected: "positive and finite",
                    value,
                });
            }
        }
        if self.bottom_k == 0 {
            return Err(RewardConfigError {
                field: "bottom_k",
                expected: "at least 1",
                value: 0.0,
            });
        }
        Ok(())
    }

    /// Sum of the single-arm weights: the largest magnitude the single-arm reward can reach.
    pub fn single_arm_bound(&self) -> f64 {
        let w = &self.weights;
        w.ik + w.env + w.obj + w.self_ + w.grip
    }

    /// `w_inter + single_arm_bound()`: the largest magnitude the dual-arm reward (Eq. 15) can reach.
    pub fn dual_arm_bound(&self) -> f64 {
        self.weights.inter + self.single_arm_bound()
    }

    /// Parses a TOML reward config and validates it, so that a loaded config is always usable.
    pub fn from_toml_str(text: &str) -> Result<Self, super::RewardError> {
        let c: RewardConfig =
            toml::from_str(text).map_err(|e| super::RewardError::ConfigSyntax(e.to_string()))?;
        c.validate()?;
        Ok(c)
    }

    /// Reads and validates a TOML reward config file.
    pub fn load(path: &std::path::Path) -> Result<Self, super::RewardError> {
        let text = std::fs::read_to_string(path).map_err(|e| super::RewardError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_round_trip_through_toml() {
        let c = RewardConfig::default();
        c.validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        assert!(text.contains("self = 0.5"));
        let back: RewardConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn bad_values_name_their_field() {
        let mut c = RewardConfig::default();
        c.scales.env = 0.0;
        assert_eq!(c.validate().unwrap_err().field, "scales.env");
        let mut c = RewardConfig::default();
        c.weights.self_ = f64::NAN;
        let e = c.validate().unwrap_err();
        assert!(e.to_string().contains("weights.self"), "{e}");
    }

    #[test]
    fn partial_files_keep_defaults_and_are_validated() {
        let c = RewardConfig::from_toml_str("[weights]\nik = 3.0\n").unwrap();
        assert_eq!(c.weights.ik, 3.0);
        assert_eq!(c.scales, RewardConfig::default().scales);
        assert_eq!(c.bottom_k, 8);
        let e = RewardConfig::from_toml_str("[scales]\nobj = -1.0\n").unwrap_err();
        assert!(e.to_string().contains("scales.obj"), "{e}");
        // inter + ik + env + obj + self + grip
        assert!((c.dual_arm_bound() - (1.0 + 3.0 + 1.0 + 1.0 + 0.5 + 1.0)).abs() < 1e-12);
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let mut text = toml::to_string(&RewardConfig::default()).unwrap();
        text.push_str("\nbogus = 1\n");
        assert!(
            toml::from_str::<RewardConfig>(&text)
                .unwrap_err()
                .to_string()
                .contains("bogus")
        );
    }
}
