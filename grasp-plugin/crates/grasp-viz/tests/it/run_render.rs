//! `steer2grasp render`'s library path end to end: a plain run on `single_arm_shelf`, its JSON
//! record written and read back, drawn with `render::run`, and the PNG decoded (by the small
//! decoder below: the crate has no PNG reader) and checked pixel by pixel against the layout.
//! Also the error paths: missing file, malformed JSON, another schema, unknown scene.

use std::path::{Path, PathBuf};

use grasp_steer::{
    Arm, GraspRecord, Method, RunOutput, Steer2Grasp, SteerConfig, Summary, load_scene,
};
use grasp_viz::render::run::{RunPicture, RunRenderError, RunRenderOptions, load_run};
use grasp_viz::render::{ARM_COLOUR, Verdict, View};
use nalgebra::{Matrix4, Point3};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("s2g-run-render-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_plain_run_on_the_shelf_renders_to_a_decodable_png() {
    let dir = temp_dir("e2e");
    let scene = load_scene("single_arm_shelf").unwrap();
    let run = Steer2Grasp::single(scene.clone())
        .config(SteerConfig {
            n: 4,
            ..SteerConfig::single_arm()
        })
        .method(Method::Plain)
        .run(0)
        .unwrap();
    assert_eq!(run.grasps.len(), 4);
    let record = dir.join("run.json");
    run.write(&record, false).unwrap();

    // The record's scene name is re-loaded (the alias resolves to its target's name).
    let picture = RunPicture::load(&record, None).unwrap();
    assert_eq!(picture.run(), &load_run(&record).unwrap());
    let out = dir.join("scene.png");
    let options = RunRenderOptions {
        size: (800, 640),
        ..RunRenderOptions::default()
    };
    let summary = picture.save(&out, &options).unwrap();
    assert_eq!(summary.grasps.iter().sum::<usize>(), 4, "{summary:?}");
    assert_eq!(summary.arms, 1, "{:?}", summary.warnings);
    assert!(summary.cloud_points >= 100, "{summary:?}");
    assert!(
        summary.report.warnings.is_empty(),
        "{:?}",
        summary.report.warnings
    );
    // Written atomically: nothing but the record and the picture in the folder.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["run.json", "scene.png"]);

    let (w, h, rgb) = decode_png(&std::fs::read(&out).unwrap()).expect("the PNG decodes");
    assert_eq!((w, h), options.size);
    // The file holds exactly the renderer's buffer.
    let (direct, _) = picture.render_rgb(&options).unwrap();
    assert!(
        rgb == direct,
        "decoded pixels differ from the rendered buffer"
    );

    let (render, _) = picture.scene_render(&options);
    let layout = render.layout(options.size).unwrap();
    assert_eq!(layout.iter().map(|p| p.view).collect::<Vec<_>>(), View::ALL);
    let pixel = |x: i32, y: i32| {
        let k = 3 * (y as usize * w as usize + x as usize);
        [rgb[k], rgb[k + 1], rgb[k + 2]]
    };
    let white = [255u8; 3];
    // Every grasp's gripper leaves its verdict's hue around the gripper's palm in the iso view
    // (its first panel); count pixels near each palm that carry some verdict colour.
    let iso = &layout[0];
    let verdict_hue = |p: [u8; 3]| Verdict::ALL.iter().any(|v| close_hue(p, v.colour()));
    for (i, g) in run.grasps.iter().enumerate() {
        let pose = Matrix4::from_fn(|r, c| g.poses[0][r][c]);
        let palm = pose.transform_point(&Point3::new(0.0, 0.0, 0.0267));
        let (x, y) = iso.to_pixel(&palm);
        let hits = (-8..=8)
            .flat_map(|dy| (-8..=8).map(move |dx| (x + dx, y + dy)))
            .filter(|&(px, py)| verdict_hue(pixel(px, py)))
            .count();
        assert!(
            hits > 0,
            "grasp {i}: no verdict colour around its palm at ({x}, {y}) in the iso view"
        );
    }
    // The arm is drawn: arm-coloured pixels in every panel, and the shelf and floor make every
    // panel far from blank.
    for proj in &layout {
        let (l, t, pw, ph) = proj.panel;
        let (mut arm, mut ink) = (0, 0);
        for y in t..t + ph {
            for x in l..l + pw {
                let p = pixel(x, y);
                arm += close_hue(p, ARM_COLOUR) as usize;
                ink += (p != white) as usize;
            }
        }
        assert!(arm > 50, "{:?}: {arm} arm pixels", proj.view);
        assert!(
            ink > (pw * ph) as usize / 10,
            "{:?}: {ink} non-white pixels",
            proj.view
        );
    }
    // The legend strip under the panels carries the verdict swatches.
    let legend_top = layout.iter().map(|p| p.panel.1 + p.panel.3).max().unwrap();
    let feasible = Verdict::Feasible.colour();
    let swatch = (legend_top..h as i32)
        .flat_map(|y| (0..w as i32).map(move |x| (x, y)))
        .filter(|&(x, y)| pixel(x, y) == [feasible.0, feasible.1, feasible.2])
        .count();
    assert!(swatch > 20, "{swatch}");

    // Fewer views: one panel fills the picture.
    let top_only = RunRenderOptions {
        views: vec![View::Top],
        arms: 0,
        cloud: false,
        ..options.clone()
    };
    let (render, _) = picture.scene_render(&top_only);
    let layout = render.layout(top_only.size).unwrap();
    assert_eq!(layout.len(), 1);
    assert_eq!(layout[0].panel.2, 800);
    std::fs::remove_dir_all(&dir).ok();
}

