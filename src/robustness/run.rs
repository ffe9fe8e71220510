//! The analysis: the nominal runs, the trials in parallel, the percentiles, the envelopes and
//! the one-at-a-time sensitivity.

use super::uncertainty::noise_seed;
use super::{
    perturb, trial_rng, Case, CaseCommand, CommandOutcome, Draw, Envelope, Execution, LoopChecks,
    Percentiles, RobustnessError, RobustnessOutcome, SensitivityRow, Spread, TrialMetrics,
    Uncertainty,
};
use crate::sim::coupled::{self, CoupledDesign, CoupledLoop, CoupledSettings, PathSamples};
use crate::sim::{
    Command, Encoder, Gains, Hold, LoopCheck, MotorLoop, Run, Sampled, Sensor, Settings, Signal,
    SimError, Simulator, State, Status, Substeps,
};
use crate::Error;
use flextraj_dynamics::{Model, Workspace};
use rayon::prelude::*;

/// Control instants per point of the error envelope.
const ENVELOPE_STRIDE: usize = 40;

struct TrialResult {
    metrics: Vec<Option<TrialMetrics>>,
    envelope: Vec<Vec<f64>>,
    /// Per command: the loop's torque was saturated at some instant.
    saturated: Vec<bool>,
    /// The centralised design's loop linearised on the trial's plant.
    check: Option<LoopCheck>,
}

/// What runs the commands besides the plant: the motor loop's gains (loop and coupled
/// feedback, zero for the latter), the centralised design and its link reference.
struct Law {
    gains: Vec<Gains>,
    coupled: Option<(CoupledDesign, Sampled)>,
}

impl Case {
    fn settings(&self) -> Settings {
        Settings {
            base: self.base,
            motion_end: self.motion_end,
            settle: self.settle,
            substeps: Substeps::default(),
        }
    }

    /// The path the centralised design follows: the desired link angles and λ.
    fn path(&self) -> PathSamples<'_> {
        PathSamples {
            q: &self.desired,
            lambda: &self.lambda,
        }
    }

    /// Runs command `c` on `plant` under `law`, the sensor noise (loop, coupled feedback)
    /// seeded with `noise_seed`.
    fn simulate(
        &self,
        plant: &Model,
        law: &Law,
        c: &CaseCommand,
        noise_seed: u64,
    ) -> Result<Run, SimError> {
        let gains = &law.gains;
        let mut sim = Simulator::new(plant);
        let initial = State::at_rest(self.q0.clone(), c.q_m0.clone());
        let settings = self.settings();
        match self.execution {
            Execution::Position => sim.run(
                Command::MotorPosition(&c.q_m),
                &initial,
                &settings,
                &mut |_| {},
            ),
            Execution::Torque => sim.run(
                Command::MotorTorque(&c.feedforward),
                &initial,
                &settings,
                &mut |_| {},
            ),
            Execution::Loop(ls) => {
                let lp = MotorLoop {
                    reference: &c.reference,
                    feedforward: &c.feedforward,
                    gains,
                    encoder: Encoder {
                        seed: noise_seed,
                        ..ls.encoder
                    },
                    delay: ls.delay(),
                };
                sim.run(Command::MotorLoop(&lp), &initial, &settings, &mut |_| {})
            }
            Execution::CoupledFeedback(fs) => {
                let (design, link_reference) =
                    law.coupled.as_ref().expect("designed for this execution");
                let cl = CoupledLoop {
                    motor: MotorLoop {
                        reference: &c.reference,
                        feedforward: &c.feedforward,
                        gains,
                        encoder: Encoder::default(),
                        delay: design.delay,
                    },
                    link_reference,
                    link_sensor: Sensor {
                        seed: noise_seed,
                        ..fs.link_sensor
                    },
                    design,
                    lambda: &self.lambda,
                };
                sim.run(Command::Coupled(&cl), &initial, &settings, &mut |_| {})
            }
        }
    }

    /// The figures of a run, and the envelope samples.
    fn figures(
        &self,
        run: &Run,
        nominal_attitude: Option<&nalgebra::UnitQuaternion<f64>>,
    ) -> (TrialMetrics, Vec<f64>) {
        let rec = &run.record;
        let last = self.desired.ncols() - 1;
        let mut m = TrialMetrics::default();
        let n = rec.q.nrows();
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        let mut envelope = Vec::with_capacity(rec.len() / ENVELOPE_STRIDE + 1);
        for j in 0..rec.len() {
            let d = self.desired.column(j.min(last));
            let q = rec.q.column(j);
            let e = (q - d).abs().max();
            if rec.t[j] <= self.motion_end {
                m.tracking = m.tracking.max(e);
            } else {
                for i in 0..n {
                    lo[i] = lo[i].min(q[i]);
                    hi[i] = hi[i].max(q[i]);
                }
            }
            if j % ENVELOPE_STRIDE == 0 {
                envelope.push(e);
            }
        }
        m.residual = (0..n)
            .filter(|&i| hi[i] >= lo[i])
            .map(|i| 0.5 * (hi[i] - lo[i]))
            .fold(0.0, f64::max);
        m.peak_torque = run.peak_motor_torque.iter().cloned().fold(0.0, f64::max);
        m.peak_torque_ratio = run
            .peak_motor_torque
            .iter()
            .zip(self.model.motor_torque_limit())
            .map(|(t, l)| t / l)
            .fold(0.0, f64::max);
        if let (Some(g), Some(nominal)) = (rec.base_pose.last(), nominal_attitude) {
            m.base_drift = nominal.rotation_to(&g.attitude).angle();
        }
        (m, envelope)
    }
}

