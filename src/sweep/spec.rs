//! The sweep file (SWEEP.toml) as written.

use crate::study::TimeLawFamily;
use serde::Deserialize;

/// What each point runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunKind {
    /// `flextraj optimize`: the shortest η under the limits (bounded-snap recursive profile, or
    /// the scenario's profile kind).
    #[default]
    Optimize,
    /// `flextraj plan` at the scenario's η: T_f, peaks and whether the limits hold.
    Plan,
}

/// How points are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SampleKind {
    /// Every combination of the fields' values.
    #[default]
    Grid,
    /// Seeded uniform draws in each field's range.
    Random,
}

/// Spacing of a field's values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Equal steps (grid) or uniform draws (random).
    #[default]
    Linear,
    /// Equal ratios (grid) or log-uniform draws (random); the range must be > 0.
    Log,
}

/// One swept field, as written in SWEEP.toml.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// Dotted path of a number in the scenario file.
    pub path: String,
    /// Lower end of the range.
    pub from: Option<f64>,
    /// Upper end of the range.
    pub to: Option<f64>,
    /// Grid: number of values from `from` to `to`, both included.
    pub steps: Option<usize>,
    /// Grid: the values themselves (instead of from / to / steps).
    pub values: Option<Vec<f64>>,
    /// Spacing.
    #[serde(default)]
    pub scale: Spacing,
}

/// Settings of the optimiser per point (those of `flextraj optimize`).
#[derive(Clone, Copy, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OptimizeSpec {
    /// Nelder–Mead runs besides the one from the scenario's η.
    #[serde(default = "default_starts")]
    pub starts: usize,
    /// Offset into the sequence of screened shapes.
    #[serde(default)]
    pub seed: u64,
    /// The family of time laws optimised at every point (`--time-law`).
    #[serde(default)]
    pub time_law: TimeLawFamily,
    /// Snap intervals M of the free-form law (`--intervals`).
    #[serde(default = "default_intervals")]
    pub intervals: usize,
    /// Shortest snap phase of the bounded-snap search, in control periods
    /// (`--min-snap-periods`; 0: no bound).
    #[serde(default)]
    pub min_snap_periods: f64,
}

fn default_starts() -> usize {
    crate::optimize::Settings::default().starts
}

fn default_intervals() -> usize {
    crate::optimize::free::FreeSettings::default().intervals
}

impl Default for OptimizeSpec {
    fn default() -> Self {
        Self {
            starts: default_starts(),
            seed: 0,
            time_law: TimeLawFamily::BoundedSnap,
            intervals: default_intervals(),
            min_snap_periods: 0.0,
        }
    }
}

/// A sweep file, as written.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The base scenario: a file relative to the sweep file, or `builtin`.
    pub scenario: String,
    /// What each point runs.
    #[serde(default)]
    pub run: RunKind,
    /// How points are chosen.
    #[serde(default)]
    pub sample: SampleKind,
    /// Random: number of points.
    pub points: Option<usize>,
    /// Random: seed of the draws.
    #[serde(default)]
    pub seed: u64,
    /// The swept fields.
    #[serde(rename = "field", default)]
    pub fields: Vec<FieldSpec>,
    /// Optimiser settings.
    #[serde(default)]
    pub optimize: OptimizeSpec,
}
