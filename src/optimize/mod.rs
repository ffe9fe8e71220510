//! The minimum-time choice of the time-law limits η (paper section 4, eq. 19):
//!
//! ```text
//! minimise T_f(η)  over η = [v, a, j, s] > 0
//! subject to |τ_m,i(t)| ≤ τ_max,i,  |q̇_i(t)| ≤ q̇_max,i,  |f_b,c(t)| ≤ f_max,c   for all t ∈ [0, T_f]
//! ```
//!
//! in continuous time, along a fixed path, for the base mode of the [`Feedforward`] (f_b for a
//! controlled base only).
//!
//! # Method
//!
//! The paper hands eq. 19 to an SQP solver on η. flextraj instead removes one dimension
//! exactly, describes the remaining three so that no direction is flat, and searches them
//! without derivatives:
//!
//! 1. **Scale out the speed** ([`scaling`]). η scaled by (c, c², c³, c⁴) runs the same motion c
//!    times faster: T_f(η_c) = T_f(η)/c, and each constrained quantity is a polynomial in c. So
//!    along any shape the best η is the one at the largest feasible c, found by a bracketed
//!    secant search on ln c (about four evaluations from a warm start), and the problem becomes
//!    the minimisation of F(x) = T_f(x)/c*(x) over the three shape coordinates x. Every
//!    candidate is feasible by construction: no penalty, no constraint tolerance, no
//!    infeasible iterate.
//! 2. **Shape coordinates without plateaus** ([`shape`]). A recursive profile is fixed by its
//!    four phase durations; the fractions of T_f spent in snap phases, jerk holds,
//!    acceleration holds and cruise describe each profile exactly once. In η itself every
//!    limit above the peak it produces is a plateau of F (the limit does nothing), and the
//!    optimum of the case study sits in a narrow valley at the edge of such plateaus: a
//!    multi-start Nelder–Mead on log ratios of η ended on the v-unreached plateau (T_f
//!    11.432 s) from all 12 starts, where the phase fractions reach 11.327 s from every start.
//! 3. **Estimate the peaks fast** ([`surrogate`]): a per-segment grid of the profile with a
//!    parabolic refinement of each channel's maximum, 0.17 ms per candidate against 1.1 ms for
//!    the exact [`crate::plan::peaks`], within 10⁻⁴ of it (measured on 200 random profiles).
//! 4. **Search the shapes** ([`search`]): Halton points of the domain are screened, and
//!    Nelder–Mead runs from the scenario's η₀ and from the best screened shapes, each
//!    restarted once from its result.
//! 5. **Verify** ([`verify`]): the best shape is scaled again with the exact continuous-time
//!    peaks (to a worst ratio in [1 − 10⁻⁴, 1 − 10⁻⁵]), then its plan is sampled and checked
//!    with the paper's discrete motor model (and scaled down further if that were worse).
//!
//! Why not SQP on η. The constraint is a maximum over time of many channels, so it has kinks
//! where the binding instant or channel changes, and F has the plateaus above. Measured on the
//! three cases of section 6.1 (SLSQP of the `slsqp` crate on ln η, the exact peaks as one
//! constraint r(η) − 1 ≤ 0, forward differences, from η₀ and two other starts): from η₀ it
//! ends at 11.432 s, 13.034 s and 14.954 s (0.9 %, 0.06 % and 0.07 % above the optimum), from
//! another start it stalls at 14.48 s in case 1, using 50–650 exact peak searches
//! (0.07–1.3 s) per start. This search returns 11.327 s, 13.027 s and 14.943 s from η₀ in
//! 0.1–0.4 s, with about 1 000–3 000 fast estimates and four exact searches.
//!
//! # Shortest snap phase
//!
//! The unbounded optimum has snap phases of about 70 µs, far shorter than a control period.
//! [`Settings::min_snap_periods`] = k bounds them from below: along a shape the snap phases
//! last t_s / c at scale c, so the bound is the cap c ≤ t_s · rate / k on the scale (a slower
//! motion of the same shape stays feasible). Case 1 at 400 Hz: 11.327 s unbounded, 11.330 s
//! with k = 1 (2.5 ms phases), 11.337 s with k = 4 (10 ms).
//!
//! # Beyond the four numbers of η
//!
//! [`free`] optimises a free-form time law (piecewise-constant snap on M intervals) from the
//! bounded-snap optimum: 9.35 s, 11.96 s and 11.24 s for the three cases of section 6.1, 17 %,
//! 8 % and 25 % shorter than the bounded-snap optima.
//!
//! # Infeasible problems
//!
//! As c → 0 every rate-dependent term vanishes and only the static terms remain: the gravity
//! torque G(λ)/N and the static base wrench ([`verify::rest_worst`]). A q̇ limit is always met
//! for a slow enough motion (q̇ ∝ c). If the static terms already break a limit, no time law
//! is feasible and [`optimize`] returns [`OptimizeError::Infeasible`] naming the channel.

