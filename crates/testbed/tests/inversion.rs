//! Model inversion through the exact ZOH simulation of the same model: the inverted command
//! must make the link follow q_d, and the sampling rule must behave as the module docs derive
//! (start of interval: O(h) error, midpoint: O(h²), midpoint corrected: O(h⁴)).

use flextraj_profile::Limits;
use flextraj_testbed::{
    inverse_command_into, naive_command_into, BoundedSnapMove, CommandGrid, HoldSample, Reference,
    SecondOrder,
};

fn max_tracking_error(
    plant: &SecondOrder,
    reference: &impl Reference,
    rate: f64,
    hold: HoldSample,
) -> f64 {
    let samples = (30.0 * rate) as usize;
    let grid = CommandGrid {
        rate_hz: rate,
        samples,
        hold,
    };
    let mut u = Vec::new();
    inverse_command_into(plant, reference, &grid, &mut u).unwrap();
    let mut q = Vec::new();
    plant
        .discretise(1.0 / rate)
        .unwrap()
        .simulate_into(0.0, &u, &mut q);
    q.iter()
        .enumerate()
        .map(|(k, qk)| (qk - reference.eval(k as f64 / rate)[0]).abs())
        .fold(0.0, f64::max)
}

/// The 9th-order rest-to-rest polynomial move: its first four derivatives vanish at both ends,
/// so the convergence orders are not limited by kinks in the command.
fn polynomial_move(t_end: f64, d: f64) -> impl Fn(f64) -> [f64; 5] {
    // p(x) = 126x⁵ − 420x⁶ + 540x⁷ − 315x⁸ + 70x⁹ on [0, 1].
    const C: [f64; 10] = [0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0];
    move |t: f64| {
        let x = (t / t_end).clamp(0.0, 1.0);
        let mut out = [0.0; 5];
        for (order, o) in out.iter_mut().enumerate() {
            let mut v = 0.0;
            for (i, c) in C.iter().enumerate().skip(order) {
                let falling: f64 = (0..order).map(|m| (i - m) as f64).product();
                v += c * falling * x.powi((i - order) as i32);
            }
            *o = d * v / t_end.powi(order as i32);
        }
        if t >= t_end {
            out[1..].iter_mut().for_each(|v| *v = 0.0);
        }
        out
    }
}

#[test]
fn sampling_rules_converge_at_their_derived_orders() {
    let plant = SecondOrder::paper();
    let reference = polynomial_move(10.0, 1.0);
    let order = |hold| {
        let coarse = max_tracking_error(&plant, &reference, 10.0, hold);
        let fine = max_tracking_error(&plant, &reference, 20.0, hold);
        (coarse / fine).log2()
    };
    let start = order(HoldSample::Start);
    let mid = order(HoldSample::Midpoint);
    let corrected = order(HoldSample::MidpointCorrected);
    assert!((start - 1.0).abs() < 0.2, "start: order {start}");
    assert!((mid - 2.0).abs() < 0.2, "midpoint: order {mid}");
    assert!(corrected > 3.7, "midpoint corrected: order {corrected}");
}

#[test]
fn inverted_bounded_snap_move_is_tracked_at_20_hz() {
    let plant = SecondOrder::paper();
    let shape = Limits::new(0.04, 0.05, 0.02, 0.3).unwrap();
    let reference = BoundedSnapMove::with_duration(shape, 10.0, 0.0, 1.0).unwrap();
    let err = max_tracking_error(&plant, &reference, 20.0, HoldSample::MidpointCorrected);
    assert!(err < 2e-4, "max error {err} rad");
    let start = max_tracking_error(&plant, &reference, 20.0, HoldSample::Start);
    assert!(
        start > 10.0 * err,
        "start-of-interval {start} vs corrected {err}"
    );
}

#[test]
fn a_plant_with_a_zero_is_inverted_through_its_filter() {
    // b1 = 0.2 puts the zero at −ω²/b1 = −1.24 rad/s: the eq. 8 low-pass filter matters.
    let plant = SecondOrder::with_zero(SecondOrder::paper().natural_frequency(), 0.2, 0.2).unwrap();
    let reference = polynomial_move(10.0, 1.0);
    let err = max_tracking_error(&plant, &reference, 20.0, HoldSample::MidpointCorrected);
    assert!(err < 1e-4, "max error {err} rad");
    // Ignoring the zero (inverting the no-zero model) must be visibly worse.
    let no_zero = SecondOrder::new(plant.natural_frequency(), 0.2).unwrap();
    let grid = CommandGrid {
        rate_hz: 20.0,
        samples: 600,
        hold: HoldSample::MidpointCorrected,
    };
    let mut u = Vec::new();
    inverse_command_into(&no_zero, &reference, &grid, &mut u).unwrap();
    let mut q = Vec::new();
    plant
        .discretise(0.05)
        .unwrap()
        .simulate_into(0.0, &u, &mut q);
    let wrong = q
        .iter()
        .enumerate()
        .map(|(k, qk)| (qk - reference(k as f64 * 0.05)[0]).abs())
        .fold(0.0, f64::max);
    assert!(wrong > 100.0 * err, "{wrong} vs {err}");
}

#[test]
fn naive_command_is_the_desired_trajectory_and_inverse_adds_the_dynamics() {
    let plant = SecondOrder::paper();
    let reference = polynomial_move(10.0, 1.0);
    let grid = CommandGrid {
        rate_hz: 20.0,
        samples: 300,
        hold: HoldSample::Midpoint,
    };
    let (mut naive, mut inverse) = (Vec::new(), Vec::new());
    naive_command_into(&reference, &grid, &mut naive).unwrap();
    inverse_command_into(&plant, &reference, &grid, &mut inverse).unwrap();
    let c = plant.coefficients(0.0695);
    for k in 0..300 {
        let r = reference((k as f64 + 0.5) * 0.05);
        assert_eq!(naive[k], r[0]);
        // The paper's form: q_m = (a2 q̈ + a1 q̇ + b0 q)/b0.
        let expected = (c.a2 * r[2] + c.a1 * r[1] + c.b0 * r[0]) / c.b0;
        assert!((inverse[k] - expected).abs() < 1e-12);
    }
}
