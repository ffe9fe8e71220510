//! Articulated-body forward dynamics with a free-floating base (Featherstone 2008, §9.2,
//! Table 9.6, with no base actuation).

use super::aba::{acceleration_pass, add_congruence, articulated_pass, velocity_pass};
use super::kinematics::{check_inputs, update_joint_transforms};
use crate::spatial::Motion;
use crate::{Error, Model, Workspace};
use nalgebra::{DVector, Vector3};

/// Free-floating forward dynamics (f_b = 0): the base acceleration α_B (body components in B,
/// rad/s², m/s²) and the joint accelerations q̈ (rad/s²) produced by joint torques `tau`
/// (N·m) at angles `q`, rates `qd` and base twist `base_twist` = V_B = [ω_B; v_B] (in B,
/// origin at the base COM).
///
/// Solves eq. 3 with f_b = 0 by the articulated-body algorithm with the base as a floating
/// root: the arm's articulated inertia and bias are handed to the base, whose acceleration
/// `α_B = −(I^A_B)⁻¹ p^A_B` (offset by gravity) then drives the arm's pass 3. The model's gravity,
/// taken in A at this instant, accelerates everything alike.
///
/// Returns α_B and q̈ (written into the workspace); also leaves each body's velocity and
/// acceleration (gravity offset) valid.
///
/// Errors: a vector without one entry per joint, a workspace of another model, or a
/// non-positive pivot (impossible for a validated model in exact arithmetic).
pub fn free_forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    base_twist: &Motion,
) -> Result<(Motion, &'w DVector<f64>), Error> {
    check_inputs(model, ws, &[("q", q), ("qd", qd), ("tau", tau)])?;
    update_joint_transforms(model, ws, q);
    let x_b_a = &model.base().root_pose;
    velocity_pass(model, ws, qd, &x_b_a.inverse_apply_motion(base_twist));
    let (arm_inertia_a, arm_bias_a) = articulated_pass(model, ws, tau)?;
    let base = &model.base().inertia;
    let mut inertia_b = *model.base_inertia_matrix();
    add_congruence(x_b_a, &arm_inertia_a, &mut inertia_b);
    let bias_b = base_twist.cross_force(&base.apply(base_twist)) + x_b_a.apply_force(&arm_bias_a);
    // Fictitious base acceleration (true minus gravity's) from I^A_B a' + p^A_B = 0.
    let chol = inertia_b
        .cholesky()
        .ok_or_else(|| Error::NotPositiveDefinite {
            algorithm: "floating-base articulated inertia",
            quantity: "smallest eigenvalue".into(),
            value: inertia_b.symmetric_eigenvalues().min(),
        })?;
    let a_fict_b = Motion::from_vector(&(-chol.solve(&bias_b.to_vector())));
    acceleration_pass(model, ws, &x_b_a.inverse_apply_motion(&a_fict_b));
    let g_b = x_b_a.apply_motion(&Motion::new(Vector3::zeros(), *model.gravity()));
    Ok((a_fict_b + g_b, &ws.qdd))
}
