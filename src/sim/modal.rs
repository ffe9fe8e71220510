//! The link springs as a linear part integrated exactly: the locked-motor modes, frozen at a
//! reference configuration, as the linear operator of the exponential RK4 step ([`super::etd`]).
//!
//! About a configuration q₀ with inertia M₀ (the inertia the joints see, [`super::modes`]) the
//! link rows of the elastic system are
//!
//! ```text
//! d/dt [q; q̇] = L [q; q̇] + N(z, t),   L = [ 0        I        ]
//!                                           [ −M₀⁻¹K   −M₀⁻¹B_d ]
//! ```
//!
//! with K = diag(K_i) the joint stiffness and N the rest of the right-hand side (the forward
//! dynamics plus L's share, evaluated exactly at every stage, so nothing is approximated by
//! freezing M₀: only how much of the right-hand side is integrated exactly changes). With the
//! M₀-orthonormal modes Φ of K x = ω² M₀ x (Φᵀ M₀ Φ = I, Φᵀ K Φ = Ω²), L is block diagonal in
//! the modal coordinates η = P q, P = Φᵀ M₀: one 2×2 block [[0, 1], [−ω², −c]] per mode, whose
//! ETDRK4 coefficients come from [`EtdCoefficients`]. B_d is the diagonal of the modal damping
//! ΦᵀBΦ (B = diag(b_l)) mapped back, B_d = M₀ Φ diag(c) P; the off-diagonal modal damping stays
//! in N (zero for b_l = 0, as in the case study).
//!
//! What remains in N varies at the rate of (M(q)⁻¹ − M₀⁻¹)K, small while q stays near q₀, so the
//! step is no longer limited by the fastest spring mode but by how fast the motion changes the
//! inertia. The reference is refreshed whenever a link angle has moved more than
//! [`REFRESH_ANGLE`] from it (see the measured figures in the [simulator docs](super)).
//!
//! Everything is computed in buffers allocated once: the Cholesky factor, the symmetric
//! eigenproblem (cyclic Jacobi), the matrices P, Φ, M₀⁻¹K.

use super::etd::EtdCoefficients;
use crate::scenario::BaseMode;
use flextraj_dynamics::algorithms::{crba, floating_mass_matrix};
use flextraj_dynamics::{Model, Workspace};
use nalgebra::{DMatrix, Matrix2, Vector2, Vector6};

/// Largest link-angle change from the reference configuration before the modes are
/// recomputed, rad.
pub const REFRESH_ANGLE: f64 = 0.01;

/// Why a reference configuration could not be used.
#[derive(Debug)]
pub(crate) enum ModalError {
    Dynamics(flextraj_dynamics::Error),
    NotPositiveDefinite(&'static str),
}

impl std::fmt::Display for ModalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModalError::Dynamics(e) => write!(f, "{e}"),
            ModalError::NotPositiveDefinite(what) => {
                write!(f, "{what} is not numerically positive definite")
            }
        }
    }
}

impl From<flextraj_dynamics::Error> for ModalError {
    fn from(e: flextraj_dynamics::Error) -> Self {
        ModalError::Dynamics(e)
    }
}

/// The modal linear part of the link rows and its ETDRK4 coefficients for one step h.
pub(crate) struct ModalLinks {
    n: usize,
    base: BaseMode,
    /// The step sizes the coefficients are for, s.
    steps: [f64; 2],
    /// Which of `steps` the next stages use.
    current: usize,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    damped: bool,
    q_ref: Vec<f64>,
    // buffers of the refresh
    mass: DMatrix<f64>,
    coupling: DMatrix<f64>,
    inv_l: DMatrix<f64>,
    s: DMatrix<f64>,
    v: DMatrix<f64>,
    // the result
    /// Φ (n×n): columns are the M₀-orthonormal modes.
    phi: DMatrix<f64>,
    /// P = Φᵀ M₀ (n×n): link angles → modal coordinates.
    p: DMatrix<f64>,
    /// M₀⁻¹K.
    a_q: DMatrix<f64>,
    /// M₀⁻¹B_d.
    a_d: DMatrix<f64>,
    coeffs: [Vec<EtdCoefficients>; 2],
    // stage buffers: modal images of up to five vectors of 2n entries
    y: [Vec<f64>; 5],
    out: Vec<f64>,
}