/// Seeded Monte Carlo of `case` over `uncertainty`, `trials` trials in parallel, then the
/// one-at-a-time sensitivity; `progress` is called once per finished run of the trials (from
/// any thread).
///
/// Errors: zero trials, a case without commands, an invalid perturbed model (naming the trial
/// and why), the simulator's input errors.
pub fn robustness(
    case: &Case,
    uncertainty: &Uncertainty,
    trials: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<RobustnessOutcome, Error> {
    Ok(analyse(case, uncertainty, trials, seed, progress, true)?)
}

/// [`robustness`] without the sensitivity table (left empty): the Monte Carlo alone.
pub fn monte_carlo(
    case: &Case,
    uncertainty: &Uncertainty,
    trials: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<RobustnessOutcome, Error> {
    Ok(analyse(case, uncertainty, trials, seed, progress, false)?)
}

fn analyse(
    case: &Case,
    uncertainty: &Uncertainty,
    trials: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
    with_sensitivity: bool,
) -> Result<RobustnessOutcome, RobustnessError> {
    let started = std::time::Instant::now();
    uncertainty.check()?;
    if trials == 0 {
        return Err(RobustnessError::Invalid {
            item: "trials".into(),
            value: "0".into(),
            expected: "≥ 1".into(),
        });
    }
    if case.commands.is_empty() {
        return Err(RobustnessError::Invalid {
            item: "commands".into(),
            value: "none".into(),
            expected: "at least one".into(),
        });
    }
    let n = case.model.dof();
    let period = case.commands[0].q_m.period();
    let law = Law {
        gains: match case.execution {
            Execution::Loop(ls) => ls.gains(&case.model)?,
            Execution::CoupledFeedback(_) => vec![
                Gains {
                    kp: 0.0,
                    kd: 0.0,
                    ki: 0.0
                };
                n
            ],
            Execution::Position | Execution::Torque => Vec::new(),
        },
        coupled: match case.execution {
            // designed once, on the planning model
            Execution::CoupledFeedback(fs) => {
                let settings = CoupledSettings {
                    tolerance: fs.tolerance(),
                    integral_time: Some(fs.integral_time()),
                    ..CoupledSettings::default()
                };
                let mut ws = Workspace::new(&case.model);
                let design = coupled::design(
                    &case.model,
                    &mut ws,
                    case.base,
                    &case.path(),
                    period,
                    &settings,
                )
                .map_err(|e| coupled::for_drive(e, "coupled-feedback"))?;
                let link = Sampled::new(
                    "link reference q_d(t_k)",
                    period,
                    case.desired.clone(),
                    Hold::Zoh,
                )?;
                Some((design, link))
            }
            _ => None,
        },
    };
    // the design's loop linearised on a plant
    let check = |plant: &Model| -> Result<Option<LoopCheck>, RobustnessError> {
        match &law.coupled {
            Some((design, _)) => {
                let mut ws = Workspace::new(plant);
                Ok(Some(coupled::check(
                    plant,
                    &mut ws,
                    case.base,
                    &case.path(),
                    period,
                    design,
                )?))
            }
            None => Ok(None),
        }
    };
    // the unperturbed plant: nominal figures and reference attitudes
    let mut nominal = Vec::new();
    let mut attitudes = Vec::new();
    for c in &case.commands {
        let run = case.simulate(&case.model, &law, c, noise_seed(seed, usize::MAX))?;
        let attitude = run.record.base_pose.last().map(|g| g.attitude);
        let (m, _) = case.figures(&run, attitude.as_ref());
        nominal.push(m);
        attitudes.push(attitude);
    }
    let one = |plant: &Model, noise: u64| -> Result<TrialResult, RobustnessError> {
        let mut metrics = Vec::new();
        let mut envelope = Vec::new();
        let mut saturated = Vec::new();
        for (c, attitude) in case.commands.iter().zip(&attitudes) {
            let run = case.simulate(plant, &law, c, noise)?;
            saturated.push(
                run.control
                    .as_ref()
                    .is_some_and(|l| l.saturated_time.iter().any(|&t| t > 0.0)),
            );
            if run.status == Status::Completed {
                let (m, e) = case.figures(&run, attitude.as_ref());
                metrics.push(Some(m));
                envelope.push(e);
            } else {
                metrics.push(None);
                envelope.push(Vec::new());
            }
        }
        Ok(TrialResult {
            metrics,
            envelope,
            saturated,
            check: None,
        })
    };
    let results: Vec<TrialResult> = (0..trials)
        .into_par_iter()
        .map(|k| {
            let draw = uncertainty.draw(&mut trial_rng(seed, k), n);
            let plant = perturb(&case.model, &draw).map_err(|e| RobustnessError::Model {
                trial: k.to_string(),
                message: e.to_string(),
            })?;
            let r = one(&plant, noise_seed(seed, k)).and_then(|mut r| {
                r.check = check(&plant)?;
                Ok(r)
            });
            progress();
            r
        })
        .collect::<Result<_, _>>()?;
    let loop_check = match &law.coupled {
        Some((design, _)) => {
            let checks: Vec<LoopCheck> = results.iter().filter_map(|r| r.check).collect();
            Some(LoopChecks {
                tolerance: design.tolerance,
                integral_time: design.integral_time,
                nominal: design.check,
                worst: checks
                    .iter()
                    .copied()
                    .reduce(|a, b| a.worst(b))
                    .unwrap_or(design.check),
                unstable: checks.iter().filter(|c| !c.stable()).count(),
                without_margin: checks
                    .iter()
                    .filter(|c| c.stable() && !c.with_margin())
                    .count(),
            })
        }
        None => None,
    };

    let commands = case
        .commands
        .iter()
        .enumerate()
        .map(|(ci, c)| {
            let got: Vec<TrialMetrics> = results.iter().filter_map(|r| r.metrics[ci]).collect();
            let pick = |f: fn(&TrialMetrics) -> f64| {
                Percentiles::of(&got.iter().map(f).collect::<Vec<_>>())
            };
            CommandOutcome {
                name: c.name.clone(),
                nominal: nominal[ci],
                tracking: pick(|m| m.tracking),
                residual: pick(|m| m.residual),
                peak_torque: pick(|m| m.peak_torque),
                peak_torque_ratio: pick(|m| m.peak_torque_ratio),
                base_drift: pick(|m| m.base_drift),
                diverged: trials - got.len(),
                saturated: results.iter().filter(|r| r.saturated[ci]).count(),
            }
        })
        .collect();

    // error envelopes
    let len = results
        .iter()
        .flat_map(|r| r.envelope.iter().map(Vec::len))
        .max()
        .unwrap_or(0);
    let period = case.commands[0].q_m.period();
    let mut envelope = Envelope {
        t: (0..len)
            .map(|k| (k * ENVELOPE_STRIDE) as f64 * period)
            .collect(),
        bands: Vec::new(),
    };
    for ci in 0..case.commands.len() {
        let (mut p50, mut p95) = (Vec::with_capacity(len), Vec::with_capacity(len));
        for k in 0..len {
            let column: Vec<f64> = results
                .iter()
                .filter_map(|r| r.envelope[ci].get(k).copied())
                .collect();
            let p = Percentiles::of(&column);
            p50.push(p.p50);
            p95.push(p.p95);
        }
        envelope.bands.push((p50, p95));
    }

    // one at a time
    let rows: Vec<(Spread, f64)> = uncertainty
        .parameters
        .iter()
        .filter(|s| with_sensitivity && (s.spread > 0.0 || s.bias != 0.0))
        .flat_map(|s| {
            let spread = if s.spread > 0.0 { s.spread } else { 0.0 };
            [(*s, s.bias - spread), (*s, s.bias + spread)]
        })
        .collect();
    let runs: Vec<Vec<TrialMetrics>> = rows
        .par_iter()
        .map(|(s, delta)| {
            let draw = Draw {
                values: vec![(s.parameter, vec![*delta; s.parameter.width(n)])],
            };
            let plant = perturb(&case.model, &draw).map_err(|e| RobustnessError::Model {
                trial: format!("sensitivity of {}", s.parameter.name()),
                message: e.to_string(),
            })?;
            let r = one(&plant, noise_seed(seed, usize::MAX))?;
            Ok(r.metrics
                .into_iter()
                .map(|m| m.unwrap_or(DIVERGED))
                .collect())
        })
        .collect::<Result<_, RobustnessError>>()?;
    let mut sensitivity: Vec<SensitivityRow> = rows
        .chunks(2)
        .zip(runs.chunks(2))
        .map(|(r, m)| SensitivityRow {
            parameter: r[0].0.parameter,
            delta: [r[0].1, r[1].1],
            metrics: (0..case.commands.len())
                .map(|ci| [m[0][ci], m[1][ci]])
                .collect(),
        })
        .collect();
    let worst = |row: &SensitivityRow| row.metrics[0][0].tracking.max(row.metrics[0][1].tracking);
    sensitivity.sort_by(|a, b| worst(b).total_cmp(&worst(a)));

    Ok(RobustnessOutcome {
        trials,
        seed,
        base: case.base,
        execution: case.execution,
        uncertainty: uncertainty.clone(),
        commands,
        sensitivity,
        per_trial: results
            .into_iter()
            .map(|r| {
                r.metrics
                    .into_iter()
                    .map(|m| m.unwrap_or(DIVERGED))
                    .collect()
            })
            .collect(),
        envelope,
        loop_check,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// The figures of a run that diverged: none (NaN), so that `trials.csv` and the sensitivity
/// table show the failure instead of a perfect zero, and the histograms leave it out.
const DIVERGED: TrialMetrics = TrialMetrics {
    tracking: f64::NAN,
    residual: f64::NAN,
    peak_torque: f64::NAN,
    peak_torque_ratio: f64::NAN,
    base_drift: f64::NAN,
};
