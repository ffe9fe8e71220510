//! Joint-space paths q(λ), λ ∈ [0, 1], with exact derivatives to the fourth order.
//!
//! A path is a geometric curve through joint space, parametrised by the path variable λ; the
//! time law λ(t) is chosen separately (crate `flextraj-profile`) and the two are composed by the
//! chain rule in [`crate::trajectory`]. Every path gives, at any λ, the joint vector and its first
//! four derivatives with respect to λ,
//!
//! ```text
//! q(λ), q′(λ) = dq/dλ, q″(λ), q‴(λ), q⁗(λ)      (rad, rad, rad, rad, rad: λ is dimensionless)
//! ```
//!
//! written into a caller-owned [`Jet`], so that evaluating a path allocates nothing. Four
//! derivatives are needed because the motor torque of an elastic joint with b_l = 0 contains
//! d⁴q/dt⁴ (paper eqs. 6–8: q_m ∝ v, τ_m ∋ I_m q̈_m ∝ v̈ ∋ M q⁗).
//!
//! ## Paths provided
//!
//! - [`JointLine`]: q(λ) = q_a + λ (q_b − q_a), the path of the case study.
//! - [`QuinticSpline`]: the *natural quintic interpolating spline* through several waypoints.
//!   On each knot interval [λ_i, λ_{i+1}] every joint is a polynomial of degree 5; at the interior
//!   knots q, q′, q″, q‴ and q⁗ are continuous (the path is C⁴, q⁽⁵⁾ is piecewise constant), and
//!   the end conditions are q‴ = q⁗ = 0 at λ = 0 and λ = 1.
//!
//! Why this spline: degree 5 is the lowest degree that is C⁴ with local polynomial pieces, and C⁴
//! is what keeps the feedforward motor torque continuous along the path (a jump in q⁗ would show
//! up as a jump in τ_m). Among all C³ interpolants of the waypoints with the same knots, the
//! natural quintic spline minimises ∫₀¹ ‖q‴(λ)‖² dλ (it is the "minimum path-jerk" interpolant),
//! and because the end conditions only ask q‴ and q⁗ to vanish, it reproduces every polynomial of
//! degree ≤ 2 in λ exactly (given three or more waypoints): waypoints on a straight line with
//! chord-length knots give that straight line at uniform speed. Two waypoints leave a quadratic
//! free; the spline is then the one of least ∫ ‖q″‖², exactly the [`JointLine`]. The
//! alternative of clamped ends (q′ = q″ = 0, or a septic with q′ = q″ = q‴ = 0) would make
//! the path stall at both ends, which buys nothing here: the bounded-snap time law already starts
//! and ends at rest (λ̇ = λ̈ = λ⃛ = 0), so q̇, q̈ and q⃛ vanish at the ends whatever q′(0) is, and a
//! stalling path only makes the limits on λ̇ … λ⁗ cost more time near the ends.
//!
//! Knots: by cumulative chord length ‖q_{i+1} − q_i‖₂ in joint space, normalised to [0, 1]
//! ([`Knots::ChordLength`], the usual choice), uniform, or given. The spline is computed by
//! solving, once, the linear system for the unknown knot derivatives (q′_i, q″_i); each piece
//! is the quintic Hermite interpolant of (q, q′, q″) at its two ends, and the equations are the
//! continuity of q‴ and q⁗ at interior knots plus the four end conditions. The system is banded
//! and solved in O(n) operations; its matrix depends only on the knots, so one factorisation
//! serves every joint.
//!
//! ## Joint limits
//!
//! [`check_limits`] finds where a path first leaves the joint limits and names the joint, the λ at
//! which it leaves, and the worst excursion. It is exact for the line (each joint is linear in λ)
//! and for the spline (each piece is a polynomial: its extrema are found from the real roots of its
//! derivatives, isolated recursively); any other [`Path`] is sampled densely and refined (see
//! [`Path::first_exit`]).
//!
//! λ outside [0, 1] is evaluated by continuing the end pieces polynomially (the line continues as a
//! line); callers are expected to stay inside [0, 1].

use nalgebra::DMatrix;

