//! Resource limits of the testbed computations: every size computed from input (samples of a
//! move or of a multisine command, trials, lines) is checked against one of these before it is
//! allocated or a long loop starts. They lie far above the paper's experiment (moves of 601
//! samples, 5 trials, multisines of 2,000 samples and 40 lines), so that they stop only runaway
//! input. The error is [`TestbedError::TooLarge`](crate::TestbedError::TooLarge), naming the
//! input and the size it would have needed.

/// Most samples of one testbed move (duration + settling window at the loop rate) or of one
/// multisine command (periods × samples per period): 100 million doubles, 0.8 GB.
pub const MAX_RECORD_SAMPLES: usize = 100_000_000;

/// Most trials × samples of one case of the virtual testbed: each trial draws one noise sample
/// per record sample (≈ 10 ns), so this is ≈ 10 s of work.
pub const MAX_TRIAL_SAMPLES: u64 = 1_000_000_000;

/// Most lines (excited harmonics) of a multisine.
pub const MAX_HARMONICS: usize = 100_000;

/// Most samples per period × lines, the work of designing a multisine (its peak is searched over
/// one sampled period): ≈ 10 s.
pub const MAX_DESIGN_WORK: u64 = 1_000_000_000;

/// A number for a message: plain when moderate, in scientific notation when huge or tiny.
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks `needed ≤ limit`, computed in f64 so that it cannot wrap.
pub(crate) fn check(
    input: impl FnOnce() -> String,
    what: &'static str,
    needed: f64,
    limit: u64,
    constant: &'static str,
) -> crate::Result<u64> {
    if needed.is_finite() && needed >= 0.0 && needed <= limit as f64 {
        Ok(needed as u64)
    } else {
        Err(crate::TestbedError::TooLarge {
            input: input(),
            what,
            needed,
            limit,
            constant,
        })
    }
}
