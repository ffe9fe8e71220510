//! The virtual air-bearing testbed: the paper's Table 3 in simulation.
//!
//! # Experiment
//!
//! For each move duration T (the paper: 10 s and 20 s) a bounded-snap move q_d(t) of distance D
//! is commanded two ways:
//!
//! - **naive**: q_m = q_d (rigid joint assumed), and
//! - **inverted**: q_m = G_model⁻¹ q_d ([`crate::inversion`]).
//!
//! The command runs at f_s (20 Hz in the paper), zero-order held, into the *true* plant (the
//! model with an optional parameter mismatch: ω_n and ζ multiplied by factors), simulated exactly
//! by its ZOH discretisation ([`crate::plant`]), optionally d samples late (the loop delay, which
//! stands for the command and the vision latencies together). Vision samples the link angle at
//! the same rate with additive Gaussian noise of standard deviation σ_v. Each trial t gets its
//! own noise from a generator seeded with (seed, t). The tracking error e_k = q̃(t_k) − q_d(t_k) of the measured
//! angle q̃ is scored over the move and a settling window, t_k ∈ [0, T + T_settle]:
//!
//! ```text
//! RMSE = √( (1/K) Σ_k e_k² ),
//! ```
//!
//! and, as in Table 3, the mean and the (sample, n − 1) standard deviation of the RMSE over the
//! trials are reported. Alongside: the noise-free RMSE (the deterministic part), the residual
//! vibration amplitude at the end of the window, and for each move the spectrum ratio S(f_n) at
//! the true plant's mode and the edge of the move's main spectral lobe ([`crate::spectrum`]).
//!
//! Units: rad, s, Hz.

use flextraj_profile::Limits;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::error::{non_negative, positive, Result, TestbedError};
use crate::inversion::{
    inverse_command_into, naive_command_into, CommandGrid, HoldSample, Reference,
};
use crate::limits::{check, MAX_RECORD_SAMPLES, MAX_TRIAL_SAMPLES};
use crate::moves::BoundedSnapMove;
use crate::plant::{Coefficients, SecondOrder};
use crate::record::Record;
use crate::spectrum::MoveSpectrum;

/// A virtual testbed scenario (the `scenarios/testbed.toml` format). Every table and field has a
/// default: the paper's experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Scenario name, for reports.
    pub name: String,
    /// The identified model used for inversion, G(s) = (b1 s + b0)/(a2 s² + a1 s + b0).
    pub model: Coefficients,
    /// The true plant relative to the model.
    pub plant: Mismatch,
    /// Command and vision loop.
    #[serde(rename = "loop")]
    pub control_loop: LoopSettings,
    /// The moves.
    pub moves: MoveSettings,
    /// Repetitions.
    pub trials: TrialSettings,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "air-bearing single flexible joint (Carabis & Wen 2022, section 6.2)".to_owned(),
            model: Coefficients::PAPER,
            plant: Mismatch::default(),
            control_loop: LoopSettings::default(),
            moves: MoveSettings::default(),
            trials: TrialSettings::default(),
        }
    }
}

/// The true plant as the model with ω_n and ζ scaled (1, 1: the model is exact).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Mismatch {
    /// True ω_n / model ω_n (> 0).
    pub natural_frequency_factor: f64,
    /// True ζ / model ζ (> 0).
    pub damping_ratio_factor: f64,
}

impl Default for Mismatch {
    fn default() -> Self {
        Self {
            natural_frequency_factor: 1.0,
            damping_ratio_factor: 1.0,
        }
    }
}

/// Command and vision at one rate, as on the paper's testbed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoopSettings {
    /// Command and vision rate f_s (Hz), default 20.
    pub rate_hz: f64,
    /// The instant a held command sample represents (default midpoint-corrected).
    pub hold: HoldSample,
    /// Standard deviation σ_v of the vision noise on the link angle (rad), default 0.01.
    pub vision_noise_std: f64,
    /// Loop delay d (whole samples of 1/f_s), default 0: the plant receives command sample k at
    /// t_{k+d}, holding the start angle before. A vision delay of d samples (the angle measured
    /// at t_k time-stamped t_{k+d}) gives the same measured error sample for sample, so d stands
    /// for the sum of the command and the vision latencies.
    pub delay_samples: usize,
}

