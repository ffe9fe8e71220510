//! The path of free shape (`optimize --path free`) on case 1 at a coarse grid and a small
//! budget: never longer than the fixed path's free-form optimum, the exported path and time law
//! reproduce the plan bit for bit from the folder alone, every limit held when recomputed from
//! the folder by the exact continuous-time peaks and a dense check, the joint limits held on a
//! dense check, tight (a shorter run of the same motion breaks a limit), tracking in simulation,
//! and clear errors for bad input.

use flextraj::bspline::BSplinePath;
use flextraj::feedforward::{Feedforward, Instant};
use flextraj::optimize::constraints::Constraints;
use flextraj::path::{Jet, Path};
use flextraj::pathopt::PathSettings;
use flextraj::plan::{peaks, PeakScratch};
use flextraj::profile::Profile;
use flextraj::scenario::Scenario;
use flextraj::study::{self, OptimizeOptions, PathOutcome};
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

fn case1() -> &'static PathOutcome {
    static OUT: OnceLock<PathOutcome> = OnceLock::new();
    OUT.get_or_init(|| {
        let sc = Scenario::load(Some(&scenario_file("case1_free.toml"))).unwrap();
        study::optimize_free_path(
            &sc,
            &OptimizeOptions::default(),
            M,
            &settings(),
            &mut |_| {},
        )
        .expect("free path")
    })
}

/// The folder written by `optimize --path free`, once.
fn folder() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let out = case1();
        let dir = std::env::temp_dir().join(format!("flextraj-pathopt-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let s = &out.solution.free;
        flextraj::io::write_plan_folder(
            &dir,
            flextraj::io::FolderKind::Optimize,
            &s.plan,
            &s.profile,
            &out.summary,
            &out.scenario,
            &[],
        )
        .expect("folder");
        dir
    })
}

/// The scenario and time law read back from the folder.
fn from_folder() -> (Scenario, Profile) {
    let dir = folder();
    let sc = flextraj::io::provenance::read(dir)
        .unwrap()
        .expect("scenario.toml");
    let text = std::fs::read_to_string(dir.join("timelaw.json")).unwrap();
    let record: flextraj::profile::TimeLaw = serde_json::from_str(&text).unwrap();
    (sc, Profile::from_record(&record).unwrap())
}

#[test]
fn never_longer_than_the_fixed_path_and_shorter_here() {
    let out = case1();
    let t_fixed = out.fixed.solution.duration;
    assert!(out.solution.free.duration <= t_fixed);
    // On case 1 a few steps already shorten the motion by several percent.
    assert!(out.solution.improved, "no shorter path found");
    assert!(
        out.solution.free.duration < 0.97 * t_fixed,
        "{} s against {t_fixed} s",
        out.solution.free.duration
    );
    assert_eq!(out.summary.t_f, out.solution.free.duration);
    assert_eq!(out.summary.t_f_fixed_path, t_fixed);
    assert!(out.summary.search.evaluations <= settings().max_evaluations);
}

#[test]
fn the_folder_reproduces_the_plan_bit_for_bit() {
    let out = case1();
    let (sc, law) = from_folder();
    assert!(
        sc.file.path.bspline.is_some(),
        "scenario.toml holds the path"
    );
    assert_eq!(law.duration(), out.solution.free.duration);
    let ff = Feedforward::new(&sc.model, &sc.path, sc.base_mode).unwrap();
    let planned = study::plan_law(&ff, &sc, law, None).unwrap();
    let s = &out.solution.free.plan;
    assert_eq!(planned.plan.q, s.q);
    assert_eq!(planned.plan.q_m, s.q_m);
    assert_eq!(planned.plan.tau_m, s.tau_m);
    assert_eq!(planned.plan.tau_m_discrete, s.tau_m_discrete);
    assert_eq!(
        flextraj::io::trajectory::write(&planned.plan),
        std::fs::read_to_string(folder().join("trajectory.csv")).unwrap()
    );
}

