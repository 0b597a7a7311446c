//! Grouped bar charts: groups along x (e.g. methods), one bar per series in each group (e.g.
//! metrics), value labels over the bars.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{Frame, format_tick, nice_ticks};
use super::font::{Anchor, TextStyle, draw_text, text_size};
use super::{PALETTE, PlotError, PlotReport, check_size, draw_err, save_with};

/// A grouped bar chart.
///
/// Every series needs one value per group. Non-finite values draw no bar and the label `n/a`,
/// and are counted in the [`PlotReport`]; negative values hang below a zero line.
///
/// ```no_run
/// use grasp_viz::plot::BarChart;
/// BarChart::new("ablation")
///     .y_label("rate")
///     .groups(["prior", "SMC", "SMC+twist"])
///     .series("success", [0.41, 0.63, 0.72])
///     .series("collision-free", [0.55, 0.80, 0.86])
///     .save(std::path::Path::new("ablation.png"), (800, 500))
///     .unwrap();
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    title: String,
    y_label: String,
    groups: Vec<String>,
    series: Vec<(String, Vec<f64>)>,
    value_labels: bool,
    decimals: Option<usize>,
}

impl BarChart {
    /// An empty chart with a title (may be empty); value labels on.
    pub fn new(title: &str) -> Self {
        BarChart {
            title: title.to_string(),
            y_label: String::new(),
            groups: Vec::new(),
            series: Vec::new(),
            value_labels: true,
            decimals: None,
        }
    }

    /// Sets the y-axis label.
    pub fn y_label(mut self, label: &str) -> Self {
        self.y_label = label.to_string();
        self
    }

