//! Recursive Newton–Euler inverse dynamics (Featherstone 2008, §5.3, Table 5.1).

use super::kinematics::{check_inputs, joint_motion, update_joint_transforms};
use crate::spatial::Motion;
use crate::{Error, Model, Workspace};
use nalgebra::DVector;

/// Fixed-base inverse dynamics: the joint torques τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (N·m) that
/// give accelerations `qdd` (rad/s²) at angles `q` (rad) and rates `qd` (rad/s), with the root
/// frame A inertial and the model's gravity (in A). The payload is part of its body.
///
/// Writes τ into the workspace and returns it; also leaves valid every body's velocity,
/// acceleration (gravity offset, see [`Workspace::body_acceleration`]) and the joint
/// transforms. With `qd = qdd = 0` it gives the gravity torques; with gravity zero and
/// `qd = 0`, `qdd = e_j` it gives column j of M.
///
/// Errors: a vector without one entry per joint, or a workspace of another model.
pub fn rnea<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'w DVector<f64>, Error> {
    check_inputs(model, ws, &[("q", q), ("qd", qd), ("qdd", qdd)])?;
    update_joint_transforms(model, ws, q);
    let a_root = Motion::new(nalgebra::Vector3::zeros(), -model.gravity());
    newton_euler(model, ws, qd, qdd, &Motion::zero(), &a_root);
    Ok(&ws.tau)
}

/// The two Newton–Euler passes on the current joint transforms, the root frame A moving with
/// velocity `v_root` and (fictitious, gravity-offset) acceleration `a_root`, both in A.
/// Writes v_i, a_i, f_i (the wrench that joint i transmits to body i, body coordinates) and
/// τ_i = S_iᵀ f_i.
pub(crate) fn newton_euler(
    model: &Model,
    ws: &mut Workspace,
    qd: &[f64],
    qdd: &[f64],
    v_root: &Motion,
    a_root: &Motion,
) {
    let joints = model.chain().joints();
    let b = &mut ws.bodies;
    for (i, joint) in joints.iter().enumerate() {
        let x = &b.x_parent[i];
        let (v_p, a_p) = match joint.parent {
            Some(p) => (b.v[p], b.a[p]),
            None => (*v_root, *a_root),
        };
        let v_joint = joint_motion(&joint.axis, qd[i]);
        let v = x.inverse_apply_motion(&v_p) + v_joint;
        let a = x.inverse_apply_motion(&a_p)
            + joint_motion(&joint.axis, qdd[i])
            + v.cross_motion(&v_joint);
        let inertia = model.body_inertia(i);
        b.f[i] = inertia.apply(&a) + v.cross_force(&inertia.apply(&v));
        b.v[i] = v;
        b.a[i] = a;
    }
    for (i, joint) in joints.iter().enumerate().rev() {
        let f = b.f[i];
        ws.tau[i] = joint.axis.dot(&f.angular);
        if let Some(p) = joint.parent {
            let f_p = b.x_parent[i].apply_force(&f);
            b.f[p] += f_p;
        }
    }
}
