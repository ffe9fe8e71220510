//! Benchmarks of the dynamics algorithms on the 7-DOF case study (Baxter left arm on a
//! 6600 kg base, 2200 kg payload), at q = q_a with non-zero rates.
//!
//! `cargo bench -p flextraj-dynamics -- --warm-up-time 1 --measurement-time 3`

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj_dynamics::algorithms::*;
use flextraj_dynamics::{Motion, Workspace};
use nalgebra::{SMatrix, SVector, Vector3};
use std::hint::black_box;

fn dynamics(c: &mut Criterion) {
    let model = common::case_study();
    let mut ws = Workspace::new(&model);
    let q = common::Q_A;
    let qd = [0.05, -0.03, 0.04, 0.02, -0.05, 0.03, 0.06];
    let qdd = [0.1, -0.2, 0.15, 0.05, -0.1, 0.2, 0.3];
    let tau = [5.0, -3.0, 2.0, 4.0, -1.0, 1.5, 0.5];
    let v_b = Motion::new(
        Vector3::new(0.001, -0.002, 0.0005),
        Vector3::new(0.01, 0.0, -0.005),
    );

    c.bench_function("rnea", |b| {
        b.iter(|| {
            rnea(
                &model,
                &mut ws,
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
            )
            .unwrap()[0]
        })
    });
    c.bench_function("crba", |b| {
        b.iter(|| crba(&model, &mut ws, black_box(&q)).unwrap()[(0, 0)])
    });
    c.bench_function("forward_dynamics (ABA)", |b| {
        b.iter(|| {
            forward_dynamics(
                &model,
                &mut ws,
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
            )
            .unwrap()[0]
        })
    });
    c.bench_function("forward dynamics by CRBA + RNEA + Cholesky", |b| {
        b.iter(|| {
            let m = SMatrix::<f64, 7, 7>::from_iterator(
                crba(&model, &mut ws, black_box(&q))
                    .unwrap()
                    .iter()
                    .copied(),
            );
            let bias = rnea(&model, &mut ws, &q, black_box(&qd), &[0.0; 7]).unwrap();
            let rhs =
                SVector::<f64, 7>::from_iterator(tau.iter().zip(bias.iter()).map(|(t, c)| t - c));
            m.cholesky().unwrap().solve(&rhs)[0]
        })
    });
    c.bench_function("payload_com_jacobian", |b| {
        b.iter(|| payload_com_jacobian(&model, &mut ws, black_box(&q)).unwrap()[(0, 0)])
    });
    c.bench_function("floating_mass_matrix", |b| {
        b.iter(|| {
            floating_mass_matrix(&model, &mut ws, black_box(&q))
                .unwrap()
                .matrix()[(0, 0)]
        })
    });
    c.bench_function("floating_rnea", |b| {
        b.iter(|| {
            floating_rnea(
                &model,
                &mut ws,
                black_box(&q),
                &qd,
                &qdd,
                black_box(&v_b),
                &Motion::zero(),
            )
            .unwrap()
            .0
        })
    });
    c.bench_function("hold_wrench", |b| {
        b.iter(|| hold_wrench(&model, &mut ws, black_box(&q), &qd, &qdd).unwrap())
    });
    c.bench_function("free_inverse_dynamics_zero_momentum", |b| {
        b.iter(|| {
            free_inverse_dynamics_zero_momentum(&model, &mut ws, black_box(&q), &qd, &qdd)
                .unwrap()
                .base_acc
        })
    });
    c.bench_function("free_forward_dynamics (floating ABA)", |b| {
        b.iter(|| {
            free_forward_dynamics(&model, &mut ws, black_box(&q), &qd, &tau, black_box(&v_b))
                .unwrap()
                .0
        })
    });
    c.bench_function(
        "free forward dynamics by floating CRBA + RNEA + Cholesky",
        |b| {
            b.iter(|| {
                let m = SMatrix::<f64, 13, 13>::from_iterator(
                    floating_mass_matrix(&model, &mut ws, black_box(&q))
                        .unwrap()
                        .matrix()
                        .iter()
                        .copied(),
                );
                let (c_b, c_r) = floating_rnea(
                    &model,
                    &mut ws,
                    &q,
                    &qd,
                    &[0.0; 7],
                    black_box(&v_b),
                    &Motion::zero(),
                )
                .unwrap();
                let mut rhs = SVector::<f64, 13>::zeros();
                for k in 0..6 {
                    rhs[k] = -c_b.to_vector()[k];
                }
                for i in 0..7 {
                    rhs[6 + i] = tau[i] - c_r[i];
                }
                m.cholesky().unwrap().solve(&rhs)[0]
            })
        },
    );
    c.bench_function("momentum", |b| {
        b.iter(|| momentum(&model, &mut ws, black_box(&q), &qd, black_box(&v_b)).unwrap())
    });
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
