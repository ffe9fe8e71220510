//! Hostile scenarios and URDFs: extra array elements, wrong types, missing files, duplicated
//! names, root = tip, and a real robot's URDF with moving fingers below the tip.

use flextraj::scenario::{Origin, Scenario, ScenarioFile, BUILTIN_SCENARIO};
use std::path::PathBuf;

fn edited(from: &str, to: &str) -> Result<Scenario, String> {
    assert!(
        BUILTIN_SCENARIO.contains(from),
        "'{from}' not in the scenario"
    );
    let text = BUILTIN_SCENARIO.replacen(from, to, 1);
    let file = ScenarioFile::parse(&text, &Origin::Builtin).map_err(|e| e.to_string())?;
    Scenario::build(file, Origin::Builtin).map_err(|e| e.to_string())
}

fn refused(from: &str, to: &str, expect: &[&str]) {
    let e = edited(from, to).map(|_| ()).expect_err(to);
    for word in expect {
        assert!(e.contains(word), "'{to}': message lacks '{word}': {e}");
    }
    for rust in ["untagged", "PerJoint", "PerAxis", "f64", "Vec<", "enum"] {
        assert!(!e.contains(rust), "'{to}': Rust type name '{rust}' in: {e}");
    }
}

#[test]
fn fixed_size_arrays_refuse_extra_elements() {
    refused(
        "eta = [0.04, 0.05, 0.02, 0.3]",
        "eta = [0.04, 0.05, 0.02, 0.3, 9.0]",
        &["eta", "invalid length 5", "exactly 4 numbers [v, a, j, s]"],
    );
    refused(
        "gravity = [0.0, 0.0, 0.0]",
        "gravity = [0.0, 0.0, -9.81, 1.0]",
        &["gravity", "invalid length 4", "exactly 3"],
    );
    refused(
        "mount = { xyz = [1.0, 0.0, 2.5]",
        "mount = { xyz = [1.0, 0.0, 2.5, 7.0]",
        &["xyz", "invalid length 4", "exactly 3"],
    );
    refused(
        "rpy = [0.0, 0.0, 0.0] }\n",
        "rpy = [0.0, 0.0] }\n",
        &["rpy", "invalid length 2", "[roll, pitch, yaw]"],
    );
    refused(
        "body = { cylinder = { mass = 6600.0, radius = 1.5, length = 5.0 } }",
        "body = { box = { mass = 6600.0, size = [1.0, 2.0, 3.0, 4.0] } }",
        &["size", "invalid length 4"],
    );
    refused(
        "body = { cylinder = { mass = 6600.0, radius = 1.5, length = 5.0 } }",
        "body = { inertia = { mass = 6600.0, inertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 5.0] } }",
        &["inertia", "invalid length 7", "exactly 6 numbers"],
    );
    refused(
        "body = { cylinder = { mass = 6600.0, radius = 1.5, length = 5.0 } }",
        "body = { inertia = { mass = 6600.0, com = [0.0, 0.0], inertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0] } }",
        &["com", "invalid length 2"],
    );
    // The right lengths still load, integers included.
    let s = edited(
        "body = { cylinder = { mass = 6600.0, radius = 1.5, length = 5.0 } }",
        "body = { box = { mass = 6600, size = [1, 2, 3] } }",
    )
    .unwrap();
    assert_eq!(s.model.base().inertia.mass(), 6600.0);
}

#[test]
fn wrong_types_are_explained_without_rust_type_names() {
    refused(
        "stiffness = [843.0, 843.0, 843.0, 843.0, 250.0, 250.0, 250.0]",
        "stiffness = \"843\"",
        &[
            "stiffness",
            "a number (for every joint) or a list of numbers",
        ],
    );
    refused(
        "stiffness = [843.0, 843.0, 843.0, 843.0, 250.0, 250.0, 250.0]",
        "stiffness = [843.0, \"x\"]",
        &["stiffness", "a number"],
    );
    refused(
        "motor_torque = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0]",
        "motor_torque = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0]\nbase_force = [200.0, 200.0]",
        &[
            "base_force",
            "invalid length 2",
            "a list of 3 numbers [x, y, z]",
        ],
    );
    refused(
        "motor_torque = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0]",
        "motor_torque = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0]\nbase_torque = \"big\"",
        &["base_torque", "a number (for every axis)"],
    );
    refused(
        "  [-0.41, -1.6, 2.37, 0.68, 1.62, -0.16, 1.9],\n",
        "  \"start\",\n",
        &["waypoint"],
    );
    // A single number and a list of 7 per joint, and one or three per axis, still load.
    let s = edited(
        "motor_torque = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0]",
        "motor_torque = 75\nbase_force = [1, 2.5, 3]\nbase_torque = 9",
    )
    .unwrap();
    assert_eq!(s.limits.base_force, Some([1.0, 2.5, 3.0]));
    assert_eq!(s.limits.base_torque, Some([9.0; 3]));
    assert_eq!(s.limits.motor_torque, Some(vec![75.0; 7]));
}

