//! Closed-form checks: one pendulum link, the two-link planar arm, uniform solids.

mod common;

use common::z_joint;

use approx::assert_relative_eq;
use flextraj_dynamics::algorithms::{crba, forward_dynamics, rnea};
use flextraj_dynamics::model::shapes::{solid_box, solid_cylinder};
use flextraj_dynamics::{
    Base, Body, Chain, Inertia, Joint, Model, ModelSpec, Transform, Workspace,
};
use nalgebra::{Matrix3, Vector3};

/// A link of mass m whose COM lies `lc` along its x axis, with rotational inertia `izz` about
/// the COM (and small transverse moments keeping it physical).
fn link(name: &str, m: f64, lc: f64, izz: f64) -> Body {
    Body {
        name: name.into(),
        inertia: Inertia::from_com(
            m,
            Vector3::new(lc, 0.0, 0.0),
            Matrix3::from_diagonal(&Vector3::new(izz, izz, izz)),
        ),
        merged: Vec::new(),
    }
}

fn planar_model(bodies: Vec<Body>, joints: Vec<Joint>, gravity: Vector3<f64>) -> Model {
    let n = bodies.len();
    let chain = Chain::new("ground", bodies, joints).unwrap();
    Model::new(ModelSpec {
        chain,
        drives: common::baxter_drives()[..n].to_vec(),
        motor_torque_limit: vec![1.0; n],
        base: Base {
            inertia: Inertia::from_com(1.0, Vector3::zeros(), Matrix3::identity()),
            root_pose: Transform::identity(),
        },
        payload: None,
        gravity,
    })
    .unwrap()
}

#[test]
fn pendulum_link() {
    // A link turning about z with its COM at distance l on its x axis, gravity −g along y:
    // τ = (I_c + m l²) q̈ + m g l cos q, no velocity term.
    let (m, l, ic, g) = (2.5, 0.4, 0.03, 9.81);
    let model = planar_model(
        vec![link("arm", m, l, ic)],
        vec![z_joint("hinge", None, Vector3::zeros())],
        Vector3::new(0.0, -g, 0.0),
    );
    let mut ws = Workspace::new(&model);
    for &(q, qd, qdd) in &[
        (0.0, 0.0, 0.0),
        (0.7, 1.3, -2.0),
        (-2.2, -0.4, 5.0),
        (3.0, 4.0, 0.1),
    ] {
        let expected = (ic + m * l * l) * qdd + m * g * l * f64::cos(q);
        let tau = rnea(&model, &mut ws, &[q], &[qd], &[qdd]).unwrap()[0];
        assert_relative_eq!(tau, expected, epsilon = 1e-13, max_relative = 1e-13);
        assert_relative_eq!(
            crba(&model, &mut ws, &[q]).unwrap()[(0, 0)],
            ic + m * l * l,
            max_relative = 1e-14
        );
        let back = forward_dynamics(&model, &mut ws, &[q], &[qd], &[expected]).unwrap()[0];
        assert_relative_eq!(back, qdd, epsilon = 1e-12);
    }
}

#[test]
fn two_link_planar_arm() {
    // Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, §7.4 (two-link planar arm):
    // M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2
    // M12 = m2 (lc2² + l1 lc2 cos q2) + I2,  M22 = m2 lc2² + I2
    // C q̇ = [−h (2 q̇1 q̇2 + q̇2²); h q̇1²], h = m2 l1 lc2 sin q2
    // gravity −g along y: g1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2), g2 = m2 lc2 g cos(q1 + q2)
    let (m1, m2, l1, lc1, lc2, i1, i2, g) = (3.0, 1.7, 0.6, 0.25, 0.31, 0.09, 0.04, 9.81);
    let model = planar_model(
        vec![link("upper", m1, lc1, i1), link("fore", m2, lc2, i2)],
        vec![
            z_joint("shoulder", None, Vector3::zeros()),
            z_joint("elbow", Some(0), Vector3::new(l1, 0.0, 0.0)),
        ],
        Vector3::new(0.0, -g, 0.0),
    );
    let mut ws = Workspace::new(&model);
    for &(q, qd, qdd) in &[
        ([0.3, -1.1], [0.5, 2.0], [1.0, -3.0]),
        ([2.0, 0.4], [-1.5, 0.7], [0.0, 0.0]),
        ([-0.9, 2.9], [0.0, 0.0], [-2.0, 1.0]),
    ] {
        let c2 = f64::cos(q[1]);
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2;
        let m = crba(&model, &mut ws, &q).unwrap().clone();
        assert_relative_eq!(m[(0, 0)], m11, max_relative = 1e-14);
        assert_relative_eq!(m[(0, 1)], m12, max_relative = 1e-14);
        assert_relative_eq!(m[(1, 0)], m12, max_relative = 1e-14);
        assert_relative_eq!(m[(1, 1)], m22, max_relative = 1e-14);
        let h = m2 * l1 * lc2 * f64::sin(q[1]);
        let c12 = f64::cos(q[0] + q[1]);
        let grav = [
            (m1 * lc1 + m2 * l1) * g * f64::cos(q[0]) + m2 * lc2 * g * c12,
            m2 * lc2 * g * c12,
        ];
        let expected = [
            m11 * qdd[0] + m12 * qdd[1] - h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + grav[0],
            m12 * qdd[0] + m22 * qdd[1] + h * qd[0] * qd[0] + grav[1],
        ];
        let tau = rnea(&model, &mut ws, &q, &qd, &qdd).unwrap().clone();
        assert_relative_eq!(tau[0], expected[0], epsilon = 1e-12);
        assert_relative_eq!(tau[1], expected[1], epsilon = 1e-12);
    }
}

