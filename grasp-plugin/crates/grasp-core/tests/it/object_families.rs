//! The training shape families (`object::families`): every family over 200 seeds is valid,
//! watertight, outward, rests on z = 0 and lies in its stated size band, at both scales; the
//! same seed gives the same spec; sampled instances have no self-intersecting triangles; the
//! training draws mix old kinds and new families; the off-centre families really have an
//! off-centre COM; serde round trips; bad parameters name their field.

use grasp_core::io::mesh::TriangleMesh;
use grasp_core::object::families::draw::{DUAL_ARM_FAMILY_EXTENT, Scale, random_family};
use grasp_core::object::families::polygon::ear_clip;
use grasp_core::object::*;
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;

const SEEDS: u64 = 200;

fn bounds(mesh: &TriangleMesh) -> (Point3<f64>, Point3<f64>) {
    let first = mesh.vertices[0];
    mesh.vertices
        .iter()
        .fold((first, first), |(lo, hi), v| (lo.inf(v), hi.sup(v)))
}

fn draw(family: TrainingFamily, scale: Scale, seed: u64) -> ObjectSpec {
    random_family(family, scale, &mut StdRng::seed_from_u64(seed))
}

/// Builds `spec` and checks it is a closed, outward solid on z = 0; returns the object.
fn assert_solid(spec: &ObjectSpec) -> Object {
    let mesh = spec.mesh().unwrap_or_else(|e| panic!("{spec:?}: {e}"));
    assert_eq!(mesh.welded().watertight_defect(), None, "{spec:?}");
    assert!(mesh.signed_volume() > 0.0, "{spec:?}");
    let (lo, _) = bounds(&mesh);
    assert!(lo.z.abs() < 1e-12, "{spec:?}: base at z = {}", lo.z);
    Object::from_spec(spec, DEFAULT_DENSITY).unwrap()
}

fn check_family_at(family: TrainingFamily, scale: Scale, band: (f64, f64)) {
    for seed in 0..SEEDS {
        let spec = draw(family, scale, seed);
        spec.validate()
            .unwrap_or_else(|e| panic!("{} seed {seed}: {e}", family.name()));
        let o = assert_solid(&spec);
        let (lo, hi) = bounds(o.mesh());
        let e = (hi - lo).amax();
        assert!(
            e >= band.0 * (1.0 - 1e-9) && e <= band.1 * (1.0 + 1e-9),
            "{} seed {seed}: largest extent {e} outside {band:?}",
            family.name()
        );
        // Centred on the Z axis (bounding box within a few per cent of the extent); a handled
        // body, like the mug, has its body's axis on Z and a single handle off it.
        let c = (lo.coords + hi.coords) / 2.0;
        let one_handle = matches!(&spec, ObjectSpec::Handled(p) if p.handles == 1);
        assert!(
            one_handle || (c.x.abs() < 0.05 * e && c.y.abs() < 0.05 * e),
            "{} seed {seed}: centre {c:?}",
            family.name()
        );
        assert_eq!(
            spec,
            draw(family, scale, seed),
            "{} seed {seed}",
            family.name()
        );
    }
}

#[test]
fn every_family_is_closed_and_in_its_single_arm_band() {
    for family in TrainingFamily::ALL {
        let band = family.single_arm_extent();
        assert!(band.0 >= 0.02 && band.1 <= 0.30, "{band:?}");
        check_family_at(family, Scale::SingleArm, band);
    }
}

#[test]
fn dual_arm_families_are_closed_and_in_the_dual_band() {
    for family in TrainingFamily::DUAL_ARM {
        check_family_at(family, Scale::DualArm, DUAL_ARM_FAMILY_EXTENT);
    }
}

