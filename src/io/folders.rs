//! The output folders of the commands, each written as one unit ([`OutputFolder`]) with the
//! scenario it was made from ([`super::provenance`]).
//!
//! Every JSON record is checked before the folder is begun ([`finite_json_text`]): a NaN or
//! ±inf where a result belongs is an error naming the file and the field, and nothing is
//! written. The only non-finite figures written are the documented statuses of a robustness
//! analysis: a diverged trial or sensitivity run (NaN in `trials.csv`, `null` in the
//! sensitivity table of `robustness.json`) and the percentiles of a command none of whose
//! trials completed (`null`, with `diverged` = `trials`); and the figures of a simulation that
//! diverged (its `summary.json` says `diverged`, and `simulate` exits with an error).

/// No non-finite number is a status in these records.
fn none(_: &str) -> bool {
    false
}

/// `path` of a file `name` in the target folder `target` under `prefix`, for messages.
fn named(target: &Path, prefix: &str, name: &str) -> PathBuf {
    target.join(format!("{prefix}{name}"))
}

use super::{
    finite_json_text, provenance, simulation, trajectory, FolderKind, IoError, OutputFolder,
    COMPARE_FILE, SIMULATION_FILE, SUMMARY_FILE, TIMELAW_FILE, TRAJECTORY_FILE,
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
    let summary = finite_json_text(summary, &target.join(SUMMARY_FILE), &none)?;
    let law = finite_json_text(&law.to_record(), &target.join(TIMELAW_FILE), &none)?;
    let folder = OutputFolder::begin(target, kind, inputs)?;
    folder.file(TRAJECTORY_FILE, trajectory::write(plan).as_bytes())?;
    folder.file(SUMMARY_FILE, summary.as_bytes())?;
    folder.file(TIMELAW_FILE, law.as_bytes())?;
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
    let summary = sim_summary(target, "", outcome)?;
    let folder = OutputFolder::begin(target, FolderKind::Simulate, inputs)?;
    write_sim_files(
        &folder,
        "",
        outcome,
        &summary,
        &provenance::files(scenario)?,
    )?;
    folder.commit()
}

/// The text of a simulate folder's `summary.json`, checked ([`finite_json_text`]).
fn sim_summary(target: &Path, prefix: &str, outcome: &SimOutcome) -> Result<String, IoError> {
    // a diverged run is written for diagnosis and reported as an error by the command: its
    // figures may be what diverged
    let diverged = outcome.divergence().is_some();
    let status = |p: &str| diverged && (p.starts_with("metrics.") || p.starts_with("health."));
    let text = finite_json_text(
        &outcome.summary,
        &named(target, prefix, SUMMARY_FILE),
        &status,
    )?;
    // simulate has always written its summary without a final newline.
    Ok(text.trim_end().to_string())
}

fn write_sim_files(
    folder: &OutputFolder,
    prefix: &str,
    outcome: &SimOutcome,
    summary: &str,
    provenance: &Provenance,
) -> Result<(), IoError> {
    folder.file(
        &format!("{prefix}{SIMULATION_FILE}"),
        simulation::write(&outcome.run, &outcome.evaluation, outcome.base).as_bytes(),
    )?;
    folder.file(&format!("{prefix}{SUMMARY_FILE}"), summary.as_bytes())?;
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
    let plans = [
        ("plan-fixed", &comparison.plan_fixed),
        ("plan-free", &comparison.plan_free),
    ];
    let mut plan_texts = Vec::new();
    for (name, plan) in plans {
        let prefix = format!("{name}/");
        plan_texts.push((
            finite_json_text(&plan.summary, &named(target, &prefix, SUMMARY_FILE), &none)?,
            finite_json_text(
                &plan.profile.to_record(),
                &named(target, &prefix, TIMELAW_FILE),
                &none,
            )?,
        ));
    }
    let sim_texts = comparison
        .rows
        .iter()
        .map(|row| sim_summary(target, &format!("{}/", row.folder), &row.outcome))
        .collect::<Result<Vec<_>, _>>()?;
    let compare = finite_json_text(&comparison.summary, &target.join(COMPARE_FILE), &none)?;
    let folder = OutputFolder::begin(target, FolderKind::Compare, inputs)?;
    // read (a model file) and formatted once for the seven folders that carry it
    let provenance = provenance::files(scenario)?;
    for ((name, plan), (summary, law)) in plans.into_iter().zip(&plan_texts) {
        folder.file(
            &format!("{name}/{TRAJECTORY_FILE}"),
            trajectory::write(&plan.plan).as_bytes(),
        )?;
        folder.file(&format!("{name}/{SUMMARY_FILE}"), summary.as_bytes())?;
        folder.file(&format!("{name}/{TIMELAW_FILE}"), law.as_bytes())?;
        describe(&folder, &format!("{name}/"), &provenance)?;
    }
    for (row, summary) in comparison.rows.iter().zip(&sim_texts) {
        write_sim_files(
            &folder,
            &format!("{}/", row.folder),
            &row.outcome,
            summary,
            &provenance,
        )?;
    }
    folder.file(COMPARE_FILE, compare.as_bytes())?;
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
    // the documented statuses: a diverged sensitivity run, and the percentiles of a command
    // none of whose trials completed
    let all_diverged: Vec<usize> = (outcome.commands.iter().enumerate())
        .filter(|(_, c)| c.diverged == outcome.trials)
        .map(|(i, _)| i)
        .collect();
    let status = |path: &str| {
        path.starts_with("sensitivity[")
            || all_diverged.iter().any(|i| {
                [
                    "tracking.",
                    "residual.",
                    "peak_torque.",
                    "peak_torque_ratio.",
                    "base_drift.",
                ]
                .iter()
                .any(|f| path.starts_with(&format!("commands[{i}].{f}")))
            })
    };
    let record = finite_json_text(outcome, &target.join("robustness.json"), &status)?;
    let folder = OutputFolder::begin(target, FolderKind::Robustness, inputs)?;
    folder.file("robustness.json", record.as_bytes())?;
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