/// Errors from building a path or checking it against joint limits.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// A path needs at least one joint.
    #[error("path has no joints: expected at least one joint value per waypoint")]
    NoJoints,
    /// A spline needs at least two waypoints.
    #[error("path has {got} waypoint(s), expected at least 2")]
    TooFewWaypoints {
        /// Number of waypoints given.
        got: usize,
    },
    /// A waypoint has a different number of joints than the first one.
    #[error("waypoint {waypoint} has {got} joint values, expected {expected} (as waypoint 0)")]
    DofMismatch {
        /// Index of the offending waypoint.
        waypoint: usize,
        /// Its number of joint values.
        got: usize,
        /// The number of joint values of waypoint 0.
        expected: usize,
    },
    /// A waypoint holds NaN or an infinity.
    #[error("waypoint {waypoint}, joint {joint}: q = {value} rad, expected a finite angle")]
    NonFinite {
        /// Index of the offending waypoint.
        waypoint: usize,
        /// Index of the joint.
        joint: usize,
        /// The value found.
        value: f64,
    },
    /// Two consecutive waypoints coincide, so chord-length knots would repeat.
    #[error(
        "waypoints {index} and {} coincide, expected distinct consecutive waypoints \
         for chord-length knots",
        index + 1
    )]
    RepeatedWaypoint {
        /// Index of the first of the two coinciding waypoints.
        index: usize,
    },
    /// The two ends of a line coincide: the path does not move.
    #[error("waypoints 0 and 1 coincide: the path does not move, expected two distinct waypoints")]
    NoMotion,
    /// Given knots do not match the waypoints.
    #[error("{got} knots given for {expected} waypoints, expected one knot per waypoint")]
    KnotCount {
        /// Number of knots given.
        got: usize,
        /// Number of waypoints.
        expected: usize,
    },
    /// Given knots are not 0 = λ_0 < λ_1 < … < λ_n = 1.
    #[error(
        "knot {index}: λ = {value}, expected finite knots rising strictly from 0 to 1 \
         (previous knot {previous})"
    )]
    KnotOrder {
        /// Index of the offending knot.
        index: usize,
        /// Its value.
        value: f64,
        /// The previous knot (NaN for knot 0).
        previous: f64,
    },
    /// The spline's linear system could not be solved (knots too unevenly spaced).
    #[error("spline system is singular for these knots, expected better separated knots")]
    SingularSystem,
    /// A limit vector or the name list has the wrong length.
    #[error("{what} has {got} entries, expected {expected} (one per joint)")]
    LimitsLength {
        /// Which argument: "lower limits", "upper limits" or "joint names".
        what: &'static str,
        /// Its length.
        got: usize,
        /// The path's number of joints.
        expected: usize,
    },
    /// A lower limit is above its upper limit, or a limit is NaN.
    #[error("joint '{joint}': limits [{lower}, {upper}] rad, expected lower ≤ upper and no NaN")]
    LimitsOrder {
        /// Joint name.
        joint: String,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
    /// The path leaves a joint's limits.
    #[error(
        "joint '{joint}': path leaves the limits [{lower}, {upper}] rad at λ = {lambda_exit:.6} \
         and reaches q = {value_worst:.6} rad at λ = {lambda_worst:.6}, expected the whole path \
         within the limits"
    )]
    JointLimit {
        /// Joint name.
        joint: String,
        /// First λ at which the joint is outside its limits (the crossing, or 0).
        lambda_exit: f64,
        /// λ of the worst excursion beyond the limits.
        lambda_worst: f64,
        /// Joint angle at the worst excursion, rad.
        value_worst: f64,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
}

/// The value and first four derivatives of a joint vector with respect to one variable.
///
/// For a [`Path`] the variable is λ (`order(k)` = dᵏq/dλᵏ, rad); for a desired trajectory
/// ([`crate::trajectory`]) it is time t (`order(k)` = dᵏq/dtᵏ, rad/sᵏ). Sized once for `dof`
/// joints; evaluating into it allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Jet {
    dof: usize,
    /// Orders 0..=4 one after the other, each `dof` long.
    data: Vec<f64>,
}

impl Jet {
    /// Highest derivative order held.
    pub const MAX_ORDER: usize = 4;

    /// A jet of zeros for `dof` joints.
    pub fn new(dof: usize) -> Self {
        Self {
            dof,
            data: vec![0.0; dof * (Self::MAX_ORDER + 1)],
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Derivative of order `k` (0 = the value itself), one entry per joint.
    ///
    /// # Panics
    /// If `k > 4` (a programming error, not a data error).
    pub fn order(&self, k: usize) -> &[f64] {
        &self.data[k * self.dof..(k + 1) * self.dof]
    }

    /// Mutable derivative of order `k`, one entry per joint.
    ///
    /// # Panics
    /// If `k > 4`.
    pub fn order_mut(&mut self, k: usize) -> &mut [f64] {
        &mut self.data[k * self.dof..(k + 1) * self.dof]
    }

    /// All five orders at once, mutably: `[q, q′, q″, q‴, q⁗]`.
    pub fn orders_mut(&mut self) -> [&mut [f64]; 5] {
        let (d0, rest) = self.data.split_at_mut(self.dof);
        let (d1, rest) = rest.split_at_mut(self.dof);
        let (d2, rest) = rest.split_at_mut(self.dof);
        let (d3, d4) = rest.split_at_mut(self.dof);
        [d0, d1, d2, d3, d4]
    }

    /// Joint `j`'s value and four derivatives `[q_j, q′_j, q″_j, q‴_j, q⁗_j]`.
    ///
    /// # Panics
    /// If `j >= dof`.
    pub fn joint(&self, j: usize) -> [f64; 5] {
        std::array::from_fn(|k| self.data[k * self.dof + j])
    }
}

/// Where a path first leaves one joint's limits (see [`Path::first_exit`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitExit {
    /// Index of the joint.
    pub joint: usize,
    /// First λ at which the joint is outside its limits.
    pub lambda_exit: f64,
    /// λ of the largest excursion beyond the limits.
    pub lambda_worst: f64,
    /// Joint angle at `lambda_worst`, rad.
    pub value_worst: f64,
}

/// A joint-space path q(λ), λ ∈ [0, 1], with four exact derivatives.
///
/// Implementations are immutable and may be shared between threads.
pub trait Path: Send + Sync {
    /// Number of joints.
    fn dof(&self) -> usize;