#[test]
fn training_draws_mix_old_kinds_and_new_families_deterministically() {
    let old_single = [
        "box", "cylinder", "sphere", "capsule", "bottle", "mug", "bowl",
    ];
    let mut new = 0;
    let n = 600;
    for seed in 0..n {
        let spec = random_training_single(&mut StdRng::seed_from_u64(seed));
        assert_solid(&spec);
        assert_eq!(
            spec,
            random_training_single(&mut StdRng::seed_from_u64(seed))
        );
        // Rods are `cylinder` too; count the obviously new kinds only (a lower bound).
        if !old_single.contains(&spec.kind()) {
            new += 1;
        }
    }
    // 13 of 21 families have new kinds: expect 371 of 600; 5 σ ≈ 60.
    assert!(new > n / 2, "{new} of {n} new");
    let mut new_dual = 0;
    for seed in 0..300 {
        let spec = random_training_dual(&mut StdRng::seed_from_u64(seed));
        let o = assert_solid(&spec);
        let (lo, hi) = bounds(o.mesh());
        let e = (hi - lo).amax();
        assert!((0.30 * (1.0 - 1e-9)..=1.0).contains(&e), "{spec:?}: {e}");
        assert_eq!(spec, random_training_dual(&mut StdRng::seed_from_u64(seed)));
        let old_dual = ["box", "crate", "tray", "bucket", "cylinder", "pipe", "tub"];
        if !old_dual.contains(&spec.kind()) {
            new_dual += 1;
        }
    }
    assert!(new_dual > 100, "{new_dual} of 300 new");
    // The original draws are untouched by the new module.
    let a = random_single_arm(None, &mut StdRng::seed_from_u64(5));
    assert!(SingleArmKind::ALL.len() == 7 && DualArmKind::ALL.len() == 7);
    assert_eq!(a, random_single_arm(None, &mut StdRng::seed_from_u64(5)));
}

/// Distance of the centre of mass from the bounding-box centre over the largest extent.
fn com_offset(o: &Object) -> f64 {
    let (lo, hi) = bounds(o.mesh());
    let c = Point3::from((lo.coords + hi.coords) / 2.0);
    (o.center_of_mass() - c).norm() / (hi - lo).amax()
}

#[test]
fn off_centre_families_have_their_com_off_the_middle() {
    let off = [
        TrainingFamily::Knob,
        TrainingFamily::Screwdriver,
        TrainingFamily::WeightedBottle,
        TrainingFamily::Hammer,
        TrainingFamily::Spatula,
    ];
    for family in TrainingFamily::ALL {
        let offsets: Vec<f64> = (0..SEEDS)
            .map(|seed| com_offset(&assert_solid(&draw(family, Scale::SingleArm, seed))))
            .collect();
        let min = offsets.iter().copied().fold(f64::INFINITY, f64::min);
        let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
        println!(
            "{:>16}: COM offset / extent min {min:.3} mean {mean:.3}",
            family.name()
        );
        if off.contains(&family) {
            assert!(min >= 0.10, "{}: min offset {min}", family.name());
        }
    }
}

/// Whether the segment `p → q` passes strictly through the interior of triangle `t`.
fn segment_pierces(p: Point3<f64>, q: Point3<f64>, t: [Point3<f64>; 3]) -> bool {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let d = q - p;
    let h = d.cross(&e2);
    let a = e1.dot(&h);
    let scale = e1.norm() * e2.norm() * d.norm();
    if a.abs() <= 1e-12 * scale {
        return false; // parallel (coplanar overlaps are not looked for)
    }
    let s = p - t[0];
    let u = s.dot(&h) / a;
    let qv = s.cross(&e1);
    let v = d.dot(&qv) / a;
    let w = e2.dot(&qv) / a;
    let eps = 1e-9;
    u > eps && v > eps && u + v < 1.0 - eps && w > eps && w < 1.0 - eps
}

/// The first pair of triangles sharing no vertex where an edge of one pierces the other.
fn self_intersection(mesh: &TriangleMesh) -> Option<(usize, usize)> {
    let m = mesh.welded();
    let tri = |i: usize| m.triangles[i].map(|k| m.vertices[k as usize]);
    let boxes: Vec<(Point3<f64>, Point3<f64>)> = (0..m.triangles.len())
        .map(|i| {
            let [a, b, c] = tri(i);
            (a.inf(&b).inf(&c), a.sup(&b).sup(&c))
        })
        .collect();
    for i in 0..m.triangles.len() {
        for j in i + 1..m.triangles.len() {
            let (bi, bj) = (boxes[i], boxes[j]);
            if (0..3).any(|k| bi.1[k] < bj.0[k] || bj.1[k] < bi.0[k]) {
                continue;
            }
            if m.triangles[i].iter().any(|v| m.triangles[j].contains(v)) {
                continue;
            }
            let (a, b) = (tri(i), tri(j));
            let pierces = |x: [Point3<f64>; 3], y: [Point3<f64>; 3]| {
                (0..3).any(|k| segment_pierces(x[k], x[(k + 1) % 3], y))
            };
            if pierces(a, b) || pierces(b, a) {
                return Some((i, j));
            }
        }
    }
    None
}

