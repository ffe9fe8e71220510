//! Design sweeps: many plans or optimisations of one scenario, each with some of its fields
//! changed — how the optimal motion time grows with the payload mass, the base mass, the mount
//! point, the stiffness, the gear ratio, the path's end point, the rate or a limit.
//!
//! # SWEEP.toml
//!
//! ```toml
//! scenario = "case1_free.toml"   # relative to this file; "builtin" for the built-in case study
//! run = "optimize"               # per point: "optimize" (the shortest time law) or "plan" (η₀)
//! sample = "grid"                # "grid": every combination of the fields' values
//!                                # "random": `points` points, each field uniform in [from, to]
//! # points = 200                 # random only
//! # seed = 1                     # random only: the same seed gives the same points
//!
//! [[field]]
//! path = "payload.body.cylinder.mass"   # a dotted path into the scenario file
//! from = 200.0
//! to = 4000.0
//! steps = 20                     # grid: `steps` values from `from` to `to`, both included
//! # values = [500.0, 1000.0]     # grid: or the values themselves
//! # scale = "log"                # geometric spacing (grid) or log-uniform draws (random)
//!
//! [optimize]                     # optional: the settings of `flextraj optimize`
//! starts = 1
//! seed = 0
//! # time_law = "free"            # "bounded-snap" (eq. 19, the default) or "free"
//! # intervals = 300              # free: snap intervals M of the free-form law
//! # min_snap_periods = 0.0       # bounded snap: shortest snap phase, control periods
//! ```
//!
//! With `time_law = "free"` every point is optimised as `flextraj optimize --time-law free`
//! ([`crate::study::optimize_free_law`]): T_f is the free-form law's, and the table gets a
//! column `T_f_bounded_snap`, the bounded-snap optimum the free-form optimiser started from
//! (computed anyway as its warm start); η, in that sweep, is that optimum's.
//!
//! A field path names a number of the scenario file: `base.body.cylinder.mass`,
//! `base.mount.xyz[0]`, `drives.stiffness[4]`, `drives.gear_ratio` (a single number for every
//! joint), `path.waypoints[-1][2]` (negative indices count from the end: the last waypoint is
//! the path's end point), `control.rate`, `limits.motor_torque[5]`, `limits.margin`. The paths
//! are checked when the sweep is loaded; the values are checked per point, by the scenario's own
//! validation.
//!
//! # Points, rows and resuming
//!
//! Points are numbered in a fixed order (grid: row-major over the fields as listed, the last one
//! fastest; random: draw order, the draws of point i depending only on the seed and i), so a
//! point's id names its inputs. Each point gives one [`Row`]: its inputs, T_f, η, the worst
//! constraint ratio and the binding constraint, a status and the wall time. A point is one
//! call of [`crate::study`] (`optimize`, `optimize_free_law` or `plan`, with the scenario's
//! base mode, profile kind and rate), so its row holds that call's numbers. A point that cannot
//! be planned (a value out of range, limits that no motion satisfies) is a row with its status
//! and the reason, never an error of the sweep.
//!
//! Points run in parallel on a rayon pool ([`RunOptions::threads`]). With a table file
//! ([`Sweep::run`]), each row is appended as soon as its point finishes, in one write; a sweep
//! that is interrupted resumes from the rows already in the file: they are read back (a last
//! line cut short by the interruption is dropped), checked against the points of this sweep
//! (same header, same inputs for each id, or an error naming the first mismatch) and only the
//! missing points are run. When every point is done the file is rewritten in point order.
//! Progress ([`SweepProgress`]) counts the points computed in this run only: a resumed sweep
//! reports how many rows it read back, and then counts from 0 to the number of missing points.
//! Numbers are written in Rust's shortest round-trip form, so a row read back is bit-identical
//! to the row written.
//!
//! # Why points in parallel, and one point per task
//!
//! One point of a payload sweep rebuilds the scenario, fits the path dynamics (the payload
//! changes the inertia) and optimises; each step is sequential, and the points are independent,
//! so the parallelism is across points. The work per point is large against rayon's scheduling
//! cost (µs), so each point is its own task and work stealing balances points of unequal cost
//! (an infeasible point returns in about 1 ms). Measured on the 2-core build machine while other
//! builds kept its load average near 10: the 1 000-point payload sweep of case 1
//! (`sweeps/case1_payload.toml`, every point optimised) used 80 s of CPU with 1 and with 2
//! threads (80 ms per point: no overhead from the pool), and took 505 s of wall time on one
//! thread and 281 s on two (1.8×); `benches/sweep.rs` times an 8-point sweep at 1 and 2 threads.
//! Rows are written under one mutex, a few hundred bytes per point: nothing against 80 ms.

