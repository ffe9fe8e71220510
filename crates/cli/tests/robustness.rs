//! `flextraj robustness` end to end: the documented files, and bad input named.

#[test]
fn the_command_writes_its_outputs_and_names_bad_input() {
    let dir = std::env::temp_dir().join(format!("flextraj-robustness-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bin = env!("CARGO_BIN_EXE_flextraj");
    let plan = dir.join("plan");
    let ok = std::process::Command::new(bin)
        .args(["plan", "--out"])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let file = dir.join("u.toml");
    std::fs::write(&file, "[stiffness]\nspread = 0.05\n").unwrap();
    let run = |trials: &str, file: &std::path::Path| {
        std::process::Command::new(bin)
            .args(["robustness", "--settle", "1", "--trials", trials, "--plan"])
            .arg(&plan)
            .arg("--uncertainty")
            .arg(file)
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .unwrap()
    };
    let out = run("2", &file);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in [
        "robustness.json",
        "trials.csv",
        "histograms.svg",
        "envelope.svg",
    ] {
        assert!(dir.join("out").join(name).is_file(), "{name}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/robustness.json")).unwrap())
            .unwrap();
    assert_eq!(json["commands"].as_array().unwrap().len(), 2);
    assert_eq!(json["sensitivity"][0]["parameter"], "stiffness");
    let out = run("0", &file);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("trials = 0, expected ≥ 1"));
    std::fs::write(&file, "[stiffness]\nspread = 0.05\n[gear]\nspread = 0.1\n").unwrap();
    let out = run("2", &file);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown parameter 'gear'"));
    let _ = std::fs::remove_dir_all(&dir);
}
