//! Every file flextraj reads or writes, in one place: a writer and a reader per format, and the
//! rules that keep outputs whole.
//!
//! | file | writer | reader | what |
//! |---|---|---|---|
//! | `trajectory.csv` | [`trajectory::write`] | [`trajectory::parse`] | the sampled plan, one row per control sample |
//! | `simulation.csv` | [`simulation::write`] | [`simulation::parse`] | a simulated run at the control instants |
//! | `summary.json`, `compare.json` | [`json_text`] | [`read_json`] | the typed outcome records of [`crate::study`] |
//! | `scenario.toml`, `model.toml` | [`provenance`] | [`provenance::read`] | what a folder was made from |
//! | testbed records `t,q_m,q` | [`record::write`] | [`record::read`] | an identification experiment |
//! | `table3.csv`, `moves.csv`, … of `flextraj testbed` | [`testbed`] | [`testbed`] | the virtual testbed |
//! | MCAP (`flextraj export --mcap`) | [`mcap::write`] | — | a recording of the motion as ROS 2 messages |
//! | `manifest.json` | [`OutputFolder::commit`] | [`Manifest::read`] | which command made a folder, and its files |
//!
//! # Outputs are whole or absent
//!
//! A command's output folder is one unit ([`OutputFolder`]): every file is written into a hidden
//! staging folder beside the target, and only when all are complete is the staging folder
//! swapped into place (the previous folder renamed aside, the new one renamed in, the previous
//! one removed). A failure at any point — a full disk, an error halfway, a refused input —
//! removes the staging folder and leaves the previous outputs as they were; a run never leaves a
//! folder with files from two runs. A run killed inside the swap, after the previous folder was
//! set aside (`.NAME.old-PID`) and before the new one was renamed in, leaves the previous folder
//! recoverable: the next run renames it back before anything else, and a set-aside folder is
//! deleted only once a new folder is complete in its place. Single files ([`write_atomic`]) go through a temporary file
//! and a rename.
//!
//! A command refuses to write over its own inputs, into a folder that holds an input, or over a
//! folder made by another command (the folder's `manifest.json` says which; folders without one
//! are recognised by their files). Files that a folder holds besides its own and the report's
//! are never deleted: the command refuses and names them.

pub mod finite;
mod folders;
pub mod mcap;
pub mod mesh;
pub mod provenance;
pub mod record;
pub mod robustness;
pub mod ros2;
pub mod simulation;
pub(crate) mod sweep_table;
pub mod testbed;
pub mod trajectory;
pub mod urdf;

pub use folders::{
    write_compare_folder, write_plan_folder, write_robustness_folder, write_sim_folder,
};

use std::io::Write;
use std::path::{Path, PathBuf};

/// Name of the trajectory file in a plan folder.
pub const TRAJECTORY_FILE: &str = "trajectory.csv";
/// Name of the summary file in plan, optimize and simulate folders.
pub const SUMMARY_FILE: &str = "summary.json";
/// The exact time law of a plan ([`flextraj_profile::TimeLaw`]): breakpoints and, per piece,
/// [λ, λ̇, λ̈, λ⃛] at its start and its snap.
pub const TIMELAW_FILE: &str = "timelaw.json";
/// Name of the simulated run in a simulate folder.
pub const SIMULATION_FILE: &str = "simulation.csv";
/// Name of the table of a compare folder.
pub const COMPARE_FILE: &str = "compare.json";
/// Name of the copy of the scenario a folder was made from.
pub const SCENARIO_FILE: &str = "scenario.toml";
/// Name of the copy of the robot model file, when the scenario's model is not built in.
pub const MODEL_FILE: &str = "model.toml";
/// Name of the file that says which command made a folder.
pub const MANIFEST_FILE: &str = "manifest.json";
/// What `flextraj report` adds to any folder: these are replaced by a new run too.
pub const REPORT_ENTRIES: [&str; 2] = ["report.html", "figures"];

