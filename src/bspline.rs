//! The clamped B-spline path: q(λ) = Σᵢ Nᵢ,ₚ(λ) Pᵢ on a knot vector clamped at 0 and 1, the
//! path of free shape that the path optimiser ([`crate::pathopt`]) moves.
//!
//! # Why this form
//!
//! - **Smoothness.** With degree p ≥ 5 and simple interior knots every joint is C^{p−1} ⊇ C⁴:
//!   the motor torque, which needs q⁗ (see [`crate::path`]), stays continuous along the path.
//! - **Ends.** A clamped knot vector (p + 1 equal knots at each end) makes the curve start at
//!   the first control point and end at the last: the end configurations are fixed by fixing
//!   two control points, and every interior one is free.
//! - **Joint limits.** Each piece is a convex combination of p + 1 consecutive control points
//!   (Nᵢ,ₚ ≥ 0, Σ Nᵢ,ₚ = 1), so control points within [lower, upper] keep the whole path within
//!   them for every λ ([`BSplinePath::hull_within`]): a sufficient condition in continuous λ, and
//!   linear in the optimiser's variables. A spline whose control points leave the box is
//!   checked by the default [`Path::first_exit`] (2048 samples, crossings and extrema refined).
//! - **The line is one of them.** B-splines reproduce linear functions: control points at the
//!   Greville abscissae ξᵢ = (t_{i+1} + … + t_{i+p}) / p of the line, Pᵢ = q_a + ξᵢ (q_b − q_a),
//!   give q_a + λ (q_b − q_a) exactly, with the same parametrisation ([`BSplinePath::line`]), so a
//!   search started there starts from the fixed path's optimum.
//!
//! # Evaluation
//!
//! The k-th derivative of a B-spline of degree p is a B-spline of degree p − k on the same
//! knots, with control points P⁽ᵏ⁾ᵢ = (p − k + 1) (P⁽ᵏ⁻¹⁾ᵢ₊₁ − P⁽ᵏ⁻¹⁾ᵢ) / (t_{i+p+1} − t_{i+k})
//! (computed once). At λ the non-zero basis functions of degrees p, p − 1, …, p − 4 come out of
//! one triangular Cox–de Boor recursion; each order of the [`Jet`] is then a sum of p + 1 − k
//! terms per joint. Written by hand (about 40 lines of recursion): the B-spline crates on
//! crates.io evaluate one point at a time with allocation and no derivative control points.

use crate::path::{Jet, Path};

/// Highest degree supported (stack buffers of the recursion).
pub const MAX_DEGREE: usize = 9;

/// Lowest degree accepted: C⁴ with simple knots.
pub const MIN_DEGREE: usize = 5;

/// Errors of a B-spline path, each naming the item and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BSplineError {
    /// Degree outside [MIN_DEGREE, MAX_DEGREE].
    #[error(
        "degree {0}, expected {MIN_DEGREE} to {MAX_DEGREE} (C⁴ needs degree ≥ 5 with simple knots)"
    )]
    Degree(usize),
    /// Too few control points for the degree.
    #[error("{got} control points, expected at least {min} for degree {degree}")]
    ControlPoints {
        /// Given.
        got: usize,
        /// Degree + 1.
        min: usize,
        /// The degree.
        degree: usize,
    },
    /// A control point with the wrong number of joints or a non-finite value.
    #[error("control point {index}: {message}")]
    ControlPoint {
        /// Its index.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// The knot vector is not clamped, rising, with simple interior knots.
    #[error("knots: {0}")]
    Knots(String),
}

/// A clamped B-spline path in joint space (module doc). Immutable once built.
#[derive(Clone, Debug, PartialEq)]
pub struct BSplinePath {
    degree: usize,
    dof: usize,
    knots: Vec<f64>,
    /// Control points, point-major (`i * dof + j`).
    points: Vec<f64>,
    /// Derivative control points of orders 1 to 4, point-major, each one point shorter.
    derivs: [Vec<f64>; 4],
    /// Distinct knots, 0 and 1 included.
    breaks: Vec<f64>,
}

