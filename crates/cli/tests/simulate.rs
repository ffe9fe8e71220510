//! `flextraj simulate` end to end: the documented files, and errors that name what is wrong.

#[path = "../../../tests/common/mod.rs"]
mod common;

use common::signals::{smoothstep, Smooth};
use common::{case_study, scratch_dir};
use flextraj::dynamics::Model;
use flextraj::sim::SignalPoint;
use nalgebra::DVector;

fn ones(n: usize) -> DVector<f64> {
    DVector::from_element(n, 1.0)
}

/// Writes trajectory.csv and summary.json of a 2 s smooth motion at 100 Hz.
fn write_plan(dir: &std::path::Path, model: &Model, base: &str) {
    let period = 0.01;
    let duration = 2.0;
    let smooth = Smooth::case_study(duration, period, ones(7));
    let mut p = SignalPoint::zeros(7);
    let mut text = String::from("t,lambda");
    for prefix in ["q", "qd", "q_m", "tau_m"] {
        for i in 1..=7 {
            text.push_str(&format!(",{prefix}_{i}"));
        }
    }
    text.push('\n');
    for k in 0..=200 {
        let t = k as f64 * period;
        smooth.at(t, &mut p);
        let mut row = vec![t, smoothstep(t / duration)[0]];
        row.extend(p.value.iter());
        row.extend(p.rate.iter());
        row.extend(
            p.value
                .iter()
                .zip(model.drives())
                .map(|(q, d)| q * d.gear_ratio),
        );
        row.extend(
            p.rate
                .iter()
                .zip(model.drives())
                .map(|(v, d)| d.motor_damping * v * d.gear_ratio),
        );
        let cells: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    std::fs::write(dir.join("trajectory.csv"), text).unwrap();
    let summary = format!(
        r#"{{"scenario": "baxter-satellite", "base_mode": "{base}", "rate": 100.0, "T_f": {duration}}}"#
    );
    std::fs::write(dir.join("summary.json"), summary).unwrap();
}

fn flextraj(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .args(args)
        .output()
        .expect("the flextraj binary runs")
}

#[test]
fn simulate_command_writes_the_documented_files() {
    let model = case_study();
    let dir = scratch_dir("sim-cli");
    let plan = dir.join("plan");
    std::fs::create_dir_all(&plan).unwrap();
    write_plan(&plan, &model, "free");
    let out = dir.join("out");
    let result = flextraj(&[
        "simulate",
        "--plan",
        plan.to_str().unwrap(),
        "--settle",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let csv = std::fs::read_to_string(out.join("simulation.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 7 + 7 + 7 + 7);
    assert_eq!(&header[..2], &["t", "q_1"]);
    assert_eq!(
        &header[15..22],
        &["base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz"]
    );
    assert_eq!(header[22], "err_1");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 301); // t = 0 … 3 s at 100 Hz
                                 // err = q − q_d at every instant, and the summary's max error is the largest of them
    let smooth = Smooth::case_study(2.0, 0.01, ones(7));
    let mut p = SignalPoint::zeros(7);
    let mut largest = 0.0_f64;
    for row in &rows {
        smooth.at(row[0], &mut p);
        for i in 0..7 {
            assert!((row[22 + i] - (row[1 + i] - p.value[i])).abs() < 1e-12);
            if row[0] <= 2.0 {
                largest = largest.max(row[22 + i].abs());
            }
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["settings"]["base_mode"], "free");
    let max_motion = summary["metrics"]["overall"]["max_motion"]
        .as_f64()
        .unwrap();
    assert!(
        (max_motion - largest).abs() <= 1e-12 * largest,
        "{max_motion} vs {largest}"
    );
    assert!(summary["real_time_factor"].as_f64().unwrap() > 0.0);
    // (a violent 2 s naive motion: a loose bound; the conservation tests are above)
    let drift = summary["health"]["momentum_drift_relative"]
        .as_f64()
        .unwrap();
    // (at the default step: a loose bound; the conservation tests are in tests/sim_*.rs)
    assert!(drift < 1e-6, "{drift:e}");
    assert_eq!(summary["settings"]["integrator"], "rk6");
    assert_eq!(summary["settings"]["sixth_order"], true);
    // RK4 on request, at its own accuracy step: more steps per period, the same motion
    let rk4_out = dir.join("out-rk4");
    let result = flextraj(&[
        "simulate",
        "--plan",
        plan.to_str().unwrap(),
        "--settle",
        "1",
        "--integrator",
        "rk4",
        "--out",
        rk4_out.to_str().unwrap(),
    ]);
    assert!(result.status.success());
    let rk4: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rk4_out.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(rk4["settings"]["integrator"], "rk4");
    assert_eq!(rk4["settings"]["sixth_order"], false);
    assert!(
        rk4["settings"]["substeps"].as_u64().unwrap()
            > summary["settings"]["substeps"].as_u64().unwrap()
    );
    let rk4_max = rk4["metrics"]["overall"]["max_motion"].as_f64().unwrap();
    assert!((rk4_max - max_motion).abs() < 1e-6 * max_motion);
    std::fs::remove_dir_all(&rk4_out).unwrap();
    // exactly the documented files, and no temporary left behind, in the folder or beside it
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "manifest.json",
            "scenario.toml",
            "simulation.csv",
            "summary.json"
        ],
    );
    let beside: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(beside.is_empty(), "{beside:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_command_names_what_is_wrong() {
    let model = case_study();
    let dir = scratch_dir("sim-cli-errors");
    let plan = dir.join("plan");
    std::fs::create_dir_all(&plan).unwrap();
    write_plan(&plan, &model, "fixed");
    let out = dir.join("out");
    let stderr = |args: &[&str]| {
        let r = flextraj(args);
        assert!(!r.status.success());
        String::from_utf8_lossy(&r.stderr).into_owned()
    };
    let (p, o) = (plan.to_str().unwrap(), out.to_str().unwrap());
    let msg = stderr(&["simulate", "--plan", p, "--settle", "-1", "--out", o]);
    assert!(
        msg.contains("settle time (s) = -1, expected finite and ≥ 0"),
        "{msg}"
    );
    let msg = stderr(&[
        "simulate",
        "--plan",
        p,
        "--command",
        "naive",
        "--drive",
        "torque",
        "--out",
        o,
    ]);
    assert!(msg.contains("command naive is a motor position"), "{msg}");
    let missing = dir.join("nowhere");
    let msg = stderr(&["simulate", "--plan", missing.to_str().unwrap(), "--out", o]);
    assert!(
        msg.contains("cannot read") && msg.contains("summary.json"),
        "{msg}"
    );
    // a malformed field: line and column
    let text = std::fs::read_to_string(plan.join("trajectory.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
    cells[5] = "oops".into();
    lines[3] = cells.join(",");
    std::fs::write(plan.join("trajectory.csv"), lines.join("\n") + "\n").unwrap();
    let msg = stderr(&["simulate", "--plan", p, "--out", o]);
    assert!(
        msg.contains("trajectory.csv, line 4, column 6: 'q_4' = 'oops' is not a finite number"),
        "{msg}"
    );
    // a plan with fewer joints than the scenario
    let short: Vec<String> = text
        .lines()
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let keep: Vec<&str> = [&c[..8], &c[9..15], &c[16..22], &c[23..29]].concat();
            keep.join(",")
        })
        .collect();
    std::fs::write(plan.join("trajectory.csv"), short.join("\n") + "\n").unwrap();
    let msg = stderr(&["simulate", "--plan", p, "--out", o]);
    assert!(
        msg.contains("6 joints in trajectory.csv, but scenario 'baxter-satellite' has 7"),
        "{msg}"
    );
    // the fixed-base command needs a fixed-base plan
    write_plan(&plan, &model, "free");
    let msg = stderr(&[
        "simulate",
        "--plan",
        p,
        "--command",
        "fixed-base",
        "--out",
        o,
    ]);
    assert!(
        msg.contains("expects a plan made for a fixed base"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
