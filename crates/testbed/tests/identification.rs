//! Identification end to end: a Schroeder multisine through a known plant with noisy vision,
//! then the frequency response and the fit must give the plant back.
//!
//! The random stress test runs `FLEXTRAJ_STRESS_CASES` plants (default 8); for many, e.g.
//! `FLEXTRAJ_STRESS_CASES=500 cargo test --release -p flextraj-testbed --test identification`.

use std::f64::consts::TAU;

use flextraj_testbed::{
    estimate_frf, fit_second_order, simulate_measurement, FitSettings, FitStatus, FrfSettings,
    ModelFamily, Multisine, MultisineDesign, Record, SecondOrder, TestbedError, Weighting,
};
use rand::{Rng, SeedableRng};

fn design(periods: usize) -> MultisineDesign {
    MultisineDesign {
        base_frequency_hz: 0.01,
        band_hz: [0.01, 0.4],
        peak: 0.3,
        periods,
        rate_hz: 20.0,
    }
}

fn measure(plant: &SecondOrder, periods: usize, noise: f64, seed: u64) -> Record {
    let mut u = Vec::new();
    Multisine::design(design(periods))
        .unwrap()
        .sample_into(&mut u);
    simulate_measurement(plant, &u, 20.0, noise, seed).unwrap()
}

fn stress_cases() -> usize {
    std::env::var("FLEXTRAJ_STRESS_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(8)
}

#[test]
fn noise_free_data_give_the_plant_to_high_precision() {
    // Four periods, two discarded: the start-up transient (time constant 1/(ζω_n) = 17.5 s)
    // has decayed to e^{-11.4} ≈ 1e-5 of its size.
    let truth = SecondOrder::paper();
    let record = measure(&truth, 4, 0.0, 1);
    let settings = FrfSettings {
        discard_periods: 2,
        ..FrfSettings::default()
    };
    let frf = estimate_frf(&record, &settings).unwrap();
    assert_eq!(
        frf.samples_per_period, 2000,
        "period found from the command"
    );
    assert_eq!(frf.periods_used, 2);
    assert_eq!(frf.lines.len(), 40);
    // The hold-corrected estimate is G(jω) up to the aliases (≤ 1e-4 relative here).
    for line in &frf.lines {
        let g = truth.response(TAU * line.frequency_hz);
        assert!(
            (line.response - g).norm() < 1e-4 * g.norm(),
            "{} Hz",
            line.frequency_hz
        );
    }
    let fit = fit_second_order(&frf, &FitSettings::default()).unwrap();
    assert_eq!(fit.status, FitStatus::Converged);
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(fit.model.natural_frequency(), truth.natural_frequency()) < 1e-5);
    assert!(rel(fit.model.damping_ratio(), truth.damping_ratio()) < 1e-4);
    assert!(fit.normalised_residual < 1e-4);
}

#[test]
fn the_paper_plant_is_recovered_from_noisy_vision() {
    let truth = SecondOrder::paper();
    let record = measure(&truth, 4, 0.01, 7);
    let frf = estimate_frf(&record, &FrfSettings::default()).unwrap();
    let fit = fit_second_order(&frf, &FitSettings::default()).unwrap();
    assert_eq!(fit.weighting, Weighting::StandardError);
    let (w, z) = (fit.model.natural_frequency(), fit.model.damping_ratio());
    // Tolerances: 1 % on ω_n, 5 % on ζ, and the reported standard errors must cover the error.
    assert!(
        (w / truth.natural_frequency() - 1.0).abs() < 0.01,
        "ω_n = {w}"
    );
    assert!((z / truth.damping_ratio() - 1.0).abs() < 0.05, "ζ = {z}");
    assert!((w - truth.natural_frequency()).abs() < 4.0 * fit.natural_frequency_std);
    assert!((z - truth.damping_ratio()).abs() < 4.0 * fit.damping_ratio_std);
    // A model that fits to the noise: cost per degree of freedom near 1.
    assert!(
        fit.cost_per_dof > 0.3 && fit.cost_per_dof < 3.0,
        "{}",
        fit.cost_per_dof
    );
    // Without the hold correction the phase lag of half a sample biases the fit.
    let raw = estimate_frf(
        &record,
        &FrfSettings {
            zero_order_hold: false,
            ..FrfSettings::default()
        },
    )
    .unwrap();
    let biased = fit_second_order(&raw, &FitSettings::default()).unwrap();
    assert!(biased.cost_per_dof > 2.0 * fit.cost_per_dof);
}

#[test]
fn random_plants_are_recovered_within_their_standard_errors() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(20_22);
    for case in 0..stress_cases() {
        let f_n = rng.random_range(0.04..0.25);
        let zeta = rng.random_range(0.04..0.4);
        let noise = rng.random_range(0.002..0.02);
        let truth = SecondOrder::new(TAU * f_n, zeta).unwrap();
        let record = measure(&truth, 4, noise, case as u64);
        let frf = estimate_frf(&record, &FrfSettings::default()).unwrap();
        let fit = fit_second_order(&frf, &FitSettings::default()).unwrap();
        let dw = (fit.model.natural_frequency() - truth.natural_frequency()).abs();
        let dz = (fit.model.damping_ratio() - zeta).abs();
        let msg = format!(
            "case {case}: f_n {f_n}, ζ {zeta}, σ {noise}: {:?}",
            fit.model
        );
        assert_eq!(fit.status, FitStatus::Converged, "{msg}");
        assert!(dw < 5.0 * fit.natural_frequency_std + 1e-9, "{msg}");
        assert!(dz < 5.0 * fit.damping_ratio_std + 1e-9, "{msg}");
        assert!(dw / truth.natural_frequency() < 0.02, "{msg}");
        assert!(dz / zeta < 0.1, "{msg}");
    }
}

