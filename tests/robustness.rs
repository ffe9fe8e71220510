//! Tests of `flextraj::robustness`: a known parameter error against a closed form, determinism
//! for a seed whatever the threads, and the errors of bad input.

mod common;

use flextraj::dynamics::Model;
use flextraj::robustness::*;
use flextraj::scenario::BaseMode;
use flextraj::sim::{FeedbackSettings, Hold, LoopSettings, Sampled};
use nalgebra::{DMatrix, DVector};

/// One link of inertia J = 0.5 kg·m² about its joint axis (COM on the axis: no velocity
/// products), spring K = 100 N·m/rad, gear N = 10, undamped.
fn one_joint() -> Model {
    common::models::one_joint(0.5, common::models::drive(100.0, 0.0, 10.0), 1.0)
}

const PERIOD: f64 = 0.01;
const C: f64 = 0.05;

/// A step of the link target to C at t = 0 (motor angle N C held), from rest at q = 0, the
/// desired motion q_d = 0: the link swings as C (1 − cos ωt), ω = √(K/J).
fn step_case(model: Model, motion_end: f64, settle: f64) -> Case {
    let q_m = Sampled::new(
        "step",
        PERIOD,
        DMatrix::from_element(1, 1, 10.0 * C),
        Hold::Zoh,
    )
    .unwrap();
    let zero = Sampled::new("zero", PERIOD, DMatrix::zeros(1, 1), Hold::Zoh).unwrap();
    Case {
        model,
        base: BaseMode::Fixed,
        commands: vec![CaseCommand {
            name: "step".into(),
            q_m: q_m.clone(),
            reference: q_m,
            feedforward: zero,
            q_m0: DVector::from_element(1, 10.0 * C),
        }],
        desired: DMatrix::zeros(1, 1),
        lambda: vec![0.0],
        q0: DVector::zeros(1),
        motion_end,
        settle,
        execution: Execution::Position,
    }
}

fn uncertainty(text: &str) -> Uncertainty {
    Uncertainty::parse("test.toml", text).unwrap()
}

#[test]
fn a_stiffness_off_by_a_factor_gives_the_closed_form_swing() {
    // K' = f K changes ω to √f ω: until T_f = 0.2 s (< π/ω') the largest error is at T_f,
    // C (1 − cos(ω' T_f)); after it the link swings between 0 and 2C, half swing C
    for f in [0.5, 1.0, 1.2] {
        let u = uncertainty(&format!("[stiffness]\nspread = 0\nbias = {}\n", f - 1.0));
        let draw = u.draw(&mut trial_rng(1, 0), 1);
        let plant = perturb(&one_joint(), &draw).unwrap();
        assert!((plant.drives()[0].stiffness - 100.0 * f).abs() < 1e-12);
        let out = robustness(&step_case(one_joint(), 0.2, 1.0), &u, 3, 7, &|| {}).unwrap();
        let omega = (100.0 * f / 0.5_f64).sqrt();
        let expected = C * (1.0 - (omega * 0.2).cos());
        let c = &out.commands[0];
        assert_eq!(
            c.tracking.p5, c.tracking.max,
            "every trial is the same plant"
        );
        assert!(
            (c.tracking.p50 - expected).abs() < 1e-5 * C,
            "f = {f}: {} vs {expected}",
            c.tracking.p50
        );
        // the half swing sampled at 100 Hz: within C (ω' T_c)² / 8 of C
        let tol = C * (omega * PERIOD).powi(2) / 8.0 + 1e-6;
        assert!(
            (c.residual.p50 - C).abs() < tol,
            "f = {f}: {}",
            c.residual.p50
        );
        // the nominal figures are the unperturbed plant's
        let nominal = C * (1.0 - (200.0_f64.sqrt() * 0.2).cos());
        assert!((c.nominal.tracking - nominal).abs() < 1e-5 * C);
    }
}

#[test]
fn outcomes_are_deterministic_for_a_seed_whatever_the_threads() {
    let u = uncertainty(
        "[stiffness]\ndistribution = \"normal\"\nspread = 0.2\n\
         [link_damping]\ndistribution = \"uniform\"\nspread = 0.5\n",
    );
    let case = step_case(one_joint(), 0.2, 0.5);
    let go = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut o = pool.install(|| robustness(&case, &u, 16, seed, &|| {}).unwrap());
        o.wall_time_s = 0.0;
        o
    };
    let (a, b, c) = (go(1, 5), go(3, 5), go(2, 6));
    assert_eq!(a, b);
    assert_ne!(a.per_trial, c.per_trial);
    // the draws spread the results, and the sensitivity table has ± rows per parameter
    let t = &a.commands[0].tracking;
    assert!(t.p95 > t.p5);
    assert_eq!(a.sensitivity.len(), 2);
    assert!(a.per_trial.iter().all(|r| r.len() == 1));
}

