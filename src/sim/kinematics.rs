//! Positions the metrics need: the end point (payload COM) and the gravity potential.
//!
//! Body poses in the arm's root frame A come from the dynamics crate's forward kinematics; the
//! root frame sits at pose x_BA in the base frame B, and B at pose g = (R_IB, p_IB) in the
//! inertial frame I (identity for a fixed or controlled base).

use super::se3::BasePose;
use flextraj_dynamics::algorithms::forward_kinematics;
use flextraj_dynamics::{Error, Model, Workspace};
use nalgebra::Vector3;

/// The point the payload error is measured at, in B (m): the payload COM, or without a
/// payload the origin of the last body's frame, at joint angles `q` (rad).
pub fn end_point_in_base(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
) -> Result<Vector3<f64>, Error> {
    forward_kinematics(model, ws, q)?;
    let in_root = match model.payload() {
        Some(p) => ws.body_pose(p.body).apply_point(p.pose.translation()),
        None => *ws.body_pose(model.dof() - 1).translation(),
    };
    Ok(model.base().root_pose.apply_point(&in_root))
}

/// The end point in the inertial frame, m, with the base at `pose`.
pub fn end_point_inertial(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    pose: &BasePose,
) -> Result<Vector3<f64>, Error> {
    Ok(pose.apply_point(&end_point_in_base(model, ws, q)?))
}

/// Gravity potential U = −Σ m_i g·c_i (J) of the arm's bodies (payload included), with g the
/// model's gravity and c_i the body COMs, both in the root frame A.
pub fn gravity_potential(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<f64, Error> {
    let g = *model.gravity();
    if g == Vector3::zeros() {
        return Ok(0.0);
    }
    forward_kinematics(model, ws, q)?;
    Ok((0..model.dof())
        .map(|i| {
            let inertia = model.body_inertia(i);
            let com = ws.body_pose(i).apply_point(&inertia.com());
            -inertia.mass() * g.dot(&com)
        })
        .sum())
}

/// Total mass (kg) of base, arm and payload and their centre of mass in B (m), at joint
/// angles `q` (rad).
pub fn system_com(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
) -> Result<(f64, Vector3<f64>), Error> {
    forward_kinematics(model, ws, q)?;
    let base = &model.base().inertia;
    let (mut mass, mut moment) = (base.mass(), base.mass() * base.com());
    let x_b_a = &model.base().root_pose;
    for i in 0..model.dof() {
        let inertia = model.body_inertia(i);
        let com = x_b_a.apply_point(&ws.body_pose(i).apply_point(&inertia.com()));
        mass += inertia.mass();
        moment += inertia.mass() * com;
    }
    Ok((mass, moment / mass))
}

/// The model's gravity in the inertial frame I (m/s²): the vector given in the arm's root
/// frame A at t = 0, when I coincides with B, fixed in I thereafter.
pub fn inertial_gravity(model: &Model) -> Vector3<f64> {
    model.base().root_pose.rotation() * model.gravity()
}
