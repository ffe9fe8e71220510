//! How the case study's end configurations were found (an ignored test: run it with
//! `cargo test --release --test case_study_search -- --ignored --nocapture`).
//!
//! A seeded random search over q_a in the joint limits and q_b = q_a + δ (every |δ_j| in
//! [0.3, 0.8] rad, random signs; all on a 0.05 rad grid), kept when, along the straight joint-space line:
//!
//! - every pair of bodies that involves the base or the payload stays ≥ 0.35 m apart (0.3 m
//!   is asked; 64 samples here, the certified check afterwards), except the shoulder and upper
//!   elbow links against the base, which the mount holds within 0.3 m of the end face (the
//!   shoulder's cylinder 0.22 m above it at every q);
//! - the arm's own links keep ≥ 5 mm;
//! - the payload moves in six degrees of freedom: each component of its displacement in B
//!   ≥ 0.15 m and each component of its rotation vector ≥ 0.1 rad;
//! - the plan at η0 is within the limits of case 1, and case 1's optimum binds on a wrist
//!   joint (w0, w1 or w2) first, as in the paper.
//!
//! The candidates that pass are printed best first (by the smallest base/payload distance).

mod common;

use flextraj::geometry::BodyKind;
use flextraj::scenario::{Origin, Scenario, ScenarioFile};
use flextraj::study;
use rand::{Rng, SeedableRng};

fn scenario_with(text: &str, qa: &[f64], qb: &[f64]) -> Scenario {
    let mut file = ScenarioFile::parse(text, &Origin::Builtin).unwrap();
    file.path.waypoints = vec![qa.to_vec(), qb.to_vec()];
    Scenario::build(file, Origin::Builtin).unwrap()
}

/// The smallest base/payload distance and the smallest arm–arm distance on 64 samples.
fn sampled(sc: &Scenario, qa: &[f64], qb: &[f64]) -> (f64, f64) {
    let g = &sc.geometry;
    let mut ws = g.distance_workspace();
    let mut d = vec![0.0; g.pairs().len()];
    let (mut outer, mut inner) = (f64::INFINITY, f64::INFINITY);
    for k in 0..=64 {
        let l = k as f64 / 64.0;
        let q: Vec<f64> = qa.iter().zip(qb).map(|(a, b)| a + l * (b - a)).collect();
        g.pair_distances(&q, &mut ws, &mut d).unwrap();
        for (p, &x) in g.pairs().iter().zip(&d) {
            let (a, b) = (&g.bodies()[p.a], &g.bodies()[p.b]);
            // The shoulder and upper arm sit within 0.3 m of the end face by the mount.
            let shoulder = a.name == "base"
                && ["left_lower_shoulder", "left_upper_elbow"].contains(&b.name.as_str());
            if a.kind == BodyKind::Link && b.kind == BodyKind::Link {
                inner = inner.min(x);
            } else if !shoulder {
                outer = outer.min(x);
            }
        }
    }
    (outer, inner)
}

/// The payload's displacement in B and its rotation vector between q_a and q_b.
fn payload_motion(sc: &Scenario, qa: &[f64], qb: &[f64]) -> ([f64; 3], [f64; 3]) {
    let g = &sc.geometry;
    let k = g.body_index("payload").unwrap();
    let id = flextraj::dynamics::Transform::identity();
    let xa = g.body_poses(qa, &id).unwrap()[k];
    let xb = g.body_poses(qb, &id).unwrap()[k];
    let dp = xb.translation() - xa.translation();
    let r = xa.rotation().transpose() * xb.rotation();
    let rot = nalgebra::Rotation3::from_matrix_unchecked(r).scaled_axis();
    let rot_b = xa.rotation() * rot;
    ([dp.x, dp.y, dp.z], [rot_b.x, rot_b.y, rot_b.z])
}

/// To a multiple of 0.05 rad, so that the printed values are those tested.
fn round(x: f64) -> f64 {
    (x * 20.0).round() / 20.0
}

#[test]
#[ignore]
fn search_end_configurations() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/case1_free.toml"
    ))
    .unwrap();
    let base = scenario_with(&text, &common::Q_A, &common::Q_B);
    let joints = base.model.chain().joints().to_vec();
    let mut rng = rand::rngs::StdRng::seed_from_u64(20);
    let mut found = Vec::new();
    let trials = common::stress_cases(20_000);
    for _ in 0..trials {
        let qa: Vec<f64> = joints
            .iter()
            .map(|j| round(rng.random_range(j.lower + 0.1..j.upper - 0.1)))
            .collect();
        let qb: Vec<f64> = qa
            .iter()
            .map(|a| {
                let d = round(rng.random_range(0.3..0.8));
                if rng.random_bool(0.5) {
                    a + d
                } else {
                    a - d
                }
            })
            .collect();
        if qb
            .iter()
            .zip(&joints)
            .any(|(q, j)| *q < j.lower + 0.05 || *q > j.upper - 0.05)
        {
            continue;
        }
        let (outer, inner) = sampled(&base, &qa, &qb);
        if outer < 0.35 || inner < 0.005 {
            continue;
        }
        let (dp, rot) = payload_motion(&base, &qa, &qb);
        if dp.iter().any(|x| x.abs() < 0.15) || rot.iter().any(|x| x.abs() < 0.1) {
            continue;
        }
        found.push((outer, inner, qa, qb, dp, rot));
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!(
        "{} of {trials} candidates pass the geometric tests",
        found.len()
    );
    let mut shown = 0;
    for (outer, inner, qa, qb, dp, rot) in found.iter().take(40) {
        let sc = scenario_with(&text, qa, qb);
        let Ok(plan) = study::plan(&sc, &study::PlanOptions::default()) else {
            continue;
        };
        if plan.summary.status != study::PlanStatus::WithinLimits {
            continue;
        }
        let Ok(opt) = study::optimize(&sc, &study::OptimizeOptions::default(), &mut |_| {}) else {
            continue;
        };
        let first = &opt.summary.binding[0];
        let wrist = ["left_w0", "left_w1", "left_w2"].contains(&first.name.as_str());
        println!(
            "outer {outer:.3} m, arm {inner:.4} m, T_f(η0) {:.3} s, optimum {:.3} s binding {} \
             {:?} ({:.4}){}\n  q_a = {:?}\n  q_b = {:?}\n  Δp = {dp:.3?}, rotation {rot:.3?}",
            plan.summary.t_f,
            opt.summary.t_f,
            first.name,
            first.constraint,
            first.ratio.unwrap_or(0.0),
            if wrist { "  ← wrist" } else { "" },
            qa,
            qb,
        );
        shown += 1;
        if shown == 12 {
            break;
        }
    }
}
