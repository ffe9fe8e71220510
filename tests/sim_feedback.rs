//! Tests of the link-aware feedback (`Command::Feedback`) and of the sampled-loop check
//! (`sim::design`): a single elastic joint with a stiffness error against the linear sampled
//! closed loop computed independently (matrix exponential of the plant, the controller's
//! difference equations as a matrix), the check refusing gains it must refuse, and the study
//! refusing or flagging such loops.

mod common;

use flextraj::dynamics::{Model, Workspace};
use flextraj::plan::Plan;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::design::{self, JointPlant, Law};
use flextraj::sim::*;
use flextraj::study::{self, Drive, PlanOptions, RunStatus, SimulateOptions};
use nalgebra::{DMatrix, DVector};

const PERIOD: f64 = 1.0 / 400.0;

/// One link of inertia 1000 kg·m² on its axis behind the case study's shoulder drive
/// (K = 843 N·m/rad, N = 20, I_m = 1.58e-4 kg·m², b_m = 8 N·m·s/rad), 75 N·m motor limit.
fn shoulder_joint() -> Model {
    let model = common::models::one_joint(1000.0, common::models::shoulder(0.0), 1.0);
    let mut spec = model.into_spec();
    spec.motor_torque_limit = vec![75.0];
    Model::new(spec).unwrap()
}

fn plant(model: &Model, inertia: f64) -> JointPlant {
    let d = &model.drives()[0];
    JointPlant {
        stiffness: d.stiffness,
        link_damping: d.link_damping,
        gear: d.gear_ratio,
        motor_inertia: d.motor_inertia,
        motor_damping: d.motor_damping,
        inertia,
    }
}

fn constant(name: &str, value: f64) -> Sampled {
    Sampled::new(name, PERIOD, DMatrix::from_element(1, 1, value), Hold::Zoh).unwrap()
}

