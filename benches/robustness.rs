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
use flextraj::robustness::{monte_carlo, robustness, Case, CaseCommand, Execution, Uncertainty};
use flextraj::scenario::BaseMode as Mode;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::{Hold, Sampled};
use flextraj::study::{self, PlanOptions};
use nalgebra::DMatrix;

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

fn command(name: &str, plan: &Plan) -> CaseCommand {
    CaseCommand {
        name: name.into(),
        q_m: plan.motor_position_command(Hold::Zoh).unwrap(),
        reference: plan.motor_angle_reference().unwrap(),
        feedforward: plan.motor_torque_command(Hold::Zoh).unwrap(),
        q_m0: nalgebra::DVector::from_column_slice(&plan.q_m[..plan.n]),
    }
}

fn case() -> Case {
    let model = Scenario::load(None).expect("built-in scenario").model;
    let (free, fixed) = (plan(Mode::Free), plan(Mode::Fixed));
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let naive = free.naive_command(&gear, Hold::Zoh).unwrap();
    let zero = Sampled::new("zero", free.period(), DMatrix::zeros(7, 1), Hold::Zoh).unwrap();
    let mut q_m0 = nalgebra::DVector::from_column_slice(&free.q[..free.n]);
    for (x, n) in q_m0.iter_mut().zip(&gear) {
        *x *= n;
    }
    Case {
        commands: vec![
            command("feedforward", &free),
            CaseCommand {
                name: "naive".into(),
                q_m: naive.clone(),
                reference: naive,
                feedforward: zero,
                q_m0,
            },
            command("fixed-base", &fixed),
        ],
        desired: free.matrix(&free.q),
        q0: nalgebra::DVector::from_column_slice(&free.q[..free.n]),
        motion_end: free.duration,
        settle: 10.0,
        base: BaseMode::Free,
        execution: Execution::Position,
        model,
    }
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