mod field;
mod run;

pub use field::{get_field, set_field, FieldPath};
pub use run::{evaluate, Outcome};

use crate::scenario::{Origin, ScenarioError, ScenarioFile};
use crate::study::TimeLawFamily;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Errors of a sweep as a whole (a point's own failure is a [`Row`], not an error).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file could not be read.
    #[error("cannot read sweep file '{path}'")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The sweep file does not parse.
    #[error("sweep '{origin}' is not valid: {message}")]
    Parse {
        /// The file.
        origin: String,
        /// What the parser said.
        message: String,
    },
    /// A setting of the sweep is out of range.
    #[error("sweep {item}: {message}")]
    Invalid {
        /// The item (`field[0].steps`, `points`, …).
        item: String,
        /// The value and what was expected.
        message: String,
    },
    /// A field path does not name a number of the scenario.
    #[error("scenario field '{path}': {message}")]
    Field {
        /// The dotted path.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// The base scenario could not be loaded.
    #[error("sweep base scenario")]
    Scenario(#[from] ScenarioError),
    /// The table file could not be read or written.
    #[error("sweep table '{path}'")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The table file holds rows of a different sweep.
    #[error("sweep table '{path}': {message}; it was written by a different sweep — remove it or choose another output folder")]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// The first difference.
        message: String,
    },
    /// The complete table could not be rewritten in point order.
    #[error(transparent)]
    Write(#[from] crate::io::IoError),
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Pool(String),
}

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

/// A checked sweep: the base scenario, the fields and every point's inputs.
#[derive(Clone, Debug)]
pub struct Sweep {
    base: ScenarioFile,
    base_json: serde_json::Value,
    origin: Origin,
    run: RunKind,
    optimize: OptimizeSpec,
    fields: Vec<FieldPath>,
    points: Vec<Vec<f64>>,
}

/// Status of one point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Optimised; the search converged.
    Converged,
    /// Optimised; the search used its whole budget (the result is feasible, maybe not optimal).
    BudgetExhausted,
    /// Planned at η₀ within every limit.
    WithinLimits,
    /// Planned at η₀; some limit is exceeded.
    LimitsExceeded,
    /// No time law satisfies the limits (a static term already exceeds one).
    Infeasible,
    /// The edited scenario is not valid (a value out of its range).
    Invalid,
    /// Another error (the reason says which).
    Failed,
}

impl Status {
    /// The name written in the table.
    pub fn key(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::BudgetExhausted => "budget_exhausted",
            Status::WithinLimits => "within_limits",
            Status::LimitsExceeded => "limits_exceeded",
            Status::Infeasible => "infeasible",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [
            Status::Converged,
            Status::BudgetExhausted,
            Status::WithinLimits,
            Status::LimitsExceeded,
            Status::Infeasible,
            Status::Invalid,
            Status::Failed,
        ]
        .into_iter()
        .find(|k| k.key() == s)
    }

    /// True if the point has a plan (T_f, η and peaks are set).
    pub fn planned(self) -> bool {
        matches!(
            self,
            Status::Converged
                | Status::BudgetExhausted
                | Status::WithinLimits
                | Status::LimitsExceeded
        )
    }
}

/// The result of one point: one line of the table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// Point id.
    pub point: usize,
    /// The values of the swept fields, in the order of the sweep.
    pub inputs: Vec<f64>,
    /// Status.
    pub status: Status,
    /// Duration of the motion T_f, s (planned points): the free-form law's in a free-form sweep.
    pub duration: Option<f64>,
    /// A free-form sweep's only: T_f of the bounded-snap optimum the free-form law started from,
    /// s (the column `T_f_bounded_snap`).
    pub bounded_snap_duration: Option<f64>,
    /// η = [v, a, j, s] of the plan (planned points); in a free-form sweep, of the bounded-snap
    /// optimum it started from.
    pub eta: Option<[f64; 4]>,
    /// Largest |y| / y_max over the constrained quantities (when the scenario has limits).
    pub worst_ratio: Option<f64>,
    /// The binding constraint, `quantity:name` (e.g. `motor_torque:left_w0`).
    pub binding: String,
    /// Wall time of the point, s.
    pub wall_time: f64,
    /// Why the point has no plan (empty otherwise).
    pub reason: String,
}

