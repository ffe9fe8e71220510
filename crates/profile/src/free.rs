//! Free-form time laws and the exact record of any profile.
//!
//! # The free-form law
//!
//! λ(t) is the output of a chain of four integrators started at rest, driven by a piecewise
//! constant snap σ_k on pieces of durations h_k:
//!
//! ```text
//! x = [λ, λ̇, λ̈, λ⃛],   ẋ = [λ̇, λ̈, λ⃛, σ_k]   on piece k,   x(0) = 0,   x(T) = [D, 0, 0, 0]
//! ```
//!
//! so λ is C³ and piecewise quartic, the smoothness class of every bounded-snap profile, but each
//! piece has its own snap: the bounded-snap profiles are the special case of 15 pieces with
//! σ ∈ {+s, 0, −s}. [`Profile::from_pieces`] (and [`Profile::from_snaps`] for equal pieces)
//! integrates the chain exactly and checks that it ends at rest.
//!
//! # The record
//!
//! [`TimeLaw`] is an exact, serialisable description of any profile: the breakpoints and, per
//! piece, [λ, λ̇, λ̈, λ⃛] at its start and its snap, so that another program evaluates λ(t) and its
//! derivatives with the Taylor polynomial of [`Segment`] and nothing else.
//! [`Profile::to_record`] writes it, [`Profile::from_record`] reads it back (validated: finite,
//! ordered breakpoints, continuous λ … λ⃛ across every breakpoint, rest to rest), and the round
//! trip gives the same start times, start states and snaps bit for bit (a duration is then the
//! difference of two breakpoints, equal to the original to rounding), so the same λ(t) at every
//! t.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::profile::Segments;
use crate::{Kind, Profile, ProfileError, Reached, Segment};

/// Relative tolerance of the continuity and rest checks: a jump in derivative i is accepted
/// when it is at most this times the largest |derivative i| over the law (rounding of the
/// integration; a genuine discontinuity is many orders larger).
pub const CONTINUITY_TOLERANCE: f64 = 1e-9;

/// Most pieces of a time-law record ([`Profile::from_record`]): as many as a plan may have
/// samples (`flextraj::limits::MAX_PLAN_SAMPLES`), so that every law the optimiser can write
/// reads back, while a record of 10⁹ pieces is refused before its profile is built.
pub const MAX_RECORD_PIECES: usize = 1_000_000;

/// One piece of a [`TimeLaw`]: constant snap from its start state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Piece {
    /// [λ, λ̇, λ̈, λ⃛] at the start of the piece (right-hand limits), units … units/s³.
    pub start: [f64; 4],
    /// The snap λ⁗ on the piece, units/s⁴.
    pub snap: f64,
}

/// The exact record of a profile (module doc): piece k runs over
/// `[breakpoints[k], breakpoints[k + 1]]` with state
/// λ(t₀ + τ) = λ + λ̇ τ + λ̈ τ²/2 + λ⃛ τ³/6 + σ τ⁴/24 and its derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeLaw {
    /// How the law was built: `recursive`, `optimal` or `free`.
    pub kind: Kind,
    /// The distance D = λ(T_f).
    pub distance: f64,
    /// T_f, s (the last breakpoint).
    pub duration: f64,
    /// The limits of a bounded-snap law that it reaches (absent for a free-form law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reached: Option<Reached>,
    /// Switch times t₀ = 0 ≤ t₁ ≤ … ≤ t_M = T_f, s (M + 1 values for M pieces).
    pub breakpoints: Vec<f64>,
    /// The M pieces in time order.
    pub pieces: Vec<Piece>,
}

fn law_error(item: impl Into<String>, value: f64, expected: impl Into<String>) -> ProfileError {
    ProfileError::TimeLaw {
        item: item.into(),
        value,
        expected: expected.into(),
    }
}

const NAMES: [&str; 4] = ["λ", "λ̇", "λ̈", "λ⃛"];

