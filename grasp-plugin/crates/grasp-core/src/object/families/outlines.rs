//! Parametric 2-D outlines for the extrusion families: stars, T, L, U and cross bars, plates
//! with rounded corners, hammers and spatulas. Every outline is counter-clockwise and simple
//! for the documented parameter relations (the random draws respect them); [`centred`] moves
//! the bounding box to the origin and [`fit_largest`] scales to a given largest edge.
//!
//! Part of the training-object library of the Sec. III priors; depends on nothing but `std`.

/// Outline points `[x, y]`, metres.
pub type Outline = Vec<[f64; 2]>;

/// A star-shaped outline: point `k` at angle `angles[k]` (strictly increasing, within one
/// turn) and radius `radii[k] > 0` about the origin.
pub fn star(angles: &[f64], radii: &[f64]) -> Outline {
    angles
        .iter()
        .zip(radii)
        .map(|(a, r)| [r * a.cos(), r * a.sin()])
        .collect()
}

/// A T: a stem `stem_width` wide from y = 0 to `stem_length`, under a bar `bar_length` long
/// (> `stem_width`) and `bar_width` high.
pub fn tee(stem_length: f64, stem_width: f64, bar_length: f64, bar_width: f64) -> Outline {
    let (s, b) = (0.5 * stem_width, 0.5 * bar_length);
    let top = stem_length + bar_width;
    vec![
        [-s, 0.0],
        [s, 0.0],
        [s, stem_length],
        [b, stem_length],
        [b, top],
        [-b, top],
        [-b, stem_length],
        [-s, stem_length],
    ]
}

/// An L: an upright leg `leg_width` wide and `leg_length` tall (> `foot_width`) on a foot
/// `foot_length` long (> `leg_width`) and `foot_width` high.
pub fn ell(leg_length: f64, leg_width: f64, foot_length: f64, foot_width: f64) -> Outline {
    vec![
        [0.0, 0.0],
        [foot_length, 0.0],
        [foot_length, foot_width],
        [leg_width, foot_width],
        [leg_width, leg_length],
        [0.0, leg_length],
    ]
}

/// A U: `width` wide (> 2 `wall`), `height` tall (> `floor`), arms `wall` thick on a base
/// `floor` thick.
pub fn you(width: f64, height: f64, wall: f64, floor: f64) -> Outline {
    vec![
        [0.0, 0.0],
        [width, 0.0],
        [width, height],
        [width - wall, height],
        [width - wall, floor],
        [wall, floor],
        [wall, height],
        [0.0, height],
    ]
}

/// A plus-shaped cross: a bar `length_x` by `width_x` along X and one `width_y` by `length_y`
/// along Y (each length more than the other bar's width).
pub fn cross(length_x: f64, width_x: f64, length_y: f64, width_y: f64) -> Outline {
    let (lx, wx, ly, wy) = (0.5 * length_x, 0.5 * width_x, 0.5 * length_y, 0.5 * width_y);
    vec![
        [lx, -wx],
        [lx, wx],
        [wy, wx],
        [wy, ly],
        [-wy, ly],
        [-wy, wx],
        [-lx, wx],
        [-lx, -wx],
        [-wy, -wx],
        [-wy, -ly],
        [wy, -ly],
        [wy, -wx],
    ]
}

/// A `length` x `width` rectangle whose corners are rounded with `corner_radius` (less than
/// half the width; 0 gives sharp corners), `steps` segments per corner.
pub fn rounded_rectangle(length: f64, width: f64, corner_radius: f64, steps: usize) -> Outline {
    let (a, b) = (0.5 * length, 0.5 * width);
    if corner_radius <= 0.0 || steps == 0 {
        return vec![[-a, -b], [a, -b], [a, b], [-a, b]];
    }
    let r = corner_radius;
    let centres = [
        [a - r, -b + r],
        [a - r, b - r],
        [-a + r, b - r],
        [-a + r, -b + r],
    ];
    let mut out = Vec::with_capacity(4 * (steps + 1));
    for (q, c) in centres.iter().enumerate() {
        let start = -std::f64::consts::FRAC_PI_2 + q as f64 * std::f64::consts::FRAC_PI_2;
        for k in 0..=steps {
            let t = start + std::f64::consts::FRAC_PI_2 * k as f64 / steps as f64;
            out.push([c[0] + r * t.cos(), c[1] + r * t.sin()]);
        }
    }
    out
}

/// A spatula: a handle `handle_width` wide and `handle_length` long, a neck widening over
/// `neck_length` to a blade `blade_width` wide (> `handle_width`) and `blade_length` long with
/// its far corners cut by `chamfer` (less than half the blade width and the blade length).
pub fn spatula(
    handle_length: f64,
    handle_width: f64,
    neck_length: f64,
    blade_width: f64,
    blade_length: f64,
    chamfer: f64,
) -> Outline {
    let (h, b) = (0.5 * handle_width, 0.5 * blade_width);
    let y_blade = handle_length + neck_length;
    let top = y_blade + blade_length;
    vec![
        [-h, 0.0],
        [h, 0.0],
        [h, handle_length],
        [b, y_blade],
        [b, top - chamfer],
        [b - chamfer, top],
        [-b + chamfer, top],
        [-b, top - chamfer],
        [-b, y_blade],
        [-h, handle_length],
    ]
}

/// Bounding box `(min, max)` of `outline`.
pub fn bounds(outline: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    outline.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// `outline` moved so that its bounding box is centred on the origin.
pub fn centred(outline: Outline) -> Outline {
    let (lo, hi) = bounds(&outline);
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    outline
        .into_iter()
        .map(|p| [p[0] - c[0], p[1] - c[1]])
        .collect()
}

/// `outline` scaled about the origin so that its larger bounding-box edge is `largest`.
pub fn fit_largest(outline: Outline, largest: f64) -> Outline {
    let (lo, hi) = bounds(&outline);
    let s = largest / (hi[0] - lo[0]).max(hi[1] - lo[1]);
    outline.into_iter().map(|p| [s * p[0], s * p[1]]).collect()
}

#[cfg(test)]
mod tests {
    use super::super::polygon::{first_crossing, signed_area2};
    use super::*;

    #[test]
    fn outlines_are_simple_and_counter_clockwise() {
        let all = [
            tee(0.2, 0.02, 0.1, 0.03),
            ell(0.2, 0.03, 0.1, 0.02),
            you(0.1, 0.1, 0.02, 0.02),
            cross(0.2, 0.03, 0.15, 0.04),
            rounded_rectangle(0.2, 0.1, 0.02, 4),
            rounded_rectangle(0.2, 0.1, 0.0, 4),
            spatula(0.1, 0.02, 0.02, 0.07, 0.08, 0.01),
        ];
        for o in all {
            assert!(first_crossing(&o).is_none(), "{o:?}");
            assert!(signed_area2(&o) > 0.0, "{o:?}");
        }
        let o = fit_largest(centred(tee(0.2, 0.02, 0.1, 0.03)), 0.5);
        let (lo, hi) = bounds(&o);
        assert!((hi[1] - lo[1] - 0.5).abs() < 1e-12 && (lo[0] + hi[0]).abs() < 1e-12);
    }
}
