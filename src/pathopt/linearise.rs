//! One linearised path step: with the time law's shape held, how far can the control points
//! move within a trust region so that the same law, run faster by a factor 1 + δ, keeps every
//! limit to first order? A linear programme (Clarabel) in (Δx, δ):
//!
//! ```text
//! maximise δ   subject to   sᵢ (rᵢ + gᵢ·Δx + hᵢ δ) ≤ max(target, |rᵢ|)   at every near-active
//!                           check point and channel i,
//!                           mₖ + gₖ·Δx ≥ 0   for every near-active keep-out margin k,
//!                           |Δx_k| ≤ ρ,  lower ≤ x + Δx ≤ upper,  0 ≤ δ ≤ δ_max
//! ```
//!
//! rᵢ is the channel's value over its limit, sᵢ its sign, gᵢ its derivative in the free control
//! points (forward differences: one path-dynamics fit per coordinate), hᵢ its derivative in the
//! speed factor (the physical jet [λ, c λ̇, c² λ̈, c³ λ⃛, c⁴ λ⁗]). The keep-out margins mₖ
//! and their gradients gₖ are those of [`super::keepout::linearise`] (a margin already below its
//! aim may not shrink). The check points are the start,
//! middle and end of every piece of the law. The step's direction is what matters: the caller
//! re-solves the time law along the moved path and keeps the step only when T_f falls.

use super::PathProblem;
use crate::bspline::BSplinePath;
use crate::feedforward::{Feedforward, Instant};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use flextraj_profile::Profile;
use std::sync::Arc;

/// Channels below this ratio at a check point stay out of the programme.
const ACTIVE: f64 = 0.3;

/// Difference step of a control-point coordinate, rad.
const H_X: f64 = 1e-5;

/// Difference step of the speed factor.
const H_C: f64 = 1e-5;

/// The check points of `law`: the jet at the start, middle and end of each piece.
fn check_points(law: &Profile) -> Vec<[f64; 5]> {
    let mut pts = Vec::new();
    for seg in law.segments().iter().filter(|s| s.duration > 0.0) {
        for f in [0.0, 0.5, 1.0] {
            pts.push(seg.state_at(f * seg.duration));
        }
    }
    pts
}

fn scaled(x: &[f64; 5], c: f64) -> [f64; 5] {
    let mut out = *x;
    let mut ci = 1.0;
    for v in out.iter_mut().skip(1) {
        ci *= c;
        *v *= ci;
    }
    out
}

/// Signed ratios of every limited channel at every point, point-major.
fn ratios(problem: &PathProblem, ff: &Feedforward, pts: &[[f64; 5]], c: f64, out: &mut Vec<f64>) {
    let mut scratch = ff.scratch();
    let mut at = Instant::new(ff.dof());
    let inv = problem.constraints.inverse_limits();
    let mut values = vec![0.0; inv.len()];
    out.clear();
    for x in pts {
        ff.eval(&scaled(x, c), &mut scratch, &mut at);
        problem.constraints.values(&at, &mut values);
        out.extend(values.iter().zip(inv).map(|(v, i)| v * i));
    }
}

