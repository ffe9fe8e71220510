//! The checked sweep: the base scenario, the field paths and every point's inputs.

use super::points::{grid, random};
use super::{invalid, FieldPath, OptimizeSpec, RunKind, SampleKind, SweepError, SweepFile};
use crate::scenario::{Origin, ScenarioFile};
use crate::study::TimeLawFamily;
use crate::Error;
use std::path::Path;

/// A checked sweep: the base scenario, the fields and every point's inputs.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub(crate) base: ScenarioFile,
    pub(crate) base_json: serde_json::Value,
    pub(crate) origin: Origin,
    pub(crate) run: RunKind,
    pub(crate) optimize: OptimizeSpec,
    pub(crate) fields: Vec<FieldPath>,
    pub(crate) points: Vec<Vec<f64>>,
    spec: SweepFile,
}

impl Sweep {
    /// Reads and checks a sweep file.
    pub fn load(path: &Path) -> Result<Sweep, Error> {
        Ok(Self::load_file(path)?)
    }

    fn load_file(path: &Path) -> Result<Sweep, SweepError> {
        let text = crate::io::read_string(path).map_err(|source| SweepError::Read {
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
        Sweep::build(base, origin, &file)
    }

    /// Builds a sweep over `base` (its relative paths resolved against `origin`) with the
    /// sampling, fields and run of `spec` (its `scenario` entry is not used).
    pub fn new(base: ScenarioFile, origin: Origin, spec: &SweepFile) -> Result<Sweep, Error> {
        Ok(Self::build(base, origin, spec)?)
    }

    fn build(base: ScenarioFile, origin: Origin, spec: &SweepFile) -> Result<Sweep, SweepError> {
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
            spec: spec.clone(),
        })
    }

    /// The sweep file this sweep was built from, as given.
    pub fn spec(&self) -> &SweepFile {
        &self.spec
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
    pub fn scenario_of(&self, id: usize) -> Result<ScenarioFile, Error> {
        Ok(self.scenario_file(id)?)
    }

    pub(crate) fn scenario_file(&self, id: usize) -> Result<ScenarioFile, SweepError> {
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
}
