//! The feedforward: from a time law λ(t) along a path to the motor command q_m(t), the motor
//! torque τ_m(t) it costs and, for a controlled base, the base wrench f_b(t) (paper section 4,
//! eqs. 7–11).
//!
//! # Stages
//!
//! 1. **Desired trajectory.** q_d(t) = q(λ(t)) and its time derivatives by the chain rule
//!    ([`crate::trajectory`]).
//! 2. **Rigid-body terms.** The link-side torque demand τ(t) = A(λ) λ̈ + B(λ) λ̇² + G(λ) from the
//!    [`PathDynamics`] fitted once per path: fixed base (eq. 7), controlled base (the same, plus
//!    f_b from the top row of eq. 3 with α_B = 0), free base started at rest (eqs. 10–11, base
//!    twist from zero momentum).
//!
//!    Gravity (the model's, see [`crate::scenario`]): G(λ) loads a fixed base's joints, and a
//!    controlled base's f_b carries the weight of base, arm and payload. A free base in uniform
//!    gravity falls freely: its joint torques are those of zero gravity (equivalence
//!    principle), so no G is fitted for it.
//! 3. **Inversion of the joint elasticity** (eq. 8). With v = τ + K q + b_l q̇ the spring law
//!    gives (K/N) q_m + (b_l/N) q̇_m = v. For b_l = 0 this is algebraic, q_m = N v / K, and
//!    q̇_m, q̈_m follow from v̇, v̈ exactly (they need q⃛ and q⁗: the profile's jerk and snap).
//!    For b_l > 0 it is a stable first-order filter, solved exactly on each control interval
//!    (see [`crate::motor`]).
//! 4. **Motor torque** (eq. 6): τ_m = I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q) + (b_l/N)(q̇_m/N − q̇),
//!    in continuous time.
//!
//! # Which instant a command sample stands for
//!
//! The motor command is applied by a zero-order hold: sample k is held over [t_k, t_k + h),
//! h = 1/rate. Holding q_m(t_k) would delay the command by h/2 on average, an O(h) error that
//! the elastic links turn into a tracking error. flextraj therefore sends q_m(t_k + h/2), the
//! value at the middle of the hold: its difference from the true command has zero mean over the
//! interval to O(h²), which is what the slow link dynamics see. The trajectory file's `t` column
//! keeps t_k (when the sample is applied); q, q̇ and τ_m in that row are at t_k.

use crate::path::Jet;
use crate::path::Path;
use crate::pathdyn::{OutputJet, PathDynScratch, PathDynamics, RigidEval};
use crate::scenario::BaseMode;
use flextraj_dynamics::algorithms as alg;
use flextraj_dynamics::{Model, ModelSpec, Workspace};
use std::sync::Arc;

pub(crate) mod error;
pub use error::FeedforwardError;

/// Inverse dynamics along the path for one base mode, as [`RigidEval`] for the path fit.
struct Rigid<'m> {
    model: &'m Model,
    /// The same model without gravity.
    model_free: Model,
    ws: Workspace,
    mode: BaseMode,
}

impl<'m> Rigid<'m> {
    fn new(model: &'m Model, mode: BaseMode) -> Result<Self, FeedforwardError> {
        let spec = ModelSpec {
            gravity: nalgebra::Vector3::zeros(),
            ..model.spec().clone()
        };
        Ok(Self {
            model,
            model_free: Model::new(spec)?,
            ws: Workspace::new(model),
            mode,
        })
    }
}

