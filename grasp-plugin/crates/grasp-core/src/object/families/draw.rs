//! Seeded random instances of the training families, and the training draws over every family
//! (the 12 original kinds included) at single-arm and dual-arm scale.
//!
//! [`random_family`] draws one family at a scale. Single-arm sizes are the ranges of
//! [`TrainingFamily::single_arm_extent`] (largest bounding-box edge, all within 2-30 cm); at
//! dual-arm scale a single-arm draw is scaled uniformly so that its largest edge is uniform in
//! 30-100 cm (plates then get a fresh 1-3 cm thickness). [`random_training_single`] and
//! [`random_training_dual`] pick a family uniformly — the original kinds through
//! `random_single_arm` / `random_dual_arm`, which stay unchanged — so the new families are 2/3
//! (single) and 8/15 (dual) of the draws. The draw order is fixed: the same RNG state gives
//! the same object.
//!
//! Part of the training-object library of the Sec. III priors; depends on the rest of
//! [`crate::object`] and rand.

use std::f64::consts::{PI, TAU};

use rand::{Rng, RngExt};

use super::blob::BLOB_TERMS;
use super::outlines::{self, Outline, centred, fit_largest};
use super::{
    BlobParams, ContainerParams, ExtrusionParams, HandledParams, RevolutionParams,
    SuperquadricParams,
};
use crate::object::kinds::{CylinderParams, ObjectSpec};
use crate::object::random::{DualArmKind, SingleArmKind, random_dual_arm, random_single_arm};

/// Range of the largest bounding-box edge of dual-arm draws of the new families, metres.
pub const DUAL_ARM_FAMILY_EXTENT: (f64, f64) = (0.30, 1.00);

/// The new shape families (issue 27). Each maps to one [`ObjectSpec`] kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrainingFamily {
    /// `superquadric`, exponents 0.2-3 (convex when both <= 2).
    Superquadric,
    /// `blob`: a sphere displaced by random harmonics of degrees 1-3.
    Blob,
    /// `extrusion` of a random star-shaped polygon, optional draft.
    StarExtrusion,
    /// `extrusion` of a T, L, U or cross outline.
    BarExtrusion,
    /// `revolution` of a random smooth monotone-in-z profile (vases, pegs, spools).
    Revolution,
    /// `revolution`: a stem under a disc (off-centre COM).
    Knob,
    /// `revolution`: thick handle, thin shaft (off-centre COM).
    Screwdriver,
    /// `revolution`: a bottle with a broad, heavy base (off-centre COM).
    WeightedBottle,
    /// `container`: hollow, with a rim lip and an optional foot.
    Container,
    /// `handled`: a body with one or two handle shells.
    Handled,
    /// `extrusion` of a (rounded) rectangle 3-10 mm thick.
    Plate,
    /// `cylinder` 5-15 mm in diameter (hexagonal, octagonal or round).
    Rod,
    /// `extrusion` of a hammer outline (off-centre COM).
    Hammer,
    /// `extrusion` of a spatula outline (off-centre COM).
    Spatula,
}

impl TrainingFamily {
    /// Every new family, in the order the training draws index them.
    pub const ALL: [TrainingFamily; 14] = [
        TrainingFamily::Superquadric,
        TrainingFamily::Blob,
        TrainingFamily::StarExtrusion,
        TrainingFamily::BarExtrusion,
        TrainingFamily::Revolution,
        TrainingFamily::Knob,
        TrainingFamily::Screwdriver,
        TrainingFamily::WeightedBottle,
        TrainingFamily::Container,
        TrainingFamily::Handled,
        TrainingFamily::Plate,
        TrainingFamily::Rod,
        TrainingFamily::Hammer,
        TrainingFamily::Spatula,
    ];

    /// The families that also make sense at dual-arm scale (30-100 cm).
    pub const DUAL_ARM: [TrainingFamily; 8] = [
        TrainingFamily::Superquadric,
        TrainingFamily::Blob,
        TrainingFamily::StarExtrusion,
        TrainingFamily::BarExtrusion,
        TrainingFamily::Revolution,
        TrainingFamily::Container,
        TrainingFamily::Handled,
        TrainingFamily::Plate,
    ];

