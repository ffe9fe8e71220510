//! Articulated-body forward dynamics for a fixed base (Featherstone 2008, §7.3, Table 7.1).

use super::kinematics::{check_inputs, joint_motion, update_joint_transforms};
use crate::spatial::{Force, Motion, Transform};
use crate::{Error, Model, Workspace};
use nalgebra::{DVector, Matrix3, Matrix6, Vector3, Vector6};

/// Fixed-base forward dynamics: the joint accelerations q̈ (rad/s²) produced by joint torques
/// `tau` (N·m) at angles `q` (rad) and rates `qd` (rad/s), the root frame A inertial, the
/// model's gravity, the payload part of its body. Solves `M(q) q̈ = τ − C(q, q̇) q̇ − g(q)` by
/// the articulated-body algorithm (see the [module doc](crate::algorithms) for why).
///
/// Writes q̈ into the workspace and returns it; also leaves each body's velocity and
/// acceleration (gravity offset) valid.
///
/// Errors: a vector without one entry per joint, a workspace of another model, or a
/// non-positive articulated pivot D_i (impossible for a validated model in exact arithmetic).
pub fn forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'w DVector<f64>, Error> {
    check_inputs(model, ws, &[("q", q), ("qd", qd), ("tau", tau)])?;
    update_joint_transforms(model, ws, q);
    velocity_pass(model, ws, qd, &Motion::zero());
    articulated_pass(model, ws, tau)?;
    let a_root = Motion::new(Vector3::zeros(), -model.gravity());
    acceleration_pass(model, ws, &a_root);
    Ok(&ws.qdd)
}

/// ABA pass 1: velocities v_i, velocity-product accelerations c_i = v_i × S_i q̇_i, and the
/// rigid-body articulated inertias I^A_i = I_i and bias forces p^A_i = v_i ×* I_i v_i, with the
/// root frame moving at `v_root` (in A).
pub(crate) fn velocity_pass(model: &Model, ws: &mut Workspace, qd: &[f64], v_root: &Motion) {
    let b = &mut ws.bodies;
    let art = &mut ws.articulated;
    for (i, joint) in model.chain().joints().iter().enumerate() {
        let v_p = joint.parent.map_or(*v_root, |p| b.v[p]);
        let v_joint = joint_motion(&joint.axis, qd[i]);
        let v = b.x_parent[i].inverse_apply_motion(&v_p) + v_joint;
        art.c[i] = v.cross_motion(&v_joint);
        art.inertia[i] = *model.body_inertia_matrix(i);
        art.bias[i] = v.cross_force(&model.body_inertia(i).apply(&v));
        b.v[i] = v;
    }
}

/// ABA pass 2, tip to root: U_i = I^A_i S_i, D_i = S_iᵀ U_i, u_i = τ_i − S_iᵀ p^A_i, and the
/// articulated inertia and bias handed to the parent,
/// `I^a = I^A − U Uᵀ/D`, `p^a = p^A + I^a c + U u/D`. Returns the sums handed to the root frame
/// A (for a floating base), in A.
pub(crate) fn articulated_pass(
    model: &Model,
    ws: &mut Workspace,
    tau: &[f64],
) -> Result<(Matrix6<f64>, Force), Error> {
    let art = &mut ws.articulated;
    let mut root_inertia = Matrix6::zeros();
    let mut root_bias = Force::zero();
    for (i, joint) in model.chain().joints().iter().enumerate().rev() {
        let ia = &art.inertia[i];
        let u: Vector6<f64> = ia.fixed_columns::<3>(0) * joint.axis;
        let d = joint.axis.dot(&u.fixed_rows::<3>(0));
        if d.is_nan() || d <= 0.0 {
            return Err(Error::NotPositiveDefinite {
                algorithm: "articulated-body algorithm",
                quantity: format!("pivot D_{i} of joint '{}'", joint.name),
                value: d,
            });
        }
        let u_tau = tau[i] - joint.axis.dot(&art.bias[i].angular);
        let mut ia_handed = *ia;
        ia_handed.ger(-1.0 / d, &u, &u, 1.0);
        let pa_handed = Force::from_vector(
            &(art.bias[i].to_vector() + ia_handed * art.c[i].to_vector() + u * (u_tau / d)),
        );
        art.u[i] = u;
        art.d[i] = d;
        art.u_tau[i] = u_tau;
        let x = &ws.bodies.x_parent[i];
        let pa_parent = x.apply_force(&pa_handed);
        match joint.parent {
            Some(p) => {
                add_congruence(x, &ia_handed, &mut art.inertia[p]);
                art.bias[p] += pa_parent;
            }
            None => {
                add_congruence(x, &ia_handed, &mut root_inertia);
                root_bias += pa_parent;
            }
        }
    }
    Ok((root_inertia, root_bias))
}

