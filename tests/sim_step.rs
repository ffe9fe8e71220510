//! Accuracy and cost of the simulator's integrators on the case study: the naive command of the
//! 28 s η0 motion (the benchmark's), against a converged reference.
//!
//! `cargo test --release --test sim_step -- --ignored --nocapture` prints the table of
//! link-angle error and run time per integrator and step that the simulator docs quote.

mod common;

use common::sim::naive_eta0_command;
use common::Q_A;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::*;
use nalgebra::{DMatrix, DVector};

const RATE: f64 = 400.0;

struct Case {
    model: flextraj::dynamics::Model,
    command: Sampled,
    duration: f64,
    initial: State,
}

fn case() -> Case {
    let model = Scenario::load(None).expect("built-in scenario").model;
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let (command, duration) = naive_eta0_command(&gear, RATE);
    let q0 = DVector::from_row_slice(&Q_A);
    let initial = State::at_rest(
        q0.clone(),
        q0.component_mul(&DVector::from_row_slice(&gear)),
    );
    Case {
        model,
        command,
        duration,
        initial,
    }
}

fn simulate(
    c: &Case,
    integrator: Integrator,
    base: BaseMode,
    substeps: Substeps,
    settle: f64,
) -> (Run, f64) {
    let mut sim = Simulator::new(&c.model).with_integrator(integrator);
    let settings = Settings {
        base,
        motion_end: c.duration,
        settle,
        substeps,
    };
    let started = std::time::Instant::now();
    let run = sim
        .run(
            Command::MotorPosition(&c.command),
            &c.initial,
            &settings,
            &mut |_| {},
        )
        .expect("valid input");
    (run, started.elapsed().as_secs_f64())
}

#[test]
#[ignore]
fn report_error_and_cost_per_step() {
    let c = case();
    let settle = 30.0;
    let old = Substeps::Auto {
        max_phase: DEFAULT_MAX_PHASE,
    };
    for base in [BaseMode::Fixed, BaseMode::Free] {
        let (reference, _) = simulate(&c, Integrator::Rk4, base, Substeps::Fixed(24), settle);
        let mut cases = vec![
            (Integrator::Rk4, old),
            (Integrator::Rk6, Substeps::default()),
            (Integrator::Rk4, Substeps::default()),
            (Integrator::Modal, Substeps::default()),
        ];
        for m in [1, 2, 3, 4] {
            for integrator in [Integrator::Rk6, Integrator::Modal, Integrator::Rk4] {
                cases.push((integrator, Substeps::Fixed(m)));
                cases.push((
                    integrator,
                    Substeps::Split {
                        moving: m,
                        quiet: 1,
                    },
                ));
            }
        }
        for (integrator, substeps) in cases {
            let (run, wall) = simulate(&c, integrator, base, substeps, settle);
            let diff = (&run.record.q - &reference.record.q).abs();
            let t = run.record.t.last().copied().unwrap_or(0.0);
            println!(
                "{base} {integrator:?} {substeps:?}: error {:.2e} rad, {wall:.2} s, real-time factor {:.0}",
                diff.max(),
                t / wall
            );
        }
    }
}

#[test]
fn modal_integrator_is_far_better_on_free_vibration() {
    let c = case();
    let held = Sampled::new(
        "held",
        1.0 / RATE,
        DMatrix::from_column_slice(7, 1, c.initial.q_m.as_slice()),
        Hold::Zoh,
    )
    .unwrap();
    let mut initial = c.initial.clone();
    initial.q.add_scalar_mut(0.01);
    let go = |integrator, m| {
        let mut sim = Simulator::new(&c.model).with_integrator(integrator);
        let s = Settings {
            base: BaseMode::Fixed,
            motion_end: 0.0,
            settle: 10.0,
            substeps: Substeps::Fixed(m),
        };
        sim.run(Command::MotorPosition(&held), &initial, &s, &mut |_| {})
            .unwrap()
            .record
            .q
    };
    let reference = go(Integrator::Rk4, 24);
    // a 0.01 rad vibration of all seven joints for 10 s at one step per control period:
    // measured 8.2e-9 rad (modal) and 2.2e-5 rad (RK4)
    let modal = (go(Integrator::Modal, 1) - &reference).abs().max();
    let rk4 = (go(Integrator::Rk4, 1) - &reference).abs().max();
    assert!(
        modal < 3e-8 && modal < rk4 / 300.0,
        "modal {modal:e}, RK4 {rk4:e}"
    );
}

