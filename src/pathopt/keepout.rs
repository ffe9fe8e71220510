//! Collision keep-outs of the path optimiser: the signed distances of the checked body pairs
//! ([`Geometry::pair_distance`]) linearised in the free control points at check points in λ,
//! the phase-1 programme that pushes a colliding path out of collision, and the certified
//! continuous check ([`Geometry::path_clearance`]) that every accepted path must pass.
//!
//! A pair's margin at λ is m(λ) = d(q(λ)) − clearance. Its derivative in control point i,
//! joint j is B_i(λ) ∂d/∂q_j: the B-spline is linear in its control points with the basis
//! functions B_i as weights, and ∂d/∂q_j comes from central differences of the distance query
//! (step 1e-4 rad: parry's distances are accurate to about 5e-8 relative, so the difference
//! error stays near 1e-4 of the gradient).

use super::PathProblem;
use crate::bspline::BSplinePath;
use crate::geometry::{BodyKind, Clearance, Geometry};
use crate::path::{Jet, Path};
use crate::Error;
use clarabel::algebra::CscMatrix;

/// Difference step of a joint angle, rad.
const H_Q: f64 = 1e-4;

/// Uniform check points in λ (the ends included) of every linearisation.
const GRID: usize = 48;

/// What each linearised margin aims for beyond the clearance at the check points, m (added to
/// the continuous check's tolerance): room for the distance between check points.
pub(super) const BUFFER: f64 = 1e-3;

/// A margin enters the programme when it could fall below this, m, within the trust region
/// (to first order).
const ACTIVATION: f64 = 0.05;

/// The checked pairs of a geometry (indices into [`Geometry::pairs`]), `None` when the check
/// is off or no pair is checked: the optimiser then ignores the geometry.
pub(super) fn checked_pairs(geometry: &Geometry) -> Option<Vec<usize>> {
    if !geometry.check() {
        return None;
    }
    let pairs: Vec<usize> = (0..geometry.pairs().len())
        .filter(|&k| geometry.pairs()[k].check)
        .collect();
    (!pairs.is_empty()).then_some(pairs)
}

/// Refuses end configurations that a checked pair leaves closer than its clearance: the
/// optimiser moves only the interior of the path (and, towards a goal pose, the end along the
/// self-motion), so no path between such ends can be clear. The error names the keep-out
/// (or the pair), the end, the distance and the clearance.
pub(super) fn check_ends(
    geometry: &Geometry,
    pairs: &[usize],
    shape: &BSplinePath,
) -> Result<(), Error> {
    let pts = shape.points();
    let ends = [
        (&pts[0], "the start configuration (λ = 0)"),
        (&pts[pts.len() - 1], "the end configuration (λ = 1)"),
    ];
    let mut ws = geometry.distance_workspace();
    let bodies = geometry.bodies();
    for (q, what) in ends {
        for &k in pairs {
            let p = &geometry.pairs()[k];
            let d = geometry.pair_distance(q, k, &mut ws)?;
            if d >= p.clearance {
                continue;
            }
            let (a, b) = (&bodies[p.a], &bodies[p.b]);
            let (item, other) = match (a.kind, b.kind) {
                (BodyKind::KeepOut, _) => (format!("geometry.keep_out '{}'", a.name), &b.name),
                (_, BodyKind::KeepOut) => (format!("geometry.keep_out '{}'", b.name), &a.name),
                _ => (format!("geometry pair '{}'–'{}'", a.name, b.name), &b.name),
            };
            let how = if d < 0.0 {
                format!("overlaps body '{other}' by {:.6} m", -d)
            } else {
                format!("is {d:.6} m from body '{other}'")
            };
            return Err(Error::Invalid {
                item,
                value: format!("{how} at {what} (clearance {} m)", p.clearance),
                expected: "end configurations at least the clearance away from every checked \
                           body (the path optimiser moves only the path between them)"
                    .into(),
            });
        }
    }
    Ok(())
}

/// The certified clearance of a path: the continuous check, and the smallest certified margin
/// over the checked pairs (reported distance − tolerance − clearance, m: ≥ 0 means no checked
/// pair comes closer than its clearance anywhere along the path) with its λ.
#[derive(Clone, Debug)]
pub(super) struct Certified {
    pub clearance: Clearance,
    pub margin: f64,
    pub lambda: f64,
}

pub(super) fn certify(geometry: &Geometry, path: &dyn Path) -> Result<Certified, Error> {
    let clearance = geometry.path_clearance(path)?;
    let tol = clearance.tolerance;
    let (margin, lambda) = clearance
        .pairs
        .iter()
        .filter(|p| p.check)
        .map(|p| (p.distance - tol - p.clearance, p.lambda))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    Ok(Certified {
        clearance,
        margin,
        lambda,
    })
}

/// One linearised margin: m + g·Δx ≥ 0 (g over the free coordinates; `m` net of the buffer).
pub(super) struct Row {
    pub m: f64,
    pub g: Vec<f64>,
}

/// The check points of a linearisation: the uniform grid, the λ where each pair of the last
/// certification is closest, and the λ of earlier failed certifications.
pub(super) fn lambdas(last: &Certified, extra: &[f64]) -> Vec<f64> {
    let mut l: Vec<f64> = (0..GRID).map(|i| i as f64 / (GRID - 1) as f64).collect();
    l.extend(
        last.clearance
            .pairs
            .iter()
            .filter(|p| p.check)
            .map(|p| p.lambda),
    );
    l.extend_from_slice(extra);
    l.sort_by(f64::total_cmp);
    l.dedup();
    l
}

