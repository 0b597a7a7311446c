//! Plots as PNG files with text: line plots (loss curves, τ sweeps) and grouped bar charts
//! (methods × metrics), drawn with plotters' bitmap backend and this crate's own bitmap font.
//! They picture the results of Sec. V-D: the methods' Table I/II metrics (Sec. V-C) as bars, the
//! τ ablation as lines, and the training loss of the Sec. III priors.
//!
//! May depend on plotters and the standard library only, never on `grasp-core` or
//! [`crate::render`]: a plot knows nothing of grasps, and the renderers and the evaluation draw
//! through it, not the other way round.
//!
//! The workspace builds plotters without font support (to stay free of system libraries), so
//! plotters' own captions and axis labels are unavailable; [`font`] supplies titles, tick
//! numbers, axis labels and legends instead, and [`axis`] places ticks at round numbers.
//!
//! - [`LinePlot`]: named series of `(x, y)` points, optional log-y, legend.
//! - [`BarChart`]: groups × series with value labels.
//! - [`write_rgb_png`]: writes a raw RGB buffer (for renderers that rasterise themselves).
//!
//! Bad data never panics: non-finite points (and non-positive ones on a log axis) are left out
//! and counted in the returned [`PlotReport`]; a plot with nothing left to draw is an error.

#![warn(missing_docs)]

pub mod axis;
pub mod bar;
pub mod font;
pub mod line;
pub mod loss;

use std::path::{Path, PathBuf};

use plotters::prelude::*;

pub use bar::BarChart;
pub use font::{Anchor, TextStyle, draw_text, text_size};
pub use line::{LinePlot, Series};
pub use loss::save_loss_curve;
pub use plotters::style::RGBColor;

/// Why a plot could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// No series (or bar) has a single drawable value.
    #[error(
        "nothing to plot in {what:?}: every value is missing, non-finite or (on a log axis) not positive"
    )]
    Empty {
        /// The plot's title.
        what: String,
    },
    /// A bar-chart series does not have one value per group.
    #[error("series {series:?} has {got} values for {expected} groups")]
    Shape {
        /// The series name.
        series: String,
        /// Number of groups.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// The requested picture is too small to hold axes and labels.
    #[error("picture size {width}x{height} is too small (at least {min}x{min} pixels)")]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Minimum side length.
        min: u32,
    },
    /// A buffer does not match the stated picture size.
    #[error("RGB buffer has {got} bytes, {width}x{height} needs {expected}")]
    Buffer {
        /// Picture width.
        width: u32,
        /// Picture height.
        height: u32,
        /// `3 * width * height`.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// The PNG file could not be written.
    #[error("cannot write {}: {message}", path.display())]
    Write {
        /// The target path.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// What a plot left out, so callers can warn about it.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PlotReport {
    /// Points (or bars) dropped for being non-finite or non-positive on a log axis.
    pub skipped_points: usize,
    /// Series with nothing drawable, left out of the plot and its legend.
    pub skipped_series: Vec<String>,
}

/// Smallest side length accepted for plots: below it the labels overlap the data.
pub const MIN_SIDE: u32 = 120;

/// Series colours, chosen to stay distinguishable on white and for common colour blindness
/// (after the Okabe–Ito palette).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(240, 228, 66),
    RGBColor(60, 60, 60),
];

/// Checks a requested plot size.
pub(crate) fn check_size((width, height): (u32, u32)) -> Result<(), PlotError> {
    if width < MIN_SIDE || height < MIN_SIDE {
        return Err(PlotError::Size {
            width,
            height,
            min: MIN_SIDE,
        });
    }
    Ok(())
}

/// Converts a plotters drawing error into ours.
pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(plain_backend_message(&e.to_string()))
}

/// A plotters backend error in plain words. The bitmap backend's errors print as Debug text
/// (`Drawing backend error: ImageError(IoError(Os { code: 2, kind: NotFound, message: "No such
/// file or directory" }))`); this keeps what the operating system said (`No such file or
/// directory (os error 2)`) and passes other messages through without plotters' prefixes.
pub(crate) fn plain_backend_message(text: &str) -> String {
    let mut t = text.trim();
    while let Some(rest) = ["backend error: ", "Drawing backend error: "]
        .iter()
        .find_map(|p| t.strip_prefix(p))
    {
        t = rest.trim();
    }
    /// The quoted string after `key` (which ends in `"`), up to the closing quote.
    fn quoted<'a>(t: &'a str, key: &str) -> Option<&'a str> {
        let start = t.find(key)? + key.len();
        let len = t[start..].find('"')?;
        Some(&t[start..start + len])
    }
    let code = || {
        let start = t.find("code: ")? + "code: ".len();
        let digits: String = t[start..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '-')
            .collect();
        digits.parse::<i32>().ok()
    };
    if let Some(message) = quoted(t, "message: \"") {
        return match code() {
            Some(c) => format!("{message} (os error {c})"),
            None => message.to_string(),
        };
    }
    if let Some(error) = quoted(t, "error: \"") {
        return error.to_string();
    }
    if t == "InvalidBuffer" {
        return "the pixel buffer does not match the picture size".into();
    }
    if let Some(start) = t.find("Kind(") {
        let kind = &t[start + "Kind(".len()..];
        if let Some(end) = kind.find(')') {
            return format!("input/output error: {}", &kind[..end]);
        }
    }
    t.to_string()
}

