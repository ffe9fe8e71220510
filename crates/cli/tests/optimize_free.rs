//! `flextraj optimize --time-law free` end to end: the free-form law shorter than the
//! bounded-snap optimum it starts from, its exact record in `timelaw.json` (the same law as the
//! plan), a simulation of the folder that tracks, and bad input as a clear message.

use flextraj::profile::{Profile, TimeLaw};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .args(args)
        .output()
        .expect("run flextraj")
}

fn json(file: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap()
}

#[test]
fn free_form_folder_holds_the_law_and_tracks() {
    let out = std::env::temp_dir().join(format!("flextraj-free-cli-{}", std::process::id()));
    let (opt, sim) = (out.join("opt"), out.join("sim"));
    let case = scenario_path("case1_free.toml");
    let o = run(&[
        "optimize".as_ref(),
        case.as_os_str(),
        "--time-law".as_ref(),
        "free".as_ref(),
        "--out".as_ref(),
        opt.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = json(&opt.join("summary.json"));
    let t_f = summary["T_f"].as_f64().unwrap();
    let t_bs = summary["bounded_snap"]["T_f"].as_f64().unwrap();
    assert!(t_f < t_bs && t_f <= 1.01 * 9.35, "{t_f} s vs {t_bs} s");
    assert_eq!(summary["intervals"], 300);
    assert_eq!(summary["profile_kind"], "free");
    for key in [
        "iterations",
        "constraint_evaluations",
        "wall_time_s",
        "binding",
    ] {
        assert!(!summary[key].is_null(), "summary.json lacks {key}");
    }
    // timelaw.json: the exact law of the plan, read back and validated.
    let record: TimeLaw =
        serde_json::from_str(&std::fs::read_to_string(opt.join("timelaw.json")).unwrap()).unwrap();
    assert_eq!(record.pieces.len(), 300);
    let law = Profile::from_record(&record).unwrap();
    assert_eq!(law.duration(), t_f);
    // plan --time-law plans along it again: the same command, sample for sample.
    let again = out.join("again");
    let o = run(&[
        "plan".as_ref(),
        case.as_os_str(),
        "--time-law".as_ref(),
        opt.join("timelaw.json").as_os_str(),
        "--out".as_ref(),
        again.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(again.join("trajectory.csv")).unwrap(),
        std::fs::read(opt.join("trajectory.csv")).unwrap()
    );
    assert_eq!(json(&again.join("summary.json"))["status"], "within_limits");
    // A record that does not end at rest is refused, naming what is wrong.
    let bad = out.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"kind":"free","distance":1,"duration":1,"breakpoints":[0,1],
            "pieces":[{"start":[0,0,0,0],"snap":24}]}"#,
    )
    .unwrap();
    let o = run(&[
        "plan".as_ref(),
        "--time-law".as_ref(),
        bad.as_os_str(),
        "--out".as_ref(),
        out.join("bad-plan").as_os_str(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("piece 0 end λ̇") && err.contains("ends at rest"),
        "{err}"
    );
    // The folder simulates as any optimize folder, and tracks.
    let o = run(&[
        "simulate".as_ref(),
        "--plan".as_ref(),
        opt.as_os_str(),
        "--settle".as_ref(),
        "5".as_ref(),
        "--out".as_ref(),
        sim.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for j in json(&sim.join("summary.json"))["metrics"]["joints"]
        .as_array()
        .unwrap()
    {
        let during = j["max_motion"].as_f64().unwrap();
        let residual = j["residual_vibration"].as_f64().unwrap();
        assert!(during <= 1e-8 && residual <= 1e-8, "{j}");
    }
    // Bad input: no intervals, or intervals shorter than a control period.
    for (m, message) in [
        ("0", "intervals = 0"),
        ("100000", "shorter than one control period"),
    ] {
        let o = run(&[
            "optimize".as_ref(),
            case.as_os_str(),
            "--time-law".as_ref(),
            "free".as_ref(),
            "--intervals".as_ref(),
            m.as_ref(),
            "--out".as_ref(),
            out.join("bad").as_os_str(),
        ]);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(message), "--intervals {m}: {err}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn every_plan_folder_holds_its_time_law() {
    let out = std::env::temp_dir().join(format!("flextraj-law-cli-{}", std::process::id()));
    let o = run(&["plan".as_ref(), "--out".as_ref(), out.as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let record: TimeLaw =
        serde_json::from_str(&std::fs::read_to_string(out.join("timelaw.json")).unwrap()).unwrap();
    let law = Profile::from_record(&record).unwrap();
    let reference = Profile::recursive(
        flextraj::profile::Limits::new(0.04, 0.05, 0.02, 0.3).unwrap(),
        1.0,
    )
    .unwrap();
    assert_eq!(law.duration(), reference.duration());
    for k in 0..=100 {
        let t = reference.duration() * k as f64 / 100.0;
        assert_eq!(law.eval(t), reference.eval(t));
    }
    let _ = std::fs::remove_dir_all(&out);
}
