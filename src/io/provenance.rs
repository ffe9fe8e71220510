//! What a folder was made from: `scenario.toml`, the scenario as it was used (overrides such as
//! a margin applied), and, when its robot model is not built in, a copy of the model file
//! (`model.toml`, or `model.urdf` for a URDF chain) that the copy refers to. With them a folder
//! is self-describing: `flextraj simulate --plan DIR` and `flextraj report DIR` need nothing
//! else, and a scenario given besides can be checked against the one the folder was made from.

use super::{read_text, IoError, SCENARIO_FILE};
use crate::scenario::{Origin, Scenario, ScenarioFile};
use std::path::Path;

/// Name of the copy of a URDF model.
pub const URDF_FILE: &str = "model.urdf";

/// The files that describe `scenario`: (name, contents), the scenario copy first.
pub fn files(scenario: &Scenario) -> Result<Vec<(String, Vec<u8>)>, IoError> {
    let mut file = scenario.file.clone();
    let mut out = Vec::new();
    let origin_dir = match &scenario.origin {
        Origin::File(p) => p.parent().map(Path::to_path_buf),
        Origin::Builtin => None,
    };
    let resolve = |name: &str| match &origin_dir {
        Some(dir) if Path::new(name).is_relative() => dir.join(name),
        _ => Path::new(name).to_path_buf(),
    };
    if let Some(model) = &file.robot.model {
        if !model.starts_with("builtin:") {
            let path = resolve(model);
            let bytes = std::fs::read(&path).map_err(|source| IoError::Read {
                path: path.clone(),
                source,
            })?;
            out.push((super::MODEL_FILE.to_string(), bytes));
            file.robot.model = Some(super::MODEL_FILE.to_string());
        }
    }
    if let Some(urdf) = &file.robot.urdf {
        let path = resolve(urdf);
        let bytes = std::fs::read(&path).map_err(|source| IoError::Read {
            path: path.clone(),
            source,
        })?;
        out.push((URDF_FILE.to_string(), bytes));
        file.robot.urdf = Some(URDF_FILE.to_string());
    }
    let mut text = format!(
        "# The scenario this folder was made from ({}), as it was used.\n",
        scenario.origin
    );
    text.push_str(&scenario_text(&file));
    out.insert(0, (SCENARIO_FILE.to_string(), text.into_bytes()));
    Ok(out)
}

/// A scenario file as TOML.
pub fn scenario_text(file: &ScenarioFile) -> String {
    // Scenario files are tables of numbers, strings and arrays: they always serialise.
    toml::to_string(file).unwrap_or_else(|e| format!("# not serialisable: {e}\n"))
}

/// The scenario a folder was made from, `Ok(None)` for a folder without `scenario.toml`.
pub fn read(dir: &Path) -> Result<Option<Scenario>, crate::Error> {
    let path = dir.join(SCENARIO_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text = read_text(&path)?;
    let origin = Origin::File(path);
    let file = ScenarioFile::parse(&text, &origin)?;
    Ok(Some(Scenario::build(file, origin)?))
}

/// Whether two scenarios describe the same run: the same settings once parsed (names, drives,
/// base, payload, path, time law, rate and limits) and the same robot model, whatever their
/// origin and however their model file is named.
pub fn same_scenario(a: &Scenario, b: &Scenario) -> bool {
    let strip = |f: &ScenarioFile| {
        let mut f = f.clone();
        f.robot.model = f.robot.model.filter(|m| m.starts_with("builtin:"));
        f.robot.urdf = None;
        scenario_text(&f)
    };
    strip(&a.file) == strip(&b.file) && format!("{:?}", a.model) == format!("{:?}", b.model)
}
