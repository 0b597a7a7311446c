//! Bad parameters give clear errors naming the field; nothing panics on any input.

use grasp_core::object::*;
use nalgebra::Point3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn err(spec: ObjectSpec) -> String {
    spec.mesh().expect_err("should be rejected").to_string()
}

fn mug() -> MugParams {
    MugParams {
        radius: 0.04,
        height: 0.1,
        wall_thickness: 0.005,
        bottom_thickness: 0.007,
        handle_height: 0.07,
        handle_reach: 0.03,
        handle_width: 0.01,
        handle_thickness: 0.012,
        segments: 36,
    }
}

#[test]
fn messages_name_the_field() {
    let e = err(ObjectSpec::Box(BoxParams {
        size: [0.1, -0.2, 0.1],
    }));
    assert_eq!(e, "box.size[1]: must be positive, got -0.2");
    let e = err(ObjectSpec::Mug(MugParams {
        wall_thickness: 0.05,
        ..mug()
    }));
    assert_eq!(
        e,
        "mug.wall_thickness: must be less than radius (0.04), got 0.05"
    );
    let e = err(ObjectSpec::Mug(MugParams {
        wall_thickness: 0.04,
        ..mug()
    }));
    assert!(
        e.starts_with("mug.wall_thickness: must be less than radius"),
        "{e}"
    );
    let e = err(ObjectSpec::Cylinder(CylinderParams {
        radius: f64::NAN,
        height: 0.1,
        segments: 8,
    }));
    assert_eq!(e, "cylinder.radius: must be finite, got NaN");
    let e = err(ObjectSpec::Cylinder(CylinderParams {
        radius: 0.1,
        height: 0.1,
        segments: 2,
    }));
    assert!(e.starts_with("cylinder.segments:"), "{e}");
    let e = err(ObjectSpec::Sphere(SphereParams {
        radius: 0.1,
        segments: 8,
        rings: 2,
    }));
    assert!(e.starts_with("sphere.rings:"), "{e}");
    let e = err(ObjectSpec::Pipe(PipeParams {
        outer_radius: 0.05,
        inner_radius: 0.05,
        length: 1.0,
        segments: 8,
    }));
    assert!(
        e.starts_with("pipe.inner_radius: must be less than outer_radius"),
        "{e}"
    );
    let e = err(ObjectSpec::Bucket(BucketParams {
        bottom_radius: 0.2,
        top_radius: 0.1,
        height: 0.3,
        wall_thickness: 0.01,
        bottom_thickness: 0.01,
        segments: 8,
    }));
    assert!(e.starts_with("bucket.top_radius:"), "{e}");
    let e = err(ObjectSpec::Crate(CrateParams {
        size: [0.4, 0.3, 0.2],
        wall_thickness: 0.15,
        floor_thickness: 0.01,
    }));
    assert!(e.starts_with("crate.wall_thickness:"), "{e}");
    let e = err(ObjectSpec::Tray(CrateParams {
        size: [0.4, 0.3, 0.02],
        wall_thickness: 0.01,
        floor_thickness: 0.02,
    }));
    assert!(e.starts_with("tray.floor_thickness:"), "{e}");
    let e = err(ObjectSpec::Bowl(BowlParams {
        radius: 0.1,
        depth: 0.003,
        wall_thickness: 0.004,
        segments: 8,
        rings: 4,
    }));
    assert!(
        e.starts_with("bowl.wall_thickness: must be less than depth"),
        "{e}"
    );
    let e = err(ObjectSpec::Tub(TubParams {
        bottom_size: [0.4, 0.3],
        flare: -0.01,
        height: 0.2,
        wall_thickness: 0.01,
        floor_thickness: 0.01,
    }));
    assert!(e.starts_with("tub.flare:"), "{e}");
    let e = err(ObjectSpec::Mug(MugParams {
        handle_height: 0.2,
        ..mug()
    }));
    assert!(
        e.starts_with("mug.handle_height: must be at most height"),
        "{e}"
    );
    let e = err(ObjectSpec::Mug(MugParams {
        handle_reach: 0.015,
        ..mug()
    }));
    assert!(e.starts_with("mug.handle_reach:"), "{e}");
    let e = err(ObjectSpec::Bottle(BottleParams {
        body_radius: 0.03,
        body_height: 0.1,
        shoulder_height: 0.02,
        neck_radius: 0.04,
        neck_height: 0.02,
        segments: 16,
    }));
    assert!(
        e.starts_with("bottle.neck_radius: must be less than body_radius"),
        "{e}"
    );
    let e = err(ObjectSpec::Capsule(CapsuleParams {
        radius: 0.03,
        length: 0.0,
        segments: 16,
        rings: 4,
    }));
    assert!(e.starts_with("capsule.length: must be positive"), "{e}");

    let good = ObjectSpec::Box(BoxParams {
        size: [0.1, 0.1, 0.1],
    });
    for d in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = Object::from_spec(&good, d).unwrap_err().to_string();
        assert!(e.starts_with("density:"), "{e}");
    }
}

