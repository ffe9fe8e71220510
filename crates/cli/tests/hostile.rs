//! Hostile input through the binary: sizes and negative numbers reach the library's validation
//! and come back as its messages, with exit status 1.

use std::process::Command;

fn flextraj(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .args(args)
        .output()
        .expect("run flextraj");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_binary_reports_sizes_and_negative_numbers_with_its_own_messages() {
    let dir = std::env::temp_dir().join(format!("flextraj-hostile-cli-{}", std::process::id()));
    let out = dir.join("plan");
    let out = out.to_str().unwrap();
    let (code, err) = flextraj(&["plan", "--rate", "1e6", "--out", out]);
    assert!(
        code == 1 && err.contains("MAX_PLAN_SAMPLES"),
        "{code}: {err}"
    );
    let (code, err) = flextraj(&["plan", "--rate", "0.001", "--out", out]);
    assert!(
        code == 1 && err.contains("cannot represent the motion"),
        "{code}: {err}"
    );
    // Negative numbers after a space reach the validation, not clap's tip about flags.
    let (code, err) = flextraj(&["plan", "--eta", "-0.04,0.05,0.02,0.3", "--out", out]);
    assert!(
        code == 1 && err.contains("-0.04") && !err.contains("tip:"),
        "{code}: {err}"
    );
    let (code, err) = flextraj(&["plan", "--rate", "-1", "--out", out]);
    assert!(code == 1 && err.contains("rate -1"), "{code}: {err}");
    let (code, err) = flextraj(&["optimize", "--margin", "-5", "--out", out]);
    assert!(
        code == 1 && err.contains("-5") && !err.contains("tip:"),
        "{code}: {err}"
    );
    let (code, err) = flextraj(&["inspect", "--qd", "1e200,0,0,0,0,0,0"]);
    assert!(
        code == 1 && err.contains("not finite") && !err.contains("null"),
        "{code}: {err}"
    );
    let csv = dir.join("m.csv");
    let csv = csv.to_str().unwrap();
    let (code, err) = flextraj(&["multisine", "--periods", "1000000000", "--out", csv]);
    assert!(
        code == 1 && err.contains("MAX_RECORD_SAMPLES"),
        "{code}: {err}"
    );
    let (code, err) = flextraj(&["multisine", "--f0", "1e-9", "--out", csv]);
    assert!(
        code == 1 && err.contains("MAX_RECORD_SAMPLES"),
        "{code}: {err}"
    );
    let (code, err) = flextraj(&["multisine", "--f0", "-0.01", "--out", csv]);
    assert!(code == 1 && err.contains("-0.01"), "{code}: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulation_work_is_bounded_before_it_starts() {
    let dir = std::env::temp_dir().join(format!("flextraj-hostile-sim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let plan = dir.join("plan");
    let plan = plan.to_str().unwrap();
    let (code, err) = flextraj(&["plan", "--out", plan]);
    assert_eq!(code, 0, "{err}");
    let out = dir.join("sim");
    let out = out.to_str().unwrap();
    let started = std::time::Instant::now();
    let (code, err) = flextraj(&[
        "simulate",
        "--plan",
        plan,
        "--substeps",
        "100000",
        "--out",
        out,
    ]);
    assert!(code == 1 && err.contains("MAX_SIM_STEPS"), "{code}: {err}");
    let (code, err) = flextraj(&["simulate", "--plan", plan, "--settle", "1e9", "--out", out]);
    assert!(code == 1 && !err.is_empty(), "{code}: {err}");
    // refused at once, not after minutes of work
    assert!(started.elapsed().as_secs() < 60);
    assert!(!std::path::Path::new(out).exists());
    let _ = std::fs::remove_dir_all(&dir);
}
