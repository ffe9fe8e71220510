//! The path of free shape (`optimize --path free`) on the three cases of section 6.1 at the
//! default settings (M = 300, 7 control points, at most 40 inner solves): one whole
//! `study::optimize_free_path` call per iteration, the fixed path's optimum included. Run on one
//! core with `RAYON_NUM_THREADS=1 cargo bench --bench pathopt -- --warm-up-time 1
//! --measurement-time 3` (criterion takes its ten samples however long they last).

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::pathopt::PathSettings;
use flextraj::scenario::Scenario;
use flextraj::study::{optimize_free_path, OptimizeOptions};
use std::path::Path;

fn cases(c: &mut Criterion) {
    let mut group = c.benchmark_group("optimize_free_path");
    group.sample_size(10);
    for name in ["case1_free", "case2_free_speed", "case3_controlled"] {
        let file = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(format!("{name}.toml"));
        let scenario = Scenario::load(Some(&file)).expect("scenario");
        group.bench_function(name, |b| {
            b.iter(|| {
                optimize_free_path(
                    &scenario,
                    &OptimizeOptions::default(),
                    300,
                    &PathSettings::default(),
                    &mut |_| {},
                )
                .expect("free path")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, cases);
criterion_main!(benches);
