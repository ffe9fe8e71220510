//! The parts of the summaries a report reads, as typed records (Deserialize subsets of
//! [`crate::study`]'s summaries). Every field a report only shows is optional, so that a
//! folder written before the field existed still gives a report (with "—" there), and a
//! number written as `null` (a NaN, e.g. the error after the motion of a run without a
//! settling window) reads as absent.

use crate::scenario::{BSplineSpec, PlanLimits};
use crate::study::{PeakEntry, PeakTables};
use flextraj_profile::{Kind, TimeLaw};
use serde::Deserialize;

/// `summary.json` of a plan or optimize folder.
#[derive(Clone, Debug, Deserialize)]
pub(super) struct PlanFile {
    pub scenario: String,
    pub joints: Vec<String>,
    /// Absent or `null` for a plan along a free-form time law.
    #[serde(default)]
    pub eta: Option<[f64; 4]>,
    #[serde(default)]
    pub profile_kind: Kind,
    #[serde(rename = "T_f")]
    pub t_f: f64,
    #[serde(default)]
    pub status: Option<String>,
    #[serde(default)]
    pub peaks: PeakTables,
    #[serde(default)]
    pub binding: Vec<PeakEntry>,
    #[serde(default)]
    pub limits: Option<PlanLimits>,
    /// Optimize folders only.
    #[serde(default)]
    pub initial: Option<InitialFile>,
    #[serde(default)]
    pub gain_percent: Option<f64>,
    #[serde(default)]
    pub worst_ratio: Option<f64>,
    #[serde(default)]
    pub iterations: Option<usize>,
    /// Free-form optimize folders only: the bounded-snap optimum it improves on.
    #[serde(default)]
    pub bounded_snap: Option<serde::de::IgnoredAny>,
    /// Path-optimiser folders only: the start path, the fixed path's law and its duration,
    /// and the gain over it.
    #[serde(default)]
    pub start_path: Option<BSplineSpec>,
    #[serde(default)]
    pub fixed_path_time_law: Option<TimeLaw>,
    #[serde(default, rename = "T_f_fixed_path")]
    pub t_f_fixed_path: Option<f64>,
    #[serde(default)]
    pub gain_over_fixed_path_percent: Option<f64>,
}

/// The initial guess of an optimisation.
#[derive(Clone, Debug, Deserialize)]
pub(super) struct InitialFile {
    #[serde(default)]
    pub eta: Option<[f64; 4]>,
    #[serde(default, rename = "T_f")]
    pub t_f: Option<f64>,
}

/// `summary.json` of a simulate folder.
#[derive(Clone, Debug, Deserialize)]
pub(super) struct SimFile {
    /// The plan's folder.
    pub plan: String,
    #[serde(default)]
    pub settings: SettingsFile,
    #[serde(default)]
    pub metrics: MetricsFile,
}

/// The settings of a run the report shows.
#[derive(Clone, Debug, Default, Deserialize)]
pub(super) struct SettingsFile {
    #[serde(default)]
    pub command: Option<String>,
    #[serde(default)]
    pub drive: Option<String>,
    #[serde(default)]
    pub base_mode: Option<String>,
    #[serde(default)]
    pub settle: Option<f64>,
}

/// The tracking metrics of a run the report shows.
#[derive(Clone, Debug, Default, Deserialize)]
pub(super) struct MetricsFile {
    #[serde(default)]
    pub joints: Vec<RowMetrics>,
    #[serde(default)]
    pub overall: RowMetrics,
}

/// Tracking metrics of one joint, or of all of them.
#[derive(Clone, Debug, Default, Deserialize)]
pub(super) struct RowMetrics {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub rms_motion: Option<f64>,
    #[serde(default)]
    pub max_motion: Option<f64>,
    #[serde(default)]
    pub rms_after: Option<f64>,
    #[serde(default)]
    pub max_after: Option<f64>,
    #[serde(default)]
    pub residual_vibration: Option<f64>,
}

/// `compare.json`.
#[derive(Clone, Debug, Deserialize)]
pub(super) struct CompareFile {
    pub scenario: String,
    #[serde(default)]
    pub rows: Vec<RowFile>,
}

/// One row of `compare.json`.
#[derive(Clone, Debug, Deserialize)]
pub(super) struct RowFile {
    #[serde(default)]
    pub base: Option<String>,
    #[serde(default)]
    pub command: Option<String>,
    pub folder: String,
    #[serde(default)]
    pub max_error_during: Option<f64>,
    #[serde(default)]
    pub max_error_after: Option<f64>,
    #[serde(default)]
    pub residual_vibration: Option<f64>,
}
