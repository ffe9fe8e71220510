//! Free-floating motion conserves momentum (and, without joint torques, energy): integrate the
//! base pose, base twist and joints by RK4 under `free_forward_dynamics` and watch the system
//! momentum in the inertial frame.
//!
//! Base kinematics with the base twist in body components: Ṙ_IB = R_IB ω̃_B, ṗ_IB = R_IB v_B,
//! and V̇_B = α_B as returned. The momentum in the inertial frame I is h_I = ᴵX_B* h_B.

mod common;

use common::*;
use flextraj_dynamics::algorithms::{crba, free_forward_dynamics, kinetic_energy, momentum};
use flextraj_dynamics::spatial::skew;
use flextraj_dynamics::{Model, Motion, Transform, Workspace};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use rand::Rng;

#[derive(Clone)]
struct State {
    r: Matrix3<f64>,
    p: Vector3<f64>,
    v: Motion,
    q: Vec<f64>,
    qd: Vec<f64>,
}

struct Rate {
    r: Matrix3<f64>,
    p: Vector3<f64>,
    v: Motion,
    q: Vec<f64>,
    qd: Vec<f64>,
}

fn rate(model: &Model, ws: &mut Workspace, s: &State, tau: &[f64]) -> Rate {
    let (alpha, qdd) = free_forward_dynamics(model, ws, &s.q, &s.qd, tau, &s.v).unwrap();
    Rate {
        r: s.r * skew(&s.v.angular),
        p: s.r * s.v.linear,
        v: alpha,
        q: s.qd.clone(),
        qd: qdd.as_slice().to_vec(),
    }
}

fn step(s: &State, k: &Rate, h: f64) -> State {
    State {
        r: s.r + k.r * h,
        p: s.p + k.p * h,
        v: s.v + k.v * h,
        q: s.q.iter().zip(&k.q).map(|(a, b)| a + b * h).collect(),
        qd: s.qd.iter().zip(&k.qd).map(|(a, b)| a + b * h).collect(),
    }
}