    /// A short snake-case name, e.g. `"star_extrusion"`.
    pub fn name(&self) -> &'static str {
        match self {
            TrainingFamily::Superquadric => "superquadric",
            TrainingFamily::Blob => "blob",
            TrainingFamily::StarExtrusion => "star_extrusion",
            TrainingFamily::BarExtrusion => "bar_extrusion",
            TrainingFamily::Revolution => "revolution",
            TrainingFamily::Knob => "knob",
            TrainingFamily::Screwdriver => "screwdriver",
            TrainingFamily::WeightedBottle => "weighted_bottle",
            TrainingFamily::Container => "container",
            TrainingFamily::Handled => "handled",
            TrainingFamily::Plate => "plate",
            TrainingFamily::Rod => "rod",
            TrainingFamily::Hammer => "hammer",
            TrainingFamily::Spatula => "spatula",
        }
    }

    /// Range of the largest bounding-box edge of single-arm draws, metres (the tests check
    /// every draw lies in it).
    pub fn single_arm_extent(&self) -> (f64, f64) {
        match self {
            TrainingFamily::Superquadric | TrainingFamily::Blob => (0.04, 0.20),
            TrainingFamily::StarExtrusion | TrainingFamily::Revolution => (0.04, 0.25),
            TrainingFamily::BarExtrusion | TrainingFamily::Container => (0.05, 0.25),
            TrainingFamily::Handled => (0.06, 0.25),
            TrainingFamily::Knob => (0.03, 0.10),
            TrainingFamily::Screwdriver => (0.12, 0.30),
            TrainingFamily::WeightedBottle => (0.08, 0.25),
            TrainingFamily::Plate | TrainingFamily::Rod => (0.05, 0.30),
            TrainingFamily::Hammer => (0.15, 0.30),
            TrainingFamily::Spatula => (0.14, 0.30),
        }
    }
}

/// Which size band to draw at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scale {
    /// Single-arm: [`TrainingFamily::single_arm_extent`].
    SingleArm,
    /// Dual-arm: largest edge in [`DUAL_ARM_FAMILY_EXTENT`].
    DualArm,
}

/// Uniform draw in `[lo, hi)`.
fn u(rng: &mut dyn Rng, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..hi)
}

/// A random training object: uniformly one of the 7 single-arm kinds of
/// [`random_single_arm`] and the 14 [`TrainingFamily::ALL`].
pub fn random_training_single(rng: &mut dyn Rng) -> ObjectSpec {
    let n_old = SingleArmKind::ALL.len();
    let k = rng.random_range(0..n_old + TrainingFamily::ALL.len());
    if k < n_old {
        random_single_arm(Some(SingleArmKind::ALL[k]), rng)
    } else {
        random_family(TrainingFamily::ALL[k - n_old], Scale::SingleArm, rng)
    }
}

/// A random dual-arm training object: uniformly one of the 7 kinds of [`random_dual_arm`]
/// and the 8 [`TrainingFamily::DUAL_ARM`].
pub fn random_training_dual(rng: &mut dyn Rng) -> ObjectSpec {
    let n_old = DualArmKind::ALL.len();
    let k = rng.random_range(0..n_old + TrainingFamily::DUAL_ARM.len());
    if k < n_old {
        random_dual_arm(Some(DualArmKind::ALL[k]), rng)
    } else {
        random_family(TrainingFamily::DUAL_ARM[k - n_old], Scale::DualArm, rng)
    }
}

/// A random instance of `family` at `scale` (every draw is valid; a family outside
/// [`TrainingFamily::DUAL_ARM`] is drawn at dual-arm scale too, scaled up uniformly).
pub fn random_family(family: TrainingFamily, scale: Scale, rng: &mut dyn Rng) -> ObjectSpec {
    let spec = single_arm(family, rng);
    if scale == Scale::SingleArm {
        return spec;
    }
    let target = u(rng, DUAL_ARM_FAMILY_EXTENT.0, DUAL_ARM_FAMILY_EXTENT.1);
    let s = target / largest_extent(&spec);
    let mut spec = scaled(spec, s);
    if let ObjectSpec::Extrusion(p) = &mut spec
        && family == TrainingFamily::Plate
    {
        p.height = u(rng, 0.01, 0.03);
    }
    spec
}

