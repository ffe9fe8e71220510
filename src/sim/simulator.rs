//! The simulation loop: settings, initial state, the fixed-step ETDRK4/RK4 + CF4 step, the
//! record at the control instants, health checks.

use super::control::{Channel, Controller, FeedbackLoop, LoopSummary, MotorLoop};
use super::coupled::CoupledLoop;
use super::etd::EtdCoefficients;
use super::modal::ModalLinks;
use super::modes::locked_motor_frequencies;
use super::se3::BasePose;
use super::signal::{Signal, SignalPoint};
use super::system::{Aux, DriveKind, Energy, Layout, System};
use super::SimError;
use crate::scenario::BaseMode;
use flextraj_dynamics::algorithms::{hold_wrench, momentum};
use flextraj_dynamics::{Force, Model, Motion, Workspace};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

/// What drives the joints.
#[derive(Clone, Copy)]
pub enum Command<'a> {
    /// Motor angles q_m(t) prescribed (perfect motor control), motor side, rad; the signal's
    /// rate and acceleration are q̇_m and q̈_m.
    MotorPosition(&'a dyn Signal),
    /// Motor torques τ_m(t) prescribed, motor side, N·m, acting through the motor dynamics
    /// (eq. 6).
    MotorTorque(&'a dyn Signal),
    /// A digital motor control loop per joint ([`MotorLoop`]): the torque it computes at each
    /// control instant is held over the interval and acts through eq. 6.
    MotorLoop(&'a MotorLoop<'a>),
    /// A loop per joint on the motor angle and a link-side measurement ([`FeedbackLoop`]): as
    /// [`MotorLoop`](Self::MotorLoop), with the link channel's feedback added.
    Feedback(&'a FeedbackLoop<'a>),
    /// One centralised law on the motor and link angles of all joints ([`CoupledLoop`]), its
    /// torque held and acting as in [`MotorLoop`](Self::MotorLoop).
    Coupled(&'a CoupledLoop<'a>),
}

impl<'a> Command<'a> {
    fn signal(&self) -> &'a dyn Signal {
        match *self {
            Command::MotorPosition(s) | Command::MotorTorque(s) => s,
            Command::MotorLoop(l) => l.feedforward,
            Command::Feedback(l) => l.motor.feedforward,
            Command::Coupled(l) => l.motor.feedforward,
        }
    }

    fn kind(&self) -> DriveKind {
        match self {
            Command::MotorPosition(_) => DriveKind::Position,
            Command::MotorTorque(_)
            | Command::MotorLoop(_)
            | Command::Feedback(_)
            | Command::Coupled(_) => DriveKind::Torque,
        }
    }
}

/// How many integration steps a control period is cut into.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Substeps {
    /// The fewest steps with ω_max h ≤ `max_phase`, where ω_max (rad/s) is the fastest
    /// locked-motor mode at the initial configuration ([`locked_motor_frequencies`]).
    Auto {
        /// Largest phase advance of the fastest mode per step, rad.
        max_phase: f64,
    },
    /// Exactly this many steps per control period.
    Fixed(usize),
    /// As [`Auto`](Self::Auto), with the phase bound `moving` while the command changes and
    /// `quiet` over intervals where it is constant (see [`Split`](Self::Split)).
    Phases {
        /// Largest phase per step while the command changes, rad.
        moving: f64,
        /// Largest phase per step while it is constant, rad.
        quiet: f64,
    },
    /// `moving` steps per control period while the command changes, `quiet` over intervals
    /// where it is constant (no jump at the interval's start, the same value at its end, zero
    /// rate), as in the settling time after T_f.
    Split {
        /// Steps per control period while the command changes.
        moving: usize,
        /// Steps per control period while it is constant.
        quiet: usize,
    },
    /// The default: [`Phases`](Self::Phases) with the bounds measured to keep the link angles
    /// within 1e-8 rad of the converged solution on the case study for the integrator in use —
    /// [`RK6_MOVING_PHASE`] for the sixth-order steps of [`Integrator::Rk6`],
    /// [`DEFAULT_MOVING_PHASE`] for RK4 (and ETDRK4), [`DEFAULT_QUIET_PHASE`] once the command
    /// is constant.
    #[default]
    Accuracy,
}

/// Phase bound of [`Substeps::Accuracy`] while the command changes under RK4, rad: 3 steps per
/// 400 Hz period on the case study (fastest locked-motor mode 13.3 Hz), the fewest for which its
/// link angles stay within the default accuracy, 1e-8 rad of the converged solution, under the
/// naive command (4.2e-9 rad measured; 2.1e-8 at 2 steps; module docs of [`super`]).
pub const DEFAULT_MOVING_PHASE: f64 = 0.07;

/// Phase bound of [`Substeps::Accuracy`] while the command changes under the sixth-order
/// steps of [`Integrator::Rk6`], rad: one step per 400 Hz period on the case study
/// (ω_max T_c = 0.21), 1.2e-9 rad from the converged solution under the naive command against
/// 4.2e-9 rad for three RK4 steps (module docs of [`super`]).
pub const RK6_MOVING_PHASE: f64 = 0.25;

/// Default phase bound of [`Substeps::Phases`] while the command is constant, rad: one step per
/// control period on the case study (ω_max T_c = 0.21), which adds 5e-11 rad to the error of the
/// 30 s of settling after the naive command.
pub const DEFAULT_QUIET_PHASE: f64 = 0.25;

