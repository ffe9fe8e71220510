//! The arm's locked-motor ("brakes-on") natural frequencies.
//!
//! With the motors held (q_m constant) and small motions δq about a configuration q, the
//! springs of eq. 5 give M δq̈ + K δq = 0 (velocity products are second order; gravity's
//! stiffness ∂g/∂q is not included — zero in orbit). The modes solve the generalised symmetric
//! problem
//!
//! ```text
//! K x = ω² M x
//! ```
//!
//! with K = diag(K_i) (N·m/rad) and M the inertia the joints see:
//!
//! - fixed or controlled base: the fixed-base mass matrix M = crba(q), payload included;
//! - free base: the base moves with the arm at zero momentum (V_B = −M_b⁻¹ M_br q̇), so the
//!   joints see the reduced matrix M_red = M_r − M_brᵀ M_b⁻¹ M_br.
//!
//! With the Cholesky factor M = L Lᵀ the problem becomes the ordinary symmetric one
//! (L⁻¹ K L⁻ᵀ) y = ω² y, y = Lᵀ x, solved by `nalgebra::SymmetricEigen`. Frequencies are
//! returned in Hz, f = ω/2π, ascending.

use super::SimError;
use crate::scenario::BaseMode;
use flextraj_dynamics::algorithms::{crba, floating_mass_matrix};
use flextraj_dynamics::{Model, Workspace};
use nalgebra::{DMatrix, DVector};

/// The locked-motor natural frequencies (Hz, ascending, one per joint) at joint angles `q`
/// (rad) on a base of mode `base`; see the [module docs](self).
///
/// Errors: `q` of the wrong length; a mass matrix that is not numerically positive definite.
pub fn locked_motor_frequencies(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    base: BaseMode,
) -> Result<DVector<f64>, SimError> {
    let mass = joint_space_inertia(model, ws, q, base)?;
    let chol = mass
        .cholesky()
        .ok_or_else(|| SimError::NotPositiveDefinite {
            what: format!("the {base}-base joint-space inertia at q = {:?}", q),
        })?;
    let n = model.dof();
    // X = L⁻¹, then S = X K Xᵀ.
    let x = chol
        .l()
        .solve_lower_triangular(&DMatrix::identity(n, n))
        .expect("the Cholesky factor has a positive diagonal");
    let stiffness = DVector::from_iterator(n, model.drives().iter().map(|d| d.stiffness));
    let s = &x * DMatrix::from_diagonal(&stiffness) * x.transpose();
    let s = (&s + s.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::new(s);
    let mut f: Vec<f64> = eig
        .eigenvalues
        .iter()
        .map(|&w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    f.sort_by(f64::total_cmp);
    Ok(DVector::from_vec(f))
}

/// The n×n inertia the joints see with the motors locked: crba(q) for a fixed or controlled
/// base, M_r − M_brᵀ M_b⁻¹ M_br for a free base (kg·m²).
pub fn joint_space_inertia(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    base: BaseMode,
) -> Result<DMatrix<f64>, SimError> {
    if q.len() != model.dof() {
        return Err(SimError::Length {
            what: "q".into(),
            len: q.len(),
            expected: model.dof(),
        });
    }
    match base {
        BaseMode::Fixed | BaseMode::Controlled => Ok(crba(model, ws, q)?.clone()),
        BaseMode::Free => {
            let m = floating_mass_matrix(model, ws, q)?;
            let m_br = m.m_br().into_owned();
            let coupling = m
                .m_b()
                .cholesky()
                .ok_or_else(|| SimError::NotPositiveDefinite {
                    what: format!("the base block M_b of the floating mass matrix at q = {q:?}"),
                })?
                .solve(&nalgebra::Matrix6xX::from_column_slice(m_br.as_slice()));
            let reduced = m.m_r() - m_br.transpose() * coupling;
            Ok((&reduced + reduced.transpose()) * 0.5)
        }
    }
}

/// The locked-motor frequencies (Hz) at the columns of `q_samples` (joints × samples): one
/// column of frequencies per sample, ascending.
pub fn frequencies_along(
    model: &Model,
    ws: &mut Workspace,
    q_samples: &DMatrix<f64>,
    base: BaseMode,
) -> Result<DMatrix<f64>, SimError> {
    let mut out = DMatrix::zeros(model.dof(), q_samples.ncols());
    for (k, q) in q_samples.column_iter().enumerate() {
        let f = locked_motor_frequencies(model, ws, q.clone_owned().as_slice(), base)?;
        out.set_column(k, &f);
    }
    Ok(out)
}
