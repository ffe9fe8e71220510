//! The command line only parses, calls the library, writes and prints: every file a command
//! writes is byte for byte the file the library call gives through `flextraj::io`, for `plan`,
//! `optimize`, `simulate` and `compare` on the shipped scenarios (timings aside).

mod common;

use common::Scratch;
use flextraj::io::{self, FolderKind};
use flextraj::scenario::Scenario;
use flextraj::study::{self, CompareOptions, OptimizeOptions, PlanOptions, SimulateOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn flextraj(args: &[&std::ffi::OsStr]) {
    let out = Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .args(args)
        .output()
        .expect("the flextraj binary runs");
    assert!(
        out.status.success(),
        "flextraj {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// JSON with the wall-clock fields removed (they differ between any two runs).
fn without_timings(text: &str) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(map) => {
                for key in [
                    "compute_time_s",
                    "wall_time_s",
                    "total_time_s",
                    "real_time_factor",
                ] {
                    map.remove(key);
                }
                map.values_mut().for_each(strip);
            }
            serde_json::Value::Array(list) => list.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: serde_json::Value = serde_json::from_str(text).expect("JSON");
    strip(&mut v);
    v
}

/// Every file under `a` equals the file under `b` at the same place (JSON up to timings, with
/// the same key order), and the two trees hold the same files.
fn same_tree(a: &Path, b: &Path) {
    let mut files = Vec::new();
    let mut stack = vec![a.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                files.push(path.strip_prefix(a).unwrap().to_path_buf());
            }
        }
    }
    assert!(files.len() >= 4, "{files:?}");
    for rel in &files {
        let (x, y) = (
            std::fs::read_to_string(a.join(rel)).unwrap(),
            std::fs::read_to_string(b.join(rel))
                .unwrap_or_else(|_| panic!("{} missing from the library's outputs", rel.display())),
        );
        // Folders name themselves and their inputs: the two runs wrote to different places.
        let y = y.replace(&b.display().to_string(), &a.display().to_string());
        if rel.extension().is_some_and(|e| e == "json") {
            let (jx, jy) = (without_timings(&x), without_timings(&y));
            assert_eq!(jx, jy, "{}", rel.display());
            let keys = |v: &serde_json::Value| {
                v.as_object().map(|m| m.keys().cloned().collect::<Vec<_>>())
            };
            assert_eq!(keys(&jx), keys(&jy), "key order of {}", rel.display());
        } else if rel.ends_with("scenario.toml") {
            // The first line says where the scenario was read from: the plan folder's copy, or
            // the built-in one.
            let body = |t: &str| {
                t.lines()
                    .filter(|l| !l.starts_with('#'))
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            assert_eq!(body(&x), body(&y), "{}", rel.display());
        } else {
            assert!(x == y, "{} differs", rel.display());
        }
    }
}

#[test]
fn plan_and_simulate_write_what_the_library_gives() {
    let dir = Scratch::new("agree", "plan");
    let (cli, lib) = (dir.0.join("cli"), dir.0.join("lib"));
    flextraj(&[
        "plan".as_ref(),
        "--base".as_ref(),
        "controlled".as_ref(),
        "--out".as_ref(),
        cli.join("plan").as_os_str(),
    ]);
    flextraj(&[
        "simulate".as_ref(),
        "--plan".as_ref(),
        cli.join("plan").as_os_str(),
        "--settle".as_ref(),
        "1".as_ref(),
        "--out".as_ref(),
        cli.join("sim").as_os_str(),
    ]);
    let scenario = Scenario::load(None).unwrap();
    let options = PlanOptions {
        base: Some(flextraj::scenario::BaseMode::Controlled),
        ..PlanOptions::default()
    };
    let plan = study::plan(&scenario, &options).unwrap();
    io::write_plan_folder(
        &lib.join("plan"),
        FolderKind::Plan,
        &plan.plan,
        &plan.profile,
        &plan.summary,
        &scenario,
        &[],
    )
    .unwrap();
    // The simulation of the plan in memory equals that of the plan read back from its files.
    let sim_options = SimulateOptions {
        settle: 1.0,
        plan_source: cli.join("plan"),
        plan_scenario: scenario.name.clone(),
        ..SimulateOptions::default()
    };
    let sim = study::simulate(&scenario, &plan.plan, &sim_options, &mut |_| {}).unwrap();
    io::write_sim_folder(&lib.join("sim"), &sim, &scenario, &[]).unwrap();
    same_tree(&cli.join("plan"), &lib.join("plan"));
    same_tree(&cli.join("sim"), &lib.join("sim"));
}

#[test]
fn optimize_writes_what_the_library_gives() {
    let dir = Scratch::new("agree", "optimize");
    let (cli, lib) = (dir.0.join("cli"), dir.0.join("lib"));
    let path = scenario_path("case3_controlled.toml");
    flextraj(&[
        "optimize".as_ref(),
        path.as_os_str(),
        "--out".as_ref(),
        cli.as_os_str(),
    ]);
    let scenario = Scenario::load(Some(&path)).unwrap();
    let outcome = study::optimize(&scenario, &OptimizeOptions::default(), &mut |_| {}).unwrap();
    io::write_plan_folder(
        &lib,
        FolderKind::Optimize,
        &outcome.solution.plan,
        &outcome.solution.profile,
        &outcome.summary,
        &outcome.scenario,
        &[],
    )
    .unwrap();
    same_tree(&cli, &lib);
}

#[test]
fn compare_writes_what_the_library_gives() {
    let dir = Scratch::new("agree", "compare");
    let (cli, lib) = (dir.0.join("cli"), dir.0.join("lib"));
    flextraj(&[
        "compare".as_ref(),
        "--settle".as_ref(),
        "1".as_ref(),
        "--out".as_ref(),
        cli.as_os_str(),
    ]);
    let scenario = Scenario::load(None).unwrap();
    let options = CompareOptions {
        settle: 1.0,
        out: lib.clone(),
    };
    let table = study::compare(&scenario, &options, &mut |_| {}).unwrap();
    io::write_compare_folder(&lib, &table, &scenario, &[]).unwrap();
    same_tree(&cli, &lib);
    // The paper's section 6.1 through the library: the feedforward tracks, the others do not.
    assert!(table.rows[0].max_error_during() > 1e-2);
    assert!(table.rows[1].max_error_during() < 1e-8);
    assert!(table.rows[2].max_error_during() > 1e-2);
    assert!(table.rows[3].max_error_during() < 1e-8);
}
