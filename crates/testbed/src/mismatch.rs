//! How fast the gain of inversion decays with mis-identification: the virtual testbed over a
//! grid of plant/model factors.
//!
//! For every pair (k_ω, k_ζ) of a grid, the scenario's true plant is replaced by the model with
//! ω_n × k_ω and ζ × k_ζ (everything else — moves, noise, delay, trials, seed — as in the
//! scenario), and [`run_testbed`] gives, for each move, the mean RMSE of the naive and of the
//! inverted command. The ratio
//!
//! ```text
//! ρ = RMSE_inverted / RMSE_naive
//! ```
//!
//! is 1 when inversion buys nothing and 0 when it removes the whole error; the paper's Table 3
//! has ρ = 0.242/0.308 = 0.79 for the 10 s move and 0.082/0.107 = 0.77 for the 20 s move.
//! The ratio of the noise-free RMSEs (the deterministic part alone) is given beside it.
//!
//! Units: factors are dimensionless, RMSEs in rad.

use serde::{Deserialize, Serialize};

use crate::error::{positive, Result, TestbedError};
use crate::experiment::{run_testbed, CommandKind, Scenario};
use crate::limits::num;

/// Most grid points (ω factors × ζ factors) of one [`mismatch_grid`]: each runs the whole
/// virtual testbed (≈ 1 ms for the paper's scenario).
pub const MAX_GRID_POINTS: usize = 100_000;

/// Most samples simulated by one [`mismatch_grid`]: grid points × the samples of one testbed run
/// (per move, (trials + 2) runs of (T + settle) · rate samples: the noisy trials and the two
/// noise-free ones). At ≈ 10 ns a sample this is about 100 s; the default grid of the paper's
/// scenario simulates 3.6 million.
pub const MAX_GRID_SAMPLES: u64 = 10_000_000_000;

/// The factors of the grid: the true plant's ω_n and ζ over the model's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MismatchGrid {
    /// True ω_n / model ω_n, each > 0.
    pub natural_frequency_factors: Vec<f64>,
    /// True ζ / model ζ, each > 0.
    pub damping_ratio_factors: Vec<f64>,
}

impl Default for MismatchGrid {
    /// ω factors 0.5, 0.55, …, 1.5 and ζ factors 0.25, 0.5, 1, 2, 4.
    fn default() -> Self {
        Self {
            natural_frequency_factors: (0..=20).map(|i| f64::from(50 + 5 * i) / 100.0).collect(),
            damping_ratio_factors: vec![0.25, 0.5, 1.0, 2.0, 4.0],
        }
    }
}

/// One move at one grid point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    /// True ω_n / model ω_n.
    pub natural_frequency_factor: f64,
    /// True ζ / model ζ.
    pub damping_ratio_factor: f64,
    /// Move duration T (s).
    pub duration: f64,
    /// Mean RMSE of the naive command over the trials (rad).
    pub naive_rmse: f64,
    /// Mean RMSE of the inverted command over the trials (rad).
    pub inverted_rmse: f64,
    /// `inverted_rmse / naive_rmse`.
    pub ratio: f64,
    /// Noise-free RMSE of the naive command (rad).
    pub naive_noise_free_rmse: f64,
    /// Noise-free RMSE of the inverted command (rad).
    pub inverted_noise_free_rmse: f64,
}

/// Runs the virtual testbed of `scenario` at every point of `grid` (ω factors outermost, then ζ
/// factors, then the scenario's moves in order). The scenario's own `[plant]` factors are
/// replaced by the grid's.
pub fn mismatch_grid(scenario: &Scenario, grid: &MismatchGrid) -> Result<Vec<GridPoint>> {
    for (item, values) in [
        ("natural-frequency factor", &grid.natural_frequency_factors),
        ("damping-ratio factor", &grid.damping_ratio_factors),
    ] {
        if values.is_empty() {
            return Err(TestbedError::TooFewSamples {
                item: format!("{item}s of the mismatch grid"),
                found: 0,
                needed: 1,
            });
        }
        for &v in values {
            positive(item, v)?;
        }
    }
    crate::limits::check(
        || {
            format!(
                "{} natural-frequency factors × {} damping-ratio factors",
                grid.natural_frequency_factors.len(),
                grid.damping_ratio_factors.len()
            )
        },
        "mismatch grid points",
        grid.natural_frequency_factors.len() as f64 * grid.damping_ratio_factors.len() as f64,
        MAX_GRID_POINTS as u64,
        "MAX_GRID_POINTS",
    )?;
    let per_run: f64 = scenario
        .moves
        .durations
        .iter()
        .map(|&t| {
            (scenario.trials.count as f64 + 2.0)
                * (((t + scenario.moves.settle) * scenario.control_loop.rate_hz).ceil() + 1.0)
        })
        .sum();
    let grid_points =
        grid.natural_frequency_factors.len() as f64 * grid.damping_ratio_factors.len() as f64;
    crate::limits::check(
        || {
            format!(
                "{} grid points × {} samples per testbed run ({} trials, {} moves)",
                grid_points,
                per_run,
                scenario.trials.count,
                scenario.moves.durations.len()
            )
        },
        "simulated samples",
        grid_points * per_run,
        MAX_GRID_SAMPLES,
        "MAX_GRID_SAMPLES",
    )?;
    let mut points = Vec::with_capacity(
        grid.natural_frequency_factors.len()
            * grid.damping_ratio_factors.len()
            * scenario.moves.durations.len(),
    );
    let mut s = scenario.clone();
    for &w in &grid.natural_frequency_factors {
        for &z in &grid.damping_ratio_factors {
            s.plant.natural_frequency_factor = w;
            s.plant.damping_ratio_factor = z;
            let report = run_testbed(&s)?;
            for pair in report.cases.chunks_exact(2) {
                let [naive, inverted] = pair else {
                    unreachable!("chunks_exact(2)")
                };
                debug_assert!(
                    naive.command == CommandKind::Naive
                        && inverted.command == CommandKind::Inverted
                );
                let ratio = inverted.mean_rmse / naive.mean_rmse;
                // A ratio of a zero naive error, or of a plant that left f64's range, is no
                // result: refused with the grid point rather than written as NaN.
                if !(ratio.is_finite()
                    && naive.noise_free_rmse.is_finite()
                    && inverted.noise_free_rmse.is_finite())
                {
                    return Err(TestbedError::InvalidParameter {
                        item: format!(
                            "mismatch grid point (ω factor {}, ζ factor {}), {} s move: the \
                             inverted/naive RMSE ratio {} / {}",
                            num(w),
                            num(z),
                            naive.duration,
                            num(inverted.mean_rmse),
                            num(naive.mean_rmse)
                        ),
                        value: ratio,
                        expected: "a finite ratio (a naive RMSE > 0 and finite RMSEs)".to_owned(),
                    });
                }
                points.push(GridPoint {
                    natural_frequency_factor: w,
                    damping_ratio_factor: z,
                    duration: naive.duration,
                    naive_rmse: naive.mean_rmse,
                    inverted_rmse: inverted.mean_rmse,
                    ratio,
                    naive_noise_free_rmse: naive.noise_free_rmse,
                    inverted_noise_free_rmse: inverted.noise_free_rmse,
                });
            }
        }
    }
    Ok(points)
}
