//! Buffers that the dynamics algorithms write into, sized once for a model.

use crate::spatial::{Force, Inertia, Motion, Transform};
use crate::{Error, Model};
use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Vector6};

/// Every buffer the algorithms of [`crate::algorithms`] need, sized once by
/// [`Workspace::new`] for one model; no algorithm allocates afterwards. Keep one per thread.
///
/// The buffers are grouped by what writes them; per-body results are readable through the
/// accessors below, and each algorithm's documentation says which of them it leaves valid.
#[derive(Clone, Debug)]
pub struct Workspace {
    n: usize,
    /// Per-body kinematics (all algorithms that take `q`).
    pub(crate) bodies: BodyStates,
    /// Composite-rigid-body inertias (crba, floating_mass_matrix, zero-momentum dynamics).
    pub(crate) composite: Vec<Inertia>,
    /// Articulated-body quantities (forward_dynamics, free_forward_dynamics).
    pub(crate) articulated: Articulated,
    /// Joint torques τ, N·m (the inverse dynamics).
    pub(crate) tau: DVector<f64>,
    /// Joint accelerations q̈, rad/s² (the forward dynamics).
    pub(crate) qdd: DVector<f64>,
    /// Fixed-base mass matrix M (crba).
    pub(crate) mass: DMatrix<f64>,
    /// Floating-base mass matrix (floating_mass_matrix).
    pub(crate) floating_mass: crate::algorithms::FloatingMassMatrix,
    /// Frame Jacobian, 6×n (frame_jacobian, payload_com_jacobian).
    pub(crate) jacobian: Matrix6xX<f64>,
}

/// Per-body kinematic state, body i in its own frame unless said otherwise.
#[derive(Clone, Debug)]
pub(crate) struct BodyStates {
    /// Pose of body i in its parent's frame (or the root frame A) at the last q.
    pub(crate) x_parent: Vec<Transform>,
    /// Pose of body i in the root frame A (forward_kinematics, jacobians).
    pub(crate) x_root: Vec<Transform>,
    /// Spatial velocity of body i, body coordinates.
    pub(crate) v: Vec<Motion>,
    /// Spatial acceleration of body i, body coordinates (gravity offset included, see
    /// [`Workspace::body_acceleration`]).
    pub(crate) a: Vec<Motion>,
    /// Net force on body i transmitted by joint i (RNEA), or momentum of the subtree (momentum),
    /// body coordinates.
    pub(crate) f: Vec<Force>,
}

/// Articulated-body inertias and bias forces of the ABA, body coordinates.
#[derive(Clone, Debug)]
pub(crate) struct Articulated {
    /// Articulated inertia I^A_i.
    pub(crate) inertia: Vec<Matrix6<f64>>,
    /// Articulated bias force p^A_i.
    pub(crate) bias: Vec<Force>,
    /// Velocity-product acceleration c_i = v_i × S_i q̇_i.
    pub(crate) c: Vec<Motion>,
    /// U_i = I^A_i S_i.
    pub(crate) u: Vec<Vector6<f64>>,
    /// D_i = S_iᵀ U_i.
    pub(crate) d: Vec<f64>,
    /// u_i = τ_i − S_iᵀ p^A_i.
    pub(crate) u_tau: Vec<f64>,
}

impl Workspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Workspace {
        let n = model.dof();
        Workspace {
            n,
            bodies: BodyStates {
                x_parent: vec![Transform::identity(); n],
                x_root: vec![Transform::identity(); n],
                v: vec![Motion::zero(); n],
                a: vec![Motion::zero(); n],
                f: vec![Force::zero(); n],
            },
            composite: vec![Inertia::zero(); n],
            articulated: Articulated {
                inertia: vec![Matrix6::zeros(); n],
                bias: vec![Force::zero(); n],
                c: vec![Motion::zero(); n],
                u: vec![Vector6::zeros(); n],
                d: vec![0.0; n],
                u_tau: vec![0.0; n],
            },
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            mass: DMatrix::zeros(n, n),
            floating_mass: crate::algorithms::FloatingMassMatrix::zeros(n),
            jacobian: Matrix6xX::zeros(n),
        }
    }

    /// Number of joints the workspace is sized for.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The joint-torque buffer τ (N·m) as left by the last inverse dynamics ([`rnea`],
    /// [`floating_rnea`], [`hold_wrench`], zero-momentum dynamics).
    ///
    /// [`rnea`]: crate::algorithms::rnea
    /// [`floating_rnea`]: crate::algorithms::floating_rnea
    /// [`hold_wrench`]: crate::algorithms::hold_wrench
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// Pose of body `i` in the root frame A, as left by the last
    /// [`forward_kinematics`](crate::algorithms::forward_kinematics) or jacobian call.
    /// Panics if `i` ≥ the number of bodies.
    pub fn body_pose(&self, i: usize) -> &Transform {
        &self.bodies.x_root[i]
    }

    /// Spatial velocity of body `i` in its own frame, as left by the last algorithm that takes
    /// joint rates (RNEA, ABA, their floating versions, momentum, kinetic energy); for a
    /// floating base it includes the base's motion. Panics if `i` is out of range.
    pub fn body_velocity(&self, i: usize) -> &Motion {
        &self.bodies.v[i]
    }

    /// Spatial acceleration of body `i` in its own frame, as left by the last RNEA or ABA
    /// (fixed or floating). Gravity enters as a fictitious upward acceleration of the root
    /// (Featherstone's trick), so this is the true acceleration minus gravity's: add `[0; g]`
    /// (in body coordinates) to get the acceleration relative to inertial space. Panics if `i`
    /// is out of range.
    pub fn body_acceleration(&self, i: usize) -> &Motion {
        &self.bodies.a[i]
    }

    /// `Ok` if this workspace fits `model`.
    pub(crate) fn check(&self, model: &Model) -> Result<(), Error> {
        if self.n == model.dof() {
            Ok(())
        } else {
            Err(Error::WorkspaceMismatch {
                workspace: self.n,
                model: model.dof(),
            })
        }
    }
}
