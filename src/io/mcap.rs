//! MCAP files of a recording ([`crate::study::export`]): ROS 2 messages (CDR, `ros2msg`
//! schemas, profile `ros2`) that Foxglove opens and `ros2 bag play` replays.
//!
//! | topic | type | when | what |
//! |---|---|---|---|
//! | `/robot_description` | `std_msgs/msg/String` | once, first, latched | URDF of the model ([`crate::io::urdf`]) |
//! | `/tf_static` | `tf2_msgs/msg/TFMessage` | once, latched | base → root link (mount), carrying body → payload |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | every sample | world → base, parent → body of every joint |
//! | `/joint_states` | `sensor_msgs/msg/JointState` | every sample | q (rad), q̇ (rad/s), effort τ_m (N·m, motor side) |
//! | `/motor_states` | `sensor_msgs/msg/JointState` | every sample | q_m/N (rad, link side), effort τ_m |
//! | `/base_wrench` | `geometry_msgs/msg/WrenchStamped` | every sample, controlled base | [τ_b; F_b] in frame B, about its COM |
//! | `/simulated/joint_states` | `sensor_msgs/msg/JointState` | every simulated instant (simulate folders) | simulated q, q̇ |
//!
//! Times: a sample at t seconds is logged and stamped at t·10⁹ ns (rounded), from 0. The latched
//! topics carry rosbag2's `offered_qos_profiles` metadata (reliable, transient local), so that
//! a replay delivers them to subscribers that join late, as a robot's description and static
//! frames are. The file is built in memory and written with [`super::write_atomic`]: it is whole
//! or absent. Messages are not compressed (the `mcap` crate's compressors are C libraries).

use super::ros2::{
    self, Header, JointState, Message, StringMessage, TfMessage, Time, Transform, TransformStamped,
    Wrench, WrenchStamped,
};
use super::IoError;
use crate::study::{Frame, Pose, Recording};
use std::collections::BTreeMap;
use std::path::Path;

/// rosbag2's QoS of a latched topic: keep last 1, reliable, transient local.
const LATCHED_QOS: &str = "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n  \
deadline:\n    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    \
nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n    \
nsec: 4294967295\n  avoid_ros_namespace_conventions: false\n";

/// rosbag2's QoS of a stream: keep last 10, reliable, volatile.
const STREAM_QOS: &str = "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n  \
deadline:\n    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    \
nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n    \
nsec: 4294967295\n  avoid_ros_namespace_conventions: false\n";

/// Nanoseconds of `t` seconds (t ≥ 0).
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// A channel being written: its id and the next sequence number.
struct Channel {
    id: u16,
    sequence: u32,
}

struct Out {
    writer: ::mcap::Writer<std::io::Cursor<Vec<u8>>>,
    file: std::path::PathBuf,
}

impl Out {
    fn err(&self, e: impl std::fmt::Display) -> IoError {
        IoError::format(&self.file, format!("MCAP not written: {e}"))
    }

    fn channel<M: Message>(&mut self, topic: &str, latched: bool) -> Result<Channel, IoError> {
        let schema = self
            .writer
            .add_schema(M::NAME, "ros2msg", M::schema().as_bytes())
            .map_err(|e| self.err(e))?;
        let qos = if latched { LATCHED_QOS } else { STREAM_QOS };
        let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), qos.to_string())]);
        let id = self
            .writer
            .add_channel(schema, topic, "cdr", &metadata)
            .map_err(|e| self.err(e))?;
        Ok(Channel { id, sequence: 0 })
    }

    fn write<M: Message>(&mut self, ch: &mut Channel, ns: u64, msg: &M) -> Result<(), IoError> {
        let data = ros2::encode(msg).map_err(|e| self.err(e))?;
        let header = ::mcap::records::MessageHeader {
            channel_id: ch.id,
            sequence: ch.sequence,
            log_time: ns,
            publish_time: ns,
        };
        ch.sequence += 1;
        self.writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| self.err(e))
    }
}

fn stamped<'a>(frame: &'a Frame, pose: &Pose, stamp: Time) -> TransformStamped<'a> {
    TransformStamped {
        header: Header {
            stamp,
            frame_id: &frame.parent,
        },
        child_frame_id: &frame.child,
        transform: Transform::from_pose(pose),
    }
}

