//! Provably conservative sphere covers of triangle meshes, and the covers of the shipped robots.
//!
//! # The guarantee
//! [`cover_triangles`] returns spheres `(c_j, r_j)` such that **every triangle of the input lies
//! inside `B(c_j, r_j − margin)` for some `j`**. It is checked, not hoped for: each (subdivided)
//! triangle is assigned to a sphere whose radius is set from that triangle's three vertices, and a
//! ball is convex, so a ball holding a triangle's vertices holds the whole triangle: every point
//! of the mesh surface (vertices, edges, interiors, not just samples) is at least `margin` deep
//! inside a sphere. [`is_covered`] re-checks the invariant for any sphere set.
//!
//! # The algorithm
//! 1. Triangles are split at the midpoint of their longest edge until no edge exceeds
//!    [`CoverConfig::max_edge`] (the surface is unchanged; small pieces let spheres fit tightly).
//! 2. Each link starts with one ball around all its triangles (centre from Bădoiu–Clarkson
//!    iterations towards the smallest enclosing ball, radius to the farthest vertex plus the
//!    margin).
//! 3. Top-down refinement: each step takes, over all links, the ball whose split saves the most
//!    union volume ([`cost`]; every bit of it beyond the mesh is a potential false collision),
//!    splits its triangles in two (2-means seeded at the two centroids farthest apart, assigning
//!    by farthest vertex), and gives each half its own ball. The link's balls are then shrunk in
//!    turn to the triangles no other ball holds (re-centred on them), which keeps the invariant
//!    and drops balls that became redundant. It stops at the sphere budget or when no split saves
//!    volume. Everything is deterministic (no random draws).
//!
//! Sphere files written by [`sphere_file_text`] round centres to 10 µm and add the rounding
//! error (≤ 0.87 × 10 µm) to the radius before rounding it up, so the guarantee survives the file.

use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

use super::frame::Frame;
use crate::io::mesh::TriangleMesh;

/// A triangle as its three vertices.
pub type Triangle = [Vector3<f64>; 3];

/// A sphere as (centre, radius).
pub type Ball = (Vector3<f64>, f64);

/// Settings of [`cover_triangles`] and [`allocate`].
#[derive(Debug, Clone, PartialEq)]
pub struct CoverConfig {
    /// Depth (m) by which every surface point lies inside some sphere.
    pub margin: f64,
    /// Longest triangle edge (m) after subdivision.
    pub max_edge: f64,
}

impl Default for CoverConfig {
    /// 5 mm margin, 2 cm edges: the shipped files.
    fn default() -> Self {
        Self {
            margin: 0.005,
            max_edge: 0.02,
        }
    }
}

/// The triangles of a mesh.
pub fn triangles_of(mesh: &TriangleMesh) -> Vec<Triangle> {
    mesh.triangles
        .iter()
        .map(|t| t.map(|i| mesh.vertices[i as usize].coords))
        .collect()
}

/// Triangles moved by `frame` (child-to-parent transform).
pub fn transform_triangles(tris: &[Triangle], frame: &Frame) -> Vec<Triangle> {
    tris.iter()
        .map(|t| t.map(|v| frame.transform_vec(&v)))
        .collect()
}

/// Splits triangles at the midpoint of their longest edge until every edge is at most
/// `max_edge` long. The union of the pieces is the input surface.
pub fn subdivide(tris: &[Triangle], max_edge: f64) -> Vec<Triangle> {
    let mut out = Vec::with_capacity(tris.len() * 2);
    let mut stack: Vec<Triangle> = tris.to_vec();
    while let Some(t) = stack.pop() {
        let len = |i: usize| (t[(i + 1) % 3] - t[i]).norm();
        let (e, l) = (0..3)
            .map(|i| (i, len(i)))
            .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
        if l <= max_edge || !l.is_finite() {
            out.push(t);
            continue;
        }
        let (a, b, c) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
        let m = (a + b) * 0.5;
        stack.push([a, m, c]);
        stack.push([m, b, c]);
    }
    out
}

