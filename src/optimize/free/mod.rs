//! The minimum-time free-form time law: λ(t) driven by a piecewise-constant snap on M equal
//! intervals ([`flextraj_profile::free`]), as short as every limit of [`Constraints`] allows.
//!
//! # Transcription
//!
//! In normalised time u = t/T ∈ [0, 1] with M intervals of h = 1/M, the variables are the node
//! states z_k = [λ, λ', λ'', λ'''] at u_k (derivatives in u), the snaps w_k and p = 1/T. The chain
//! of integrators is exact and linear, z_{k+1} = Φ(h) z_k + Γ(h) w_k, and rest to rest is
//! z_0 = 0, z_M = [1, 0, 0, 0]: the whole shape is a polyhedron. Only the limits are nonlinear:
//! the physical time-law jet is [λ, p λ', p² λ'', p³ λ''', p⁴ w], and every constrained
//! quantity y (τ_m, q̇, f_b) is a smooth function of that jet ([`Feedforward::eval`]). They are
//! imposed at three check points per interval: both sides of every node (the snap jumps there,
//! and τ_m with it through I_m q̈_m) and the midpoint.
//!
//! # Method: sequential linear programming with an exact merit
//!
//! The one property that makes the problem easy is the time-scaling law of [`super::scaling`]:
//! for a fixed shape (z, w), changing p runs the same motion faster or slower, so the largest
//! feasible p of a shape, p*(z, w), is a one-dimensional root search ([`largest_scale`]) on the
//! check points. p* is the merit: every iterate is feasible by construction, and a step is
//! accepted only when it raises p*.
//!
//! Each iteration linearises every near-active channel at every check point (gradients of y in
//! the physical jet by differences of [`Feedforward::eval`], chained to (z, w, p)), and solves
//! the linear programme "maximise p subject to the linearised limits, the exact dynamics and a
//! box trust region on the snaps and on p" with Clarabel (an interior-point conic solver, pure
//! Rust). The shape of its solution is integrated again exactly, its terminal state projected
//! back onto rest at λ = 1 (a 4 × 4 least-norm correction of the snaps), and its p* found. The
//! trust region grows after a step that achieves most of its predicted gain and shrinks after
//! a rejected one; the iteration stops when the gain per step falls below a relative tolerance
//! or the trust region below its floor.
//!
//! The warm start is the bounded-snap optimum projected on the grid: its jerk at the nodes,
//! differenced into the average snap of each interval, so that the jerk at every node is exact
//! and the 70 µs snap phases, which no interval of ≥ 1 control period can represent, become
//! ramps of one interval. Its p* is then found before the first linearisation. The iteration
//! runs first on a grid four times coarser (M/4 intervals, the warm start projected on it), and
//! its optimum, which is the same law on the fine grid (each snap repeated four times), starts
//! the iteration on the M intervals.
//!
//! # Measured (the three cases of section 6.1, M = 300, 400 Hz)
//!
//! | case | bounded-snap optimum | projected warm start | free-form result | independent NLP |
//! |---|---|---|---|---|
//! | 1: free base, τ_m | 11.327 s | 11.364 s | 9.3475 s | 9.35 s |
//! | 2: + \|q̇\| ≤ 0.1 rad/s | 13.027 s | 13.164 s | 11.9587 s | 11.96 s |
//! | 3: controlled base, τ_m, f_b | 14.943 s | 14.953 s | 11.2420 s | 11.24 s |
//!
//! The exact re-scaling after the iteration costs 0.003 % (case 1: 9.3472 s on the check points,
//! 9.3475 s with the exact peaks): three check points per interval leave little between them.
//! Variants measured on the way, as CPU time of the free-form stage per case (the machine
//! shared with other builds, so wall times were 2–3 times longer):
//!
//! - fine grid only, first trust radius 0.3 of the largest snap: 18 / 13 / 16 programmes,
//!   0.67 / 0.71 / 0.60 s (several first steps rejected);
//! - fine grid only, first radius 0.1: 15 / 9 / 17 programmes, 0.56 / 0.47 / 0.61 s;
//! - coarse stage on M/4 first, stop when the programme predicts no gain, LP duality gap 10⁻⁵
//!   (this module): 16 / 16 / 18 programmes of which 8 / 8 / 8 on the fine grid,
//!   0.35 / 0.48 / 0.36 s, the same durations to 10⁻⁵;
//! - a first fine-grid radius of 0.3 after the coarse stage rejected steps again (0.44 / 0.69 /
//!   0.34 s); keeping only the channels above half their limit in the programme (instead of
//!   all) changed nothing measurable, as most check points are near a limit at the optimum.
//!
//! Most of the time is in the linear programmes (about 1 500 variables and 2 500–5 000 rows,
//! 10–20 interior-point iterations each); the check-point sweeps (≈ 100 per case, 900 points
//! each) and the linearisations (9 evaluations per check point) take the rest.
//!
//! # Verification
//!
//! The result is built as a [`Profile`] of kind `free` (M segments), and scaled once more with
//! the exact continuous-time peaks of [`crate::plan::peaks`] (every segment gridded and refined,
//! both sides of every switch) to a worst ratio in [target (1 − 10⁻⁴), target], so that the
//! limits hold in continuous time and not only at the check points; the plan is then sampled
//! and checked with the paper's discrete motor model ([`super::verify::sampled_worst`]).
//!
//! # Limits of use
//!
//! No interval is shorter than one control period: p ≤ rate / M is a bound of the programme
//! and of the final re-scaling (the 400 Hz command then represents every snap piece), and M
//! intervals that would already be shorter than a period over the duration of the warm start
//! are an error ([`OptimizeError::IntervalTooShort`]), as is M = 0. A path whose static terms
//! already break a limit is infeasible at every speed and is an error
//! ([`OptimizeError::Infeasible`]), as for the bounded-snap optimiser. Link damping b_l > 0 is
//! not supported (the motor torque is then not algebraic in the time-law jet).

