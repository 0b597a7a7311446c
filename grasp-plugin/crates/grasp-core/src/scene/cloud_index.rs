//! A small k-d tree over an observed point cloud and the sphere-to-cloud clearance
//! `d_obj = BottomKMean_k { ‖c_i − p_j‖ − ρ_i }` over all sphere/point pairs (paper Eq. 12b).
//!
//! The tree is built once per scene. A query keeps one global max-heap of the `k` smallest
//! values seen so far across all spheres; a node is skipped when the distance to its bounding
//! box minus the sphere radius cannot beat the heap's worst entry, and points are compared with
//! squared distances so that only candidates that enter the heap cost a square root.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::Point3;

use super::sdf::ClearanceError;
use crate::io::cloud::PointCloud;

/// Points per leaf: small enough to prune well, large enough to keep the tree shallow.
const LEAF_SIZE: usize = 12;
const NO_CHILD: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct Node {
    min: [f64; 3],
    max: [f64; 3],
    start: u32,
    end: u32,
    left: u32,
    right: u32,
}

impl Node {
    #[inline]
    fn box_dist2(&self, c: &[f64; 3]) -> f64 {
        let mut d2 = 0.0;
        for ((lo, hi), x) in self.min.iter().zip(&self.max).zip(c) {
            let d = (lo - x).max(x - hi).max(0.0);
            d2 += d * d;
        }
        d2
    }
}

/// A k-d tree over the points of a [`PointCloud`].
#[derive(Debug, Clone)]
pub struct CloudIndex {
    points: Vec<[f64; 3]>,
    nodes: Vec<Node>,
}

/// `f64` with a total order, for the heap (values are finite by construction).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ordered(f64);
impl Eq for Ordered {}
impl PartialOrd for Ordered {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ordered {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl CloudIndex {
    /// Builds the tree (O(n log n)). The cloud is non-empty and finite by construction.
    pub fn new(cloud: &PointCloud) -> Self {
        let points: Vec<[f64; 3]> = cloud.points().iter().map(|p| [p.x, p.y, p.z]).collect();
        let mut index = CloudIndex {
            nodes: Vec::with_capacity(2 * points.len() / LEAF_SIZE + 1),
            points,
        };
        let n = index.points.len();
        index.build(0, n);
        index
    }

    fn build(&mut self, start: usize, end: usize) -> u32 {
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for p in &self.points[start..end] {
            for a in 0..3 {
                min[a] = min[a].min(p[a]);
                max[a] = max[a].max(p[a]);
            }
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            min,
            max,
            start: start as u32,
            end: end as u32,
            left: NO_CHILD,
            right: NO_CHILD,
        });
        if end - start > LEAF_SIZE {
            // Split the widest axis at the median so the tree stays balanced.
            let axis = (0..3)
                .max_by(|&a, &b| (max[a] - min[a]).total_cmp(&(max[b] - min[b])))
                .unwrap_or(0);
            let mid = start + (end - start) / 2;
            self.points[start..end]
                .select_nth_unstable_by(mid - start, |p, q| p[axis].total_cmp(&q[axis]));
            let left = self.build(start, mid);
            let right = self.build(mid, end);
            let node = &mut self.nodes[id as usize];
            node.left = left;
            node.right = right;
        }
        id
    }

