//! Inverse kinematics: an end configuration for a pose of the payload (or of a named link) in
//! the base frame B, within the model's joint limits.
//!
//! # Method
//!
//! Levenberg–Marquardt on the pose error e = [log(R_t Rᵀ); p_t − p] (rotation vector, then
//! position, both in B) with the geometric Jacobian of the frame (column i: [aᵢ; aᵢ × (p − oᵢ)],
//! joint i's axis aᵢ through its origin oᵢ, both in B, from one forward-kinematics pass):
//! Δq = Jᵀ (J Jᵀ + μ² I)⁻¹ e, joints at a limit that the step pushes outward held (their
//! columns dropped and the step solved again), the step shortened to at most 0.2 rad in any
//! joint and projected into the joint limits, accepted when the error falls (μ halves) and
//! retried with μ × 4 otherwise. The iteration starts from the given
//! configuration (the scenario's start, so that the goal found is the one the arm reaches by
//! the shortest way) and stops when the pose is reached to `tolerance` (m and rad) or no step
//! makes progress. When it stalls short of the pose (a local minimum, or a joint pinned at a
//! limit: a far goal reached directly often ends there), the goal is approached by
//! continuation instead: the target moves from the start's pose to the goal in 8, then 32 equal
//! steps (position on the line, rotation on the geodesic), each solved from the last; and when
//! that stalls too (the line of poses leaves the arm's reach), from 24 seeded configurations
//! drawn within the limits, keeping of those that reach the pose the one nearest the start. A
//! pose it does not reach is an error that names the residual and the
//! closest configuration found. Written by hand: 7 × 6 dense algebra on the project's own
//! kinematics; no crate offers LM on a user Jacobian without a second nalgebra version.

use crate::Error;
use flextraj_dynamics::algorithms::forward_kinematics;
use flextraj_dynamics::{Model, Transform, Workspace};
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The longest step of one joint in one iteration (rad).
const MAX_STEP: f64 = 0.2;

/// The attempts of [`solve`]: the goal directly, then by continuation in 8 and in 32 steps.
const CONTINUATION: [usize; 3] = [1, 8, 32];

/// Seeded restarts of [`solve`] when the start and the continuation both stall.
const RESTARTS: usize = 24;
const RESTART_SEED: u64 = 0x1c0ffee;

/// A pose counts as reached within this (m and rad).
const REACHED: f64 = 1e-6;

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
    let mut descent = Descent::new(model, body, offset);
    // From the start directly, then (when that stalls in a local minimum, or at a limit) by
    // continuation: the target moved from the start's pose to the goal in equal steps, each
    // solved from the last.
    let from = descent.pose(start)?;
    let mut best: Option<(Vec<f64>, f64, f64, usize)> = None;
    for steps in CONTINUATION {
        let mut q = start.to_vec();
        let mut iterations = 0;
        for k in 1..=steps {
            let goal = if k == steps {
                *target
            } else {
                blend(&from, target, k as f64 / steps as f64)
            };
            iterations += descent.run(&mut q, &goal, settings)?;
        }
        let (ep, er) = descent.errors(&q, target)?;
        let better = best.as_ref().is_none_or(|b| ep + er < b.1 + b.2);
        if better {
            best = Some((q, ep, er, iterations));
        }
        if ep <= REACHED && er <= REACHED {
            break;
        }
    }
    // Last, seeded restarts from configurations drawn uniformly within the joint limits: of
    // those that reach the pose, the one nearest the start.
    let reached = |b: &Option<(Vec<f64>, f64, f64, usize)>| {
        b.as_ref().is_some_and(|b| b.1 <= REACHED && b.2 <= REACHED)
    };
    if !reached(&best) {
        let mut rng = StdRng::seed_from_u64(RESTART_SEED);
        let mut found: Option<(Vec<f64>, f64, f64, usize)> = None;
        let mut total = best.as_ref().map_or(0, |b| b.3);
        for _ in 0..RESTARTS {
            let mut q: Vec<f64> = joints
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect();
            total += descent.run(&mut q, target, settings)?;
            let (ep, er) = descent.errors(&q, target)?;
            if ep <= REACHED && er <= REACHED {
                let distance =
                    |x: &[f64]| -> f64 { x.iter().zip(start).map(|(a, b)| (a - b).powi(2)).sum() };
                if found.as_ref().is_none_or(|f| distance(&q) < distance(&f.0)) {
                    found = Some((q, ep, er, 0));
                }
            } else if best.as_ref().is_none_or(|b| ep + er < b.1 + b.2) {
                best = Some((q, ep, er, 0));
            }
        }
        if let Some(f) = found {
            best = Some(f);
        }
        if let Some(b) = best.as_mut() {
            b.3 = total;
        }
    }
    let (q, position_error, rotation_error, iterations) = best.expect("one attempt at least");
    if !(position_error <= REACHED && rotation_error <= REACHED) {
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

/// The pose `s` of the way from `a` to `b`: the position on the line, the rotation on the
/// geodesic.
fn blend(a: &Transform, b: &Transform, s: f64) -> Transform {
    let ra = Rotation3::from_matrix_unchecked(*a.rotation());
    let rb = Rotation3::from_matrix_unchecked(*b.rotation());
    let rotation = ra.slerp(&rb, s);
    let translation = a.translation() + (b.translation() - a.translation()) * s;
    Transform::new(rotation, translation)
}

/// The Levenberg–Marquardt iteration of [`solve`] for one frame, with its buffers.
struct Descent<'m> {
    model: &'m Model,
    ws: Workspace,
    body: usize,
    offset: Transform,
    root: Transform,
    cols: Vec<Vector6<f64>>,
    trial: Vec<f64>,
    step: Vec<f64>,
    held: Vec<bool>,
}