#[test]
fn a_single_joint_with_a_stiffness_error_follows_the_linear_sampled_closed_loop() {
    let model = shoulder_joint();
    let mut ws = Workspace::new(&model);
    for sensor in [LinkSensor::Encoder, LinkSensor::Torque] {
        let d = design::state_feedback(
            &model,
            &mut ws,
            BaseMode::Fixed,
            &DMatrix::zeros(1, 1),
            PERIOD,
            1,
            sensor,
            design::DEFAULT_TOLERANCE,
        )
        .unwrap();
        assert!(d.check.with_margin(), "{d:?}");
        assert_eq!(d.tolerance, vec![design::DEFAULT_TOLERANCE]);
        // the plant is 10 % stiffer than the model the gains and the torque reference assume
        // (link encoder); the torque-sensor design does not hold such an error (below), so it
        // is compared on the exact plant
        let factor = match sensor {
            LinkSensor::Encoder => 1.1,
            LinkSensor::Torque => 1.0,
        };
        let true_plant = common::models::with_drives(&model, |dr| dr.stiffness *= factor);
        // regulate to q_d = 0 (motor reference 0, no feedforward) from the link 0.1 mrad off (the loop stays linear: far from saturation)
        let zero = constant("zero", 0.0);
        let fl = FeedbackLoop {
            motor: MotorLoop {
                reference: &zero,
                feedforward: &zero,
                gains: &d.motor,
                encoder: Encoder::default(),
                delay: 1,
            },
            link: LinkFeedback {
                reference: &zero,
                kind: sensor,
                sensor: Sensor::default(),
                gains: &d.link,
            },
        };
        let (q0, seconds) = (1e-4, 20.0);
        let initial = State::at_rest(DVector::from_element(1, q0), DVector::zeros(1));
        let settings = Settings {
            base: BaseMode::Fixed,
            motion_end: seconds,
            settle: 0.0,
            substeps: Substeps::Fixed(8),
        };
        let run = Simulator::new(&true_plant)
            .run(Command::Feedback(&fl), &initial, &settings, &mut |_| {})
            .unwrap();
        assert_eq!(run.status, Status::Completed);
        // the same loop as a linear recursion S_{k+1} = M S_k on the true plant
        let joint = plant(&true_plant, 1000.0);
        let (a, b) = design::continuous(&[joint], &DMatrix::from_element(1, 1, 1000.0)).unwrap();
        let (phi, gamma) = design::zoh(&a, &b, PERIOD);
        let law = Law {
            motor: &d.motor,
            link: Some((&d.link, sensor)),
            delay: 1,
        };
        let m = design::closed_loop(&[joint], &phi, &gamma, PERIOD, &law, 1.0);
        // state [θ, θ̇, q, q̇ | e_m,prev | e_l,prev | integral | pending]; at t = 0 the rates
        // of the errors are taken as zero, i.e. the previous errors equal the first ones
        let tau0 = joint.stiffness * (0.0 - q0);
        let mut s = DVector::from_vec(vec![0.0, 0.0, q0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        s[5] = match sensor {
            LinkSensor::Encoder => -q0,
            LinkSensor::Torque => -tau0,
        };
        let mut worst: f64 = 0.0;
        for k in 0..run.record.len() {
            worst = worst.max((run.record.q[(0, k)] - s[2]).abs());
            s = &m * s;
        }
        let end = run.record.q[(0, run.record.len() - 1)];
        println!("{sensor:?}: largest difference {worst:e} rad, q(20 s) = {end:e} rad");
        assert!(worst < 1e-5 * q0, "{sensor:?}: {worst:e}");
        // and the loop regulates the link: the error has decayed well within 20 s
        assert!(end.abs() < 1e-2 * q0, "{sensor:?}: {end:e}");
        if sensor == LinkSensor::Torque {
            // a torque sensor reads K_true δ while the gains assume K: 10 % stiffer is unstable
            let stiff = JointPlant {
                stiffness: 1.1 * joint.stiffness,
                ..joint
            };
            let (a, b) =
                design::continuous(&[stiff], &DMatrix::from_element(1, 1, 1000.0)).unwrap();
            let (phi, gamma) = design::zoh(&a, &b, PERIOD);
            let m = design::closed_loop(&[stiff], &phi, &gamma, PERIOD, &law, 1.0);
            assert!(design::spectral_radius(&m) > 1.0);
        }
    }
}

#[test]
fn the_check_refuses_gains_the_sampled_loop_cannot_hold() {
    let model = shoulder_joint();
    let mut ws = Workspace::new(&model);
    let q = DMatrix::zeros(1, 1);
    let check = |ws: &mut Workspace, gains: &[Gains], delay| {
        let law = Law {
            motor: gains,
            link: None,
            delay,
        };
        design::check(&model, ws, BaseMode::Fixed, &q, PERIOD, &law).unwrap()
    };
    // the default 10 Hz loop: stable, with margin
    let default = LoopSettings::default().gains(&model).unwrap();
    let c = check(&mut ws, &default, 1);
    assert!(c.with_margin() && c.spectral_radius < 1.0, "{c:?}");
    // a P loop on the motor, a first-order lag of time constant b/k_p, with one sample of
    // delay: e_{k+1} = e_k − (k_p T/b) e_{k−1}, stable while k_p T/b < 1 — 10 Hz × 2 (the
    // margin) is stable, 10 Hz × 8 (k_p T/b ≈ 1.6) is not
    let scaled = |f: f64| -> Vec<Gains> {
        default
            .iter()
            .map(|g| Gains { kp: g.kp * f, ..*g })
            .collect()
    };
    assert!(check(&mut ws, &scaled(2.0), 1).stable());
    assert!(!check(&mut ws, &scaled(8.0), 1).stable());
    // huge gains, and a bandwidth above Nyquist (200 Hz at 400 Hz)
    let huge = vec![Gains {
        kp: 1e12,
        kd: 0.0,
        ki: 0.0,
    }];
    assert!(!check(&mut ws, &huge, 1).stable());
    assert!(!check(&mut ws, &huge, 0).stable());
    let nyquist = Gains::from_bandwidth(&model, 300.0).unwrap();
    assert!(!check(&mut ws, &nyquist, 1).with_margin());
    // zero gains: the open-loop torque drive, marginal (the joint may drift), accepted
    let zero = vec![Gains {
        kp: 0.0,
        kd: 0.0,
        ki: 0.0,
    }];
    let c = check(&mut ws, &zero, 1);
    assert!(
        c.stable() && (c.spectral_radius - 1.0).abs() < 1e-9,
        "{c:?}"
    );
}

#[test]
fn the_spectral_radius_is_that_of_known_matrices() {
    // a rotation scaled by 0.9 (eigenvalues 0.9 e^{±iθ}) and a Jordan block at 1
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let r = DMatrix::from_row_slice(2, 2, &[0.9 * c, -0.9 * s, 0.9 * s, 0.9 * c]);
    assert!((design::spectral_radius(&r) - 0.9).abs() < 1e-12);
    let j = DMatrix::from_row_slice(2, 2, &[1.0, 1e3, 0.0, 1.0]);
    assert!((design::spectral_radius(&j) - 1.0).abs() < 1e-9);
    let u = DMatrix::from_row_slice(3, 3, &[0.5, 2.0, 0.0, 0.0, -1.2, 5.0, 0.0, 0.0, 0.1]);
    assert!((design::spectral_radius(&u) - 1.2).abs() < 1e-12);
}

fn plan(base: &str) -> Plan {
    let scenario = Scenario::load(None).unwrap();
    let options = PlanOptions {
        base: Some(base.parse().unwrap()),
        ..PlanOptions::default()
    };
    study::plan(&scenario, &options).unwrap().plan
}

#[test]
fn the_study_refuses_an_unstable_loop_and_flags_saturation() {
    let scenario = Scenario::load(None).unwrap();
    let plan = plan("free");
    let mut options = SimulateOptions {
        drive: Drive::Loop,
        settle: 0.5,
        ..SimulateOptions::default()
    };
    options.control.kp = Some(1e12);
    let err = study::simulate(&scenario, &plan, &options, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("spectral radius of the sampled motor loop"),
        "{err}"
    );
    options.control.kp = None;
    options.control.bandwidth = Some(300.0);
    assert!(study::simulate(&scenario, &plan, &options, &mut |_| {}).is_err());
    // decentralised LQR gains on the coupled arm: the check finds no stable design (module
    // docs of sim::design) and says so before running
    let fb = SimulateOptions {
        drive: Drive::StateFeedback,
        settle: 0.5,
        ..SimulateOptions::default()
    };
    let err = study::simulate(&scenario, &plan, &fb, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("spectral radius"), "{err}");
    // a loop that saturates: a status, not "completed"
    let mut low = scenario.clone();
    let mut spec = low.model.clone().into_spec();
    spec.motor_torque_limit = vec![5.0; 7];
    low.model = Model::new(spec).unwrap();
    options.control.bandwidth = None;
    let out = study::simulate(&low, &plan, &options, &mut |_| {}).unwrap();
    match &out.summary.status {
        RunStatus::Saturated { joints, time_s } => {
            assert!(!joints.is_empty() && *time_s > 0.1, "{joints:?} {time_s}")
        }
        other => panic!("{other:?}"),
    }
    assert!(out.saturation().is_some());
    let c = out.summary.control.as_ref().unwrap();
    assert!(c.stability.with_margin());
}
