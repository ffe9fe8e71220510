//! Collision keep-outs in the path optimiser (`optimize --path free` on
//! scenarios/case1_keepout.toml: a sphere across the straight path of the payload), at a coarse
//! grid and a small budget. The optimised path clears the sphere by the clearance along the
//! whole motion — certified by the continuous check and by a dense sampling of the distances,
//! the payload's one also in closed form (sphere against solid cylinder) — keeps the end
//! configurations, and its time law holds every limit; keep-outs at the ends are clear errors;
//! a keep-out far from the motion changes nothing, bit for bit.

use flextraj::dynamics::model::Shape;
use flextraj::feedforward::{Feedforward, Instant};
use flextraj::optimize::constraints::Constraints;
use flextraj::path::{Jet, Path};
use flextraj::pathopt::PathSettings;
use flextraj::plan::{peaks, PeakScratch};
use flextraj::scenario::{Scenario, ScenarioFile};
use flextraj::study::{self, OptimizeOptions, PathOutcome};
use nalgebra::Vector3;
use std::path::PathBuf;
use std::sync::OnceLock;

const M: usize = 60;

fn scenario_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

fn settings() -> PathSettings {
    PathSettings {
        max_evaluations: 4,
        ..PathSettings::default()
    }
}

fn keepout_file() -> (ScenarioFile, flextraj::scenario::Origin) {
    ScenarioFile::load(Some(&scenario_file("case1_keepout.toml"))).unwrap()
}

fn optimize(sc: &Scenario) -> Result<PathOutcome, flextraj::Error> {
    study::optimize_free_path(sc, &OptimizeOptions::default(), M, &settings(), &mut |_| {})
}

/// The error of an optimisation that must fail.
fn refusal(sc: &Scenario) -> String {
    match optimize(sc) {
        Ok(_) => panic!("the optimisation succeeded"),
        Err(e) => e.to_string(),
    }
}

fn keepout() -> &'static (Scenario, PathOutcome) {
    static OUT: OnceLock<(Scenario, PathOutcome)> = OnceLock::new();
    OUT.get_or_init(|| {
        let sc = Scenario::load(Some(&scenario_file("case1_keepout.toml"))).unwrap();
        let out = optimize(&sc).expect("free path around the keep-out");
        (sc, out)
    })
}

/// The keep-out sphere of the scenario: centre in B, radius.
fn sphere(file: &ScenarioFile) -> (Vector3<f64>, f64) {
    let k = &file.geometry.keep_out[0];
    let Shape::Sphere { radius } = k.shape else {
        panic!("the keep-out is a sphere")
    };
    (Vector3::from(k.pose.xyz), radius)
}