impl BSplinePath {
    /// A B-spline of `degree` on `knots` (length n + degree + 1, clamped: degree + 1 zeros and
    /// ones, simple rising interior knots) with `n` control points of one value per joint.
    pub fn new(degree: usize, knots: &[f64], points: &[Vec<f64>]) -> Result<Self, BSplineError> {
        if !(MIN_DEGREE..=MAX_DEGREE).contains(&degree) {
            return Err(BSplineError::Degree(degree));
        }
        let n = points.len();
        if n < degree + 1 {
            return Err(BSplineError::ControlPoints {
                got: n,
                min: degree + 1,
                degree,
            });
        }
        let dof = points[0].len();
        for (index, p) in points.iter().enumerate() {
            if p.len() != dof || dof == 0 {
                return Err(BSplineError::ControlPoint {
                    index,
                    message: format!(
                        "{} joint values, expected {} (as control point 0, at least 1)",
                        p.len(),
                        dof.max(1)
                    ),
                });
            }
            if let Some((j, x)) = p.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(BSplineError::ControlPoint {
                    index,
                    message: format!("joint {j}: {x}, expected a finite angle"),
                });
            }
        }
        if knots.len() != n + degree + 1 {
            return Err(BSplineError::Knots(format!(
                "{} knots for {n} control points of degree {degree}, expected {}",
                knots.len(),
                n + degree + 1
            )));
        }
        for k in 0..=degree {
            if knots[k] != 0.0 || knots[n + k] != 1.0 {
                return Err(BSplineError::Knots(format!(
                    "expected {} zeros first and {} ones last (a clamped spline on [0, 1]), got {:?}",
                    degree + 1,
                    degree + 1,
                    knots
                )));
            }
        }
        for i in degree..n {
            let (a, b) = (knots[i], knots[i + 1]);
            if !(b.is_finite() && b > a) {
                return Err(BSplineError::Knots(format!(
                    "knot {} = {b} after {a}: expected simple interior knots rising strictly \
                     from 0 to 1",
                    i + 1
                )));
            }
        }
        let flat: Vec<f64> = points.iter().flatten().copied().collect();
        let mut derivs: [Vec<f64>; 4] = Default::default();
        let mut prev = flat.clone();
        for k in 1..=4 {
            let m = n - k;
            let mut d = vec![0.0; m * dof];
            for i in 0..m {
                let span = knots[i + degree + 1] - knots[i + k];
                let f = (degree - k + 1) as f64 / span;
                for j in 0..dof {
                    d[i * dof + j] = f * (prev[(i + 1) * dof + j] - prev[i * dof + j]);
                }
            }
            derivs[k - 1] = d.clone();
            prev = d;
        }
        let breaks = knots[degree..=n].to_vec();
        Ok(Self {
            degree,
            dof,
            knots: knots.to_vec(),
            points: flat,
            derivs,
            breaks,
        })
    }

    /// The uniform clamped knot vector for `n` control points of `degree` (n ≥ degree + 1).
    pub fn uniform_knots(n: usize, degree: usize) -> Vec<f64> {
        let inner = n.saturating_sub(degree + 1);
        let mut k = vec![0.0; degree + 1];
        k.extend((1..=inner).map(|i| i as f64 / (inner + 1) as f64));
        k.extend(std::iter::repeat_n(1.0, degree + 1));
        k
    }

    /// The Greville abscissae of a knot vector: where each control point "sits" in λ.
    pub fn greville(knots: &[f64], degree: usize) -> Vec<f64> {
        let n = knots.len() - degree - 1;
        (0..n)
            .map(|i| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64)
            .collect()
    }

    /// The joint-space line from `q_a` to `q_b` as a B-spline of `n` control points on uniform
    /// knots: exactly q_a + λ (q_b − q_a) (module doc), its last control point q_b as given.
    pub fn line(q_a: &[f64], q_b: &[f64], n: usize, degree: usize) -> Result<Self, BSplineError> {
        Self::through(
            n,
            degree,
            |lambda, out| {
                for j in 0..q_a.len() {
                    out[j] = if lambda == 1.0 {
                        q_b[j]
                    } else {
                        q_a[j] + lambda * (q_b[j] - q_a[j])
                    };
                }
            },
            q_a.len(),
        )
    }

    /// A B-spline of `n` control points on uniform knots with control point i at
    /// `curve(ξᵢ)` (Greville abscissa ξᵢ): exact for a line, and close to any smooth curve; the
    /// ends are the curve's ends.
    pub fn through(
        n: usize,
        degree: usize,
        mut curve: impl FnMut(f64, &mut [f64]),
        dof: usize,
    ) -> Result<Self, BSplineError> {
        if !(MIN_DEGREE..=MAX_DEGREE).contains(&degree) {
            return Err(BSplineError::Degree(degree));
        }
        if n < degree + 1 {
            return Err(BSplineError::ControlPoints {
                got: n,
                min: degree + 1,
                degree,
            });
        }
        let knots = Self::uniform_knots(n, degree);
        let points: Vec<Vec<f64>> = Self::greville(&knots, degree)
            .into_iter()
            .map(|xi| {
                let mut p = vec![0.0; dof];
                curve(xi, &mut p);
                p
            })
            .collect();
        Self::new(degree, &knots, &points)
    }

    /// The same knots and degree with other control points (`points` point-major, as
    /// [`Self::points_flat`]).
    pub fn with_points_flat(&self, points: &[f64]) -> Result<Self, BSplineError> {
        let pts: Vec<Vec<f64>> = points.chunks(self.dof).map(<[f64]>::to_vec).collect();
        Self::new(self.degree, &self.knots, &pts)
    }

    /// Degree p.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knot vector.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Number of control points.
    pub fn len(&self) -> usize {
        self.points.len() / self.dof
    }

    /// Never true (a spline has at least degree + 1 control points).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Control points, point-major (`i * dof + j`).
    pub fn points_flat(&self) -> &[f64] {
        &self.points
    }

    /// Control point `i`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.points[i * self.dof..(i + 1) * self.dof]
    }

    /// Control points, one vector each.
    pub fn points(&self) -> Vec<Vec<f64>> {
        self.points.chunks(self.dof).map(<[f64]>::to_vec).collect()
    }

    /// Whether every control point lies within `[lower, upper]` (then, by the convex-hull
    /// property, the whole path does, for every λ); the worst excursion beyond, rad, as the
    /// second value (≤ 0 when within).
    pub fn hull_within(&self, lower: &[f64], upper: &[f64]) -> (bool, f64) {
        let mut worst = f64::NEG_INFINITY;
        for p in self.points.chunks(self.dof) {
            for j in 0..self.dof {
                worst = worst.max(lower[j] - p[j]).max(p[j] - upper[j]);
            }
        }
        (worst <= 0.0, worst)
    }

    /// The knot span s with t_s ≤ λ < t_{s+1} (the last non-empty one at λ ≥ 1).
    fn span(&self, lambda: f64) -> usize {
        let n = self.len();
        let p = self.degree;
        if lambda >= self.knots[n] {
            return n - 1;
        }
        if lambda <= self.knots[p] {
            return p;
        }
        // Interior knots are few: a binary search over t_p..t_n.
        let (mut lo, mut hi) = (p, n);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if lambda >= self.knots[mid] {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

impl Path for BSplinePath {
    fn dof(&self) -> usize {
        self.dof
    }

    fn breaks(&self) -> Vec<f64> {
        self.breaks.clone()
    }

    fn eval(&self, lambda: f64, out: &mut Jet) {
        let p = self.degree;
        let s = self.span(lambda);
        // levels[d][r] = N_{s−d+r, d}(λ), r = 0..=d.
        let mut levels = [[0.0f64; MAX_DEGREE + 1]; MAX_DEGREE + 1];
        let mut left = [0.0f64; MAX_DEGREE + 1];
        let mut right = [0.0f64; MAX_DEGREE + 1];
        levels[0][0] = 1.0;
        for d in 1..=p {
            left[d] = lambda - self.knots[s + 1 - d];
            right[d] = self.knots[s + d] - lambda;
            let mut saved = 0.0;
            for r in 0..d {
                let temp = levels[d - 1][r] / (right[r + 1] + left[d - r]);
                levels[d][r] = saved + right[r + 1] * temp;
                saved = left[d - r] * temp;
            }
            levels[d][d] = saved;
        }
        let dof = self.dof;
        let orders = out.orders_mut();
        for (k, o) in orders.into_iter().enumerate() {
            o.fill(0.0);
            let basis = &levels[p - k];
            let pts: &[f64] = if k == 0 {
                &self.points
            } else {
                &self.derivs[k - 1]
            };
            // C⁽ᵏ⁾(λ) = Σ_r N_{s−p+k+r, p−k} P⁽ᵏ⁾_{s−p+r}.
            for (r, &b) in basis.iter().enumerate().take(p - k + 1) {
                let i = s - p + r;
                let row = &pts[i * dof..(i + 1) * dof];
                for j in 0..dof {
                    o[j] += b * row[j];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wavy() -> BSplinePath {
        let knots = BSplinePath::uniform_knots(9, 5);
        let pts: Vec<Vec<f64>> = (0..9)
            .map(|i| {
                let x = i as f64;
                vec![0.3 * x.sin(), 0.1 * x * x - 0.4, (0.7 * x).cos()]
            })
            .collect();
        BSplinePath::new(5, &knots, &pts).unwrap()
    }

    #[test]
    fn the_line_is_reproduced_exactly() {
        let (a, b) = ([0.0, -0.6, 1.2], [0.7, -0.85, 1.45]);
        let s = BSplinePath::line(&a, &b, 10, 5).unwrap();
        let mut jet = Jet::new(3);
        for k in 0..=200 {
            let l = k as f64 / 200.0;
            s.eval(l, &mut jet);
            for j in 0..3 {
                let q = a[j] + l * (b[j] - a[j]);
                assert!((jet.order(0)[j] - q).abs() < 1e-14, "q at {l}");
                assert!((jet.order(1)[j] - (b[j] - a[j])).abs() < 1e-12, "q' at {l}");
                for o in 2..5 {
                    assert!(jet.order(o)[j].abs() < 1e-9, "order {o} at {l}");
                }
            }
        }
    }

    #[test]
    fn derivatives_match_differences_and_ends_are_clamped() {
        let s = wavy();
        let mut jet = Jet::new(3);
        s.eval(0.0, &mut jet);
        assert_eq!(jet.order(0), s.point(0));
        s.eval(1.0, &mut jet);
        for j in 0..3 {
            assert!((jet.order(0)[j] - s.point(8)[j]).abs() < 1e-15);
        }
        let h = 1e-5;
        let (mut jp, mut jm) = (Jet::new(3), Jet::new(3));
        for k in 1..50 {
            let l = k as f64 / 50.0 + 0.003;
            s.eval(l, &mut jet);
            s.eval(l + h, &mut jp);
            s.eval(l - h, &mut jm);
            for o in 0..4 {
                for j in 0..3 {
                    let fd = (jp.order(o)[j] - jm.order(o)[j]) / (2.0 * h);
                    let scale = 1.0 + jet.order(o + 1)[j].abs();
                    assert!(
                        (jet.order(o + 1)[j] - fd).abs() < 1e-5 * scale * 10f64.powi(o as i32),
                        "order {} joint {j} at {l}: {} vs {fd}",
                        o + 1,
                        jet.order(o + 1)[j]
                    );
                }
            }
        }
    }

    #[test]
    fn fourth_derivative_is_continuous_across_knots() {
        let s = wavy();
        let (mut a, mut b) = (Jet::new(3), Jet::new(3));
        for &t in &s.breaks()[1..s.breaks().len() - 1] {
            s.eval(t - 1e-10, &mut a);
            s.eval(t + 1e-10, &mut b);
            for o in 0..5 {
                for j in 0..3 {
                    assert!(
                        (a.order(o)[j] - b.order(o)[j]).abs() < 1e-5,
                        "order {o} jumps at knot {t}"
                    );
                }
            }
        }
    }

    #[test]
    fn control_points_in_the_box_keep_the_path_in_it() {
        let s = wavy();
        let lower: Vec<f64> = (0..3)
            .map(|j| (0..9).map(|i| s.point(i)[j]).fold(f64::INFINITY, f64::min))
            .collect();
        let upper: Vec<f64> = (0..3)
            .map(|j| {
                (0..9)
                    .map(|i| s.point(i)[j])
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        assert!(s.hull_within(&lower, &upper).0);
        let mut jet = Jet::new(3);
        for k in 0..=5000 {
            s.eval(k as f64 / 5000.0, &mut jet);
            for j in 0..3 {
                let q = jet.order(0)[j];
                assert!(q >= lower[j] - 1e-15 && q <= upper[j] + 1e-15);
            }
        }
        let tight: Vec<f64> = upper.iter().map(|u| u - 0.01).collect();
        assert!(!s.hull_within(&lower, &tight).0);
    }

    #[test]
    fn bad_input_is_named() {
        let e = BSplinePath::new(5, &[0.0; 6], &[]).unwrap_err().to_string();
        assert!(
            e.contains("0 control points") && e.contains("at least 6"),
            "{e}"
        );
        let e = BSplinePath::line(&[0.0], &[1.0], 6, 3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("degree 3"), "{e}");
        let mut k = BSplinePath::uniform_knots(8, 5);
        k[7] = k[6];
        let pts = vec![vec![0.0]; 8];
        let e = BSplinePath::new(5, &k, &pts).unwrap_err().to_string();
        assert!(e.contains("knot"), "{e}");
    }
}
