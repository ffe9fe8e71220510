//! Rigid-body terms along a fixed path, as functions of the path variable λ alone.
//!
//! Along q(λ) the joint rates are q̇ = q′ λ̇ and q̈ = q′ λ̈ + q″ λ̇². Inverse dynamics is linear in
//! q̈ and quadratic in q̇, so every rigid-body output y (the joint torques τ, and for a controlled
//! base the hold wrench f_b) takes the form
//!
//! ```text
//! y(t) = A(λ) λ̈ + B(λ) λ̇² + G(λ)
//! A(λ) = ID(q, 0, q′)        (gravity off)
//! B(λ) = ID(q, q′, q″)       (gravity off)
//! G(λ) = ID(q, 0, 0)         (gravity only; zero in orbit)
//! ```
//!
//! For a free-floating base that starts at rest the same holds with ID the free-floating
//! inverse dynamics at zero system momentum, whose base twist −M_b⁻¹ M_br q̇ is linear in q̇
//! (gravity has no effect on the internal motion of a free-falling system, so G = 0 there).
//! A base that moves at t = 0 adds torques that depend on its pose, hence on the time law:
//! [`crate::moving_base`].
//!
//! A, B and G depend on the path only, not on the time law, so they are computed once per path
//! and reused for every candidate η of the optimiser. They are stored as adaptive piecewise
//! Chebyshev interpolants ([`crate::chebyshev`]) with breaks at the path's knots, which also
//! give A′, A″, B′, B″, G′, G″ (′ = d/dλ) exactly. The time derivatives then follow:
//!
//! ```text
//! ẏ = A′ λ̇ λ̈ + A λ⃛ + B′ λ̇³ + 2 B λ̇ λ̈ + G′ λ̇
//! ÿ = A″ λ̇² λ̈ + A′ (λ̈² + 2 λ̇ λ⃛) + A λ⁗ + B″ λ̇⁴ + 5 B′ λ̇² λ̈ + 2 B (λ̈² + λ̇ λ⃛)
//!     + G″ λ̇² + G′ λ̈
//! ```
//!
//! ÿ is what the motor torque needs (through q̈_m ∝ v̈ when b_l = 0), and it is exact here, not a
//! finite difference.
//!
//! # Cost in the number of waypoints
//!
//! The fit is done knot interval by knot interval, so its cost is linear in the number of
//! waypoints as long as each interval needs a bounded number of pieces. Inverse dynamics sums
//! large terms that cancel, so A and B carry rounding noise: the adaptive fit used to split
//! a noisy interval down to its minimum width (1e-6), thousands of pieces per waypoint. It now
//! stops at the noise plateau ([`crate::chebyshev`]). `flextraj plan` of the free-floating case
//! study with pseudo-random waypoints within ±0.3 rad (2 cores, load average ≈ 10):
//!
//! | waypoints | before: time, peak memory | after |
//! |---|---|---|
//! | 75 | 18.4 s, 285 MB | 1.3 s, 28 MB |
//! | 150 | 41.2 s, 612 MB | 2.5 s, 47 MB |
//! | 300 | 94.3 s, 1.30 GB | 5.1 s, 85 MB |
//! | 600 | 122 s, 2.11 GB | 11.8 s, 155 MB |
//! | 1,200 | — | 20.8 s, 282 MB |
//! | 300 smooth (slow sines) | 1.6 s, 35 MB | 0.55 s, 22 MB |
//! | 1,200 smooth | 5.9 s, 97 MB | 1.5 s, 31 MB |
//!
//! About 75 pieces of degree 8 per random knot interval remain (their dynamics vary fast), so
//! the number of waypoints is bounded by [`crate::limits::MAX_WAYPOINTS`].

use crate::chebyshev::{Chebyshev, FitSettings};
use crate::path::{Jet, Path};

/// One rigid-body evaluation at a path point: `(q, q̇, q̈, gravity_on, y_out)` writes the
/// `dim` outputs (joint torques first, then any base wrench).
pub trait RigidEval {
    /// Number of outputs.
    fn dim(&self) -> usize;
    /// Writes the outputs for the state (q, q̇, q̈), with or without gravity.
    fn eval(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], gravity: bool, out: &mut [f64]);
}

/// The terms A, B and G of every rigid-body output along a path (module doc).
///
/// Only the joint torques (the first [`Path::dof`] outputs) need time derivatives (the motor
/// torque takes ÿ); the base wrench is needed as a value. The interpolant of A and B holds its
/// components as `[A_joints, B_joints, A_wrench, B_wrench]`, with derivative series for the
/// first two groups only ([`Chebyshev::fit_with_derivatives`]: the same pieces and coefficients
/// as a fit of all of them).
#[derive(Clone, Debug)]
pub struct PathDynamics {
    dim: usize,
    /// Joint outputs (the first `joints` of the `dim`).
    joints: usize,
    /// A and B: components `[A_0..A_n, B_0..B_n, A_n..A_dim, B_n..B_dim]` (n = `joints`).
    ab: Chebyshev,
    /// G, when gravity acts; derivatives of the joint outputs.
    g: Option<Chebyshev>,
}

