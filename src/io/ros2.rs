//! The ROS 2 messages of an MCAP export: their `ros2msg` schemas and their CDR encoding.
//!
//! A ROS 2 message in a bag is its XCDR1 serialisation: a four-byte encapsulation header
//! (`00 01 00 00`: plain CDR, little-endian) and the fields in order, each aligned to its own
//! size from the start of the body, strings as a `u32` length (with the terminating NUL) and
//! the bytes, sequences as a `u32` count and the elements, fixed arrays without a count. The
//! bodies are written by the `cdr-encoding` crate from the serde structs below, which mirror
//! the message definitions field for field.
//!
//! A schema is the message's definition followed by the definitions of every type it uses,
//! each after a line of 80 `=` and a `MSG: package/Type` line (the form rosbag2 writes and
//! Foxglove, `ros2 bag` and `mcap-ros2-support` read).

use serde::Serialize;

/// The encapsulation header of little-endian plain CDR.
const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A ROS 2 message type: its name (`sensor_msgs/msg/JointState`) and its `ros2msg` schema.
pub trait Message: Serialize {
    /// The type name, `package/msg/Type`.
    const NAME: &'static str;
    /// The schema: the definition and those of every type it uses.
    fn schema() -> String;
}

/// The CDR bytes of `message`, encapsulation header first.
pub fn encode<M: Message>(message: &M) -> Result<Vec<u8>, String> {
    let mut bytes = CDR_LE.to_vec();
    cdr_encoding::to_writer::<_, byteorder::LittleEndian, _>(&mut bytes, message)
        .map_err(|e| format!("{} not encodable as CDR: {e}", M::NAME))?;
    Ok(bytes)
}

const TIME: &str = "int32 sec\nuint32 nanosec\n";
const HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const VECTOR3: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
const TRANSFORM: &str = "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n";
const TRANSFORM_STAMPED: &str =
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n";
const WRENCH: &str = "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n";

/// `definition`, then each dependency after its separator line.
fn schema(definition: &str, dependencies: &[(&str, &str)]) -> String {
    let mut out = definition.to_string();
    for (name, text) in dependencies {
        out.push_str(&"=".repeat(80));
        out.push_str("\nMSG: ");
        out.push_str(name);
        out.push('\n');
        out.push_str(text);
    }
    out
}

/// `builtin_interfaces/Time`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, below 10⁹.
    pub nanosec: u32,
}

impl Time {
    /// The time of `ns` nanoseconds (at most about 68 years).
    pub fn from_nanos(ns: u64) -> Time {
        Time {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `std_msgs/Header`.
#[derive(Clone, Debug, Serialize)]
pub struct Header<'a> {
    /// Time stamp.
    pub stamp: Time,
    /// Frame of the data.
    pub frame_id: &'a str,
}

/// `sensor_msgs/msg/JointState`.
#[derive(Clone, Debug, Serialize)]
pub struct JointState<'a> {
    /// Stamp; no frame.
    pub header: Header<'a>,
    /// Joint names.
    pub name: &'a [String],
    /// Angles, rad.
    pub position: &'a [f64],
    /// Rates, rad/s (empty when unknown).
    pub velocity: &'a [f64],
    /// Torques, N·m (empty when unknown).
    pub effort: &'a [f64],
}

impl Message for JointState<'_> {
    const NAME: &'static str = "sensor_msgs/msg/JointState";
    fn schema() -> String {
        schema(
            "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n\
             float64[] effort\n",
            &[
                ("std_msgs/Header", HEADER),
                ("builtin_interfaces/Time", TIME),
            ],
        )
    }
}

/// `geometry_msgs/Vector3`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Vector3 { x, y, z }
    }
}

/// `geometry_msgs/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w (scalar part).
    pub w: f64,
}

/// `geometry_msgs/Transform`: the pose of the child frame in the parent frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Transform {
    /// Position of the child's origin in the parent, m.
    pub translation: Vector3,
    /// Orientation of the child in the parent.
    pub rotation: Quaternion,
}

impl Transform {
    /// From `[x, y, z, qx, qy, qz, qw]`.
    pub fn from_pose(p: &[f64; 7]) -> Transform {
        Transform {
            translation: Vector3 {
                x: p[0],
                y: p[1],
                z: p[2],
            },
            rotation: Quaternion {
                x: p[3],
                y: p[4],
                z: p[5],
                w: p[6],
            },
        }
    }
}