#[test]
fn the_loop_execution_runs_on_a_perturbed_motor() {
    let u = uncertainty("[motor_damping]\nspread = 0\nbias = 0.5\n");
    let mut case = step_case(one_joint(), 0.2, 0.3);
    case.execution = Execution::Loop(LoopSettings {
        bandwidth: Some(2.0),
        ..LoopSettings::default()
    });
    let out = robustness(&case, &u, 2, 0, &|| {}).unwrap();
    // the loop needs torque to hold the motor against the spring; a stiffer damper changes the
    // motor's response, so the perturbed figures differ from the nominal ones
    let c = &out.commands[0];
    assert!(c.peak_torque.p50 > 0.0);
    assert_ne!(c.tracking.p50, c.nominal.tracking);
}

#[test]
fn bad_input_is_named() {
    let err = |t: &str| Uncertainty::parse("u.toml", t).unwrap_err().to_string();
    let msg = err("[stifness]\nspread = 0.1\n");
    assert!(
        msg.starts_with(
            "u.toml: unknown parameter 'stifness', expected one of stiffness, motor_damping"
        ),
        "{msg}"
    );
    assert_eq!(
        err("[stiffness]\nspread = -0.1\n"),
        "u.toml: [stiffness].spread = -0.1, expected ≥ 0"
    );
    assert_eq!(
        err("[stiffness]\ndistribution = \"cauchy\"\nspread = 0.1\n"),
        "u.toml: [stiffness].distribution = \"cauchy\", expected \"normal\" or \"uniform\""
    );
    assert_eq!(
        err("[stiffness]\n"),
        "u.toml: [stiffness]: missing 'spread'"
    );
    assert_eq!(
        err("[stiffness]\nspread = 0.1\nsigma = 2\n"),
        "u.toml: [stiffness]: unknown key 'sigma', expected distribution, spread, bias"
    );
    let u = uncertainty("[stiffness]\nspread = 0.1\n");
    let case = step_case(one_joint(), 0.2, 0.1);
    assert_eq!(
        robustness(&case, &u, 0, 0, &|| {}).unwrap_err().to_string(),
        "trials = 0, expected ≥ 1"
    );
    let u = uncertainty("[payload_mass]\nspread = 0.1\n");
    assert_eq!(
        robustness(&case, &u, 2, 0, &|| {}).unwrap_err().to_string(),
        "trial 0: the perturbed model is invalid (payload_mass: the model has no payload)"
    );
    // a plant made meaningless by a draw is refused before any trial, also when the
    // uncertainty is built in code
    let u = Uncertainty {
        parameters: vec![Spread {
            parameter: Parameter::Stiffness,
            distribution: Distribution::Uniform,
            spread: 0.0,
            bias: -1.5,
        }],
    };
    let msg = robustness(&case, &u, 1, 0, &|| {}).unwrap_err().to_string();
    assert!(
        msg.starts_with("uncertainty: [stiffness]:") && msg.contains("δ down to -1.5"),
        "{msg}"
    );
}

