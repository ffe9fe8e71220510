//! Shared helpers of the integration tests: seeded random limits, the case-count knob and the
//! invariant checks every profile must pass.
#![allow(dead_code)]

use flextraj_profile::{Limits, Profile};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Number of random cases: `FLEXTRAJ_STRESS_CASES`, or `default` when unset.
pub fn stress_cases(default: usize) -> usize {
    std::env::var("FLEXTRAJ_STRESS_CASES")
        .ok()
        .and_then(|text| text.trim().parse().ok())
        .unwrap_or(default)
}

/// `a` and `b` agree to `tolerance` relative to the larger magnitude.
pub fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * a.abs().max(b.abs())
}

/// A seeded generator, so a failing case can be replayed.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// 10^U(lo, hi): log-uniform over orders of magnitude.
pub fn log_uniform(rng: &mut StdRng, lo: f64, hi: f64) -> f64 {
    10f64.powf(rng.random_range(lo..hi))
}

/// Limits whose every ratio spans several orders of magnitude, so that every regime occurs.
pub fn random_limits(rng: &mut StdRng) -> Limits {
    Limits {
        v: log_uniform(rng, -3.0, 3.0),
        a: log_uniform(rng, -3.0, 3.0),
        j: log_uniform(rng, -3.0, 3.0),
        s: log_uniform(rng, -3.0, 3.0),
    }
}

/// Relative tolerance on the limits at dense samples.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// Checks the invariants of a rest-to-rest profile of distance D > 0 under `limits`
/// (`order` bounded derivatives, the bounds being `bounds[..order]`). Returns the sampled
/// peaks [max|λ̇|, max|λ̈|, max|λ⃛|].
pub fn check_profile(profile: &Profile, bounds: [f64; 4], label: &str) -> [f64; 3] {
    let d = profile.distance();
    let t_f = profile.duration();
    let order = profile.order();
    let segments = profile.segments();
    assert!(t_f.is_finite() && t_f > 0.0, "{label}: T_f = {t_f}");
    // Durations non-negative, contiguous, adding up to T_f.
    let mut t = 0.0;
    for (i, s) in segments.iter().enumerate() {
        assert!(
            s.duration >= 0.0,
            "{label}: phase {i} duration {}",
            s.duration
        );
        assert!(
            (s.t0 - t).abs() <= 1e-12 * t_f,
            "{label}: phase {i} starts at {} not {t}",
            s.t0
        );
        t += s.duration;
    }
    assert!(
        (t - t_f).abs() <= 1e-12 * t_f,
        "{label}: phases add up to {t}, T_f = {t_f}"
    );
    // Both ends at rest: λ(0) = 0 and the polynomial of the last phase ends at D.
    assert_eq!(
        profile.eval(0.0)[..order],
        [0.0; 4][..order],
        "{label}: start"
    );
    let end = segments.last().unwrap().end();
    assert!(
        (end[0] - d).abs() <= 1e-12 * d.abs(),
        "{label}: λ(T) = {} vs D = {d}",
        end[0]
    );
    for k in 1..order.min(4) {
        let scale = bounds[k - 1];
        assert!(
            end[k].abs() <= 1e-10 * scale,
            "{label}: derivative {k} at T = {} (bound {scale})",
            end[k]
        );
    }
    // Limits at dense samples (64 per phase and both ends of each).
    let mut peaks = [0.0f64; 3];
    for s in segments {
        for i in 0..=64 {
            let x = s.state_at(s.duration * f64::from(i) / 64.0);
            for k in 1..=3 {
                peaks[k - 1] = peaks[k - 1].max(x[k].abs());
            }
            for k in 1..=order {
                assert!(
                    x[k].abs() <= bounds[k - 1] * (1.0 + LIMIT_TOLERANCE),
                    "{label}: derivative {k} = {} beyond its bound {}",
                    x[k],
                    bounds[k - 1]
                );
            }
            assert!(
                x[1] * d.signum() >= -1e-12 * bounds[0],
                "{label}: moves backwards, λ̇ = {}",
                x[1]
            );
        }
    }
    // λ … λ⃛ continuous across every switch, seen through eval: a jump over 2δ is bounded by
    // the next derivative's bound times 2δ.
    let delta = 1e-9 * t_f;
    for s in &segments[1..] {
        if s.t0 - delta <= 0.0 || s.t0 + delta >= t_f {
            continue;
        }
        let before = profile.eval(s.t0 - delta);
        let after = profile.eval(s.t0 + delta);
        for k in 0..order {
            let slope = bounds[k];
            let scale = if k == 0 { d.abs() } else { bounds[k - 1] };
            assert!(
                (after[k] - before[k]).abs() <= 2.5 * delta * slope + 1e-12 * scale,
                "{label}: derivative {k} jumps at t = {}: {} -> {}",
                s.t0,
                before[k],
                after[k]
            );
        }
    }
    // Reported peaks agree with the samples.
    let reported = profile.peaks();
    for k in 0..3.min(order) {
        assert!(
            (reported[k] - peaks[k]).abs() <= 1e-9 * bounds[k],
            "{label}: peak of derivative {} reported {} sampled {}",
            k + 1,
            reported[k],
            peaks[k]
        );
    }
    peaks
}