/// The largest bounding-box edge of the spec's mesh (0 if it does not build).
pub fn largest_extent(spec: &ObjectSpec) -> f64 {
    let Ok(mesh) = spec.mesh() else {
        return 0.0;
    };
    let Some(first) = mesh.vertices.first() else {
        return 0.0;
    };
    let (lo, hi) = mesh
        .vertices
        .iter()
        .fold((*first, *first), |(lo, hi), v| (lo.inf(v), hi.sup(v)));
    (hi - lo).max()
}

fn single_arm(family: TrainingFamily, rng: &mut dyn Rng) -> ObjectSpec {
    let (lo, hi) = family.single_arm_extent();
    match family {
        TrainingFamily::Superquadric => superquadric(u(rng, lo, hi), rng),
        TrainingFamily::Blob => blob(u(rng, lo, hi), rng),
        TrainingFamily::StarExtrusion => star_extrusion(u(rng, lo, hi), rng),
        TrainingFamily::BarExtrusion => bar_extrusion(u(rng, lo, hi), rng),
        TrainingFamily::Revolution => revolution(u(rng, lo, hi), rng),
        TrainingFamily::Knob => knob(rng),
        TrainingFamily::Screwdriver => screwdriver(rng),
        TrainingFamily::WeightedBottle => weighted_bottle(rng),
        TrainingFamily::Container => {
            let target = u(rng, lo, hi);
            let spec = container(rng);
            let s = target / largest_extent(&spec);
            scaled(spec, s)
        }
        TrainingFamily::Handled => {
            let target = u(rng, lo, hi);
            let spec = handled(rng);
            let s = target / largest_extent(&spec);
            scaled(spec, s)
        }
        TrainingFamily::Plate => plate(rng),
        TrainingFamily::Rod => rod(rng),
        TrainingFamily::Hammer => hammer(rng),
        TrainingFamily::Spatula => spatula(rng),
    }
}

fn superquadric(largest: f64, rng: &mut dyn Rng) -> ObjectSpec {
    let ratios = [u(rng, 0.3, 1.0), u(rng, 0.3, 1.0), u(rng, 0.3, 1.0)];
    let max = ratios.iter().copied().fold(0.0, f64::max);
    ObjectSpec::Superquadric(SuperquadricParams {
        size: ratios.map(|r| largest * r / max),
        exponents: [u(rng, 0.2, 3.0), u(rng, 0.2, 3.0)],
        segments: 48,
        rings: 24,
    })
}

fn blob(largest: f64, rng: &mut dyn Rng) -> ObjectSpec {
    // Lower degrees carry more of the displacement: weights 1, 0.7, 0.45 for degrees 1-3.
    let weights = |k: usize| match k {
        0..3 => 1.0,
        3..8 => 0.7,
        _ => 0.45,
    };
    let raw: Vec<f64> = (0..BLOB_TERMS)
        .map(|k| weights(k) * u(rng, -1.0, 1.0))
        .collect();
    let amplitude = u(rng, 0.15, 0.7);
    let total: f64 = raw.iter().map(|c| c.abs()).sum();
    let coefficients = raw.iter().map(|c| c * amplitude / total).collect();
    let unit = BlobParams {
        radius: 1.0,
        coefficients,
        segments: 48,
        rings: 24,
    };
    let e = largest_extent(&ObjectSpec::Blob(unit.clone()));
    ObjectSpec::Blob(BlobParams {
        radius: largest / e,
        ..unit
    })
}