/// What [`Sweep::run`] reports to its caller: once before the first point (no row), then after
/// each row of this run is written. Only the points computed in this run are counted: a
/// resumed sweep's rows read back are in `resumed`, not in `to_run` or `finished`.
#[derive(Clone, Copy, Debug)]
pub struct SweepProgress<'a> {
    /// Rows read back from the table file.
    pub resumed: usize,
    /// Points this run computes (the missing ones, at most [`RunOptions::limit`]).
    pub to_run: usize,
    /// Points of this run finished so far.
    pub finished: usize,
    /// The row just written.
    pub row: Option<&'a Row>,
}

/// Options of [`Sweep::run`].
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Size of the rayon pool; `None` for rayon's default (one thread per core, or
    /// `RAYON_NUM_THREADS`).
    pub threads: Option<usize>,
    /// Run at most this many of the missing points, then stop (the table is left partial, as
    /// an interruption would leave it). `None` for all.
    pub limit: Option<usize>,
}

/// The outcome of [`Sweep::run`].
#[derive(Clone, Debug)]
pub struct Table {
    /// Rows in point order (those read back from the file and those run now).
    pub rows: Vec<Row>,
    /// How many rows were read back from an earlier run.
    pub resumed: usize,
    /// True if every point of the sweep has a row.
    pub complete: bool,
}

