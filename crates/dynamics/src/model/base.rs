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