#[test]
fn sampled_instances_have_no_self_intersections() {
    for family in TrainingFamily::ALL {
        for seed in 0..4 {
            let spec = draw(family, Scale::SingleArm, seed);
            let mesh = spec.mesh().unwrap();
            assert_eq!(
                self_intersection(&mesh),
                None,
                "{} seed {seed}",
                family.name()
            );
        }
    }
    // The check does find a crossing: two interpenetrating boxes.
    let mut two = ObjectSpec::Box(BoxParams { size: [1.0; 3] })
        .mesh()
        .unwrap();
    let mut other = two.clone();
    grasp_core::object::sweep::translate(&mut other, Vector3::new(0.5, 0.3, 0.2));
    grasp_core::object::sweep::append(&mut two, &other);
    assert!(self_intersection(&two).is_some());
}

#[test]
fn family_specs_round_trip_through_json_and_toml() {
    for family in TrainingFamily::ALL {
        let spec = draw(family, Scale::SingleArm, 11);
        let json = serde_json::to_string(&spec).unwrap();
        assert!(
            json.contains(&format!("\"kind\":\"{}\"", spec.kind())),
            "{json}"
        );
        let back: ObjectSpec = serde_json::from_str(&json).unwrap();
        assert_eq!(back, spec, "{json}");
        let toml_text = toml::to_string(&spec).unwrap();
        let back: ObjectSpec = toml::from_str(&toml_text).unwrap();
        assert_eq!(back, spec, "{toml_text}");
    }
    // Defaults: segments, rings, top_scale, foot.
    let s: ObjectSpec = toml::from_str(
        "kind = \"superquadric\"\nsize = [0.1, 0.08, 0.06]\nexponents = [0.5, 1.5]\n",
    )
    .unwrap();
    let ObjectSpec::Superquadric(p) = &s else {
        panic!("{s:?}")
    };
    assert_eq!((p.segments, p.rings), (48, 24));
    let e: ObjectSpec = toml::from_str(
        "kind = \"extrusion\"\noutline = [[0, 0], [0.1, 0], [0, 0.1]]\nheight = 0.01\n",
    )
    .unwrap();
    assert_solid(&e);
    let unknown = toml::from_str::<ObjectSpec>(
        "kind = \"blob\"\nradius = 0.05\ncoefficients = []\nnoise = 1\n",
    );
    assert!(unknown.is_err());
}

fn err(spec: ObjectSpec) -> String {
    spec.mesh().unwrap_err().to_string()
}

