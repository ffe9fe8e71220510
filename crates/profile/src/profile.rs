//! Stage 3 — the profile as a function of time: segments, evaluation and sampling.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::limits::{check_distance, check_limit};
use crate::optimal::{optimal_half, optimal_phases};
use crate::recursive::{recursive_phases, recursive_plan, MAX_ORDER};
use crate::segment::{lay_out, Phase};
use crate::{Limits, ProfileError, Reached, Segment};

/// Most phases any profile has: 2⁴ − 1 for the recursive bounded-snap profile.
pub const MAX_SEGMENTS: usize = 15;

/// Which construction to use for a bounded-snap profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// The recursive construction of Nguyen, Ng & Chen (2008) used by the paper
    /// ([`crate::recursive`]): 15 phases, exists for every η and D.
    #[default]
    Recursive,
    /// The minimum-time profile ([`crate::optimal`]): 11 phases, exists while the velocity
    /// limit is inactive, |D| ≤ [`crate::optimal_max_distance`].
    Optimal,
    /// A free-form time law ([`crate::free`]): any number of pieces of constant snap, built from
    /// the snaps ([`Profile::from_snaps`]) or from an exact record ([`Profile::from_record`]),
    /// not from η.
    Free,
}

impl Kind {
    /// The name used on the command line and in files: `recursive` or `optimal`.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Recursive => "recursive",
            Kind::Optimal => "optimal",
            Kind::Free => "free",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A profile kind that is neither `recursive` nor `optimal`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("profile kind '{0}', expected 'recursive', 'optimal' or 'free'")]
pub struct ParseKindError(pub String);

impl FromStr for Kind {
    type Err = ParseKindError;

    fn from_str(text: &str) -> Result<Kind, ParseKindError> {
        match text.trim().to_ascii_lowercase().as_str() {
            "recursive" => Ok(Kind::Recursive),
            "optimal" => Ok(Kind::Optimal),
            "free" => Ok(Kind::Free),
            _ => Err(ParseKindError(text.to_string())),
        }
    }
}

/// Where the segments of a profile live: inline for the bounded-snap kinds (at most
/// [`MAX_SEGMENTS`], built without heap allocation), shared on the heap for a free-form law
/// (any number; a clone shares them).
// The inline variant is the larger on purpose: a bounded-snap profile is built without a heap
// allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub(crate) enum Segments {
    Inline {
        len: usize,
        segments: [Segment; MAX_SEGMENTS],
    },
    Heap(Arc<[Segment]>),
}

impl Segments {
    fn as_slice(&self) -> &[Segment] {
        match self {
            Segments::Inline { len, segments } => &segments[..*len],
            Segments::Heap(segments) => segments,
        }
    }
}

/// A rest-to-rest motion λ(t) from λ = 0 at t = 0 to λ = D at t = T_f.
///
/// The bounded-snap kinds are built once from the limits and the distance, in closed form (no
/// heap allocation; the segments live in a fixed array). D < 0 is a move backwards: the profile
/// of |D| mirrored, λ → −λ. A free-form law ([`Kind::Free`], [`crate::free`]) holds any number
/// of segments on the heap. Outside [0, T_f] the motion is at rest at 0 or D.
#[derive(Debug, Clone)]
pub struct Profile {
    pub(crate) kind: Kind,
    pub(crate) order: usize,
    pub(crate) distance: f64,
    pub(crate) duration: f64,
    pub(crate) reached: Reached,
    pub(crate) peaks: [f64; MAX_ORDER],
    pub(crate) segments: Segments,
}

impl Profile {
    /// The profile of the given kind for limits η and distance D (units; any finite D ≠ 0).
    pub fn new(kind: Kind, limits: Limits, distance: f64) -> Result<Profile, ProfileError> {
        match kind {
            Kind::Recursive => Profile::recursive(limits, distance),
            Kind::Optimal => Profile::optimal(limits, distance),
            Kind::Free => Err(ProfileError::FreeFromLimits),
        }
    }

    /// The recursive bounded-snap profile (15 phases) of the paper.
    pub fn recursive(limits: Limits, distance: f64) -> Result<Profile, ProfileError> {
        limits.validate()?;
        Profile::recursive_of_order(&limits.to_array(), distance)
    }