impl RigidEval for Rigid<'_> {
    fn dim(&self) -> usize {
        self.model.dof()
            + if self.mode == BaseMode::Controlled {
                6
            } else {
                0
            }
    }

    fn eval(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], gravity: bool, out: &mut [f64]) {
        let model = if gravity {
            self.model
        } else {
            &self.model_free
        };
        let n = model.dof();
        // The inputs come from a validated path and model: the dynamics cannot fail on them
        // (lengths match by construction); a failure would be a bug, reported as NaN outputs.
        let ok = match self.mode {
            BaseMode::Fixed => alg::rnea(model, &mut self.ws, q, qd, qdd)
                .map(|tau| out[..n].copy_from_slice(tau.as_slice()))
                .is_ok(),
            BaseMode::Controlled => match alg::hold_wrench(model, &mut self.ws, q, qd, qdd) {
                Ok(f) => {
                    out[..n].copy_from_slice(self.ws.tau().as_slice());
                    out[n..n + 6].copy_from_slice(f.to_vector().as_slice());
                    true
                }
                Err(_) => false,
            },
            BaseMode::Free => {
                alg::free_inverse_dynamics_zero_momentum(model, &mut self.ws, q, qd, qdd)
                    .map(|r| out[..n].copy_from_slice(r.tau.as_slice()))
                    .is_ok()
            }
        };
        if !ok {
            out.fill(f64::NAN);
        }
    }
}

/// Everything the feedforward needs that depends on the path and the model only: built once,
/// reused for every time law (every candidate η of the optimiser).
#[derive(Clone)]
pub struct Feedforward {
    n: usize,
    mode: BaseMode,
    path: Arc<dyn Path>,
    pathdyn: PathDynamics,
    drives: Vec<flextraj_dynamics::Drive>,
    /// A free base moving at t = 0: its momentum along one time law ([`Self::with_base_motion`]).
    moving: Option<Arc<crate::moving_base::BaseMotion>>,
}

impl std::fmt::Debug for Feedforward {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Feedforward")
            .field("n", &self.n)
            .field("mode", &self.mode)
            .field("pathdyn", &self.pathdyn)
            .field("drives", &self.drives)
            .field("moving", &self.moving)
            .finish_non_exhaustive()
    }
}

/// Per-thread scratch buffers of a [`Feedforward`].
#[derive(Clone, Debug)]
pub struct Scratch {
    path: Jet,
    pd: PathDynScratch,
    y: OutputJet,
    moving: Option<(crate::moving_base::MovingScratch, Vec<[f64; 3]>)>,
}

/// The feedforward state at one instant (all vectors one entry per joint, except `f_b`).
#[derive(Clone, Debug)]
pub struct Instant {
    /// [λ, λ̇, λ̈, λ⃛, λ⁗].
    pub lambda: [f64; 5],
    /// q_d and its four time derivatives.
    pub q: Jet,
    /// Link-side joint torque τ (rigid-body demand), N·m.
    pub tau: Vec<f64>,
    /// The demand of eq. 8 per joint, [v, v̇, v̈] with v = τ + K q + b_l q̇ (N·m, N·m/s, N·m/s²).
    pub demand: Vec<crate::motor::Demand>,
    /// Motor angle q_m (motor side), rad; b_l = 0 only (else see [`crate::motor`]).
    pub q_m: Vec<f64>,
    /// Motor rate q̇_m, rad/s.
    pub q_m_d1: Vec<f64>,
    /// Motor acceleration q̈_m, rad/s².
    pub q_m_d2: Vec<f64>,
    /// Motor torque τ_m (eq. 6), N·m.
    pub tau_m: Vec<f64>,
    /// Base wrench [n; f] in B (controlled base), N·m and N.
    pub f_b: [f64; 6],
}

impl Instant {
    /// Zeros for `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            lambda: [0.0; 5],
            q: Jet::new(n),
            tau: vec![0.0; n],
            demand: vec![[0.0; 3]; n],
            q_m: vec![0.0; n],
            q_m_d1: vec![0.0; n],
            q_m_d2: vec![0.0; n],
            tau_m: vec![0.0; n],
            f_b: [0.0; 6],
        }
    }
}

