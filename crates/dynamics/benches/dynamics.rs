//! Benchmarks of the dynamics algorithms on the 7-DOF case study (Baxter left arm on a
//! 6600 kg base, 2200 kg payload), at q = q_a with non-zero rates.
//!
//! `cargo bench -p flextraj-dynamics -- --warm-up-time 1 --measurement-time 3`
//!
//! Each algorithm is timed twice: group `wall` (wall-clock time, criterion's default) and, on
//! Unix, group `cpu` (the benchmark thread's CPU time), which stays meaningful when other jobs
//! share the cores.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::measurement::Measurement;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use flextraj_dynamics::algorithms::*;
use flextraj_dynamics::{Motion, Workspace};
use nalgebra::{SMatrix, SVector, Vector3};
use std::hint::black_box;

fn algorithms<M: Measurement>(g: &mut BenchmarkGroup<'_, M>) {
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
    let zero = Motion::zero();

    g.bench_function("rnea", |b| {
        b.iter(|| rnea(&model, &mut ws, black_box(&q), &qd, &qdd).unwrap()[0])
    });
    g.bench_function("crba", |b| {
        b.iter(|| crba(&model, &mut ws, black_box(&q)).unwrap()[(0, 0)])
    });
    g.bench_function("forward_dynamics (ABA)", |b| {
        b.iter(|| forward_dynamics(&model, &mut ws, black_box(&q), &qd, &tau).unwrap()[0])
    });
    g.bench_function("forward dynamics by CRBA + RNEA + Cholesky", |b| {
        b.iter(|| {
            let m = crba(&model, &mut ws, black_box(&q)).unwrap();
            let m = SMatrix::<f64, 7, 7>::from_iterator(m.iter().copied());
            let bias = rnea(&model, &mut ws, &q, &qd, &[0.0; 7]).unwrap();
            let rhs = SVector::<f64, 7>::from_fn(|i, _| tau[i] - bias[i]);
            m.cholesky().unwrap().solve(&rhs)[0]
        })
    });
    g.bench_function("payload_com_jacobian", |b| {
        b.iter(|| payload_com_jacobian(&model, &mut ws, black_box(&q)).unwrap()[(0, 0)])
    });
    g.bench_function("floating_mass_matrix", |b| {
        b.iter(|| {
            floating_mass_matrix(&model, &mut ws, black_box(&q))
                .unwrap()
                .matrix()[(0, 0)]
        })
    });
    g.bench_function("floating_rnea", |b| {
        b.iter(|| {
            floating_rnea(&model, &mut ws, black_box(&q), &qd, &qdd, &v_b, &zero)
                .unwrap()
                .0
        })
    });
    g.bench_function("hold_wrench", |b| {
        b.iter(|| hold_wrench(&model, &mut ws, black_box(&q), &qd, &qdd).unwrap())
    });
    g.bench_function("free_inverse_dynamics_zero_momentum", |b| {
        b.iter(|| {
            free_inverse_dynamics_zero_momentum(&model, &mut ws, black_box(&q), &qd, &qdd)
                .unwrap()
                .base_acc
        })
    });
    g.bench_function("free_forward_dynamics (floating ABA)", |b| {
        b.iter(|| {
            free_forward_dynamics(&model, &mut ws, black_box(&q), &qd, &tau, &v_b)
                .unwrap()
                .0
        })
    });
    g.bench_function(
        "free forward dynamics by floating CRBA + RNEA + Cholesky",
        |b| {
            b.iter(|| {
                let m = floating_mass_matrix(&model, &mut ws, black_box(&q))
                    .unwrap()
                    .matrix();
                let m = SMatrix::<f64, 13, 13>::from_iterator(m.iter().copied());
                let (c_b, c_r) =
                    floating_rnea(&model, &mut ws, &q, &qd, &[0.0; 7], &v_b, &zero).unwrap();
                let c_b = c_b.to_vector();
                let rhs = SVector::<f64, 13>::from_fn(|k, _| {
                    if k < 6 {
                        -c_b[k]
                    } else {
                        tau[k - 6] - c_r[k - 6]
                    }
                });
                m.cholesky().unwrap().solve(&rhs)[0]
            })
        },
    );
    g.bench_function("momentum", |b| {
        b.iter(|| momentum(&model, &mut ws, black_box(&q), &qd, &v_b).unwrap())
    });
}

fn wall(c: &mut Criterion) {
    algorithms(&mut c.benchmark_group("wall"));
}

criterion_group!(wall_time, wall);

#[cfg(unix)]
mod cpu {
    use criterion::measurement::{Measurement, ValueFormatter};
    use criterion::{Criterion, Throughput};

    /// CPU time of the calling thread, ns (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`).
    pub struct ThreadCpuTime;

    fn now_ns() -> u64 {
        let mut t = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `t` is a valid timespec for the call to write into.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
        assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
        t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
    }

    impl Measurement for ThreadCpuTime {
        type Intermediate = u64;
        type Value = u64;
        fn start(&self) -> u64 {
            now_ns()
        }
        fn end(&self, start: u64) -> u64 {
            now_ns() - start
        }
        fn add(&self, a: &u64, b: &u64) -> u64 {
            a + b
        }
        fn zero(&self) -> u64 {
            0
        }
        fn to_f64(&self, v: &u64) -> f64 {
            *v as f64
        }
        fn formatter(&self) -> &dyn ValueFormatter {
            &Nanoseconds
        }
    }

    struct Nanoseconds;

    impl ValueFormatter for Nanoseconds {
        fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
            let (factor, unit) = if typical < 1e3 {
                (1.0, "ns (cpu)")
            } else {
                (1e-3, "µs (cpu)")
            };
            values.iter_mut().for_each(|v| *v *= factor);
            unit
        }
        fn scale_throughputs(&self, _: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
            let per = match t {
                Throughput::Elements(n) | Throughput::Bytes(n) | Throughput::BytesDecimal(n) => {
                    *n as f64
                }
                Throughput::ElementsAndBytes { elements, .. } => *elements as f64,
                Throughput::Bits(n) => *n as f64,
            };
            values.iter_mut().for_each(|v| *v = per * 1e9 / *v);
            "elem/s (cpu)"
        }
        fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
            "ns"
        }
    }

    pub fn cpu(c: &mut Criterion<ThreadCpuTime>) {
        super::algorithms(&mut c.benchmark_group("cpu"));
    }
}

#[cfg(unix)]
criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(cpu::ThreadCpuTime);
    targets = cpu::cpu
}

#[cfg(unix)]
criterion_main!(wall_time, cpu_time);
#[cfg(not(unix))]
criterion_main!(wall_time);