/// Phase bound of the fine step (the former default), rad: 11 steps per 400 Hz period for the case
/// study (fastest locked-motor mode 13.3 Hz), where the link angles are converged to about
/// 2e-11 rad and the free-base momentum drifts by about 4e-10 of its scale (module docs of
/// [`super`]).
pub const DEFAULT_MAX_PHASE: f64 = 0.02;

/// Longest run in control intervals (about 7 h at 400 Hz): the record keeps every instant,
/// some 300 bytes each for seven joints.
pub const MAX_INTERVALS: usize = 10_000_000;

/// What the user asks of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// How the base moves.
    pub base: BaseMode,
    /// End of the motion T_f, s: the metrics split there.
    pub motion_end: f64,
    /// Time simulated after T_f, the command held at its last value, s.
    pub settle: f64,
    /// Integration steps per control period.
    pub substeps: Substeps,
}

impl Settings {
    /// The run ends at the first control instant at or after T_f + settle, s.
    pub fn intervals(&self, period: f64) -> usize {
        ((self.motion_end + self.settle) / period - 1e-9)
            .ceil()
            .max(0.0) as usize
    }

    fn validate(&self) -> Result<(), SimError> {
        let check = |item: &str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(SimError::Invalid {
                    item: item.into(),
                    value,
                    expected: "finite and ≥ 0".into(),
                })
            }
        };
        check("motion end T_f (s)", self.motion_end)?;
        check("settle time (s)", self.settle)?;
        match self.substeps {
            Substeps::Fixed(0) => Err(SimError::Invalid {
                item: "substeps per control period".into(),
                value: 0.0,
                expected: "≥ 1".into(),
            }),
            Substeps::Split { moving, quiet } if moving == 0 || quiet == 0 => {
                Err(SimError::Invalid {
                    item: format!(
                        "substeps per control period while the command {}",
                        if moving == 0 {
                            "changes"
                        } else {
                            "is constant"
                        }
                    ),
                    value: 0.0,
                    expected: "≥ 1".into(),
                })
            }
            Substeps::Auto { max_phase } if !(max_phase.is_finite() && max_phase > 0.0) => {
                Err(SimError::Invalid {
                    item: "largest phase per step (rad)".into(),
                    value: max_phase,
                    expected: "finite and > 0".into(),
                })
            }
            Substeps::Phases { moving, quiet }
                if !(moving.is_finite() && moving > 0.0 && quiet.is_finite() && quiet > 0.0) =>
            {
                Err(SimError::Invalid {
                    item: "largest phase per step (rad)".into(),
                    value: if moving.is_finite() && moving > 0.0 {
                        quiet
                    } else {
                        moving
                    },
                    expected: "finite and > 0".into(),
                })
            }
            _ => Ok(()),
        }
    }
}

/// State of the elastic system.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Link angles q, rad.
    pub q: DVector<f64>,
    /// Link rates q̇, rad/s.
    pub qd: DVector<f64>,
    /// Motor angles q_m, motor side, rad (torque drive; in the position drive the command's).
    pub q_m: DVector<f64>,
    /// Motor rates q̇_m, motor side, rad/s (torque drive).
    pub qd_m: DVector<f64>,
    /// Base body twist V_B = [ω_B; v_B] in B (free base), rad/s, m/s.
    pub base_twist: Vector6<f64>,
    /// Base pose in the inertial frame (free base).
    pub base_pose: BasePose,
}

impl State {
    /// Links at rest at `q` (rad), motors at rest at `q_m` (motor side, rad), base at rest at
    /// the inertial origin.
    pub fn at_rest(q: DVector<f64>, q_m: DVector<f64>) -> State {
        let n = q.len();
        State {
            q,
            qd: DVector::zeros(n),
            q_m,
            qd_m: DVector::zeros(n),
            base_twist: Vector6::zeros(),
            base_pose: BasePose::identity(),
        }
    }

    fn validate(&self, n: usize) -> Result<(), SimError> {
        let parts: [(&str, &[f64]); 5] = [
            ("q", self.q.as_slice()),
            ("qd", self.qd.as_slice()),
            ("q_m", self.q_m.as_slice()),
            ("qd_m", self.qd_m.as_slice()),
            ("base twist", self.base_twist.as_slice()),
        ];
        for (name, v) in parts {
            let expected = if name == "base twist" { 6 } else { n };
            if v.len() != expected {
                return Err(SimError::Length {
                    what: format!("initial {name}"),
                    len: v.len(),
                    expected,
                });
            }
            if let Some((i, &x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(SimError::Invalid {
                    item: format!("initial {name}_{}", i + 1),
                    value: x,
                    expected: "finite".into(),
                });
            }
        }
        Ok(())
    }
}

/// The simulated motion at the control instants t_j = j T_c, j = 0 … J. Matrices are
/// joints × instants (column j = instant j).
#[derive(Clone, Debug)]
pub struct Record {
    /// t_j, s.
    pub t: Vec<f64>,
    /// Link angles q, rad.
    pub q: DMatrix<f64>,
    /// Link rates q̇, rad/s.
    pub qd: DMatrix<f64>,
    /// Motor angles q_m, motor side, rad (the command's right limit in the position drive).
    pub q_m: DMatrix<f64>,
    /// Base pose in the inertial frame; empty unless the base is free.
    pub base_pose: Vec<BasePose>,
    /// Base body twist in B; empty unless the base is free.
    pub base_twist: Vec<Vector6<f64>>,
    /// The wrench [n_b; F_b] (B, about the base COM, N·m and N) that holds a controlled base
    /// still, from the simulated q̈ (the right limit at a command jump); empty unless the base is
    /// controlled.
    pub hold_wrench: Vec<Vector6<f64>>,
}

impl Record {
    fn with_capacity(n: usize, rows: usize, base: BaseMode) -> Record {
        let free = if base == BaseMode::Free { rows } else { 0 };
        let held = if base == BaseMode::Controlled {
            rows
        } else {
            0
        };
        Record {
            t: Vec::with_capacity(rows),
            q: DMatrix::zeros(n, rows),
            qd: DMatrix::zeros(n, rows),
            q_m: DMatrix::zeros(n, rows),
            base_pose: Vec::with_capacity(free),
            base_twist: Vec::with_capacity(free),
            hold_wrench: Vec::with_capacity(held),
        }
    }