impl ModalLinks {
    /// Buffers for `model` on a base of mode `base`; the modes are computed by the first
    /// [`refresh`](Self::refresh).
    pub fn new(model: &Model, base: BaseMode) -> Self {
        let n = model.dof();
        let m = || DMatrix::zeros(n, n);
        let stiffness: Vec<f64> = model.drives().iter().map(|d| d.stiffness).collect();
        let damping: Vec<f64> = model.drives().iter().map(|d| d.link_damping).collect();
        let damped = damping.iter().any(|&b| b != 0.0);
        Self {
            n,
            base,
            steps: [0.0; 2],
            current: 0,
            stiffness,
            damping,
            damped,
            q_ref: vec![f64::NAN; n],
            mass: m(),
            coupling: DMatrix::zeros(6, n),
            inv_l: m(),
            s: m(),
            v: m(),
            phi: m(),
            p: m(),
            a_q: m(),
            a_d: m(),
            coeffs: std::array::from_fn(|_| vec![EtdCoefficients::new(&Matrix2::zeros(), 0.0); n]),
            y: std::array::from_fn(|_| vec![0.0; 2 * n]),
            out: vec![0.0; 2 * n],
        }
    }

    /// Makes the next stages use step `which` of the pair given to [`refresh`](Self::refresh)
    /// or [`update`](Self::update).
    pub fn select(&mut self, which: usize) {
        self.current = which;
    }

    /// Recomputes the modes at `q` for the step sizes `steps` (s) when `q` has left the
    /// reference by more than [`REFRESH_ANGLE`] (or none is set, or the steps changed).
    pub fn update(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        q: &[f64],
        steps: [f64; 2],
    ) -> Result<(), ModalError> {
        let far = self
            .q_ref
            .iter()
            .zip(q)
            .any(|(r, x)| (x - r).abs().is_nan() || (x - r).abs() > REFRESH_ANGLE);
        if far || steps != self.steps {
            self.refresh(model, ws, q, steps)?;
        }
        Ok(())
    }

    /// Computes the modes at `q` and the coefficients for the step sizes `steps` (s).
    pub fn refresh(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        q: &[f64],
        steps: [f64; 2],
    ) -> Result<(), ModalError> {
        let n = self.n;
        self.joint_inertia(model, ws, q)?;
        // M₀ = L Lᵀ in place (lower triangle of `mass`), then inv_l = L⁻¹.
        cholesky_in_place(&mut self.mass).ok_or(ModalError::NotPositiveDefinite(
            "the joint-space inertia at the reference configuration",
        ))?;
        lower_inverse(&self.mass, &mut self.inv_l);
        // S = L⁻¹ K L⁻ᵀ, symmetric.
        for i in 0..n {
            for j in 0..=i {
                let mut sum = 0.0;
                for k in 0..=j {
                    sum += self.inv_l[(i, k)] * self.stiffness[k] * self.inv_l[(j, k)];
                }
                self.s[(i, j)] = sum;
                self.s[(j, i)] = sum;
            }
        }
        jacobi_eigen(&mut self.s, &mut self.v);
        // Φ = L⁻ᵀ V, P = Vᵀ Lᵀ.
        for i in 0..n {
            for j in 0..n {
                let mut phi = 0.0;
                for k in i..n {
                    phi += self.inv_l[(k, i)] * self.v[(k, j)];
                }
                self.phi[(i, j)] = phi;
                let mut p = 0.0;
                for k in 0..=j {
                    p += self.v[(k, i)] * self.mass[(j, k)];
                }
                self.p[(i, j)] = p;
            }
        }
        for m in 0..n {
            let omega2 = self.s[(m, m)].max(0.0);
            let c: f64 = (0..n)
                .map(|k| self.phi[(k, m)].powi(2) * self.damping[k])
                .sum();
            let a = Matrix2::new(0.0, 1.0, -omega2, -c);
            self.coeffs[0][m] = EtdCoefficients::new(&a, steps[0]);
            self.coeffs[1][m] = if steps[1] == steps[0] {
                self.coeffs[0][m].clone()
            } else {
                EtdCoefficients::new(&a, steps[1])
            };
            // keep ω² and c on the diagonal of S for the products below
            self.s[(m, m)] = omega2;
            self.v[(m, m)] = c;
        }
        for i in 0..n {
            for j in 0..n {
                let (mut aq, mut ad) = (0.0, 0.0);
                for m in 0..n {
                    let x = self.phi[(i, m)] * self.p[(m, j)];
                    aq += x * self.s[(m, m)];
                    ad += x * self.v[(m, m)];
                }
                self.a_q[(i, j)] = aq;
                self.a_d[(i, j)] = ad;
            }
        }
        self.q_ref.copy_from_slice(q);
        self.steps = steps;
        Ok(())
    }