impl Sweep {
    /// Reads and checks a sweep file.
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
            path: path.to_owned(),
            source,
        })?;
        let file: SweepFile = toml::from_str(&text).map_err(|e| SweepError::Parse {
            origin: path.display().to_string(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let scenario = Path::new(&file.scenario);
        let scenario_path = if scenario.is_relative() && dir.join(scenario).exists() {
            dir.join(scenario)
        } else {
            scenario.to_owned()
        };
        let (base, origin) = ScenarioFile::load(Some(&scenario_path))?;
        Sweep::new(base, origin, &file)
    }

    /// Builds a sweep over `base` (its relative paths resolved against `origin`) with the
    /// sampling, fields and run of `spec` (its `scenario` entry is not used).
    pub fn new(base: ScenarioFile, origin: Origin, spec: &SweepFile) -> Result<Sweep, SweepError> {
        let base_json = serde_json::to_value(&base).map_err(|e| SweepError::Invalid {
            item: "scenario".into(),
            message: e.to_string(),
        })?;
        if spec.fields.is_empty() {
            return Err(invalid(
                "field",
                "no [[field]] given, expected at least one field to sweep",
            ));
        }
        let mut fields = Vec::with_capacity(spec.fields.len());
        for f in &spec.fields {
            let path = FieldPath::parse(&f.path)?;
            path.get(&base_json)?;
            if fields.iter().any(|p: &FieldPath| p.text() == path.text()) {
                return Err(invalid(
                    "field",
                    format!("'{}' is swept twice, expected each field once", f.path),
                ));
            }
            fields.push(path);
        }
        if spec.run == RunKind::Plan && spec.optimize.time_law != TimeLawFamily::BoundedSnap {
            return Err(invalid(
                "optimize.time_law",
                format!(
                    "'{}' with run = \"plan\", expected run = \"optimize\" (a plan sweep \
                     plans the scenario's η)",
                    spec.optimize.time_law
                ),
            ));
        }
        let k = spec.optimize.min_snap_periods;
        if !(k.is_finite() && k >= 0.0) {
            return Err(invalid(
                "optimize.min_snap_periods",
                format!("{k}, expected a finite number of control periods ≥ 0"),
            ));
        }
        let points = match spec.sample {
            SampleKind::Grid => grid(&spec.fields)?,
            SampleKind::Random => random(&spec.fields, spec.points, spec.seed)?,
        };
        Ok(Sweep {
            base,
            base_json,
            origin,
            run: spec.run,
            optimize: spec.optimize,
            fields,
            points,
        })
    }

    /// The swept fields' paths, in order.
    pub fn fields(&self) -> Vec<String> {
        self.fields.iter().map(|f| f.text().to_owned()).collect()
    }

    /// Every point's inputs, by id.
    pub fn points(&self) -> &[Vec<f64>] {
        &self.points
    }

    /// What each point runs.
    pub fn run_kind(&self) -> RunKind {
        self.run
    }

    /// The optimiser settings of each point.
    pub fn optimize_spec(&self) -> OptimizeSpec {
        self.optimize
    }

    /// True for a sweep of free-form optimisations (its table has `T_f_bounded_snap`).
    pub fn free_form(&self) -> bool {
        self.run == RunKind::Optimize && self.optimize.time_law == TimeLawFamily::Free
    }

    /// The base scenario.
    pub fn base(&self) -> &ScenarioFile {
        &self.base
    }

    /// Where the base scenario came from (relative model paths resolve against it).
    pub fn origin(&self) -> &Origin {
        &self.origin
    }

    /// The scenario of point `id`, as a file.
    pub fn scenario_of(&self, id: usize) -> Result<ScenarioFile, SweepError> {
        let values = self.points.get(id).ok_or_else(|| {
            invalid(
                "point",
                format!("id {id}, expected an id < {}", self.points.len()),
            )
        })?;
        let mut doc = self.base_json.clone();
        for (f, v) in self.fields.iter().zip(values) {
            f.set(&mut doc, *v)?;
        }
        serde_json::from_value(doc).map_err(|e| SweepError::Field {
            path: self.fields().join(", "),
            message: e.to_string(),
        })
    }

    /// Runs point `id` alone (no file): the unit of work for an external scheduler.
    pub fn run_point(&self, id: usize) -> Result<Row, SweepError> {
        let started = Instant::now();
        let file = self.scenario_of(id)?;
        let outcome = evaluate(file, self.origin.clone(), self.run, self.optimize);
        Ok(outcome.into_row(id, self.points[id].clone(), started.elapsed().as_secs_f64()))
    }

    /// The header of the table (`T_f_bounded_snap` after `T_f` in a free-form sweep only).
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["point".to_string()];
        h.extend(self.fields());
        h.push("status".into());
        h.push("T_f".into());
        if self.free_form() {
            h.push("T_f_bounded_snap".into());
        }
        h.extend(
            [
                "eta_v",
                "eta_a",
                "eta_j",
                "eta_s",
                "worst_ratio",
                "binding",
                "wall_time_s",
                "reason",
            ]
            .map(String::from),
        );
        h
    }

    /// Runs every point that `table` (a CSV file, if given) does not hold yet, appending each
    /// row as its point finishes; `on_progress` hears once before the first point and after
    /// each row is written (for a progress display; it may be called from any thread). Returns
    /// all rows in point order.
    pub fn run(
        &self,
        table: Option<&Path>,
        options: &RunOptions,
        on_progress: &(dyn Fn(&SweepProgress<'_>) + Sync),
    ) -> Result<Table, SweepError> {
        use rayon::prelude::*;
        let (done, mut file) = match table {
            Some(path) => {
                let (rows, file) = self.open_table(path)?;
                (rows, Some(file))
            }
            None => (Vec::new(), None),
        };
        let resumed = done.len();
        let mut have = vec![false; self.points.len()];
        for r in &done {
            have[r.point] = true;
        }
        let mut todo: Vec<usize> = (0..self.points.len()).filter(|&i| !have[i]).collect();
        if let Some(limit) = options.limit {
            todo.truncate(limit);
        }
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(t) = options.threads {
            if t == 0 {
                return Err(invalid("threads", "0, expected at least 1"));
            }
            builder = builder.num_threads(t);
        }
        let pool = builder
            .build()
            .map_err(|e| SweepError::Pool(e.to_string()))?;
        let to_run = todo.len();
        on_progress(&SweepProgress {
            resumed,
            to_run,
            finished: 0,
            row: None,
        });
        let writer = Mutex::new((file.as_mut(), None::<SweepError>, 0usize));
        let new_rows: Vec<Row> = pool.install(|| {
            todo.par_iter()
                .map(|&id| {
                    let row = match self.run_point(id) {
                        Ok(r) => r,
                        // Ids come from the sweep itself and the paths were checked at load.
                        Err(e) => Outcome::failed(Status::Failed, &e).into_row(
                            id,
                            self.points[id].clone(),
                            0.0,
                        ),
                    };
                    let mut guard = writer.lock().unwrap_or_else(|p| p.into_inner());
                    let (file, error, finished) = &mut *guard;
                    if let (Some(f), None) = (file.as_deref_mut(), error.as_ref()) {
                        if let Err(e) = f.append(&self.record(&row)) {
                            *error = Some(e);
                        }
                    }
                    *finished += 1;
                    let finished = *finished;
                    drop(guard);
                    on_progress(&SweepProgress {
                        resumed,
                        to_run,
                        finished,
                        row: Some(&row),
                    });
                    row
                })
                .collect()
        });
        let (_, error, _) = writer.into_inner().unwrap_or_else(|p| p.into_inner());
        if let Some(e) = error {
            return Err(e);
        }
        let mut rows = done;
        rows.extend(new_rows);
        rows.sort_by_key(|r| r.point);
        let complete = rows.len() == self.points.len();
        if let (true, Some(path)) = (complete, table) {
            // Rewrite in point order, atomically.
            let mut text = Vec::new();
            text.extend_from_slice(&record_bytes(&self.header()));
            for r in &rows {
                text.extend_from_slice(&record_bytes(&self.record(r)));
            }
            crate::io::write_atomic(path, &text)?;
        }
        Ok(Table {
            rows,
            resumed,
            complete,
        })
    }

    /// The fields of one row of the table.
    pub fn record(&self, r: &Row) -> Vec<String> {
        let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let mut rec = vec![r.point.to_string()];
        rec.extend(r.inputs.iter().map(|v| v.to_string()));
        rec.push(r.status.key().to_string());
        rec.push(opt(r.duration));
        if self.free_form() {
            rec.push(opt(r.bounded_snap_duration));
        }
        for k in 0..4 {
            rec.push(opt(r.eta.map(|e| e[k])));
        }
        rec.push(opt(r.worst_ratio));
        rec.push(r.binding.clone());
        rec.push(r.wall_time.to_string());
        rec.push(r.reason.clone());
        rec
    }

    /// Parses one record of the table (the inverse of [`Sweep::record`]).
    fn parse_record(&self, rec: &csv::StringRecord) -> Result<Row, String> {
        let m = self.fields.len();
        let columns = self.header().len();
        if rec.len() != columns {
            return Err(format!("{} columns, expected {columns}", rec.len()));
        }
        let num = |i: usize| -> Result<f64, String> {
            rec[i]
                .parse::<f64>()
                .map_err(|_| format!("column {} is '{}', expected a number", i + 1, &rec[i]))
        };
        let opt = |i: usize| -> Result<Option<f64>, String> {
            if rec[i].is_empty() {
                Ok(None)
            } else {
                num(i).map(Some)
            }
        };
        let point: usize = rec[0]
            .parse()
            .map_err(|_| format!("point id '{}' is not an integer", &rec[0]))?;
        let inputs = (1..=m).map(num).collect::<Result<Vec<_>, _>>()?;
        let status = Status::parse(&rec[m + 1])
            .ok_or_else(|| format!("status '{}' is not known", &rec[m + 1]))?;
        let (bounded_snap_duration, e) = if self.free_form() {
            (opt(m + 3)?, m + 4)
        } else {
            (None, m + 3)
        };
        let eta = match (opt(e)?, opt(e + 1)?, opt(e + 2)?, opt(e + 3)?) {
            (Some(v), Some(a), Some(j), Some(s)) => Some([v, a, j, s]),
            _ => None,
        };
        Ok(Row {
            point,
            inputs,
            status,
            duration: opt(m + 2)?,
            bounded_snap_duration,
            eta,
            worst_ratio: opt(e + 4)?,
            binding: rec[e + 5].to_string(),
            wall_time: num(e + 6)?,
            reason: rec[e + 7].to_string(),
        })
    }

    /// Opens (or creates) the table, reads back its complete rows and checks them against this
    /// sweep; the file is cut after the last complete line, ready for appending.
    fn open_table(&self, path: &Path) -> Result<(Vec<Row>, TableFile), SweepError> {
        use std::io::{Read, Seek, SeekFrom};
        let io = |source| SweepError::Io {
            path: path.to_owned(),
            source,
        };
        let mismatch = |message: String| SweepError::Mismatch {
            path: path.to_owned(),
            message,
        };
        let mut f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io)?;
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).map_err(io)?;
        // Keep whole lines only: a row cut short by an interruption is run again.
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        bytes.truncate(keep);
        f.set_len(keep as u64).map_err(io)?;
        f.seek(SeekFrom::End(0)).map_err(io)?;
        let mut file = TableFile {
            file: f,
            path: path.to_owned(),
        };
        let header = self.header();
        if bytes.is_empty() {
            file.append(&header)?;
            return Ok((Vec::new(), file));
        }
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(&bytes[..]);
        let mut records = reader.records();
        let first = records
            .next()
            .transpose()
            .map_err(|e| mismatch(e.to_string()))?
            .unwrap_or_default();
        if first.iter().ne(header.iter().map(String::as_str)) {
            return Err(mismatch(format!(
                "header '{}', expected '{}'",
                first.iter().collect::<Vec<_>>().join(","),
                header.join(",")
            )));
        }
        let mut rows = Vec::new();
        let mut seen = vec![false; self.points.len()];
        for (line, rec) in records.enumerate() {
            let rec = rec.map_err(|e| mismatch(e.to_string()))?;
            let row = self
                .parse_record(&rec)
                .map_err(|m| mismatch(format!("line {}: {m}", line + 2)))?;
            let Some(expected) = self.points.get(row.point) else {
                return Err(mismatch(format!(
                    "line {}: point {} but this sweep has {} points",
                    line + 2,
                    row.point,
                    self.points.len()
                )));
            };
            if let Some(k) =
                (0..expected.len()).find(|&k| expected[k].to_bits() != row.inputs[k].to_bits())
            {
                return Err(mismatch(format!(
                    "line {}: point {} has {} = {}, but this sweep gives {}",
                    line + 2,
                    row.point,
                    self.fields[k].text(),
                    row.inputs[k],
                    expected[k]
                )));
            }
            if std::mem::replace(&mut seen[row.point], true) {
                continue; // the same point twice (a rerun): keep the first row
            }
            rows.push(row);
        }
        Ok((rows, file))
    }
}