use super::constraints::Constraints;
use super::scaling::{largest_scale, ScaleSettings};
use super::verify::{self, SampledWorst};
use super::{infeasible, OptimizeError, Problem};
use crate::feedforward::{Feedforward, Instant, Scratch};
use crate::plan::{PeakScratch, Peaks, Plan};
use flextraj_profile::Profile;
use lp::{solve_lp, Triplets};
use nalgebra::{Matrix4, Vector4};

mod lp;

/// Settings of [`optimize_free`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSettings {
    /// Number of equal snap intervals M.
    pub intervals: usize,
    /// Control rate, Hz: no interval is shorter than 1/rate, and the sampled check runs at it.
    pub rate: f64,
    /// Most linear programmes solved.
    pub max_iterations: usize,
    /// Stop when an accepted step raises p* by less than this fraction.
    pub tolerance: f64,
    /// The exact worst ratio the result aims at: in [target (1 − 10⁻⁴), target].
    pub target: f64,
    /// Channels enter a linear programme when their ratio at a check point is at least this.
    pub active_ratio: f64,
    /// Solve first on a grid this many times coarser (1: no coarse stage); used when it
    /// divides M and leaves at least 20 intervals.
    pub coarse_factor: usize,
}

impl Default for FreeSettings {
    fn default() -> Self {
        Self {
            intervals: 300,
            rate: 400.0,
            max_iterations: 60,
            tolerance: 1e-5,
            target: 1.0 - 1e-5,
            active_ratio: 0.5,
            coarse_factor: 4,
        }
    }
}

impl FreeSettings {
    /// Checks every setting; the error names the first one out of range.
    pub fn validate(&self) -> Result<(), OptimizeError> {
        let bad = |name, value: f64, expected| {
            Err(OptimizeError::Setting {
                name,
                value,
                expected,
            })
        };
        if self.intervals == 0 {
            return bad("intervals", 0.0, "at least 1 snap interval");
        }
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return bad("rate", self.rate, "a finite rate > 0 Hz");
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0, "at least 1");
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("tolerance", self.tolerance, "a finite value > 0");
        }
        if !(self.target > 0.5 && self.target <= 1.0) {
            return bad("target", self.target, "a ratio in (0.5, 1]");
        }
        if self.coarse_factor == 0 {
            return bad("coarse_factor", 0.0, "at least 1 (1: no coarse stage)");
        }
        if !(self.active_ratio >= 0.0 && self.active_ratio < 1.0) {
            return bad("active_ratio", self.active_ratio, "a ratio in [0, 1)");
        }
        Ok(())
    }
}

/// Counts of the work done by [`optimize_free`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct FreeEvaluations {
    /// Ratio evaluations over all check points (one: every channel at 3 M points).
    pub check_points: usize,
    /// Linearisations (every near-active channel at every check point).
    pub linearisations: usize,
    /// Exact continuous-time peak searches ([`crate::plan::peaks`]).
    pub exact: usize,
    /// Sampled discrete-motor checks.
    pub sampled: usize,
}

