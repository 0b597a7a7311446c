//! Signed-distance queries against the scene's obstacles (negative inside).
//!
//! The steering evaluates [`min_clearance`] for every particle at every step, so the loop is
//! allocation-free and uses each obstacle's world AABB as a broad phase: the distance to the
//! box is a lower bound on the signed distance, so an obstacle whose bound already exceeds the
//! best clearance found cannot improve it and is skipped.

use nalgebra::Point3;

use super::obstacle::Obstacle;

/// Errors from clearance queries with inconsistent arguments.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ClearanceError {
    /// `centers` and `radii` have different lengths.
    #[error("{centers} sphere centres but {radii} radii")]
    LengthMismatch {
        /// Number of centres.
        centers: usize,
        /// Number of radii.
        radii: usize,
    },
    /// `k` must be at least 1 for a bottom-k mean.
    #[error("k must be at least 1")]
    ZeroK,
}

/// The smallest sphere clearance `SDF(c_i) - ρ_i` over spheres and obstacles (paper Eq. 11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// The clearance in metres (negative means penetration). `+inf` with no obstacles or no
    /// spheres; NaN if a centre or radius is not finite.
    pub distance: f64,
    /// Index of the obstacle that attains it (`None` with no obstacles/spheres, or NaN input).
    pub obstacle: Option<usize>,
    /// Index of the sphere that attains it (for NaN input: the first non-finite sphere).
    pub sphere: Option<usize>,
}

/// Signed distance from `p` to every obstacle, in obstacle order.
pub fn signed_distances(obstacles: &[Obstacle], p: &Point3<f64>) -> Vec<f64> {
    obstacles.iter().map(|o| o.signed_distance(p)).collect()
}

/// Signed distances of a batch of points to every obstacle, row-major: entry
/// `i * obstacles.len() + j` is point `i` against obstacle `j`.
pub fn signed_distances_batch(obstacles: &[Obstacle], points: &[Point3<f64>]) -> Vec<f64> {
    let mut out = Vec::with_capacity(points.len() * obstacles.len());
    for p in points {
        out.extend(obstacles.iter().map(|o| o.signed_distance(p)));
    }
    out
}

/// Signed distance to the nearest obstacle and its index, or `None` without obstacles.
/// A non-finite point gives `Some((NaN, 0))`.
pub fn nearest_obstacle(obstacles: &[Obstacle], p: &Point3<f64>) -> Option<(f64, usize)> {
    if obstacles.is_empty() {
        return None;
    }
    if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
        return Some((f64::NAN, 0));
    }
    let mut best = (f64::INFINITY, 0);
    for (j, o) in obstacles.iter().enumerate() {
        if o.aabb_lower_bound(p) >= best.0 {
            continue;
        }
        let d = o.signed_distance(p);
        if d < best.0 {
            best = (d, j);
        }
    }
    Some(best)
}

/// [`nearest_obstacle`] for each point of a batch (e.g. collision-sphere centres).
pub fn nearest_obstacle_batch(
    obstacles: &[Obstacle],
    points: &[Point3<f64>],
) -> Vec<Option<(f64, usize)>> {
    points
        .iter()
        .map(|p| nearest_obstacle(obstacles, p))
        .collect()
}

