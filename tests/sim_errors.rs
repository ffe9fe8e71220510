//! The simulator's errors: each invalid input is refused with a message that names the item,
//! the value and what was expected; a run that diverges ends with a status, not a panic.

mod common;

use common::models::{drive, one_joint, with_drives};
use common::sim::{at_rest, settings};
use common::{case_study, Q_A};
use flextraj::scenario::BaseMode;
use flextraj::sim::*;
use nalgebra::DMatrix;

/// The message of the error that running `command` from `initial` on `model` gives.
fn error(
    model: &flextraj::dynamics::Model,
    settings: Settings,
    command: Command<'_>,
    initial: &State,
) -> String {
    Simulator::new(model)
        .run(command, initial, &settings, &mut |_| {})
        .unwrap_err()
        .to_string()
}

/// A zero command of `channels` channels over two control periods of 10 ms.
fn zeros(channels: usize) -> Sampled {
    Sampled::new("c", 0.01, DMatrix::zeros(channels, 2), Hold::Zoh).unwrap()
}

#[test]
fn negative_settle_time_is_named() {
    let model = case_study();
    let msg = error(
        &model,
        settings(BaseMode::Fixed, 1.0, -2.0),
        Command::MotorPosition(&zeros(7)),
        &at_rest(&model, &Q_A),
    );
    assert_eq!(msg, "settle time (s) = -2, expected finite and ≥ 0");
}

#[test]
fn too_many_control_intervals_are_named() {
    let model = case_study();
    let msg = error(
        &model,
        settings(BaseMode::Fixed, 1.0, 1e9),
        Command::MotorPosition(&zeros(7)),
        &at_rest(&model, &Q_A),
    );
    assert!(
        msg.starts_with("control intervals in T_f + settle = 100000000100"),
        "{msg}"
    );
}

#[test]
fn a_command_with_too_few_channels_is_named() {
    let model = case_study();
    let msg = error(
        &model,
        settings(BaseMode::Fixed, 1.0, 0.0),
        Command::MotorPosition(&zeros(6)),
        &at_rest(&model, &Q_A),
    );
    assert_eq!(msg, "command channels has 6 entries, expected 7");
}

#[test]
fn a_non_finite_initial_state_is_named() {
    let model = case_study();
    let mut bad = at_rest(&model, &Q_A);
    bad.q[2] = f64::NAN;
    let msg = error(
        &model,
        settings(BaseMode::Fixed, 1.0, 0.0),
        Command::MotorPosition(&zeros(7)),
        &bad,
    );
    assert_eq!(msg, "initial q_3 = NaN, expected finite");
}

#[test]
fn the_torque_drive_without_rotor_inertia_is_named() {
    let model = case_study();
    let no_rotor = with_drives(&model, |d| d.motor_inertia = 0.0);
    let msg = error(
        &no_rotor,
        settings(BaseMode::Fixed, 1.0, 0.0),
        Command::MotorTorque(&zeros(7)),
        &at_rest(&model, &Q_A),
    );
    assert!(
        msg.starts_with("joint 'left_s0': motor inertia I_m = 0 kg·m², expected > 0"),
        "{msg}"
    );
}

#[test]
fn a_diverging_run_ends_with_a_status() {
    // a huge torque step on a light model: the state overflows long before the end
    let model = one_joint(1e-6, drive(1e6, 0.0, 1.0), 1.0);
    let command = Sampled::new("kick", 0.1, DMatrix::from_element(1, 2, 1e300), Hold::Zoh).unwrap();
    let s = Settings {
        substeps: Substeps::Fixed(1),
        ..settings(BaseMode::Fixed, 1.0, 1.0)
    };
    let mut sim = Simulator::new(&model);
    let out = sim
        .run(
            Command::MotorPosition(&command),
            &at_rest(&model, &[0.0]),
            &s,
            &mut |_| {},
        )
        .unwrap();
    assert!(
        matches!(out.status, Status::Diverged { .. }),
        "{:?}",
        out.status
    );
    assert!(out.record.len() < 20);
    assert!(out.record.q.iter().all(|x| x.is_finite()));
}