#[test]
fn solid_cylinder_and_box() {
    // The case-study cylinders, by hand: base 6600 kg, r 1.5, L 5:
    // I_zz = 6600 · 2.25 / 2 = 7425, I_xx = 6600 (6.75 + 25)/12 = 17462.5.
    let base = solid_cylinder(6600.0, 1.5, 5.0).unwrap();
    assert_relative_eq!(
        base,
        Matrix3::from_diagonal(&Vector3::new(17462.5, 17462.5, 7425.0)),
        max_relative = 1e-15
    );
    // Target 2200 kg, r 0.7, L 4.3: I_zz = 539, I_xx = 2200 (1.47 + 18.49)/12 = 3659.333…
    let target = solid_cylinder(2200.0, 0.7, 4.3).unwrap();
    assert_relative_eq!(target[(2, 2)], 539.0, max_relative = 1e-15);
    assert_relative_eq!(target[(0, 0)], 2200.0 * 19.96 / 12.0, max_relative = 1e-15);

    // Independent check: midpoint quadrature of ∫ρ(x²+y²) and ∫ρ(y²+z²) over the solid.
    let (m, r, l) = (3.0, 0.4, 1.3);
    let (nr, nt, nz) = (400, 64, 400);
    let rho = m / (std::f64::consts::PI * r * r * l);
    let (mut izz, mut ixx) = (0.0, 0.0);
    for a in 0..nr {
        let rr = (a as f64 + 0.5) * r / nr as f64;
        for b in 0..nt {
            let t = (b as f64 + 0.5) * std::f64::consts::TAU / nt as f64;
            for c in 0..nz {
                let z = -l / 2.0 + (c as f64 + 0.5) * l / nz as f64;
                let dv =
                    rr * (r / nr as f64) * (std::f64::consts::TAU / nt as f64) * (l / nz as f64);
                let (x, y) = (rr * t.cos(), rr * t.sin());
                izz += rho * (x * x + y * y) * dv;
                ixx += rho * (y * y + z * z) * dv;
            }
        }
    }
    let cyl = solid_cylinder(m, r, l).unwrap();
    assert_relative_eq!(cyl[(2, 2)], izz, max_relative = 1e-5);
    assert_relative_eq!(cyl[(0, 0)], ixx, max_relative = 1e-5);
    assert_relative_eq!(cyl[(1, 1)], ixx, max_relative = 1e-5);

    // Box 2 kg with edges 0.1, 0.2, 0.3: I_xx = 2 (0.04 + 0.09)/12 etc.
    let b = solid_box(2.0, Vector3::new(0.1, 0.2, 0.3)).unwrap();
    assert_relative_eq!(
        b,
        Matrix3::from_diagonal(&Vector3::new(0.13 / 6.0, 0.1 / 6.0, 0.05 / 6.0)),
        max_relative = 1e-14
    );
    // A cube's moments are equal and the box is physical.
    let cube = solid_box(1.0, Vector3::repeat(0.5)).unwrap();
    assert_relative_eq!(cube[(0, 0)], cube[(2, 2)]);
    assert!(Inertia::from_com(2.0, Vector3::zeros(), b)
        .validate("box")
        .is_ok());

    let err = solid_cylinder(-1.0, 1.0, 1.0).unwrap_err().to_string();
    assert!(err.contains("cylinder: mass = -1 kg"), "{err}");
    let err = solid_box(1.0, Vector3::new(1.0, 0.0, 1.0))
        .unwrap_err()
        .to_string();
    assert!(err.contains("edge b (y) = 0 m"), "{err}");
}

#[test]
fn uniform_gravity_on_the_case_study() {
    use flextraj_dynamics::algorithms::{forward_kinematics, free_forward_dynamics, hold_wrench};
    use flextraj_dynamics::Motion;
    let g = Vector3::new(0.3, -1.2, -9.81);
    let model = common::with_gravity(&common::case_study(), g);
    let mut ws = Workspace::new(&model);
    let q = common::Q_A;
    let zero = [0.0; 7];
    // A free system at rest falls as a whole: α_B = [0; g_B], q̈ = 0 (R_BA = 1 here).
    let (alpha, qdd) =
        free_forward_dynamics(&model, &mut ws, &q, &zero, &zero, &Motion::zero()).unwrap();
    assert_relative_eq!(alpha.angular, Vector3::zeros(), epsilon = 1e-12);
    assert_relative_eq!(alpha.linear, g, epsilon = 1e-12);
    assert!(qdd.amax() < 1e-10, "{qdd}");
    // Holding it still takes its weight: F_b = −m g and n_b = −c × m g about the base COM, with
    // m and c the total mass and centre of mass, summed here body by body.
    let gravity_torques = rnea(&model, &mut ws, &q, &zero, &zero).unwrap().clone();
    let f = hold_wrench(&model, &mut ws, &q, &zero, &zero).unwrap();
    assert_relative_eq!(ws.tau().clone(), gravity_torques, epsilon = 1e-12);
    forward_kinematics(&model, &mut ws, &q).unwrap();
    let p_ba = *model.base().root_pose.translation();
    let mut mass = model.base().inertia.mass();
    let mut moment = Vector3::zeros(); // Σ m_i c_i in B
    for i in 0..7 {
        let inertia = model.body_inertia(i);
        let c_b = p_ba + ws.body_pose(i).apply_point(&inertia.com());
        mass += inertia.mass();
        moment += c_b * inertia.mass();
    }
    assert_relative_eq!(f.linear, -g * mass, max_relative = 1e-13);
    assert_relative_eq!(f.angular, -moment.cross(&g), max_relative = 1e-12);
}
