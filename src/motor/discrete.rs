//! Section 3 of the [module doc](super): the paper's discrete-time motor model (eqs. 12–18) and
//! its O(n) torque recursion.

use super::{check_length, validate_drive, validate_period, LinkState, MotorError, MotorJet};
use flextraj_dynamics::Drive;
use nalgebra::{Matrix2, SMatrix, Vector2};

/// How the link state z = [q, q̇] is held between samples in the discrete motor model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkHold {
    /// z_k held over the interval, as the paper does: O(h) lag in the spring term.
    Zero,
    /// z interpolated linearly from z_k to z_{k+1} (first-order hold): O(h²).
    Linear,
}

/// The exact discretisation of one motor (eq. 14 with τ_m held over each interval):
/// x_{k+1} = A_d x_k + B_d τ_k + G_0 z_k + G_1 z_{k+1}, x = [q_m, q̇_m], z = [q, q̇].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteMotor {
    a_d: Matrix2<f64>,
    b_d: Vector2<f64>,
    g_0: Matrix2<f64>,
    g_1: Matrix2<f64>,
}

impl DiscreteMotor {
    /// For `drive` (joint `joint`, for error messages; the model needs I_m > 0), period `step`
    /// (s) and the link hold `hold`. One 7 × 7 matrix exponential of the augmented system
    /// [x, τ, z, ż] with ẋ = A x + B τ + E z, ż = const over the interval.
    pub fn new(joint: usize, drive: &Drive, step: f64, hold: LinkHold) -> Result<Self, MotorError> {
        validate_drive(joint, drive)?;
        validate_period(step)?;
        if drive.motor_inertia <= 0.0 {
            return Err(MotorError::Drive {
                joint,
                field: "motor inertia I_m",
                value: drive.motor_inertia,
                unit: "kg·m²",
                expected: "> 0 for the discrete motor model",
            });
        }
        let (k, n, i_m) = (drive.stiffness, drive.gear_ratio, drive.motor_inertia);
        let damping = drive.motor_damping + drive.link_damping / (n * n);
        // Augmented state: x (0, 1), τ (2), z (3, 4), ż (5, 6).
        let mut m = SMatrix::<f64, 7, 7>::zeros();
        m[(0, 1)] = 1.0;
        m[(1, 0)] = -k / (n * n * i_m);
        m[(1, 1)] = -damping / i_m;
        m[(1, 2)] = 1.0 / i_m;
        m[(1, 3)] = k / (n * i_m);
        m[(1, 4)] = drive.link_damping / (n * i_m);
        m[(3, 5)] = 1.0;
        m[(4, 6)] = 1.0;
        let phi = (m * step).exp();
        let a_d = phi.fixed_view::<2, 2>(0, 0).into_owned();
        let b_d = phi.fixed_view::<2, 1>(0, 2).into_owned();
        let g_z = phi.fixed_view::<2, 2>(0, 3).into_owned();
        let g_dz = phi.fixed_view::<2, 2>(0, 5).into_owned();
        let (g_0, g_1) = match hold {
            LinkHold::Zero => (g_z, Matrix2::zeros()),
            LinkHold::Linear => (g_z - g_dz / step, g_dz / step),
        };
        Ok(Self { a_d, b_d, g_0, g_1 })
    }

    /// A_d = e^{A h}.
    pub fn a_d(&self) -> &Matrix2<f64> {
        &self.a_d
    }

    /// B_d = ∫₀ʰ e^{A s} ds B: the state change per N·m of held torque.
    pub fn b_d(&self) -> &Vector2<f64> {
        &self.b_d
    }

    /// G_0: the state change per unit of z_k.
    pub fn g_0(&self) -> &Matrix2<f64> {
        &self.g_0
    }

    /// G_1: the state change per unit of z_{k+1} (zero for [`LinkHold::Zero`]).
    pub fn g_1(&self) -> &Matrix2<f64> {
        &self.g_1
    }

    /// The zero of the sampled motor C (zI − A_d)⁻¹ B_d: the pole of the torque recursion
    /// (|zero| < 1: disturbances decay as zeroᵏ; near −1: alternating, slowly decaying).
    pub fn sampling_zero(&self) -> f64 {
        self.a_d[(1, 1)] - self.a_d[(0, 1)] * self.b_d[1] / self.b_d[0]
    }

    /// The motor state one period later under the held torque `tau`, from `x` = [q_m, q̇_m]
    /// with the link at `z0` (t_k) and `z1` (t_{k+1}).
    pub fn step(&self, x: &[f64; 2], tau: f64, z0: &LinkState, z1: &LinkState) -> [f64; 2] {
        let next = self.free_response(x, z0, z1) + self.b_d * tau;
        [next[0], next[1]]
    }

    /// One step of the O(1) deconvolution (eq. 18): the held torque τ_k that takes the motor
    /// from `x` = [q_m, q̇_m] at t_k to the motor angle `q_m_next` at t_{k+1}, with the link at
    /// `z0`, `z1`; returns τ_k (N·m) and the state at t_{k+1}.
    pub fn torque_step(
        &self,
        x: &[f64; 2],
        q_m_next: f64,
        z0: &LinkState,
        z1: &LinkState,
    ) -> (f64, [f64; 2]) {
        let free = self.free_response(x, z0, z1);
        let tau = (q_m_next - free[0]) / self.b_d[0];
        let rate = free[1] + self.b_d[1] * tau;
        (tau, [q_m_next, rate])
    }

