//! Resource limits: every size that is computed from user input (samples, waypoints, intervals,
//! periods, trials, output bytes) is checked against one of these constants *before* anything is
//! allocated or any long loop starts, and a violation is a [`LimitError`] that names the input,
//! the size it would have needed and the limit.
//!
//! The limits are set one to three orders of magnitude above every use the project knows of (the
//! case study plans 11,241 samples of 36 numbers; the paper's testbed moves hold 601 samples), so
//! that they stop only runaway input — a rate of 1e6 Hz, η of 1e-300, 10⁹ periods — and never a
//! real run. What each one bounds, and why that figure:
//!
//! | constant | bounds | memory / time at the limit |
//! |---|---|---|
//! | [`MAX_PLAN_SAMPLES`] | rows of a plan, ⌈T_f·rate⌉ + 1 (+ settling rows) | ≈ 60 doubles a row: 0.5 GB, about 2 s to sample |
//! | [`MIN_PLAN_INTERVALS`] | intervals of a plan over its motion, ⌈T_f·rate⌉ | — (below it the samples cannot represent the motion) |
//! | [`MAX_WAYPOINTS`] | waypoints of a path | fit linear, ≈ 17 ms and 0.2 MB a random waypoint: ≈ 35 s |
//! | [`MAX_OUTPUT_BYTES`] | bytes of one output file estimated before it is formatted | 2 GiB |
//! | [`MAX_SIM_STEPS`] | integration steps of a simulation, intervals × substeps | ≈ 10 min at 2 µs a step |
//! | [`MAX_PROFILE_SAMPLES`] | samples of `profile --out` | 160 MB, ≈ 600 MB of CSV |
//! | [`MAX_TIME_LAW_PIECES`] | pieces of a time-law record (`plan --time-law`, a report's `timelaw.json`) | 48 MB |
//! | [`MAX_TRIALS`] | trials of a robustness analysis (Monte Carlo) | ≈ 17 h at 0.6 s a trial (the case study's 1,000: 5 min) |
//! | [`MAX_MIN_SNAP_PERIODS`] | `min_snap_periods` of the bounded-snap search | a motion of ≥ 8 such phases: 200 s at 400 Hz |
//! | [`MAX_SWEEP_POINTS`] | points of a sweep, and the values of one grid field (`steps`, `values`), checked before the list is made | 80 MB of inputs per field |
//! | [`MAX_GRAVITY`] | each component of `robot.gravity` | 100 g |
//! | [`MAX_MESSAGE_CHARS`] | characters of an error message ([`bounded_message`]) | — |
//! | [`testbed::MAX_RECORD_SAMPLES`] | samples of a testbed move or multisine command | 100 million doubles |
//! | [`testbed::MAX_TRIAL_SAMPLES`] | trials × samples of the testbed's noisy RMSE | ≈ 10 s |
//! | [`testbed::MAX_HARMONICS`] | lines of a multisine | — |
//! | [`testbed::MAX_DESIGN_WORK`] | samples per period × lines, the work of a multisine design | ≈ 10 s |
//! | [`testbed::MAX_GRID_POINTS`] | points of a mismatch grid (ω factors × ζ factors) | — |
//! | [`testbed::MAX_GRID_SAMPLES`] | samples a mismatch grid simulates (points × trials × move samples) | ≈ 100 s |
//!
//! The testbed's limits live in its own crate (which the library depends on) and are re-exported
//! here, so that this module is the one place that lists them all.

pub use flextraj_profile::MAX_RECORD_PIECES as MAX_TIME_LAW_PIECES;
pub use flextraj_profile::MAX_SAMPLES as MAX_PROFILE_SAMPLES;
/// The testbed crate's limits.
pub mod testbed {
    pub use flextraj_testbed::limits::*;
    pub use flextraj_testbed::mismatch::{MAX_GRID_POINTS, MAX_GRID_SAMPLES};
}

/// Most rows a plan may hold: ⌈T_f·rate⌉ + 1, plus the rows a motor with b_l > 0 needs to
/// settle. At 400 Hz this is 83 minutes of motion; a plan row holds ≈ 6n + 8 doubles (n joints),
/// so the limit is ≈ 0.5 GB for the 7-joint arm.
pub const MAX_PLAN_SAMPLES: usize = 1_000_000;

/// Fewest control intervals ⌈T_f·rate⌉ over the motion of a plan. With fewer, one hold of the
/// zero-order-held command spans a large part of the motion: the samples cannot represent it
/// (`--rate 0.001` for a 28 s motion gives 2 samples and a compensated command of 292,847 rad),
/// so a plan with fewer is an error, never a result.
pub const MIN_PLAN_INTERVALS: usize = 20;

