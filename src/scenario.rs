//! Scenarios: everything a run needs, in one TOML file — the robot model, its elastic drives,
//! the base, the payload, the path, the time-law limits, the control rate and the limits that
//! the plan must respect.
//!
//! The built-in scenario ([`BUILTIN_NAME`]) is the case study of Carabis & Wen (2022), section
//! 5.1, compiled into the binary together with its model file, so that flextraj runs with no file
//! from outside.
//!
//! # File format
//!
//! ```toml
//! name = "baxter-satellite"
//! [robot]
//! model = "builtin:baxter_left_arm"   # or a model file (TOML, relative to the scenario),
//! # urdf = "robot.urdf", root = "left_arm_mount", tip = "left_hand"   # or a URDF chain
//! # frozen = { finger_joint1 = 0.02 }   # URDF joints below the tip, frozen (default 0)
//! gravity = [0.0, 0.0, 0.0]           # m/s², in the arm's root frame (every base; below)
//! [drives]                            # one value for every joint, or one per joint
//! stiffness = [843.0, …]              # K, N·m/rad
//! link_damping = 0.0                  # b_l, N·m·s/rad
//! gear_ratio = [20.0, …]              # N
//! motor_inertia = 1.58e-4             # I_m, kg·m²
//! motor_damping = [8.0, …]            # b_m, N·m·s/rad
//! [base]
//! mode = "free"                       # fixed | controlled | free
//! body = { cylinder = { mass = 6600.0, radius = 1.5, length = 5.0 } }
//! mount = { xyz = [1.0, 0.0, 2.5], rpy = [0.0, 0.0, 0.0] }   # root link in B
//! include_root_link = false           # add the root link's inertia to the base
//! initial_twist = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]   # [ωx, ωy, ωz, vx, vy, vz] of B at t = 0,
//!                                     # body frame of the base, rad/s and m/s (free base)
//! [payload]                           # optional
//! link = "left_hand"
//! body = { cylinder = { mass = 2200.0, radius = 0.7, length = 4.3 } }
//! pose = { xyz = [0.5, 0.0, 2.15], rpy = [0.0, 0.0, 0.0] }   # payload COM frame in the link
//! [path]
//! waypoints = [[…], […]]              # rad; two give a line, more a C⁴ spline
//! [profile]
//! eta = [0.04, 0.05, 0.02, 0.3]       # [v, a, j, s] of λ
//! kind = "recursive"                  # or "optimal"
//! [control]
//! rate = 400.0                        # Hz
//! [limits]                            # all optional
//! motor_torque = [75.0, …]            # N·m, motor side
//! joint_speed = 0.1                   # rad/s, link side
//! base_torque = 1500.0                # N·m per component (controlled base)
//! base_force = 200.0                  # N per component (controlled base)
//! margin = 0.0                        # percent of every limit kept in reserve
//! ```
//!
//! `initial_twist` starts a free base moving (a tumbling target, a drifting servicer): the
//! system's momentum is then non-zero and conserved in the inertial frame, the plan propagates
//! the base's pose with it ([`crate::moving_base`]) and the simulation starts from that twist.
//! Fixed and controlled bases ignore it; `optimize` refuses it (see [`crate::study`]).
//!
//! `gravity` is uniform, given in the arm's root frame at t = 0 and fixed in the inertial frame.
//! On a fixed base it loads the links; a controlled base is held against it (its wrench f_b
//! carries the weight of base, arm and payload); a free base falls freely, which leaves the
//! joint torques and the joint motion those of zero gravity and adds ½ g t² to the path of
//! every point (ground tests; zero in orbit).
//!
//! A body is `{ cylinder = { mass, radius, length } }` (uniform, axis z), `{ box = { mass, size =
//! [x, y, z] } }` or `{ inertia = { mass, com = [x, y, z], inertia = [ixx, iyy, izz, ixy, ixz,
//! iyz] } }` (about the COM, in the body frame).
//!
//! Every check names the field, the value and what was expected; see [`ScenarioError`].

use serde::{Deserialize, Serialize};
use std::path::{Path as FsPath, PathBuf};

/// Name of the built-in scenario.
pub const BUILTIN_NAME: &str = "baxter-satellite";

/// The built-in scenario file, as shipped.
pub const BUILTIN_SCENARIO: &str = include_str!("../scenarios/baxter_satellite.toml");

