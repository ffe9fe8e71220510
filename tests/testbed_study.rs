//! The testbed's library calls: a multisine measured through the paper's plant without noise
//! and identified again gives that plant's natural frequency and damping; the options reach
//! the estimator (a band, the zero), and a period that is not a whole number of samples is an
//! error naming it.

use flextraj::study::{self, IdentifyOptions, VirtualMeasurement};
use flextraj::testbed::{MultisineDesign, SecondOrder};

fn design() -> MultisineDesign {
    MultisineDesign {
        base_frequency_hz: 0.01,
        band_hz: [0.01, 0.4],
        peak: 0.3,
        periods: 3,
        rate_hz: 20.0,
    }
}

fn measured() -> flextraj::testbed::Record {
    let plant = SecondOrder::paper();
    let out = study::multisine(
        design(),
        Some(&VirtualMeasurement {
            plant,
            noise: 0.0,
            seed: 1,
        }),
    )
    .unwrap();
    // 3 periods of 100 s at 20 Hz.
    assert_eq!(out.samples.len(), 6000);
    assert!(out.samples.iter().all(|u| u.abs() <= 0.3 + 1e-12));
    out.measured.expect("a measurement was asked for")
}

#[test]
fn a_noise_free_measurement_gives_the_plant_back() {
    let plant = SecondOrder::paper();
    let record = measured();
    let id = study::identify(&record, &IdentifyOptions::default()).unwrap();
    let g = &id.fit.model;
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    assert!(
        // (the hold-corrected estimate is G(jω) up to the aliases: 1e-5 here, as in the
        // testbed crate's own test)
        rel(g.natural_frequency_hz(), plant.natural_frequency_hz()) < 1e-5,
        "{} Hz against {} Hz",
        g.natural_frequency_hz(),
        plant.natural_frequency_hz()
    );
    assert!(
        rel(g.damping_ratio(), plant.damping_ratio()) < 1e-4,
        "{} against {}",
        g.damping_ratio(),
        plant.damping_ratio()
    );
    // The first period is discarded by default: two averaged.
    assert_eq!(id.frf.periods_used, 2);
}

#[test]
fn the_options_reach_the_estimator() {
    let record = measured();
    let all = study::identify(&record, &IdentifyOptions::default()).unwrap();
    let band = study::identify(
        &record,
        &IdentifyOptions {
            band: Some([0.05, 0.2]),
            discard: Some(2),
            ..IdentifyOptions::default()
        },
    )
    .unwrap();
    assert!(band.fit.lines.len() < all.fit.lines.len());
    assert!(band
        .fit
        .lines
        .iter()
        .all(|l| (0.05 - 1e-12..=0.2 + 1e-12).contains(&l.frequency_hz)));
    assert_eq!(band.frf.periods_used, 1);
    let e = study::identify(
        &record,
        &IdentifyOptions {
            period: Some(100.01),
            ..IdentifyOptions::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("period 100.01 s"), "{e}");
}
