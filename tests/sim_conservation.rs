//! The forward simulator's conservation laws and balances: free vibration conserves energy (and,
//! on a free base, momentum); a free base keeps its momentum under the naive command while the
//! energy balance closes; link damping and the torque drive close the balance too; and random
//! trees on random bases conserve momentum and balance energy.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES` (default 3) sets how many random trees
//! `random_trees_conserve_momentum_and_balance_energy` simulates, e.g.
//! `FLEXTRAJ_STRESS_CASES=200 cargo test --release --test sim_conservation random_trees`.

mod common;

use common::models::{random_model, with_drives};
use common::signals::Smooth;
use common::sim::{at_rest, gear_ratios, run, settings};
use common::{case_study, stress_cases, Q_A};
use flextraj::scenario::BaseMode;
use flextraj::sim::*;
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::OnceLock;

/// Health of a free vibration: motors held at a deflected position, links released at rest
/// (no work, no damping).
fn free_vibration(base: BaseMode) -> Health {
    let model = case_study();
    let hold = DVector::from_iterator(
        7,
        Q_A.iter()
            .zip(gear_ratios(&model).iter())
            .map(|(q, n)| (q + 0.02) * n),
    );
    let command = Sampled::new(
        "held",
        1.0 / 400.0,
        DMatrix::from_column_slice(7, 1, hold.as_slice()),
        Hold::Zoh,
    )
    .unwrap();
    let initial = State::at_rest(DVector::from_row_slice(&Q_A), hold);
    run(
        &model,
        Command::MotorPosition(&command),
        &initial,
        &settings(base, 0.0, 20.0),
    )
    .health
}

/// The free-base free vibration, simulated once for the tests that read it.
fn free_vibration_on_a_free_base() -> &'static Health {
    static HEALTH: OnceLock<Health> = OnceLock::new();
    HEALTH.get_or_init(|| free_vibration(BaseMode::Free))
}

#[test]
fn free_vibration_conserves_energy_on_a_fixed_base() {
    let h = free_vibration(BaseMode::Fixed);
    assert!(h.relative_energy_residual() < 1e-8, "fixed: energy {h:?}");
}

#[test]
fn free_vibration_conserves_energy_on_a_free_base() {
    let h = free_vibration_on_a_free_base();
    assert!(h.relative_energy_residual() < 1e-8, "free: energy {h:?}");
}

#[test]
fn free_vibration_conserves_momentum_on_a_free_base() {
    let h = free_vibration_on_a_free_base();
    assert!(
        h.relative_momentum_drift().unwrap() < 1e-9,
        "momentum {h:?}"
    );
}

/// The naive command of a 28 s motion on a free base (then 5 s at rest), simulated once.
fn naive_on_a_free_base() -> &'static Health {
    static HEALTH: OnceLock<Health> = OnceLock::new();
    HEALTH.get_or_init(|| {
        let model = case_study();
        let period = 1.0 / 400.0;
        let command = Sampled::new(
            "naive",
            period,
            Smooth::case_study(28.0, period, gear_ratios(&model)).samples(),
            Hold::Zoh,
        )
        .unwrap();
        run(
            &model,
            Command::MotorPosition(&command),
            &at_rest(&model, &Q_A),
            &settings(BaseMode::Free, 28.0, 5.0),
        )
        .health
    })
}

#[test]
fn free_base_momentum_stays_constant_under_the_naive_command() {
    let health = naive_on_a_free_base();
    let drift = health.relative_momentum_drift().unwrap();
    assert!(
        drift <= 1e-9,
        "relative momentum drift {drift:e} ({health:?})"
    );
    // the base really moved: the arm's motion gave it a sizeable momentum
    assert!(health.momentum_scale.unwrap()[0] > 10.0);
}

#[test]
fn free_base_energy_balances_under_the_naive_command() {
    let health = naive_on_a_free_base();
    assert!(health.relative_energy_residual() < 1e-9, "{health:?}");
}

#[test]
fn energy_balance_holds_with_link_damping() {
    let model = with_drives(&case_study(), |d| d.link_damping = 0.5);
    let period = 1.0 / 400.0;
    let smooth = Smooth::case_study(6.0, period, gear_ratios(&model));
    let command = Sampled::new("naive", period, smooth.samples(), Hold::Zoh).unwrap();
    let position = run(
        &model,
        Command::MotorPosition(&command),
        &at_rest(&model, &Q_A),
        &settings(BaseMode::Free, 6.0, 2.0),
    );
    assert!(
        position.health.relative_energy_residual() < 1e-8,
        "{:?}",
        position.health
    );
}

/// A free-base torque-drive run without dampers (with b_m > 0 the motor's 20 µs transients
/// after each torque step make the dissipation integral a coarse figure: see `Health`),
/// simulated once.
fn undamped_torque_drive() -> &'static Health {
    static HEALTH: OnceLock<Health> = OnceLock::new();
    HEALTH.get_or_init(|| {
        let period = 1.0 / 400.0;
        let undamped = with_drives(&case_study(), |d| d.motor_damping = 0.0);
        let torque = Sampled::new(
            "torque",
            period,
            DMatrix::from_fn(7, 800, |i, k| 0.2 * ((k as f64) * 0.01 + i as f64).sin()),
            Hold::Zoh,
        )
        .unwrap();
        run(
            &undamped,
            Command::MotorTorque(&torque),
            &at_rest(&undamped, &Q_A),
            &settings(BaseMode::Free, 2.0, 1.0),
        )
        .health
    })
}

#[test]
fn energy_balance_holds_in_the_torque_drive() {
    let health = undamped_torque_drive();
    assert!(health.relative_energy_residual() < 1e-8, "{health:?}");
}

#[test]
fn momentum_is_conserved_in_the_torque_drive() {
    let health = undamped_torque_drive();
    assert!(
        health.relative_momentum_drift().unwrap() < 1e-8,
        "{health:?}"
    );
}

#[test]
fn random_trees_conserve_momentum_and_balance_energy() {
    let mut rng = StdRng::seed_from_u64(2024);
    for case in 0..stress_cases(3) {
        let model = random_model(&mut rng);
        let n = model.dof();
        let period = 0.01;
        let q0 = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
        // q_m = N (q0 + a sin ωt) per joint, a ≤ 0.3 rad, ω ≤ 4 rad/s, held per 10 ms
        let waves: Vec<(f64, f64)> = (0..n)
            .map(|_| (rng.random_range(-0.3..0.3), rng.random_range(0.5..4.0)))
            .collect();
        let samples = DMatrix::from_fn(n, 101, |i, k| {
            let (a, w) = waves[i];
            model.drives()[i].gear_ratio * (q0[i] + a * (w * k as f64 * period).sin())
        });
        let command = Sampled::new("random", period, samples, Hold::Zoh).unwrap();
        let initial = State::at_rest(q0.clone(), q0.component_mul(&gear_ratios(&model)));
        let run = run(
            &model,
            Command::MotorPosition(&command),
            &initial,
            &settings(BaseMode::Free, 1.0, 1.0),
        );
        let h = &run.health;
        assert!(
            h.relative_momentum_drift().unwrap() < 1e-9,
            "case {case}: {h:?}"
        );
        assert!(h.relative_energy_residual() < 1e-9, "case {case}: {h:?}");
    }
}
