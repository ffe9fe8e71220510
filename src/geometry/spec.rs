//! The scenario's `[geometry]` section: keep-out volumes, clearances and which pairs are
//! checked.
//!
//! ```toml
//! [geometry]
//! check = true          # false: distances are measured and reported, a collision is no error
//! clearance = 0.0       # m: the distance every checked pair must keep (default 0: no contact)
//! tolerance = 1e-5      # m: the continuous check's guarantee (module clearance)
//! # Keep-out volumes, fixed in the base frame B: sphere, box, cylinder or capsule.
//! keep_out = [
//!   { name = "antenna", shape = { sphere = { radius = 0.8 } }, pose = { xyz = [0.0, 2.0, 2.5] } },
//! ]
//! exclude = [["base", "left_lower_shoulder"]]   # pairs never measured
//! # Per pair: its own clearance, or its check off (measured and reported, never an error),
//! # or on (a pair excluded by default, measured after all).
//! pairs = [
//!   { bodies = ["payload", "base"], clearance = 0.3 },
//!   { bodies = ["arm", "payload"], check = false },
//! ]
//! ```
//!
//! A name in `exclude` or `pairs` is a body (`base`, `payload`, a link of the arm, a keep-out)
//! or a group: `arm` (every link), `keep_out` (every keep-out). Later entries override earlier
//! ones, and `pairs` override `exclude`. An entry that names a group sets only the pairs of the
//! group that are measured (`{ bodies = ["arm", "arm"], clearance = 0.0 }` leaves the links
//! joined by a joint excluded); an entry that names two bodies measures their pair even when it
//! is excluded.

use crate::dynamics::model::Shape;
use crate::scenario::values::PoseSpec;
use serde::{Deserialize, Serialize};

/// `[geometry]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// A plan whose checked pairs come closer than their clearance is an error (default true);
    /// false: the distances are still measured and reported.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub check: bool,
    /// The distance every checked pair must keep, m (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub clearance: f64,
    /// The continuous check's tolerance, m: the true smallest distance along the motion is
    /// within this of the one reported (default 1e-5 m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Keep-out volumes, fixed in B.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub keep_out: Vec<KeepOutSpec>,
    /// Pairs of bodies (or groups) never measured.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub exclude: Vec<[String; 2]>,
    /// Per-pair settings.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pairs: Vec<PairSpec>,
}

impl Default for GeometrySpec {
    fn default() -> Self {
        GeometrySpec {
            check: true,
            clearance: 0.0,
            tolerance: None,
            keep_out: Vec::new(),
            exclude: Vec::new(),
            pairs: Vec::new(),
        }
    }
}

impl GeometrySpec {
    /// Whether the section is absent or says nothing (not written back to files then).
    pub fn is_default(&self) -> bool {
        *self == GeometrySpec::default()
    }
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// A keep-out volume: a shape fixed in B.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KeepOutSpec {
    /// Its name (unique among the bodies).
    pub name: String,
    /// Sphere, box, cylinder (axis z) or capsule.
    pub shape: Shape,
    /// Pose of the shape's frame in B.
    #[serde(default)]
    pub pose: PoseSpec,
}

/// Settings of one pair of bodies (or groups).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// The two bodies or groups.
    pub bodies: [String; 2],
    /// false: measured and reported, never an error; true: checked even if excluded by
    /// default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<bool>,
    /// The pair's own clearance, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<f64>,
}
