//! Closed forms derived independently of the implementation, input errors and the API
//! contract (clamping, sampling, phase roles).

mod common;

use common::close;
use flextraj_profile::{duration, Kind, Limits, Profile, ProfileError, Reached};

/// η0 of the paper, D = 1: velocity reached, acceleration not, jerk reached. Then the peak
/// acceleration solves a²/j + a·j/s = v and T_f = D/v + v/a_p + a_p/j + j/s.
#[test]
fn paper_eta0_gives_27_9_seconds() {
    let (v, a, j, s) = (0.04, 0.05, 0.02, 0.3);
    let profile = Profile::recursive(Limits::new(v, a, j, s).unwrap(), 1.0).unwrap();
    let b = j / s;
    let a_p = 0.5 * j * (-b + (b * b + 4.0 * v / j).sqrt());
    let expected = 1.0 / v + v / a_p + a_p / j + j / s;
    println!("T_f(η0, D = 1) = {:.15} s", profile.duration());
    assert!(close(profile.duration(), expected, 1e-13), "{expected}");
    assert!((profile.duration() - 27.9).abs() < 0.01);
    assert_eq!(
        profile.reached(),
        Reached {
            v: true,
            a: false,
            j: true
        }
    );
    assert!(close(profile.peaks()[1], a_p, 1e-13));
}

#[test]
fn trapezoid_closed_form() {
    for (v, a, d) in [
        (2.0f64, 3.0f64, 10.0f64),
        (2.0, 3.0, 0.5),
        (1e-3, 1e3, 7.0),
        (5.0, 1e-2, 3.0),
    ] {
        let expected = if d >= v * v / a {
            d / v + v / a
        } else {
            2.0 * (d / a).sqrt()
        };
        let profile = Profile::trapezoid(v, a, d).unwrap();
        assert!(close(profile.duration(), expected, 1e-14), "{v} {a} {d}");
    }
}

/// The S-curve (double S) of the textbooks, rest to rest.
#[test]
fn s_curve_closed_forms() {
    // v and a reached (v ≥ a²/j): T = D/v + v/a + a/j.
    let (v, a, j, d) = (1.0, 2.0, 10.0, 5.0);
    let t = Profile::s_curve(v, a, j, d).unwrap().duration();
    assert!(close(t, d / v + v / a + a / j, 1e-14));
    // v reached, a not (v < a²/j): T = D/v + 2√(v/j).
    let (v, a, j, d) = (0.1, 2.0, 10.0, 5.0);
    let t = Profile::s_curve(v, a, j, d).unwrap().duration();
    assert!(close(t, d / v + 2.0 * (v / j).sqrt(), 1e-14));
    // Only the jerk bound acts: T = (32 D/j)^{1/3}.
    let (v, a, j, d) = (1e3, 1e3, 10.0, 0.02);
    let t = Profile::s_curve(v, a, j, d).unwrap().duration();
    assert!(close(t, (32.0 * d / j).cbrt(), 1e-14));
}

