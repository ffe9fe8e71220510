//! Accuracy of the simulator's integrators: RK4's fourth-order self-convergence in the step, for
//! the position and the torque drive on fixed and free bases, and the sixth order of the default
//! integrator's steps (position drive); link angles converged at the fine step; and that step
//! set by the fastest locked-motor mode.

mod common;

use common::signals::Smooth;
use common::sim::{at_rest, gear_ratios, run, run_with, settings};
use common::{case_study, Q_A};
use flextraj::dynamics::Model;
use flextraj::scenario::BaseMode;
use flextraj::sim::*;
use nalgebra::DMatrix;

/// Largest link-angle difference between runs at m and 2m steps per control period, with
/// `integrator`, over a motion of 3 s followed by `settle` s.
fn self_convergence(
    integrator: Integrator,
    model: &Model,
    command: Command<'_>,
    base: BaseMode,
    m: usize,
    settle: f64,
) -> f64 {
    let initial = at_rest(model, &Q_A);
    let at = |m| {
        let s = Settings {
            substeps: Substeps::Fixed(m),
            ..settings(base, 3.0, settle)
        };
        run_with(integrator, model, command, &initial, &s).record.q
    };
    (at(m) - at(2 * m)).abs().max()
}

/// Largest link-angle difference between the default step and half of it.
fn default_self_convergence(model: &Model, command: Command<'_>, base: BaseMode) -> f64 {
    let initial = at_rest(model, &Q_A);
    let default = run(model, command, &initial, &settings(base, 3.0, 1.0));
    let s = Settings {
        substeps: Substeps::Fixed(2 * default.substeps),
        ..settings(base, 3.0, 1.0)
    };
    (default.record.q - run(model, command, &initial, &s).record.q)
        .abs()
        .max()
}

/// The commands of the convergence tests: a 3 s naive motion (zero-order hold) and a torque
/// of seven sinusoids, both at 400 Hz.
fn convergence_commands(model: &Model) -> (Sampled, Sampled) {
    let period = 1.0 / 400.0;
    let motion = Smooth::case_study(3.0, period, gear_ratios(model));
    let zoh = Sampled::new("naive", period, motion.samples(), Hold::Zoh).unwrap();
    let torque_samples =
        DMatrix::from_fn(7, 1200, |i, k| 2.0 * ((k as f64) * 0.01 + i as f64).sin());
    let torque = Sampled::new("torque", period, torque_samples, Hold::Zoh).unwrap();
    (zoh, torque)
}

/// The self-convergence order of RK4 between 1, 2 and 4 steps per control period is about 4.
fn converges_at_fourth_order(model: &Model, name: &str, command: Command<'_>) {
    for base in [BaseMode::Fixed, BaseMode::Free] {
        let (e1, e2) = (
            self_convergence(Integrator::Rk4, model, command, base, 1, 1.0),
            self_convergence(Integrator::Rk4, model, command, base, 2, 1.0),
        );
        let order = (e1 / e2).log2();
        assert!(
            order > 3.6 && order < 4.6,
            "{name}, {base}: order {order:.2} ({e1:e}, {e2:e})"
        );
    }
}

/// At the default step (11 per control period here) the link angles are converged.
fn converged_at_the_default_step(model: &Model, name: &str, command: Command<'_>) {
    for base in [BaseMode::Fixed, BaseMode::Free] {
        let default = default_self_convergence(model, command, base);
        assert!(
            default < 1e-9,
            "{name}, {base}: {default:e} at the default step"
        );
    }
}

#[test]
fn position_drive_converges_at_fourth_order_in_the_step() {
    let model = case_study();
    let (zoh, _) = convergence_commands(&model);
    converges_at_fourth_order(&model, "position", Command::MotorPosition(&zoh));
}

#[test]
fn default_integrator_converges_at_sixth_order_in_the_step() {
    // the position drive while the command moves (no settling: the quiet intervals use RK4)
    let model = case_study();
    let (zoh, _) = convergence_commands(&model);
    let command = Command::MotorPosition(&zoh);
    for base in [BaseMode::Fixed, BaseMode::Free] {
        let (e1, e2) = (
            self_convergence(Integrator::Rk6, &model, command, base, 1, 0.0),
            self_convergence(Integrator::Rk6, &model, command, base, 2, 0.0),
        );
        let order = (e1 / e2).log2();
        assert!(
            order > 5.5 && order < 6.7,
            "{base}: order {order:.2} ({e1:e}, {e2:e})"
        );
        // and it is far more accurate per evaluation than RK4: one step (7 evaluations) beats
        // two RK4 steps (8)
        let rk4 = self_convergence(Integrator::Rk4, &model, command, base, 2, 0.0);
        assert!(
            e1 < rk4 / 4.0,
            "{base}: RK6 at 1 step {e1:e}, RK4 at 2 {rk4:e}"
        );
    }
}

#[test]
fn torque_drive_converges_at_fourth_order_in_the_step() {
    let model = case_study();
    let (_, torque) = convergence_commands(&model);
    converges_at_fourth_order(&model, "torque", Command::MotorTorque(&torque));
}

#[test]
fn position_drive_is_converged_at_the_default_step() {
    let model = case_study();
    let (zoh, _) = convergence_commands(&model);
    converged_at_the_default_step(&model, "position", Command::MotorPosition(&zoh));
}

#[test]
fn torque_drive_is_converged_at_the_default_step() {
    let model = case_study();
    let (_, torque) = convergence_commands(&model);
    converged_at_the_default_step(&model, "torque", Command::MotorTorque(&torque));
}

#[test]
fn the_default_step_is_set_by_the_fastest_locked_motor_mode() {
    let model = case_study();
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let f_max = locked_motor_frequencies(&model, &mut ws, &Q_A, BaseMode::Free)
        .unwrap()
        .max();
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "held",
        period,
        DMatrix::from_column_slice(7, 1, at_rest(&model, &Q_A).q_m.as_slice()),
        Hold::Zoh,
    )
    .unwrap();
    let run = run(
        &model,
        Command::MotorPosition(&command),
        &at_rest(&model, &Q_A),
        &settings(BaseMode::Free, 0.0, 0.01),
    );
    let phase = 2.0 * std::f64::consts::PI * f_max * run.step();
    assert!(
        phase <= DEFAULT_MAX_PHASE && phase > 0.8 * DEFAULT_MAX_PHASE,
        "phase per step {phase}"
    );
}
