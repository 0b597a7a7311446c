//! Malformed robot descriptions give the right error variant, naming the file and element.

use grasp_core::robot::{RobotError, SphereModel, builtin, urdf::chain_from_urdf_str};

fn joint(name: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint>"#
    )
}

fn robot(links: &[&str], joints: &[String]) -> String {
    let mut s = String::from(r#"<robot name="t">"#);
    for l in links {
        s += &format!(r#"<link name="{l}"/>"#);
    }
    for j in joints {
        s += j;
    }
    s + "</robot>"
}

#[test]
fn malformed_xml_passes_urdf_rs_message() {
    let e =
        chain_from_urdf_str("<robot name='x'><link name='a'>", "bad.urdf", "a", "b").unwrap_err();
    match &e {
        RobotError::Urdf {
            source_name,
            message,
        } => {
            assert_eq!(source_name, "bad.urdf");
            assert!(!message.is_empty());
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("bad.urdf"));
    let e = chain_from_urdf_str("not xml at all", "x.urdf", "a", "b").unwrap_err();
    assert!(matches!(e, RobotError::Urdf { .. }), "{e:?}");
}

#[test]
fn missing_links() {
    let xml = robot(&["a", "b"], &[joint("j", "a", "b", "")]);
    let e = chain_from_urdf_str(&xml, "t.urdf", "nope", "b").unwrap_err();
    assert!(
        matches!(&e, RobotError::MissingLink { link, context, .. } if link == "nope" && context == "base link"),
        "{e:?}"
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "nada").unwrap_err();
    assert!(
        matches!(&e, RobotError::MissingLink { link, context, .. } if link == "nada" && context == "tip link"),
        "{e:?}"
    );
    let xml = robot(&["a"], &[joint("j", "a", "ghost", "")]);
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "a").unwrap_err();
    assert!(
        matches!(&e, RobotError::MissingLink { link, context, .. } if link == "ghost" && context.contains("'j'")),
        "{e:?}"
    );
    assert!(e.to_string().contains("t.urdf") && e.to_string().contains("ghost"));
}

#[test]
fn multiple_parents_and_cycles() {
    let xml = robot(
        &["a", "b", "c"],
        &[joint("j1", "a", "c", ""), joint("j2", "b", "c", "")],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "c").unwrap_err();
    assert!(
        matches!(&e, RobotError::MultipleParents { link, first, second, .. } if link == "c" && first == "j1" && second == "j2"),
        "{e:?}"
    );
    let xml = robot(
        &["r", "a", "b"],
        &[joint("j1", "a", "b", ""), joint("j2", "b", "a", "")],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(matches!(e, RobotError::Cycle { .. }), "{e:?}");
}

#[test]
fn tip_not_downstream_and_no_actuated_joints() {
    let xml = robot(
        &["a", "b", "c"],
        &[joint("j1", "a", "b", ""), joint("j2", "a", "c", "")],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "b", "c").unwrap_err();
    assert!(
        matches!(&e, RobotError::NotDownstream { base, tip, .. } if base == "b" && tip == "c"),
        "{e:?}"
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "b", "a").unwrap_err();
    assert!(matches!(e, RobotError::NotDownstream { .. }), "{e:?}");
    let fixed = r#"<robot name="f"><link name="a"/><link name="b"/>
        <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
    let e = chain_from_urdf_str(fixed, "f.urdf", "a", "b").unwrap_err();
    assert!(matches!(e, RobotError::NoActuatedJoints { .. }), "{e:?}");
    let e = chain_from_urdf_str(fixed, "f.urdf", "a", "a").unwrap_err();
    assert!(matches!(e, RobotError::NoActuatedJoints { .. }), "{e:?}");
}

#[test]
fn non_finite_numbers_and_bad_limits() {
    let xml = robot(
        &["a", "b"],
        &[joint("j", "a", "b", "").replace("<axis", r#"<origin xyz="0 NaN 0"/><axis"#)],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(
        matches!(&e, RobotError::NonFinite { element, .. } if element.contains("'j'")),
        "{e:?}"
    );
    let xml = robot(
        &["a", "b"],
        &[joint("j", "a", "b", "").replace(r#"lower="-1""#, r#"lower="nan""#)],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(matches!(e, RobotError::NonFinite { .. }), "{e:?}");
    let xml = robot(
        &["a", "b"],
        &[joint("j", "a", "b", "").replace(r#"lower="-1""#, r#"lower="2""#)],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(
        matches!(&e, RobotError::InvalidLimits { joint, lower, upper, .. } if joint == "j" && *lower == 2.0 && *upper == 1.0),
        "{e:?}"
    );
    let xml = robot(
        &["a", "b"],
        &[joint("j", "a", "b", "").replace(r#"xyz="0 0 1""#, r#"xyz="0 0 0""#)],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(matches!(e, RobotError::ZeroAxis { .. }), "{e:?}");
}

#[test]
fn unsupported_joint_and_unknown_mimic() {
    let xml = robot(
        &["a", "b"],
        &[joint("j", "a", "b", "").replace("revolute", "floating")],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(
        matches!(&e, RobotError::UnsupportedJoint { kind, .. } if kind == "floating"),
        "{e:?}"
    );
    let xml = robot(
        &["a", "b"],
        &[joint("j", "a", "b", r#"<mimic joint="ghost"/>"#)],
    );
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(
        matches!(&e, RobotError::UnknownMimicDriver { driver, .. } if driver == "ghost"),
        "{e:?}"
    );
}

#[test]
fn duplicate_names() {
    let xml = robot(&["a", "b", "a"], &[joint("j", "a", "b", "")]);
    let e = chain_from_urdf_str(&xml, "t.urdf", "a", "b").unwrap_err();
    assert!(
        matches!(e, RobotError::DuplicateName { kind: "link", .. }),
        "{e:?}"
    );
}

#[test]
fn bad_sphere_files() {
    let chain = builtin::panda().chain().clone();
    let e = SphereModel::from_toml_str("[[link]]\nname = 'nope'\nspheres = []", "s.toml", &chain)
        .unwrap_err();
    assert!(
        matches!(&e, RobotError::Spheres { message, .. } if message.contains("nope")),
        "{e:?}"
    );
    let e = SphereModel::from_toml_str("[[link]\n", "s.toml", &chain).unwrap_err();
    assert!(matches!(e, RobotError::Spheres { .. }), "{e:?}");
    let e = SphereModel::from_toml_str(
        "[[link]]\nname = 'panda_link1'\nspheres = [{ center = [0, 0, 0], radius = -1.0 }]",
        "s.toml",
        &chain,
    )
    .unwrap_err();
    assert!(matches!(e, RobotError::Spheres { .. }), "{e:?}");
    let e = SphereModel::from_toml_str(
        "[[link]]\nname = 'panda_link1'\nspheres = [{ center = [0, 0, 0], radius = 0.1, colour = 1 }]",
        "s.toml",
        &chain,
    )
    .unwrap_err();
    assert!(
        matches!(e, RobotError::Spheres { .. }),
        "unknown keys rejected: {e:?}"
    );
    let e = SphereModel::from_toml_str(
        "[[link]]\nname = 'panda_link1'\nspheres = [{ center = [0, nan, 0], radius = 0.1 }]",
        "s.toml",
        &chain,
    )
    .unwrap_err();
    assert!(matches!(e, RobotError::NonFinite { .. }), "{e:?}");
}

#[test]
fn urdf_file_errors_name_the_path() {
    let e = grasp_core::robot::urdf::chain_from_urdf_file("/nonexistent/robot.urdf", "a", "b")
        .unwrap_err();
    assert!(
        matches!(&e, RobotError::Io { source_name, .. } if source_name.contains("robot.urdf")),
        "{e:?}"
    );
}
