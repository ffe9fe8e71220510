//! Free-form time laws and the exact record: the bounded-snap profiles rebuilt from their own
//! snaps, the record round trip of every kind, the time-scaling law, and clear errors for every
//! malformed record.

use flextraj_profile::{Kind, Limits, Profile, ProfileError, TimeLaw};

fn eta0() -> Limits {
    Limits::new(0.04, 0.05, 0.02, 0.3).unwrap()
}

/// Nonzero-duration segments of a profile as (durations, snaps).
fn pieces(p: &Profile) -> (Vec<f64>, Vec<f64>) {
    p.segments()
        .iter()
        .filter(|s| s.duration > 0.0)
        .map(|s| (s.duration, s.snap))
        .unzip()
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * scale.max(1e-300)
}

#[test]
fn a_bounded_snap_profile_rebuilt_from_its_snaps_is_the_same_motion() {
    let shapes = [
        (Kind::Recursive, eta0()),
        (
            Kind::Recursive,
            Limits::new(0.1604, 0.0630, 0.0248, 352.0).unwrap(),
        ),
        (Kind::Optimal, Limits::new(1.0, 0.05, 0.02, 0.3).unwrap()),
    ];
    for (kind, limits) in shapes {
        let p = Profile::new(kind, limits, 1.0).unwrap();
        let (durations, snaps) = pieces(&p);
        let free = Profile::from_pieces(&durations, &snaps).unwrap();
        assert_eq!(free.kind(), Kind::Free);
        assert!(close(free.duration(), p.duration(), p.duration()));
        assert!(close(free.distance(), 1.0, 1.0), "{}", free.distance());
        let scale = p.peaks();
        for k in 0..=997 {
            let t = p.duration() * k as f64 / 997.0;
            let (a, b) = (p.eval(t), free.eval(t));
            assert!(close(a[0], b[0], 1.0), "{kind} t = {t}: {a:?} {b:?}");
            for i in 1..4 {
                assert!(
                    (a[i] - b[i]).abs() <= 1e-8 * scale[i - 1],
                    "{kind} t = {t}, derivative {i}: {a:?} {b:?}"
                );
            }
        }
        // Exact peaks of the free form: those of the bounded-snap construction.
        for (i, (x, y)) in free.peaks().iter().zip(p.peaks()).enumerate() {
            assert!(close(*x, y, y), "{kind} peak {i}: {x} vs {y}");
        }
    }
}

#[test]
fn records_round_trip_exactly_through_json() {
    let free = {
        let p = Profile::recursive(eta0(), 1.0).unwrap();
        let (d, s) = pieces(&p);
        Profile::from_pieces(&d, &s).unwrap()
    };
    let profiles = [
        Profile::recursive(eta0(), 1.0).unwrap(),
        Profile::recursive(eta0(), -0.3).unwrap(),
        Profile::optimal(Limits::new(1.0, 0.05, 0.02, 0.3).unwrap(), 1.0).unwrap(),
        free,
    ];
    for p in &profiles {
        let record = p.to_record();
        let text = serde_json::to_string_pretty(&record).unwrap();
        let back: TimeLaw = serde_json::from_str(&text).unwrap();
        assert_eq!(back, record, "{}", p.kind());
        let q = Profile::from_record(&back).unwrap();
        assert_eq!(q.kind(), p.kind());
        // Start times, states and snaps bit for bit; a duration is the difference of two
        // breakpoints, equal to the constructed one to rounding.
        assert_eq!(q.segments().len(), p.segments().len());
        for (a, b) in q.segments().iter().zip(p.segments()) {
            assert_eq!(
                (a.t0, a.start, a.snap),
                (b.t0, b.start, b.snap),
                "{}",
                p.kind()
            );
            assert!((a.duration - b.duration).abs() <= 4.0 * f64::EPSILON * p.duration());
        }
        assert_eq!(q.duration(), p.duration());
        assert_eq!(q.distance(), p.distance());
        assert_eq!(q.reached(), p.reached());
        for k in 0..=1000 {
            let t = -0.5 + (p.duration() + 1.0) * k as f64 / 1000.0;
            assert_eq!(q.eval(t), p.eval(t), "{} at t = {t}", p.kind());
        }
        let (mut a, mut b) = (Vec::new(), Vec::new());
        p.sample_into(400.0, &mut a);
        q.sample_into(400.0, &mut b);
        assert_eq!(a, b);
    }
}

