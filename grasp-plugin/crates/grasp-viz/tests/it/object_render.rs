//! Pictures of the object kinds for `docs/objects.md`, from a tiny z-buffer rasteriser; PNG
//! encoding goes through [`grasp_viz::plot::write_rgb_png`].
//!
//! The normal test run renders into a temporary directory and checks the images; set
//! `S2G_RENDER_DOCS=1` to write `docs/objects/single_arm.png` and `docs/objects/dual_arm.png`:
//!
//! ```text
//! S2G_RENDER_DOCS=1 cargo test -p grasp-viz --release --test it object_render
//! ```

use std::path::{Path, PathBuf};

use grasp_core::io::mesh::TriangleMesh;
use grasp_core::object::*;
use grasp_viz::plot::write_rgb_png;
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;

pub(crate) const TILE: usize = 200;
const COLS: usize = 4;
pub(crate) const BACKGROUND: [u8; 3] = [255, 255, 255];

/// An RGB image with a depth buffer.
pub(crate) struct Canvas {
    pub(crate) w: usize,
    pub(crate) h: usize,
    pub(crate) rgb: Vec<[u8; 3]>,
    depth: Vec<f64>,
}

impl Canvas {
    pub(crate) fn new(w: usize, h: usize) -> Self {
        Canvas {
            w,
            h,
            rgb: vec![BACKGROUND; w * h],
            depth: vec![f64::NEG_INFINITY; w * h],
        }
    }

    /// Splats `points` (2x2 pixels, shaded by their normals) into a tile framed by `frame`.
    fn dots(
        &mut self,
        frame: &TriangleMesh,
        points: &[Point3<f64>],
        normals: &[Vector3<f64>],
        x0: usize,
        y0: usize,
        base: [f64; 3],
    ) {
        let (view, project) = projector(frame, x0, y0);
        let light = Vector3::new(0.6, -0.4, 1.0).normalize();
        for (p, n) in points.iter().zip(normals) {
            let (x, y, z) = project(p);
            let shade = if n.dot(&view) > 0.0 {
                0.35 + 0.65 * n.dot(&light).max(0.0)
            } else {
                0.15
            };
            let colour = base.map(|c| (255.0 * (c * shade).min(1.0)) as u8);
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (px, py) = (x as usize + dx, y as usize + dy);
                if px >= x0 + TILE || py >= y0 + TILE || x < 0.0 || y < 0.0 {
                    continue;
                }
                let k = py * self.w + px;
                if z > self.depth[k] {
                    self.depth[k] = z;
                    self.rgb[k] = colour;
                }
            }
        }
    }

    /// Draws `mesh` into the tile whose top-left corner is `(x0, y0)`: orthographic, flat
    /// Lambert shading, back faces culled.
    pub(crate) fn draw(&mut self, mesh: &TriangleMesh, x0: usize, y0: usize, base: [f64; 3]) {
        let (view, project) = projector(mesh, x0, y0);
        let light = Vector3::new(0.6, -0.4, 1.0).normalize();
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            let Some(n) = (b - a).cross(&(c - a)).try_normalize(0.0) else {
                continue;
            };
            if n.dot(&view) <= 0.0 {
                continue; // back face of a closed mesh
            }
            let shade = 0.3 + 0.7 * n.dot(&light).max(0.0);
            let colour = base.map(|c| (255.0 * (c * shade).min(1.0)) as u8);
            let (p, q, r) = (project(&a), project(&b), project(&c));
            let area = (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0);
            if area.abs() < 1e-12 {
                continue;
            }
            let xmin = p.0.min(q.0).min(r.0).floor().max(x0 as f64) as usize;
            let xmax = p.0.max(q.0).max(r.0).ceil().min((x0 + TILE - 1) as f64) as usize;
            let ymin = p.1.min(q.1).min(r.1).floor().max(y0 as f64) as usize;
            let ymax = p.1.max(q.1).max(r.1).ceil().min((y0 + TILE - 1) as f64) as usize;
            for y in ymin..=ymax {
                for x in xmin..=xmax {
                    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                    let w0 = ((q.0 - px) * (r.1 - py) - (q.1 - py) * (r.0 - px)) / area;
                    let w1 = ((r.0 - px) * (p.1 - py) - (r.1 - py) * (p.0 - px)) / area;
                    let w2 = 1.0 - w0 - w1;
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    let z = w0 * p.2 + w1 * q.2 + w2 * r.2;
                    let k = y * self.w + x;
                    if z > self.depth[k] {
                        self.depth[k] = z;
                        self.rgb[k] = colour;
                    }
                }
            }
        }
    }
}

/// The fixed viewing direction (object to viewer) and a projection to tile pixels + depth
/// that fits `frame`'s bounding box into the tile.
#[allow(clippy::type_complexity)]
fn projector(
    frame: &TriangleMesh,
    x0: usize,
    y0: usize,
) -> (Vector3<f64>, Box<dyn Fn(&Point3<f64>) -> (f64, f64, f64)>) {
    let view = Vector3::new(1.0, -1.4, 0.9).normalize();
    let right = Vector3::z().cross(&view).normalize();
    let up = view.cross(&right);
    let lo = frame
        .vertices
        .iter()
        .fold(frame.vertices[0], |a, v| a.inf(v));
    let hi = frame
        .vertices
        .iter()
        .fold(frame.vertices[0], |a, v| a.sup(v));
    let centre = Point3::from((lo.coords + hi.coords) / 2.0);
    let scale = 0.46 * TILE as f64 / ((hi - lo).norm() / 2.0);
    let project = move |p: &Point3<f64>| {
        let d = p - centre;
        (
            x0 as f64 + TILE as f64 / 2.0 + scale * d.dot(&right),
            y0 as f64 + TILE as f64 / 2.0 - scale * d.dot(&up),
            d.dot(&view),
        )
    };
    (view, Box::new(project))
}

