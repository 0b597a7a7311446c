//! Views (orthographic projections), the panel layout of a render, and the painter's-order
//! drawing of primitives into one panel.

use nalgebra::{Point3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::geometry::{Facing, Prim};
use crate::plot::PlotError;
use crate::plot::font::{Anchor, TextStyle, draw_text, fill_block, text_size};

/// One of the four panels of a scene render.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Oblique overview from behind-left and above (orthographic).
    Iso,
    /// Looking down −Z: x to the right, y up.
    Top,
    /// Looking along +Y (viewer at −y): x to the right, z up.
    Front,
    /// Looking along +X (viewer at −x, behind a robot at the origin facing +x): −y to the
    /// right, z up.
    Side,
}

impl View {
    /// All views, in panel order (row-major in a 2×2 grid).
    pub const ALL: [View; 4] = [View::Iso, View::Top, View::Front, View::Side];

    /// Unit screen-right, screen-up and toward-the-viewer directions in world coordinates.
    pub fn axes(self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let toward = match self {
            View::Iso => Vector3::new(-1.0, -0.75, 0.85).normalize(),
            View::Top => Vector3::z(),
            View::Front => -Vector3::y(),
            View::Side => -Vector3::x(),
        };
        // Screen right is horizontal (world Z stays vertical on screen), except for the top
        // view, which looks straight down and keeps x to the right.
        let right = if self == View::Top {
            Vector3::x()
        } else {
            Vector3::z().cross(&toward).normalize()
        };
        let up = toward.cross(&right);
        (right, up, toward)
    }

    /// The short name used on the command line (`iso`, `top`, `front`, `side`).
    pub fn name(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::Top => "top",
            View::Front => "front",
            View::Side => "side",
        }
    }

    /// Parses a comma-separated list of view names (`"iso,top"`; `"all"` = every view).
    pub fn parse_list(text: &str) -> Result<Vec<View>, String> {
        if text.trim() == "all" {
            return Ok(View::ALL.to_vec());
        }
        let views = text
            .split(',')
            .map(|t| t.trim().parse::<View>())
            .collect::<Result<Vec<_>, _>>()?;
        if views.is_empty() {
            Err("no view given".into())
        } else {
            Ok(views)
        }
    }

    /// The panel caption.
    pub fn caption(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::Top => "top (x right, y up)",
            View::Front => "front (x right, z up)",
            View::Side => "side (-y right, z up)",
        }
    }
}

impl std::str::FromStr for View {
    type Err = String;

    /// A view from its [`View::name`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        View::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| format!("unknown view {s:?} (expected iso, top, front or side)"))
    }
}

/// Where a view sits in the picture and how world points map to its pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// The view.
    pub view: View,
    /// Panel rectangle `(left, top, width, height)` in picture pixels.
    pub panel: (i32, i32, i32, i32),
    /// Pixels per metre.
    pub scale: f64,
    /// World point shown at the panel centre.
    pub centre: Point3<f64>,
}

impl Projection {
    /// Picture pixel of a world point, and its depth (larger = nearer the viewer).
    pub fn project(&self, p: &Point3<f64>) -> ((f64, f64), f64) {
        let (right, up, toward) = self.view.axes();
        let d = p - self.centre;
        let (l, t, w, h) = self.panel;
        let x = l as f64 + 0.5 * w as f64 + self.scale * d.dot(&right);
        let y = t as f64 + 0.5 * h as f64 - self.scale * d.dot(&up);
        ((x, y), d.dot(&toward))
    }

    /// Picture pixel of a world point, rounded.
    pub fn to_pixel(&self, p: &Point3<f64>) -> (i32, i32) {
        let ((x, y), _) = self.project(p);
        (x.round() as i32, y.round() as i32)
    }