/// The result of [`optimize_free`].
#[derive(Clone, Debug)]
pub struct FreeSolution {
    /// The time law (kind `free`, M segments).
    pub profile: Profile,
    /// Its plan sampled at the control rate.
    pub plan: Plan,
    /// T_f, s.
    pub duration: f64,
    /// Exact continuous-time peaks.
    pub peaks: Peaks,
    /// Exact worst ratio (≤ 1).
    pub worst: super::constraints::Worst,
    /// Worst discrete motor torque at the samples (≤ 1).
    pub sampled: SampledWorst,
    /// T_f of the warm start (the bounded-snap law it started from), s.
    pub warm_duration: f64,
    /// T_f of the projected warm start at its largest feasible speed on the check points, s.
    pub projected_duration: f64,
    /// T_f on the check points before the exact re-scaling, s.
    pub checked_duration: f64,
    /// Number of intervals M.
    pub intervals: usize,
    /// Linear programmes solved.
    pub iterations: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Whether the relative-gain or trust-region test stopped the iteration (else the budget).
    pub converged: bool,
    /// Work counts.
    pub evaluations: FreeEvaluations,
    /// Wall time spent building and solving the linear programmes, s.
    pub lp_seconds: f64,
}

/// Exact transition of the chain of four integrators over `h`: z⁺ = Φ z + Γ w.
fn transition(h: f64) -> ([[f64; 4]; 4], [f64; 4]) {
    let (h2, h3) = (h * h, h * h * h);
    (
        [
            [1.0, h, 0.5 * h2, h3 / 6.0],
            [0.0, 1.0, h, 0.5 * h2],
            [0.0, 0.0, 1.0, h],
            [0.0, 0.0, 0.0, 1.0],
        ],
        [h2 * h2 / 24.0, h3 / 6.0, 0.5 * h2, h],
    )
}

fn step(phi: &[[f64; 4]; 4], gamma: &[f64; 4], z: &[f64; 4], w: f64) -> [f64; 4] {
    let mut out = [0.0; 4];
    for i in 0..4 {
        out[i] = (0..4).map(|j| phi[i][j] * z[j]).sum::<f64>() + gamma[i] * w;
    }
    out
}

/// The grid: M intervals of h = 1/M in normalised time.
struct Grid {
    m: usize,
    phi: [[f64; 4]; 4],
    gamma: [f64; 4],
    phi_half: [[f64; 4]; 4],
    gamma_half: [f64; 4],
    /// Columns of the map from the snaps to the terminal state: z_M = Σ_k c_k w_k.
    terminal: Vec<[f64; 4]>,
    /// (C Cᵀ)⁻¹ for the least-norm terminal correction.
    gram_inverse: Matrix4<f64>,
}

impl Grid {
    fn new(m: usize) -> Grid {
        let h = 1.0 / m as f64;
        let (phi, gamma) = transition(h);
        let (phi_half, gamma_half) = transition(0.5 * h);
        // c_k = Φ^{M−1−k} Γ, from the last interval backwards.
        let mut terminal = vec![[0.0; 4]; m];
        let mut c = gamma;
        for k in (0..m).rev() {
            terminal[k] = c;
            c = step(&phi, &[0.0; 4], &c, 0.0);
        }
        let mut gram = Matrix4::zeros();
        for c in &terminal {
            let v = Vector4::from(*c);
            gram += v * v.transpose();
        }
        let gram_inverse = gram.try_inverse().unwrap_or_else(Matrix4::zeros);
        Grid {
            m,
            phi,
            gamma,
            phi_half,
            gamma_half,
            terminal,
            gram_inverse,
        }
    }

    /// The least-norm change of the snaps that makes the chain end at [1, 0, 0, 0].
    fn project(&self, w: &mut [f64]) {
        let mut end = Vector4::zeros();
        for (c, &wk) in self.terminal.iter().zip(w.iter()) {
            end += Vector4::from(*c) * wk;
        }
        let residual = end - Vector4::new(1.0, 0.0, 0.0, 0.0);
        let y = self.gram_inverse * residual;
        for (c, wk) in self.terminal.iter().zip(w.iter_mut()) {
            *wk -= Vector4::from(*c).dot(&y);
        }
    }

