//! The clearance of a motion: the smallest distance of every checked pair along the whole path,
//! continuous in λ.

use serde::{Deserialize, Serialize};

/// Default tolerance of the continuous check, m.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// The smallest distance of one pair along a path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairClearance {
    /// First body's name.
    pub a: String,
    /// Second body's name.
    pub b: String,
    /// Smallest signed distance along the path, m (negative: minus the penetration depth).
    pub distance: f64,
    /// Where it is reached.
    pub lambda: f64,
    /// The pair's clearance, m.
    pub clearance: f64,
    /// Whether coming closer than the clearance is an error for this pair.
    pub check: bool,
}

/// The clearance of a path: every checked pair's smallest distance, the closest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clearance {
    /// The pairs, closest first.
    pub pairs: Vec<PairClearance>,
    /// The guarantee: no pair comes closer than its reported distance minus this, m.
    pub tolerance: f64,
}
