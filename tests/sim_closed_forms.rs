//! The forward simulator against closed forms: a single elastic joint under a held or ramped
//! motor command (exact oscillator response, with and without link damping), and the
//! locked-motor frequencies of one joint (fixed and free base) and of the case study (the
//! generalised eigenproblem det(K − ω² M) = 0).

mod common;

use common::models::{drive, one_joint};
use common::sim::{run, settings};
use common::{case_study, Q_A};
use flextraj::scenario::BaseMode;
use flextraj::sim::*;
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// One link of inertia J (kg·m²) on a spring K (N·m/rad) and damper b_l (N·m·s/rad).
struct Oscillator {
    j: f64,
    k: f64,
    b_l: f64,
}

impl Oscillator {
    /// Exact response of J q̈ = K (c − q) + b_l (ċ − q̇) (underdamped) over time t with the
    /// link-side command c(t) = c₀ + s t, from (q, q̇) = `start`.
    fn advance(&self, c0: f64, s: f64, start: (f64, f64), t: f64) -> (f64, f64) {
        // x = q − c(t) solves J ẍ + b_l ẋ + K x = 0 (c̈ = 0)
        let (x0, w0) = (start.0 - c0, start.1 - s);
        let sigma = self.b_l / (2.0 * self.j);
        let wd = (self.k / self.j - sigma * sigma).sqrt();
        let (sn, cs) = (wd * t).sin_cos();
        let e = (-sigma * t).exp();
        let b = (w0 + sigma * x0) / wd;
        let x = e * (x0 * cs + b * sn);
        let xd = e * (-sigma * (x0 * cs + b * sn) + (-x0 * wd * sn + b * wd * cs));
        (x + c0 + s * t, xd + s)
    }
}

fn single_joint_against_closed_form(hold: Hold, b_l: f64) {
    let (j, k, n) = (0.5, 100.0, 10.0);
    let model = one_joint(j, drive(k, b_l, n), 20.0);
    let period = 0.02;
    let mut rng = StdRng::seed_from_u64(7);
    let samples = DMatrix::from_fn(1, 60, |_, _| rng.random_range(-2.0..2.0));
    let command = Sampled::new("command", period, samples.clone(), hold).unwrap();
    let initial = State::at_rest(DVector::from_element(1, 0.1), DVector::from_element(1, 0.3));
    // at the default step (ω h ≤ 0.02) the error is the RK4 phase error, ~1e-8 rad after 23
    // periods of a 0.2 rad swing; with 100 steps per interval it falls below 1e-11
    for (substeps, tolerance) in [(Substeps::default(), 3e-8), (Substeps::Fixed(100), 1e-11)] {
        let s = Settings {
            substeps,
            ..settings(BaseMode::Fixed, 59.0 * period, 0.4)
        };
        let run = run(&model, Command::MotorPosition(&command), &initial, &s);
        let (mut q, mut v) = (0.1, 0.0);
        let mut worst = 0.0_f64;
        for jj in 0..run.record.len() {
            worst = worst
                .max((run.record.q[(0, jj)] - q).abs())
                .max((run.record.qd[(0, jj)] - v).abs() * period);
            let last = samples.ncols() - 1;
            let u0 = samples[(0, jj.min(last))] / n;
            let u1 = samples[(0, (jj + 1).min(last))] / n;
            let slope = match hold {
                Hold::Zoh => 0.0,
                _ => (u1 - u0) / period,
            };
            (q, v) = Oscillator { j, k, b_l }.advance(u0, slope, (q, v), period);
        }
        assert!(
            worst < tolerance,
            "{hold} b_l = {b_l}, {substeps:?}: largest deviation {worst:e}"
        );
    }
}

#[test]
fn single_elastic_joint_matches_zoh_closed_form() {
    single_joint_against_closed_form(Hold::Zoh, 0.0);
}

#[test]
fn single_damped_joint_matches_zoh_closed_form() {
    single_joint_against_closed_form(Hold::Zoh, 0.8);
}

#[test]
fn single_elastic_joint_matches_ramp_closed_form_with_linear_hold() {
    single_joint_against_closed_form(Hold::Linear, 0.0);
}

#[test]
fn single_damped_joint_matches_ramp_closed_form_with_linear_hold() {
    single_joint_against_closed_form(Hold::Linear, 0.8);
}

#[test]
fn locked_motor_frequency_of_one_joint_on_a_fixed_base() {
    let (j, k, base_izz) = (0.5, 100.0, 2.0);
    let model = one_joint(j, drive(k, 0.0, 10.0), base_izz);
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let fixed = locked_motor_frequencies(&model, &mut ws, &[0.3], BaseMode::Fixed).unwrap();
    let two_pi = 2.0 * std::f64::consts::PI;
    assert!((fixed[0] - (k / j).sqrt() / two_pi).abs() < 1e-12);
}

#[test]
fn locked_motor_frequency_of_one_joint_on_a_free_base() {
    let (j, k, base_izz) = (0.5, 100.0, 2.0);
    let model = one_joint(j, drive(k, 0.0, 10.0), base_izz);
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let two_pi = 2.0 * std::f64::consts::PI;
    // free base: link and base counter-rotate on the spring, ω² = K (1/J + 1/I_B) with I_B the
    // base's own inertia about the joint axis
    let free = locked_motor_frequencies(&model, &mut ws, &[0.3], BaseMode::Free).unwrap();
    let expected = (k * (1.0 / j + 1.0 / base_izz)).sqrt() / two_pi;
    assert!(
        (free[0] - expected).abs() < 1e-12 * expected,
        "{} vs {expected}",
        free[0]
    );
}

/// The case study's locked-motor frequencies at q_a solve det(K − ω² M) = 0 and come sorted.
fn locked_motor_frequencies_solve_the_generalised_problem(base: BaseMode) {
    let model = case_study();
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let k = DMatrix::from_diagonal(&DVector::from_iterator(
        7,
        model.drives().iter().map(|d| d.stiffness),
    ));
    let f = locked_motor_frequencies(&model, &mut ws, &Q_A, base).unwrap();
    let m = joint_space_inertia(&model, &mut ws, &Q_A, base).unwrap();
    for w in f.iter().map(|f| 2.0 * std::f64::consts::PI * f) {
        // det(K − ω² M) = 0 ⇔ the smallest singular value of M⁻¹K − ω² vanishes
        let a = m.clone().lu().solve(&k).unwrap() - DMatrix::identity(7, 7) * (w * w);
        let smallest = a.singular_values().min();
        assert!(
            smallest < 1e-9 * (w * w).max(1.0),
            "{base}: ω = {w}, σ_min = {smallest:e}"
        );
    }
    assert!(f.as_slice().windows(2).all(|p| p[0] <= p[1]));
}

#[test]
fn locked_motor_frequencies_solve_the_generalised_problem_on_a_fixed_base() {
    locked_motor_frequencies_solve_the_generalised_problem(BaseMode::Fixed);
}

#[test]
fn locked_motor_frequencies_solve_the_generalised_problem_on_a_free_base() {
    locked_motor_frequencies_solve_the_generalised_problem(BaseMode::Free);
}