#[test]
fn time_scaling_runs_the_same_motion_faster() {
    let eta = Limits::new(0.1604, 0.0630, 0.0248, 352.0).unwrap();
    let p = Profile::recursive(eta, 1.0).unwrap();
    let (d, s) = pieces(&p);
    let free = Profile::from_pieces(&d, &s).unwrap();
    let c = 1.7;
    let scaled_eta = Limits::new(
        eta.v * c,
        eta.a * c * c,
        eta.j * c.powi(3),
        eta.s * c.powi(4),
    );
    let reference = Profile::recursive(scaled_eta.unwrap(), 1.0).unwrap();
    for q in [p.time_scaled(c).unwrap(), free.time_scaled(c).unwrap()] {
        assert!(close(
            q.duration(),
            reference.duration(),
            reference.duration()
        ));
        for k in 0..=500 {
            let t = reference.duration() * k as f64 / 500.0;
            let (a, b) = (q.eval(t), reference.eval(t));
            for i in 0..4 {
                let scale = if i == 0 {
                    1.0
                } else {
                    reference.peaks()[i - 1]
                };
                assert!((a[i] - b[i]).abs() <= 1e-8 * scale, "t = {t}: {a:?} {b:?}");
            }
        }
    }
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(p.time_scaled(bad).is_err());
    }
}

fn message(err: ProfileError) -> String {
    err.to_string()
}

#[test]
fn malformed_laws_and_records_are_clear_errors() {
    // No pieces, mismatched lengths, a zero duration, a NaN snap.
    assert!(message(Profile::from_pieces(&[], &[]).unwrap_err()).contains("at least one piece"));
    assert!(
        message(Profile::from_pieces(&[1.0], &[1.0, 2.0]).unwrap_err())
            .contains("number of durations")
    );
    let e = message(Profile::from_pieces(&[1.0, 0.0], &[1.0, -1.0]).unwrap_err());
    assert!(
        e.contains("duration of piece 1") && e.contains("> 0"),
        "{e}"
    );
    let e = message(Profile::from_pieces(&[1.0], &[f64::NAN]).unwrap_err());
    assert!(e.contains("snap of piece 0"), "{e}");
    // One piece of constant snap never ends at rest.
    let e = message(Profile::from_snaps(1.0, &[24.0]).unwrap_err());
    assert!(e.contains("ends at rest"), "{e}");
    // M = 0 through the equal-interval constructor.
    assert!(Profile::from_snaps(0.1, &[]).is_err());

    let good = Profile::recursive(eta0(), 1.0).unwrap().to_record();
    let edit = |f: &dyn Fn(&mut TimeLaw)| {
        let mut r = good.clone();
        f(&mut r);
        message(Profile::from_record(&r).unwrap_err())
    };
    let e = edit(&|r| r.pieces.clear());
    assert!(e.contains("at least one piece"), "{e}");
    let e = edit(&|r| {
        r.breakpoints.pop();
    });
    assert!(e.contains("number of breakpoints"), "{e}");
    let e = edit(&|r| r.breakpoints[0] = 0.5);
    assert!(e.contains("breakpoint 0"), "{e}");
    let e = edit(&|r| r.breakpoints[3] = r.breakpoints[2] - 1.0);
    assert!(
        e.contains("breakpoint 3") && e.contains("≥ breakpoint 2"),
        "{e}"
    );
    let e = edit(&|r| r.breakpoints[5] = f64::NAN);
    assert!(e.contains("breakpoint 5"), "{e}");
    let e = edit(&|r| r.duration += 1.0);
    assert!(
        e.contains("duration") && e.contains("last breakpoint"),
        "{e}"
    );
    let e = edit(&|r| r.pieces[4].start[1] *= 1.01);
    assert!(
        e.contains("piece 4 start λ̇") && e.contains("continuous"),
        "{e}"
    );
    let e = edit(&|r| r.pieces[6].snap = f64::INFINITY);
    assert!(e.contains("piece 6 snap") && e.contains("finite"), "{e}");
    let e = edit(&|r| r.pieces[0].start[2] = 1e-3);
    assert!(e.contains("piece 0 start λ̈") && e.contains("rest"), "{e}");
    let e = edit(&|r| r.distance = 0.9);
    assert!(
        e.contains("distance") && e.contains("end of the last piece"),
        "{e}"
    );
    // A law that does not end at rest: the last snap changed.
    let e = edit(&|r| {
        let last = r.pieces.len() - 1;
        r.pieces[last].snap *= 1.5;
    });
    assert!(e.contains("ends at rest"), "{e}");
    // The free kind has no construction from η.
    let e = message(Profile::new(Kind::Free, eta0(), 1.0).unwrap_err());
    assert!(e.contains("'free'") && e.contains("record"), "{e}");
    assert_eq!("free".parse::<Kind>().unwrap(), Kind::Free);
}

