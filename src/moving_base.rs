//! A free base that is already moving when the motion starts: its momentum, its propagated pose
//! and the joint torques it adds to the at-rest feedforward.
//!
//! # What changes
//!
//! The scenario's `base.initial_twist` V₀ (body twist of B in B at t = 0) gives the system the
//! momentum h_I = M_b(q₀) V₀ (the joints start at rest), constant in the inertial frame since no
//! wrench acts on a free base. In B it turns with the base: h_B(t) = Ad*(g(t)⁻¹) h_I, which obeys
//!
//! ```text
//! dh_B/dt = −V_B ×* h_B,      V_B = M_b⁻¹ (h_B − M_br q̇)      (eqs. 10–11 with h ≠ 0)
//! dg/dt   = g V̂_B
//! ```
//!
//! so the base twist along the plan depends on the base pose g = (R_IB, p_IB), which is no
//! longer a function of λ alone: it depends on the time law. [`BaseMotion`] integrates h_B and
//! g along one time law, on a uniform grid: classical RK4 for h_B (six numbers) and the
//! commutator-free Lie-group RK4 of [`crate::sim::se3`] for g on the same stages, as the
//! simulator does. Between grid points h_B is the cubic Hermite through its values and rates.
//! Both are fourth order; on the tumbling case study (`scenarios/case1_tumbling.toml`, grid
//! step one control period) halving the step changes the joint torques by less than 1e-12 N·m
//! and the base attitude by less than 1e-12 rad (`tests/moving_base.rs`).
//!
//! # Torques
//!
//! The joint torques are those of the free-floating inverse dynamics at momentum h_B
//! ([`free_inverse_dynamics`]). They split as τ = τ₀ + τ_h: τ₀ is the at-rest feedforward (the
//! path dynamics A, B of [`crate::pathdyn`], exact derivatives) and τ_h = τ(h_B) − τ(0) what the
//! momentum adds. τ_h does not depend on q̈ (the q̈ coefficient is the same at any momentum), so
//! it has no jump at the snap switches of the profile; its first two time derivatives, which
//! eq. 8 needs (q̇_m, q̈_m and τ_m), are central differences over ±[`DIFF_STEP`] (one-sided
//! at the ends of the grid), accurate to about 1e-7 of their size.
//!
//! Only the angular momentum about the system COM matters for the torques: a pure initial
//! velocity of the base (no rotation) moves everything along at that velocity and changes no
//! torque (Galilean invariance).
//!
//! Gravity is left out (a free base falls freely: [`crate::sim`]).

use crate::path::{Jet, Path};
use crate::sim::se3::BasePose;
use flextraj_dynamics::algorithms::{free_inverse_dynamics, momentum};
use flextraj_dynamics::{Force, Model, ModelSpec, Motion, Workspace};
use flextraj_profile::Profile;
use nalgebra::{Vector3, Vector6};
use std::sync::Arc;

/// Step of the finite differences of τ_h, s.
pub const DIFF_STEP: f64 = 1e-3;

/// The momentum and pose of a moving free base along one time law (module docs).
#[derive(Clone)]
pub struct BaseMotion {
    model: Model,
    profile: Profile,
    path: Arc<dyn Path>,
    step: f64,
    initial_twist: [f64; 6],
    momentum: Vec<Vector6<f64>>,
    rate: Vec<Vector6<f64>>,
    pose: Vec<BasePose>,
    twist: Vec<Vector6<f64>>,
}

impl std::fmt::Debug for BaseMotion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BaseMotion")
            .field("step", &self.step)
            .field("initial_twist", &self.initial_twist)
            .field("points", &self.momentum.len())
            .finish_non_exhaustive()
    }
}

/// Scratch buffers of [`BaseMotion::torque`].
#[derive(Clone, Debug)]
pub struct MovingScratch {
    ws: Workspace,
    path: Jet,
    q: Jet,
    values: [Vec<f64>; 4],
}

/// The joint state at time t along the time law: λ-jet, then q, q̇, q̈ in `s.q`.
fn joint_state(profile: &Profile, path: &dyn Path, t: f64, pj: &mut Jet, qj: &mut Jet) {
    let lam = profile.eval(t);
    path.eval(lam[0], pj);
    crate::trajectory::chain_rule(pj, &lam, qj);
}

