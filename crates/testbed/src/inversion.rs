//! Model inversion: the motor command q_m(t) that makes the model's link angle follow a desired
//! q_d(t), sampled for a zero-order-held command.
//!
//! # Continuous inverse
//!
//! For G(s) = (b₁ s + ω_n²)/(s² + 2ζω_n s + ω_n²) the command solves
//!
//! ```text
//! b₁ q̇_m + ω_n² q_m = v(t),   v = q̈_d + 2ζω_n q̇_d + ω_n² q_d.
//! ```
//!
//! Without zero (b₁ = 0, the paper's plant) this is algebraic and exact with the profile's
//! analytic derivatives: q_m = (a₂ q̈_d + a₁ q̇_d + b₀ q_d)/b₀ in the paper's coefficients. With a
//! zero it is the stable low-pass filter q_m(s) = v(s)/(ω_n² + b₁ s) of the paper's eq. 8,
//! integrated from rest with the exponential integrator exact for v linear over a sub-step.
//! G being strictly proper, its inverse needs q̈_d, and q_m is continuous only if q̈_d is: a
//! bounded-snap profile (C³ with bounded snap) gives a C¹ command.
//!
//! # Which instant a held sample should represent
//!
//! Sample u_k is held over [t_k, t_k + h). Sampling the continuous command at t_k delays it by
//! h/2 on average (the hold's response is e^{−jωh/2} sinc(ωh/2)). Sampling at the midpoint
//! t_k + h/2 removes the delay and leaves a gain error 1 − (ωh)²/24, equivalent to adding
//! (h²/24) ü to the command. The interval average is worse: its own box filter doubles that error
//! to (h²/12) ü. [`HoldSample::MidpointCorrected`] (the default) subtracts the known term:
//!
//! ```text
//! u_k = u(t_k + h/2) − (h²/24) ü(t_k + h/2),
//! ```
//!
//! so that the staircase matches u(t) to O(h⁴) at low frequency. At 20 Hz and a 0.08 Hz mode the
//! three choices differ by little next to vision noise, but the start-of-interval sample costs a
//! 25 ms lag, which at 0.2 rad/s is 5 mrad of tracking error.

use crate::error::{positive, Result};
use crate::plant::SecondOrder;

/// The desired link trajectory: at time t (s) it returns [q, q̇, q̈, q⃛, q⁽⁴⁾] in rad, rad/s, …,
/// rad/s⁴. Before the move and after it the trajectory must be at rest.
pub trait Reference {
    /// The state of the reference at `t` (s).
    fn eval(&self, t: f64) -> [f64; 5];
}

impl<F: Fn(f64) -> [f64; 5]> Reference for F {
    fn eval(&self, t: f64) -> [f64; 5] {
        self(t)
    }
}

/// Which instant of its hold interval a command sample stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HoldSample {
    /// u_k = u(t_k): the interval's start (half a sample of lag).
    Start,
    /// u_k = u(t_k + h/2).
    Midpoint,
    /// u_k = u(t_k + h/2) − (h²/24) ü(t_k + h/2) (default).
    #[default]
    MidpointCorrected,
}

/// The command grid: `samples` held values at `rate_hz`, sample k held over [k h, (k + 1) h).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandGrid {
    /// Command rate 1/h (Hz).
    pub rate_hz: f64,
    /// Number of held samples.
    pub samples: usize,
    /// The instant each sample represents.
    pub hold: HoldSample,
}

impl CommandGrid {
    fn instant(&self, k: usize) -> f64 {
        let h = 1.0 / self.rate_hz;
        match self.hold {
            HoldSample::Start => k as f64 * h,
            HoldSample::Midpoint | HoldSample::MidpointCorrected => (k as f64 + 0.5) * h,
        }
    }

    fn correction(&self) -> f64 {
        match self.hold {
            HoldSample::MidpointCorrected => -1.0 / (24.0 * self.rate_hz * self.rate_hz),
            HoldSample::Start | HoldSample::Midpoint => 0.0,
        }
    }
}

/// Naive command q_m = q_d (rigid joint assumed), sampled on `grid`, written into `out`
/// (cleared first; `grid.samples` values in rad).
pub fn naive_command_into(
    reference: &impl Reference,
    grid: &CommandGrid,
    out: &mut Vec<f64>,
) -> Result<()> {
    positive("command rate (Hz)", grid.rate_hz)?;
    let c = grid.correction();
    out.clear();
    out.extend((0..grid.samples).map(|k| {
        let r = reference.eval(grid.instant(k));
        r[0] + c * r[2]
    }));
    Ok(())
}

/// Inverse-model command for `model` and `reference`, sampled on `grid`, written into `out`
/// (cleared first; `grid.samples` values in rad). The reference must be at rest at t = 0.
pub fn inverse_command_into(
    model: &SecondOrder,
    reference: &impl Reference,
    grid: &CommandGrid,
    out: &mut Vec<f64>,
) -> Result<()> {
    positive("command rate (Hz)", grid.rate_hz)?;
    let (a1, a0) = model.denominator();
    let c = grid.correction();
    out.clear();
    let b1 = model.zero_coefficient();
    if b1 == 0.0 {
        out.extend((0..grid.samples).map(|k| {
            let r = reference.eval(grid.instant(k));
            let u = (r[2] + a1 * r[1] + a0 * r[0]) / a0;
            let u_ddot = (r[4] + a1 * r[3] + a0 * r[2]) / a0;
            u + c * u_ddot
        }));
        return Ok(());
    }
    // b₁ u̇ + a₀ u = v: integrate with sub-steps δ on which v is taken linear (exact
    // exponential integrator for linear forcing), checking out each sample instant.
    let v = |r: &[f64; 5]| r[2] + a1 * r[1] + a0 * r[0];
    let v_dot = |r: &[f64; 5]| r[3] + a1 * r[2] + a0 * r[1];
    let alpha = a0 / b1;
    let mut t = 0.0;
    let mut r = reference.eval(0.0);
    let mut u = v(&r) / a0;
    for k in 0..grid.samples {
        let target = grid.instant(k);
        let span = target - t;
        // Sub-steps short against both the filter's time constant and the profile's detail.
        let steps = ((span * alpha.max(1.0) * 20.0).ceil() as usize).max(4);
        let delta = span / steps as f64;
        let decay = (-alpha * delta).exp();
        // Exact for v(τ) = v₀ + (v₁ − v₀) τ/δ: u(δ) = e^{−αδ} u₀ + (1 − e^{−αδ}) v₀/a₀
        //   + (v₁ − v₀)/a₀ (1 − (1 − e^{−αδ})/(αδ)).
        let ramp = 1.0 - (1.0 - decay) / (alpha * delta);
        for _ in 0..steps {
            let v0 = v(&r);
            t += delta;
            r = reference.eval(t);
            let v1 = v(&r);
            u = decay * u + (1.0 - decay) * v0 / a0 + (v1 - v0) / a0 * ramp;
        }
        t = target;
        // ü from the ODE: u̇ = (v − a₀u)/b₁, ü = (v̇ − a₀u̇)/b₁.
        let u_dot = (v(&r) - a0 * u) / b1;
        let u_ddot = (v_dot(&r) - a0 * u_dot) / b1;
        out.push(u + c * u_ddot);
    }
    Ok(())
}
