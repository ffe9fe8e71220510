//! Bad input gives a clear error naming the item and the value, never a panic.

mod common;

use common::{case_study, unit_body, z_joint};
use flextraj_dynamics::algorithms::{
    crba, floating_rnea, forward_dynamics, free_forward_dynamics, payload_com_jacobian, rnea,
};
use flextraj_dynamics::{Chain, Error, Inertia, Model, ModelSpec, Motion, Transform, Workspace};
use nalgebra::{Matrix3, Vector3};

fn spec() -> ModelSpec {
    case_study().into_spec()
}

fn model_error(change: impl FnOnce(&mut ModelSpec)) -> String {
    let mut s = spec();
    change(&mut s);
    Model::new(s).unwrap_err().to_string()
}

/// Replaces body `i` of the chain by one with inertia `inertia`.
fn with_body_inertia(s: &mut ModelSpec, i: usize, inertia: Inertia) {
    let mut bodies = s.chain.bodies().to_vec();
    bodies[i].inertia = inertia;
    s.chain = Chain::with_root(
        s.chain.root_link(),
        *s.chain.root_inertia(),
        s.chain.root_merged().to_vec(),
        bodies,
        s.chain.joints().to_vec(),
    )
    .unwrap();
}

#[test]
fn drives_and_limits() {
    let e = model_error(|s| s.drives[5].stiffness = -3.0);
    assert_eq!(
        e,
        "joint 'left_w1': stiffness K = -3 N·m/rad, expected finite and > 0"
    );
    let e = model_error(|s| s.drives[0].gear_ratio = 0.0);
    assert_eq!(
        e,
        "joint 'left_s0': gear ratio N = 0, expected finite and > 0"
    );
    let e = model_error(|s| s.drives[2].motor_damping = -1.0);
    assert_eq!(
        e,
        "joint 'left_e0': motor damping b_m = -1 N·m·s/rad, expected finite and ≥ 0"
    );
    let e = model_error(|s| s.drives[3].link_damping = f64::NAN);
    assert_eq!(
        e,
        "joint 'left_e1': link damping b_l = NaN N·m·s/rad, expected finite and ≥ 0"
    );
    let e = model_error(|s| s.drives[6].motor_inertia = -1e-4);
    assert!(
        e.starts_with("joint 'left_w2': motor inertia I_m = -0.0001 kg·m²"),
        "{e}"
    );
    let e = model_error(|s| s.motor_torque_limit[4] = 0.0);
    assert_eq!(
        e,
        "joint 'left_w0': motor torque limit = 0 N·m, expected > 0"
    );
    let e = model_error(|s| {
        s.drives.pop();
    });
    assert_eq!(e, "drives (one per joint) has 6 entries, expected 7");
    let e = model_error(|s| s.motor_torque_limit.push(1.0));
    assert_eq!(
        e,
        "motor_torque_limit (one per joint) has 8 entries, expected 7"
    );
}

#[test]
fn masses_and_inertias() {
    let e = model_error(|s| {
        let b = &s.chain.bodies()[1];
        let i = Inertia::from_com(0.0, b.inertia.com(), b.inertia.inertia_com());
        with_body_inertia(s, 1, i)
    });
    assert_eq!(
        e,
        "body 'left_lower_shoulder': mass = 0 kg, expected finite and > 0"
    );
    // Not positive definite.
    let e = model_error(|s| {
        let i = Inertia::from_com(
            1.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -0.5)),
        );
        with_body_inertia(s, 3, i)
    });
    assert!(
        e.starts_with(
            "body 'left_lower_elbow': rotational inertia about the COM is not positive definite"
        ),
        "{e}"
    );
    assert!(e.contains("-0.5"), "{e}");
    // Positive definite but no rigid body has it: 3 > 1 + 1.
    let e = model_error(|s| {
        let i = Inertia::from_com(
            1.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0)),
        );
        with_body_inertia(s, 0, i)
    });
    assert!(
        e.contains("body 'left_upper_shoulder'") && e.contains("triangle inequality"),
        "{e}"
    );
    let e = model_error(|s| {
        let mut m = Matrix3::identity();
        m[(0, 1)] = 0.3;
        with_body_inertia(s, 2, Inertia::from_com(1.0, Vector3::zeros(), m))
    });
    assert!(
        e.contains("body 'left_upper_elbow'") && e.contains("not symmetric"),
        "{e}"
    );
    let e = model_error(|s| {
        with_body_inertia(
            s,
            2,
            Inertia::from_com(1.0, Vector3::new(f64::NAN, 0.0, 0.0), Matrix3::identity()),
        )
    });
    assert!(
        e.contains("body 'left_upper_elbow'") && e.contains("NaN"),
        "{e}"
    );

    let e = model_error(|s| {
        s.base.inertia = Inertia::from_com(-6600.0, Vector3::zeros(), Matrix3::identity())
    });
    assert_eq!(e, "base: mass = -6600 kg, expected finite and > 0");
    let e = model_error(|s| s.payload.as_mut().unwrap().mass = 0.0);
    assert_eq!(e, "payload: mass = 0 kg, expected finite and > 0");
    let e = model_error(|s| s.payload.as_mut().unwrap().inertia_com[(2, 2)] = -1.0);
    assert!(e.starts_with("payload: rotational inertia"), "{e}");
    let e = model_error(|s| s.payload.as_mut().unwrap().body = 7);
    assert_eq!(
        e,
        "payload body: index 7 is out of range, expected < 7 (number of bodies)"
    );
    let e = model_error(|s| s.gravity.y = f64::NAN);
    assert_eq!(e, "model: gravity component = NaN m/s², expected finite");
    let e = model_error(|s| {
        s.base.root_pose = Transform::from_translation(Vector3::new(1.0, f64::INFINITY, 0.0))
    });
    assert!(
        e.starts_with("base root pose: translation component = inf m"),
        "{e}"
    );
}