    /// Fits the given world extents (points with radii) into `panel` with a margin.
    pub(crate) fn fit(
        view: View,
        panel: (i32, i32, i32, i32),
        extent: &[(Point3<f64>, f64)],
    ) -> Projection {
        let (right, up, _) = view.axes();
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for (p, r) in extent {
            let (a, b) = (p.coords.dot(&right), p.coords.dot(&up));
            lo = (lo.0.min(a - r), lo.1.min(b - r));
            hi = (hi.0.max(a + r), hi.1.max(b + r));
        }
        if !(lo.0.is_finite() && hi.0.is_finite() && lo.1.is_finite() && hi.1.is_finite()) {
            lo = (-1.0, -1.0);
            hi = (1.0, 1.0);
        }
        let (w, h) = ((hi.0 - lo.0).max(1e-3), (hi.1 - lo.1).max(1e-3));
        let scale = 0.9 * (panel.2 as f64 / w).min(panel.3 as f64 / h);
        // The centre in world coordinates: the middle of the screen box along right and up,
        // and any depth (orthographic views ignore it).
        let centre = Point3::from(right * (0.5 * (lo.0 + hi.0)) + up * (0.5 * (lo.1 + hi.1)));
        Projection {
            view,
            panel,
            scale,
            centre,
        }
    }
}

/// Direction of the light, for flat shading (from above, a little from behind-left).
fn light() -> Vector3<f64> {
    Vector3::new(-0.3, -0.5, 1.0).normalize()
}

/// `colour` shaded by a Lambert factor of the (unit) normal.
fn shade(colour: RGBColor, normal: &Vector3<f64>) -> RGBColor {
    let k = 0.6 + 0.4 * normal.dot(&light()).abs();
    let f = |c: u8| (c as f64 * k).round().clamp(0.0, 255.0) as u8;
    RGBColor(f(colour.0), f(colour.1), f(colour.2))
}

/// `colour` moved towards white by `t` in `[0, 1]`.
fn lighten(colour: RGBColor, t: f64) -> RGBColor {
    let f = |c: u8| (c as f64 + (255.0 - c as f64) * t).round() as u8;
    RGBColor(f(colour.0), f(colour.1), f(colour.2))
}

/// `colour` scaled towards black by `k` in `[0, 1]`.
fn darken(colour: RGBColor, k: f64) -> RGBColor {
    let f = |c: u8| (c as f64 * k).round() as u8;
    RGBColor(f(colour.0), f(colour.1), f(colour.2))
}