/// Hue in degrees and saturation (HSV) of a colour.
fn hue_sat(p: [u8; 3]) -> (f64, f64) {
    let (r, g, b) = (p[0] as f64, p[1] as f64, p[2] as f64);
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    let d = max - min;
    if d <= 0.0 {
        return (0.0, 0.0);
    }
    let h = if max == r {
        60.0 * ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / d + 2.0)
    } else {
        60.0 * ((r - g) / d + 4.0)
    };
    (h, d / max)
}

/// Whether `p` is `c` shaded darker or lighter (same hue within 10°, some saturation); blends
/// with the obstacles' faint blue-grey keep the hue of strong colours nearly unchanged.
fn close_hue(p: [u8; 3], c: grasp_viz::render::RGBColor) -> bool {
    let ((hp, sp), (hc, _)) = (hue_sat(p), hue_sat([c.0, c.1, c.2]));
    let dh = (hp - hc).abs().min(360.0 - (hp - hc).abs());
    sp >= 0.2 && dh <= 10.0
}

#[test]
fn bad_records_are_clear_errors() {
    let dir = temp_dir("bad");
    let missing = dir.join("nope.json");
    let e = RunPicture::load(&missing, None).unwrap_err();
    assert!(
        matches!(e, RunRenderError::Read { .. }) && e.to_string().contains("nope.json"),
        "{e}"
    );

    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let e = RunPicture::load(&write("broken.json", "{\"schema\": "), None).unwrap_err();
    assert!(
        matches!(e, RunRenderError::Parse { .. }) && e.to_string().contains("broken.json"),
        "{e}"
    );
    let e = RunPicture::load(
        &write("other.json", r#"{"schema": "steer2grasp/eval-v1"}"#),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, RunRenderError::Schema { .. }) && e.to_string().contains("`schema`"),
        "{e}"
    );

    // A valid record whose scene is unknown, or whose pose is not rigid.
    let scene = load_scene("single_arm_shelf").unwrap();
    let run = Steer2Grasp::single(scene)
        .config(SteerConfig {
            n: 2,
            ..SteerConfig::single_arm()
        })
        .method(Method::Plain)
        .run(1)
        .unwrap();
    let mut unknown = run.clone();
    unknown.scene.name = "no_such_scene".into();
    let p = dir.join("unknown.json");
    unknown.write(&p, false).unwrap();
    let e = RunPicture::load(&p, None).unwrap_err();
    assert!(
        matches!(e, RunRenderError::Scene { .. })
            && e.to_string().contains("no_such_scene")
            && e.to_string().contains("scene.name"),
        "{e}"
    );
    // ...which --scene overrides.
    assert!(RunPicture::load(&p, Some("single_arm_shelf")).is_ok());
    let mut moved = run.clone();
    moved.scene.name = dir.join("gone/scene.toml").display().to_string();
    let p = dir.join("moved.json");
    moved.write(&p, false).unwrap();
    let e = RunPicture::load(&p, None).unwrap_err();
    assert!(e.to_string().contains("gone/scene.toml"), "{e}");
    let mut skewed = run.clone();
    skewed.grasps[1].poses[0][0][0] = 3.0;
    let p = dir.join("skewed.json");
    skewed.write(&p, false).unwrap();
    let e = RunPicture::load(&p, None).unwrap_err();
    assert!(e.to_string().contains("grasps[1].poses[0]"), "{e}");
    // Too small a picture is an error, and no file is left behind.
    let picture = RunPicture::load(&dir.join("unknown.json"), Some("single_arm_shelf")).unwrap();
    let out = dir.join("small.png");
    let e = picture
        .save(
            &out,
            &RunRenderOptions {
                size: (100, 100),
                ..RunRenderOptions::default()
            },
        )
        .unwrap_err();
    assert!(e.to_string().contains("too small"), "{e}");
    assert!(!out.exists());
    // An output folder that does not exist.
    let e = picture
        .save(
            Path::new(&dir.join("no/such/dir/x.png")),
            &RunRenderOptions {
                size: (300, 300),
                ..RunRenderOptions::default()
            },
        )
        .unwrap_err();
    assert!(matches!(e, RunRenderError::Write { .. }), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A one-grasp record built by hand: the grasp at `x = grasp_x`, the robot base at `x = base_x`.
fn far_record(grasp_x: f64, base_x: f64) -> RunOutput {
    use grasp_steer::output::{Diagnostics, RewardRecord, RobotInfo, SceneInfo, VerdictRecord};
    let mut pose = [[0.0; 4]; 4];
    for (i, row) in pose.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let mut base = pose;
    pose[0][3] = grasp_x;
    base[0][3] = base_x;
    let grasps = vec![GraspRecord {
        rank: 1,
        poses: vec![pose],
        joints: Vec::new(),
        reward: RewardRecord {
            total: 0.0,
            arms: Vec::new(),
            inter: None,
            extra: Default::default(),
        },
        verdicts: VerdictRecord {
            reachable: false,
            collision_free_env: true,
            collision_free_self: true,
            collision_free_object: true,
            collision_free_inter: None,
            feasible: false,
            arms: Vec::new(),
        },
        quality: None,
    }];
    RunOutput {
        schema: grasp_steer::SCHEMA.into(),
        scene: SceneInfo {
            name: "single_arm_shelf".into(),
            robots: vec![RobotInfo {
                name: "arm".into(),
                model: "panda".into(),
                base,
                judges: None,
            }],
        },
        arm: Arm::Single,
        method: Method::Plain,
        prior: "shipped".into(),
        config: SteerConfig::single_arm(),
        requested: 1,
        sampled: 1,
        summary: Summary::of(&grasps),
        grasps,
        diagnostics: Diagnostics {
            steps: Vec::new(),
            resample_events: 0,
            unique_founders: 0,
            log_normalizer: 0.0,
            refine: None,
        },
        warnings: Vec::new(),
        timing: None,
    }
}

/// A grasp translated by 1e300 m made `render` run for minutes, one at 1e9 m took 17 GB: such
/// records are refused at load, naming the field and the limit.
#[test]
fn records_with_far_poses_are_refused_naming_the_field_and_the_limit() {
    let dir = temp_dir("far");
    let p = dir.join("far.json");
    // A sane record of the same shape loads.
    far_record(0.5, 0.0).write(&p, false).unwrap();
    RunPicture::load(&p, None).unwrap();
    for far in [1e300, 1e9, 2000.0] {
        far_record(far, 0.0).write(&p, false).unwrap();
        let e = RunPicture::load(&p, None).unwrap_err();
        let text = e.to_string();
        assert!(
            matches!(&e, RunRenderError::Field { field, .. } if field == "grasps[0].poses[0]"),
            "{text}"
        );
        assert!(
            text.contains("far.json") && text.contains("1000 m"),
            "{text}"
        );
    }
    far_record(0.5, -5e8).write(&p, false).unwrap();
    let e = RunPicture::load(&p, None).unwrap_err();
    assert!(
        matches!(&e, RunRenderError::Field { field, .. } if field == "scene.robots[0].base"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------------------------------------
// A minimal PNG reader for the test: 8-bit RGB, non-interlaced (what the renderer writes),
// zlib/DEFLATE with stored, fixed and dynamic Huffman blocks, all five row filters, and the
// chunk CRCs and zlib Adler-32 checked.

/// Decodes a PNG into `(width, height, rgb)`, or says why not.
fn decode_png(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    if !bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        return Err("no PNG signature".into());
    }
    let mut at = 8;
    let (mut w, mut h) = (0u32, 0u32);
    let mut idat = Vec::new();
    let be32 = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    loop {
        let head = bytes.get(at..at + 8).ok_or("truncated chunk")?;
        let len = be32(head) as usize;
        let kind = &head[4..8];
        let data = bytes.get(at + 8..at + 8 + len).ok_or("truncated data")?;
        let crc = be32(
            bytes
                .get(at + 8 + len..at + 12 + len)
                .ok_or("truncated crc")?,
        );
        if crc32(&bytes[at + 4..at + 8 + len]) != crc {
            return Err(format!("bad CRC in {}", String::from_utf8_lossy(kind)));
        }
        match kind {
            b"IHDR" => {
                w = be32(&data[0..4]);
                h = be32(&data[4..8]);
                if data[8] != 8 || data[9] != 2 || data[12] != 0 {
                    return Err(format!(
                        "unsupported depth {} colour type {} interlace {}",
                        data[8], data[9], data[12]
                    ));
                }
            }
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => break,
            _ => {}
        }
        at += 12 + len;
    }
    let raw = inflate_zlib(&idat)?;
    let stride = 3 * w as usize;
    if raw.len() != h as usize * (stride + 1) {
        return Err(format!("{} bytes of image data for {w}x{h}", raw.len()));
    }
    let mut out = vec![0u8; h as usize * stride];
    for y in 0..h as usize {
        let filter = raw[y * (stride + 1)];
        let line = &raw[y * (stride + 1) + 1..(y + 1) * (stride + 1)];
        for x in 0..stride {
            let a = if x >= 3 {
                out[y * stride + x - 3] as i32
            } else {
                0
            };
            let b = if y > 0 {
                out[(y - 1) * stride + x] as i32
            } else {
                0
            };
            let c = if x >= 3 && y > 0 {
                out[(y - 1) * stride + x - 3] as i32
            } else {
                0
            };
            let predictor = match filter {
                0 => 0,
                1 => a,
                2 => b,
                3 => (a + b) / 2,
                4 => {
                    let p = a + b - c;
                    let (pa, pb, pc) = ((p - a).abs(), (p - b).abs(), (p - c).abs());
                    if pa <= pb && pa <= pc {
                        a
                    } else if pb <= pc {
                        b
                    } else {
                        c
                    }
                }
                f => return Err(format!("bad filter {f}")),
            };
            out[y * stride + x] = (line[x] as i32 + predictor) as u8;
        }
    }
    Ok((w, h, out))
}

fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    bit: u32,
}

impl Bits<'_> {
    fn get(&mut self, n: u32) -> Result<u32, String> {
        let mut v = 0;
        for i in 0..n {
            let byte = *self.data.get(self.pos).ok_or("deflate stream ends early")?;
            v |= (((byte >> self.bit) & 1) as u32) << i;
            self.bit += 1;
            if self.bit == 8 {
                self.bit = 0;
                self.pos += 1;
            }
        }
        Ok(v)
    }
}

/// A canonical Huffman code: symbol counts per length and symbols by code.
struct Huffman {
    counts: [u16; 16],
    symbols: Vec<u16>,
}

impl Huffman {
    fn new(lengths: &[u8]) -> Huffman {
        let mut counts = [0u16; 16];
        for &l in lengths {
            counts[l as usize] += 1;
        }
        counts[0] = 0;
        let mut offs = [0u16; 16];
        for l in 1..16 {
            offs[l] = offs[l - 1] + counts[l - 1];
        }
        let mut symbols = vec![0u16; lengths.len()];
        for (s, &l) in lengths.iter().enumerate() {
            if l != 0 {
                symbols[offs[l as usize] as usize] = s as u16;
                offs[l as usize] += 1;
            }
        }
        Huffman { counts, symbols }
    }

    fn decode(&self, bits: &mut Bits) -> Result<u16, String> {
        let (mut code, mut first, mut index) = (0i32, 0i32, 0i32);
        for len in 1..16 {
            code |= bits.get(1)? as i32;
            let count = self.counts[len] as i32;
            if code - count < first {
                return Ok(self.symbols[(index + (code - first)) as usize]);
            }
            index += count;
            first += count;
            first <<= 1;
            code <<= 1;
        }
        Err("bad Huffman code".into())
    }
}

fn inflate_zlib(data: &[u8]) -> Result<Vec<u8>, String> {
    if data.len() < 6
        || data[0] & 0x0f != 8
        || !((data[0] as u16) << 8 | data[1] as u16).is_multiple_of(31)
    {
        return Err("bad zlib header".into());
    }
    let mut bits = Bits {
        data: &data[2..],
        pos: 0,
        bit: 0,
    };
    let mut out = Vec::new();
    const LEN_BASE: [u16; 29] = [
        3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115,
        131, 163, 195, 227, 258,
    ];
    const LEN_EXTRA: [u8; 29] = [
        0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
    ];
    const DIST_BASE: [u16; 30] = [
        1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
        2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
    ];
    const DIST_EXTRA: [u8; 30] = [
        0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12,
        13, 13,
    ];
    loop {
        let last = bits.get(1)?;
        match bits.get(2)? {
            0 => {
                if bits.bit != 0 {
                    bits.bit = 0;
                    bits.pos += 1;
                }
                let d = bits.data;
                let p = bits.pos;
                let len = *d.get(p).ok_or("short")? as usize
                    | (*d.get(p + 1).ok_or("short")? as usize) << 8;
                out.extend_from_slice(d.get(p + 4..p + 4 + len).ok_or("stored block ends early")?);
                bits.pos = p + 4 + len;
            }
            kind @ (1 | 2) => {
                let (lit, dist) = if kind == 1 {
                    let mut l = [8u8; 288];
                    l[144..256].fill(9);
                    l[256..280].fill(7);
                    (Huffman::new(&l), Huffman::new(&[5u8; 30]))
                } else {
                    let hlit = bits.get(5)? as usize + 257;
                    let hdist = bits.get(5)? as usize + 1;
                    let hclen = bits.get(4)? as usize + 4;
                    const ORDER: [usize; 19] = [
                        16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15,
                    ];
                    let mut cl = [0u8; 19];
                    for &o in ORDER.iter().take(hclen) {
                        cl[o] = bits.get(3)? as u8;
                    }
                    let clh = Huffman::new(&cl);
                    let mut lengths = Vec::with_capacity(hlit + hdist);
                    while lengths.len() < hlit + hdist {
                        match clh.decode(&mut bits)? {
                            s @ 0..=15 => lengths.push(s as u8),
                            16 => {
                                let prev = *lengths.last().ok_or("repeat with no length")?;
                                for _ in 0..3 + bits.get(2)? {
                                    lengths.push(prev);
                                }
                            }
                            17 => lengths.extend(std::iter::repeat_n(0, 3 + bits.get(3)? as usize)),
                            _ => lengths.extend(std::iter::repeat_n(0, 11 + bits.get(7)? as usize)),
                        }
                    }
                    (
                        Huffman::new(&lengths[..hlit]),
                        Huffman::new(&lengths[hlit..]),
                    )
                };
                loop {
                    let s = lit.decode(&mut bits)? as usize;
                    if s < 256 {
                        out.push(s as u8);
                    } else if s == 256 {
                        break;
                    } else {
                        let k = s - 257;
                        let len = *LEN_BASE.get(k).ok_or("bad length code")? as usize
                            + bits.get(LEN_EXTRA[k] as u32)? as usize;
                        let dk = dist.decode(&mut bits)? as usize;
                        let d = *DIST_BASE.get(dk).ok_or("bad distance code")? as usize
                            + bits.get(DIST_EXTRA[dk] as u32)? as usize;
                        if d > out.len() {
                            return Err("distance beyond the output".into());
                        }
                        for _ in 0..len {
                            out.push(out[out.len() - d]);
                        }
                    }
                }
            }
            _ => return Err("bad block type".into()),
        }
        if last == 1 {
            break;
        }
    }
    // Adler-32 after the (byte-aligned) end of the stream.
    let end = bits.pos + (bits.bit != 0) as usize;
    let tail = bits.data.get(end..end + 4).ok_or("no Adler-32")?;
    let (mut a, mut b) = (1u32, 0u32);
    for &x in &out {
        a = (a + x as u32) % 65521;
        b = (b + a) % 65521;
    }
    if (b << 16 | a) != u32::from_be_bytes([tail[0], tail[1], tail[2], tail[3]]) {
        return Err("Adler-32 mismatch".into());
    }
    Ok(out)
}