#[test]
fn a_transmission_damper_zero_is_identified() {
    // J = 1, K = 0.3, b_l = 0.06, b = 0.02: b1 = 0.06, 2ζω = 0.08.
    let omega = 0.3f64.sqrt();
    let truth = SecondOrder::with_zero(omega, 0.08 / (2.0 * omega), 0.06).unwrap();
    let record = measure(&truth, 4, 0.003, 3);
    let frf = estimate_frf(&record, &FrfSettings::default()).unwrap();
    let settings = FitSettings {
        family: ModelFamily::LeftHalfPlaneZero,
        ..FitSettings::default()
    };
    let fit = fit_second_order(&frf, &settings).unwrap();
    assert!(!fit.zero_constraint_active);
    assert!(
        (fit.model.zero_coefficient() / 0.06 - 1.0).abs() < 0.05,
        "{:?}",
        fit.model
    );
    assert!((fit.model.natural_frequency() / omega - 1.0).abs() < 0.01);
    // The same data under the paper's no-zero family fit visibly worse.
    let plain = fit_second_order(&frf, &FitSettings::default()).unwrap();
    assert!(plain.cost_per_dof > 3.0 * fit.cost_per_dof);
}

#[test]
fn band_selection_keeps_only_lines_inside() {
    let record = measure(&SecondOrder::paper(), 3, 0.0, 1);
    let settings = FrfSettings {
        band_hz: Some([0.05, 0.2]),
        ..FrfSettings::default()
    };
    let frf = estimate_frf(&record, &settings).unwrap();
    assert_eq!(frf.lines.len(), 16);
    assert!(frf
        .lines
        .iter()
        .all(|l| (0.05 - 1e-12..=0.2 + 1e-12).contains(&l.frequency_hz)));
}

#[test]
fn no_excitation_fails_loudly() {
    let n = 6000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.05).collect();
    let record = Record::new(t.clone(), vec![0.2; n], vec![0.2; n]).unwrap();
    let e = estimate_frf(&record, &FrfSettings::default()).unwrap_err();
    assert!(
        matches!(e, TestbedError::NoExcitation { column: "q_m", .. }),
        "{e}"
    );
    // Excited command, dead sensor.
    let mut u = Vec::new();
    Multisine::design(design(3)).unwrap().sample_into(&mut u);
    let record = Record::new(t, u, vec![0.0; n]).unwrap();
    let e = estimate_frf(&record, &FrfSettings::default()).unwrap_err();
    assert!(
        matches!(e, TestbedError::NoExcitation { column: "q", .. }),
        "{e}"
    );
}

#[test]
fn too_few_samples_fail_loudly() {
    // One period only: nothing left after discarding the transient one.
    let record = measure(&SecondOrder::paper(), 1, 0.01, 1);
    let e = estimate_frf(
        &record,
        &FrfSettings {
            samples_per_period: Some(2000),
            ..FrfSettings::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            TestbedError::TooFewSamples {
                found: 1,
                needed: 2,
                ..
            }
        ),
        "{e}"
    );
    // Without a given period a single period cannot even be recognised as periodic.
    let e = estimate_frf(&record, &FrfSettings::default()).unwrap_err();
    assert!(matches!(e, TestbedError::NotPeriodic { .. }), "{e}");
    // Random input is not periodic.
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let n = 4000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.05).collect();
    let u: Vec<f64> = (0..n).map(|_| rng.random_range(-0.1..0.1)).collect();
    let record = Record::new(t, u.clone(), u).unwrap();
    let e = estimate_frf(&record, &FrfSettings::default()).unwrap_err();
    assert!(e.to_string().contains("not periodic"), "{e}");
}

#[test]
fn reported_standard_errors_are_calibrated() {
    // Over many noisy identifications, (estimate − truth)/std must have unit RMS: the reported
    // uncertainty is neither optimistic nor pessimistic. 40 cases, 80 normalised errors: the RMS
    // of a unit normal sample that size lies in [0.8, 1.2] with probability > 0.99.
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let mut z2 = Vec::new();
    for case in 0..40 {
        let f_n = rng.random_range(0.04..0.25);
        let zeta = rng.random_range(0.04..0.4);
        let truth = SecondOrder::new(TAU * f_n, zeta).unwrap();
        let record = measure(&truth, 4, 0.01, 100 + case);
        let frf = estimate_frf(&record, &FrfSettings::default()).unwrap();
        let fit = fit_second_order(&frf, &FitSettings::default()).unwrap();
        let zw =
            (fit.model.natural_frequency() - truth.natural_frequency()) / fit.natural_frequency_std;
        let zz = (fit.model.damping_ratio() - zeta) / fit.damping_ratio_std;
        z2.extend([zw * zw, zz * zz]);
    }
    let rms = (z2.iter().sum::<f64>() / z2.len() as f64).sqrt();
    assert!((0.8..1.2).contains(&rms), "RMS of normalised errors {rms}");
}