fn err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Draws `prims` into the panel of `proj`, far to near, clipped to the panel, with a frame and
/// caption.
pub(crate) fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    proj: &Projection,
    prims: &[Prim],
    text_scale: u32,
) -> Result<(), PlotError> {
    let (l, t, w, h) = proj.panel;
    let panel = area
        .clone()
        .shrink((l as u32, t as u32), (w as u32, h as u32));
    let (_, _, toward) = proj.view.axes();
    // Local pixel coordinates inside the clipped panel.
    let local = |p: &Point3<f64>| -> ((i32, i32), f64) {
        let ((x, y), d) = proj.project(p);
        (
            ((x - l as f64).round() as i32, (y - t as f64).round() as i32),
            d,
        )
    };
    // Painter's order: background first, then by depth, far to near. Faces use their centroid,
    // which is exact for non-intersecting convex pieces of similar size and good enough for
    // the thin boards and small grippers of grasping scenes.
    let mut order: Vec<(bool, f64, usize)> = prims
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            let (bg, depth) = match p {
                Prim::Face {
                    corners,
                    normal,
                    facing,
                    ..
                } => {
                    if *facing == Facing::Cull && normal.dot(&toward) <= 1e-9 {
                        return None;
                    }
                    let c = corners.iter().fold(Vector3::zeros(), |a, c| a + c.coords)
                        / corners.len() as f64;
                    (false, c.dot(&toward))
                }
                Prim::Ball { centre, .. } => (false, centre.coords.dot(&toward)),
                Prim::Dot { at, .. } => (false, at.coords.dot(&toward)),
                Prim::Line {
                    a, b, background, ..
                } => (*background, 0.5 * (a.coords + b.coords).dot(&toward)),
            };
            Some((!bg, depth, i))
        })
        .collect();
    order.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for (_, _, i) in order {
        match &prims[i] {
            Prim::Face {
                corners,
                normal,
                colour,
                alpha,
                ..
            } => {
                let pts: Vec<(i32, i32)> = corners.iter().map(|c| local(c).0).collect();
                let fill = shade(*colour, normal);
                panel
                    .draw(&Polygon::new(pts.clone(), fill.mix(*alpha).filled()))
                    .map_err(err)?;
                let mut ring = pts;
                ring.push(ring[0]);
                panel
                    .draw(&PathElement::new(
                        ring,
                        darken(fill, 0.6).mix(alpha.max(0.5)),
                    ))
                    .map_err(err)?;
            }
            Prim::Ball {
                centre,
                radius,
                colour,
            } => {
                let (c, _) = local(centre);
                let r = (radius * proj.scale).round().max(1.0) as i32;
                panel
                    .draw(&Circle::new(c, r, darken(*colour, 0.8).filled()))
                    .map_err(err)?;
                // A lighter cap towards the light gives the disc some roundness.
                if r >= 3 {
                    let (right, up, _) = proj.view.axes();
                    let (lx, ly) = (light().dot(&right), -light().dot(&up));
                    let off = (0.3 * r as f64 * lx, 0.3 * r as f64 * ly);
                    let c2 = (c.0 + off.0.round() as i32, c.1 + off.1.round() as i32);
                    panel
                        .draw(&Circle::new(
                            c2,
                            (0.6 * r as f64) as i32,
                            lighten(*colour, 0.1).filled(),
                        ))
                        .map_err(err)?;
                }
                panel
                    .draw(&Circle::new(c, r, darken(*colour, 0.55)))
                    .map_err(err)?;
            }
            Prim::Dot { at, colour } => {
                let (c, _) = local(at);
                // 2 × 2 pixels, exactly (a filled `Rectangle` would be 1 × 1 on the bitmap backend).
                fill_block(&panel, (c.0 - 1, c.1 - 1), (2, 2), *colour)?;
            }
            Prim::Line {
                a,
                b,
                colour,
                width,
                ..
            } => {
                panel
                    .draw(&PathElement::new(
                        vec![local(a).0, local(b).0],
                        colour.stroke_width(*width),
                    ))
                    .map_err(err)?;
            }
        }
    }
    panel
        .draw(&Rectangle::new(
            [(0, 0), (w - 1, h - 1)],
            RGBColor(160, 160, 160),
        ))
        .map_err(err)?;
    let style = TextStyle::new(text_scale).colour(RGBColor(40, 40, 40));
    let pad = 4 * text_scale as i32;
    let (tw, th) = text_size(proj.view.caption(), text_scale);
    panel
        .draw(&Rectangle::new(
            [
                (pad - 2, pad - 2),
                (pad + tw as i32 + 1, pad + th as i32 + 1),
            ],
            WHITE.mix(0.8).filled(),
        ))
        .map_err(err)?;
    draw_text(
        &panel,
        proj.view.caption(),
        (pad, pad),
        &style.anchor(Anchor::TopLeft),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_axes_are_right_handed_and_orthonormal() {
        for v in View::ALL {
            let (r, u, t) = v.axes();
            assert!((r.norm() - 1.0).abs() < 1e-12 && (u.norm() - 1.0).abs() < 1e-12);
            assert!(r.dot(&u).abs() < 1e-12 && r.dot(&t).abs() < 1e-12);
            assert!((r.cross(&u) - t).norm() < 1e-12, "{v:?}");
        }
        // Top view: +x right, +y up on screen.
        let p = Projection {
            view: View::Top,
            panel: (0, 0, 100, 100),
            scale: 10.0,
            centre: Point3::origin(),
        };
        assert_eq!(p.to_pixel(&Point3::new(1.0, 2.0, 5.0)), (60, 30));
    }
}
