//! Benchmarks of the testbed's stages: identification of a 400 s multisine record (FRF + fit),
//! the inverse command of a 10 s move at 20 Hz, and the whole virtual Table 3.
//!
//! `cargo bench -p flextraj-testbed -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj_profile::Limits;
use flextraj_testbed::{
    estimate_frf, fit_second_order, inverse_command_into, run_testbed, simulate_measurement,
    BoundedSnapMove, CommandGrid, FitSettings, FrfSettings, HoldSample, Multisine, MultisineDesign,
    Scenario, SecondOrder,
};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let plant = SecondOrder::paper();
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
    let record = simulate_measurement(&plant, &u, 20.0, 0.01, 1).unwrap();
    c.bench_function("identify 8000 samples, 40 lines", |b| {
        b.iter(|| {
            let frf = estimate_frf(black_box(&record), &FrfSettings::default()).unwrap();
            fit_second_order(&frf, &FitSettings::default()).unwrap()
        })
    });

    let shape = Limits::new(0.04, 0.05, 0.02, 0.3).unwrap();
    let reference = BoundedSnapMove::with_duration(shape, 10.0, 0.0, 1.0).unwrap();
    let grid = CommandGrid {
        rate_hz: 20.0,
        samples: 400,
        hold: HoldSample::MidpointCorrected,
    };
    let mut out = Vec::with_capacity(400);
    c.bench_function("inverse command, 400 samples", |b| {
        b.iter(|| inverse_command_into(&plant, black_box(&reference), &grid, &mut out).unwrap())
    });

    let scenario = Scenario::default();
    c.bench_function("virtual Table 3 (2 moves x 2 commands x 5 trials)", |b| {
        b.iter(|| run_testbed(black_box(&scenario)).unwrap())
    });
}

criterion_group!(testbed, benches);
criterion_main!(testbed);