#[test]
fn a_path_that_does_not_move_is_an_error() {
    let e = edited(
        "  [-0.98, -1.12, 2.78, 0.09, 2.02, 0.2, 2.59],\n",
        "  [-0.41, -1.6, 2.37, 0.68, 1.62, -0.16, 1.9],\n",
    )
    .map(|_| ())
    .unwrap_err();
    assert!(
        e.contains("path.waypoints") && e.contains("does not move"),
        "{e}"
    );
}

#[test]
fn too_many_waypoints_are_refused_before_the_path_is_built() {
    let row = "[-0.41, -1.6, 2.37, 0.68, 1.62, -0.16, 1.9],\n";
    let many = row.repeat(flextraj::limits::MAX_WAYPOINTS + 1);
    let e = edited("  [-0.41, -1.6, 2.37, 0.68, 1.62, -0.16, 1.9],\n", &many)
        .map(|_| ())
        .unwrap_err();
    assert!(
        e.contains("MAX_WAYPOINTS") && e.contains("waypoints"),
        "{e}"
    );
}

/// A fresh folder under the system's temporary directory.
fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flextraj-hostile-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_missing_model_file_is_called_a_model_file() {
    let dir = temp_dir("model");
    let path = dir.join("s.toml");
    std::fs::write(
        &path,
        BUILTIN_SCENARIO.replace("builtin:baxter_left_arm", "no_such_model.toml"),
    )
    .unwrap();
    let e = Scenario::load(Some(&path)).unwrap_err().to_string();
    assert!(
        e.contains("model file")
            && e.contains("no_such_model.toml")
            && !e.contains("scenario file"),
        "{e}"
    );
}

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.05"/><mass value="MASS"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn link(name: &str, mass: f64) -> String {
    format!(
        r#"<link name="{name}">{}</link>"#,
        INERTIAL.replace("MASS", &mass.to_string())
    )
}

/// A Panda-like URDF: three revolute joints from panda_link0 to panda_link3, a fixed
/// panda_link8 and panda_hand, two prismatic fingers below the hand, and a revolute camera
/// branching off panda_link1 (off the path). Masses: links 1 kg each except the hand (0.7 kg),
/// fingers 0.015 kg, camera 0.2 kg.
fn panda_like() -> String {
    let mut x = String::from("<robot name=\"panda_like\">\n");
    for (name, mass) in [
        ("panda_link0", 3.0),
        ("panda_link1", 1.0),
        ("panda_link2", 1.0),
        ("panda_link3", 1.0),
        ("panda_link8", 0.0),
        ("panda_hand", 0.7),
        ("panda_leftfinger", 0.015),
        ("panda_rightfinger", 0.015),
        ("camera", 0.2),
    ] {
        x += &link(name, mass);
        x += "\n";
    }
    let revolute = |name: &str, parent: &str, child: &str, xyz: &str, axis: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/><limit lower="-2.8" upper="2.8" effort="87" velocity="2.1"/></joint>"#
        )
    };
    x += &revolute(
        "panda_joint1",
        "panda_link0",
        "panda_link1",
        "0 0 0.333",
        "0 0 1",
    );
    x += &revolute(
        "panda_joint2",
        "panda_link1",
        "panda_link2",
        "0 0 0",
        "0 1 0",
    );
    x += &revolute(
        "panda_joint3",
        "panda_link2",
        "panda_link3",
        "0 0 0.316",
        "0 0 1",
    );
    x += &revolute("camera_pan", "panda_link1", "camera", "0.1 0 0", "0 0 1");
    x += r#"<joint name="panda_joint8" type="fixed"><parent link="panda_link3"/><child link="panda_link8"/><origin xyz="0 0 0.107"/></joint>
<joint name="panda_hand_joint" type="fixed"><parent link="panda_link8"/><child link="panda_hand"/><origin xyz="0 0 0" rpy="0 0 -0.785398163397"/></joint>
<joint name="panda_finger_joint1" type="prismatic"><parent link="panda_hand"/><child link="panda_leftfinger"/><origin xyz="0 0 0.0584"/><axis xyz="0 1 0"/><limit effort="20" lower="0.0" upper="0.04" velocity="0.2"/></joint>
<joint name="panda_finger_joint2" type="prismatic"><parent link="panda_hand"/><child link="panda_rightfinger"/><origin xyz="0 0 0.0584"/><axis xyz="0 -1 0"/><limit effort="20" lower="0.0" upper="0.04" velocity="0.2"/></joint>
</robot>
"#;
    x
}

