//! Plans from a free base that is already moving (`base.initial_twist`): zero twist changes
//! nothing, a pure drift changes no torque and translates the base by v t, a spinning base's
//! torques agree with Newton–Euler at the propagated base state (zero base wrench), the
//! momentum stays constant in I along the propagated pose, the grid step is converged, and
//! plan → simulate tracks as from rest with the momentum kept.

mod common;

use common::edited;
use flextraj::feedforward::{Feedforward, Instant};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::study::{self, SimulateOptions};
use flextraj_dynamics::algorithms::{floating_rnea, momentum};
use flextraj_dynamics::{Motion, Workspace};
use nalgebra::Vector6;

const SPIN: &str = "initial_twist = [0.002, -0.001, 0.003, 0.01, 0.0, -0.005]";

fn scenario(twist: &str) -> Scenario {
    let mount = "mount = { xyz = [1.0, 0.0, 2.5], rpy = [0.0, 0.0, 0.0] }";
    edited(&[(mount, &format!("{mount}\n{twist}"))]).unwrap()
}

fn moving(s: &Scenario, step: f64) -> Feedforward {
    let ff = Feedforward::new(&s.model, &s.path, BaseMode::Free).unwrap();
    let profile = flextraj_profile::Profile::new(s.profile_kind, s.eta, 1.0).unwrap();
    let horizon = profile.duration() + 1.0;
    ff.with_base_motion(&s.model, &profile, s.initial_twist(), step, horizon)
        .unwrap()
}

#[test]
fn zero_twist_reproduces_the_plan_at_rest() {
    let rest = edited(&[]).unwrap();
    let a = study::plan(&rest, &Default::default()).unwrap().plan;
    // through the moving-base machinery with a zero twist
    let s = scenario("initial_twist = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]");
    let ff = moving(&s, 1.0 / s.rate);
    let profile = flextraj_profile::Profile::new(s.profile_kind, s.eta, 1.0).unwrap();
    let b = flextraj::plan::sample(&ff, &profile, s.rate).unwrap();
    let worst = a
        .q_m
        .iter()
        .zip(&b.q_m)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-14 * 20.0, "q_m differs by {worst:e} rad");
    let worst = a
        .tau_m
        .iter()
        .zip(&b.tau_m)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-12, "τ_m differs by {worst:e} N·m");
}

fn torque_at(ff: &Feedforward, t: f64) -> Instant {
    let profile_time = t;
    let mut sc = ff.scratch();
    let mut at = Instant::new(ff.dof());
    let profile = flextraj_profile::Profile::new(
        flextraj_profile::Kind::Recursive,
        edited(&[]).unwrap().eta,
        1.0,
    )
    .unwrap();
    ff.eval_at(profile_time, &profile.eval(profile_time), &mut sc, &mut at);
    at
}

#[test]
fn a_drifting_base_changes_no_torque_and_moves_by_v_t() {
    let rest = moving(
        &scenario("initial_twist = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]"),
        0.0025,
    );
    let drift = moving(
        &scenario("initial_twist = [0.0, 0.0, 0.0, 0.03, -0.02, 0.01]"),
        0.0025,
    );
    for t in [0.0, 3.3, 10.0, 17.7, 27.0] {
        let (a, b) = (torque_at(&rest, t), torque_at(&drift, t));
        for i in 0..7 {
            assert!((a.tau[i] - b.tau[i]).abs() <= 1e-9, "τ[{i}] at {t}");
            assert!((a.tau_m[i] - b.tau_m[i]).abs() <= 1e-7, "τ_m[{i}] at {t}");
        }
    }
    let (mr, md) = (rest.base_motion().unwrap(), drift.base_motion().unwrap());
    let v = nalgebra::Vector3::new(0.03, -0.02, 0.01);
    for j in (0..mr.len()).step_by(997) {
        let t = j as f64 * mr.step();
        let (pr, pd) = (mr.pose(j).unwrap(), md.pose(j).unwrap());
        assert!(
            (pd.position - pr.position - v * t).norm() <= 1e-9,
            "position at {t}"
        );
        assert!(
            pd.attitude.angle_to(&pr.attitude) <= 1e-11,
            "attitude at {t}"
        );
    }
}

