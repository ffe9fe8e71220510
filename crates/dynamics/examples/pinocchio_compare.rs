//! The Rust half of `scripts/compare-pinocchio.sh`: writes the case-study model (the merged
//! chain with the payload folded into its body, the base, the mount) and one state to a text
//! file for `benches/pinocchio/compare.cpp`, with this crate's mass matrices at that state (the
//! C++ side checks that it built the same model), then times CRBA, the floating-base mass
//! matrix, RNEA and ABA on the calling thread's CPU clock and prints one line per algorithm:
//! `name nanoseconds_per_call`.
//!
//! `cargo run --release -p flextraj-dynamics --example pinocchio_compare -- MODEL_FILE`

#[path = "../tests/common/mod.rs"]
mod common;

use flextraj_dynamics::algorithms::{crba, floating_mass_matrix, forward_dynamics, rnea};
use flextraj_dynamics::{Inertia, Transform, Workspace};
use std::fmt::Write as _;
use std::hint::black_box;

/// q, q̇, q̈ and τ of `benches/dynamics.rs`.
const QD: [f64; 7] = [0.05, -0.03, 0.04, 0.02, -0.05, 0.03, 0.06];
const QDD: [f64; 7] = [0.1, -0.2, 0.15, 0.05, -0.1, 0.2, 0.3];
const TAU: [f64; 7] = [5.0, -3.0, 2.0, 4.0, -1.0, 1.5, 0.5];

fn pose(out: &mut String, x: &Transform) {
    for v in x
        .rotation()
        .transpose()
        .iter()
        .chain(x.translation().iter())
    {
        write!(out, " {v:e}").unwrap();
    }
}

fn inertia(out: &mut String, i: &Inertia) {
    let (c, ic) = (i.com(), i.inertia_com());
    write!(out, " {:e}", i.mass()).unwrap();
    for v in c.iter() {
        write!(out, " {v:e}").unwrap();
    }
    for (r, s) in [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)] {
        write!(out, " {:e}", ic[(r, s)]).unwrap();
    }
}

/// Thread CPU time, ns.
fn cpu_ns() -> u64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into `t`, which outlives the call.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime failed");
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

/// The least CPU time per call over 15 rounds of `calls` calls, ns (the least is the one other
/// jobs on the machine disturbed least).
fn time(calls: u32, mut f: impl FnMut()) -> f64 {
    (0..15)
        .map(|_| {
            let start = cpu_ns();
            for _ in 0..calls {
                f();
            }
            (cpu_ns() - start) as f64 / calls as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let file = std::env::args()
        .nth(1)
        .expect("usage: pinocchio_compare MODEL_FILE");
    let model = common::case_study();
    let mut ws = Workspace::new(&model);
    let q = common::Q_A;
    let mut text = String::new();
    let joints = model.chain().joints();
    writeln!(text, "joints {}", joints.len()).unwrap();
    text.push_str("base");
    inertia(&mut text, &model.base().inertia);
    text.push_str("\nmount");
    pose(&mut text, &model.base().root_pose);
    text.push('\n');
    for (i, j) in joints.iter().enumerate() {
        write!(text, "joint {}", j.parent.map_or(-1, |p| p as i64)).unwrap();
        pose(&mut text, &j.origin);
        for v in j.axis.iter() {
            write!(text, " {v:e}").unwrap();
        }
        inertia(&mut text, model.body_inertia(i));
        text.push('\n');
    }
    for (name, v) in [("q", &q), ("qd", &QD), ("qdd", &QDD), ("tau", &TAU)] {
        text.push_str(name);
        for x in v.iter() {
            write!(text, " {x:e}").unwrap();
        }
        text.push('\n');
    }
    let m = crba(&model, &mut ws, &q).unwrap().clone();
    text.push_str("crba");
    for v in m.iter() {
        write!(text, " {v:e}").unwrap();
    }
    text.push('\n');
    let tau = rnea(&model, &mut ws, &q, &QD, &QDD).unwrap().clone();
    text.push_str("rnea");
    for v in tau.iter() {
        write!(text, " {v:e}").unwrap();
    }
    text.push('\n');
    let total = floating_mass_matrix(&model, &mut ws, &q).unwrap().matrix()[(3, 3)];
    writeln!(text, "system_mass {total:e}").unwrap();
    std::fs::write(&file, text).expect("write the model file");

    let calls = 20_000;
    let rows = [
        (
            "crba",
            time(calls, || {
                black_box(crba(&model, &mut ws, black_box(&q)).unwrap()[(0, 0)]);
            }),
        ),
        (
            "floating_crba",
            time(calls, || {
                black_box(
                    floating_mass_matrix(&model, &mut ws, black_box(&q))
                        .unwrap()
                        .matrix()[(0, 0)],
                );
            }),
        ),
        (
            "rnea",
            time(calls, || {
                black_box(rnea(&model, &mut ws, black_box(&q), &QD, &QDD).unwrap()[0]);
            }),
        ),
        (
            "aba",
            time(calls, || {
                black_box(forward_dynamics(&model, &mut ws, black_box(&q), &QD, &TAU).unwrap()[0]);
            }),
        ),
    ];
    for (name, ns) in rows {
        println!("{name} {ns:.1}");
    }
}