    /// The λ values that bound the path's smooth pieces, 0 and 1 included (the path dynamics
    /// are fitted piece by piece between them). One piece by default.
    fn breaks(&self) -> Vec<f64> {
        vec![0.0, 1.0]
    }

    /// Writes q(λ) and its first four λ-derivatives into `out` (rad; `out.dof()` must equal
    /// [`Path::dof`], which is the caller's responsibility: a mismatch panics on the slice index).
    fn eval(&self, lambda: f64, out: &mut Jet);

    /// The first λ ∈ [0, 1] at which some joint leaves `[lower_j, upper_j]`, with that joint's
    /// worst excursion, or `None` when the path stays inside. The limit slices have one entry per
    /// joint (already checked by [`check_limits`]).
    ///
    /// The default implementation samples the path at 2048 uniform intervals, watches q_j and
    /// the sign of q′_j, refines every crossing by bisection and every interior extremum (a sign
    /// change of q′_j) by bisection on q′_j. It misses only an excursion narrower than one sample
    /// interval that does not change the sign of q′ at a sample; [`JointLine`] and
    /// [`QuinticSpline`] override it with exact methods.
    fn first_exit(&self, lower: &[f64], upper: &[f64]) -> Option<LimitExit> {
        sampled_first_exit(self, lower, upper, 2048)
    }
}

/// Checks that `path` stays within the joint limits `lower ≤ q(λ) ≤ upper` (rad) for all
/// λ ∈ [0, 1]. `names` name the joints in error messages; all three slices have one entry per
/// joint. An infinite limit means "no limit" on that side.
///
/// Returns [`PathError::JointLimit`] for the joint that leaves its limits first (smallest λ).
pub fn check_limits<P, S>(
    path: &P,
    lower: &[f64],
    upper: &[f64],
    names: &[S],
) -> Result<(), PathError>
where
    P: Path + ?Sized,
    S: AsRef<str>,
{
    let dof = path.dof();
    for (what, got) in [
        ("lower limits", lower.len()),
        ("upper limits", upper.len()),
        ("joint names", names.len()),
    ] {
        if got != dof {
            return Err(PathError::LimitsLength {
                what,
                got,
                expected: dof,
            });
        }
    }
    for j in 0..dof {
        if lower[j].is_nan() || upper[j].is_nan() || lower[j] > upper[j] {
            return Err(PathError::LimitsOrder {
                joint: names[j].as_ref().to_owned(),
                lower: lower[j],
                upper: upper[j],
            });
        }
    }
    match path.first_exit(lower, upper) {
        None => Ok(()),
        Some(exit) => Err(PathError::JointLimit {
            joint: names[exit.joint].as_ref().to_owned(),
            lambda_exit: exit.lambda_exit,
            lambda_worst: exit.lambda_worst,
            value_worst: exit.value_worst,
            lower: lower[exit.joint],
            upper: upper[exit.joint],
        }),
    }
}

/// Validates waypoints: at least one joint, equal lengths, finite values. Returns the dof.
fn validate_waypoints<W: AsRef<[f64]>>(waypoints: &[W]) -> Result<usize, PathError> {
    let dof = waypoints.first().map_or(0, |w| w.as_ref().len());
    if dof == 0 {
        return Err(PathError::NoJoints);
    }
    for (i, w) in waypoints.iter().enumerate() {
        let w = w.as_ref();
        if w.len() != dof {
            return Err(PathError::DofMismatch {
                waypoint: i,
                got: w.len(),
                expected: dof,
            });
        }
        if let Some((joint, &value)) = w.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PathError::NonFinite {
                waypoint: i,
                joint,
                value,
            });
        }
    }
    Ok(dof)
}

// ---------------------------------------------------------------------------------------------
// The joint-space line
// ---------------------------------------------------------------------------------------------

/// The straight joint-space line q(λ) = q_a + λ (q_b − q_a), q_a ≠ q_b.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLine {
    start: Vec<f64>,
    delta: Vec<f64>,
    /// q_b as given (q_a + (q_b − q_a) may differ from it in the last bit).
    end: Vec<f64>,
}

impl JointLine {
    /// The line from `q_a` (λ = 0) to `q_b` (λ = 1), both in rad, one entry per joint.
    pub fn new(q_a: &[f64], q_b: &[f64]) -> Result<Self, PathError> {
        validate_waypoints(&[q_a, q_b])?;
        if q_a == q_b {
            return Err(PathError::NoMotion);
        }
        Ok(Self {
            start: q_a.to_vec(),
            delta: q_b.iter().zip(q_a).map(|(b, a)| b - a).collect(),
            end: q_b.to_vec(),
        })
    }

    /// Start point q_a, rad.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// End point q_b, rad.
    pub fn end(&self) -> Vec<f64> {
        self.end.clone()
    }
}

impl Path for JointLine {
    fn dof(&self) -> usize {
        self.start.len()
    }