#[test]
fn a_spinning_base_agrees_with_newton_euler_and_keeps_its_momentum() {
    let s = scenario(SPIN);
    let ff = moving(&s, 1.0 / s.rate);
    let motion = ff.base_motion().unwrap();
    let model = &s.model;
    let mut ws = Workspace::new(model);
    let mut h0: Option<Vector6<f64>> = None;
    let (mut worst_tau, mut worst_f, mut worst_h): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let profile = flextraj_profile::Profile::new(s.profile_kind, s.eta, 1.0).unwrap();
    let switches: Vec<f64> = profile.segments().iter().map(|g| g.t0).collect();
    let mut checked = 0;
    for j in (2..motion.len() - 2).step_by(211) {
        let t = j as f64 * motion.step();
        // The fourth-order difference below assumes a smooth twist: skip stencils across a
        // snap switch, where α̈_B jumps.
        let reach = 2.0 * motion.step();
        if switches.iter().any(|&w| (w - t).abs() <= reach) {
            continue;
        }
        checked += 1;
        let at = torque_at(&ff, t);
        let (q, qd, qdd) = (at.q.order(0), at.q.order(1), at.q.order(2));
        let v = *motion.twist(j).unwrap();
        // α_B by fourth-order central differences of the propagated twist
        let tw = |k: usize| *motion.twist(k).unwrap();
        let acc = (tw(j - 2) - tw(j + 2) + (tw(j + 1) - tw(j - 1)) * 8.0) / (12.0 * motion.step());
        let (f_b, tau) = floating_rnea(
            model,
            &mut ws,
            q,
            qd,
            qdd,
            &Motion::from_vector(&v),
            &Motion::from_vector(&acc),
        )
        .unwrap();
        worst_f = worst_f.max(f_b.to_vector().norm());
        worst_tau = worst_tau.max((tau - nalgebra::DVector::from_row_slice(&at.tau)).amax());
        // the momentum in I, from the propagated pose
        let hb = momentum(model, &mut ws, q, qd, &Motion::from_vector(&v)).unwrap();
        let pose = motion.pose(j).unwrap();
        let lin = pose.attitude * hb.linear;
        let ang = pose.attitude * hb.angular + pose.position.cross(&lin);
        let hi = Vector6::new(ang[0], ang[1], ang[2], lin[0], lin[1], lin[2]);
        let h0 = *h0.get_or_insert(hi);
        worst_h = worst_h.max((hi - h0).norm() / h0.norm());
    }
    println!("free base: |f_b| {worst_f:e}, τ {worst_tau:e}, momentum {worst_h:e}");
    assert!(checked > 20, "{checked} samples checked");
    // limited by the fourth-order differences of the twist (h⁴ α_B⁽⁵⁾)
    assert!(worst_f <= 1e-3, "base wrench {worst_f:e}");
    assert!(worst_tau <= 5e-4, "τ off Newton–Euler by {worst_tau:e} N·m");
    assert!(worst_h <= 1e-11, "momentum in I drifts by {worst_h:e}");
    // the spin matters: the torques differ from the at-rest ones
    let rest = moving(
        &scenario("initial_twist = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]"),
        0.0025,
    );
    let d = (0..7)
        .map(|i| (torque_at(&ff, 14.0).tau[i] - torque_at(&rest, 14.0).tau[i]).abs())
        .fold(0.0, f64::max);
    println!("the spin changes τ by {d:e} N·m");
    assert!(d > 0.05, "spin changes τ by only {d:e}");
}

#[test]
fn the_propagation_grid_is_converged() {
    let s = scenario(SPIN);
    let (a, b) = (moving(&s, 1.0 / s.rate), moving(&s, 0.5 / s.rate));
    let (mut dt, mut dr): (f64, f64) = (0.0, 0.0);
    for t in [0.5, 5.0, 12.3, 20.0, 27.5] {
        let (x, y) = (torque_at(&a, t), torque_at(&b, t));
        for i in 0..7 {
            dt = dt.max((x.tau[i] - y.tau[i]).abs());
        }
        let (ja, jb) = (
            (t * s.rate).round() as usize,
            (2.0 * t * s.rate).round() as usize,
        );
        let (pa, pb) = (
            a.base_motion().unwrap().pose(ja).unwrap(),
            b.base_motion().unwrap().pose(jb).unwrap(),
        );
        dr = dr.max(pa.attitude.angle_to(&pb.attitude));
    }
    println!("halving the grid step: τ {dt:e} N·m, attitude {dr:e} rad");
    assert!(dt <= 1e-10 && dr <= 1e-11, "τ {dt:e}, attitude {dr:e}");
}

#[test]
fn plan_then_simulate_tracks_a_tumbling_base_and_keeps_its_momentum() {
    let s = scenario(SPIN);
    let out = study::plan(&s, &Default::default()).unwrap();
    let opts = SimulateOptions {
        settle: 1.0,
        ..Default::default()
    };
    let sim = study::simulate(&s, &out.plan, &opts, &mut |_| {}).unwrap();
    let e = sim.evaluation.metrics.overall.max_motion;
    assert!(e <= 1e-6, "link error {e:e} rad during the motion");
    let h = &sim.run.health;
    assert!(h.relative_momentum_drift().unwrap() <= 1e-6, "{h:?}");
    // the simulation started from the scenario's twist
    let v0 = sim.run.record.base_twist[0];
    assert_eq!(v0.as_slice(), &s.initial_twist());
    // the same plan simulated from rest tracks far worse: the twist matters
    let mut rest = s.clone();
    rest.file.base.initial_twist = [0.0; 6];
    let off = study::simulate(&rest, &out.plan, &opts, &mut |_| {}).unwrap();
    assert!(off.evaluation.metrics.overall.max_motion > 100.0 * e.max(1e-9));
}

#[test]
fn optimize_refuses_a_moving_base_and_says_why() {
    let s = scenario(SPIN);
    let err = match study::optimize(&s, &Default::default(), &mut |_| {}) {
        Ok(_) => panic!("optimize accepted a moving base"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains("base.initial_twist") && err.contains("at rest"),
        "{err}"
    );
    // one sentence, without the source's line breaks or indentation
    assert!(!err.contains("  ") && !err.contains('\n'), "{err}");
}
