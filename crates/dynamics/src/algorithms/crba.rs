//! Composite-rigid-body algorithm for the joint-space mass matrix (Featherstone 2008, §6.2,
//! Table 6.2).

use super::kinematics::{check_inputs, joint_motion, update_joint_transforms};
use crate::{Error, Model, Workspace};
use nalgebra::DMatrix;

/// The fixed-base joint-space mass matrix M(q) (n×n, symmetric positive definite; kg·m² for
/// revolute joints), payload included, at angles `q` (rad).
///
/// `M_ii = S_iᵀ I^c_i S_i` and, for each ancestor j of i, `M_ij = M_ji = S_jᵀ ʲX_i* I^c_i S_i`,
/// with `I^c_i` the composite inertia of the subtree of body i in its frame. Writes M into the
/// workspace and returns it; also leaves the composite inertias and joint transforms valid.
///
/// Errors: `q` without one entry per joint, or a workspace of another model.
pub fn crba<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
) -> Result<&'w DMatrix<f64>, Error> {
    check_inputs(model, ws, &[("q", q)])?;
    update_joint_transforms(model, ws, q);
    composite_inertias(model, ws);
    let joints = model.chain().joints();
    let m = &mut ws.mass;
    for (i, joint) in joints.iter().enumerate() {
        let mut f = ws.composite[i].apply(&joint_motion(&joint.axis, 1.0));
        m[(i, i)] = joint.axis.dot(&f.angular);
        let mut j = i;
        while let Some(p) = joints[j].parent {
            f = ws.bodies.x_parent[j].apply_force(&f);
            j = p;
            let m_ij = joints[j].axis.dot(&f.angular);
            m[(i, j)] = m_ij;
            m[(j, i)] = m_ij;
        }
    }
    // Entries of bodies on different branches are never written: they keep the zeros of
    // Workspace::new.
    Ok(&ws.mass)
}

/// Composite inertias `I^c_i = I_i + Σ_{children c} ᵢX_c* I^c_c ᶜX_i` in body frames, on the
/// current joint transforms.
pub(crate) fn composite_inertias(model: &Model, ws: &mut Workspace) {
    ws.composite.copy_from_slice(model.body_inertias());
    for (i, joint) in model.chain().joints().iter().enumerate().rev() {
        if let Some(p) = joint.parent {
            let ic = ws.composite[i].transform(&ws.bodies.x_parent[i]);
            ws.composite[p] += ic;
        }
    }
}
