//! The chain built from a URDF: merging of fixed links, the Baxter URDF against the project's
//! model file, and the errors for chains that cannot be built.

mod common;

use approx::assert_relative_eq;
use flextraj_dynamics::{Chain, Error, Inertia, Payload, Transform};
use nalgebra::{Matrix3, Vector3};
use std::path::PathBuf;

fn shared_urdf() -> Option<PathBuf> {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models/baxter/baxter.urdf");
    if path.exists() {
        Some(path)
    } else {
        println!("note: {} not found, test skipped", path.display());
        None
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn assert_inertia_close(a: &Inertia, b: &Inertia, what: &str) {
    let (ma, mb) = (a.matrix(), b.matrix());
    assert!(
        (ma - mb).amax() <= 1e-12 * (1.0 + mb.amax()),
        "{what}: {ma} vs {mb}"
    );
}

fn assert_transform_close(a: &Transform, b: &Transform, what: &str) {
    assert!((a.rotation() - b.rotation()).amax() <= 1e-12, "{what}");
    assert!(
        (a.translation() - b.translation()).amax() <= 1e-12,
        "{what}"
    );
}

#[test]
#[allow(clippy::approx_constant)] // the URDF's own figure for left_w1's lower limit
fn baxter_urdf_agrees_with_model_file() {
    let Some(path) = shared_urdf() else { return };
    let xml = std::fs::read_to_string(&path).unwrap();
    let from_urdf = Chain::from_urdf_str(&xml, "left_arm_mount", "left_hand").unwrap();
    let from_file = Chain::from_toml_str(common::BAXTER_LEFT_ARM).unwrap();

    let names: Vec<&str> = from_urdf.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]
    );
    assert_eq!(from_urdf.root_link(), from_file.root_link());
    assert_inertia_close(from_urdf.root_inertia(), from_file.root_inertia(), "root");
    assert_eq!(from_urdf.root_merged().len(), from_file.root_merged().len());
    assert_eq!(from_urdf.dof(), from_file.dof());
    for (i, (ju, jf)) in from_urdf
        .joints()
        .iter()
        .zip(from_file.joints())
        .enumerate()
    {
        assert_eq!(ju.name, jf.name);
        assert_eq!(ju.parent, jf.parent, "joint {i}");
        assert_eq!(
            ju.parent,
            i.checked_sub(1),
            "a chain: joint {i}'s parent is body {}",
            i as i64 - 1
        );
        assert_transform_close(&ju.origin, &jf.origin, &ju.name);
        assert!((ju.axis - jf.axis).amax() <= 1e-12);
        assert!(close(ju.lower, jf.lower, 1e-12) && close(ju.upper, jf.upper, 1e-12));
        assert!(close(ju.velocity_limit, jf.velocity_limit, 1e-12));
    }
    for (bu, bf) in from_urdf.bodies().iter().zip(from_file.bodies()) {
        assert_eq!(bu.name, bf.name);
        assert_inertia_close(&bu.inertia, &bf.inertia, &bu.name);
        assert_eq!(bu.merged.len(), bf.merged.len(), "{}", bu.name);
        for (mu, mf) in bu.merged.iter().zip(&bf.merged) {
            assert_eq!(mu.name, mf.name);
            assert_transform_close(&mu.pose, &mf.pose, &mu.name);
        }
    }

    // Figures typed from the URDF: the joint limits of left_w1, its origin, and the masses.
    let w1 = &from_file.joints()[5];
    assert_eq!(
        (w1.lower, w1.upper, w1.velocity_limit),
        (-1.57079632679, 2.094, 4.0)
    );
    assert_eq!(*w1.origin.translation(), Vector3::new(0.01, 0.0, 0.2707));
    let dummy = 0.0001;
    let masses = [
        5.70044,
        3.22698 + dummy, // + left_upper_elbow_visual
        4.31272,
        2.07206 + dummy, // + left_upper_forearm_visual
        2.24665 + dummy, // + left_arm_itb
        1.60979,
        0.35093 + 0.19125 + 6.0 * dummy, // + left_hand and the six links fixed to it
    ];
    for (b, m) in from_file.bodies().iter().zip(masses) {
        assert_relative_eq!(b.inertia.mass(), m, max_relative = 1e-14);
    }
    let merged: Vec<&str> = from_file.bodies()[6]
        .merged
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(
        merged,
        [
            "left_hand",
            "left_hand_camera",
            "left_hand_camera_axis",
            "left_hand_range",
            "left_hand_accelerometer",
            "left_gripper_base",
            "left_gripper"
        ]
    );
    assert_relative_eq!(from_file.root_inertia().mass(), dummy);

    // The payload frame: left_hand sits 0.11355 m along z of left_wrist.
    let (body, pose) = from_file.link_pose("left_hand").unwrap();
    assert_eq!(body, 6);
    assert_transform_close(
        &pose,
        &Transform::from_translation(Vector3::new(0.0, 0.0, 0.11355)),
        "left_hand",
    );
    assert_eq!(
        from_file.link_pose("left_wrist").unwrap(),
        (6, Transform::identity())
    );
    assert_eq!(
        from_file.root_link_pose("left_arm_mount"),
        Some(Transform::identity())
    );
    assert!(from_file.link_pose("left_arm_mount").is_none());
}