impl BaseMotion {
    /// Integrates the base's momentum and pose along `profile` on `path` from the initial twist
    /// `initial_twist` = [ω; v] (B, rad/s and m/s) for `horizon` seconds on a grid of `step`
    /// seconds. `model`'s gravity is ignored.
    ///
    /// Errors: a step or horizon that is not finite and positive, a dynamics failure.
    pub fn new(
        model: &Model,
        path: Arc<dyn Path>,
        profile: &Profile,
        initial_twist: [f64; 6],
        step: f64,
        horizon: f64,
    ) -> Result<Self, crate::feedforward::error::FeedforwardError> {
        use crate::feedforward::error::FeedforwardError as E;
        for (name, value) in [("base motion step (s)", step), ("horizon (s)", horizon)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(E::Setting {
                    name,
                    value,
                    expected: "finite and > 0",
                });
            }
        }
        let points = (horizon / step).ceil() as usize + 1;
        crate::limits::plan_samples(horizon, 1.0 / step).map_err(|_| E::Setting {
            name: "base motion grid points",
            value: points as f64,
            expected: "at most flextraj::limits::MAX_PLAN_SAMPLES",
        })?;
        let model = Model::new(ModelSpec {
            gravity: Vector3::zeros(),
            ..model.spec().clone()
        })?;
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let (mut pj, mut qj) = (Jet::new(n), Jet::new(n));
        let zeros = vec![0.0; n];
        joint_state(profile, path.as_ref(), 0.0, &mut pj, &mut qj);
        let v0 = Motion::from_vector(&Vector6::from_row_slice(&initial_twist));
        let h0 = momentum(&model, &mut ws, qj.order(0), qj.order(1), &v0)?.to_vector();
        let mut rhs = |t: f64, h: &Vector6<f64>| -> Result<(Vector6<f64>, Vector6<f64>), E> {
            joint_state(profile, path.as_ref(), t, &mut pj, &mut qj);
            let hf = Force::from_vector(h);
            let r = free_inverse_dynamics(&model, &mut ws, qj.order(0), qj.order(1), &zeros, &hf)?;
            let v = r.base_twist;
            Ok(((-v.cross_force(&hf).to_vector()), v.to_vector()))
        };
        let mut out = Self {
            model: model.clone(),
            profile: profile.clone(),
            path: path.clone(),
            step,
            initial_twist,
            momentum: Vec::with_capacity(points),
            rate: Vec::with_capacity(points),
            pose: Vec::with_capacity(points),
            twist: Vec::with_capacity(points),
        };
        let mut h = h0;
        let mut pose = BasePose::identity();
        let (mut k1, mut v1) = rhs(0.0, &h)?;
        for j in 0..points {
            let t = j as f64 * step;
            out.momentum.push(h);
            out.rate.push(k1);
            out.pose.push(pose);
            out.twist.push(v1);
            if j + 1 == points {
                break;
            }
            let (k2, v2) = rhs(t + 0.5 * step, &(h + k1 * (0.5 * step)))?;
            let (k3, v3) = rhs(t + 0.5 * step, &(h + k2 * (0.5 * step)))?;
            let (k4, v4) = rhs(t + step, &(h + k3 * step))?;
            pose.advance_cf4(step, [&v1, &v2, &v3, &v4]);
            h += (k1 + (k2 + k3) * 2.0 + k4) * (step / 6.0);
            (k1, v1) = rhs(t + step, &h)?;
        }
        Ok(out)
    }

    /// The grid step, s.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The initial base twist [ω; v] in B, rad/s and m/s.
    pub fn initial_twist(&self) -> [f64; 6] {
        self.initial_twist
    }

    /// The end of the grid, s.
    pub fn horizon(&self) -> f64 {
        (self.momentum.len() - 1) as f64 * self.step
    }

    /// Base pose in the inertial frame (B at t = 0) at grid point `j` (time j·step).
    pub fn pose(&self, j: usize) -> Option<&BasePose> {
        self.pose.get(j)
    }

    /// Base body twist [ω; v] in B at grid point `j`.
    pub fn twist(&self, j: usize) -> Option<&Vector6<f64>> {
        self.twist.get(j)
    }

    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.momentum.len()
    }

    /// Whether the grid is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.momentum.is_empty()
    }

    /// The system momentum h_B (in B, angular about the base COM) at time `t`, by cubic Hermite
    /// interpolation of the grid; NaN outside [0, horizon].
    pub fn momentum_at(&self, t: f64) -> Vector6<f64> {
        let last = self.momentum.len() - 1;
        let x = t / self.step;
        if !(x >= 0.0 && x <= last as f64 + 1e-9) {
            return Vector6::repeat(f64::NAN);
        }
        let j = (x.floor() as usize).min(last.saturating_sub(1));
        if last == 0 {
            return self.momentum[0];
        }
        let s = x - j as f64;
        let (h0, h1) = (&self.momentum[j], &self.momentum[j + 1]);
        let (d0, d1) = (self.rate[j] * self.step, self.rate[j + 1] * self.step);
        let s2 = s * s;
        let s3 = s2 * s;
        h0 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + d0 * (s3 - 2.0 * s2 + s)
            + h1 * (-2.0 * s3 + 3.0 * s2)
            + d1 * (s3 - s2)
    }

    /// Scratch buffers for [`Self::torque`].
    pub fn scratch(&self) -> MovingScratch {
        let n = self.model.dof();
        MovingScratch {
            ws: Workspace::new(&self.model),
            path: Jet::new(n),
            q: Jet::new(n),
            values: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// τ_h(t) = τ(h_B(t)) − τ(0) at time t into `out` (N·m).
    fn torque_at(&self, t: f64, s: &mut MovingScratch, which: usize) {
        joint_state(&self.profile, self.path.as_ref(), t, &mut s.path, &mut s.q);
        let h = Force::from_vector(&self.momentum_at(t));
        let (q, qd, qdd) = (s.q.order(0), s.q.order(1), s.q.order(2));
        let [a, rest @ ..] = &mut s.values;
        let out = &mut rest[which - 1];
        match free_inverse_dynamics(&self.model, &mut s.ws, q, qd, qdd, &h) {
            Ok(r) => out.copy_from_slice(r.tau.as_slice()),
            Err(_) => out.fill(f64::NAN),
        }
        match free_inverse_dynamics(&self.model, &mut s.ws, q, qd, qdd, &Force::zero()) {
            Ok(r) => a.copy_from_slice(r.tau.as_slice()),
            Err(_) => a.fill(f64::NAN),
        }
        for (o, z) in out.iter_mut().zip(a.iter()) {
            *o -= z;
        }
    }

    /// The torque the momentum adds, τ_h, and its first two time derivatives at time `t`, per
    /// joint [τ_h, τ̇_h, τ̈_h] (N·m, N·m/s, N·m/s²), into `out`. Allocation-free.
    pub fn torque(&self, t: f64, s: &mut MovingScratch, out: &mut [[f64; 3]]) {
        let d = DIFF_STEP;
        let horizon = self.horizon();
        // stencil offsets (in units of d) and weights for value, first and second derivative
        let (offsets, w): ([f64; 3], [[f64; 3]; 3]) = if t - d >= 0.0 && t + d <= horizon {
            (
                [-1.0, 0.0, 1.0],
                [[0.0, 1.0, 0.0], [-0.5, 0.0, 0.5], [1.0, -2.0, 1.0]],
            )
        } else if t - d < 0.0 {
            (
                [0.0, 1.0, 2.0],
                [[1.0, 0.0, 0.0], [-1.5, 2.0, -0.5], [1.0, -2.0, 1.0]],
            )
        } else {
            (
                [-2.0, -1.0, 0.0],
                [[0.0, 0.0, 1.0], [0.5, -2.0, 1.5], [1.0, -2.0, 1.0]],
            )
        };
        for (k, off) in offsets.iter().enumerate() {
            self.torque_at(t + off * d, s, k + 1);
        }
        let scale = [1.0, 1.0 / d, 1.0 / (d * d)];
        for (i, o) in out.iter_mut().enumerate() {
            for (order, (wk, sc)) in w.iter().zip(scale).enumerate() {
                o[order] =
                    (wk[0] * s.values[1][i] + wk[1] * s.values[2][i] + wk[2] * s.values[3][i]) * sc;
            }
        }
    }
}
