//! Gravity on every base. A free base in uniform gravity falls: its joint motion is the
//! zero-gravity one and its centre of mass falls by ½ g t² on top of its zero-g motion, while
//! the health checks (momentum against h(0) + ∫ gravity wrench, energy with the gravity
//! potential) stay at their zero-g levels. A controlled base is held against gravity: its
//! hold wrench carries the weight, −m_total [c × g; g] for an arm at rest.

mod common;

use common::signals::Smooth;
use common::sim::{at_rest, gear_ratios, run};
use common::{case_study, edited, Q_A};
use flextraj::dynamics::{Model, ModelSpec};
use flextraj::scenario::BaseMode;
use flextraj::sim::kinematics::system_com;
use flextraj::sim::*;
use nalgebra::Vector3;

const G: [f64; 3] = [0.3, -1.2, -9.81];

fn with_gravity(model: &Model, g: [f64; 3]) -> Model {
    Model::new(ModelSpec {
        gravity: Vector3::from(g),
        ..model.spec().clone()
    })
    .unwrap()
}

/// The naive command of a 6 s motion, then 2 s at rest, on a free base of `model`.
fn naive_run(model: &Model) -> Run {
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "naive",
        period,
        Smooth::case_study(6.0, period, gear_ratios(model)).samples(),
        Hold::Zoh,
    )
    .unwrap();
    let settings = Settings {
        base: BaseMode::Free,
        motion_end: 6.0,
        settle: 2.0,
        substeps: Substeps::default(),
    };
    run(
        model,
        Command::MotorPosition(&command),
        &at_rest(model, &Q_A),
        &settings,
    )
}

#[test]
fn a_free_base_in_gravity_moves_its_joints_as_in_zero_g_and_its_com_falls_by_half_g_t2() {
    // A mount turned about x and z so that g in I differs from g in the arm's root frame.
    let spec = case_study().spec().clone();
    let mut base = spec.base;
    base.root_pose = base
        .root_pose
        .then_rotate(&Vector3::new(1.0, 0.0, 1.0).normalize(), 0.4);
    let zero_g = Model::new(ModelSpec { base, ..spec }).unwrap();
    let falling = with_gravity(&zero_g, G);
    let (a, b) = (naive_run(&zero_g), naive_run(&falling));
    let joints = (&a.record.q - &b.record.q).amax();
    assert!(joints <= 1e-12, "joint motion differs by {joints:e} rad");
    let g_i = zero_g.base().root_pose.rotation() * Vector3::from(G);
    let mut ws = flextraj::dynamics::Workspace::new(&zero_g);
    let mut worst: f64 = 0.0;
    for (j, &t) in a.record.t.iter().enumerate() {
        let q: Vec<f64> = a.record.q.column(j).iter().copied().collect();
        let (_, c_b) = system_com(&zero_g, &mut ws, &q).unwrap();
        let fall =
            b.record.base_pose[j].apply_point(&c_b) - a.record.base_pose[j].apply_point(&c_b);
        worst = worst.max((fall - 0.5 * t * t * g_i).norm());
        // the attitude is the zero-g one; the twist has gained Rᵀ g t
        let dv = b.record.base_twist[j] - a.record.base_twist[j];
        let expected = b.record.base_pose[j].attitude.inverse() * (g_i * t);
        assert!((dv.fixed_rows::<3>(3) - expected).norm() <= 1e-12 * (1.0 + t * 9.9));
        assert!(dv.fixed_rows::<3>(0).norm() == 0.0);
    }
    // ½ g t² at t = 8 s is 318 m: exact to rounding
    assert!(worst <= 1e-10, "COM fall off ½ g t² by {worst:e} m");
    // the checks do not flag the fall: they stay at their zero-g levels
    let (ha, hb) = (&a.health, &b.health);
    let (ea, eb) = (ha.relative_energy_residual(), hb.relative_energy_residual());
    let (ma, mb) = (
        ha.relative_momentum_drift().unwrap(),
        hb.relative_momentum_drift().unwrap(),
    );
    assert!(
        eb <= 1.01 * ea,
        "energy residual {eb:e} against {ea:e} in zero g"
    );
    assert!(
        mb <= 1.01 * ma,
        "momentum drift {mb:e} against {ma:e} in zero g"
    );
    assert!(ea < 1e-8 && ma < 1e-6, "zero-g health {ha:?}");
}