    /// The inertia the joints see at `q` into `mass` (full symmetric).
    fn joint_inertia(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        q: &[f64],
    ) -> Result<(), ModalError> {
        let n = self.n;
        match self.base {
            BaseMode::Fixed | BaseMode::Controlled => {
                self.mass.copy_from(crba(model, ws, q)?);
            }
            BaseMode::Free => {
                let m = floating_mass_matrix(model, ws, q)?;
                let chol = m.m_b().cholesky().ok_or(ModalError::NotPositiveDefinite(
                    "the base block M_b of the floating mass matrix",
                ))?;
                let m_br = m.m_br();
                for j in 0..n {
                    let col = Vector6::from_fn(|r, _| m_br[(r, j)]);
                    self.coupling.set_column(j, &chol.solve(&col));
                }
                let m_r = m.m_r();
                for i in 0..n {
                    for j in 0..n {
                        let mut c = 0.0;
                        for r in 0..6 {
                            c += m_br[(r, i)] * self.coupling[(r, j)];
                        }
                        self.mass[(i, j)] = m_r[(i, j)] - c;
                    }
                }
                for i in 0..n {
                    for j in 0..i {
                        let avg = 0.5 * (self.mass[(i, j)] + self.mass[(j, i)]);
                        self.mass[(i, j)] = avg;
                        self.mass[(j, i)] = avg;
                    }
                }
            }
        }
        Ok(())
    }

