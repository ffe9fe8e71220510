//! Per-sample cost of the path, trajectory and motor stages for the case-study size: 7 joints ×
//! 11 000 samples (27.5 s at 400 Hz). Each benchmark runs the whole trajectory once per
//! iteration; divide by 11 000 for the cost per sample.
//!
//! `cargo bench --bench motion -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::dynamics::Drive;
use flextraj::motor::{
    motor_torque, Demand, DiscreteTorque, HoldInstant, LinkHold, MotorInversion, MotorJet,
};
use flextraj::path::{Jet, JointLine, Knots, Path, QuinticSpline};
use flextraj::trajectory::{desired, TimeLaw};
use std::hint::black_box;

const SAMPLES: usize = 11_000;
const H: f64 = 1.0 / 400.0;
const Q_A: [f64; 7] = [0.0, -0.6, 0.0, 1.2, 0.0, 0.6, 0.0];
const Q_B: [f64; 7] = [0.7, -0.85, 0.5, 1.45, -0.6, 0.85, 0.9];

/// The case-study drives, with link damping `b_l`.
fn drives(b_l: f64) -> Vec<Drive> {
    (0..7)
        .map(|j| Drive {
            stiffness: if j < 4 { 843.0 } else { 250.0 },
            link_damping: b_l,
            gear_ratio: if j < 4 { 20.0 } else { 18.0 },
            motor_inertia: 0.5 * 10f64.powf(-3.5),
            motor_damping: if j < 4 { 8.0 } else { 6.0 },
        })
        .collect()
}

/// A smooth rest-to-rest time law on [0, T]: λ = (1 − cos πt/T)/2, with four derivatives.
fn law(k: usize) -> TimeLaw {
    let w = std::f64::consts::PI / (SAMPLES as f64 * H);
    let (s, c) = (w * k as f64 * H).sin_cos();
    [
        0.5 * (1.0 - c),
        0.5 * w * s,
        0.5 * w * w * c,
        -0.5 * w.powi(3) * s,
        -0.5 * w.powi(4) * c,
    ]
}

/// A smooth demand per sample and joint, like K q plus a dynamic part.
fn demands() -> Vec<[Demand; 7]> {
    (0..SAMPLES)
        .map(|k| {
            let [l, l1, l2, ..] = law(k);
            std::array::from_fn(|j| {
                let d = 843.0 * (Q_B[j] - Q_A[j]);
                [843.0 * Q_A[j] + d * l, d * l1, d * l2]
            })
        })
        .collect()
}

fn path_and_trajectory(c: &mut Criterion) {
    let mut g = c.benchmark_group("motion/path + chain rule, 7 joints x 11000 samples");
    let line = JointLine::new(&Q_A, &Q_B).unwrap();
    let waypoints: Vec<Vec<f64>> = (0..6)
        .map(|i| {
            let f = i as f64 / 5.0;
            (0..7)
                .map(|j| Q_A[j] + f * (Q_B[j] - Q_A[j]) + 0.1 * (f * 7.0 + j as f64).sin())
                .collect()
        })
        .collect();
    let spline = QuinticSpline::new(&waypoints, Knots::ChordLength).unwrap();
    let paths: [(&str, &dyn Path); 2] = [("line", &line), ("spline, 5 pieces", &spline)];
    let laws: Vec<TimeLaw> = (0..SAMPLES).map(law).collect();
    for (name, path) in paths {
        let (mut scratch, mut out) = (Jet::new(7), Jet::new(7));
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for law in &laws {
                    desired(black_box(path), law, &mut scratch, &mut out);
                    acc += out.order(4)[6];
                }
                acc
            })
        });
    }
    g.finish();
}

fn motor(c: &mut Criterion) {
    let demand = demands();
    let mut g = c.benchmark_group("motion/motor, 7 joints x 11000 samples");
    for b_l in [0.0, 2.0] {
        let drives = drives(b_l);
        let name = format!("eq. 8 inversion + compensated midpoint hold, b_l = {b_l}");
        g.bench_function(name, |b| {
            let mut inv =
                MotorInversion::new(&drives, H, HoldInstant::CompensatedMidpoint).unwrap();
            let mut motor = [[0.0; 3]; 7];
            let mut held = [0.0; 7];
            b.iter(|| {
                inv.start(&demand[0], &mut motor).unwrap();
                for d in &demand[1..] {
                    inv.advance(black_box(d), &mut motor, &mut held).unwrap();
                }
                held[6]
            })
        });
    }
    let drives = drives(0.0);
    let motors: Vec<[MotorJet; 7]> = demand
        .iter()
        .map(|d| std::array::from_fn(|j| d[j].map(|v| 20.0 * v / 843.0)))
        .collect();
    let links: Vec<[[f64; 2]; 7]> = (0..SAMPLES)
        .map(|k| {
            let [l, l1, ..] = law(k);
            std::array::from_fn(|j| [Q_A[j] + l * (Q_B[j] - Q_A[j]), l1 * (Q_B[j] - Q_A[j])])
        })
        .collect();
    g.bench_function("continuous motor torque (eq. 6)", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (m, z) in motors.iter().zip(&links) {
                for j in 0..7 {
                    acc += motor_torque(&drives[j], black_box(&m[j]), &z[j]);
                }
            }
            acc
        })
    });
    g.bench_function("discrete motor torque (eqs. 12-18, O(n) recursion)", |b| {
        let mut dt = DiscreteTorque::new(&drives, H, LinkHold::Linear).unwrap();
        let mut tau = [0.0; 7];
        b.iter(|| {
            dt.start(&motors[0], &links[0]).unwrap();
            for (m, z) in motors[1..].iter().zip(&links[1..]) {
                dt.advance(black_box(m), z, &mut tau).unwrap();
            }
            tau[6]
        })
    });
    g.finish();
}

criterion_group!(benches, path_and_trajectory, motor);
criterion_main!(benches);