/// Errors reading or writing files. Every message names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// A file or folder cannot be written.
    #[error("cannot write '{}'", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file cannot be read.
    #[error("cannot read '{}'", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is malformed: where, and what was expected.
    #[error("{}{}: {message}", file.display(), location(*line, *column))]
    Format {
        /// The file.
        file: PathBuf,
        /// 1-based line, when the problem is on one line.
        line: Option<u64>,
        /// 1-based column (field number), when the problem is in one field.
        column: Option<usize>,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A record to be written holds NaN or ±inf where a result belongs ([`finite`]): nothing of
    /// the folder is written.
    #[error(
        "'{}': {field} = {value} is not a finite number: a result cannot be written as null",
        file.display()
    )]
    NonFinite {
        /// The file that would have held it.
        file: PathBuf,
        /// The field, as its path in the record (`peaks.motor_torque[3]`).
        field: String,
        /// The value (NaN, inf or -inf).
        value: f64,
    },
    /// A write that would destroy something: an input, another command's folder, a user's file.
    #[error("refusing to write '{}': {message}", path.display())]
    Refused {
        /// The output that was asked for.
        path: PathBuf,
        /// Why, and what to do instead.
        message: String,
    },
}

fn location(line: Option<u64>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(", line {l}, column {c}"),
        (Some(l), None) => format!(", line {l}"),
        (None, Some(c)) => format!(", column {c}"),
        (None, None) => String::new(),
    }
}

impl IoError {
    /// A [`IoError::Format`] error without a position.
    pub fn format(file: &Path, message: impl Into<String>) -> IoError {
        IoError::Format {
            file: file.to_owned(),
            line: None,
            column: None,
            message: message.into(),
        }
    }
}

/// Creates `dir` (and its parents) if needed.
pub fn ensure_dir(dir: &Path) -> Result<(), IoError> {
    std::fs::create_dir_all(dir).map_err(|source| IoError::Write {
        path: dir.to_owned(),
        source,
    })
}

/// A figure written to `path` as PNG or SVG by the file's extension (`.png`, `.svg`),
/// atomically; another extension is an error naming the file.
pub fn write_figure(path: &Path, figure: &flextraj_plot::Figure) -> Result<(), crate::Error> {
    let bytes = match path.extension().and_then(|e| e.to_str()) {
        Some("png") => flextraj_plot::to_png_bytes(figure)?,
        Some("svg") => flextraj_plot::to_svg_string(figure)?.into_bytes(),
        _ => {
            return Err(crate::Error::Invalid {
                item: "figure file".into(),
                value: path.display().to_string(),
                expected: "a .png or .svg file name".into(),
            })
        }
    };
    Ok(write_atomic(path, &bytes)?)
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, synced, then renamed into
/// place. On any failure the temporary is removed and `path` keeps its previous contents.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let file_name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|source| IoError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Reads a whole text file, with the bare cause as the error (for callers whose own error
/// names the file).
pub(crate) fn read_string(path: &Path) -> std::io::Result<String> {
    std::fs::read_to_string(path)
}

/// Reads a whole text file.
pub fn read_text(path: &Path) -> Result<String, IoError> {
    read_string(path).map_err(|source| IoError::Read {
        path: path.to_owned(),
        source,
    })
}

/// Reads a time-law record (`timelaw.json`, [`flextraj_profile::TimeLaw`]) and rebuilds the law
/// from it (checked by [`flextraj_profile::Profile::from_record`]); every error names the file.
pub fn read_time_law(path: &Path) -> Result<flextraj_profile::Profile, crate::Error> {
    use crate::Error;
    let name = path.display();
    let text = read_string(path).map_err(|e| {
        Error::Usage(e.to_string()).context(format!("cannot read time law '{name}'"))
    })?;
    let record: flextraj_profile::TimeLaw = serde_json::from_str(&text).map_err(|e| {
        Error::Usage(e.to_string()).context(format!("'{name}': not a time-law record"))
    })?;
    flextraj_profile::Profile::from_record(&record)
        .map_err(|e| Error::from(e).context(format!("'{name}'")))
}

/// Pretty JSON of a record, with a final newline: the text of every JSON file flextraj writes.
pub fn json_text(record: &impl serde::Serialize) -> String {
    // Records are plain data (numbers, strings, maps with string keys): serialisation cannot
    // fail; a failure would be a bug in a record type, reported in the text itself.
    serde_json::to_string_pretty(record).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
        + "\n"
}

/// [`json_text`] of a record that holds no NaN or ±inf ([`finite::first_non_finite`]), except
/// at the paths `allowed` accepts (a documented status, written as `null`); `file` names the
/// file in the error.
pub fn finite_json_text(
    record: &impl serde::Serialize,
    file: &Path,
    allowed: &dyn Fn(&str) -> bool,
) -> Result<String, IoError> {
    match finite::first_non_finite(record, allowed) {
        None => Ok(json_text(record)),
        Some((field, value)) => Err(IoError::NonFinite {
            file: file.to_owned(),
            field,
            value,
        }),
    }
}

/// Reads a JSON file into a record; errors name the file, line and column.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, IoError> {
    parse_json(path, &read_text(path)?)
}

