//! Partial views: keep a surface point only if some camera sees it.
//!
//! A point `p` on triangle `i` with normal `n` is visible from camera `c` when it faces the
//! camera (`n · (c − p) > 0`) and the open segment from `c` to `p` hits no triangle first.
//! With several cameras a point is kept if any camera sees it (a merged multi-view cloud).
//!
//! Ray casts use a bounding-volume hierarchy ([`Occluder`]): median split along the longest
//! axis of the centroid box, leaves of at most 4 triangles. Build cost `O(T log T)`; a query
//! is `O(log T)` for well-spread meshes (`O(T)` worst case, same as brute force). For a
//! 2,500-triangle object a 2,048-point view takes a few milliseconds; see `docs/objects.md`.
//! Hits with segment parameter `t ≥ 1 − 1e-9` and hits on `p`'s own triangle are ignored, so a
//! point does not occlude itself.
//!
//! Candidates are drawn with [`SurfaceSampler`] until `count` visible points are found; noise
//! is added after the visibility test (the sensor sees the true surface, then errs).

use nalgebra::{Point3, Vector3};
use rand::{Rng, RngExt};

use super::ObjectError;
use super::sampling::{SampleOptions, SurfaceSampler, noise};
use crate::io::cloud::PointCloud;
use crate::io::mesh::TriangleMesh;

const LEAF_SIZE: usize = 4;
/// Traversal stack size: enough for 2^60 leaves of a balanced tree.
const STACK_DEPTH: usize = 128;
/// Segment hits this close to the target point (as a fraction of the segment) are ignored.
const END_TOLERANCE: f64 = 1e-9;

#[derive(Debug, Clone)]
struct Node {
    lo: Point3<f64>,
    hi: Point3<f64>,
    /// Leaf: triangles `order[start..start + count]`; inner node: `count == 0`, children
    /// `left` and `right`.
    start: usize,
    count: usize,
    left: usize,
    right: usize,
}

/// A BVH over a mesh's triangles answering "does this segment hit any triangle?".
#[derive(Debug, Clone)]
pub struct Occluder {
    tris: Vec<[Point3<f64>; 3]>,
    order: Vec<usize>,
    nodes: Vec<Node>,
}

fn tri_bounds(t: &[Point3<f64>; 3]) -> (Point3<f64>, Point3<f64>) {
    (t[0].inf(&t[1]).inf(&t[2]), t[0].sup(&t[1]).sup(&t[2]))
}

