//! A small bitmap font, designed for this crate, so that pictures can carry text although the
//! PNG backend is built without any font machinery (no system font libraries, no font files).
//!
//! Every glyph sits in a 5 × 9 cell: rows 0–6 hold capitals and digits (row 6 is the baseline),
//! rows 2–6 the x-height of lower-case letters, and rows 7–8 the descenders of `g j p q y ,`.
//! Text advances [`ADVANCE`] cells per character and [`LINE_HEIGHT`] per line; every font pixel
//! is drawn as a filled `scale × scale` square through the plotters drawing area.
//!
//! Characters outside the table are drawn as a hollow box ("tofu"), so a typo in a label shows
//! up in the picture instead of silently vanishing.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::PlotError;

/// Width of a glyph in font pixels.
pub const GLYPH_W: u32 = 5;
/// Height of a glyph cell in font pixels, descenders included.
pub const GLYPH_H: u32 = 9;
/// Horizontal advance per character in font pixels (glyph plus one pixel of spacing).
pub const ADVANCE: u32 = 6;
/// Vertical advance per line in font pixels.
pub const LINE_HEIGHT: u32 = 10;

/// The characters the font promises to cover (the rest of [`GLYPHS`] is extras).
pub const CHARSET: &str =
    "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz.,-+%:()/_=<>[]# ";

