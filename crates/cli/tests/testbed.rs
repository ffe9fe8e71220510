//! `flextraj testbed` and `flextraj identify` write what the library gives: the testbed folder
//! of `flextraj::io::testbed::write_testbed_folder` byte for byte (with the mismatch grid), and
//! the fit record of `FitRecord` as JSON.

mod common;

use common::flextraj;
use common::Scratch;
use flextraj::io::testbed::{self, MISMATCH_GRID_FILE};
use flextraj::testbed::{
    estimate_frf, fit_second_order, mismatch_grid, run_testbed, simulate_measurement, FitRecord,
    FitSettings, FrfSettings, MismatchGrid, Multisine, MultisineDesign, SecondOrder,
};
use std::path::{Path, PathBuf};

fn scenario() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/testbed_misidentified.toml")
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn the_testbed_folder_with_its_grid_is_the_librarys() {
    let scratch = Scratch::new("testbed", "grid");
    let cli_dir = scratch.0.join("cli");
    let path = scenario();
    let out = flextraj(&[
        "testbed",
        path.to_str().unwrap(),
        "--mismatch-grid",
        "--omega-factors",
        "0.55,0.8,1",
        "--zeta-factors",
        "0.5,1",
        "--out",
        cli_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("gain of inversion under mis-identification"),
        "{stdout}"
    );

    let s = testbed::read_scenario(&path).unwrap();
    let report = run_testbed(&s).unwrap();
    let grid = MismatchGrid {
        natural_frequency_factors: vec![0.55, 0.8, 1.0],
        damping_ratio_factors: vec![0.5, 1.0],
    };
    let points = mismatch_grid(&s, &grid).unwrap();
    let lib_dir = scratch.0.join("lib");
    testbed::write_testbed_folder(&lib_dir, &report, Some(&points), &[&path]).unwrap();
    let (a, b) = (files(&cli_dir), files(&lib_dir));
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (x, y) in a.iter().zip(&b) {
        assert!(x.1 == y.1, "{} differs", x.0);
    }
    let text = std::fs::read_to_string(cli_dir.join(MISMATCH_GRID_FILE)).unwrap();
    let back = testbed::parse_mismatch_grid(Path::new(MISMATCH_GRID_FILE), &text).unwrap();
    assert_eq!(back, points);
    assert_eq!(back.len(), 3 * 2 * 2);
}

#[test]
fn grid_factors_need_the_grid_and_must_be_positive() {
    let out = flextraj(&["testbed", "--omega-factors", "0.9,1.1"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--mismatch-grid"));
    let out = flextraj(&["testbed", "--mismatch-grid", "--zeta-factors", "1,0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("damping-ratio factor") && err.contains('0'),
        "{err}"
    );
}

#[test]
fn identify_json_is_the_fit_record() {
    let scratch = Scratch::new("testbed", "identify");
    let record_path = scratch.0.join("rec.csv");
    let mut u = Vec::new();
    Multisine::design(MultisineDesign {
        base_frequency_hz: 0.01,
        band_hz: [0.01, 0.4],
        peak: 0.3,
        periods: 4,
        rate_hz: 20.0,
    })
    .unwrap()
    .sample_into(&mut u);
    let record = simulate_measurement(&SecondOrder::paper(), &u, 20.0, 0.01, 5).unwrap();
    flextraj::io::write_atomic(
        &record_path,
        flextraj::io::record::write(&record).as_bytes(),
    )
    .unwrap();
    let out = flextraj(&["identify", record_path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = flextraj::io::record::read(&record_path).unwrap();
    let frf = estimate_frf(&read, &FrfSettings::default()).unwrap();
    let fit = fit_second_order(&frf, &FitSettings::default()).unwrap();
    let expected = FitRecord::new(&fit, &frf);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text,
        serde_json::to_string_pretty(&expected).unwrap() + "\n"
    );
    let back: FitRecord = serde_json::from_str(&text).unwrap();
    assert_eq!(back, expected);
}
