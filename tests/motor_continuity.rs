//! The exact inversion of eq. 8 as b_l → 0: without link damping it is the algebraic inversion
//! q_m = (N/K) v at every sample, and with b_l > 0 it tends to that one continuously (the gap
//! shrinks linearly with the time constant T = b_l/K), angle, rate and acceleration alike.

mod common;

use approx::assert_relative_eq;
use common::models::shoulder;
use common::motor::{bump_demand, run_inversion, H};
use flextraj::motor::ElasticInversion;

#[test]
fn undamped_filter_is_the_algebraic_inversion() {
    let algebraic = run_inversion(
        &ElasticInversion::new(0, &shoulder(0.0), H).unwrap(),
        bump_demand,
        1800,
    );
    for (k, m) in algebraic.iter().enumerate() {
        let d = bump_demand(k as f64 * H);
        for r in 0..3 {
            assert_relative_eq!(m[r], 20.0 / 843.0 * d[r], max_relative = 1e-14);
        }
    }
}

#[test]
fn filter_is_continuous_in_the_link_damping() {
    let steps = 1800;
    let algebraic = run_inversion(
        &ElasticInversion::new(0, &shoulder(0.0), H).unwrap(),
        bump_demand,
        steps,
    );
    let mut previous = f64::INFINITY;
    for b_l in [1.0, 1e-1, 1e-3, 1e-6, 1e-12] {
        let damped = run_inversion(
            &ElasticInversion::new(0, &shoulder(b_l), H).unwrap(),
            bump_demand,
            steps,
        );
        let t_c = b_l / 843.0;
        // q_m = u − T u̇ + O(T²): the gap shrinks linearly with T.
        let gap = damped
            .iter()
            .zip(&algebraic)
            .map(|(a, b)| (a[0] - b[0]).abs())
            .fold(0.0, f64::max);
        let max_du = algebraic.iter().map(|m| m[1].abs()).fold(0.0, f64::max);
        assert!(gap <= 1.01 * t_c * max_du + 1e-14, "b_l = {b_l}: gap {gap}");
        assert!(gap < previous);
        previous = gap;
        // The rate and acceleration converge too, down to the rounding floor of q̈_m
        // (≈ 1e-14 |u| / h², see `filter_is_exact_for_polynomial_demands`).
        let gap_rates = damped
            .iter()
            .zip(&algebraic)
            .map(|(a, b)| (a[1] - b[1]).abs().max((a[2] - b[2]).abs()))
            .fold(0.0, f64::max);
        let floor = 1e-14 * (20.0 * 350.0 / 843.0) / (H * H);
        assert!(
            gap_rates <= 2e3 * t_c + floor,
            "b_l = {b_l}: rate gap {gap_rates}"
        );
    }
}