/// The MCAP bytes of `recording`; `file` names the file in errors.
pub fn encode(recording: &Recording, file: &Path) -> Result<Vec<u8>, IoError> {
    let options = ::mcap::WriteOptions::new()
        .profile("ros2")
        .library(concat!("flextraj ", env!("CARGO_PKG_VERSION")))
        .compression(None);
    let mut out = Out {
        writer: options
            .create(std::io::Cursor::new(Vec::new()))
            .map_err(|e| IoError::format(file, format!("MCAP not written: {e}")))?,
        file: file.to_owned(),
    };
    let r = recording;
    let n = r.joints.len();
    let t0 = r.t.first().map_or(0, |&t| nanos(t));

    let mut description = out.channel::<StringMessage>("/robot_description", true)?;
    out.write(
        &mut description,
        t0,
        &StringMessage {
            data: &r.robot_description,
        },
    )?;
    let mut tf_static = out.channel::<TfMessage>("/tf_static", true)?;
    let transforms = r
        .static_frames
        .iter()
        .map(|(f, p)| stamped(f, p, Time::from_nanos(t0)))
        .collect();
    out.write(&mut tf_static, t0, &TfMessage { transforms })?;

    let mut tf = out.channel::<TfMessage>("/tf", false)?;
    let mut joints = out.channel::<JointState>("/joint_states", false)?;
    let mut motors = out.channel::<JointState>("/motor_states", false)?;
    let mut wrench = if r.base_wrench.is_empty() {
        None
    } else {
        Some(out.channel::<WrenchStamped>("/base_wrench", false)?)
    };
    let m = r.frames.len();
    for (k, &t) in r.t.iter().enumerate() {
        let ns = nanos(t);
        let stamp = Time::from_nanos(ns);
        let header = Header {
            stamp,
            frame_id: "",
        };
        let transforms = r
            .frames
            .iter()
            .zip(&r.poses[k * m..(k + 1) * m])
            .map(|(f, p)| stamped(f, p, stamp))
            .collect();
        out.write(&mut tf, ns, &TfMessage { transforms })?;
        let range = k * n..(k + 1) * n;
        out.write(
            &mut joints,
            ns,
            &JointState {
                header: header.clone(),
                name: &r.joints,
                position: &r.q[range.clone()],
                velocity: &r.qd[range.clone()],
                effort: &r.tau_m[range.clone()],
            },
        )?;
        out.write(
            &mut motors,
            ns,
            &JointState {
                header: header.clone(),
                name: &r.joints,
                position: &r.q_motor[range.clone()],
                velocity: &[],
                effort: &r.tau_m[range],
            },
        )?;
        if let Some(ch) = &mut wrench {
            let w = &r.base_wrench[k * 6..(k + 1) * 6];
            let msg = WrenchStamped {
                header: Header {
                    stamp,
                    frame_id: &r.names.base,
                },
                wrench: Wrench {
                    torque: [w[0], w[1], w[2]].into(),
                    force: [w[3], w[4], w[5]].into(),
                },
            };
            out.write(ch, ns, &msg)?;
        }
    }
    if let Some(sim) = &r.simulated {
        let mut ch = out.channel::<JointState>("/simulated/joint_states", false)?;
        for (j, &t) in sim.t.iter().enumerate() {
            let ns = nanos(t);
            out.write(
                &mut ch,
                ns,
                &JointState {
                    header: Header {
                        stamp: Time::from_nanos(ns),
                        frame_id: "",
                    },
                    name: &r.joints,
                    position: &sim.q[j * n..(j + 1) * n],
                    velocity: &sim.qd[j * n..(j + 1) * n],
                    effort: &[],
                },
            )?;
        }
    }
    out.writer.finish().map_err(|e| out.err(e))?;
    let Out { writer, .. } = out;
    Ok(writer.into_inner().into_inner())
}

/// Writes `recording` to `file` as MCAP, atomically.
pub fn write(recording: &Recording, file: &Path) -> Result<(), IoError> {
    let bytes = encode(recording, file)?;
    super::write_atomic(file, &bytes)
}