    /// Number of instants recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn truncate(&mut self) {
        let rows = self.t.len();
        for m in [&mut self.q, &mut self.qd, &mut self.q_m] {
            if m.ncols() != rows {
                *m = m.columns(0, rows).into_owned();
            }
        }
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// The run reached its end time.
    Completed,
    /// The state stopped being finite (or the dynamics failed) at time `t`; the record stops
    /// at the last good instant.
    Diverged {
        /// Time of the failing step, s.
        t: f64,
        /// What failed.
        reason: String,
    },
}

/// Health checks of a run: quantities the exact solution conserves or balances.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Health {
    /// max_t |E(t) − E(0) − w(t)| (J) over the control instants: the stored energy E against
    /// the work w done by the drives less the dampers' dissipation (see the
    /// [module docs](super), energy balance). In the torque drive with motor damping b_m > 0 it also holds the
    /// quadrature error of the dissipation b_m q̇_m² during the motor's ~20 µs transients after
    /// each torque step (the motor states themselves are exact there), so it is a coarse check
    /// in that case only.
    pub energy_residual: f64,
    /// max_t of kinetic + elastic energy, J (the scale of the residual).
    pub energy_scale: f64,
    /// Free base: max_t |h_I(t) − h_I(0)| of the system momentum in the inertial frame
    /// (angular about the inertial origin N·m·s, linear N·s).
    pub momentum_drift: Option<[f64; 2]>,
    /// Free base: max_t of the base body's own momentum |I_B V_B| (angular, linear): the scale
    /// of the drift — the momentum the arm's motion gives each part.
    pub momentum_scale: Option<[f64; 2]>,
}

impl Health {
    /// Energy residual relative to its scale.
    pub fn relative_energy_residual(&self) -> f64 {
        self.energy_residual / self.energy_scale.max(f64::MIN_POSITIVE)
    }

    /// Largest of the angular and linear momentum drifts relative to their scales.
    pub fn relative_momentum_drift(&self) -> Option<f64> {
        let (d, s) = (self.momentum_drift?, self.momentum_scale?);
        Some((d[0] / s[0].max(f64::MIN_POSITIVE)).max(d[1] / s[1].max(f64::MIN_POSITIVE)))
    }
}

/// The outcome of [`Simulator::run`].
#[derive(Clone, Debug)]
pub struct Run {
    /// The motion at the control instants.
    pub record: Record,
    /// How the run ended.
    pub status: Status,
    /// Control period T_c, s.
    pub period: f64,
    /// True when the intervals where the command changes were integrated by the sixth-order
    /// steps of [`Integrator::Rk6`] (position drive), false for RK4 / ETDRK4.
    pub sixth_order: bool,
    /// Integration steps per control period (while the command changes, for
    /// [`Substeps::Split`] and the defaults).
    pub substeps: usize,
    /// Integration steps per control period while the command is constant (equal to
    /// `substeps` unless [`Substeps::Split`]).
    pub quiet_substeps: usize,
    /// Peak |τ_m| per joint over the run, N·m, motor side: the prescribed torque (torque drive)
    /// or the torque eq. 6 needs for the command, I_m q̈_m + b_m q̇_m + τ/N, sampled at every
    /// step (position drive; the impulses at the jumps of a zero-order hold left out).
    pub peak_motor_torque: DVector<f64>,
    /// Health checks.
    pub health: Health,
    /// What the control loop did ([`Command::MotorLoop`], [`Command::Feedback`] and
    /// [`Command::Coupled`] only).
    pub control: Option<LoopSummary>,
}

impl Run {
    /// Integration step h = T_c / substeps, s.
    pub fn step(&self) -> f64 {
        self.period / self.substeps as f64
    }
}

/// Progress of a run: simulated time and end time, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Simulated time reached, s.
    pub t: f64,
    /// End time of the run, s.
    pub end: f64,
}

/// A simulator for one model, holding every buffer a run needs.
pub struct Simulator<'m> {
    model: &'m Model,
    ws: Workspace,
    integrator: Integrator,
}

