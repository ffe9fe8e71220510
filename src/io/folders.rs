//! The output folders of the commands, each written as one unit ([`OutputFolder`]) with the
//! scenario it was made from ([`super::provenance`]).

use super::{
    json_text, provenance, simulation, trajectory, FolderKind, IoError, OutputFolder, COMPARE_FILE,
    SIMULATION_FILE, SUMMARY_FILE, TIMELAW_FILE, TRAJECTORY_FILE,
};
use crate::plan::Plan;
use crate::robustness::{figures, trials_csv, RobustnessOutcome};
use crate::scenario::Scenario;
use crate::study::{Comparison, SimOutcome};
use flextraj_profile::Profile;
use std::path::{Path, PathBuf};

/// The files that describe a scenario (its copy, and its model file when not built in).
type Provenance = Vec<(String, Vec<u8>)>;

/// Writes the files that describe the scenario into `folder`, under `prefix`.
fn describe(folder: &OutputFolder, prefix: &str, files: &Provenance) -> Result<(), IoError> {
    for (name, bytes) in files {
        folder.file(&format!("{prefix}{name}"), bytes)?;
    }
    Ok(())
}

/// A plan or optimize folder: `trajectory.csv`, `summary.json` (the record `summary`),
/// `timelaw.json` (the exact record of `law`, the plan's time law), the scenario copy and the
/// manifest. `inputs` are the files the command read (refused as outputs).
pub fn write_plan_folder(
    target: &Path,
    kind: FolderKind,
    plan: &Plan,
    law: &Profile,
    summary: &impl serde::Serialize,
    scenario: &Scenario,
    inputs: &[&Path],
) -> Result<PathBuf, IoError> {
    let folder = OutputFolder::begin(target, kind, inputs)?;
    folder.file(TRAJECTORY_FILE, trajectory::write(plan).as_bytes())?;
    folder.file(SUMMARY_FILE, json_text(summary).as_bytes())?;
    folder.file(TIMELAW_FILE, json_text(&law.to_record()).as_bytes())?;
    describe(&folder, "", &provenance::files(scenario)?)?;
    folder.commit()
}

/// A simulate folder: `simulation.csv`, `summary.json`, the scenario copy and the manifest.
pub fn write_sim_folder(
    target: &Path,
    outcome: &SimOutcome,
    scenario: &Scenario,
    inputs: &[&Path],
) -> Result<PathBuf, IoError> {
    let folder = OutputFolder::begin(target, FolderKind::Simulate, inputs)?;
    write_sim_files(&folder, "", outcome, &provenance::files(scenario)?)?;
    folder.commit()
}

fn write_sim_files(
    folder: &OutputFolder,
    prefix: &str,
    outcome: &SimOutcome,
    provenance: &Provenance,
) -> Result<(), IoError> {
    folder.file(
        &format!("{prefix}{SIMULATION_FILE}"),
        simulation::write(&outcome.run, &outcome.evaluation, outcome.base).as_bytes(),
    )?;
    // simulate has always written its summary without a final newline.
    let text = serde_json::to_string_pretty(&outcome.summary).unwrap_or_default();
    folder.file(&format!("{prefix}{SUMMARY_FILE}"), text.as_bytes())?;
    describe(folder, prefix, provenance)
}

/// A compare folder: `plan-fixed/`, `plan-free/`, one simulate folder per row and
/// `compare.json`, all swapped into place together.
pub fn write_compare_folder(
    target: &Path,
    comparison: &Comparison,
    scenario: &Scenario,
    inputs: &[&Path],
) -> Result<PathBuf, IoError> {
    let folder = OutputFolder::begin(target, FolderKind::Compare, inputs)?;
    // read (a model file) and formatted once for the seven folders that carry it
    let provenance = provenance::files(scenario)?;
    for (name, plan) in [
        ("plan-fixed", &comparison.plan_fixed),
        ("plan-free", &comparison.plan_free),
    ] {
        folder.file(
            &format!("{name}/{TRAJECTORY_FILE}"),
            trajectory::write(&plan.plan).as_bytes(),
        )?;
        folder.file(
            &format!("{name}/{SUMMARY_FILE}"),
            json_text(&plan.summary).as_bytes(),
        )?;
        folder.file(
            &format!("{name}/{TIMELAW_FILE}"),
            json_text(&plan.profile.to_record()).as_bytes(),
        )?;
        describe(&folder, &format!("{name}/"), &provenance)?;
    }
    for row in &comparison.rows {
        write_sim_files(
            &folder,
            &format!("{}/", row.folder),
            &row.outcome,
            &provenance,
        )?;
    }
    folder.file(COMPARE_FILE, json_text(&comparison.summary).as_bytes())?;
    describe(&folder, "", &provenance)?;
    folder.commit()
}

/// A robustness folder: `robustness.json` (the outcome), `trials.csv`
/// ([`trials_csv`]), `histograms.svg` and `envelope.svg`, the scenario copy and the manifest.
pub fn write_robustness_folder(
    target: &Path,
    outcome: &RobustnessOutcome,
    scenario: &Scenario,
    inputs: &[&Path],
) -> Result<PathBuf, crate::Error> {
    let folder = OutputFolder::begin(target, FolderKind::Robustness, inputs)?;
    folder.file("robustness.json", json_text(outcome).as_bytes())?;
    folder.file("trials.csv", trials_csv(outcome).as_bytes())?;
    // With no completed trial there is nothing to draw: the table and the record (each
    // command's `diverged` count) are written, the figures left out.
    let any_completed = outcome.commands.iter().any(|c| c.diverged < outcome.trials);
    for (name, figure) in figures(outcome).into_iter().filter(|_| any_completed) {
        folder.file(
            &format!("{name}.svg"),
            flextraj_plot::to_svg_string(&figure)?.as_bytes(),
        )?;
    }
    describe(&folder, "", &provenance::files(scenario)?)?;
    Ok(folder.commit()?)
}
