//! The contact sheet of the training shape families for `docs/objects.md`: one row per family
//! (`TrainingFamily::ALL` order), 8 random single-arm instances each (seeds 0-7), rendered
//! with the rasteriser of [`super::object_render`] at 200 px per tile and box-filtered to
//! 100 px. Set `S2G_RENDER_DOCS=1` to write `docs/objects/families.png`:
//!
//! ```text
//! S2G_RENDER_DOCS=1 cargo test -p grasp-viz --release --test it object_families_render
//! ```

use grasp_core::object::TrainingFamily;
use grasp_core::object::random::{Scale, random_family};
use grasp_viz::plot::write_rgb_png;
use rand::SeedableRng;
use rand::rngs::StdRng;

use super::object_render::{BACKGROUND, Canvas, TILE, out_dir};

/// Instances per family (columns of the sheet).
const PER_FAMILY: usize = 8;

/// Averages `factor` x `factor` pixel blocks.
fn downsample(c: &Canvas, factor: usize) -> (usize, usize, Vec<u8>) {
    let (w, h) = (c.w / factor, c.h / factor);
    let mut out = Vec::with_capacity(3 * w * h);
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            for dy in 0..factor {
                for dx in 0..factor {
                    let p = c.rgb[(y * factor + dy) * c.w + x * factor + dx];
                    for k in 0..3 {
                        sum[k] += p[k] as u32;
                    }
                }
            }
            out.extend(sum.map(|s| (s / (factor * factor) as u32) as u8));
        }
    }
    (w, h, out)
}

#[test]
fn render_family_contact_sheet() {
    let palette = [
        [0.55, 0.7, 0.95],
        [0.95, 0.7, 0.5],
        [0.6, 0.85, 0.6],
        [0.9, 0.6, 0.8],
    ];
    let rows = TrainingFamily::ALL.len();
    let mut canvas = Canvas::new(PER_FAMILY * TILE, rows * TILE);
    for (row, family) in TrainingFamily::ALL.iter().enumerate() {
        for col in 0..PER_FAMILY {
            let spec = random_family(
                *family,
                Scale::SingleArm,
                &mut StdRng::seed_from_u64(col as u64),
            );
            let mesh = spec.mesh().unwrap();
            canvas.draw(&mesh, col * TILE, row * TILE, palette[row % palette.len()]);
            // Every tile shows its object (rods are thin: a low bar).
            let filled = (row * TILE..(row + 1) * TILE)
                .flat_map(|y| (col * TILE..(col + 1) * TILE).map(move |x| (x, y)))
                .filter(|&(x, y)| canvas.rgb[y * canvas.w + x] != BACKGROUND)
                .count();
            assert!(
                filled > 100,
                "{} seed {col}: {filled} pixels",
                family.name()
            );
        }
    }
    let (w, h, rgb) = downsample(&canvas, 2);
    let path = out_dir().join("families.png");
    write_rgb_png(&path, (w as u32, h as u32), &rgb).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"));
}
