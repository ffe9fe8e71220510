//! Cost of the minimum-time optimisation on case 1 of section 6.1 (free-floating base, motor
//! torque limits, 400 Hz): the whole `optimize` call (screening, Nelder–Mead runs, exact
//! verification and the sampled plan), and one candidate evaluation by the fast estimate and by
//! the exact peaks, at the optimum. The path terms are fitted once, outside the measurement,
//! as `flextraj optimize` does. The number of constraint evaluations is printed once.
//!
//! `optimize_free/*`: the free-form time law on 300 intervals for the three cases of section
//! 6.1, from the bounded-snap optimum (computed once, outside the measurement; its own cost is
//! the `optimize/case1_free` figure and is printed per case).

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::feedforward::Feedforward;
use flextraj::optimize::constraints::Constraints;
use flextraj::optimize::free::{optimize_free, FreeSettings};
use flextraj::optimize::surrogate::GridPeaks;
use flextraj::optimize::{optimize, Problem, Settings};
use flextraj::plan::{peaks, PeakScratch};
use flextraj::scenario::Scenario;
use std::hint::black_box;
use std::path::Path;

fn case1(c: &mut Criterion) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/case1_free.toml");
    let s = Scenario::load(Some(&file)).expect("case 1 scenario");
    let ff = Feedforward::new(&s.model, &s.path, s.base_mode).expect("feedforward");
    let constraints = Constraints::new(&s.limits, &s.joint_names, s.base_mode).expect("limits");
    let problem = Problem {
        feedforward: &ff,
        constraints: &constraints,
        initial: s.eta,
    };
    let settings = Settings::default();
    let solution = optimize(&problem, &settings, &mut |_| {}).expect("optimum");
    eprintln!(
        "case 1: T_f = {:.4} s, {} Nelder–Mead iterations, constraint evaluations: {} estimated, \
         {} exact, {} sampled",
        solution.duration,
        solution.iterations,
        solution.evaluations.estimated,
        solution.evaluations.exact,
        solution.evaluations.sampled
    );
    let mut g = c.benchmark_group("optimize/case1_free");
    g.sample_size(10);
    g.bench_function("optimize at 400 Hz", |b| {
        b.iter(|| optimize(black_box(&problem), &settings, &mut |_| {}).unwrap())
    });
    let mut grid = GridPeaks::new(&ff, &constraints, settings.density);
    g.bench_function("one candidate, fast estimate", |b| {
        b.iter(|| grid.worst(black_box(&ff), &constraints, &solution.profile))
    });
    let mut ps = PeakScratch::new(&ff);
    g.bench_function("one candidate, exact peaks", |b| {
        b.iter(|| peaks(black_box(&ff), &solution.profile, &mut ps))
    });
    g.finish();
}

fn free(c: &mut Criterion) {
    let mut g = c.benchmark_group("optimize_free");
    g.sample_size(10);
    for case in ["case1_free", "case2_free_speed", "case3_controlled"] {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{case}.toml"));
        let s = Scenario::load(Some(&file)).expect("scenario");
        let ff = Feedforward::new(&s.model, &s.path, s.base_mode).expect("feedforward");
        let constraints = Constraints::new(&s.limits, &s.joint_names, s.base_mode).expect("limits");
        let problem = Problem {
            feedforward: &ff,
            constraints: &constraints,
            initial: s.eta,
        };
        let started = std::time::Instant::now();
        let warm = optimize(&problem, &Settings::default(), &mut |_| {}).expect("bounded-snap");
        let warm_seconds = started.elapsed().as_secs_f64();
        let settings = FreeSettings::default();
        let solution = optimize_free(&problem, &settings, &warm.profile).expect("free-form");
        eprintln!(
            "{case}: free-form T_f = {:.4} s (bounded-snap {:.4} s in {warm_seconds:.3} s), {} \
             linear programmes, {} check-point sweeps, {} linearisations, {} exact peak searches",
            solution.duration,
            warm.duration,
            solution.iterations,
            solution.evaluations.check_points,
            solution.evaluations.linearisations,
            solution.evaluations.exact
        );
        g.bench_function(format!("{case}, 300 intervals"), |b| {
            b.iter(|| optimize_free(black_box(&problem), &settings, &warm.profile).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, case1, free);
criterion_main!(benches);