fn star_extrusion(largest: f64, rng: &mut dyn Rng) -> ObjectSpec {
    let n = rng.random_range(5..17usize);
    let angles: Vec<f64> = (0..n)
        .map(|k| TAU * (k as f64 + u(rng, -0.3, 0.3)) / n as f64)
        .collect();
    let radii: Vec<f64> = (0..n).map(|_| u(rng, 0.4, 1.0)).collect();
    let outline = fit_largest(centred(outlines::star(&angles, &radii)), largest);
    let height = u(rng, 0.2, 1.0) * largest;
    let drafted = rng.random_bool(0.5);
    let taper = u(rng, 0.6, 1.0);
    extrusion(outline, height, if drafted { taper } else { 1.0 })
}

fn bar_extrusion(largest: f64, rng: &mut dyn Rng) -> ObjectSpec {
    let shape = rng.random_range(0..4u32);
    let (a, b, c, d) = (
        u(rng, 0.15, 0.35),
        u(rng, 0.5, 1.0),
        u(rng, 0.15, 0.35),
        u(rng, 0.5, 1.0),
    );
    // Unit-length primitives; the relations in `outlines` hold for these ranges.
    let outline = match shape {
        0 => outlines::tee(1.0, a, b.max(a + 0.1), c),
        1 => outlines::ell(1.0, a, b.max(a + 0.1), c),
        2 => outlines::you(b.max(2.0 * a + 0.1), 1.0, a, c),
        _ => outlines::cross(1.0, a, d.max(a + 0.1), c),
    };
    let outline = fit_largest(centred(outline), largest);
    let thickness = u(rng, 0.1, 0.4) * largest;
    extrusion(outline, thickness, 1.0)
}

fn extrusion(outline: Outline, height: f64, top_scale: f64) -> ObjectSpec {
    ObjectSpec::Extrusion(ExtrusionParams {
        outline,
        height,
        top_scale,
    })
}

fn revolution(largest: f64, rng: &mut dyn Rng) -> ObjectSpec {
    // r(s) = r0 (1 + Σ a_m cos(m π s + φ_m)), s in [0, 1], Σ |a_m| <= 0.6 keeps r >= 0.4 r0.
    let points = rng.random_range(8..17usize);
    let r0 = u(rng, 0.15, 0.5);
    let amps = [u(rng, -0.3, 0.3), u(rng, -0.2, 0.2), u(rng, -0.1, 0.1)];
    let phases = [u(rng, 0.0, TAU), u(rng, 0.0, TAU), u(rng, 0.0, TAU)];
    let profile: Vec<[f64; 2]> = (0..points)
        .map(|k| {
            let s = k as f64 / (points - 1) as f64;
            let wave: f64 = (0..3)
                .map(|m| amps[m] * ((m + 1) as f64 * PI * s + phases[m]).cos())
                .sum();
            [r0 * (1.0 + wave), s]
        })
        .collect();
    let r_max = profile.iter().map(|p| p[0]).fold(0.0, f64::max);
    let s = largest / (2.0 * r_max).max(1.0);
    ObjectSpec::Revolution(RevolutionParams {
        profile: profile.iter().map(|p| [s * p[0], s * p[1]]).collect(),
        segments: 48,
    })
}

fn revolution_of(profile: Vec<[f64; 2]>) -> ObjectSpec {
    ObjectSpec::Revolution(RevolutionParams {
        profile,
        segments: 48,
    })
}

fn knob(rng: &mut dyn Rng) -> ObjectSpec {
    let disc_r = u(rng, 0.015, 0.04);
    let disc_t = u(rng, 0.3, 0.6) * disc_r;
    let stem_r = u(rng, 0.2, 0.4) * disc_r;
    let stem_h = u(rng, 0.6, 1.5) * disc_r;
    let bevel = u(rng, 0.05, 0.2) * disc_t;
    let z1 = stem_h + bevel;
    revolution_of(vec![
        [stem_r, 0.0],
        [stem_r, stem_h],
        [disc_r, z1],
        [disc_r, z1 + disc_t],
        [u(rng, 0.7, 0.9) * disc_r, z1 + disc_t + bevel],
    ])
}