/// Parses JSON text into a record; `path` names it in errors.
pub fn parse_json<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T, IoError> {
    serde_json::from_str(text).map_err(|e| IoError::Format {
        file: path.to_owned(),
        line: Some(e.line() as u64),
        column: Some(e.column()),
        message: match e.classify() {
            serde_json::error::Category::Syntax | serde_json::error::Category::Eof => {
                format!("not valid JSON: {e}")
            }
            _ => strip_position(&e.to_string()),
        },
    })
}

/// serde_json appends " at line L column C" to its messages; the position is printed apart.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

/// A CSV file of numbers: the header line, then one line per row, each number in Rust's
/// shortest representation that reads back to the same f64.
pub fn csv_text(header: &[String], rows: impl Iterator<Item = Vec<f64>>) -> String {
    use std::fmt::Write as _;
    let mut out = String::with_capacity(1 << 20);
    out.push_str(&header.join(","));
    out.push('\n');
    for row in rows {
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            let _ = write!(out, "{v}");
        }
        out.push('\n');
    }
    out
}

/// Column names `prefix_1..prefix_n`.
pub fn columns(prefix: &str, n: usize) -> impl Iterator<Item = String> + '_ {
    (1..=n).map(move |i| format!("{prefix}_{i}"))
}

/// The command that made a folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FolderKind {
    /// `flextraj plan`.
    Plan,
    /// `flextraj optimize`.
    Optimize,
    /// `flextraj simulate`.
    Simulate,
    /// `flextraj compare`.
    Compare,
    /// `flextraj testbed`.
    Testbed,
    /// `flextraj robustness`.
    Robustness,
    /// `flextraj sweep`.
    Sweep,
    /// The `figures/` folder that `flextraj report` adds to any folder.
    Figures,
}

impl FolderKind {
    /// The command's name.
    pub fn as_str(self) -> &'static str {
        match self {
            FolderKind::Plan => "plan",
            FolderKind::Optimize => "optimize",
            FolderKind::Simulate => "simulate",
            FolderKind::Compare => "compare",
            FolderKind::Testbed => "testbed",
            FolderKind::Robustness => "robustness",
            FolderKind::Sweep => "sweep",
            FolderKind::Figures => "report",
        }
    }

    /// The files a folder of this kind written before manifests existed is recognised by.
    fn legacy_marker(self) -> Option<&'static str> {
        match self {
            FolderKind::Plan | FolderKind::Optimize => Some(TRAJECTORY_FILE),
            FolderKind::Simulate => Some(SIMULATION_FILE),
            FolderKind::Compare => Some(COMPARE_FILE),
            FolderKind::Testbed => Some("table3.csv"),
            FolderKind::Robustness | FolderKind::Sweep | FolderKind::Figures => None,
        }
    }
}

