//! How the case study's end configurations were found (an ignored test: run it with
//! `cargo test --release --test case_study_search -- --ignored --nocapture`).
//!
//! A random search over joint space finds nothing (20,000 candidates of the first releases'
//! search, none clear): the target satellite, 4.3 m long and grasped on its end face, clears
//! the servicer only when it sticks out away from the servicer's end face. So the search is
//! over poses of the hand instead, each turned into joints by the inverse kinematics
//! (`flextraj::ik`, the solver of `flextraj ik`):
//!
//! - q_a: the hand 0.4–1.1 m above the end face (the grasp ≥ 0.4 m off it), 0.2–0.9 m from
//!   the mount across the face, its z axis (the target's axis) within 0.3 rad of the
//!   servicer's outward axis, any turn about it; solved from a seeded random start;
//! - q_b: the same pose moved by 0.2–0.5 m (every component ≥ 0.08 m) and turned by 0.2–0.5
//!   rad (every component of the rotation vector ≥ 0.08 rad), solved from q_a moved by a
//!   random 0.3–0.6 rad per joint so that every joint travels;
//! - both rounded to 0.01 rad (the values tested are those printed), kept when along the
//!   straight joint-space line (65 samples here; the certified check of `flextraj plan`
//!   afterwards) the pairs keep the clearances of the shipped scenarios with 2 cm to spare
//!   (`pairs_ok`), every joint moves ≥ 0.25 rad, every component of the payload's
//!   displacement is ≥ 0.1 m and of its rotation vector ≥ 0.1 rad, the plan at η0 is within
//!   the limits of case 1, and case 1's optimum binds on a wrist joint (w0, w1 or w2) first,
//!   as in the paper.
//!
//! The candidates that pass are printed best first (by the smallest distance of the pairs held
//! to 0.3 m).

mod common;

use flextraj::dynamics::Transform;
use flextraj::geometry::BodyKind;
use flextraj::ik::{solve, IkFrame, IkSettings};
use flextraj::scenario::{Origin, Scenario, ScenarioFile};
use flextraj::study;
use nalgebra::{Rotation3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn scenario_with(text: &str, qa: &[f64], qb: &[f64]) -> Scenario {
    let mut file = ScenarioFile::parse(text, &Origin::Builtin).unwrap();
    file.path.waypoints = vec![qa.to_vec(), qb.to_vec()];
    Scenario::build(file, Origin::Builtin).unwrap()
}

/// The links that hold the target: the wrist's two bodies (w1's and w2's, the hand merged
/// into the latter) sit against its end face by the grasp.
const HOLDING: [&str; 2] = ["left_lower_forearm", "left_wrist"];
/// The links the mount holds near the servicer's end face (the shoulder's s1 body and the
/// upper elbow).
const SHOULDER: [&str; 2] = ["left_lower_shoulder", "left_upper_elbow"];

/// Per pair class, the smallest distance on 65 samples of the line: pairs held to 0.3 m
/// (base–payload, payload–arm but the holding links, base–arm but the shoulder), the
/// holding links against the payload, the shoulder links against the base, the arm's own.
#[derive(Clone, Copy, Debug)]
struct Distances {
    outer: f64,
    holding: f64,
    shoulder: f64,
    inner: f64,
}

fn sampled(sc: &Scenario, qa: &[f64], qb: &[f64]) -> Distances {
    let g = &sc.geometry;
    let mut ws = g.distance_workspace();
    let mut d = vec![0.0; g.pairs().len()];
    let mut m = Distances {
        outer: f64::INFINITY,
        holding: f64::INFINITY,
        shoulder: f64::INFINITY,
        inner: f64::INFINITY,
    };
    for k in 0..=64 {
        let l = k as f64 / 64.0;
        let q: Vec<f64> = qa.iter().zip(qb).map(|(a, b)| a + l * (b - a)).collect();
        g.pair_distances(&q, &mut ws, &mut d).unwrap();
        for (p, &x) in g.pairs().iter().zip(&d) {
            let (a, b) = (&g.bodies()[p.a], &g.bodies()[p.b]);
            let slot = match (a.kind, b.kind) {
                (BodyKind::Link, BodyKind::Link) => &mut m.inner,
                (BodyKind::Link, BodyKind::Payload) if HOLDING.contains(&a.name.as_str()) => {
                    &mut m.holding
                }
                (BodyKind::Base, BodyKind::Link) if SHOULDER.contains(&b.name.as_str()) => {
                    &mut m.shoulder
                }
                _ => &mut m.outer,
            };
            *slot = slot.min(x);
        }
    }
    m
}

/// The clearances of the shipped scenarios, with 2 cm to spare.
fn pairs_ok(m: &Distances) -> bool {
    m.outer >= 0.32 && m.holding >= 0.07 && m.shoulder >= 0.07 && m.inner >= 0.02
}

/// The payload's displacement in B and its rotation vector (in B) between q_a and q_b.
fn payload_motion(sc: &Scenario, qa: &[f64], qb: &[f64]) -> ([f64; 3], [f64; 3]) {
    let g = &sc.geometry;
    let k = g.body_index("payload").unwrap();
    let id = Transform::identity();
    let xa = g.body_poses(qa, &id).unwrap()[k];
    let xb = g.body_poses(qb, &id).unwrap()[k];
    let dp = xb.translation() - xa.translation();
    let r = xb.rotation() * xa.rotation().transpose();
    let rot = Rotation3::from_matrix_unchecked(r).scaled_axis();
    ([dp.x, dp.y, dp.z], [rot.x, rot.y, rot.z])
}

fn round(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// A random value of magnitude in [lo, hi] and random sign.
fn signed(rng: &mut StdRng, lo: f64, hi: f64) -> f64 {
    let x = rng.random_range(lo..hi);
    if rng.random_bool(0.5) {
        x
    } else {
        -x
    }
}

/// A vector whose every component has magnitude ≥ `min`, of norm in [lo, hi].
fn spread(rng: &mut StdRng, min: f64, lo: f64, hi: f64) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            signed(rng, min, hi),
            signed(rng, min, hi),
            signed(rng, min, hi),
        );
        if (lo..=hi).contains(&v.norm()) {
            return v;
        }
    }
}