fn panda_scenario(dir: &std::path::Path, robot_extra: &str, urdf: &str) -> PathBuf {
    std::fs::write(dir.join("panda.urdf"), urdf).unwrap();
    let text = format!(
        r#"name = "panda-like"
[robot]
urdf = "panda.urdf"
root = "panda_link0"
tip = "panda_hand"
gravity = [0.0, 0.0, -9.81]
{robot_extra}
[drives]
stiffness = 1000.0
gear_ratio = 50.0
motor_inertia = 1e-4
motor_damping = 1.0
[base]
mode = "fixed"
body = {{ box = {{ mass = 100.0, size = [1.0, 1.0, 1.0] }} }}
[path]
waypoints = [[0.0, 0.1, 0.0], [0.5, 0.4, -0.3]]
[profile]
eta = [0.2, 0.5, 2.0, 10.0]
[control]
rate = 500.0
"#
    );
    let path = dir.join("panda.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn fingers_below_the_tip_are_frozen_and_branches_left_out() {
    let dir = temp_dir("panda");
    let path = panda_scenario(&dir, "", &panda_like());
    let s = Scenario::load(Some(&path)).unwrap();
    assert_eq!(
        s.joint_names,
        ["panda_joint1", "panda_joint2", "panda_joint3"]
    );
    // The tip body holds link 3, link 8, the hand and both fingers; the camera is left out.
    let chain = s.model.chain();
    let tip = chain.bodies().last().unwrap();
    assert!((tip.inertia.mass() - (1.0 + 0.7 + 0.03)).abs() < 1e-12);
    assert!((chain.bodies()[0].inertia.mass() - 1.0).abs() < 1e-12);
    assert!(chain.link_pose("camera").is_none());
    // One warning per decision, naming the joint.
    assert_eq!(s.warnings.len(), 3, "{:?}", s.warnings);
    for joint in ["panda_finger_joint1", "panda_finger_joint2", "camera_pan"] {
        assert!(
            s.warnings.iter().any(|w| w.contains(&format!("'{joint}'"))),
            "no warning names {joint}: {:?}",
            s.warnings
        );
    }
    assert!(s
        .warnings
        .iter()
        .any(|w| w.contains("frozen at 0 m (default)")));
    // At zero both fingers sit 0.0584 m above the hand.
    let (b, pose) = chain.link_pose("panda_leftfinger").unwrap();
    assert_eq!(b, 2);
    let hand = chain.link_pose("panda_hand").unwrap().1;
    let offset = hand.inverse() * pose;
    assert!((offset.translation() - nalgebra::Vector3::new(0.0, 0.0, 0.0584)).norm() < 1e-12);

    // A frozen position from the scenario: the left finger 0.03 m along its axis +y.
    let path = panda_scenario(
        &dir,
        "frozen = { panda_finger_joint1 = 0.03 }",
        &panda_like(),
    );
    let s = Scenario::load(Some(&path)).unwrap();
    let chain = s.model.chain();
    let hand = chain.link_pose("panda_hand").unwrap().1;
    let offset = hand.inverse() * chain.link_pose("panda_leftfinger").unwrap().1;
    assert!(
        (offset.translation() - nalgebra::Vector3::new(0.0, 0.03, 0.0584)).norm() < 1e-12,
        "{:?}",
        offset.translation()
    );
    assert!(s
        .warnings
        .iter()
        .any(|w| w.contains("'panda_finger_joint1'") && w.contains("frozen at 0.03 m")));

    // A frozen position for a joint that is not below the tip is refused by name.
    let path = panda_scenario(&dir, "frozen = { panda_joint2 = 0.1 }", &panda_like());
    let e = Scenario::load(Some(&path)).unwrap_err().to_string();
    assert!(
        e.contains("'panda_joint2'") && e.contains("below the tip"),
        "{e}"
    );
    // The model plans: its feedforward is built from the frozen chain.
    let s = Scenario::load(Some(&panda_scenario(&dir, "", &panda_like()))).unwrap();
    let ff = flextraj::feedforward::Feedforward::new(&s.model, &s.path, s.base_mode).unwrap();
    let profile = flextraj::profile::Profile::new(s.profile_kind, s.eta, 1.0).unwrap();
    let plan = flextraj::plan::sample(&ff, &profile, s.rate).unwrap();
    assert!(plan.t.len() > 20);
}

#[test]
fn urdf_root_equal_to_tip_and_duplicated_names_have_their_own_messages() {
    let dir = temp_dir("urdf");
    let path = panda_scenario(&dir, "", &panda_like());
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("tip = \"panda_hand\"", "tip = \"panda_link0\"");
    std::fs::write(&path, text).unwrap();
    let e = Scenario::load(Some(&path)).unwrap_err().to_string();
    assert!(
        e.contains("same link") && !e.contains("values given"),
        "{e}"
    );

    let twice = panda_like().replace(
        "</robot>",
        &format!("{}\n</robot>", link("panda_link2", 5.0)),
    );
    let path = panda_scenario(&dir, "", &twice);
    let e = Scenario::load(Some(&path)).unwrap_err().to_string();
    assert!(e.contains("'panda_link2'") && e.contains("twice"), "{e}");
}

#[test]
fn the_testbed_scenario_refuses_extra_elements_too() {
    let text = std::fs::read_to_string("scenarios/testbed.toml").unwrap();
    assert!(toml::from_str::<flextraj::testbed::Scenario>(&text).is_ok());
    let bad = text.replace(
        "eta_shape = [0.04, 0.05, 0.02, 0.3]",
        "eta_shape = [0.04, 0.05, 0.02, 0.3, 1.0]",
    );
    assert_ne!(bad, text);
    let e = toml::from_str::<flextraj::testbed::Scenario>(&bad)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("eta_shape") && e.contains("invalid length 5"),
        "{e}"
    );
}
