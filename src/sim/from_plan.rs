//! The commands a simulation builds from a [`Plan`] (the one plan type of the planner, read back
//! from `trajectory.csv` by [`crate::io::trajectory`] or kept in memory): the feedforward motor
//! position q_m, the naive q_m = N q_d, the motor torque τ_m, and the desired link motion q_d(t)
//! between the rows (cubic Hermite through q_d and q̇_d, exact at the rows).

use super::signal::{Hold, Sampled};
use super::SimError;
use crate::plan::Plan;
use nalgebra::DMatrix;

impl Plan {
    /// A sample-major column set (entry `k * n + i`) as a joints × samples matrix.
    pub fn matrix(&self, values: &[f64]) -> DMatrix<f64> {
        DMatrix::from_column_slice(self.n, values.len() / self.n.max(1), values)
    }

    /// Control period 1/rate, s.
    pub fn period(&self) -> f64 {
        1.0 / self.rate
    }

    /// The desired link trajectory q_d(t), rad: cubic Hermite through the rows' q_d and q̇_d.
    pub fn desired(&self) -> Result<Sampled, SimError> {
        Sampled::hermite(
            "desired q",
            self.period(),
            self.matrix(&self.q),
            self.matrix(&self.qd),
        )
    }

    /// The plan's motor command q_m (motor side, rad), reconstructed by `hold`.
    pub fn motor_position_command(&self, hold: Hold) -> Result<Sampled, SimError> {
        Sampled::new(
            "motor command q_m",
            self.period(),
            self.matrix(&self.q_m),
            hold,
        )
    }

    /// The naive command q_m = N q_d at the rows (motor side, rad), reconstructed by `hold`;
    /// `gear_ratios` holds N per joint.
    pub fn naive_command(&self, gear_ratios: &[f64], hold: Hold) -> Result<Sampled, SimError> {
        if gear_ratios.len() != self.n {
            return Err(SimError::Length {
                what: "gear ratios".into(),
                len: gear_ratios.len(),
                expected: self.n,
            });
        }
        let mut samples = self.matrix(&self.q);
        for (mut row, &n) in samples.row_iter_mut().zip(gear_ratios) {
            row *= n;
        }
        Sampled::new("naive command N q_d", self.period(), samples, hold)
    }

    /// The plan's motor torque τ_m (motor side, N·m) as a command reconstructed by `hold`.
    ///
    /// The plan's rows are point samples τ_m(t_k) of the continuous torque. A zero-order hold
    /// (a digital torque loop) holds over [t_k, t_{k+1}) their mean (τ_k + τ_{k+1})/2, the
    /// interval's torque to O(T_c²) — holding τ_k itself would delay the torque by half a
    /// period (in the case study that alone moves the links by 5e-5 rad). Linear and cubic
    /// holds interpolate the samples.
    pub fn motor_torque_command(&self, hold: Hold) -> Result<Sampled, SimError> {
        let tau = self.matrix(&self.tau_m);
        let mut samples = tau.clone();
        if hold == Hold::Zoh {
            for k in 0..samples.ncols().saturating_sub(1) {
                let mean = (tau.column(k) + tau.column(k + 1)) * 0.5;
                samples.set_column(k, &mean);
            }
        }
        Sampled::new("motor torque τ_m", self.period(), samples, hold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::BaseMode;

    fn plan() -> Plan {
        Plan {
            n: 2,
            rate: 10.0,
            base_mode: BaseMode::Fixed,
            duration: 0.2,
            t: vec![0.0, 0.1, 0.2],
            lambda: vec![0.0, 0.5, 1.0],
            q: vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            qd: vec![0.0; 6],
            q_m: vec![2.0, 4.0, 6.0, 8.0, 10.0, 12.0],
            tau_m: vec![0.0, 0.0, 1.0, 2.0, 0.0, 0.0],
            tau_m_discrete: vec![],
            f_b: vec![],
            q_m_naive: vec![],
        }
    }

    #[test]
    fn commands_are_joints_by_samples() {
        let p = plan();
        let naive = p.naive_command(&[10.0, 20.0], Hold::Zoh).unwrap();
        assert_eq!(naive.samples()[(1, 1)], 8.0);
        assert_eq!(p.matrix(&p.q_m)[(0, 1)], 6.0);
    }

    #[test]
    fn held_torque_is_the_interval_mean_of_the_samples() {
        let p = plan();
        let held = p.motor_torque_command(Hold::Zoh).unwrap();
        assert_eq!(
            held.samples().row(1).iter().copied().collect::<Vec<_>>(),
            [1.0, 1.0, 0.0]
        );
        let linear = p.motor_torque_command(Hold::Linear).unwrap();
        assert_eq!(linear.samples(), &p.matrix(&p.tau_m));
    }
}
