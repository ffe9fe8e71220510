//! Tests of the motor control loop (`Command::MotorLoop`) on the case study's plans: identities
//! with the open-loop torque drive, convergence to the position drive as the gains grow,
//! tracking of the feedforward plan, saturation, seeded noise, and bad input.

use flextraj::dynamics::Model;
use flextraj::plan::Plan;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::*;
use flextraj::study::{self, PlanOptions};
use nalgebra::{DMatrix, DVector};

/// The plan of the case study on a `base` base, as `flextraj plan` makes it.
fn plan(base: &str) -> Plan {
    let scenario = Scenario::load(None).unwrap();
    let options = PlanOptions {
        base: Some(base.parse().unwrap()),
        ..PlanOptions::default()
    };
    study::plan(&scenario, &options).unwrap().plan
}

fn model() -> Model {
    Scenario::load(None).unwrap().model
}

fn settings(plan: &Plan, base: BaseMode, settle: f64) -> Settings {
    Settings {
        base,
        motion_end: plan.duration,
        settle,
        substeps: Substeps::default(),
    }
}

fn initial(plan: &Plan) -> State {
    State::at_rest(
        DVector::from_column_slice(&plan.q[..plan.n]),
        DVector::from_column_slice(&plan.q_m[..plan.n]),
    )
}

fn run(model: &Model, command: Command<'_>, plan: &Plan, s: &Settings) -> Run {
    let run = Simulator::new(model)
        .run(command, &initial(plan), s, &mut |_| {})
        .unwrap();
    assert_eq!(run.status, Status::Completed);
    run
}

fn max_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max()
}

#[test]
fn zero_gains_are_the_open_loop_torque_drive() {
    let model = model();
    let plan = plan("free");
    let ff = plan.motor_torque_command(Hold::Zoh).unwrap();
    let reference = plan.motor_angle_reference().unwrap();
    let gains = vec![
        Gains {
            kp: 0.0,
            kd: 0.0,
            ki: 0.0
        };
        7
    ];
    let lp = MotorLoop {
        reference: &reference,
        feedforward: &ff,
        gains: &gains,
        encoder: Encoder::default(),
        delay: 1,
    };
    let s = settings(&plan, BaseMode::Free, 1.0);
    let open = run(&model, Command::MotorTorque(&ff), &plan, &s);
    let closed = run(&model, Command::MotorLoop(&lp), &plan, &s);
    assert_eq!(open.record.q, closed.record.q);
    assert_eq!(open.record.q_m, closed.record.q_m);
    let summary = closed.control.unwrap();
    assert!(summary.peak_feedback.iter().all(|&f| f == 0.0));
    assert!(summary.saturated_time.iter().all(|&t| t == 0.0));
}

#[test]
fn the_default_loop_tracks_the_feedforward_plan_and_adds_no_vibration() {
    let model = model();
    let plan = plan("free");
    let ff = plan.motor_torque_command(Hold::Zoh).unwrap();
    let reference = plan.motor_angle_reference().unwrap();
    let gains = LoopSettings::default().gains(&model).unwrap();
    assert!((gains[0].kp - 8.0 * 2.0 * std::f64::consts::PI * 10.0).abs() < 5.0);
    let lp = MotorLoop {
        reference: &reference,
        feedforward: &ff,
        gains: &gains,
        encoder: Encoder::default(),
        delay: 1,
    };
    let s = settings(&plan, BaseMode::Free, 10.0);
    let desired = plan.desired().unwrap();
    let mut sim = Simulator::new(&model);
    let mut metrics = |command| {
        let r = sim.run(command, &initial(&plan), &s, &mut |_| {}).unwrap();
        evaluate(
            &model,
            sim.workspace(),
            &r,
            &desired,
            plan.duration,
            BaseMode::Free,
        )
        .unwrap()
        .metrics
        .overall
    };
    let closed = metrics(Command::MotorLoop(&lp));
    let open = metrics(Command::MotorTorque(&ff));
    assert!(closed.max_motion <= 1e-6, "{closed:?}");
    let (rc, ro) = (
        closed.residual_vibration.unwrap(),
        open.residual_vibration.unwrap(),
    );
    assert!(rc <= 1e-6 && rc <= ro, "loop {rc:e}, open loop {ro:e}");
}

#[test]
fn high_gains_converge_to_the_position_drive() {
    // a feedforward 10 % short: the feedback must supply the rest, and the faster the loop the
    // closer the links come to the perfect motor control of the position drive
    let model = model();
    let plan = plan("free");
    let tau_m = plan.matrix(&plan.tau_m);
    let mut samples = tau_m.clone();
    for k in 0..samples.ncols() - 1 {
        let mean = (tau_m.column(k) + tau_m.column(k + 1)) * 0.45;
        samples.set_column(k, &mean);
    }
    let ff = Sampled::new("short feedforward", plan.period(), samples, Hold::Zoh).unwrap();
    let reference = plan.motor_angle_reference().unwrap();
    let position = plan.motor_position_command(Hold::Zoh).unwrap();
    let s = settings(&plan, BaseMode::Free, 1.0);
    let ideal = run(&model, Command::MotorPosition(&position), &plan, &s);
    let mut deviations = Vec::new();
    for hz in [2.0, 8.0, 32.0] {
        let gains = Gains::from_bandwidth(&model, hz).unwrap();
        let lp = MotorLoop {
            reference: &reference,
            feedforward: &ff,
            gains: &gains,
            encoder: Encoder::default(),
            delay: 0,
        };
        let r = run(&model, Command::MotorLoop(&lp), &plan, &s);
        deviations.push(max_diff(&r.record.q, &ideal.record.q));
    }
    println!("deviation from the position drive at 2, 8, 32 Hz: {deviations:?}");
    assert!(
        deviations[1] < 0.5 * deviations[0] && deviations[2] < 0.5 * deviations[1],
        "{deviations:?}"
    );
}