impl Default for LoopSettings {
    fn default() -> Self {
        Self {
            rate_hz: 20.0,
            hold: HoldSample::MidpointCorrected,
            vision_noise_std: 0.01,
            delay_samples: 0,
        }
    }
}

/// The bounded-snap moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MoveSettings {
    /// Start angle q₀ (rad), default 0.
    pub start: f64,
    /// Rotation D (rad), default 1 (the paper does not state its amplitude).
    pub distance: f64,
    /// Move durations T (s), default [10, 20].
    pub durations: Vec<f64>,
    /// Limit shape η₀ = [v, a, j, s] for λ ∈ [0, 1], scaled to each duration; default
    /// [0.04, 0.05, 0.02, 0.3].
    #[serde(deserialize_with = "exactly_four")]
    pub eta_shape: [f64; 4],
    /// Settling window after the move that the RMSE also covers (s), default 10.
    pub settle: f64,
}

/// `[v, a, j, s]`, refusing a list of another length (serde's arrays drop extra elements).
fn exactly_four<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<[f64; 4], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 4]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::invalid_length(v.len(), &"a list of exactly 4 numbers [v, a, j, s]")
    })
}

impl Default for MoveSettings {
    fn default() -> Self {
        Self {
            start: 0.0,
            distance: 1.0,
            durations: vec![10.0, 20.0],
            eta_shape: [0.04, 0.05, 0.02, 0.3],
            settle: 10.0,
        }
    }
}

/// Repetitions of each case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrialSettings {
    /// Trials per case (≥ 2 for a standard deviation), default 5.
    pub count: usize,
    /// Seed of the vision-noise generator, default 2022.
    pub seed: u64,
}

impl Default for TrialSettings {
    fn default() -> Self {
        Self {
            count: 5,
            seed: 2022,
        }
    }
}

/// The feedforward command of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CommandKind {
    /// q_m = q_d.
    Naive,
    /// q_m = G_model⁻¹ q_d.
    Inverted,
}

impl CommandKind {
    /// Column label: "naive" or "inverted".
    pub fn label(self) -> &'static str {
        match self {
            CommandKind::Naive => "naive",
            CommandKind::Inverted => "inverted",
        }
    }
}

/// One column of Table 3: a move duration with one command kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseResult {
    /// Move duration T (s).
    pub duration: f64,
    /// The command.
    pub command: CommandKind,
    /// RMSE of the measured tracking error per trial (rad).
    pub rmse: Vec<f64>,
    /// Mean RMSE over the trials (rad).
    pub mean_rmse: f64,
    /// Sample standard deviation of the RMSE over the trials (rad); 0 for one trial.
    pub std_rmse: f64,
    /// RMSE of the true (noise-free) link angle's tracking error (rad).
    pub noise_free_rmse: f64,
    /// Largest |q − q_d| of the true link angle over the window (rad).
    pub max_error: f64,
    /// Amplitude of the true link's oscillation about its goal at the end of the window,
    /// √(e² + (ė/ω_d)²) with ω_d the plant's damped frequency (rad).
    pub residual_amplitude: f64,
}

/// What each move puts at the flexible mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MoveResult {
    /// Duration T (s).
    pub duration: f64,
    /// The scaled limits η = [v, a, j, s] of λ.
    pub eta: [f64; 4],
    /// Peak |q̇_d| (rad/s).
    pub peak_rate: f64,
    /// Spectrum ratio S(f_n) at the true plant's natural frequency (see [`crate::spectrum`]).
    pub spectrum_at_mode: f64,
    /// Edge of the move's main spectral lobe (Hz): the move excites the mode at full strength
    /// when this lies above the mode's frequency.
    pub main_lobe_hz: f64,
}

