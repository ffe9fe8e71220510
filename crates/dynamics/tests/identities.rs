//! Identities between independent algorithms, on the case study and on seeded random trees.
//!
//! The number of random trees is `FLEXTRAJ_STRESS_CASES` (default 40); run many with
//! `FLEXTRAJ_STRESS_CASES=5000 cargo test -p flextraj-dynamics --release --test identities`.

mod common;

use common::*;
use flextraj_dynamics::algorithms::*;
use flextraj_dynamics::{Force, Model, Motion, Workspace};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::Rng;

/// ν = [V_B; q̇] as one column.
fn nu(v: &Motion, qd: &[f64]) -> DVector<f64> {
    let mut x = DVector::zeros(6 + qd.len());
    x.fixed_rows_mut::<6>(0).copy_from(&v.to_vector());
    x.rows_mut(6, qd.len()).copy_from_slice(qd);
    x
}

/// [f_b; τ] as one column.
fn wrench_tau(f: &Force, tau: &DVector<f64>) -> DVector<f64> {
    let mut x = DVector::zeros(6 + tau.len());
    x.fixed_rows_mut::<6>(0).copy_from(&f.to_vector());
    x.rows_mut(6, tau.len()).copy_from(tau);
    x
}

fn unit(n: usize, j: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[j] = 1.0;
    e
}

fn motion_unit(k: usize) -> Motion {
    let mut v = Vector6::zeros();
    v[k] = 1.0;
    Motion::from_vector(&v)
}

/// Central difference of the floating mass matrix along `qd`: Ṁ = Σ_k ∂M/∂q_k q̇_k.
fn floating_mass_dot(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    h: f64,
) -> DMatrix<f64> {
    let shifted = |s: f64| -> Vec<f64> { q.iter().zip(qd).map(|(a, b)| a + s * b).collect() };
    let plus = floating_mass_matrix(model, ws, &shifted(h))
        .unwrap()
        .matrix()
        .clone();
    let minus = floating_mass_matrix(model, ws, &shifted(-h))
        .unwrap()
        .matrix()
        .clone();
    (plus - minus) / (2.0 * h)
}

/// Errors of a computed acceleration `x` against the exact `x_ref` for mass matrix `m`:
/// relative in the ∞-norm and relative in the kinetic-energy norm ‖x‖_M = √(xᵀ M x).
fn fd_errors(m: &DMatrix<f64>, x: &DVector<f64>, x_ref: &DVector<f64>) -> (f64, f64) {
    let d = x - x_ref;
    let inf = d.amax() / x_ref.amax();
    let energy = (d.dot(&(m * &d)) / x_ref.dot(&(m * x_ref))).sqrt();
    (inf, energy)
}

/// Largest error of each identity over one model and a few random states.
#[derive(Default, Debug)]
struct Worst {
    columns: f64,
    floating_columns: f64,
    fixed_fd: f64,
    fixed_fd_energy_norm: f64,
    free_fd_vs_cholesky: f64,
    zero_momentum_round_trip: f64,
    zero_momentum_round_trip_energy_norm: f64,
    zero_momentum: f64,
    energy: f64,
    momentum_rows: f64,
    hold_wrench_is_momentum_rate: f64,
    christoffel_bias: f64,
    skew: f64,
    floating_power: f64,
    jacobian: f64,
}

impl Worst {
    fn update(field: &mut f64, e: f64) {
        assert!(e.is_finite());
        *field = field.max(e);
    }
}

