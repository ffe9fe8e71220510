//! Inverse kinematics: an end configuration for a pose of the payload (or of a named link) in
//! the base frame B, within the model's joint limits.
//!
//! # Method
//!
//! Levenberg–Marquardt on the pose error e = [log(R_t Rᵀ); p_t − p] (rotation vector, then
//! position, both in B) with the geometric Jacobian of the frame (column i: [aᵢ; aᵢ × (p − oᵢ)],
//! joint i's axis aᵢ through its origin oᵢ, both in B, from one forward-kinematics pass):
//! Δq = Jᵀ (J Jᵀ + μ² I)⁻¹ e, each step projected into the joint limits, accepted when the
//! error falls (μ halves) and retried with μ × 4 otherwise. The iteration starts from the given
//! configuration (the scenario's start, so that the goal found is the one the arm reaches by
//! the shortest way) and stops when the pose is reached to `tolerance` (m and rad) or no step
//! makes progress. A pose it does not reach is an error that names the residual and the
//! closest configuration found. Written by hand: 7 × 6 dense algebra on the project's own
//! kinematics; no crate offers LM on a user Jacobian without a second nalgebra version.

use crate::Error;
use flextraj_dynamics::algorithms::forward_kinematics;
use flextraj_dynamics::{Model, Transform, Workspace};
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

/// Which frame the pose is of.
#[derive(Clone, Debug, PartialEq)]
pub enum IkFrame {
    /// The payload's COM frame.
    Payload,
    /// A link of the chain (its own frame; a merged link included).
    Link(String),
}

/// Settings of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    /// Most iterations.
    pub max_iterations: usize,
    /// Pose reached when both errors are below this (m, rad).
    pub tolerance: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            max_iterations: 500,
            tolerance: 1e-10,
        }
    }
}

/// The result of [`solve`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct IkSolution {
    /// The configuration, rad.
    pub q: Vec<f64>,
    /// Position error, m.
    pub position_error: f64,
    /// Rotation error, rad.
    pub rotation_error: f64,
    /// Iterations.
    pub iterations: usize,
}

/// The pose in B of `frame` at `q`.
pub fn frame_pose(model: &Model, frame: &IkFrame, q: &[f64]) -> Result<Transform, Error> {
    let mut ws = Workspace::new(model);
    let (body, offset) = locate(model, frame)?;
    forward_kinematics(model, &mut ws, q)?;
    Ok(model.base().root_pose * *ws.body_pose(body) * offset)
}

/// The geometric Jacobian of `frame` at `q` in B: 6 rows ([ω; v]) of one entry per joint.
pub fn jacobian(model: &Model, frame: &IkFrame, q: &[f64]) -> Result<Vec<Vec<f64>>, Error> {
    let mut ws = Workspace::new(model);
    let (body, offset) = locate(model, frame)?;
    forward_kinematics(model, &mut ws, q)?;
    let root = model.base().root_pose;
    let p = *(root * *ws.body_pose(body) * offset).translation();
    let mut rows = vec![vec![0.0; q.len()]; 6];
    for (i, joint) in model.chain().joints().iter().enumerate() {
        let xi = root * *ws.body_pose(i);
        let a = xi.rotation() * joint.axis;
        let v = a.cross(&(p - xi.translation()));
        for (r, x) in [a.x, a.y, a.z, v.x, v.y, v.z].into_iter().enumerate() {
            rows[r][i] = x;
        }
    }
    Ok(rows)
}

fn locate(model: &Model, frame: &IkFrame) -> Result<(usize, Transform), Error> {
    match frame {
        IkFrame::Payload => {
            model
                .payload()
                .map(|p| (p.body, p.pose))
                .ok_or_else(|| Error::Invalid {
                    item: "goal frame".into(),
                    value: "payload".into(),
                    expected: "a scenario with a [payload], or a link name".into(),
                })
        }
        IkFrame::Link(name) => model.chain().link_pose(name).ok_or_else(|| Error::Invalid {
            item: "goal link".into(),
            value: format!("'{name}'"),
            expected: format!(
                "a link carried by a moving body of the chain (root '{}')",
                model.chain().root_link()
            ),
        }),
    }
}

fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix(r).scaled_axis()
}