#[test]
fn schema_errors_name_the_key() {
    let e = toml::from_str::<ObjectSpec>(
        "kind = \"cylinder\"\nradius = 0.03\nheight = 0.1\nheigth = 2\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("heigth"), "{e}");
    let e = toml::from_str::<ObjectSpec>("kind = \"cylinder\"\nradius = 0.03\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("height"), "{e}");
    let e = toml::from_str::<ObjectSpec>("kind = \"teapot\"\nradius = 0.03\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("teapot"), "{e}");
    let e = serde_json::from_str::<ObjectSpec>(r#"{"kind":"box","size":[1,2]}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2"), "{e}");
}

#[test]
fn sampling_inputs_are_checked() {
    let o = Object::from_spec(
        &ObjectSpec::Box(BoxParams {
            size: [0.1, 0.1, 0.1],
        }),
        1.0,
    )
    .unwrap();
    let mut rng = StdRng::seed_from_u64(0);
    let e = o
        .sample_surface(&SampleOptions::new(0), &mut rng)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("sample.count:"), "{e}");
    let e = o
        .sample_surface(&SampleOptions::new(3).with_noise(-0.1), &mut rng)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("sample.noise_sigma:"), "{e}");
    let e = o
        .sample_partial_view(&[], &SampleOptions::new(3), &mut rng)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("cameras:"), "{e}");
    let cams = [Point3::new(1.0, 0.0, 0.0), Point3::new(f64::NAN, 0.0, 0.0)];
    let e = o
        .sample_partial_view(&cams, &SampleOptions::new(3), &mut rng)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("cameras[1]:"), "{e}");
}

/// A value that is usually plausible but often negative, zero, NaN, infinite or huge.
fn wild(rng: &mut StdRng, scale: f64) -> f64 {
    match rng.random_range(0..10) {
        0 => -rng.random_range(0.0..scale),
        1 => 0.0,
        2 => f64::NAN,
        3 => f64::INFINITY,
        4 => 1e300,
        5 => 1e-300,
        _ => rng.random_range(0.0..scale),
    }
}

#[test]
fn fuzzed_parameters_never_panic_and_valid_ones_are_closed() {
    let mut rng = StdRng::seed_from_u64(42);
    let mut built = 0;
    for i in 0..3000 {
        let s = wild(&mut rng, 0.2);
        let mut w = || wild(&mut rng, 0.2);
        let spec = match i % 12 {
            0 => ObjectSpec::Box(BoxParams {
                size: [s, w(), w()],
            }),
            1 => ObjectSpec::Cylinder(CylinderParams {
                radius: s,
                height: w(),
                segments: i % 40,
            }),
            2 => ObjectSpec::Sphere(SphereParams {
                radius: s,
                segments: i % 30,
                rings: i % 17,
            }),
            3 => ObjectSpec::Capsule(CapsuleParams {
                radius: s,
                length: w(),
                segments: i % 30,
                rings: i % 9,
            }),
            4 => ObjectSpec::Bottle(BottleParams {
                body_radius: s,
                body_height: w(),
                shoulder_height: w(),
                neck_radius: w(),
                neck_height: w(),
                segments: i % 30,
            }),
            5 => ObjectSpec::Mug(MugParams {
                radius: s,
                height: w(),
                wall_thickness: w(),
                bottom_thickness: w(),
                handle_height: w(),
                handle_reach: w(),
                handle_width: w(),
                handle_thickness: w(),
                segments: i % 30,
            }),
            6 => ObjectSpec::Bowl(BowlParams {
                radius: s,
                depth: w(),
                wall_thickness: w(),
                segments: i % 30,
                rings: i % 9,
            }),
            7 => ObjectSpec::Crate(CrateParams {
                size: [s, w(), w()],
                wall_thickness: w(),
                floor_thickness: w(),
            }),
            8 => ObjectSpec::Tray(CrateParams {
                size: [s, w(), w()],
                wall_thickness: w(),
                floor_thickness: w(),
            }),
            9 => ObjectSpec::Bucket(BucketParams {
                bottom_radius: s,
                top_radius: w(),
                height: w(),
                wall_thickness: w(),
                bottom_thickness: w(),
                segments: i % 30,
            }),
            10 => ObjectSpec::Pipe(PipeParams {
                outer_radius: s,
                inner_radius: w(),
                length: w(),
                segments: i % 30,
            }),
            _ => ObjectSpec::Tub(TubParams {
                bottom_size: [s, w()],
                flare: w(),
                height: w(),
                wall_thickness: w(),
                floor_thickness: w(),
            }),
        };
        match spec.mesh() {
            Ok(mesh) => {
                // Overflowing sizes (1e300) may give infinite volumes; only check sane ones.
                let v = mesh.signed_volume();
                if v.is_finite() {
                    assert_eq!(mesh.welded().watertight_defect(), None, "{spec:?}");
                    assert!(v > 0.0, "{spec:?}");
                    built += 1;
                }
                let _ = Object::from_spec(&spec, 1.0);
            }
            Err(e) => assert!(e.to_string().starts_with(spec.kind()), "{spec:?}: {e}"),
        }
    }
    assert!(built > 50, "{built}");
}
