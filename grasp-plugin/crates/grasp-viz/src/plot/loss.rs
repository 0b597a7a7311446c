//! The loss curve of a training run: every step's loss (grey), epoch means (blue) and the
//! held-out loss (orange) on a log axis, with title, axis labels and legend.

use std::path::Path;

use super::{LinePlot, PlotError, RGBColor, Series};

/// Draws the curve into a PNG at `path` (800 × 500). `steps`, `epoch_means` and `held_out` are
/// `(epoch, loss)` points; non-positive or non-finite losses cannot sit on the log axis and are
/// left out, and a curve with nothing left to draw writes nothing.
pub fn save_loss_curve(
    path: &Path,
    epochs_done: usize,
    steps: &[(f64, f64)],
    epoch_means: &[(f64, f64)],
    held_out: &[(f64, f64)],
) -> Result<(), PlotError> {
    let plot = LinePlot::new(&format!("training loss ({epochs_done} epochs)"))
        .x_label("epoch")
        .y_label("loss")
        .log_y(true)
        .add(Series::new("train", steps.iter().copied()).colour(RGBColor(170, 170, 170)))
        .add(
            Series::new("epoch mean", epoch_means.iter().copied())
                .colour(RGBColor(0, 90, 200))
                .width(2)
                .markers(true),
        )
        .add(
            Series::new("held-out", held_out.iter().copied())
                .colour(RGBColor(230, 120, 0))
                .width(2)
                .markers(true),
        );
    match plot.save(path, (800, 500)) {
        Ok(_) | Err(PlotError::Empty { .. }) => Ok(()),
        Err(e) => Err(e),
    }
}