    /// Removes the linear part from an evaluated right-hand side: dz_q̇ += M₀⁻¹(K q + B_d q̇), so
    /// that dz holds N(z) = f(z) − L z on the link rows (the q rows of L z are q̇ itself: the
    /// link-angle rows of N are zero).
    pub fn remove_linear(&self, z: &[f64], dz: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            let mut sum = 0.0;
            for (j, zj) in z[..n].iter().enumerate() {
                sum += self.a_q[(i, j)] * zj;
            }
            if self.damped {
                for j in 0..n {
                    sum += self.a_d[(i, j)] * z[n + j];
                }
            }
            dz[n + i] += sum;
            dz[i] -= z[n + i];
        }
    }

    /// Modal image of the link rows x[..2n] into y[slot]: [P x_q; P x_q̇].
    fn modal_image(&mut self, slot: usize, x: &[f64]) {
        let n = self.n;
        let y = &mut self.y[slot];
        for i in 0..n {
            let (mut a, mut b) = (0.0, 0.0);
            for j in 0..n {
                a += self.p[(i, j)] * x[j];
                b += self.p[(i, j)] * x[n + j];
            }
            y[i] = a;
            y[n + i] = b;
        }
    }

    /// out[..2n] = [Φ w_q; Φ w_q̇] for the modal vector in self.out.
    fn write_back(&self, out: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            let (mut a, mut b) = (0.0, 0.0);
            for j in 0..n {
                a += self.phi[(i, j)] * self.out[j];
                b += self.phi[(i, j)] * self.out[n + j];
            }
            out[i] = a;
            out[n + i] = b;
        }
    }

    fn pair(v: &[f64], n: usize, m: usize) -> Vector2<f64> {
        Vector2::new(v[m], v[n + m])
    }

    /// Link rows of out = e^{Lh/2} x + (h/2) φ₁(Lh/2) f.
    pub fn half(&mut self, out: &mut [f64], x: &[f64], f: &[f64]) {
        let n = self.n;
        self.modal_image(0, x);
        self.modal_image(1, f);
        for (m, c) in self.coeffs[self.current].iter().enumerate() {
            let r =
                c.half * Self::pair(&self.y[0], n, m) + c.half_input * Self::pair(&self.y[1], n, m);
            self.out[m] = r[0];
            self.out[n + m] = r[1];
        }
        self.write_back(out);
    }

    /// Link rows of out = e^{Lh/2} a + (h/2) φ₁(Lh/2) (2 f3 − f1).
    pub fn third(&mut self, out: &mut [f64], a: &[f64], f3: &[f64], f1: &[f64]) {
        let n = self.n;
        self.modal_image(0, a);
        self.modal_image(1, f3);
        self.modal_image(2, f1);
        for (m, c) in self.coeffs[self.current].iter().enumerate() {
            let f = Self::pair(&self.y[1], n, m) * 2.0 - Self::pair(&self.y[2], n, m);
            let r = c.half * Self::pair(&self.y[0], n, m) + c.half_input * f;
            self.out[m] = r[0];
            self.out[n + m] = r[1];
        }
        self.write_back(out);
    }

    /// Link rows of z ← e^{Lh} z + w₁ f1 + 2 w₂₃ (f2 + f3) + w₄ f4.
    pub fn finish(&mut self, z: &mut [f64], f: [&[f64]; 4]) {
        let n = self.n;
        self.modal_image(0, z);
        for (slot, fs) in f.iter().enumerate() {
            self.modal_image(slot + 1, fs);
        }
        for (m, c) in self.coeffs[self.current].iter().enumerate() {
            let v = |s: usize| Self::pair(&self.y[s], n, m);
            let r = c.full * v(0) + c.w1 * v(1) + c.w23 * (v(2) + v(3)) * 2.0 + c.w4 * v(4);
            self.out[m] = r[0];
            self.out[n + m] = r[1];
        }
        self.write_back(z);
    }

    /// The mode frequencies ω (rad/s) at the reference configuration, in the order of the
    /// modes (not sorted).
    #[cfg(test)]
    fn omegas(&self) -> Vec<f64> {
        (0..self.n).map(|m| self.s[(m, m)].sqrt()).collect()
    }
}

/// Cholesky factorisation in place: the lower triangle of `a` becomes L with A = L Lᵀ (the
/// upper triangle is left as it was). None when a pivot is not positive.
fn cholesky_in_place(a: &mut DMatrix<f64>) -> Option<()> {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    Some(())
}

/// `out` = L⁻¹ for the lower-triangular L in the lower triangle of `l` (upper part zero).
fn lower_inverse(l: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = l.nrows();
    out.fill(0.0);
    for j in 0..n {
        out[(j, j)] = 1.0 / l[(j, j)];
        for i in j + 1..n {
            let mut s = 0.0;
            for k in j..i {
                s += l[(i, k)] * out[(k, j)];
            }
            out[(i, j)] = -s / l[(i, i)];
        }
    }
}