#[test]
fn model_file_round_trips() {
    let chain = Chain::from_toml_str(common::BAXTER_LEFT_ARM).unwrap();
    let again = Chain::from_toml_str(&chain.to_toml().unwrap()).unwrap();
    assert_eq!(chain.joints(), again.joints());
    for (a, b) in chain.bodies().iter().zip(again.bodies()) {
        assert_eq!(a.merged, b.merged);
        assert_inertia_close(&a.inertia, &b.inertia, &a.name);
    }
}

/// A URDF with a moving link `l1` that carries a tool by a fixed joint, and more.
fn small_urdf(extra: &str) -> String {
    format!(
        r#"<robot name="small">
  <link name="base"><inertial><mass value="4"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="plate"><inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="l1">
    <inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0 0.2 0" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/></inertial>
  </link>
  <link name="l2"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="plate_fixed" type="fixed"><parent link="base"/><child link="plate"/><origin xyz="0 0 0.5"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 1"/><axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="1" velocity="2"/></joint>
  <joint name="tool_fixed" type="fixed"><parent link="l1"/><child link="tool"/><origin xyz="0.5 0 0" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="j2" type="continuous"><parent link="tool"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="1 0 0"/></joint>
  {extra}
</robot>"#
    )
}

#[test]
fn fixed_links_are_merged_by_hand() {
    let chain = Chain::from_urdf_str(&small_urdf(""), "base", "l2").unwrap();
    assert_eq!(chain.dof(), 2);
    // The root keeps its own link and the plate fixed to it: 5 kg with COM at z = 0.6/5.
    assert_relative_eq!(chain.root_inertia().mass(), 5.0);
    assert_relative_eq!(
        chain.root_inertia().com(),
        Vector3::new(0.0, 0.0, 0.12),
        epsilon = 1e-15
    );
    assert_eq!(chain.root_merged()[0].name, "plate");
    // l1 carries the tool: the tool frame is turned 90° about z and 0.5 along x, so the tool's
    // COM (0, 0.2, 0) sits at (0.3, 0, 0) in l1 and its principal axes x, y swap.
    let l1 = &chain.bodies()[0];
    assert_eq!(l1.merged[0].name, "tool");
    assert_relative_eq!(l1.inertia.mass(), 3.0);
    let com = (0.1 * 2.0 + 0.3 * 1.0) / 3.0;
    assert_relative_eq!(
        l1.inertia.com(),
        Vector3::new(com, 0.0, 0.0),
        epsilon = 1e-15
    );
    // About the combined COM (on the x axis): I_xx adds nothing from the offsets, I_yy and I_zz
    // gain Σ m d² with d = 0.1 − com and 0.3 − com.
    let shift = 2.0 * (0.1 - com) * (0.1 - com) + 1.0 * (0.3 - com) * (0.3 - com);
    let expected = Matrix3::from_diagonal(&Vector3::new(
        0.01 + 0.005,
        0.02 + 0.004 + shift,
        0.025 + 0.006 + shift,
    ));
    assert_relative_eq!(l1.inertia.inertia_com(), expected, epsilon = 1e-15);
    // j2 hangs on the tool, so its origin is the tool pose composed with the joint's origin.
    let j2 = &chain.joints()[1];
    assert_eq!(j2.parent, Some(0));
    assert_relative_eq!(
        *j2.origin.translation(),
        Vector3::new(0.5, 0.0, 0.3),
        epsilon = 1e-15
    );
    assert_relative_eq!(j2.axis, Vector3::x());
    // Continuous joints are revolute joints without position limits; a missing velocity limit
    // means none. Axes are normalised.
    assert_eq!(
        (j2.lower, j2.upper, j2.velocity_limit),
        (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY)
    );
    assert_eq!(chain.joints()[0].axis, Vector3::z());
    // Serialises with infinite limits and reads back.
    let again = Chain::from_toml_str(&chain.to_toml().unwrap()).unwrap();
    assert_eq!(again.joints(), chain.joints());
    // Frames: the tool in l1, l2 as its own body.
    let (b, pose) = chain.link_pose("tool").unwrap();
    assert_eq!(b, 0);
    assert_relative_eq!(
        pose.apply_point(&Vector3::new(0.0, 0.2, 0.0)),
        Vector3::new(0.3, 0.0, 0.0),
        epsilon = 1e-15
    );
    assert_eq!(chain.root_link_pose("plate").unwrap().translation().z, 0.5);
}