#[test]
fn chains() {
    let e = Chain::new(
        "r",
        vec![unit_body("a"), unit_body("b")],
        vec![
            z_joint("j0", None, Vector3::zeros()),
            z_joint("j1", Some(1), Vector3::zeros()),
        ],
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "joint 'j1' (carrying body 1) parent: index 1 is out of range, expected < 1 (parents come before their children)");
    let mut j = z_joint("j0", None, Vector3::zeros());
    j.axis = Vector3::zeros();
    let e = Chain::new("r", vec![unit_body("a")], vec![j]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "joint 'j0': axis length = 0, expected finite and > 0"
    );
    let mut j = z_joint("j0", None, Vector3::zeros());
    j.lower = 2.0;
    let e = Chain::new("r", vec![unit_body("a")], vec![j]).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("joint 'j0': upper limit (lower limit 2 rad) = 1 rad"),
        "{e}"
    );
    let mut j = z_joint("j0", None, Vector3::zeros());
    j.velocity_limit = f64::NAN;
    let e = Chain::new("r", vec![unit_body("a")], vec![j]).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("joint 'j0': velocity limit = NaN rad/s"),
        "{e}"
    );
    let e = Chain::new(
        "r",
        vec![unit_body("a"), unit_body("a")],
        vec![
            z_joint("j0", None, Vector3::zeros()),
            z_joint("j1", None, Vector3::zeros()),
        ],
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "name 'a' is used twice (links)");
    let e = Chain::new("r", vec![unit_body("a")], vec![]).unwrap_err();
    assert_eq!(e.to_string(), "joints has 0 entries, expected 1");
}

#[test]
fn model_files() {
    let e = Chain::from_toml_str("[root]\nlink = 1\n").unwrap_err();
    assert!(matches!(e, Error::ModelFile(_)), "{e}");
    let text = common::BAXTER_LEFT_ARM.replacen(
        "parent = \"left_upper_shoulder\"",
        "parent = \"left_upper_shoulderr\"",
        1,
    );
    let e = Chain::from_toml_str(&text).unwrap_err().to_string();
    assert!(
        e.contains("joint 'left_s1': parent body 'left_upper_shoulderr' is not defined before it"),
        "{e}"
    );
    let text = common::BAXTER_LEFT_ARM.replacen("mass = 5.70044", "mass = nan", 1);
    let e = Chain::from_toml_str(&text).unwrap_err().to_string();
    assert!(e.contains("expected finite"), "{e}");
}

#[test]
fn algorithm_inputs() {
    let model = case_study();
    let mut ws = Workspace::new(&model);
    let q = [0.0; 7];
    let e = rnea(&model, &mut ws, &q, &[0.0; 6], &q).unwrap_err();
    assert_eq!(e.to_string(), "qd has 6 entries, expected 7");
    let e = crba(&model, &mut ws, &[0.0; 8]).unwrap_err();
    assert_eq!(e.to_string(), "q has 8 entries, expected 7");
    let e = forward_dynamics(&model, &mut ws, &q, &q, &[]).unwrap_err();
    assert_eq!(e.to_string(), "tau has 0 entries, expected 7");
    let e = free_forward_dynamics(&model, &mut ws, &q, &q, &[1.0], &Motion::zero()).unwrap_err();
    assert_eq!(e.to_string(), "tau has 1 entries, expected 7");
    let e = floating_rnea(
        &model,
        &mut ws,
        &q,
        &q,
        &[0.0; 3],
        &Motion::zero(),
        &Motion::zero(),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "qdd has 3 entries, expected 7");

    // A workspace sized for another model.
    let mut small_spec = model.spec().clone();
    small_spec.payload = None;
    let small = Model::new(small_spec).unwrap();
    let e = payload_com_jacobian(&small, &mut ws, &q).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the model has no payload, expected one for the payload-COM Jacobian"
    );
    let chain = Chain::new(
        "r",
        vec![unit_body("a")],
        vec![z_joint("j0", None, Vector3::zeros())],
    )
    .unwrap();
    let mut one = model.spec().clone();
    one.chain = chain;
    one.drives.truncate(1);
    one.motor_torque_limit.truncate(1);
    one.payload = None;
    let one = Model::new(one).unwrap();
    let e = rnea(&one, &mut ws, &[0.0], &[0.0], &[0.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "workspace was built for 7 joints, the model has 1"
    );

    // NaN input is not a panic: it propagates to the output.
    let tau = rnea(&model, &mut ws, &[f64::NAN; 7], &q, &q).unwrap();
    assert!(tau.iter().any(|t| t.is_nan()));
}
