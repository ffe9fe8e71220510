//! A payload-mass sweep of case 1 (`scenarios/case1_free.toml`, free base, motor-torque
//! limits): every point rebuilds the scenario, fits the path dynamics and optimises, on rayon
//! pools of 1 and 2 threads. `FLEXTRAJ_SWEEP_POINTS` sets the points per iteration (default 8).

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::scenario::ScenarioFile;
use flextraj::sweep::{RunOptions, Sweep, SweepFile};
use std::hint::black_box;
use std::path::Path;

fn payload_sweep(points: usize) -> Sweep {
    let (base, origin) =
        ScenarioFile::load(Some(Path::new("scenarios/case1_free.toml"))).expect("case 1 scenario");
    let spec: SweepFile = toml::from_str(&format!(
        "scenario = \"case1_free.toml\"\n[[field]]\npath = \"payload.body.cylinder.mass\"\n\
         from = 500.0\nto = 4000.0\nsteps = {points}\n"
    ))
    .expect("sweep spec");
    Sweep::new(base, origin, &spec).expect("sweep")
}

fn bench(c: &mut Criterion) {
    let points = std::env::var("FLEXTRAJ_SWEEP_POINTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(8);
    let sweep = payload_sweep(points);
    let mut group = c.benchmark_group(format!("payload sweep of case 1, {points} points"));
    group.sample_size(10);
    for threads in [1, 2] {
        group.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| {
                let t = sweep
                    .run(
                        None,
                        &RunOptions {
                            threads: Some(threads),
                            limit: None,
                        },
                        &|_| {},
                    )
                    .expect("sweep");
                assert!(t.rows.iter().all(|r| r.status.planned()));
                black_box(t.rows.len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
