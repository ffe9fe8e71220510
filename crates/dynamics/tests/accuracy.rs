//! How accurate is free-floating forward dynamics on the ill-conditioned case study?
//!
//! For states along the case-study path, the 13×13 system `M ν̇ = [0; τ] − C` is formed in f64
//! (floating CRBA, floating RNEA) and solved to full precision by iterative refinement with
//! residuals in double-double arithmetic: that is the reference. Against it we measure the
//! floating-base ABA (`free_forward_dynamics`, which never forms M) and a plain f64 Cholesky
//! solve of the same matrix, and the floor set by rounding the data itself (the reference's
//! change when every entry of M and of the right-hand side moves by one rounding error).
//! Run `cargo test -p flextraj-dynamics --release --test accuracy -- --nocapture` to see the
//! figures.

mod common;

use common::*;
use flextraj_dynamics::algorithms::{
    crba, floating_mass_matrix, floating_rnea, forward_dynamics, free_forward_dynamics, rnea,
};
use flextraj_dynamics::{Model, Motion, Workspace};
use nalgebra::{DMatrix, DVector, Vector3};
use rand::rngs::StdRng;
use rand::Rng;

/// a + b = s + e exactly.
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// b − M x, each row summed in double-double (Ogita, Rump & Oishi's Dot2) and rounded once.
fn residual(m: &DMatrix<f64>, x: &DVector<f64>, b: &DVector<f64>) -> DVector<f64> {
    DVector::from_fn(b.len(), |i, _| {
        let (mut s, mut c) = (b[i], 0.0);
        for j in 0..x.len() {
            let p = -m[(i, j)] * x[j];
            let ep = (-m[(i, j)]).mul_add(x[j], -p);
            let (t, es) = two_sum(s, p);
            s = t;
            c += ep + es;
        }
        s + c
    })
}

/// The solution of M x = b to full precision: Cholesky, then refinement with exact residuals.
fn refined_solve(m: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let chol = m.clone().cholesky().expect("positive definite");
    let mut x = chol.solve(b);
    for _ in 0..6 {
        let r = residual(m, &x, b);
        x += chol.solve(&r);
    }
    x
}

fn rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

/// The same matrix and vector with every entry moved by ±1 ulp (M kept symmetric).
fn perturbed(rng: &mut StdRng, m: &DMatrix<f64>, b: &DVector<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let mut ulp = |x: f64| {
        x * (1.0
            + if rng.random_bool(0.5) {
                f64::EPSILON
            } else {
                -f64::EPSILON
            })
    };
    let mut mp = m.clone();
    for i in 0..m.nrows() {
        for j in 0..=i {
            let v = ulp(m[(i, j)]);
            mp[(i, j)] = v;
            mp[(j, i)] = v;
        }
    }
    (mp, b.map(ulp))
}

struct Figures {
    cond: Vec<f64>,
    aba: Vec<f64>,
    cholesky: Vec<f64>,
    floor: Vec<f64>,
}

fn summary(name: &str, v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let worst = *v.last().unwrap();
    println!(
        "  {name:<28} median {:.2e}  worst {worst:.2e}",
        v[v.len() / 2]
    );
    worst
}

fn measure(model: &Model, free: bool, states: usize, seed: u64) -> Figures {
    let mut rng = rng(seed);
    let mut ws = Workspace::new(model);
    let n = model.dof();
    let mut f = Figures {
        cond: vec![],
        aba: vec![],
        cholesky: vec![],
        floor: vec![],
    };
    for k in 0..states {
        let lambda = k as f64 / (states - 1) as f64;
        let q: Vec<f64> = (0..n)
            .map(|i| Q_A[i] + lambda * (Q_B[i] - Q_A[i]))
            .collect();
        let qd = random_joint_vector(&mut rng, n, 0.1);
        let tau = random_joint_vector(&mut rng, n, 20.0);
        let v_b = random_twist(&mut rng, 0.01);
        let (m, b, aba) = if free {
            let m = floating_mass_matrix(model, &mut ws, &q)
                .unwrap()
                .matrix()
                .clone();
            let (c_b, c_r) = floating_rnea(
                model,
                &mut ws,
                &q,
                &qd,
                &vec![0.0; n],
                &v_b,
                &Motion::zero(),
            )
            .unwrap();
            let b = stack(&(-c_b.to_vector()), (col(&tau) - c_r).as_slice());
            let (alpha, qdd) = free_forward_dynamics(model, &mut ws, &q, &qd, &tau, &v_b).unwrap();
            (m, b, nu(&alpha, qdd.as_slice()))
        } else {
            let m = crba(model, &mut ws, &q).unwrap().clone();
            let b = col(&tau) - rnea(model, &mut ws, &q, &qd, &vec![0.0; n]).unwrap();
            let x = forward_dynamics(model, &mut ws, &q, &qd, &tau)
                .unwrap()
                .clone();
            (m, b, x)
        };
        let reference = refined_solve(&m, &b);
        let cholesky = m.clone().cholesky().unwrap().solve(&b);
        let (mp, bp) = perturbed(&mut rng, &m, &b);
        let e = m.clone().symmetric_eigen().eigenvalues;
        f.cond.push(e.max() / e.min());
        f.aba.push(rel(&aba, &reference));
        f.cholesky.push(rel(&cholesky, &reference));
        f.floor.push(rel(&refined_solve(&mp, &bp), &reference));
    }
    f
}

#[test]
fn forward_dynamics_accuracy() {
    let model = with_gravity(&case_study(), Vector3::zeros());
    for (free, label) in [(true, "free-floating (13×13)"), (false, "fixed base (7×7)")] {
        let mut f = measure(&model, free, 41, 11);
        println!("case study, {label}, 41 states along the path, error relative to the refined solution:");
        summary("cond(M)", &mut f.cond);
        let aba = summary("articulated-body algorithm", &mut f.aba);
        let chol = summary("Cholesky of M (f64)", &mut f.cholesky);
        let floor = summary("data-rounding floor", &mut f.floor);
        // Both are as accurate as rounding the data permits, far inside the 1e-6 needed.
        assert!(aba < 1e-9 && chol < 1e-9, "ABA {aba}, Cholesky {chol}");
        assert!(floor < 1e-9, "floor {floor}");
    }
}
