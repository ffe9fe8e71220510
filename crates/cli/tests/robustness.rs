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

#[test]
fn the_coupled_feedback_runs_from_the_command_line_and_refuses_what_it_cannot_hold() {
    let dir = std::env::temp_dir().join(format!("flextraj-coupled-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bin = env!("CARGO_BIN_EXE_flextraj");
    let plan = dir.join("plan");
    let run = |args: &[&str]| std::process::Command::new(bin).args(args).output().unwrap();
    let p = plan.to_str().unwrap();
    let ok = run(&["plan", "--out", p]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    // simulate: the design in summary.json, stable with margin
    let sim = dir.join("sim");
    let s = sim.to_str().unwrap();
    let out = run(&[
        "simulate",
        "--plan",
        p,
        "--drive",
        "coupled-feedback",
        "--settle",
        "1",
        "--out",
        s,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("summary.json")).unwrap()).unwrap();
    let design = &json["control"]["coupled"]["design"];
    assert_eq!(design["integral_time"], 0.05);
    assert_eq!(design["schedule"].as_array().unwrap().len(), 17);
    assert!(design["check"]["spectral_radius"].as_f64().unwrap() < 1.0);
    assert_eq!(json["settings"]["drive"], "coupled-feedback");
    // a design the check cannot pass: refused before running, naming the drive
    let out = run(&[
        "simulate",
        "--plan",
        p,
        "--drive",
        "coupled-feedback",
        "--integral-time",
        "0.001",
        "--out",
        s,
    ]);
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        msg.contains("drive coupled-feedback: spectral radius") && msg.contains("expected ≤ 1"),
        "{msg}"
    );
    // feedback flags for a drive that has no use for them
    let out = run(&[
        "simulate",
        "--plan",
        p,
        "--drive",
        "torque",
        "--tolerance",
        "0.01",
        "--out",
        s,
    ]);
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && msg.contains("--tolerance sets the link feedback"),
        "{msg}"
    );
    // robustness through the coupled feedback: the loop checked on every trial's plant
    let file = dir.join("u.toml");
    std::fs::write(&file, "[stiffness]\nspread = 0.05\n").unwrap();
    let rob = dir.join("rob");
    let out = run(&[
        "robustness",
        "--settle",
        "1",
        "--trials",
        "2",
        "--drive",
        "coupled-feedback",
        "--plan",
        p,
        "--uncertainty",
        file.to_str().unwrap(),
        "--out",
        rob.to_str().unwrap(),
    ]);
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{msg}");
    assert!(msg.contains("coupled feedback designed at"), "{msg}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rob.join("robustness.json")).unwrap())
            .unwrap();
    assert_eq!(json["loop_check"]["unstable"], 0);
    assert!(
        json["execution"]["coupled_feedback"].is_object(),
        "{}",
        json["execution"]
    );
    let out = run(&[
        "robustness",
        "--trials",
        "2",
        "--integral-time",
        "0.1",
        "--plan",
        p,
        "--uncertainty",
        file.to_str().unwrap(),
        "--out",
        rob.to_str().unwrap(),
    ]);
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && msg.contains("which --drive position does not use"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