#[test]
fn modal_integrator_is_exact_on_a_linear_joint() {
    // link inertia 0.5 kg·m² about the axis, K = 843 N·m/rad, N = 20, a light damped rotor
    let model = common::models::one_joint(0.5, common::models::drive(843.0, 0.0, 20.0), 1.0);
    let samples = DMatrix::from_fn(1, 400, |_, k| 20.0 * (k as f64 / 400.0).powi(2));
    for hold in [Hold::Zoh, Hold::Linear] {
        let cmd = Sampled::new("ramp", 1.0 / RATE, samples.clone(), hold).unwrap();
        let go = |integrator, m| {
            let mut sim = Simulator::new(&model).with_integrator(integrator);
            let s = Settings {
                base: BaseMode::Fixed,
                motion_end: 1.0,
                settle: 0.5,
                substeps: Substeps::Fixed(m),
            };
            sim.run(
                Command::MotorPosition(&cmd),
                &State::at_rest(DVector::zeros(1), DVector::zeros(1)),
                &s,
                &mut |_| {},
            )
            .unwrap()
            .record
            .q
        };
        // a link on its axis: constant inertia, no velocity products, so the system is linear
        // and the exponential step exact whatever its length
        let reference = go(Integrator::Rk4, 64);
        let modal = (go(Integrator::Modal, 1) - &reference).abs().max();
        let rk4 = (go(Integrator::Rk4, 1) - &reference).abs().max();
        assert!(modal < 1e-12, "{hold}: modal {modal:e}");
        assert!(rk4 > 1e-7, "{hold}: RK4 {rk4:e}");
    }
}

#[test]
fn the_default_step_meets_the_default_accuracy_on_the_case_study() {
    let c = case();
    for base in [BaseMode::Free, BaseMode::Fixed] {
        let (reference, _) = simulate(&c, Integrator::Rk4, base, Substeps::Fixed(12), 5.0);
        let error = |run: &Run| (&run.record.q - &reference.record.q).abs().max();
        // the default: one sixth-order step per control period while the command moves
        let (run, _) = simulate(&c, Integrator::default(), base, Substeps::default(), 5.0);
        assert!(run.sixth_order);
        assert_eq!((run.substeps, run.quiet_substeps), (1, 1));
        assert_eq!(run.record.len(), reference.record.len());
        assert!(error(&run) < 1e-8, "{base}: default {:e}", error(&run));
        // RK4 at its own accuracy step: three steps per period while moving, one after
        let (rk4, _) = simulate(&c, Integrator::Rk4, base, Substeps::Accuracy, 5.0);
        assert!(!rk4.sixth_order);
        assert_eq!((rk4.substeps, rk4.quiet_substeps), (3, 1));
        assert!(error(&rk4) < 1e-8, "{base}: RK4 {:e}", error(&rk4));
        if base == BaseMode::Free {
            // The base pose (CF4 on the step's twists, fourth order) against the reference's:
            // measured 1.6e-9 rad and 1.3e-9 m over a 0.33 rad turn at the default, 3.1e-9 rad
            // for RK4 at its accuracy step.
            let pose_error = |run: &Run| {
                let (mut angle, mut shift) = (0.0_f64, 0.0_f64);
                for (a, b) in run.record.base_pose.iter().zip(&reference.record.base_pose) {
                    angle = angle.max(a.attitude.angle_to(&b.attitude));
                    shift = shift.max((a.position - b.position).norm());
                }
                (angle, shift)
            };
            let turn = reference
                .record
                .base_pose
                .iter()
                .map(|p| p.attitude.angle());
            assert!(turn.fold(0.0, f64::max) > 0.1);
            let (angle, shift) = pose_error(&run);
            assert!(angle < 5e-9 && shift < 5e-9, "{angle:e} rad, {shift:e} m");
            assert!(angle < pose_error(&rk4).0, "{angle:e} rad");
            let drift = run.health.relative_momentum_drift().unwrap();
            assert!(drift < 1e-8, "momentum drift {drift:e}");
        }
        // and two RK4 steps per control period would not be accurate enough
        let (two, _) = simulate(
            &c,
            Integrator::Rk4,
            base,
            Substeps::Split {
                moving: 2,
                quiet: 1,
            },
            5.0,
        );
        assert!(error(&two) > 1e-8, "{base}: {:e}", error(&two));
    }
}

#[test]
fn quiet_intervals_are_those_of_a_constant_command() {
    // a command held from its third sample on: steps switch to the quiet count there, and the
    // record matches a run that uses the quiet count everywhere only up to the switch
    let c = case();
    let samples = DMatrix::from_fn(7, 3, |i, k| c.initial.q_m[i] + 0.01 * (k as f64));
    let cmd = Sampled::new("steps", 1.0 / RATE, samples, Hold::Zoh).unwrap();
    let go = |substeps| {
        let mut sim = Simulator::new(&c.model);
        let s = Settings {
            base: BaseMode::Fixed,
            motion_end: 0.0,
            settle: 0.1,
            substeps,
        };
        sim.run(Command::MotorPosition(&cmd), &c.initial, &s, &mut |_| {})
            .unwrap()
            .record
            .q
    };
    let split = go(Substeps::Split {
        moving: 4,
        quiet: 1,
    });
    let moving = go(Substeps::Fixed(4));
    let quiet = go(Substeps::Fixed(1));
    // intervals 0, 1 and 2 change (2 starts with a jump): instants 0 … 3 agree with the fine run
    for j in 0..=3 {
        assert_eq!(split.column(j), moving.column(j), "instant {j}");
    }
    assert_ne!(split.column(4), moving.column(4));
    assert_ne!(split.column(4), quiet.column(4));
}
