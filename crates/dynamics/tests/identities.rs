//! Identities between independent algorithms, on the case study and on seeded random trees.
//!
//! Each identity is a module with two tests, `case_study` and `random_trees`, so that a failing
//! identity hides none of the others (`cargo test -p flextraj-dynamics --test identities
//! skew` runs one). Every identity sees the same models and states: the case study with 20
//! random states, then with gravity and 5 more states (seed 7); random trees of 1–9 bodies
//! with 2 states each (seeds 1000, 1001, …). Each test prints its worst error and where it
//! occurred.
//!
//! The number of random trees is `FLEXTRAJ_STRESS_CASES` (default 40); run many with
//! `FLEXTRAJ_STRESS_CASES=5000 cargo test -p flextraj-dynamics --release --test identities`.

mod common;

use common::*;
use flextraj_dynamics::algorithms::*;
use flextraj_dynamics::{Model, Motion, Transform, Workspace};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::Rng;

/// Forward dynamics must undo inverse dynamics to 1e-10 relative in the kinetic-energy norm;
/// the relative ∞-norm error is bounded by 1e-10 for the random trees and by 1e-9 for the case
/// study, whose mass matrix has cond(M) between 3e5 and 1e7 (a 2200 kg payload on a 0.35 kg
/// wrist), so rounding τ alone moves q̈ by up to cond(M)·ε ≈ 2e-9 relative in that norm.
const FD_INF_CASE_STUDY: f64 = 1e-9;
/// See [`FD_INF_CASE_STUDY`].
const FD_INF_RANDOM: f64 = 1e-10;
/// Relative error in the kinetic-energy norm of an acceleration from forward dynamics.
const FD_ENERGY: f64 = 1e-10;

/// One random state, drawn in a fixed order (q, q̇, q̈, V_B, τ, body, frame).
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    v_b: Motion,
    /// Joint torques for the free forward dynamics.
    tau_in: Vec<f64>,
    /// Body and frame on it for the Jacobian.
    body: usize,
    frame: Transform,
}

fn draw_state(rng: &mut StdRng, n: usize) -> State {
    State {
        q: random_joint_vector(rng, n, 2.5),
        qd: random_joint_vector(rng, n, 1.5),
        qdd: random_joint_vector(rng, n, 2.0),
        v_b: random_twist(rng, 0.5),
        tau_in: random_joint_vector(rng, n, 5.0),
        body: rng.random_range(0..n),
        frame: random_transform(rng, 0.5),
    }
}

/// A model and its states.
struct Case {
    label: String,
    model: Model,
    states: Vec<State>,
}

fn case(label: String, model: Model, rng: &mut StdRng, states: usize) -> Case {
    let n = model.dof();
    let states = (0..states).map(|_| draw_state(rng, n)).collect();
    Case {
        label,
        model,
        states,
    }
}

/// The case study without gravity (20 states), then with g = 9.81 m/s² down (5 states), so
/// that gravity handling is covered too.
fn case_study_cases() -> Vec<Case> {
    let mut rng = rng(7);
    let plain = case("case study".into(), case_study(), &mut rng, 20);
    let gravity = with_gravity(&case_study(), Vector3::new(0.0, 0.0, -9.81));
    let heavy = case("case study with gravity".into(), gravity, &mut rng, 5);
    vec![plain, heavy]
}

/// `FLEXTRAJ_STRESS_CASES` random trees (default 40), 2 states each.
fn random_tree_cases() -> Vec<Case> {
    (0..stress_cases(40) as u64)
        .map(|c| {
            let mut rng = rng(1000 + c);
            let n = rng.random_range(1..=9);
            let model = random_model(&mut rng, n);
            case(
                format!("random tree {c} (seed {})", 1000 + c),
                model,
                &mut rng,
                2,
            )
        })
        .collect()
}

/// What an identity is evaluated with: the model as drawn (`model_g`, maybe with gravity),
/// the same model without gravity for identities of velocity products alone, a workspace each.
struct Ctx {
    model_g: Model,
    model: Model,
    ws_g: Workspace,
    ws: Workspace,
    n: usize,
}

