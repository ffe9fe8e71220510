//! Seeded random stress tests over limits spanning six orders of magnitude and every regime.
//!
//! The case count is `FLEXTRAJ_STRESS_CASES` (default 300 per test); for a long run:
//! `FLEXTRAJ_STRESS_CASES=1000000 cargo test --release -p flextraj-profile --test stress`.

mod common;

use std::collections::BTreeSet;

use common::{check_profile, close, log_uniform, random_limits, rng, stress_cases};
use flextraj_profile::{duration, optimal_max_distance, Limits, Profile, ProfileError};

/// The nested bisections of [`reference_duration`] are slow: check one case in this many.
const REFERENCE_EVERY: usize = 4;

/// T_f of the recursive profile straight from the definition, with bisection instead of the
/// closed forms: Tₙ(x) = x/p + Tₙ₋₁(p), p = min(L₁, g⁻¹(x)), g(p) = p·Tₙ₋₁(p).
fn reference_duration(limits: &[f64], x: f64) -> f64 {
    let Some((&first, rest)) = limits.split_first() else {
        return 0.0;
    };
    let g = |p: f64| p * reference_duration(rest, p);
    let peak = if g(first) <= x {
        first
    } else {
        let (mut lo, mut hi) = (0.0, first);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if g(mid) < x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    x / peak + reference_duration(rest, peak)
}

#[test]
fn stress_recursive_invariants_every_regime() {
    let cases = stress_cases(300);
    let mut rng = rng(0x5eed_0001);
    let mut regimes = BTreeSet::new();
    for case in 0..cases {
        let limits = random_limits(&mut rng);
        let d = log_uniform(&mut rng, -4.0, 4.0);
        let label = format!("case {case}: {limits:?}, D = {d}");
        let profile = Profile::recursive(limits, d).unwrap();
        assert_eq!(profile.segments().len(), 15, "{label}");
        let peaks = check_profile(&profile, limits.to_array(), &label);
        let reached = profile.reached();
        for (flag, peak, bound, name) in [
            (reached.v, peaks[0], limits.v, "v"),
            (reached.a, peaks[1], limits.a, "a"),
            (reached.j, peaks[2], limits.j, "j"),
        ] {
            if flag {
                assert!(
                    peak >= bound * (1.0 - 1e-9),
                    "{label}: {name} reached? {peak}"
                );
            } else {
                assert!(
                    peak < bound * (1.0 + 1e-12),
                    "{label}: {name} not reached? {peak}"
                );
            }
        }
        regimes.insert((reached.v, reached.a, reached.j));
        // The free function and the profile agree, and both match the definition.
        assert_eq!(duration(limits, d).unwrap(), profile.duration(), "{label}");
        if case % REFERENCE_EVERY == 0 {
            let reference = reference_duration(&limits.to_array(), d);
            assert!(
                close(profile.duration(), reference, 1e-9),
                "{label}: T_f {} vs definition {reference}",
                profile.duration()
            );
        }
        // Backwards: the mirror image, same duration.
        let back = Profile::recursive(limits, -d).unwrap();
        assert_eq!(back.duration(), profile.duration(), "{label}");
        let t = 0.37 * profile.duration();
        let (x, y) = (profile.eval(t), back.eval(t));
        assert!(
            x.iter().zip(&y).all(|(p, q)| *p == -*q),
            "{label}: {x:?} {y:?}"
        );
    }
    if cases >= 300 {
        assert_eq!(regimes.len(), 8, "regimes (v, a, j) reached: {regimes:?}");
    }
}

#[test]
fn stress_scaling_laws() {
    let cases = stress_cases(300);
    let mut rng = rng(0x5eed_0002);
    for case in 0..cases {
        let limits = random_limits(&mut rng);
        let d = log_uniform(&mut rng, -4.0, 4.0);
        let c = log_uniform(&mut rng, -2.0, 2.0);
        let k = log_uniform(&mut rng, -3.0, 3.0);
        let label = format!("case {case}: {limits:?}, D = {d}, c = {c}, k = {k}");
        let faster = Limits {
            v: c * limits.v,
            a: c.powi(2) * limits.a,
            j: c.powi(3) * limits.j,
            s: c.powi(4) * limits.s,
        };
        let bigger = Limits {
            v: k * limits.v,
            a: k * limits.a,
            j: k * limits.j,
            s: k * limits.s,
        };
        let t = duration(limits, d).unwrap();
        let t_fast = duration(faster, d).unwrap();
        let t_big = duration(bigger, k * d).unwrap();
        assert!(
            close(t_fast, t / c, 1e-12),
            "{label}: {t_fast} vs {}",
            t / c
        );
        assert!(close(t_big, t, 1e-12), "{label}: {t_big} vs {t}");
        let d_opt = d.min(0.999 * optimal_max_distance(limits).unwrap());
        let t = Profile::optimal(limits, d_opt).unwrap().duration();
        let t_fast = Profile::optimal(faster, d_opt).unwrap().duration();
        let t_big = Profile::optimal(bigger, k * d_opt).unwrap().duration();
        assert!(
            close(t_fast, t / c, 1e-12),
            "{label}: optimal {t_fast} vs {}",
            t / c
        );
        assert!(close(t_big, t, 1e-12), "{label}: optimal {t_big} vs {t}");
    }
}

#[test]
fn stress_optimal_invariants_and_never_slower() {
    let cases = stress_cases(300);
    let mut rng = rng(0x5eed_0003);
    let mut regimes = BTreeSet::new();
    for case in 0..cases {
        let limits = random_limits(&mut rng);
        let d_max = optimal_max_distance(limits).unwrap();
        let d = d_max * log_uniform(&mut rng, -6.0, 0.0);
        let label = format!("case {case}: {limits:?}, D = {d}, D* = {d_max}");
        let optimal = Profile::optimal(limits, d).unwrap();
        assert_eq!(optimal.segments().len(), 11, "{label}");
        let peaks = check_profile(&optimal, limits.to_array(), &label);
        let recursive = Profile::recursive(limits, d).unwrap();
        assert!(
            optimal.duration() <= recursive.duration() * (1.0 + 1e-12),
            "{label}: optimal {} slower than recursive {}",
            optimal.duration(),
            recursive.duration()
        );
        // Stage of the family: which of j (falling, rising) and a are reached.
        let rising_jerk = optimal.segments()[0].duration * limits.s;
        regimes.insert((
            optimal.reached().a,
            optimal.reached().j,
            rising_jerk >= limits.j * (1.0 - 1e-12),
        ));
        assert!(!optimal.reached().v || peaks[0] >= limits.v * (1.0 - 1e-9));
        // Beyond D* there is no finite minimum-time profile; at D* the velocity touches v.
        match Profile::optimal(limits, 1.001 * d_max) {
            Err(ProfileError::OptimalNotFinite { max_distance, .. }) => {
                assert_eq!(max_distance, d_max, "{label}")
            }
            other => panic!("{label}: expected OptimalNotFinite, got {other:?}"),
        }
        let touching = Profile::optimal(limits, d_max).unwrap();
        assert!(
            close(touching.peaks()[0], limits.v, 1e-12),
            "{label}: velocity peak at D* = {}",
            touching.peaks()[0]
        );
    }
    if cases >= 300 {
        // (a reached, falling jerk at j, rising jerk at j): pure snap, falling only, both,
        // and the acceleration-limited pieces.
        for stage in [
            (false, false, false),
            (false, true, false),
            (false, true, true),
        ] {
            assert!(
                regimes.contains(&stage),
                "stage {stage:?} missing: {regimes:?}"
            );
        }
        assert!(
            regimes.iter().any(|r| r.0),
            "no acceleration-limited case: {regimes:?}"
        );
    }
}

#[test]
fn stress_lower_orders() {
    let cases = stress_cases(300);
    let mut rng = rng(0x5eed_0004);
    for case in 0..cases {
        let limits = random_limits(&mut rng);
        let d = log_uniform(&mut rng, -4.0, 4.0);
        let label = format!("case {case}: {limits:?}, D = {d}");
        let trapezoid = Profile::trapezoid(limits.v, limits.a, d).unwrap();
        assert_eq!(trapezoid.segments().len(), 3, "{label}");
        check_profile(&trapezoid, limits.to_array(), &label);
        let s_curve = Profile::s_curve(limits.v, limits.a, limits.j, d).unwrap();
        assert_eq!(s_curve.segments().len(), 7, "{label}");
        check_profile(&s_curve, limits.to_array(), &label);
        if case % REFERENCE_EVERY == 0 {
            let reference = reference_duration(&[limits.v, limits.a, limits.j], d);
            assert!(close(s_curve.duration(), reference, 1e-9), "{label}");
        }
        // Each added bound can only slow the motion down.
        let snap = Profile::recursive(limits, d).unwrap();
        assert!(
            trapezoid.duration() <= s_curve.duration() * (1.0 + 1e-12),
            "{label}"
        );
        assert!(
            s_curve.duration() <= snap.duration() * (1.0 + 1e-12),
            "{label}"
        );
    }
}