pub mod constraints;
pub mod free;
pub mod scaling;
pub mod search;
pub mod shape;
pub mod surrogate;
pub mod verify;

use crate::feedforward::Feedforward;
use crate::plan::{PeakScratch, Peaks, Plan};
use crate::scenario::BaseMode;
use constraints::{Constraints, Worst};
use flextraj_profile::{Kind, Limits, Profile, ProfileError};
use scaling::{largest_scale, scaled, ScaleOutcome, ScaleSettings};
use search::{halton, nelder_mead, SimplexSettings};
use shape::{Shape, Space};
use surrogate::{GridDensity, GridPeaks};
use verify::SampledWorst;

/// Errors of the optimiser: invalid input, or a problem with no feasible time law.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// A limit is not > 0 or has the wrong length.
    #[error("{item}: value {value}, expected {expected}")]
    Limit {
        /// Which limit.
        item: String,
        /// Its value (or the number of values given).
        value: f64,
        /// What was expected.
        expected: String,
    },
    /// No limit applies: nothing bounds the speed of the motion.
    #[error(
        "no limit applies to a {mode} base: set limits.motor_torque, limits.joint_speed or (for a \
         controlled base) limits.base_torque / limits.base_force — without one the motion can be \
         made arbitrarily fast"
    )]
    NothingToOptimise {
        /// The base mode.
        mode: BaseMode,
    },
    /// The constraints and the feedforward do not describe the same channels.
    #[error(
        "the constraints have {constraints} channels but the feedforward produces {feedforward}"
    )]
    Mismatch {
        /// Channels of the constraints.
        constraints: usize,
        /// Channels of the feedforward.
        feedforward: usize,
    },
    /// A size from input above its documented limit ([`crate::limits`]).
    #[error(transparent)]
    Size(#[from] crate::limits::LimitError),
    /// A setting is out of range.
    #[error("optimiser setting {name} = {value}: expected {expected}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A drive has link damping b_l > 0 (the motor torque is then not algebraic in the time law).
    #[error("joint {joint}: link damping b_l = {value} N·m·s/rad, the optimiser expects b_l = 0")]
    LinkDamping {
        /// The joint index.
        joint: usize,
        /// Its b_l.
        value: f64,
    },
    /// No time law satisfies the limits: a static term already exceeds one.
    #[error(
        "infeasible: even at rest the {quantity} of '{name}' is {value:.6} at λ = {lambda:.4}, \
         above its limit {limit} ({percent:.1} %); no time law can satisfy it"
    )]
    Infeasible {
        /// The quantity (`motor_torque`, `base_force`, …).
        quantity: &'static str,
        /// The joint or wrench component.
        name: String,
        /// Its static value (absolute), in the quantity's unit.
        value: f64,
        /// Its limit.
        limit: f64,
        /// value / limit, percent.
        percent: f64,
        /// Where on the path.
        lambda: f64,
    },
    /// The search found no feasible scale on any shape although the static terms are within
    /// the limits (the required motion is slower than the scale search reaches).
    #[error(
        "no feasible time law found: the static terms use {percent:.3} % of the tightest limit \
         ({quantity} of '{name}'), so only extremely slow motions could be feasible"
    )]
    NotFound {
        /// The quantity of the tightest channel at rest.
        quantity: &'static str,
        /// Its joint or component.
        name: String,
        /// Its static ratio, percent.
        percent: f64,
    },
    /// The free-form law's intervals would be shorter than one control period even at the
    /// speed of the bounded-snap optimum it starts from.
    #[error(
        "{intervals} snap intervals over T_f = {duration:.4} s (the bounded-snap optimum) last \
         {interval:.6} s each, shorter than one control period ({period:.6} s at the control \
         rate): expected at most {max} intervals"
    )]
    IntervalTooShort {
        /// Number of intervals M asked for.
        intervals: usize,
        /// T_f of the warm start, s.
        duration: f64,
        /// T_f / M, s.
        interval: f64,
        /// 1 / rate, s.
        period: f64,
        /// The largest M with T_f / M ≥ 1 / rate.
        max: usize,
    },
    /// The initial guess or a profile could not be built.
    #[error("time law: {0}")]
    Profile(#[from] ProfileError),
    /// The discrete motor model rejected the drives or the rate.
    #[error("discrete motor model: {0}")]
    Motor(#[from] crate::motor::MotorError),
    /// A candidate's plan could not be sampled (too few or too many samples, a value not finite).
    #[error(transparent)]
    Plan(#[from] crate::plan::PlanError),
}

/// Settings of [`optimize`]; `Settings::default()` is what `flextraj optimize` uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Profile family.
    pub kind: Kind,
    /// Control rate for the sampled check, Hz.
    pub rate: f64,
    /// Halton points screened to choose the starts.
    pub screened: usize,
    /// Nelder–Mead runs besides the one from η₀: from the best screened shapes.
    pub starts: usize,
    /// Offset into the Halton sequence (a different seed screens different points).
    pub seed: u64,
    /// Most candidate evaluations per Nelder–Mead run.
    pub max_evaluations: usize,
    /// Grid density of the fast estimate.
    pub density: GridDensity,
    /// The exact worst ratio the result aims at: in [target (1 − 10⁻⁴), target].
    pub target: f64,
    /// Shortest snap phase of the result, in control periods (0: no bound). Along a shape the
    /// snap phases last t_s / c at scale c, so the bound caps the scale at c ≤ t_s · rate / k.
    pub min_snap_periods: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            kind: Kind::Recursive,
            rate: 400.0,
            screened: 24,
            starts: 1,
            seed: 0,
            max_evaluations: 400,
            density: GridDensity::default(),
            target: 1.0 - 1e-5,
            min_snap_periods: 0.0,
        }
    }
}