/// The table file, open for appending.
struct TableFile {
    file: std::fs::File,
    path: PathBuf,
}

impl TableFile {
    /// Appends one record in one write, so that a row is in the file whole or (after a kill in
    /// the write) cut short, which resuming drops.
    fn append(&mut self, rec: &[String]) -> Result<(), SweepError> {
        use std::io::Write;
        self.file
            .write_all(&record_bytes(rec))
            .map_err(|source| SweepError::Io {
                path: self.path.clone(),
                source,
            })
    }
}

/// One CSV record, quoted where needed, with its line end.
fn record_bytes(rec: &[String]) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    let _ = w.write_record(rec);
    w.into_inner().unwrap_or_default()
}

fn invalid(item: impl Into<String>, message: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        item: item.into(),
        message: message.into(),
    }
}

/// The values of one field on a grid.
fn field_values(i: usize, f: &FieldSpec) -> Result<Vec<f64>, SweepError> {
    let item = |k: &str| format!("field[{i}] ('{}').{k}", f.path);
    if let Some(v) = &f.values {
        if f.from.is_some() || f.to.is_some() || f.steps.is_some() {
            return Err(invalid(
                item("values"),
                "given with from/to/steps, expected one or the other",
            ));
        }
        if v.is_empty() {
            return Err(invalid(
                item("values"),
                "empty, expected at least one value",
            ));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(invalid(
                item("values"),
                format!("{x}, expected finite values"),
            ));
        }
        return Ok(v.clone());
    }
    let (from, to) = range(i, f)?;
    let steps = f.steps.ok_or_else(|| {
        invalid(
            item("steps"),
            "missing, expected the number of grid values (or `values = [...]`)",
        )
    })?;
    if steps == 0 || (steps == 1 && from != to) {
        return Err(invalid(
            item("steps"),
            format!("{steps}, expected at least 2 values from {from} to {to}"),
        ));
    }
    if steps == 1 {
        return Ok(vec![from]);
    }
    let last = (steps - 1) as f64;
    Ok((0..steps)
        .map(|k| {
            let t = k as f64 / last;
            match (k, f.scale) {
                (0, _) => from,
                (k, _) if k == steps - 1 => to,
                (_, Spacing::Linear) => from + t * (to - from),
                (_, Spacing::Log) => (from.ln() + t * (to.ln() - from.ln())).exp(),
            }
        })
        .collect())
}