fn check_model(model_g: &Model, rng: &mut StdRng, states: usize, w: &mut Worst) {
    let n = model_g.dof();
    // Identities that hold for velocity products alone use a copy without gravity.
    let model = with_gravity(model_g, Vector3::zeros());
    let mut ws = Workspace::new(&model);
    for _ in 0..states {
        let q = random_joint_vector(rng, n, 2.5);
        let qd = random_joint_vector(rng, n, 1.5);
        let qdd = random_joint_vector(rng, n, 2.0);
        let v_b = random_twist(rng, 0.5);

        // Column j of M is RNEA(q, 0, e_j) without gravity.
        let m = crba(&model, &mut ws, &q).unwrap().clone();
        assert!(
            (&m - m.transpose()).amax() <= 1e-14 * m.amax(),
            "M symmetric"
        );
        assert!(m.clone().cholesky().is_some(), "M positive definite");
        for j in 0..n {
            let tau = rnea(&model, &mut ws, &q, &vec![0.0; n], &unit(n, j)).unwrap();
            Worst::update(
                &mut w.columns,
                rel_err(tau.as_slice(), m.column(j).as_slice(), m.amax()),
            );
        }

        // Floating mass matrix: columns from floating RNEA with unit accelerations; M_r = M.
        let fm = floating_mass_matrix(&model, &mut ws, &q).unwrap().clone();
        let full = fm.matrix().clone();
        assert!(
            (&full - full.transpose()).amax() <= 1e-13 * full.amax(),
            "floating M symmetric"
        );
        assert!(
            full.clone().cholesky().is_some(),
            "floating M positive definite"
        );
        assert_eq!(fm.m_r().clone_owned(), m);
        assert_eq!(
            fm.m_br().clone_owned(),
            full.view((0, 6), (6, n)).clone_owned()
        );
        assert_eq!(fm.m_b(), full.fixed_view::<6, 6>(0, 0).clone_owned());
        for k in 0..6 + n {
            let (alpha, qdd_k) = if k < 6 {
                (motion_unit(k), vec![0.0; n])
            } else {
                (Motion::zero(), unit(n, k - 6))
            };
            let (f, tau) = floating_rnea(
                &model,
                &mut ws,
                &q,
                &vec![0.0; n],
                &qdd_k,
                &Motion::zero(),
                &alpha,
            )
            .unwrap();
            let column = wrench_tau(&f, tau);
            Worst::update(
                &mut w.floating_columns,
                rel_err(column.as_slice(), full.column(k).as_slice(), full.amax()),
            );
        }

        // Fixed-base forward dynamics undoes inverse dynamics (with gravity).
        let mut ws_g = Workspace::new(model_g);
        let tau = rnea(model_g, &mut ws_g, &q, &qd, &qdd).unwrap().clone();
        let back = forward_dynamics(model_g, &mut ws_g, &q, &qd, tau.as_slice())
            .unwrap()
            .clone();
        let (e_inf, e_energy) = fd_errors(&m, &back, &col(&qdd));
        Worst::update(&mut w.fixed_fd, e_inf);
        Worst::update(&mut w.fixed_fd_energy_norm, e_energy);

        // Free-floating forward dynamics agrees with a Cholesky solve of the floating system
        // (with gravity: the bias then carries it).
        let tau_in = random_joint_vector(rng, n, 5.0);
        let (alpha, qdd_free) =
            free_forward_dynamics(model_g, &mut ws_g, &q, &qd, &tau_in, &v_b).unwrap();
        let aba = nu(&alpha, qdd_free.as_slice());
        let full_g = floating_mass_matrix(model_g, &mut ws_g, &q)
            .unwrap()
            .matrix()
            .clone();
        let (bias_f, bias_tau) = floating_rnea(
            model_g,
            &mut ws_g,
            &q,
            &qd,
            &vec![0.0; n],
            &v_b,
            &Motion::zero(),
        )
        .unwrap();
        let rhs = wrench_tau(&Force::zero(), &col(&tau_in)) - wrench_tau(&bias_f, bias_tau);
        let chol = full_g.cholesky().unwrap().solve(&rhs);
        Worst::update(
            &mut w.free_fd_vs_cholesky,
            rel_err(aba.as_slice(), chol.as_slice(), 1e-300),
        );

        // Zero-momentum inverse dynamics, then free forward dynamics, is the identity; the
        // momentum at the base twist it returns is zero.
        let zm = free_inverse_dynamics_zero_momentum(model_g, &mut ws_g, &q, &qd, &qdd).unwrap();
        let (tau_zm, v_zm, a_zm) = (zm.tau.clone(), zm.base_twist, zm.base_acc);
        let (alpha_back, qdd_back) =
            free_forward_dynamics(model_g, &mut ws_g, &q, &qd, tau_zm.as_slice(), &v_zm).unwrap();
        let expected = nu(&a_zm, &qdd);
        let (e_inf, e_energy) = fd_errors(&full, &nu(&alpha_back, qdd_back.as_slice()), &expected);
        Worst::update(&mut w.zero_momentum_round_trip, e_inf);
        Worst::update(&mut w.zero_momentum_round_trip_energy_norm, e_energy);
        let h_joints = momentum(&model, &mut ws, &q, &qd, &Motion::zero()).unwrap();
        let h_zm = momentum(&model, &mut ws, &q, &qd, &v_zm).unwrap();
        Worst::update(
            &mut w.zero_momentum,
            h_zm.to_vector().amax() / h_joints.to_vector().amax(),
        );

        // ½ νᵀ M ν is the sum of the bodies' kinetic energies; M ν's top rows are the momentum.
        let x = nu(&v_b, &qd);
        let ke = kinetic_energy(&model, &mut ws, &q, &qd, &v_b).unwrap();
        let ke_matrix = 0.5 * x.dot(&(&full * &x));
        Worst::update(&mut w.energy, (ke - ke_matrix).abs() / ke_matrix);
        let ke_fixed = kinetic_energy(&model, &mut ws, &q, &qd, &Motion::zero()).unwrap();
        let qdv = col(&qd);
        Worst::update(
            &mut w.energy,
            (ke_fixed - 0.5 * qdv.dot(&(&m * &qdv))).abs() / ke_fixed,
        );
        let h = momentum(&model, &mut ws, &q, &qd, &v_b).unwrap();
        let top = (&full * &x).rows(0, 6).clone_owned();
        Worst::update(
            &mut w.momentum_rows,
            rel_err(h.to_vector().as_slice(), top.as_slice(), 1e-300),
        );

        // The hold wrench is the rate of change of the system momentum (base still, B
        // inertial), by central differences along q(t) = q + q̇ t + q̈ t²/2.
        let f_hold = hold_wrench(&model, &mut ws, &q, &qd, &qdd).unwrap();
        let tau_hold = ws.tau().clone();
        let tau_fixed = rnea(&model, &mut ws, &q, &qd, &qdd).unwrap().clone();
        assert!(rel_err(tau_hold.as_slice(), tau_fixed.as_slice(), 1e-300) < 1e-13);
        let dt = 1e-5;
        let mut h_at = |t: f64| {
            let qt: Vec<f64> = (0..n)
                .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                .collect();
            let qdt: Vec<f64> = (0..n).map(|i| qd[i] + qdd[i] * t).collect();
            momentum(&model, &mut ws, &qt, &qdt, &Motion::zero())
                .unwrap()
                .to_vector()
        };
        let h_rate = (h_at(dt) - h_at(-dt)) / (2.0 * dt);
        Worst::update(
            &mut w.hold_wrench_is_momentum_rate,
            rel_err(f_hold.to_vector().as_slice(), h_rate.as_slice(), 1e-300),
        );

        // Christoffel symbols from ∂M/∂q (central differences): C q̇ equals the RNEA bias, and
        // Ṁ − 2C is skew.
        let hq = 1e-5;
        let dm: Vec<DMatrix<f64>> = (0..n)
            .map(|k| {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += hq;
                qm[k] -= hq;
                let p = crba(&model, &mut ws, &qp).unwrap().clone();
                let mi = crba(&model, &mut ws, &qm).unwrap().clone();
                (p - mi) / (2.0 * hq)
            })
            .collect();
        let mut c = DMatrix::zeros(n, n);
        let mut m_dot = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    c[(i, j)] += 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k];
                    m_dot[(i, j)] += dm[k][(i, j)] * qd[k];
                }
            }
        }
        let bias = rnea(&model, &mut ws, &q, &qd, &vec![0.0; n])
            .unwrap()
            .clone();
        let cqd = &c * &qdv;
        Worst::update(
            &mut w.christoffel_bias,
            rel_err(
                cqd.as_slice(),
                bias.as_slice(),
                m.amax() * qdv.amax().powi(2),
            ),
        );
        let s = &m_dot - &c * 2.0;
        Worst::update(
            &mut w.skew,
            (&s + s.transpose()).amax() / m_dot.amax().max(1e-300),
        );

        // Floating base: the bias does no work beyond the change of kinetic energy,
        // νᵀ C(ν) = ½ νᵀ Ṁ ν (C from floating RNEA, Ṁ by central differences).
        let (cf, ct) = floating_rnea(
            &model,
            &mut ws,
            &q,
            &qd,
            &vec![0.0; n],
            &v_b,
            &Motion::zero(),
        )
        .unwrap();
        let power = x.dot(&wrench_tau(&cf, ct));
        let half = 0.5 * x.dot(&(floating_mass_dot(&model, &mut ws, &q, &qd, 1e-5) * &x));
        Worst::update(
            &mut w.floating_power,
            (power - half).abs() / (full.amax() * x.amax().powi(3)),
        );

        // Jacobian of a frame: J q̇ equals the body's twist (from the velocity recursion)
        // moved to the frame's origin, in A.
        let body = rng.random_range(0..n);
        let frame = random_transform(rng, 0.5);
        let jac = frame_jacobian(&model, &mut ws, &q, body, &frame)
            .unwrap()
            .clone();
        let x_root_body = *ws.body_pose(body);
        rnea(&model, &mut ws, &q, &qd, &vec![0.0; n]).unwrap();
        let twist_a = x_root_body.apply_motion(ws.body_velocity(body));
        let p_frame = x_root_body.apply_point(frame.translation());
        let v_frame = twist_a.linear + twist_a.angular.cross(&p_frame);
        let expected = Vector6::new(
            twist_a.angular.x,
            twist_a.angular.y,
            twist_a.angular.z,
            v_frame.x,
            v_frame.y,
            v_frame.z,
        );
        Worst::update(
            &mut w.jacobian,
            rel_err((jac * &qdv).as_slice(), expected.as_slice(), 1e-300),
        );
    }
}