/// Signed distance of a sphere (centre `c` in B, radius `r`) from the payload, a solid
/// cylinder along z of its COM frame, at the joint angles `q`: closed form.
fn sphere_payload_distance(sc: &Scenario, q: &[f64], c: &Vector3<f64>, r: f64) -> f64 {
    let payload = sc.file.payload.as_ref().expect("a payload");
    let flextraj::scenario::BodySpec::Cylinder { radius, length, .. } = payload.body else {
        panic!("the payload is a cylinder")
    };
    let x = flextraj::ik::frame_pose(&sc.model, &flextraj::ik::IkFrame::Payload, q).unwrap();
    let p = x.rotation().transpose() * (c - x.translation());
    let (radial, axial) = ((p.x * p.x + p.y * p.y).sqrt(), p.z.abs());
    let (dr, dz) = (radial - radius, axial - 0.5 * length);
    let to_cylinder = if dr > 0.0 || dz > 0.0 {
        (dr.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt()
    } else {
        dr.max(dz)
    };
    to_cylinder - r
}

#[test]
fn the_start_path_collides_and_plan_refuses_it() {
    let (sc, out) = keepout();
    let c = out
        .summary
        .clearance
        .as_ref()
        .expect("clearance in summary.json");
    assert!(c.checked);
    let start_margin = c.start_margin.unwrap();
    assert!(start_margin < 0.0, "start margin {start_margin}");
    assert_eq!(c.start.binding().unwrap().b, "antenna");
    assert!(out.solution.phase1_steps > 0);
    let Err(e) = study::plan(sc, &study::PlanOptions::default()) else {
        panic!("plan accepts the colliding path")
    };
    let e = e.to_string();
    assert!(
        e.contains("'payload'") && e.contains("'antenna'") && e.contains("collide"),
        "{e}"
    );
}

#[test]
fn the_optimised_path_clears_the_keep_out_along_the_whole_motion() {
    let (sc, out) = keepout();
    let result = &out.scenario;
    assert!(out.solution.improved);
    assert!(
        result.file.path.bspline.is_some(),
        "the result's path is exported"
    );
    let geometry = &result.geometry;
    let checked: Vec<usize> = (0..geometry.pairs().len())
        .filter(|&k| geometry.pairs()[k].check)
        .collect();
    assert!(!checked.is_empty());
    // Certified: the continuous check of the exported path, recomputed.
    let certified = geometry.path_clearance(&result.path).unwrap();
    for p in certified.pairs.iter().filter(|p| p.check) {
        assert!(
            p.distance - certified.tolerance >= p.clearance,
            "{}–{}: {} m at λ = {} (clearance {} m, tolerance {} m)",
            p.a,
            p.b,
            p.distance,
            p.lambda,
            p.clearance,
            certified.tolerance
        );
    }
    let summary = out.summary.clearance.as_ref().unwrap();
    assert!(summary.result_margin.unwrap() >= 0.0);
    // `binds`: the closest checked pair within 1 cm of its clearance.
    assert_eq!(summary.binds, summary.result_margin.unwrap() < 0.01);
    // Dense: every checked pair at 4001 points, and the payload–sphere distance in closed form.
    let (centre, r) = sphere(&sc.file);
    let payload_pair = checked
        .iter()
        .copied()
        .find(|&k| {
            let p = &geometry.pairs()[k];
            let names = [&geometry.bodies()[p.a].name, &geometry.bodies()[p.b].name];
            names.contains(&&"payload".to_string()) && names.contains(&&"antenna".to_string())
        })
        .expect("payload–antenna is checked");
    let mut ws = geometry.distance_workspace();
    let mut jet = Jet::new(result.path.dof());
    let mut smallest = f64::INFINITY;
    let mut start_smallest = f64::INFINITY;
    for k in 0..=4000 {
        let l = k as f64 / 4000.0;
        result.path.eval(l, &mut jet);
        let q = jet.order(0).to_vec();
        for &i in &checked {
            let d = geometry.pair_distance(&q, i, &mut ws).unwrap();
            assert!(
                d >= geometry.pairs()[i].clearance,
                "pair {i} at λ = {l}: {d} m"
            );
            if i == payload_pair {
                let closed = sphere_payload_distance(result, &q, &centre, r);
                assert!((closed - d).abs() < 1e-6, "λ = {l}: {closed} against {d}");
                smallest = smallest.min(closed);
            }
        }
        sc.path.eval(l, &mut jet);
        start_smallest = start_smallest.min(sphere_payload_distance(sc, jet.order(0), &centre, r));
    }
    let clearance = geometry.pairs()[payload_pair].clearance;
    assert!(smallest >= clearance, "closed form {smallest} m");
    assert!(
        start_smallest < 0.0,
        "the line enters the sphere: {start_smallest}"
    );
    // The continuous check is no weaker than the dense one.
    assert!(summary.result.binding().unwrap().distance <= smallest + 1e-9);
    // `plan` accepts the exported scenario along the result's law.
    let planned = study::plan_law(
        &Feedforward::new(&result.model, &result.path, result.base_mode).unwrap(),
        result,
        out.solution.free.profile.clone(),
        None,
        std::time::Instant::now(),
    )
    .expect("the exported path plans");
    assert_eq!(planned.plan.q, out.solution.free.plan.q);
    let c = study::clearance(result, &out.solution.free.profile).unwrap();
    assert!(c.is_some());
}

#[test]
fn the_ends_stay_and_the_time_law_holds_every_limit() {
    let (sc, out) = keepout();
    let result = &out.scenario;
    let (mut a, mut b) = (Jet::new(7), Jet::new(7));
    for l in [0.0, 1.0] {
        sc.path.eval(l, &mut a);
        result.path.eval(l, &mut b);
        for (x, y) in a.order(0).iter().zip(b.order(0)) {
            assert!((x - y).abs() <= 1e-12, "λ = {l}: {x} against {y}");
        }
    }
    assert_eq!(result.file.path.waypoints[0], sc.file.path.waypoints[0]);
    assert_eq!(result.file.path.waypoints[1], sc.file.path.waypoints[1]);
    // Every limit, recomputed from the exported path and law: exact peaks and a dense check.
    let law = &out.solution.free.profile;
    let ff = Feedforward::new(&result.model, &result.path, result.base_mode).unwrap();
    let constraints =
        Constraints::new(&result.limits, &result.joint_names, result.base_mode).unwrap();
    let mut ps = PeakScratch::new(&ff);
    let exact = constraints.worst_of_peaks(&peaks(&ff, law, &mut ps)).ratio;
    assert!(
        exact <= 1.0 + 1e-6 && exact > 0.999,
        "exact worst ratio {exact}"
    );
    let mut scratch = ff.scratch();
    let mut at = Instant::new(ff.dof());
    let mut values = vec![0.0; constraints.channels().len()];
    let mut worst = 0.0f64;
    for seg in law.segments().iter().filter(|s| s.duration > 0.0) {
        for k in 0..=20 {
            ff.eval(
                &seg.state_at(seg.duration * k as f64 / 20.0),
                &mut scratch,
                &mut at,
            );
            constraints.values(&at, &mut values);
            for (y, inv) in values.iter().zip(constraints.inverse_limits()) {
                worst = worst.max(y.abs() * inv);
            }
        }
    }
    assert!(worst <= 1.0 + 1e-6, "dense worst ratio {worst}");
    // The joint limits: the control points within the box (convex hull).
    let joints = result.model.chain().joints();
    for p in out.solution.path.points() {
        for (q, j) in p.iter().zip(joints) {
            assert!(*q >= j.lower && *q <= j.upper);
        }
    }
    assert_eq!(out.summary.t_f, law.duration());
    // The binding limits are named with their channel, joint and λ.
    assert!(!out.summary.binding.is_empty());
    for e in &out.summary.binding {
        assert!(e.constraint.is_some() && (0.0..=1.0).contains(&e.lambda));
    }
}

#[test]
fn a_keep_out_overlapping_an_end_is_a_clear_error() {
    let (file, origin) = keepout_file();
    let sc = Scenario::build(file.clone(), origin.clone()).unwrap();
    let frame = flextraj::ik::IkFrame::Payload;
    let at = |q: &[f64]| {
        *flextraj::ik::frame_pose(&sc.model, &frame, q)
            .unwrap()
            .translation()
    };
    // Inside the payload at the start: the scenario is refused, naming the keep-out.
    let mut f = file.clone();
    f.geometry.keep_out[0].pose.xyz = at(&file.path.waypoints[0]).into();
    f.geometry.keep_out[0].shape = Shape::Sphere { radius: 0.1 };
    let e = Scenario::build(f, origin.clone()).unwrap_err().to_string();
    assert!(
        e.contains("keep_out 'antenna'") && e.contains("payload") && e.contains("start"),
        "{e}"
    );
    // Inside the payload at the end: the optimiser refuses it before any search.
    let mut f = file.clone();
    f.geometry.keep_out[0].pose.xyz = at(&file.path.waypoints[1]).into();
    f.geometry.keep_out[0].shape = Shape::Sphere { radius: 0.1 };
    let sc_end = Scenario::build(f, origin.clone()).unwrap();
    let e = refusal(&sc_end);
    assert!(
        e.contains("keep_out 'antenna'")
            && e.contains("overlaps body")
            && e.contains("end configuration (λ = 1)"),
        "{e}"
    );
    // Clear of the end but within its clearance: refused too, with the distance.
    let mut f = file.clone();
    let (centre, r) = sphere(&file);
    let d = sphere_payload_distance(&sc, &file.path.waypoints[0], &centre, r);
    assert!(d > 0.05, "{d}");
    // (The start is nearer the sphere than the end.)
    assert!(d < sphere_payload_distance(&sc, &file.path.waypoints[1], &centre, r));
    for p in f.geometry.pairs.iter_mut() {
        if p.bodies.iter().any(|b| b == "keep_out") {
            p.clearance = Some(d + 0.02);
        }
    }
    let sc_close = Scenario::build(f, origin).unwrap();
    let e = refusal(&sc_close);
    assert!(
        e.contains("keep_out 'antenna'") && e.contains("m from body 'payload'"),
        "{e}"
    );
}

#[test]
fn a_keep_out_far_from_the_motion_changes_nothing() {
    // The shipped case 1 against the same case with a far keep-out added to its checked
    // pairs: the same path and T_f, bit for bit.
    let plain = Scenario::load(Some(&scenario_file("case1_free.toml"))).unwrap();
    let a = optimize(&plain).unwrap();
    let (mut file, origin) = keepout_file();
    file.name = plain.file.name.clone();
    file.geometry.keep_out[0].pose.xyz = [40.0, 40.0, 40.0];
    let far = Scenario::build(file, origin).unwrap();
    let b = optimize(&far).unwrap();
    assert!(a.solution.improved);
    assert_eq!(a.summary.t_f.to_bits(), b.summary.t_f.to_bits());
    assert_eq!(a.solution.path.points(), b.solution.path.points());
    assert_eq!(a.summary.search.history, b.summary.search.history);
    let c = b.summary.clearance.as_ref().unwrap();
    assert!(c.checked);
    let antenna: Vec<_> = c
        .result
        .pairs
        .iter()
        .filter(|p| p.a == "antenna" || p.b == "antenna")
        .collect();
    assert!(!antenna.is_empty());
    assert!(antenna.iter().all(|p| p.distance > 30.0), "{antenna:?}");
    assert_eq!(b.solution.phase1_steps, 0);
    assert_eq!(b.solution.collision_rejections, 0);
    // Every pair of the shipped case is measured alike in both.
    let ca = a.summary.clearance.as_ref().unwrap();
    assert!(ca.checked);
    for p in &ca.result.pairs {
        let q = c.result.pairs.iter().find(|q| q.a == p.a && q.b == p.b);
        assert_eq!(
            q.map(|q| q.distance.to_bits()),
            Some(p.distance.to_bits()),
            "{}–{}",
            p.a,
            p.b
        );
    }
}