/// Errors in a scenario file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file '{path}'")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The TOML does not parse or does not match the format.
    #[error("scenario '{origin}' is not valid: {message}")]
    Parse {
        /// Where the scenario came from.
        origin: String,
        /// What the parser said.
        message: String,
    },
    /// A value is out of its range.
    #[error("scenario field '{field}': {message}")]
    Invalid {
        /// The field, as a TOML path (`drives.stiffness[3]`).
        field: String,
        /// The value and what was expected.
        message: String,
    },
    /// The robot model could not be built.
    #[error("scenario robot model: {0}")]
    Model(String),
    /// The collision model (`[geometry]`, the links' and bodies' shapes).
    #[error("scenario geometry: {0}")]
    Geometry(#[from] crate::geometry::GeometryError),
    /// The model file (`robot.model`) could not be read.
    #[error("cannot read model file '{path}' (robot.model)")]
    ModelRead {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Base mode: how the base moves and what acts on it (defined beside the dynamics' base).
pub use flextraj_dynamics::BaseMode;

/// A scalar broadcast to every joint, or one value per joint.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// One value for every joint.
    All(f64),
    /// One value per joint, root to tip.
    Each(Vec<f64>),
}

/// Deserialises "a number or a list of numbers" without the Rust type names that serde's
/// untagged enums put in their messages.
struct NumberOrList {
    expected: &'static str,
    len: Option<usize>,
}

impl<'de> serde::de::Visitor<'de> for NumberOrList {
    type Value = Result<f64, Vec<f64>>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.expected)
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Ok(Ok(v))
    }
    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
        Ok(Ok(v as f64))
    }
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
        Ok(Ok(v as f64))
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut v = Vec::new();
        while let Some(x) = seq.next_element::<Number>()? {
            v.push(x.0);
        }
        if let Some(len) = self.len {
            if v.len() != len {
                return Err(serde::de::Error::invalid_length(v.len(), &self.expected));
            }
        }
        Ok(Err(v))
    }
}

/// One number of a list, integer or float, with a message free of Rust type names.
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = f64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<f64, E> {
                Ok(v)
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<f64, E> {
                Ok(v as f64)
            }
        }
        d.deserialize_any(V).map(Number)
    }
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_any(NumberOrList {
            expected: "a number (for every joint) or a list of numbers (one per joint)",
            len: None,
        })?;
        Ok(match v {
            Ok(x) => PerJoint::All(x),
            Err(v) => PerJoint::Each(v),
        })
    }
}

impl<'de> Deserialize<'de> for PerAxis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_any(NumberOrList {
            expected: "a number (for every axis) or a list of 3 numbers [x, y, z]",
            len: Some(3),
        })?;
        Ok(match v {
            Ok(x) => PerAxis::All(x),
            Err(v) => PerAxis::Each([v[0], v[1], v[2]]),
        })
    }
}

/// Exact-length lists of numbers: serde's arrays drop the elements past their length, these
/// refuse them with the length expected.
mod exact {
    use super::Number;
    use serde::{Deserialize, Deserializer};

    fn list<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
        expected: &'static str,
    ) -> Result<[f64; N], D::Error> {
        struct V<const N: usize>(&'static str);
        impl<'de, const N: usize> serde::de::Visitor<'de> for V<N> {
            type Value = [f64; N];
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(self.0)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<[f64; N], A::Error> {
                let mut out = [0.0; N];
                let mut len = 0;
                while let Some(x) = seq.next_element::<Number>()? {
                    if len < N {
                        out[len] = x.0;
                    }
                    len += 1;
                }
                if len != N {
                    return Err(serde::de::Error::invalid_length(len, &self.0));
                }
                Ok(out)
            }
        }
        d.deserialize_seq(V::<N>(expected))
    }

    /// `[x, y, z]`.
    pub fn xyz<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        list::<D, 3>(d, "a list of exactly 3 numbers [x, y, z]")
    }

    /// `[roll, pitch, yaw]`.
    pub fn rpy<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        list::<D, 3>(d, "a list of exactly 3 numbers [roll, pitch, yaw]")
    }

    /// `[v, a, j, s]`.
    pub fn eta<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 4], D::Error> {
        list::<D, 4>(d, "a list of exactly 4 numbers [v, a, j, s]")
    }

    /// `[ixx, iyy, izz, ixy, ixz, iyz]`.
    pub fn inertia<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 6], D::Error> {
        list::<D, 6>(
            d,
            "a list of exactly 6 numbers [ixx, iyy, izz, ixy, ixz, iyz]",
        )
    }

    /// A `Vec<Vec<f64>>` of waypoints, with messages free of Rust type names.
    pub fn waypoints<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
        struct Row(Vec<f64>);
        impl<'de> Deserialize<'de> for Row {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl<'de> serde::de::Visitor<'de> for V {
                    type Value = Vec<f64>;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        f.write_str("a waypoint: a list of joint angles (rad), one per joint")
                    }
                    fn visit_seq<A: serde::de::SeqAccess<'de>>(
                        self,
                        mut seq: A,
                    ) -> Result<Vec<f64>, A::Error> {
                        let mut v = Vec::new();
                        while let Some(x) = seq.next_element::<Number>()? {
                            v.push(x.0);
                        }
                        Ok(v)
                    }
                }
                d.deserialize_seq(V).map(Row)
            }
        }
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Vec<Vec<f64>>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of waypoints, each a list of joint angles (rad)")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Vec<Vec<f64>>, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<Row>()? {
                    if v.len() == crate::limits::MAX_WAYPOINTS {
                        return Err(serde::de::Error::custom(format!(
                            "more than {} waypoints, the limit \
                             (flextraj::limits::MAX_WAYPOINTS)",
                            crate::limits::MAX_WAYPOINTS
                        )));
                    }
                    v.push(x.0);
                }
                Ok(v)
            }
        }
        d.deserialize_seq(V)
    }
}

