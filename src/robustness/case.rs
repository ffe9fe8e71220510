//! What a robustness analysis compares: the planning model and the commands, built from plans.

use crate::plan::Plan;
use crate::scenario::BaseMode;
use crate::sim::{FeedbackSettings, Hold, LoopSettings, Sampled, SimError};
use flextraj_dynamics::Model;
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// How the commands are executed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Execution {
    /// The motor angles follow the command exactly (position drive).
    Position,
    /// The command's feedforward torque drives the motors, open loop (torque drive).
    Torque,
    /// Through the motor loop, with these settings; gains from the planning model.
    Loop(LoopSettings),
    /// Through the centralised feedback of [`crate::sim::coupled`] on the motor and link
    /// encoders, with the command's torque as feedforward: designed once on the planning model
    /// along the plan's path (link sensor, tolerance and integral time of these settings; exact
    /// motor encoder, one sample of delay) and run on every plant.
    CoupledFeedback(FeedbackSettings),
}

/// One command of the comparison.
pub struct CaseCommand {
    /// Its name in the tables ("feedforward", "naive", "fixed-base").
    pub name: String,
    /// Motor angle command q_m (position drive), motor side.
    pub q_m: Sampled,
    /// Motor angle reference at the control instants (loop).
    pub reference: Sampled,
    /// Feedforward motor torque held per interval (loop); zero for a command without one.
    pub feedforward: Sampled,
    /// Initial motor angles, motor side, rad.
    pub q_m0: DVector<f64>,
}

/// What is compared: the planning model, the commands, the desired motion and the run settings.
pub struct Case {
    /// The planning model (the nominal plant).
    pub model: Model,
    /// Base mode of the runs.
    pub base: BaseMode,
    /// The commands, all run on every draw.
    pub commands: Vec<CaseCommand>,
    /// Desired link angles at the control instants (joints × samples), rad; held after the last.
    pub desired: DMatrix<f64>,
    /// The path parameter λ at the control instants (one per column of `desired`).
    pub lambda: Vec<f64>,
    /// Initial link angles, rad.
    pub q0: DVector<f64>,
    /// T_f, s.
    pub motion_end: f64,
    /// Time simulated after T_f, s.
    pub settle: f64,
    /// Position drive or loop.
    pub execution: Execution,
}

/// How [`Case::from_plans`] runs the commands.
#[derive(Clone, Copy, Debug)]
pub struct CaseOptions {
    /// Base mode of the runs; the plan's when `None`.
    pub base: Option<BaseMode>,
    /// Time simulated after T_f, s.
    pub settle: f64,
    /// Position drive or loop.
    pub execution: Execution,
}

impl Default for CaseOptions {
    fn default() -> Self {
        CaseOptions {
            base: None,
            settle: 10.0,
            execution: Execution::Position,
        }
    }
}

impl CaseCommand {
    /// A plan's own command: its q_m (zero-order held), motor angle reference and feedforward
    /// torque, starting at its first q_m.
    pub fn of_plan(name: &str, plan: &Plan) -> Result<CaseCommand, SimError> {
        Ok(CaseCommand {
            name: name.into(),
            q_m: plan.motor_position_command(Hold::Zoh)?,
            reference: plan.motor_angle_reference()?,
            feedforward: plan.motor_torque_command(Hold::Zoh)?,
            q_m0: DVector::from_column_slice(&plan.q_m[..plan.n]),
        })
    }

    /// The naive command of a plan, q_m = N q_d, without feedforward torque, starting at
    /// N q_d(0).
    pub fn naive(plan: &Plan, gear: &[f64]) -> Result<CaseCommand, SimError> {
        let naive = plan.naive_command(gear, Hold::Zoh)?;
        let zero = Sampled::new(
            "no feedforward",
            plan.period(),
            DMatrix::zeros(plan.n, 1),
            Hold::Zoh,
        )?;
        let q_m0 = DVector::from_iterator(
            plan.n,
            plan.q[..plan.n].iter().zip(gear).map(|(q, n)| q * n),
        );
        Ok(CaseCommand {
            name: "naive".into(),
            q_m: naive.clone(),
            reference: naive,
            feedforward: zero,
            q_m0,
        })
    }
}

impl Case {
    /// The comparison of `flextraj robustness`: the feedforward of `plan` (read from
    /// `plan_dir`), its naive command and, given `fixed_base` (a plan of the same motion made
    /// for a fixed base, and its folder), that plan's command as the base-unaware one, all on
    /// `model`.
    ///
    /// Errors: a plan with another number of joints than the model, a fixed-base plan that is
    /// not one or not of the same motion (each naming the folder).
    pub fn from_plans(
        model: Model,
        plan: &Plan,
        plan_dir: &Path,
        fixed_base: Option<(&Plan, &Path)>,
        options: CaseOptions,
    ) -> Result<Case, SimError> {
        let n = model.dof();
        if plan.n != n {
            return Err(SimError::PlanMismatch {
                dir: plan_dir.to_path_buf(),
                message: format!("{} joints, but the model has {n}", plan.n),
            });
        }
        let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
        let mut commands = vec![
            CaseCommand::of_plan("feedforward", plan)?,
            CaseCommand::naive(plan, &gear)?,
        ];
        if let Some((fixed, dir)) = fixed_base {
            if fixed.base_mode != BaseMode::Fixed || fixed.q.len() != plan.q.len() {
                return Err(SimError::PlanMismatch {
                    dir: dir.to_path_buf(),
                    message:
                        "the fixed-base plan must be a plan of the same motion made for a fixed base"
                            .into(),
                });
            }
            commands.push(CaseCommand::of_plan("fixed-base", fixed)?);
        }
        Ok(Case {
            model,
            base: options.base.unwrap_or(plan.base_mode),
            commands,
            desired: plan.matrix(&plan.q),
            lambda: plan.lambda.clone(),
            q0: DVector::from_column_slice(&plan.q[..n]),
            motion_end: plan.duration,
            settle: options.settle,
            execution: options.execution,
        })
    }
}
