//! The exact inversion of eq. 8 (the first-order filter K q_m + b_l q̇_m = N v) against closed
//! forms: exact at every sample for polynomial demands, sixth-order convergence on a sinusoid,
//! the spring law at every sample, the hold values within an interval, and the settling after
//! the motion.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES=10000 cargo test --test motor_inversion` runs many more.

mod common;

use approx::assert_relative_eq;
use common::models::shoulder;
use common::motor::{bump_demand, filtered_polynomial, run_inversion, H};
use common::signals::Poly;
use common::stress_cases;
use flextraj::dynamics::Drive;
use flextraj::motor::{ElasticInversion, HoldInstant, MotorJet};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[test]
fn filter_is_exact_for_polynomial_demands() {
    // A quintic demand is interpolated exactly, so the filtered motor is exact at every sample,
    // for time constants from far above to far below the period.
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..stress_cases(10) {
        let v = Poly(
            (0..6)
                .map(|k| rng.random_range(-1.0..1.0) * 100.0 / (k as f64 + 1.0))
                .collect(),
        );
        for t_over_h in [20.0, 3.0, 1.0, 0.2, 1e-2] {
            let mut drive = shoulder(0.0);
            drive.link_damping = t_over_h * H * drive.stiffness;
            let inv = ElasticInversion::new(0, &drive, H).unwrap();
            assert_relative_eq!(inv.time_constant(), t_over_h * H, max_relative = 1e-14);
            let g = drive.gear_ratio / drive.stiffness;
            let u = Poly(v.0.iter().map(|c| g * c).collect());
            let steps = 400;
            let motor = run_inversion(&inv, |t| v.jet(t), steps);
            for (k, m) in motor.iter().enumerate().step_by(7) {
                let exact = filtered_polynomial(&u, inv.time_constant(), k as f64 * H);
                for r in 0..3 {
                    // Derivative r depends on the interpolant's coefficients over h^r, which
                    // carry the rounding of the sampled demand (≈ 1e-16 |u|) times weights of
                    // order 10–100: a floor of about 1e-14 |u| / h^r.
                    let floor = 1e-14 * exact[0].abs().max(1.0) / H.powi(r as i32);
                    assert!(
                        (m[r] - exact[r]).abs() < 1e-11 * (1.0 + exact[r].abs()) + floor,
                        "T/h = {t_over_h}, k = {k}, order {r}: {} vs {}",
                        m[r],
                        exact[r]
                    );
                }
            }
        }
    }
}

#[test]
fn filter_converges_at_sixth_order_on_a_sinusoid() {
    // u = sin ωt through 1/(1 + T s) from y(0) = 0:
    // y = (sin ωt − ωT cos ωt)/(1 + ω²T²) + ωT e^{−t/T}/(1 + ω²T²).
    let (omega, t_c) = (40.0f64, 0.01f64);
    let exact = |t: f64| {
        let d = 1.0 + (omega * t_c).powi(2);
        ((omega * t).sin() - omega * t_c * (omega * t).cos() + omega * t_c * (-t / t_c).exp()) / d
    };
    let mut errors = Vec::new();
    for h in [8e-3, 4e-3, 2e-3] {
        let drive = Drive {
            stiffness: 1.0,
            link_damping: t_c,
            gear_ratio: 1.0,
            motor_inertia: 0.0,
            motor_damping: 0.0,
        };
        let inv = ElasticInversion::new(0, &drive, h).unwrap();
        let steps = (0.5 / h).round() as usize;
        let demand = |t: f64| {
            let (s, c) = (omega * t).sin_cos();
            [s, omega * c, -omega * omega * s]
        };
        let motor = run_inversion(&inv, demand, steps);
        let err = motor
            .iter()
            .enumerate()
            .map(|(k, m)| (m[0] - exact(k as f64 * h)).abs())
            .fold(0.0, f64::max);
        errors.push(err);
    }
    // Local error O(h⁷) per step over 1/h steps: O(h⁶) globally, a factor 64 per halving.
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((45.0..90.0).contains(&ratio), "errors {errors:?}");
    }
    assert!(errors[2] < 1e-11, "errors {errors:?}");
}