fn screwdriver(rng: &mut dyn Rng) -> ObjectSpec {
    let handle_r = u(rng, 0.010, 0.018);
    let handle_l = u(rng, 0.07, 0.12);
    let shaft_r = u(rng, 0.002, 0.004);
    let shaft_l = u(rng, 0.05, 0.15);
    let ferrule = u(rng, 0.008, 0.015);
    let round = 0.3 * handle_r;
    let top = handle_l + ferrule + shaft_l;
    revolution_of(vec![
        [0.6 * handle_r, 0.0],
        [handle_r, round],
        [handle_r, handle_l - round],
        [0.6 * handle_r, handle_l],
        [2.0 * shaft_r, handle_l + ferrule],
        [shaft_r, handle_l + ferrule + 0.002],
        [shaft_r, top - 0.006],
        [0.4 * shaft_r, top],
    ])
}

fn weighted_bottle(rng: &mut dyn Rng) -> ObjectSpec {
    // A broad base flaring into a narrow body and neck: most of the volume sits low.
    let base_r = u(rng, 0.035, 0.07);
    let base_h = u(rng, 0.15, 0.35) * base_r;
    let body_r = u(rng, 0.3, 0.5) * base_r;
    let height = u(rng, 0.08, 0.22).max(base_h + 0.05);
    let neck_r = u(rng, 0.5, 0.8) * body_r;
    let mut profile = vec![[base_r, 0.0], [base_r, base_h]];
    let flare = 6;
    let z_body = base_h + u(rng, 0.1, 0.25) * (height - base_h);
    for k in 1..=flare {
        let s = k as f64 / flare as f64;
        let r = body_r + (base_r - body_r) * (1.0 - s) * (1.0 - s);
        profile.push([r, base_h + (z_body - base_h) * s]);
    }
    let z_neck = z_body + 0.75 * (height - z_body);
    profile.push([body_r, z_neck - 0.01]);
    profile.push([neck_r, z_neck]);
    profile.push([neck_r, height]);
    revolution_of(profile)
}

fn container(rng: &mut dyn Rng) -> ObjectSpec {
    let bottom_radius = u(rng, 0.03, 0.07);
    let top_radius = bottom_radius * u(rng, 0.7, 1.4);
    let foot = rng.random_bool(0.5);
    let foot_height = if foot { u(rng, 0.003, 0.01) } else { 0.0 };
    let foot_inset = if foot {
        u(rng, 0.1, 0.3) * bottom_radius
    } else {
        0.0
    };
    ObjectSpec::Container(ContainerParams {
        bottom_radius,
        top_radius,
        belly: u(rng, 0.0, 0.3) * bottom_radius,
        height: u(rng, 0.05, 0.2),
        wall_thickness: u(rng, 0.002, 0.006),
        floor_thickness: foot_height + u(rng, 0.003, 0.008),
        lip_width: u(rng, 0.002, 0.01),
        lip_height: u(rng, 0.002, 0.008),
        foot_height,
        foot_inset,
        segments: 48,
    })
}

fn handled(rng: &mut dyn Rng) -> ObjectSpec {
    let radius = u(rng, 0.03, 0.07);
    let height = u(rng, 0.06, 0.16);
    let hollow = rng.random_bool(0.7);
    let wall = u(rng, 0.003, 0.008);
    let bottom = u(rng, 0.004, 0.01);
    let handles = if rng.random_bool(0.3) { 2 } else { 1 };
    let handle_width = u(rng, 0.006, 0.012);
    let handle_height = u(rng, 0.45, 0.9) * height;
    let half = 0.5 * handle_height;
    let centre = u(rng, half, height - half);
    ObjectSpec::Handled(HandledParams {
        radius,
        height,
        wall_thickness: if hollow { wall } else { 0.0 },
        bottom_thickness: if hollow { bottom } else { 0.0 },
        handles,
        handle_height,
        handle_reach: u(rng, 2.5, 4.0) * handle_width,
        handle_width,
        handle_thickness: u(rng, 0.008, 0.015),
        handle_center: centre,
        segments: 48,
    })
}

