//! Motor-side fixtures: the exact inversion of eq. 8 run over a demand, its closed form for
//! polynomial demands, and a smooth rest-to-rest demand like the case study's.

use super::signals::Poly;
use flextraj::motor::{Demand, ElasticInversion, MotorJet};

/// The control period of the case study (400 Hz).
pub const H: f64 = 1.0 / 400.0;

/// Runs one joint's inversion over `steps` samples of `demand(t)`; returns the motor jets.
pub fn run_inversion(
    inv: &ElasticInversion,
    demand: impl Fn(f64) -> Demand,
    steps: usize,
) -> Vec<MotorJet> {
    let h = inv.step();
    let mut motor = vec![inv.start(&demand(0.0))];
    for k in 0..steps {
        let (d0, d1) = (demand(k as f64 * h), demand((k + 1) as f64 * h));
        let next = inv.advance(&motor[k], &d0, &d1);
        motor.push(next);
    }
    motor
}

/// The exact first-order filter y + T ẏ = u of a polynomial u from y(0) = u(0): the particular
/// solution y_p = Σ_i (−T)ⁱ u⁽ⁱ⁾ plus the decaying transient, with two derivatives.
pub fn filtered_polynomial(u: &Poly, t_c: f64, t: f64) -> [f64; 3] {
    let degree = u.0.len();
    let particular = |order: usize, t: f64| -> f64 {
        (0..degree)
            .map(|i| (-t_c).powi(i as i32) * u.derivative(i + order).at(t))
            .sum()
    };
    // u(0) − y_p(0), summed without the cancelling u(0) term.
    let transient: f64 = -(1..degree)
        .map(|i| (-t_c).powi(i as i32) * u.derivative(i).at(0.0))
        .sum::<f64>();
    let e = (-t / t_c).exp();
    [
        particular(0, t) + transient * e,
        particular(1, t) - transient * e / t_c,
        particular(2, t) + transient * e / (t_c * t_c),
    ]
}

/// A smooth demand like the case study's: a bounded, rest-to-rest bump over 4 s.
pub fn bump_demand(t: f64) -> Demand {
    let w = std::f64::consts::PI / 4.0;
    if !(0.0..=4.0).contains(&t) {
        return [300.0, 0.0, 0.0];
    }
    let s = (w * t).sin();
    let c = (w * t).cos();
    // v = 300 + 50 sin⁴(wt): rest-to-rest with v̇ = v̈ = 0 at both ends.
    [
        300.0 + 50.0 * s.powi(4),
        200.0 * w * s.powi(3) * c,
        200.0 * w * w * (3.0 * s * s * c * c - s.powi(4)),
    ]
}