/// Scratch buffers for [`PathDynamics::eval`]; build once with [`PathDynamics::scratch`].
#[derive(Clone, Debug)]
pub struct PathDynScratch {
    ab: Vec<f64>,
    g: Vec<f64>,
}

/// y of every output and ẏ, ÿ of the joint outputs at one instant.
#[derive(Clone, Debug)]
pub struct OutputJet {
    /// y, one entry per output (joint torques, then any base wrench).
    pub y: Vec<f64>,
    /// ẏ of the joint torques.
    pub y_d1: Vec<f64>,
    /// ÿ of the joint torques.
    pub y_d2: Vec<f64>,
}

impl OutputJet {
    /// Zeros for `dim` outputs of which the first `joints` are joint torques.
    pub fn new(dim: usize, joints: usize) -> Self {
        Self {
            y: vec![0.0; dim],
            y_d1: vec![0.0; joints],
            y_d2: vec![0.0; joints],
        }
    }
}

impl PathDynamics {
    /// Fits A, B (and G when `with_gravity`) along `path`, smooth between consecutive `breaks`
    /// (0 and 1 included). `rigid` evaluates the inverse dynamics; its first [`Path::dof`]
    /// outputs are the joint torques.
    pub fn fit<R: RigidEval>(
        path: &dyn Path,
        breaks: &[f64],
        rigid: &mut R,
        with_gravity: bool,
    ) -> Self {
        let n = path.dof();
        let dim = rigid.dim();
        let joints = n.min(dim);
        let wrench = dim - joints;
        let mut jet = Jet::new(n);
        let zeros = vec![0.0; n];
        let mut out = vec![0.0; dim];
        // Degree at most 8 per piece: evaluation costs in proportion to the degree, so more
        // pieces of lower degree are cheaper per sample (measured on the case study: the sampled
        // plan 7.5 ms with one piece of degree 32, 4.9 ms with pieces of degree 8), and the fit
        // is done once per path (0.6–1.9 ms).
        let settings = FitSettings {
            max_degree: 8,
            ..FitSettings::default()
        };
        // [A_joints, B_joints, A_wrench, B_wrench] from the outputs of A (`a`) and B (`b`).
        let place = |y: &mut [f64], a: bool, out: &[f64]| {
            let (j0, w0) = if a {
                (0, 2 * joints)
            } else {
                (joints, 2 * joints + wrench)
            };
            y[j0..j0 + joints].copy_from_slice(&out[..joints]);
            y[w0..w0 + wrench].copy_from_slice(&out[joints..]);
        };
        let ab =
            Chebyshev::fit_with_derivatives(breaks, 2 * dim, 2 * joints, settings, |lambda, y| {
                path.eval(lambda, &mut jet);
                rigid.eval(jet.order(0), &zeros, jet.order(1), false, &mut out);
                place(y, true, &out);
                rigid.eval(jet.order(0), jet.order(1), jet.order(2), false, &mut out);
                place(y, false, &out);
            });
        let g = with_gravity.then(|| {
            Chebyshev::fit_with_derivatives(breaks, dim, joints, settings, |lambda, y| {
                path.eval(lambda, &mut jet);
                rigid.eval(jet.order(0), &zeros, &zeros, true, y);
            })
        });
        Self { dim, joints, ab, g }
    }

    /// Number of outputs.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of joint outputs (the first ones), whose time derivatives [`Self::eval`] gives.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// Size of the interpolants: (pieces, largest number of coefficients).
    pub fn size(&self) -> (usize, usize) {
        self.ab.size()
    }

    /// An output jet sized for [`Self::eval`].
    pub fn output(&self) -> OutputJet {
        OutputJet::new(self.dim, self.joints)
    }

    /// Scratch buffers for [`Self::eval`].
    pub fn scratch(&self) -> PathDynScratch {
        PathDynScratch {
            ab: vec![0.0; self.ab.scratch_len()],
            g: vec![0.0; self.g.as_ref().map_or(0, |g| g.scratch_len())],
        }
    }

