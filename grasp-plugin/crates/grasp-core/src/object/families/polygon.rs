//! Simple-polygon geometry for the extruded training families: signed area, a simplicity test
//! and ear-clipping triangulation of the caps.
//!
//! Part of the training-object library of the Sec. III priors; depends on nothing but `std`
//! (points are `[x, y]` in metres, `f64`).

/// Twice the signed area of `poly` (positive when counter-clockwise).
pub fn signed_area2(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

/// `(b - a) × (c - a)`: positive when `a, b, c` turn left.
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether the closed segments `ab` and `cd` share a point.
fn segments_touch(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2], o: f64| {
        o == 0.0
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4)
}

/// The first pair of edges `(i, j)` (edge `i` runs from point `i` to `i + 1`) that cross or
/// touch although they are not neighbours, or `None` for a simple polygon. `O(n²)`.
pub fn first_crossing(poly: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = poly.len();
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue; // neighbours through the closing edge
            }
            if segments_touch(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n]) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Whether `p` lies inside or on the triangle `abc` (counter-clockwise).
fn in_triangle(p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
}

/// Triangulates a simple polygon by ear clipping; triangles index `poly` and are
/// counter-clockwise whatever the polygon's own orientation. `O(n³)` worst case, fine for the
/// outlines here (tens of points). `None` if no ear is found, which only happens for
/// self-intersecting or degenerate input.
pub fn ear_clip(poly: &[[f64; 2]]) -> Option<Vec<[usize; 3]>> {
    let n = poly.len();
    if n < 3 {
        return None;
    }
    let mut idx: Vec<usize> = (0..n).collect();
    if signed_area2(poly) < 0.0 {
        idx.reverse();
    }
    let mut out = Vec::with_capacity(n - 2);
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&k| is_ear(poly, &idx, k)).or_else(|| {
            // Only collinear (zero-area) corners left to cut: clip one, its triangle is flat.
            (0..m).find(|&k| {
                let (a, b, c) = corner(poly, &idx, k);
                cross(a, b, c) == 0.0
            })
        })?;
        let (pa, pb, pc) = (idx[(ear + m - 1) % m], idx[ear], idx[(ear + 1) % m]);
        out.push([pa, pb, pc]);
        idx.remove(ear);
    }
    out.push([idx[0], idx[1], idx[2]]);
    Some(out)
}

fn corner(poly: &[[f64; 2]], idx: &[usize], k: usize) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let m = idx.len();
    (
        poly[idx[(k + m - 1) % m]],
        poly[idx[k]],
        poly[idx[(k + 1) % m]],
    )
}

/// A convex corner whose triangle contains no other remaining vertex.
fn is_ear(poly: &[[f64; 2]], idx: &[usize], k: usize) -> bool {
    let m = idx.len();
    let (a, b, c) = corner(poly, idx, k);
    if cross(a, b, c) <= 0.0 {
        return false;
    }
    let own = [idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]];
    idx.iter().all(|&i| {
        own.contains(&i)
            || poly[i] == a
            || poly[i] == b
            || poly[i] == c
            || !in_triangle(poly[i], a, b, c)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area_of(poly: &[[f64; 2]], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|t| {
                let c = cross(poly[t[0]], poly[t[1]], poly[t[2]]);
                assert!(c >= 0.0, "clockwise triangle {t:?}");
                c
            })
            .sum()
    }

    #[test]
    fn square_and_l_shape_cover_their_area() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let t = ear_clip(&square).unwrap();
        assert_eq!(t.len(), 2);
        assert!((area_of(&square, &t) - 2.0).abs() < 1e-12);
        // Clockwise L: reflex corner at (1, 1).
        let l = [
            [0.0, 0.0],
            [0.0, 2.0],
            [1.0, 2.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 0.0],
        ];
        let t = ear_clip(&l).unwrap();
        assert_eq!(t.len(), 4);
        assert!((area_of(&l, &t) - 2.0 * 3.0).abs() < 1e-12);
        assert!(first_crossing(&l).is_none());
    }

    #[test]
    fn star_with_collinear_points_triangulates() {
        let mut star = Vec::new();
        for k in 0..10 {
            let a = std::f64::consts::TAU * k as f64 / 10.0;
            let r = if k % 2 == 0 { 1.0 } else { 0.4 };
            star.push([r * a.cos(), r * a.sin()]);
        }
        let t = ear_clip(&star).unwrap();
        assert_eq!(t.len(), 8);
        assert!((area_of(&star, &t) - signed_area2(&star)).abs() < 1e-12);
        let line = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0]];
        let t = ear_clip(&line).unwrap();
        assert!((area_of(&line, &t) - signed_area2(&line)).abs() < 1e-12);
    }

    #[test]
    fn bow_tie_is_not_simple() {
        let bow = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(first_crossing(&bow), Some((0, 2)));
        let touching = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(first_crossing(&touching).is_some());
    }
}
