//! The base body that carries the arm (a spacecraft, or the ground).

use crate::spatial::{Inertia, Transform};

/// The base body B.
///
/// Frame B has its origin at the base's centre of mass (DESIGN convention); the floating-base
/// algorithms take moments about B's origin, so an inertia whose COM is off the origin is
/// handled correctly but then "about the base COM" means "about B's origin".
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// Spatial inertia of the base in B, about B's origin (normally its COM).
    pub inertia: Inertia,
    /// Pose of the arm's root link frame A in B: `R_BA`, `p_BA` (m).
    pub root_pose: Transform,
}

/// How the base moves and what acts on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BaseMode {
    /// Base welded to inertial space.
    Fixed,
    /// Base held still by an ideal wrench f_b (thrusters, reaction wheels), which is reported.
    Controlled,
    /// No base actuation (f_b = 0): the base moves.
    Free,
}

impl BaseMode {
    /// Every mode, in the order of the command line's help.
    pub const ALL: [BaseMode; 3] = [BaseMode::Fixed, BaseMode::Controlled, BaseMode::Free];

    /// The name used on the command line and in files: `fixed`, `controlled` or `free`.
    pub fn as_str(self) -> &'static str {
        match self {
            BaseMode::Fixed => "fixed",
            BaseMode::Controlled => "controlled",
            BaseMode::Free => "free",
        }
    }
}

impl std::fmt::Display for BaseMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A base mode name that is none of `fixed`, `controlled`, `free`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("base mode '{0}', expected 'fixed', 'controlled' or 'free'")]
pub struct ParseBaseModeError(pub String);

impl std::str::FromStr for BaseMode {
    type Err = ParseBaseModeError;

    fn from_str(text: &str) -> Result<BaseMode, ParseBaseModeError> {
        BaseMode::ALL
            .into_iter()
            .find(|m| m.as_str() == text.trim().to_ascii_lowercase())
            .ok_or_else(|| ParseBaseModeError(text.to_string()))
    }
}
