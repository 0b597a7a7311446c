use grasp_plugin::physics::*;
use grasp_plugin::robot::Gripper;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn down_at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
}
fn brief(r: &HoldResult) -> String {
    format!("ok={} fail={:?} w={:?} closed={:.4} pulls={:?} steps={}", r.success, r.failure, r.grippers.iter().map(|g| (g.closed_width, g.final_width)).collect::<Vec<_>>(), r.close_displacement, r.pulls.iter().map(|p| (p.max_displacement*1000.0).round()/1000.0).collect::<Vec<_>>(), r.steps)
}

#[test]
fn scratch() {
    let g = Gripper::franka_hand();
    let mut cfg = HoldConfig::default();
    cfg.stop_at_first_failure = false;
    let zc = g.finger_center_z;
    let bx = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).unwrap();
    let mut parts = vec![(Isometry3::translation(0.0, 0.0, 0.0025), ObjectShape::Cuboid { half_extents: Vector3::new(0.3, 0.2, 0.0025) })];
    for s in [1.0, -1.0] {
        parts.push((Isometry3::translation(s * 0.295, 0.0, 0.025), ObjectShape::Cuboid { half_extents: Vector3::new(0.005, 0.2, 0.02) }));
        parts.push((Isometry3::translation(0.0, s * 0.195, 0.025), ObjectShape::Cuboid { half_extents: Vector3::new(0.29, 0.005, 0.02) }));
    }
    let tray = HoldObject::new(&ObjectShape::Compound(parts), 1.0, None).unwrap();
    let sp = HoldObject::sphere(0.03, 0.1).unwrap();
    for freq in [100.0, 300.0, 1000.0, 3000.0] {
      for zeta in [1.0, 10.0] {
        cfg.contact_frequency = freq; cfg.contact_damping_ratio = zeta;
        println!("==== f={freq} zeta={zeta}");
        let t = std::time::Instant::now();
        let r = hold_test_single(&bx, &g, &Isometry3::translation(0.0, 0.0, -zc), &cfg).unwrap();
        println!("box {:?} {}", t.elapsed(), brief(&r));
        let r = hold_test_single(&bx, &g, &Isometry3::translation(0.005, 0.003, -zc), &cfg).unwrap();
        println!("box off {}", brief(&r));
        for d in [0.0, 0.01, 0.02, 0.026] {
            let r = hold_test_single(&sp, &g, &Isometry3::translation(0.0, 0.0, -d - g.fingertip_depth), &cfg).unwrap();
            println!("sphere d={d} {}", brief(&r));
        }
        let tip_z = 0.015;
        let p1 = down_at(0.295, 0.0, tip_z + g.fingertip_depth);
        let p2 = down_at(-0.295, 0.0, tip_z + g.fingertip_depth);
        let r = hold_test_single(&tray, &g, &p1, &cfg).unwrap();
        println!("tray single {}", brief(&r));
        let t = std::time::Instant::now();
        let r = hold_test_dual(&tray, [&g, &g], &[p1, p2], &cfg).unwrap();
        println!("tray dual {:?} {}", t.elapsed(), brief(&r));
      }
    }
}
