//! Tests of the centralised feedback (`sim::coupled`, `Command::Coupled`, drive
//! `coupled-feedback`): the simulated loop against the linear sampled closed loop its check
//! examines, the design and its check on the case study, gains the check must refuse, no
//! change to the feedforward's tracking without model error, and the study's refusal of a
//! design it cannot make stable.

use flextraj::dynamics::{Model, Workspace};
use flextraj::plan::Plan;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::coupled::{self, CoupledDesign, CoupledLoop, CoupledSettings, PathSamples};
use flextraj::sim::design::{self, JointPlant};
use flextraj::sim::*;
use flextraj::study::{self, Drive, PlanOptions, SimulateOptions};
use nalgebra::{DMatrix, DVector};

fn case_study() -> (Scenario, Plan) {
    let scenario = Scenario::load(None).unwrap();
    let plan = study::plan(&scenario, &PlanOptions::default())
        .unwrap()
        .plan;
    assert_eq!(plan.base_mode, BaseMode::Free);
    (scenario, plan)
}

fn design_along(model: &Model, plan: &Plan, base: BaseMode) -> CoupledDesign {
    let mut ws = Workspace::new(model);
    coupled::design_for_plan(model, &mut ws, base, plan, &CoupledSettings::default()).unwrap()
}

fn check_along(model: &Model, plan: &Plan, base: BaseMode, d: &CoupledDesign) -> LoopCheck {
    let q = plan.matrix(&plan.q);
    let path = PathSamples {
        q: &q,
        lambda: &plan.lambda,
    };
    let mut ws = Workspace::new(model);
    coupled::check(model, &mut ws, base, &path, plan.period(), d).unwrap()
}

fn joints(model: &Model) -> Vec<JointPlant> {
    model
        .drives()
        .iter()
        .map(|d| JointPlant {
            stiffness: d.stiffness,
            link_damping: d.link_damping,
            gear: d.gear_ratio,
            motor_inertia: d.motor_inertia,
            motor_damping: d.motor_damping,
            inertia: 0.0,
        })
        .collect()
}

/// The case-study arm on its free base held at the plan's first configuration by one gain
/// designed there, released `offset` rad off (per joint) and run for `seconds`: the run, and the
/// largest difference of its link angles from the recursion S_{k+1} = M S_k of the check's
/// closed loop (plant, backward differences, pending torque, integral).
fn regulate(offset: &[f64], seconds: f64) -> (Run, f64) {
    let (scenario, plan) = case_study();
    let model = &scenario.model;
    let n = model.dof();
    let period = plan.period();
    let q0: Vec<f64> = plan.q[..n].to_vec();
    let q0m = DMatrix::from_column_slice(n, 1, &q0);
    let path = PathSamples {
        q: &q0m,
        lambda: &[0.0],
    };
    let mut ws = Workspace::new(model);
    let settings = CoupledSettings {
        points: 1,
        ..CoupledSettings::default()
    };
    let d = coupled::design(model, &mut ws, BaseMode::Free, &path, period, &settings).unwrap();
    assert!(d.check.with_margin(), "{:?}", d.check);
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let constant = |name: &str, v: &[f64]| {
        Sampled::new(name, period, DMatrix::from_column_slice(n, 1, v), Hold::Zoh).unwrap()
    };
    let motor_ref: Vec<f64> = q0.iter().zip(&gear).map(|(q, g)| q * g).collect();
    let motor_reference = constant("motor reference", &motor_ref);
    let no_torque = constant("no feedforward", &vec![0.0; n]);
    let link_reference = constant("link reference", &q0);
    let zero = vec![
        Gains {
            kp: 0.0,
            kd: 0.0,
            ki: 0.0
        };
        n
    ];
    let cl = CoupledLoop {
        motor: MotorLoop {
            reference: &motor_reference,
            feedforward: &no_torque,
            gains: &zero,
            encoder: Encoder::default(),
            delay: 1,
        },
        link_reference: &link_reference,
        link_sensor: Sensor::default(),
        design: &d,
        lambda: &[0.0],
    };
    let start: Vec<f64> = q0.iter().zip(offset).map(|(q, o)| q + o).collect();
    let initial = State::at_rest(
        DVector::from_column_slice(&start),
        DVector::from_column_slice(&motor_ref),
    );
    // a fine step: the default one is chosen for 1e-8 rad on the case study's motion, coarse
    // for micro-radian excursions
    let run_settings = Settings {
        base: BaseMode::Free,
        motion_end: seconds,
        settle: 0.0,
        substeps: Substeps::Fixed(32),
    };
    let mut run = Simulator::new(model)
        .run(Command::Coupled(&cl), &initial, &run_settings, &mut |_| {})
        .unwrap();
    assert_eq!(run.status, Status::Completed);
    // state [θ, θ̇, q, q̇ (deviations) | e_θ,prev | e_q,prev | pending | integral]; at t = 0
    // the rates of the errors are taken as zero (previous errors = first errors)
    let m = joint_space_inertia(model, &mut ws, &q0, BaseMode::Free).unwrap();
    let plant = joints(model);
    let (a, b) = design::continuous(&plant, &m).unwrap();
    let (phi, gamma) = design::zoh(&a, &b, period);
    let closed = coupled::closed_loop(&phi, &gamma, period, &d.schedule[0].gain, 1, true, 1.0);
    assert_eq!(closed.nrows(), 8 * n);
    let mut s = DVector::zeros(8 * n);
    for i in 0..n {
        s[2 * n + i] = offset[i];
        s[5 * n + i] = -offset[i];
    }
    let mut worst: f64 = 0.0;
    for j in 0..run.record.len() {
        for i in 0..n {
            worst = worst.max((run.record.q[(i, j)] - q0[i] - s[2 * n + i]).abs());
        }
        s = &closed * s;
    }
    for mut column in run.record.q.column_iter_mut() {
        column -= &q0m.column(0);
    }
    (run, worst)
}