    /// Node states from rest under snaps `w`.
    fn integrate(&self, w: &[f64], z: &mut Vec<[f64; 4]>) {
        z.clear();
        let mut state = [0.0; 4];
        z.push(state);
        for &wk in w {
            state = step(&self.phi, &self.gamma, &state, wk);
            z.push(state);
        }
    }
}

/// Where a check point sits on interval k.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    /// Just after node k.
    Start,
    /// The midpoint.
    Mid,
    /// Just before node k + 1.
    End,
}

const SIDES: [Side; 3] = [Side::Start, Side::Mid, Side::End];

/// The normalised jet [λ, λ', λ'', λ''', w] at a check point.
fn jet_u(grid: &Grid, z: &[[f64; 4]], w: &[f64], k: usize, side: Side) -> [f64; 5] {
    let s = match side {
        Side::Start => z[k],
        Side::Mid => step(&grid.phi_half, &grid.gamma_half, &z[k], w[k]),
        Side::End => z[k + 1],
    };
    [s[0], s[1], s[2], s[3], w[k]]
}

fn physical(j: &[f64; 5], p: f64) -> [f64; 5] {
    let mut out = *j;
    let mut pi = 1.0;
    for x in out.iter_mut().skip(1) {
        pi *= p;
        *x *= pi;
    }
    out
}

/// Evaluates the limited channels.
struct Channels<'a> {
    ff: &'a Feedforward,
    constraints: &'a Constraints,
    scratch: Scratch,
    at: Instant,
    values: Vec<f64>,
    /// Limited channels and their 1 / y_max.
    active: Vec<(usize, f64)>,
}

impl<'a> Channels<'a> {
    fn new(ff: &'a Feedforward, constraints: &'a Constraints) -> Self {
        let active = constraints
            .inverse_limits()
            .iter()
            .enumerate()
            .filter(|(_, inv)| **inv > 0.0)
            .map(|(c, inv)| (c, *inv))
            .collect();
        Channels {
            ff,
            constraints,
            scratch: ff.scratch(),
            at: Instant::new(ff.dof()),
            values: vec![0.0; constraints.channels().len()],
            active,
        }
    }

    /// Channel values at the physical jet `x` into `self.values`.
    fn eval(&mut self, x: &[f64; 5]) {
        self.ff.eval(x, &mut self.scratch, &mut self.at);
        self.constraints.values(&self.at, &mut self.values);
    }

    /// Worst ratio over all check points of shape (z, w) at speed p.
    fn worst(&mut self, grid: &Grid, z: &[[f64; 4]], w: &[f64], p: f64) -> f64 {
        let mut worst = 0.0f64;
        for k in 0..grid.m {
            for side in SIDES {
                let x = physical(&jet_u(grid, z, w, k, side), p);
                self.eval(&x);
                for &(c, inv) in &self.active {
                    worst = worst.max(self.values[c].abs() * inv);
                }
            }
        }
        worst
    }
}

/// The largest feasible p of a shape on the check points, at most `p_max`: (p*, evaluations).
fn best_speed(
    channels: &mut Channels,
    grid: &Grid,
    z: &[[f64; 4]],
    w: &[f64],
    p0: f64,
    p_max: f64,
    tolerance: f64,
) -> (f64, usize) {
    let mut evaluations = 1;
    if channels.worst(grid, z, w, p_max) <= 1.0 {
        return (p_max, evaluations);
    }
    let settings = ScaleSettings {
        target: 1.0,
        tolerance,
        ..ScaleSettings::default()
    };
    let r = largest_scale(p0.min(p_max), 2.7, &settings, |p| {
        if p > p_max {
            f64::INFINITY
        } else {
            channels.worst(grid, z, w, p)
        }
    });
    evaluations += r.evaluations;
    (r.c, evaluations)
}

/// Projects a profile onto the grid (module doc): normalised node jerks, differenced into
/// the snaps, corrected to end at rest at λ = 1.
fn project_warm(grid: &Grid, warm: &Profile) -> Vec<f64> {
    let t = warm.duration();
    let d = warm.distance();
    let m = grid.m;
    let jerk = |k: usize| {
        let tk = t * k as f64 / m as f64;
        // Normalised: λ_u''' = T³ λ⃛ / D.
        let x = if k == m { 0.0 } else { warm.eval(tk)[3] };
        x * t * t * t / d
    };
    let mut w: Vec<f64> = (0..m).map(|k| (jerk(k + 1) - jerk(k)) * m as f64).collect();
    grid.project(&mut w);
    w
}