/// Most waypoints of a path. Path construction and the fit of the path dynamics are linear in
/// the number of waypoints, but a waypoint of a fast-varying path costs ≈ 17 ms and 0.2 MB of
/// fitted interpolants (measured, see [`crate::pathdyn`]), so this bounds that work to about
/// half a minute.
pub const MAX_WAYPOINTS: usize = 2_000;

/// Most bytes one output file may take, estimated from its row count and width before it is
/// formatted (a plan's CSV row is ≈ 25 bytes a number).
pub const MAX_OUTPUT_BYTES: u64 = 2 << 30;

/// Most integration steps of one simulation: control intervals over T_f + settle times substeps
/// per interval. At ≈ 2 µs a step for the 7-joint arm this is about ten minutes; the case study
/// takes 0.45 million.
pub const MAX_SIM_STEPS: u64 = 300_000_000;

/// Most trials of one robustness analysis. A trial simulates every command of the case (0.6 s
/// of one core for the case study's three commands over 38 s): 100,000 trials are about 17 hours
/// on one core, a hundred times the 1,000 of the measured run.
pub const MAX_TRIALS: usize = 100_000;

/// Largest `min_snap_periods` (shortest snap phase of the bounded-snap optimum, control
/// periods). A bounded-snap profile has eight snap phases, so the motion lasts at least
/// 8 k / rate: 200 s at 400 Hz for the limit, 25 times the slowest known use (k = 4 gives
/// 11.34 s). Beyond it the search only slows the motion down, and at 10⁹ it does not end.
pub const MAX_MIN_SNAP_PERIODS: f64 = 10_000.0;

/// Most points of one sweep, and most values of one field of a grid (`steps` or `values`),
/// checked before any list of values is made.
pub const MAX_SWEEP_POINTS: usize = 10_000_000;

/// Largest magnitude of a component of `robot.gravity`, m/s²: a hundred times Earth's, far above
/// any ground test, and far below where ½ g t² and the weights stop being finite.
pub const MAX_GRAVITY: f64 = 1_000.0;

/// Most characters of an error message: longer ones (a value of 3 MB echoed by a parser) keep
/// their beginning, which names the input, and their end, which says what was expected, with
/// the count of the characters left out ([`bounded_message`]).
pub const MAX_MESSAGE_CHARS: usize = 2_000;

/// `text` cut to at most about [`MAX_MESSAGE_CHARS`] characters: the first 1,400 and the last
/// 400, joined by `… (N more characters) …`. Shorter texts are returned as they are.
pub fn bounded_message(text: &str) -> String {
    let count = text.chars().count();
    if count <= MAX_MESSAGE_CHARS {
        return text.to_owned();
    }
    let (head, tail) = (1_400, 400);
    let start: String = text.chars().take(head).collect();
    let end: String = text.chars().skip(count - tail).collect();
    format!("{start}… ({} more characters) …{end}", count - head - tail)
}

/// `text` cut to its first `max_chars` characters followed by `… (N more characters)` when it
/// is longer: a value quoted in a message (a list of 100,000 waypoints) without its bulk.
pub fn abridged(text: &str, max_chars: usize) -> String {
    let count = text.chars().count();
    if count <= max_chars {
        return text.to_owned();
    }
    let start: String = text.chars().take(max_chars).collect();
    format!("{start}… ({} more characters)", count - max_chars)
}

/// The message of an error and its causes (`levels`, outermost first), joined by ": " as the
/// command line prints them, without repeats — a cause that its parent's message already ends
/// with, or a prefix said twice in a row ("time law: time law: …") — and bounded
/// ([`bounded_message`]).
pub fn error_message(levels: impl IntoIterator<Item = String>) -> String {
    let mut text = String::new();
    for level in levels {
        if text.is_empty() {
            text = level;
        } else if !text.ends_with(&level) {
            text.push_str(": ");
            text.push_str(&level);
        }
    }
    let mut parts: Vec<&str> = Vec::new();
    for part in text.split(": ") {
        if parts.last() != Some(&part) {
            parts.push(part);
        }
    }
    bounded_message(&parts.join(": "))
}