/// How the link rows are integrated (the motor rows of the torque drive always by ETDRK4, the
/// base twist with the link rows); see the [module docs](super).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// The default. Position drive: Butcher's seven-stage sixth-order Runge–Kutta method on
    /// the whole state over the control intervals where the command changes, classical RK4
    /// where it is constant (four evaluations suffice there). Torque drive and motor loop: as
    /// [`Rk4`](Self::Rk4), since the stiff motor rows need the exponential integrator. On the
    /// case study one sixth-order step per period (7 evaluations) is more accurate than three
    /// RK4 steps (12).
    #[default]
    Rk6,
    /// Classical RK4 on the whole link right-hand side (on the case study as accurate per step
    /// as `Modal` within a factor 2 and 20 % cheaper).
    Rk4,
    /// ETDRK4 with the locked-motor springs as the exactly integrated linear part
    /// (modes frozen at a reference configuration refreshed along the motion): exact for
    /// linear joints, orders of magnitude better on free vibration.
    Modal,
}

impl Integrator {
    /// Every integrator, in the order of the command line's help.
    pub const ALL: [Integrator; 3] = [Integrator::Rk6, Integrator::Rk4, Integrator::Modal];

    /// The name used on the command line and in files: `rk6`, `rk4` or `modal`.
    pub fn as_str(self) -> &'static str {
        match self {
            Integrator::Rk6 => "rk6",
            Integrator::Rk4 => "rk4",
            Integrator::Modal => "modal",
        }
    }
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl serde::Serialize for Integrator {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// The per-run buffers of the integrator.
struct Stages {
    z: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    n1: Vec<f64>,
    n2: Vec<f64>,
    n3: Vec<f64>,
    n4: Vec<f64>,
    /// Slopes k₅ … k₇ of the sixth-order step (k₁ … k₄ are n1 … n4).
    k: [Vec<f64>; 3],
    aux: Aux,
    scratch: Aux,
    probe: [SignalPoint; 2],
}

impl Stages {
    fn new(len: usize, n: usize) -> Self {
        let v = || vec![0.0; len];
        Self {
            z: v(),
            a: v(),
            b: v(),
            c: v(),
            n1: v(),
            n2: v(),
            n3: v(),
            n4: v(),
            k: [v(), v(), v()],
            aux: Aux::new(n),
            scratch: Aux::new(n),
            probe: [SignalPoint::zeros(n), SignalPoint::zeros(n)],
        }
    }
}

/// The step's linear propagators: on the link rows the modal springs ([`ModalLinks`]) or the
/// identity (classical RK4), the identity on the base twist and work rows, ETD on each motor
/// pair.
struct Propagator {
    /// The step in use, s.
    h: f64,
    /// First row after the link rows handled by `links` (0 without them).
    link_end: usize,
    motor_start: usize,
    /// Motor coefficients for the moving and the quiet step.
    motor: [Vec<EtdCoefficients>; 2],
    /// Which of the two steps is in use.
    current: usize,
    links: Option<ModalLinks>,
}

impl Propagator {
    /// Uses step `which` (0: moving, 1: quiet) of `steps` from now on.
    fn select(&mut self, which: usize, steps: &[f64; 2]) {
        self.current = which;
        self.h = steps[which];
        if let Some(links) = &mut self.links {
            links.select(which);
        }
    }

    /// Turns an evaluated right-hand side f(z) into the nonlinear part N(z) = f(z) − L z (the
    /// link rows; the motor rows are evaluated as N already).
    fn remove_linear(&self, z: &[f64], dz: &mut [f64]) {
        if let Some(links) = &self.links {
            links.remove_linear(z, dz);
        }
    }

    /// out = e^{Lh/2} x + (h/2) φ₁(Lh/2) f.
    fn half(&mut self, out: &mut [f64], x: &[f64], f: &[f64]) {
        let h2 = 0.5 * self.h;
        if let Some(links) = &mut self.links {
            links.half(out, x, f);
        }
        for i in self.link_end..self.motor_start {
            out[i] = x[i] + h2 * f[i];
        }
        for (j, c) in self.motor[self.current].iter().enumerate() {
            let k = self.motor_start + 2 * j;
            let xv = nalgebra::Vector2::new(x[k], x[k + 1]);
            let fv = nalgebra::Vector2::new(f[k], f[k + 1]);
            let r = c.half * xv + c.half_input * fv;
            out[k] = r[0];
            out[k + 1] = r[1];
        }
    }

    /// out = e^{Lh/2} a + (h/2) φ₁(Lh/2) (2 f3 − f1).
    fn third(&mut self, out: &mut [f64], a: &[f64], f3: &[f64], f1: &[f64]) {
        let h2 = 0.5 * self.h;
        if let Some(links) = &mut self.links {
            links.third(out, a, f3, f1);
        }
        for i in self.link_end..self.motor_start {
            out[i] = a[i] + h2 * (2.0 * f3[i] - f1[i]);
        }
        for (j, c) in self.motor[self.current].iter().enumerate() {
            let k = self.motor_start + 2 * j;
            let av = nalgebra::Vector2::new(a[k], a[k + 1]);
            let fv = nalgebra::Vector2::new(2.0 * f3[k] - f1[k], 2.0 * f3[k + 1] - f1[k + 1]);
            let r = c.half * av + c.half_input * fv;
            out[k] = r[0];
            out[k + 1] = r[1];
        }
    }

    /// z ← e^{Lh} z + w₁ f1 + 2 w₂₃ (f2 + f3) + w₄ f4.
    fn finish(&mut self, z: &mut [f64], f: [&[f64]; 4]) {
        let h6 = self.h / 6.0;
        if let Some(links) = &mut self.links {
            links.finish(z, f);
        }
        for i in self.link_end..self.motor_start {
            z[i] += h6 * (f[0][i] + 2.0 * (f[1][i] + f[2][i]) + f[3][i]);
        }
        for (j, c) in self.motor[self.current].iter().enumerate() {
            let k = self.motor_start + 2 * j;
            let v = |s: &[f64]| nalgebra::Vector2::new(s[k], s[k + 1]);
            let r =
                c.full * v(z) + c.w1 * v(f[0]) + c.w23 * (v(f[1]) + v(f[2])) * 2.0 + c.w4 * v(f[3]);
            z[k] = r[0];
            z[k + 1] = r[1];
        }
    }
}

impl<'m> Simulator<'m> {
    /// A simulator for `model`.
    pub fn new(model: &'m Model) -> Self {
        Self {
            model,
            ws: Workspace::new(model),
            integrator: Integrator::default(),
        }
    }

    /// The same simulator integrating the link rows with `integrator`.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// The model simulated.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// The dynamics workspace (for follow-up computations on the same model).
    pub fn workspace(&mut self) -> &mut Workspace {
        &mut self.ws
    }

    /// The fewest steps per control period `period` with ω_max h ≤ `max_phase`, ω_max the
    /// fastest locked-motor mode at the initial configuration.
    fn steps_for_phase(
        &mut self,
        initial: &State,
        base: BaseMode,
        period: f64,
        max_phase: f64,
    ) -> Result<usize, SimError> {
        let f = locked_motor_frequencies(self.model, &mut self.ws, initial.q.as_slice(), base)?;
        let omega_max = 2.0 * std::f64::consts::PI * f.iter().cloned().fold(0.0, f64::max);
        Ok(((period * omega_max / max_phase).ceil() as usize).max(1))
    }

    /// Simulates the elastic system driven by `command` from `initial` for T_f + settle
    /// seconds (see [`Settings`]), calling `progress` after every control interval.
    ///
    /// The step is fixed, h = T_c / substeps, so command discontinuities fall on step
    /// boundaries; see the [module docs](super) for the method and its measured accuracy.
    ///
    /// Errors: a command or state of the wrong size or not finite, invalid settings, a torque
    /// drive on a joint without motor inertia. A numerical failure is a [`Status`].
    pub fn run(
        &mut self,
        command: Command<'_>,
        initial: &State,
        settings: &Settings,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<Run, SimError> {
        let model = self.model;
        let n = model.dof();
        settings.validate()?;
        initial.validate(n)?;
        let signal = command.signal();
        if signal.channels() != n {
            return Err(SimError::Length {
                what: "command channels".into(),
                len: signal.channels(),
                expected: n,
            });
        }
        let period = signal.period();
        if !(period.is_finite() && period > 0.0) {
            return Err(SimError::Invalid {
                item: "command period (s)".into(),
                value: period,
                expected: "finite and > 0".into(),
            });
        }
        let intervals = settings.intervals(period);
        if intervals > MAX_INTERVALS {
            return Err(SimError::Invalid {
                item: "control intervals in T_f + settle".into(),
                value: intervals as f64,
                expected: format!("≤ {MAX_INTERVALS} (the record holds every control instant)"),
            });
        }
        match command {
            Command::MotorLoop(lp) => lp.validate(n)?,
            Command::Feedback(fl) => fl.validate(n)?,
            Command::Coupled(cl) => cl.validate(n)?,
            _ => {}
        }
        if command.kind() == DriveKind::Torque {
            for (d, j) in model.drives().iter().zip(model.chain().joints()) {
                if d.motor_inertia <= 0.0 {
                    return Err(SimError::MotorInertia {
                        joint: j.name.clone(),
                        value: d.motor_inertia,
                    });
                }
            }
        }
        // Sixth-order steps over the moving intervals (position drive only).
        let sixth = self.integrator == Integrator::Rk6 && command.kind() == DriveKind::Position;
        let (substeps, quiet_substeps) = match settings.substeps {
            Substeps::Accuracy => {
                let moving = if sixth {
                    RK6_MOVING_PHASE
                } else {
                    DEFAULT_MOVING_PHASE
                };
                (
                    self.steps_for_phase(initial, settings.base, period, moving)?,
                    self.steps_for_phase(initial, settings.base, period, DEFAULT_QUIET_PHASE)?,
                )
            }
            Substeps::Fixed(m) => (m, m),
            Substeps::Split { moving, quiet } => (moving, quiet),
            Substeps::Auto { max_phase } => {
                let m = self.steps_for_phase(initial, settings.base, period, max_phase)?;
                (m, m)
            }
            Substeps::Phases { moving, quiet } => (
                self.steps_for_phase(initial, settings.base, period, moving)?,
                self.steps_for_phase(initial, settings.base, period, quiet)?,
            ),
        };
        crate::limits::sim_steps(
            intervals as u64,
            substeps.max(quiet_substeps) as u64,
            &format!(
                "T_f + settle = {} s at {} Hz",
                settings.motion_end + settings.settle,
                1.0 / period
            ),
        )?;
        let steps = [period / substeps as f64, period / quiet_substeps as f64];
        // A free base in uniform gravity falls freely: its internal motion is the zero-gravity
        // one (equivalence principle), integrated here; the fall is added in the record.
        let falling = match settings.base {
            BaseMode::Free if *model.gravity() != Vector3::zeros() => {
                Some(Model::new(flextraj_dynamics::ModelSpec {
                    gravity: Vector3::zeros(),
                    ..model.spec().clone()
                })?)
            }
            _ => None,
        };
        let fall_gravity = falling
            .as_ref()
            .map(|_| initial.base_pose.attitude * super::kinematics::inertial_gravity(model));
        let mut system = System::new(
            falling.as_ref().unwrap_or(model),
            settings.base,
            command.kind(),
            signal,
        );
        let mut controller = match command {
            Command::MotorLoop(lp) => {
                system.held_torque = Some(DVector::zeros(n));
                Some((lp, Channel::Motor, Controller::new(model, lp)))
            }
            Command::Feedback(fl) => {
                system.held_torque = Some(DVector::zeros(n));
                Some((
                    &fl.motor,
                    Channel::Link(&fl.link),
                    Controller::with_link(model, fl),
                ))
            }
            Command::Coupled(cl) => {
                system.held_torque = Some(DVector::zeros(n));
                Some((
                    &cl.motor,
                    Channel::Coupled(cl),
                    Controller::with_coupled(model, cl),
                ))
            }
            _ => None,
        };
        let layout = system.layout;
        let links = match self.integrator {
            Integrator::Modal => Some(ModalLinks::new(model, settings.base)),
            Integrator::Rk4 | Integrator::Rk6 => None,
        };
        let mut propagator = Propagator {
            h: steps[0],
            link_end: if links.is_some() { 2 * n } else { 0 },
            links,
            motor_start: layout.motor,
            motor: steps.map(|h| match command.kind() {
                DriveKind::Position => Vec::new(),
                DriveKind::Torque => (0..n)
                    .map(|i| EtdCoefficients::new(&system.motor_matrix(i), h))
                    .collect(),
            }),
            current: 0,
        };
        let mut st = Stages::new(layout.len, n);
        load_state(&layout, initial, &mut st.z);
        let mut pose = initial.base_pose;
        let mut record = Record::with_capacity(n, intervals + 1, settings.base);
        let mut health = Health::default();
        let mut monitor = Monitor {
            gravity: fall_gravity,
            ..Monitor::default()
        };
        let mut peak = DVector::zeros(n);
        let end = intervals as f64 * period;
        let mut status = Status::Completed;
        let ws = &mut self.ws;

        'intervals: for j in 0..=intervals {
            let t_j = j as f64 * period;
            if j > 0 && command.kind() == DriveKind::Position {
                // the spring energy a jump of the command adds (zero for continuous holds)
                signal.eval(j - 1, period, &mut st.scratch.command);
                let before = system.spring_energy(&st.z[..n], st.scratch.command.value.as_slice());
                signal.eval(j, 0.0, &mut st.scratch.command);
                let after = system.spring_energy(&st.z[..n], st.scratch.command.value.as_slice());
                st.z[layout.work] += after - before;
            }
            if let (Some((lp, link, c)), Some(held)) = (&mut controller, &mut system.held_torque) {
                if j < intervals {
                    let motor = &st.z[layout.motor..];
                    for i in 0..n {
                        st.scratch.q_m[i] = motor[2 * i];
                    }
                    let q = &st.z[..n];
                    c.command(lp, *link, j, st.scratch.q_m.as_slice(), q, held);
                }
            }
            let which = usize::from(
                (sixth || quiet_substeps != substeps)
                    && command_is_constant(signal, j, &mut st.probe),
            );
            propagator.select(which, &steps);
            let (m_j, h) = ([substeps, quiet_substeps][which], steps[which]);
            let sixth_j = sixth && which == 0;
            for s in 0..m_j {
                let local = s as f64 * h;
                let t = t_j + local;
                if let Some(links) = &mut propagator.links {
                    if let Err(e) = links.update(model, ws, &st.z[..n], steps) {
                        status = Status::Diverged {
                            t,
                            reason: e.to_string(),
                        };
                        break 'intervals;
                    }
                }
                if let Err(e) = system.eval(ws, j, local, &st.z, &mut st.n1, &mut st.aux) {
                    status = Status::Diverged {
                        t,
                        reason: e.to_string(),
                    };
                    break 'intervals;
                }
                propagator.remove_linear(&st.z, &mut st.n1);
                for (p, v) in peak.iter_mut().zip(st.aux.tau_m.iter()) {
                    *p = f64::max(*p, v.abs());
                }
                if s == 0 {
                    let recorded = record_instant(
                        &system,
                        ws,
                        &st.z,
                        &st.aux,
                        &pose,
                        t_j,
                        &mut record,
                        &mut health,
                        &mut monitor,
                    );
                    if let Err(e) = recorded {
                        status = Status::Diverged {
                            t,
                            reason: e.to_string(),
                        };
                        break 'intervals;
                    }
                    progress(Progress { t: t_j, end });
                    if j == intervals {
                        break 'intervals;
                    }
                }
                let stepped = if sixth_j {
                    step_rk6(&system, ws, h, j, local, &mut st, &mut pose)
                } else {
                    step(&system, ws, &mut propagator, j, local, &mut st, &mut pose)
                };
                if let Err(e) = stepped {
                    status = Status::Diverged {
                        t,
                        reason: e.to_string(),
                    };
                    break 'intervals;
                }
                if !st.z.iter().all(|x| x.is_finite()) {
                    status = Status::Diverged {
                        t: t + h,
                        reason: "the state is no longer finite".into(),
                    };
                    break 'intervals;
                }
            }
        }
        record.truncate();
        Ok(Run {
            record,
            status,
            period,
            sixth_order: sixth,
            substeps,
            quiet_substeps,
            peak_motor_torque: peak,
            health,
            control: controller.map(|(_, _, c)| c.summary),
        })
    }
}

/// True when the command is constant over control interval `j`: the same value at its start,
/// at its end and (for j > 0) at the end of the previous interval, with zero rate and
/// acceleration at both ends.
fn command_is_constant(signal: &dyn Signal, j: usize, probe: &mut [SignalPoint; 2]) -> bool {
    let period = signal.period();
    let [a, b] = probe;
    let still = |p: &SignalPoint| p.rate.iter().chain(p.accel.iter()).all(|&x| x == 0.0);
    signal.eval(j, 0.0, a);
    signal.eval(j, period, b);
    if a.value != b.value || !still(a) || !still(b) {
        return false;
    }
    if j > 0 {
        signal.eval(j - 1, period, b);
        if a.value != b.value {
            return false;
        }
    }
    true
}

fn load_state(layout: &Layout, s: &State, z: &mut [f64]) {
    let n = layout.n;
    z.fill(0.0);
    z[..n].copy_from_slice(s.q.as_slice());
    z[layout.qd..layout.qd + n].copy_from_slice(s.qd.as_slice());
    z[layout.twist..layout.twist + 6].copy_from_slice(s.base_twist.as_slice());
    if layout.len > layout.motor {
        for i in 0..n {
            z[layout.motor + 2 * i] = s.q_m[i];
            z[layout.motor + 2 * i + 1] = s.qd_m[i];
        }
    }
}

/// One ETDRK4 step (RK4 on the link part) from (interval, local) with `st.n1` already
/// evaluated at the step's start; advances `st.z` and the base pose.
fn step(
    system: &System<'_>,
    ws: &mut Workspace,
    prop: &mut Propagator,
    interval: usize,
    local: f64,
    st: &mut Stages,
    pose: &mut BasePose,
) -> Result<(), flextraj_dynamics::Error> {
    let h = prop.h;
    let mid = local + 0.5 * h;
    prop.half(&mut st.a, &st.z, &st.n1);
    system.eval(ws, interval, mid, &st.a, &mut st.n2, &mut st.scratch)?;
    prop.remove_linear(&st.a, &mut st.n2);
    prop.half(&mut st.b, &st.z, &st.n2);
    system.eval(ws, interval, mid, &st.b, &mut st.n3, &mut st.scratch)?;
    prop.remove_linear(&st.b, &mut st.n3);
    prop.third(&mut st.c, &st.a, &st.n3, &st.n1);
    system.eval(ws, interval, local + h, &st.c, &mut st.n4, &mut st.scratch)?;
    prop.remove_linear(&st.c, &mut st.n4);
    if system.base == BaseMode::Free {
        let l = &system.layout;
        let xi = [
            l.twist(&st.z),
            l.twist(&st.a),
            l.twist(&st.b),
            l.twist(&st.c),
        ];
        pose.advance_cf4(h, [&xi[0], &xi[1], &xi[2], &xi[3]]);
    }
    prop.finish(&mut st.z, [&st.n1, &st.n2, &st.n3, &st.n4]);
    Ok(())
}

/// Nodes, coefficients and weights of Butcher's seven-stage sixth-order Runge–Kutta method
/// (Butcher 1964; *Numerical Methods for Ordinary Differential Equations*, §32).
const RK6_C: [f64; 7] = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0 / 3.0, 0.5, 0.5, 1.0];
const RK6_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0, 0.0],
    [-1.0 / 16.0, 9.0 / 8.0, -3.0 / 16.0, -3.0 / 8.0, 0.0, 0.0],
    [0.0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 0.5, 0.0],
    [
        9.0 / 44.0,
        -9.0 / 11.0,
        63.0 / 44.0,
        18.0 / 11.0,
        0.0,
        -16.0 / 11.0,
    ],
];
const RK6_B: [f64; 7] = [
    11.0 / 120.0,
    0.0,
    27.0 / 40.0,
    27.0 / 40.0,
    -4.0 / 15.0,
    -4.0 / 15.0,
    11.0 / 120.0,
];

