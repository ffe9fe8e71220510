//! The motor torque in continuous and discrete time: along an exact inversion the continuous
//! torque reflects the rigid torque; the discrete motor model (eq. 14) against the matrix
//! exponential in closed form; the discrete torque against the continuous one to the order of
//! the link hold (and the heavy rotor's ringing, removed by pinning the start); the paper's
//! matrix form (eqs. 17–18) against the O(n) recursion; and the sampling zero that sets how a
//! disturbance decays.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES=10000 cargo test --test motor_torque` runs many more;
//! `cargo test --test motor_torque -- --nocapture` prints the measured orders.

mod common;

use approx::assert_relative_eq;
use common::models::{heavy_rotor, shoulder};
use common::motor::{run_inversion, H};
use common::signals::Smoothstep;
use common::stress_cases;
use flextraj::dynamics::Drive;
use flextraj::motor::{
    motor_torque, Demand, DiscreteMotor, DiscreteTorque, ElasticInversion, LinkHold, MotorJet,
};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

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
/// `tests/motor_hold_instants.rs` (J = 50 kg·m², b_l = 0), q_m in closed form.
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

/// The 0.5 rad, 4 s smoothstep of the reference joint.
fn desired() -> Smoothstep {
    Smoothstep {
        delta: 0.5,
        duration: 4.0,
    }
}

/// The midpoint error at 800 Hz and its ratios over the halvings 200 → 400 → 800 Hz.
fn orders(r: &Reference, hold: LinkHold, pinned: bool) -> (f64, [f64; 2]) {
    let e: Vec<f64> = [1.0 / 200.0, 1.0 / 400.0, 1.0 / 800.0]
        .iter()
        .map(|&h| r.midpoint_error(h, hold, pinned))
        .collect();
    (e[2], [e[0] / e[1], e[1] / e[2]])
}

/// The case-study motor on the reference joint.
fn stiff() -> Reference {
    Reference {
        desired: desired(),
        j: 50.0,
        drive: shoulder(0.0),
    }
}

/// The inertia-dominated motor on the reference joint.
fn heavy() -> Reference {
    Reference {
        desired: desired(),
        j: 50.0,
        drive: heavy_rotor(),
    }
}

#[test]
fn discrete_torque_with_the_held_link_state_agrees_to_first_order() {
    // The case-study motor: τ_k is the continuous torque at mid-interval to O(h) with the
    // paper's held link state.
    let (zero_err, zero_ratio) = orders(&stiff(), LinkHold::Zero, false);
    println!("case-study motor: zero hold {zero_err:.2e} {zero_ratio:.2?} (800 Hz)");
    for r in zero_ratio {
        assert!((1.8..2.2).contains(&r));
    }
}

#[test]
fn discrete_torque_with_the_interpolated_link_state_agrees_to_second_order() {
    // The case-study motor: τ_k is the continuous torque at mid-interval to O(h²) with the
    // linearly interpolated link state.
    let stiff = stiff();
    let peak = (0..1600)
        .map(|k| stiff.torque(k as f64 * H).abs())
        .fold(0.0, f64::max);
    let (lin_err, lin_ratio) = orders(&stiff, LinkHold::Linear, false);
    println!("case-study motor, peak |τ_m| {peak:.2} N·m: linear hold {lin_err:.2e} {lin_ratio:.2?} (800 Hz)");
    for r in lin_ratio {
        assert!((3.5..4.6).contains(&r));
    }
    assert!(lin_err < 1e-6 * peak);
}

#[test]
fn a_heavy_rotor_started_from_the_sampled_rate_rings_at_first_order() {
    // The inertia-dominated motor rings when started from the sampled rate (an alternating
    // O(h) ripple that its sampling zero, −0.9999, barely damps).
    let heavy = heavy();
    let (ring_err, ring_ratio) = orders(&heavy, LinkHold::Linear, false);
    println!("heavy rotor: unpinned {ring_err:.2e} {ring_ratio:.2?} (800 Hz)");
    for r in ring_ratio {
        assert!((1.6..2.4).contains(&r));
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

#[test]
fn a_pinned_heavy_rotor_agrees_to_second_order() {
    let (pin_err, pin_ratio) = orders(&heavy(), LinkHold::Linear, true);
    println!("heavy rotor: pinned {pin_err:.2e} {pin_ratio:.2?} (800 Hz)");
    for r in pin_ratio {
        assert!((3.5..4.6).contains(&r));
    }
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