#[test]
fn saturation_clips_the_torque_and_is_timed() {
    let mut spec = model().into_spec();
    spec.motor_torque_limit = vec![5.0; 7];
    let model = Model::new(spec).unwrap();
    let plan = plan("free");
    let ff = plan.motor_torque_command(Hold::Zoh).unwrap();
    let reference = plan.motor_angle_reference().unwrap();
    let gains = LoopSettings::default().gains(&model).unwrap();
    let lp = MotorLoop {
        reference: &reference,
        feedforward: &ff,
        gains: &gains,
        encoder: Encoder::default(),
        delay: 1,
    };
    let r = run(
        &model,
        Command::MotorLoop(&lp),
        &plan,
        &settings(&plan, BaseMode::Free, 1.0),
    );
    let c = r.control.unwrap();
    for i in 0..7 {
        assert!(r.peak_motor_torque[i] <= 5.0 + 1e-12);
        if c.peak_command[i] > 5.0 {
            assert!(c.saturated_time[i] > 0.0, "joint {i}");
        } else {
            assert_eq!(c.saturated_time[i], 0.0, "joint {i}");
        }
    }
    // the plan needs 34 N·m at the wrist
    assert!(c.peak_command[5] > 30.0 && c.saturated_time[5] > 0.1);
}

#[test]
fn encoder_noise_is_seeded_and_quantisation_bounded() {
    let model = model();
    let plan = plan("free");
    let ff = plan.motor_torque_command(Hold::Zoh).unwrap();
    let reference = plan.motor_angle_reference().unwrap();
    let gains = LoopSettings::default().gains(&model).unwrap();
    let s = settings(&plan, BaseMode::Free, 0.5);
    let go = |encoder| {
        let lp = MotorLoop {
            reference: &reference,
            feedforward: &ff,
            gains: &gains,
            encoder,
            delay: 1,
        };
        run(&model, Command::MotorLoop(&lp), &plan, &s).record.q
    };
    let noisy = |seed| Encoder {
        bits: None,
        noise: 1e-4,
        seed,
    };
    let (a, b, c) = (go(noisy(1)), go(noisy(1)), go(noisy(2)));
    assert_eq!(a, b);
    assert!(max_diff(&a, &c) > 1e-9);
    let exact = go(Encoder::default());
    // motor-side noise of 1e-4 rad through a 20:1 gear: link deviations well below 1e-4
    let d = max_diff(&a, &exact);
    assert!(d > 1e-8 && d < 1e-4, "{d:e}");
    let coarse = go(Encoder {
        bits: Some(14),
        noise: 0.0,
        seed: 0,
    });
    let fine = go(Encoder {
        bits: Some(20),
        noise: 0.0,
        seed: 0,
    });
    let (dc, df) = (max_diff(&coarse, &exact), max_diff(&fine, &exact));
    assert!(df < dc, "14 bits {dc:e}, 20 bits {df:e}");
    // a count of 2π/2^14 motor-side is 2.1e-5 rad at the link through 18:1; the loop's rate
    // term turns each count step into a torque pulse, which rings the links by a few counts
    assert!(
        dc < 10.0 * std::f64::consts::TAU / 2f64.powi(14) / 18.0,
        "{dc:e}"
    );
}

#[test]
fn bad_loop_input_is_named() {
    let model = model();
    let plan = plan("free");
    let ff = plan.motor_torque_command(Hold::Zoh).unwrap();
    let reference = plan.motor_angle_reference().unwrap();
    let gains = LoopSettings::default().gains(&model).unwrap();
    let s = settings(&plan, BaseMode::Free, 0.0);
    let err = |lp: MotorLoop<'_>| {
        Simulator::new(&model)
            .run(Command::MotorLoop(&lp), &initial(&plan), &s, &mut |_| {})
            .unwrap_err()
            .to_string()
    };
    let base = MotorLoop {
        reference: &reference,
        feedforward: &ff,
        gains: &gains,
        encoder: Encoder::default(),
        delay: 1,
    };
    assert_eq!(
        err(MotorLoop { delay: 2, ..base }),
        "computation delay (samples) = 2, expected 0 or 1"
    );
    let noise = Encoder {
        noise: -1.0,
        ..Encoder::default()
    };
    assert_eq!(
        err(MotorLoop {
            encoder: noise,
            ..base
        }),
        "encoder noise (rad) = -1, expected finite and ≥ 0"
    );
    assert_eq!(
        err(MotorLoop {
            gains: &gains[..3],
            ..base
        }),
        "loop gains has 3 entries, expected 7"
    );
    let msg = Gains::from_bandwidth(&model, -1.0).unwrap_err().to_string();
    assert_eq!(msg, "control bandwidth (Hz) = -1, expected finite and > 0");
    let msg = LoopSettings {
        kp: Some(f64::NAN),
        ..LoopSettings::default()
    }
    .gains(&model)
    .unwrap_err()
    .to_string();
    assert_eq!(msg, "loop gain k_p = NaN, expected finite and ≥ 0");
}