impl Settings {
    /// Checks every setting; the error names the first one out of range.
    pub fn validate(&self) -> Result<(), OptimizeError> {
        let bad = |name, value: f64, expected| {
            Err(OptimizeError::Setting {
                name,
                value,
                expected,
            })
        };
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return bad("rate", self.rate, "a finite rate > 0 Hz");
        }
        if self.kind == Kind::Free {
            return Err(OptimizeError::Profile(ProfileError::FreeFromLimits));
        }
        if self.max_evaluations < 8 {
            return bad("max_evaluations", self.max_evaluations as f64, "at least 8");
        }
        if self.density.base < 2 {
            return bad("density.base", self.density.base as f64, "at least 2");
        }
        if !(self.density.per_lambda.is_finite() && self.density.per_lambda >= 0.0) {
            return bad(
                "density.per_lambda",
                self.density.per_lambda,
                "a finite value ≥ 0",
            );
        }
        if !(self.target > 0.5 && self.target <= 1.0) {
            return bad("target", self.target, "a ratio in (0.5, 1]");
        }
        crate::limits::min_snap_periods(self.min_snap_periods, "min_snap_periods")?;
        Ok(())
    }
}

/// What the optimiser is doing, for a progress display.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stage {
    /// Screening shapes for the starts.
    Screening,
    /// Nelder–Mead run `run` of `runs`.
    Search {
        /// This run, from 1.
        run: usize,
        /// Number of runs.
        runs: usize,
    },
    /// Exact verification of the best shape.
    Verification,
}