    fn eval(&self, lambda: f64, out: &mut Jet) {
        let [q, d1, d2, d3, d4] = out.orders_mut();
        for ((q, a), d) in q.iter_mut().zip(&self.start).zip(&self.delta) {
            *q = a + lambda * d;
        }
        d1.copy_from_slice(&self.delta);
        d2.fill(0.0);
        d3.fill(0.0);
        d4.fill(0.0);
    }

    /// Exact: joint j is linear in λ, so it is monotone on [0, 1], crosses a limit at most once,
    /// where q_a + λ Δ = limit, and its worst excursion is at an end of the path.
    fn first_exit(&self, lower: &[f64], upper: &[f64]) -> Option<LimitExit> {
        let exits = (0..self.start.len()).filter_map(|j| {
            let (a, d) = (self.start[j], self.delta[j]);
            let points = [(0.0, a), (1.0, a + d)];
            let crossing = |_: f64, _: f64, limit: f64| ((limit - a) / d).clamp(0.0, 1.0);
            exit_on_stretches(j, &points, lower[j], upper[j], crossing)
        });
        earliest(exits)
    }
}

/// The exit with the smallest `lambda_exit` (the first joint in order among equals).
fn earliest(exits: impl Iterator<Item = LimitExit>) -> Option<LimitExit> {
    exits.fold(None, |first: Option<LimitExit>, e| match first {
        Some(f) if f.lambda_exit <= e.lambda_exit => Some(f),
        _ => Some(e),
    })
}

/// The first exit of joint `joint` from [lower, upper] and its worst excursion, from the
/// candidate points (λ, q_j) in increasing λ between which q_j is monotone (so that every
/// extremum is a candidate point). `crossing(λ_a, λ_b, limit)` returns the λ in [λ_a, λ_b] at
/// which q_j = limit on that monotone stretch.
fn exit_on_stretches(
    joint: usize,
    points: &[(f64, f64)],
    lower: f64,
    upper: f64,
    mut crossing: impl FnMut(f64, f64, f64) -> f64,
) -> Option<LimitExit> {
    let beyond = |q: f64| (q - upper).max(lower - q);
    let &(lambda_worst, value_worst) = points
        .iter()
        .max_by(|a, b| beyond(a.1).total_cmp(&beyond(b.1)))?;
    if beyond(value_worst) <= 0.0 {
        return None;
    }
    let lambda_exit = if beyond(points[0].1) > 0.0 {
        points[0].0
    } else {
        let w = points.windows(2).find(|w| beyond(w[1].1) > 0.0)?;
        let limit = if w[1].1 > upper { upper } else { lower };
        crossing(w[0].0, w[1].0, limit)
    };
    Some(LimitExit {
        joint,
        lambda_exit,
        lambda_worst,
        value_worst,
    })
}

// ---------------------------------------------------------------------------------------------
// The natural quintic spline
// ---------------------------------------------------------------------------------------------

/// How the knots λ_i of a [`QuinticSpline`] are placed.
#[derive(Debug, Clone, PartialEq)]
pub enum Knots {
    /// λ_i proportional to the cumulative joint-space chord length Σ ‖q_{k+1} − q_k‖₂.
    ChordLength,
    /// λ_i = i / n.
    Uniform,
    /// Given knots: 0 = λ_0 < λ_1 < … < λ_n = 1, one per waypoint.
    Given(Vec<f64>),
}

/// The natural quintic interpolating spline through joint-space waypoints (C⁴ in λ; see the
/// module docs for the construction and why it was chosen).
#[derive(Debug, Clone, PartialEq)]
pub struct QuinticSpline {
    dof: usize,
    /// Knots λ_0 = 0 < … < λ_n = 1.
    knots: Vec<f64>,
    /// Per piece i and joint j (index `i * dof + j`), the λ-derivatives of orders 0..=4 as
    /// polynomials in the local variable σ = (λ − λ_i)/h_i ∈ [0, 1]: `[k][m]` is the coefficient
    /// of σᵐ in dᵏq_j/dλᵏ. Row 0 holds the piece's own coefficients c_0..c_5.
    tables: Vec<[[f64; 6]; 5]>,
}

/// The quintic Hermite interpolant on σ ∈ [0, 1]: maps the scaled end data
/// `[p0, h·v0, h²·a0, p1, h·v1, h²·a1]` (value, first and second derivative at both ends, with
/// derivatives taken with respect to the original variable over an interval of length h) to the
/// power coefficients `c_0..c_5` of Σ c_k σᵏ.
pub(crate) const HERMITE5: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.5, 0.0, 0.0, 0.0],
    [-10.0, -6.0, -1.5, 10.0, -4.0, 0.5],
    [15.0, 8.0, 1.5, -15.0, 7.0, -1.0],
    [-6.0, -3.0, -0.5, 6.0, -3.0, 0.5],
];

/// Power coefficients of the quintic Hermite interpolant of `data` (see [`HERMITE5`]).
pub(crate) fn hermite5(data: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|k| (0..6).map(|m| HERMITE5[k][m] * data[m]).sum())
}