/// The message of `error` and its chain of sources ([`error_message`]).
pub fn chain_message(error: &(dyn std::error::Error + 'static)) -> String {
    let mut levels = vec![error.to_string()];
    let mut cause = error.source();
    while let Some(c) = cause {
        levels.push(c.to_string());
        cause = c.source();
    }
    error_message(levels)
}

/// Checks a number of robustness trials against [`MAX_TRIALS`] (and ≥ 1), before any is run.
pub fn trials(trials: usize, input: &str) -> Result<usize, LimitError> {
    if trials == 0 {
        return Err(LimitError::below(
            format!("{input} = 0"),
            "trials",
            0.0,
            1,
            "MAX_TRIALS",
            "expected at least 1 trial",
        ));
    }
    at_most(trials as f64, MAX_TRIALS as u64, || {
        LimitError::above(
            format!("{input} = {trials}"),
            "trials",
            trials as f64,
            MAX_TRIALS as u64,
            "MAX_TRIALS",
            "",
        )
    })
    .map(|n| n as usize)
}

/// Checks `min_snap_periods` (`input` names it): finite, ≥ 0 and at most
/// [`MAX_MIN_SNAP_PERIODS`].
pub fn min_snap_periods(k: f64, input: &str) -> Result<f64, LimitError> {
    if !(k.is_finite() && k >= 0.0) {
        return Err(LimitError::below(
            format!("{input} = {}", num(k)),
            "control periods",
            k,
            0,
            "MAX_MIN_SNAP_PERIODS",
            "expected a finite number of control periods ≥ 0",
        ));
    }
    if k > MAX_MIN_SNAP_PERIODS {
        return Err(LimitError::above(
            format!("{input} = {}", num(k)),
            "control periods per snap phase",
            k,
            MAX_MIN_SNAP_PERIODS as u64,
            "MAX_MIN_SNAP_PERIODS",
            "a motion of eight such phases would last at least 8 k / rate",
        ));
    }
    Ok(k)
}

/// A size computed from input that exceeds (or falls short of) its limit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "{input} gives {} {what}, {relation} the limit of {limit} (flextraj::limits::{constant}){hint}",
    num(*needed)
)]
pub struct LimitError {
    /// The input that caused it, with its value (`"rate 1000000 Hz over T_f = 28.1 s"`).
    pub input: String,
    /// What was counted (`"plan samples"`).
    pub what: &'static str,
    /// The size the input would have needed (as f64: it may not fit any integer).
    pub needed: f64,
    /// "more than" or "fewer than".
    pub relation: &'static str,
    /// The limit.
    pub limit: u64,
    /// The name of the constant.
    pub constant: &'static str,
    /// What to change, with a leading separator, or empty.
    pub hint: String,
}

impl LimitError {
    /// `needed` (computed in f64, so that it cannot wrap) is above `limit`.
    pub fn above(
        input: impl Into<String>,
        what: &'static str,
        needed: f64,
        limit: u64,
        constant: &'static str,
        hint: &str,
    ) -> Self {
        LimitError {
            input: input.into(),
            what,
            needed,
            relation: "more than",
            limit,
            constant,
            hint: if hint.is_empty() {
                String::new()
            } else {
                format!("; {hint}")
            },
        }
    }

    /// `needed` is below `limit`.
    pub fn below(
        input: impl Into<String>,
        what: &'static str,
        needed: f64,
        limit: u64,
        constant: &'static str,
        hint: &str,
    ) -> Self {
        LimitError {
            relation: "fewer than",
            ..Self::above(input, what, needed, limit, constant, hint)
        }
    }
}

/// A number for a message: plain when moderate, in scientific notation when huge or tiny.
pub fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks `needed ≤ limit` (NaN and infinity fail) and returns `needed` as an integer.
pub fn at_most(
    needed: f64,
    limit: u64,
    err: impl FnOnce() -> LimitError,
) -> Result<u64, LimitError> {
    if needed.is_finite() && needed >= 0.0 && needed <= limit as f64 {
        Ok(needed as u64)
    } else {
        Err(err())
    }
}

/// Rows of a plan of a motion of `duration` s at `rate` Hz, ⌈duration·rate⌉ + 1, checked against
/// [`MIN_PLAN_INTERVALS`] and [`MAX_PLAN_SAMPLES`] before anything is allocated.
pub fn plan_samples(duration: f64, rate: f64) -> Result<usize, LimitError> {
    let input = || {
        format!(
            "rate {} Hz over the motion's T_f = {} s",
            num(rate),
            num(duration)
        )
    };
    if !(rate.is_finite() && rate > 0.0) {
        return Err(LimitError::below(
            input(),
            "plan samples",
            0.0,
            MIN_PLAN_INTERVALS as u64,
            "MIN_PLAN_INTERVALS",
            "expected a finite rate > 0 Hz",
        ));
    }
    let intervals = (duration * rate).ceil();
    if intervals.is_nan() || intervals < MIN_PLAN_INTERVALS as f64 {
        let hint = if duration > 0.0 && duration.is_finite() {
            format!(
                "the samples cannot represent the motion: expected a rate ≥ {} Hz",
                num(MIN_PLAN_INTERVALS as f64 / duration)
            )
        } else {
            "the samples cannot represent the motion".to_owned()
        };
        return Err(LimitError::below(
            input(),
            "control intervals",
            intervals,
            MIN_PLAN_INTERVALS as u64,
            "MIN_PLAN_INTERVALS",
            &hint,
        ));
    }
    let rows = at_most(intervals + 1.0, MAX_PLAN_SAMPLES as u64, || {
        LimitError::above(
            input(),
            "plan samples",
            intervals + 1.0,
            MAX_PLAN_SAMPLES as u64,
            "MAX_PLAN_SAMPLES",
            "lower the rate, or raise η (a shorter motion)",
        )
    })?;
    Ok(rows as usize)
}