/// `manifest.json`: which command made a folder, with which version, and the folder's entries.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    /// The command.
    pub command: FolderKind,
    /// flextraj's version.
    pub version: String,
    /// Files and sub-folders the command wrote, sorted.
    pub entries: Vec<String>,
}

impl Manifest {
    /// Reads `dir/manifest.json`, `Ok(None)` when there is none.
    pub fn read(dir: &Path) -> Result<Option<Manifest>, IoError> {
        let path = dir.join(MANIFEST_FILE);
        if !path.exists() {
            return Ok(None);
        }
        read_json(&path).map(Some)
    }
}

/// An output folder being written: files go into a staging folder, [`OutputFolder::commit`]
/// swaps it into place (module doc). Dropped without a commit, it removes the staging folder.
#[derive(Debug)]
pub struct OutputFolder {
    target: PathBuf,
    staging: PathBuf,
    kind: FolderKind,
    committed: bool,
}

/// `path` made absolute and free of `.`/`..` where it exists; as given otherwise.
fn canonical(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    // The path does not exist (yet): canonicalise its nearest existing ancestor.
    let mut tail = Vec::new();
    let mut head = path.to_path_buf();
    while !head.as_os_str().is_empty() {
        if let Ok(p) = std::fs::canonicalize(&head) {
            return tail
                .iter()
                .rev()
                .fold(p, |acc: PathBuf, part| acc.join(part));
        }
        match (head.file_name(), head.parent()) {
            (Some(name), Some(parent)) => {
                tail.push(name.to_owned());
                head = parent.to_path_buf();
            }
            _ => break,
        }
    }
    std::env::current_dir()
        .map(|cwd| cwd.join(path))
        .unwrap_or_else(|_| path.to_path_buf())
}

