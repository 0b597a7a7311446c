//! Hand-computable checks on a 2-link planar arm (and small variants) written inline as URDF.

use grasp_core::robot::{
    Frame, IkConfig, JointKind, Robot, RobotError, so3_log, urdf::chain_from_urdf_str,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};

const L1: f64 = 1.0;
const L2: f64 = 0.5;

/// Two revolute joints about +Z, links of 1.0 m and 0.5 m along X, tip fixed at the end.
const PLANAR: &str = r#"<robot name="planar">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="1.0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
  <joint name="jt" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
</robot>"#;

fn planar_fk(q1: f64, q2: f64) -> (f64, f64, f64) {
    (
        L1 * q1.cos() + L2 * (q1 + q2).cos(),
        L1 * q1.sin() + L2 * (q1 + q2).sin(),
        q1 + q2,
    )
}

fn planar() -> Robot {
    Robot::new(
        "planar",
        chain_from_urdf_str(PLANAR, "planar.urdf", "base", "tip").unwrap(),
    )
}

/// Central finite-difference Jacobian of the tool frame (world linear; world angular via Log).
fn fd_jacobian(robot: &Robot, base: &Frame, q: &[f64]) -> Vec<Vector6<f64>> {
    let h = 1e-6;
    (0..q.len())
        .map(|i| {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[i] += h;
            qm[i] -= h;
            let tp = robot.fk_tool_frame(base, &qp).unwrap();
            let tm = robot.fk_tool_frame(base, &qm).unwrap();
            let v = (tp.pos - tm.pos) / (2.0 * h);
            let w = so3_log(&(tp.rot * tm.rot.transpose())) / (2.0 * h);
            Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
        })
        .collect()
}

fn assert_jacobian_matches_fd(robot: &Robot, base: &Frame, q: &[f64], tol: f64) {
    let mut jac = vec![Vector6::zeros(); robot.dof()];
    robot.fk_tool_jacobian_into(base, q, &mut jac).unwrap();
    let fd = fd_jacobian(robot, base, q);
    for (i, (a, b)) in jac.iter().zip(&fd).enumerate() {
        assert!(
            (a - b).norm() < tol,
            "column {i}: analytic {a:?} vs fd {b:?} at q={q:?}"
        );
    }
}

#[test]
fn planar_fk_at_known_angles() {
    let r = planar();
    assert_eq!(r.dof(), 2);
    for &(q1, q2) in &[
        (0.0, 0.0),
        (std::f64::consts::FRAC_PI_2, 0.0),
        (0.3, -1.1),
        (-2.0, 2.5),
    ] {
        let t = r.fk_tool(&Isometry3::identity(), &[q1, q2]).unwrap();
        let (x, y, yaw) = planar_fk(q1, q2);
        assert!((t.translation.vector - Vector3::new(x, y, 0.0)).norm() < 1e-12);
        let expect = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        assert!(t.rotation.angle_to(&expect) < 1e-12);
    }
    // Link poses: l2 sits at the elbow.
    let poses = r.link_poses(&Isometry3::identity(), &[0.5, 0.2]).unwrap();
    let i = r.chain().link_index("l2").unwrap();
    assert!(
        (poses[i].translation.vector - Vector3::new(0.5f64.cos(), 0.5f64.sin(), 0.0)).norm()
            < 1e-12
    );
}

#[test]
fn planar_jacobian_analytic_and_fd() {
    let r = planar();
    let (q1, q2) = (0.4, 0.7);
    let (_, j) = r
        .fk_tool_jacobian(&Isometry3::identity(), &[q1, q2])
        .unwrap();
    let (s1, c1, s12, c12) = (q1.sin(), q1.cos(), (q1 + q2).sin(), (q1 + q2).cos());
    let expect = nalgebra::Matrix6x2::new(
        -L1 * s1 - L2 * s12,
        -L2 * s12,
        L1 * c1 + L2 * c12,
        L2 * c12,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
        1.0,
    );
    assert!((&j - expect).norm() < 1e-12, "{j}");
    let base = Frame::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, 0.1, -0.7]);
    assert_jacobian_matches_fd(&r, &base, &[q1, q2], 1e-6);
}

#[test]
fn planar_ik_recovers_known_answer() {
    let r = planar();
    let base = Isometry3::from_parts(
        Translation3::new(0.2, 0.1, -0.3),
        UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
    );
    let q_true = [0.3, 0.9];
    let target = r.fk_tool(&base, &q_true).unwrap();
    let sol = r.ik(&base, &target, &IkConfig::default()).unwrap();
    assert!(sol.converged && sol.reachable, "{sol:?}");
    // Position + yaw determine (q1, q2) uniquely for this arm.
    assert!(
        (sol.q[0] - q_true[0]).abs() < 1e-3 && (sol.q[1] - q_true[1]).abs() < 1e-3,
        "{:?}",
        sol.q
    );
    // An unreachable target (3 m away) is reported as such, with honest residuals.
    let far = Isometry3::translation(3.0, 0.0, 0.0);
    let sol = r
        .ik(&Isometry3::identity(), &far, &IkConfig::default())
        .unwrap();
    assert!(!sol.reachable && !sol.converged);
    assert!((sol.pos_err - 1.5).abs() < 1e-3, "{}", sol.pos_err);
}