    /// y of every output, ẏ and ÿ of the joint outputs, for the time-law state `lam` =
    /// [λ, λ̇, λ̈, λ⃛, λ⁗], into `out` (from [`Self::output`]). Allocation-free.
    pub fn eval(&self, lam: &[f64; 5], s: &mut PathDynScratch, out: &mut OutputJet) {
        let [l, l1, l2, l3, l4] = *lam;
        let (d, n) = (self.dim, self.joints);
        let w = d - n;
        // Lanes: values [A_j, B_j, A_w, B_w], then A_j′, B_j′, then A_j″, B_j″.
        let lanes = self.ab.eval_lanes(l, &mut s.ab);
        let (l1s, l2s) = (l1 * l1, l2 * l2);
        // Slices of exactly n entries: the loops below run without bounds checks.
        let (a, b) = (&lanes[..n], &lanes[n..2 * n]);
        let (aw, bw) = (&lanes[2 * n..2 * n + w], &lanes[2 * n + w..2 * d]);
        let (a1, b1) = (&lanes[2 * d..2 * d + n], &lanes[2 * d + n..2 * d + 2 * n]);
        let (a2, b2) = (
            &lanes[2 * d + 2 * n..2 * d + 3 * n],
            &lanes[2 * d + 3 * n..2 * d + 4 * n],
        );
        let (y, y1, y2) = (&mut out.y[..n], &mut out.y_d1[..n], &mut out.y_d2[..n]);
        for i in 0..n {
            y[i] = a[i] * l2 + b[i] * l1s;
            y1[i] = a1[i] * l1 * l2 + a[i] * l3 + b1[i] * l1s * l1 + 2.0 * b[i] * l1 * l2;
            y2[i] = a2[i] * l1s * l2
                + a1[i] * (l2s + 2.0 * l1 * l3)
                + a[i] * l4
                + b2[i] * l1s * l1s
                + 5.0 * b1[i] * l1s * l2
                + 2.0 * b[i] * (l2s + l1 * l3);
        }
        for ((y, a), b) in out.y[n..d].iter_mut().zip(aw).zip(bw) {
            *y = a * l2 + b * l1s;
        }
        if let Some(g) = &self.g {
            // Lanes: G (d values), G′ and G″ of the joint outputs.
            let lanes = g.eval_lanes(l, &mut s.g);
            for (y, g) in out.y.iter_mut().zip(&lanes[..d]) {
                *y += g;
            }
            let (g1, g2) = (&lanes[d..d + n], &lanes[d + n..d + 2 * n]);
            let (y1, y2) = (&mut out.y_d1[..n], &mut out.y_d2[..n]);
            for i in 0..n {
                y1[i] += g1[i] * l1;
                y2[i] += g2[i] * l1s + g1[i] * l2;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::JointLine;

    /// A made-up "inverse dynamics" with the right structure: y = M(q) q̈ + c(q, q̇) + g(q).
    struct Toy;
    impl RigidEval for Toy {
        fn dim(&self) -> usize {
            2
        }
        fn eval(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], gravity: bool, out: &mut [f64]) {
            let m11 = 2.0 + q[1].cos();
            let m12 = 0.5 + 0.3 * q[0].sin();
            let m22 = 1.0 + 0.1 * q[0] * q[0];
            let c0 = q[1].sin() * qd[0] * qd[1] + 0.2 * qd[1] * qd[1];
            let c1 = -0.4 * q[0].cos() * qd[0] * qd[0];
            let (g0, g1) = if gravity {
                (9.81 * q[0].cos(), 3.0 * (q[0] + q[1]).sin())
            } else {
                (0.0, 0.0)
            };
            out[0] = m11 * qdd[0] + m12 * qdd[1] + c0 + g0;
            out[1] = m12 * qdd[0] + m22 * qdd[1] + c1 + g1;
        }
    }

    /// A smooth time law (not a profile): λ(t) = (1 − cos t)/2 on t ∈ [0, π].
    fn lam(t: f64) -> [f64; 5] {
        [
            0.5 * (1.0 - t.cos()),
            0.5 * t.sin(),
            0.5 * t.cos(),
            -0.5 * t.sin(),
            -0.5 * t.cos(),
        ]
    }

    #[test]
    fn outputs_and_time_derivatives_match_direct_evaluation() {
        let path = JointLine::new(&[0.2, -0.5], &[1.1, 0.7]).unwrap();
        let pd = PathDynamics::fit(&path, &[0.0, 1.0], &mut Toy, true);
        let mut s = pd.scratch();
        let mut out = pd.output();
        let direct = |t: f64| {
            let l = lam(t);
            let mut jet = Jet::new(2);
            path.eval(l[0], &mut jet);
            let q = jet.order(0).to_vec();
            let qd: Vec<f64> = jet.order(1).iter().map(|x| x * l[1]).collect();
            let qdd: Vec<f64> = jet.order(1).iter().map(|x| x * l[2]).collect();
            let mut y = [0.0; 2];
            Toy.eval(&q, &qd, &qdd, true, &mut y);
            y
        };
        for k in 1..30 {
            let t = k as f64 * 0.1;
            pd.eval(&lam(t), &mut s, &mut out);
            let y = direct(t);
            let h = 1e-3;
            let (yp, ym) = (direct(t + h), direct(t - h));
            for i in 0..2 {
                assert!((out.y[i] - y[i]).abs() < 1e-12, "y[{i}] at t={t}");
                let fd1 = (yp[i] - ym[i]) / (2.0 * h);
                let fd2 = (yp[i] - 2.0 * y[i] + ym[i]) / (h * h);
                assert!(
                    (out.y_d1[i] - fd1).abs() < 1e-5,
                    "ẏ[{i}] at t={t}: {} vs {fd1}",
                    out.y_d1[i]
                );
                assert!(
                    (out.y_d2[i] - fd2).abs() < 1e-4,
                    "ÿ[{i}] at t={t}: {} vs {fd2}",
                    out.y_d2[i]
                );
            }
        }
    }
}