/// One sixth-order step of length `h` from `st.z`, whose slope k₁ is already in `st.n1`
/// (position drive: every row is integrated by the same method, no linear part). The base pose
/// advances by CF4 on the twists at the step's start, at the two stages at its middle and at
/// its end.
fn step_rk6(
    system: &System<'_>,
    ws: &mut Workspace,
    h: f64,
    interval: usize,
    local: f64,
    st: &mut Stages,
    pose: &mut BasePose,
) -> Result<(), flextraj_dynamics::Error> {
    let Stages {
        z,
        a: stage,
        n1,
        n2,
        n3,
        n4,
        k: [k5, k6, k7],
        scratch,
        ..
    } = st;
    let l = system.layout;
    let twist0 = l.twist(z);
    let mut twist_mid = [Vector6::zeros(); 2];
    let mut slopes: [&mut Vec<f64>; 7] = [n1, n2, n3, n4, k5, k6, k7];
    for s in 1..7 {
        let (done, rest) = slopes.split_at_mut(s);
        for (r, x) in stage.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (kj, &a) in done.iter().zip(&RK6_A[s]) {
                if a != 0.0 {
                    acc += a * kj[r];
                }
            }
            *x = z[r] + h * acc;
        }
        system.eval(ws, interval, local + RK6_C[s] * h, stage, rest[0], scratch)?;
        if RK6_C[s] == 0.5 {
            twist_mid[s - 4] = l.twist(stage);
        }
    }
    for (r, x) in z.iter_mut().enumerate() {
        let mut acc = 0.0;
        for (kj, &b) in slopes.iter().zip(&RK6_B) {
            if b != 0.0 {
                acc += b * kj[r];
            }
        }
        *x += h * acc;
    }
    if system.base == BaseMode::Free {
        let twist1 = l.twist(z);
        pose.advance_cf4(h, [&twist0, &twist_mid[0], &twist_mid[1], &twist1]);
    }
    Ok(())
}

