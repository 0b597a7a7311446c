//! Pictures of the object kinds for `docs/objects.md`, from a tiny z-buffer rasteriser and a
//! dependency-free PNG writer.
//!
//! The normal test run renders into a temporary directory and checks the images; set
//! `S2G_RENDER_DOCS=1` to write `docs/objects/single_arm.png` and `docs/objects/dual_arm.png`:
//!
//! ```text
//! S2G_RENDER_DOCS=1 cargo test -p grasp-plugin --release --test object_render
//! ```

use std::path::{Path, PathBuf};

use grasp_plugin::object::*;
use grasp_plugin::scene::mesh_io::TriangleMesh;
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;

const TILE: usize = 200;
const COLS: usize = 4;
const BACKGROUND: [u8; 3] = [255, 255, 255];

/// An RGB image with a depth buffer.
struct Canvas {
    w: usize,
    h: usize,
    rgb: Vec<[u8; 3]>,
    depth: Vec<f64>,
}

impl Canvas {
    fn new(w: usize, h: usize) -> Self {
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
    fn draw(&mut self, mesh: &TriangleMesh, x0: usize, y0: usize, base: [f64; 3]) {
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

/// CRC-32 (IEEE, reflected), as PNG chunks need.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

fn adler32(bytes: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for &x in bytes {
        a = (a + u32::from(x)) % 65521;
        b = (b + a) % 65521;
    }
    (b << 16) | a
}

/// LSB-first bit writer for deflate.
#[derive(Default)]
struct Bits {
    out: Vec<u8>,
    acc: u64,
    n: u32,
}

impl Bits {
    /// Writes `len` bits of `value`, least significant first (extra bits, header fields).
    fn put(&mut self, value: u32, len: u32) {
        self.acc |= u64::from(value) << self.n;
        self.n += len;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    /// Writes a Huffman code, most significant bit first (as deflate requires).
    fn code(&mut self, code: u32, len: u32) {
        let mut rev = 0;
        for i in 0..len {
            rev |= ((code >> i) & 1) << (len - 1 - i);
        }
        self.put(rev, len);
    }

    fn literal(&mut self, v: u32) {
        match v {
            0..=143 => self.code(0x30 + v, 8),
            144..=255 => self.code(0x190 + v - 144, 9),
            256..=279 => self.code(v - 256, 7),
            _ => self.code(0xC0 + v - 280, 8),
        }
    }

    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

/// Deflate with the fixed Huffman code and distance-1 run matches only: enough for images
/// whose rows are mostly repeats after PNG's `Up` filter.
fn deflate_runs(data: &[u8]) -> Vec<u8> {
    const BASE: [u32; 29] = [
        3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115,
        131, 163, 195, 227, 258,
    ];
    const EXTRA: [u32; 29] = [
        0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
    ];
    let mut bits = Bits::default();
    bits.put(1, 1); // final block
    bits.put(1, 2); // fixed Huffman codes
    let mut i = 0;
    while i < data.len() {
        let mut run = 0;
        if i > 0 {
            while i + run < data.len() && run < 258 && data[i + run] == data[i - 1] {
                run += 1;
            }
        }
        if run >= 3 {
            let k = BASE.iter().rposition(|&b| b as usize <= run).unwrap_or(0);
            bits.literal(257 + k as u32);
            bits.put(run as u32 - BASE[k], EXTRA[k]);
            bits.code(0, 5); // distance code 0: distance 1
            i += run;
        } else {
            bits.literal(u32::from(data[i]));
            i += 1;
        }
    }
    bits.literal(256);
    bits.finish()
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    out.extend_from_slice(&body);
    out.extend_from_slice(&crc32(&body).to_be_bytes());
}

fn write_png(canvas: &Canvas, path: &Path) {
    let mut raw = Vec::with_capacity(canvas.h * (1 + 3 * canvas.w));
    for y in 0..canvas.h {
        raw.push(2); // filter type Up
        for x in 0..canvas.w {
            let px = canvas.rgb[y * canvas.w + x];
            let above = if y > 0 {
                canvas.rgb[(y - 1) * canvas.w + x]
            } else {
                [0; 3]
            };
            for c in 0..3 {
                raw.push(px[c].wrapping_sub(above[c]));
            }
        }
    }
    let mut z = vec![0x78, 0x01];
    z.extend(deflate_runs(&raw));
    z.extend_from_slice(&adler32(&raw).to_be_bytes());
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&(canvas.w as u32).to_be_bytes());
    ihdr.extend_from_slice(&(canvas.h as u32).to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit RGB, deflate, no interlace
    chunk(&mut png, b"IHDR", &ihdr);
    chunk(&mut png, b"IDAT", &z);
    chunk(&mut png, b"IEND", &[]);
    std::fs::write(path, png).unwrap();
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

fn out_dir() -> PathBuf {
    if std::env::var_os("S2G_RENDER_DOCS").is_some() {
        let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/objects");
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
    let mean_x = |c: &grasp_plugin::scene::PointCloud| {
        c.points().iter().map(|p| p.x).sum::<f64>() / c.len() as f64
    };
    assert!(
        mean_x(&view) > mean_x(&full) + 0.005,
        "{} vs {}",
        mean_x(&view),
        mean_x(&full)
    );
}

#[test]
fn deflate_stream_is_decodable_by_hand() {
    // Check the encoder against a tiny reference: "aaaaa" = literal 'a' + match(4, 1) + EOB.
    let out = deflate_runs(b"aaaaa");
    // Bits: 1 (final), 10 (fixed, LSB first), 'a' = 0x30 + 0x61 = 0x91 (8 bits), length 4 =
    // code 258 = 0000010 (7 bits), distance 00000, end 0000000.
    let mut expect = Bits::default();
    expect.put(1, 1);
    expect.put(1, 2);
    expect.code(0x91, 8);
    expect.code(2, 7);
    expect.code(0, 5);
    expect.code(0, 7);
    assert_eq!(out, expect.finish());
    assert_eq!(crc32(b"IEND"), 0xAE42_6082);
    assert_eq!(adler32(b"Wikipedia"), 0x11E6_0398);
}
