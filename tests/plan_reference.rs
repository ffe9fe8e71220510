//! The sampled plan against the reference sampler of `common/reference_plan.rs`: the plain loop
//! the planner ran before it was streamlined, kept as the definition of what `plan::sample`
//! computes.
//! Every column must agree within 1e-12 of its largest value, on every base, with gravity, and
//! with link damping (b_l > 0, where the plan runs on while the motors settle).

#[path = "common/reference_plan.rs"]
mod reference_plan;

use flextraj::dynamics::{Model, ModelSpec};
use flextraj::feedforward::Feedforward;
use flextraj::plan::{sample, Plan};
use flextraj::profile::Profile;
use flextraj::scenario::{BaseMode, Scenario};
use reference_plan::{reference, Columns};

/// Every column of `plan` within 1e-12 of the reference's largest |value|; returns the largest
/// relative difference seen.
fn assert_same(what: &str, plan: &Plan, r: &Columns) -> f64 {
    let columns: [(&str, &[f64], &[f64]); 9] = [
        ("t", &plan.t, &r.t),
        ("lambda", &plan.lambda, &r.lambda),
        ("q", &plan.q, &r.q),
        ("qd", &plan.qd, &r.qd),
        ("q_m", &plan.q_m, &r.q_m),
        ("tau_m", &plan.tau_m, &r.tau_m),
        ("tau_m_discrete", &plan.tau_m_discrete, &r.tau_m_discrete),
        ("f_b", &plan.f_b, &r.f_b),
        ("q_m_naive", &plan.q_m_naive, &r.q_m_naive),
    ];
    let mut worst = 0.0f64;
    for (name, got, want) in columns {
        assert_eq!(got.len(), want.len(), "{what}: column {name} length");
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            let diff = (g - w).abs() / scale;
            assert!(
                diff <= 1e-12,
                "{what}: column {name}[{i}] = {g}, reference {w} ({diff:.1e} of the column's scale)"
            );
            worst = worst.max(diff);
        }
    }
    worst
}

#[test]
fn the_sampled_plan_equals_the_reference_loop_on_every_base() {
    let s = Scenario::load(None).unwrap();
    let profile = Profile::recursive(s.eta, 1.0).unwrap();
    for mode in [BaseMode::Fixed, BaseMode::Controlled, BaseMode::Free] {
        let ff = Feedforward::new(&s.model, &s.path, mode).unwrap();
        let plan = sample(&ff, &profile, 400.0).unwrap();
        let worst = assert_same(
            &format!("{mode} base"),
            &plan,
            &reference(&ff, &profile, 400.0),
        );
        assert!(plan.f_b.is_empty() == (mode != BaseMode::Controlled));
        eprintln!("{mode} base: largest difference {worst:.1e} of a column's scale");
    }
}

#[test]
fn the_sampled_plan_equals_the_reference_loop_with_gravity_and_link_damping() {
    let s = Scenario::load(None).unwrap();
    let mut spec: ModelSpec = s.model.spec().clone();
    spec.gravity = nalgebra::Vector3::new(0.3, -0.2, -9.81);
    for d in &mut spec.drives {
        d.link_damping = 2.0;
    }
    let model = Model::new(spec).unwrap();
    // A faster law keeps the test short; the motors then settle after it.
    let eta = flextraj::optimize::scaling::scaled(s.eta, 3.0);
    let profile = Profile::recursive(eta, 1.0).unwrap();
    for mode in [BaseMode::Fixed, BaseMode::Controlled] {
        let ff = Feedforward::new(&model, &s.path, mode).unwrap();
        let plan = sample(&ff, &profile, 400.0).unwrap();
        assert!(
            plan.t.len() > (profile.duration() * 400.0).ceil() as usize + 1,
            "{mode}: the plan goes on while the motors settle"
        );
        assert_same(
            &format!("{mode} base, gravity, b_l = 2"),
            &plan,
            &reference(&ff, &profile, 400.0),
        );
    }
}