/// Largest |λ^(i)| over the segments, i = 1 … 4, exactly: each derivative is a polynomial of
/// degree ≤ 3 on a piece, its extrema are at the ends or where the next derivative vanishes.
pub(crate) fn derivative_peaks(segments: &[Segment]) -> [f64; 4] {
    let mut peaks = [0.0f64; 4];
    for s in segments {
        let [_, _, a, j] = s.start;
        let e = s.end();
        for (i, p) in peaks.iter_mut().take(3).enumerate() {
            *p = p.max(s.start[i + 1].abs()).max(e[i + 1].abs());
        }
        peaks[3] = peaks[3].max(s.snap.abs());
        // λ̈ extremum where λ⃛ = j + σ τ = 0.
        if s.snap != 0.0 {
            let tau = -j / s.snap;
            if tau > 0.0 && tau < s.duration {
                peaks[1] = peaks[1].max(s.state_at(tau)[2].abs());
            }
        }
        // λ̇ extrema where λ̈ = a + j τ + σ τ²/2 = 0.
        for tau in quadratic_roots(0.5 * s.snap, j, a) {
            if tau > 0.0 && tau < s.duration {
                peaks[0] = peaks[0].max(s.state_at(tau)[1].abs());
            }
        }
    }
    peaks
}

/// Real roots of c2 x² + c1 x + c0 (NaN for a missing one).
fn quadratic_roots(c2: f64, c1: f64, c0: f64) -> [f64; 2] {
    if c2 == 0.0 {
        return if c1 == 0.0 {
            [f64::NAN; 2]
        } else {
            [-c0 / c1, f64::NAN]
        };
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return [f64::NAN; 2];
    }
    let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
    if q == 0.0 {
        return [0.0, f64::NAN];
    }
    [q / c2, c0 / q]
}

/// Checks that `segments` (laid end to end) start at rest, are continuous in λ … λ⃛ and end at
/// rest, to [`CONTINUITY_TOLERANCE`] of each derivative's scale; returns the end state.
fn check_chain(segments: &[Segment]) -> Result<[f64; 5], ProfileError> {
    let mut scale = [0.0f64; 4];
    for s in segments {
        let e = s.end();
        for i in 0..4 {
            scale[i] = scale[i].max(s.start[i].abs()).max(e[i].abs());
        }
    }
    let tol = scale.map(|x| CONTINUITY_TOLERANCE * x + f64::MIN_POSITIVE);
    let first = &segments[0];
    for i in 0..4 {
        if first.start[i].abs() > tol[i] {
            return Err(law_error(
                format!("piece 0 start {}", NAMES[i]),
                first.start[i],
                "0: a time law starts at rest at λ = 0",
            ));
        }
    }
    for (k, pair) in segments.windows(2).enumerate() {
        let e = pair[0].end();
        for i in 0..4 {
            if (pair[1].start[i] - e[i]).abs() > tol[i] {
                return Err(law_error(
                    format!("piece {} start {}", k + 1, NAMES[i]),
                    pair[1].start[i],
                    format!(
                        "{} (the end of piece {k}): λ … λ⃛ are continuous, to {:e} of their \
                         largest magnitude",
                        e[i], CONTINUITY_TOLERANCE
                    ),
                ));
            }
        }
    }
    let last = segments.len() - 1;
    let end = segments[last].end();
    for i in 1..4 {
        if end[i].abs() > tol[i] {
            return Err(law_error(
                format!("piece {last} end {}", NAMES[i]),
                end[i],
                "0: a time law ends at rest",
            ));
        }
    }
    if !(end[0].is_finite() && end[0] != 0.0) {
        return Err(law_error(
            "distance λ(T_f)",
            end[0],
            "a finite nonzero distance",
        ));
    }
    Ok(end)
}