fn rk4(model: &Model, ws: &mut Workspace, s: &State, tau: &[f64], h: f64) -> State {
    let k1 = rate(model, ws, s, tau);
    let k2 = rate(model, ws, &step(s, &k1, h / 2.0), tau);
    let k3 = rate(model, ws, &step(s, &k2, h / 2.0), tau);
    let k4 = rate(model, ws, &step(s, &k3, h), tau);
    let mut out = s.clone();
    let combine = |a: f64, b: f64, c: f64, d: f64| (a + 2.0 * b + 2.0 * c + d) / 6.0;
    out.r += (k1.r + k2.r * 2.0 + k3.r * 2.0 + k4.r) * (h / 6.0);
    out.p += (k1.p + k2.p * 2.0 + k3.p * 2.0 + k4.p) * (h / 6.0);
    out.v += (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * (h / 6.0);
    for i in 0..s.q.len() {
        out.q[i] += h * combine(k1.q[i], k2.q[i], k3.q[i], k4.q[i]);
        out.qd[i] += h * combine(k1.qd[i], k2.qd[i], k3.qd[i], k4.qd[i]);
    }
    out
}

fn inertial_momentum(model: &Model, ws: &mut Workspace, s: &State) -> Vector6<f64> {
    let h_b = momentum(model, ws, &s.q, &s.qd, &s.v).unwrap();
    // RK4 keeps R_IB orthonormal to the integration error; use it as integrated.
    let x_i_b = Transform::new(Rotation3::from_matrix_unchecked(s.r), s.p);
    x_i_b.apply_force(&h_b).to_vector()
}

/// Integrates for `duration` seconds with joint torques τ_i = a_i sin(w_i t) and returns the
/// largest relative drift of the inertial momentum and of the kinetic energy (the latter only
/// meaningful when the torques are zero).
fn drift(model: &Model, s0: State, amplitude: &[f64], duration: f64, h: f64) -> (f64, f64) {
    let mut ws = Workspace::new(model);
    let h0 = inertial_momentum(model, &mut ws, &s0);
    let e0 = kinetic_energy(model, &mut ws, &s0.q, &s0.qd, &s0.v).unwrap();
    let mut s = s0;
    let (mut dh, mut de) = (0.0f64, 0.0f64);
    let steps = (duration / h).round() as usize;
    for k in 0..steps {
        // Torques held over each step (the RK4 stages see the same value).
        let t = k as f64 * h;
        let tau: Vec<f64> = amplitude
            .iter()
            .enumerate()
            .map(|(i, a)| a * (1.3 * t + i as f64).sin())
            .collect();
        s = rk4(model, &mut ws, &s, &tau, h);
        dh = dh.max((inertial_momentum(model, &mut ws, &s) - h0).amax() / h0.amax());
        de = de.max((kinetic_energy(model, &mut ws, &s.q, &s.qd, &s.v).unwrap() - e0).abs() / e0);
    }
    (dh, de)
}

#[test]
fn case_study_conserves_momentum() {
    let model = case_study();
    let s0 = State {
        r: Matrix3::identity(),
        p: Vector3::zeros(),
        v: Motion::new(
            Vector3::new(0.002, -0.001, 0.003),
            Vector3::new(0.01, 0.0, -0.02),
        ),
        q: Q_A.to_vec(),
        qd: vec![0.05, -0.03, 0.04, 0.02, -0.05, 0.03, 0.06],
    };
    // The arm's self-motion has an inertia of only ~0.07 kg·m² (against ~5·10⁴ for the
    // payload directions): small torques already move it at rad/s.
    let (dh, _) = drift(&model, s0.clone(), &[0.02; 7], 2.0, 1e-3);
    println!("case study, torques on: momentum drift {dh:.2e}");
    assert!(dh < 1e-11, "momentum drift {dh}");
    let (dh, de) = drift(&model, s0, &[0.0; 7], 2.0, 1e-3);
    println!("case study, torques off: momentum drift {dh:.2e}, energy drift {de:.2e}");
    assert!(dh < 1e-11 && de < 1e-11, "momentum {dh}, energy {de}");
}

/// One random tree per ten stress cases (`FLEXTRAJ_STRESS_CASES`, default 40).
#[test]
fn random_trees_conserve_momentum() {
    for case in 0..stress_cases(40).div_ceil(10) as u64 {
        let mut rng = rng(5000 + case);
        let n = rng.random_range(1..=6);
        let model = with_gravity(&random_model(&mut rng, n), Vector3::zeros());
        let s0 = State {
            r: *random_rotation(&mut rng).matrix(),
            p: random_vector(&mut rng, 1.0),
            v: random_twist(&mut rng, 0.3),
            q: random_joint_vector(&mut rng, n, 2.0),
            qd: random_joint_vector(&mut rng, n, 0.5),
        };
        // Torques scaled by the mass matrix, for joint accelerations of order 0.5 rad/s².
        let m0 = crba(&model, &mut Workspace::new(&model), &s0.q)
            .unwrap()
            .clone();
        let amplitude = m0 * col(&random_joint_vector(&mut rng, n, 0.5));
        let (dh, _) = drift(&model, s0.clone(), amplitude.as_slice(), 1.0, 1e-3);
        if dh > 1e-10 {
            // A fast case: what drift there is must be RK4's, falling as h⁴ (16× per halving).
            let (dh_half, _) = drift(&model, s0.clone(), amplitude.as_slice(), 1.0, 5e-4);
            assert!(
                dh_half < dh / 8.0,
                "case {case}: momentum drift {dh}, with h/2 {dh_half}"
            );
        }
        let (dh, de) = drift(&model, s0, &vec![0.0; n], 1.0, 1e-3);
        assert!(
            dh < 1e-10 && de < 1e-10,
            "case {case}: momentum {dh}, energy {de}"
        );
    }
}