/// Value of the `order`-th σ-derivative of Σ c_k σᵏ (degree ≤ 5), by Horner's rule.
pub(crate) fn poly_derivative(c: &[f64; 6], order: usize, sigma: f64) -> f64 {
    let mut acc = 0.0;
    for k in (order..6).rev() {
        acc = acc * sigma + c[k] * falling_factorial(k, order);
    }
    acc
}

/// k (k − 1) ⋯ (k − m + 1), the factor that the m-th derivative puts on σᵏ.
fn falling_factorial(k: usize, m: usize) -> f64 {
    ((k + 1 - m)..=k).map(|i| i as f64).product()
}

impl QuinticSpline {
    /// The natural quintic spline through `waypoints` (each one joint vector in rad, at least
    /// two), with knots placed as `knots` says.
    ///
    /// Errors: fewer than two waypoints, unequal lengths, non-finite values, coinciding
    /// consecutive waypoints with [`Knots::ChordLength`], or invalid given knots.
    pub fn new<W: AsRef<[f64]>>(waypoints: &[W], knots: Knots) -> Result<Self, PathError> {
        if waypoints.len() < 2 {
            return Err(PathError::TooFewWaypoints {
                got: waypoints.len(),
            });
        }
        let dof = validate_waypoints(waypoints)?;
        let knots = place_knots(waypoints, knots)?;
        let coeffs = solve_natural_quintic(waypoints, &knots, dof)?;
        let tables = coeffs
            .chunks_exact(6)
            .enumerate()
            .map(|(index, c)| derivative_table(c, knots[index / dof + 1] - knots[index / dof]))
            .collect();
        Ok(Self { dof, knots, tables })
    }

    /// The knots λ_0 = 0 < … < λ_n = 1, one per waypoint.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Number of polynomial pieces (waypoints − 1).
    pub fn pieces(&self) -> usize {
        self.knots.len() - 1
    }

    /// Piece index containing λ (the last piece for λ ≥ λ_{n−1}, the first for λ < λ_1).
    fn piece_of(&self, lambda: f64) -> usize {
        let interior = &self.knots[1..self.knots.len() - 1];
        interior.partition_point(|&k| k <= lambda)
    }

    /// q_j(λ), rad.
    fn joint_value(&self, j: usize, lambda: f64) -> f64 {
        let i = self.piece_of(lambda);
        let sigma = (lambda - self.knots[i]) / (self.knots[i + 1] - self.knots[i]);
        poly_derivative(self.piece_coeffs(i, j), 0, sigma)
    }

    /// Coefficients c_0..c_5 (in σ) of piece `i`, joint `j`.
    fn piece_coeffs(&self, i: usize, j: usize) -> &[f64; 6] {
        &self.tables[i * self.dof + j][0]
    }
}

/// The λ-derivatives of orders 0..=4 of Σ c_m σᵐ, σ = (λ − λ_i)/h, as σ-polynomials (the
/// layout of [`QuinticSpline::tables`]).
fn derivative_table(c: &[f64], h: f64) -> [[f64; 6]; 5] {
    std::array::from_fn(|k| {
        std::array::from_fn(|m| {
            if m + k < 6 {
                c[m + k] * falling_factorial(m + k, k) / h.powi(k as i32)
            } else {
                0.0
            }
        })
    })
}

impl Path for QuinticSpline {
    fn breaks(&self) -> Vec<f64> {
        self.knots().to_vec()
    }

    fn dof(&self) -> usize {
        self.dof
    }

    fn eval(&self, lambda: f64, out: &mut Jet) {
        let i = self.piece_of(lambda);
        let sigma = (lambda - self.knots[i]) / (self.knots[i + 1] - self.knots[i]);
        let tables = &self.tables[i * self.dof..(i + 1) * self.dof];
        let mut orders = out.orders_mut();
        for (j, table) in tables.iter().enumerate() {
            for (k, order) in orders.iter_mut().enumerate() {
                // Degree 5 − k in σ, by Horner's rule.
                order[j] = table[k][..6 - k]
                    .iter()
                    .rev()
                    .fold(0.0, |acc, c| acc * sigma + c);
            }
        }
    }

    /// Exact (to rounding): on each piece a joint is a quintic in σ; the real roots of q′ on
    /// the piece are isolated recursively from the roots of q″, q‴ and q⁗ (between consecutive
    /// roots of a derivative a polynomial is monotone, so each stretch holds at most one root,
    /// found by bisection). The knots and these roots split [0, 1] into monotone stretches.
    fn first_exit(&self, lower: &[f64], upper: &[f64]) -> Option<LimitExit> {
        let exits = (0..self.dof).filter_map(|j| {
            let mut points = Vec::new();
            for i in 0..self.pieces() {
                let c = self.piece_coeffs(i, j);
                let (l0, h) = (self.knots[i], self.knots[i + 1] - self.knots[i]);
                points.push((l0, c[0]));
                for s in poly_roots_unit(c, 1) {
                    points.push((l0 + s * h, poly_derivative(c, 0, s)));
                }
            }
            points.push((1.0, self.joint_value(j, 1.0)));
            let crossing =
                |a: f64, b: f64, limit: f64| bisect(|l| self.joint_value(j, l) - limit, a, b);
            exit_on_stretches(j, &points, lower[j], upper[j], crossing)
        });
        earliest(exits)
    }
}