/// Checks that λ moves one way only, from 0 to its distance D: sign(D)·λ̇ ≥ 0 everywhere (to
/// [`CONTINUITY_TOLERANCE`] of the largest |λ̇|), which keeps λ within [0, D]. Exact: on a piece
/// λ̇ is a cubic, its minima are at the piece's ends or where λ̈ vanishes.
fn check_monotone(segments: &[Segment], distance: f64) -> Result<(), ProfileError> {
    let sign = distance.signum();
    let peak = derivative_peaks(segments)[0];
    let tol = CONTINUITY_TOLERANCE * peak + f64::MIN_POSITIVE;
    for (k, s) in segments.iter().enumerate() {
        let [_, _, a, j] = s.start;
        let mut worst = (sign * s.start[1], 0.0);
        let mut consider = |tau: f64| {
            if tau > 0.0 && tau <= s.duration {
                let v = sign * s.state_at(tau)[1];
                if v < worst.0 {
                    worst = (v, tau);
                }
            }
        };
        consider(s.duration);
        for tau in quadratic_roots(0.5 * s.snap, j, a) {
            consider(tau);
        }
        if worst.0 < -tol {
            let (lo, hi) = lambda_range(segments);
            let (d_lo, d_hi) = if distance > 0.0 {
                (0.0, distance)
            } else {
                (distance, 0.0)
            };
            let leaves = if lo < d_lo - tol.max(1e-12) || hi > d_hi + tol.max(1e-12) {
                format!(
                    "; this law takes λ over [{}, {}], outside [{}, {}] (off the path)",
                    short(lo),
                    short(hi),
                    short(d_lo),
                    short(d_hi)
                )
            } else {
                String::new()
            };
            return Err(law_error(
                format!("piece {k} λ̇ (at t = {:.6} s)", s.t0 + worst.1),
                sign * worst.0,
                format!(
                    "{} 0: a time law moves one way along the path, λ from 0 to its distance \
                     {} without turning back{leaves}",
                    if sign > 0.0 { "≥" } else { "≤" },
                    short(distance)
                ),
            ));
        }
    }
    Ok(())
}

/// `x` to six decimals, without trailing zeros (`3`, `-0.5`, `0.999999`).
fn short(x: f64) -> String {
    let t = format!("{x:.6}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.into()
    }
}