fn error(xml: &str, root: &str, tip: &str) -> (Error, String) {
    let e = Chain::from_urdf_str(xml, root, tip).unwrap_err();
    let text = e.to_string();
    (e, text)
}

#[test]
fn urdf_errors_name_the_item() {
    let xml = small_urdf("");
    let (e, text) = error(&xml, "base", "l3");
    assert!(matches!(e, Error::UnknownLink { .. }), "{text}");
    assert!(text.contains("'l3'"), "{text}");
    let (e, text) = error(&xml, "bsae", "l2");
    assert!(
        matches!(e, Error::UnknownLink { .. }) && text.contains("'bsae'"),
        "{text}"
    );

    // The tip above the root, and two links on different branches.
    let (e, text) = error(&xml, "l2", "base");
    assert!(matches!(e, Error::NotJoined { .. }), "{text}");
    assert!(text.contains("'base'") && text.contains("'l2'"), "{text}");
    let (e, _) = error(&xml, "plate", "l2");
    assert!(matches!(e, Error::NotJoined { .. }));

    // A prismatic joint on the path.
    let prismatic = small_urdf(
        r#"<link name="slider"/><joint name="slide" type="prismatic"><parent link="l2"/><child link="slider"/><axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#,
    );
    let (e, text) = error(&prismatic, "base", "slider");
    assert!(matches!(e, Error::UnsupportedJoint { .. }), "{text}");
    assert!(
        text.contains("'slide'") && text.contains("prismatic"),
        "{text}"
    );

    // A moving joint branching off the path is left out with its links, with a warning that
    // names it.
    let branch = small_urdf(
        r#"<link name="finger"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
        <joint name="finger_joint" type="revolute"><parent link="l1"/><child link="finger"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#,
    );
    let (chain, warnings) = Chain::from_urdf_str_frozen(&branch, "base", "l2", &[]).unwrap();
    assert_eq!(chain.dof(), 2);
    assert_relative_eq!(chain.bodies()[0].inertia.mass(), 3.0);
    assert!(chain.link_pose("finger").is_none());
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0].joint == "finger_joint" && warnings[0].message.contains("'l1'"),
        "{}",
        warnings[0]
    );
    // With the finger as tip, the other moving branch (j2) is left out instead.
    let (chain, warnings) = Chain::from_urdf_str_frozen(&branch, "base", "finger", &[]).unwrap();
    assert_eq!(chain.joints()[1].name, "finger_joint");
    assert!(
        warnings.len() == 1 && warnings[0].joint == "j2",
        "{warnings:?}"
    );

    // Root = tip, and a tip joined to the root by fixed joints only, have their own message.
    let (e, text) = error(&xml, "l1", "l1");
    assert!(matches!(e, Error::NoJoints { .. }), "{text}");
    assert!(text.contains("same link"), "{text}");
    let (e, text) = error(&xml, "base", "plate");
    assert!(matches!(e, Error::NoJoints { .. }), "{text}");

    // A link or a joint defined twice.
    let twice = small_urdf(r#"<link name="l2"/>"#);
    let (e, text) = error(&twice, "base", "l2");
    assert!(matches!(e, Error::DuplicateName { .. }), "{text}");
    assert!(text.contains("'l2'"), "{text}");
    let twice = small_urdf(
        r#"<link name="extra"/><joint name="j1" type="fixed"><parent link="l2"/><child link="extra"/></joint>"#,
    );
    let (e, text) = error(&twice, "base", "l2");
    assert!(
        matches!(e, Error::DuplicateName { .. }) && text.contains("'j1'"),
        "{text}"
    );

    // A link with two parents.
    let two_parents = small_urdf(
        r#"<joint name="again" type="fixed"><parent link="base"/><child link="l2"/></joint>"#,
    );
    let (e, text) = error(&two_parents, "base", "l2");
    assert!(
        matches!(e, Error::NotATree { .. }) && text.contains("'l2'"),
        "{text}"
    );

    // A loop below the root (the root's own parent joint hangs on its child).
    let looped = small_urdf(
        r#"<joint name="back" type="fixed"><parent link="l2"/><child link="base"/></joint>"#,
    );
    let (e, text) = error(&looped, "base", "l2");
    assert!(
        matches!(e, Error::NotATree { .. }) && text.contains("loop"),
        "{text}"
    );

    let (e, _) = error("<robot name='x'><link", "a", "b");
    assert!(matches!(e, Error::UrdfParse(_)));
}