/// The checked range of a field.
fn range(i: usize, f: &FieldSpec) -> Result<(f64, f64), SweepError> {
    let item = |k: &str| format!("field[{i}] ('{}').{k}", f.path);
    let from = f.from.ok_or_else(|| invalid(item("from"), "missing"))?;
    let to = f.to.ok_or_else(|| invalid(item("to"), "missing"))?;
    if !(from.is_finite() && to.is_finite() && from <= to) {
        return Err(invalid(
            item("from"),
            format!("range [{from}, {to}], expected finite bounds with from ≤ to"),
        ));
    }
    if f.scale == Spacing::Log && from <= 0.0 {
        return Err(invalid(
            item("scale"),
            format!("log spacing over [{from}, {to}], expected from > 0"),
        ));
    }
    Ok((from, to))
}

fn grid(fields: &[FieldSpec]) -> Result<Vec<Vec<f64>>, SweepError> {
    let axes = fields
        .iter()
        .enumerate()
        .map(|(i, f)| field_values(i, f))
        .collect::<Result<Vec<_>, _>>()?;
    let count = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.len()))
        .filter(|&n| n <= MAX_POINTS)
        .ok_or_else(|| invalid("field", format!("more than {MAX_POINTS} grid points")))?;
    Ok((0..count)
        .map(|mut id| {
            let mut p = vec![0.0; axes.len()];
            for (k, a) in axes.iter().enumerate().rev() {
                p[k] = a[id % a.len()];
                id /= a.len();
            }
            p
        })
        .collect())
}

