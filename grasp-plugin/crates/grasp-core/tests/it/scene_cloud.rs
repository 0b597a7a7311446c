//! BottomKMean (paper Eq. 12b) against a brute-force computation.

use grasp_core::scene::cloud_index::{self, CloudIndex};
use grasp_core::scene::{ClearanceError, PointCloud};
use nalgebra::Point3;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn brute(points: &[Point3<f64>], centers: &[Point3<f64>], radii: &[f64], k: usize) -> f64 {
    let mut v = Vec::new();
    for (c, r) in centers.iter().zip(radii) {
        for p in points {
            v.push((p - c).norm() - r);
        }
    }
    v.sort_by(f64::total_cmp);
    let k = k.min(v.len());
    v[..k].iter().sum::<f64>() / k as f64
}

fn object_cloud(rng: &mut Lcg, n: usize) -> Vec<Point3<f64>> {
    // Points on a 10 cm sphere surface around (0.6, 0, 0.5), like an observed object.
    (0..n)
        .map(|_| {
            let z = 2.0 * rng.next() - 1.0;
            let phi = std::f64::consts::TAU * rng.next();
            let s = (1.0 - z * z).sqrt();
            Point3::new(
                0.6 + 0.1 * s * phi.cos(),
                0.1 * s * phi.sin(),
                0.5 + 0.1 * z,
            )
        })
        .collect()
}

#[test]
fn bottom_k_mean_matches_brute_force() {
    let mut rng = Lcg(3);
    let pts = object_cloud(&mut rng, 2048);
    let cloud = PointCloud::new(pts.clone(), None).unwrap();
    let index = CloudIndex::new(&cloud);
    assert_eq!(index.len(), 2048);
    for trial in 0..20 {
        // Spheres of a gripper approaching the object: some far, some overlapping the cloud.
        let spread = 0.05 + 0.02 * trial as f64;
        let centers: Vec<_> = (0..60)
            .map(|_| {
                Point3::new(
                    0.6 + spread * (2.0 * rng.next() - 1.0),
                    spread * (2.0 * rng.next() - 1.0),
                    0.5 + spread * (2.0 * rng.next() - 1.0),
                )
            })
            .collect();
        let radii: Vec<_> = (0..60).map(|_| 0.005 + 0.03 * rng.next()).collect();
        for k in [1, 5, 16, 64, 500] {
            let got = index.bottom_k_mean(&centers, &radii, k).unwrap();
            let want = brute(&pts, &centers, &radii, k);
            assert!(
                (got - want).abs() < 1e-12,
                "trial {trial} k {k}: {got} vs {want}"
            );
        }
    }
    let c = [Point3::new(0.0, 0.0, 0.0)];
    assert_eq!(
        cloud_index::bottom_k_mean(&cloud, &c, &[0.01], 3).unwrap(),
        index.bottom_k_mean(&c, &[0.01], 3).unwrap()
    );
}

#[test]
fn bottom_k_mean_edge_cases() {
    let cloud = PointCloud::new(
        vec![Point3::new(1.0, 0.0, 0.0), Point3::new(3.0, 0.0, 0.0)],
        None,
    )
    .unwrap();
    let index = CloudIndex::new(&cloud);
    let c = [Point3::origin()];
    // k clamps to the number of pairs: mean of (1 - 0.5, 3 - 0.5).
    assert_eq!(index.bottom_k_mean(&c, &[0.5], 10).unwrap(), 1.5);
    assert_eq!(index.bottom_k_mean(&c, &[0.5], 1).unwrap(), 0.5);
    // A sphere swallowing points gives negative clearance.
    assert_eq!(index.bottom_k_mean(&c, &[2.0], 1).unwrap(), -1.0);
    assert_eq!(
        index.bottom_k_mean(&c, &[0.5], 0),
        Err(ClearanceError::ZeroK)
    );
    assert!(matches!(
        index.bottom_k_mean(&c, &[0.5, 0.1], 1),
        Err(ClearanceError::LengthMismatch { .. })
    ));
    assert_eq!(index.bottom_k_mean(&[], &[], 1).unwrap(), f64::INFINITY);
    assert!(
        index
            .bottom_k_mean(&[Point3::new(f64::NAN, 0.0, 0.0)], &[0.1], 1)
            .unwrap()
            .is_nan()
    );
}
