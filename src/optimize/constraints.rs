//! Stage 1 — the constraints in one canonical form: a list of channels, each a quantity y(t) of
//! the plan with a bound |y(t)| ≤ y_max.
//!
//! The channel layout is the one of [`crate::plan::peaks`] and of the feedforward
//! ([`Instant`]): first the motor torques τ_m,i (N·m, motor side, one per joint), then the link
//! rates q̇_i (rad/s), then, for a controlled base, the six components of the base wrench
//! f_b = [n; f] (N·m and N, in the base frame B, moment about the base COM). A channel with no
//! limit carries y_max = ∞ and never binds. The optimiser only ever sees the ratio
//!
//! ```text
//! r = max_c  max_t |y_c(t)| / y_max,c        (feasible ⇔ r ≤ 1)
//! ```
//!
//! and the channel that attains it.

use super::OptimizeError;
use crate::feedforward::{Feedforward, Instant};
use crate::plan::{Peak, Peaks};
use crate::scenario::{BaseMode, PlanLimits};

/// Which physical quantity a channel bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Motor torque τ_m of a joint, N·m (motor side).
    MotorTorque,
    /// Link rate q̇ of a joint, rad/s.
    JointSpeed,
    /// Base torque component n_x, n_y or n_z, N·m (in B).
    BaseTorque,
    /// Base force component f_x, f_y or f_z, N (in B).
    BaseForce,
}

/// One constrained channel.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Channel {
    /// What it bounds.
    pub quantity: Quantity,
    /// The joint name, or the wrench component (`n_x` … `f_z`).
    pub name: String,
    /// The bound y_max (margin applied), in the quantity's unit; ∞ when the scenario sets none.
    pub limit: f64,
}

/// The constraints of one optimisation: one [`Channel`] per plan quantity, in the layout of the
/// module doc, with 1 / y_max precomputed.
#[derive(Clone, Debug)]
pub struct Constraints {
    channels: Vec<Channel>,
    inverse: Vec<f64>,
    dof: usize,
}

/// The largest constraint ratio and where it occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Worst {
    /// r = |y| / y_max of the binding channel (dimensionless; feasible ⇔ r ≤ 1).
    pub ratio: f64,
    /// Index of the binding channel in [`Constraints::channels`].
    pub channel: usize,
}

impl Constraints {
    /// The constraints of `limits` (margin already applied) for joints `joint_names` and base
    /// mode `mode`. Base-wrench limits apply to a controlled base only (a free base has f_b = 0,
    /// a fixed base's reaction is not actuated) and are ignored otherwise.
    ///
    /// Errors: a limit that is not finite and > 0 ([`OptimizeError::Limit`]), a list of the wrong
    /// length, or no limit that applies at all ([`OptimizeError::NothingToOptimise`]).
    pub fn new(
        limits: &PlanLimits,
        joint_names: &[String],
        mode: BaseMode,
    ) -> Result<Self, OptimizeError> {
        let n = joint_names.len();
        let mut channels = Vec::with_capacity(2 * n + 6);
        let mut per_joint = |quantity: Quantity, field: &str, values: &Option<Vec<f64>>| {
            if let Some(v) = values {
                if v.len() != n {
                    return Err(OptimizeError::Limit {
                        item: format!("limits.{field}"),
                        value: v.len() as f64,
                        expected: format!("{n} values, one per joint"),
                    });
                }
            }
            for (i, name) in joint_names.iter().enumerate() {
                let limit = values.as_ref().map_or(f64::INFINITY, |v| v[i]);
                channels.push(Channel {
                    quantity,
                    name: name.clone(),
                    limit,
                });
            }
            Ok(())
        };
        per_joint(Quantity::MotorTorque, "motor_torque", &limits.motor_torque)?;
        per_joint(Quantity::JointSpeed, "joint_speed", &limits.joint_speed)?;
        if mode == BaseMode::Controlled {
            let torque = limits.base_torque.unwrap_or([f64::INFINITY; 3]);
            let force = limits.base_force.unwrap_or([f64::INFINITY; 3]);
            for (axis, name) in ["x", "y", "z"].iter().enumerate() {
                channels.push(Channel {
                    quantity: Quantity::BaseTorque,
                    name: format!("n_{name}"),
                    limit: torque[axis],
                });
            }
            for (axis, name) in ["x", "y", "z"].iter().enumerate() {
                channels.push(Channel {
                    quantity: Quantity::BaseForce,
                    name: format!("f_{name}"),
                    limit: force[axis],
                });
            }
        }
        for c in &channels {
            if c.limit.is_nan() || c.limit <= 0.0 {
                return Err(OptimizeError::Limit {
                    item: format!("{} of '{}'", c.quantity.describe(), c.name),
                    value: c.limit,
                    expected: "a limit > 0 (after the safety margin)".into(),
                });
            }
        }
        if channels.iter().all(|c| c.limit.is_infinite()) {
            return Err(OptimizeError::NothingToOptimise { mode });
        }
        let inverse = channels.iter().map(|c| 1.0 / c.limit).collect();
        Ok(Self {
            channels,
            inverse,
            dof: n,
        })
    }

