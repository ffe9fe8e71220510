//! What a run achieved against the desired motion.
//!
//! All figures are taken at the recorded control instants t_j. With e_i(t_j) = q_i(t_j) −
//! q_d,i(t_j) the link error (rad; q_d from the plan, exact at its rows, held at its last value
//! after them):
//!
//! - **during the motion** (t_j ≤ T_f) and **after it** (t_j > T_f): RMS √(mean e²) and max |e|
//!   per joint; overall, the RMS over all joints and instants and the largest max;
//! - **residual vibration** per joint: half the peak-to-peak swing of q over the settling window
//!   t_j > T_f, ½ (max q − min q): the amplitude of the "brakes-on" oscillation about its
//!   centre, so that a static offset (part of the after-motion error) does not count;
//! - **end-point error** |p(t_j) − p_d(t_j)| (m) of the payload COM (without a payload, the
//!   last body's origin) in the inertial frame, p from the simulated q and base pose, p_d from
//!   q_d and, for a free base, the base pose of the rigid system following q_d at zero momentum
//!   (V_B = −M_b⁻¹ M_br q̇_d, integrated with the same CF4 rule over each control interval,
//!   q_d and q̇_d at its middle from the Hermite interpolant);
//! - **base motion** (free base): the rotation angle of R_IB (rad) and the displacement of the
//!   base COM (m), max over the run and at its end;
//! - the peak motor torque and the peak hold wrench per component (controlled base).

use super::kinematics::end_point_inertial;
use super::se3::BasePose;
use super::signal::{Signal, SignalPoint};
use super::simulator::Run;
use super::SimError;
use crate::scenario::BaseMode;
use flextraj_dynamics::algorithms::free_inverse_dynamics_zero_momentum;
use flextraj_dynamics::{Model, Workspace};
use nalgebra::{DMatrix, DVector, Vector6};

/// Error figures of one joint, rad (torque N·m).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct JointMetrics {
    /// The joint's name.
    pub name: String,
    /// RMS link error during the motion, rad.
    pub rms_motion: f64,
    /// Max |link error| during the motion, rad.
    pub max_motion: f64,
    /// RMS link error after the motion, rad (None without a settling window).
    pub rms_after: Option<f64>,
    /// Max |link error| after the motion, rad.
    pub max_after: Option<f64>,
    /// Residual vibration amplitude after the motion, rad.
    pub residual_vibration: Option<f64>,
    /// Peak |τ_m|, N·m, motor side (see [`Run::peak_motor_torque`]).
    pub peak_motor_torque: f64,
}

/// The same figures over all joints: RMS over joints and instants, max over joints.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Overall {
    /// rad.
    pub rms_motion: f64,
    /// rad.
    pub max_motion: f64,
    /// rad.
    pub rms_after: Option<f64>,
    /// rad.
    pub max_after: Option<f64>,
    /// rad.
    pub residual_vibration: Option<f64>,
}

/// End-point (payload COM) position error, m.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EndPointMetrics {
    /// Max error during the motion, m.
    pub max_motion: f64,
    /// Max error after the motion, m.
    pub max_after: Option<f64>,
    /// Error at the last instant, m.
    pub last: f64,
}

/// Base motion of a free base.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BaseMotion {
    /// Largest rotation angle of the base from its initial attitude, rad.
    pub max_attitude_change: f64,
    /// Rotation angle at the last instant, rad.
    pub last_attitude_change: f64,
    /// Largest displacement of the base COM, m.
    pub max_displacement: f64,
    /// Displacement of the base COM at the last instant, m.
    pub last_displacement: f64,
}

/// The figures of a run (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Per joint, root to tip.
    pub joints: Vec<JointMetrics>,
    /// Over all joints.
    pub overall: Overall,
    /// End-point error.
    pub end_point: EndPointMetrics,
    /// Free base only.
    pub base_motion: Option<BaseMotion>,
    /// Controlled base only: peak |f_b| per component [n_x, n_y, n_z, F_x, F_y, F_z], N·m and N.
    pub peak_hold_wrench: Option<[f64; 6]>,
}

/// The metrics and the time series they come from.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The figures.
    pub metrics: Metrics,
    /// Link error q − q_d, rad, joints × instants.
    pub link_error: DMatrix<f64>,
    /// End-point error, m, per instant.
    pub end_point_error: Vec<f64>,
}