#[test]
fn draws_that_make_the_plant_meaningless_are_refused_at_read() {
    let err = |t: &str| {
        Uncertainty::parse("u.toml", t)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    // ±150 % uniform reaches K = −0.5 K
    let m = err("[stiffness]\ndistribution = \"uniform\"\nspread = 1.5\n").unwrap_err();
    assert!(
        m.starts_with(
            "u.toml: [stiffness]: a uniform spread of 1.5 with bias 0 draws δ down to -1.5"
        ) && m.contains("≤ 0 on K")
            && m.contains("expected bias − spread > −1"),
        "{m}"
    );
    // a normal draw is truncated at 4 standard deviations: 0.3 reaches −1.2, 0.2 only −0.8
    let m = err("[base_mass]\nspread = 0.3\n").unwrap_err();
    assert!(
        m.contains("[base_mass]: a normal spread of 0.3")
            && m.contains("δ down to -1.2")
            && m.contains("4·spread > −1"),
        "{m}"
    );
    assert_eq!(err("[base_mass]\nspread = 0.2\n"), Ok(()));
    // the bias counts: −0.5 ± 0.5 reaches a zero mass
    assert!(
        err("[payload_mass]\ndistribution = \"uniform\"\nspread = 0.5\nbias = -0.5\n")
            .unwrap_err()
            .contains("[payload_mass]")
    );
    // a damping may vanish but not turn negative
    let u = "[motor_damping]\ndistribution = \"uniform\"\nspread = ";
    assert_eq!(err(&format!("{u}1\n")), Ok(()));
    let m = err(&format!("{u}1.01\n")).unwrap_err();
    assert!(m.contains("< 0 on b_m") && m.contains("≥ −1"), "{m}");
    // absolute parameters are not bounded below (the link damping is clamped at 0)
    assert_eq!(
        err("[link_damping]\ndistribution = \"uniform\"\nspread = 150\n"),
        Ok(())
    );
    assert_eq!(err("[mount_position]\nspread = 2\nbias = -3\n"), Ok(()));
    for p in Parameter::ALL {
        let t = format!("[{}]\ndistribution = \"uniform\"\nspread = 1.5\n", p.name());
        let relative = !matches!(
            p,
            Parameter::LinkDamping
                | Parameter::PayloadCom
                | Parameter::MountAngle
                | Parameter::MountPosition
        );
        assert_eq!(err(&t).is_err(), relative, "{}", p.name());
    }
}

#[test]
fn normal_draws_stay_within_their_truncation() {
    let u = uncertainty("[payload_com]\nspread = 1\nbias = 10\n");
    let mut rng = trial_rng(3, 0);
    let (mut widest, mut far) = (0.0_f64, 0);
    for _ in 0..40_000 {
        for d in &u.draw(&mut rng, 1).values[0].1 {
            let z = (d - 10.0).abs();
            widest = widest.max(z);
            far += usize::from(z > 3.5);
        }
    }
    // 120,000 draws: about 56 beyond 3.5 standard deviations, none beyond 4
    assert!(widest <= NORMAL_TRUNCATION, "{widest}");
    assert!(
        far > 10,
        "{far} draws beyond 3.5: the tail is cut too early"
    );
}

#[test]
fn a_case_is_built_from_plan_folders_and_refuses_mismatched_plans() {
    use flextraj::scenario::Scenario;
    use flextraj::study::{self, PlanOptions};
    use std::path::Path;
    let scenario = Scenario::load(None).unwrap();
    let plan = study::plan(&scenario, &PlanOptions::default())
        .unwrap()
        .plan;
    let options = CaseOptions::default();
    // the plan's feedforward and its naive command, N q_d, from N q_d(0)
    let case =
        Case::from_plans(scenario.model.clone(), &plan, Path::new("p"), None, options).unwrap();
    let names: Vec<&str> = case.commands.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["feedforward", "naive"]);
    assert_eq!(case.base, plan.base_mode);
    let gear: Vec<f64> = scenario
        .model
        .drives()
        .iter()
        .map(|d| d.gear_ratio)
        .collect();
    for (i, n) in gear.iter().enumerate() {
        assert_eq!(case.commands[1].q_m0[i], n * plan.q[i]);
        assert_eq!(case.commands[0].q_m0[i], plan.q_m[i]);
    }
    // a plan of another robot
    let err = Case::from_plans(one_joint(), &plan, Path::new("plan-dir"), None, options)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("plan-dir") && err.contains("7 joints"),
        "{err}"
    );
    // a "fixed-base" plan that was made for a free base
    let err = Case::from_plans(
        scenario.model.clone(),
        &plan,
        Path::new("p"),
        Some((&plan, Path::new("not-fixed"))),
        options,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        err.contains("not-fixed") && err.contains("made for a fixed base"),
        "{err}"
    );
}

#[test]
fn the_coupled_feedback_tracks_ten_times_closer_on_the_same_draws() {
    use flextraj::scenario::Scenario;
    use flextraj::study::{self, PlanOptions};
    use std::path::Path;
    let scenario = Scenario::load(None).unwrap();
    let plan = study::plan(&scenario, &PlanOptions::default())
        .unwrap()
        .plan;
    let u = Uncertainty::read(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/uncertainty/case_study.toml"
    )))
    .unwrap();
    let run = |execution: Execution| {
        let options = CaseOptions {
            settle: 2.0,
            execution,
            ..CaseOptions::default()
        };
        let case =
            Case::from_plans(scenario.model.clone(), &plan, Path::new("p"), None, options).unwrap();
        monte_carlo(&case, &u, 4, 1, &|| {}).unwrap()
    };
    let position = run(Execution::Position);
    let torque = run(Execution::Torque);
    let coupled = run(Execution::CoupledFeedback(FeedbackSettings::default()));
    let worst = |o: &RobustnessOutcome| o.commands[0].tracking.max;
    println!(
        "largest tracking error of the feedforward over 4 draws: position drive {:e}, torque \
         drive {:e}, coupled feedback {:e} rad",
        worst(&position),
        worst(&torque),
        worst(&coupled)
    );
    assert!(worst(&coupled) < 0.1 * worst(&position));
    assert!(worst(&coupled) < 0.1 * worst(&torque));
    // the design's loop, linearised on each trial's plant, is stable; the feedforward's loop
    // never saturated; nothing diverged
    let l = coupled.loop_check.expect("checked on the trials' plants");
    assert!(l.nominal.with_margin(), "{l:?}");
    assert_eq!(l.unstable, 0, "{l:?}");
    assert!(l.worst.stable(), "{l:?}");
    let ff = &coupled.commands[0];
    assert_eq!((ff.diverged, ff.saturated), (0, 0));
    assert!(ff.peak_torque_ratio.max < 1.0, "{:?}", ff.peak_torque_ratio);
    assert!(position.loop_check.is_none() && torque.loop_check.is_none());
    assert_eq!(torque.commands[0].saturated, 0);
}