impl Occluder {
    /// Builds the hierarchy; errors on an out-of-range index or non-finite vertex.
    pub fn new(mesh: &TriangleMesh) -> Result<Occluder, ObjectError> {
        let n = mesh.vertices.len();
        let mut tris = Vec::with_capacity(mesh.triangles.len());
        for (i, t) in mesh.triangles.iter().enumerate() {
            if t.iter().any(|&k| k as usize >= n) {
                return Err(ObjectError::invalid(
                    &format!("mesh.triangles[{i}]"),
                    format!("index out of range ({t:?}, {n} vertices)"),
                ));
            }
            let c = t.map(|k| mesh.vertices[k as usize]);
            if c.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
                return Err(ObjectError::invalid(
                    &format!("mesh.triangles[{i}]"),
                    "has a non-finite vertex",
                ));
            }
            tris.push(c);
        }
        let mut occ = Occluder {
            order: (0..tris.len()).collect(),
            tris,
            nodes: Vec::new(),
        };
        if !occ.tris.is_empty() {
            let boxes: Vec<_> = occ.tris.iter().map(tri_bounds).collect();
            let centroids: Vec<_> = occ
                .tris
                .iter()
                .map(|t| Point3::from((t[0].coords + t[1].coords + t[2].coords) / 3.0))
                .collect();
            occ.build(0, occ.order.len(), &boxes, &centroids);
        }
        Ok(occ)
    }

    /// Builds the node for `order[start..end]` and returns its index.
    /// `boxes[i]` and `centroids[i]` are triangle `i`'s bounds and centroid, precomputed
    /// once so that each level of the recursion only reads them.
    fn build(
        &mut self,
        start: usize,
        end: usize,
        boxes: &[(Point3<f64>, Point3<f64>)],
        centroids: &[Point3<f64>],
    ) -> usize {
        let (mut lo, mut hi) = boxes[self.order[start]];
        let (mut clo, mut chi) = (lo, hi);
        for (k, &i) in self.order[start..end].iter().enumerate() {
            let (a, b) = boxes[i];
            lo = lo.inf(&a);
            hi = hi.sup(&b);
            let c = centroids[i];
            if k == 0 {
                (clo, chi) = (c, c);
            }
            clo = clo.inf(&c);
            chi = chi.sup(&c);
        }
        let id = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            start,
            count: end - start,
            left: 0,
            right: 0,
        });
        if end - start <= LEAF_SIZE {
            return id;
        }
        let extent = chi - clo;
        let axis = extent.imax();
        let mid = start + (end - start) / 2;
        // select_nth_unstable is deterministic for a given input, so builds are reproducible.
        self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            centroids[a][axis].total_cmp(&centroids[b][axis])
        });
        let left = self.build(start, mid, boxes, centroids);
        let right = self.build(mid, end, boxes, centroids);
        let node = &mut self.nodes[id];
        node.count = 0;
        node.left = left;
        node.right = right;
        id
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// `true` if there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// `true` if the segment `from → to` hits any triangle other than `skip` at a parameter
    /// `t ∈ (0, 1 − 1e-9)`.
    pub fn segment_blocked(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        skip: Option<usize>,
    ) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let d = to - from;
        let t_max = 1.0 - END_TOLERANCE;
        let inv = Vector3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        // Median splits give a balanced tree (depth ≈ log2(T / 4)), so a fixed stack suffices;
        // a heap-allocated one per ray costs ~20 % on small meshes.
        let mut stack = [0usize; STACK_DEPTH];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let id = stack[top];
            let node = &self.nodes[id];
            if !slab_hit(from, &inv, &node.lo, &node.hi, t_max) {
                continue;
            }
            if node.count > 0 {
                for &i in &self.order[node.start..node.start + node.count] {
                    if Some(i) == skip {
                        continue;
                    }
                    if segment_triangle(from, &d, &self.tris[i])
                        .is_some_and(|t| t > 0.0 && t < t_max)
                    {
                        return true;
                    }
                }
            } else if top + 2 <= STACK_DEPTH {
                stack[top] = node.left;
                stack[top + 1] = node.right;
                top += 2;
            } else {
                // Unreachable for balanced trees; stay correct anyway by brute-forcing the
                // subtree's leaves.
                return self.subtree_blocked(node.left, from, &d, skip, t_max)
                    || self.subtree_blocked(node.right, from, &d, skip, t_max);
            }
        }
        false
    }

    /// Recursive any-hit query below `id` (fallback when the explicit stack is full).
    fn subtree_blocked(
        &self,
        id: usize,
        from: &Point3<f64>,
        d: &Vector3<f64>,
        skip: Option<usize>,
        t_max: f64,
    ) -> bool {
        let node = &self.nodes[id];
        if node.count > 0 {
            self.order[node.start..node.start + node.count]
                .iter()
                .any(|&i| {
                    Some(i) != skip
                        && segment_triangle(from, d, &self.tris[i])
                            .is_some_and(|t| t > 0.0 && t < t_max)
                })
        } else {
            self.subtree_blocked(node.left, from, d, skip, t_max)
                || self.subtree_blocked(node.right, from, d, skip, t_max)
        }
    }

    /// The same query by testing every triangle (reference for tests and benchmarks).
    pub fn segment_blocked_brute_force(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        skip: Option<usize>,
    ) -> bool {
        let d = to - from;
        let t_max = 1.0 - END_TOLERANCE;
        self.tris.iter().enumerate().any(|(i, tri)| {
            Some(i) != skip && segment_triangle(from, &d, tri).is_some_and(|t| t > 0.0 && t < t_max)
        })
    }
}

