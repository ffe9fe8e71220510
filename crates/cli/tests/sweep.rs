//! `flextraj sweep`: a sweep process killed mid-run (SIGKILL) resumes, when run again, to the
//! table of a straight run, and writes its figure once complete.

#[path = "../../../tests/common/mod.rs"]
mod common;

use common::table_without_time;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("flextraj-cli-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_killed_sweep_process_resumes_to_the_straight_table() {
    let dir = tmp("kill");
    let points = 60;
    let sweep_file = dir.join("payload.toml");
    let scenario = std::fs::canonicalize("../../scenarios/case1_free.toml").unwrap();
    std::fs::write(
        &sweep_file,
        format!(
            "scenario = {:?}\nrun = \"plan\"\n[[field]]\npath = \"payload.body.cylinder.mass\"\nfrom = 200.0\nto = 6000.0\nsteps = {points}\n",
            scenario.to_str().unwrap()
        ),
    )
    .unwrap();
    let exe = env!("CARGO_BIN_EXE_flextraj");
    let run = |out: &Path| {
        let mut c = std::process::Command::new(exe);
        c.arg("sweep")
            .arg(&sweep_file)
            .arg("--out")
            .arg(out)
            .args(["--threads", "1"])
            .stderr(std::process::Stdio::null());
        c
    };
    let killed = dir.join("killed");
    let mut child = run(&killed).spawn().unwrap();
    let table = killed.join("sweep.csv");
    let rows = |p: &Path| {
        std::fs::read_to_string(p)
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0)
    };
    let started = std::time::Instant::now();
    while rows(&table) < 3 && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    let partial = rows(&table);
    assert!(
        (3..points).contains(&partial),
        "{partial} rows when killed: the run must be cut short"
    );
    assert!(!killed.join("sweep.png").exists());
    assert!(run(&killed).status().unwrap().success());
    let straight = dir.join("straight");
    assert!(run(&straight).status().unwrap().success());
    assert_eq!(
        table_without_time(&table),
        table_without_time(&straight.join("sweep.csv"))
    );
    assert_eq!(rows(&table), points);
    let png = std::fs::read(killed.join("sweep.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let _ = std::fs::remove_dir_all(&dir);
}