/// An end configuration that puts `frame` at `target` (pose in B), from `start` (module doc).
///
/// Errors: a start without one value per joint or outside the joint limits, an unknown frame,
/// a pose out of reach (the residual and the closest configuration named).
pub fn solve(
    model: &Model,
    frame: &IkFrame,
    target: &Transform,
    start: &[f64],
    settings: &IkSettings,
) -> Result<IkSolution, Error> {
    let n = model.dof();
    if start.len() != n {
        return Err(Error::Invalid {
            item: "ik start".into(),
            value: format!("{} values", start.len()),
            expected: format!("{n} (one per joint)"),
        });
    }
    let joints = model.chain().joints();
    for (j, (q, joint)) in start.iter().zip(joints).enumerate() {
        if !(q.is_finite() && *q >= joint.lower && *q <= joint.upper) {
            return Err(Error::Invalid {
                item: format!("ik start, joint '{}' ({j})", joint.name),
                value: format!("{q} rad"),
                expected: format!("within its limits [{}, {}] rad", joint.lower, joint.upper),
            });
        }
    }
    let (body, offset) = locate(model, frame)?;
    let root = model.base().root_pose;
    let mut ws = Workspace::new(model);
    // Pose error and (optionally) the Jacobian at q.
    let mut eval =
        |q: &[f64], jac: Option<&mut Vec<Vector6<f64>>>| -> Result<Vector6<f64>, Error> {
            forward_kinematics(model, &mut ws, q)?;
            let x = root * *ws.body_pose(body) * offset;
            let e_r = rotation_vector(&(target.rotation() * x.rotation().transpose()));
            let e_p = target.translation() - x.translation();
            if let Some(jac) = jac {
                jac.clear();
                for (i, joint) in joints.iter().enumerate() {
                    let xi = root * *ws.body_pose(i);
                    let a = xi.rotation() * joint.axis;
                    let o = xi.translation();
                    let v = a.cross(&(x.translation() - o));
                    jac.push(Vector6::new(a.x, a.y, a.z, v.x, v.y, v.z));
                }
            }
            Ok(Vector6::new(e_r.x, e_r.y, e_r.z, e_p.x, e_p.y, e_p.z))
        };
    let norms = |e: &Vector6<f64>| (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm());
    let mut q = start.to_vec();
    let mut cols = Vec::with_capacity(n);
    let mut e = eval(&q, Some(&mut cols))?;
    let mut mu = 1e-2;
    let mut iterations = 0;
    let mut trial = vec![0.0; n];
    while iterations < settings.max_iterations {
        let (ep, er) = norms(&e);
        if ep < settings.tolerance && er < settings.tolerance {
            break;
        }
        iterations += 1;
        let mut jjt = Matrix6::<f64>::zeros();
        for c in &cols {
            jjt += c * c.transpose();
        }
        let mut improved = false;
        for _ in 0..30 {
            let m = jjt + Matrix6::identity() * (mu * mu);
            let Some(y) = m.cholesky().map(|ch| ch.solve(&e)) else {
                mu *= 4.0;
                continue;
            };
            for (i, c) in cols.iter().enumerate() {
                trial[i] = (q[i] + c.dot(&y)).clamp(joints[i].lower, joints[i].upper);
            }
            let e_new = eval(&trial, None)?;
            if e_new.norm() < e.norm() {
                q.copy_from_slice(&trial);
                e = eval(&q, Some(&mut cols))?;
                mu = (mu * 0.5).max(1e-12);
                improved = true;
                break;
            }
            mu *= 4.0;
        }
        if !improved {
            break;
        }
    }
    let (position_error, rotation_error) = norms(&e);
    let reached = 1e-6;
    if !(position_error <= reached && rotation_error <= reached) {
        return Err(Error::Invalid {
            item: "goal pose".into(),
            value: format!(
                "out of reach: the closest configuration found, {q:?} rad, misses it by \
                 {position_error:.3e} m and {rotation_error:.3e} rad after {iterations} iterations"
            ),
            expected: "a pose the arm reaches within its joint limits to 1e-6 m and 1e-6 rad"
                .into(),
        });
    }
    Ok(IkSolution {
        q,
        position_error,
        rotation_error,
        iterations,
    })
}
