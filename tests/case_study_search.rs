//! How the case study's end configurations were found (an ignored test: run it with
//! `cargo test --release --test case_study_search -- --ignored --nocapture`; about two
//! minutes: 2,000 q_a, `FLEXTRAJ_STRESS_CASES` for another number).
//!
//! The pairs and their clearances are those of the shipped scenario
//! (`scenarios/case1_free.toml`, `[geometry]`, the same in the built-in scenario and the other
//! case files), so that the search looks for what `flextraj plan` checks:
//!
//! - q_a drawn uniformly within the joint limits (0.1 rad inside) and rounded to 0.01 rad,
//!   kept when every checked pair keeps its clearance with 2 cm to spare at q_a;
//! - q_b = q_a with every joint moved by 0.3–0.7 rad (random sign, 0.02 rad inside the limits),
//!   several per q_a, kept when along the straight joint-space line (65 samples here; the
//!   certified check of `flextraj plan` afterwards) every checked pair keeps its clearance with
//!   2 cm to spare, every component of the payload's displacement is ≥ 0.1 m and of its
//!   rotation vector ≥ 0.1 rad;
//! - then the plan at η0 within the limits of case 1, and case 1's optimum binding on a wrist
//!   joint (w0, w1 or w2) first, as in the paper.
//!
//! A random search over joint space with the target held to 0.3 m of every link finds nothing:
//! the lower elbow's cylinder is never more than 0.25 m from the target (2,000 random
//! configurations), which is why that pair has its own clearance in the scenario. The candidates
//! that pass are printed best first (by the smallest distance of the pairs held to the
//! scenario's clearance, 0.3 m).

mod common;

use flextraj::dynamics::Transform;
use flextraj::scenario::{Origin, Scenario, ScenarioFile};
use flextraj::study;
use nalgebra::Rotation3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn shipped() -> (String, Scenario) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/case1_free.toml"
    ))
    .unwrap();
    let sc = Scenario::build(
        ScenarioFile::parse(&text, &Origin::Builtin).unwrap(),
        Origin::Builtin,
    )
    .unwrap();
    (text, sc)
}

fn scenario_with(text: &str, qa: &[f64], qb: &[f64]) -> Scenario {
    let mut file = ScenarioFile::parse(text, &Origin::Builtin).unwrap();
    file.path.waypoints = vec![qa.to_vec(), qb.to_vec()];
    Scenario::build(file, Origin::Builtin).unwrap()
}

/// Per pair, the smallest distance seen so far.
struct Seen {
    d: Vec<f64>,
    buf: Vec<f64>,
    ws: flextraj::geometry::distance::DistanceWorkspace,
}

impl Seen {
    fn new(sc: &Scenario) -> Seen {
        let n = sc.geometry.pairs().len();
        Seen {
            d: vec![f64::INFINITY; n],
            buf: vec![0.0; n],
            ws: sc.geometry.distance_workspace(),
        }
    }

    fn reset(&mut self) {
        self.d.iter_mut().for_each(|x| *x = f64::INFINITY);
    }

    /// Folds the distances at `q` in; false when a checked pair is within 2 cm of its
    /// clearance.
    fn at(&mut self, sc: &Scenario, q: &[f64]) -> bool {
        let g = &sc.geometry;
        g.pair_distances(q, &mut self.ws, &mut self.buf).unwrap();
        let mut ok = true;
        for ((m, &x), p) in self.d.iter_mut().zip(&self.buf).zip(g.pairs()) {
            *m = m.min(x);
            if p.check && x < p.clearance + 0.02 {
                ok = false;
            }
        }
        ok
    }

    /// The smallest distance of the pairs held to the scenario's clearance.
    fn outer(&self, sc: &Scenario) -> f64 {
        let g = &sc.geometry;
        let c = g.clearance();
        self.d
            .iter()
            .zip(g.pairs())
            .filter(|(_, p)| p.check && p.clearance == c)
            .map(|(x, _)| *x)
            .fold(f64::INFINITY, f64::min)
    }
}

