//! System momentum and kinetic energy of base, arm and payload.

use super::kinematics::{check_inputs, joint_motion, update_joint_transforms};
use crate::spatial::{Force, Motion};
use crate::{Error, Model, Workspace};

/// The momentum h = [angular; linear] of base, arm and payload (kg·m²/s, kg·m/s), in B, the
/// angular part about the base COM (B's origin), at angles `q`, rates `qd` and base twist
/// `base_twist` = V_B (in B): `h = I_B V_B + Σ_i ᴮX_i* I_i v_i = M_b V_B + M_br q̇`.
///
/// In the inertial frame this momentum is constant when no external wrench acts (f_b = 0).
/// Leaves each body's velocity valid.
///
/// Errors: a vector without one entry per joint, or a workspace of another model.
pub fn momentum(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    base_twist: &Motion,
) -> Result<Force, Error> {
    check_inputs(model, ws, &[("q", q), ("qd", qd)])?;
    update_joint_transforms(model, ws, q);
    Ok(system_momentum(model, ws, qd, base_twist))
}

/// [`momentum`] on the current joint transforms.
pub(crate) fn system_momentum(
    model: &Model,
    ws: &mut Workspace,
    qd: &[f64],
    base_twist: &Motion,
) -> Force {
    let x_b_a = &model.base().root_pose;
    propagate_velocities(model, ws, qd, &x_b_a.inverse_apply_motion(base_twist));
    let joints = model.chain().joints();
    let b = &mut ws.bodies;
    for i in 0..joints.len() {
        b.f[i] = model.body_inertia(i).apply(&b.v[i]);
    }
    let mut h = model.base().inertia.apply(base_twist);
    for (i, joint) in joints.iter().enumerate().rev() {
        let h_up = b.x_parent[i].apply_force(&b.f[i]);
        match joint.parent {
            Some(p) => b.f[p] += h_up,
            None => h += x_b_a.apply_force(&h_up),
        }
    }
    h
}

/// The kinetic energy ½ νᵀ M ν (J) of base, arm and payload, summed body by body as
/// `½ V_Bᵀ I_B V_B + Σ_i ½ v_iᵀ I_i v_i`, at angles `q`, rates `qd` and base twist `base_twist`
/// (in B). A fixed base is `base_twist = 0`. Leaves each body's velocity valid.
///
/// Errors: a vector without one entry per joint, or a workspace of another model.
pub fn kinetic_energy(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    base_twist: &Motion,
) -> Result<f64, Error> {
    check_inputs(model, ws, &[("q", q), ("qd", qd)])?;
    update_joint_transforms(model, ws, q);
    propagate_velocities(
        model,
        ws,
        qd,
        &model.base().root_pose.inverse_apply_motion(base_twist),
    );
    let arm: f64 = (0..model.dof())
        .map(|i| model.body_inertia(i).kinetic_energy(&ws.bodies.v[i]))
        .sum();
    Ok(model.base().inertia.kinetic_energy(base_twist) + arm)
}

/// `v_i = ⁱX_p v_p + S_i q̇_i` from the root frame's velocity `v_root` (in A).
pub(crate) fn propagate_velocities(model: &Model, ws: &mut Workspace, qd: &[f64], v_root: &Motion) {
    let b = &mut ws.bodies;
    for (i, joint) in model.chain().joints().iter().enumerate() {
        let v_p = joint.parent.map_or(*v_root, |p| b.v[p]);
        b.v[i] = b.x_parent[i].inverse_apply_motion(&v_p) + joint_motion(&joint.axis, qd[i]);
    }
}