#[test]
fn payload_at_link() {
    let chain = Chain::from_urdf_str(&small_urdf(""), "base", "l2").unwrap();
    let pose = Transform::from_translation(Vector3::new(0.0, 0.0, 0.1));
    let p = Payload::at_link(&chain, "tool", pose, 3.0, Matrix3::identity()).unwrap();
    assert_eq!(p.body, 0);
    // The tool's z = 0.1 point is 0.1 above (0.5, 0, 0) in l1.
    assert_relative_eq!(
        *p.pose.translation(),
        Vector3::new(0.5, 0.0, 0.1),
        epsilon = 1e-15
    );
    assert_relative_eq!(
        p.inertia().com(),
        Vector3::new(0.5, 0.0, 0.1),
        epsilon = 1e-15
    );
    let e = Payload::at_link(&chain, "plate", pose, 3.0, Matrix3::identity()).unwrap_err();
    assert!(
        matches!(e, Error::PayloadOnBase { .. }) && e.to_string().contains("'plate'"),
        "{e}"
    );
    let e = Payload::at_link(&chain, "nowhere", pose, 3.0, Matrix3::identity()).unwrap_err();
    assert!(
        matches!(e, Error::LinkNotInChain { .. }) && e.to_string().contains("'nowhere'"),
        "{e}"
    );
}