/// The glyph table: rows top to bottom, `#` = ink, separated by spaces; rows left out at the
/// bottom are blank (most glyphs have no descender).
pub const GLYPHS: &[(char, &str)] = &[
    ('0', ".###. #...# #..## #.#.# ##..# #...# .###."),
    ('1', "..#.. .##.. ..#.. ..#.. ..#.. ..#.. .###."),
    ('2', ".###. #...# ....# ...#. ..#.. .#... #####"),
    ('3', "##### ...#. ..#.. ...#. ....# #...# .###."),
    ('4', "...#. ..##. .#.#. #..#. ##### ...#. ...#."),
    ('5', "##### #.... ####. ....# ....# #...# .###."),
    ('6', "..##. .#... #.... ####. #...# #...# .###."),
    ('7', "##### ....# ...#. ..#.. .#... .#... .#..."),
    ('8', ".###. #...# #...# .###. #...# #...# .###."),
    ('9', ".###. #...# #...# .#### ....# ...#. .##.."),
    ('A', ".###. #...# #...# ##### #...# #...# #...#"),
    ('B', "####. #...# #...# ####. #...# #...# ####."),
    ('C', ".###. #...# #.... #.... #.... #...# .###."),
    ('D', "###.. #..#. #...# #...# #...# #..#. ###.."),
    ('E', "##### #.... #.... ####. #.... #.... #####"),
    ('F', "##### #.... #.... ####. #.... #.... #...."),
    ('G', ".###. #...# #.... #.### #...# #...# .####"),
    ('H', "#...# #...# #...# ##### #...# #...# #...#"),
    ('I', ".###. ..#.. ..#.. ..#.. ..#.. ..#.. .###."),
    ('J', "..### ...#. ...#. ...#. ...#. #..#. .##.."),
    ('K', "#...# #..#. #.#.. ##... #.#.. #..#. #...#"),
    ('L', "#.... #.... #.... #.... #.... #.... #####"),
    ('M', "#...# ##.## #.#.# #.#.# #...# #...# #...#"),
    ('N', "#...# #...# ##..# #.#.# #..## #...# #...#"),
    ('O', ".###. #...# #...# #...# #...# #...# .###."),
    ('P', "####. #...# #...# ####. #.... #.... #...."),
    ('Q', ".###. #...# #...# #...# #.#.# #..#. .##.#"),
    ('R', "####. #...# #...# ####. #.#.. #..#. #...#"),
    ('S', ".#### #.... #.... .###. ....# ....# ####."),
    ('T', "##### ..#.. ..#.. ..#.. ..#.. ..#.. ..#.."),
    ('U', "#...# #...# #...# #...# #...# #...# .###."),
    ('V', "#...# #...# #...# #...# #...# .#.#. ..#.."),
    ('W', "#...# #...# #...# #.#.# #.#.# #.#.# .#.#."),
    ('X', "#...# #...# .#.#. ..#.. .#.#. #...# #...#"),
    ('Y', "#...# #...# .#.#. ..#.. ..#.. ..#.. ..#.."),
    ('Z', "##### ....# ...#. ..#.. .#... #.... #####"),
    ('a', "..... ..... .###. ....# .#### #...# .####"),
    ('b', "#.... #.... #.##. ##..# #...# #...# ####."),
    ('c', "..... ..... .###. #.... #.... #...# .###."),
    ('d', "....# ....# .##.# #..## #...# #...# .####"),
    ('e', "..... ..... .###. #...# ##### #.... .###."),
    ('f', "..##. .#..# .#... ###.. .#... .#... .#..."),
    ('g', "..... ..... .#### #...# #...# #...# .#### ....# .###."),
    ('h', "#.... #.... #.##. ##..# #...# #...# #...#"),
    ('i', "..#.. ..... .##.. ..#.. ..#.. ..#.. .###."),
    ('j', "...#. ..... ..##. ...#. ...#. ...#. ...#. #..#. .##.."),
    ('k', "#.... #.... #..#. #.#.. ##... #.#.. #..#."),
    ('l', ".##.. ..#.. ..#.. ..#.. ..#.. ..#.. .###."),
    ('m', "..... ..... ##.#. #.#.# #.#.# #.#.# #.#.#"),
    ('n', "..... ..... #.##. ##..# #...# #...# #...#"),
    ('o', "..... ..... .###. #...# #...# #...# .###."),
    ('p', "..... ..... ####. #...# #...# #...# ####. #.... #...."),
    ('q', "..... ..... .#### #...# #...# #...# .#### ....# ....#"),
    ('r', "..... ..... #.##. ##..# #.... #.... #...."),
    ('s', "..... ..... .###. #.... .###. ....# ####."),
    ('t', ".#... .#... ###.. .#... .#... .#..# ..##."),
    ('u', "..... ..... #...# #...# #...# #..## .##.#"),
    ('v', "..... ..... #...# #...# #...# .#.#. ..#.."),
    ('w', "..... ..... #...# #...# #.#.# #.#.# .#.#."),
    ('x', "..... ..... #...# .#.#. ..#.. .#.#. #...#"),
    ('y', "..... ..... #...# #...# #...# #...# .#### ....# .###."),
    ('z', "..... ..... ##### ...#. ..#.. .#... #####"),
    ('.', "..... ..... ..... ..... ..... .##.. .##.."),
    (',', "..... ..... ..... ..... ..... .##.. .##.. ..#.. .#..."),
    ('-', "..... ..... ..... .###. ..... ..... ....."),
    ('+', "..... ..#.. ..#.. ##### ..#.. ..#.. ....."),
    ('%', "##... ##..# ...#. ..#.. .#... #..## ...##"),
    (':', "..... .##.. .##.. ..... .##.. .##.. ....."),
    ('(', "...#. ..#.. .#... .#... .#... ..#.. ...#."),
    (')', ".#... ..#.. ...#. ...#. ...#. ..#.. .#..."),
    ('/', "..... ....# ...#. ..#.. .#... #.... ....."),
    ('_', "..... ..... ..... ..... ..... ..... ..... #####"),
    ('=', "..... ..... ##### ..... ##### ..... ....."),
    ('<', "...#. ..#.. .#... #.... .#... ..#.. ...#."),
    ('>', ".#... ..#.. ...#. ....# ...#. ..#.. .#..."),
    ('[', ".###. .#... .#... .#... .#... .#... .###."),
    (']', ".###. ...#. ...#. ...#. ...#. ...#. .###."),
    ('#', ".#.#. .#.#. ##### .#.#. ##### .#.#. .#.#."),
    (' ', "....."),
    // Extras beyond the promised charset, for labels such as "τ = 0.5" or "ε-quality".
    ('?', ".###. #...# ....# ...#. ..#.. ..... ..#.."),
    ('!', "..#.. ..#.. ..#.. ..#.. ..#.. ..... ..#.."),
    ('*', "..... ..#.. #.#.# .###. #.#.# ..#.. ....."),
    ('|', "..#.. ..#.. ..#.. ..#.. ..#.. ..#.. ..#.. ..#.."),
    ('\'', "..#.. ..#.. .#... ..... ..... ..... ....."),
    ('τ', "..... ..... ##### ..#.. ..#.. ..#.. ...##"),
    ('σ', "..... ..... .#### #..#. #...# #...# .###."),
    ('κ', "..... ..... #..#. #.#.. ##... #.#.. #..#."),
    ('ε', "..... ..... .###. #.... .##.. #.... .###."),
];