    /// Sets the group names (x-axis categories).
    pub fn groups<S: AsRef<str>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.groups = names.into_iter().map(|s| s.as_ref().to_string()).collect();
        self
    }

    /// Adds a series: one value per group.
    pub fn series(mut self, name: &str, values: impl IntoIterator<Item = f64>) -> Self {
        self.series
            .push((name.to_string(), values.into_iter().collect()));
        self
    }

    /// Turns the value labels over the bars on or off.
    pub fn value_labels(mut self, on: bool) -> Self {
        self.value_labels = on;
        self
    }

    /// Fixes the decimals of value labels (default: from the tick step, plus one).
    pub fn decimals(mut self, decimals: usize) -> Self {
        self.decimals = Some(decimals);
        self
    }

    /// Checks that every series has one value per group.
    fn check_shape(&self) -> Result<(), PlotError> {
        for (name, values) in &self.series {
            if values.len() != self.groups.len() {
                return Err(PlotError::Shape {
                    series: name.clone(),
                    expected: self.groups.len(),
                    got: values.len(),
                });
            }
        }
        Ok(())
    }

    /// Draws the chart onto `area` (whose full size is used).
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<PlotReport, PlotError> {
        let size = area.dim_in_pixel();
        check_size(size)?;
        self.check_shape()?;
        let mut report = PlotReport::default();
        let finite: Vec<f64> = self
            .series
            .iter()
            .flat_map(|(_, v)| v.iter().copied())
            .filter(|v| v.is_finite())
            .collect();
        report.skipped_points =
            self.series.iter().map(|(_, v)| v.len()).sum::<usize>() - finite.len();
        for (name, values) in &self.series {
            if !values.iter().any(|v| v.is_finite()) {
                report.skipped_series.push(name.clone());
            }
        }
        if finite.is_empty() {
            return Err(PlotError::Empty {
                what: self.title.clone(),
            });
        }
        // Bars grow from zero, so zero is always in range; headroom keeps labels inside.
        let lo = finite.iter().copied().fold(0.0, f64::min);
        let hi = finite.iter().copied().fold(0.0, f64::max);
        let (lo, hi) = if hi - lo > 0.0 {
            (lo, hi)
        } else {
            (lo, lo + 1.0)
        };
        let span = hi - lo;
        let (y0, y1) = (
            if lo < 0.0 { lo - 0.12 * span } else { 0.0 },
            if hi > 0.0 { hi + 0.12 * span } else { 0.0 },
        );
        let (ticks, step) = nice_ticks(y0, y1, 6);
        let labels: Vec<String> = ticks.iter().map(|v| format_tick(*v, step)).collect();
        let widest = labels
            .iter()
            .max_by_key(|l| l.len())
            .map(String::as_str)
            .unwrap_or("0");
        let frame = Frame::layout(size, &self.title, "", &self.y_label, widest);
        if frame.right - frame.left < 20 || frame.bottom - frame.top < 20 {
            return Err(PlotError::Size {
                width: size.0,
                height: size.1,
                min: super::MIN_SIDE,
            });
        }
        let py = |y: f64| {
            frame.bottom - ((y - y0) / (y1 - y0) * (frame.bottom - frame.top) as f64).round() as i32
        };

        area.fill(&WHITE).map_err(draw_err)?;
        for (v, label) in ticks.iter().zip(&labels) {
            frame.y_tick(area, py(*v), label)?;
        }
        let n_groups = self.groups.len().max(1) as f64;
        let group_w = (frame.right - frame.left) as f64 / n_groups;
        let n_series = self.series.len().max(1) as f64;
        let bar_w = 0.8 * group_w / n_series;
        let decimals = self
            .decimals
            .unwrap_or_else(|| (-step.log10().floor()).max(0.0) as usize + 1);
        let s = frame.scale;
        for (g, group) in self.groups.iter().enumerate() {
            let gx = frame.left as f64 + g as f64 * group_w;
            frame.x_tick(area, (gx + 0.5 * group_w) as i32, group, false)?;
            for (k, (_, values)) in self.series.iter().enumerate() {
                let colour = PALETTE[k % PALETTE.len()];
                let x_a = (gx + 0.1 * group_w + k as f64 * bar_w) as i32;
                let x_b = (gx + 0.1 * group_w + (k + 1) as f64 * bar_w) as i32 - 1;
                let centre = (x_a + x_b) / 2;
                let v = values[g];
                let label_style = TextStyle::new(s).anchor(Anchor::TopCentre);
                let label_h = text_size("0", s).1 as i32;
                if !v.is_finite() {
                    draw_text(area, "n/a", (centre, py(0.0) - label_h - 2), &label_style)?;
                    continue;
                }
                let (top, bottom) = if v >= 0.0 {
                    (py(v), py(0.0))
                } else {
                    (py(0.0), py(v))
                };
                area.draw(&Rectangle::new(
                    [(x_a, top), (x_b.max(x_a), bottom)],
                    colour.filled(),
                ))
                .map_err(draw_err)?;
                if self.value_labels {
                    let label = format!("{v:.decimals$}");
                    let y = if v >= 0.0 {
                        top - label_h - 2
                    } else {
                        bottom + 2
                    };
                    draw_text(area, &label, (centre, y), &label_style)?;
                }
            }
        }
        if lo < 0.0 {
            area.draw(&PathElement::new(
                vec![(frame.left, py(0.0)), (frame.right, py(0.0))],
                BLACK,
            ))
            .map_err(draw_err)?;
        }
        frame.draw_chrome(area, size, &self.title, "", &self.y_label)?;
        let legend: Vec<(String, RGBColor)> = self
            .series
            .iter()
            .enumerate()
            .map(|(k, (n, _))| (n.clone(), PALETTE[k % PALETTE.len()]))
            .collect();
        frame.legend(area, &legend)?;
        Ok(report)
    }

    /// Draws the chart into a PNG file of `size` pixels.
    pub fn save(&self, path: &Path, size: (u32, u32)) -> Result<PlotReport, PlotError> {
        check_size(size)?;
        self.check_shape()?;
        save_with(path, size, |root| self.draw(root))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::{png_size, temp_png};

    #[test]
    fn writes_a_png_and_bars_scale_with_values() {
        let chart = BarChart::new("methods")
            .y_label("rate")
            .groups(["a", "b"])
            .series("m1", [0.2, 0.8])
            .series("m2", [0.5, f64::NAN]);
        let size = (400, 300);
        let mut buf = vec![0u8; 400 * 300 * 3];
        let report = {
            let area = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            let r = chart.draw(&area).unwrap();
            area.present().unwrap();
            r
        };
        assert_eq!(report.skipped_points, 1);
        // Column heights of series 0 in each group: the 0.8 bar is about 4x the 0.2 bar.
        let c = PALETTE[0];
        let height_at = |x0: usize, x1: usize| {
            (x0..x1)
                .map(|x| {
                    (0..300)
                        .filter(|y| {
                            buf[(y * 400 + x) * 3..(y * 400 + x) * 3 + 3] == [c.0, c.1, c.2]
                        })
                        .count()
                })
                .max()
                .unwrap()
        };
        let (h_a, h_b) = (height_at(0, 200), height_at(200, 400));
        let ratio = h_b as f64 / h_a as f64;
        assert!((3.5..4.5).contains(&ratio), "{h_a} {h_b}");
        let path = temp_png("bars");
        chart.save(&path, (500, 320)).unwrap();
        assert_eq!(png_size(&std::fs::read(&path).unwrap()), Some((500, 320)));
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn wrong_lengths_and_all_missing_are_errors() {
        let err = BarChart::new("x")
            .groups(["a", "b"])
            .series("short", [1.0])
            .save(&temp_png("nobar"), (300, 200))
            .unwrap_err();
        assert_eq!(
            err,
            PlotError::Shape {
                series: "short".into(),
                expected: 2,
                got: 1
            }
        );
        let err = BarChart::new("y")
            .groups(["a"])
            .series("s", [f64::NAN])
            .save(&temp_png("nobar2"), (300, 200))
            .unwrap_err();
        assert!(matches!(err, PlotError::Empty { .. }));
    }
}