/// The time series of one move, noise-free, with the measurements of the first trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trace {
    /// Move duration T (s).
    pub duration: f64,
    /// Sample times t_k (s).
    pub t: Vec<f64>,
    /// Desired link angle q_d(t_k) (rad).
    pub q_d: Vec<f64>,
    /// Naive command over [t_k, t_k + h) (rad), as commanded (before the loop delay).
    pub naive_command: Vec<f64>,
    /// True link angle under the naive command (rad).
    pub naive_link: Vec<f64>,
    /// Measured link angle under the naive command, trial 1 (rad).
    pub naive_measured: Vec<f64>,
    /// Inverted command over [t_k, t_k + h) (rad), as commanded (before the loop delay).
    pub inverted_command: Vec<f64>,
    /// True link angle under the inverted command (rad).
    pub inverted_link: Vec<f64>,
    /// Measured link angle under the inverted command, trial 1 (rad).
    pub inverted_measured: Vec<f64>,
    /// Frequencies of the move's spectrum (Hz), log-spaced over [`SPECTRUM_BAND_HZ`].
    pub spectrum_hz: Vec<f64>,
    /// The move's spectrum ratio S(f) at `spectrum_hz` (dimensionless, 1 at DC).
    pub spectrum_ratio: Vec<f64>,
}

/// Band over which [`Trace::spectrum_ratio`] is tabulated (Hz), 200 log-spaced points.
pub const SPECTRUM_BAND_HZ: [f64; 2] = [0.002, 1.0];

/// Everything the virtual testbed computed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestbedReport {
    /// Scenario name.
    pub name: String,
    /// True plant ω_n (rad/s).
    pub plant_natural_frequency: f64,
    /// True plant natural frequency (Hz).
    pub plant_natural_frequency_hz: f64,
    /// True plant damping ratio.
    pub plant_damping_ratio: f64,
    /// The moves, in scenario order.
    pub moves: Vec<MoveResult>,
    /// Table 3: for each move, naive then inverted.
    pub cases: Vec<CaseResult>,
    /// Time series per move.
    #[serde(skip)]
    pub traces: Vec<Trace>,
}

impl TestbedReport {
    /// The case of a given duration (to 1 ms) and command kind.
    pub fn case(&self, duration: f64, command: CommandKind) -> Option<&CaseResult> {
        self.cases
            .iter()
            .find(|c| (c.duration - duration).abs() < 1e-3 && c.command == command)
    }
}