#[test]
fn a_falling_free_base_gains_the_linear_momentum_m_g_t() {
    // from the recorded (inertial) state, by the dynamics crate's momentum: h(0) + ∫ m g dt
    let zero_g = case_study();
    let b = naive_run(&with_gravity(&zero_g, G));
    let mut ws = flextraj::dynamics::Workspace::new(&zero_g);
    let last = b.record.len() - 1;
    let t = b.record.t[last];
    let q: Vec<f64> = b.record.q.column(last).iter().copied().collect();
    let qd: Vec<f64> = b.record.qd.column(last).iter().copied().collect();
    let twist = flextraj::dynamics::Motion::from_vector(&b.record.base_twist[last]);
    let h = flextraj::dynamics::algorithms::momentum(&zero_g, &mut ws, &q, &qd, &twist).unwrap();
    let p_i = b.record.base_pose[last].attitude * h.linear;
    let (m, _) = system_com(&zero_g, &mut ws, &q).unwrap();
    // the falling record's linear momentum is m g t (it started at rest)
    let expected = Vector3::from(G) * (m * t);
    assert!(
        (p_i - expected).norm() <= 1e-9 * expected.norm(),
        "{p_i} vs {expected}"
    );
}

#[test]
fn a_controlled_base_holds_the_weight_of_a_static_arm() {
    let g = "gravity = [0.3, -1.2, -9.81]";
    let scenario = edited(&[
        ("gravity = [0.0, 0.0, 0.0]", g),
        ("mode = \"free\"", "mode = \"controlled\""),
    ])
    .unwrap();
    let out = flextraj::study::plan(&scenario, &Default::default()).unwrap();
    let model = &scenario.model;
    let mut ws = flextraj::dynamics::Workspace::new(model);
    let n = model.dof();
    let rows = out.plan.t.len();
    for (k, q) in [
        (0, &out.plan.q[..n]),
        (rows - 1, &out.plan.q[(rows - 1) * n..]),
    ] {
        let (m, c) = system_com(model, &mut ws, q).unwrap();
        let g_b = model.base().root_pose.rotation() * model.gravity();
        // [n; f] = −m [c × g; g] about the base COM, in B
        let expected_f = -m * g_b;
        let expected_n = -m * c.cross(&g_b);
        let f_b = &out.plan.f_b[6 * k..6 * k + 6];
        let scale = m * g_b.norm();
        for i in 0..3 {
            assert!(
                (f_b[3 + i] - expected_f[i]).abs() <= 1e-9 * scale,
                "f[{i}] at {k}"
            );
            assert!(
                (f_b[i] - expected_n[i]).abs() <= 1e-9 * scale * 10.0,
                "n[{i}] at {k}"
            );
        }
    }
    // and the base limits see it: the weight of 8800 kg is 86 kN
    assert!(out.peaks.f_b[5].abs > 8.0e4);
}

#[test]
fn a_free_base_plan_is_the_same_in_gravity() {
    let zero = edited(&[]).unwrap();
    let g = edited(&[("gravity = [0.0, 0.0, 0.0]", "gravity = [0.3, -1.2, -9.81]")]).unwrap();
    let (a, b) = (
        flextraj::study::plan(&zero, &Default::default()).unwrap(),
        flextraj::study::plan(&g, &Default::default()).unwrap(),
    );
    assert_eq!(a.plan.q_m, b.plan.q_m);
    assert_eq!(a.plan.tau_m, b.plan.tau_m);
    assert!(a.plan.f_b.is_empty() && b.plan.f_b.is_empty());
}