impl PerJoint {
    /// The values for `n` joints; an error names `field` if the length is wrong.
    pub fn resolve(&self, field: &str, n: usize) -> Result<Vec<f64>, ScenarioError> {
        match self {
            PerJoint::All(v) => Ok(vec![*v; n]),
            PerJoint::Each(v) if v.len() == n => Ok(v.clone()),
            PerJoint::Each(v) => Err(ScenarioError::Invalid {
                field: field.to_owned(),
                message: format!(
                    "{} values given, expected {n} (one per joint) or a single number",
                    v.len()
                ),
            }),
        }
    }
}

/// A rigid body's mass properties as written in a scenario.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum BodySpec {
    /// Uniform solid cylinder, axis along z, centred at its COM.
    Cylinder {
        /// kg.
        mass: f64,
        /// m.
        radius: f64,
        /// m.
        length: f64,
    },
    /// Uniform solid box centred at its COM.
    Box {
        /// kg.
        mass: f64,
        /// Edge lengths along x, y, z, m.
        #[serde(deserialize_with = "exact::xyz")]
        size: [f64; 3],
    },
    /// Explicit mass properties.
    Inertia {
        /// kg.
        mass: f64,
        /// COM in the body frame, m.
        #[serde(default, deserialize_with = "exact::xyz")]
        com: [f64; 3],
        /// [ixx, iyy, izz, ixy, ixz, iyz] about the COM, body axes, kg·m².
        #[serde(deserialize_with = "exact::inertia")]
        inertia: [f64; 6],
    },
}

/// A frame pose: translation (m) and roll–pitch–yaw (rad, URDF convention R = Rz(y) Ry(p) Rx(r)).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation, m.
    #[serde(default, deserialize_with = "exact::xyz")]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw, rad.
    #[serde(default, deserialize_with = "exact::rpy")]
    pub rpy: [f64; 3],
}

/// `[robot]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// `builtin:NAME` or a model file path (relative to the scenario file).
    pub model: Option<String>,
    /// A URDF file (relative to the scenario file), with `root` and `tip`.
    pub urdf: Option<String>,
    /// Root link of the chain in the URDF.
    pub root: Option<String>,
    /// Tip link of the chain in the URDF.
    pub tip: Option<String>,
    /// Gravity in the arm's root frame at t = 0 (fixed in the inertial frame), m/s²; on a free
    /// base the system falls freely (module docs).
    #[serde(default, deserialize_with = "exact::xyz")]
    pub gravity: [f64; 3],
    /// Positions of the URDF's moving joints below the tip (a gripper's fingers), which are
    /// frozen: joint name → rad (m for a prismatic joint). Joints not named are frozen at 0.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub frozen: std::collections::BTreeMap<String, f64>,
}

/// `[drives]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DrivesSpec {
    /// K, N·m/rad.
    pub stiffness: PerJoint,
    /// b_l, N·m·s/rad (default 0).
    pub link_damping: Option<PerJoint>,
    /// N.
    pub gear_ratio: PerJoint,
    /// I_m, kg·m².
    pub motor_inertia: PerJoint,
    /// b_m, N·m·s/rad.
    pub motor_damping: PerJoint,
}

/// `[base]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// Default base mode of the scenario.
    #[serde(default = "default_mode")]
    pub mode: BaseMode,
    /// The base body's mass properties (frame B at its COM).
    pub body: BodySpec,
    /// Pose of the arm's root link in B.
    #[serde(default)]
    pub mount: PoseSpec,
    /// Add the inertia of the arm's root link (and of the links fixed to it) to the base
    /// (default false: the base is exactly `body`, and B's origin stays at its COM).
    #[serde(default)]
    pub include_root_link: bool,
    /// Body twist [ωx, ωy, ωz, vx, vy, vz] of B in B at t = 0 (rad/s, m/s): a free base that
    /// is already moving (default at rest; fixed and controlled bases ignore it).
    #[serde(default, skip_serializing_if = "is_zero_twist")]
    pub initial_twist: [f64; 6],
}

fn is_zero_twist(v: &[f64; 6]) -> bool {
    v.iter().all(|&x| x == 0.0)
}

fn default_mode() -> BaseMode {
    BaseMode::Fixed
}

/// `[payload]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// The link that grasps it (any link of the URDF chain, merged or not).
    pub link: String,
    /// Its mass properties about its COM, in the payload frame.
    pub body: BodySpec,
    /// Pose of the payload frame in the link frame.
    #[serde(default)]
    pub pose: PoseSpec,
}