/// Cyclic Jacobi eigenvalue iteration on the symmetric `a`: on return the diagonal of `a` holds
/// the eigenvalues and the columns of `v` the orthonormal eigenvectors (A = V Λ Vᵀ).
fn jacobi_eigen(a: &mut DMatrix<f64>, v: &mut DMatrix<f64>) {
    let n = a.nrows();
    v.fill(0.0);
    v.fill_diagonal(1.0);
    for _sweep in 0..60 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..n {
            diag += a[(i, i)] * a[(i, i)];
            for j in i + 1..n {
                off += a[(i, j)] * a[(i, j)];
            }
        }
        if off <= 1e-32 * diag {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    #[test]
    fn jacobi_diagonalises_a_symmetric_matrix() {
        let n = 6;
        let b = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 1.7 + (i == j) as u8 as f64
        });
        let a0 = &b + b.transpose();
        let mut a = a0.clone();
        let mut v = DMatrix::zeros(n, n);
        jacobi_eigen(&mut a, &mut v);
        let lambda = DMatrix::from_diagonal(&a.diagonal());
        assert!((&v * lambda * v.transpose() - &a0).norm() < 1e-12 * a0.norm());
        assert!((v.transpose() * &v - DMatrix::identity(n, n)).norm() < 1e-13);
        let reference = nalgebra::SymmetricEigen::new(a0.clone());
        let mut mine: Vec<f64> = a.diagonal().iter().copied().collect();
        let mut theirs: Vec<f64> = reference.eigenvalues.iter().copied().collect();
        mine.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        for (x, y) in mine.iter().zip(&theirs) {
            assert!((x - y).abs() < 1e-12 * a0.norm(), "{x} vs {y}");
        }
    }

    #[test]
    fn cholesky_and_inverse_reproduce_the_matrix() {
        let n = 5;
        let b = DMatrix::from_fn(n, n, |i, j| {
            (i as f64 + 1.0) * 0.3 - (j as f64) * 0.2 + (i == j) as u8 as f64
        });
        let a0 = &b * b.transpose() + DMatrix::identity(n, n);
        let mut a = a0.clone();
        cholesky_in_place(&mut a).unwrap();
        let l = a.lower_triangle();
        assert!((&l * l.transpose() - &a0).norm() < 1e-13 * a0.norm());
        let mut inv = DMatrix::zeros(n, n);
        lower_inverse(&l, &mut inv);
        assert!((&inv * &l - DMatrix::identity(n, n)).norm() < 1e-13);
        let mut bad = -a0;
        assert!(cholesky_in_place(&mut bad).is_none());
    }

    #[test]
    fn the_modes_are_the_locked_motor_modes() {
        let scenario = crate::scenario::Scenario::load(None).unwrap();
        let model = &scenario.model;
        let mut ws = Workspace::new(model);
        let q = [0.1, -0.6, 0.2, 1.2, -0.3, 0.6, 0.4];
        for base in [BaseMode::Fixed, BaseMode::Free] {
            let mut links = ModalLinks::new(model, base);
            links.refresh(model, &mut ws, &q, [1e-3; 2]).unwrap();
            let mut mine = links.omegas();
            mine.sort_by(f64::total_cmp);
            let f = super::super::locked_motor_frequencies(model, &mut ws, &q, base).unwrap();
            for (w, f) in mine.iter().zip(f.iter()) {
                let w_ref = 2.0 * std::f64::consts::PI * f;
                assert!((w - w_ref).abs() < 1e-9 * w_ref, "{base}: {w} vs {w_ref}");
            }
            // P Φ = I and M₀⁻¹K Φ = Φ Ω²
            let id = &links.p * &links.phi;
            assert!((id - DMatrix::identity(7, 7)).norm() < 1e-10);
            let m0 = super::super::joint_space_inertia(model, &mut ws, &q, base).unwrap();
            let k = DMatrix::from_diagonal(&DVector::from_iterator(
                7,
                model.drives().iter().map(|d| d.stiffness),
            ));
            let direct = m0.clone().cholesky().unwrap().solve(&k);
            assert!(
                (&links.a_q - &direct).norm() < 1e-9 * direct.norm(),
                "{base}: M0^-1 K {} vs {}",
                links.a_q,
                direct
            );
            let omega2 = DMatrix::from_diagonal(&links.s.diagonal());
            let lhs = &links.a_q * &links.phi;
            let rhs = &links.phi * omega2;
            assert!((&lhs - &rhs).norm() < 1e-9 * rhs.norm());
        }
    }
}
