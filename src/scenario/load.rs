//! Loading: the scenario file (or the built-in one), and the robot model it names.

use super::builtin::{is_builtin_name, BUILTIN_MODELS, BUILTIN_SCENARIO};
use super::{invalid, model_err, Origin, RobotSpec, Scenario, ScenarioError, ScenarioFile};
use std::path::{Path as FsPath, PathBuf};

impl ScenarioFile {
    /// Reads a scenario: `None` or `builtin` (or `builtin:baxter-satellite`) gives the
    /// built-in one.
    pub fn load(path: Option<&FsPath>) -> Result<(Self, Origin), ScenarioError> {
        match path {
            None => Ok((
                Self::parse(BUILTIN_SCENARIO, &Origin::Builtin)?,
                Origin::Builtin,
            )),
            Some(p) if is_builtin_name(p) => Ok((
                Self::parse(BUILTIN_SCENARIO, &Origin::Builtin)?,
                Origin::Builtin,
            )),
            Some(p) => {
                let text = crate::io::read_string(p).map_err(|source| ScenarioError::Read {
                    path: p.to_owned(),
                    source,
                })?;
                let origin = Origin::File(p.to_owned());
                Ok((Self::parse(&text, &origin)?, origin))
            }
        }
    }
}

pub(super) fn resolve_relative(origin: &Origin, file: &str) -> PathBuf {
    let p = PathBuf::from(file);
    match origin {
        Origin::File(s) if p.is_relative() => s.parent().map(|d| d.join(&p)).unwrap_or(p),
        _ => p,
    }
}

/// The robot's chain and the warnings building it gave (frozen or left-out URDF joints).
pub(super) fn chain(
    robot: &RobotSpec,
    origin: &Origin,
) -> Result<(flextraj_dynamics::Chain, Vec<String>), ScenarioError> {
    use flextraj_dynamics::Chain;
    if robot.urdf.is_none() && !robot.frozen.is_empty() {
        return Err(invalid(
            "robot.frozen",
            "given without 'urdf': frozen joints are those below the tip of a URDF chain",
        ));
    }
    match (&robot.model, &robot.urdf) {
        (Some(_), Some(_)) => Err(invalid(
            "robot",
            "both 'model' and 'urdf' are given, expected exactly one",
        )),
        (None, None) => Err(invalid(
            "robot",
            "neither 'model' nor 'urdf' is given, expected one of them",
        )),
        (Some(m), None) => {
            if let Some(name) = m.strip_prefix("builtin:") {
                let text = BUILTIN_MODELS
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, t)| *t)
                    .ok_or_else(|| {
                        let known: Vec<_> = BUILTIN_MODELS.iter().map(|(n, _)| *n).collect();
                        invalid(
                            "robot.model",
                            format!("unknown built-in model '{name}', expected one of {known:?}"),
                        )
                    })?;
                Chain::from_toml_str(text)
                    .map(|c| (c, Vec::new()))
                    .map_err(model_err)
            } else {
                let path = resolve_relative(origin, m);
                let text =
                    crate::io::read_string(&path).map_err(|source| ScenarioError::ModelRead {
                        path: path.clone(),
                        source,
                    })?;
                Chain::from_toml_str(&text)
                    .map(|c| (c, Vec::new()))
                    .map_err(|e| {
                        ScenarioError::Model(format!("model file '{}': {e}", path.display()))
                    })
            }
        }
        (None, Some(u)) => {
            let root = robot.root.as_deref().ok_or_else(|| {
                invalid("robot.root", "missing: a URDF chain needs its root link")
            })?;
            let tip = robot
                .tip
                .as_deref()
                .ok_or_else(|| invalid("robot.tip", "missing: a URDF chain needs its tip link"))?;
            let path = resolve_relative(origin, u);
            let frozen: Vec<(String, f64)> =
                robot.frozen.iter().map(|(k, v)| (k.clone(), *v)).collect();
            let urdf_err = |e: flextraj_dynamics::Error| {
                ScenarioError::Model(format!("URDF '{}': {e}", path.display()))
            };
            let xml = crate::io::read_string(&path).map_err(|e| {
                urdf_err(flextraj_dynamics::Error::Io {
                    path: path.display().to_string(),
                    message: e.to_string(),
                })
            })?;
            let (chain, warnings) =
                Chain::from_urdf_str_frozen(&xml, root, tip, &frozen).map_err(urdf_err)?;
            Ok((
                chain,
                warnings
                    .into_iter()
                    .map(|w| format!("URDF '{}': {w}", path.display()))
                    .collect(),
            ))
        }
    }
}

impl Scenario {
    /// Loads and builds a scenario: `None` for the built-in case study, else a TOML file.
    pub fn load(path: Option<&FsPath>) -> Result<Scenario, ScenarioError> {
        let (file, origin) = ScenarioFile::load(path)?;
        Self::build(file, origin)
    }
}
