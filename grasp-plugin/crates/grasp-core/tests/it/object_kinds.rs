//! Object kinds: watertightness over random instances, volumes against analytic values,
//! mass and centre of mass, scale bands, determinism and serde round trips.

use std::f64::consts::{PI, TAU};

use grasp_core::io::mesh::TriangleMesh;
use grasp_core::object::random::{DUAL_ARM_EXTENT, SINGLE_ARM_EXTENT};
use grasp_core::object::sweep::{SweepEnds, SweepLoop, sweep};
use grasp_core::object::*;
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;

/// Area factor of a regular n-gon of circumradius 1: (n/2) sin(2π/n).
fn k(n: usize) -> f64 {
    n as f64 / 2.0 * (TAU / n as f64).sin()
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-300)
}

fn extent(mesh: &TriangleMesh) -> Vector3<f64> {
    let lo = mesh
        .vertices
        .iter()
        .fold(Point3::from(Vector3::repeat(f64::INFINITY)), |a, v| {
            a.inf(v)
        });
    let hi = mesh
        .vertices
        .iter()
        .fold(Point3::from(Vector3::repeat(f64::NEG_INFINITY)), |a, v| {
            a.sup(v)
        });
    hi - lo
}

fn assert_solid(spec: &ObjectSpec) -> Object {
    let mesh = spec.mesh().unwrap_or_else(|e| panic!("{spec:?}: {e}"));
    assert_eq!(mesh.welded().watertight_defect(), None, "{spec:?}");
    assert!(mesh.signed_volume() > 0.0, "{spec:?}");
    // The base rests on z = 0.
    let zmin = mesh
        .vertices
        .iter()
        .map(|v| v.z)
        .fold(f64::INFINITY, f64::min);
    assert!(zmin.abs() < 1e-15, "{spec:?}: base at z = {zmin}");
    Object::from_spec(spec, DEFAULT_DENSITY).unwrap()
}

#[test]
fn random_single_arm_instances_are_closed_and_in_band() {
    for kind in SingleArmKind::ALL {
        for seed in 0..40 {
            let spec = random_single_arm(Some(kind), &mut StdRng::seed_from_u64(seed));
            let o = assert_solid(&spec);
            let e = extent(o.mesh()).amax();
            assert!(
                (SINGLE_ARM_EXTENT.0..=SINGLE_ARM_EXTENT.1).contains(&e),
                "{spec:?}: extent {e}"
            );
            // The same seed gives the same object.
            assert_eq!(
                spec,
                random_single_arm(Some(kind), &mut StdRng::seed_from_u64(seed))
            );
        }
    }
}

#[test]
fn random_dual_arm_instances_are_closed_and_in_band() {
    for kind in DualArmKind::ALL {
        for seed in 0..40 {
            let spec = random_dual_arm(Some(kind), &mut StdRng::seed_from_u64(seed));
            let o = assert_solid(&spec);
            let e = extent(o.mesh()).amax();
            assert!(
                (DUAL_ARM_EXTENT.0..=DUAL_ARM_EXTENT.1).contains(&e),
                "{spec:?}: extent {e}"
            );
            assert_eq!(
                spec,
                random_dual_arm(Some(kind), &mut StdRng::seed_from_u64(seed))
            );
        }
    }
}

#[test]
fn any_kind_draws_cover_every_kind() {
    let mut rng = StdRng::seed_from_u64(11);
    let mut single = std::collections::BTreeSet::new();
    let mut dual = std::collections::BTreeSet::new();
    for _ in 0..300 {
        single.insert(random_single_arm(None, &mut rng).kind());
        dual.insert(random_dual_arm(None, &mut rng).kind());
    }
    assert_eq!(single.len(), SingleArmKind::ALL.len(), "{single:?}");
    // LargeBox and LongCylinder reuse the box and cylinder kinds.
    assert_eq!(dual.len(), DualArmKind::ALL.len(), "{dual:?}");
}

#[test]
fn box_volume_mass_and_com_are_exact() {
    let o = assert_solid(&ObjectSpec::Box(BoxParams {
        size: [0.2, 0.1, 0.05],
    }));
    assert!(rel_close(o.volume(), 0.2 * 0.1 * 0.05, 1e-12));
    assert!(rel_close(o.mass(), 500.0 * 0.001, 1e-12));
    assert!((o.center_of_mass() - Point3::new(0.0, 0.0, 0.025)).norm() < 1e-15);
    assert!(rel_close(
        o.surface_area(),
        2.0 * (0.02 + 0.005 + 0.01),
        1e-12
    ));
    let heavy = o.clone().with_density(2700.0).unwrap();
    assert!(rel_close(heavy.mass(), 2700.0 * o.volume(), 1e-15));
}

