//! Hostile input through the binary, second round: one case per class — a record validated for
//! what it means, a file read against the plan it belongs to, a size bounded before allocation,
//! a batch whose every point fails, a flag without effect, an interrupted folder swap, a
//! bounded message. Each asserts the exit status, that the message names the input, and that
//! no output folder is half-written or destroyed.

mod common;

use common::{flextraj, Scratch};
use std::path::Path;

fn run(args: &[&str]) -> (i32, String) {
    let out = flextraj(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A plan folder of the built-in case study.
fn plan(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("plan");
    let (code, err) = run(&["plan", "--out", s(&p)]);
    assert_eq!(code, 0, "{err}");
    p
}

#[test]
fn a_time_law_that_leaves_the_path_is_refused_and_the_folder_kept() {
    let dir = Scratch::new("hostile2", "timelaw");
    let p = plan(&dir.0);
    // The plan's own law run forward, then the same law backwards: λ 0 → 1 → 0 (then rescaled
    // to end at 1 would not be rest to rest), built from the record's pieces.
    let text = std::fs::read_to_string(p.join("timelaw.json")).unwrap();
    let mut law: serde_json::Value = serde_json::from_str(&text).unwrap();
    // λ 0 → 3 → 1: every state and snap times 3 goes to 3, then the pieces of a law from 3
    // down by 2 (the same shape times −2, shifted).
    let pieces = law["pieces"].as_array().unwrap().clone();
    let bps: Vec<f64> = law["breakpoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let t_f = *bps.last().unwrap();
    let scaled = |k: f64, shift: f64| -> Vec<serde_json::Value> {
        pieces
            .iter()
            .map(|pc| {
                let st: Vec<f64> = pc["start"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap() * k)
                    .collect();
                serde_json::json!({
                    "start": [st[0] + shift, st[1], st[2], st[3]],
                    "snap": pc["snap"].as_f64().unwrap() * k,
                })
            })
            .collect()
    };
    let mut all = scaled(3.0, 0.0);
    all.extend(scaled(-2.0, 3.0));
    let mut b = bps.clone();
    b.extend(bps[1..].iter().map(|t| t + t_f));
    law["pieces"] = serde_json::Value::Array(all);
    law["breakpoints"] = serde_json::json!(b);
    law["duration"] = serde_json::json!(2.0 * t_f);
    law["kind"] = serde_json::json!("free");
    law.as_object_mut().unwrap().remove("reached");
    let file = dir.0.join("up3.json");
    std::fs::write(&file, law.to_string()).unwrap();
    let before = std::fs::read(p.join("trajectory.csv")).unwrap();
    let (code, err) = run(&["plan", "--time-law", s(&file), "--out", s(&p)]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("up3.json") && err.contains("λ̇") && err.contains("outside [0, 1]"),
        "{err}"
    );
    assert!(!err.contains("time law: time law"), "{err}");
    assert_eq!(std::fs::read(p.join("trajectory.csv")).unwrap(), before);
}

#[test]
fn robustness_runs_the_plans_own_scenario_and_refuses_another() {
    let dir = Scratch::new("hostile2", "robust");
    let p = plan(&dir.0);
    let other = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/case3_controlled.toml");
    let u =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/uncertainty/case_study.toml");
    let out = dir.0.join("robust");
    let (code, err) = run(&[
        "robustness",
        s(&other),
        "--plan",
        s(&p),
        "--uncertainty",
        s(&u),
        "--trials",
        "1",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("baxter-satellite") && err.contains("case3-controlled"),
        "{err}"
    );
    assert!(!out.exists());
    // sizes bounded before any trial runs
    let (code, err) = run(&[
        "robustness",
        "--plan",
        s(&p),
        "--uncertainty",
        s(&u),
        "--trials",
        "100000000000",
        "--out",
        s(&out),
    ]);
    assert!(
        code == 1 && err.contains("--trials") && err.contains("MAX_TRIALS"),
        "{code}: {err}"
    );
    assert!(!out.exists());
}

#[test]
fn sizes_flags_and_batches() {
    let dir = Scratch::new("hostile2", "sizes");
    let case1 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/case1_free.toml");
    // a sweep step count is checked before its values are made (this aborted)
    let sweep = dir.0.join("steps.toml");
    std::fs::write(
        &sweep,
        format!(
            "scenario = {:?}\nrun = \"plan\"\n[[field]]\npath = \"payload.body.cylinder.mass\"\n\
             from = 100.0\nto = 4000.0\nsteps = 1000000000000\n",
            case1.to_str().unwrap()
        ),
    )
    .unwrap();
    let (code, err) = run(&["sweep", s(&sweep), "--out", s(&dir.0.join("sw"))]);
    assert!(
        code == 1 && err.contains("steps") && err.contains("MAX_SWEEP_POINTS"),
        "{code}: {err}"
    );
    // every point failing: the table with its reasons, and an error that says so
    let sweep = dir.0.join("fail.toml");
    std::fs::write(
        &sweep,
        format!(
            "scenario = {:?}\nrun = \"plan\"\n[[field]]\npath = \"payload.body.cylinder.mass\"\n\
             values = [-1.0, -2.0]\n",
            case1.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.0.join("fail");
    let (code, err) = run(&["sweep", s(&sweep), "--out", s(&out)]);
    assert!(
        code == 1 && err.contains("no point of the sweep has a plan"),
        "{code}: {err}"
    );
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");
    assert!(table.contains("mass = -1 kg"), "{table}");
    // a resume by another sweep is refused, naming both
    let other = dir.0.join("other.toml");
    std::fs::write(
        &other,
        std::fs::read_to_string(&sweep)
            .unwrap()
            .replace("case1_free", "case3_controlled"),
    )
    .unwrap();
    let (code, err) = run(&["sweep", s(&other), "--out", s(&out)]);
    assert!(
        code == 1 && err.contains("case1-free") && err.contains("case3-controlled"),
        "{code}: {err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("sweep.csv")).unwrap(),
        table
    );
    // flags without effect
    let p = dir.0.join("opt");
    let (code, err) = run(&["optimize", "--intervals", "60", "--out", s(&p)]);
    assert!(code == 1 && err.contains("--intervals 60"), "{code}: {err}");
    let (code, err) = run(&["optimize", "--min-snap-periods", "1e9", "--out", s(&p)]);
    assert!(
        code == 1 && err.contains("min_snap_periods") && err.contains("MAX_MIN_SNAP_PERIODS"),
        "{code}: {err}"
    );
    assert!(!p.exists());
}

#[test]
fn an_interrupted_swap_leaves_the_previous_folder_recoverable() {
    let dir = Scratch::new("hostile2", "swap");
    let p = plan(&dir.0);
    let before = std::fs::read(p.join("trajectory.csv")).unwrap();
    // killed between setting the folder aside and renaming the new one in
    let old = dir.0.join(".plan.old-999999999");
    std::fs::rename(&p, &old).unwrap();
    // a failing run keeps it (put back in place, or still aside), never deletes it
    let (code, err) = run(&["plan", "--rate", "-1", "--out", s(&p)]);
    assert!(code == 1 && err.contains("-1"), "{code}: {err}");
    let kept = if p.exists() { p.clone() } else { old.clone() };
    assert_eq!(std::fs::read(kept.join("trajectory.csv")).unwrap(), before);
    // a run that fails once its folder is begun (a user's file in the way) puts it back first
    let (code, err) = run(&["simulate", "--plan", s(&old), "--out", s(&p)]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(std::fs::read(p.join("trajectory.csv")).unwrap(), before);
    assert!(!old.exists());
    // and a complete run replaces it, leaving nothing aside
    let (code, err) = run(&["plan", "--out", s(&p)]);
    assert_eq!(code, 0, "{err}");
    let left: Vec<_> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn messages_are_bounded_and_name_the_field() {
    let dir = Scratch::new("hostile2", "message");
    let scenario = dir.0.join("long.toml");
    let builtin = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/baxter_satellite.toml"),
    )
    .unwrap();
    let long = format!("mode = \"{}\"", "x".repeat(3_000_000));
    std::fs::write(&scenario, builtin.replacen("mode = \"free\"", &long, 1)).unwrap();
    let (code, err) = run(&["plan", s(&scenario), "--out", s(&dir.0.join("p"))]);
    assert_eq!(code, 1, "{err}");
    assert!(err.len() < 3_000, "{} bytes", err.len());
    assert!(err.contains("more characters"), "{err}");
    assert!(err.contains("long.toml"), "{err}");
}
