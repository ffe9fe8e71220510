//! The scenario file as written: the TOML format's types and their exact-length readers.

use super::values::{exact, Number, PoseSpec};
use super::{BaseMode, Origin, ScenarioError};
use serde::{Deserialize, Serialize};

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
    #[serde(
        default,
        skip_serializing_if = "is_zero_twist",
        deserialize_with = "exact::twist"
    )]
    pub initial_twist: [f64; 6],
}

pub(super) fn is_zero_twist(v: &[f64; 6]) -> bool {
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
    /// A clamped B-spline path instead of the line or spline through the waypoints (what
    /// `optimize --path free` writes): the waypoints are then its two ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bspline: Option<BSplineSpec>,
}

/// `[path.bspline]`: a clamped B-spline path ([`crate::bspline::BSplinePath`]), exactly.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BSplineSpec {
    /// Degree (≥ 5).
    pub degree: usize,
    /// Knot vector, clamped on [0, 1].
    pub knots: Vec<f64>,
    /// Control points, rad, one value per joint each.
    pub control_points: Vec<Vec<f64>>,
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
impl ScenarioFile {
    /// Parses a scenario from TOML text.
    pub fn parse(text: &str, origin: &Origin) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_owned(),
        })
    }
}
