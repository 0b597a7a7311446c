//! Axis ticks at round numbers, their labels, and the frame (title, axes, labels) shared by
//! the line plot and the bar chart.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::font::{Anchor, TextStyle, draw_text, text_size};
use super::{PlotError, draw_err, label_scale};

/// Ticks at multiples of 1, 2 or 5 × 10^k covering `[lo, hi]` with about `target` intervals.
///
/// Returns the ticks inside the range and the step. A degenerate or non-finite range gives no
/// ticks rather than looping.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || target == 0 {
        return (Vec::new(), 0.0);
    }
    let raw = (hi - lo) / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // The round step whose interval count is nearest the target.
    let count_gap = |s: &f64| ((hi - lo) / s - target as f64).abs();
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| count_gap(a).total_cmp(&count_gap(b)))
        .unwrap_or(mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    // Snap near-zero values so that "-0.0" or "1e-17" never appear as labels.
    let ticks = (first..=last)
        .map(|k| k as f64 * step)
        .map(|v| if v.abs() < 1e-9 * step { 0.0 } else { v })
        .collect();
    (ticks, step)
}

/// Ticks for a log10 axis whose range `[lo, hi]` is given in log10 units: decades, plus the
/// 2× and 5× marks when fewer than three decades are visible. Values are log10 of the ticks.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let decades = (lo.floor() as i64)..=(hi.ceil() as i64);
    let span = hi - lo;
    let mults: &[f64] = if span < 3.0 { &[1.0, 2.0, 5.0] } else { &[1.0] };
    let every = if span > 8.0 {
        (span / 6.0).ceil() as i64
    } else {
        1
    };
    let mut out = Vec::new();
    for d in decades {
        if d.rem_euclid(every) != 0 {
            continue;
        }
        for m in mults {
            let v = d as f64 + m.log10();
            if v >= lo - 1e-9 && v <= hi + 1e-9 {
                out.push(v);
            }
        }
    }
    out
}

/// A tick label: as many decimals as the step needs, or scientific notation for very large or
/// very small magnitudes.
pub fn format_tick(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format_sci(v);
    }
    let decimals = if step > 0.0 {
        (-step.log10().floor()).max(0.0) as usize
    } else {
        2
    };
    format!("{v:.decimals$}")
}

/// A label for the value `10^e` on a log axis.
pub fn format_log_tick(e: f64) -> String {
    let v = 10f64.powf(e);
    if (1e-3..1e5).contains(&v) {
        // Enough decimals for 0.002 or 0.05 without trailing noise.
        let decimals = (-e.floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        format_sci(v)
    }
}

/// `1.5e-4` style, trimming a `.0` mantissa to keep labels short.
fn format_sci(v: f64) -> String {
    let s = format!("{v:.1e}");
    s.replace(".0e", "e")
}

/// Pixel layout of a plot: the data rectangle inside the picture, and the text scale.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    /// Left edge of the data rectangle.
    pub left: i32,
    /// Top edge.
    pub top: i32,
    /// Right edge.
    pub right: i32,
    /// Bottom edge.
    pub bottom: i32,
    /// Label scale.
    pub scale: u32,
}

impl Frame {
    /// Lays out title, y tick labels (the widest given), x tick labels and axis labels around
    /// the data rectangle of a picture of `size`.
    pub fn layout(
        size: (u32, u32),
        title: &str,
        x_label: &str,
        y_label: &str,
        widest_y_tick: &str,
    ) -> Frame {
        let s = label_scale(size);
        let pad = 6 * s as i32;
        let line = text_size("A", s).1 as i32;
        let title_h = if title.is_empty() {
            0
        } else {
            text_size(title, s + 1).1 as i32 + pad
        };
        let y_label_w = if y_label.is_empty() { 0 } else { line + pad };
        let tick_w = text_size(widest_y_tick, s).0 as i32;
        let x_label_h = if x_label.is_empty() { 0 } else { line + pad };
        Frame {
            left: pad + y_label_w + tick_w + pad,
            top: pad + title_h,
            right: size.0 as i32 - 2 * pad,
            bottom: size.1 as i32 - pad - x_label_h - line - pad,
            scale: s,
        }
    }