/// The smallest and largest λ over the pieces (their ends and eight points inside each), for
/// a message.
fn lambda_range(segments: &[Segment]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in segments {
        for i in 0..=8 {
            let x = s.state_at(s.duration * f64::from(i) / 8.0)[0];
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    (lo, hi)
}

impl Profile {
    /// The free-form law driven from rest by snap `snaps[k]` over a piece of `durations[k]` s
    /// (module doc), integrated exactly. It must end at rest (λ̇, λ̈, λ⃛ within
    /// [`CONTINUITY_TOLERANCE`] of their largest magnitude); its distance is where it ends.
    ///
    /// Errors ([`ProfileError::TimeLaw`]): no pieces, lengths that differ, a duration that is not
    /// finite and > 0, a snap that is not finite, an end not at rest or at λ = 0.
    pub fn from_pieces(durations: &[f64], snaps: &[f64]) -> Result<Profile, ProfileError> {
        if snaps.is_empty() {
            return Err(law_error("number of pieces", 0.0, "at least one piece"));
        }
        if durations.len() != snaps.len() {
            return Err(law_error(
                "number of durations",
                durations.len() as f64,
                format!("one per snap ({})", snaps.len()),
            ));
        }
        let mut segments = Vec::with_capacity(snaps.len());
        let mut t0 = 0.0;
        let mut state = [0.0; 4];
        for (k, (&h, &snap)) in durations.iter().zip(snaps).enumerate() {
            if !(h.is_finite() && h > 0.0) {
                return Err(law_error(
                    format!("duration of piece {k}"),
                    h,
                    "a finite duration > 0 s",
                ));
            }
            if !snap.is_finite() {
                return Err(law_error(
                    format!("snap of piece {k}"),
                    snap,
                    "a finite snap",
                ));
            }
            let s = Segment {
                t0,
                duration: h,
                snap,
                start: state,
            };
            let e = s.end();
            state = [e[0], e[1], e[2], e[3]];
            t0 += h;
            segments.push(s);
        }
        check_chain(&segments)?;
        Ok(Profile::free_of(Kind::Free, None, segments))
    }

    /// [`Profile::from_pieces`] with M equal pieces of `interval` s.
    pub fn from_snaps(interval: f64, snaps: &[f64]) -> Result<Profile, ProfileError> {
        let durations = vec![interval; snaps.len()];
        Profile::from_pieces(&durations, snaps)
    }

    /// A profile holding `segments` on the heap (validated by the caller).
    fn free_of(kind: Kind, reached: Option<Reached>, segments: Vec<Segment>) -> Profile {
        let last = segments[segments.len() - 1];
        let peaks = derivative_peaks(&segments);
        Profile {
            kind,
            order: 4,
            distance: last.end()[0],
            duration: last.t0 + last.duration,
            reached: reached.unwrap_or_default(),
            peaks,
            segments: Segments::Heap(Arc::from(segments)),
        }
    }

    /// The same motion run `c` times faster, λ_c(t) = λ(c t) (c finite and > 0): durations
    /// divided by c, derivative i multiplied by cⁱ. A bounded-snap profile stays inline (no
    /// allocation) and equals the profile of η scaled by (c, c², c³, c⁴) up to rounding.
    pub fn time_scaled(&self, c: f64) -> Result<Profile, ProfileError> {
        if !(c.is_finite() && c > 0.0) {
            return Err(law_error("time scale c", c, "a finite value > 0"));
        }
        let powers = [1.0, c, c * c, c * c * c];
        let c4 = powers[2] * powers[2];
        let scale = |s: &Segment| Segment {
            t0: s.t0 / c,
            duration: s.duration / c,
            snap: s.snap * c4,
            start: [
                s.start[0],
                s.start[1] * powers[1],
                s.start[2] * powers[2],
                s.start[3] * powers[3],
            ],
        };
        let segments = match &self.segments {
            Segments::Inline { len, segments } => {
                let mut out = *segments;
                for s in &mut out[..*len] {
                    *s = scale(s);
                }
                Segments::Inline {
                    len: *len,
                    segments: out,
                }
            }
            Segments::Heap(segments) => Segments::Heap(segments.iter().map(scale).collect()),
        };
        let p = self.peaks;
        Ok(Profile {
            kind: self.kind,
            order: self.order,
            distance: self.distance,
            duration: self.duration / c,
            reached: self.reached,
            peaks: [p[0] * c, p[1] * powers[2], p[2] * powers[3], p[3] * c4],
            segments,
        })
    }

    /// The exact record of this profile (module doc): every segment, those of zero duration
    /// included, so that piece i plays the same role as [`Profile::segments`]`[i]`.
    pub fn to_record(&self) -> TimeLaw {
        let segments = self.segments();
        let mut breakpoints: Vec<f64> = segments.iter().map(|s| s.t0).collect();
        breakpoints.push(self.duration);
        TimeLaw {
            kind: self.kind,
            distance: self.distance,
            duration: self.duration,
            reached: (self.kind != Kind::Free).then_some(self.reached),
            breakpoints,
            pieces: segments
                .iter()
                .map(|s| Piece {
                    start: s.start,
                    snap: s.snap,
                })
                .collect(),
        }
    }

    /// The profile of a record (module doc), validated: at least one piece, one more breakpoint
    /// than pieces, breakpoints finite, from 0, non-decreasing, ending at `duration`, with at
    /// least one piece of positive duration; finite states and snaps; λ … λ⃛ continuous across
    /// every breakpoint and at rest at both ends (to [`CONTINUITY_TOLERANCE`]); `distance` the
    /// end of the last piece; λ moving one way only (sign(D)·λ̇ ≥ 0 everywhere, to
    /// [`CONTINUITY_TOLERANCE`] of the largest |λ̇|), so that λ stays within [0, D] — a law that
    /// leaves the path (0 → 3 → 1) or turns back on it is refused; at most
    /// [`MAX_RECORD_PIECES`] pieces. The stored start states are kept as given, so
    /// `Profile::from_record(&p.to_record())` has the start times, states and snaps of `p` bit
    /// for bit, and evaluates to the same values everywhere.
    ///
    /// Only C³ laws (every profile of order 4) have a record that passes: the trapezoid and the
    /// S-curve jump in their highest derivative.
    pub fn from_record(record: &TimeLaw) -> Result<Profile, ProfileError> {
        let m = record.pieces.len();
        if m == 0 {
            return Err(law_error("number of pieces", 0.0, "at least one piece"));
        }
        if m > MAX_RECORD_PIECES {
            return Err(law_error(
                "number of pieces",
                m as f64,
                format!(
                    "at most {MAX_RECORD_PIECES} (flextraj_profile::MAX_RECORD_PIECES, the most \
                     samples of a plan)"
                ),
            ));
        }
        if record.breakpoints.len() != m + 1 {
            return Err(law_error(
                "number of breakpoints",
                record.breakpoints.len() as f64,
                format!("one more than the pieces ({})", m + 1),
            ));
        }
        let b = &record.breakpoints;
        if b[0] != 0.0 {
            return Err(law_error("breakpoint 0", b[0], "0 s"));
        }
        for k in 0..m {
            if !(b[k + 1].is_finite() && b[k + 1] >= b[k]) {
                return Err(law_error(
                    format!("breakpoint {}", k + 1),
                    b[k + 1],
                    format!("a finite time ≥ breakpoint {k} ({} s)", b[k]),
                ));
            }
        }
        // Finite by the loop above.
        if b[m] <= 0.0 {
            return Err(law_error("last breakpoint", b[m], "a duration > 0 s"));
        }
        if (record.duration - b[m]).abs() > 1e-12 * b[m] {
            return Err(law_error(
                "duration",
                record.duration,
                format!("the last breakpoint, {} s", b[m]),
            ));
        }
        let mut segments = Vec::with_capacity(m);
        for (k, piece) in record.pieces.iter().enumerate() {
            for (i, x) in piece.start.iter().enumerate() {
                if !x.is_finite() {
                    return Err(law_error(
                        format!("piece {k} start {}", NAMES[i]),
                        *x,
                        "a finite value",
                    ));
                }
            }
            if !piece.snap.is_finite() {
                return Err(law_error(
                    format!("piece {k} snap"),
                    piece.snap,
                    "a finite value",
                ));
            }
            segments.push(Segment {
                t0: b[k],
                duration: b[k + 1] - b[k],
                snap: piece.snap,
                start: piece.start,
            });
        }
        let end = check_chain(&segments)?;
        let tol = CONTINUITY_TOLERANCE * end[0].abs();
        if record.distance.is_nan() || (record.distance - end[0]).abs() > tol {
            return Err(law_error(
                "distance",
                record.distance,
                format!("the end of the last piece, λ = {}", end[0]),
            ));
        }
        check_monotone(&segments, end[0])?;
        let mut profile = Profile::free_of(record.kind, record.reached, segments);
        profile.distance = record.distance;
        profile.duration = record.duration;
        Ok(profile)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots_are_roots() {
        for (c2, c1, c0) in [(1.0, -3.0, 2.0), (0.5, 0.0, -2.0), (0.0, 2.0, -1.0)] {
            for x in quadratic_roots(c2, c1, c0)
                .into_iter()
                .filter(|x| !x.is_nan())
            {
                assert!(
                    (c2 * x * x + c1 * x + c0).abs() < 1e-12,
                    "{c2} {c1} {c0}: {x}"
                );
            }
        }
        assert!(quadratic_roots(1.0, 0.0, 1.0).iter().all(|x| x.is_nan()));
    }
}