    /// The recursive trapezoidal velocity profile (3 phases): |λ̇| ≤ v, λ̈ ∈ {+a, 0, −a}.
    pub fn trapezoid(v: f64, a: f64, distance: f64) -> Result<Profile, ProfileError> {
        check_limit("v", "velocity |λ̇|", v)?;
        check_limit("a", "acceleration |λ̈|", a)?;
        Profile::recursive_of_order(&[v, a], distance)
    }

    /// The recursive S-curve (7 phases): |λ̇| ≤ v, |λ̈| ≤ a, λ⃛ ∈ {+j, 0, −j}.
    pub fn s_curve(v: f64, a: f64, j: f64, distance: f64) -> Result<Profile, ProfileError> {
        check_limit("v", "velocity |λ̇|", v)?;
        check_limit("a", "acceleration |λ̈|", a)?;
        check_limit("j", "jerk |λ⃛|", j)?;
        Profile::recursive_of_order(&[v, a, j], distance)
    }

    /// The minimum-time bounded-snap profile (11 phases), or
    /// [`ProfileError::OptimalNotFinite`] when |D| exceeds [`crate::optimal_max_distance`].
    pub fn optimal(limits: Limits, distance: f64) -> Result<Profile, ProfileError> {
        limits.validate()?;
        check_distance(distance)?;
        let x = distance.abs();
        let half =
            optimal_half(&limits, x).map_err(|max_distance| ProfileError::OptimalNotFinite {
                distance: x,
                v: limits.v,
                max_distance,
            })?;
        check_duration(&limits.to_array(), distance, 2.0 * half.half_duration)?;
        let phases = optimal_phases(&half, &limits);
        let reached = Reached {
            v: half.velocity_peak >= limits.v,
            a: half.accel_peak >= limits.a,
            j: half.jerk_peak >= limits.j,
        };
        let peaks = [
            half.velocity_peak,
            half.accel_peak,
            half.jerk_peak,
            limits.s,
        ];
        Ok(Profile::from_phases(
            Kind::Optimal,
            4,
            distance,
            2.0 * half.half_duration,
            reached,
            peaks,
            &phases,
        ))
    }

    fn recursive_of_order(limits: &[f64], distance: f64) -> Result<Profile, ProfileError> {
        check_distance(distance)?;
        let plan = recursive_plan(limits, distance.abs());
        check_duration(limits, distance, plan.duration)?;
        let mut phases = [Phase::default(); MAX_SEGMENTS];
        let count = recursive_phases(&plan, &mut phases);
        let reached = Reached {
            v: plan.reached[0],
            a: plan.reached[1],
            j: plan.reached[2],
        };
        Ok(Profile::from_phases(
            Kind::Recursive,
            plan.order,
            distance,
            plan.duration,
            reached,
            plan.peaks,
            &phases[..count],
        ))
    }

    fn from_phases(
        kind: Kind,
        order: usize,
        distance: f64,
        duration: f64,
        reached: Reached,
        peaks: [f64; MAX_ORDER],
        phases: &[Phase],
    ) -> Profile {
        let mut segments = [Segment::default(); MAX_SEGMENTS];
        lay_out(order, phases, &mut segments);
        if distance < 0.0 {
            for segment in &mut segments[..phases.len()] {
                segment.snap = 0.0 - segment.snap;
                segment.start = segment.start.map(|x| 0.0 - x);
            }
        }
        Profile {
            kind,
            order,
            distance,
            duration,
            reached,
            peaks,
            segments: Segments::Inline {
                len: phases.len(),
                segments,
            },
        }
    }

    /// The construction used.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// Number of bounded derivatives: 4 (bounded snap), 3 (S-curve) or 2 (trapezoid).
    pub fn order(&self) -> usize {
        self.order
    }

    /// The distance D (units, signed).
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// Total duration T_f, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Which of the limits v, a, j the profile reaches.
    pub fn reached(&self) -> Reached {
        self.reached
    }

    /// Peak magnitudes [max|λ̇|, max|λ̈|, max|λ⃛|, max|λ⁗|] in units/s … units/s⁴; entries above
    /// the order are 0, and the entry of the highest bounded derivative is its limit.
    pub fn peaks(&self) -> [f64; 4] {
        self.peaks
    }