/// Only the snap bound acts. Recursive: T = (512 D/s)^{1/4}. Minimum time: bang-bang with
/// switches at the Chebyshev points T/2·(1 − cos(kπ/4)), whose distance is integrated here
/// term by term: λ(T) = s/24 Σ ±[(T − t_k)⁴ − (T − t_{k+1})⁴].
#[test]
fn pure_snap_closed_forms() {
    let limits = Limits::new(1e6, 1e6, 1e6, 3.0).unwrap();
    let d = 0.7;
    let recursive = Profile::recursive(limits, d).unwrap().duration();
    assert!(close(
        recursive,
        (512.0 * d / limits.s).sqrt().sqrt(),
        1e-14
    ));
    let switch = |k: f64| 0.5 * (1.0 - (k * std::f64::consts::PI / 4.0).cos());
    let times = [0.0, switch(1.0), switch(2.0), switch(3.0), 1.0];
    let unit: f64 = (0..4)
        .map(|k| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            sign * ((1.0 - times[k]).powi(4) - (1.0 - times[k + 1]).powi(4))
        })
        .sum::<f64>()
        * limits.s
        / 24.0;
    let expected = (d / unit).sqrt().sqrt();
    let optimal = Profile::optimal(limits, d).unwrap();
    assert!(close(optimal.duration(), expected, 1e-13));
    let ratio = recursive / optimal.duration();
    println!("pure snap: recursive / minimum time = {ratio:.12}");
    assert!(ratio > 1.07 && ratio < 1.08);
    // The switches sit at the Chebyshev points.
    let mut switches = Vec::new();
    let mut previous = 0.0;
    for s in optimal.segments().iter().filter(|s| s.duration > 0.0) {
        if s.snap != previous {
            switches.push(s.t0 / optimal.duration());
            previous = s.snap;
        }
    }
    assert_eq!(switches.len(), 4, "{switches:?}");
    for (found, want) in switches.iter().zip(&times[..4]) {
        assert!((found - want).abs() < 1e-13, "{switches:?}");
    }
}

#[test]
fn snap_patterns_of_the_phases() {
    let limits = Limits::new(1.0, 1.0, 1.0, 1.0).unwrap();
    let sign = |p: &Profile| -> Vec<i8> {
        p.segments()
            .iter()
            .map(|s| (s.snap.signum() as i8) * i8::from(s.snap != 0.0))
            .collect()
    };
    let recursive = Profile::recursive(limits, 10.0).unwrap();
    assert_eq!(
        sign(&recursive),
        [1, 0, -1, 0, -1, 0, 1, 0, -1, 0, 1, 0, 1, 0, -1]
    );
    let optimal = Profile::optimal(limits, 0.01).unwrap();
    assert_eq!(sign(&optimal), [1, 0, -1, 0, -1, 0, 1, 0, 1, 0, -1]);
    // D < 0 mirrors the snap.
    let back = Profile::recursive(limits, -10.0).unwrap();
    assert_eq!(
        sign(&back),
        [-1, 0, 1, 0, 1, 0, -1, 0, 1, 0, -1, 0, -1, 0, 1]
    );
}

#[test]
fn invalid_input_is_named() {
    let good = Limits {
        v: 1.0,
        a: 1.0,
        j: 1.0,
        s: 1.0,
    };
    for (limits, name, value) in [
        (Limits { v: -3.0, ..good }, "v", -3.0),
        (Limits { a: 0.0, ..good }, "a", 0.0),
        (
            Limits {
                j: f64::INFINITY,
                ..good
            },
            "j",
            f64::INFINITY,
        ),
        (
            Limits {
                s: f64::NAN,
                ..good
            },
            "s",
            f64::NAN,
        ),
    ] {
        for kind in [Kind::Recursive, Kind::Optimal] {
            let error = Profile::new(kind, limits, 1.0).unwrap_err();
            match &error {
                ProfileError::InvalidLimit {
                    name: n, value: x, ..
                } => {
                    assert_eq!(*n, name);
                    assert!(x.to_bits() == value.to_bits());
                }
                other => panic!("{other:?}"),
            }
            let message = error.to_string();
            assert!(message.contains(&format!("limit {name}")), "{message}");
            assert!(message.contains(&format!("{value}")), "{message}");
        }
        assert!(duration(limits, 1.0).is_err());
    }
    assert!(Limits::new(1.0, 1.0, -1.0, 1.0).is_err());
    assert!(Profile::trapezoid(1.0, f64::NAN, 1.0).is_err());
    assert!(Profile::s_curve(1.0, 1.0, 0.0, 1.0).is_err());
    for d in [0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let error = Profile::recursive(good, d).unwrap_err();
        assert!(
            matches!(error, ProfileError::InvalidDistance { .. }),
            "{error}"
        );
        assert!(error.to_string().contains("distance D"));
        assert!(Profile::optimal(good, d).is_err());
        assert!(duration(good, d).is_err());
    }
    // Beyond f64: an error, not an infinite profile.
    let tiny = Limits::new(1e-300, 1e-300, 1e-300, 1e-300).unwrap();
    let error = Profile::recursive(tiny, 1e300).unwrap_err();
    assert!(matches!(error, ProfileError::OutOfRange { .. }), "{error}");
    assert!(duration(tiny, 1e300).is_err());
    let error = Profile::optimal(good, 1e6).unwrap_err();
    assert!(matches!(error, ProfileError::OptimalNotFinite { .. }));
    assert!(error.to_string().contains("v = 1"), "{error}");
}