/// `geometry_msgs/TransformStamped`.
#[derive(Clone, Debug, Serialize)]
pub struct TransformStamped<'a> {
    /// Stamp and parent frame.
    pub header: Header<'a>,
    /// Child frame.
    pub child_frame_id: &'a str,
    /// Pose of the child in the parent.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Clone, Debug, Serialize)]
pub struct TfMessage<'a> {
    /// The transforms.
    pub transforms: Vec<TransformStamped<'a>>,
}

impl Message for TfMessage<'_> {
    const NAME: &'static str = "tf2_msgs/msg/TFMessage";
    fn schema() -> String {
        schema(
            "geometry_msgs/TransformStamped[] transforms\n",
            &[
                ("geometry_msgs/TransformStamped", TRANSFORM_STAMPED),
                ("std_msgs/Header", HEADER),
                ("builtin_interfaces/Time", TIME),
                ("geometry_msgs/Transform", TRANSFORM),
                ("geometry_msgs/Vector3", VECTOR3),
                ("geometry_msgs/Quaternion", QUATERNION),
            ],
        )
    }
}

/// `geometry_msgs/Wrench`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Wrench {
    /// Force, N.
    pub force: Vector3,
    /// Torque, N·m.
    pub torque: Vector3,
}

/// `geometry_msgs/msg/WrenchStamped`.
#[derive(Clone, Debug, Serialize)]
pub struct WrenchStamped<'a> {
    /// Stamp and frame.
    pub header: Header<'a>,
    /// The wrench.
    pub wrench: Wrench,
}

impl Message for WrenchStamped<'_> {
    const NAME: &'static str = "geometry_msgs/msg/WrenchStamped";
    fn schema() -> String {
        schema(
            "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
            &[
                ("std_msgs/Header", HEADER),
                ("builtin_interfaces/Time", TIME),
                ("geometry_msgs/Wrench", WRENCH),
                ("geometry_msgs/Vector3", VECTOR3),
            ],
        )
    }
}

/// `std_msgs/msg/String`.
#[derive(Clone, Debug, Serialize)]
pub struct StringMessage<'a> {
    /// The text.
    pub data: &'a str,
}

impl Message for StringMessage<'_> {
    const NAME: &'static str = "std_msgs/msg/String";
    fn schema() -> String {
        "string data\n".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_joint_state_is_laid_out_as_xcdr1_little_endian() {
        let names = ["a".to_string()];
        let bytes = encode(&JointState {
            header: Header {
                stamp: Time::from_nanos(1_500_000_000),
                frame_id: "",
            },
            name: &names,
            position: &[1.0],
            velocity: &[],
            effort: &[],
        })
        .unwrap();
        let mut expected = vec![0u8, 1, 0, 0];
        expected.extend(1i32.to_le_bytes()); // sec
        expected.extend(500_000_000u32.to_le_bytes()); // nanosec
        expected.extend(1u32.to_le_bytes()); // frame_id: "" with its NUL
        expected.extend([0, 0, 0, 0]); // NUL + 3 bytes of padding
        expected.extend(1u32.to_le_bytes()); // one name
        expected.extend(2u32.to_le_bytes()); // "a" + NUL
        expected.extend([b'a', 0, 0, 0]); // … + 2 bytes of padding
        expected.extend(1u32.to_le_bytes()); // one position; the f64 is at offset 32: aligned
        expected.extend(1.0f64.to_le_bytes());
        expected.extend(0u32.to_le_bytes()); // no velocity
        expected.extend(0u32.to_le_bytes()); // no effort
        assert_eq!(bytes, expected);
    }

    #[test]
    fn schemas_list_every_type_they_use_once() {
        let tf = TfMessage::schema();
        for name in [
            "geometry_msgs/TransformStamped",
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/Transform",
            "geometry_msgs/Vector3",
            "geometry_msgs/Quaternion",
        ] {
            assert_eq!(tf.matches(&format!("MSG: {name}\n")).count(), 1, "{name}");
        }
        assert!(tf.starts_with("geometry_msgs/TransformStamped[] transforms\n"));
    }
}