/// Largest number of points of one sweep.
pub const MAX_POINTS: usize = 10_000_000;

fn random(
    fields: &[FieldSpec],
    points: Option<usize>,
    seed: u64,
) -> Result<Vec<Vec<f64>>, SweepError> {
    let n =
        points.ok_or_else(|| invalid("points", "missing, expected the number of random points"))?;
    if n == 0 || n > MAX_POINTS {
        return Err(invalid(
            "points",
            format!("{n}, expected 1 to {MAX_POINTS}"),
        ));
    }
    let ranges = fields
        .iter()
        .enumerate()
        .map(|(i, f)| {
            if f.values.is_some() || f.steps.is_some() {
                return Err(invalid(
                    format!("field[{i}] ('{}')", f.path),
                    "values/steps given in a random sweep, expected from and to",
                ));
            }
            range(i, f)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((0..n)
        .map(|id| {
            let mut state = seed ^ (id as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
            fields
                .iter()
                .zip(&ranges)
                .map(|(f, &(lo, hi))| {
                    let u = unit(splitmix64(&mut state));
                    match f.scale {
                        Spacing::Linear => lo + u * (hi - lo),
                        Spacing::Log => (lo.ln() + u * (hi.ln() - lo.ln())).exp(),
                    }
                })
                .collect()
        })
        .collect())
}

/// SplitMix64 (Steele, Lea & Flood 2014): a fixed, documented generator, so that a seed names
/// the same points in every version of the program.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform number in [0, 1) from 53 random bits.
fn unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The figure of a sweep: T_f against each swept field, one panel per field (planned points
/// only; points without a plan are counted in the panel title). A free-form sweep draws the
/// bounded-snap optimum beside the free-form T_f. A sweep of plans at η₀ also gets the worst
/// constraint ratio against each field (T_f only changes there with η).
pub fn figure(sweep: &Sweep, rows: &[Row]) -> crate::plot::Figure {
    use crate::plot::{Figure, Panel, Series};
    let fields = sweep.fields();
    let planned: Vec<&Row> = rows.iter().filter(|r| r.duration.is_some()).collect();
    let missing = rows.len() - planned.len();
    let plan_run = sweep.run_kind() == RunKind::Plan;
    let columns = fields.len().min(2);
    let panels = fields.len() * if plan_run { 2 } else { 1 };
    let rows_n = panels.div_ceil(columns);
    let mut fig = Figure::new(
        format!(
            "flextraj sweep: {} points ({})",
            rows.len(),
            if plan_run {
                "planned at η₀"
            } else if sweep.free_form() {
                "optimised, free-form law"
            } else {
                "optimised"
            }
        ),
        900 * columns as u32,
        (520 * rows_n as u32).min(crate::plot::figure::MAX_SIDE),
    )
    .columns(columns);
    let quantities: &[(&str, &str)] = if plan_run {
        &[("T_f", "T_f [s]"), ("worst ratio", "worst |y| / y_max")]
    } else {
        &[("T_f", "T_f [s]")]
    };
    for (q, (label, axis)) in quantities.iter().enumerate() {
        for (k, name) in fields.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = planned
                .iter()
                .filter_map(|r| {
                    let y = if q == 0 { r.duration } else { r.worst_ratio };
                    y.map(|y| (r.inputs[k], y))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            let title = if missing > 0 {
                format!("{label}: {name} ({missing} points without a plan)")
            } else {
                format!("{label}: {name}")
            };
            let series = |label: &str, x: Vec<f64>, y: Vec<f64>| {
                if fields.len() == 1 {
                    Series::line(label, x, y)
                } else {
                    Series::markers(label, x, y)
                }
            };
            let mut panel = Panel::new(title).labels(name.clone(), *axis);
            if q == 0 && sweep.free_form() {
                // the bounded-snap optimum each free-form law started from, for comparison
                let mut pts: Vec<(f64, f64)> = planned
                    .iter()
                    .filter_map(|r| r.bounded_snap_duration.map(|y| (r.inputs[k], y)))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let (xb, yb): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
                panel = panel
                    .series(series("T_f, free-form law", x, y))
                    .series(series("T_f, bounded snap", xb, yb));
            } else {
                panel = panel.series(series(label, x, y));
            }
            fig = fig.panel(panel);
        }
    }
    fig
}