/// `[path]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Joint-space waypoints, rad, at least two (at most
    /// [`MAX_WAYPOINTS`](crate::limits::MAX_WAYPOINTS)).
    #[serde(deserialize_with = "exact::waypoints")]
    pub waypoints: Vec<Vec<f64>>,
}

/// `[profile]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileSpec {
    /// η = [v, a, j, s].
    #[serde(deserialize_with = "exact::eta")]
    pub eta: [f64; 4],
    /// Profile family.
    #[serde(default = "default_kind")]
    pub kind: flextraj_profile::Kind,
}

fn default_kind() -> flextraj_profile::Kind {
    flextraj_profile::Kind::Recursive
}

/// `[control]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// Motor control rate, Hz.
    pub rate: f64,
}

/// `[limits]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// |τ_m| bound per joint, N·m (motor side).
    pub motor_torque: Option<PerJoint>,
    /// |q̇| bound per joint, rad/s (link side).
    pub joint_speed: Option<PerJoint>,
    /// |τ_b| bound per component, N·m: one number or [x, y, z].
    pub base_torque: Option<PerAxis>,
    /// |F_b| bound per component, N: one number or [x, y, z].
    pub base_force: Option<PerAxis>,
    /// Safety margin, percent of every limit held in reserve (0 ≤ margin < 100).
    #[serde(default)]
    pub margin: f64,
}

/// One value for x, y and z, or three.
#[derive(Clone, Copy, Debug, Serialize)]
#[serde(untagged)]
pub enum PerAxis {
    /// The same bound on each axis.
    All(f64),
    /// A bound per axis.
    Each([f64; 3]),
}

impl PerAxis {
    /// The three bounds.
    pub fn values(self) -> [f64; 3] {
        match self {
            PerAxis::All(v) => [v; 3],
            PerAxis::Each(v) => v,
        }
    }
}

/// A scenario file, as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name, used in outputs.
    pub name: String,
    /// One line of description.
    #[serde(default)]
    pub description: String,
    /// `[robot]`.
    pub robot: RobotSpec,
    /// `[drives]`.
    pub drives: DrivesSpec,
    /// `[base]`.
    pub base: BaseSpec,
    /// `[payload]`.
    pub payload: Option<PayloadSpec>,
    /// `[path]`.
    pub path: PathSpec,
    /// `[profile]`.
    pub profile: ProfileSpec,
    /// `[control]`.
    pub control: ControlSpec,
    /// `[limits]`.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// `[geometry]`: keep-outs, clearances, the pairs checked ([`crate::geometry::spec`]).
    #[serde(
        default,
        skip_serializing_if = "crate::geometry::spec::GeometrySpec::is_default"
    )]
    pub geometry: crate::geometry::spec::GeometrySpec,
}

/// Where a scenario came from, for messages and for resolving relative paths.
#[derive(Clone, Debug)]
pub enum Origin {
    /// Compiled into the binary.
    Builtin,
    /// Read from this file.
    File(PathBuf),
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Builtin => write!(f, "builtin:{BUILTIN_NAME}"),
            Origin::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl ScenarioFile {
    /// Parses a scenario from TOML text.
    pub fn parse(text: &str, origin: &Origin) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_owned(),
        })
    }

    /// Reads a scenario: `None` or `builtin` (or `builtin:baxter-satellite`) gives the
    /// built-in one.
    pub fn load(path: Option<&FsPath>) -> Result<(Self, Origin), ScenarioError> {
        match path {
            None => Ok((
                Self::parse(BUILTIN_SCENARIO, &Origin::Builtin)?,
                Origin::Builtin,
            )),
            Some(p) if is_builtin_name(p) => Ok((
                Self::parse(BUILTIN_SCENARIO, &Origin::Builtin)?,
                Origin::Builtin,
            )),
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|source| ScenarioError::Read {
                    path: p.to_owned(),
                    source,
                })?;
                let origin = Origin::File(p.to_owned());
                Ok((Self::parse(&text, &origin)?, origin))
            }
        }
    }
}

fn is_builtin_name(p: &FsPath) -> bool {
    matches!(
        p.to_str(),
        Some("builtin") | Some("builtin:baxter-satellite") | Some(BUILTIN_NAME)
    ) && !p.exists()
}

/// Limits that a plan must respect, resolved per joint and with the margin applied.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanLimits {
    /// |τ_m,i| ≤ `motor_torque[i]`, N·m (motor side), or `None` when the scenario sets none.
    pub motor_torque: Option<Vec<f64>>,
    /// |q̇_i| ≤ `joint_speed[i]`, rad/s.
    pub joint_speed: Option<Vec<f64>>,
    /// |τ_b| ≤ base_torque per axis of B, N·m (controlled base).
    pub base_torque: Option<[f64; 3]>,
    /// |F_b| ≤ base_force per axis of B, N (controlled base).
    pub base_force: Option<[f64; 3]>,
    /// The safety margin that was applied, percent.
    pub margin: f64,
}