fn plate(rng: &mut dyn Rng) -> ObjectSpec {
    let length = u(rng, 0.05, 0.30);
    let width = u(rng, 0.3, 1.0) * length;
    let rounded = rng.random_bool(0.5);
    let corner = u(rng, 0.05, 0.4) * width;
    let outline = outlines::rounded_rectangle(length, width, if rounded { corner } else { 0.0 }, 4);
    extrusion(outline, u(rng, 0.003, 0.010), 1.0)
}

fn rod(rng: &mut dyn Rng) -> ObjectSpec {
    let segments = [6, 8, 48][rng.random_range(0..3usize)];
    ObjectSpec::Cylinder(CylinderParams {
        radius: u(rng, 0.0025, 0.0075),
        height: u(rng, 0.05, 0.30),
        segments,
    })
}

fn hammer(rng: &mut dyn Rng) -> ObjectSpec {
    // The head outweighs the handle enough to move the COM >= 12 % of the length up.
    let handle_l = u(rng, 0.12, 0.22);
    let handle_w = u(rng, 0.012, 0.02);
    let head_l = u(rng, 0.08, 0.13);
    let head_w = u(rng, 0.03, 0.05);
    let outline = centred(outlines::tee(handle_l, handle_w, head_l, head_w));
    extrusion(outline, u(rng, 0.015, 0.03), 1.0)
}

fn spatula(rng: &mut dyn Rng) -> ObjectSpec {
    // The blade outweighs the handle enough to move the COM >= 11 % of the length out.
    let handle_l = u(rng, 0.08, 0.14);
    let handle_w = u(rng, 0.010, 0.02);
    let neck = u(rng, 0.01, 0.03);
    let blade_w = u(rng, 0.06, 0.10);
    let blade_l = u(rng, 0.06, 0.10);
    let chamfer = u(rng, 0.05, 0.25) * blade_w;
    let outline = centred(outlines::spatula(
        handle_l, handle_w, neck, blade_w, blade_l, chamfer,
    ));
    extrusion(outline, u(rng, 0.003, 0.008), 1.0)
}

/// `spec` with every length multiplied by `s` (the original kinds other than the cylinder are
/// returned unchanged; only the families' draws are scaled).
pub fn scaled(spec: ObjectSpec, s: f64) -> ObjectSpec {
    match spec {
        ObjectSpec::Superquadric(mut p) => {
            p.size = p.size.map(|v| s * v);
            ObjectSpec::Superquadric(p)
        }
        ObjectSpec::Blob(mut p) => {
            p.radius *= s;
            ObjectSpec::Blob(p)
        }
        ObjectSpec::Extrusion(mut p) => {
            p.outline = p.outline.iter().map(|q| [s * q[0], s * q[1]]).collect();
            p.height *= s;
            ObjectSpec::Extrusion(p)
        }
        ObjectSpec::Revolution(mut p) => {
            p.profile = p.profile.iter().map(|q| [s * q[0], s * q[1]]).collect();
            ObjectSpec::Revolution(p)
        }
        ObjectSpec::Container(p) => ObjectSpec::Container(ContainerParams {
            bottom_radius: s * p.bottom_radius,
            top_radius: s * p.top_radius,
            belly: s * p.belly,
            height: s * p.height,
            wall_thickness: s * p.wall_thickness,
            floor_thickness: s * p.floor_thickness,
            lip_width: s * p.lip_width,
            lip_height: s * p.lip_height,
            foot_height: s * p.foot_height,
            foot_inset: s * p.foot_inset,
            segments: p.segments,
        }),
        ObjectSpec::Handled(p) => ObjectSpec::Handled(HandledParams {
            radius: s * p.radius,
            height: s * p.height,
            wall_thickness: s * p.wall_thickness,
            bottom_thickness: s * p.bottom_thickness,
            handle_height: s * p.handle_height,
            handle_reach: s * p.handle_reach,
            handle_width: s * p.handle_width,
            handle_thickness: s * p.handle_thickness,
            handle_center: s * p.handle_center,
            ..p
        }),
        ObjectSpec::Cylinder(mut p) => {
            p.radius *= s;
            p.height *= s;
            ObjectSpec::Cylinder(p)
        }
        other => other,
    }
}