/// Places the knots: 0 = λ_0 < … < λ_n = 1.
fn place_knots<W: AsRef<[f64]>>(waypoints: &[W], knots: Knots) -> Result<Vec<f64>, PathError> {
    let n = waypoints.len() - 1;
    let placed = match knots {
        Knots::Uniform => (0..=n).map(|i| i as f64 / n as f64).collect(),
        Knots::ChordLength => {
            let mut cumulative = Vec::with_capacity(n + 1);
            cumulative.push(0.0);
            for (index, pair) in waypoints.windows(2).enumerate() {
                let chord = pair[0]
                    .as_ref()
                    .iter()
                    .zip(pair[1].as_ref())
                    .map(|(a, b)| (b - a) * (b - a))
                    .sum::<f64>()
                    .sqrt();
                if chord == 0.0 {
                    return Err(PathError::RepeatedWaypoint { index });
                }
                cumulative.push(cumulative[index] + chord);
            }
            let total = cumulative[n];
            let mut placed: Vec<f64> = cumulative.iter().map(|c| c / total).collect();
            placed[n] = 1.0;
            placed
        }
        Knots::Given(given) => given,
    };
    if placed.len() != n + 1 {
        return Err(PathError::KnotCount {
            got: placed.len(),
            expected: n + 1,
        });
    }
    for (index, &value) in placed.iter().enumerate() {
        let previous = if index == 0 {
            f64::NAN
        } else {
            placed[index - 1]
        };
        let ok = value.is_finite()
            && match index {
                0 => value == 0.0,
                i if i == n => value == 1.0 && value > previous,
                _ => value > previous,
            };
        if !ok {
            return Err(PathError::KnotOrder {
                index,
                value,
                previous,
            });
        }
    }
    Ok(placed)
}

/// q‴ and q⁗ (times h³ and h⁴) at the left (σ = 0) and right (σ = 1) end of a Hermite piece, as
/// rows over its scaled data `[p0, h·v0, h²·a0, p1, h·v1, h²·a1]`.
fn end_rows() -> [[f64; 6]; 4] {
    let [_, _, _, c3, c4, c5] = HERMITE5;
    std::array::from_fn(|r| {
        std::array::from_fn(|m| match r {
            0 => 6.0 * c3[m],                               // q‴(0) h³ = 6 c3
            1 => 24.0 * c4[m],                              // q⁗(0) h⁴ = 24 c4
            2 => 6.0 * c3[m] + 24.0 * c4[m] + 60.0 * c5[m], // q‴(1) h³
            _ => 24.0 * c4[m] + 120.0 * c5[m],              // q⁗(1) h⁴
        })
    })
}

/// Solves for the knot derivatives (q′_i, q″_i) of the natural quintic spline and returns the
/// σ-power coefficients c_0..c_5 of every piece and joint, six per (piece, joint) in the order
/// piece-major, joint-minor.
///
/// With three or more knots the system is regular: its homogeneous solutions are splines with
/// zero values at the knots and q‴ = q⁗ = 0 at the ends, i.e. (by the minimum property) quadratics
/// with n + 1 ≥ 3 zeros, so zero. Two knots leave a quadratic free and are handled as the line.
///
/// The matrix is banded (each equation involves the derivatives at three consecutive knots: 3
/// sub- and 3 super-diagonals) and is solved in O(n) by [`Band::solve`], which also explains the
/// equilibration that keeps it accurate for unevenly spaced knots.
///
/// Unknowns x = [q′_0, q″_0, q′_1, q″_1, …, q′_n, q″_n]; equations: q‴(λ_0) = q⁗(λ_0) = 0,
/// continuity of q‴ and q⁗ at λ_1 … λ_{n−1}, q‴(λ_n) = q⁗(λ_n) = 0. Each equation is scaled by
/// the power of h that makes it dimensionless in the piece, so rows are of similar size. The
/// matrix depends only on the knots; the right-hand sides (one column per joint) on the values.
fn solve_natural_quintic<W: AsRef<[f64]>>(
    waypoints: &[W],
    knots: &[f64],
    dof: usize,
) -> Result<Vec<f64>, PathError> {
    let n = knots.len() - 1;
    if n == 1 {
        // Every quadratic through two points satisfies the natural end conditions; the one with
        // the least ∫ q″² is the straight line.
        return Ok((0..dof)
            .flat_map(|j| {
                let (a, b) = (value_at(waypoints, 0, j), value_at(waypoints, 1, j));
                [a, b - a, 0.0, 0.0, 0.0, 0.0]
            })
            .collect());
    }
    let size = 2 * (n + 1);
    let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    let rows = end_rows();
    let mut a = Band::zeros(size);
    let mut rhs = DMatrix::<f64>::zeros(size, dof);
    let value = |i: usize, j: usize| value_at(waypoints, i, j);

    // Adds `sign ×` row `r` of piece `piece` (scaled by 1/h^power) to equation `eq`.
    let mut add = |eq: usize, piece: usize, r: usize, power: i32, sign: f64| {
        let hp = h[piece];
        let scale = sign / hp.powi(power);
        let row = rows[r];
        // Data positions: p0, v0, a0, p1, v1, a1; derivative scaling h, h².
        *a.at_mut(eq, 2 * piece) += scale * row[1] * hp;
        *a.at_mut(eq, 2 * piece + 1) += scale * row[2] * hp * hp;
        *a.at_mut(eq, 2 * piece + 2) += scale * row[4] * hp;
        *a.at_mut(eq, 2 * piece + 3) += scale * row[5] * hp * hp;
        for j in 0..dof {
            rhs[(eq, j)] -= scale * (row[0] * value(piece, j) + row[3] * value(piece + 1, j));
        }
    };
    // Interior knots are scaled by the mean neighbouring interval to the matching power.
    add(0, 0, 0, 0, 1.0);
    add(1, 0, 1, 0, 1.0);
    for k in 1..n {
        let hm = 0.5 * (h[k - 1] + h[k]);
        let (r3, r4) = (hm.powi(3), hm.powi(4));
        let eq = 2 * k;
        add(eq, k - 1, 2, 3, r3);
        add(eq, k, 0, 3, -r3);
        add(eq + 1, k - 1, 3, 4, r4);
        add(eq + 1, k, 1, 4, -r4);
    }
    add(size - 2, n - 1, 2, 0, 1.0);
    add(size - 1, n - 1, 3, 0, 1.0);
    let x = a.solve(rhs)?;

    let mut coeffs = vec![0.0; n * dof * 6];
    for i in 0..n {
        for j in 0..dof {
            let data = [
                value(i, j),
                h[i] * x[(2 * i, j)],
                h[i] * h[i] * x[(2 * i + 1, j)],
                value(i + 1, j),
                h[i] * x[(2 * i + 2, j)],
                h[i] * h[i] * x[(2 * i + 3, j)],
            ];
            let start = (i * dof + j) * 6;
            coeffs[start..start + 6].copy_from_slice(&hermite5(&data));
        }
    }
    Ok(coeffs)
}

