//! Geometric Jacobians of frames fixed to a body.

use super::kinematics::{check_inputs, update_joint_transforms, update_root_poses};
use crate::spatial::Transform;
use crate::{Error, Model, Workspace};
use nalgebra::Matrix6xX;

/// The Jacobian J (6×n) of a frame F fixed to body `body` at pose `x_body_frame` (pose of F in
/// the body frame), at angles `q` (rad): `[ω; v_F] = J q̇` with ω the body's angular velocity
/// and v_F the velocity of F's origin, both in the root frame A (rad/s, m/s per rad/s).
///
/// Column j is `[a_j; a_j × (p_F − o_j)]` for each joint j that carries the body (a_j its
/// axis and o_j its origin in A, p_F F's origin in A), zero for the others. Writes J into the
/// workspace and returns it; also leaves every body's pose in A valid
/// ([`Workspace::body_pose`]).
///
/// Errors: `q` without one entry per joint, a body index out of range, or a workspace of
/// another model.
pub fn frame_jacobian<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    body: usize,
    x_body_frame: &Transform,
) -> Result<&'w Matrix6xX<f64>, Error> {
    check_inputs(model, ws, &[("q", q)])?;
    let n = model.dof();
    if body >= n {
        return Err(Error::Index {
            item: "jacobian body".into(),
            index: body,
            expected: format!("< {n} (number of bodies)"),
        });
    }
    update_joint_transforms(model, ws, q);
    update_root_poses(model, ws);
    let joints = model.chain().joints();
    let p_frame = ws.bodies.x_root[body].apply_point(x_body_frame.translation());
    ws.jacobian.fill(0.0);
    let mut k = Some(body);
    while let Some(j) = k {
        let x = &ws.bodies.x_root[j];
        let axis = x.rotation() * joints[j].axis;
        let linear = axis.cross(&(p_frame - x.translation()));
        let mut column = ws.jacobian.column_mut(j);
        column.fixed_rows_mut::<3>(0).copy_from(&axis);
        column.fixed_rows_mut::<3>(3).copy_from(&linear);
        k = joints[j].parent;
    }
    Ok(&ws.jacobian)
}

/// The Jacobian J (6×n) of the payload's centre of mass at angles `q` (rad): the payload twist
/// `[ω; v_com] = J q̇` in the root frame A, v_com the velocity of its COM (fixed base). See
/// [`frame_jacobian`].
///
/// Errors: the model has no payload, `q` without one entry per joint, or a workspace of
/// another model.
pub fn payload_com_jacobian<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
) -> Result<&'w Matrix6xX<f64>, Error> {
    let payload = model.payload().ok_or(Error::NoPayload {
        what: "the payload-COM Jacobian",
    })?;
    let (body, pose) = (payload.body, payload.pose);
    frame_jacobian(model, ws, q, body, &pose)
}