/// A progress report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The stage.
    pub stage: Stage,
    /// Candidate evaluations so far (fast estimate).
    pub evaluations: usize,
    /// The most candidate evaluations the search may use in all.
    pub budget: usize,
    /// The shortest feasible T_f found so far, s (∞ before the first).
    pub best_duration: f64,
}

/// How the optimisation ended (a numerical outcome, not an error).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every Nelder–Mead run met its tolerances; the result is verified.
    Converged,
    /// Some run used its whole budget; the result is the best found and is verified.
    BudgetExhausted,
}

/// Counts of constraint evaluations (one evaluation: every channel along one whole profile).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Evaluations {
    /// Fast estimates ([`surrogate`]).
    pub estimated: usize,
    /// Exact continuous-time peaks ([`crate::plan::peaks`]).
    pub exact: usize,
    /// Sampled discrete-motor checks.
    pub sampled: usize,
}

/// One Nelder–Mead run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Run {
    /// Start shape.
    pub start: Shape,
    /// Best shape found.
    pub shape: Shape,
    /// Its T_f (fast estimate), s.
    pub duration: f64,
    /// Iterations.
    pub iterations: usize,
    /// Whether it met its tolerances.
    pub converged: bool,
}

/// The initial guess η₀ as it stands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Initial {
    /// η₀.
    pub eta: Limits,
    /// The profile kind it was judged with: the optimiser's, or the recursive one where the
    /// minimum-time profile of η₀ does not exist (its velocity limit would act).
    pub kind: Kind,
    /// T_f(η₀), s.
    pub duration: f64,
    /// Its exact worst ratio (> 1: η₀ breaks a limit).
    pub worst: Worst,
}

/// The result of [`optimize`].
#[derive(Clone, Debug)]
pub struct Solution {
    /// The optimal η = [v, a, j, s] (units of λ: 1/s, 1/s², 1/s³, 1/s⁴).
    pub eta: Limits,
    /// Its shape.
    pub shape: Shape,
    /// Its profile.
    pub profile: Profile,
    /// Its plan sampled at the control rate ([`crate::plan::sample`]).
    pub plan: Plan,
    /// T_f, s.
    pub duration: f64,
    /// Exact continuous-time peaks of the result.
    pub peaks: Peaks,
    /// Exact worst ratio (≤ 1).
    pub worst: Worst,
    /// Worst discrete motor torque at the samples (≤ 1).
    pub sampled: SampledWorst,
    /// The initial guess.
    pub initial: Initial,
    /// (T_f(η₀) − T_f) / T_f(η₀), percent.
    pub gain_percent: f64,
    /// How it ended.
    pub status: Status,
    /// Nelder–Mead iterations, all runs.
    pub iterations: usize,
    /// Constraint evaluations.
    pub evaluations: Evaluations,
    /// The runs, η₀'s first.
    pub runs: Vec<Run>,
    /// Scale searches in which r(c) was seen to decrease with c (handled by bracketing).
    pub non_monotone: usize,
}

/// The optimisation problem: a path's feedforward, its constraints, and an initial guess η₀.
pub struct Problem<'a> {
    /// The feedforward of the path, fitted once ([`Feedforward::new`]).
    pub feedforward: &'a Feedforward,
    /// The limits.
    pub constraints: &'a Constraints,
    /// The initial guess η₀ (the scenario's η).
    pub initial: Limits,
}

impl Problem<'_> {
    /// What both optimisers need of the problem: channels that match the feedforward, and no
    /// drive with b_l > 0 (its motor follows a filter whose state lives on the sample grid, so
    /// the motor torque is not a function of the time law at one instant).
    fn check(&self) -> Result<(), OptimizeError> {
        self.constraints.check_feedforward(self.feedforward)?;
        match self
            .feedforward
            .drives()
            .iter()
            .enumerate()
            .find(|(_, d)| d.link_damping != 0.0)
        {
            Some((joint, d)) => Err(OptimizeError::LinkDamping {
                joint,
                value: d.link_damping,
            }),
            None => Ok(()),
        }
    }
}

