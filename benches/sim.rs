//! Benchmark of the forward simulator on the case study: the 28 s motion at η0 on a free base
//! plus 30 s of settling, 400 Hz command.
//!
//! The command is the naive one, q_m = N q_d(t), with q_d on the case-study line at the η0
//! bounded-snap time law (so no feedforward code is involved). Two step choices are measured
//! in the same run: the default ([`Substeps::default`]: 3 RK4 steps per control period while
//! the command changes, 1 while it is constant) and the former default (ω_max h ≤ 0.02, 11
//! steps per period everywhere), so that their ratio does not depend on the machine's load.
//! Run with `cargo bench --bench sim -- --warm-up-time 1 --measurement-time 3`; the real-time
//! factor is simulated time / mean time per run, also printed once before the measurements.

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::profile::{Limits, Profile};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::{
    Command, Hold, Sampled, Settings, Simulator, State, Substeps, DEFAULT_MAX_PHASE,
};
use nalgebra::{DMatrix, DVector};

const Q_A: [f64; 7] = [0.0, -0.6, 0.0, 1.2, 0.0, 0.6, 0.0];
const Q_B: [f64; 7] = [0.7, -0.85, 0.5, 1.45, -0.6, 0.85, 0.9];
const RATE: f64 = 400.0;
const SETTLE: f64 = 30.0;

/// The naive motor command at 400 Hz and the duration of the motion.
fn naive_command(gear: &[f64]) -> (Sampled, f64) {
    let eta = Limits::new(0.04, 0.05, 0.02, 0.3).expect("η0");
    let profile = Profile::recursive(eta, 1.0).expect("η0 profile");
    let duration = profile.duration();
    let samples = (duration * RATE).ceil() as usize + 1;
    let q_m = DMatrix::from_fn(7, samples, |i, k| {
        let [lambda, ..] = profile.eval(k as f64 / RATE);
        gear[i] * (Q_A[i] + lambda * (Q_B[i] - Q_A[i]))
    });
    let command = Sampled::new("naive", 1.0 / RATE, q_m, Hold::Zoh).expect("finite samples");
    (command, duration)
}

fn bench(c: &mut Criterion) {
    let scenario = Scenario::load(None).expect("built-in scenario");
    let model = &scenario.model;
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let (command, duration) = naive_command(&gear);
    let q0 = DVector::from_row_slice(&Q_A);
    let initial = State::at_rest(
        q0.clone(),
        q0.component_mul(&DVector::from_row_slice(&gear)),
    );
    let mut sim = Simulator::new(model);
    let mut group = c.benchmark_group("case study, 28 s motion + 30 s settling");
    group.sample_size(10);
    let steps = [
        ("default step", Substeps::default()),
        (
            "former step (ω_max h ≤ 0.02)",
            Substeps::Auto {
                max_phase: DEFAULT_MAX_PHASE,
            },
        ),
    ];
    for base in [BaseMode::Free, BaseMode::Fixed] {
        let mut factors = Vec::new();
        for (name, substeps) in steps {
            let settings = Settings {
                base,
                motion_end: duration,
                settle: SETTLE,
                substeps,
            };
            let mut once = || {
                sim.run(
                    Command::MotorPosition(&command),
                    &initial,
                    &settings,
                    &mut |_| {},
                )
                .expect("valid input")
            };
            let started = std::time::Instant::now();
            let run = once();
            let wall = started.elapsed().as_secs_f64();
            let simulated = run.record.t.last().copied().unwrap_or(0.0);
            factors.push(simulated / wall);
            println!(
                "{base} base, {name}: {simulated:.1} s simulated in {wall:.2} s, real-time factor \
                 {:.1} ({} / {} steps per control period moving / quiet)",
                simulated / wall,
                run.substeps,
                run.quiet_substeps
            );
            group.bench_function(
                format!("{base} base, naive position command, {name}"),
                |b| b.iter(&mut once),
            );
        }
        println!(
            "{base} base: default / former real-time factor = {:.2}",
            factors[0] / factors[1]
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