#[test]
fn cylinder_volume_is_the_inscribed_prism() {
    for n in [3, 5, 12, 48, 301] {
        let (r, h) = (0.037, 0.21);
        let o = assert_solid(&ObjectSpec::Cylinder(CylinderParams {
            radius: r,
            height: h,
            segments: n,
        }));
        assert!(rel_close(o.volume(), k(n) * r * r * h, 1e-12), "n = {n}");
        let com = o.center_of_mass();
        assert!(com.x.abs() < 1e-15 && com.y.abs() < 1e-15 && (com.z - h / 2.0).abs() < 1e-15);
        // Prism inertia: polar area moment of the n-gon J = n r⁴ sin θ (2 + cos θ) / 12.
        let th = TAU / n as f64;
        let j = n as f64 * r.powi(4) * th.sin() * (2.0 + th.cos()) / 12.0;
        let area = k(n) * r * r;
        let rho = DEFAULT_DENSITY;
        let i = o.inertia();
        let (izz, ixx) = (rho * h * j, rho * (h * j / 2.0 + area * h.powi(3) / 12.0));
        assert!(rel_close(i[(2, 2)], izz, 1e-10), "n = {n}: {i}");
        assert!(
            rel_close(i[(0, 0)], ixx, 1e-10) && rel_close(i[(1, 1)], ixx, 1e-10),
            "n = {n}: {i}"
        );
        assert!(
            i[(0, 1)].abs() < 1e-12 * izz
                && i[(0, 2)].abs() < 1e-12 * izz
                && i[(1, 2)].abs() < 1e-12 * izz
        );
    }
}

/// Smallest distance from `centre` to the triangles' planes (inside positive): a ball of that
/// radius lies inside a convex polyhedron.
fn inradius(mesh: &TriangleMesh, centre: &Point3<f64>) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            n.dot(&(a - centre))
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn sphere_volume_is_bracketed_and_converges() {
    let r: f64 = 0.08;
    let exact = 4.0 / 3.0 * PI * r.powi(3);
    let mut last_err = f64::INFINITY;
    for (n, m) in [(6, 3), (12, 6), (24, 12), (48, 24), (96, 48)] {
        let o = assert_solid(&ObjectSpec::Sphere(SphereParams {
            radius: r,
            segments: n,
            rings: m,
        }));
        let c = Point3::new(0.0, 0.0, r);
        let rin = inradius(o.mesh(), &c);
        let lower = 4.0 / 3.0 * PI * rin.powi(3);
        let v = o.volume();
        assert!(
            lower <= v && v < exact,
            "({n},{m}): {lower} <= {v} < {exact}"
        );
        let err = (exact - v) / exact;
        assert!(err < last_err / 3.0, "({n},{m}): error {err} vs {last_err}");
        last_err = err;
        assert!((o.center_of_mass() - c).norm() < 1e-12);
        if n == 96 {
            // Solid-ball inertia 2/5 m r², up to the faceting error.
            let i = o.inertia();
            let ball = 0.4 * o.mass() * r * r;
            for a in 0..3 {
                assert!(rel_close(i[(a, a)], ball, 5e-3), "{i} vs {ball}");
            }
        }
    }
    assert!(last_err < 2e-3, "{last_err}");
}

#[test]
fn capsule_volume_is_bracketed_and_converges() {
    let (r, l): (f64, f64) = (0.03, 0.1);
    let exact = PI * r * r * l + 4.0 / 3.0 * PI * r.powi(3);
    let mut last_err = f64::INFINITY;
    for (n, m) in [(6, 2), (12, 4), (24, 8), (48, 16), (96, 32)] {
        let o = assert_solid(&ObjectSpec::Capsule(CapsuleParams {
            radius: r,
            length: l,
            segments: n,
            rings: m,
        }));
        let (e0, e1) = (Point3::new(0.0, 0.0, r), Point3::new(0.0, 0.0, r + l));
        let rin = inradius(o.mesh(), &e0).min(inradius(o.mesh(), &e1));
        let lower = PI * rin * rin * l + 4.0 / 3.0 * PI * rin.powi(3);
        let v = o.volume();
        assert!(
            lower <= v && v < exact,
            "({n},{m}): {lower} <= {v} < {exact}"
        );
        let err = (exact - v) / exact;
        assert!(err < last_err / 3.0, "({n},{m}): error {err} vs {last_err}");
        last_err = err;
        let com = o.center_of_mass();
        assert!((com - Point3::new(0.0, 0.0, r + l / 2.0)).norm() < 1e-12);
    }
}