/// A square band matrix with [`Band::LOWER`] sub- and [`Band::UPPER`] super-diagonals (the
/// spline system's), stored by rows with room for the LOWER extra super-diagonals that partial
/// pivoting fills in: row r holds columns r − LOWER ..= r + LOWER + UPPER.
struct Band {
    rows: Vec<[f64; Band::WIDTH]>,
}

impl Band {
    const LOWER: usize = 3;
    const UPPER: usize = 3;
    const WIDTH: usize = 2 * Self::LOWER + Self::UPPER + 1;

    fn zeros(size: usize) -> Self {
        Self {
            rows: vec![[0.0; Self::WIDTH]; size],
        }
    }

    fn size(&self) -> usize {
        self.rows.len()
    }

    /// Entry (r, c); c must lie in row r's window.
    fn at(&self, r: usize, c: usize) -> f64 {
        self.rows[r][c + Self::LOWER - r]
    }

    fn at_mut(&mut self, r: usize, c: usize) -> &mut f64 {
        &mut self.rows[r][c + Self::LOWER - r]
    }

    /// Columns of the original band in row i, and (as LOWER = UPPER) rows of the original band
    /// in column i.
    fn band_of(&self, i: usize) -> std::ops::RangeInclusive<usize> {
        i.saturating_sub(Self::LOWER)..=(i + Self::UPPER).min(self.size() - 1)
    }

    /// Solves A X = B (one column of B per joint) in O(size) by Gaussian elimination with
    /// partial pivoting in the band, after an exact power-of-two equilibration of rows and
    /// columns (Ruiz's iteration): the raw matrix mixes 1/h³ and 1/h⁴ of neighbouring intervals
    /// and its condition number grows fast with their spread (7e8 for intervals 0.045 and 0.86
    /// side by side, about 1e3 after equilibration); pivoting on it unscaled loses several
    /// digits.
    fn solve(mut self, mut b: DMatrix<f64>) -> Result<DMatrix<f64>, PathError> {
        let size = self.size();
        let (row_scale, col_scale) = self.equilibration();
        for (r, &scale) in row_scale.iter().enumerate() {
            for c in self.band_of(r) {
                *self.at_mut(r, c) *= scale * col_scale[c];
            }
            b.row_mut(r).scale_mut(scale);
        }
        let reach = Self::LOWER + Self::UPPER;
        for j in 0..size {
            let last = (j + Self::LOWER).min(size - 1);
            let pivot = (j..=last)
                .max_by(|&p, &q| self.at(p, j).abs().total_cmp(&self.at(q, j).abs()))
                .unwrap_or(j);
            if self.at(pivot, j) == 0.0 {
                return Err(PathError::SingularSystem);
            }
            let end = (j + reach).min(size - 1);
            if pivot != j {
                for c in j..=end {
                    let (x, y) = (self.at(j, c), self.at(pivot, c));
                    *self.at_mut(j, c) = y;
                    *self.at_mut(pivot, c) = x;
                }
                b.swap_rows(j, pivot);
            }
            for r in j + 1..=last {
                let factor = self.at(r, j) / self.at(j, j);
                if factor == 0.0 {
                    continue;
                }
                for c in j + 1..=end {
                    *self.at_mut(r, c) -= factor * self.at(j, c);
                }
                for k in 0..b.ncols() {
                    b[(r, k)] -= factor * b[(j, k)];
                }
            }
        }
        for j in (0..size).rev() {
            let end = (j + reach).min(size - 1);
            for k in 0..b.ncols() {
                let tail: f64 = (j + 1..=end).map(|c| self.at(j, c) * b[(c, k)]).sum();
                b[(j, k)] = (b[(j, k)] - tail) / self.at(j, j);
            }
        }
        for (r, &scale) in col_scale.iter().enumerate() {
            b.row_mut(r).scale_mut(scale);
        }
        if b.iter().all(|v| v.is_finite()) {
            Ok(b)
        } else {
            Err(PathError::SingularSystem)
        }
    }