/// Reference values of the health checks, taken at t = 0.
#[derive(Default)]
struct Monitor {
    energy0: Option<f64>,
    momentum0: Option<Vector6<f64>>,
    /// Free base in gravity: g in I (m/s²), the fall added to the integrated zero-g motion.
    gravity: Option<Vector3<f64>>,
}

/// The free fall of a free base in uniform gravity g (in I), added to the zero-gravity motion
/// the simulator integrates: after t seconds every point has moved by ½ g t² more and every
/// velocity grown by g t, the attitude and the joint motion are unchanged. Returns the pose and
/// the body twist (in B) of the falling base.
fn add_fall(
    pose: &BasePose,
    twist: &Vector6<f64>,
    g: &Vector3<f64>,
    t: f64,
) -> (BasePose, Vector6<f64>) {
    let mut fallen = *pose;
    fallen.position += 0.5 * t * t * g;
    let mut v = *twist;
    let dv = pose.attitude.inverse() * (g * t);
    for k in 0..3 {
        v[3 + k] += dv[k];
    }
    (fallen, v)
}

/// Appends instant t_j to the record and updates the health checks; `aux` holds the
/// evaluation at this state (the right limit of the command).
#[allow(clippy::too_many_arguments)]
fn record_instant(
    system: &System<'_>,
    ws: &mut Workspace,
    z: &[f64],
    aux: &Aux,
    pose: &BasePose,
    t: f64,
    record: &mut Record,
    health: &mut Health,
    monitor: &mut Monitor,
) -> Result<(), flextraj_dynamics::Error> {
    let l = system.layout;
    let n = l.n;
    let j = record.t.len();
    let (q, qd) = (&z[..n], &z[l.qd..l.qd + n]);
    record.t.push(t);
    record.q.column_mut(j).copy_from_slice(q);
    record.qd.column_mut(j).copy_from_slice(qd);
    record.q_m.column_mut(j).copy_from(&aux.q_m);
    let model = system.model;
    match system.base {
        BaseMode::Free => {
            let twist = l.twist(z);
            let h_b = momentum(model, ws, q, qd, &Motion::from_vector(&twist))?;
            let h_i = inertial_momentum(&h_b, pose);
            let h0 = *monitor.momentum0.get_or_insert(h_i);
            let d = h_i - h0;
            if let Some(g) = monitor.gravity {
                // The checks are taken on the integrated motion, in the freely falling frame:
                // there its momentum must stay h(0) (module docs, gravity).
                let (fallen, fallen_twist) = add_fall(pose, &twist, &g, t);
                record.base_pose.push(fallen);
                record.base_twist.push(fallen_twist);
            } else {
                record.base_pose.push(*pose);
                record.base_twist.push(twist);
            }
            let drift = health.momentum_drift.get_or_insert([0.0; 2]);
            drift[0] = drift[0].max(d.fixed_rows::<3>(0).norm());
            drift[1] = drift[1].max(d.fixed_rows::<3>(3).norm());
            let own = model.base().inertia.apply(&Motion::from_vector(&twist));
            let scale = health.momentum_scale.get_or_insert([0.0; 2]);
            scale[0] = scale[0].max(own.angular.norm());
            scale[1] = scale[1].max(own.linear.norm());
        }
        BaseMode::Controlled => {
            let f = hold_wrench(model, ws, q, qd, aux.qdd.as_slice())?;
            record.hold_wrench.push(f.to_vector());
        }
        BaseMode::Fixed => {}
    }
    let energy: Energy = system.energy(ws, z, aux)?;
    let e0 = *monitor.energy0.get_or_insert(energy.total());
    let residual = energy.total() - e0 - z[l.work];
    health.energy_residual = health.energy_residual.max(residual.abs());
    health.energy_scale = health.energy_scale.max(energy.scale());
    Ok(())
}

/// Momentum [angular about the base COM; linear] in B → inertial frame, angular about the
/// inertial origin.
fn inertial_momentum(h_b: &Force, pose: &BasePose) -> Vector6<f64> {
    let linear: Vector3<f64> = pose.attitude * h_b.linear;
    let angular = pose.attitude * h_b.angular + pose.position.cross(&linear);
    let mut v = Vector6::zeros();
    v.fixed_rows_mut::<3>(0).copy_from(&angular);
    v.fixed_rows_mut::<3>(3).copy_from(&linear);
    v
}
