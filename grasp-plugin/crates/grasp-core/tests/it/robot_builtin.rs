//! Shipped Panda and UR5e: documented FK values, Jacobian vs finite differences, IK recovery,
//! determinism, spheres, dual-arm assignment.

use grasp_core::robot::{Frame, IkConfig, Robot, builtin, dual_assign, so3_log};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn random_q(robot: &Robot, rng: &mut StdRng) -> Vec<f64> {
    robot
        .chain()
        .variables()
        .iter()
        .map(|v| {
            let (lo, hi) = v.sampling_range();
            rng.random_range(lo..hi)
        })
        .collect()
}

fn random_base(rng: &mut StdRng) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-0.5..0.5),
        ),
        UnitQuaternion::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        ),
    )
}

#[test]
fn panda_flange_at_zero_matches_franka_documentation() {
    let p = builtin::panda();
    let f = p.fk_flange(&Isometry3::identity(), &[0.0; 7]).unwrap();
    assert!(
        (f.translation.vector - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-12,
        "{f}"
    );
    // Flange Z points down, X along base X.
    let r = f.rotation.to_rotation_matrix().into_inner();
    assert!(
        (r - Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))).norm() < 1e-12,
        "{r}"
    );
    // The tool (gripper base) is the flange rotated +45° about its Z.
    let t = p.fk_tool(&Isometry3::identity(), &[0.0; 7]).unwrap();
    let expect =
        f * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4);
    assert!(
        t.rotation.angle_to(&expect.rotation) < 1e-12
            && (t.translation.vector - f.translation.vector).norm() < 1e-15
    );
    // The TCP is 0.1034 m further along the approach axis (down).
    let tcp = p
        .tcp_pose(&Isometry3::identity(), &[0.0; 7])
        .unwrap()
        .unwrap();
    assert!((tcp.translation.vector - Vector3::new(0.088, 0.0, 0.926 - 0.1034)).norm() < 1e-12);
}

#[test]
fn panda_home_pose_has_downward_approach() {
    let p = builtin::panda();
    let t = p.fk_tool(&Isometry3::identity(), p.home()).unwrap();
    let z = t.rotation * Vector3::z();
    assert!((z - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-9, "{z}");
    // Known ready-pose flange position (0.307, 0, 0.590) in Franka's base frame.
    let f = p.fk_flange(&Isometry3::identity(), p.home()).unwrap();
    assert!(
        (f.translation.vector - Vector3::new(0.3069, 0.0, 0.5903)).norm() < 1e-3,
        "{}",
        f.translation.vector
    );
}

#[test]
fn ur5e_tool0_at_zero_matches_dh() {
    let u = builtin::ur5e();
    let f = u.fk_flange(&Isometry3::identity(), &[0.0; 6]).unwrap();
    assert!(
        (f.translation.vector - Vector3::new(-0.8172, -0.2329, 0.0628)).norm() < 1e-12,
        "{f}"
    );
    // Standard-DH T_06 at q = 0: x0, z0→-y (tool points along -Y of the base).
    let r = f.rotation.to_rotation_matrix().into_inner();
    let expect = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
    assert!((r - expect).norm() < 1e-12, "{r}");
    // Mount is identity: TCP 0.1558 m along tool0 Z (the 2F-85's pinch point, see gripper.rs).
    let tcp = u
        .tcp_pose(&Isometry3::identity(), &[0.0; 6])
        .unwrap()
        .unwrap();
    assert!(
        (tcp.translation.vector - Vector3::new(-0.8172, -0.2329 - 0.1558, 0.0628)).norm() < 1e-12
    );
}

#[test]
fn jacobian_matches_finite_differences_on_random_configurations() {
    let mut rng = StdRng::seed_from_u64(7);
    for robot in [builtin::panda(), builtin::ur5e()] {
        for _ in 0..50 {
            let q = random_q(&robot, &mut rng);
            let base = Frame::from_isometry(&random_base(&mut rng));
            let mut jac = vec![Vector6::zeros(); robot.dof()];
            let t = robot.fk_tool_jacobian_into(&base, &q, &mut jac).unwrap();
            assert_eq!(t, robot.fk_tool_frame(&base, &q).unwrap());
            let h = 1e-6;
            for i in 0..robot.dof() {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[i] += h;
                qm[i] -= h;
                let tp = robot.fk_tool_frame(&base, &qp).unwrap();
                let tm = robot.fk_tool_frame(&base, &qm).unwrap();
                let v = (tp.pos - tm.pos) / (2.0 * h);
                let w = so3_log(&(tp.rot * tm.rot.transpose())) / (2.0 * h);
                let fd = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
                assert!(
                    (jac[i] - fd).norm() < 1e-6,
                    "{} col {i}: {:?} vs {:?}",
                    robot.name(),
                    jac[i],
                    fd
                );
            }
        }
    }
}

fn check_ik_recovery(robot: &Robot, n: usize, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let base = random_base(&mut rng);
    let qs: Vec<Vec<f64>> = (0..n).map(|_| random_q(robot, &mut rng)).collect();
    let targets = robot.fk_tool_batch(&base, &qs).unwrap();
    let cfg = IkConfig {
        seed,
        ..IkConfig::default()
    };
    let sols = robot.ik_batch(&base, &targets, &cfg).unwrap();
    let mut ok = 0;
    for (sol, target) in sols.iter().zip(&targets) {
        assert!(
            robot.chain().within_limits(&sol.q),
            "IK left the joint limits"
        );
        // Reported residuals are those of FK(q).
        let t = robot.fk_tool(&base, &sol.q).unwrap();
        let pe = (target.translation.vector - t.translation.vector).norm();
        let re = so3_log(
            &(target.rotation.to_rotation_matrix().into_inner()
                * t.rotation.to_rotation_matrix().into_inner().transpose()),
        )
        .norm();
        assert!(
            (pe - sol.pos_err).abs() < 1e-9 && (re - sol.rot_err).abs() < 1e-9,
            "{pe} {re} vs {sol:?}"
        );
        assert!((sol.weighted - (cfg.w_pos * pe + cfg.w_rot * re)).abs() < 1e-9);
        assert_eq!(sol.reachable, pe <= 0.01 && re <= 2f64.to_radians());
        ok += usize::from(sol.reachable);
    }
    let rate = ok as f64 / n as f64;
    eprintln!(
        "{}: IK recovered {ok}/{n} = {:.2}%",
        robot.name(),
        100.0 * rate
    );
    assert!(
        rate >= 0.99,
        "{}: only {ok}/{n} targets recovered",
        robot.name()
    );
    // Same seed → same output, independent of the thread count.
    let again = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| robot.ik_batch(&base, &targets, &cfg).unwrap());
    assert_eq!(again, sols);
}