/// The joint-space path of a scenario.
#[derive(Clone, Debug)]
pub enum ScenarioPath {
    /// Two waypoints: the straight joint-space line.
    Line(crate::path::JointLine),
    /// Three or more waypoints: the C⁴ quintic spline through them (chord-length knots).
    Spline(crate::path::QuinticSpline),
}

impl ScenarioPath {
    /// The path as a trait object.
    pub fn as_path(&self) -> &dyn crate::path::Path {
        match self {
            ScenarioPath::Line(p) => p,
            ScenarioPath::Spline(p) => p,
        }
    }

    /// The λ values that bound the path's smooth pieces, 0 and 1 included.
    pub fn breaks(&self) -> Vec<f64> {
        self.as_path().breaks()
    }
}

impl crate::path::Path for ScenarioPath {
    fn dof(&self) -> usize {
        self.as_path().dof()
    }

    fn breaks(&self) -> Vec<f64> {
        self.as_path().breaks()
    }

    fn eval(&self, lambda: f64, out: &mut crate::path::Jet) {
        self.as_path().eval(lambda, out)
    }

    fn first_exit(&self, lower: &[f64], upper: &[f64]) -> Option<crate::path::LimitExit> {
        self.as_path().first_exit(lower, upper)
    }
}

/// A scenario, checked and built: the model, the path and every setting a run needs.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// One line of description.
    pub description: String,
    /// Where it came from.
    pub origin: Origin,
    /// The robot with drives, base and payload.
    pub model: flextraj_dynamics::Model,
    /// Joint names, root to tip.
    pub joint_names: Vec<String>,
    /// The scenario's base mode.
    pub base_mode: BaseMode,
    /// The path.
    pub path: ScenarioPath,
    /// The scenario's time-law limits η.
    pub eta: flextraj_profile::Limits,
    /// The scenario's profile family.
    pub profile_kind: flextraj_profile::Kind,
    /// Motor control rate, Hz.
    pub rate: f64,
    /// Plan limits, margin applied.
    pub limits: PlanLimits,
    /// The collision model: every body's shapes, the pairs checked ([`crate::geometry`]).
    pub geometry: crate::geometry::Geometry,
    /// The file as read.
    pub file: ScenarioFile,
    /// What building the scenario decided on its own and the user should be told (a URDF's
    /// moving joints below the tip frozen, moving branches left out), one sentence each.
    pub warnings: Vec<String>,
}

impl Scenario {
    /// The free base's body twist at t = 0, [ω; v] in B (rad/s, m/s): `base.initial_twist`.
    pub fn initial_twist(&self) -> [f64; 6] {
        self.file.base.initial_twist
    }

    /// Whether a free base starts moving (a non-zero `base.initial_twist`).
    pub fn base_moves(&self) -> bool {
        !is_zero_twist(&self.file.base.initial_twist)
    }
}

/// The project's own model files, compiled in.
const BUILTIN_MODELS: &[(&str, &str)] = &[(
    "baxter_left_arm",
    include_str!("../models/baxter_left_arm.toml"),
)];

fn invalid(field: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

fn model_err(e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Model(e.to_string())
}

fn check_finite(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, format!("value {v} is not a finite number")))
    }
}

fn positive(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(
            field,
            format!("value {v}, expected a finite number > 0"),
        ))
    }
}

fn per_joint_positive(field: &str, spec: &PerJoint, n: usize) -> Result<Vec<f64>, ScenarioError> {
    let v = spec.resolve(field, n)?;
    for (i, x) in v.iter().enumerate() {
        positive(&format!("{field}[{i}]"), *x)?;
    }
    Ok(v)
}

/// A scenario pose as a transform; an error names `field` when a value is not finite.
pub(crate) fn pose_of(
    field: &str,
    p: &PoseSpec,
) -> Result<flextraj_dynamics::Transform, ScenarioError> {
    pose(field, p)
}

fn pose(field: &str, p: &PoseSpec) -> Result<flextraj_dynamics::Transform, ScenarioError> {
    for (i, x) in p.xyz.iter().chain(p.rpy.iter()).enumerate() {
        let name = if i < 3 { "xyz" } else { "rpy" };
        check_finite(&format!("{field}.{name}[{}]", i % 3), *x)?;
    }
    Ok(flextraj_dynamics::Transform::from_xyz_rpy(
        p.xyz.into(),
        p.rpy.into(),
    ))
}

