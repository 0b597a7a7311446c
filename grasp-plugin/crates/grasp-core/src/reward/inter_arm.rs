//! Inter-arm clearance `d_inter` (paper Eq. 13): the minimum over all sphere pairs of the two arms,
//! grippers included, of `‖c_i^L − c_j^R‖ − ρ_i^L − ρ_j^R`.

use nalgebra::Vector3;

/// `d_inter` and the pair `(i, j)` attaining it (`i` indexes arm 0's spheres, `j` arm 1's);
/// `None` if either arm has no spheres.
///
/// The exact square root is taken only for candidates that can beat the running minimum:
/// `‖Δ‖ − ρ_i − ρ_j < best` is tested as `‖Δ‖² < (best + ρ_i + ρ_j)²` when the right side is
/// non-negative, which prunes most of the `n_L · n_R` pairs cheaply.
pub fn inter_arm_clearance(
    centres_a: &[Vector3<f64>],
    radii_a: &[f64],
    centres_b: &[Vector3<f64>],
    radii_b: &[f64],
) -> Option<(f64, (usize, usize))> {
    let mut best = f64::INFINITY;
    let mut arg = None;
    for (i, (ca, ra)) in centres_a.iter().zip(radii_a).enumerate() {
        for (j, (cb, rb)) in centres_b.iter().zip(radii_b).enumerate() {
            let reach = best + ra + rb;
            let d2 = (ca - cb).norm_squared();
            if reach >= 0.0 && d2 >= reach * reach {
                continue;
            }
            let d = d2.sqrt() - ra - rb;
            if d < best || arg.is_none() {
                best = d;
                arg = Some((i, j));
            }
        }
    }
    arg.map(|a| (best, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let a: Vec<Vector3<f64>> = (0..7)
            .map(|i| Vector3::new(i as f64 * 0.1, 0.0, 0.0))
            .collect();
        let b: Vec<Vector3<f64>> = (0..5)
            .map(|j| Vector3::new(0.3, 0.5 - j as f64 * 0.11, 0.02 * j as f64))
            .collect();
        let ra: Vec<f64> = (0..7).map(|i| 0.03 + 0.01 * i as f64).collect();
        let rb: Vec<f64> = (0..5).map(|j| 0.05 + 0.02 * j as f64).collect();
        let mut brute = (f64::INFINITY, (0, 0));
        for i in 0..7 {
            for j in 0..5 {
                let d = (a[i] - b[j]).norm() - ra[i] - rb[j];
                if d < brute.0 {
                    brute = (d, (i, j));
                }
            }
        }
        let (d, p) = inter_arm_clearance(&a, &ra, &b, &rb).unwrap();
        assert!(
            (d - brute.0).abs() < 1e-12 && p == brute.1,
            "{d} {p:?} vs {brute:?}"
        );
        assert!(brute.0 < 0.0);
        assert!(inter_arm_clearance(&a, &ra, &[], &[]).is_none());
    }
}