impl Ctx {
    fn new(model_g: &Model) -> Self {
        let model = with_gravity(model_g, Vector3::zeros());
        Ctx {
            ws_g: Workspace::new(model_g),
            ws: Workspace::new(&model),
            n: model.dof(),
            model_g: model_g.clone(),
            model,
        }
    }

    fn zeros(&self) -> Vec<f64> {
        vec![0.0; self.n]
    }

    /// Fixed-base mass matrix, no gravity.
    fn m(&mut self, q: &[f64]) -> DMatrix<f64> {
        crba(&self.model, &mut self.ws, q).unwrap().clone()
    }

    /// Floating-base mass matrix, no gravity.
    fn full(&mut self, q: &[f64]) -> DMatrix<f64> {
        floating_mass_matrix(&self.model, &mut self.ws, q)
            .unwrap()
            .matrix()
            .clone()
    }
}

/// Calls `f` on every state of every case, with the case's label and the state's index.
fn for_each_state(cases: &[Case], mut f: impl FnMut(&mut Ctx, &State, &str)) {
    for case in cases {
        let mut ctx = Ctx::new(&case.model);
        for (k, s) in case.states.iter().enumerate() {
            f(&mut ctx, s, &format!("{}, state {k}", case.label));
        }
    }
}

/// Evaluates `error` on every state; the worst must be finite and below `tolerance`.
fn check(cases: &[Case], tolerance: f64, what: &str, error: fn(&mut Ctx, &State) -> f64) {
    let mut worst = (-1.0, String::new());
    for_each_state(cases, |ctx, s, label| {
        let e = error(ctx, s);
        assert!(e.is_finite(), "{what}: error {e} on {label}");
        if e > worst.0 {
            worst = (e, label.to_string());
        }
    });
    println!("{what}: worst {:.3e} on {}", worst.0, worst.1);
    assert!(
        worst.0 < tolerance,
        "{what}: {:.3e} on {}, tolerance {tolerance:e}",
        worst.0,
        worst.1
    );
}

/// One module per identity with a test on the case study and one on the random trees, each
/// with its tolerance.
macro_rules! identity_tests {
    ($($name:ident: $case_study:expr, $random_trees:expr;)*) => {$(
        mod $name {
            use super::*;

            #[test]
            fn case_study() {
                let cases = case_study_cases();
                check(&cases, $case_study, stringify!($name), super::$name);
            }

            #[test]
            fn random_trees() {
                let cases = random_tree_cases();
                check(&cases, $random_trees, stringify!($name), super::$name);
            }
        }
    )*};
}

identity_tests! {
    mass_matrix_is_symmetric_positive_definite: 1e-14, 1e-14;
    mass_matrix_columns_are_rnea_of_unit_accelerations: 1e-12, 1e-12;
    floating_mass_matrix_is_symmetric_positive_definite: 1e-13, 1e-13;
    floating_mass_matrix_columns_are_floating_rnea: 1e-12, 1e-12;
    forward_dynamics_undoes_rnea: FD_INF_CASE_STUDY, FD_INF_RANDOM;
    forward_dynamics_undoes_rnea_energy_norm: FD_ENERGY, FD_ENERGY;
    free_forward_dynamics_is_a_cholesky_solve: FD_INF_CASE_STUDY, FD_INF_RANDOM;
    zero_momentum_inverse_then_free_forward_is_identity: FD_INF_CASE_STUDY, FD_INF_RANDOM;
    zero_momentum_inverse_then_free_forward_is_identity_energy_norm: FD_ENERGY, FD_ENERGY;
    zero_momentum_twist_has_zero_momentum: 1e-12, 1e-12;
    kinetic_energy_is_half_nu_m_nu: 1e-12, 1e-12;
    fixed_base_kinetic_energy_is_half_qd_m_qd: 1e-12, 1e-12;
    momentum_is_top_rows_of_m_nu: 1e-12, 1e-12;
    hold_wrench_joint_torques_are_rnea: 1e-13, 1e-13;
    hold_wrench_is_momentum_rate: 1e-7, 1e-7;
    christoffel_product_is_rnea_bias: 1e-7, 1e-7;
    mass_matrix_rate_minus_twice_coriolis_is_skew: 1e-12, 1e-12;
    floating_bias_power_is_kinetic_energy_rate: 1e-7, 1e-7;
    jacobian_times_rates_is_frame_twist: 1e-12, 1e-12;
}