/// The hollow box drawn for characters the table lacks.
const TOFU: &str = "##### #...# #...# #...# #...# #...# #####";

/// Parses one glyph description into row bit masks (bit 4 = leftmost column).
///
/// Malformed rows (wrong length, other characters) set no bits there; the unit tests check that
/// the shipped table has none.
fn parse(rows: &str) -> [u8; GLYPH_H as usize] {
    let mut out = [0u8; GLYPH_H as usize];
    for (r, row) in rows.split_whitespace().take(GLYPH_H as usize).enumerate() {
        for (c, ch) in row.chars().take(GLYPH_W as usize).enumerate() {
            if ch == '#' {
                out[r] |= 1 << (GLYPH_W as usize - 1 - c);
            }
        }
    }
    out
}

/// The glyph of `c` as row bit masks, or `None` if the font lacks it.
pub fn glyph(c: char) -> Option<[u8; GLYPH_H as usize]> {
    GLYPHS
        .iter()
        .find(|(g, _)| *g == c)
        .map(|(_, rows)| parse(rows))
}

/// Size in pixels of `text` drawn at `scale` (multi-line text splits at `\n`).
pub fn text_size(text: &str, scale: u32) -> (u32, u32) {
    let lines: Vec<&str> = text.split('\n').collect();
    let cols = lines
        .iter()
        .map(|l| l.chars().count() as u32)
        .max()
        .unwrap_or(0);
    // The last column's spacing pixel is not part of the visible extent.
    let w = (cols * ADVANCE).saturating_sub(ADVANCE - GLYPH_W) * scale;
    let h = ((lines.len() as u32 - 1) * LINE_HEIGHT + GLYPH_H) * scale;
    (w, h)
}

/// Which way text runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Left to right.
    Horizontal,
    /// Bottom to top (rotated a quarter turn anticlockwise), as for a y-axis label; the
    /// anchor is then the top-left of the rotated box.
    Up,
}

/// Where the anchor point sits on the text's box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The anchor is the box's top-left corner.
    TopLeft,
    /// The anchor is the middle of the box's top edge.
    TopCentre,
    /// The anchor is the middle of the box's right edge (for y tick labels).
    RightMiddle,
    /// The anchor is the box's centre.
    Centre,
}

/// A text style: pixel scale, colour, direction, anchor.
#[derive(Debug, Clone, Copy)]
pub struct TextStyle {
    /// Screen pixels per font pixel (1 = 5×7 capitals).
    pub scale: u32,
    /// Ink colour.
    pub colour: RGBColor,
    /// Reading direction.
    pub direction: Direction,
    /// Anchor of the position passed to [`draw_text`].
    pub anchor: Anchor,
}

impl TextStyle {
    /// Black horizontal text at `scale`, anchored top-left.
    pub fn new(scale: u32) -> Self {
        TextStyle {
            scale: scale.max(1),
            colour: BLACK,
            direction: Direction::Horizontal,
            anchor: Anchor::TopLeft,
        }
    }

    /// The same style in another colour.
    pub fn colour(mut self, colour: RGBColor) -> Self {
        self.colour = colour;
        self
    }

    /// The same style with another anchor.
    pub fn anchor(mut self, anchor: Anchor) -> Self {
        self.anchor = anchor;
        self
    }

    /// The same style running bottom to top.
    pub fn up(mut self) -> Self {
        self.direction = Direction::Up;
        self
    }
}

/// Top-left screen pixel of the text box, given the anchor, and the box's screen size.
fn placed_box(text: &str, style: &TextStyle, at: (i32, i32)) -> ((i32, i32), (i32, i32)) {
    let (w, h) = text_size(text, style.scale);
    let (w, h) = match style.direction {
        Direction::Horizontal => (w as i32, h as i32),
        Direction::Up => (h as i32, w as i32),
    };
    let origin = match style.anchor {
        Anchor::TopLeft => at,
        Anchor::TopCentre => (at.0 - w / 2, at.1),
        Anchor::RightMiddle => (at.0 - w, at.1 - h / 2),
        Anchor::Centre => (at.0 - w / 2, at.1 - h / 2),
    };
    (origin, (w, h))
}

