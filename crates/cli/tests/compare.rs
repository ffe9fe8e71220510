//! Feedforward → simulation → the path again: `flextraj compare` on the built-in case study
//! reproduces the paper's section 6.1 (Figs. 5–6).

use serde_json::Value;
use std::process::Command;

#[test]
fn feedforward_tracks_and_naive_or_base_unaware_commands_oscillate() {
    let out = std::env::temp_dir().join(format!("flextraj-roundtrip-{}", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .args(["compare", "--settle", "10", "--out"])
        .arg(&out)
        .output()
        .expect("run flextraj compare");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    let rows = j["rows"].as_array().unwrap();
    let row = |folder: &str| rows.iter().find(|r| r["folder"] == folder).unwrap();
    let get = |r: &Value, k: &str| r[k].as_f64().unwrap();
    for ff in ["fixed-feedforward", "free-feedforward"] {
        let r = row(ff);
        assert!(get(r, "max_error_during") <= 2e-4, "{ff}: {r}");
        assert!(get(r, "residual_vibration") <= 1e-6, "{ff}: {r}");
    }
    for bad in ["fixed-naive", "free-fixed-base"] {
        let r = row(bad);
        assert!(
            get(r, "max_error_during").max(get(r, "residual_vibration")) > 1e-2,
            "{bad}: {r}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_row_that_diverges_is_written_with_its_status_and_the_command_fails() {
    // Case 1 at a snap, jerk and acceleration far beyond its limits: the fixed-base feedforward
    // winds the wrist's spring by ten radians, and its simulation at the default step diverges.
    let dir = std::env::temp_dir().join(format!("flextraj-compare-div-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let case =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/case1_free.toml");
    let text = std::fs::read_to_string(case).unwrap().replace(
        "eta = [0.04, 0.05, 0.02, 0.3]",
        "eta = [0.2, 0.2, 0.2, 2.0]",
    );
    let file = dir.join("fast.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("cmp");
    let o = Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .args(["compare", "--settle", "1", "--out"])
        .arg(&out)
        .arg(&file)
        .output()
        .expect("run flextraj compare");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("fixed base / feedforward (eq. 7): the simulation diverged at t =")
            && err.contains("compare.json and every row's folder are written"),
        "{err}"
    );
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let fixed = &rows[1];
    assert!(
        fixed["status"]["diverged"]["t"].as_f64().unwrap() > 0.0,
        "{fixed}"
    );
    assert!(fixed["max_error_after"].is_null() && fixed["residual_vibration"].is_null());
    // The free-floating feedforward still tracks, and its row says it completed.
    assert_eq!(rows[3]["status"], "completed");
    assert!(
        rows[3]["max_error_during"].as_f64().unwrap() < 1e-6,
        "{}",
        rows[3]
    );
    assert!(out.join("fixed-feedforward").join("summary.json").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