impl<'m> Descent<'m> {
    fn new(model: &'m Model, body: usize, offset: Transform) -> Self {
        let n = model.dof();
        Self {
            model,
            ws: Workspace::new(model),
            body,
            offset,
            root: model.base().root_pose,
            cols: Vec::with_capacity(n),
            trial: vec![0.0; n],
            step: vec![0.0; n],
            held: vec![false; n],
        }
    }

    /// The frame's pose in B at `q`.
    fn pose(&mut self, q: &[f64]) -> Result<Transform, Error> {
        forward_kinematics(self.model, &mut self.ws, q)?;
        Ok(self.root * *self.ws.body_pose(self.body) * self.offset)
    }

    /// Position and rotation error at `q` (m, rad).
    fn errors(&mut self, q: &[f64], target: &Transform) -> Result<(f64, f64), Error> {
        let e = self.error(q, target, false)?;
        Ok(norms(&e))
    }

    /// Pose error [rotation vector; position] at `q`, and with `jacobian` the columns of the
    /// geometric Jacobian in `self.cols`.
    fn error(
        &mut self,
        q: &[f64],
        target: &Transform,
        jacobian: bool,
    ) -> Result<Vector6<f64>, Error> {
        let x = self.pose(q)?;
        let e_r = rotation_vector(&(target.rotation() * x.rotation().transpose()));
        let e_p = target.translation() - x.translation();
        if jacobian {
            self.cols.clear();
            for (i, joint) in self.model.chain().joints().iter().enumerate() {
                let xi = self.root * *self.ws.body_pose(i);
                let a = xi.rotation() * joint.axis;
                let v = a.cross(&(x.translation() - xi.translation()));
                self.cols.push(Vector6::new(a.x, a.y, a.z, v.x, v.y, v.z));
            }
        }
        Ok(Vector6::new(e_r.x, e_r.y, e_r.z, e_p.x, e_p.y, e_p.z))
    }

    /// Iterates from `q` towards `target` (module doc) until reached to the tolerance or no step
    /// makes progress; `q` ends at the best configuration found. Returns the iterations.
    fn run(
        &mut self,
        q: &mut [f64],
        target: &Transform,
        settings: &IkSettings,
    ) -> Result<usize, Error> {
        let n = q.len();
        let joints = self.model.chain().joints();
        let mut e = self.error(q, target, true)?;
        let mut mu = 1e-2;
        let mut iterations = 0;
        while iterations < settings.max_iterations {
            let (ep, er) = norms(&e);
            if ep < settings.tolerance && er < settings.tolerance {
                break;
            }
            iterations += 1;
            let mut improved = false;
            for _ in 0..30 {
                // Joints at a limit that the step would push further out are held (their
                // columns dropped), and the step solved again without them.
                self.held.iter_mut().for_each(|h| *h = false);
                let mut solved = false;
                for _pass in 0..=n {
                    let mut jjt = Matrix6::<f64>::zeros();
                    for (c, h) in self.cols.iter().zip(&self.held) {
                        if !h {
                            jjt += c * c.transpose();
                        }
                    }
                    let m = jjt + Matrix6::identity() * (mu * mu);
                    let Some(y) = m.cholesky().map(|ch| ch.solve(&e)) else {
                        break;
                    };
                    let mut changed = false;
                    for (i, c) in self.cols.iter().enumerate() {
                        self.step[i] = if self.held[i] { 0.0 } else { c.dot(&y) };
                        let out = (q[i] <= joints[i].lower && self.step[i] < 0.0)
                            || (q[i] >= joints[i].upper && self.step[i] > 0.0);
                        if out && !self.held[i] {
                            self.held[i] = true;
                            changed = true;
                        }
                    }
                    solved = true;
                    if !changed {
                        break;
                    }
                }
                if !solved {
                    mu *= 4.0;
                    continue;
                }
                // At most MAX_STEP rad in any joint: the linearisation holds, and the iteration
                // does not leap to a far branch (or a limit) of the arm's inverse.
                let longest = self.step.iter().fold(0.0f64, |a, d| a.max(d.abs()));
                let scale = if longest > MAX_STEP {
                    MAX_STEP / longest
                } else {
                    1.0
                };
                for i in 0..n {
                    self.trial[i] =
                        (q[i] + scale * self.step[i]).clamp(joints[i].lower, joints[i].upper);
                }
                let trial = std::mem::take(&mut self.trial);
                let e_new = self.error(&trial, target, false);
                self.trial = trial;
                if e_new?.norm() < e.norm() {
                    q.copy_from_slice(&self.trial);
                    e = self.error(q, target, true)?;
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
        Ok(iterations)
    }
}

/// Position and rotation norms of a pose error [rotation; position].
fn norms(e: &Vector6<f64>) -> (f64, f64) {
    (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm())
}