#[test]
fn panda_ik_recovers_random_reachable_targets() {
    check_ik_recovery(&builtin::panda(), 1000, 11);
}

#[test]
fn ur5e_ik_recovers_random_reachable_targets() {
    check_ik_recovery(&builtin::ur5e(), 1000, 12);
}

#[test]
fn ik_warm_start_converges_immediately() {
    let p = builtin::panda();
    let mut rng = StdRng::seed_from_u64(3);
    let q = random_q(&p, &mut rng);
    let target = p.fk_tool(&Isometry3::identity(), &q).unwrap();
    let sol = p
        .ik_from(&Isometry3::identity(), &target, &IkConfig::default(), &q)
        .unwrap();
    assert!(
        sol.converged && sol.iterations == 1 && sol.start == 0,
        "{sol:?}"
    );
}

#[test]
fn dual_assign_prefers_the_feasible_assignment() {
    let p = builtin::panda();
    let left = Isometry3::translation(0.0, 0.6, 0.0);
    let right = Isometry3::translation(0.0, -0.6, 0.0);
    // Targets just in front of each arm: ~0.45 m from its own base, > 1 m from the other's.
    let t_left = p.fk_tool(&left, p.home()).unwrap();
    let t_right = p.fk_tool(&right, p.home()).unwrap();
    let cfg = IkConfig::default();
    let a = dual_assign([(&p, &left), (&p, &right)], [&t_right, &t_left], &cfg).unwrap();
    assert!(a.swapped, "{a:?}");
    assert!(a.solutions[0].reachable && a.solutions[1].reachable);
    assert!(a.total < a.other_total);
    let b = dual_assign([(&p, &left), (&p, &right)], [&t_left, &t_right], &cfg).unwrap();
    assert!(!b.swapped);
    assert_eq!(a.total, b.total);
}