/// Writes the canvas through the crate's PNG writer (plotters' bitmap encoder).
pub(crate) fn write_png(canvas: &Canvas, path: &Path) {
    let rgb: Vec<u8> = canvas.rgb.iter().flatten().copied().collect();
    write_rgb_png(path, (canvas.w as u32, canvas.h as u32), &rgb).unwrap();
}

fn render(specs: &[ObjectSpec], path: &Path) -> Canvas {
    let rows = specs.len().div_ceil(COLS);
    let mut canvas = Canvas::new(COLS * TILE, rows * TILE);
    let palette = [
        [0.55, 0.7, 0.95],
        [0.95, 0.7, 0.5],
        [0.6, 0.85, 0.6],
        [0.9, 0.6, 0.8],
    ];
    for (i, spec) in specs.iter().enumerate() {
        let mesh = spec.mesh().unwrap();
        canvas.draw(
            &mesh,
            (i % COLS) * TILE,
            (i / COLS) * TILE,
            palette[i % palette.len()],
        );
    }
    write_png(&canvas, path);
    canvas
}

pub(crate) fn out_dir() -> PathBuf {
    if std::env::var_os("S2G_RENDER_DOCS").is_some() {
        let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../docs/objects");
        std::fs::create_dir_all(&d).unwrap();
        d
    } else {
        let d = std::env::temp_dir().join(format!("s2g-object-render-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }
}

#[test]
fn render_kind_pictures() {
    let dir = out_dir();
    let mut rng = StdRng::seed_from_u64(2026);
    let single: Vec<_> = SingleArmKind::ALL
        .iter()
        .map(|k| random_single_arm(Some(*k), &mut rng))
        .collect();
    let dual: Vec<_> = DualArmKind::ALL
        .iter()
        .map(|k| random_dual_arm(Some(*k), &mut rng))
        .collect();
    for (name, specs) in [("single_arm", &single), ("dual_arm", &dual)] {
        let path = dir.join(format!("{name}.png"));
        let canvas = render(specs, &path);
        // Every tile shows its object: a reasonable share of non-background pixels.
        for (i, spec) in specs.iter().enumerate() {
            let (x0, y0) = ((i % COLS) * TILE, (i / COLS) * TILE);
            let filled = (y0..y0 + TILE)
                .flat_map(|y| (x0..x0 + TILE).map(move |x| (x, y)))
                .filter(|&(x, y)| canvas.rgb[y * canvas.w + x] != BACKGROUND)
                .count();
            assert!(
                filled > TILE * TILE / 20,
                "{name} tile {i} ({}): {filled} pixels",
                spec.kind()
            );
        }
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"));
    }
}

#[test]
fn render_view_pictures() {
    // A mug, its full cloud, a partial view from a camera on the handle side (+X, low), and
    // the same view with 1.5 mm noise.
    let spec = random_single_arm(Some(SingleArmKind::Mug), &mut StdRng::seed_from_u64(3));
    let mug = Object::from_spec(&spec, DEFAULT_DENSITY).unwrap();
    let mut canvas = Canvas::new(COLS * TILE, TILE);
    let colour = [0.95, 0.7, 0.5];
    canvas.draw(mug.mesh(), 0, 0, colour);
    let mut rng = StdRng::seed_from_u64(1);
    let full = mug
        .sample_surface(&SampleOptions::new(3000), &mut rng)
        .unwrap();
    canvas.dots(
        mug.mesh(),
        full.points(),
        full.normals().unwrap(),
        TILE,
        0,
        colour,
    );
    let cam = [Point3::new(0.5, 0.15, 0.12)];
    let view = mug
        .sample_partial_view(&cam, &SampleOptions::new(3000), &mut rng)
        .unwrap();
    canvas.dots(
        mug.mesh(),
        view.points(),
        view.normals().unwrap(),
        2 * TILE,
        0,
        colour,
    );
    let noisy = mug
        .sample_partial_view(&cam, &SampleOptions::new(3000).with_noise(0.0015), &mut rng)
        .unwrap();
    canvas.dots(
        mug.mesh(),
        noisy.points(),
        noisy.normals().unwrap(),
        3 * TILE,
        0,
        colour,
    );
    let path = out_dir().join("mug_views.png");
    write_png(&canvas, &path);
    // The partial view sees the camera side only: its points are, on average, nearer the camera.
    let mean_x = |c: &grasp_core::scene::PointCloud| {
        c.points().iter().map(|p| p.x).sum::<f64>() / c.len() as f64
    };
    assert!(
        mean_x(&view) > mean_x(&full) + 0.005,
        "{} vs {}",
        mean_x(&view),
        mean_x(&full)
    );
}
