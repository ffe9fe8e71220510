//! Tests of the motor side: the exact inversion of eq. 8 against closed forms, continuity in
//! b_l, the continuous and discrete motor torques, the paper's matrix form against the O(n)
//! recursion, the stability of that recursion, and the choice of hold instant on a single
//! elastic joint simulated exactly.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES=10000 cargo test --test motor` runs many more;
//! `cargo test --test motor -- --nocapture` prints the measured errors quoted in the docs of
//! `flextraj::motor`.

use approx::assert_relative_eq;
use flextraj::dynamics::Drive;
use flextraj::motor::{
    motor_torque, naive_command, validate_drive, Demand, DiscreteMotor, DiscreteTorque,
    ElasticInversion, HoldInstant, LinkHold, MotorError, MotorInversion, MotorJet,
};
use flextraj::path::{Jet, JointLine, Knots, Path, QuinticSpline};
use flextraj::trajectory::desired;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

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
                assert!(e.is_finite(), "link error {e} at t = {}", t0 + dt);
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
        // No choice excites the link's resonance: after the motion it rests to rounding.
        for (_, after) in &errors {
            assert!(*after < 1e-11, "residual vibration {after}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The discrete-time motor model
// ---------------------------------------------------------------------------------------------

/// An inertia-dominated motor (a h = (b_m/I_m) h ≪ 1 at 400 Hz): sampling zero near −1.
fn heavy_rotor() -> Drive {
    Drive {
        motor_inertia: 1e-2,
        motor_damping: 1e-3,
        ..shoulder(0.0)
    }
}

/// The continuous motor A, B, E of the module docs.
fn continuous_model(d: &Drive) -> (Matrix2<f64>, Vector2<f64>, Matrix2<f64>) {
    let (k, n, i) = (d.stiffness, d.gear_ratio, d.motor_inertia);
    let a = Matrix2::new(
        0.0,
        1.0,
        -k / (n * n * i),
        -(d.motor_damping + d.link_damping / (n * n)) / i,
    );
    let b = Vector2::new(0.0, 1.0 / i);
    let e = Matrix2::new(0.0, 0.0, k / (n * i), d.link_damping / (n * i));
    (a, b, e)
}

#[test]
fn discretisation_matches_closed_forms() {
    for drive in [shoulder(0.0), shoulder(3.0), heavy_rotor()] {
        for h in [H, 0.02] {
            let (a, b, e) = continuous_model(&drive);
            // A_d from the eigenvalues of A, by Cayley–Hamilton.
            let id = Matrix2::identity();
            let (tr, det) = (a.trace(), a.determinant());
            let disc = tr * tr - 4.0 * det;
            let a_d = if disc > 0.0 {
                // Real roots: the fast one directly, the slow one from their product.
                let s2 = 0.5 * (tr - disc.sqrt());
                let s1 = det / s2;
                ((a - id * s2) * (s1 * h).exp() - (a - id * s1) * (s2 * h).exp()) / (s1 - s2)
            } else {
                // α ± iβ: e^{Ah} = e^{αh} (cos βh I + sin βh / β (A − α I)).
                let (alpha, beta) = (0.5 * tr, 0.5 * (-disc).sqrt());
                (id * (beta * h).cos() + (a - id * alpha) * ((beta * h).sin() / beta))
                    * (alpha * h).exp()
            };
            let a_inv = a.try_inverse().unwrap();
            // ∫₀ʰ e^{As} ds, and ∫₀ʰ e^{A(h−s)} (s/h) ds = A⁻²(A_d − I)/h − A⁻¹.
            let int = a_inv * (a_d - id);
            let ramp = a_inv * a_inv * (a_d - id) / h - a_inv;
            let zero = DiscreteMotor::new(0, &drive, h, LinkHold::Zero).unwrap();
            let linear = DiscreteMotor::new(0, &drive, h, LinkHold::Linear).unwrap();
            let close = |x: &Matrix2<f64>, y: &Matrix2<f64>, what: &str| {
                let scale = y.abs().max();
                assert!(
                    (x - y).abs().max() < 1e-9 * scale,
                    "{what}: {x} vs {y}, h {h}, drive {drive:?}"
                );
            };
            close(zero.a_d(), &a_d, "A_d");
            assert!((zero.b_d() - int * b).abs().max() < 1e-9 * (int * b).abs().max());
            close(zero.g_0(), &(int * e), "G_0 (zero hold)");
            assert_eq!(*zero.g_1(), Matrix2::zeros());
            close(linear.g_1(), &(ramp * e), "G_1 (linear hold)");
            close(linear.g_0(), &((int - ramp) * e), "G_0 (linear hold)");
        }
    }
}

/// A smooth motor and link trajectory: the single elastic joint of
/// `hold_instants_on_a_single_elastic_joint` (J = 50 kg·m², b_l = 0), q_m in closed form.
struct Reference {
    desired: Smoothstep,
    j: f64,
    drive: Drive,
}

impl Reference {
    fn motor(&self, t: f64) -> MotorJet {
        let q = self.desired.jet(t);
        // q_m = N v / K with v = J q̈ + K q: q_m = N (q + (J/K) q̈).
        let (n, r) = (self.drive.gear_ratio, self.j / self.drive.stiffness);
        [
            n * (q[0] + r * q[2]),
            n * (q[1] + r * q[3]),
            n * (q[2] + r * q[4]),
        ]
    }
    fn link(&self, t: f64) -> [f64; 2] {
        let q = self.desired.jet(t);
        [q[0], q[1]]
    }
    fn torque(&self, t: f64) -> f64 {
        motor_torque(&self.drive, &self.motor(t), &self.link(t))
    }
    /// The discrete torques over the motion at period h (optionally pinned at the start).
    fn discrete(&self, h: f64, hold: LinkHold, pinned: bool) -> Vec<f64> {
        let mut dt = DiscreteTorque::new(&[self.drive], h, hold).unwrap();
        if pinned {
            dt.start_pinned(
                &[self.motor(0.0)],
                &[self.link(0.0)],
                &[self.torque(0.5 * h)],
            )
            .unwrap();
        } else {
            dt.start(&[self.motor(0.0)], &[self.link(0.0)]).unwrap();
        }
        let steps = (self.desired.duration / h).round() as usize;
        (1..=steps)
            .map(|k| {
                let t = k as f64 * h;
                let mut tau = [0.0];
                dt.advance(&[self.motor(t)], &[self.link(t)], &mut tau)
                    .unwrap();
                tau[0]
            })
            .collect()
    }
    /// Max |τ_k − τ_m(t_k + h/2)| over the motion.
    fn midpoint_error(&self, h: f64, hold: LinkHold, pinned: bool) -> f64 {
        self.discrete(h, hold, pinned)
            .iter()
            .enumerate()
            .map(|(k, tau)| (tau - self.torque((k as f64 + 0.5) * h)).abs())
            .fold(0.0, f64::max)
    }
}

#[test]
fn discrete_torque_agrees_with_the_continuous_one_to_the_order_of_the_hold() {
    let desired = || Smoothstep {
        delta: 0.5,
        duration: 4.0,
    };
    let orders = |r: &Reference, hold, pinned| {
        let e: Vec<f64> = [1.0 / 200.0, 1.0 / 400.0, 1.0 / 800.0]
            .iter()
            .map(|&h| r.midpoint_error(h, hold, pinned))
            .collect();
        (e[2], [e[0] / e[1], e[1] / e[2]])
    };
    // The case-study motor: τ_k is the continuous torque at mid-interval to O(h) with the
    // paper's held link state, to O(h²) with the linearly interpolated one.
    let stiff = Reference {
        desired: desired(),
        j: 50.0,
        drive: shoulder(0.0),
    };
    let peak = (0..1600)
        .map(|k| stiff.torque(k as f64 * H).abs())
        .fold(0.0, f64::max);
    let (zero_err, zero_ratio) = orders(&stiff, LinkHold::Zero, false);
    let (lin_err, lin_ratio) = orders(&stiff, LinkHold::Linear, false);
    println!("case-study motor, peak |τ_m| {peak:.2} N·m: zero hold {zero_err:.2e} {zero_ratio:.2?}, linear hold {lin_err:.2e} {lin_ratio:.2?} (800 Hz)");
    for r in zero_ratio {
        assert!((1.8..2.2).contains(&r));
    }
    for r in lin_ratio {
        assert!((3.5..4.6).contains(&r));
    }
    assert!(lin_err < 1e-6 * peak);
    // The inertia-dominated motor rings when started from the sampled rate (an alternating
    // O(h) ripple that its sampling zero, −0.9999, barely damps); pinned, it is O(h²) again.
    let heavy = Reference {
        desired: desired(),
        j: 50.0,
        drive: heavy_rotor(),
    };
    let (ring_err, ring_ratio) = orders(&heavy, LinkHold::Linear, false);
    let (pin_err, pin_ratio) = orders(&heavy, LinkHold::Linear, true);
    println!("heavy rotor: unpinned {ring_err:.2e} {ring_ratio:.2?}, pinned {pin_err:.2e} {pin_ratio:.2?} (800 Hz)");
    for r in ring_ratio {
        assert!((1.6..2.4).contains(&r));
    }
    for r in pin_ratio {
        assert!((3.5..4.6).contains(&r));
    }
    let taus = heavy.discrete(H, LinkHold::Linear, false);
    let ripple: Vec<f64> = (0..6)
        .map(|k| taus[k] - heavy.torque((k as f64 + 0.5) * H))
        .collect();
    assert!(
        ripple.windows(2).all(|w| w[0] * w[1] < 0.0),
        "alternating ripple {ripple:?}"
    );
}

/// The paper's matrix form (eqs. 17–18) for one joint: H τ̄ = q̄_m − P z̄ − O x_0, with H lower
/// triangular Toeplitz of Markov parameters C A_dⁱ B_d, solved densely.
fn matrix_form(m: &DiscreteMotor, x0: [f64; 2], q_m: &[f64], z: &[[f64; 2]]) -> Vec<f64> {
    let steps = q_m.len() - 1;
    let c_ad_pow = |p: usize| -> nalgebra::RowVector2<f64> {
        let mut r = nalgebra::RowVector2::new(1.0, 0.0);
        for _ in 0..p {
            r *= m.a_d();
        }
        r
    };
    let mut h = DMatrix::<f64>::zeros(steps, steps);
    let mut p = DMatrix::<f64>::zeros(steps, 2 * (steps + 1));
    let mut rhs = DVector::<f64>::zeros(steps);
    for i in 0..steps {
        // Row i: q_m at sample i + 1.
        for k in 0..=i {
            let c = c_ad_pow(i - k);
            h[(i, k)] = (c * m.b_d())[0];
            let (g0, g1) = (c * m.g_0(), c * m.g_1());
            for col in 0..2 {
                p[(i, 2 * k + col)] += g0[col];
                p[(i, 2 * (k + 1) + col)] += g1[col];
            }
        }
        rhs[i] = q_m[i + 1] - (c_ad_pow(i + 1) * Vector2::new(x0[0], x0[1]))[0];
    }
    let z_bar = DVector::from_iterator(2 * (steps + 1), z.iter().flat_map(|s| [s[0], s[1]]));
    let tau = h
        .lu()
        .solve(&(rhs - p * z_bar))
        .expect("H is triangular with a nonzero diagonal");
    tau.iter().copied().collect()
}

#[test]
fn matrix_form_equals_the_recursion() {
    let mut rng = StdRng::seed_from_u64(12);
    for _ in 0..stress_cases(10) {
        let steps = rng.random_range(5..60);
        let drive = if rng.random_bool(0.5) {
            shoulder(rng.random_range(0.0..5.0))
        } else {
            heavy_rotor()
        };
        let hold = if rng.random_bool(0.5) {
            LinkHold::Zero
        } else {
            LinkHold::Linear
        };
        let motor = DiscreteMotor::new(0, &drive, H, hold).unwrap();
        // Arbitrary (not even smooth) samples: the identity is algebraic.
        let q_m: Vec<f64> = (0..=steps).map(|_| rng.random_range(-1.0..1.0)).collect();
        let z: Vec<[f64; 2]> = (0..=steps)
            .map(|_| [rng.random_range(-0.05..0.05), rng.random_range(-1.0..1.0)])
            .collect();
        let x0 = [q_m[0], rng.random_range(-1.0..1.0)];
        let reference = matrix_form(&motor, x0, &q_m, &z);
        let mut recursion = DiscreteTorque::new(&[drive], H, hold).unwrap();
        recursion.start(&[[x0[0], x0[1], 0.0]], &[z[0]]).unwrap();
        let scale = reference.iter().fold(0.0f64, |m, t| m.max(t.abs()));
        let mut x = x0;
        for k in 0..steps {
            let mut tau = [0.0];
            recursion
                .advance(&[[q_m[k + 1], 0.0, 0.0]], &[z[k + 1]], &mut tau)
                .unwrap();
            assert!(
                (tau[0] - reference[k]).abs() < 1e-9 * scale,
                "k {k}: {} vs {}",
                tau[0],
                reference[k]
            );
            // And the forward model under that torque reaches the target.
            x = motor.step(&x, tau[0], &z[k], &z[k + 1]);
            assert!((x[0] - q_m[k + 1]).abs() < 1e-9);
        }
    }
}

#[test]
fn sampling_zero_sets_how_a_disturbance_decays() {
    for (drive, predicted) in [
        // a h ≫ 1: zero ≈ −1/(a h − 1), a = b_m / I_m.
        (
            shoulder(0.0),
            -1.0 / (8.0 / shoulder(0.0).motor_inertia * H - 1.0),
        ),
        // a h ≪ 1: zero ≈ −(1 − a h / 3).
        (heavy_rotor(), -(1.0 - 0.1 * H / 3.0)),
    ] {
        let motor = DiscreteMotor::new(0, &drive, H, LinkHold::Linear).unwrap();
        let zero = motor.sampling_zero();
        assert!(
            (zero - predicted).abs() < 0.02 * predicted.abs(),
            "zero {zero} vs {predicted}"
        );
        // A motor-angle sample off by 1e-6 rad: by linearity the torque deviation is the
        // recursion's response to that bump alone, and after it the deviation decays as zeroᵏ.
        let mut dt = DiscreteTorque::new(&[drive], H, LinkHold::Linear).unwrap();
        dt.start(&[[0.0; 3]], &[[0.0; 2]]).unwrap();
        let deviation: Vec<f64> = (1..12)
            .map(|k| {
                let mut tau = [0.0];
                let q = if k == 3 { 1e-6 } else { 0.0 };
                dt.advance(&[[q, 0.0, 0.0]], &[[0.0; 2]], &mut tau).unwrap();
                tau[0]
            })
            .collect();
        // deviation[2] brings q_m to the bumped sample, deviation[3] back; then the free mode.
        for k in 4..10 {
            assert_relative_eq!(deviation[k + 1] / deviation[k], zero, max_relative = 1e-6);
        }
    }
}

#[test]
fn continuous_torque_reflects_the_rigid_torque_along_an_exact_inversion() {
    // Along q_m from the inversion, (K/N)(q_m/N − q) + (b_l/N)(q̇_m/N − q̇) = τ/N with
    // τ = v − K q − b_l q̇, so τ_m = I_m q̈_m + b_m q̇_m + τ/N.
    let desired = Smoothstep {
        delta: 0.5,
        duration: 4.0,
    };
    for b_l in [0.0, 2.0] {
        let drive = shoulder(b_l);
        let j = 50.0;
        let demand = |t: f64| -> Demand {
            let q = desired.jet(t);
            [
                j * q[2] + 843.0 * q[0] + b_l * q[1],
                j * q[3] + 843.0 * q[1] + b_l * q[2],
                j * q[4] + 843.0 * q[2] + b_l * q[3],
            ]
        };
        let inv = ElasticInversion::new(0, &drive, H).unwrap();
        let motor = run_inversion(&inv, demand, 1600);
        for (k, m) in motor.iter().enumerate().step_by(13) {
            let t = k as f64 * H;
            let q = desired.jet(t);
            let tau = j * q[2];
            let expected = drive.motor_inertia * m[2] + drive.motor_damping * m[1] + tau / 20.0;
            let got = motor_torque(&drive, m, &[q[0], q[1]]);
            assert!(
                (got - expected).abs() < 1e-9 * (1.0 + expected.abs()),
                "{got} vs {expected}"
            );
        }
    }
}

#[test]
fn invalid_input_is_an_error() {
    let bad = Drive {
        stiffness: -3.0,
        ..shoulder(0.0)
    };
    let err = ElasticInversion::new(4, &bad, H).unwrap_err();
    assert_eq!(
        err.to_string(),
        "drive of joint 4: stiffness K = -3 N·m/rad, expected a finite value > 0"
    );
    assert!(matches!(
        validate_drive(
            0,
            &Drive {
                link_damping: f64::NAN,
                ..shoulder(0.0)
            }
        ),
        Err(MotorError::Drive {
            field: "link damping b_l",
            ..
        })
    ));
    assert_eq!(
        ElasticInversion::new(0, &shoulder(0.0), 0.0),
        Err(MotorError::Period { value: 0.0 })
    );
    let massless = Drive {
        motor_inertia: 0.0,
        ..shoulder(0.0)
    };
    assert!(ElasticInversion::new(0, &massless, H).is_ok());
    assert!(DiscreteMotor::new(2, &massless, H, LinkHold::Linear)
        .unwrap_err()
        .to_string()
        .contains("I_m = 0 kg·m², expected > 0"));
    let mut inv = MotorInversion::new(&[shoulder(0.0); 2], H, HoldInstant::Midpoint).unwrap();
    assert_eq!(
        inv.start(&[[0.0; 3]], &mut [[0.0; 3]; 2]),
        Err(MotorError::Length {
            what: "demand",
            got: 1,
            expected: 2
        })
    );
    let mut dt = DiscreteTorque::new(&[shoulder(0.0)], H, LinkHold::Zero).unwrap();
    assert!(dt.start_pinned(&[[0.0; 3]], &[[0.0; 2]], &[]).is_err());
}

#[test]
fn motor_settles_after_the_motion_as_predicted() {
    // Constant demand after the motion: q_m relaxes to N v/K with time constant T.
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
    let gap = (at[0] - 20.0 * v_final / 843.0).abs();
    assert!(
        gap <= 1e-9 && gap > 0.9e-9 * (-H / inv.time_constant()).exp(),
        "gap {gap}"
    );
    assert_eq!(
        ElasticInversion::new(0, &shoulder(0.0), H)
            .unwrap()
            .settling_time(&at, v_final, 1e-9),
        0.0
    );
}

// ---------------------------------------------------------------------------------------------
// No allocation in the hot loops
// ---------------------------------------------------------------------------------------------

/// Counts the allocations made by the current thread (tests run in parallel threads).
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn hot_loops_do_not_allocate() {
    let q_a = [0.0, -0.6, 0.0, 1.2, 0.0, 0.6, 0.0];
    let q_b = [0.7, -0.85, 0.5, 1.45, -0.6, 0.85, 0.9];
    let line = JointLine::new(&q_a, &q_b).unwrap();
    let spline = QuinticSpline::new(
        &[q_a.to_vec(), vec![0.3; 7], q_b.to_vec()],
        Knots::ChordLength,
    )
    .unwrap();
    let drives = [shoulder(0.0), shoulder(2.0), shoulder(0.0)];
    let mut inversion = MotorInversion::new(&drives, H, HoldInstant::CompensatedMidpoint).unwrap();
    let mut discrete = DiscreteTorque::new(&drives, H, LinkHold::Linear).unwrap();
    let (mut scratch, mut q) = (Jet::new(7), Jet::new(7));
    let (mut motor, mut held, mut tau) = ([[0.0; 3]; 3], [0.0; 3], [0.0; 3]);
    let mut sum = 0.0;
    let count = allocations_in(|| {
        inversion.start(&[[1.0, 0.0, 0.0]; 3], &mut motor).unwrap();
        discrete.start(&motor, &[[0.0; 2]; 3]).unwrap();
        for k in 0..1000 {
            let lambda = k as f64 / 1000.0;
            let paths: [&dyn Path; 2] = [&line, &spline];
            for path in paths {
                desired(path, &[lambda, 0.1, 0.01, 0.0, 0.0], &mut scratch, &mut q);
            }
            let demand = [[1.0 + lambda, 0.1, 0.0]; 3];
            inversion.advance(&demand, &mut motor, &mut held).unwrap();
            discrete
                .advance(&motor, &[[lambda, 0.1]; 3], &mut tau)
                .unwrap();
            sum += motor_torque(&drives[0], &motor[0], &[lambda, 0.1])
                + held[1]
                + tau[2]
                + q.order(4)[3];
        }
    });
    assert!(sum.is_finite());
    assert_eq!(count, 0, "allocations in the hot loops");
    // The counter does see allocations.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1.0; 4]))) >= 1);
}
