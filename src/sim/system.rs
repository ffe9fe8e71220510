//! The elastic system of section 3 as a first-order ODE: state layout, right-hand side, energy.
//!
//! # State
//!
//! z = [q (n) | q̇ (n) | V_B (6) | w (1) | (q_m,i, q̇_m,i) per joint (2n, torque drive only)]
//!
//! with q the link angles (rad), V_B = [ω_B; v_B] the base body twist in B (free base; held at
//! zero otherwise), w the work done on the system by the drives minus what the dampers
//! dissipated (J, a bookkeeping state for the energy check) and the motor angle and rate on the
//! motor side (rad, rad/s). The base pose is integrated apart on SE(3) ([`super::se3`]).
//!
//! # Right-hand side
//!
//! Per joint, δ = q_m/N − q is the spring deflection (link side) and the joint torque is
//! eq. 5, τ = K δ + b_l δ̇. Then
//!
//! - fixed or controlled base: q̈ = FD(q, q̇, τ), the fixed-base forward dynamics (the
//!   controlled base is held still by f_b = hold_wrench(q, q̇, q̈), which does no work);
//! - free base: (α_B, q̈) = FD_free(q, q̇, τ, V_B) with f_b = 0, and dV_B/dt = α_B.
//!
//! Position drive: q_m, q̇_m come from the command. Torque drive: the motor follows eq. 6, whose
//! linear part is integrated exactly ([`super::etd`]); here only its forcing
//! (τ_m + (K/N) q + (b_l/N) q̇)/I_m is evaluated.
//!
//! # Energy balance
//!
//! With E = T(q, q̇, V_B) + Σ ½ K δ² (+ Σ ½ I_m q̇_m² in the torque drive) (+ U_g, the gravity
//! potential, fixed or controlled base), the equations give
//!
//! ```text
//! position drive:  dE/dt = Σ τ q̇_m / N − Σ b_l δ̇²
//! torque drive:    dE/dt = Σ τ_m q̇_m − Σ b_m q̇_m² − Σ b_l δ̇²
//! ```
//!
//! and dw/dt is that right-hand side, so E(t) − E(0) − w(t) = 0 up to the integration error. A
//! zero-order-held position command jumps at the sample instants; the spring energy it adds
//! there, Σ ½ K (δ₊² − δ₋²), is added to w by the simulator.

use super::signal::{Signal, SignalPoint};
use crate::scenario::BaseMode;
use flextraj_dynamics::algorithms::{forward_dynamics, free_forward_dynamics, kinetic_energy};
use flextraj_dynamics::{Error, Model, Motion, Workspace};
use nalgebra::{DVector, Vector6};

/// Which quantity the command prescribes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DriveKind {
    /// Motor angle q_m (motor side, rad) and its rates.
    Position,
    /// Motor torque τ_m (motor side, N·m).
    Torque,
}

/// Offsets of the parts of the state vector.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    pub n: usize,
    pub qd: usize,
    pub twist: usize,
    pub work: usize,
    pub motor: usize,
    pub len: usize,
}

impl Layout {
    pub fn new(n: usize, drive: DriveKind) -> Self {
        let motor = 2 * n + 7;
        let len = match drive {
            DriveKind::Position => motor,
            DriveKind::Torque => motor + 2 * n,
        };
        Self {
            n,
            qd: n,
            twist: 2 * n,
            work: 2 * n + 6,
            motor,
            len,
        }
    }

    pub fn twist(&self, z: &[f64]) -> Vector6<f64> {
        Vector6::from_column_slice(&z[self.twist..self.twist + 6])
    }
}

/// Per-joint drive constants, precomputed.
#[derive(Clone, Debug)]
struct JointDrive {
    k: f64,
    b_l: f64,
    n: f64,
    i_m: f64,
    b_m: f64,
}