impl OutputFolder {
    /// Starts writing the output folder `target` of a `kind` command that reads `inputs`
    /// (files or folders). Refuses (before anything is written) when `target` is an input,
    /// holds one or lies inside one, is a file, or is a non-empty folder that another command
    /// made or that holds files of the user's.
    pub fn begin(target: &Path, kind: FolderKind, inputs: &[&Path]) -> Result<Self, IoError> {
        let refuse = |message: String| IoError::Refused {
            path: target.to_owned(),
            message,
        };
        if target.as_os_str().is_empty() {
            return Err(refuse("the output folder has an empty name".into()));
        }
        let abs = canonical(target);
        for input in inputs {
            let input_abs = canonical(input);
            if abs == input_abs || input_abs.starts_with(&abs) || abs.starts_with(&input_abs) {
                return Err(refuse(format!(
                    "it is or holds the input '{}'; choose another output folder",
                    input.display()
                )));
            }
        }
        if abs.parent().is_none() {
            return Err(refuse(
                "a file-system root cannot be an output folder".into(),
            ));
        }
        let parent = abs.parent().map(Path::to_path_buf).unwrap_or_default();
        let name = abs
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        // A swap interrupted after the previous folder was set aside: put it back first, so
        // that it is checked, kept on failure and replaced only by a complete run.
        restore_interrupted(&parent, &name, &abs);
        if target.exists() {
            if !target.is_dir() {
                return Err(refuse(
                    "it is a file, not a folder; choose another output folder".into(),
                ));
            }
            check_replaceable(target, kind).map_err(refuse)?;
        }
        ensure_dir(&parent)?;
        remove_stale(&parent, &name, false);
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&staging);
        std::fs::create_dir(&staging).map_err(|source| IoError::Write {
            path: staging.clone(),
            source,
        })?;
        Ok(OutputFolder {
            target: abs,
            staging,
            kind,
            committed: false,
        })
    }

    /// The folder the outputs will have when committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Where the outputs are being written (the staging folder): for writers that need a path,
    /// such as nested output folders.
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Writes one file of the folder (`name` may hold sub-folders, created as needed).
    pub fn file(&self, name: &str, bytes: &[u8]) -> Result<(), IoError> {
        let path = self.staging.join(name);
        if let Some(parent) = path.parent() {
            ensure_dir(parent)?;
        }
        let err = |source| IoError::Write {
            path: self.target.join(name),
            source,
        };
        let mut f = std::fs::File::create(&path).map_err(err)?;
        f.write_all(bytes).map_err(err)?;
        f.sync_all().map_err(err)
    }

    /// Writes the manifest (not for a report's `figures/`, which belongs to its parent's
    /// folder), then swaps the staging folder into place.
    pub fn commit(mut self) -> Result<PathBuf, IoError> {
        let mut entries: Vec<String> = std::fs::read_dir(&self.staging)
            .map_err(|source| IoError::Write {
                path: self.target.clone(),
                source,
            })?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        entries.push(MANIFEST_FILE.to_string());
        entries.sort();
        let manifest = Manifest {
            command: self.kind,
            version: env!("CARGO_PKG_VERSION").to_string(),
            entries,
        };
        if self.kind != FolderKind::Figures {
            self.file(MANIFEST_FILE, json_text(&manifest).as_bytes())?;
        }
        let swap_err = |source| IoError::Write {
            path: self.target.clone(),
            source,
        };
        if self.target.exists() {
            let old = self.staging.with_file_name(format!(
                ".{}.old-{}",
                self.target
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                std::process::id()
            ));
            let _ = std::fs::remove_dir_all(&old);
            std::fs::rename(&self.target, &old).map_err(swap_err)?;
            if let Err(source) = std::fs::rename(&self.staging, &self.target) {
                let _ = std::fs::rename(&old, &self.target);
                return Err(swap_err(source));
            }
            let _ = std::fs::remove_dir_all(&old);
        } else {
            std::fs::rename(&self.staging, &self.target).map_err(swap_err)?;
        }
        self.committed = true;
        // The new folder is complete: previous folders set aside by interrupted runs are now
        // superseded.
        if let (Some(parent), Some(name)) = (self.target.parent(), self.target.file_name()) {
            remove_stale(parent, &name.to_string_lossy(), true);
        }
        Ok(self.target.clone())
    }
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Whether an existing folder may be replaced by a `kind` command's outputs: `Err` says why not.
fn check_replaceable(dir: &Path, kind: FolderKind) -> Result<(), String> {
    let entries: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| format!("it cannot be listed: {e}"))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    let manifest = Manifest::read(dir).map_err(|e| format!("{e}"))?;
    let own: Vec<String> = match &manifest {
        Some(m) if m.command != kind => {
            return Err(format!(
                "it holds the outputs of `flextraj {}`; choose another output folder or remove it",
                m.command.as_str()
            ))
        }
        Some(m) => m.entries.clone(),
        None => {
            let marker = kind.legacy_marker();
            let other = [
                FolderKind::Plan,
                FolderKind::Simulate,
                FolderKind::Compare,
                FolderKind::Testbed,
            ]
            .into_iter()
            .find(|k| {
                k.legacy_marker() != marker
                    && k.legacy_marker()
                        .is_some_and(|f| entries.iter().any(|e| e == f))
            });
            if let Some(k) = other {
                return Err(format!(
                    "it holds the outputs of `flextraj {}`; choose another output folder or remove it",
                    k.as_str()
                ));
            }
            match marker {
                Some(m) if entries.iter().any(|e| e == m) => entries.clone(),
                _ => Vec::new(),
            }
        }
    };
    let foreign: Vec<&String> = entries
        .iter()
        .filter(|e| {
            let known = own.contains(e)
                || REPORT_ENTRIES.contains(&e.as_str())
                || (manifest.is_none() && legacy_own(kind, e));
            !known
        })
        .collect();
    if foreign.is_empty() {
        Ok(())
    } else {
        let names: Vec<&str> = foreign.iter().take(5).map(|s| s.as_str()).collect();
        Err(format!(
            "the folder holds {} that `flextraj {}` did not write ({}{}); choose another output \
             folder or remove them",
            if foreign.len() == 1 {
                "an entry"
            } else {
                "entries"
            },
            kind.as_str(),
            names.join(", "),
            if foreign.len() > 5 { ", …" } else { "" }
        ))
    }
}

