//! Convex decomposition of a simple 2-D polygon: ear-clipping triangulation followed by a
//! Hertel–Mehlhorn merge (drop a shared diagonal whenever the merged piece stays convex).
//!
//! It serves [`super::parts`], which sweeps each convex piece of a lathe's cross-section into
//! exact convex solids. The pieces tile the polygon exactly (no Steiner points, every piece's
//! vertices are input vertices), which is what makes the swept parts tile the mesh. Profiles
//! have tens of vertices, so the quadratic-to-cubic algorithms here cost microseconds.
//!
//! Depends on nothing but [`super::ObjectError`].

use super::ObjectError;

/// A 2-D point `(offset, z)` of a lathe cross-section.
pub(crate) type Point2 = (f64, f64);

fn cross(o: Point2, a: Point2, b: Point2) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

/// Twice the signed area (positive when counter-clockwise).
fn signed_area2(poly: &[Point2]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            a.0 * b.1 - a.1 * b.0
        })
        .sum()
}

/// Splits the simple polygon `poly` (either orientation, no repeated consecutive vertices) into
/// convex pieces, each counter-clockwise, with input vertices only.
///
/// Collinear vertices are dropped first: a vertex inside a straight edge changes neither the
/// region nor, after a linear sweep, any convex hull. Errors (naming `field`) if the polygon
/// encloses no area or is not simple (no ear found, or the triangles' areas do not add up to
/// the polygon's, which is what a self-crossing outline gives).
pub(crate) fn convex_pieces(poly: &[Point2], field: &str) -> Result<Vec<Vec<Point2>>, ObjectError> {
    let area2 = signed_area2(poly);
    let scale = poly
        .iter()
        .fold(0.0_f64, |m, p| m.max(p.0.abs()).max(p.1.abs()));
    // Cross products are areas: compare them with the squared size of the polygon.
    let eps = 1e-12 * scale * scale;
    if !area2.is_finite() || area2.abs() <= eps {
        return Err(ObjectError::invalid(
            field,
            "cross-section encloses no area",
        ));
    }
    let mut ring: Vec<Point2> = if area2 > 0.0 {
        poly.to_vec()
    } else {
        poly.iter().rev().copied().collect()
    };
    drop_collinear(&mut ring, eps);
    if ring.len() < 3 {
        return Err(ObjectError::invalid(
            field,
            "cross-section encloses no area",
        ));
    }
    let triangles = ear_clip(&ring, eps).ok_or_else(|| {
        ObjectError::invalid(
            field,
            "cross-section is not a simple polygon (no ear to clip)",
        )
    })?;
    let tri_area2: f64 = triangles
        .iter()
        .map(|t| cross(ring[t[0]], ring[t[1]], ring[t[2]]))
        .sum();
    if (tri_area2 - area2.abs()).abs() > 1e-9 * area2.abs() {
        return Err(ObjectError::invalid(
            field,
            format!(
                "cross-section is not a simple polygon (triangulated area {} ≠ outline area {})",
                0.5 * tri_area2,
                0.5 * area2.abs()
            ),
        ));
    }
    let pieces = merge_convex(triangles.iter().map(|t| t.to_vec()).collect(), &ring, eps);
    Ok(pieces
        .into_iter()
        .map(|piece| piece.into_iter().map(|i| ring[i]).collect())
        .collect())
}

/// Removes vertices lying on the straight line through their neighbours (repeatedly).
fn drop_collinear(ring: &mut Vec<Point2>, eps: f64) {
    let mut i = 0;
    let mut unchanged = 0;
    while ring.len() >= 3 && unchanged < ring.len() {
        let n = ring.len();
        let (prev, cur, next) = (ring[(i + n - 1) % n], ring[i % n], ring[(i + 1) % n]);
        let straight = cross(prev, cur, next).abs() <= eps
            && (cur.0 - prev.0) * (next.0 - cur.0) + (cur.1 - prev.1) * (next.1 - cur.1) >= 0.0;
        if straight {
            ring.remove(i % n);
            unchanged = 0;
        } else {
            i = (i + 1) % n;
            unchanged += 1;
        }
    }
}

/// Whether `p` lies inside or on the counter-clockwise triangle `(a, b, c)`.
fn in_triangle(p: Point2, a: Point2, b: Point2, c: Point2, eps: f64) -> bool {
    cross(a, b, p) >= -eps && cross(b, c, p) >= -eps && cross(c, a, p) >= -eps
}