#[test]
fn kind_parses_prints_and_serialises() {
    assert_eq!("recursive".parse::<Kind>().unwrap(), Kind::Recursive);
    assert_eq!("Optimal".parse::<Kind>().unwrap(), Kind::Optimal);
    let error = "fastest".parse::<Kind>().unwrap_err();
    assert!(error.to_string().contains("'fastest'"));
    assert_eq!(Kind::Optimal.to_string(), "optimal");
    assert_eq!(
        serde_json::to_string(&Kind::Optimal).unwrap(),
        "\"optimal\""
    );
    assert_eq!(
        serde_json::from_str::<Kind>("\"recursive\"").unwrap(),
        Kind::Recursive
    );
    assert_eq!(Kind::default(), Kind::Recursive);
}

#[test]
fn eval_clamps_and_sampling_matches_eval() {
    let limits = Limits::new(0.04, 0.05, 0.02, 0.3).unwrap();
    let profile = Profile::recursive(limits, 1.0).unwrap();
    let t_f = profile.duration();
    assert_eq!(profile.eval(-1.0), [0.0; 5]);
    assert_eq!(profile.eval(0.0), [0.0, 0.0, 0.0, 0.0, 0.3]);
    assert_eq!(profile.eval(t_f), [1.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(profile.eval(1e9), [1.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(profile.eval(f64::NAN).iter().all(|x| x.is_nan()));

    let rate = 400.0;
    let mut samples = Vec::new();
    profile.sample_into(rate, &mut samples);
    assert_eq!(samples.len(), (t_f * rate).ceil() as usize + 1);
    assert_eq!(Some(samples.len()), profile.sample_count(rate));
    for (k, sample) in samples.iter().enumerate() {
        assert_eq!(*sample, profile.eval(k as f64 / rate), "sample {k}");
    }
    assert_eq!(*samples.last().unwrap(), [1.0, 0.0, 0.0, 0.0, 0.0]);
    // The buffer is reused: no new allocation at the same rate.
    let pointer = samples.as_ptr();
    profile.sample_into(rate, &mut samples);
    assert_eq!(pointer, samples.as_ptr());
    for bad in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        profile.sample_into(bad, &mut samples);
        assert!(samples.is_empty());
        assert_eq!(profile.sample_count(bad), None);
    }
}

#[test]
fn profile_is_send_sync_and_small() {
    fn check<T: Send + Sync + Clone>() {}
    check::<Profile>();
    assert!(std::mem::size_of::<Profile>() < 1024);
}

/// Regression: a cruise of 4·10⁵ s used to amplify the rounding left in λ̈ by the rise
/// (10⁻¹⁶ units/s² over the cruise moved λ(T) by 3·10⁻¹¹ relative). Holds now start from the
/// exact held state.
#[test]
fn regression_long_cruise_keeps_the_final_position() {
    let limits = Limits::new(
        0.001749591143776963,
        2.964826553945339,
        0.04233041842356814,
        0.4979148706941627,
    )
    .unwrap();
    let d = 768.456714243807;
    let profile = Profile::recursive(limits, d).unwrap();
    let end = profile.segments().last().unwrap().end();
    assert!((end[0] - d).abs() <= 1e-13 * d, "λ(T) = {}", end[0]);
    assert!(end[1].abs() <= 1e-13 * limits.v && end[2].abs() <= 1e-13 * limits.a);
}