/// The objective F(y) of the module doc on the fast estimate, with its warm starts.
struct Objective<'a> {
    ff: &'a Feedforward,
    constraints: &'a Constraints,
    kind: Kind,
    grid: GridPeaks,
    scale: ScaleSettings,
    /// T_f of the last feasible candidate, s: the warm start of the next scale search.
    last_duration: f64,
    /// d ln r / d ln c measured by the last scale search: the first step of the next.
    slope: f64,
    /// Best candidate: (T_f, shape, scale).
    best: (f64, Shape, f64),
    /// Shortest snap phase allowed, s (0: none).
    min_snap: f64,
    evaluations: usize,
    non_monotone: usize,
}

impl Objective<'_> {
    /// T_f at the shape's largest feasible scale (∞ if none), and that scale.
    fn value(&mut self, shape: Shape) -> (f64, f64) {
        let base = shape.eta();
        let Ok(base_duration) = duration(self.kind, base) else {
            return (f64::INFINITY, 0.0);
        };
        let c0 = base_duration / self.last_duration;
        let (ff, constraints, kind) = (self.ff, self.constraints, self.kind);
        let grid = &mut self.grid;
        let r = largest_scale(c0, self.slope, &self.scale, |c| {
            match Profile::new(kind, scaled(base, c), 1.0) {
                Ok(p) => grid.worst(ff, constraints, &p).ratio,
                Err(_) => f64::INFINITY,
            }
        });
        self.evaluations += r.evaluations;
        self.non_monotone += usize::from(r.non_monotone);
        if r.outcome == ScaleOutcome::Infeasible || r.c <= 0.0 {
            return (f64::INFINITY, 0.0);
        }
        // A slower motion of the same shape stays feasible (r grows with c, module doc of
        // `scaling`): the snap-phase bound only lowers the scale.
        let c = r.c.min(snap_cap(kind, base, self.min_snap));
        let t = base_duration / c;
        self.last_duration = t;
        if r.slope.is_finite() && r.slope > 0.5 {
            self.slope = r.slope;
        }
        if t < self.best.0 {
            self.best = (t, shape, c);
        }
        (t, c)
    }
}

/// The largest scale c at which the shortest snap phase of the profile of `base` lasts at least
/// `min_snap` s (∞ when `min_snap` is 0 or the profile has no snap phase).
pub fn snap_cap(kind: Kind, base: Limits, min_snap: f64) -> f64 {
    if min_snap <= 0.0 {
        return f64::INFINITY;
    }
    let Ok(profile) = Profile::new(kind, base, 1.0) else {
        return f64::INFINITY;
    };
    shortest_snap_phase(&profile) / min_snap
}

/// The shortest phase of nonzero snap and positive duration of `profile`, s (∞ if none).
pub fn shortest_snap_phase(profile: &Profile) -> f64 {
    profile
        .segments()
        .iter()
        .filter(|s| s.snap != 0.0 && s.duration > 0.0)
        .map(|s| s.duration)
        .fold(f64::INFINITY, f64::min)
}

/// T_f of η for D = 1, s.
fn duration(kind: Kind, eta: Limits) -> Result<f64, ProfileError> {
    match kind {
        Kind::Recursive => flextraj_profile::duration(eta, 1.0),
        Kind::Optimal => Profile::optimal(eta, 1.0).map(|p| p.duration()),
        Kind::Free => Err(ProfileError::FreeFromLimits),
    }
}

