//! Line plots: several named series of `(x, y)` points, optional log-y, a legend and numbered
//! ticks.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{Frame, format_log_tick, format_tick, log_ticks, nice_ticks};
use super::{PALETTE, PlotError, PlotReport, check_size, draw_err, save_with};

/// One named series of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name; an empty name keeps the series out of the legend.
    pub name: String,
    /// Points in drawing order (not sorted: a series may double back).
    pub points: Vec<(f64, f64)>,
    /// Line colour; `None` takes the next palette colour.
    pub colour: Option<RGBColor>,
    /// Line width in pixels (scaled up with the labels on large pictures).
    pub width: u32,
    /// Whether to mark each point with a dot (useful for sweeps with few points).
    pub markers: bool,
}

impl Series {
    /// A series with a palette colour, 1-pixel line and no markers.
    pub fn new(name: &str, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Series {
            name: name.to_string(),
            points: points.into_iter().collect(),
            colour: None,
            width: 1,
            markers: false,
        }
    }

    /// Sets the colour.
    pub fn colour(mut self, colour: RGBColor) -> Self {
        self.colour = Some(colour);
        self
    }

    /// Sets the line width.
    pub fn width(mut self, width: u32) -> Self {
        self.width = width.max(1);
        self
    }

    /// Turns point markers on or off.
    pub fn markers(mut self, on: bool) -> Self {
        self.markers = on;
        self
    }
}

/// A line plot with a title, axis labels, ticks with numbers and a legend.
///
/// Non-finite points, and points with `y <= 0` when [`LinePlot::log_y`] is on, are left out;
/// the line breaks there instead of jumping across. They are counted in the [`PlotReport`].
///
/// ```no_run
/// use grasp_viz::plot::LinePlot;
/// LinePlot::new("loss")
///     .x_label("epoch")
///     .y_label("loss")
///     .log_y(true)
///     .series("train", [(0.0, 1.0), (1.0, 0.3), (2.0, 0.1)])
///     .save(std::path::Path::new("loss.png"), (800, 500))
///     .unwrap();
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinePlot {
    title: String,
    x_label: String,
    y_label: String,
    log_y: bool,
    series: Vec<Series>,
}

impl LinePlot {
    /// An empty plot with a title (may be empty).
    pub fn new(title: &str) -> Self {
        LinePlot {
            title: title.to_string(),
            ..LinePlot::default()
        }
    }

    /// Sets the x-axis label.
    pub fn x_label(mut self, label: &str) -> Self {
        self.x_label = label.to_string();
        self
    }

    /// Sets the y-axis label.
    pub fn y_label(mut self, label: &str) -> Self {
        self.y_label = label.to_string();
        self
    }

    /// Switches the y axis to a log10 scale.
    pub fn log_y(mut self, on: bool) -> Self {
        self.log_y = on;
        self
    }

    /// Adds a series with default styling.
    pub fn series(self, name: &str, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.add(Series::new(name, points))
    }