    /// The channels, in the layout of the module doc.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// 1 / y_max of every channel (0 for an unlimited one).
    pub fn inverse_limits(&self) -> &[f64] {
        &self.inverse
    }

    /// Writes the channel values of the feedforward state `at` into `out` (length
    /// [`Self::channels`]`.len()`).
    pub fn values(&self, at: &Instant, out: &mut [f64]) {
        let n = self.dof;
        out[..n].copy_from_slice(&at.tau_m);
        out[n..2 * n].copy_from_slice(at.q.order(1));
        if out.len() > 2 * n {
            out[2 * n..].copy_from_slice(&at.f_b);
        }
    }

    /// The worst ratio among exact continuous-time `peaks` ([`crate::plan::peaks`]).
    pub fn worst_of_peaks(&self, peaks: &Peaks) -> Worst {
        let all = peaks.tau_m.iter().chain(&peaks.qd).chain(&peaks.f_b);
        worst(all.map(|p: &Peak| p.abs), &self.inverse)
    }

    /// Checks that `ff` produces the channels of these constraints (same joints, same base mode).
    pub fn check_feedforward(&self, ff: &Feedforward) -> Result<(), OptimizeError> {
        let expected = 2 * ff.dof()
            + if ff.base_mode() == BaseMode::Controlled {
                6
            } else {
                0
            };
        if ff.dof() != self.dof || expected != self.channels.len() {
            return Err(OptimizeError::Mismatch {
                constraints: self.channels.len(),
                feedforward: expected,
            });
        }
        Ok(())
    }
}

/// The largest |y| / y_max over channel values `abs` (already absolute) and inverse limits.
pub fn worst(abs: impl Iterator<Item = f64>, inverse: &[f64]) -> Worst {
    let mut w = Worst {
        ratio: 0.0,
        channel: 0,
    };
    for (c, (y, inv)) in abs.zip(inverse).enumerate() {
        let r = y * inv;
        if r > w.ratio {
            w = Worst {
                ratio: r,
                channel: c,
            };
        }
    }
    w
}

impl Quantity {
    /// A short description for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Quantity::MotorTorque => "motor torque |τ_m| limit (N·m)",
            Quantity::JointSpeed => "joint speed |q̇| limit (rad/s)",
            Quantity::BaseTorque => "base torque |n_b| limit (N·m)",
            Quantity::BaseForce => "base force |f_b| limit (N)",
        }
    }

    /// The name used in the scenario's `[limits]` table and in outputs.
    pub fn key(self) -> &'static str {
        match self {
            Quantity::MotorTorque => "motor_torque",
            Quantity::JointSpeed => "joint_speed",
            Quantity::BaseTorque => "base_torque",
            Quantity::BaseForce => "base_force",
        }
    }
}