impl Feedforward {
    /// Fits the path dynamics of `path` (any [`Path`]: the scenario's line or spline, or a
    /// caller's own) on `model` for base mode `mode`, piece by piece between its
    /// [`Path::breaks`].
    pub fn new<P: Path + Clone + 'static>(
        model: &Model,
        path: &P,
        mode: BaseMode,
    ) -> Result<Self, FeedforwardError> {
        Self::with_path(model, Arc::new(path.clone()), mode)
    }

    /// [`Feedforward::new`] with a shared path.
    pub fn with_path(
        model: &Model,
        path: Arc<dyn Path>,
        mode: BaseMode,
    ) -> Result<Self, FeedforwardError> {
        let n = model.dof();
        if path.dof() != n {
            return Err(FeedforwardError::Dof {
                path: path.dof(),
                model: n,
            });
        }
        let mut rigid = Rigid::new(model, mode)?;
        let gravity = mode != BaseMode::Free && model.gravity().norm() > 0.0;
        let pathdyn = PathDynamics::fit(path.as_ref(), &path.breaks(), &mut rigid, gravity);
        Ok(Self {
            n,
            mode,
            path,
            pathdyn,
            drives: model.drives().to_vec(),
            moving: None,
        })
    }

    /// This feedforward for a free base that moves at t = 0 with body twist `initial_twist`
    /// ([ω; v] in B, rad/s and m/s) along the time law `profile`: the base's momentum and pose
    /// are integrated on a grid of `step` seconds up to `horizon` seconds
    /// ([`crate::moving_base`]), and [`Self::eval_at`] adds the torques the momentum causes.
    /// The path dynamics are shared, not refitted.
    ///
    /// Errors: a base mode other than free, a step or horizon that is not finite and positive,
    /// a dynamics failure.
    pub fn with_base_motion(
        &self,
        model: &Model,
        profile: &flextraj_profile::Profile,
        initial_twist: [f64; 6],
        step: f64,
        horizon: f64,
    ) -> Result<Self, FeedforwardError> {
        if self.mode != BaseMode::Free {
            return Err(FeedforwardError::Setting {
                name: "initial base twist (largest component)",
                value: initial_twist.iter().fold(0.0, |m, x| f64::max(m, x.abs())),
                expected: "zero unless the base is free (a fixed or controlled base is held still)",
            });
        }
        let motion = crate::moving_base::BaseMotion::new(
            model,
            self.path.clone(),
            profile,
            initial_twist,
            step,
            horizon,
        )?;
        Ok(Self {
            moving: Some(Arc::new(motion)),
            ..self.clone()
        })
    }

    /// The moving base's motion, when [`Self::with_base_motion`] built one.
    pub fn base_motion(&self) -> Option<&crate::moving_base::BaseMotion> {
        self.moving.as_deref()
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The base mode the terms were fitted for.
    pub fn base_mode(&self) -> BaseMode {
        self.mode
    }

    /// Size of the path-dynamics interpolants: (pieces, largest number of coefficients).
    pub fn pathdyn_size(&self) -> (usize, usize) {
        self.pathdyn.size()
    }

    /// The drives, root to tip.
    pub fn drives(&self) -> &[flextraj_dynamics::Drive] {
        &self.drives
    }

    /// The path.
    pub fn path(&self) -> &dyn Path {
        self.path.as_ref()
    }

    /// Whether every drive has b_l = 0, so that q_m is algebraic in the trajectory.
    pub fn algebraic(&self) -> bool {
        self.drives.iter().all(|d| d.link_damping == 0.0)
    }

    /// Scratch buffers for [`Self::eval`].
    pub fn scratch(&self) -> Scratch {
        Scratch {
            path: Jet::new(self.n),
            pd: self.pathdyn.scratch(),
            y: self.pathdyn.output(),
            moving: self
                .moving
                .as_ref()
                .map(|m| (m.scratch(), vec![[0.0; 3]; self.n])),
        }
    }

    /// Evaluates the feedforward at the time-law state `lambda` = [λ, λ̇, λ̈, λ⃛, λ⁗] into `out`.
    /// The motor quantities are exact for b_l = 0; with b_l > 0 `q_m`, `q_m_d1`, `q_m_d2` and
    /// `tau_m` hold the b_l = 0 values and the caller filters (see [`crate::motor`]).
    /// Allocation-free.
    ///
    /// A moving base's torques need the time: see [`Self::eval_at`]; `eval` leaves them out.
    pub fn eval(&self, lambda: &[f64; 5], s: &mut Scratch, out: &mut Instant) {
        self.eval_demand(lambda, s, out);
        self.motor(out);
    }

    /// [`Self::eval`] at time `t` (s) of the time law, `lambda` = λ(t) and its derivatives: for a
    /// base moving at t = 0 ([`Self::with_base_motion`]) the torques its momentum causes are
    /// added. Allocation-free.
    pub fn eval_at(&self, t: f64, lambda: &[f64; 5], s: &mut Scratch, out: &mut Instant) {
        self.eval_demand_at(t, lambda, s, out);
        self.motor(out);
    }

    /// [`Self::eval_demand`] at time `t` (see [`Self::eval_at`]). Allocation-free.
    pub fn eval_demand_at(&self, t: f64, lambda: &[f64; 5], s: &mut Scratch, out: &mut Instant) {
        self.eval_demand(lambda, s, out);
        if let (Some(m), Some((ms, extra))) = (&self.moving, &mut s.moving) {
            m.torque(t, ms, extra);
            for ((tau, d), e) in out
                .tau
                .iter_mut()
                .zip(out.demand.iter_mut())
                .zip(extra.iter())
            {
                *tau += e[0];
                for (dk, ek) in d.iter_mut().zip(e) {
                    *dk += ek;
                }
            }
        }
    }

    /// The motor quantities of `out` from its demand (b_l = 0 values).
    fn motor(&self, out: &mut Instant) {
        let q = out.q.order(0);
        let q1 = out.q.order(1);
        for (i, d) in self.drives.iter().enumerate() {
            let gain = d.gear_ratio / d.stiffness;
            let [v, v1, v2] = out.demand[i];
            out.q_m[i] = gain * v;
            out.q_m_d1[i] = gain * v1;
            out.q_m_d2[i] = gain * v2;
            out.tau_m[i] = crate::motor::motor_torque(
                d,
                &[out.q_m[i], out.q_m_d1[i], out.q_m_d2[i]],
                &[q[i], q1[i]],
            );
        }
    }

    /// The part of [`Self::eval`] that the motor inversion needs: `lambda`, `q`, `tau`,
    /// `demand` and `f_b` of `out` (the motor fields are left as they were). Allocation-free.
    pub fn eval_demand(&self, lambda: &[f64; 5], s: &mut Scratch, out: &mut Instant) {
        let n = self.n;
        out.lambda = *lambda;
        self.path.eval(lambda[0], &mut s.path);
        crate::trajectory::chain_rule(&s.path, lambda, &mut out.q);
        self.pathdyn.eval(lambda, &mut s.pd, &mut s.y);
        let (q, q1) = (&out.q.order(0)[..n], &out.q.order(1)[..n]);
        let (q2, q3) = (&out.q.order(2)[..n], &out.q.order(3)[..n]);
        let (y, y1, y2) = (&s.y.y[..n], &s.y.y_d1[..n], &s.y.y_d2[..n]);
        let (taus, demand) = (&mut out.tau[..n], &mut out.demand[..n]);
        for (i, d) in self.drives[..n].iter().enumerate() {
            let (k, bl) = (d.stiffness, d.link_damping);
            let tau = y[i];
            // v = τ + K q + b_l q̇ and its derivatives.
            taus[i] = tau;
            demand[i] = [
                tau + k * q[i] + bl * q1[i],
                y1[i] + k * q1[i] + bl * q2[i],
                y2[i] + k * q2[i] + bl * q3[i],
            ];
        }
        if self.mode == BaseMode::Controlled {
            out.f_b.copy_from_slice(&s.y.y[n..n + 6]);
        }
    }
}
