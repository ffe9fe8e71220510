//! Optimiser fixtures: a shipped case scenario with its feedforward and constraints.

use flextraj::feedforward::Feedforward;
use flextraj::optimize::constraints::Constraints;
use flextraj::optimize::Problem;
use flextraj::scenario::Scenario;
use std::path::PathBuf;

/// A shipped scenario file under `scenarios/`.
pub fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// A case: its scenario, feedforward and constraints.
pub struct Case {
    pub scenario: Scenario,
    pub ff: Feedforward,
    pub constraints: Constraints,
}

impl Case {
    /// The case of a shipped scenario file.
    pub fn load(file: &str) -> Case {
        Case::from(Scenario::load(Some(&scenario_path(file))).expect("case scenario"))
    }

    /// The case of a scenario, for its own base mode.
    pub fn from(scenario: Scenario) -> Case {
        let mode = scenario.base_mode;
        let ff = Feedforward::new(&scenario.model, &scenario.path, mode).expect("feedforward");
        let constraints =
            Constraints::new(&scenario.limits, &scenario.joint_names, mode).expect("limits");
        Case {
            scenario,
            ff,
            constraints,
        }
    }

    /// The optimisation problem from the scenario's η.
    pub fn problem(&self) -> Problem<'_> {
        Problem {
            feedforward: &self.ff,
            constraints: &self.constraints,
            initial: self.scenario.eta,
        }
    }
}