#[test]
fn every_limit_holds_when_recomputed_from_the_folder() {
    let (sc, law) = from_folder();
    let ff = Feedforward::new(&sc.model, &sc.path, sc.base_mode).unwrap();
    let constraints = Constraints::new(&sc.limits, &sc.joint_names, sc.base_mode).unwrap();
    let mut ps = PeakScratch::new(&ff);
    let exact = constraints.worst_of_peaks(&peaks(&ff, &law, &mut ps)).ratio;
    assert!(exact <= 1.0 + 1e-6, "exact worst ratio {exact}");
    assert!(exact > 0.999, "the limits bind: {exact}");
    // Dense check of every segment, both ends included.
    let mut scratch = ff.scratch();
    let mut at = Instant::new(ff.dof());
    let mut values = vec![0.0; constraints.channels().len()];
    let mut worst = 0.0f64;
    for seg in law.segments().iter().filter(|s| s.duration > 0.0) {
        for k in 0..=40 {
            ff.eval(
                &seg.state_at(seg.duration * k as f64 / 40.0),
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
    // Tight: the same motion 0.5 % faster breaks a limit.
    let faster = law.time_scaled(1.005).unwrap();
    let r = constraints
        .worst_of_peaks(&peaks(&ff, &faster, &mut ps))
        .ratio;
    assert!(r > 1.0, "0.5 % faster still within the limits: {r}");
}

#[test]
fn joint_limits_hold_on_a_dense_check() {
    let (sc, _) = from_folder();
    let joints = sc.model.chain().joints();
    let mut jet = Jet::new(sc.path.dof());
    let mut moved = 0.0f64;
    let line =
        BSplinePath::line(&sc.file.path.waypoints[0], &sc.file.path.waypoints[1], 7, 5).unwrap();
    let mut jl = Jet::new(sc.path.dof());
    for k in 0..=20_000 {
        let l = k as f64 / 20_000.0;
        sc.path.eval(l, &mut jet);
        line.eval(l, &mut jl);
        for (j, joint) in joints.iter().enumerate() {
            let q = jet.order(0)[j];
            assert!(
                q >= joint.lower && q <= joint.upper,
                "joint {j} at λ = {l}: {q} outside [{}, {}]",
                joint.lower,
                joint.upper
            );
            moved = moved.max((q - jl.order(0)[j]).abs());
        }
    }
    assert!(moved > 1e-3, "the path moved off the line by {moved} rad");
}

#[test]
fn the_optimised_plan_tracks_in_simulation() {
    let out = case1();
    let options = study::SimulateOptions {
        settle: 5.0,
        ..Default::default()
    };
    let run = study::simulate(
        &out.scenario,
        &out.solution.free.plan,
        &options,
        &mut |_| {},
    )
    .expect("simulation");
    for j in &run.summary.metrics.joints {
        let residual = j.residual_vibration.unwrap();
        assert!(
            j.max_motion <= 1e-8 && residual <= 1e-8,
            "{}: {} rad during, {residual} rad after",
            j.name,
            j.max_motion
        );
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let sc = Scenario::load(Some(&scenario_file("case1_free.toml"))).unwrap();
    let opts = OptimizeOptions::default();
    let run = |s: PathSettings| {
        study::optimize_free_path(&sc, &opts, M, &s, &mut |_| {})
            .err()
            .expect("an error")
            .to_string()
    };
    let e = run(PathSettings {
        control_points: 0,
        ..settings()
    });
    assert!(
        e.contains("control points 0") && e.contains("at least 6"),
        "{e}"
    );
    let e = run(PathSettings {
        degree: 3,
        ..settings()
    });
    assert!(e.contains("degree 3") && e.contains("≥ 5"), "{e}");
    let e = run(PathSettings {
        max_evaluations: 0,
        ..settings()
    });
    assert!(e.contains("evaluations"), "{e}");
    // Scenario data: no control points, ends that are not the waypoints.
    let mut file = sc.file.clone();
    file.path.bspline = Some(flextraj::scenario::BSplineSpec {
        degree: 5,
        knots: vec![],
        control_points: vec![],
    });
    let e = Scenario::build(file.clone(), sc.origin.clone())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("path.bspline.control_points") && e.contains("no control points"),
        "{e}"
    );
    let b = BSplinePath::line(&file.path.waypoints[0], &file.path.waypoints[1], 7, 5).unwrap();
    let mut spec = flextraj::pathopt::spec::record(&b);
    spec.control_points[6][0] += 0.1;
    file.path.bspline = Some(spec);
    let e = Scenario::build(file, sc.origin.clone())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("path.waypoints") && e.contains("two ends"),
        "{e}"
    );
    // A start outside the joint limits: the scenario refuses it before any optimisation.
    let mut file = sc.file.clone();
    file.path.waypoints[0][3] = -1.0; // left_e1 has [-0.05, 2.618]
    let e = Scenario::build(file, sc.origin.clone())
        .unwrap_err()
        .to_string();
    assert!(e.contains("left_e1") && e.contains("limits"), "{e}");
}

#[test]
fn a_sweep_point_with_a_free_path_is_the_study_call() {
    use flextraj::sweep::{evaluate, OptimizeSpec, RunKind, Sweep, SweepFile};
    let (base, origin) =
        flextraj::scenario::ScenarioFile::load(Some(&scenario_file("case1_free.toml"))).unwrap();
    let spec: SweepFile = toml::from_str(
        r#"
        scenario = "unused"
        run = "plan"
        [[field]]
        path = "payload.body.cylinder.mass"
        values = [2200.0]
        [optimize]
        path = "free"
        "#,
    )
    .unwrap();
    let e = Sweep::new(base.clone(), origin.clone(), &spec)
        .unwrap_err()
        .to_string();
    assert!(e.contains("optimize.path") && e.contains("time_law"), "{e}");
    let opt = OptimizeSpec {
        time_law: flextraj::study::TimeLawFamily::Free,
        intervals: M,
        path: flextraj::pathopt::PathShape::Free,
        path_evaluations: settings().max_evaluations,
        ..OptimizeSpec::default()
    };
    let point = evaluate(base, origin, RunKind::Optimize, opt);
    assert_eq!(point.duration, Some(case1().solution.free.duration));
    assert_eq!(
        point.bounded_snap_duration,
        Some(case1().fixed.bounded_snap.duration)
    );
}

#[test]
fn a_goal_pose_is_reached_and_never_longer_than_with_the_ik_end() {
    let sc = Scenario::load(Some(&scenario_file("case1_free.toml"))).unwrap();
    let frame = flextraj::ik::IkFrame::Payload;
    let target = flextraj::ik::frame_pose(&sc.model, &frame, &sc.file.path.waypoints[1]).unwrap();
    let (roll, pitch, yaw) = nalgebra::Rotation3::from_matrix(target.rotation()).euler_angles();
    let t = target.translation();
    let goal = study::IkOptions {
        link: None,
        xyz: [t.x, t.y, t.z],
        rpy: [roll, pitch, yaw],
        start: None,
    };
    let out = study::optimize_free_path_to_pose(
        &sc,
        &OptimizeOptions::default(),
        M,
        &settings(),
        &goal,
        &mut |_| {},
    )
    .expect("goal pose");
    let g = out.summary.goal.as_ref().expect("goal summary");
    eprintln!(
        "goal {:?} {:?}: end fixed by ik {} s, on the self-motion {} s, ik end {:?}, end {:?}",
        goal.xyz, goal.rpy, g.t_f_end_fixed, g.t_f_self_motion, g.ik_end, g.end
    );
    assert!(out.summary.t_f <= g.t_f_end_fixed);
    assert!(out.summary.t_f <= out.summary.t_f_fixed_path);
    // The end reaches the pose, recomputed from the exported scenario's last waypoint.
    let end = out.scenario.file.path.waypoints.last().unwrap();
    let x = flextraj::ik::frame_pose(&out.scenario.model, &frame, end).unwrap();
    let goal_pose = flextraj::dynamics::Transform::from_xyz_rpy(
        nalgebra::Vector3::from(goal.xyz),
        nalgebra::Vector3::from(goal.rpy),
    );
    assert!((x.translation() - goal_pose.translation()).norm() < 1e-6);
    assert!((x.rotation() - goal_pose.rotation()).norm() < 1e-6);
    for (q, j) in end.iter().zip(out.scenario.model.chain().joints()) {
        assert!(*q >= j.lower && *q <= j.upper);
    }
}