#[test]
fn bad_family_parameters_name_the_field() {
    let sq = SuperquadricParams {
        size: [0.1, 0.1, 0.1],
        exponents: [1.0, 1.0],
        segments: 48,
        rings: 24,
    };
    let e = err(ObjectSpec::Superquadric(SuperquadricParams {
        size: [0.1, -0.1, 0.1],
        ..sq.clone()
    }));
    assert!(e.starts_with("superquadric.size[1]:"), "{e}");
    let e = err(ObjectSpec::Superquadric(SuperquadricParams {
        exponents: [1.0, 9.0],
        ..sq.clone()
    }));
    assert!(e.starts_with("superquadric.exponents[1]:"), "{e}");
    let e = err(ObjectSpec::Superquadric(SuperquadricParams {
        rings: 2,
        ..sq
    }));
    assert!(e.starts_with("superquadric.rings:"), "{e}");

    let blob = BlobParams {
        radius: 0.05,
        coefficients: vec![0.5, -0.5],
        segments: 48,
        rings: 24,
    };
    let e = err(ObjectSpec::Blob(blob.clone()));
    assert!(
        e.starts_with("blob.coefficients:") && e.contains("0.8"),
        "{e}"
    );
    let e = err(ObjectSpec::Blob(BlobParams {
        coefficients: vec![0.1, f64::NAN],
        ..blob.clone()
    }));
    assert!(e.starts_with("blob.coefficients[1]:"), "{e}");
    let e = err(ObjectSpec::Blob(BlobParams {
        radius: 0.0,
        ..blob
    }));
    assert!(e.starts_with("blob.radius:"), "{e}");

    let ext = ExtrusionParams {
        outline: vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]], // bow tie
        height: 0.1,
        top_scale: 1.0,
    };
    let e = err(ObjectSpec::Extrusion(ext.clone()));
    assert!(
        e.starts_with("extrusion.outline:") && e.contains("simple"),
        "{e}"
    );
    let e = err(ObjectSpec::Extrusion(ExtrusionParams {
        outline: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        ..ext.clone()
    }));
    assert!(e.starts_with("extrusion.outline[1]:"), "{e}");
    let e = err(ObjectSpec::Extrusion(ExtrusionParams {
        outline: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        top_scale: 0.0,
        ..ext
    }));
    assert!(e.starts_with("extrusion.top_scale:"), "{e}");

    let e = err(ObjectSpec::Revolution(RevolutionParams {
        profile: vec![[0.02, 0.0], [0.03, 0.05], [0.02, 0.04]],
        segments: 48,
    }));
    assert!(
        e.starts_with("revolution.profile[2]:") && e.contains("increase"),
        "{e}"
    );
    let e = err(ObjectSpec::Revolution(RevolutionParams {
        profile: vec![[0.02, 0.01], [0.03, 0.05]],
        segments: 48,
    }));
    assert!(e.starts_with("revolution.profile[0]:"), "{e}");

    let c = ContainerParams {
        bottom_radius: 0.04,
        top_radius: 0.05,
        belly: 0.01,
        height: 0.1,
        wall_thickness: 0.004,
        floor_thickness: 0.006,
        lip_width: 0.004,
        lip_height: 0.004,
        foot_height: 0.003,
        foot_inset: 0.005,
        segments: 48,
    };
    assert_solid(&ObjectSpec::Container(c.clone()));
    let e = err(ObjectSpec::Container(ContainerParams {
        wall_thickness: 0.05,
        ..c.clone()
    }));
    assert!(e.starts_with("container.wall_thickness:"), "{e}");
    let e = err(ObjectSpec::Container(ContainerParams {
        floor_thickness: 0.002,
        ..c.clone()
    }));
    assert!(e.starts_with("container.floor_thickness:"), "{e}");
    let e = err(ObjectSpec::Container(ContainerParams {
        foot_inset: 0.0,
        ..c
    }));
    assert!(e.starts_with("container.foot_inset:"), "{e}");

    let h = HandledParams {
        radius: 0.05,
        height: 0.1,
        wall_thickness: 0.004,
        bottom_thickness: 0.006,
        handles: 2,
        handle_height: 0.06,
        handle_reach: 0.03,
        handle_width: 0.01,
        handle_thickness: 0.01,
        handle_center: 0.05,
        segments: 48,
    };
    assert_solid(&ObjectSpec::Handled(h.clone()));
    let e = err(ObjectSpec::Handled(HandledParams {
        handles: 3,
        ..h.clone()
    }));
    assert!(e.starts_with("handled.handles:"), "{e}");
    let e = err(ObjectSpec::Handled(HandledParams {
        handle_center: 0.08,
        ..h.clone()
    }));
    assert!(e.starts_with("handled.handle_center:"), "{e}");
    let e = err(ObjectSpec::Handled(HandledParams { segments: 47, ..h }));
    assert!(e.starts_with("handled.segments:"), "{e}");
}

#[test]
fn handled_volume_is_body_plus_handles_exactly() {
    let h = HandledParams {
        radius: 0.05,
        height: 0.1,
        wall_thickness: 0.0,
        bottom_thickness: 0.0,
        handles: 2,
        handle_height: 0.06,
        handle_reach: 0.03,
        handle_width: 0.01,
        handle_thickness: 0.012,
        handle_center: 0.05,
        segments: 48,
    };
    let v = ObjectSpec::Handled(h.clone())
        .mesh()
        .unwrap()
        .signed_volume();
    let n = 48.0_f64;
    let body = n / 2.0 * (std::f64::consts::TAU / n).sin() * 0.05 * 0.05 * 0.1;
    let frame = (0.06 * 0.03 - 0.04 * 0.01) * 0.012;
    assert!((v - body - 2.0 * frame).abs() < 1e-12, "{v}");
}