    /// Adds a styled series.
    // A builder step, not arithmetic: `Chart + Series` would read worse than `.add(series)`.
    #[allow(clippy::should_implement_trait)]
    pub fn add(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// The point mapped to plot space (log10 of y on a log axis), or `None` if not drawable.
    fn map(&self, (x, y): (f64, f64)) -> Option<(f64, f64)> {
        let y = if self.log_y {
            if y > 0.0 { y.log10() } else { return None }
        } else {
            y
        };
        (x.is_finite() && y.is_finite()).then_some((x, y))
    }

    /// Draws the plot onto `area` (whose full size is used).
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<PlotReport, PlotError> {
        let size = area.dim_in_pixel();
        check_size(size)?;
        let mut report = PlotReport::default();
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            let mut any = false;
            for p in &s.points {
                match self.map(*p) {
                    Some((x, y)) => {
                        any = true;
                        lo = (lo.0.min(x), lo.1.min(y));
                        hi = (hi.0.max(x), hi.1.max(y));
                    }
                    None => report.skipped_points += 1,
                }
            }
            if !any {
                report.skipped_series.push(s.name.clone());
            }
        }
        if !lo.0.is_finite() {
            return Err(PlotError::Empty {
                what: self.title.clone(),
            });
        }
        // Widen degenerate ranges so a single point or a flat line still has a scale.
        let widen = |a: f64, b: f64| {
            if b - a > 1e-12 * a.abs().max(1.0) {
                (a, b)
            } else {
                (a - 0.5 * a.abs().max(1.0), b + 0.5 * b.abs().max(1.0))
            }
        };
        let (x0, x1) = widen(lo.0, hi.0);
        let (y0, y1) = widen(lo.1, hi.1);
        let pad = 0.05 * (y1 - y0);
        let (y0, y1) = (y0 - pad, y1 + pad);

        let (x_ticks, x_step) = nice_ticks(x0, x1, 6);
        let y_ticks: Vec<(f64, String)> = if self.log_y {
            log_ticks(y0, y1)
                .into_iter()
                .map(|t| (t, format_log_tick(t)))
                .collect()
        } else {
            let (t, step) = nice_ticks(y0, y1, 6);
            t.into_iter().map(|v| (v, format_tick(v, step))).collect()
        };
        let widest = y_ticks
            .iter()
            .map(|(_, l)| l.as_str())
            .max_by_key(|l| l.len())
            .unwrap_or("0");
        let frame = Frame::layout(size, &self.title, &self.x_label, &self.y_label, widest);
        if frame.right - frame.left < 20 || frame.bottom - frame.top < 20 {
            return Err(PlotError::Size {
                width: size.0,
                height: size.1,
                min: super::MIN_SIDE,
            });
        }
        let px = |x: f64| {
            frame.left + ((x - x0) / (x1 - x0) * (frame.right - frame.left) as f64).round() as i32
        };
        let py = |y: f64| {
            frame.bottom - ((y - y0) / (y1 - y0) * (frame.bottom - frame.top) as f64).round() as i32
        };

        area.fill(&WHITE).map_err(draw_err)?;
        for (v, label) in &y_ticks {
            frame.y_tick(area, py(*v), label)?;
        }
        for v in &x_ticks {
            frame.x_tick(area, px(*v), &format_tick(*v, x_step), true)?;
        }
        frame.draw_chrome(area, size, &self.title, &self.x_label, &self.y_label)?;

        let mut legend = Vec::new();
        let mut next_colour = 0;
        for s in &self.series {
            let colour = s.colour.unwrap_or_else(|| {
                let c = PALETTE[next_colour % PALETTE.len()];
                next_colour += 1;
                c
            });
            if s.points.iter().all(|p| self.map(*p).is_none()) {
                continue;
            }
            let style = colour.stroke_width(s.width * frame.scale.min(2));
            // Split at dropped points so the line shows the gap.
            let mut run: Vec<(i32, i32)> = Vec::new();
            let flush = |run: &mut Vec<(i32, i32)>| -> Result<(), PlotError> {
                if run.len() >= 2 {
                    area.draw(&PathElement::new(std::mem::take(run), style))
                        .map_err(draw_err)?;
                }
                run.clear();
                Ok(())
            };
            for p in &s.points {
                match self.map(*p) {
                    Some((x, y)) => run.push((px(x), py(y))),
                    None => flush(&mut run)?,
                }
            }
            flush(&mut run)?;
            if s.markers || s.points.len() == 1 {
                for (x, y) in s.points.iter().filter_map(|p| self.map(*p)) {
                    area.draw(&Circle::new(
                        (px(x), py(y)),
                        2 + frame.scale as i32,
                        colour.filled(),
                    ))
                    .map_err(draw_err)?;
                }
            }
            if !s.name.is_empty() {
                legend.push((s.name.clone(), colour));
            }
        }
        frame.legend(area, &legend)?;
        Ok(report)
    }