/// Ray-box slab test restricted to `t ∈ [0, t_max]`. Infinite `inv` components (axis-parallel
/// rays) work out through IEEE arithmetic, except `0 * inf = NaN`, which `max`/`min` skip.
fn slab_hit(
    o: &Point3<f64>,
    inv: &Vector3<f64>,
    lo: &Point3<f64>,
    hi: &Point3<f64>,
    t_max: f64,
) -> bool {
    let mut t0: f64 = 0.0;
    let mut t1 = t_max;
    for k in 0..3 {
        let a = (lo[k] - o[k]) * inv[k];
        let b = (hi[k] - o[k]) * inv[k];
        let (near, far) = if a <= b { (a, b) } else { (b, a) };
        // NaN (origin on a slab plane of a parallel ray) leaves the interval unchanged.
        t0 = t0.max(near);
        t1 = t1.min(far);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Möller-Trumbore: parameter `t` of the hit of `o + t d` with the triangle, if any.
fn segment_triangle(o: &Point3<f64>, d: &Vector3<f64>, tri: &[Point3<f64>; 3]) -> Option<f64> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-300 {
        return None; // parallel (or degenerate triangle)
    }
    let inv = 1.0 / det;
    let s = o - tri[0];
    let u = s.dot(&p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = d.dot(&q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(&q) * inv)
}

/// Samples `options.count` surface points of `mesh` visible from at least one of `cameras`,
/// with normals (see the module docs). Errors if a camera is not finite, if no camera is
/// given, or if fewer than `count` visible points turn up among
/// `count * options.max_candidates_factor` candidates.
pub fn sample_partial_view(
    mesh: &TriangleMesh,
    cameras: &[Point3<f64>],
    options: &SampleOptions,
    rng: &mut dyn Rng,
) -> Result<PointCloud, ObjectError> {
    options.validate()?;
    if cameras.is_empty() {
        return Err(ObjectError::invalid(
            "cameras",
            "at least one camera position is needed",
        ));
    }
    for (i, c) in cameras.iter().enumerate() {
        if !c.iter().all(|x| x.is_finite()) {
            return Err(ObjectError::invalid(
                &format!("cameras[{i}]"),
                format!("must be finite, got {c:?}"),
            ));
        }
    }
    let sampler = SurfaceSampler::new(mesh)?;
    let occluder = Occluder::new(mesh)?;
    let budget = options.count.saturating_mul(options.max_candidates_factor);
    let mut points = Vec::with_capacity(options.count);
    let mut normals = Vec::with_capacity(options.count);
    let mut candidates = 0;
    while points.len() < options.count && candidates < budget {
        candidates += 1;
        let s = sampler.sample(rng);
        let seen = cameras.iter().any(|c| {
            s.normal.dot(&(c - s.point)) > 0.0
                && !occluder.segment_blocked(c, &s.point, Some(s.triangle))
        });
        if seen {
            points.push(s.point + noise(rng, options.noise_sigma));
            normals.push(s.normal);
        }
    }
    if points.len() < options.count {
        return Err(ObjectError::NotEnoughVisible {
            wanted: options.count,
            found: points.len(),
            candidates,
        });
    }
    Ok(PointCloud::new(points, Some(normals))?)
}

/// A random camera position looking at `target`, as dataset generators place virtual depth
/// cameras: distance uniform in `distance` (metres), azimuth uniform in [0, 2π), elevation
/// (angle above the XY plane) uniform in `elevation` (radians, within [−π/2, π/2]). Uniform in
/// angle, not in solid angle: views near the poles are denser, which suits tabletop scenes
/// where cameras look down at moderate angles.
pub fn random_camera(
    target: &Point3<f64>,
    distance: (f64, f64),
    elevation: (f64, f64),
    rng: &mut dyn Rng,
) -> Result<Point3<f64>, ObjectError> {
    if !target.iter().all(|x| x.is_finite()) {
        return Err(ObjectError::invalid(
            "camera.target",
            format!("must be finite, got {target:?}"),
        ));
    }
    let (d0, d1) = distance;
    if !(d0.is_finite() && d1.is_finite() && d0 > 0.0 && d0 <= d1) {
        return Err(ObjectError::invalid(
            "camera.distance",
            format!("must be finite with 0 < min <= max, got ({d0}, {d1})"),
        ));
    }
    let (e0, e1) = elevation;
    let half_pi = std::f64::consts::FRAC_PI_2;
    if !(e0.is_finite() && e1.is_finite() && -half_pi <= e0 && e0 <= e1 && e1 <= half_pi) {
        return Err(ObjectError::invalid(
            "camera.elevation",
            format!("must satisfy -pi/2 <= min <= max <= pi/2, got ({e0}, {e1})"),
        ));
    }
    let d = rng.random_range(d0..=d1);
    let azimuth = rng.random_range(0.0..std::f64::consts::TAU);
    let e = rng.random_range(e0..=e1);
    Ok(target + d * Vector3::new(e.cos() * azimuth.cos(), e.cos() * azimuth.sin(), e.sin()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::object::{ObjectSpec, SphereParams};
    use rand::rngs::StdRng;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn bvh_agrees_with_brute_force() {
        let mesh = ObjectSpec::Sphere(SphereParams {
            radius: 0.1,
            segments: 24,
            rings: 12,
        })
        .mesh()
        .unwrap();
        let occ = Occluder::new(&mesh).unwrap();
        let mut rng = StdRng::seed_from_u64(5);
        let mut blocked = 0;
        for _ in 0..3000 {
            let mut p = || {
                Point3::new(
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.2..0.4),
                )
            };
            let (a, b) = (p(), p());
            let fast = occ.segment_blocked(&a, &b, None);
            assert_eq!(
                fast,
                occ.segment_blocked_brute_force(&a, &b, None),
                "{a} {b}"
            );
            blocked += fast as usize;
        }
        // Both outcomes must occur, or the comparison proves nothing.
        assert!(blocked > 300 && blocked < 2700, "{blocked}");
    }

    #[test]
    fn random_cameras_respect_their_ranges() {
        let target = Point3::new(0.1, -0.2, 0.05);
        let mut rng = StdRng::seed_from_u64(9);
        for _ in 0..500 {
            let c = random_camera(&target, (0.4, 0.8), (0.2, 1.0), &mut rng).unwrap();
            let v = c - target;
            let (d, e) = (v.norm(), (v.z / v.norm()).asin());
            assert!((0.4 - 1e-12..=0.8 + 1e-12).contains(&d), "{d}");
            assert!((0.2 - 1e-12..=1.0 + 1e-12).contains(&e), "{e}");
        }
        let a = random_camera(
            &target,
            (0.5, 0.5),
            (0.3, 0.3),
            &mut StdRng::seed_from_u64(1),
        )
        .unwrap();
        let b = random_camera(
            &target,
            (0.5, 0.5),
            (0.3, 0.3),
            &mut StdRng::seed_from_u64(1),
        )
        .unwrap();
        assert_eq!(a, b);
        assert!(random_camera(&target, (0.0, 1.0), (0.0, 1.0), &mut rng).is_err());
        assert!(random_camera(&target, (1.0, 0.5), (0.0, 1.0), &mut rng).is_err());
        let e = random_camera(&target, (0.5, 1.0), (0.0, 2.0), &mut rng)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("camera.elevation"), "{e}");
        assert!(random_camera(&target, (0.5, f64::NAN), (0.0, 1.0), &mut rng).is_err());
    }

    #[test]
    fn axis_parallel_segments() {
        let mesh = crate::io::mesh::box_mesh(Vector3::repeat(1.0));
        let occ = Occluder::new(&mesh).unwrap();
        assert!(occ.segment_blocked(
            &Point3::new(0.5, 0.5, 5.0),
            &Point3::new(0.5, 0.5, -5.0),
            None
        ));
        assert!(!occ.segment_blocked(
            &Point3::new(1.5, 0.5, 5.0),
            &Point3::new(1.5, 0.5, -5.0),
            None
        ));
        assert!(!occ.segment_blocked(
            &Point3::new(0.5, 0.5, 5.0),
            &Point3::new(0.5, 0.5, 2.0),
            None
        ));
    }
}
