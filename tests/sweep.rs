//! Sweeps: the points of grids and random samples, rows for points without a plan, agreement of
//! a point's row with a direct optimisation, and resuming after a run cut short to the same
//! table as a straight run (the killed `flextraj sweep` process: crates/cli/tests/sweep.rs).

mod common;

use common::table_without_time;
use flextraj::scenario::{Origin, ScenarioFile};
use flextraj::sweep::{figure, set_field, Row, RunOptions, Status, Sweep, SweepFile};
use std::path::{Path, PathBuf};

fn case1() -> (ScenarioFile, Origin) {
    ScenarioFile::load(Some(Path::new("scenarios/case1_free.toml"))).unwrap()
}

fn spec(text: &str) -> SweepFile {
    toml::from_str(text).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flextraj-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Rows without their wall time, which is the one column that differs between runs.
fn timeless(rows: &[Row]) -> Vec<Row> {
    rows.iter()
        .map(|r| Row {
            wall_time: 0.0,
            ..r.clone()
        })
        .collect()
}

#[test]
fn grid_points_are_row_major_and_include_both_ends() {
    let (base, origin) = case1();
    let s = Sweep::new(
        base,
        origin,
        &spec(
            r#"
            scenario = "unused"
            [[field]]
            path = "payload.body.cylinder.mass"
            from = 100.0
            to = 400.0
            steps = 4
            [[field]]
            path = "drives.stiffness[4]"
            values = [200.0, 300.0]
            "#,
        ),
    )
    .unwrap();
    let p = s.points();
    assert_eq!(p.len(), 8);
    assert_eq!(p[0], vec![100.0, 200.0]);
    assert_eq!(p[1], vec![100.0, 300.0]);
    assert_eq!(p[2], vec![200.0, 200.0]);
    assert_eq!(p[7], vec![400.0, 300.0]);
    // The scenario of a point carries its values.
    let f = s.scenario_of(5).unwrap();
    let flextraj::scenario::BodySpec::Cylinder { mass, .. } = f.payload.unwrap().body else {
        panic!("cylinder payload expected");
    };
    assert_eq!(mass, 300.0);
    let flextraj::scenario::PerJoint::Each(k) = f.drives.stiffness else {
        panic!("per-joint stiffness expected");
    };
    assert_eq!(k[4], 300.0);
    assert_eq!(k[3], 843.0);
}

#[test]
fn log_grid_and_seeded_random_sample() {
    let (base, origin) = case1();
    let g = Sweep::new(
        base.clone(),
        origin.clone(),
        &spec(
            r#"
            scenario = "unused"
            [[field]]
            path = "base.body.cylinder.mass"
            from = 10.0
            to = 10000.0
            steps = 4
            scale = "log"
            "#,
        ),
    )
    .unwrap();
    let v: Vec<f64> = g.points().iter().map(|p| p[0]).collect();
    assert_eq!(v[0], 10.0);
    assert_eq!(v[3], 10000.0);
    approx::assert_relative_eq!(v[1], 100.0, max_relative = 1e-12);
    approx::assert_relative_eq!(v[2], 1000.0, max_relative = 1e-12);

    let random = |seed: u64| {
        Sweep::new(
            base.clone(),
            origin.clone(),
            &spec(&format!(
                r#"
                scenario = "unused"
                sample = "random"
                points = 500
                seed = {seed}
                [[field]]
                path = "payload.body.cylinder.mass"
                from = 100.0
                to = 4000.0
                [[field]]
                path = "path.waypoints[-1][0]"
                from = 0.5
                to = 0.9
                "#
            )),
        )
        .unwrap()
        .points()
        .to_vec()
    };
    let a = random(7);
    assert_eq!(a, random(7), "same seed, same points");
    assert_ne!(a, random(8), "another seed, other points");
    for p in &a {
        assert!(
            (100.0..4000.0).contains(&p[0]) && (0.5..0.9).contains(&p[1]),
            "{p:?}"
        );
    }
    // Uniform: the mean of 500 draws is within 4 standard errors of the centre.
    let mean = a.iter().map(|p| p[0]).sum::<f64>() / a.len() as f64;
    let se = 3900.0 / 12f64.sqrt() / (a.len() as f64).sqrt();
    assert!((mean - 2050.0).abs() < 4.0 * se, "mean {mean}");
}

#[test]
fn bad_sweeps_are_errors_that_name_the_item() {
    let (base, origin) = case1();
    let err = |text: &str| {
        Sweep::new(base.clone(), origin.clone(), &spec(text))
            .unwrap_err()
            .to_string()
    };
    let e = err(r#"
        scenario = "unused"
        [[field]]
        path = "payload.body.cylinder.mas"
        values = [1.0]
        "#);
    assert!(
        e.contains("payload.body.cylinder") && e.contains("no 'mas'"),
        "{e}"
    );
    let e = err(r#"
        scenario = "unused"
        [[field]]
        path = "drives.motor_inertia[2]"
        values = [1.0]
        "#);
    assert!(e.contains("single number for every joint"), "{e}");
    let e = err(r#"
        scenario = "unused"
        [[field]]
        path = "path.waypoints[1]"
        values = [1.0]
        "#);
    assert!(e.contains("is a list, expected a number"), "{e}");
    let e = err(r#"
        scenario = "unused"
        [[field]]
        path = "control.rate"
        from = 400.0
        to = 100.0
        steps = 3
        "#);
    assert!(
        e.contains("field[0] ('control.rate').from") && e.contains("from ≤ to"),
        "{e}"
    );
    let e = err(r#"
        scenario = "unused"
        sample = "random"
        [[field]]
        path = "control.rate"
        from = 100.0
        to = 400.0
        "#);
    assert!(e.contains("points: missing"), "{e}");
}

#[test]
fn invalid_and_infeasible_points_are_rows_with_their_reason() {
    // A fixed base under gravity: the static gravity torque G(λ)/N bounds the motor torque from
    // below, so tight motor-torque limits admit no time law.
    let (base, origin) = case1();
    let base = set_field(&base, "base.mode", serde_json::json!("fixed")).unwrap();
    let base = set_field(&base, "robot.gravity", serde_json::json!([0.0, 0.0, -9.81])).unwrap();
    let base = set_field(&base, "payload.body.cylinder.mass", serde_json::json!(1.0)).unwrap();
    let s = Sweep::new(
        base,
        origin,
        &spec(
            r#"
            scenario = "unused"
            [[field]]
            path = "limits.motor_torque[1]"
            values = [0.01, -5.0, 75.0]
            "#,
        ),
    )
    .unwrap();
    let t = s
        .run(
            None,
            &RunOptions {
                threads: Some(2),
                limit: None,
            },
            &|_| {},
        )
        .unwrap();
    assert!(t.complete);
    let r = &t.rows;
    assert_eq!(r[0].status, Status::Infeasible, "{:?}", r[0]);
    assert!(
        r[0].reason
            .contains("infeasible: even at rest the motor_torque"),
        "{}",
        r[0].reason
    );
    assert!(r[0].duration.is_none() && r[0].eta.is_none());
    assert_eq!(r[1].status, Status::Invalid, "{:?}", r[1]);
    assert!(
        r[1].reason.contains("limits.motor_torque[1]") && r[1].reason.contains("-5"),
        "{}",
        r[1].reason
    );
    assert!(r[2].status.planned(), "{:?}", r[2]);
    assert!(r[2].worst_ratio.unwrap() <= 1.0 && r[2].worst_ratio.unwrap() > 0.999);
}

#[test]
fn a_point_equals_the_direct_optimisation() {
    // Point 1 of a payload sweep against the optimiser run by hand on the edited scenario.
    let (base, origin) = case1();
    let s = Sweep::new(
        base.clone(),
        origin.clone(),
        &spec(
            r#"
            scenario = "unused"
            [[field]]
            path = "payload.body.cylinder.mass"
            values = [2200.0, 800.0]
            "#,
        ),
    )
    .unwrap();
    let direct = |mass: f64| {
        let file = set_field(&base, "payload.body.cylinder.mass", serde_json::json!(mass)).unwrap();
        let sc = flextraj::scenario::Scenario::build(file, origin.clone()).unwrap();
        let c = flextraj::optimize::constraints::Constraints::new(
            &sc.limits,
            &sc.joint_names,
            sc.base_mode,
        )
        .unwrap();
        let ff =
            flextraj::feedforward::Feedforward::new(&sc.model, &sc.path, sc.base_mode).unwrap();
        flextraj::optimize::optimize(
            &flextraj::optimize::Problem {
                feedforward: &ff,
                constraints: &c,
                initial: sc.eta,
            },
            &flextraj::optimize::Settings::default(),
            &mut |_| {},
        )
        .unwrap()
    };
    let row = s.run_point(1).unwrap();
    let sol = direct(800.0);
    assert_eq!(row.duration, Some(sol.duration));
    assert_eq!(row.eta, Some([sol.eta.v, sol.eta.a, sol.eta.j, sol.eta.s]));
    assert_eq!(row.status, Status::Converged);
    // And point 0 is the case study itself, which a lighter payload beats.
    let r0 = s.run_point(0).unwrap();
    let case = direct(2200.0);
    assert_eq!(r0.duration, Some(case.duration));
    assert!(
        sol.duration < case.duration,
        "{} vs {}",
        sol.duration,
        case.duration
    );
    // The wrist binds first, as in the paper.
    assert!(
        r0.binding.starts_with("motor_torque:left_w"),
        "{}",
        r0.binding
    );
}

fn plan_sweep(points: usize) -> Sweep {
    let (base, origin) = case1();
    Sweep::new(
        base,
        origin,
        &spec(&format!(
            r#"
            scenario = "unused"
            run = "plan"
            [[field]]
            path = "payload.body.cylinder.mass"
            from = 200.0
            to = 6000.0
            steps = {points}
            "#
        )),
    )
    .unwrap()
}

#[test]
fn a_sweep_cut_short_resumes_to_the_straight_table() {
    let s = plan_sweep(9);
    let dir = tmp("resume");
    let straight = dir.join("straight.csv");
    let resumed = dir.join("resumed.csv");
    let all = s
        .run(
            Some(&straight),
            &RunOptions {
                threads: Some(2),
                limit: None,
            },
            &|_| {},
        )
        .unwrap();
    assert!(all.complete && all.resumed == 0 && all.rows.len() == 9);
    // Half, then a row cut short mid-line as a kill during the write would leave it.
    let half = s
        .run(
            Some(&resumed),
            &RunOptions {
                threads: Some(2),
                limit: Some(4),
            },
            &|_| {},
        )
        .unwrap();
    assert!(!half.complete && half.rows.len() == 4);
    {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&resumed)
            .unwrap();
        f.write_all(b"8,6000,within_lim").unwrap();
    }
    let count = std::sync::atomic::AtomicUsize::new(0);
    let rest = s
        .run(
            Some(&resumed),
            &RunOptions {
                threads: Some(1),
                limit: None,
            },
            &|p| {
                // Only the points of this run are counted: 5 missing of 9, 4 read back.
                assert_eq!((p.resumed, p.to_run), (4, 5));
                if p.row.is_some() {
                    let n = count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    assert_eq!(p.finished, n + 1);
                }
            },
        )
        .unwrap();
    assert!(rest.complete);
    assert_eq!(rest.resumed, 4);
    assert_eq!(count.into_inner(), 5, "only the missing points run");
    assert_eq!(timeless(&rest.rows), timeless(&all.rows));
    assert_eq!(table_without_time(&resumed), table_without_time(&straight));
    // Rows read back equal the rows computed, bit for bit.
    let again = s
        .run(Some(&straight), &RunOptions::default(), &|p| {
            assert!(p.row.is_none() && p.to_run == 0, "nothing left to run")
        })
        .unwrap();
    assert_eq!(again.resumed, 9);
    assert_eq!(again.rows, all.rows);
    // A different sweep refuses the table.
    let other = plan_sweep(5);
    let e = other
        .run(Some(&straight), &RunOptions::default(), &|_| {})
        .unwrap_err()
        .to_string();
    // (its record beside the table, straight.spec.json, names the first difference)
    assert!(
        e.contains("written by a different sweep") && e.contains("spec.json"),
        "{e}"
    );
    // Without that record, a table with rows is refused too (it cannot be checked).
    std::fs::remove_file(straight.with_extension("spec.json")).unwrap();
    let e = s
        .run(Some(&straight), &RunOptions::default(), &|_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot be checked"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn free_sweep() -> Sweep {
    let (base, origin) = case1();
    Sweep::new(
        base,
        origin,
        &spec(
            r#"
            scenario = "unused"
            [[field]]
            path = "payload.body.cylinder.mass"
            values = [2200.0, 800.0, 4000.0]
            [optimize]
            time_law = "free"
            intervals = 60
            "#,
        ),
    )
    .unwrap()
}

#[test]
fn free_form_rows_equal_the_study_calls_and_resume_without_loss() {
    let s = free_sweep();
    assert!(s.free_form());
    let header = s.header();
    let t = header.iter().position(|h| h == "T_f").unwrap();
    assert_eq!(header[t + 1], "T_f_bounded_snap");
    let dir = tmp("free");
    let table = dir.join("sweep.csv");
    // One point, then the rest: the resumed run computes only the two missing points.
    let first = s
        .run(
            Some(&table),
            &RunOptions {
                threads: Some(2),
                limit: Some(1),
            },
            &|_| {},
        )
        .unwrap();
    assert!(!first.complete && first.rows.len() == 1);
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let all = s
        .run(Some(&table), &RunOptions::default(), &|p| {
            assert_eq!((p.resumed, p.to_run), (1, 2));
            if p.row.is_some() {
                ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        })
        .unwrap();
    assert!(all.complete && all.resumed == 1);
    assert_eq!(ran.into_inner(), 2);
    assert_eq!(
        all.rows.iter().map(|r| r.point).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    // The table read back holds the same rows, bit for bit.
    let again = s
        .run(Some(&table), &RunOptions::default(), &|_| {})
        .unwrap();
    assert_eq!(again.resumed, 3);
    assert_eq!(again.rows, all.rows);
    for row in &all.rows {
        let file = s.scenario_of(row.point).unwrap();
        let sc = flextraj::scenario::Scenario::build(file, s.origin().clone()).unwrap();
        let o = flextraj::study::optimize_free_law(
            &sc,
            &flextraj::study::OptimizeOptions {
                starts: Some(s.optimize_spec().starts),
                ..Default::default()
            },
            60,
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(row.duration, Some(o.summary.t_f), "point {}", row.point);
        assert_eq!(row.bounded_snap_duration, Some(o.bounded_snap.duration));
        assert_eq!(row.bounded_snap_duration, Some(o.summary.bounded_snap.t_f));
        assert_eq!(row.eta, Some(o.summary.bounded_snap.eta));
        assert_eq!(row.worst_ratio, Some(o.summary.worst_ratio));
        assert_eq!(row.status.key(), o.summary.status);
        let c = &o.constraints.channels()[o.solution.worst.channel];
        assert_eq!(row.binding, format!("{}:{}", c.quantity.key(), c.name));
        // The free-form law is shorter than the bounded-snap optimum it started from.
        assert!(row.duration < row.bounded_snap_duration, "{row:?}");
    }
    // The figure draws both: the free-form T_f and the bounded-snap one, sorted by the field.
    let fig = figure(&s, &all.rows);
    let series = &fig.panels[0].series;
    assert_eq!(series.len(), 2);
    let mut by_mass: Vec<&Row> = all.rows.iter().collect();
    by_mass.sort_by(|a, b| a.inputs[0].total_cmp(&b.inputs[0]));
    for (i, row) in by_mass.iter().enumerate() {
        assert_eq!(series[0].x[i], row.inputs[0]);
        assert_eq!(series[0].y[i], row.duration.unwrap());
        assert_eq!(series[1].y[i], row.bounded_snap_duration.unwrap());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_plan_row_equals_the_study_plan() {
    let s = plan_sweep(3);
    let row = s.run_point(2).unwrap();
    let file = s.scenario_of(2).unwrap();
    let sc = flextraj::scenario::Scenario::build(file, s.origin().clone()).unwrap();
    let o = flextraj::study::plan(&sc, &Default::default()).unwrap();
    assert_eq!(row.duration, Some(o.summary.t_f));
    let worst = o
        .summary
        .binding
        .iter()
        .max_by(|a, b| a.ratio.unwrap().total_cmp(&b.ratio.unwrap()))
        .unwrap();
    assert_eq!(row.worst_ratio, worst.ratio);
    assert_eq!(
        row.binding,
        format!("{}:{}", worst.constraint.as_deref().unwrap(), worst.name)
    );
    assert_eq!(
        row.status.key(),
        serde_json::to_value(o.summary.status).unwrap()
    );
    // A free-form law is an optimisation setting: a plan sweep refuses it.
    let (base, origin) = case1();
    let e = Sweep::new(
        base,
        origin,
        &spec(
            r#"
            scenario = "unused"
            run = "plan"
            [[field]]
            path = "payload.body.cylinder.mass"
            values = [800.0]
            [optimize]
            time_law = "free"
            "#,
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("optimize.time_law") && e.contains("run = \"optimize\""),
        "{e}"
    );
}

#[test]
fn the_shortest_snap_phase_reaches_every_point_and_is_checked() {
    let sweep = |k: &str| {
        let (base, origin) = case1();
        Sweep::new(
            base,
            origin,
            &spec(&format!(
                r#"
                scenario = "unused"
                [[field]]
                path = "payload.body.cylinder.mass"
                values = [2200.0]
                [optimize]
                starts = 0
                min_snap_periods = {k}
                "#
            )),
        )
    };
    let s = sweep("4.0").unwrap();
    assert_eq!(s.optimize_spec().min_snap_periods, 4.0);
    let row = s.run_point(0).unwrap();
    let sc =
        flextraj::scenario::Scenario::build(s.scenario_of(0).unwrap(), s.origin().clone()).unwrap();
    let o = flextraj::study::optimize(
        &sc,
        &flextraj::study::OptimizeOptions {
            starts: Some(0),
            min_snap_periods: 4.0,
            ..Default::default()
        },
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(row.duration, Some(o.solution.duration));
    // the bound costs time: the case study's 70 µs snap phases are forbidden
    let free = sweep("0.0").unwrap().run_point(0).unwrap();
    assert!(row.duration > free.duration, "{row:?} vs {free:?}");
    let e = sweep("-1.0").err().unwrap().to_string();
    assert!(
        e.contains("optimize.min_snap_periods") && e.contains("-1"),
        "{e}"
    );
}
