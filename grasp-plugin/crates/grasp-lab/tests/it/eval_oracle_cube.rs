//! The oracle-based measures end to end on one cube with four known holding grasps.
//!
//! * `eval::sampler_ceiling`: without a kernel every sample set lands on the grasps and holds;
//!   a 3 cm translation kernel throws the exact draws off the cube.
//! * `eval::denoise_error`: the exact ε puts level-1 estimates back on their grasps, an
//!   untrained network does not, and objects without a positive are left out.
//!
//! Both give the same result for the same seed.

use std::path::PathBuf;

use grasp_core::object::{BoxParams, Object, ObjectSpec, SampleOptions};
use grasp_core::robot::Gripper;
use grasp_lab::denoise_error::denoise_errors;
use grasp_lab::sampler_ceiling::{Bandwidth, sampler_ceiling};
use grasp_priors::{DdpmSchedule, EpsNet, GraspGenConfig, ObjectGrasps, inference_device};
use grasp_train::data::training_set::LoadedObject;
use manifolds::{LieGroup, SE3, SO3};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// A 4 cm cube of 500 kg/m³ (32 g) centred at the origin, with four grasps from below: finger
/// pads at the centre, closing along x or y (yaw 0, 90, 180, 270°).
fn cube() -> LoadedObject {
    let spec = ObjectSpec::Box(BoxParams {
        size: [0.04, 0.04, 0.04],
    });
    let object = Object::from_spec(&spec, 500.0).unwrap();
    let cloud = object
        .sample_surface(&SampleOptions::new(512), &mut StdRng::seed_from_u64(1))
        .unwrap()
        .points()
        .iter()
        .map(|p| [p.x as f32, p.y as f32, p.z as f32])
        .collect();
    let gripper = Gripper::franka_hand();
    let grasps: Vec<SE3> = (0..4)
        .map(|k| {
            SE3::new(
                SO3::exp(&Vector3::new(
                    0.0,
                    0.0,
                    k as f64 * std::f64::consts::FRAC_PI_2,
                )),
                Vector3::new(0.0, 0.0, -gripper.finger_center_z),
            )
        })
        .collect();
    LoadedObject {
        id: "cube".into(),
        object,
        grasps: ObjectGrasps {
            cloud,
            labels: vec![true; grasps.len()],
            grasps,
            pairs: Vec::new(),
        },
        file: PathBuf::from("cube.json"),
    }
}

#[test]
fn the_sweep_holds_on_the_points_and_loses_exact_draws_to_a_wide_kernel() {
    let objects = [cube()];
    let config = GraspGenConfig::default();
    let schedule = DdpmSchedule::new(&config.schedule);
    let bandwidths = [
        Bandwidth {
            translation_m: 0.0,
            rotation_rad: 0.0,
        },
        Bandwidth {
            translation_m: 0.03,
            rotation_rad: 0.0,
        },
    ];
    let mut calls = 0;
    let run = |calls: &mut usize| {
        sampler_ceiling(
            &objects,
            &schedule,
            config.kappa,
            &Gripper::franka_hand(),
            &bandwidths,
            1,
            12,
            5,
            &mut || *calls += 1,
        )
        .unwrap()
    };
    let result = run(&mut calls);
    assert_eq!(calls, 2, "one progress call per object and bandwidth");
    assert_eq!((result.objects, result.objects_without_positives), (1, 0));
    assert_eq!(result.rows.len(), 2);
    let [points, wide] = [&result.rows[0], &result.rows[1]];
    // On the points: exact draws are the grasps themselves, and DDPM with their exact ε ends
    // within 1e-3 of one of them (the oracle's own test), so all of them hold.
    assert_eq!(points.density_hold_rate, 1.0, "{points:?}");
    assert_eq!(points.ddpm_hold_rate, 1.0, "{points:?}");
    assert_eq!(points.fit_hold_rate, 1.0, "{points:?}");
    // A 3 cm kernel per axis moves most exact draws by more than the cube's half-width:
    // the fingers close beside the cube or collide with it.
    assert!(wide.density_hold_rate < 0.5, "{wide:?}");
    let again = run(&mut calls);
    assert_eq!(
        serde_json::to_string(&again).unwrap(),
        serde_json::to_string(&result).unwrap()
    );
}

#[test]
fn the_exact_noise_removes_most_level_one_noise_and_an_untrained_network_does_not() {
    let mut empty = cube();
    empty.id = "no positives".into();
    empty.grasps.labels = vec![false; empty.grasps.grasps.len()];
    let objects = [cube(), empty];
    let config = GraspGenConfig {
        head: vec![32, 32],
        ..GraspGenConfig::default()
    };
    let net = EpsNet::new(&config, 1, &inference_device()).unwrap();
    let run = |calls: &mut usize| {
        denoise_errors(&objects, &net, &config, 40, 3, &mut || *calls += 1).unwrap()
    };
    let mut calls = 0;
    let result = run(&mut calls);
    assert_eq!(
        calls, 2,
        "one progress call per object, with or without positives"
    );
    assert_eq!((result.objects, result.draws_per_object), (1, 40));
    assert_eq!(result.levels.len(), config.schedule.num_steps);
    let first = &result.levels[0];
    assert_eq!(first.level, 1);
    // All four grasps share one translation, so the exact ε removes level 1's translation noise
    // entirely. They are 90° apart in yaw against 30° of noise per rotation component, so
    // its posterior gives a neighbour some weight and the rotation is off by a few degrees.
    assert!(first.oracle.median_translation_mm < 0.1, "{first:?}");
    assert!(first.oracle.median_rotation_deg < 10.0, "{first:?}");
    // An untrained network removes much less of the rotation noise.
    assert!(
        first.network.median_rotation_deg > 3.0 * first.oracle.median_rotation_deg,
        "{first:?}"
    );
    assert!(first.network_worse_in_rotation > 0.9, "{first:?}");
    // Noise grows with the level, and so does the oracle's error.
    let last = result.levels.last().unwrap();
    assert!(
        last.oracle.median_rotation_deg > 3.0 * first.oracle.median_rotation_deg,
        "{last:?}"
    );
    let again = run(&mut calls);
    assert_eq!(
        serde_json::to_string(&again).unwrap(),
        serde_json::to_string(&result).unwrap()
    );
    assert!(denoise_errors(&objects, &net, &config, 0, 3, &mut || ()).is_err());
}