/// Runs the virtual testbed of `scenario`.
pub fn run_testbed(scenario: &Scenario) -> Result<TestbedReport> {
    let model = SecondOrder::from_coefficients(&scenario.model)?;
    let plant = model.scaled(
        scenario.plant.natural_frequency_factor,
        scenario.plant.damping_ratio_factor,
    )?;
    let lp = &scenario.control_loop;
    let rate = positive("loop rate f_s (Hz)", lp.rate_hz)?;
    let noise = non_negative("vision noise σ_v (rad)", lp.vision_noise_std)?;
    let mv = &scenario.moves;
    let settle = non_negative("settling window (s)", mv.settle)?;
    let delay = lp.delay_samples;
    if delay as f64 > settle * rate {
        return Err(TestbedError::InvalidParameter {
            item: "loop delay_samples".to_owned(),
            value: delay as f64,
            expected: format!(
                "at most the settling window, {} samples ({settle} s at {rate} Hz)",
                (settle * rate).floor()
            ),
        });
    }
    if !mv.start.is_finite() {
        return Err(TestbedError::InvalidParameter {
            item: "move start q0 (rad)".to_owned(),
            value: mv.start,
            expected: "finite".to_owned(),
        });
    }
    if mv.durations.is_empty() || scenario.trials.count == 0 {
        return Err(TestbedError::TooFewSamples {
            item: if mv.durations.is_empty() {
                "move durations".to_owned()
            } else {
                "trials".to_owned()
            },
            found: 0,
            needed: 1,
        });
    }
    let [v, a, j, s] = mv.eta_shape;
    let shape = Limits::new(v, a, j, s)?;
    let h = 1.0 / rate;
    let discrete = plant.discretise(h)?;
    let omega_d = plant.natural_frequency() * (1.0 - plant.damping_ratio().powi(2)).max(0.0).sqrt();

    // Every size from the input, checked before anything is allocated.
    let move_samples = |duration: f64, settle: f64, rate: f64| {
        (((duration + settle) * rate).ceil() + 1.0) as usize
    };
    let mut total = 0.0;
    for &duration in &mv.durations {
        positive("move duration T (s)", duration)?;
        let samples = check(
            || format!("move duration {duration} s + settling window {settle} s at {rate} Hz"),
            "move samples",
            ((duration + settle) * rate).ceil() + 1.0,
            MAX_RECORD_SAMPLES as u64,
            "MAX_RECORD_SAMPLES",
        )?;
        check(
            || {
                format!(
                    "trials.count = {} over {samples} samples of the {duration} s move",
                    scenario.trials.count
                )
            },
            "noise samples",
            scenario.trials.count as f64 * samples as f64,
            MAX_TRIAL_SAMPLES,
            "MAX_TRIAL_SAMPLES",
        )?;
        total += ((duration + settle) * rate).ceil() + 1.0;
        check(
            || format!("{} move durations at {rate} Hz", mv.durations.len()),
            "samples over all moves",
            total,
            MAX_RECORD_SAMPLES as u64,
            "MAX_RECORD_SAMPLES",
        )?;
    }
    let mut report = TestbedReport {
        name: scenario.name.clone(),
        plant_natural_frequency: plant.natural_frequency(),
        plant_natural_frequency_hz: plant.natural_frequency_hz(),
        plant_damping_ratio: plant.damping_ratio(),
        moves: Vec::new(),
        cases: Vec::new(),
        traces: Vec::new(),
    };
    let mut command = Vec::new();
    let mut delayed = Vec::new();
    let mut link = Vec::new();
    for &duration in &mv.durations {
        let reference = BoundedSnapMove::with_duration(shape, duration, mv.start, mv.distance)?;
        let spectrum = MoveSpectrum::new(&reference, duration, mv.distance)?;
        let eta = reference.limits().to_array();
        report.moves.push(MoveResult {
            duration,
            eta,
            peak_rate: eta[0] * mv.distance.abs(),
            spectrum_at_mode: spectrum.ratio(plant.natural_frequency_hz()),
            main_lobe_hz: spectrum.main_lobe_hz(),
        });
        let samples = move_samples(duration, settle, rate);
        let t: Vec<f64> = (0..samples).map(|k| k as f64 * h).collect();
        let q_d: Vec<f64> = t.iter().map(|&tk| reference.eval(tk)[0]).collect();
        let grid = CommandGrid {
            rate_hz: rate,
            samples: samples - 1,
            hold: lp.hold,
        };
        let mut trace = Trace {
            duration,
            t,
            q_d,
            naive_command: Vec::new(),
            naive_link: Vec::new(),
            naive_measured: Vec::new(),
            inverted_command: Vec::new(),
            inverted_link: Vec::new(),
            inverted_measured: Vec::new(),
            spectrum_hz: Vec::new(),
            spectrum_ratio: Vec::new(),
        };
        let [f_lo, f_hi] = SPECTRUM_BAND_HZ;
        trace.spectrum_hz = (0..200)
            .map(|i| f_lo * (f_hi / f_lo).powf(i as f64 / 199.0))
            .collect();
        trace.spectrum_ratio = trace
            .spectrum_hz
            .iter()
            .map(|&f| spectrum.ratio(f))
            .collect();
        for kind in [CommandKind::Naive, CommandKind::Inverted] {
            match kind {
                CommandKind::Naive => naive_command_into(&reference, &grid, &mut command)?,
                CommandKind::Inverted => {
                    inverse_command_into(&model, &reference, &grid, &mut command)?
                }
            }
            delayed.clear();
            delayed.extend(
                std::iter::repeat_n(mv.start, delay)
                    .chain(command.iter().copied())
                    .take(command.len()),
            );
            discrete.simulate_into(mv.start, &delayed, &mut link);
            let errors: Vec<f64> = link.iter().zip(&trace.q_d).map(|(q, qd)| q - qd).collect();
            let goal = mv.start + mv.distance;
            let e_end = link[samples - 1] - goal;
            let e_dot = (link[samples - 1] - link[samples - 2]) / h;
            let rmse: Vec<f64> = (0..scenario.trials.count)
                .map(|trial| {
                    let mut rng = trial_rng(scenario.trials.seed, trial);
                    rms(errors.iter().map(|e| e + noise * standard_normal(&mut rng)))
                })
                .collect();
            let (mean_rmse, std_rmse) = mean_and_std(&rmse);
            report.cases.push(CaseResult {
                duration,
                command: kind,
                rmse,
                mean_rmse,
                std_rmse,
                noise_free_rmse: rms(errors.iter().copied()),
                max_error: errors.iter().fold(0.0, |m, e| m.max(e.abs())),
                residual_amplitude: (e_end * e_end + (e_dot / omega_d.max(1e-12)).powi(2)).sqrt(),
            });
            let mut rng = trial_rng(scenario.trials.seed, 0);
            let measured = link
                .iter()
                .map(|q| q + noise * standard_normal(&mut rng))
                .collect();
            match kind {
                CommandKind::Naive => {
                    trace.naive_command = command.clone();
                    trace.naive_link = link.clone();
                    trace.naive_measured = measured;
                }
                CommandKind::Inverted => {
                    trace.inverted_command = command.clone();
                    trace.inverted_link = link.clone();
                    trace.inverted_measured = measured;
                }
            }
        }
        report.traces.push(trace);
    }
    Ok(report)
}

