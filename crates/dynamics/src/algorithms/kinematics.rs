//! Joint transforms and body poses.

use crate::spatial::Motion;
use crate::{Error, Model, Workspace};
use nalgebra::Vector3;

/// Checks that `v` has one entry per joint; `what` names it in the error.
pub(crate) fn check_len(what: &str, v: &[f64], n: usize) -> Result<(), Error> {
    if v.len() == n {
        Ok(())
    } else {
        Err(Error::Length {
            what: what.to_string(),
            len: v.len(),
            expected: n,
        })
    }
}

/// The checks every algorithm makes on its inputs: the workspace belongs to `model`, and each
/// named joint vector has one entry per joint.
pub(crate) fn check_inputs(
    model: &Model,
    ws: &Workspace,
    vectors: &[(&str, &[f64])],
) -> Result<(), Error> {
    ws.check(model)?;
    vectors
        .iter()
        .try_for_each(|(what, v)| check_len(what, v, model.dof()))
}

/// The motion `S_i q̇ = [axis q̇; 0]` of a revolute joint, in its body's frame.
#[inline]
pub(crate) fn joint_motion(axis: &Vector3<f64>, rate: f64) -> Motion {
    Motion::new(axis * rate, Vector3::zeros())
}

/// Writes `x_parent[i] = origin_i · Rot(axis_i, q_i)` for every body.
#[inline]
pub(crate) fn update_joint_transforms(model: &Model, ws: &mut Workspace, q: &[f64]) {
    for ((x, joint), &qi) in ws
        .bodies
        .x_parent
        .iter_mut()
        .zip(model.chain().joints())
        .zip(q)
    {
        *x = joint.origin.then_rotate(&joint.axis, qi);
    }
}

/// Poses of all bodies at joint angles `q` (rad): writes the joint transforms and each body's
/// pose in the root frame A, read back with [`Workspace::body_pose`].
///
/// Errors: `q` without one entry per joint, or a workspace of another model.
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), Error> {
    ws.check(model)?;
    check_len("q", q, model.dof())?;
    update_joint_transforms(model, ws, q);
    update_root_poses(model, ws);
    Ok(())
}

/// `x_root[i] = x_root[parent] · x_parent[i]` from the current joint transforms.
pub(crate) fn update_root_poses(model: &Model, ws: &mut Workspace) {
    for (i, joint) in model.chain().joints().iter().enumerate() {
        let x = ws.bodies.x_parent[i];
        ws.bodies.x_root[i] = match joint.parent {
            Some(p) => ws.bodies.x_root[p] * x,
            None => x,
        };
    }
}