/// Results of one right-hand-side evaluation besides dz/dt.
#[derive(Clone, Debug)]
pub(crate) struct Aux {
    /// Joint torque τ of eq. 5, N·m, link side.
    pub tau: DVector<f64>,
    /// Link accelerations q̈, rad/s².
    pub qdd: DVector<f64>,
    /// Motor angle and rate used (motor side).
    pub q_m: DVector<f64>,
    pub qd_m: DVector<f64>,
    /// Motor torque: prescribed (torque drive) or needed by eq. 6 (position drive), N·m.
    pub tau_m: DVector<f64>,
    /// The command at this instant.
    pub command: SignalPoint,
}

impl Aux {
    pub fn new(n: usize) -> Self {
        Self {
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            q_m: DVector::zeros(n),
            qd_m: DVector::zeros(n),
            tau_m: DVector::zeros(n),
            command: SignalPoint::zeros(n),
        }
    }
}

/// The right-hand side of the elastic system for one model, base mode and drive.
pub(crate) struct System<'a> {
    pub model: &'a Model,
    pub base: BaseMode,
    pub drive: DriveKind,
    pub command: &'a dyn Signal,
    pub layout: Layout,
    /// Torque drive: motor torques held over the current interval in place of the command's
    /// (the control loop's output), N·m.
    pub held_torque: Option<DVector<f64>>,
    joints: Vec<JointDrive>,
}

impl<'a> System<'a> {
    pub fn new(
        model: &'a Model,
        base: BaseMode,
        drive: DriveKind,
        command: &'a dyn Signal,
    ) -> Self {
        let joints = model
            .drives()
            .iter()
            .map(|d| JointDrive {
                k: d.stiffness,
                b_l: d.link_damping,
                n: d.gear_ratio,
                i_m: d.motor_inertia,
                b_m: d.motor_damping,
            })
            .collect();
        Self {
            model,
            base,
            drive,
            command,
            layout: Layout::new(model.dof(), drive),
            held_torque: None,
            joints,
        }
    }

    /// The linear motor matrix A of joint i (torque drive), 1/s; see [`super::etd`].
    pub fn motor_matrix(&self, i: usize) -> nalgebra::Matrix2<f64> {
        let j = &self.joints[i];
        nalgebra::Matrix2::new(
            0.0,
            1.0,
            -j.k / (j.n * j.n * j.i_m),
            -(j.b_m + j.b_l / (j.n * j.n)) / j.i_m,
        )
    }

    /// Motor angle and rate (motor side) for state `z` and the command already in
    /// `aux.command`.
    fn motor_state(&self, z: &[f64], aux: &mut Aux) {
        let l = &self.layout;
        for i in 0..l.n {
            let (qm, qdm) = match self.drive {
                DriveKind::Position => (aux.command.value[i], aux.command.rate[i]),
                DriveKind::Torque => (z[l.motor + 2 * i], z[l.motor + 2 * i + 1]),
            };
            aux.q_m[i] = qm;
            aux.qd_m[i] = qdm;
        }
    }

