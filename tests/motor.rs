//! Tests of the motor side: the exact inversion of eq. 8 against closed forms, continuity in
//! b_l, the continuous and discrete motor torques, the paper's matrix form against the O(n)
//! recursion, the stability of that recursion, and the choice of hold instant on a single
//! elastic joint simulated exactly.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES=10000 cargo test --test motor` runs many more.

use approx::assert_relative_eq;
use flextraj::dynamics::Drive;
use flextraj::motor::{
    motor_torque, naive_command, validate_drive, Demand, DiscreteMotor, DiscreteTorque,
    ElasticInversion, HoldInstant, LinkHold, MotorError, MotorInversion, MotorJet,
};
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn stress_cases(default: usize) -> usize {
    std::env::var("FLEXTRAJ_STRESS_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The shoulder drive of the case study, with link damping `b_l`.
fn shoulder(b_l: f64) -> Drive {
    Drive {
        stiffness: 843.0,
        link_damping: b_l,
        gear_ratio: 20.0,
        motor_inertia: 0.5 * 10f64.powf(-3.5),
        motor_damping: 8.0,
    }
}

const H: f64 = 1.0 / 400.0;

/// Polynomial p(t) = Σ c_k tᵏ and its derivatives.
#[derive(Clone)]
struct Poly(Vec<f64>);

impl Poly {
    fn derivative(&self, order: usize) -> Poly {
        let mut c = self.0.clone();
        for _ in 0..order {
            c = c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, v)| k as f64 * v)
                .collect();
            if c.is_empty() {
                c.push(0.0);
            }
        }
        Poly(c)
    }
    fn at(&self, t: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, c| acc * t + c)
    }
    fn jet(&self, t: f64) -> [f64; 3] {
        std::array::from_fn(|k| self.derivative(k).at(t))
    }
}