/// The law that runs the bounded-snap profiles of `distances` one after the other (each from
/// rest to rest): λ goes 0 → d₀ → d₀ + d₁ → …
fn chained(distances: &[f64]) -> Profile {
    let (mut d, mut s) = (Vec::new(), Vec::new());
    for &x in distances {
        for seg in Profile::recursive(eta0(), x).unwrap().segments() {
            if seg.duration > 0.0 {
                d.push(seg.duration);
                s.push(seg.snap);
            }
        }
    }
    Profile::from_pieces(&d, &s).unwrap()
}

#[test]
fn records_that_leave_the_path_or_turn_back_are_refused() {
    // 0 → 3 → 1: leaves [0, 1]; the message says where λ̇ turns and how far λ goes.
    let e = message(Profile::from_record(&chained(&[3.0, -2.0]).to_record()).unwrap_err());
    assert!(e.contains("λ̇") && e.contains("≥ 0"), "{e}");
    assert!(
        e.contains("outside [0, 1]") && e.contains("over [0, 3]"),
        "{e}"
    );
    // 0 → −0.5 → 1: below 0 first.
    let e = message(Profile::from_record(&chained(&[-0.5, 1.5]).to_record()).unwrap_err());
    assert!(
        e.contains("over [-0.5, 1]") && e.contains("outside [0, 1]"),
        "{e}"
    );
    // 0 → 1 → 0 → 1 stays within [0, 1] but goes back along the path.
    let e = message(Profile::from_record(&chained(&[1.0, -1.0, 1.0]).to_record()).unwrap_err());
    assert!(
        e.contains("without turning back") && !e.contains("outside"),
        "{e}"
    );
    // A law that moves one way in two steps (0 → 0.4 → 1, at rest in between) is fine, and so
    // is a negative distance moving one way.
    assert!(Profile::from_record(&chained(&[0.4, 0.6]).to_record()).is_ok());
    assert!(Profile::from_record(&chained(&[-1.0]).to_record()).is_ok());
    let e = message(Profile::from_record(&chained(&[-2.0, 1.0]).to_record()).unwrap_err());
    assert!(e.contains("≤ 0"), "{e}");
}

#[test]
fn records_with_too_many_pieces_are_refused_before_the_profile_is_built() {
    let mut r = Profile::recursive(eta0(), 1.0).unwrap().to_record();
    let n = flextraj_profile::MAX_RECORD_PIECES + 1;
    r.pieces = vec![r.pieces[0]; n];
    r.breakpoints = vec![0.0; n + 1];
    let e = message(Profile::from_record(&r).unwrap_err());
    assert!(
        e.contains("number of pieces") && e.contains("MAX_RECORD_PIECES"),
        "{e}"
    );
}