    /// The rate state at t_k for which the held torque from q_m(t_k) = `q_m` to `q_m_next` is
    /// `tau` (the inverse of [`Self::torque_step`] in the rate; A_d[0][1] > 0 for h > 0).
    fn rate_for_torque(
        &self,
        q_m: f64,
        q_m_next: f64,
        z0: &LinkState,
        z1: &LinkState,
        tau: f64,
    ) -> f64 {
        let without_rate = self.free_response(&[q_m, 0.0], z0, z1)[0] + self.b_d[0] * tau;
        (q_m_next - without_rate) / self.a_d[(0, 1)]
    }

    fn free_response(&self, x: &[f64; 2], z0: &LinkState, z1: &LinkState) -> Vector2<f64> {
        self.a_d * Vector2::new(x[0], x[1])
            + self.g_0 * Vector2::new(z0[0], z0[1])
            + self.g_1 * Vector2::new(z1[0], z1[1])
    }
}

/// The discrete motor torque of every joint along a trajectory, streaming (the O(n) form of
/// eq. 18): [`Self::start`] with the first sample, then [`Self::advance`] with each following one.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteTorque {
    motors: Vec<DiscreteMotor>,
    state: Vec<[f64; 2]>,
    link: Vec<LinkState>,
    /// With `pinned`, the first held torques asked for by [`Self::start_pinned`].
    first_torque: Vec<f64>,
    pinned: bool,
}

impl DiscreteTorque {
    /// For `drives` (one per joint), period `step` (s) and link hold `hold`.
    pub fn new(drives: &[Drive], step: f64, hold: LinkHold) -> Result<Self, MotorError> {
        let motors = drives
            .iter()
            .enumerate()
            .map(|(j, d)| DiscreteMotor::new(j, d, step, hold))
            .collect::<Result<Vec<_>, _>>()?;
        let n = motors.len();
        Ok(Self {
            motors,
            state: vec![[0.0; 2]; n],
            link: vec![[0.0; 2]; n],
            first_torque: vec![0.0; n],
            pinned: false,
        })
    }

    /// The per-joint discrete motors.
    pub fn motors(&self) -> &[DiscreteMotor] {
        &self.motors
    }

    /// Starts from the motor state `motor` (its [q_m, q̇_m] is the model's initial state) and the
    /// link state `link` at the first sample.
    pub fn start(&mut self, motor: &[MotorJet], link: &[LinkState]) -> Result<(), MotorError> {
        let n = self.motors.len();
        check_length("motor", motor.len(), n)?;
        check_length("link", link.len(), n)?;
        for j in 0..n {
            self.state[j] = [motor[j][0], motor[j][1]];
            self.link[j] = link[j];
        }
        self.pinned = false;
        Ok(())
    }

    /// Starts like [`Self::start`], but with each motor's rate state chosen so that the first
    /// held torque equals `first_torque[j]` (N·m), e.g. the continuous τ_m at t_0 + h/2. The
    /// sampled motor's rate q̇_m(t_0) is not the rate of the piecewise-constant-torque motion
    /// that best follows the smooth q_m (for a pure inertia that is q̇_m − h² q⃛_m/12); starting
    /// from it excites the recursion's own mode, the sampling zero, which rings for
    /// inertia-dominated motors. Pinning the first torque removes that excitation. The rate is
    /// solved for at the first [`Self::advance`], which knows q_m(t_1).
    pub fn start_pinned(
        &mut self,
        motor: &[MotorJet],
        link: &[LinkState],
        first_torque: &[f64],
    ) -> Result<(), MotorError> {
        check_length("first torque", first_torque.len(), self.motors.len())?;
        self.start(motor, link)?;
        self.first_torque.copy_from_slice(first_torque);
        self.pinned = true;
        Ok(())
    }

    /// Advances to the next sample, with motor angles `motor[j][0]` and link states `link` there:
    /// writes into `tau` the torque held over the interval just crossed, N·m.
    pub fn advance(
        &mut self,
        motor: &[MotorJet],
        link: &[LinkState],
        tau: &mut [f64],
    ) -> Result<(), MotorError> {
        let n = self.motors.len();
        check_length("motor", motor.len(), n)?;
        check_length("link", link.len(), n)?;
        check_length("torque output", tau.len(), n)?;
        for j in 0..n {
            if self.pinned {
                let rate = self.motors[j].rate_for_torque(
                    self.state[j][0],
                    motor[j][0],
                    &self.link[j],
                    &link[j],
                    self.first_torque[j],
                );
                self.state[j][1] = rate;
            }
            let (t, x) =
                self.motors[j].torque_step(&self.state[j], motor[j][0], &self.link[j], &link[j]);
            tau[j] = t;
            self.state[j] = x;
            self.link[j] = link[j];
        }
        self.pinned = false;
        Ok(())
    }
}