/// Offsets of `size` rad at most, alternating in sign along the arm.
fn offsets(size: f64) -> Vec<f64> {
    (0..7)
        .map(|i| size * (1.0 + i as f64) / 7.0 * if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect()
}

/// The largest |q − q0| at the last instant of a run of [`regulate`].
fn last_error(run: &Run) -> f64 {
    let last = run.record.len() - 1;
    run.record.q.column(last).abs().max()
}

#[test]
fn the_simulated_loop_is_the_sampled_loop_the_check_examines() {
    // small enough for the terms of second order (the configuration's change of M, the
    // velocity products) to stay below 1e-5 of the motion: they are 7e-5 of it at 7e-6 rad
    let size = 7e-8;
    let (run, worst) = regulate(&offsets(size), 10.0);
    let end = last_error(&run);
    println!("largest difference {worst:e} rad of a {size:e} rad offset; {end:e} rad at 10 s");
    assert!(worst < 1e-5 * size, "{worst:e}");
    // the loop regulates the arm: the offset has decayed within 10 s
    assert!(end < 1e-2 * size, "{end:e}");
    let c = run.control.as_ref().unwrap();
    assert!(c.saturated_time.iter().all(|&t| t == 0.0), "{c:?}");
}

#[test]
fn a_loop_that_saturates_for_a_while_recovers() {
    // a hundred times the offset: the feedback asks for up to 345 N m of a 50 N m motor on the
    // last joint, and the integral holds while the torque is saturated
    let size = 7e-4;
    let (run, worst) = regulate(&offsets(size), 10.0);
    let c = run.control.as_ref().unwrap();
    let saturated = c.saturated_time.iter().copied().fold(0.0, f64::max);
    let end = last_error(&run);
    println!(
        "saturated for up to {saturated} s; {end:e} rad at 10 s; {worst:e} rad from the linear loop"
    );
    assert!(saturated > 0.1, "{c:?}");
    assert!(end < 1e-6 * size, "{end:e}");
}

#[test]
fn the_design_is_stable_with_margin_on_the_case_study() {
    let (scenario, plan) = case_study();
    let model = &scenario.model;
    let d = design_along(model, &plan, BaseMode::Free);
    let c = d.check;
    println!("ε = {} rad, {c:?}", d.tolerance);
    assert!(c.with_margin(), "{c:?}");
    // asymptotically stable, not merely bounded, at the gain and at both ends of the margin
    let worst = c
        .spectral_radius_at_margin
        .iter()
        .fold(c.spectral_radius, |a, &b| a.max(b));
    assert!(worst < 1.0 - 1e-4, "{c:?}");
    assert_eq!(d.schedule.len(), coupled::SCHEDULE_POINTS);
    assert_eq!(d.delay, 1);
    assert_eq!(d.integral_time, Some(coupled::DEFAULT_INTEGRAL_TIME));
    assert!(
        d.tolerance <= 4.0 * design::DEFAULT_TOLERANCE,
        "{}",
        d.tolerance
    );
    // the check is a function of the design: done again, the same figures
    assert_eq!(check_along(model, &plan, BaseMode::Free, &d), c);
    // along the whole motion, not only at the samples the check takes: every 100th control
    // instant with the gain the schedule gives there
    let mut ws = Workspace::new(model);
    let plant = joints(model);
    let n = model.dof();
    let mut k = DMatrix::zeros(n, d.columns(n));
    for r in (0..plan.t.len()).step_by(100) {
        let m = joint_space_inertia(model, &mut ws, &plan.q[r * n..(r + 1) * n], BaseMode::Free)
            .unwrap();
        d.gain_at(plan.lambda[r], &mut k);
        let here = coupled::check_at(&plant, &m, plan.period(), &k, 1, true).unwrap();
        assert!(here.with_margin(), "row {r}: {here:?}");
    }
    // the schedule needs its 17 points: with 9 the loop between them fails the check
    let mut ws = Workspace::new(model);
    let sparse = CoupledSettings {
        points: 9,
        ..CoupledSettings::default()
    };
    assert!(coupled::design_for_plan(model, &mut ws, BaseMode::Free, &plan, &sparse).is_err());
    // and the plan of the same motion for a fixed base has its design too
    let fixed = study::plan(
        &scenario,
        &PlanOptions {
            base: Some(BaseMode::Fixed),
            ..PlanOptions::default()
        },
    )
    .unwrap()
    .plan;
    let d = design_along(model, &fixed, BaseMode::Fixed);
    assert!(d.check.with_margin(), "{:?}", d.check);
}

#[test]
fn the_check_refuses_gains_it_should() {
    let (scenario, plan) = case_study();
    let model = &scenario.model;
    let d = design_along(model, &plan, BaseMode::Free);
    // twenty times the gains: unstable at the gain itself
    let c = check_along(model, &plan, BaseMode::Free, &d.scaled(20.0));
    assert!(!c.stable(), "{c:?}");
    // three times: stable, but not with the margin (doubled, it is six times the design)
    let c = check_along(model, &plan, BaseMode::Free, &d.scaled(3.0));
    assert!(c.stable() && !c.with_margin(), "{c:?}");
    // the sign reversed: positive feedback
    let c = check_along(model, &plan, BaseMode::Free, &d.scaled(-1.0));
    assert!(!c.stable(), "{c:?}");
    // designed for the free base, run on the base held fixed: another plant, unstable
    let c = check_along(model, &plan, BaseMode::Fixed, &d);
    assert!(!c.stable(), "{c:?}");
    // on an arm twice as stiff as the one designed for
    let mut spec = model.clone().into_spec();
    for dr in &mut spec.drives {
        dr.stiffness *= 2.0;
    }
    let stiff = Model::new(spec).unwrap();
    let c = check_along(&stiff, &plan, BaseMode::Free, &d);
    assert!(!c.stable(), "{c:?}");
    // at a quarter of the control rate the design was made for
    let q = plan.matrix(&plan.q);
    let path = PathSamples {
        q: &q,
        lambda: &plan.lambda,
    };
    let mut ws = Workspace::new(model);
    let c = coupled::check(
        model,
        &mut ws,
        BaseMode::Free,
        &path,
        4.0 * plan.period(),
        &d,
    )
    .unwrap();
    assert!(!c.stable(), "{c:?}");
    // gains of the wrong shape are an error, not a figure
    let mut short = d.clone();
    short.schedule[0].gain = DMatrix::zeros(model.dof(), 3);
    assert!(coupled::check(model, &mut ws, BaseMode::Free, &path, plan.period(), &short).is_err());
}

fn simulate(scenario: &Scenario, plan: &Plan, drive: Drive) -> study::SimOutcome {
    let options = SimulateOptions {
        drive,
        settle: 5.0,
        ..SimulateOptions::default()
    };
    study::simulate(scenario, plan, &options, &mut |_| {}).unwrap()
}

#[test]
fn without_model_error_the_feedback_adds_nothing_to_the_feedforward() {
    let (scenario, plan) = case_study();
    let torque = simulate(&scenario, &plan, Drive::Torque);
    let fb = simulate(&scenario, &plan, Drive::CoupledFeedback);
    let (t, f) = (&torque.summary.metrics.overall, &fb.summary.metrics.overall);
    println!(
        "torque feedforward alone: {:e} rad during, {:?} after; with the coupled feedback: {:e} \
         rad during, {:?} after",
        t.max_motion, t.max_after, f.max_motion, f.max_after
    );
    assert!(f.max_motion <= t.max_motion + 1e-8, "{f:?} {t:?}");
    assert!(
        f.max_after.unwrap() <= t.max_after.unwrap() + 1e-8,
        "{f:?} {t:?}"
    );
    assert_eq!(fb.summary.status, study::RunStatus::Completed);
    let c = fb.summary.control.as_ref().unwrap();
    let coupled = c
        .coupled
        .as_ref()
        .expect("the coupled design in the summary");
    assert_eq!(c.stability, coupled.design.check);
    assert!(c.stability.with_margin());
    assert!(c.feedback.is_none());
    // the feedback torque is that of the plan's own small errors
    let peak = c.peak_feedback_n_m.iter().copied().fold(0.0, f64::max);
    assert!(peak < 1e-2, "{peak}");
}

#[test]
fn with_a_stiffer_arm_the_feedback_holds_the_link_ten_times_closer() {
    // K 10 % above the model on every joint, the largest one-at-a-time effect of the case
    // study's uncertainty on the feedforward
    let (scenario, plan) = case_study();
    let mut stiff = scenario.clone();
    let mut spec = stiff.model.clone().into_spec();
    for dr in &mut spec.drives {
        dr.stiffness *= 1.1;
    }
    stiff.model = Model::new(spec).unwrap();
    let position = simulate(&stiff, &plan, Drive::Position);
    // the gains from the planning model, not from the plant
    let mut ws = Workspace::new(&scenario.model);
    let d = coupled::design_for_plan(
        &scenario.model,
        &mut ws,
        BaseMode::Free,
        &plan,
        &CoupledSettings::default(),
    )
    .unwrap();
    let fb = run_design(&stiff.model, &plan, &d);
    // and the same LQR without the integral of the link error
    let proportional = coupled::design_for_plan(
        &scenario.model,
        &mut ws,
        BaseMode::Free,
        &plan,
        &CoupledSettings {
            integral_time: None,
            ..CoupledSettings::default()
        },
    )
    .unwrap();
    let without = run_design(&stiff.model, &plan, &proportional);
    let p = position.summary.metrics.overall.max_motion;
    println!(
        "K + 10 %: feedforward (position drive) {p:e} rad, with the coupled feedback {fb:e} rad \
         ({without:e} rad without its integral)"
    );
    assert!(fb < 0.1 * p, "{fb:e} against {p:e}");
    assert!(fb < 0.5 * without, "{fb:e} against {without:e}");
}

/// The largest link error during the motion of `plan` on `plant` under the coupled law `d`.
fn run_design(plant: &Model, plan: &Plan, d: &CoupledDesign) -> f64 {
    let n = plan.n;
    let reference = plan.motor_angle_reference().unwrap();
    let feedforward = plan.motor_torque_command(Hold::Zoh).unwrap();
    let link = Sampled::new("q_d", plan.period(), plan.matrix(&plan.q), Hold::Zoh).unwrap();
    let zero = vec![
        Gains {
            kp: 0.0,
            kd: 0.0,
            ki: 0.0
        };
        n
    ];
    let cl = CoupledLoop {
        motor: MotorLoop {
            reference: &reference,
            feedforward: &feedforward,
            gains: &zero,
            encoder: Encoder::default(),
            delay: d.delay,
        },
        link_reference: &link,
        link_sensor: Sensor::default(),
        design: d,
        lambda: &plan.lambda,
    };
    let initial = State::at_rest(
        DVector::from_column_slice(&plan.q[..n]),
        DVector::from_column_slice(&plan.q_m[..n]),
    );
    let settings = Settings {
        base: plan.base_mode,
        motion_end: plan.duration,
        settle: 0.0,
        substeps: Substeps::default(),
    };
    let run = Simulator::new(plant)
        .run(Command::Coupled(&cl), &initial, &settings, &mut |_| {})
        .unwrap();
    assert_eq!(run.status, Status::Completed);
    let desired = plan.matrix(&plan.q);
    (0..run.record.len())
        .filter(|&j| run.record.t[j] <= plan.duration)
        .map(|j| {
            (run.record.q.column(j) - desired.column(j.min(desired.ncols() - 1)))
                .abs()
                .max()
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_study_refuses_a_design_it_cannot_make_stable_naming_the_drive() {
    let (scenario, plan) = case_study();
    let mut options = SimulateOptions {
        drive: Drive::CoupledFeedback,
        settle: 0.5,
        ..SimulateOptions::default()
    };
    // an integral of the link error over a millisecond: faster than the loop can follow
    options.feedback.integral_time = Some(1e-3);
    let err = study::simulate(&scenario, &plan, &options, &mut |_| {})
        .unwrap_err()
        .to_string();
    println!("{err}");
    assert!(err.contains("drive coupled-feedback"), "{err}");
    assert!(err.contains("spectral radius"), "{err}");
    assert!(err.contains("expected ≤ 1 with a gain margin"), "{err}");
    for bad in [0.0, -1.0, f64::NAN] {
        options.feedback.integral_time = Some(bad);
        let err = study::simulate(&scenario, &plan, &options, &mut |_| {})
            .unwrap_err()
            .to_string();
        assert!(err.contains("integral time"), "{err}");
    }
}