/// Mass, COM (in the body frame) and rotational inertia about the COM of a body spec.
fn body(field: &str, spec: &BodySpec) -> Result<MassProperties, ScenarioError> {
    let err = |e: flextraj_dynamics::Error| invalid(field, e.to_string());
    let (mass, com, inertia) = body_unchecked(field, spec, err)?;
    if let Some(x) = inertia.iter().find(|x| !x.is_finite()) {
        return Err(invalid(
            field,
            format!(
                "its rotational inertia has an entry {x}: mass and sizes are outside the range \
                 of f64 arithmetic, expected values whose products are finite"
            ),
        ));
    }
    positive(&format!("{field}.mass"), mass)?;
    flextraj_dynamics::Inertia::from_com(mass, com, inertia)
        .validate("the body")
        .map_err(err)?;
    Ok((mass, com, inertia))
}

type MassProperties = (f64, nalgebra::Vector3<f64>, nalgebra::Matrix3<f64>);

fn body_unchecked(
    field: &str,
    spec: &BodySpec,
    err: impl Fn(flextraj_dynamics::Error) -> ScenarioError,
) -> Result<MassProperties, ScenarioError> {
    use flextraj_dynamics::model::shapes;
    use nalgebra::{Matrix3, Vector3};
    match spec {
        BodySpec::Cylinder {
            mass,
            radius,
            length,
        } => Ok((
            *mass,
            Vector3::zeros(),
            shapes::solid_cylinder(*mass, *radius, *length).map_err(err)?,
        )),
        BodySpec::Box { mass, size } => Ok((
            *mass,
            Vector3::zeros(),
            shapes::solid_box(*mass, Vector3::from(*size)).map_err(err)?,
        )),
        BodySpec::Inertia { mass, com, inertia } => {
            let [ixx, iyy, izz, ixy, ixz, iyz] = *inertia;
            positive(&format!("{field}.mass"), *mass)?;
            for (i, c) in com.iter().enumerate() {
                check_finite(&format!("{field}.com[{i}]"), *c)?;
            }
            Ok((
                *mass,
                Vector3::from(*com),
                Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
            ))
        }
    }
}

/// The shape of a scenario body (`None` for explicit mass properties).
fn body_shape(spec: &BodySpec) -> Option<crate::geometry::Shape> {
    use crate::geometry::Shape;
    match spec {
        BodySpec::Cylinder { radius, length, .. } => Some(Shape::Cylinder {
            radius: *radius,
            length: *length,
        }),
        BodySpec::Box { size, .. } => Some(Shape::Box { size: *size }),
        BodySpec::Inertia { .. } => None,
    }
}

/// The collision model: the links' shapes, the base and payload bodies, `[geometry]`. Mesh
/// files are named relative to the URDF or model file that names them.
fn build_geometry(
    file: &ScenarioFile,
    origin: &Origin,
    model: &flextraj_dynamics::Model,
) -> Result<crate::geometry::Geometry, ScenarioError> {
    let named_by = match (&file.robot.urdf, &file.robot.model) {
        (Some(u), _) => Some(resolve_relative(origin, u)),
        (None, Some(m)) if !m.starts_with("builtin:") => Some(resolve_relative(origin, m)),
        _ => None,
    };
    let mut read_mesh = |name: &str, scale: [f64; 3]| {
        if name.starts_with("package://") {
            return Err(
                "'package://' names are not resolved, expected the mesh's path relative to the \
                 file that names it"
                    .to_string(),
            );
        }
        let p = PathBuf::from(name.strip_prefix("file://").unwrap_or(name));
        let path = match &named_by {
            Some(f) if p.is_relative() => f.parent().map(|d| d.join(&p)).unwrap_or(p),
            _ => p,
        };
        crate::io::mesh::read(&path, scale)
    };
    let payload = file.payload.as_ref().and_then(|p| body_shape(&p.body));
    Ok(crate::geometry::Geometry::build(
        model,
        body_shape(&file.base.body),
        payload,
        &file.geometry,
        &mut read_mesh,
    )?)
}

fn resolve_relative(origin: &Origin, file: &str) -> PathBuf {
    let p = PathBuf::from(file);
    match origin {
        Origin::File(s) if p.is_relative() => s.parent().map(|d| d.join(&p)).unwrap_or(p),
        _ => p,
    }
}