/// Along the line from `qa` to `qb` on 65 samples (`seen` reset first).
fn line_ok(sc: &Scenario, qa: &[f64], qb: &[f64], seen: &mut Seen) -> bool {
    seen.reset();
    let mut q = vec![0.0; qa.len()];
    (0..=64).all(|k| {
        let l = k as f64 / 64.0;
        for ((x, a), b) in q.iter_mut().zip(qa).zip(qb) {
            *x = a + l * (b - a);
        }
        seen.at(sc, &q)
    })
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

fn random_q(rng: &mut StdRng, sc: &Scenario) -> Vec<f64> {
    sc.model
        .chain()
        .joints()
        .iter()
        .map(|j| round(rng.random_range(j.lower + 0.1..j.upper - 0.1)))
        .collect()
}

/// q_a moved by 0.3–0.7 rad per joint, the other way when one way leaves the limits.
fn moved(rng: &mut StdRng, sc: &Scenario, qa: &[f64]) -> Vec<f64> {
    qa.iter()
        .zip(sc.model.chain().joints())
        .map(|(q, j)| {
            let d = signed(rng, 0.3, 0.7);
            let (lo, hi) = (j.lower + 0.02, j.upper - 0.02);
            let x = if (lo..=hi).contains(&(q + d)) {
                q + d
            } else {
                q - d
            };
            round(x.clamp(lo, hi))
        })
        .collect()
}

struct Found {
    outer: f64,
    qa: Vec<f64>,
    qb: Vec<f64>,
    d: Vec<f64>,
    dp: [f64; 3],
    rot: [f64; 3],
}

#[test]
#[ignore]
fn search_end_configurations() {
    let (text, sc) = shipped();
    let mut rng = StdRng::seed_from_u64(2022);
    let starts = common::stress_cases(2_000);
    let per_start = 40;
    let started = std::time::Instant::now();
    let mut seen = Seen::new(&sc);
    let (mut kept_a, mut found) = (0, Vec::new());
    for _ in 0..starts {
        let qa = random_q(&mut rng, &sc);
        seen.reset();
        if !seen.at(&sc, &qa) {
            continue;
        }
        kept_a += 1;
        for _ in 0..per_start {
            let qb = moved(&mut rng, &sc, &qa);
            if qa.iter().zip(&qb).any(|(a, b)| (a - b).abs() < 0.25) {
                continue;
            }
            if !line_ok(&sc, &qa, &qb, &mut seen) {
                continue;
            }
            let (dp, rot) = payload_motion(&sc, &qa, &qb);
            if dp.iter().any(|x| x.abs() < 0.1) || rot.iter().any(|x| x.abs() < 0.1) {
                continue;
            }
            found.push(Found {
                outer: seen.outer(&sc),
                qa: qa.clone(),
                qb,
                d: seen.d.clone(),
                dp,
                rot,
            });
        }
    }
    found.sort_by(|a, b| b.outer.total_cmp(&a.outer));
    println!(
        "{} pairs (q_a, q_b) pass the geometric tests, from {kept_a} of {starts} q_a ({:.1?})",
        found.len(),
        started.elapsed()
    );
    let g = &sc.geometry;
    let checked = std::time::Instant::now();
    let mut shown = 0;
    for f in &found {
        let sc = scenario_with(&text, &f.qa, &f.qb);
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
            "outer {:.3} m\n  T_f(η0) {:.3} s, optimum {:.3} s binding {} {:?} ({:.4})\n  \
             q_a = {:?}\n  q_b = {:?}\n  Δp = {:.3?}, rotation {:.3?}",
            f.outer,
            plan.summary.t_f,
            opt.summary.t_f,
            first.name,
            first.constraint,
            first.ratio.unwrap_or(0.0),
            f.qa,
            f.qb,
            f.dp,
            f.rot,
        );
        for (p, x) in g.pairs().iter().zip(&f.d) {
            if p.check && *x < p.clearance + 0.1 {
                println!(
                    "    {}–{} {x:.3} m (clearance {} m)",
                    g.bodies()[p.a].name,
                    g.bodies()[p.b].name,
                    p.clearance
                );
            }
        }
        shown += 1;
        if shown == 6 || checked.elapsed().as_secs() > 120 {
            break;
        }
    }
}