#[test]
fn mug_volume_is_cup_minus_cavity_plus_handle() {
    let p = MugParams {
        radius: 0.04,
        height: 0.1,
        wall_thickness: 0.005,
        bottom_thickness: 0.007,
        handle_height: 0.07,
        handle_reach: 0.03,
        handle_width: 0.01,
        handle_thickness: 0.012,
        segments: 36,
    };
    let o = assert_solid(&ObjectSpec::Mug(p.clone()));
    let cup =
        k(36) * (p.radius.powi(2) * p.height - (p.radius - 0.005).powi(2) * (p.height - 0.007));
    let w = p.handle_width;
    let handle = (p.handle_height * p.handle_reach
        - (p.handle_height - 2.0 * w) * (p.handle_reach - 2.0 * w))
        * p.handle_thickness;
    assert!(
        rel_close(o.volume(), cup + handle, 1e-12),
        "{} vs {}",
        o.volume(),
        cup + handle
    );
    // The handle pulls the centre of mass towards +x, and it stays in the symmetry plane y = 0.
    let com = o.center_of_mass();
    assert!(com.x > 1e-4 && com.y.abs() < 1e-12, "{com}");
    // The handle touches the wall: its inner-most face is the plane x = radius.
    let e = extent(o.mesh());
    assert!(
        rel_close(e.x, 2.0 * p.radius + p.handle_reach, 1e-12),
        "{e}"
    );
    // Two shells sharing no vertex: 4 cup rings of 36 + 2 cap centres, 4 handle rings of 4.
    assert_eq!(o.mesh().vertices.len(), 4 * 36 + 2 + 4 * 4);
}

/// Half-ellipsoid solid (pole at z = top − c, flat top at z = top) built with the lathe.
fn half_ellipsoid(a: f64, c: f64, top: f64, segments: usize, rings: usize) -> TriangleMesh {
    let profile: Vec<_> = (1..=rings)
        .map(|j| {
            let phi = PI / 2.0 * j as f64 / rings as f64;
            (a * phi.sin(), top - c * phi.cos())
        })
        .collect();
    sweep(
        SweepLoop::Circle { segments },
        &profile,
        SweepEnds::Caps {
            bottom: top - c,
            top,
        },
    )
    .unwrap()
}

#[test]
fn bowl_volume_is_outer_minus_inner() {
    let (r, d, t): (f64, f64, f64) = (0.09, 0.05, 0.004);
    for (n, m) in [(12, 4), (48, 16)] {
        let o = assert_solid(&ObjectSpec::Bowl(BowlParams {
            radius: r,
            depth: d,
            wall_thickness: t,
            segments: n,
            rings: m,
        }));
        let outer = half_ellipsoid(r, d, d, n, m).signed_volume();
        let inner = half_ellipsoid(r - t, d - t, d, n, m).signed_volume();
        assert!(
            rel_close(o.volume(), outer - inner, 1e-10),
            "{} vs {}",
            o.volume(),
            outer - inner
        );
    }
    // Fine meshes approach the analytic shell volume (2/3)π(r²d − (r−t)²(d−t)).
    let o = assert_solid(&ObjectSpec::Bowl(BowlParams {
        radius: r,
        depth: d,
        wall_thickness: t,
        segments: 256,
        rings: 128,
    }));
    let exact = 2.0 / 3.0 * PI * (r * r * d - (r - t).powi(2) * (d - t));
    assert!(
        rel_close(o.volume(), exact, 2e-3),
        "{} vs {exact}",
        o.volume()
    );
}

#[test]
fn crate_and_tray_volumes_are_exact() {
    for (size, t, tf) in [
        ([0.5, 0.3, 0.25], 0.02, 0.015),
        ([0.6, 0.4, 0.04], 0.008, 0.006),
    ] {
        let expected = size[0] * size[1] * size[2]
            - (size[0] - 2.0 * t) * (size[1] - 2.0 * t) * (size[2] - tf);
        for spec in [
            ObjectSpec::Crate(CrateParams {
                size,
                wall_thickness: t,
                floor_thickness: tf,
            }),
            ObjectSpec::Tray(CrateParams {
                size,
                wall_thickness: t,
                floor_thickness: tf,
            }),
        ] {
            let o = assert_solid(&spec);
            assert!(rel_close(o.volume(), expected, 1e-12), "{spec:?}");
        }
    }
}