/// The robot's chain and the warnings building it gave (frozen or left-out URDF joints).
fn chain(
    robot: &RobotSpec,
    origin: &Origin,
) -> Result<(flextraj_dynamics::Chain, Vec<String>), ScenarioError> {
    use flextraj_dynamics::Chain;
    if robot.urdf.is_none() && !robot.frozen.is_empty() {
        return Err(invalid(
            "robot.frozen",
            "given without 'urdf': frozen joints are those below the tip of a URDF chain",
        ));
    }
    match (&robot.model, &robot.urdf) {
        (Some(_), Some(_)) => Err(invalid(
            "robot",
            "both 'model' and 'urdf' are given, expected exactly one",
        )),
        (None, None) => Err(invalid(
            "robot",
            "neither 'model' nor 'urdf' is given, expected one of them",
        )),
        (Some(m), None) => {
            if let Some(name) = m.strip_prefix("builtin:") {
                let text = BUILTIN_MODELS
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, t)| *t)
                    .ok_or_else(|| {
                        let known: Vec<_> = BUILTIN_MODELS.iter().map(|(n, _)| *n).collect();
                        invalid(
                            "robot.model",
                            format!("unknown built-in model '{name}', expected one of {known:?}"),
                        )
                    })?;
                Chain::from_toml_str(text)
                    .map(|c| (c, Vec::new()))
                    .map_err(model_err)
            } else {
                let path = resolve_relative(origin, m);
                let text =
                    std::fs::read_to_string(&path).map_err(|source| ScenarioError::ModelRead {
                        path: path.clone(),
                        source,
                    })?;
                Chain::from_toml_str(&text)
                    .map(|c| (c, Vec::new()))
                    .map_err(|e| {
                        ScenarioError::Model(format!("model file '{}': {e}", path.display()))
                    })
            }
        }
        (None, Some(u)) => {
            let root = robot.root.as_deref().ok_or_else(|| {
                invalid("robot.root", "missing: a URDF chain needs its root link")
            })?;
            let tip = robot
                .tip
                .as_deref()
                .ok_or_else(|| invalid("robot.tip", "missing: a URDF chain needs its tip link"))?;
            let path = resolve_relative(origin, u);
            let frozen: Vec<(String, f64)> =
                robot.frozen.iter().map(|(k, v)| (k.clone(), *v)).collect();
            let (chain, warnings) = Chain::from_urdf_file_frozen(&path, root, tip, &frozen)
                .map_err(|e| ScenarioError::Model(format!("URDF '{}': {e}", path.display())))?;
            Ok((
                chain,
                warnings
                    .into_iter()
                    .map(|w| format!("URDF '{}': {w}", path.display()))
                    .collect(),
            ))
        }
    }
}

impl Scenario {
    /// Loads and builds a scenario: `None` for the built-in case study, else a TOML file.
    pub fn load(path: Option<&FsPath>) -> Result<Scenario, ScenarioError> {
        let (file, origin) = ScenarioFile::load(path)?;
        Self::build(file, origin)
    }

    /// Checks a parsed scenario and builds its model and path.
    pub fn build(file: ScenarioFile, origin: Origin) -> Result<Scenario, ScenarioError> {
        use flextraj_dynamics::{Base, Drive, Inertia, Model, ModelSpec, Payload};

        let (chain, warnings) = chain(&file.robot, &origin)?;
        let n = chain.dof();
        let joint_names: Vec<String> = chain.joints().iter().map(|j| j.name.clone()).collect();

        // Drives.
        let d = &file.drives;
        let stiffness = per_joint_positive("drives.stiffness", &d.stiffness, n)?;
        let gear = per_joint_positive("drives.gear_ratio", &d.gear_ratio, n)?;
        let link_damping = d
            .link_damping
            .clone()
            .unwrap_or(PerJoint::All(0.0))
            .resolve("drives.link_damping", n)?;
        let motor_inertia = d.motor_inertia.resolve("drives.motor_inertia", n)?;
        let motor_damping = d.motor_damping.resolve("drives.motor_damping", n)?;
        for (field, v) in [
            ("drives.link_damping", &link_damping),
            ("drives.motor_inertia", &motor_inertia),
            ("drives.motor_damping", &motor_damping),
        ] {
            for (i, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x >= 0.0) {
                    return Err(invalid(
                        format!("{field}[{i}]"),
                        format!("value {x}, expected a finite number ≥ 0"),
                    ));
                }
            }
        }
        let drives: Vec<Drive> = (0..n)
            .map(|i| Drive {
                stiffness: stiffness[i],
                link_damping: link_damping[i],
                gear_ratio: gear[i],
                motor_inertia: motor_inertia[i],
                motor_damping: motor_damping[i],
            })
            .collect();

        // Limits.
        let lim = &file.limits;
        if !(lim.margin.is_finite() && (0.0..100.0).contains(&lim.margin)) {
            return Err(invalid(
                "limits.margin",
                format!("value {}, expected a percentage in [0, 100)", lim.margin),
            ));
        }
        let keep = 1.0 - lim.margin / 100.0;
        let scale = |v: Vec<f64>| v.into_iter().map(|x| x * keep).collect::<Vec<_>>();
        let motor_torque = lim
            .motor_torque
            .as_ref()
            .map(|s| per_joint_positive("limits.motor_torque", s, n).map(scale))
            .transpose()?;
        let joint_speed = lim
            .joint_speed
            .as_ref()
            .map(|s| per_joint_positive("limits.joint_speed", s, n).map(scale))
            .transpose()?;
        let axis = |field: &str, a: Option<PerAxis>| -> Result<Option<[f64; 3]>, ScenarioError> {
            a.map(|a| {
                let v = a.values();
                for (i, x) in v.iter().enumerate() {
                    positive(&format!("{field}[{i}]"), *x)?;
                }
                Ok(v.map(|x| x * keep))
            })
            .transpose()
        };
        let limits = PlanLimits {
            motor_torque,
            joint_speed,
            base_torque: axis("limits.base_torque", lim.base_torque)?,
            base_force: axis("limits.base_force", lim.base_force)?,
            margin: lim.margin,
        };

