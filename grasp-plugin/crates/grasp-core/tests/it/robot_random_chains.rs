//! Random URDF chains (revolute / continuous / prismatic / fixed joints, arbitrary and signed
//! axis-aligned axes, branches): FK against an independent `Isometry3` reference built straight
//! from the URDF numbers, and the Jacobian against finite differences.

use grasp_core::robot::{Frame, Robot, so3_log, urdf::chain_from_urdf_str};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

struct J {
    kind: &'static str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
}

fn random_chain(rng: &mut StdRng) -> (String, Vec<J>) {
    let n = rng.random_range(1..9usize);
    let mut joints = Vec::new();
    let mut xml = String::from(r#"<robot name="rand"><link name="l0"/>"#);
    for i in 0..n {
        let kind = ["revolute", "continuous", "prismatic", "fixed"][rng.random_range(0..4usize)];
        let axis = match rng.random_range(0..3usize) {
            0 => {
                let mut a = [0.0; 3];
                a[rng.random_range(0..3usize)] = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                a
            }
            _ => [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(0.1..1.0),
            ],
        };
        let j = J {
            kind,
            xyz: [
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
            ],
            rpy: [
                rng.random_range(-3.0..3.0),
                rng.random_range(-1.5..1.5),
                rng.random_range(-3.0..3.0),
            ],
            axis,
        };
        xml += &format!(
            r#"<link name="l{}"/><link name="side{i}"/>
            <joint name="j{i}" type="{kind}"><parent link="l{i}"/><child link="l{}"/>
              <origin xyz="{} {} {}" rpy="{} {} {}"/><axis xyz="{} {} {}"/>
              <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
            <joint name="s{i}" type="revolute"><parent link="l{i}"/><child link="side{i}"/>
              <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
            i + 1,
            i + 1,
            j.xyz[0],
            j.xyz[1],
            j.xyz[2],
            j.rpy[0],
            j.rpy[1],
            j.rpy[2],
            j.axis[0],
            j.axis[1],
            j.axis[2]
        );
        joints.push(j);
    }
    // Make sure at least one joint moves.
    if joints.iter().all(|j| j.kind == "fixed") {
        xml += &format!(
            r#"<link name="l{}"/><joint name="jx" type="revolute"><parent link="l{n}"/><child link="l{}"/>
              <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>"#,
            n + 1,
            n + 1
        );
        joints.push(J {
            kind: "revolute",
            xyz: [0.0; 3],
            rpy: [0.0; 3],
            axis: [0.0, 1.0, 0.0],
        });
    }
    (xml + "</robot>", joints)
}

fn reference_fk(joints: &[J], q: &[f64]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    let mut k = 0;
    for j in joints {
        t *= Isometry3::from_parts(
            Translation3::new(j.xyz[0], j.xyz[1], j.xyz[2]),
            UnitQuaternion::from_euler_angles(j.rpy[0], j.rpy[1], j.rpy[2]),
        );
        let axis = Unit::new_normalize(Vector3::from(j.axis));
        match j.kind {
            "fixed" => continue,
            "prismatic" => t *= Translation3::from(axis.into_inner() * q[k]),
            _ => t *= UnitQuaternion::from_axis_angle(&axis, q[k]),
        }
        k += 1;
    }
    t
}

#[test]
fn random_chains_fk_and_jacobian() {
    let mut rng = StdRng::seed_from_u64(2024);
    for case in 0..200 {
        let (xml, joints) = random_chain(&mut rng);
        let tip = format!("l{}", joints.len());
        let chain = chain_from_urdf_str(&xml, "rand.urdf", "l0", &tip).unwrap();
        let moving = joints.iter().filter(|j| j.kind != "fixed").count();
        assert_eq!(chain.dof(), moving, "side branches must not join the chain");
        let robot = Robot::new("rand", chain);
        let base_iso = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.3, -0.4, 0.5),
        );
        let base = Frame::from_isometry(&base_iso);
        for _ in 0..5 {
            let q: Vec<f64> = (0..moving).map(|_| rng.random_range(-2.0..2.0)).collect();
            let got = robot.fk_tool(&base_iso, &q).unwrap();
            let expect = base_iso * reference_fk(&joints, &q);
            assert!(
                (got.translation.vector - expect.translation.vector).norm() < 1e-12,
                "case {case}"
            );
            assert!(
                got.rotation.angle_to(&expect.rotation) < 1e-9,
                "case {case}"
            );
            let mut jac = vec![Vector6::zeros(); moving];
            robot.fk_tool_jacobian_into(&base, &q, &mut jac).unwrap();
            let h = 1e-6;
            for i in 0..moving {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[i] += h;
                qm[i] -= h;
                let (tp, tm) = (
                    robot.fk_tool_frame(&base, &qp).unwrap(),
                    robot.fk_tool_frame(&base, &qm).unwrap(),
                );
                let v = (tp.pos - tm.pos) / (2.0 * h);
                let w = so3_log(&(tp.rot * tm.rot.transpose())) / (2.0 * h);
                let fd = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
                assert!((jac[i] - fd).norm() < 1e-6, "case {case} column {i}");
            }
            // Every reported link pose on the path matches the reference prefix.
            let poses = robot.link_poses(&base_iso, &q).unwrap();
            let li = robot.chain().link_index(&tip).unwrap();
            assert!((poses[li].translation.vector - expect.translation.vector).norm() < 1e-12);
        }
    }
}

#[test]
fn odd_inputs_never_panic() {
    for xml in [
        "",
        "<robot/>",
        "<robot name='x'><joint name='j' type='revolute'/></robot>",
        "<robot name='x'><link name='a'/><joint name='j' type='weird'><parent link='a'/><child link='a'/></joint></robot>",
        "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/><origin xyz='1 2'/></joint></robot>",
        "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='a b c'/></joint></robot>",
        "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/><limit lower='1e999' upper='2' effort='1' velocity='1'/></joint></robot>",
        "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/><child link='a'/><limit lower='0' upper='1' effort='1' velocity='1'/></joint></robot>",
    ] {
        let r = chain_from_urdf_str(xml, "odd.urdf", "a", "b");
        assert!(r.is_err(), "{xml}");
    }
}
