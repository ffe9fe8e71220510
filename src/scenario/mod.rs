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

mod build;
mod builtin;
mod format;
mod load;
pub(crate) mod values;

pub use builtin::{BUILTIN_NAME, BUILTIN_SCENARIO};
pub use format::{
    BSplineSpec, BaseSpec, BodySpec, ControlSpec, DrivesSpec, LimitsSpec, PathSpec, PayloadSpec,
    PerAxis, PerJoint, ProfileSpec, RobotSpec, ScenarioFile,
};
pub use values::PoseSpec;

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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

pub(super) fn invalid(field: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

pub(super) fn model_err(e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Model(e.to_string())
}

/// Base mode: how the base moves and what acts on it (defined beside the dynamics' base).
pub use flextraj_dynamics::BaseMode;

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
    /// `[path.bspline]`: a clamped B-spline.
    BSpline(crate::bspline::BSplinePath),
}

impl ScenarioPath {
    /// The path as a trait object.
    pub fn as_path(&self) -> &dyn crate::path::Path {
        match self {
            ScenarioPath::Line(p) => p,
            ScenarioPath::Spline(p) => p,
            ScenarioPath::BSpline(p) => p,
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
        !format::is_zero_twist(&self.file.base.initial_twist)
    }
}