/// `min_{i, j} SDF_j(c_i) - ρ_i` over spheres `i` and obstacles `j` (paper Eq. 11).
pub fn min_clearance(
    obstacles: &[Obstacle],
    centers: &[Point3<f64>],
    radii: &[f64],
) -> Result<Clearance, ClearanceError> {
    if centers.len() != radii.len() {
        return Err(ClearanceError::LengthMismatch {
            centers: centers.len(),
            radii: radii.len(),
        });
    }
    let mut best = Clearance {
        distance: f64::INFINITY,
        obstacle: None,
        sphere: None,
    };
    for (i, (c, &r)) in centers.iter().zip(radii).enumerate() {
        if !(c.x.is_finite() && c.y.is_finite() && c.z.is_finite() && r.is_finite()) {
            // A NaN must not be hidden by the `<` comparisons below: report it.
            return Ok(Clearance {
                distance: f64::NAN,
                obstacle: None,
                sphere: Some(i),
            });
        }
        for (j, o) in obstacles.iter().enumerate() {
            if o.aabb_lower_bound(c) - r >= best.distance {
                continue;
            }
            let v = o.signed_distance(c) - r;
            if v < best.distance {
                best = Clearance {
                    distance: v,
                    obstacle: Some(j),
                    sphere: Some(i),
                };
            }
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Vector3};

    #[test]
    fn deep_spheres_are_not_skipped_by_the_bounding_box_test() {
        // One box; the first sphere is shallowly inside, the second deep inside. The deeper one
        // must win although the first already made `best` negative.
        let text = "[[robots]]\nname = \"a\"\nmodel = \"panda\"\nbase = { xyz = [2.0, 0.0, 0.0] }\n\
                    [[obstacles]]\nname = \"block\"\npose = { xyz = [0.0, 0.0, 0.0] }\n\
                    shape = { type = \"box\", size = [0.2, 0.2, 0.2] }\n\
                    [object]\npose = { xyz = [1.0, 0.0, 0.05] }\nshape = { type = \"sphere\", radius = 0.05 }\n";
        let scene = crate::scene::Scene::from_toml_str(text, "deep", None).unwrap();
        let centres = [Point3::new(0.095, 0.0, 0.0), Point3::new(0.0, 0.0, 0.0)];
        let radii = [0.01, 0.01];
        let c = min_clearance(scene.obstacles(), &centres, &radii).unwrap();
        // The centre sphere is 0.1 deep, minus its radius.
        assert!((c.distance + 0.11).abs() < 1e-9, "{c:?}");
        assert_eq!(c.sphere, Some(1));
    }

    fn table() -> Vec<Obstacle> {
        vec![
            Obstacle::new_box(
                "table",
                Vector3::new(0.5, 0.5, 0.05),
                Isometry3::translation(0.0, 0.0, 0.4),
            )
            .unwrap(),
            Obstacle::new_half_space("floor", Vector3::z(), Isometry3::identity()).unwrap(),
        ]
    }

    #[test]
    fn broad_phase_gives_the_same_answer_as_brute_force() {
        let obs = table();
        let centers: Vec<_> = (0..50)
            .map(|i| {
                let t = i as f64 * 0.37;
                Point3::new(
                    t.sin() * 0.8,
                    (1.3 * t).cos() * 0.8,
                    0.1 + (0.7 * t).sin().abs(),
                )
            })
            .collect();
        let radii: Vec<_> = (0..50).map(|i| 0.01 + 0.001 * i as f64).collect();
        let got = min_clearance(&obs, &centers, &radii).unwrap();
        let mut want = f64::INFINITY;
        for (c, r) in centers.iter().zip(&radii) {
            for o in &obs {
                want = want.min(o.signed_distance(c) - r);
            }
        }
        assert_eq!(got.distance, want);
        let (i, j) = (got.sphere.unwrap(), got.obstacle.unwrap());
        assert_eq!(obs[j].signed_distance(&centers[i]) - radii[i], want);
    }

    #[test]
    fn nan_and_mismatch_are_reported() {
        let obs = table();
        let c = [Point3::new(0.0, 0.0, 1.0), Point3::new(f64::NAN, 0.0, 0.0)];
        let r = min_clearance(&obs, &c, &[0.1, 0.1]).unwrap();
        assert!(r.distance.is_nan());
        assert_eq!(r.sphere, Some(1));
        assert!(min_clearance(&obs, &c, &[0.1]).is_err());
        assert_eq!(
            min_clearance(&[], &c[..1], &[0.1]).unwrap().distance,
            f64::INFINITY
        );
        assert!(nearest_obstacle(&obs, &c[1]).unwrap().0.is_nan());
        assert_eq!(nearest_obstacle(&[], &c[0]), None);
    }
}
