//! Inverse kinematics: a goal pose taken from a known configuration is reached to 1e-6 m and
//! 1e-6 rad (checked by forward kinematics of the answer), within the joint limits; an
//! unreachable pose, a start outside the limits and an unknown link are clear errors.

use flextraj::ik::{frame_pose, solve, IkFrame, IkSettings};
use flextraj::scenario::Scenario;
use flextraj::study::{ik, IkOptions};
use std::path::Path;

fn case1() -> Scenario {
    Scenario::load(Some(Path::new("scenarios/case1_free.toml"))).unwrap()
}

#[test]
fn a_pose_of_a_known_configuration_is_reached() {
    let sc = case1();
    let goal = sc.file.path.waypoints[1].clone();
    for frame in [IkFrame::Payload, IkFrame::Link("left_hand".into())] {
        let target = frame_pose(&sc.model, &frame, &goal).unwrap();
        let s = solve(
            &sc.model,
            &frame,
            &target,
            &sc.file.path.waypoints[0],
            &IkSettings::default(),
        )
        .expect("reached");
        let x = frame_pose(&sc.model, &frame, &s.q).unwrap();
        let dp = (x.translation() - target.translation()).norm();
        let dr = (x.rotation() - target.rotation()).norm();
        assert!(dp < 1e-6 && dr < 1e-6, "{frame:?}: {dp} m, {dr}");
        for (q, j) in s.q.iter().zip(sc.model.chain().joints()) {
            assert!(*q >= j.lower && *q <= j.upper);
        }
    }
}

#[test]
fn the_study_call_takes_xyz_and_rpy() {
    let sc = case1();
    let goal = sc.file.path.waypoints[1].clone();
    let target = frame_pose(&sc.model, &IkFrame::Payload, &goal).unwrap();
    let r = nalgebra::Rotation3::from_matrix(target.rotation());
    let (roll, pitch, yaw) = r.euler_angles();
    let t = target.translation();
    let out = ik(
        &sc,
        &IkOptions {
            link: None,
            xyz: [t.x, t.y, t.z],
            rpy: [roll, pitch, yaw],
            start: None,
        },
    )
    .unwrap();
    assert!(out.position_error < 1e-6 && out.rotation_error < 1e-6);
    let x = frame_pose(&sc.model, &IkFrame::Payload, &out.q).unwrap();
    assert!((x.translation() - t).norm() < 1e-6);
}

#[test]
fn bad_goals_are_clear_errors() {
    let sc = case1();
    let opts = |xyz: [f64; 3]| IkOptions {
        link: None,
        xyz,
        rpy: [0.0; 3],
        start: None,
    };
    let e = ik(&sc, &opts([100.0, 0.0, 0.0])).unwrap_err().to_string();
    assert!(e.contains("goal pose") && e.contains("out of reach"), "{e}");
    let mut o = opts([2.0, 0.0, 3.0]);
    o.start = Some(vec![0.0, -0.6, 0.0, -1.0, 0.0, 0.6, 0.0]);
    let e = ik(&sc, &o).unwrap_err().to_string();
    assert!(
        e.contains("left_e1") && e.contains("within its limits"),
        "{e}"
    );
    let mut o = opts([2.0, 0.0, 3.0]);
    o.link = Some("no_such_link".into());
    let e = ik(&sc, &o).unwrap_err().to_string();
    assert!(e.contains("'no_such_link'"), "{e}");
    let e = ik(&sc, &opts([f64::NAN, 0.0, 0.0]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("goal xyz") && e.contains("finite"), "{e}");
}
