//! Brute-force check of minimality: a discretised linear programme on the snap.
//!
//! On N equal steps of a horizon T the snap is constant per step, |u_k| ≤ s; the states at the
//! nodes follow exactly (x_{k+1} = Φ x_k + Γ u_k, the Taylor map of one step); |λ̇|, |λ̈|, |λ⃛|
//! are bounded at every node; the motion starts at rest and ends with λ̇ = λ̈ = λ⃛ = 0. The LP
//! maximises λ(T). If even that maximum falls short of D at T = (1 − δ)·T_f, no bounded-snap
//! motion reaches D in that time, up to the discretisation (O(T/N), well inside δ).
//!
//! The problem is scaled to unit time and distance. Cases: `FLEXTRAJ_LP_CASES` (default 10).

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use common::{log_uniform, random_limits, rng};
use flextraj_profile::{optimal_max_distance, Limits, Profile};

/// Steps of the discretisation.
const STEPS: usize = 400;
/// Relative margin on T.
const DELTA: f64 = 0.01;

/// The largest λ(T) of a bounded-snap rest-to-rest motion on [0, T] (per unit of `d`).
fn max_distance(limits: Limits, d: f64, t: f64) -> f64 {
    // Unit time and distance: each bound scales as T^k / D.
    let bound = [
        limits.v * t / d,
        limits.a * t.powi(2) / d,
        limits.j * t.powi(3) / d,
        limits.s * t.powi(4) / d,
    ];
    let n = STEPS;
    let h = 1.0 / n as f64;
    // Variables: u_0..u_{n-1}, then x_1..x_n with x = [λ, λ̇, λ̈, λ⃛] (x_0 = 0).
    let columns = n + 4 * n;
    let u = |k: usize| k;
    let x = |node: usize, i: usize| n + 4 * (node - 1) + i;
    let (mut rows, mut cols, mut vals, mut rhs) = (vec![], vec![], vec![], vec![]);
    let mut row = 0;
    // Dynamics: x_{k+1} − Φ x_k − Γ u_k = 0.
    let phi = [
        [1.0, h, h * h / 2.0, h.powi(3) / 6.0],
        [0.0, 1.0, h, h * h / 2.0],
        [0.0, 0.0, 1.0, h],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let gamma = [h.powi(4) / 24.0, h.powi(3) / 6.0, h * h / 2.0, h];
    // Variables and rows are scaled by the magnitude each state can reach in unit time, the
    // smaller of its bound and that of the derivative above it (λ by 1): the bounds span ten
    // orders of magnitude, and unscaled the solver loses the inactive ones.
    let jerk = bound[2].min(bound[3]);
    let accel = bound[1].min(jerk);
    let scale = [1.0, bound[0].min(accel), accel, jerk];
    for k in 0..n {
        for i in 0..4 {
            rows.push(row);
            cols.push(x(k + 1, i));
            vals.push(1.0);
            if k > 0 {
                for (m, &coefficient) in phi[i].iter().enumerate() {
                    if coefficient != 0.0 {
                        rows.push(row);
                        cols.push(x(k, m));
                        vals.push(-coefficient * scale[m] / scale[i]);
                    }
                }
            }
            rows.push(row);
            cols.push(u(k));
            vals.push(-gamma[i] * bound[3] / scale[i]);
            rhs.push(0.0);
            row += 1;
        }
    }
    // Rest at the end.
    for i in 1..4 {
        rows.push(row);
        cols.push(x(n, i));
        vals.push(1.0);
        rhs.push(0.0);
        row += 1;
    }
    let equalities = row;
    // Bounds: ±u_k ≤ s (u is scaled by s itself), ±x_k,i ≤ bound_i.
    for k in 0..n {
        for sign in [1.0, -1.0] {
            rows.push(row);
            cols.push(u(k));
            vals.push(sign);
            rhs.push(1.0);
            row += 1;
        }
    }
    for node in 1..=n {
        for i in 1..4 {
            for sign in [1.0, -1.0] {
                rows.push(row);
                cols.push(x(node, i));
                vals.push(sign);
                rhs.push(bound[i - 1] / scale[i]);
                row += 1;
            }
        }
    }
    let a = CscMatrix::new_from_triplets(row, columns, rows, cols, vals);
    let p = CscMatrix::zeros((columns, columns));
    let mut q = vec![0.0; columns];
    q[x(n, 0)] = -1.0;
    let cones = [ZeroConeT(equalities), NonnegativeConeT(row - equalities)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings).unwrap();
    solver.solve();
    assert!(
        matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "LP status {:?}",
        solver.solution.status
    );
    solver.solution.x[x(n, 0)]
}

fn lp_cases() -> usize {
    std::env::var("FLEXTRAJ_LP_CASES")
        .ok()
        .and_then(|text| text.trim().parse().ok())
        .unwrap_or(10)
}

/// The minimum-time profile is minimal (nothing reaches D in (1 − δ)T_f) and the LP confirms
/// it is not beaten by more than δ either; the recursive one is never shorter.
#[test]
fn optimal_profile_is_minimal_against_the_lp() {
    let mut rng = rng(0x1b_0001);
    for case in 0..lp_cases() {
        let limits = random_limits(&mut rng);
        let d = optimal_max_distance(limits).unwrap() * log_uniform(&mut rng, -3.0, 0.0);
        let label = format!("case {case}: {limits:?}, D = {d}");
        let optimal = Profile::optimal(limits, d).unwrap().duration();
        let recursive = Profile::recursive(limits, d).unwrap().duration();
        let short = max_distance(limits, d, (1.0 - DELTA) * optimal);
        let long = max_distance(limits, d, (1.0 + DELTA) * optimal);
        assert!(short < 1.0, "{label}: LP reaches {short} D in (1 − δ)T_opt");
        assert!(
            long > 1.0,
            "{label}: LP reaches only {long} D in (1 + δ)T_opt"
        );
        assert!(
            recursive >= optimal,
            "{label}: recursive {recursive} < optimal {optimal}"
        );
    }
}

/// Where the velocity limit is active (no finite optimum), the recursive profile is never
/// shorter than the LP's minimum: the LP reaches D within (1 + δ)T_rec. (It may be much
/// longer: the chattering optimum there can be shorter by more than δ.)
#[test]
fn recursive_profile_is_never_shorter_than_the_lp() {
    let mut rng = rng(0x1b_0002);
    for case in 0..lp_cases() {
        let limits = random_limits(&mut rng);
        let d = optimal_max_distance(limits).unwrap() * log_uniform(&mut rng, 0.0, 2.0);
        let label = format!("case {case}: {limits:?}, D = {d}");
        let recursive = Profile::recursive(limits, d).unwrap().duration();
        let long = max_distance(limits, d, (1.0 + DELTA) * recursive);
        assert!(
            long > 1.0,
            "{label}: LP reaches only {long} D in (1 + δ)T_rec"
        );
    }
}

/// η0 of the paper: the recursive T_f against the LP's shortest time (bisection on T).
#[test]
fn paper_limits_against_the_lp() {
    let limits = Limits::new(0.04, 0.05, 0.02, 0.3).unwrap();
    let recursive = Profile::recursive(limits, 1.0).unwrap().duration();
    assert!(max_distance(limits, 1.0, (1.0 - DELTA) * recursive) < 1.0);
    assert!(max_distance(limits, 1.0, recursive) > 1.0 - DELTA);
}
