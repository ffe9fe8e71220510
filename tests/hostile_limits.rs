//! Hostile sizes and values: every size computed from input is refused before it is allocated,
//! with a message naming the input and the size it needed; nothing nonsensical is returned as a
//! result. Through the library (the binary's side: `crates/cli/tests/hostile.rs`).

use flextraj::feedforward::Feedforward;
use flextraj::limits::{LimitError, MAX_PLAN_SAMPLES, MIN_PLAN_INTERVALS};
use flextraj::plan::{sample, PlanError};
use flextraj::profile::{Kind, Limits, Profile};
use flextraj::scenario::{BaseMode, Origin, Scenario, ScenarioFile, BUILTIN_SCENARIO};
use flextraj::testbed::{self, Multisine, MultisineDesign, TestbedError};
use std::time::{Duration, Instant};

fn builtin() -> (Scenario, Feedforward) {
    let s = Scenario::load(None).unwrap();
    let ff = Feedforward::new(&s.model, &s.path, BaseMode::Free).unwrap();
    (s, ff)
}

fn size_error(r: Result<flextraj::plan::Plan, PlanError>) -> LimitError {
    match r {
        Err(PlanError::Size(e)) => e,
        Err(e) => panic!("expected a size error, got {e}"),
        Ok(p) => panic!("expected a size error, got a plan of {} samples", p.t.len()),
    }
}

#[test]
fn plan_sizes_are_checked_before_allocation() {
    let (s, ff) = builtin();
    let profile = Profile::recursive(s.eta, 1.0).unwrap();
    // 28 s at 1 MHz: 27.9 million rows, refused at once.
    let started = Instant::now();
    let e = size_error(sample(&ff, &profile, 1e6));
    assert!(started.elapsed() < Duration::from_secs(1));
    assert_eq!(e.constant, "MAX_PLAN_SAMPLES");
    assert_eq!(e.needed, (profile.duration() * 1e6).ceil() + 1.0);
    assert!(e.to_string().contains("rate 1000000 Hz"), "{e}");
    // η that makes the motion last 10⁶ s: 4e8 rows at 400 Hz.
    let slow = Profile::recursive(Limits::new(1e-6, 0.05, 0.02, 0.3).unwrap(), 1.0).unwrap();
    let e = size_error(sample(&ff, &slow, 400.0));
    assert!(e.needed > MAX_PLAN_SAMPLES as f64, "{e}");
    // η = 1e-300 used to wrap the count to 0 samples "within limits".
    if let Ok(absurd) = Profile::recursive(Limits::new(1e-300, 0.05, 0.02, 0.3).unwrap(), 1.0) {
        let e = size_error(sample(&ff, &absurd, 400.0));
        assert!(e.to_string().contains("e3"), "{e}");
    }
    // Too few samples to represent the motion: 2 samples for 28 s at 0.001 Hz.
    let e = size_error(sample(&ff, &profile, 0.001));
    assert_eq!(e.constant, "MIN_PLAN_INTERVALS");
    assert!(e.to_string().contains("cannot represent the motion"), "{e}");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        size_error(sample(&ff, &profile, bad));
    }
    // At the minimum rate the plan exists and has the stated minimum of intervals.
    let rate = MIN_PLAN_INTERVALS as f64 / profile.duration();
    let plan = sample(&ff, &profile, rate).unwrap();
    assert!(plan.t.len() > MIN_PLAN_INTERVALS);
}

#[test]
fn non_finite_plan_values_are_errors_not_results() {
    // A stiffness of 1e308 N·m/rad makes K q overflow: the plan is refused, with the column.
    let text = BUILTIN_SCENARIO.replace(
        "stiffness = [843.0, 843.0, 843.0, 843.0, 250.0, 250.0, 250.0]",
        "stiffness = 1e308",
    );
    let file = ScenarioFile::parse(&text, &Origin::Builtin).unwrap();
    let s = Scenario::build(file, Origin::Builtin).unwrap();
    let ff = Feedforward::new(&s.model, &s.path, BaseMode::Free).unwrap();
    let profile = Profile::recursive(s.eta, 1.0).unwrap();
    match sample(&ff, &profile, 400.0) {
        Err(e @ PlanError::NotFinite { .. }) => {
            assert!(e.to_string().contains("not finite"), "{e}")
        }
        Err(e) => panic!("expected NotFinite, got {e}"),
        Ok(p) => panic!("a plan with q_m[0] = {} was returned", p.q_m[0]),
    }
}

#[test]
fn inspect_refuses_non_finite_outputs_by_name() {
    let (s, _) = builtin();
    let n = s.model.dof();
    let mut qd = vec![0.0; n];
    qd[0] = 1e200;
    let z = vec![0.0; n];
    let e = flextraj::inspect::inspect(&s.model, &z, &qd, &z, &z, &[0.0; 6]).unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(e, flextraj::inspect::InspectError::NotFinite { .. }),
        "{text}"
    );
    assert!(
        text.contains("1e200") && text.contains("not finite"),
        "{text}"
    );
    // The same at a sane state is all finite.
    let r = flextraj::inspect::inspect(&s.model, &z, &z, &z, &z, &[0.0; 6]).unwrap();
    assert!(r.mass_matrix.iter().all(|x| x.is_finite()));
    let e = flextraj::inspect::inspect(&s.model, &z[..3], &z, &z, &z, &[0.0; 6]).unwrap_err();
    assert!(
        e.to_string().contains("q: 3 values given, expected 7"),
        "{e}"
    );
}