/// The part of the surface on the side `normal · p ≤ offset` of a plane (each triangle clipped
/// exactly, the kept polygon fanned into triangles).
pub fn clip_halfspace(tris: &[Triangle], normal: &Vector3<f64>, offset: f64) -> Vec<Triangle> {
    let mut out = Vec::new();
    for t in tris {
        let s: [f64; 3] = t.map(|v| normal.dot(&v) - offset);
        let mut poly: Vec<Vector3<f64>> = Vec::with_capacity(4);
        for i in 0..3 {
            let j = (i + 1) % 3;
            if s[i] <= 0.0 {
                poly.push(t[i]);
            }
            if (s[i] < 0.0 && s[j] > 0.0) || (s[i] > 0.0 && s[j] < 0.0) {
                let f = s[i] / (s[i] - s[j]);
                poly.push(t[i] + (t[j] - t[i]) * f);
            }
        }
        for k in 1..poly.len().saturating_sub(1) {
            out.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
    out
}

/// Distance from `c` to the triangle's farthest vertex.
#[inline]
fn far(t: &Triangle, c: &Vector3<f64>) -> f64 {
    (t[0] - c)
        .norm()
        .max((t[1] - c).norm())
        .max((t[2] - c).norm())
}

/// Rounding slack of containment tests (m): a ball whose radius was set as a distance plus the
/// margin must hold that triangle even though `(d + m) − m` can fall one ulp short of `d`.
const SLACK: f64 = 1e-12;

/// Whether the ball `(c, r)` shrunk by `margin` holds the triangle (up to [`SLACK`]).
#[inline]
fn holds(t: &Triangle, c: &Vector3<f64>, r: f64, margin: f64) -> bool {
    far(t, c) <= r - margin + SLACK
}

/// Whether every triangle lies inside some sphere shrunk by `margin` (the cover invariant, up to
/// 10⁻¹² m of rounding).
pub fn is_covered(spheres: &[Ball], tris: &[Triangle], margin: f64) -> bool {
    tris.iter()
        .all(|t| spheres.iter().any(|(c, r)| holds(t, c, *r, margin)))
}

/// Approximate centre of the smallest ball holding the vertices of `tris`: Ritter's bounding
/// sphere, then Bădoiu–Clarkson steps towards the farthest vertex, keeping the best centre seen.
/// Only tightness depends on it, never the guarantee (radii are measured afterwards).
fn enclosing_centre(tris: &[&Triangle]) -> Vector3<f64> {
    let verts = || tris.iter().flat_map(|t| t.iter());
    let farthest = |from: &Vector3<f64>| {
        verts().fold((*from, -1.0), |a, v| {
            let d = (v - from).norm_squared();
            if d > a.1 { (*v, d) } else { a }
        })
    };
    let x = farthest(&tris[0][0]).0;
    let z = farthest(&x).0;
    let mut c = (x + z) * 0.5;
    let mut r = 0.5 * (z - x).norm();
    for v in verts() {
        let d = (v - c).norm();
        if d > r {
            let grow = 0.5 * (d - r);
            r += grow;
            c += (v - c) * (grow / d);
        }
    }
    let mut best = (farthest(&c).1, c);
    for i in 0..64 {
        let (p, d) = farthest(&c);
        if d < best.0 {
            best = (d, c);
        }
        c += (p - c) / (i as f64 + 8.0);
    }
    let (p, d) = farthest(&c);
    let _ = p;
    if d < best.0 { c } else { best.1 }
}

/// Grid step (m) of [`cost`].
const VOLUME_STEP: f64 = 0.006;

/// The volume (m³) of the union of the spheres, counted on a grid of [`VOLUME_STEP`] cells over
/// their bounding box: the cost a cover minimises (every bit of it beyond the mesh is a
/// potential false collision).
pub fn cost(spheres: &[Ball]) -> f64 {
    let Some(first) = spheres.first() else {
        return 0.0;
    };
    let (mut lo, mut hi) = (first.0, first.0);
    for (c, r) in spheres {
        lo = lo.inf(&c.add_scalar(-r));
        hi = hi.sup(&c.add_scalar(*r));
    }
    let n = ((hi - lo) / VOLUME_STEP).map(|x| x.ceil().max(1.0) as usize);
    let r2: Vec<f64> = spheres.iter().map(|(_, r)| r * r).collect();
    let mut count = 0usize;
    for i in 0..n.x {
        let x = lo.x + (i as f64 + 0.5) * VOLUME_STEP;
        for j in 0..n.y {
            let y = lo.y + (j as f64 + 0.5) * VOLUME_STEP;
            for k in 0..n.z {
                let p = Vector3::new(x, y, lo.z + (k as f64 + 0.5) * VOLUME_STEP);
                if spheres
                    .iter()
                    .zip(&r2)
                    .any(|((c, _), r2)| (p - c).norm_squared() <= *r2)
                {
                    count += 1;
                }
            }
        }
    }
    count as f64 * VOLUME_STEP.powi(3)
}

/// Covers the triangles with at most `k` spheres such that every triangle lies inside some
/// sphere shrunk by `config.margin` (see the module docs for the proof). Deterministic.
pub fn cover_triangles(tris: &[Triangle], k: usize, config: &CoverConfig) -> Vec<Ball> {
    allocate(&[tris.to_vec()], k, config)
        .pop()
        .unwrap_or_default()
}

fn centroid(t: &Triangle) -> Vector3<f64> {
    (t[0] + t[1] + t[2]) / 3.0
}

/// The ball around `members` (centre from [`enclosing_centre`], radius to the farthest vertex
/// plus the margin).
fn ball_of(sub: &[Triangle], members: &[usize], margin: f64) -> Ball {
    let refs: Vec<&Triangle> = members.iter().map(|&i| &sub[i]).collect();
    let c = enclosing_centre(&refs);
    let r = refs.iter().map(|t| far(t, &c)).fold(0.0f64, f64::max) + margin;
    (c, r)
}

/// Splits a sphere's triangles in two (seeded at the two vertices farthest apart, then
/// assignment rounds to the nearer ball centre by farthest vertex), or `None` for one triangle.
fn split(sub: &[Triangle], members: &[usize], margin: f64) -> Option<[(Ball, Vec<usize>); 2]> {
    if members.len() < 2 {
        return None;
    }
    let mean = members
        .iter()
        .fold(Vector3::zeros(), |a, &i| a + centroid(&sub[i]))
        / members.len() as f64;
    let farthest = |from: &Vector3<f64>| {
        members
            .iter()
            .map(|&i| centroid(&sub[i]))
            .fold((mean, -1.0), |a, c| {
                let d = (c - from).norm();
                if d > a.1 { (c, d) } else { a }
            })
            .0
    };
    let a = farthest(&mean);
    let b = farthest(&a);
    let mut centres = [a, b];
    let mut parts: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
    for _ in 0..12 {
        let mut next: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        for &i in members {
            let side = usize::from(far(&sub[i], &centres[1]) < far(&sub[i], &centres[0]));
            next[side].push(i);
        }
        if next[0].is_empty() || next[1].is_empty() {
            return None;
        }
        if next == parts {
            break;
        }
        parts = next;
        for (c, p) in centres.iter_mut().zip(&parts) {
            *c = ball_of(sub, p, 0.0).0;
        }
    }
    let [p0, p1] = parts;
    Some([
        (ball_of(sub, &p0, margin), p0),
        (ball_of(sub, &p1, margin), p1),
    ])
}

/// Union volume lost when `old` (one of `balls`) is replaced by `new`: counted on the grid of
/// [`cost`] over the region of `old` and `new` only (nothing else changes).
fn split_gain(balls: &[Ball], old: usize, new: &[Ball; 2]) -> f64 {
    let region = [balls[old], new[0], new[1]];
    let (mut lo, mut hi) = (region[0].0, region[0].0);
    for (c, r) in &region {
        lo = lo.inf(&c.add_scalar(-r));
        hi = hi.sup(&c.add_scalar(*r));
    }
    // Snap to the global grid so that gains are consistent with `cost`.
    let lo = lo.map(|x| (x / VOLUME_STEP).floor() * VOLUME_STEP);
    let n = ((hi - lo) / VOLUME_STEP).map(|x| x.ceil().max(1.0) as usize);
    let inside = |p: &Vector3<f64>, b: &Ball| (p - b.0).norm_squared() <= b.1 * b.1;
    let mut delta = 0i64;
    for i in 0..n.x {
        for j in 0..n.y {
            for k in 0..n.z {
                let p =
                    lo + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * VOLUME_STEP;
                let (before, after) = (
                    inside(&p, &balls[old]),
                    inside(&p, &new[0]) || inside(&p, &new[1]),
                );
                if before == after {
                    continue;
                }
                if balls
                    .iter()
                    .enumerate()
                    .any(|(m, b)| m != old && inside(&p, b))
                {
                    continue;
                }
                delta += if before { 1 } else { -1 };
            }
        }
    }
    delta as f64 * VOLUME_STEP.powi(3)
}

/// A candidate split: (union volume it saves, ball index, the two new balls with their members).
type Split = (f64, usize, [(Ball, Vec<usize>); 2]);

/// One link's cover while it is being refined: the balls and the triangles each one holds.
struct LinkCover {
    sub: Vec<Triangle>,
    balls: Vec<Ball>,
    members: Vec<Vec<usize>>,
    /// The best split: (union volume it saves, ball index, the two new balls and members).
    best: Option<Split>,
}

impl LinkCover {
    fn new(tris: &[Triangle], config: &CoverConfig) -> Self {
        let sub = subdivide(tris, config.max_edge);
        let all: Vec<usize> = (0..sub.len()).collect();
        let (balls, members) = if sub.is_empty() {
            (Vec::new(), Vec::new())
        } else {
            (vec![ball_of(&sub, &all, config.margin)], vec![all])
        };
        let mut c = Self {
            sub,
            balls,
            members,
            best: None,
        };
        c.refresh(config.margin);
        c
    }

    /// Recomputes the best split over all balls.
    fn refresh(&mut self, margin: f64) {
        let candidates: Vec<Split> = (0..self.balls.len())
            .into_par_iter()
            .filter_map(|j| {
                let parts = split(&self.sub, &self.members[j], margin)?;
                let gain = split_gain(&self.balls, j, &[parts[0].0, parts[1].0]);
                Some((gain, j, parts))
            })
            .collect();
        self.best = candidates
            .into_iter()
            .fold(None, |a: Option<Split>, c| match &a {
                Some((g, _, _)) if *g >= c.0 => a,
                _ => Some(c),
            });
    }

    /// Applies the best split, then shrinks the balls to what each alone must hold.
    fn apply(&mut self, margin: f64) {
        let Some((_, j, [(b0, m0), (b1, m1)])) = self.best.take() else {
            return;
        };
        self.balls[j] = b0;
        self.members[j] = m0;
        self.balls.push(b1);
        self.members.push(m1);
        self.shrink(margin);
        self.refresh(margin);
    }

    /// Each ball in turn (largest first) is refitted to the triangles no other ball holds; a
    /// ball left with none is dropped. Every step keeps every triangle inside some ball, because
    /// the other balls do not change meanwhile. Members are then each triangle's tightest
    /// holding ball.
    fn shrink(&mut self, margin: f64) {
        let mut order: Vec<usize> = (0..self.balls.len()).collect();
        order.sort_by(|&a, &b| self.balls[b].1.total_cmp(&self.balls[a].1).then(a.cmp(&b)));
        let mut alive = vec![true; self.balls.len()];
        for j in order {
            let own: Vec<usize> =
                (0..self.sub.len())
                    .filter(|&i| {
                        !self.balls.iter().enumerate().any(|(m, (c, r))| {
                            m != j && alive[m] && holds(&self.sub[i], c, *r, margin)
                        })
                    })
                    .collect();
            if own.is_empty() {
                alive[j] = false;
            } else {
                let refit = ball_of(&self.sub, &own, margin);
                let keep = (
                    self.balls[j].0,
                    own.iter()
                        .map(|&i| far(&self.sub[i], &self.balls[j].0))
                        .fold(0.0f64, f64::max)
                        + margin,
                );
                self.balls[j] = if refit.1 < keep.1 { refit } else { keep };
            }
        }
        self.balls = self
            .balls
            .iter()
            .zip(&alive)
            .filter(|(_, a)| **a)
            .map(|(b, _)| *b)
            .collect();
        self.members = vec![Vec::new(); self.balls.len()];
        for i in 0..self.sub.len() {
            let best = self
                .balls
                .iter()
                .enumerate()
                .filter(|(_, (c, r))| holds(&self.sub[i], c, *r, margin))
                .map(|(m, (c, _))| (m, far(&self.sub[i], c)))
                .fold(
                    (usize::MAX, f64::INFINITY),
                    |a, b| if b.1 < a.1 { b } else { a },
                );
            debug_assert!(best.0 != usize::MAX, "shrinking lost a triangle");
            self.members[best.0].push(i);
        }
    }
}

/// Covers each link's triangles with spheres (at least one per non-empty link), spending `total`
/// spheres over all links: starting from one ball per link, each step splits the ball whose split
/// saves the most union volume (over all links), then shrinks that link's balls. Deterministic.
pub fn allocate(links: &[Vec<Triangle>], total: usize, config: &CoverConfig) -> Vec<Vec<Ball>> {
    let mut covers: Vec<LinkCover> = links.iter().map(|t| LinkCover::new(t, config)).collect();
    // A split whose shrink drops a ball does not raise the count; the step cap ends any cycle.
    for _ in 0..4 * total {
        let used: usize = covers.iter().map(|c| c.balls.len()).sum();
        if used >= total {
            break;
        }
        let pick = covers
            .iter()
            .enumerate()
            .filter_map(|(l, c)| c.best.as_ref().map(|b| (l, b.0)))
            .fold(None, |a: Option<(usize, f64)>, b| match a {
                Some((_, g)) if g >= b.1 => a,
                _ => Some(b),
            });
        match pick {
            Some((l, gain)) if gain > 0.0 => covers[l].apply(config.margin),
            _ => break,
        }
    }
    covers
        .into_iter()
        .map(|c| {
            debug_assert!(is_covered(&c.balls, &c.sub, config.margin * (1.0 - 1e-12)));
            c.balls
        })
        .collect()
}

/// Area-weighted uniform samples of the surface, seeded.
pub fn sample_surface(tris: &[Triangle], n: usize, seed: u64) -> Vec<Vector3<f64>> {
    let mut cum = Vec::with_capacity(tris.len());
    let mut total = 0.0;
    for t in tris {
        total += 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm();
        cum.push(total);
    }
    if tris.is_empty() || total <= 0.0 {
        return Vec::new();
    }
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let x = rng.random_range(0.0..total);
            let i = cum.partition_point(|&c| c < x).min(tris.len() - 1);
            let (mut u, mut v): (f64, f64) =
                (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let t = &tris[i];
            t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v
        })
        .collect()
}

/// Depth by which `p` lies inside the union of the spheres (`max_j r_j − |p − c_j|`; negative
/// outside, by the distance to the nearest sphere surface).
pub fn depth_inside(spheres: &[Ball], p: &Vector3<f64>) -> f64 {
    spheres
        .iter()
        .map(|(c, r)| r - (p - c).norm())
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Rounding step of the sphere files (m).
const FILE_STEP: f64 = 1e-5;

/// A sphere as written to a file: centre rounded to [`FILE_STEP`], radius grown by the centre's
/// rounding error and rounded up, so that the written sphere contains the computed one.
pub fn rounded(ball: &Ball) -> Ball {
    let c = ball.0.map(|x| (x / FILE_STEP).round() * FILE_STEP);
    let shift = (c - ball.0).norm();
    let r = ((ball.1 + shift) / FILE_STEP * (1.0 + 1e-12)).ceil() * FILE_STEP;
    (c, r)
}

fn num(x: f64) -> String {
    let s = format!("{:.5}", x);
    if s == "-0.00000" { "0.00000".into() } else { s }
}

/// The text of a sphere file (format of [`super::spheres`]) for `links` (name, cover), with
/// `header` lines written as `#` comments first.
pub fn sphere_file_text(robot: &str, header: &[String], links: &[(String, Vec<Ball>)]) -> String {
    let mut s = String::new();
    for line in header {
        s.push_str(&format!("# {line}\n").replace("# \n", "#\n"));
    }
    s.push_str(&format!("robot = \"{robot}\"\n"));
    for (name, balls) in links {
        s.push_str(&format!("\n[[link]]\nname = \"{name}\"\nspheres = [\n"));
        for b in balls {
            let (c, r) = rounded(b);
            s.push_str(&format!(
                "  {{ center = [{}, {}, {}], radius = {} }},\n",
                num(c.x),
                num(c.y),
                num(c.z),
                num(r)
            ));
        }
        s.push_str("]\n");
    }
    s
}