    /// Evaluates the nonlinear part N(z) of dz/dt at (control interval, local time) into `dz`
    /// (for the motor rows only the forcing; see [`super::etd`]) and fills `aux`.
    pub fn eval(
        &self,
        ws: &mut Workspace,
        interval: usize,
        local: f64,
        z: &[f64],
        dz: &mut [f64],
        aux: &mut Aux,
    ) -> Result<(), Error> {
        let l = self.layout;
        let n = l.n;
        self.command.eval(interval, local, &mut aux.command);
        self.motor_state(z, aux);
        let (q, rest) = z.split_at(n);
        let qd = &rest[..n];
        let mut power = 0.0;
        for (i, j) in self.joints.iter().enumerate() {
            let delta = aux.q_m[i] / j.n - q[i];
            let delta_rate = aux.qd_m[i] / j.n - qd[i];
            let tau = j.k * delta + j.b_l * delta_rate;
            aux.tau[i] = tau;
            power -= j.b_l * delta_rate * delta_rate;
            match self.drive {
                DriveKind::Position => {
                    let c = &aux.command;
                    aux.tau_m[i] = j.i_m * c.accel[i] + j.b_m * c.rate[i] + tau / j.n;
                    power += tau * c.rate[i] / j.n;
                }
                DriveKind::Torque => {
                    let tau_m = match &self.held_torque {
                        Some(held) => held[i],
                        None => aux.command.value[i],
                    };
                    let w = aux.qd_m[i];
                    aux.tau_m[i] = tau_m;
                    power += tau_m * w - j.b_m * w * w;
                    dz[l.motor + 2 * i] = 0.0;
                    dz[l.motor + 2 * i + 1] = (tau_m + (j.k * q[i] + j.b_l * qd[i]) / j.n) / j.i_m;
                }
            }
        }
        dz[l.work] = power;
        dz[..n].copy_from_slice(qd);
        let tau = aux.tau.as_slice();
        match self.base {
            BaseMode::Fixed | BaseMode::Controlled => {
                let qdd = forward_dynamics(self.model, ws, q, qd, tau)?;
                aux.qdd.copy_from(qdd);
                dz[l.twist..l.twist + 6].fill(0.0);
            }
            BaseMode::Free => {
                let twist = Motion::from_slice(&z[l.twist..l.twist + 6]).expect("six entries");
                let (base_acc, qdd) = free_forward_dynamics(self.model, ws, q, qd, tau, &twist)?;
                aux.qdd.copy_from(qdd);
                dz[l.twist..l.twist + 6].copy_from_slice(base_acc.to_vector().as_slice());
            }
        }
        dz[l.qd..l.qd + n].copy_from_slice(aux.qdd.as_slice());
        Ok(())
    }

    /// Spring energy Σ ½ K (q_m/N − q)², J, for link angles `q` and motor angles `q_m`.
    pub fn spring_energy(&self, q: &[f64], q_m: &[f64]) -> f64 {
        self.joints
            .iter()
            .zip(q.iter().zip(q_m))
            .map(|(j, (&qi, &qm))| 0.5 * j.k * (qm / j.n - qi).powi(2))
            .sum()
    }

    /// Motor kinetic energy Σ ½ I_m q̇_m², J.
    pub fn motor_energy(&self, qd_m: &[f64]) -> f64 {
        self.joints
            .iter()
            .zip(qd_m)
            .map(|(j, &w)| 0.5 * j.i_m * w * w)
            .sum()
    }

    /// Kinetic energy of the rigid bodies (base included for a free base), J.
    pub fn kinetic_energy(&self, ws: &mut Workspace, z: &[f64]) -> Result<f64, Error> {
        let l = self.layout;
        let (q, qd) = (&z[..l.n], &z[l.qd..l.qd + l.n]);
        let twist = match self.base {
            BaseMode::Free => Motion::from_slice(&z[l.twist..l.twist + 6]).expect("six entries"),
            _ => Motion::zero(),
        };
        kinetic_energy(self.model, ws, q, qd, &twist)
    }

    /// The stored energy E of the module docs, J, with the motor angle and rate in `aux`.
    pub fn energy(&self, ws: &mut Workspace, z: &[f64], aux: &Aux) -> Result<Energy, Error> {
        let l = self.layout;
        let kinetic = self.kinetic_energy(ws, z)?;
        let spring = self.spring_energy(&z[..l.n], aux.q_m.as_slice());
        let motor = match self.drive {
            DriveKind::Torque => self.motor_energy(aux.qd_m.as_slice()),
            DriveKind::Position => 0.0,
        };
        let gravity = match self.base {
            BaseMode::Free => 0.0,
            _ => super::kinematics::gravity_potential(self.model, ws, &z[..l.n])?,
        };
        Ok(Energy {
            kinetic,
            spring,
            motor,
            gravity,
        })
    }
}

/// The parts of the stored energy, J.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Energy {
    pub kinetic: f64,
    pub spring: f64,
    pub motor: f64,
    pub gravity: f64,
}

impl Energy {
    pub fn total(&self) -> f64 {
        self.kinetic + self.spring + self.motor + self.gravity
    }

    /// Kinetic plus elastic energy: the scale the balance is measured against.
    pub fn scale(&self) -> f64 {
        self.kinetic + self.spring + self.motor
    }
}