#[test]
fn profile_samples_are_bounded() {
    let p = Profile::new(
        Kind::Recursive,
        Limits::new(0.04, 0.05, 0.02, 0.3).unwrap(),
        1.0,
    )
    .unwrap();
    assert_eq!(
        p.sample_count(400.0),
        Some((p.duration() * 400.0).ceil() as usize + 1)
    );
    assert_eq!(p.sample_count(1e9), None);
    let mut out = Vec::new();
    p.sample_into(1e9, &mut out);
    assert!(out.is_empty());
}

fn too_large(r: testbed::Result<impl std::fmt::Debug>) -> String {
    match r {
        Err(e @ TestbedError::TooLarge { .. }) => e.to_string(),
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn testbed_sizes_are_checked_before_allocation() {
    let started = Instant::now();
    let mut s = testbed::Scenario::default();
    s.moves.durations = vec![10.0, 1e9];
    let e = too_large(testbed::run_testbed(&s));
    assert!(
        e.contains("move duration 1000000000 s") && e.contains("MAX_RECORD_SAMPLES"),
        "{e}"
    );
    let mut s = testbed::Scenario::default();
    s.trials.count = 100_000_000;
    let e = too_large(testbed::run_testbed(&s));
    assert!(e.contains("trials.count = 100000000"), "{e}");

    let design = MultisineDesign {
        base_frequency_hz: 0.01,
        band_hz: [0.01, 0.4],
        peak: 0.3,
        periods: 1_000_000_000,
        rate_hz: 20.0,
    };
    let e = too_large(Multisine::design(design));
    assert!(e.contains("1000000000 periods"), "{e}");
    let e = too_large(Multisine::design(MultisineDesign {
        base_frequency_hz: 1e-9,
        periods: 4,
        ..design
    }));
    assert!(e.contains("f0 = 1e-9 Hz"), "{e}");
    // A design at the paper's settings still works.
    Multisine::design(MultisineDesign {
        periods: 4,
        ..design
    })
    .unwrap();
    assert!(started.elapsed() < Duration::from_secs(5));
}

#[test]
fn simulation_work_is_bounded() {
    assert_eq!(
        flextraj::limits::sim_steps(11_200, 40, "x").unwrap(),
        448_000
    );
    // --settle 24000 at 400 Hz with the default 40 substeps: 3.8e8 steps, 17 minutes.
    let e = flextraj::limits::sim_steps(9_611_200, 40, "--settle 24000 s").unwrap_err();
    assert!(e.to_string().contains("--settle 24000 s") && e.to_string().contains("MAX_SIM_STEPS"));
}

/// Pieces of the fitted path dynamics per waypoint stay bounded as waypoints are added (the fit
/// used to split noisy intervals down to 1e-6: 1,242 pieces per waypoint at 80 waypoints).
#[test]
fn path_dynamics_grow_linearly_with_waypoints() {
    let pieces = |n: usize| {
        let mut file = ScenarioFile::parse(BUILTIN_SCENARIO, &Origin::Builtin).unwrap();
        let centre = file.path.waypoints[0].clone();
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        file.path.waypoints = (0..n)
            .map(|_| centre.iter().map(|c| c + 0.6 * (next() - 0.5)).collect())
            .collect();
        let s = Scenario::build(file, Origin::Builtin).unwrap();
        let ff = Feedforward::new(&s.model, &s.path, BaseMode::Free).unwrap();
        ff.pathdyn_size().0 as f64
    };
    let (p10, p40) = (pieces(10), pieces(40));
    assert!(p40 / 40.0 < 150.0, "{p40} pieces for 40 waypoints");
    assert!(
        p40 < 6.0 * p10,
        "{p10} pieces for 10 waypoints, {p40} for 40"
    );
}

/// A base mounted 1e308 m away makes the path dynamics NaN: the fit must not split forever
/// (it took 2.4 GB), and the plan must refuse the NaN.
#[test]
fn a_path_whose_dynamics_are_not_finite_is_refused_quickly() {
    let text = BUILTIN_SCENARIO.replace(
        "mount = { xyz = [1.0, 0.0, 2.5]",
        "mount = { xyz = [1.0, -1e308, 2.5]",
    );
    let file = ScenarioFile::parse(&text, &Origin::Builtin).unwrap();
    let s = Scenario::build(file, Origin::Builtin).unwrap();
    let started = Instant::now();
    let planned = Feedforward::new(&s.model, &s.path, BaseMode::Free)
        .map_err(|e| e.to_string())
        .and_then(|ff| {
            assert!(ff.pathdyn_size().0 <= 4096, "{:?}", ff.pathdyn_size());
            let profile = Profile::recursive(s.eta, 1.0).unwrap();
            sample(&ff, &profile, 400.0).map_err(|e| e.to_string())
        });
    let e = planned.map(|p| p.q_m[0]).unwrap_err();
    assert!(e.contains("not finite"), "{e}");
    assert!(started.elapsed() < Duration::from_secs(20));
}