/// First trust radius on the fine grid after a coarse stage (the start is then close).
const FINE_RADIUS: f64 = 0.1;

/// Smallest coarse grid worth solving first.
const MIN_COARSE: usize = 20;

/// Work counts and outcome of the iterations.
#[derive(Default)]
struct Stats {
    iterations: usize,
    accepted: usize,
    converged: bool,
    lp_seconds: f64,
    evaluations: FreeEvaluations,
    /// T_f of the first shape at its largest feasible speed, s.
    projected_duration: Option<f64>,
}

/// The iterations of the module doc on `grid` from snaps `w` (rest to rest) with a first guess
/// `p0` of the speed: the best shape and its p*, or `None` when the start is infeasible at
/// every speed tried.
fn iterate(
    channels: &mut Channels,
    grid: &Grid,
    mut w: Vec<f64>,
    p0: f64,
    radius: f64,
    settings: &FreeSettings,
    stats: &mut Stats,
) -> Option<(Vec<f64>, f64)> {
    let m = grid.m;
    // No interval shorter than one control period: T/M ≥ 1/rate.
    let p_max = settings.rate / m as f64;
    let mut z = Vec::with_capacity(m + 1);
    grid.integrate(&w, &mut z);
    let (mut p, e) = best_speed(channels, grid, &z, &w, p0, p_max, 1e-7);
    stats.evaluations.check_points += e;
    if p <= 0.0 {
        return None;
    }
    stats.projected_duration.get_or_insert(1.0 / p);
    let mut radius = radius;
    let mut radius_p = 0.2;
    let mut triplets = Triplets::default();
    let mut z_new = Vec::with_capacity(m + 1);
    let mut iterations = 0;
    stats.converged = false;
    while iterations < settings.max_iterations {
        iterations += 1;
        stats.iterations += 1;
        stats.evaluations.linearisations += 1;
        let lp_started = std::time::Instant::now();
        let solved = solve_lp(
            channels,
            grid,
            &z,
            &w,
            p,
            p_max,
            radius,
            radius_p,
            settings.active_ratio,
            &mut triplets,
        );
        stats.lp_seconds += lp_started.elapsed().as_secs_f64();
        let Some(step) = solved else {
            radius *= 0.3;
            radius_p *= 0.3;
            if radius < 1e-6 {
                stats.converged = true;
                break;
            }
            continue;
        };
        // The linearised problem sees no gain left within the trust region: a stationary point
        // of the linearisation (the iterate is already at its largest feasible speed).
        if step.p - p < settings.tolerance * p && radius >= 0.1 {
            stats.converged = true;
            break;
        }
        let mut w_step = step.w;
        grid.project(&mut w_step);
        grid.integrate(&w_step, &mut z_new);
        let (p_new, e) = best_speed(channels, grid, &z_new, &w_step, step.p.max(p), p_max, 1e-7);
        stats.evaluations.check_points += e;
        let predicted = step.p - p;
        let gain = p_new - p;
        if gain > 0.0 {
            stats.accepted += 1;
            let quality = if predicted > 0.0 {
                gain / predicted
            } else {
                1.0
            };
            w = w_step;
            std::mem::swap(&mut z, &mut z_new);
            p = p_new;
            if quality > 0.5 {
                radius = (radius * 1.5).min(1.0);
                radius_p = (radius_p * 1.5).min(0.5);
            } else if quality < 0.1 {
                radius *= 0.5;
                radius_p *= 0.5;
            }
            if gain < settings.tolerance * p {
                stats.converged = true;
                break;
            }
        } else {
            radius *= 0.3;
            radius_p *= 0.3;
            if radius < 1e-5 {
                stats.converged = true;
                break;
            }
        }
    }
    Some((w, p))
}