    /// Row and column factors, powers of two (so scaling is exact), that bring every row and
    /// column to an infinity norm near 1.
    fn equilibration(&self) -> (Vec<f64>, Vec<f64>) {
        let size = self.size();
        let mut rows = vec![1.0; size];
        let mut cols = vec![1.0; size];
        let power_of_two = |x: f64| 2f64.powi(x.log2().round() as i32);
        for _ in 0..20 {
            for (r, row) in rows.iter_mut().enumerate() {
                let norm = self
                    .band_of(r)
                    .map(|c| (self.at(r, c) * cols[c]).abs())
                    .fold(0.0, f64::max)
                    * *row;
                if norm > 0.0 {
                    *row *= power_of_two(1.0 / norm.sqrt());
                }
            }
            for (c, col) in cols.iter_mut().enumerate() {
                let norm = self
                    .band_of(c)
                    .map(|r| (rows[r] * self.at(r, c)).abs())
                    .fold(0.0, f64::max)
                    * *col;
                if norm > 0.0 {
                    *col *= power_of_two(1.0 / norm.sqrt());
                }
            }
        }
        (rows, cols)
    }
}

/// Joint `j` of waypoint `i`.
fn value_at<W: AsRef<[f64]>>(waypoints: &[W], i: usize, j: usize) -> f64 {
    waypoints[i].as_ref()[j]
}

/// The real roots in the open interval (0, 1) of the `order`-th derivative of Σ c_k σᵏ, sorted.
///
/// Recursive isolation: the roots of the next derivative split [0, 1] into stretches on which
/// this derivative is monotone, so each stretch holds at most one root, found by bisection.
/// The derivative of order 5 is a constant and has no isolated roots.
fn poly_roots_unit(c: &[f64; 6], order: usize) -> Vec<f64> {
    if order >= 5 {
        return Vec::new();
    }
    let mut breaks = vec![0.0];
    breaks.extend(poly_roots_unit(c, order + 1));
    breaks.push(1.0);
    let f = |s: f64| poly_derivative(c, order, s);
    let mut roots = Vec::new();
    for w in breaks.windows(2) {
        let (f0, f1) = (f(w[0]), f(w[1]));
        if f0 == 0.0 && w[0] > 0.0 {
            roots.push(w[0]);
        } else if f0 * f1 < 0.0 {
            roots.push(bisect(f, w[0], w[1]));
        }
    }
    roots.dedup();
    roots
}

/// A root of `f` in [a, b] where f(a) and f(b) have opposite signs (or one is zero), by
/// bisection to the last representable midpoint.
fn bisect(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa0 = f(a);
    if fa0 == 0.0 {
        return a;
    }
    let negative_at_a = fa0 < 0.0;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm < 0.0) == negative_at_a {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The default limit scan of [`Path::first_exit`]: `intervals` uniform samples of q and q′ for
/// each joint; a sign change of q′ between samples adds the extremum (found by bisection on q′)
/// as a candidate point; crossings are refined by bisection on q.
fn sampled_first_exit<P: Path + ?Sized>(
    path: &P,
    lower: &[f64],
    upper: &[f64],
    intervals: usize,
) -> Option<LimitExit> {
    let mut jet = Jet::new(path.dof());
    let mut at = |lambda: f64, j: usize, k: usize| {
        path.eval(lambda, &mut jet);
        jet.order(k)[j]
    };
    let mut exits = Vec::new();
    for j in 0..path.dof() {
        let mut points = Vec::with_capacity(intervals + 1);
        let mut prev = (0.0, at(0.0, j, 1));
        points.push((0.0, at(0.0, j, 0)));
        for s in 1..=intervals {
            let lambda = s as f64 / intervals as f64;
            let slope = at(lambda, j, 1);
            if prev.1 * slope < 0.0 {
                let extremum = bisect(|l| at(l, j, 1), prev.0, lambda);
                points.push((extremum, at(extremum, j, 0)));
            }
            points.push((lambda, at(lambda, j, 0)));
            prev = (lambda, slope);
        }
        let crossing = |a: f64, b: f64, limit: f64| bisect(|l| at(l, j, 0) - limit, a, b);
        exits.extend(exit_on_stretches(j, &points, lower[j], upper[j], crossing));
    }
    earliest(exits.into_iter())
}