/// The hand's pose for q_a: see the module doc. The mount is at (1, 0, 2.5) in B.
fn start_pose(rng: &mut StdRng) -> Transform {
    let r = rng.random_range(0.2..0.9);
    let phi = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let p = Vector3::new(
        1.0 + r * phi.cos(),
        r * phi.sin(),
        2.5 + rng.random_range(0.4..1.1),
    );
    let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let tilt_dir = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let tilt = rng.random_range(0.0..0.3);
    let rot = Rotation3::from_scaled_axis(Vector3::new(tilt_dir.cos(), tilt_dir.sin(), 0.0) * tilt)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    Transform::new(rot, p)
}

fn random_q(rng: &mut StdRng, sc: &Scenario) -> Vec<f64> {
    sc.model
        .chain()
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower + 0.1..j.upper - 0.1))
        .collect()
}

/// One candidate (q_a, q_b) or `None` when the inverse kinematics does not reach a pose.
fn candidate(rng: &mut StdRng, sc: &Scenario) -> Option<(Vec<f64>, Vec<f64>)> {
    let hand = IkFrame::Link("left_hand".into());
    let settings = IkSettings::default();
    let joints = sc.model.chain().joints();
    let xa = start_pose(rng);
    let qa = solve(&sc.model, &hand, &xa, &random_q(rng, sc), &settings).ok()?;
    let dp = spread(rng, 0.08, 0.2, 0.5);
    let dr = spread(rng, 0.08, 0.2, 0.5);
    let rb = Rotation3::from_scaled_axis(dr).matrix() * xa.rotation();
    let xb = Transform::new(Rotation3::from_matrix_unchecked(rb), xa.translation() + dp);
    let start: Vec<f64> =
        qa.q.iter()
            .zip(joints)
            .map(|(q, j)| (q + signed(rng, 0.3, 0.6)).clamp(j.lower, j.upper))
            .collect();
    let qb = solve(&sc.model, &hand, &xb, &start, &settings).ok()?;
    let inside = |q: &[f64]| {
        q.iter()
            .zip(joints)
            .all(|(q, j)| *q >= j.lower + 0.02 && *q <= j.upper - 0.02)
    };
    let qa: Vec<f64> = qa.q.iter().map(|x| round(*x)).collect();
    let qb: Vec<f64> = qb.q.iter().map(|x| round(*x)).collect();
    (inside(&qa) && inside(&qb)).then_some((qa, qb))
}

#[test]
#[ignore]
fn search_end_configurations() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/case1_free.toml"
    ))
    .unwrap();
    let base = Scenario::build(
        ScenarioFile::parse(&text, &Origin::Builtin).unwrap(),
        Origin::Builtin,
    )
    .unwrap();
    let mut rng = StdRng::seed_from_u64(2022);
    let trials = common::stress_cases(4_000);
    let mut found = Vec::new();
    let mut reached = 0;
    for _ in 0..trials {
        let Some((qa, qb)) = candidate(&mut rng, &base) else {
            continue;
        };
        reached += 1;
        if qa.iter().zip(&qb).any(|(a, b)| (a - b).abs() < 0.25) {
            continue;
        }
        let m = sampled(&base, &qa, &qb);
        if !pairs_ok(&m) {
            continue;
        }
        let (dp, rot) = payload_motion(&base, &qa, &qb);
        if dp.iter().any(|x| x.abs() < 0.1) || rot.iter().any(|x| x.abs() < 0.1) {
            continue;
        }
        found.push((m, qa, qb, dp, rot));
    }
    found.sort_by(|a, b| b.0.outer.total_cmp(&a.0.outer));
    println!(
        "{} of {trials} candidates pass the geometric tests ({reached} reached by the IK)",
        found.len()
    );
    let mut shown = 0;
    for (m, qa, qb, dp, rot) in &found {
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
        if !["left_w0", "left_w1", "left_w2"].contains(&first.name.as_str()) {
            continue;
        }
        println!(
            "{m:.3?}\n  T_f(η0) {:.3} s, optimum {:.3} s binding {} {:?} ({:.4})\n  \
             q_a = {qa:?}\n  q_b = {qb:?}\n  Δp = {dp:.3?}, rotation {rot:.3?}",
            plan.summary.t_f,
            opt.summary.t_f,
            first.name,
            first.constraint,
            first.ratio.unwrap_or(0.0),
        );
        shown += 1;
        if shown == 12 {
            break;
        }
    }
}
