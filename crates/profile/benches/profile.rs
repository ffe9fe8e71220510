//! Cost of building a profile and reading T_f, and of sampling it.
//!
//! `cargo bench -p flextraj-profile -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj_profile::{duration, Limits, Profile};

fn build(c: &mut Criterion) {
    let eta0 = Limits::new(0.04, 0.05, 0.02, 0.3).unwrap();
    // η0 at D = 1 (velocity reached); a short move with no limit reached but the snap.
    let cases = [("eta0", eta0, 1.0), ("short", eta0, 1e-4)];
    for (name, limits, d) in cases {
        c.bench_function(&format!("duration/{name}"), |b| {
            b.iter(|| duration(black_box(limits), black_box(d)).unwrap())
        });
        c.bench_function(&format!("recursive/{name}"), |b| {
            b.iter(|| {
                Profile::recursive(black_box(limits), black_box(d))
                    .unwrap()
                    .duration()
            })
        });
    }
    // The minimum-time profile on its root-finding piece and its closed-form pieces.
    let optimal_cases = [
        (
            "optimal/pure-snap",
            Limits::new(1e3, 1e3, 1e3, 1.0).unwrap(),
            0.5,
        ),
        (
            "optimal/root-finding",
            Limits::new(10.0, 1.0, 1.0, 1.0).unwrap(),
            3.0,
        ),
        (
            "optimal/accel-hold",
            Limits::new(100.0, 1.0, 1.0, 1.0).unwrap(),
            100.0,
        ),
    ];
    for (name, limits, d) in optimal_cases {
        c.bench_function(name, |b| {
            b.iter(|| {
                Profile::optimal(black_box(limits), black_box(d))
                    .unwrap()
                    .duration()
            })
        });
    }
}

fn sample(c: &mut Criterion) {
    let profile = Profile::recursive(Limits::new(0.04, 0.05, 0.02, 0.3).unwrap(), 1.0).unwrap();
    let mut out = Vec::new();
    c.bench_function("sample_into/eta0-400Hz", |b| {
        b.iter(|| {
            profile.sample_into(black_box(400.0), &mut out);
            out.len()
        })
    });
}

criterion_group!(benches, build, sample);
criterion_main!(benches);