/// The files a command wrote before manifests existed.
fn legacy_own(kind: FolderKind, name: &str) -> bool {
    match kind {
        FolderKind::Plan | FolderKind::Optimize => [TRAJECTORY_FILE, SUMMARY_FILE].contains(&name),
        FolderKind::Simulate => [SIMULATION_FILE, SUMMARY_FILE].contains(&name),
        FolderKind::Compare => {
            name == COMPARE_FILE
                || name.starts_with("plan-")
                || name.starts_with("fixed-")
                || name.starts_with("free-")
        }
        FolderKind::Testbed => {
            name.ends_with(".csv") || name.ends_with(".png") || name == SUMMARY_FILE
        }
        FolderKind::Figures => name.ends_with(".png") || name.ends_with(".svg"),
        FolderKind::Robustness | FolderKind::Sweep => false,
    }
}

/// Folders beside `name` in `parent` whose name starts with `.{name}.{what}-` and whose run
/// was killed (its process no longer exists, where the system can tell; never this process's).
fn left_by_killed_runs(parent: &Path, name: &str, what: &str) -> Vec<PathBuf> {
    let Ok(list) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    let prefix = format!(".{name}.{what}-");
    list.filter_map(|e| e.ok())
        .filter(|entry| {
            let file_name = entry.file_name().to_string_lossy().into_owned();
            file_name.strip_prefix(&prefix).is_some_and(|pid| {
                let alive = Path::new("/proc").is_dir() && Path::new("/proc").join(pid).exists();
                let ours = pid == std::process::id().to_string();
                !alive && !ours
            })
        })
        .map(|entry| entry.path())
        .collect()
}

/// Removes the staging folders of `name` left by killed runs (incomplete outputs), and with
/// `superseded` also the previous folders they had set aside (only once a new folder is
/// complete in their place: until then they are what [`restore_interrupted`] puts back).
fn remove_stale(parent: &Path, name: &str, superseded: bool) {
    for dir in left_by_killed_runs(parent, name, "partial") {
        let _ = std::fs::remove_dir_all(dir);
    }
    if superseded {
        for dir in left_by_killed_runs(parent, name, "old") {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

/// A run killed inside [`OutputFolder::commit`] between setting the previous folder aside
/// (`.{name}.old-PID`) and renaming the new one into place leaves no `target`: the previous
/// folder is renamed back (the most recent one, if several; the others are kept). With `target`
/// in place the set-aside folders are left until a new folder is complete.
fn restore_interrupted(parent: &Path, name: &str, target: &Path) {
    if target.exists() {
        return;
    }
    let newest = left_by_killed_runs(parent, name, "old")
        .into_iter()
        .filter(|p| p.is_dir())
        .max_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
    if let Some(old) = newest {
        let _ = std::fs::rename(old, target);
    }
}

/// Refuses an output file that is one of the command's input files.
pub fn refuse_overwriting_input(output: &Path, inputs: &[&Path]) -> Result<(), IoError> {
    let out = canonical(output);
    for input in inputs {
        if canonical(input) == out {
            return Err(IoError::Refused {
                path: output.to_owned(),
                message: format!(
                    "it is the input '{}'; choose another output file",
                    input.display()
                ),
            });
        }
    }
    Ok(())
}

/// A fresh folder under the system's temporary folder for a unit test of another module,
/// removed when dropped (the folder is `.0`).
#[cfg(test)]
pub(crate) struct Scratch(pub(crate) PathBuf);

#[cfg(test)]
impl Scratch {
    pub(crate) fn new(tag: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("flextraj-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

#[cfg(test)]
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[cfg(test)]
mod tests;