/// The basis functions B_i(λ) of `shape` (one per control point): each a B-spline of one
/// joint with the unit vector e_i as control points.
fn basis(shape: &BSplinePath, lambda: f64) -> Result<Vec<f64>, Error> {
    let n = shape.len();
    let mut jet = Jet::new(1);
    (0..n)
        .map(|i| {
            let pts: Vec<Vec<f64>> = (0..n).map(|k| vec![f64::from(u8::from(k == i))]).collect();
            let b = BSplinePath::new(shape.degree(), shape.knots(), &pts).map_err(|e| {
                Error::Invalid {
                    item: "path basis".into(),
                    value: e.to_string(),
                    expected: "a valid B-spline".into(),
                }
            })?;
            b.eval(lambda, &mut jet);
            Ok(jet.order(0)[0])
        })
        .collect()
}

/// The linearised margins of the checked `pairs` along the path of control points `x` at the
/// check points `lambdas`: those that could come within [`ACTIVATION`] of the buffer inside
/// the trust region of radius `radius` (Δx = ρ ξ, |ξ| ≤ 1), with g already in ξ.
#[allow(clippy::too_many_arguments)]
pub(super) fn linearise(
    geometry: &Geometry,
    pairs: &[usize],
    shape: &BSplinePath,
    x: &[f64],
    free: &[usize],
    lambdas: &[f64],
    radius: f64,
) -> Result<Vec<Row>, Error> {
    use rayon::prelude::*;
    let path = shape.with_points_flat(x).map_err(|e| Error::Invalid {
        item: "path of free shape".into(),
        value: e.to_string(),
        expected: "a valid B-spline".into(),
    })?;
    let dof = path.dof();
    let tol = geometry.tolerance();
    let per_point: Vec<Result<Vec<Row>, Error>> = lambdas
        .par_iter()
        .map(|&l| {
            let mut ws = geometry.distance_workspace();
            let mut jet = Jet::new(dof);
            path.eval(l, &mut jet);
            let q0 = jet.order(0).to_vec();
            let b = basis(shape, l)?;
            let mut rows = Vec::new();
            let mut q = q0.clone();
            for &k in pairs {
                let d0 = geometry.pair_distance(&q0, k, &mut ws)?;
                let mut dq = vec![0.0; dof];
                for j in 0..dof {
                    q[j] = q0[j] + H_Q;
                    let dp = geometry.pair_distance(&q, k, &mut ws)?;
                    q[j] = q0[j] - H_Q;
                    let dm = geometry.pair_distance(&q, k, &mut ws)?;
                    q[j] = q0[j];
                    dq[j] = (dp - dm) / (2.0 * H_Q);
                }
                let m = d0 - geometry.pairs()[k].clearance - tol - BUFFER;
                let g: Vec<f64> = free
                    .iter()
                    .map(|&idx| radius * b[idx / dof] * dq[idx % dof])
                    .collect();
                let reach: f64 = g.iter().map(|v| v.abs()).sum();
                if m - reach < ACTIVATION {
                    rows.push(Row { m, g });
                }
            }
            Ok(rows)
        })
        .collect();
    let mut rows = Vec::new();
    for r in per_point {
        rows.extend(r?);
    }
    Ok(rows)
}

/// Weight of ½|ξ|² in the phase-1 objective, m per unit step²: small against the margins'
/// gradients (a unit step in the trust region moves a margin by centimetres), so the margin
/// comes first and the length of the step second.
const STEP_WEIGHT: f64 = 1e-4;

/// The phase-1 step: maximise the smallest linearised margin t (up to [`BUFFER`] beyond the
/// aim) over the trust region and the joint box, m + g·ξ ≥ t for every row, by the shortest
/// step that does so (objective −t + ½ w |ξ|²). Returns the new control points, or `None`
/// when the programme fails.
pub(super) fn phase1_step(
    problem: &PathProblem,
    rows: &[Row],
    x: &[f64],
    free: &[usize],
    radius: f64,
) -> Option<Vec<f64>> {
    if rows.is_empty() {
        return None;
    }
    let dof = problem.lower.len();
    let nf = free.len();
    let n = nf + 1;
    let (mut ri, mut ci, mut vals, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for row in rows {
        // t − g·ξ ≤ m
        let r = rhs.len();
        for (k, &g) in row.g.iter().enumerate() {
            if g != 0.0 {
                ri.push(r);
                ci.push(k);
                vals.push(-g);
            }
        }
        ri.push(r);
        ci.push(nf);
        vals.push(1.0);
        rhs.push(row.m);
    }
    for (k, &idx) in free.iter().enumerate() {
        let j = idx % dof;
        let hi = ((problem.upper[j] - x[idx]) / radius).min(1.0);
        let lo = ((x[idx] - problem.lower[j]) / radius).min(1.0);
        ri.push(rhs.len());
        ci.push(k);
        vals.push(1.0);
        rhs.push(hi.max(0.0));
        ri.push(rhs.len());
        ci.push(k);
        vals.push(-1.0);
        rhs.push(lo.max(0.0));
    }
    ri.push(rhs.len());
    ci.push(nf);
    vals.push(1.0);
    rhs.push(BUFFER);
    let m = rhs.len();
    let a = CscMatrix::new_from_triplets(m, n, ri, ci, vals);
    // A small weight on the step: among the steps that reach the cap, the shortest (an
    // interior-point solver would otherwise return the middle of the optimal face, moving
    // every coordinate far for nothing).
    let p = CscMatrix::new_from_triplets(
        n,
        n,
        (0..nf).collect(),
        (0..nf).collect(),
        vec![STEP_WEIGHT; nf],
    );
    super::linearise::trust_region_step(problem, x, free, radius, &p, &a, &rhs).map(|s| s.0)
}