    /// Draws the plot into a PNG file of `size` pixels.
    pub fn save(&self, path: &Path, size: (u32, u32)) -> Result<PlotReport, PlotError> {
        check_size(size)?;
        save_with(path, size, |root| self.draw(root))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::{png_size, temp_png};

    fn render(plot: &LinePlot, size: (u32, u32)) -> (Vec<u8>, PlotReport) {
        let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
        let report = {
            let area = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            let r = plot.draw(&area).unwrap();
            area.present().unwrap();
            r
        };
        (buf, report)
    }

    fn count(buf: &[u8], c: RGBColor) -> usize {
        buf.chunks(3).filter(|p| p == &[c.0, c.1, c.2]).count()
    }

    /// How much of `c` a pixel holds if it is `c` blended over white: `Some(w)` with
    /// `pixel ≈ w·c + (1 − w)·white` (to within rounding) and `w ≥ 0.5`, else `None`.
    fn ink(p: &[u8], c: RGBColor) -> Option<f64> {
        let cs = [c.0, c.1, c.2];
        // The weight from the channel where the colour differs most from white.
        let k = (0..3).max_by_key(|k| 255 - cs[*k] as i32)?;
        let span = 255.0 - cs[k] as f64;
        if span < 1.0 {
            return None;
        }
        let w = (255.0 - p[k] as f64) / span;
        let fits =
            (0..3).all(|j| (p[j] as f64 - (w * cs[j] as f64 + (1.0 - w) * 255.0)).abs() <= 3.0);
        (fits && (0.5..=1.0 + 1e-9).contains(&w)).then_some(w)
    }

    fn count_ink(buf: &[u8], c: RGBColor) -> usize {
        buf.chunks(3).filter(|p| ink(p, c).is_some()).count()
    }

    #[test]
    fn writes_a_png_of_the_requested_size() {
        let path = temp_png("lineplot");
        let plot = LinePlot::new("Loss (train)")
            .x_label("epoch")
            .y_label("loss")
            .log_y(true)
            .series(
                "train",
                (0..50).map(|i| (i as f64 / 10.0, (-(i as f64) / 10.0).exp())),
            )
            .add(
                Series::new("held-out", [(1.0, 0.5), (2.0, 0.2), (3.0, 0.1)])
                    .markers(true)
                    .width(2),
            );
        let report = plot.save(&path, (640, 400)).unwrap();
        assert_eq!(report, PlotReport::default());
        assert_eq!(png_size(&std::fs::read(&path).unwrap()), Some((640, 400)));
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn series_colours_and_text_appear() {
        let red = RGBColor(250, 0, 0);
        let plot = LinePlot::new("T")
            .series("a", [(0.0, 0.0), (1.0, 1.0)])
            .add(Series::new("b", [(0.0, 1.0), (1.0, 0.0)]).colour(red));
        let (buf, _) = render(&plot, (300, 200));
        // 1-pixel lines are anti-aliased by plotters (each column splits its ink between two
        // pixels), so line pixels are mostly blends of the colour with the white background.
        // The legend swatch alone is 14 × 3 = 42 exact pixels; a diagonal across the frame
        // adds well over a hundred pixels that are at least half ink.
        assert!(count(&buf, red) >= 42, "red swatch");
        assert!(count(&buf, PALETTE[0]) >= 42, "palette swatch");
        assert!(
            count_ink(&buf, red) > 150,
            "red line: {}",
            count_ink(&buf, red)
        );
        assert!(
            count_ink(&buf, PALETTE[0]) > 150,
            "palette line: {}",
            count_ink(&buf, PALETTE[0])
        );
        // Each line runs where its points are: on the left third of the picture, series b
        // (from y = 1) is in the upper half and series a (from y = 0) in the lower half.
        let mean_row = |c: RGBColor| {
            let rows: Vec<usize> = (0..200)
                .flat_map(|y| (0..100).map(move |x| (x, y)))
                .filter(|(x, y)| ink(&buf[3 * (y * 300 + x)..][..3], c).is_some())
                .map(|(_, y)| y)
                .collect();
            rows.iter().sum::<usize>() as f64 / rows.len().max(1) as f64
        };
        assert!(
            mean_row(red) < 100.0 && mean_row(PALETTE[0]) > 100.0,
            "{} {}",
            mean_row(red),
            mean_row(PALETTE[0])
        );
        // Title ink in the top band (black pixels above the frame).
        let top_black = buf[..300 * 20 * 3]
            .chunks(3)
            .filter(|p| p == &[0, 0, 0])
            .count();
        assert!(top_black > 10, "{top_black}");
    }

    #[test]
    fn bad_points_are_skipped_and_counted_and_all_bad_is_an_error() {
        let plot = LinePlot::new("x")
            .log_y(true)
            .series("ok", [(0.0, 1.0), (1.0, f64::NAN), (2.0, -1.0), (3.0, 0.1)])
            .series("dead", [(0.0, 0.0), (f64::INFINITY, 1.0)]);
        let (_, report) = render(&plot, (300, 200));
        assert_eq!(report.skipped_points, 4);
        assert_eq!(report.skipped_series, vec!["dead".to_string()]);
        let empty = LinePlot::new("nothing").series("n", [(f64::NAN, 1.0)]);
        let err = empty.save(&temp_png("never"), (300, 200)).unwrap_err();
        assert!(matches!(err, PlotError::Empty { .. }), "{err}");
        assert!(err.to_string().contains("nothing"));
        assert!(
            !temp_png("never").exists(),
            "a failed plot must not leave a file"
        );
        let err = LinePlot::new("none")
            .save(&temp_png("never2"), (300, 200))
            .unwrap_err();
        assert!(matches!(err, PlotError::Empty { .. }));
        let err = LinePlot::new("small")
            .series("s", [(0.0, 1.0)])
            .save(&temp_png("never3"), (50, 300))
            .unwrap_err();
        assert!(matches!(err, PlotError::Size { width: 50, .. }), "{err}");
    }

    #[test]
    fn a_single_point_still_draws() {
        let plot = LinePlot::new("").series("one", [(2.0, 3.0)]);
        let (buf, report) = render(&plot, (200, 150));
        assert!(report.skipped_series.is_empty());
        assert!(count(&buf, PALETTE[0]) > 5);
    }
}