/// Compares `run` with the desired link trajectory `desired` (rad) on a base of mode `base`,
/// the motion ending at `motion_end` (s).
///
/// Errors: a desired signal whose channels are not the joints.
pub fn evaluate(
    model: &Model,
    ws: &mut Workspace,
    run: &Run,
    desired: &dyn Signal,
    motion_end: f64,
    base: BaseMode,
) -> Result<Evaluation, SimError> {
    let n = model.dof();
    if desired.channels() != n {
        return Err(SimError::Length {
            what: "desired trajectory channels".into(),
            len: desired.channels(),
            expected: n,
        });
    }
    let rec = &run.record;
    let rows = rec.len();
    let mut point = SignalPoint::zeros(n);
    let mut q_d = DMatrix::zeros(n, rows);
    for (j, &t) in rec.t.iter().enumerate() {
        super::signal::eval_at(desired, t, &mut point);
        q_d.set_column(j, &point.value);
    }
    let link_error = &rec.q - &q_d;
    let during: Vec<usize> = (0..rows).filter(|&j| rec.t[j] <= motion_end).collect();
    let after: Vec<usize> = (0..rows).filter(|&j| rec.t[j] > motion_end).collect();

    let joints = model
        .chain()
        .joints()
        .iter()
        .enumerate()
        .map(|(i, joint)| {
            let e = link_error.row(i);
            let (rms_motion, max_motion) = rms_max(during.iter().map(|&j| e[j]));
            let after_fig = (!after.is_empty()).then(|| rms_max(after.iter().map(|&j| e[j])));
            JointMetrics {
                name: joint.name.clone(),
                rms_motion,
                max_motion,
                rms_after: after_fig.map(|f| f.0),
                max_after: after_fig.map(|f| f.1),
                residual_vibration: half_swing(after.iter().map(|&j| rec.q[(i, j)])),
                peak_motor_torque: run.peak_motor_torque[i],
            }
        })
        .collect::<Vec<_>>();
    let overall = Overall {
        rms_motion: rms_of_rms(joints.iter().map(|j| j.rms_motion)),
        max_motion: joints.iter().map(|j| j.max_motion).fold(0.0, f64::max),
        rms_after: (!after.is_empty())
            .then(|| rms_of_rms(joints.iter().filter_map(|j| j.rms_after))),
        max_after: (!after.is_empty()).then(|| {
            joints
                .iter()
                .filter_map(|j| j.max_after)
                .fold(0.0, f64::max)
        }),
        residual_vibration: (!after.is_empty()).then(|| {
            joints
                .iter()
                .filter_map(|j| j.residual_vibration)
                .fold(0.0, f64::max)
        }),
    };

    let desired_poses = match base {
        BaseMode::Free => {
            let v0 = rec.base_twist.first().copied().unwrap_or_default();
            let mut poses = desired_base_poses(model, ws, desired, &rec.t, run.period, &v0)?;
            // a free base in gravity falls freely: ½ g t² on top of the zero-g path
            let g = super::kinematics::inertial_gravity(model);
            if g != nalgebra::Vector3::zeros() {
                for (p, &t) in poses.iter_mut().zip(&rec.t) {
                    p.position += 0.5 * t * t * g;
                }
            }
            poses
        }
        _ => vec![BasePose::identity(); rows],
    };
    let mut end_point_error = Vec::with_capacity(rows);
    for (j, pose_d) in desired_poses.iter().enumerate() {
        let pose = rec.base_pose.get(j).copied().unwrap_or_default();
        let p = end_point_inertial(model, ws, rec.q.column(j).as_slice(), &pose)?;
        let p_d = end_point_inertial(model, ws, q_d.column(j).as_slice(), pose_d)?;
        end_point_error.push((p - p_d).norm());
    }
    let end_point = EndPointMetrics {
        max_motion: during
            .iter()
            .map(|&j| end_point_error[j])
            .fold(0.0, f64::max),
        max_after: (!after.is_empty()).then(|| {
            after
                .iter()
                .map(|&j| end_point_error[j])
                .fold(0.0, f64::max)
        }),
        last: end_point_error.last().copied().unwrap_or(0.0),
    };
    let base_motion = (base == BaseMode::Free && !rec.base_pose.is_empty()).then(|| {
        let angles = rec.base_pose.iter().map(|g| g.rotation_angle());
        let shifts = rec.base_pose.iter().map(|g| g.position.norm());
        let last = rec.base_pose.last().expect("not empty");
        BaseMotion {
            max_attitude_change: angles.fold(0.0, f64::max),
            last_attitude_change: last.rotation_angle(),
            max_displacement: shifts.fold(0.0, f64::max),
            last_displacement: last.position.norm(),
        }
    });
    let peak_hold_wrench = (base == BaseMode::Controlled).then(|| {
        let mut peak = [0.0; 6];
        for f in &rec.hold_wrench {
            for (p, v) in peak.iter_mut().zip(f.iter()) {
                *p = f64::max(*p, v.abs());
            }
        }
        peak
    });
    Ok(Evaluation {
        metrics: Metrics {
            joints,
            overall,
            end_point,
            base_motion,
            peak_hold_wrench,
        },
        link_error,
        end_point_error,
    })
}