#[test]
fn extrusion_volume_matches_prism_and_frustum() {
    let outline = vec![
        [0.0, 0.0],
        [0.2, 0.0],
        [0.2, 0.1],
        [0.1, 0.1],
        [0.1, 0.2],
        [0.0, 0.2],
    ];
    let tris = ear_clip(&outline).unwrap();
    assert_eq!(tris.len(), 4);
    let area = 0.03;
    let straight = ObjectSpec::Extrusion(ExtrusionParams {
        outline: outline.clone(),
        height: 0.05,
        top_scale: 1.0,
    });
    let v = assert_solid(&straight).volume();
    assert!((v - area * 0.05).abs() < 1e-15, "{v}");
    // Drafted: sections scale linearly, volume = A h (1 + s + s²) / 3.
    let s = 0.5;
    let drafted = ObjectSpec::Extrusion(ExtrusionParams {
        outline,
        height: 0.05,
        top_scale: s,
    });
    let v = assert_solid(&drafted).volume();
    assert!(
        (v - area * 0.05 * (1.0 + s + s * s) / 3.0).abs() < 1e-15,
        "{v}"
    );
}

/// Sum of the parts' hull volumes (parry's convex hulls, independent of the decomposition).
fn hull_volume(parts: &[ConvexPart]) -> f64 {
    use parry3d_f64::glamx::DVec3;
    use parry3d_f64::shape::{ConvexPolyhedron, Shape};
    parts
        .iter()
        .map(|part| {
            let pts: Vec<DVec3> = part
                .points
                .iter()
                .map(|p| DVec3::new(p.x, p.y, p.z))
                .collect();
            ConvexPolyhedron::from_convex_hull(&pts)
                .expect("3-D hull")
                .mass_properties(1.0)
                .mass()
        })
        .sum()
}

#[test]
fn family_convex_parts_tile_the_mesh_volume() {
    let exact = [
        TrainingFamily::StarExtrusion,
        TrainingFamily::BarExtrusion,
        TrainingFamily::Revolution,
        TrainingFamily::Knob,
        TrainingFamily::Screwdriver,
        TrainingFamily::WeightedBottle,
        TrainingFamily::Handled,
        TrainingFamily::Plate,
        TrainingFamily::Rod,
        TrainingFamily::Hammer,
        TrainingFamily::Spatula,
    ];
    for family in TrainingFamily::ALL {
        let mut with_parts = 0;
        let seeds = 40;
        for seed in 0..seeds {
            let spec = draw(family, Scale::SingleArm, seed);
            let Some(parts) = spec.convex_parts().unwrap() else {
                assert!(
                    !exact.contains(&family),
                    "{} seed {seed}: no parts",
                    family.name()
                );
                continue;
            };
            with_parts += 1;
            let v = spec.mesh().unwrap().signed_volume();
            let h = hull_volume(&parts);
            // One part = the hull of a convex mesh's vertices; on boxy superquadrics parry's
            // hull merges nearly coplanar vertices (about 1e-9 m apart), which costs up to
            // ~1e-7 of the volume, so those get a looser bound.
            let tol = if parts.len() == 1 { 1e-6 } else { 1e-9 };
            assert!(
                (h - v).abs() <= tol * v,
                "{} seed {seed}: parts {h} vs mesh {v} ({} parts)",
                family.name(),
                parts.len()
            );
        }
        println!(
            "{:>16}: exact parts for {with_parts} of {seeds}",
            family.name()
        );
    }
    // A convex superquadric (an ellipsoid: planar lat-long quads) is one part.
    let ellipsoid = ObjectSpec::Superquadric(SuperquadricParams {
        size: [0.1, 0.06, 0.04],
        exponents: [1.0, 1.0],
        segments: 48,
        rings: 24,
    });
    assert_eq!(ellipsoid.convex_parts().unwrap().map(|p| p.len()), Some(1));
}