/// ABA pass 3, root to tip: `a' = ⁱX_p a_p + c_i`, `q̈_i = (u_i − U_iᵀ a')/D_i`,
/// `a_i = a' + S_i q̈_i`, the root frame accelerating at `a_root` (in A, gravity offset).
pub(crate) fn acceleration_pass(model: &Model, ws: &mut Workspace, a_root: &Motion) {
    let b = &mut ws.bodies;
    let art = &ws.articulated;
    for (i, joint) in model.chain().joints().iter().enumerate() {
        let a_p = joint.parent.map_or(*a_root, |p| b.a[p]);
        let a = b.x_parent[i].inverse_apply_motion(&a_p) + art.c[i];
        let qdd = (art.u_tau[i] - art.u[i].dot(&a.to_vector())) / art.d[i];
        ws.qdd[i] = qdd;
        b.a[i] = a + joint_motion(&joint.axis, qdd);
    }
}

/// An articulated inertia given in frame c, expressed in frame p (`x_p_c` the pose of c in p):
/// `ᵖX_c* I ᶜX_p`. With `I = [[A, B], [Bᵀ, C]]` (A, C symmetric), first rotated (`A' = R A Rᵀ`,
/// ...) and then shifted by p̃ (`p̃ᵀ = −p̃`):
///
/// ```text
/// [ A' + p̃ B'ᵀ − T p̃    T  ]      T = B' + p̃ C'
/// [ Tᵀ                  C' ]
/// ```
#[cfg(test)]
pub(crate) fn congruence(x_p_c: &Transform, inertia: &Matrix6<f64>) -> Matrix6<f64> {
    let mut out = Matrix6::zeros();
    add_congruence(x_p_c, inertia, &mut out);
    out
}

/// `acc += ᵖX_c* I ᶜX_p` for a symmetric `inertia` (its blocks A, B, C are read, and Bᵀ taken
/// for the lower-left block; see [`congruence`]). The hot step of the articulated-body
/// algorithm: the products with p̃ are cross products and the rotated A and C are formed by
/// their upper triangles, about 200 multiplications in place of the 270 of the matrix form.
#[inline]
pub(crate) fn add_congruence(x_p_c: &Transform, inertia: &Matrix6<f64>, acc: &mut Matrix6<f64>) {
    let r = x_p_c.rotation();
    let p = x_p_c.translation();
    let a = rotate_symmetric(r, &inertia.fixed_view::<3, 3>(0, 0).into_owned());
    let c = rotate_symmetric(r, &inertia.fixed_view::<3, 3>(3, 3).into_owned());
    let b = r * inertia.fixed_view::<3, 3>(0, 3) * r.transpose();
    // T = B' + p̃ C' (columns: b_j + p × c_j).
    let t = b + cross_columns(p, &c);
    // A' + p̃ B'ᵀ − T p̃; (T p̃) row i = −(p × t_row_i)ᵀ, (p̃ B'ᵀ) column j = p × (row j of B').
    let pbt = cross_columns(p, &b.transpose());
    let tp = -cross_columns(p, &t.transpose()).transpose();
    let tl = a + pbt - tp;
    for j in 0..3 {
        for i in 0..3 {
            acc[(i, j)] += tl[(i, j)];
            acc[(i, j + 3)] += t[(i, j)];
            acc[(j + 3, i)] += t[(i, j)];
            acc[(i + 3, j + 3)] += c[(i, j)];
        }
    }
}

/// `R S Rᵀ` for a symmetric S, formed by its upper triangle and mirrored.
#[inline]
fn rotate_symmetric(r: &Matrix3<f64>, s: &Matrix3<f64>) -> Matrix3<f64> {
    let rs = r * s;
    let mut out = Matrix3::zeros();
    for i in 0..3 {
        for j in i..3 {
            let v = rs.row(i).dot(&r.row(j));
            out[(i, j)] = v;
            out[(j, i)] = v;
        }
    }
    out
}

/// The matrix whose columns are `p × m_j`, i.e. `p̃ M`.
#[inline]
fn cross_columns(p: &Vector3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
    let mut out = Matrix3::zeros();
    for j in 0..3 {
        let col = m.column(j);
        out[(0, j)] = p.y * col[2] - p.z * col[1];
        out[(1, j)] = p.z * col[0] - p.x * col[2];
        out[(2, j)] = p.x * col[1] - p.y * col[0];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn congruence_matches_matrix_product() {
        let x = Transform::new(
            Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(0.3, -1.0, 0.4)), 0.8),
            Vector3::new(0.2, -0.5, 1.1),
        );
        // A symmetric 6×6 that is not a rigid-body inertia (as articulated inertias are not).
        let m = Matrix6::from_fn(|i, j| {
            1.0 / (1.0 + i as f64 + j as f64) + if i == j { 2.0 } else { 0.0 }
        });
        let expected = x.force_matrix() * m * x.force_matrix().transpose();
        assert!((congruence(&x, &m) - expected).amax() < 1e-13 * expected.amax());
    }
}
