//! Benchmark of the forward simulator on the case study: the 28 s motion at η0 on a free base
//! plus 30 s of settling, 400 Hz command.
//!
//! The command is the naive one, q_m = N q_d(t), with q_d on the case-study line at the η0
//! bounded-snap time law (so no feedforward code is involved). Three step choices are measured
//! in the same run: the default ([`Integrator::Rk6`] with [`Substeps::Accuracy`]: one
//! sixth-order step per control period while the command changes, one RK4 step while it is
//! constant), RK4 at its own accuracy step (3 steps per period moving, 1 quiet: the previous
//! default) and the former step (RK4, ω_max h ≤ 0.02, 11 steps per period everywhere), so that
//! their ratios do not depend on the machine's load.
//! Run with `cargo bench --bench sim -- --warm-up-time 1 --measurement-time 3`. Before the
//! measurements each choice is run once and its real-time factor printed as simulated time /
//! the thread's CPU time (steady on a shared machine), with the ratios between choices.

#[path = "../tests/common/mod.rs"]
mod common;

use common::sim::naive_eta0_command;
use common::Q_A;
use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::{Command, Integrator, Settings, Simulator, State, Substeps, DEFAULT_MAX_PHASE};
use nalgebra::DVector;

const RATE: f64 = 400.0;
const SETTLE: f64 = 30.0;

fn bench(c: &mut Criterion) {
    let scenario = Scenario::load(None).expect("built-in scenario");
    let model = &scenario.model;
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let (command, duration) = naive_eta0_command(&gear, RATE);
    let q0 = DVector::from_row_slice(&Q_A);
    let initial = State::at_rest(
        q0.clone(),
        q0.component_mul(&DVector::from_row_slice(&gear)),
    );
    let mut group = c.benchmark_group("case study, 28 s motion + 30 s settling");
    group.sample_size(10);
    let steps = [
        ("default step", Integrator::default(), Substeps::default()),
        (
            "RK4 at its accuracy step (3 / 1 steps per period)",
            Integrator::Rk4,
            Substeps::Accuracy,
        ),
        (
            "former step (RK4, ω_max h ≤ 0.02)",
            Integrator::Rk4,
            Substeps::Auto {
                max_phase: DEFAULT_MAX_PHASE,
            },
        ),
    ];
    for base in [BaseMode::Free, BaseMode::Fixed] {
        let mut factors = Vec::new();
        for (name, integrator, substeps) in steps {
            let mut sim = Simulator::new(model).with_integrator(integrator);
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
            let (started, cpu_started) = (std::time::Instant::now(), thread_cpu_seconds());
            let run = once();
            let wall = started.elapsed().as_secs_f64();
            let cpu = thread_cpu_seconds() - cpu_started;
            let simulated = run.record.t.last().copied().unwrap_or(0.0);
            factors.push(simulated / cpu);
            println!(
                "{base} base, {name}: {simulated:.1} s simulated in {wall:.2} s wall / {cpu:.2} s \
                 CPU, real-time factor {:.0} (CPU) ({} / {} steps per control period moving / \
                 quiet, sixth order: {})",
                simulated / cpu,
                run.substeps,
                run.quiet_substeps,
                run.sixth_order
            );
            group.bench_function(
                format!("{base} base, naive position command, {name}"),
                |b| b.iter(&mut once),
            );
        }
        println!(
            "{base} base: CPU real-time factor of the default / RK4 at its accuracy step = {:.2}, \
             default / former step = {:.2}",
            factors[0] / factors[1],
            factors[0] / factors[2]
        );
    }
    group.finish();
}

/// CPU time of the calling thread, s (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`): steady when
/// other jobs share the cores.
fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into `t`, which outlives the call.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

criterion_group!(benches, bench);
criterion_main!(benches);
