//! Free-floating inverse dynamics of a system at rest in momentum (paper eqs. 10–11 for a
//! base that starts at rest).

use super::crba::composite_inertias;
use super::floating_crba::system_inertia;
use super::floating_rnea::floating_newton_euler;
use super::kinematics::{check_inputs, update_joint_transforms};
use super::momentum::system_momentum;
use crate::spatial::{Force, Motion};
use crate::{Error, Model, Workspace};
use nalgebra::DVector;

/// The result of [`free_inverse_dynamics_zero_momentum`].
#[derive(Clone, Copy, Debug)]
pub struct ZeroMomentumDynamics<'w> {
    /// Joint torques τ, N·m (the workspace's τ buffer).
    pub tau: &'w DVector<f64>,
    /// Base twist V_B = [ω_B; v_B] in B that makes the system momentum zero, rad/s and m/s.
    pub base_twist: Motion,
    /// Base acceleration α_B (body components in B) with no base wrench, rad/s² and m/s².
    pub base_acc: Motion,
}

/// Free-floating inverse dynamics for a system whose momentum is zero (it started at rest and
/// no external wrench acts): given the joint motion `q`, `qd`, `qdd`,
///
/// ```text
/// V_B = −M_b⁻¹ M_br q̇                      (zero momentum)
/// α_B = −M_b⁻¹ (M_br q̈ + C_B(q, q̇, V_B))   (top row of eq. 3 with f_b = 0)
/// τ   = M_brᵀ α_B + M_r q̈ + C_r(q, q̇, V_B) (bottom row)
/// ```
///
/// M_b is formed from composite inertias, `M_br q̇` is the momentum at V_B = 0
/// ([`momentum`](super::momentum)), and both rows come from
/// [`floating_rnea`](super::floating_rnea). Leaves each body's velocity and acceleration
/// valid for the returned base motion.
///
/// Errors: a vector without one entry per joint, a workspace of another model, or M_b not
/// numerically positive definite.
pub fn free_inverse_dynamics_zero_momentum<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<ZeroMomentumDynamics<'w>, Error> {
    free_inverse_dynamics(model, ws, q, qd, qdd, &Force::zero())
}

/// Free-floating inverse dynamics for a system of momentum `momentum` = h (in B, angular part
/// about the base COM; kg·m²/s, kg·m/s) and no external wrench: as
/// [`free_inverse_dynamics_zero_momentum`] with the base twist V_B = M_b⁻¹ (h − M_br q̇).
///
/// A base that was moving when the motion started keeps the system's momentum in the inertial
/// frame; in B it turns with the base (see `flextraj::moving_base`).
///
/// Errors: as [`free_inverse_dynamics_zero_momentum`].
pub fn free_inverse_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    momentum: &Force,
) -> Result<ZeroMomentumDynamics<'w>, Error> {
    check_inputs(model, ws, &[("q", q), ("qd", qd), ("qdd", qdd)])?;
    update_joint_transforms(model, ws, q);
    composite_inertias(model, ws);
    let m_b = system_inertia(model, ws).matrix();
    let chol = m_b.cholesky().ok_or_else(|| Error::NotPositiveDefinite {
        algorithm: "base block M_b of the floating mass matrix",
        quantity: "smallest eigenvalue".into(),
        value: m_b.symmetric_eigenvalues().min(),
    })?;
    let h_joints = system_momentum(model, ws, qd, &Motion::zero());
    let base_twist = if momentum.to_vector() == nalgebra::Vector6::zeros() {
        Motion::from_vector(&(-chol.solve(&h_joints.to_vector())))
    } else {
        Motion::from_vector(&chol.solve(&(momentum.to_vector() - h_joints.to_vector())))
    };
    let f_no_base_acc = floating_newton_euler(model, ws, qd, qdd, &base_twist, &Motion::zero());
    let base_acc = Motion::from_vector(&(-chol.solve(&f_no_base_acc.to_vector())));
    floating_newton_euler(model, ws, qd, qdd, &base_twist, &base_acc);
    Ok(ZeroMomentumDynamics {
        tau: &ws.tau,
        base_twist,
        base_acc,
    })
}