#[test]
fn filter_satisfies_the_spring_law_at_every_sample() {
    // K q_m + b_l q̇_m = N v at the samples, where the interpolant equals the demand.
    for b_l in [0.0, 0.5, 20.0, 2000.0] {
        let drive = shoulder(b_l);
        let motor = run_inversion(
            &ElasticInversion::new(0, &drive, H).unwrap(),
            bump_demand,
            2000,
        );
        for (k, m) in motor.iter().enumerate() {
            let d = bump_demand(k as f64 * H);
            let lhs = [
                drive.stiffness * m[0] + b_l * m[1],
                drive.stiffness * m[1] + b_l * m[2],
            ];
            assert_relative_eq!(lhs[0], 20.0 * d[0], max_relative = 1e-12);
            assert!(
                (lhs[1] - 20.0 * d[1]).abs() < 1e-9 * (1.0 + 20.0 * d[1].abs()),
                "b_l {b_l} k {k}"
            );
        }
    }
}

#[test]
fn hold_values_match_closed_forms_within_an_interval() {
    // Quintic demand, so every hold choice can be computed exactly from the closed form.
    let v = Poly(vec![100.0, -30.0, 80.0, -20.0, 5.0, 1.0]);
    for b_l in [0.0, 1.0, 30.0] {
        let drive = shoulder(b_l);
        let inv = ElasticInversion::new(0, &drive, H).unwrap();
        let g = drive.gear_ratio / drive.stiffness;
        let u = Poly(v.0.iter().map(|c| g * c).collect());
        let exact = |t: f64| {
            if b_l == 0.0 {
                u.jet(t)
            } else {
                filtered_polynomial(&u, inv.time_constant(), t)
            }
        };
        let k = 17;
        let (t0, t1) = (k as f64 * H, (k + 1) as f64 * H);
        let motor = run_inversion(&inv, |t| v.jet(t), k + 1);
        let (at, next) = (motor[k], motor[k + 1]);
        let (d0, d1) = (v.jet(t0), v.jet(t1));
        let hold = |i| inv.hold(i, &at, &next, &d0, &d1);
        let mid = exact(t0 + 0.5 * H);
        // Average by Simpson's rule on 200 panels (exact to ~1e-16 for this smooth integrand).
        let panels = 200;
        let average = (0..=panels)
            .map(|i| {
                let w = if i == 0 || i == panels {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * exact(t0 + H * i as f64 / panels as f64)[0]
            })
            .sum::<f64>()
            / (3.0 * panels as f64);
        assert_relative_eq!(hold(HoldInstant::Start), exact(t0)[0], max_relative = 1e-13);
        assert_relative_eq!(hold(HoldInstant::Midpoint), mid[0], max_relative = 1e-13);
        assert_relative_eq!(hold(HoldInstant::Average), average, max_relative = 1e-13);
        assert_relative_eq!(
            hold(HoldInstant::CompensatedMidpoint),
            mid[0] - H * H / 24.0 * mid[2],
            max_relative = 1e-13
        );
    }
}

/// Constant demand after the motion: the damped shoulder's q_m relaxes to N v/K with time
/// constant T. Returns the inversion and q_m after its predicted settling time.
fn settled() -> (ElasticInversion, MotorJet) {
    let drive = shoulder(40.0);
    let inv = ElasticInversion::new(0, &drive, H).unwrap();
    let v_final = 300.0;
    let mut at: MotorJet = [20.0 * 310.0 / 843.0, 0.0, 0.0];
    let settle = inv.settling_time(&at, v_final, 1e-9);
    let steps = (settle / H).ceil() as usize;
    let d = [v_final, 0.0, 0.0];
    for _ in 0..steps {
        at = inv.advance(&at, &d, &d);
    }
    (inv, at)
}

#[test]
fn motor_settles_after_the_motion_as_predicted() {
    let (inv, at) = settled();
    let gap = (at[0] - 20.0 * 300.0 / 843.0).abs();
    assert!(
        gap <= 1e-9 && gap > 0.9e-9 * (-H / inv.time_constant()).exp(),
        "gap {gap}"
    );
}

#[test]
fn an_undamped_motor_needs_no_settling() {
    let (_, at) = settled();
    assert_eq!(
        ElasticInversion::new(0, &shoulder(0.0), H)
            .unwrap()
            .settling_time(&at, 300.0, 1e-9),
        0.0
    );
}