    /// Number of indexed points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// `true` if the index holds no points (never, for an index built from a [`PointCloud`]).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Mean of the `k` smallest values of `‖c_i − p_j‖ − ρ_i` over all spheres `i` and cloud
    /// points `j` (paper Eq. 12b). `k` larger than the number of pairs is clamped to it.
    /// Returns `+inf` with no spheres and NaN if a centre or radius is not finite.
    pub fn bottom_k_mean(
        &self,
        centers: &[Point3<f64>],
        radii: &[f64],
        k: usize,
    ) -> Result<f64, ClearanceError> {
        if centers.len() != radii.len() {
            return Err(ClearanceError::LengthMismatch {
                centers: centers.len(),
                radii: radii.len(),
            });
        }
        if k == 0 {
            return Err(ClearanceError::ZeroK);
        }
        if centers.is_empty() || self.points.is_empty() {
            return Ok(f64::INFINITY);
        }
        let k = k.min(centers.len().saturating_mul(self.points.len()));
        let mut heap: BinaryHeap<Ordered> = BinaryHeap::with_capacity(k + 1);
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        for (c, &r) in centers.iter().zip(radii) {
            if !(c.x.is_finite() && c.y.is_finite() && c.z.is_finite() && r.is_finite()) {
                return Ok(f64::NAN);
            }
            let c = [c.x, c.y, c.z];
            stack.clear();
            stack.push(0);
            while let Some(id) = stack.pop() {
                let node = &self.nodes[id as usize];
                // A value enters the heap only if it is below the current worst; in distance
                // terms the point must be closer than `worst + r`.
                let threshold = if heap.len() < k {
                    f64::INFINITY
                } else {
                    heap.peek().map_or(f64::INFINITY, |w| w.0) + r
                };
                if threshold <= 0.0 || node.box_dist2(&c) >= threshold * threshold {
                    continue;
                }
                if node.left == NO_CHILD {
                    for p in &self.points[node.start as usize..node.end as usize] {
                        let d2 =
                            (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
                        if heap.len() < k {
                            heap.push(Ordered(d2.sqrt() - r));
                        } else {
                            let worst = heap.peek().map_or(f64::INFINITY, |w| w.0);
                            let t = worst + r;
                            if t > 0.0 && d2 < t * t {
                                let v = d2.sqrt() - r;
                                if v < worst {
                                    heap.pop();
                                    heap.push(Ordered(v));
                                }
                            }
                        }
                    }
                } else {
                    let (l, rgt) = (node.left, node.right);
                    let dl = self.nodes[l as usize].box_dist2(&c);
                    let dr = self.nodes[rgt as usize].box_dist2(&c);
                    // Pop order is LIFO: push the farther child first so the nearer is visited
                    // first and tightens the threshold sooner.
                    if dl <= dr {
                        stack.push(rgt);
                        stack.push(l);
                    } else {
                        stack.push(l);
                        stack.push(rgt);
                    }
                }
            }
        }
        let sum: f64 = heap.iter().map(|v| v.0).sum();
        Ok(sum / heap.len() as f64)
    }
}

impl CloudIndex {
    /// The smallest `value(p)` over the indexed points, by branch and bound.
    ///
    /// `bound(min, max)` must be a lower bound of `value` over every point of the axis-aligned
    /// box `[min, max]`; a node whose bound is not below the best value so far is skipped. With
    /// an exact bound this returns exactly the brute-force minimum, visiting only the nodes near
    /// the minimiser. `+inf` for an empty index.
    pub fn min_by_bound(
        &self,
        bound: impl Fn(&[f64; 3], &[f64; 3]) -> f64,
        value: impl Fn(&[f64; 3]) -> f64,
    ) -> f64 {
        let mut best = f64::INFINITY;
        if self.nodes.is_empty() {
            return best;
        }
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id as usize];
            if bound(&node.min, &node.max) >= best {
                continue;
            }
            if node.left == NO_CHILD {
                for p in &self.points[node.start as usize..node.end as usize] {
                    best = best.min(value(p));
                }
            } else {
                let (l, r) = (
                    &self.nodes[node.left as usize],
                    &self.nodes[node.right as usize],
                );
                // LIFO: push the child with the larger bound first so the nearer one tightens
                // `best` before the farther one is tested.
                if bound(&l.min, &l.max) <= bound(&r.min, &r.max) {
                    stack.push(node.right);
                    stack.push(node.left);
                } else {
                    stack.push(node.left);
                    stack.push(node.right);
                }
            }
        }
        best
    }
}

/// Convenience: `d_obj` for a cloud without keeping an index (builds one each call; prefer
/// [`CloudIndex::bottom_k_mean`] in loops).
pub fn bottom_k_mean(
    cloud: &PointCloud,
    centers: &[Point3<f64>],
    radii: &[f64],
    k: usize,
) -> Result<f64, ClearanceError> {
    CloudIndex::new(cloud).bottom_k_mean(centers, radii, k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(points: &[Point3<f64>], centers: &[Point3<f64>], radii: &[f64], k: usize) -> f64 {
        let mut v: Vec<f64> = centers
            .iter()
            .zip(radii)
            .flat_map(|(c, r)| points.iter().map(move |p| (p - c).norm() - r))
            .collect();
        v.sort_by(f64::total_cmp);
        let k = k.min(v.len());
        v[..k].iter().sum::<f64>() / k as f64
    }

    #[test]
    fn matches_brute_force_including_overlaps_and_duplicates() {
        let mut pts: Vec<Point3<f64>> = (0..500)
            .map(|i| {
                let t = i as f64;
                Point3::new(
                    (t * 0.731).sin(),
                    (t * 1.37).cos() * 0.5,
                    (t * 0.113).sin() * 0.2,
                )
            })
            .collect();
        pts.extend(std::iter::repeat_n(Point3::new(0.1, 0.1, 0.1), 30)); // duplicate points
        let cloud = PointCloud::new(pts.clone(), None).unwrap();
        let idx = CloudIndex::new(&cloud);
        let centers: Vec<_> = (0..20)
            .map(|i| Point3::new(i as f64 * 0.1 - 1.0, 0.3, 0.05 * i as f64))
            .collect();
        let radii: Vec<_> = (0..20).map(|i| 0.02 + 0.01 * (i % 5) as f64).collect();
        for k in [1, 2, 7, 32, 100, 10_000, 1_000_000] {
            let got = idx.bottom_k_mean(&centers, &radii, k).unwrap();
            let want = brute(&pts, &centers, &radii, k);
            assert!((got - want).abs() < 1e-12, "k={k}: {got} vs {want}");
        }
    }
}