/// Runs one joint's inversion over `steps` samples of `demand(t)`; returns the motor jets.
fn run_inversion(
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
fn filtered_polynomial(u: &Poly, t_c: f64, t: f64) -> [f64; 3] {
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

/// A smooth demand like the case study's: a bounded, rest-to-rest bump over 4 s.
fn bump_demand(t: f64) -> Demand {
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

#[test]
fn filter_is_continuous_in_the_link_damping() {
    let steps = 1800;
    let algebraic = run_inversion(
        &ElasticInversion::new(0, &shoulder(0.0), H).unwrap(),
        bump_demand,
        steps,
    );
    for (k, m) in algebraic.iter().enumerate() {
        let d = bump_demand(k as f64 * H);
        for r in 0..3 {
            assert_relative_eq!(m[r], 20.0 / 843.0 * d[r], max_relative = 1e-14);
        }
    }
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

// ---------------------------------------------------------------------------------------------
// A single elastic joint: rigid link of inertia J on the spring K, driven by the held motor
// ---------------------------------------------------------------------------------------------

/// q_d(t) = Δ s(t/T_f) with the C⁴ smoothstep s(x) = 126x⁵ − 420x⁶ + 540x⁷ − 315x⁸ + 70x⁹.
struct Smoothstep {
    delta: f64,
    duration: f64,
}

impl Smoothstep {
    /// q_d and its derivatives of order 0..=4 at t (constant outside [0, T_f]).
    fn jet(&self, t: f64) -> [f64; 5] {
        let x = (t / self.duration).clamp(0.0, 1.0);
        let s = Poly(vec![
            0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0,
        ]);
        let inside = (0.0..=self.duration).contains(&t);
        std::array::from_fn(|k| {
            if k > 0 && !inside {
                0.0
            } else {
                self.delta * s.derivative(k).at(x) / self.duration.powi(k as i32)
            }
        })
    }
}

/// The link J q̈ = K (q_m/N − q) + b_l (q̇_m/N − q̇) under a piecewise-constant q_m, propagated
/// exactly: within an interval q̇_m = 0 and the augmented state [q, q̇, 1] evolves by a matrix
/// exponential; a step Δc of the command at a sample gives the damper impulse b_l Δc/N.
struct ElasticLink {
    j: f64,
    drive: Drive,
}

impl ElasticLink {
    fn propagator(&self, c: f64, dt: f64) -> Matrix3<f64> {
        let (k, n, b) = (
            self.drive.stiffness,
            self.drive.gear_ratio,
            self.drive.link_damping,
        );
        let m = Matrix3::new(
            0.0,
            1.0,
            0.0,
            -k / self.j,
            -b / self.j,
            k * c / (n * self.j),
            0.0,
            0.0,
            0.0,
        );
        (m * dt).exp()
    }

    /// Link error q − q_d: max during [0, T_f] (checked at `probes` points per interval) and the
    /// max after T_f + 0.5 s over `tail` seconds, for the held commands `held` (from t = 0).
    fn errors(
        &self,
        held: &[f64],
        q0: f64,
        desired: &Smoothstep,
        probes: usize,
        tail: f64,
    ) -> (f64, f64) {
        let mut state = Vector3::new(q0, 0.0, 1.0);
        let mut previous = held[0];
        let (mut during, mut after) = (0.0f64, 0.0f64);
        let steps = held.len() + (tail / H).ceil() as usize;
        for k in 0..steps {
            let c = *held.get(k).unwrap_or(held.last().unwrap());
            state[1] += self.drive.link_damping * (c - previous) / (self.drive.gear_ratio * self.j);
            previous = c;
            let t0 = k as f64 * H;
            for p in 1..=probes {
                let dt = H * p as f64 / probes as f64;
                let q = (self.propagator(c, dt) * state)[0];
                let e = (q - desired.jet(t0 + dt)[0]).abs();
                if t0 + dt <= desired.duration {
                    during = during.max(e);
                } else if t0 + dt >= desired.duration + 0.5 {
                    after = after.max(e);
                }
            }
            state = self.propagator(c, H) * state;
        }
        (during, after)
    }
}

#[test]
fn hold_instants_on_a_single_elastic_joint() {
    let desired = Smoothstep {
        delta: 0.5,
        duration: 4.0,
    };
    let steps = (desired.duration / H).round() as usize + 1;
    let speed_max = (0..steps)
        .map(|k| desired.jet(k as f64 * H)[1].abs())
        .fold(0.0, f64::max);
    for b_l in [0.0, 5.0] {
        let link = ElasticLink {
            j: 50.0,
            drive: shoulder(b_l),
        };
        let drive = link.drive;
        let demand = |t: f64| -> Demand {
            let q = desired.jet(t);
            [
                link.j * q[2] + drive.stiffness * q[0] + b_l * q[1],
                link.j * q[3] + drive.stiffness * q[1] + b_l * q[2],
                link.j * q[4] + drive.stiffness * q[2] + b_l * q[3],
            ]
        };
        let mut errors = Vec::new();
        for instant in [
            HoldInstant::Start,
            HoldInstant::Midpoint,
            HoldInstant::Average,
            HoldInstant::CompensatedMidpoint,
        ] {
            let mut inv = MotorInversion::new(&[drive], H, instant).unwrap();
            let mut motor = [[0.0; 3]];
            let mut held = Vec::with_capacity(steps);
            inv.start(&[demand(0.0)], &mut motor).unwrap();
            for k in 1..steps + 400 {
                let mut h = [0.0];
                inv.advance(&[demand(k as f64 * H)], &mut motor, &mut h)
                    .unwrap();
                held.push(h[0]);
            }
            errors.push(link.errors(&held, 0.0, &desired, 2, 2.0));
        }
        let naive: Vec<f64> = (0..steps + 400)
            .map(|k| naive_command(&drive, &[desired.jet((k as f64 + 0.5) * H)[0], 0.0, 0.0])[0])
            .collect();
        let (naive_during, naive_after) = link.errors(&naive, 0.0, &desired, 2, 2.0);
        println!("b_l = {b_l}: naive {naive_during:.3e} / {naive_after:.3e}");
        for (name, (during, after)) in ["start", "midpoint", "average", "compensated"]
            .iter()
            .zip(&errors)
        {
            println!("b_l = {b_l}: {name:12} during {during:.3e}, after {after:.3e}");
        }
        let [start, mid, avg, comp] = [errors[0].0, errors[1].0, errors[2].0, errors[3].0];
        // Predictions of the module docs: the start lags by h/2, the average doubles the
        // midpoint's droop, the compensated midpoint removes it.
        let lag = 0.5 * H * speed_max;
        assert!(
            (0.8..1.2).contains(&(start / lag)),
            "start error {start} vs (h/2) max|q̇| {lag}"
        );
        assert!(mid < start / 100.0);
        assert!(
            (1.6..2.4).contains(&(avg / mid)),
            "average {avg} vs midpoint {mid}"
        );
        if b_l == 0.0 {
            assert!(comp < mid / 1000.0, "compensated {comp} vs midpoint {mid}");
        } else {
            // With link damping each step of the held command kicks the link through the
            // damper: a ripple of (b_l/J) |q̇_d| h²/16 that no sampling instant removes.
            let ripple = b_l / link.j * speed_max * H * H / 16.0;
            assert!(
                (0.5..2.0).contains(&(comp / ripple)),
                "compensated {comp} vs ripple {ripple}"
            );
            assert!(comp < mid / 3.0);
        }
        assert!(
            naive_during > 30.0 * start,
            "naive {naive_during} vs start {start}"
        );
    }
}
