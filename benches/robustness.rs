//! Benchmark of `flextraj::robustness` on the case study: the free-base feedforward plan, its
//! naive command and the fixed-base plan's command under the same draws, 28 s motion + 10 s
//! settling each, position drive, 10 % stiffness and motor-damping errors, 10 % payload mass,
//! 5 % base inertia, 5 mrad mount attitude.
//!
//! 1,000 trials take too long for a benchmark run on a shared machine: the run printed first
//! times 24 trials of the Monte Carlo alone (plus the nominal runs) and states the
//! extrapolation to 1,000, then prints the full analysis of 24 trials (with the sensitivity
//! table); criterion times batches of 4 trials. Run with
//! `cargo bench --bench robustness -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::plan::Plan;
use flextraj::robustness::{monte_carlo, robustness, Case, CaseOptions, Execution, Uncertainty};
use flextraj::scenario::BaseMode as Mode;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::study::{self, PlanOptions};
use std::path::Path;

const UNCERTAINTY: &str = "\
[stiffness]\nspread = 0.1\n\
[motor_damping]\nspread = 0.1\n\
[payload_mass]\ndistribution = \"uniform\"\nspread = 0.1\n\
[base_inertia]\nspread = 0.05\n\
[mount_angle]\nspread = 0.005\n";

fn plan(base: Mode) -> Plan {
    let scenario = Scenario::load(None).expect("built-in scenario");
    let options = PlanOptions {
        base: Some(base),
        ..PlanOptions::default()
    };
    study::plan(&scenario, &options)
        .expect("the case study plans")
        .plan
}

fn case() -> Case {
    let model = Scenario::load(None).expect("built-in scenario").model;
    let (free, fixed) = (plan(Mode::Free), plan(Mode::Fixed));
    let options = CaseOptions {
        base: Some(BaseMode::Free),
        settle: 10.0,
        execution: Execution::Position,
    };
    let fixed_dir = Path::new("fixed-base plan");
    Case::from_plans(
        model,
        &free,
        Path::new("plan"),
        Some((&fixed, fixed_dir)),
        options,
    )
    .expect("the case study's commands")
}

fn bench(c: &mut Criterion) {
    let case = case();
    let u = Uncertainty::parse("benchmark uncertainty", UNCERTAINTY).unwrap();
    let trials = 24;
    let mc = monte_carlo(&case, &u, trials, 1, &|| {}).unwrap();
    let per_trial = mc.wall_time_s / trials as f64;
    println!(
        "{trials} trials of 3 commands in {:.1} s on {} threads: {per_trial:.2} s per trial, so \
         1,000 trials ≈ {:.0} s",
        mc.wall_time_s,
        rayon::current_num_threads(),
        per_trial * 1000.0
    );
    let out = robustness(&case, &u, trials, 1, &|| {}).unwrap();
    for c in &out.commands {
        println!(
            "{:<12} tracking p50 {:.2e} p95 {:.2e} rad, residual p50 {:.2e} p95 {:.2e} rad, \
             base drift p95 {:.2e} rad",
            c.name,
            c.tracking.p50,
            c.tracking.p95,
            c.residual.p50,
            c.residual.p95,
            c.base_drift.p95
        );
    }
    let none = Uncertainty::default();
    let mut group = c.benchmark_group("robustness, case study, 3 commands, 38 s each");
    group.sample_size(10);
    group.bench_function("4 trials", |b| {
        b.iter(|| monte_carlo(&case, &u, 4, 2, &|| {}).unwrap())
    });
    group.bench_function("nominal runs and 1 exact trial", |b| {
        b.iter(|| monte_carlo(&case, &none, 1, 2, &|| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