/// The screen box `(left, top, width, height)` that [`draw_text`] will ink within.
pub fn text_box(text: &str, style: &TextStyle, at: (i32, i32)) -> (i32, i32, i32, i32) {
    let ((x, y), (w, h)) = placed_box(text, style, at);
    (x, y, w, h)
}

/// Fills the `w × h` block of screen pixels whose top-left pixel is `at`, exactly.
///
/// This goes pixel by pixel on purpose: a filled plotters `Rectangle` covers its corners
/// inclusively on the generic rasterizer but half-open (right and bottom edges left out) on the
/// bitmap backend's fast path, so a 1 × 1 square `[(x, y), (x, y)]` draws nothing into a PNG.
/// Pixels outside the area are clipped.
pub fn fill_block<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    (w, h): (i32, i32),
    colour: RGBColor,
) -> Result<(), PlotError> {
    let (aw, ah) = area.dim_in_pixel();
    for y in at.1.max(0)..(at.1 + h).min(ah as i32) {
        for x in at.0.max(0)..(at.0 + w).min(aw as i32) {
            area.draw_pixel((x, y), &colour)
                .map_err(|e| PlotError::Draw(e.to_string()))?;
        }
    }
    Ok(())
}

/// Draws `text` at `at` (interpreted by the style's anchor) onto `area`.
///
/// Pixels falling outside the area are clipped by plotters, so long labels never fail.
pub fn draw_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    at: (i32, i32),
    style: &TextStyle,
) -> Result<(), PlotError> {
    let ((x0, y0), (_, box_h)) = placed_box(text, style, at);
    let s = style.scale as i32;
    for (line_no, line) in text.split('\n').enumerate() {
        for (col, ch) in line.chars().enumerate() {
            let rows = glyph(ch).unwrap_or_else(|| parse(TOFU));
            for (r, bits) in rows.iter().enumerate() {
                for c in 0..GLYPH_W as usize {
                    if bits & (1 << (GLYPH_W as usize - 1 - c)) == 0 {
                        continue;
                    }
                    // Font-pixel coordinates in the unrotated text box.
                    let u = (col as u32 * ADVANCE) as i32 + c as i32;
                    let v = (line_no as u32 * LINE_HEIGHT) as i32 + r as i32;
                    let (px, py) = match style.direction {
                        Direction::Horizontal => (x0 + u * s, y0 + v * s),
                        // Rotating anticlockwise: text x runs up the screen, text y runs right.
                        Direction::Up => (x0 + v * s, y0 + box_h - (u + 1) * s),
                    };
                    fill_block(area, (px, py), (s, s), style.colour)?;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::backend::BitMapBackend;
    use std::collections::HashSet;

    #[test]
    fn table_covers_the_charset_with_well_formed_distinct_glyphs() {
        for c in CHARSET.chars() {
            assert!(glyph(c).is_some(), "missing glyph {c:?}");
        }
        let mut seen = HashSet::new();
        for (c, rows) in GLYPHS {
            let rows_v: Vec<&str> = rows.split_whitespace().collect();
            assert!(
                !rows_v.is_empty() && rows_v.len() <= GLYPH_H as usize,
                "{c:?}: {} rows",
                rows_v.len()
            );
            for r in &rows_v {
                assert!(
                    r.len() == GLYPH_W as usize && r.chars().all(|x| x == '#' || x == '.'),
                    "{c:?}: row {r:?}"
                );
            }
            let g = parse(rows);
            assert!(seen.insert(g), "{c:?} duplicates another glyph");
            assert_eq!(*c == ' ', g.iter().all(|b| *b == 0), "{c:?}: ink");
            // Only descender glyphs (and `_`, `|`) use the two rows under the baseline.
            if g[7] | g[8] != 0 {
                assert!("gjpqy,_|".contains(*c), "{c:?} inks below the baseline");
            }
        }
        assert_eq!(
            GLYPHS.iter().map(|(c, _)| c).collect::<HashSet<_>>().len(),
            GLYPHS.len(),
            "duplicate keys"
        );
    }

    #[test]
    fn text_size_counts_columns_and_lines() {
        assert_eq!(text_size("A", 1), (5, 9));
        assert_eq!(text_size("AB", 2), (22, 18));
        assert_eq!(text_size("AB\nC", 1), (11, 19));
    }

    /// Renders `text` into a white buffer and returns the bounding box of non-white pixels.
    fn ink_box(
        text: &str,
        style: TextStyle,
        at: (i32, i32),
        size: (u32, u32),
    ) -> Option<(i32, i32, i32, i32)> {
        let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
        {
            let area = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            draw_text(&area, text, at, &style).unwrap();
            area.present().unwrap();
        }
        let mut bb: Option<(i32, i32, i32, i32)> = None;
        for y in 0..size.1 as i32 {
            for x in 0..size.0 as i32 {
                let k = ((y as u32 * size.0 + x as u32) * 3) as usize;
                if buf[k..k + 3] != [255, 255, 255] {
                    bb = Some(match bb {
                        None => (x, y, x, y),
                        Some((a, b, c, d)) => (a.min(x), b.min(y), c.max(x), d.max(y)),
                    });
                }
            }
        }
        bb
    }

    #[test]
    fn text_inks_inside_its_box() {
        let style = TextStyle::new(2).colour(RED);
        let (x, y, w, h) = text_box("Hg1", &style, (10, 7));
        let (x0, y0, x1, y1) = ink_box("Hg1", style, (10, 7), (80, 40)).expect("no ink");
        assert!(
            x0 >= x && y0 >= y && x1 < x + w && y1 < y + h,
            "ink {x0},{y0}..{x1},{y1} box {x},{y} {w}x{h}"
        );
        // H spans the cap height from the top, g reaches into the descender rows.
        assert_eq!((x0, y0), (10, 7));
        assert_eq!(y1, 7 + 2 * 9 - 1);
        // Rotated text occupies the transposed box.
        let up = TextStyle::new(1).up();
        let (ux, uy, uw, uh) = text_box("HHHH", &up, (5, 5));
        assert_eq!((uw, uh), (9, 23));
        let (a, b, c, d) = ink_box("HHHH", up, (5, 5), (40, 40)).unwrap();
        assert!(a >= ux && b >= uy && c < ux + uw && d < uy + uh);
        assert!(d - b > c - a, "rotated text should be taller than wide");
    }

    #[test]
    fn fill_block_fills_exactly_its_pixels() {
        let size = (8u32, 6u32);
        let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
        {
            let area = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            fill_block(&area, (2, 1), (1, 1), RED).unwrap();
            fill_block(&area, (4, 2), (3, 2), BLUE).unwrap();
            // Partly and wholly outside: clipped, not an error.
            fill_block(&area, (-1, 5), (2, 4), GREEN).unwrap();
            fill_block(&area, (20, 20), (2, 2), GREEN).unwrap();
            area.present().unwrap();
        }
        let at = |x: u32, y: u32| {
            let k = ((y * size.0 + x) * 3) as usize;
            [buf[k], buf[k + 1], buf[k + 2]]
        };
        let count = |c: [u8; 3]| {
            (0..size.1)
                .flat_map(|y| (0..size.0).map(move |x| (x, y)))
                .filter(|(x, y)| at(*x, *y) == c)
                .count()
        };
        assert_eq!(at(2, 1), [255, 0, 0]);
        assert_eq!(count([255, 0, 0]), 1);
        assert_eq!(count([0, 0, 255]), 6);
        assert_eq!(
            (at(4, 2), at(6, 3), at(7, 3), at(4, 4)),
            ([0, 0, 255], [0, 0, 255], [255; 3], [255; 3])
        );
        assert_eq!((at(0, 5), count([0, 255, 0])), ([0, 255, 0], 1));
    }

    #[test]
    fn unknown_characters_draw_a_box_and_space_draws_nothing() {
        assert!(ink_box("\u{263A}", TextStyle::new(1), (0, 0), (10, 12)).is_some());
        assert!(ink_box("   ", TextStyle::new(1), (0, 0), (30, 12)).is_none());
    }
}
