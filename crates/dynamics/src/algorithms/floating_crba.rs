//! The floating-base mass matrix by the composite-rigid-body algorithm (Featherstone 2008,
//! §9.3).

use super::crba::composite_inertias;
use super::kinematics::{check_inputs, joint_motion, update_joint_transforms};
use crate::spatial::Inertia;
use crate::{Error, Model, Workspace};
use nalgebra::{DMatrix, DMatrixView, Matrix6};

/// The (6+n)×(6+n) mass matrix of base, arm and payload in the coordinates ν = [ω_B; v_B; q̇]
/// (base body twist in B, origin at the base COM), written by [`floating_mass_matrix`]:
///
/// ```text
/// M = [ M_b    M_br ]     ½ νᵀ M ν = kinetic energy (J)
///     [ M_brᵀ  M_r  ]
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingMassMatrix {
    full: DMatrix<f64>,
}

impl FloatingMassMatrix {
    pub(crate) fn zeros(n: usize) -> Self {
        Self {
            full: DMatrix::zeros(6 + n, 6 + n),
        }
    }

    /// The whole (6+n)×(6+n) matrix.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.full
    }

    /// M_b (6×6): the composite spatial inertia of base, arm and payload about the base COM, in
    /// B (kg·m², kg·m, kg blocks). The paper's M_b.
    pub fn m_b(&self) -> Matrix6<f64> {
        self.full.fixed_view::<6, 6>(0, 0).into_owned()
    }

    /// M_br (6×n): column i is the momentum in B (about the base COM) of the subtree of body i
    /// moving with q̇_i = 1 rad/s; `M_br q̇` is the system momentum at V_B = 0. The paper's M_rb.
    pub fn m_br(&self) -> DMatrixView<'_, f64> {
        let n = self.full.ncols() - 6;
        self.full.view((0, 6), (6, n))
    }

    /// M_r (n×n): the fixed-base joint-space mass matrix.
    pub fn m_r(&self) -> DMatrixView<'_, f64> {
        let n = self.full.ncols() - 6;
        self.full.view((6, 6), (n, n))
    }
}

/// The floating-base mass matrix at angles `q` (rad), payload included; see
/// [`FloatingMassMatrix`] for the blocks. Writes it into the workspace and returns it; also
/// leaves the composite inertias and joint transforms valid.
///
/// Errors: `q` without one entry per joint, or a workspace of another model.
pub fn floating_mass_matrix<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
) -> Result<&'w FloatingMassMatrix, Error> {
    check_inputs(model, ws, &[("q", q)])?;
    update_joint_transforms(model, ws, q);
    composite_inertias(model, ws);
    let system = system_inertia(model, ws);
    let x_b_a = model.base().root_pose;
    let joints = model.chain().joints();
    let m = &mut ws.floating_mass.full;
    m.fixed_view_mut::<6, 6>(0, 0).copy_from(&system.matrix());
    for (i, joint) in joints.iter().enumerate() {
        // Walk F = I^c_i S_i up to the root, filling row/column i of M_r, then into B.
        let mut f = ws.composite[i].apply(&joint_motion(&joint.axis, 1.0));
        m[(6 + i, 6 + i)] = joint.axis.dot(&f.angular);
        let mut j = i;
        while let Some(p) = joints[j].parent {
            f = ws.bodies.x_parent[j].apply_force(&f);
            j = p;
            let m_ij = joints[j].axis.dot(&f.angular);
            m[(6 + i, 6 + j)] = m_ij;
            m[(6 + j, 6 + i)] = m_ij;
        }
        let f_b = x_b_a.apply_force(&ws.bodies.x_parent[j].apply_force(&f));
        for (k, value) in f_b.to_vector().iter().enumerate() {
            m[(k, 6 + i)] = *value;
            m[(6 + i, k)] = *value;
        }
    }
    Ok(&ws.floating_mass)
}

/// The composite inertia of base, arm and payload in B about B's origin (M_b), from the current
/// composite inertias.
pub(crate) fn system_inertia(model: &Model, ws: &Workspace) -> Inertia {
    let mut arm_in_a = Inertia::zero();
    for (i, joint) in model.chain().joints().iter().enumerate() {
        if joint.parent.is_none() {
            arm_in_a += ws.composite[i].transform(&ws.bodies.x_parent[i]);
        }
    }
    model.base().inertia + arm_in_a.transform(&model.base().root_pose)
}