/// Relative asymmetry of a matrix, or infinity if Cholesky fails (not positive definite).
fn asymmetry_unless_indefinite(m: DMatrix<f64>) -> f64 {
    let asym = (&m - m.transpose()).amax() / m.amax();
    if m.cholesky().is_some() {
        asym
    } else {
        f64::INFINITY
    }
}

/// M is symmetric and positive definite.
fn mass_matrix_is_symmetric_positive_definite(c: &mut Ctx, s: &State) -> f64 {
    asymmetry_unless_indefinite(c.m(&s.q))
}

/// Column j of M is RNEA(q, 0, e_j) without gravity.
fn mass_matrix_columns_are_rnea_of_unit_accelerations(c: &mut Ctx, s: &State) -> f64 {
    let m = c.m(&s.q);
    let zeros = c.zeros();
    (0..c.n)
        .map(|j| {
            let tau = rnea(&c.model, &mut c.ws, &s.q, &zeros, &unit(c.n, j)).unwrap();
            rel_err(tau.as_slice(), m.column(j).as_slice(), m.amax())
        })
        .fold(0.0, f64::max)
}

/// The floating mass matrix is symmetric and positive definite.
fn floating_mass_matrix_is_symmetric_positive_definite(c: &mut Ctx, s: &State) -> f64 {
    asymmetry_unless_indefinite(c.full(&s.q))
}

/// Column k of the floating mass matrix is floating RNEA with the k-th unit acceleration of
/// ν = [V_B; q̇], at rest and without gravity.
fn floating_mass_matrix_columns_are_floating_rnea(c: &mut Ctx, s: &State) -> f64 {
    let full = c.full(&s.q);
    let zeros = c.zeros();
    (0..6 + c.n)
        .map(|k| {
            let (alpha, qdd_k) = if k < 6 {
                (motion_unit(k), zeros.clone())
            } else {
                (Motion::zero(), unit(c.n, k - 6))
            };
            let zero = Motion::zero();
            let (f, tau) =
                floating_rnea(&c.model, &mut c.ws, &s.q, &zeros, &qdd_k, &zero, &alpha).unwrap();
            let column = wrench_tau(&f, tau.as_slice());
            rel_err(column.as_slice(), full.column(k).as_slice(), full.amax())
        })
        .fold(0.0, f64::max)
}

/// Errors of a computed acceleration `x` against the exact `x_ref` for mass matrix `m`:
/// relative in the ∞-norm and relative in the kinetic-energy norm ‖x‖_M = √(xᵀ M x).
fn fd_errors(m: &DMatrix<f64>, x: &DVector<f64>, x_ref: &DVector<f64>) -> (f64, f64) {
    let d = x - x_ref;
    let inf = d.amax() / x_ref.amax();
    let energy = (d.dot(&(m * &d)) / x_ref.dot(&(m * x_ref))).sqrt();
    (inf, energy)
}

/// Fixed-base forward dynamics of the torques from RNEA (with gravity) against q̈.
fn fixed_round_trip(c: &mut Ctx, s: &State) -> (f64, f64) {
    let m = c.m(&s.q);
    let tau = rnea(&c.model_g, &mut c.ws_g, &s.q, &s.qd, &s.qdd)
        .unwrap()
        .clone();
    let back = forward_dynamics(&c.model_g, &mut c.ws_g, &s.q, &s.qd, tau.as_slice())
        .unwrap()
        .clone();
    fd_errors(&m, &back, &col(&s.qdd))
}

/// Fixed-base forward dynamics undoes inverse dynamics (with gravity), ∞-norm.
fn forward_dynamics_undoes_rnea(c: &mut Ctx, s: &State) -> f64 {
    fixed_round_trip(c, s).0
}

/// The same in the kinetic-energy norm.
fn forward_dynamics_undoes_rnea_energy_norm(c: &mut Ctx, s: &State) -> f64 {
    fixed_round_trip(c, s).1
}