/// Forward dynamics must undo inverse dynamics to 1e-10 relative in the kinetic-energy norm;
/// `fd_inf_tol` bounds the relative ∞-norm error: 1e-10 for the random trees, 1e-9 for the case
/// study, whose mass matrix has cond(M) between 3e5 and 1e7 (a 2200 kg payload on a 0.35 kg
/// wrist), so rounding τ alone moves q̈ by up to cond(M)·ε ≈ 2e-9 relative in that norm.
fn assert_worst(w: &Worst, fd_inf_tol: f64) {
    println!("{w:#?}");
    assert!(
        w.columns < 1e-12,
        "column j of M = RNEA(q, 0, e_j): {}",
        w.columns
    );
    assert!(
        w.floating_columns < 1e-12,
        "floating columns: {}",
        w.floating_columns
    );
    assert!(
        w.fixed_fd < fd_inf_tol,
        "fixed FD undoes RNEA: {}",
        w.fixed_fd
    );
    assert!(
        w.fixed_fd_energy_norm < 1e-10,
        "fixed FD undoes RNEA: {}",
        w.fixed_fd_energy_norm
    );
    assert!(
        w.free_fd_vs_cholesky < fd_inf_tol,
        "free ABA vs Cholesky: {}",
        w.free_fd_vs_cholesky
    );
    assert!(
        w.zero_momentum_round_trip < fd_inf_tol,
        "zero-momentum ID then free FD: {}",
        w.zero_momentum_round_trip
    );
    assert!(
        w.zero_momentum_round_trip_energy_norm < 1e-10,
        "zero-momentum ID then free FD: {}",
        w.zero_momentum_round_trip_energy_norm
    );
    assert!(
        w.zero_momentum < 1e-12,
        "momentum at the zero-momentum twist: {}",
        w.zero_momentum
    );
    assert!(w.energy < 1e-12, "kinetic energy: {}", w.energy);
    assert!(
        w.momentum_rows < 1e-12,
        "momentum = top rows of M ν: {}",
        w.momentum_rows
    );
    assert!(
        w.hold_wrench_is_momentum_rate < 1e-7,
        "hold wrench = dh/dt: {}",
        w.hold_wrench_is_momentum_rate
    );
    assert!(
        w.christoffel_bias < 1e-7,
        "C q̇ = bias: {}",
        w.christoffel_bias
    );
    assert!(w.skew < 1e-12, "Ṁ − 2C skew: {}", w.skew);
    assert!(w.floating_power < 1e-7, "νᵀC = ½νᵀṀν: {}", w.floating_power);
    assert!(w.jacobian < 1e-12, "J q̇ = frame twist: {}", w.jacobian);
}

#[test]
fn case_study_identities() {
    let mut rng = rng(7);
    let mut w = Worst::default();
    check_model(&case_study(), &mut rng, 20, &mut w);
    // Same with gravity, so that gravity handling is covered too.
    check_model(
        &with_gravity(&case_study(), Vector3::new(0.0, 0.0, -9.81)),
        &mut rng,
        5,
        &mut w,
    );
    assert_worst(&w, 1e-9);
}

#[test]
fn random_tree_identities() {
    let cases = stress_cases(40);
    let mut w = Worst::default();
    for case in 0..cases as u64 {
        let mut rng = rng(1000 + case);
        let n = rng.random_range(1..=9);
        let model = random_model(&mut rng, n);
        check_model(&model, &mut rng, 2, &mut w);
    }
    assert_worst(&w, 1e-10);
}