/// Integration steps of a simulation of `intervals` control intervals with `substeps` steps
/// each, checked against [`MAX_SIM_STEPS`]; for the simulator to call before it starts.
pub fn sim_steps(intervals: u64, substeps: u64, input: &str) -> Result<u64, LimitError> {
    at_most(intervals as f64 * substeps as f64, MAX_SIM_STEPS, || {
        LimitError::above(
            format!("{input} ({intervals} control intervals × {substeps} substeps)"),
            "integration steps",
            intervals as f64 * substeps as f64,
            MAX_SIM_STEPS,
            "MAX_SIM_STEPS",
            "lower the settling time or the substeps",
        )
    })
}

/// Bytes of a CSV file of `rows` rows of `columns` numbers (≈ 25 bytes a number), checked
/// against [`MAX_OUTPUT_BYTES`] before it is formatted.
pub fn csv_bytes(rows: usize, columns: usize, file: &str) -> Result<u64, LimitError> {
    let bytes = rows as f64 * columns as f64 * 25.0;
    at_most(bytes, MAX_OUTPUT_BYTES, || {
        LimitError::above(
            format!("{file} with {rows} rows of {columns} numbers"),
            "bytes",
            bytes,
            MAX_OUTPUT_BYTES,
            "MAX_OUTPUT_BYTES",
            "",
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_samples_counts_and_bounds() {
        assert_eq!(plan_samples(28.0, 400.0).unwrap(), 11_201);
        let e = plan_samples(28.0, 1e6).unwrap_err();
        assert_eq!(e.constant, "MAX_PLAN_SAMPLES");
        assert_eq!(e.needed, 28_000_001.0);
        assert!(e.to_string().contains("rate 1000000 Hz"), "{e}");
        assert!(e.to_string().contains("gives 28000001 plan samples"), "{e}");
        let e = plan_samples(1e300, 400.0).unwrap_err();
        assert!(e.to_string().contains("T_f = 1e300 s gives 4e302"), "{e}");
        let e = plan_samples(28.0, 0.001).unwrap_err();
        assert_eq!(e.constant, "MIN_PLAN_INTERVALS");
        assert!(plan_samples(f64::INFINITY, 400.0).is_err());
        assert!(plan_samples(1e300, 1e300).is_err());
        assert!(plan_samples(28.0, f64::NAN).is_err());
        assert!(plan_samples(28.0, -1.0).is_err());
    }

    #[test]
    fn messages_are_bounded_and_said_once() {
        let long = format!(
            "field 'path.waypoints': value [{}]: expected …",
            "0.5, ".repeat(600_000)
        );
        let m = bounded_message(&long);
        assert!(m.chars().count() < MAX_MESSAGE_CHARS + 100, "{}", m.len());
        assert!(
            m.starts_with("field 'path.waypoints'") && m.ends_with("expected …"),
            "{m}"
        );
        assert!(m.contains(&format!(
            "({} more characters)",
            long.chars().count() - 1_800
        )));
        assert_eq!(bounded_message("short"), "short");
        let e = error_message(["time law: time law: x = 1".into(), "time law: x = 1".into()]);
        assert_eq!(e, "time law: x = 1");
        let e = error_message(["'f.json'".into(), "time law: x".into()]);
        assert_eq!(e, "'f.json': time law: x");
    }

    #[test]
    fn new_surfaces_are_bounded() {
        assert_eq!(trials(1000, "--trials").unwrap(), 1000);
        let e = trials(100_000_000_000, "--trials").unwrap_err().to_string();
        assert!(
            e.contains("--trials = 100000000000") && e.contains("MAX_TRIALS"),
            "{e}"
        );
        assert!(trials(0, "--trials").is_err());
        assert_eq!(min_snap_periods(4.0, "k").unwrap(), 4.0);
        for bad in [1e9, -1.0, f64::NAN, f64::INFINITY] {
            let e = min_snap_periods(bad, "min_snap_periods")
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("min_snap_periods") && e.contains("MAX_MIN_SNAP_PERIODS"),
                "{e}"
            );
        }
    }

    #[test]
    fn sim_steps_cannot_wrap() {
        assert_eq!(sim_steps(1000, 10, "x").unwrap(), 10_000);
        assert!(sim_steps(u64::MAX, u64::MAX, "x").is_err());
    }
}