/// Free-floating forward dynamics agrees with a Cholesky solve of the floating system (with
/// gravity: the bias then carries it).
fn free_forward_dynamics_is_a_cholesky_solve(c: &mut Ctx, s: &State) -> f64 {
    let (model_g, ws_g) = (&c.model_g, &mut c.ws_g);
    let (alpha, qdd_free) =
        free_forward_dynamics(model_g, ws_g, &s.q, &s.qd, &s.tau_in, &s.v_b).unwrap();
    let aba = nu(&alpha, qdd_free.as_slice());
    let full_g = floating_mass_matrix(model_g, ws_g, &s.q)
        .unwrap()
        .matrix()
        .clone();
    let zeros = vec![0.0; c.n];
    let zero = Motion::zero();
    let (bias_f, bias_tau) =
        floating_rnea(model_g, ws_g, &s.q, &s.qd, &zeros, &s.v_b, &zero).unwrap();
    let rhs = wrench_tau(&flextraj_dynamics::Force::zero(), &s.tau_in)
        - wrench_tau(&bias_f, bias_tau.as_slice());
    let chol = full_g.cholesky().unwrap().solve(&rhs);
    rel_err(aba.as_slice(), chol.as_slice(), 1e-300)
}

/// Zero-momentum inverse dynamics, then free forward dynamics from the base twist it returns.
fn zero_momentum_round_trip(c: &mut Ctx, s: &State) -> (f64, f64) {
    let full = c.full(&s.q);
    let (model_g, ws_g) = (&c.model_g, &mut c.ws_g);
    let zm = free_inverse_dynamics_zero_momentum(model_g, ws_g, &s.q, &s.qd, &s.qdd).unwrap();
    let (tau_zm, v_zm, a_zm) = (zm.tau.clone(), zm.base_twist, zm.base_acc);
    let (alpha_back, qdd_back) =
        free_forward_dynamics(model_g, ws_g, &s.q, &s.qd, tau_zm.as_slice(), &v_zm).unwrap();
    let expected = nu(&a_zm, &s.qdd);
    fd_errors(&full, &nu(&alpha_back, qdd_back.as_slice()), &expected)
}

/// Zero-momentum inverse dynamics then free forward dynamics is the identity, ∞-norm.
fn zero_momentum_inverse_then_free_forward_is_identity(c: &mut Ctx, s: &State) -> f64 {
    zero_momentum_round_trip(c, s).0
}

/// The same in the kinetic-energy norm.
fn zero_momentum_inverse_then_free_forward_is_identity_energy_norm(c: &mut Ctx, s: &State) -> f64 {
    zero_momentum_round_trip(c, s).1
}

/// The momentum at the base twist of zero-momentum inverse dynamics is zero (relative to the
/// momentum of the joint motion alone).
fn zero_momentum_twist_has_zero_momentum(c: &mut Ctx, s: &State) -> f64 {
    let zm =
        free_inverse_dynamics_zero_momentum(&c.model_g, &mut c.ws_g, &s.q, &s.qd, &s.qdd).unwrap();
    let v_zm = zm.base_twist;
    let h_joints = momentum(&c.model, &mut c.ws, &s.q, &s.qd, &Motion::zero()).unwrap();
    let h_zm = momentum(&c.model, &mut c.ws, &s.q, &s.qd, &v_zm).unwrap();
    h_zm.to_vector().amax() / h_joints.to_vector().amax()
}

/// ½ νᵀ M ν is the sum of the bodies' kinetic energies.
fn kinetic_energy_is_half_nu_m_nu(c: &mut Ctx, s: &State) -> f64 {
    let full = c.full(&s.q);
    let x = nu(&s.v_b, &s.qd);
    let ke = kinetic_energy(&c.model, &mut c.ws, &s.q, &s.qd, &s.v_b).unwrap();
    let ke_matrix = 0.5 * x.dot(&(&full * &x));
    (ke - ke_matrix).abs() / ke_matrix
}

/// With the base still, ½ q̇ᵀ M q̇ is the sum of the bodies' kinetic energies.
fn fixed_base_kinetic_energy_is_half_qd_m_qd(c: &mut Ctx, s: &State) -> f64 {
    let m = c.m(&s.q);
    let ke_fixed = kinetic_energy(&c.model, &mut c.ws, &s.q, &s.qd, &Motion::zero()).unwrap();
    let qdv = col(&s.qd);
    (ke_fixed - 0.5 * qdv.dot(&(&m * &qdv))).abs() / ke_fixed
}