        // Base: the base body, and on request the arm's root link (and the links fixed to it),
        // which are rigidly attached to it. By default the root link is left out: in URDFs it
        // is often a placeholder (Baxter's mount weighs 1e-4 kg), and B's origin must stay at
        // the base COM.
        for (i, x) in file.base.initial_twist.iter().enumerate() {
            check_finite(&format!("base.initial_twist[{i}]"), *x)?;
        }
        let (bm, bcom, bi) = body("base.body", &file.base.body)?;
        positive("base.body.mass", bm)?;
        let root_pose = pose("base.mount", &file.base.mount)?;
        let mut base_inertia = Inertia::from_com(bm, bcom, bi);
        if file.base.include_root_link {
            base_inertia += chain.root_inertia().transform(&root_pose);
        }
        let base = Base {
            inertia: base_inertia,
            root_pose,
        };

        // Payload.
        let payload = match &file.payload {
            None => None,
            Some(p) => {
                let (m, com, i) = body("payload.body", &p.body)?;
                positive("payload.body.mass", m)?;
                let mut at = pose("payload.pose", &p.pose)?;
                if com != nalgebra::Vector3::zeros() {
                    at = at * flextraj_dynamics::Transform::from_translation(com);
                }
                Some(
                    Payload::at_link(&chain, &p.link, at, m, i)
                        .map_err(|e| invalid("payload.link", e.to_string()))?,
                )
            }
        };

        let gravity = nalgebra::Vector3::from(file.robot.gravity);
        for (i, g) in file.robot.gravity.iter().enumerate() {
            check_finite(&format!("robot.gravity[{i}]"), *g)?;
        }
        let motor_torque_limit = limits
            .motor_torque
            .clone()
            .unwrap_or_else(|| vec![f64::INFINITY; n]);
        let model = Model::new(ModelSpec {
            chain: chain.clone(),
            drives,
            motor_torque_limit,
            base,
            payload,
            gravity,
        })
        .map_err(model_err)?;

        let geometry = build_geometry(&file, &origin, &model)?;

        // Path.
        let wp = &file.path.waypoints;
        if wp.len() > crate::limits::MAX_WAYPOINTS {
            return Err(invalid(
                "path.waypoints",
                format!(
                    "{} waypoints, more than the limit of {} (flextraj::limits::MAX_WAYPOINTS)",
                    wp.len(),
                    crate::limits::MAX_WAYPOINTS
                ),
            ));
        }
        for (k, w) in wp.iter().enumerate() {
            if w.len() != n {
                return Err(invalid(
                    format!("path.waypoints[{k}]"),
                    format!("{} values, expected {n} (one per joint)", w.len()),
                ));
            }
            for (i, x) in w.iter().enumerate() {
                check_finite(&format!("path.waypoints[{k}][{i}]"), *x)?;
            }
        }
        let path_err = |e: crate::path::PathError| invalid("path.waypoints", e.to_string());
        let path = match wp.len() {
            0 | 1 => {
                return Err(invalid(
                    "path.waypoints",
                    format!("{} waypoints, expected at least 2", wp.len()),
                ))
            }
            2 => ScenarioPath::Line(crate::path::JointLine::new(&wp[0], &wp[1]).map_err(path_err)?),
            _ => ScenarioPath::Spline(
                crate::path::QuinticSpline::new(wp, crate::path::Knots::ChordLength)
                    .map_err(path_err)?,
            ),
        };
        let lower: Vec<f64> = chain.joints().iter().map(|j| j.lower).collect();
        let upper: Vec<f64> = chain.joints().iter().map(|j| j.upper).collect();
        crate::path::check_limits(path.as_path(), &lower, &upper, &joint_names)
            .map_err(path_err)?;
        geometry.check_keep_outs_at(&wp[0], "the start of the path (λ = 0)")?;

        // Time law and control.
        let [v, a, j, s] = file.profile.eta;
        let eta = flextraj_profile::Limits { v, a, j, s };
        for (name, x) in ["v", "a", "j", "s"].iter().zip(file.profile.eta) {
            positive(&format!("profile.eta.{name}"), x)?;
        }
        let rate = positive("control.rate", file.control.rate)?;

        Ok(Scenario {
            name: file.name.clone(),
            description: file.description.clone(),
            origin,
            model,
            joint_names,
            base_mode: file.base.mode,
            path,
            eta,
            profile_kind: file.profile.kind,
            rate,
            limits,
            geometry,
            file,
            warnings,
        })
    }
}