/// Polylines (in chain-frame coordinates) along the physical centre lines of the links.
/// Panda: each chain-frame origin, then the foot of the common normal on the next joint axis
/// (Franka's links follow the DH common normals). UR5e: the tubes run offset along the joint
/// axes (upper arm at +0.138 m, forearm at +0.007 m, wrist 1 at +0.1333 m).
fn skeleton(robot: &Robot, frames: &[Frame]) -> Vec<Vec<Vector3<f64>>> {
    let at = |k: usize, x: f64, y: f64, z: f64| frames[k].transform_vec(&Vector3::new(x, y, z));
    if robot.name() == "panda" {
        let mut line = vec![frames[0].pos];
        for k in 1..frames.len() - 1 {
            let (p, z, n) = (
                frames[k].pos,
                frames[k + 1].rot.column(2).into_owned(),
                frames[k + 1].pos,
            );
            line.push(p);
            line.push(n + z * (p - n).dot(&z));
        }
        line.push(frames[frames.len() - 1].pos);
        vec![line]
    } else {
        vec![
            vec![at(1, 0.0, 0.0, 0.0), at(1, 0.0, 0.0, 0.1625)],
            vec![
                at(2, 0.0, 0.0, 0.0),
                at(2, 0.0, 0.0, 0.138),
                at(2, -0.425, 0.0, 0.138),
                at(2, -0.425, 0.0, 0.007),
            ],
            vec![
                at(3, 0.0, 0.0, 0.007),
                at(3, -0.3922, 0.0, 0.007),
                at(3, -0.3922, 0.0, 0.1333),
            ],
            vec![at(5, 0.0, 0.0, 0.0), at(5, 0.0, 0.0, 0.0997)],
            vec![at(6, 0.0, 0.0, 0.0), at(6, 0.0, 0.0, 0.0996)],
        ]
    }
}

/// The union of the robot's spheres must cover the link centre lines in any configuration, and
/// the gripper spheres the approach axis from the flange to the (closed) fingertips.
#[test]
fn spheres_cover_the_skeleton() {
    let mut rng = StdRng::seed_from_u64(5);
    for robot in [builtin::panda(), builtin::ur5e()] {
        let radii = robot.sphere_radii();
        assert_eq!(radii.len(), robot.num_spheres());
        for k in 0..50 {
            let q = if k == 0 {
                robot.home().to_vec()
            } else {
                random_q(&robot, &mut rng)
            };
            let base = random_base(&mut rng);
            let g = robot.gripper().unwrap();
            // Closed fingers: then the approach axis up to the fingertips is solid.
            let centres = robot.sphere_centres(&base, &q, g.min_opening).unwrap();
            let mut frames = vec![Frame::identity(); robot.chain().num_frames()];
            robot
                .chain()
                .frames_into(&Frame::from_isometry(&base), &q, &mut frames)
                .unwrap();
            let tool = robot.fk_tool(&base, &q).unwrap();
            let mut lines = skeleton(&robot, &frames);
            lines.push(vec![
                tool.translation.vector,
                (tool * nalgebra::Point3::new(0.0, 0.0, g.fingertip_depth - 0.005)).coords,
            ]);
            for (li, line) in lines.iter().enumerate() {
                for (seg, w) in line.windows(2).enumerate() {
                    for s in 0..=20 {
                        let p = w[0] + (w[1] - w[0]) * (s as f64 / 20.0);
                        let covered = centres
                            .iter()
                            .zip(&radii)
                            .any(|(c, r)| (p - c.coords).norm() <= *r);
                        assert!(
                            covered,
                            "{}: line {li} segment {seg} step {s} not covered at q={q:?}",
                            robot.name()
                        );
                    }
                }
            }
        }
        // Batch output equals per-configuration output.
        let qs: Vec<Vec<f64>> = (0..5).map(|_| random_q(&robot, &mut rng)).collect();
        let flat = robot
            .sphere_centres_batch(&Isometry3::identity(), &qs, 0.02)
            .unwrap();
        for (i, q) in qs.iter().enumerate() {
            let one = robot
                .sphere_centres(&Isometry3::identity(), q, 0.02)
                .unwrap();
            assert_eq!(
                &flat[i * robot.num_spheres()..(i + 1) * robot.num_spheres()],
                &one[..]
            );
        }
        assert!(
            robot
                .sphere_centres(&Isometry3::identity(), robot.home(), 0.5)
                .is_err(),
            "opening beyond stroke"
        );
    }
}

#[test]
fn link_poses_include_attached_links() {
    let p = builtin::panda();
    let poses = p.link_poses(&Isometry3::identity(), &[0.0; 7]).unwrap();
    let hand = p.chain().link_index("panda_hand").unwrap();
    let flange = p.chain().link_index("panda_link8").unwrap();
    assert!((poses[hand].translation.vector - poses[flange].translation.vector).norm() < 1e-12);
    let rel = poses[flange].inverse() * poses[hand];
    let expect = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_4);
    assert!(rel.rotation.angle_to(&expect) < 1e-12);
    let batch = p
        .link_poses_batch(&Isometry3::identity(), &[[0.0; 7]])
        .unwrap();
    assert_eq!(batch[0], poses);
}