    /// The phases in time order (15 recursive, 11 optimal, 7 S-curve, 3 trapezoid), including
    /// those of zero duration, so that phase i always plays the same role. Each segment holds
    /// its start state; [`Segment::end`] gives the state just before the next switch.
    pub fn segments(&self) -> &[Segment] {
        self.segments.as_slice()
    }

    /// [λ, λ̇, λ̈, λ⃛, λ⁗] at time `t` (s): units, units/s … units/s⁴.
    ///
    /// At a switch time the values after the switch are returned (the snap, and for the lower
    /// orders the highest derivative, are right-continuous). Before 0 the result is rest at 0,
    /// from T_f on rest at D; a NaN time gives NaN values.
    pub fn eval(&self, t: f64) -> [f64; 5] {
        if t.is_nan() {
            return [f64::NAN; 5];
        }
        if t < 0.0 {
            return [0.0; 5];
        }
        if t >= self.duration {
            return [self.distance, 0.0, 0.0, 0.0, 0.0];
        }
        let segments = self.segments();
        let index = segments.partition_point(|s| s.t0 <= t).saturating_sub(1);
        let segment = &segments[index];
        segment.state_at(t - segment.t0)
    }

    /// Number of samples [`Profile::sample_into`] writes at `rate_hz`: ⌈T_f·rate⌉ + 1, or
    /// `None` when the rate is not finite and positive or the count exceeds [`MAX_SAMPLES`].
    pub fn sample_count(&self, rate_hz: f64) -> Option<usize> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return None;
        }
        let count = (self.duration * rate_hz).ceil() + 1.0;
        if count <= MAX_SAMPLES as f64 {
            Some(count as usize)
        } else {
            None
        }
    }

    /// Samples [λ, λ̇, λ̈, λ⃛, λ⁗] at t_k = k/rate_hz, k = 0 ..= ⌈T_f·rate_hz⌉, into `out`
    /// (cleared first; it grows once, with no allocation per sample). The last sample is at or
    /// after T_f, at rest at D. When [`Profile::sample_count`] is `None` (rate not finite and
    /// positive, or absurdly many samples) or the memory cannot be reserved, `out` is left
    /// empty.
    pub fn sample_into(&self, rate_hz: f64, out: &mut Vec<[f64; 5]>) {
        out.clear();
        let Some(count) = self.sample_count(rate_hz) else {
            return;
        };
        if out.try_reserve(count).is_err() {
            return;
        }
        let segments = self.segments();
        let mut index = 0;
        for k in 0..count {
            let t = k as f64 / rate_hz;
            let sample = if t >= self.duration {
                [self.distance, 0.0, 0.0, 0.0, 0.0]
            } else {
                while index + 1 < segments.len() && segments[index + 1].t0 <= t {
                    index += 1;
                }
                let segment = &segments[index];
                segment.state_at(t - segment.t0)
            };
            out.push(sample);
        }
    }
}

/// Most samples [`Profile::sample_into`] writes (40 bytes each: 160 MB; ≈ 600 MB as CSV): above it the rate asks
/// for more than any use of a profile needs, and [`Profile::sample_count`] is `None`.
pub const MAX_SAMPLES: usize = 4_000_000;

/// T_f of the recursive bounded-snap profile without building it (s): the paper's T_f(η), for
/// optimisers that need it many times.
pub fn duration(limits: Limits, distance: f64) -> Result<f64, ProfileError> {
    limits.validate()?;
    check_distance(distance)?;
    let eta = limits.to_array();
    let t_f = crate::recursive::recursive_duration(&eta, distance.abs());
    check_duration(&eta, distance, t_f)?;
    Ok(t_f)
}

/// A finite, positive T_f, or [`ProfileError::OutOfRange`] naming the input (`limits` is η or
/// its first two or three entries for the lower orders; missing ones print as ∞).
fn check_duration(limits: &[f64], distance: f64, duration: f64) -> Result<(), ProfileError> {
    if duration.is_finite() && duration > 0.0 {
        return Ok(());
    }
    let limit = |i: usize| limits.get(i).copied().unwrap_or(f64::INFINITY);
    Err(ProfileError::OutOfRange {
        distance,
        v: limit(0),
        a: limit(1),
        j: limit(2),
        s: limit(3),
        duration,
    })
}