/// The step of the module doc from control points `x` (point-major; `free` the indices that
/// may move) along `law`: the new control points and the predicted speed gain δ, or `None`
/// when the programme fails.
#[allow(clippy::too_many_arguments)]
pub fn step(
    problem: &PathProblem,
    shape: &BSplinePath,
    x: &[f64],
    free: &[usize],
    law: &Profile,
    radius: f64,
    target: f64,
    keep: &[super::keepout::Row],
    evaluations: &mut usize,
) -> Option<(Vec<f64>, f64)> {
    let pts = check_points(law);
    let dof = crate::path::Path::dof(shape);
    let fit = |points: &[f64]| -> Option<Feedforward> {
        let path = shape.with_points_flat(points).ok()?;
        Feedforward::with_path(problem.model, Arc::new(path), problem.mode).ok()
    };
    let ff = fit(x)?;
    let mut r0 = Vec::new();
    ratios(problem, &ff, &pts, 1.0, &mut r0);
    let active: Vec<usize> = (0..r0.len()).filter(|&i| r0[i].abs() >= ACTIVE).collect();
    if active.is_empty() {
        return None;
    }
    let mut rc = Vec::new();
    ratios(problem, &ff, &pts, 1.0 + H_C, &mut rc);
    let h: Vec<f64> = active.iter().map(|&i| (rc[i] - r0[i]) / H_C).collect();
    // Path sensitivities, one fit per free coordinate (in parallel).
    use rayon::prelude::*;
    let grads: Vec<Option<Vec<f64>>> = free
        .par_iter()
        .map(|&k| {
            let mut xp = x.to_vec();
            xp[k] += H_X;
            let ffp = fit(&xp)?;
            let mut rp = Vec::new();
            ratios(problem, &ffp, &pts, 1.0, &mut rp);
            Some(active.iter().map(|&i| (rp[i] - r0[i]) / H_X).collect())
        })
        .collect();
    *evaluations += free.len() + 1;
    let grads: Vec<Vec<f64>> = grads.into_iter().collect::<Option<_>>()?;
    // Programme in u = [ξ (free, Δx = ρ ξ), δ].
    let nf = free.len();
    let n = nf + 1;
    let (mut rows, mut cols, mut vals, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (a, &i) in active.iter().enumerate() {
        let s = r0[i].signum();
        let row = rhs.len();
        for (k, g) in grads.iter().enumerate() {
            let v = s * g[a] * radius;
            if v != 0.0 {
                rows.push(row);
                cols.push(k);
                vals.push(v);
            }
        }
        rows.push(row);
        cols.push(nf);
        vals.push(s * h[a]);
        rhs.push(target.max(r0[i].abs()) - r0[i].abs());
    }
    // Keep-out margins: −g·ξ ≤ m (g already scaled by ρ).
    for row in keep {
        let r = rhs.len();
        for (k, &g) in row.g.iter().enumerate() {
            if g != 0.0 {
                rows.push(r);
                cols.push(k);
                vals.push(-g);
            }
        }
        rhs.push(row.m.max(0.0));
    }
    for (k, &idx) in free.iter().enumerate() {
        let j = idx % dof;
        let hi = ((problem.upper[j] - x[idx]) / radius).min(1.0);
        let lo = ((x[idx] - problem.lower[j]) / radius).min(1.0);
        rows.push(rhs.len());
        cols.push(k);
        vals.push(1.0);
        rhs.push(hi.max(0.0));
        rows.push(rhs.len());
        cols.push(k);
        vals.push(-1.0);
        rhs.push(lo.max(0.0));
    }
    // A goal pose: the end configuration moves in the null space of the frame's Jacobian
    // (to first order; the caller projects it back onto the pose).
    if let Some((frame, _)) = &problem.goal {
        let n = x.len() / dof;
        let end = &x[(n - 1) * dof..];
        let jac = crate::ik::jacobian(problem.model, frame, end).ok()?;
        for row_j in &jac {
            for sign in [1.0, -1.0] {
                let row = rhs.len();
                for (k, &idx) in free.iter().enumerate() {
                    if idx >= (n - 1) * dof {
                        rows.push(row);
                        cols.push(k);
                        vals.push(sign * radius * row_j[idx - (n - 1) * dof]);
                    }
                }
                rhs.push(1e-9);
            }
        }
    }
    rows.push(rhs.len());
    cols.push(nf);
    vals.push(1.0);
    rhs.push(0.2);
    rows.push(rhs.len());
    cols.push(nf);
    vals.push(-1.0);
    rhs.push(0.0);
    let m = rhs.len();
    let a = CscMatrix::new_from_triplets(m, n, rows, cols, vals);
    let p = CscMatrix::zeros((n, n));
    trust_region_step(problem, x, free, radius, &p, &a, &rhs)
}

/// The trust-region linear programme both path steps share: maximise the last variable t
/// (n = `free.len()` + 1 unknowns, the first `free.len()` the step of the free coordinates
/// in units of `radius`) subject to `a u ≤ rhs` (nonnegative cone) and the quadratic weight `p`;
/// then `x` moved by the step, clamped to the joint limits. `None` when Clarabel finds no
/// solution; otherwise the new point and t.
pub(super) fn trust_region_step(
    problem: &PathProblem,
    x: &[f64],
    free: &[usize],
    radius: f64,
    p: &CscMatrix<f64>,
    a: &CscMatrix<f64>,
    rhs: &[f64],
) -> Option<(Vec<f64>, f64)> {
    // (one joint limit per joint: the coordinates are point-major, `dof` per point)
    let (nf, n, m, dof) = (free.len(), free.len() + 1, rhs.len(), problem.lower.len());
    let mut q = vec![0.0; n];
    q[nf] = -1.0;
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .build()
        .ok()?;
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(p, &q, a, rhs, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    let u = &solver.solution.x;
    let mut out = x.to_vec();
    for (k, &idx) in free.iter().enumerate() {
        let j = idx % dof;
        out[idx] = (x[idx] + radius * u[k]).clamp(problem.lower[j], problem.upper[j]);
    }
    Some((out, u[nf]))
}