/// The shortest free-form time law on `settings.intervals` intervals (module doc), warm-started
/// from `warm` (the bounded-snap optimum of the same problem: [`super::optimize`]).
///
/// Errors: invalid settings, channels that do not match the feedforward, a drive with b_l > 0,
/// a path whose static terms break a limit at every speed, or a warm start that is not a motion
/// over D = 1.
pub fn optimize_free(
    problem: &Problem,
    settings: &FreeSettings,
    warm: &Profile,
) -> Result<FreeSolution, OptimizeError> {
    settings.validate()?;
    problem.check()?;
    let (ff, constraints) = (problem.feedforward, problem.constraints);
    if (warm.distance() - 1.0).abs() > 1e-9 {
        return Err(OptimizeError::Setting {
            name: "warm start distance",
            value: warm.distance(),
            expected: "a time law over the path, λ from 0 to 1",
        });
    }
    let (rest, lambda) = verify::rest_worst(ff, constraints);
    if rest.ratio >= 1.0 {
        return Err(infeasible(constraints, rest, lambda));
    }
    let m = settings.intervals;
    let period = 1.0 / settings.rate;
    if warm.duration() / (m as f64) < period {
        return Err(OptimizeError::IntervalTooShort {
            intervals: m,
            duration: warm.duration(),
            interval: warm.duration() / m as f64,
            period,
            max: (warm.duration() * settings.rate).floor() as usize,
        });
    }
    let grid = Grid::new(m);
    let mut channels = Channels::new(ff, constraints);
    let mut stats = Stats::default();
    // Coarse grid first (each of its intervals is `factor` fine ones), then the fine grid from
    // the coarse optimum, which is the same law on it.
    let factor = settings.coarse_factor;
    let (mut w, mut p, radius) = if factor > 1 && m % factor == 0 && m / factor >= MIN_COARSE {
        let coarse = Grid::new(m / factor);
        let w = project_warm(&coarse, warm);
        let (w, p) = iterate(
            &mut channels,
            &coarse,
            w,
            1.0 / warm.duration(),
            0.1,
            settings,
            &mut stats,
        )
        .ok_or_else(|| super::not_found(constraints, rest))?;
        let mut fine: Vec<f64> = w
            .iter()
            .flat_map(|x| std::iter::repeat_n(*x, factor))
            .collect();
        grid.project(&mut fine);
        (fine, p, FINE_RADIUS)
    } else {
        (project_warm(&grid, warm), 1.0 / warm.duration(), 0.1)
    };
    (w, p) = iterate(&mut channels, &grid, w, p, radius, settings, &mut stats)
        .ok_or_else(|| super::not_found(constraints, rest))?;
    let Stats {
        iterations,
        accepted,
        converged,
        lp_seconds,
        mut evaluations,
        projected_duration,
    } = stats;
    let projected_duration = projected_duration.unwrap_or(f64::NAN);
    let checked_duration = 1.0 / p;

    // Exact verification: the profile, re-scaled with the exact continuous-time peaks.
    let h = 1.0 / (m as f64 * p);
    let p4 = p * p * p * p;
    let snaps: Vec<f64> = w.iter().map(|x| x * p4).collect();
    let base = Profile::from_snaps(h, &snaps)?;
    let mut ps = PeakScratch::new(ff);
    let mut target = settings.target;
    // No re-scaling may make an interval shorter than one control period.
    let c_max = base.duration() / (m as f64 / settings.rate);
    let exact_scale = |target: f64, evaluations: &mut FreeEvaluations, ps: &mut PeakScratch| {
        let s = ScaleSettings {
            target,
            tolerance: 1e-4,
            ..ScaleSettings::default()
        };
        let r = largest_scale(1.0f64.min(c_max), 2.7, &s, |c| {
            if c > c_max * (1.0 + 1e-12) {
                return f64::INFINITY;
            }
            match base.time_scaled(c) {
                Ok(pr) => verify::exact_worst(ff, constraints, &pr, ps).1.ratio,
                Err(_) => f64::INFINITY,
            }
        });
        evaluations.exact += r.evaluations;
        r.c
    };
    let mut c = exact_scale(target, &mut evaluations, &mut ps);
    let (plan, sampled, profile) = loop {
        if c <= 0.0 {
            return Err(super::not_found(constraints, rest));
        }
        let profile = base.time_scaled(c)?;
        let (plan, sampled) = verify::sampled_worst(ff, constraints, &profile, settings.rate)?;
        evaluations.sampled += 1;
        if sampled.ratio <= 1.0 || target < 0.5 {
            break (plan, sampled, profile);
        }
        target /= sampled.ratio * (1.0 + 1e-6);
        c = exact_scale(target, &mut evaluations, &mut ps);
    };
    let (peaks, worst) = verify::exact_worst(ff, constraints, &profile, &mut ps);
    evaluations.exact += 1;
    Ok(FreeSolution {
        duration: profile.duration(),
        profile,
        plan,
        peaks,
        worst,
        sampled,
        warm_duration: warm.duration(),
        projected_duration,
        checked_duration,
        intervals: m,
        iterations,
        accepted,
        converged,
        evaluations,
        lp_seconds,
    })
}