/// (RMS, max |x|) of a sequence; (0, 0) when empty.
fn rms_max(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut sum, mut max, mut count) = (0.0, 0.0_f64, 0usize);
    for x in xs {
        sum += x * x;
        max = max.max(x.abs());
        count += 1;
    }
    if count == 0 {
        (0.0, 0.0)
    } else {
        ((sum / count as f64).sqrt(), max)
    }
}

/// √(mean of squares) of per-joint RMS values over the same instants: the RMS over all.
fn rms_of_rms(xs: impl Iterator<Item = f64>) -> f64 {
    let (sum, count) = xs.fold((0.0, 0usize), |(s, c), x| (s + x * x, c + 1));
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

/// ½ (max − min), None when empty.
fn half_swing(xs: impl Iterator<Item = f64>) -> Option<f64> {
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    (lo <= hi).then_some(0.5 * (hi - lo))
}

/// The base pose of the rigid system following `desired` at zero momentum, at the instants
/// `t` (spaced by `period`, starting at 0).
fn desired_base_poses(
    model: &Model,
    ws: &mut Workspace,
    desired: &dyn Signal,
    t: &[f64],
    period: f64,
    initial_twist: &Vector6<f64>,
) -> Result<Vec<BasePose>, SimError> {
    let n = model.dof();
    if *initial_twist != Vector6::zeros() {
        return moving_base_poses(model, ws, desired, t, period, initial_twist);
    }
    let mut point = SignalPoint::zeros(n);
    let zero = DVector::zeros(n);
    let mut twist_at = |time: f64| -> Result<Vector6<f64>, SimError> {
        super::signal::eval_at(desired, time, &mut point);
        let zm = free_inverse_dynamics_zero_momentum(
            model,
            ws,
            point.value.as_slice(),
            point.rate.as_slice(),
            zero.as_slice(),
        )?;
        Ok(zm.base_twist.to_vector())
    };
    let mut poses = Vec::with_capacity(t.len());
    let mut pose = BasePose::identity();
    let mut start = twist_at(0.0)?;
    for (j, &tj) in t.iter().enumerate() {
        if j > 0 {
            let t0 = tj - period;
            let mid = twist_at(t0 + 0.5 * period)?;
            let end = twist_at(tj)?;
            pose.advance_cf4(period, [&start, &mid, &mid, &end]);
            start = end;
        }
        poses.push(pose);
    }
    Ok(poses)
}

/// [`desired_base_poses`] for a base moving at t = 0 with `initial_twist`: the system momentum,
/// constant in I, integrated in B by RK4 (dh_B/dt = −V_B ×* h_B) with the pose on the same
/// stages (see [`crate::moving_base`]).
fn moving_base_poses(
    model: &Model,
    ws: &mut Workspace,
    desired: &dyn Signal,
    t: &[f64],
    period: f64,
    initial_twist: &Vector6<f64>,
) -> Result<Vec<BasePose>, SimError> {
    use flextraj_dynamics::algorithms::{free_inverse_dynamics, momentum};
    use flextraj_dynamics::{Force, Motion};
    let n = model.dof();
    let mut point = SignalPoint::zeros(n);
    let zero = DVector::zeros(n);
    super::signal::eval_at(desired, 0.0, &mut point);
    let v0 = Motion::from_vector(initial_twist);
    let q0 = (point.value.as_slice(), point.rate.as_slice());
    let mut h = momentum(model, ws, q0.0, q0.1, &v0)?.to_vector();
    let mut rhs = |time: f64, h: &Vector6<f64>| -> Result<(Vector6<f64>, Vector6<f64>), SimError> {
        super::signal::eval_at(desired, time, &mut point);
        let hf = Force::from_vector(h);
        let r = free_inverse_dynamics(
            model,
            ws,
            point.value.as_slice(),
            point.rate.as_slice(),
            zero.as_slice(),
            &hf,
        )?;
        let v = r.base_twist;
        Ok((-v.cross_force(&hf).to_vector(), v.to_vector()))
    };
    let mut poses = Vec::with_capacity(t.len());
    let mut pose = BasePose::identity();
    for (j, &tj) in t.iter().enumerate() {
        if j > 0 {
            let t0 = tj - period;
            let (k1, v1) = rhs(t0, &h)?;
            let (k2, v2) = rhs(t0 + 0.5 * period, &(h + k1 * (0.5 * period)))?;
            let (k3, v3) = rhs(t0 + 0.5 * period, &(h + k2 * (0.5 * period)))?;
            let (k4, v4) = rhs(tj, &(h + k3 * period))?;
            pose.advance_cf4(period, [&v1, &v2, &v3, &v4]);
            h += (k1 + (k2 + k3) * 2.0 + k4) * (period / 6.0);
        }
        poses.push(pose);
    }
    Ok(poses)
}
