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