#[test]
fn bucket_volume_is_outer_minus_inner_frustum() {
    let n = 40;
    let (rb, rt, h, t, tb) = (0.12, 0.16, 0.35, 0.006, 0.01);
    let o = assert_solid(&ObjectSpec::Bucket(BucketParams {
        bottom_radius: rb,
        top_radius: rt,
        height: h,
        wall_thickness: t,
        bottom_thickness: tb,
        segments: n,
    }));
    let frustum = |r1: f64, r2: f64, h: f64| k(n) * h / 3.0 * (r1 * r1 + r1 * r2 + r2 * r2);
    let r_in_bottom = rb + (rt - rb) * tb / h - t;
    let expected = frustum(rb, rt, h) - frustum(r_in_bottom, rt - t, h - tb);
    assert!(
        rel_close(o.volume(), expected, 1e-12),
        "{} vs {expected}",
        o.volume()
    );
}

#[test]
fn pipe_volume_is_an_annular_prism() {
    let n = 30;
    let o = assert_solid(&ObjectSpec::Pipe(PipeParams {
        outer_radius: 0.05,
        inner_radius: 0.042,
        length: 0.8,
        segments: n,
    }));
    let expected = k(n) * (0.05f64.powi(2) - 0.042f64.powi(2)) * 0.8;
    assert!(rel_close(o.volume(), expected, 1e-12));
    assert!((o.center_of_mass() - Point3::new(0.0, 0.0, 0.4)).norm() < 1e-12);
}

#[test]
fn tub_volume_matches_simpson() {
    let ([x, y], f, h, t, tf) = ([0.5, 0.3], 0.04, 0.25, 0.008, 0.01);
    let o = assert_solid(&ObjectSpec::Tub(TubParams {
        bottom_size: [x, y],
        flare: f,
        height: h,
        wall_thickness: t,
        floor_thickness: tf,
    }));
    // Cross-section area is quadratic in the offset, which is linear in z: Simpson is exact.
    let area = |d: f64| (x + 2.0 * d) * (y + 2.0 * d);
    let simpson =
        |d0: f64, d1: f64, h: f64| h / 6.0 * (area(d0) + 4.0 * area(0.5 * (d0 + d1)) + area(d1));
    let expected = simpson(0.0, f, h) - simpson(f * tf / h - t, f - t, h - tf);
    assert!(
        rel_close(o.volume(), expected, 1e-12),
        "{} vs {expected}",
        o.volume()
    );
}

#[test]
fn bottle_volume_lies_between_body_and_enclosing_prisms() {
    let p = BottleParams {
        body_radius: 0.035,
        body_height: 0.12,
        shoulder_height: 0.03,
        neck_radius: 0.012,
        neck_height: 0.03,
        segments: 48,
    };
    let o = assert_solid(&ObjectSpec::Bottle(p.clone()));
    let body = k(48) * p.body_radius.powi(2) * p.body_height;
    let neck = k(48) * p.neck_radius.powi(2) * (p.shoulder_height + p.neck_height);
    let outer = k(48) * p.body_radius.powi(2) * (p.body_height + p.shoulder_height) + neck;
    assert!(body + neck < o.volume() && o.volume() < outer);
}

#[test]
fn specs_round_trip_through_toml_and_json() {
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..40 {
        for spec in [
            random_single_arm(None, &mut rng),
            random_dual_arm(None, &mut rng),
        ] {
            let toml_text = toml::to_string(&spec).unwrap();
            assert!(
                toml_text.contains(&format!("kind = \"{}\"", spec.kind())),
                "{toml_text}"
            );
            assert_eq!(toml::from_str::<ObjectSpec>(&toml_text).unwrap(), spec);
            // serde_json's default float parser may be one ulp off (no `float_roundtrip`
            // feature in the workspace), so compare the JSON round trip through its volume.
            let json = serde_json::to_string(&spec).unwrap();
            let back: ObjectSpec = serde_json::from_str(&json).unwrap();
            assert_eq!(back.kind(), spec.kind());
            let (v0, v1) = (
                spec.mesh().unwrap().signed_volume(),
                back.mesh().unwrap().signed_volume(),
            );
            assert!(rel_close(v1, v0, 1e-12), "{json}");
        }
    }
    // Segment counts default to 48.
    let s: ObjectSpec =
        toml::from_str("kind = \"cylinder\"\nradius = 0.03\nheight = 0.1\n").unwrap();
    assert_eq!(
        s,
        ObjectSpec::Cylinder(CylinderParams {
            radius: 0.03,
            height: 0.1,
            segments: 48
        })
    );
}