/// The top six rows of M ν are the system momentum.
fn momentum_is_top_rows_of_m_nu(c: &mut Ctx, s: &State) -> f64 {
    let full = c.full(&s.q);
    let x = nu(&s.v_b, &s.qd);
    let h = momentum(&c.model, &mut c.ws, &s.q, &s.qd, &s.v_b).unwrap();
    let top = (&full * &x).rows(0, 6).clone_owned();
    rel_err(h.to_vector().as_slice(), top.as_slice(), 1e-300)
}

/// The joint torques left by the hold wrench are those of fixed-base RNEA.
fn hold_wrench_joint_torques_are_rnea(c: &mut Ctx, s: &State) -> f64 {
    hold_wrench(&c.model, &mut c.ws, &s.q, &s.qd, &s.qdd).unwrap();
    let tau_hold = c.ws.tau().clone();
    let tau_fixed = rnea(&c.model, &mut c.ws, &s.q, &s.qd, &s.qdd)
        .unwrap()
        .clone();
    rel_err(tau_hold.as_slice(), tau_fixed.as_slice(), 1e-300)
}

/// The hold wrench is the rate of change of the system momentum (base still, B inertial), by
/// central differences along q(t) = q + q̇ t + q̈ t²/2.
fn hold_wrench_is_momentum_rate(c: &mut Ctx, s: &State) -> f64 {
    let (model, ws, n) = (&c.model, &mut c.ws, c.n);
    let f_hold = hold_wrench(model, ws, &s.q, &s.qd, &s.qdd).unwrap();
    let dt = 1e-5;
    let mut h_at = |t: f64| {
        let qt: Vec<f64> = (0..n)
            .map(|i| s.q[i] + s.qd[i] * t + 0.5 * s.qdd[i] * t * t)
            .collect();
        let qdt: Vec<f64> = (0..n).map(|i| s.qd[i] + s.qdd[i] * t).collect();
        momentum(model, ws, &qt, &qdt, &Motion::zero())
            .unwrap()
            .to_vector()
    };
    let h_rate: Vector6<f64> = (h_at(dt) - h_at(-dt)) / (2.0 * dt);
    rel_err(f_hold.to_vector().as_slice(), h_rate.as_slice(), 1e-300)
}

/// M, the Coriolis matrix C from the Christoffel symbols of ∂M/∂q (central differences, step
/// 1e-5) and Ṁ = Σ_k ∂M/∂q_k q̇_k.
fn christoffel(c: &mut Ctx, s: &State) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = c.n;
    let hq = 1e-5;
    let dm: Vec<DMatrix<f64>> = (0..n)
        .map(|k| {
            let mut qp = s.q.clone();
            let mut qm = s.q.clone();
            qp[k] += hq;
            qm[k] -= hq;
            (c.m(&qp) - c.m(&qm)) / (2.0 * hq)
        })
        .collect();
    let mut coriolis = DMatrix::zeros(n, n);
    let mut m_dot = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                coriolis[(i, j)] += 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * s.qd[k];
                m_dot[(i, j)] += dm[k][(i, j)] * s.qd[k];
            }
        }
    }
    (c.m(&s.q), coriolis, m_dot)
}

/// C q̇ from the Christoffel symbols equals the RNEA bias (no gravity).
fn christoffel_product_is_rnea_bias(c: &mut Ctx, s: &State) -> f64 {
    let (m, coriolis, _) = christoffel(c, s);
    let zeros = c.zeros();
    let bias = rnea(&c.model, &mut c.ws, &s.q, &s.qd, &zeros)
        .unwrap()
        .clone();
    let qdv = col(&s.qd);
    let cqd = &coriolis * &qdv;
    rel_err(
        cqd.as_slice(),
        bias.as_slice(),
        m.amax() * qdv.amax().powi(2),
    )
}

/// Ṁ − 2C is skew-symmetric.
fn mass_matrix_rate_minus_twice_coriolis_is_skew(c: &mut Ctx, s: &State) -> f64 {
    let (_, coriolis, m_dot) = christoffel(c, s);
    let skew = &m_dot - &coriolis * 2.0;
    (&skew + skew.transpose()).amax() / m_dot.amax().max(1e-300)
}

