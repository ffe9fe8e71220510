//! The MCAP export read back with the `mcap` crate's reader and decoded with an independent
//! CDR deserialiser: every sample bit for bit, stamps at the control rate, and frames that
//! compose to the forward kinematics of the model.

mod common;

use flextraj::io::{self, FolderKind};
use flextraj::scenario::Scenario;
use flextraj::study::{self, PlanOptions};
use flextraj_dynamics::algorithms::forward_kinematics;
use flextraj_dynamics::Workspace;
use flextraj_profile::Limits;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::collections::HashMap;

#[derive(Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

#[derive(Deserialize)]
struct Header {
    stamp: Time,
    frame_id: String,
}

#[derive(Deserialize)]
struct JointState {
    header: Header,
    name: Vec<String>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    effort: Vec<f64>,
}

#[derive(Deserialize)]
struct Transform {
    translation: [f64; 3],
    rotation: [f64; 4],
}

#[derive(Deserialize)]
struct TransformStamped {
    header: Header,
    child_frame_id: String,
    transform: Transform,
}

#[derive(Deserialize)]
struct TfMessage {
    transforms: Vec<TransformStamped>,
}

#[derive(Deserialize)]
struct StringMessage {
    data: String,
}

fn decode<'de, T: Deserialize<'de>>(data: &'de [u8]) -> T {
    assert_eq!(
        &data[..4],
        &[0, 1, 0, 0],
        "encapsulation: CDR little-endian"
    );
    cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(&data[4..])
        .unwrap()
        .0
}

fn nanos(h: &Header) -> u64 {
    h.stamp.sec as u64 * 1_000_000_000 + u64::from(h.stamp.nanosec)
}

fn isometry(t: &Transform) -> Isometry3<f64> {
    let [x, y, z, w] = t.rotation;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(t.translation)),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

#[test]
fn an_exported_plan_reads_back_sample_for_sample_with_frames_that_compose_to_the_kinematics() {
    let scenario = Scenario::load(None).unwrap();
    let options = PlanOptions {
        eta: Some(Limits {
            v: 0.16,
            a: 0.063,
            j: 0.025,
            s: 352.0,
        }),
        ..PlanOptions::default()
    };
    let outcome = study::plan(&scenario, &options).unwrap();
    let dir = common::scratch_dir("mcap").join("plan");
    io::write_plan_folder(
        &dir,
        FolderKind::Plan,
        &outcome.plan,
        &outcome.profile,
        &outcome.summary,
        &scenario,
        &[],
    )
    .unwrap();
    let recording = study::export(&dir).unwrap();
    let file = dir.with_file_name("plan.mcap");
    io::mcap::write(&recording, &file).unwrap();
    let bytes = std::fs::read(&file).unwrap();

    let plan = &outcome.plan;
    let n = plan.n;
    let mut topics: HashMap<String, Vec<(u64, Vec<u8>)>> = HashMap::new();
    let mut first = None;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(m.channel.message_encoding, "cdr");
        first.get_or_insert_with(|| m.channel.topic.clone());
        topics
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.into_owned()));
    }
    assert_eq!(first.as_deref(), Some("/robot_description"));
    let urdf: StringMessage = decode(&topics["/robot_description"][0].1);
    assert!(urdf
        .data
        .contains("<joint name=\"left_w2\" type=\"revolute\">"));

    let joints = &topics["/joint_states"];
    assert_eq!(joints.len(), plan.t.len());
    for (k, (log_time, data)) in joints.iter().enumerate() {
        let js: JointState = decode(data);
        assert_eq!(*log_time, (k as f64 * 1e9 / plan.rate).round() as u64);
        assert_eq!(nanos(&js.header), *log_time);
        assert_eq!(js.name, scenario.joint_names);
        let s = k * n..(k + 1) * n;
        assert_eq!(js.position, plan.q[s.clone()]);
        assert_eq!(js.velocity, plan.qd[s.clone()]);
        assert_eq!(js.effort, plan.tau_m[s]);
    }
    let motors = &topics["/motor_states"];
    for (k, (_, data)) in motors.iter().enumerate().step_by(97) {
        let js: JointState = decode(data);
        for (i, d) in scenario.model.drives().iter().enumerate() {
            let expected = plan.q_m[k * n + i] / d.gear_ratio;
            assert!((js.position[i] - expected).abs() <= 1e-15 * expected.abs().max(1.0));
        }
    }

    // Compose world → base → root → … → body from /tf and /tf_static; against the model's
    // forward kinematics (root frame) and the mount, on a free base whose pose comes along.
    let statics: TfMessage = decode(&topics["/tf_static"][0].1);
    let model = &scenario.model;
    let mut ws = Workspace::new(model);
    let tf = &topics["/tf"];
    assert_eq!(tf.len(), plan.t.len());
    for k in (0..tf.len()).step_by(211) {
        let msg: TfMessage = decode(&tf[k].1);
        let mut parent: HashMap<String, (String, Isometry3<f64>)> = HashMap::new();
        assert!(msg.transforms.iter().all(|t| nanos(&t.header) == tf[k].0));
        for t in msg.transforms.iter().chain(&statics.transforms) {
            parent.insert(
                t.child_frame_id.clone(),
                (t.header.frame_id.clone(), isometry(&t.transform)),
            );
        }
        let in_world = |frame: &str| {
            let mut x = Isometry3::identity();
            let mut f = frame.to_string();
            while let Some((p, t)) = parent.get(&f) {
                x = t * x;
                f = p.clone();
            }
            assert_eq!(f, "world");
            x
        };
        let base = in_world("base");
        let root = in_world(model.chain().root_link());
        forward_kinematics(model, &mut ws, &plan.q[k * n..(k + 1) * n]).unwrap();
        for (i, body) in model.chain().bodies().iter().enumerate() {
            let x = ws.body_pose(i);
            let expected_p = root * nalgebra::Point3::from(*x.translation());
            let got = in_world(&body.name);
            assert!(
                (got.translation.vector - expected_p.coords).norm() < 1e-12,
                "{} at sample {k}",
                body.name
            );
            let r = root.rotation.to_rotation_matrix().into_inner() * x.rotation();
            let err = (got.rotation.to_rotation_matrix().into_inner() - r)
                .abs()
                .max();
            assert!(err < 1e-12, "{} at sample {k}: {err}", body.name);
        }
        let mount = model.base().root_pose;
        let expected_root = base * nalgebra::Point3::from(*mount.translation());
        assert!((root.translation.vector - expected_root.coords).norm() < 1e-12);
        if k > 0 {
            assert!(base.translation.vector.norm() > 0.0, "the free base moves");
        }
    }
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}