#[test]
fn prismatic_mimic_and_general_axes_jacobian_fd() {
    // j1 revolute about a skewed axis, j2 prismatic, j3 mimics j1 with multiplier -2 and offset.
    let xml = r#"<robot name="mix">
      <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/><axis xyz="0.3 -0.2 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
        <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
      <joint name="j3" type="revolute"><parent link="c"/><child link="d"/>
        <origin xyz="0 0.2 0" rpy="-0.5 0 0"/><axis xyz="0 1 0"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="j1" multiplier="-2" offset="0.1"/></joint>
      <joint name="j4" type="continuous"><parent link="d"/><child link="e"/>
        <origin xyz="0.1 0.1 0.1"/><axis xyz="0 0 -1"/></joint>
    </robot>"#;
    let chain = chain_from_urdf_str(xml, "mix.urdf", "a", "e").unwrap();
    assert_eq!(chain.dof(), 3, "j3 follows j1, so it is not a variable");
    assert_eq!(chain.joints().len(), 4);
    assert_eq!(chain.variables()[2].kind, JointKind::Continuous);
    assert!(chain.variables()[2].lower.is_infinite());
    assert_eq!(chain.mimics().len(), 1);
    let r = Robot::new("mix", chain);
    let base = Frame::from_xyz_rpy([0.0, 0.5, 0.0], [0.0, 0.0, 1.0]);
    for q in [[0.2, 0.1, 0.5], [-1.0, -0.3, 2.0], [2.5, 0.4, -3.0]] {
        assert_jacobian_matches_fd(&r, &base, &q, 1e-6);
    }
    // The mimic relation really acts: the same arm with j3 independent, driven at −2·q1 + 0.1,
    // reaches the same pose.
    let free = xml.replace(r#"<mimic joint="j1" multiplier="-2" offset="0.1"/>"#, "");
    let rf = Robot::new(
        "free",
        chain_from_urdf_str(&free, "free.urdf", "a", "e").unwrap(),
    );
    assert_eq!(rf.dof(), 4);
    let (q1, q2, q4) = (0.7, -0.2, 1.3);
    let t = r.fk_tool_frame(&Frame::identity(), &[q1, q2, q4]).unwrap();
    let tf = rf
        .fk_tool_frame(&Frame::identity(), &[q1, q2, -2.0 * q1 + 0.1, q4])
        .unwrap();
    assert!((t.pos - tf.pos).norm() < 1e-12 && (t.rot - tf.rot).norm() < 1e-12);
}

#[test]
fn wrong_lengths_and_non_finite_inputs_are_errors() {
    let r = planar();
    assert!(matches!(
        r.fk_tool(&Isometry3::identity(), &[0.1]),
        Err(RobotError::DofMismatch {
            expected: 2,
            got: 1
        })
    ));
    assert!(matches!(
        r.fk_tool(&Isometry3::identity(), &[0.1, f64::NAN]),
        Err(RobotError::NonFiniteInput { .. })
    ));
    let mut bad = Isometry3::identity();
    bad.translation.x = f64::INFINITY;
    assert!(matches!(
        r.ik(&Isometry3::identity(), &bad, &IkConfig::default()),
        Err(RobotError::NonFiniteInput { .. })
    ));
    let cfg = IkConfig {
        num_starts: 0,
        ..IkConfig::default()
    };
    assert!(matches!(
        r.ik(&Isometry3::identity(), &Isometry3::identity(), &cfg),
        Err(RobotError::InvalidConfig { .. })
    ));
    assert!(
        r.fk_tool_batch(&Isometry3::identity(), &[vec![0.0, 0.0], vec![0.0]])
            .is_err()
    );
}

#[test]
fn ik_config_serde_roundtrip_with_defaults() {
    let cfg: IkConfig = serde_json::from_str(r#"{"num_starts": 3, "damping": 0.1}"#).unwrap();
    assert_eq!(cfg.num_starts, 3);
    assert_eq!(cfg.max_iters, IkConfig::default().max_iters);
    let back: IkConfig = serde_json::from_str(&serde_json::to_string(&cfg).unwrap()).unwrap();
    assert_eq!(back, cfg);
    assert!(
        serde_json::from_str::<IkConfig>(r#"{"num_start": 3}"#).is_err(),
        "typos are rejected"
    );
}
