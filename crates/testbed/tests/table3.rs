//! The virtual Table 3 (paper section 6.2) must show the paper's pattern: inversion clearly
//! better than the naive command for the 10 s move, little difference for the 20 s move; and the
//! 10 s move's main spectral lobe reaches the ~0.08 Hz mode while the 20 s move's does not.

use flextraj_testbed::{run_testbed, CommandKind, Scenario, TestbedReport};

fn scenario_file() -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/testbed.toml");
    let text = std::fs::read_to_string(path).expect("scenarios/testbed.toml is in the repository");
    toml::from_str(&text).expect("the shipped scenario parses")
}

fn rmse(report: &TestbedReport, duration: f64, kind: CommandKind) -> f64 {
    report.case(duration, kind).unwrap().mean_rmse
}

fn assert_paper_pattern(report: &TestbedReport) {
    let naive_10 = rmse(report, 10.0, CommandKind::Naive);
    let inv_10 = rmse(report, 10.0, CommandKind::Inverted);
    let naive_20 = rmse(report, 20.0, CommandKind::Naive);
    let inv_20 = rmse(report, 20.0, CommandKind::Inverted);
    let table = format!("{naive_10:.4} {inv_10:.4} {naive_20:.4} {inv_20:.4}");
    // Inversion clearly better for 10 s: less than half the naive error.
    assert!(inv_10 < 0.5 * naive_10, "{table}");
    // The faster move is the harder one for the naive command.
    assert!(naive_10 > 2.0 * naive_20, "{table}");
    // What inversion buys at 20 s is under half of what it buys at 10 s (paper: 0.025 vs
    // 0.066 rad, a ratio of 0.38).
    assert!(naive_20 - inv_20 < 0.5 * (naive_10 - inv_10), "{table}");
    // The naive 10 s move leaves the link ringing; the inverted one does not.
    let ring = |d, k| report.case(d, k).unwrap().residual_amplitude;
    assert!(ring(10.0, CommandKind::Inverted) < 0.25 * ring(10.0, CommandKind::Naive));

    let mode = report.plant_natural_frequency_hz;
    let [m10, m20] = [&report.moves[0], &report.moves[1]];
    assert!(
        m10.main_lobe_hz > mode,
        "10 s main lobe {} Hz",
        m10.main_lobe_hz
    );
    assert!(
        m20.main_lobe_hz < mode,
        "20 s main lobe {} Hz",
        m20.main_lobe_hz
    );
    assert!(m10.spectrum_at_mode > m20.spectrum_at_mode);
}

#[test]
fn shipped_scenario_is_the_default_paper_experiment() {
    let s = scenario_file();
    let d = Scenario::default();
    assert_eq!(s.model, d.model);
    assert_eq!(s.moves.durations, vec![10.0, 20.0]);
    assert_eq!(s.trials.count, 5);
    assert_eq!(s.control_loop.rate_hz, 20.0);
}

#[test]
fn virtual_table_3_shows_the_paper_pattern() {
    let report = run_testbed(&scenario_file()).unwrap();
    assert_paper_pattern(&report);
    // With an exact model the inverted command tracks to the vision noise.
    let noise = scenario_file().control_loop.vision_noise_std;
    for d in [10.0, 20.0] {
        let c = report.case(d, CommandKind::Inverted).unwrap();
        assert!(c.noise_free_rmse < 1e-3, "{d} s: {}", c.noise_free_rmse);
        assert!((c.mean_rmse / noise - 1.0).abs() < 0.1);
        assert_eq!(c.rmse.len(), 5);
    }
}

#[test]
fn the_pattern_survives_a_ten_percent_model_error() {
    for (w, z) in [(1.1, 1.0), (0.9, 1.0), (1.0, 1.5), (1.1, 0.7)] {
        let mut s = scenario_file();
        s.plant.natural_frequency_factor = w;
        s.plant.damping_ratio_factor = z;
        let report = run_testbed(&s).unwrap();
        let naive = rmse(&report, 10.0, CommandKind::Naive);
        let inv = rmse(&report, 10.0, CommandKind::Inverted);
        assert!(inv < 0.5 * naive, "ω×{w} ζ×{z}: {naive} {inv}");
        let gain_20 =
            rmse(&report, 20.0, CommandKind::Naive) - rmse(&report, 20.0, CommandKind::Inverted);
        assert!(gain_20 < 0.5 * (naive - inv), "ω×{w} ζ×{z}");
    }
}

#[test]
fn trials_differ_only_by_noise_and_are_reproducible() {
    let s = scenario_file();
    let a = run_testbed(&s).unwrap();
    let b = run_testbed(&s).unwrap();
    assert_eq!(a.cases, b.cases);
    let c = a.case(10.0, CommandKind::Naive).unwrap();
    assert!(c.std_rmse > 0.0 && c.std_rmse < 0.01 * c.mean_rmse);
    let mut quiet = s.clone();
    quiet.control_loop.vision_noise_std = 0.0;
    let q = run_testbed(&quiet).unwrap();
    let c = q.case(10.0, CommandKind::Naive).unwrap();
    assert_eq!(c.std_rmse, 0.0);
    assert_eq!(c.mean_rmse, c.noise_free_rmse);
}

#[test]
fn bad_scenarios_are_refused_by_name() {
    let mut s = scenario_file();
    s.control_loop.rate_hz = -20.0;
    let e = run_testbed(&s).unwrap_err().to_string();
    assert!(e.contains("loop rate") && e.contains("-20"), "{e}");
    let mut s = scenario_file();
    s.moves.eta_shape[3] = 0.0;
    let e = run_testbed(&s).unwrap_err().to_string();
    assert!(e.contains("limit s"), "{e}");
    let e = toml::from_str::<Scenario>("[loop]\nrate = 20")
        .unwrap_err()
        .to_string();
    assert!(e.contains("rate"), "{e}");
}