    /// Draws the title, the axis box and the axis labels.
    pub fn draw_chrome<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        size: (u32, u32),
        title: &str,
        x_label: &str,
        y_label: &str,
    ) -> Result<(), PlotError> {
        let s = self.scale;
        let pad = 6 * s as i32;
        if !title.is_empty() {
            draw_text(
                area,
                title,
                (size.0 as i32 / 2, pad),
                &TextStyle::new(s + 1).anchor(Anchor::TopCentre),
            )?;
        }
        if !x_label.is_empty() {
            let y = size.1 as i32 - pad - text_size("A", s).1 as i32;
            draw_text(
                area,
                x_label,
                ((self.left + self.right) / 2, y),
                &TextStyle::new(s).anchor(Anchor::TopCentre),
            )?;
        }
        if !y_label.is_empty() {
            let (_, h) = text_size(y_label, s);
            let style = TextStyle::new(s).up().anchor(Anchor::Centre);
            draw_text(
                area,
                y_label,
                (pad + h as i32 / 2, (self.top + self.bottom) / 2),
                &style,
            )?;
        }
        area.draw(&Rectangle::new(
            [(self.left, self.top), (self.right, self.bottom)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_err)
    }

    /// Draws a y tick with its grid line and label at screen row `py`.
    pub fn y_tick<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        py: i32,
        label: &str,
    ) -> Result<(), PlotError> {
        let grid = RGBColor(225, 225, 225);
        area.draw(&PathElement::new(
            vec![(self.left + 1, py), (self.right - 1, py)],
            grid,
        ))
        .map_err(draw_err)?;
        area.draw(&PathElement::new(
            vec![(self.left - 4, py), (self.left, py)],
            BLACK,
        ))
        .map_err(draw_err)?;
        let style = TextStyle::new(self.scale).anchor(Anchor::RightMiddle);
        draw_text(area, label, (self.left - 6, py), &style)
    }

    /// Draws an x tick (no grid line when `grid` is false) with its label at screen column `px`.
    pub fn x_tick<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        px: i32,
        label: &str,
        grid: bool,
    ) -> Result<(), PlotError> {
        if grid {
            let c = RGBColor(225, 225, 225);
            area.draw(&PathElement::new(
                vec![(px, self.top + 1), (px, self.bottom - 1)],
                c,
            ))
            .map_err(draw_err)?;
        }
        area.draw(&PathElement::new(
            vec![(px, self.bottom), (px, self.bottom + 4)],
            BLACK,
        ))
        .map_err(draw_err)?;
        draw_text(
            area,
            label,
            (px, self.bottom + 6),
            &TextStyle::new(self.scale).anchor(Anchor::TopCentre),
        )
    }

    /// Draws a legend box in the top-right corner of the data rectangle: a swatch and a name
    /// per entry.
    pub fn legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        entries: &[(String, RGBColor)],
    ) -> Result<(), PlotError> {
        if entries.is_empty() {
            return Ok(());
        }
        let s = self.scale as i32;
        let line = (text_size("A", self.scale).1 as i32) + 3 * s;
        let swatch = 14 * s;
        let widest = entries
            .iter()
            .map(|(n, _)| text_size(n, self.scale).0 as i32)
            .max()
            .unwrap_or(0);
        let (w, h) = (
            swatch + 3 * s + widest + 8 * s,
            entries.len() as i32 * line + 4 * s,
        );
        let (x0, y0) = (self.right - w - 6 * s, self.top + 6 * s);
        area.draw(&Rectangle::new(
            [(x0, y0), (x0 + w, y0 + h)],
            WHITE.filled(),
        ))
        .map_err(draw_err)?;
        area.draw(&Rectangle::new(
            [(x0, y0), (x0 + w, y0 + h)],
            RGBColor(150, 150, 150),
        ))
        .map_err(draw_err)?;
        for (i, (name, colour)) in entries.iter().enumerate() {
            let cy = y0 + 2 * s + i as i32 * line + line / 2;
            let sx = x0 + 4 * s;
            area.draw(&Rectangle::new(
                [(sx, cy - 2 * s), (sx + swatch, cy + s)],
                colour.filled(),
            ))
            .map_err(draw_err)?;
            let style = TextStyle::new(self.scale).anchor(Anchor::TopLeft);
            draw_text(area, name, (sx + swatch + 3 * s, cy - 4 * s), &style)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        let (t, step) = nice_ticks(0.0, 1.0, 5);
        assert_eq!(step, 0.2);
        assert_eq!(t.len(), 6);
        assert!((t[5] - 1.0).abs() < 1e-12);
        let (t, step) = nice_ticks(-0.37, 2.9, 6);
        assert_eq!(step, 0.5);
        assert_eq!(t, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5]);
        assert!(t.iter().all(|v| (-0.37..=2.9).contains(v)));
        assert_eq!(t.iter().filter(|v| **v == 0.0).count(), 1);
        assert!(nice_ticks(1.0, 1.0, 5).0.is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5).0.is_empty());
    }

    #[test]
    fn log_ticks_use_decades_or_finer_marks() {
        let t = log_ticks(-4.2, 0.3);
        assert_eq!(t, vec![-4.0, -3.0, -2.0, -1.0, 0.0]);
        let t = log_ticks(-1.0, 0.0);
        assert_eq!(t.len(), 4, "{t:?}"); // 0.1, 0.2, 0.5, 1
        assert!(log_ticks(0.0, 0.0).is_empty());
    }

    #[test]
    fn labels_are_short() {
        assert_eq!(format_tick(0.4, 0.2), "0.4");
        assert_eq!(format_tick(15.0, 5.0), "15");
        assert_eq!(format_tick(0.0, 0.1), "0");
        assert_eq!(format_tick(2e-5, 1e-5), "2e-5");
        assert_eq!(format_tick(250000.0, 50000.0), "2.5e5");
        assert_eq!(format_log_tick(-2.0), "0.01");
        assert_eq!(format_log_tick(2.0f64.log10()), "2");
        assert_eq!(format_log_tick(-6.0), "1e-6");
    }
}
