//! Newton–Euler inverse dynamics with a moving base (Featherstone 2008, §9.5 with the base
//! motion given).

use super::kinematics::{check_inputs, update_joint_transforms};
use super::rnea::newton_euler;
use crate::spatial::{Force, Motion};
use crate::{Error, Model, Workspace};
use nalgebra::{DVector, Vector3};

/// Inverse dynamics for a prescribed base motion: the wrench f_b on the base and the joint
/// torques τ (N·m) such that the base moves with twist `base_twist` = V_B = [ω_B; v_B] and
/// acceleration `base_acc` = α_B = dV_B/dt (body components in B, origin at the base COM;
/// rad/s, m/s, rad/s², m/s²) while the joints move with `q`, `qd`, `qdd`.
///
/// `f_b = [n_b; F_b]` is the wrench the base actuators apply to the base, in B, moment about
/// the base COM (N·m, N); it is the top row of paper eq. 3, `M_b α_B + M_br q̈ + C_B`, and τ its
/// bottom row. With `qdd = 0` and `base_acc = 0` the result is the bias `[C_B; C_r]`. The model's
/// gravity is taken in A at this instant (so `g_B = R_BA g`).
///
/// Returns f_b and τ (written into the workspace); also leaves each body's velocity and
/// acceleration (gravity offset) valid.
///
/// Errors: a vector without one entry per joint, or a workspace of another model.
pub fn floating_rnea<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    base_twist: &Motion,
    base_acc: &Motion,
) -> Result<(Force, &'w DVector<f64>), Error> {
    check_inputs(model, ws, &[("q", q), ("qd", qd), ("qdd", qdd)])?;
    update_joint_transforms(model, ws, q);
    let f_b = floating_newton_euler(model, ws, qd, qdd, base_twist, base_acc);
    Ok((f_b, &ws.tau))
}

/// [`floating_rnea`] on the current joint transforms: writes τ and returns f_b.
pub(crate) fn floating_newton_euler(
    model: &Model,
    ws: &mut Workspace,
    qd: &[f64],
    qdd: &[f64],
    base_twist: &Motion,
    base_acc: &Motion,
) -> Force {
    let x_b_a = &model.base().root_pose;
    let g_a = Motion::new(Vector3::zeros(), *model.gravity());
    let g_b = x_b_a.apply_motion(&g_a);
    let v_a = x_b_a.inverse_apply_motion(base_twist);
    let a_a = x_b_a.inverse_apply_motion(base_acc) - g_a;
    newton_euler(model, ws, qd, qdd, &v_a, &a_a);
    let base = &model.base().inertia;
    let mut f_b = base.apply(&(*base_acc - g_b)) + base_twist.cross_force(&base.apply(base_twist));
    for (i, joint) in model.chain().joints().iter().enumerate() {
        if joint.parent.is_none() {
            f_b += x_b_a.apply_force(&ws.bodies.x_parent[i].apply_force(&ws.bodies.f[i]));
        }
    }
    f_b
}

/// The wrench f_b = [n_b; F_b] (N·m, N; in B, about the base COM) that holds the base still
/// (V_B = 0, α_B = 0: the controlled base, paper eq. 3 top row) while the joints move with
/// `q`, `qd`, `qdd`. The joint torques, equal to the fixed-base [`rnea`](super::rnea), are left
/// in the workspace's τ buffer.
///
/// Errors: a vector without one entry per joint, or a workspace of another model.
pub fn hold_wrench(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Force, Error> {
    floating_rnea(model, ws, q, qd, qdd, &Motion::zero(), &Motion::zero()).map(|(f, _)| f)
}
