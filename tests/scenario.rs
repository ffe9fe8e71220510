//! Scenario loading: the built-in case study, and clear errors for bad input.

mod common;

use common::edited;
use flextraj::scenario::{BaseMode, Origin, Scenario, ScenarioFile, BUILTIN_SCENARIO};

#[test]
fn builtin_case_study_has_the_papers_figures() {
    let s = Scenario::load(None).expect("built-in scenario");
    assert_eq!(s.model.dof(), 7);
    assert_eq!(
        s.joint_names,
        ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]
    );
    assert_eq!(s.base_mode, BaseMode::Free);
    assert_eq!(s.rate, 400.0);
    let d = &s.model.drives()[4];
    assert_eq!(
        (d.stiffness, d.gear_ratio, d.motor_damping),
        (250.0, 18.0, 6.0)
    );
    assert!((d.motor_inertia - 0.5 * 10f64.powf(-3.5)).abs() < 1e-18);
    // Base: exactly the 6600 kg cylinder, B at its COM (the 1e-4 kg mount link left out).
    let base = s.model.base().inertia;
    assert_eq!(base.mass(), 6600.0);
    assert_eq!(base.com(), nalgebra::Vector3::zeros());
    // I_xx = m (3 r² + L²) / 12 about the COM.
    let ixx = 6600.0 * (3.0 * 1.5f64.powi(2) + 25.0) / 12.0;
    assert!((base.inertia_com()[(0, 0)] - ixx).abs() < 1e-9);
    let p = s.model.payload().expect("payload");
    assert_eq!(p.mass, 2200.0);
    // I_zz = m r²/2 for the target cylinder.
    assert!((p.inertia_com[(2, 2)] - 2200.0 * 0.49 / 2.0).abs() < 1e-9);
    assert_eq!(
        s.limits.motor_torque.as_deref(),
        Some(&[75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0][..])
    );
}

#[test]
fn margin_scales_every_limit() {
    let s = edited(&[("[limits]\n", "[limits]\nmargin = 20.0\njoint_speed = 0.1\n")]).unwrap();
    assert_eq!(s.limits.motor_torque.as_ref().unwrap()[0], 60.0);
    assert!((s.limits.joint_speed.as_ref().unwrap()[3] - 0.08).abs() < 1e-15);
}

#[test]
fn bad_values_are_named() {
    let cases = [
        (
            "stiffness = [843.0, 843.0,",
            "stiffness = [-843.0, 843.0,",
            "drives.stiffness[0]",
        ),
        (
            "stiffness = [843.0, 843.0,",
            "stiffness = [843.0,",
            "drives.stiffness",
        ),
        (
            "link_damping = 0.0",
            "link_damping = -1.0",
            "drives.link_damping[0]",
        ),
        (
            "link = \"left_hand\"",
            "link = \"no_such_link\"",
            "no_such_link",
        ),
        ("rate = 400.0", "rate = 0.0", "control.rate"),
        ("rate = 400.0", "rate = nan", "control.rate"),
        ("eta = [0.04,", "eta = [-0.04,", "profile.eta.v"),
        ("mass = 6600.0", "mass = -6600.0", "base.body"),
        (
            "[-0.41, -1.6, 2.37, 0.68, 1.62, -0.16, 1.9]",
            "[-0.41, -1.6, 2.37, 0.68, 1.62, -0.16]",
            "path.waypoints[0]",
        ),
        (
            "[-0.98, -1.12, 2.78, 0.09, 2.02, 0.2, 2.59]",
            "[-0.98, -1.12, 2.78, 3.0, 2.02, 0.2, 2.59]",
            "left_e1",
        ),
        ("mode = \"free\"", "mode = \"floating\"", "mode"),
        ("[limits]\n", "[limits]\nmargin = 100.0\n", "limits.margin"),
    ];
    for (from, to, needle) in cases {
        let err = edited(&[(from, to)]).expect_err(&format!("'{to}' must be rejected"));
        assert!(
            err.contains(needle),
            "error for '{to}' should name '{needle}': {err}"
        );
    }
}

#[test]
fn unknown_fields_are_rejected() {
    let err = edited(&[("[control]\n", "[control]\nrat = 3\n")]).unwrap_err();
    assert!(err.contains("rat"), "{err}");
}

/// A scenario file written back as TOML and read again describes the same scenario: every
/// shipped scenario, compared field by field through its debug form and through the model it
/// builds.
#[test]
fn scenario_files_round_trip_through_toml() {
    let shipped = [
        ("builtin", BUILTIN_SCENARIO.to_string()),
        (
            "case1",
            std::fs::read_to_string("scenarios/case1_free.toml").expect("case 1"),
        ),
        (
            "case3",
            std::fs::read_to_string("scenarios/case3_controlled.toml").expect("case 3"),
        ),
    ];
    for (name, text) in shipped {
        let file = ScenarioFile::parse(&text, &Origin::Builtin).expect(name);
        let written = toml::to_string(&file).expect("serialisable");
        let again = ScenarioFile::parse(&written, &Origin::Builtin).expect("re-parsed");
        assert_eq!(format!("{file:?}"), format!("{again:?}"), "{name}");
        let (a, b) = (
            Scenario::build(file, Origin::Builtin).expect(name),
            Scenario::build(again, Origin::Builtin).expect(name),
        );
        assert_eq!(a.joint_names, b.joint_names, "{name}");
        assert_eq!(a.limits, b.limits, "{name}");
        assert_eq!(a.model.dof(), b.model.dof(), "{name}");
        assert_ne!(written, "", "{name}");
    }
}
