//! Robots as ROS-Industrial ships them (`tests/data/ros-industrial/`, source and licence there):
//! the controller's robot frame and the flange frame are found the way the controller and ROS-I
//! define them, checked against values written independently of the code (the L-axis heights
//! published for each arm, ROS-I's own `tool0`).

use cadpath::robot::{FlangeRule, FrameRule, Robot};
use nalgebra::Vector3;

fn urdf(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ros-industrial")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Removes the element `<tag name="NAME" …>…</tag>` (or the self-closing form) from `text`.
fn remove_element(text: &str, tag: &str, name: &str) -> String {
    let open = format!("<{tag} name=\"{name}\"");
    let Some(start) = text.find(&open) else {
        return text.to_string();
    };
    let rest = &text[start..];
    let end = if rest[..rest.find('>').unwrap()].ends_with('/') {
        rest.find('>').unwrap() + 1
    } else {
        let close = format!("</{tag}>");
        rest.find(&close).unwrap() + close.len()
    };
    format!("{}{}", &text[..start], &text[start + end..])
}

/// L-axis heights above the mounting face, as the `base` links of ROS-I give them and the arms'
/// data sheets state (GP7 330 mm, GP12/MH12 450 mm, GP50 540 mm).
const HEIGHTS: [(&str, f64); 4] = [
    ("gp7.urdf", 0.330),
    ("gp12.urdf", 0.450),
    ("mh12.urdf", 0.450),
    ("gp50.urdf", 0.540),
];

#[test]
fn the_robot_frame_is_the_base_link_when_there_is_one() {
    for (file, h) in HEIGHTS {
        let r = Robot::from_urdf_str(&urdf(file), file, None).unwrap();
        assert_eq!(r.frame_rule, FrameRule::Link("base".into()), "{file}");
        assert_eq!(r.flange_rule, FlangeRule::Link("tool0".into()), "{file}");
        let t = r.robot_frame.translation.vector;
        assert!(
            (t - Vector3::new(0.0, 0.0, h)).norm() < 1e-9,
            "{file}: {t:?}"
        );
    }
}

#[test]
fn without_the_base_link_the_l_axis_height_is_computed_from_the_joints() {
    for (file, h) in HEIGHTS {
        let text = remove_element(&urdf(file), "link", "base");
        let text = remove_element(&text, "joint", "base_link-base");
        let r = Robot::from_urdf_str(&text, file, None).unwrap();
        assert_eq!(r.frame_rule, FrameRule::LAxisHeight, "{file}");
        let t = r.robot_frame.translation.vector;
        assert!(
            (t - Vector3::new(0.0, 0.0, h)).norm() < 1e-9,
            "{file}: {t:?}"
        );
    }
    // The MH5 has no `base` link: S at 0.199 m plus the L joint 0.131 m higher (its URDF's
    // joint origins, read by hand).
    let r = Robot::from_urdf_str(&urdf("mh5.urdf"), "mh5", None).unwrap();
    assert_eq!(r.frame_rule, FrameRule::LAxisHeight);
    assert!((r.robot_frame.translation.vector.z - 0.330).abs() < 1e-9);
}

#[test]
fn without_tool0_the_flange_faces_along_the_last_joint_away_from_the_wrist() {
    // MH5: link_t sits 86.5 mm beyond the B axis along X, and T turns about −X: the flange
    // faces +X (forward) in the zero pose, not along link_t's Z.
    let r = Robot::from_urdf_str(&urdf("mh5.urdf"), "mh5", None).unwrap();
    assert!(
        matches!(r.flange_rule, FlangeRule::LastLinkNormal(ref l) if l == "link_t"),
        "{:?}",
        r.flange_rule
    );
    let f = r.fk(&[0.0; 6]);
    let z = f.rotation * Vector3::z();
    assert!((z - Vector3::x()).norm() < 1e-9, "flange Z {z:?}");
}

#[test]
fn the_derived_flange_turns_the_last_link_as_ros_industrial_tool0_does() {
    // GP7 without its tool0: the flange is link_6_t turned so Z is the last joint's axis; its
    // orientation must equal ROS-I's tool0 (rpy π, −π/2, 0 on link_6_t) at any joints.
    let full = urdf("gp7.urdf");
    let with = Robot::from_urdf_str(&full, "gp7", None).unwrap();
    let text = remove_element(&full, "link", "tool0");
    let text = remove_element(&text, "joint", "joint_6_t-tool0");
    // GP7's link_6_t origin is the wrist centre itself, so "away from the wrist" cannot decide the
    // sign: the T axis (−X) is taken as it is, and the link is given its flange axis explicitly.
    let mut without = Robot::from_urdf_str(&text, "gp7", None).unwrap();
    without.set_tool_axis(&Vector3::x()).unwrap();
    for q in [
        [0.0; 6],
        [0.3, -0.2, 0.4, 1.0, -0.7, 2.0],
        [-1.0, 0.5, -0.3, -2.0, 1.2, -0.5],
    ] {
        let a = with.fk(&q).rotation;
        let b = without.fk(&q).rotation;
        assert!(
            a.angle_to(&b) < 1e-6,
            "{q:?}: {:.6} rad apart",
            a.angle_to(&b)
        );
    }
}
