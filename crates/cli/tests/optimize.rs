//! `flextraj optimize` end to end: the documented files, and bad input as a clear message.

use flextraj::scenario::BUILTIN_SCENARIO;
use std::path::PathBuf;
use std::process::Command;

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

const TORQUE_LIMITS: &str = "motor_torque = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0]";

#[test]
fn cli_writes_the_plan_and_the_summary() {
    let out = std::env::temp_dir().join(format!("flextraj-optimize-{}", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .arg("optimize")
        .arg(scenario_path("case1_free.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run flextraj");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let t_f = summary["T_f"].as_f64().unwrap();
    let t_0 = summary["initial"]["T_f"].as_f64().unwrap();
    assert!((t_0 - 27.896).abs() < 1e-3, "{t_0}");
    assert!(t_f > 0.0 && t_f < t_0);
    for key in [
        "eta",
        "gain_percent",
        "binding",
        "status",
        "iterations",
        "wall_time_s",
    ] {
        assert!(!summary[key].is_null(), "summary.json lacks {key}");
    }
    let binding = &summary["binding"][0];
    for key in ["name", "time", "value", "limit", "constraint"] {
        assert!(!binding[key].is_null(), "binding lacks {key}");
    }
    assert!(
        summary["constraint_evaluations"]["estimated"]
            .as_u64()
            .unwrap()
            > 0
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,lambda,q_1,"), "{header}");
    // One row per sample t_k = k / 400 up to the first at or after T_f.
    let rows = csv.lines().count() - 1;
    assert_eq!(rows, (t_f * 400.0).ceil() as usize + 1);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn cli_rejects_bad_input_with_a_message() {
    let dir = std::env::temp_dir().join(format!("flextraj-optimize-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |args: &[&std::ffi::OsStr]| {
        let o = Command::new(env!("CARGO_BIN_EXE_flextraj"))
            .arg("optimize")
            .args(args)
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .expect("run flextraj");
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (code, err) = run(&["--margin".as_ref(), "100".as_ref()]);
    assert_eq!(code, Some(1));
    assert!(err.contains("margin 100"), "{err}");
    // A joint-speed limit of zero: no motion satisfies it.
    let file = dir.join("zero_speed.toml");
    std::fs::write(
        &file,
        BUILTIN_SCENARIO.replacen(
            TORQUE_LIMITS,
            &format!("{TORQUE_LIMITS}\njoint_speed = 0.0"),
            1,
        ),
    )
    .unwrap();
    let (code, err) = run(&[file.as_os_str()]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("limits.joint_speed[0]") && err.contains("> 0"),
        "{err}"
    );
    // No limit at all.
    let file = dir.join("no_limits.toml");
    std::fs::write(&file, BUILTIN_SCENARIO.replacen(TORQUE_LIMITS, "", 1)).unwrap();
    let (code, err) = run(&[file.as_os_str()]);
    assert_eq!(code, Some(1));
    assert!(err.contains("no limit applies"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