/// A virtual measurement: `command` (rad) sampled at `rate_hz` and zero-order held into `plant`
/// from rest at q = q_m = `command[0]`, the link angle sampled at the same instants with Gaussian
/// noise of standard deviation `noise_std` (rad) from a generator seeded with `seed`. Returns the
/// record (t_k = k/rate_hz, q_m, q), one row per command sample.
pub fn simulate_measurement(
    plant: &SecondOrder,
    command: &[f64],
    rate_hz: f64,
    noise_std: f64,
    seed: u64,
) -> Result<Record> {
    let rate = positive("sample rate (Hz)", rate_hz)?;
    let noise = non_negative("measurement noise σ (rad)", noise_std)?;
    let rest = command.first().copied().unwrap_or(0.0);
    let mut q = Vec::new();
    plant
        .discretise(1.0 / rate)?
        .simulate_into(rest, command, &mut q);
    q.truncate(command.len());
    let mut rng = StdRng::seed_from_u64(seed);
    q.iter_mut()
        .for_each(|v| *v += noise * standard_normal(&mut rng));
    let t = (0..command.len()).map(|k| k as f64 / rate).collect();
    Record::new(t, command.to_vec(), q)
}

/// The noise generator of one trial: a fixed function of (seed, trial), so that each trial's
/// noise is reproducible and the naive and inverted cases of a trial see the same noise.
fn trial_rng(seed: u64, trial: usize) -> StdRng {
    StdRng::seed_from_u64(seed ^ (trial as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// A standard normal sample by the Box–Muller transform.
pub(crate) fn standard_normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]: the logarithm stays finite
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    (sum / n.max(1) as f64).sqrt()
}

fn mean_and_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let std = if x.len() > 1 {
        (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    (mean, std)
}