/// Solves eq. 19 for `problem` (module doc). `progress` is called after every candidate batch.
///
/// Errors: invalid settings, a drive with b_l > 0, channels that do not match, an invalid η₀,
/// or an infeasible problem ([`OptimizeError::Infeasible`]).
pub fn optimize(
    problem: &Problem,
    settings: &Settings,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Solution, OptimizeError> {
    settings.validate()?;
    problem.check()?;
    let (ff, constraints) = (problem.feedforward, problem.constraints);
    problem.initial.validate()?;
    // The minimum-time profile does not exist where the velocity limit would act: the initial
    // guess is then judged as a recursive profile, and the search starts without a v limit.
    let (initial_profile, initial_kind) = match Profile::new(settings.kind, problem.initial, 1.0) {
        Ok(p) => (p, settings.kind),
        Err(ProfileError::OptimalNotFinite { .. }) => {
            (Profile::recursive(problem.initial, 1.0)?, Kind::Recursive)
        }
        Err(e) => return Err(e.into()),
    };

    // The static floor.
    let (rest, lambda) = verify::rest_worst(ff, constraints);
    if rest.ratio >= 1.0 {
        return Err(infeasible(constraints, rest, lambda));
    }

    let mut ps = PeakScratch::new(ff);
    let mut evaluations = Evaluations::default();
    let (_, initial_worst) = verify::exact_worst(ff, constraints, &initial_profile, &mut ps);
    evaluations.exact += 1;
    let initial = Initial {
        eta: problem.initial,
        kind: initial_kind,
        duration: initial_profile.duration(),
        worst: initial_worst,
    };

    let space = Space::for_kind(settings.kind);
    let mut start = Shape::of(space, problem.initial, &initial_profile);
    if initial_kind != settings.kind {
        start.x[2] = shape::LIMITS_UPPER[2];
    }
    let mut objective = Objective {
        ff,
        constraints,
        kind: settings.kind,
        grid: GridPeaks::new(ff, constraints, settings.density),
        scale: ScaleSettings {
            target: 1.0,
            tolerance: 1e-5,
            ..ScaleSettings::default()
        },
        last_duration: initial.duration / initial_worst.ratio.max(1e-300).powf(1.0 / 2.7),
        slope: 2.7,
        best: (f64::INFINITY, start, 0.0),
        min_snap: settings.min_snap_periods / settings.rate,
        evaluations: 0,
        non_monotone: 0,
    };
    let runs_total = 1 + settings.starts;
    let budget = settings.screened * 4 + runs_total * 2 * settings.max_evaluations;
    let report = |objective: &Objective, stage, progress: &mut dyn FnMut(&Progress)| {
        progress(&Progress {
            stage,
            evaluations: objective.evaluations,
            budget,
            best_duration: objective.best.0,
        })
    };

    // Screening.
    let mut screened: Vec<([f64; 3], f64)> = Vec::with_capacity(settings.screened);
    for i in 0..settings.screened {
        let x = space.from_unit(halton(settings.seed + i as u64 + 1));
        let (t, _) = objective.value(Shape { space, x });
        screened.push((x, t));
        report(&objective, Stage::Screening, progress);
    }
    screened.sort_by(|a, b| a.1.total_cmp(&b.1));
    let steps = match space {
        Space::Phases => [1.0, 0.2, 0.2],
        Space::Limits => [0.8; 3],
    };
    // Distinct starts: more than one initial step apart in some coordinate.
    let distinct = |a: &[f64; 3], b: &[f64; 3]| (0..3).any(|k| (a[k] - b[k]).abs() > steps[k]);
    let mut starts = vec![start.x];
    for (x, t) in &screened {
        if starts.len() >= runs_total || !t.is_finite() {
            break;
        }
        if starts.iter().all(|s| distinct(s, x)) {
            starts.push(*x);
        }
    }

    // Search.
    let simplex = SimplexSettings {
        step: steps,
        f_tolerance: 1e-5,
        x_tolerance: 1e-3,
        max_evaluations: settings.max_evaluations,
    };
    let mut runs = Vec::with_capacity(starts.len());
    let mut iterations = 0;
    let runs_count = starts.len();
    for (k, x0) in starts.iter().enumerate() {
        let stage = Stage::Search {
            run: k + 1,
            runs: runs_count,
        };
        let mut total_iterations = 0;
        let mut x = *x0;
        let mut converged = true;
        let mut f = f64::INFINITY;
        // The run, then one restart from its result with a smaller simplex.
        for scale in [1.0, 0.25] {
            let r = nelder_mead(
                x,
                |x| space.project(x),
                &SimplexSettings {
                    step: steps.map(|h| scale * h),
                    ..simplex
                },
                |x| objective.value(Shape { space, x: *x }).0,
            );
            report(&objective, stage, progress);
            total_iterations += r.iterations;
            converged &= r.converged;
            if r.f <= f {
                (x, f) = (r.x, r.f);
            }
        }
        iterations += total_iterations;
        runs.push(Run {
            start: Shape { space, x: *x0 },
            shape: Shape { space, x },
            duration: f,
            iterations: total_iterations,
            converged,
        });
    }
    evaluations.estimated = objective.evaluations;
    let (best_duration, shape, c_estimate) = objective.best;
    if !best_duration.is_finite() {
        return Err(not_found(constraints, rest));
    }
    report(&objective, Stage::Verification, progress);

    // Verification with the exact peaks, then the discrete motor model at the samples.
    let base = shape.eta();
    let mut target = settings.target;
    let mut exact_scale = |target: f64, c0: f64, evaluations: &mut Evaluations| {
        let s = ScaleSettings {
            target,
            tolerance: 1e-4,
            ..ScaleSettings::default()
        };
        let r = largest_scale(c0, 2.7, &s, |c| {
            match Profile::new(settings.kind, scaled(base, c), 1.0) {
                Ok(p) => verify::exact_worst(ff, constraints, &p, &mut ps).1.ratio,
                Err(_) => f64::INFINITY,
            }
        });
        evaluations.exact += r.evaluations;
        r
    };
    let cap = snap_cap(
        settings.kind,
        base,
        settings.min_snap_periods / settings.rate,
    );
    let mut c = exact_scale(target, c_estimate, &mut evaluations).c.min(cap);
    let (plan, sampled, profile) = loop {
        if c <= 0.0 {
            return Err(not_found(constraints, rest));
        }
        let profile = Profile::new(settings.kind, scaled(base, c), 1.0)?;
        let (plan, sampled) = verify::sampled_worst(ff, constraints, &profile, settings.rate)?;
        evaluations.sampled += 1;
        if sampled.ratio <= 1.0 || target < 0.5 {
            break (plan, sampled, profile);
        }
        target /= sampled.ratio * (1.0 + 1e-6);
        c = exact_scale(target, c, &mut evaluations).c.min(cap);
    };
    let eta = scaled(base, c);
    let (peaks, worst) = verify::exact_worst(ff, constraints, &profile, &mut ps);
    evaluations.exact += 1;
    let duration = profile.duration();
    let status = if runs.iter().all(|r| r.converged) {
        Status::Converged
    } else {
        Status::BudgetExhausted
    };
    Ok(Solution {
        eta,
        shape,
        profile,
        plan,
        duration,
        peaks,
        worst,
        sampled,
        initial,
        gain_percent: 100.0 * (initial.duration - duration) / initial.duration,
        status,
        iterations,
        evaluations,
        runs,
        non_monotone: objective.non_monotone,
    })
}

fn not_found(constraints: &Constraints, rest: Worst) -> OptimizeError {
    let ch = &constraints.channels()[rest.channel];
    OptimizeError::NotFound {
        quantity: ch.quantity.key(),
        name: ch.name.clone(),
        percent: 100.0 * rest.ratio,
    }
}

fn infeasible(constraints: &Constraints, rest: Worst, lambda: f64) -> OptimizeError {
    let ch = &constraints.channels()[rest.channel];
    OptimizeError::Infeasible {
        quantity: ch.quantity.key(),
        name: ch.name.clone(),
        value: rest.ratio * ch.limit,
        limit: ch.limit,
        percent: 100.0 * rest.ratio,
        lambda,
    }
}