/// Central difference of the floating mass matrix along `qd`: Ṁ = Σ_k ∂M/∂q_k q̇_k.
fn floating_mass_dot(c: &mut Ctx, q: &[f64], qd: &[f64], h: f64) -> DMatrix<f64> {
    let shifted = |s: f64| -> Vec<f64> { q.iter().zip(qd).map(|(a, b)| a + s * b).collect() };
    (c.full(&shifted(h)) - c.full(&shifted(-h))) / (2.0 * h)
}

/// Floating base: the bias does no work beyond the change of kinetic energy,
/// νᵀ C(ν) = ½ νᵀ Ṁ ν (C from floating RNEA, Ṁ by central differences).
fn floating_bias_power_is_kinetic_energy_rate(c: &mut Ctx, s: &State) -> f64 {
    let full = c.full(&s.q);
    let x = nu(&s.v_b, &s.qd);
    let zeros = c.zeros();
    let zero = Motion::zero();
    let (cf, ct) = floating_rnea(&c.model, &mut c.ws, &s.q, &s.qd, &zeros, &s.v_b, &zero).unwrap();
    let power = x.dot(&wrench_tau(&cf, ct.as_slice()));
    let half = 0.5 * x.dot(&(floating_mass_dot(c, &s.q, &s.qd, 1e-5) * &x));
    (power - half).abs() / (full.amax() * x.amax().powi(3))
}

/// The Jacobian of a frame times q̇ equals the body's twist (from the velocity recursion)
/// moved to the frame's origin, in A.
fn jacobian_times_rates_is_frame_twist(c: &mut Ctx, s: &State) -> f64 {
    let (model, ws) = (&c.model, &mut c.ws);
    let jac = frame_jacobian(model, ws, &s.q, s.body, &s.frame)
        .unwrap()
        .clone();
    let x_root_body = *ws.body_pose(s.body);
    rnea(model, ws, &s.q, &s.qd, &vec![0.0; c.n]).unwrap();
    let twist_a = x_root_body.apply_motion(ws.body_velocity(s.body));
    let p_frame = x_root_body.apply_point(s.frame.translation());
    let v_frame = twist_a.linear + twist_a.angular.cross(&p_frame);
    let expected = Vector6::new(
        twist_a.angular.x,
        twist_a.angular.y,
        twist_a.angular.z,
        v_frame.x,
        v_frame.y,
        v_frame.z,
    );
    rel_err((jac * col(&s.qd)).as_slice(), expected.as_slice(), 1e-300)
}

/// The blocks of the floating mass matrix are exactly the fixed-base M (joint block), the
/// coupling columns and the base block of the full matrix.
fn assert_floating_blocks(cases: &[Case]) {
    for_each_state(cases, |c, s, label| {
        let m = c.m(&s.q);
        let fm = floating_mass_matrix(&c.model, &mut c.ws, &s.q)
            .unwrap()
            .clone();
        let full = fm.matrix().clone();
        let n = c.n;
        assert_eq!(fm.m_r().clone_owned(), m, "M_r = M on {label}");
        assert_eq!(
            fm.m_br().clone_owned(),
            full.view((0, 6), (6, n)).clone_owned(),
            "M_br on {label}"
        );
        assert_eq!(
            fm.m_b(),
            full.fixed_view::<6, 6>(0, 0).clone_owned(),
            "M_b on {label}"
        );
    });
}

mod floating_mass_matrix_blocks {
    #[test]
    fn case_study() {
        super::assert_floating_blocks(&super::case_study_cases());
    }

    #[test]
    fn random_trees() {
        super::assert_floating_blocks(&super::random_tree_cases());
    }
}

/// Every identity sees states drawn in the same order from the same seeds, whatever subset of
/// tests runs.
#[test]
fn cases_are_reproducible() {
    let (a, b) = (random_tree_cases(), random_tree_cases());
    assert_eq!(a.len(), stress_cases(40));
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.model.dof(), y.model.dof(), "{}", x.label);
        for (s, t) in x.states.iter().zip(&y.states) {
            assert_eq!(
                (&s.q, &s.qd, &s.qdd, &s.tau_in),
                (&t.q, &t.qd, &t.qdd, &t.tau_in)
            );
        }
    }
    let study = case_study_cases();
    assert_eq!(
        study.iter().map(|c| c.states.len()).collect::<Vec<_>>(),
        [20, 5]
    );
}
