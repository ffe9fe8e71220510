//! Fixtures shared by the root crate's integration tests (and by the command line's tests,
//! which include this module by path): the case study and its two configurations, small
//! models with a known closed form, analytic signals, simulator settings, scenario editing and
//! scratch folders. Defined once here so that every test file builds its cases the same way.
//!
//! Each test binary uses a part of these helpers only, so unused ones are not warnings here.
//! Allocation counting is in `counting.rs`, apart: it installs a global allocator, which only
//! the test binaries that prove "no allocation" should carry.
#![allow(dead_code)]

pub mod models;
pub mod motor;
pub mod optimize;
pub mod signals;
pub mod sim;

use flextraj::dynamics::Model;
use flextraj::scenario::{Origin, Scenario, ScenarioFile, BUILTIN_SCENARIO};

/// A start configuration q_a (rad): the former case study's (`scenarios/legacy/`), kept by the
/// tests that need a fixed, known configuration pair.
pub const Q_A: [f64; 7] = [0.0, -0.6, 0.0, 1.2, 0.0, 0.6, 0.0];
/// The former case study's end configuration q_b (rad).
pub const Q_B: [f64; 7] = [0.7, -0.85, 0.5, 1.45, -0.6, 0.85, 0.9];

/// How many random cases a stress test runs: `FLEXTRAJ_STRESS_CASES` if set, else `default`.
pub fn stress_cases(default: usize) -> usize {
    std::env::var("FLEXTRAJ_STRESS_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The model of the built-in scenario (the paper's case study).
pub fn case_study() -> Model {
    Scenario::load(None).expect("built-in scenario").model
}

/// The built-in scenario with each `(from, to)` text edit applied in turn (each target must
/// be present), parsed and built; errors as their messages.
pub fn edited(edits: &[(&str, &str)]) -> Result<Scenario, String> {
    let mut text = BUILTIN_SCENARIO.to_string();
    for (from, to) in edits {
        assert!(
            text.contains(from),
            "test edit target '{from}' not in the scenario"
        );
        text = text.replacen(from, to, 1);
    }
    let file = ScenarioFile::parse(&text, &Origin::Builtin).map_err(|e| e.to_string())?;
    Scenario::build(file, Origin::Builtin).map_err(|e| e.to_string())
}

/// A fresh empty folder `flextraj-{name}-{process id}` under the system's temporary directory.
pub fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("flextraj-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep table (`sweep.csv`) as text fields, its wall-time column blanked: what two runs of
/// the same sweep must agree on.
pub fn table_without_time(path: &std::path::Path) -> Vec<Vec<String>> {
    let mut rd = csv::Reader::from_path(path).unwrap();
    let header = rd.headers().unwrap().clone();
    let t = header.iter().position(|h| h == "wall_time_s").unwrap();
    let mut out = vec![header.iter().map(String::from).collect::<Vec<_>>()];
    for rec in rd.records() {
        let rec = rec.unwrap();
        let mut v: Vec<String> = rec.iter().map(String::from).collect();
        v[t] = String::new();
        out.push(v);
    }
    out
}