/// Ear clipping of a counter-clockwise ring; triangles as indices into `ring`.
fn ear_clip(ring: &[Point2], eps: f64) -> Option<Vec<[usize; 3]>> {
    let mut left: Vec<usize> = (0..ring.len()).collect();
    let mut out = Vec::with_capacity(ring.len() - 2);
    while left.len() > 3 {
        let n = left.len();
        let ear = (0..n).find(|&i| {
            let (ia, ib, ic) = (left[(i + n - 1) % n], left[i], left[(i + 1) % n]);
            let (a, b, c) = (ring[ia], ring[ib], ring[ic]);
            cross(a, b, c) > eps
                && left
                    .iter()
                    .filter(|&&j| j != ia && j != ib && j != ic)
                    // A vertex coinciding with a corner (a pinched outline) also blocks the ear.
                    .all(|&j| !in_triangle(ring[j], a, b, c, eps))
        })?;
        out.push([left[(ear + n - 1) % n], left[ear], left[(ear + 1) % n]]);
        left.remove(ear);
    }
    out.push([left[0], left[1], left[2]]);
    Some(out)
}

/// Whether the counter-clockwise index cycle `piece` is convex (collinear corners allowed).
fn is_convex(piece: &[usize], ring: &[Point2], eps: f64) -> bool {
    let n = piece.len();
    (0..n).all(|i| {
        let (a, b, c) = (piece[(i + n - 1) % n], piece[i], piece[(i + 1) % n]);
        cross(ring[a], ring[b], ring[c]) >= -eps
    })
}

/// The union of two counter-clockwise cycles sharing the edge `u → v` (in `a`; `v → u` in `b`).
fn join(a: &[usize], b: &[usize], u: usize, v: usize) -> Vec<usize> {
    let ia = a.iter().position(|&x| x == v).unwrap_or(0);
    let ib = b.iter().position(|&x| x == u).unwrap_or(0);
    // Walk a from v round to u, then b from u round to v, skipping the shared endpoints once.
    let mut out: Vec<usize> = (0..a.len()).map(|k| a[(ia + k) % a.len()]).collect();
    out.extend((1..b.len() - 1).map(|k| b[(ib + k) % b.len()]));
    out
}

/// The first directed edge `u → v` of `a` whose reverse is an edge of `b`.
fn shared_edge(a: &[usize], b: &[usize]) -> Option<(usize, usize)> {
    let (na, nb) = (a.len(), b.len());
    (0..na)
        .map(|i| (a[i], a[(i + 1) % na]))
        .find(|&(u, v)| (0..nb).any(|j| b[j] == v && b[(j + 1) % nb] == u))
}

/// Hertel–Mehlhorn: greedily merges neighbouring pieces while the union stays convex.
fn merge_convex(mut pieces: Vec<Vec<usize>>, ring: &[Point2], eps: f64) -> Vec<Vec<usize>> {
    let mut merged_any = true;
    while merged_any {
        merged_any = false;
        'outer: for i in 0..pieces.len() {
            for j in i + 1..pieces.len() {
                let Some((u, v)) = shared_edge(&pieces[i], &pieces[j]) else {
                    continue;
                };
                let joined = join(&pieces[i], &pieces[j], u, v);
                if is_convex(&joined, ring, eps) {
                    pieces[i] = joined;
                    pieces.swap_remove(j);
                    merged_any = true;
                    break 'outer;
                }
            }
        }
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(poly: &[Point2]) -> f64 {
        0.5 * signed_area2(poly)
    }

    #[test]
    fn an_l_shape_becomes_two_convex_pieces_of_the_same_area() {
        let l = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ];
        let pieces = convex_pieces(&l, "t").unwrap();
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        let total: f64 = pieces.iter().map(|p| area(p)).sum();
        assert!((total - 3.0).abs() < 1e-12);
        assert!(pieces.iter().all(|p| area(p) > 0.0));
    }

    #[test]
    fn a_convex_polygon_with_a_collinear_vertex_is_one_piece() {
        let sq = [(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        let pieces = convex_pieces(&sq, "t").unwrap();
        assert_eq!(pieces.len(), 1);
        assert_eq!(pieces[0].len(), 4);
    }

    #[test]
    fn degenerate_and_crossing_outlines_are_errors() {
        let flat = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)];
        assert!(convex_pieces(&flat, "t").is_err());
        let bowtie = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)];
        let e = convex_pieces(&bowtie, "x.y").unwrap_err().to_string();
        assert!(e.contains("x.y"), "{e}");
    }
}