/// Screen pixels per font pixel for labels on a picture of this size; titles use one more.
pub(crate) fn label_scale((w, h): (u32, u32)) -> u32 {
    if w.min(h) >= 450 { 2 } else { 1 }
}

/// Draws into memory through `draw`, then writes a PNG file of `size`.
///
/// Drawing into a buffer first means a plot that fails (say, with nothing to draw) leaves no
/// file behind: plotters' file backend writes whatever it has when dropped.
pub(crate) fn save_with<F, T>(path: &Path, size: (u32, u32), draw: F) -> Result<T, PlotError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<T, PlotError>,
{
    let mut rgb = vec![255u8; 3 * size.0 as usize * size.1 as usize];
    let out = {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        let out = draw(&root)?;
        root.present().map_err(draw_err)?;
        out
    };
    write_rgb_png(path, size, &rgb)?;
    Ok(out)
}

/// Writes a row-major RGB buffer (`3 * width * height` bytes) as a PNG file.
pub fn write_rgb_png(
    path: &Path,
    (width, height): (u32, u32),
    rgb: &[u8],
) -> Result<(), PlotError> {
    let expected = 3 * width as usize * height as usize;
    if rgb.len() != expected || width == 0 || height == 0 {
        return Err(PlotError::Buffer {
            width,
            height,
            expected,
            got: rgb.len(),
        });
    }
    let write = |message: String| PlotError::Write {
        path: path.to_path_buf(),
        message,
    };
    // Straight to the backend: one blit instead of a drawing call per pixel.
    let mut backend = BitMapBackend::new(path, (width, height));
    backend
        .blit_bitmap((0, 0), (width, height), rgb)
        .map_err(|e| write(plain_backend_message(&e.to_string())))?;
    backend
        .present()
        .map_err(|e| write(plain_backend_message(&e.to_string())))
}

#[cfg(test)]
pub(crate) mod test_util {
    //! Shared checks for PNG output.

    /// Width and height from a PNG file's IHDR chunk, after checking the signature.
    pub fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
        if bytes.len() < 24 || &bytes[..8] != b"\x89PNG\r\n\x1a\n" || &bytes[12..16] != b"IHDR" {
            return None;
        }
        let w = u32::from_be_bytes(bytes[16..20].try_into().ok()?);
        let h = u32::from_be_bytes(bytes[20..24].try_into().ok()?);
        Some((w, h))
    }

    /// A unique temporary path for a test picture.
    pub fn temp_png(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("s2g_{name}_{}.png", std::process::id()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_buffers_round_trip_to_png_and_bad_lengths_are_errors() {
        let path = test_util::temp_png("raw");
        let mut rgb = vec![255u8; 3 * 30 * 20];
        rgb[0] = 0;
        write_rgb_png(&path, (30, 20), &rgb).unwrap();
        assert_eq!(
            test_util::png_size(&std::fs::read(&path).unwrap()),
            Some((30, 20))
        );
        std::fs::remove_file(&path).ok();
        let err = write_rgb_png(&path, (30, 21), &rgb).unwrap_err();
        assert!(
            matches!(
                err,
                PlotError::Buffer {
                    expected: 1890,
                    got: 1800,
                    ..
                }
            ),
            "{err}"
        );
        let missing = Path::new("/nonexistent-dir-s2g/x.png");
        let err = write_rgb_png(missing, (30, 20), &rgb).unwrap_err();
        assert!(
            err.to_string().contains("/nonexistent-dir-s2g/x.png"),
            "{err}"
        );
    }

    /// Write failures said `ImageError(IoError(Os { code: 2, … }))`: now the path and the
    /// operating system's words.
    #[test]
    fn write_failures_name_the_path_in_plain_words() {
        let dir = std::env::temp_dir().join(format!("s2g_png_errors_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let rgb = vec![255u8; 3 * 30 * 20];
        let missing = dir.join("no/such/folder/x.png");
        let text = write_rgb_png(&missing, (30, 20), &rgb)
            .unwrap_err()
            .to_string();
        assert!(text.contains(&missing.display().to_string()), "{text}");
        assert!(text.contains("No such file or directory"), "{text}");
        assert!(
            !text.contains("Os {") && !text.contains("IoError"),
            "{text}"
        );
        // A directory in the way.
        let text = write_rgb_png(&dir, (30, 20), &rgb).unwrap_err().to_string();
        assert!(text.contains(&dir.display().to_string()), "{text}");
        assert!(!text.contains("Os {"), "{text}");
        std::fs::remove_dir_all(&dir).ok();
        // What plotters' bitmap backend prints for an I/O failure, in plain words.
        let debug = "Drawing backend error: ImageError(IoError(Os { code: 28, kind: \
                     StorageFull, message: \"No space left on device\" }))";
        assert_eq!(
            plain_backend_message(debug),
            "No space left on device (os error 28)"
        );
        assert_eq!(
            plain_backend_message("backend error: Drawing backend error: InvalidBuffer"),
            "the pixel buffer does not match the picture size"
        );
    }
}
