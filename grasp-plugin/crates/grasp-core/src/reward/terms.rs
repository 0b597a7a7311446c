//! The reward terms and their aggregation (paper Eqs. 11–15), as pure functions of distances and
//! residuals, so that the steering, the local refinement and the evaluation share one definition.

use serde::{Deserialize, Serialize};

use super::config::RewardConfig;

/// `S(d; s) = tanh(d / s)`: a signed clearance mapped into `[−1, 1]`.
pub fn clearance_score(d: f64, s: f64) -> f64 {
    (d / s).tanh()
}

/// `r_IK = tanh(−e_IK / s_IK)`: the non-negative IK residual mapped into `[−1, 0]`.
pub fn ik_score(e_ik: f64, s_ik: f64) -> f64 {
    (-e_ik / s_ik).tanh()
}

/// The raw geometric and kinematic quantities of one arm at its IK configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmMeasures {
    /// Weighted IK residual `e_IK = w_t e_pos + w_R e_rot`.
    pub ik_residual: f64,
    /// `d_env` (Eq. 11): min over spheres and obstacles of `SDF(c) − ρ` (m); `+∞` without obstacles.
    pub env_clearance: f64,
    /// `d_obj` (Eq. 12b): BottomKMean of arm-sphere–cloud-point clearances, gripper excluded (m).
    pub obj_clearance: f64,
    /// `d_self`: min clearance between non-adjacent spheres of the arm (m).
    pub self_clearance: f64,
    /// `d_grip`: smallest signed distance from a cloud point to the open gripper's palm and
    /// fingers ([`super::open_gripper`]; m); `+∞` without a gripper.
    pub grip_clearance: f64,
}

/// The four single-arm terms, each in `[−1, 1]`, and their weighted sum (Eq. 14).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SingleArmTerms {
    /// `r_IK`.
    pub ik: f64,
    /// `r_env`.
    pub env: f64,
    /// `r_obj`.
    pub obj: f64,
    /// `r_self`.
    #[serde(rename = "self")]
    pub self_: f64,
    /// `r_grip = tanh(min(d_grip, 0) / s_grip)`, in `[−1, 0]`: only penetration counts.
    pub grip: f64,
    /// `w_IK r_IK + w_env r_env + w_obj r_obj + w_self r_self + w_grip r_grip`.
    pub total: f64,
}

/// Eq. 14 for one arm, plus the open-gripper term.
pub fn single_arm_terms(m: &ArmMeasures, config: &RewardConfig) -> SingleArmTerms {
    let (w, s) = (&config.weights, &config.scales);
    let ik = ik_score(m.ik_residual, s.ik);
    let env = clearance_score(m.env_clearance, s.env);
    let obj = clearance_score(m.obj_clearance, s.obj);
    let self_ = clearance_score(m.self_clearance, s.self_);
    let grip = clearance_score(m.grip_clearance.min(0.0), s.grip);
    SingleArmTerms {
        ik,
        env,
        obj,
        self_,
        grip,
        total: w.ik * ik + w.env * env + w.obj * obj + w.self_ * self_ + w.grip * grip,
    }
}

/// Eq. 15: the dual-arm reward from both arms' terms and the inter-arm clearance `d_inter`.
///
/// Returns `(r_inter, total)` with `total = w_inter r_inter + min(r_single^L, r_single^R)`.
pub fn dual_arm_total(
    left: &SingleArmTerms,
    right: &SingleArmTerms,
    inter_clearance: f64,
    config: &RewardConfig,
) -> (f64, f64) {
    let inter = clearance_score(inter_clearance, config.scales.inter);
    (
        inter,
        config.weights.inter * inter + left.total.min(right.total),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measures(ik: f64, env: f64, obj: f64, self_: f64) -> ArmMeasures {
        ArmMeasures {
            ik_residual: ik,
            env_clearance: env,
            obj_clearance: obj,
            self_clearance: self_,
            grip_clearance: f64::INFINITY,
        }
    }

    #[test]
    fn terms_are_bounded_and_signed() {
        let c = RewardConfig::default();
        for d in [-10.0, -0.01, 0.0, 0.01, 10.0, f64::INFINITY] {
            let s = clearance_score(d, 0.03);
            assert!((-1.0..=1.0).contains(&s));
            assert_eq!(s > 0.0, d > 0.0);
        }
        assert_eq!(ik_score(0.0, 0.02), 0.0);
        assert!(ik_score(1e9, 0.02) >= -1.0);
        let t = single_arm_terms(
            &ArmMeasures {
                grip_clearance: -1.0,
                ..measures(0.5, -1.0, -1.0, -1.0)
            },
            &c,
        );
        assert!(t.total >= -c.single_arm_bound() && t.total < -0.9 * c.single_arm_bound());
    }

    #[test]
    fn single_arm_sum_is_eq_14() {
        let c = RewardConfig::default();
        let t = single_arm_terms(&measures(0.01, 0.02, 0.03, 0.04), &c);
        let expected = 2.0 * (-0.5f64).tanh()
            + (0.02f64 / 0.03).tanh()
            + (1.5f64).tanh()
            + 0.5 * (2.0f64).tanh();
        assert!((t.total - expected).abs() < 1e-12);
    }

    #[test]
    fn only_open_gripper_penetration_costs() {
        let c = RewardConfig::default();
        let clear = single_arm_terms(&measures(0.0, 0.1, 0.1, 0.1), &c);
        let near = single_arm_terms(
            &ArmMeasures {
                grip_clearance: 1e-4,
                ..measures(0.0, 0.1, 0.1, 0.1)
            },
            &c,
        );
        let inside = single_arm_terms(
            &ArmMeasures {
                grip_clearance: -0.005,
                ..measures(0.0, 0.1, 0.1, 0.1)
            },
            &c,
        );
        assert_eq!(clear.grip, 0.0);
        assert_eq!(near.total, clear.total);
        assert!((inside.grip - (-1f64).tanh()).abs() < 1e-12);
        assert!((clear.total - inside.total - 1f64.tanh()).abs() < 1e-12);
    }

    #[test]
    fn dual_arm_takes_the_worse_arm() {
        let c = RewardConfig::default();
        let good = single_arm_terms(&measures(0.0, 0.1, 0.1, 0.1), &c);
        let bad = single_arm_terms(&measures(0.2, -0.05, 0.1, 0.1), &c);
        let (inter, total) = dual_arm_total(&good, &bad, 0.05, &c);
        assert!((inter - 1f64.tanh()).abs() < 1e-12);
        assert!((total - (inter + bad.total)).abs() < 1e-12);
        assert_eq!(dual_arm_total(&bad, &good, 0.05, &c).1, total);
    }
}
