//! Property tests of the spatial-algebra identities (random poses, motions, forces, inertias).

use approx::assert_relative_eq;
use flextraj_dynamics::spatial::{crf, crm, skew};
use flextraj_dynamics::{Force, Inertia, Motion, Transform};
use nalgebra::{Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};
use proptest::prelude::*;

fn vec3(r: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn transform() -> impl Strategy<Value = Transform> {
    (vec3(1.0), -3.1..3.1f64, vec3(2.0)).prop_filter_map("axis", |(axis, angle, p)| {
        (axis.norm() > 1e-3).then(|| {
            Transform::new(
                Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle),
                p,
            )
        })
    })
}

fn motion() -> impl Strategy<Value = Motion> {
    (vec3(3.0), vec3(3.0)).prop_map(|(w, v)| Motion::new(w, v))
}

fn force() -> impl Strategy<Value = Force> {
    (vec3(3.0), vec3(3.0)).prop_map(|(n, f)| Force::new(n, f))
}

/// A physical inertia: positive mass, a box-shaped rotational inertia in random axes, an
/// offset COM.
fn inertia() -> impl Strategy<Value = Inertia> {
    (0.1..10.0f64, vec3(0.5), vec3(1.0), -3.1..3.1f64, vec3(0.5)).prop_filter_map(
        "shape",
        |(m, size, axis, angle, com)| {
            let size = size.abs() + Vector3::repeat(0.05);
            (axis.norm() > 1e-3).then(|| {
                let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle);
                let i_box = flextraj_dynamics::model::shapes::solid_box(m, size).unwrap();
                Inertia::from_com(m, com, r * i_box * r.transpose())
            })
        },
    )
}

fn mat_close(a: &Matrix6<f64>, b: &Matrix6<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol * (1.0 + b.amax())
}

proptest! {
    #[test]
    fn inverse_undoes_transform(x in transform(), m in motion(), f in force()) {
        let id = x * x.inverse();
        prop_assert!((id.rotation() - Matrix3::identity()).amax() < 1e-14);
        prop_assert!(id.translation().amax() < 1e-14);
        prop_assert!(mat_close(&(x.inverse().motion_matrix() * x.motion_matrix()), &Matrix6::identity(), 1e-14));
        let m2 = x.inverse_apply_motion(&x.apply_motion(&m));
        prop_assert!((m2.to_vector() - m.to_vector()).amax() < 1e-13);
        let f2 = x.inverse_apply_force(&x.apply_force(&f));
        prop_assert!((f2.to_vector() - f.to_vector()).amax() < 1e-13);
    }

    #[test]
    fn transform_actions_match_matrices(x in transform(), m in motion(), f in force()) {
        prop_assert!((x.apply_motion(&m).to_vector() - x.motion_matrix() * m.to_vector()).amax() < 1e-13);
        prop_assert!((x.apply_force(&f).to_vector() - x.force_matrix() * f.to_vector()).amax() < 1e-13);
        let inv = x.inverse();
        prop_assert!((x.inverse_apply_motion(&m).to_vector() - inv.motion_matrix() * m.to_vector()).amax() < 1e-13);
        // X* = X⁻ᵀ
        prop_assert!(mat_close(&x.force_matrix(), &x.motion_matrix().try_inverse().unwrap().transpose(), 1e-13));
        // The matrix form written out: [[R, 0], [p̃R, R]].
        let mut expected = Matrix6::zeros();
        expected.fixed_view_mut::<3, 3>(0, 0).copy_from(x.rotation());
        expected.fixed_view_mut::<3, 3>(3, 3).copy_from(x.rotation());
        expected.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(x.translation()) * x.rotation()));
        prop_assert!(mat_close(&x.motion_matrix(), &expected, 1e-15));
    }

    #[test]
    fn force_motion_duality(x in transform(), m in motion(), f in force()) {
        // ⟨f_p, ᵖX_c m_c⟩ = ⟨(ᵖX_c)ᵀ f_p, m_c⟩, and (ᵖX_c)ᵀ is the force map p → c.
        let lhs = x.apply_motion(&m).dot(&f);
        let rhs = m.dot(&x.inverse_apply_force(&f));
        prop_assert!((lhs - rhs).abs() < 1e-12 * (1.0 + lhs.abs()));
        // Power is frame independent.
        let p = x.apply_motion(&m).dot(&x.apply_force(&f));
        prop_assert!((p - m.dot(&f)).abs() < 1e-12 * (1.0 + p.abs()));
    }

    #[test]
    fn composition_follows_frames(a in transform(), b in transform(), m in motion(), pt in vec3(2.0)) {
        let ab = a * b;
        prop_assert!((ab.apply_motion(&m).to_vector() - a.apply_motion(&b.apply_motion(&m)).to_vector()).amax() < 1e-12);
        prop_assert!((ab.apply_point(&pt) - a.apply_point(&b.apply_point(&pt))).amax() < 1e-12);
        prop_assert!(mat_close(&ab.motion_matrix(), &(a.motion_matrix() * b.motion_matrix()), 1e-13));
    }

    #[test]
    fn cross_products(v in motion(), m in motion(), f in force(), x in transform()) {
        prop_assert!(mat_close(&crf(&v), &(-crm(&v).transpose()), 0.0));
        prop_assert!((crm(&v) * m.to_vector() - v.cross_motion(&m).to_vector()).amax() < 1e-13);
        prop_assert!((crf(&v) * f.to_vector() - v.cross_force(&f).to_vector()).amax() < 1e-13);
        // v × v = 0 and the cross product commutes with transforms.
        prop_assert!(v.cross_motion(&v).to_vector().amax() < 1e-13);
        let lhs = x.apply_motion(&v.cross_motion(&m));
        let rhs = x.apply_motion(&v).cross_motion(&x.apply_motion(&m));
        prop_assert!((lhs.to_vector() - rhs.to_vector()).amax() < 1e-11);
        let lhs = x.apply_force(&v.cross_force(&f));
        let rhs = x.apply_motion(&v).cross_force(&x.apply_force(&f));
        prop_assert!((lhs.to_vector() - rhs.to_vector()).amax() < 1e-11);
        // ⟨v ×* f, m⟩ = −⟨f, v × m⟩.
        prop_assert!((m.dot(&v.cross_force(&f)) + v.cross_motion(&m).dot(&f)).abs() < 1e-11);
    }

    #[test]
    fn inertia_round_trip_and_parallel_axis(inertia in inertia()) {
        let c = inertia.com();
        let m = inertia.mass();
        // Parallel-axis theorem written out: Ī = I_c + m (|c|² 1 − c cᵀ).
        let expected = inertia.inertia_com() + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        prop_assert!((inertia.inertia_origin() - expected).amax() < 1e-13);
        let again = Inertia::from_com(m, c, inertia.inertia_com());
        prop_assert!((again.matrix() - inertia.matrix()).amax() < 1e-13);
        prop_assert!(inertia.validate("random").is_ok());
    }

    #[test]
    fn inertia_matches_matrix_forms(inertia in inertia(), x in transform(), v in motion()) {
        let im = inertia.matrix();
        prop_assert!((inertia.apply(&v).to_vector() - im * v.to_vector()).amax() < 1e-12);
        prop_assert!((inertia.kinetic_energy(&v) - 0.5 * v.to_vector().dot(&(im * v.to_vector()))).abs() < 1e-11);
        prop_assert!(inertia.kinetic_energy(&v) >= 0.0);
        // ᵖI = ᵖX_c* ᶜI ᶜX_p.
        let expected = x.force_matrix() * im * x.inverse().motion_matrix();
        prop_assert!(mat_close(&inertia.transform(&x).matrix(), &expected, 1e-12));
        // Momentum is a force: transforming the momentum equals the transformed inertia times
        // the transformed twist; energy is frame independent.
        let lhs = x.apply_force(&inertia.apply(&v));
        let rhs = inertia.transform(&x).apply(&x.apply_motion(&v));
        prop_assert!((lhs.to_vector() - rhs.to_vector()).amax() < 1e-11);
        prop_assert!((inertia.transform(&x).kinetic_energy(&x.apply_motion(&v)) - inertia.kinetic_energy(&v)).abs() < 1e-10);
        let back = inertia.transform(&x).inverse_transform(&x);
        prop_assert!((back.matrix() - im).amax() < 1e-11);
        // The COM moves as a point; mass and rotational inertia about the COM as tensors.
        let moved = inertia.transform(&x);
        prop_assert!((moved.com() - x.apply_point(&inertia.com())).amax() < 1e-12);
        let r = x.rotation();
        prop_assert!((moved.inertia_com() - r * inertia.inertia_com() * r.transpose()).amax() < 1e-11);
    }

    #[test]
    fn inertias_add(a in inertia(), b in inertia(), v in motion()) {
        let sum = a + b;
        prop_assert!((sum.matrix() - (a.matrix() + b.matrix())).amax() < 1e-13);
        prop_assert!((sum.apply(&v).to_vector() - (a.apply(&v) + b.apply(&v)).to_vector()).amax() < 1e-12);
        // The combined COM is the mass-weighted mean.
        let com = (a.com() * a.mass() + b.com() * b.mass()) / (a.mass() + b.mass());
        prop_assert!((sum.com() - com).amax() < 1e-13);
    }

    #[test]
    fn file_forms_round_trip(x in transform(), inertia in inertia()) {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct Both { x: Transform, inertia: Inertia }
        let text = toml::to_string(&Both { x, inertia }).unwrap();
        let back: Both = toml::from_str(&text).unwrap();
        prop_assert_eq!(back.x, x);
        prop_assert!((back.inertia.matrix() - inertia.matrix()).amax() < 1e-14);
    }
}

#[test]
fn point_mass_inertia_closed_form() {
    // A 2 kg point at (0, 3, 0): Ī = m (|c|² 1 − c cᵀ) = diag(18, 0, 18).
    let i = Inertia::point_mass(2.0, Vector3::new(0.0, 3.0, 0.0));
    assert_relative_eq!(
        *i.inertia_origin(),
        Matrix3::from_diagonal(&Vector3::new(18.0, 0.0, 18.0)),
        epsilon = 1e-15
    );
    // Spinning about z at 1 rad/s: angular momentum 18 about z, linear momentum m ω × c =
    // 2 (0, 0, 1) × (0, 3, 0) = (−6, 0, 0).
    let h = i.apply(&Motion::new(Vector3::z(), Vector3::zeros()));
    assert_relative_eq!(
        h.to_vector(),
        Vector6::new(0.0, 0.0, 18.0, -6.0, 0.0, 0.0),
        epsilon = 1e-14
    );
}

#[test]
fn urdf_rpy_convention() {
    // R = R_z(yaw) R_y(pitch) R_x(roll), written out.
    let (r, p, y) = (0.3f64, -0.7f64, 1.1f64);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    let x = Transform::from_xyz_rpy(Vector3::new(1.0, 2.0, 3.0), Vector3::new(r, p, y));
    assert_relative_eq!(*x.rotation(), rz * ry * rx, epsilon = 1e-15);
    // Rodrigues agrees with nalgebra's axis-angle rotation.
    let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
    let rod = Transform::from_axis_angle(&axis, 0.9);
    let na = Rotation3::from_axis_angle(&Unit::new_normalize(axis), 0.9);
    assert_relative_eq!(*rod.rotation(), *na.matrix(), epsilon = 1e-15);
    assert_relative_eq!(
        *x.then_rotate(&axis, 0.9).rotation(),
        x.rotation() * na.matrix(),
        epsilon = 1e-15
    );
}

#[test]
fn bad_rotation_in_file_is_rejected() {
    let text =
        "xyz = [0.0, 0.0, 0.0]\nrotation = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]\n";
    let err = toml::from_str::<Transform>(text).unwrap_err().to_string();
    assert!(err.contains("not orthonormal"), "{err}");
    let text = "xyz = [0.0, nan, 0.0]\n";
    let err = toml::from_str::<Transform>(text).unwrap_err().to_string();
    assert!(err.contains("translation") && err.contains("NaN"), "{err}");
}

#[test]
fn transform_file_form_with_rpy() {
    let x: Transform =
        toml::from_str("xyz = [1.0, 2.0, 3.0]\nrpy = [0.0, 0.0, 1.5707963267948966]\n").unwrap();
    // A quarter turn about z takes x to y.
    assert_relative_eq!(
        x.apply_point(&Vector3::x()),
        Vector3::new(1.0, 3.0, 3.0),
        epsilon = 1e-15
    );
    let identity: Transform = toml::from_str("xyz = [0.5, 0.0, 0.0]\n").unwrap();
    assert_eq!(
        identity,
        Transform::from_translation(Vector3::new(0.5, 0.0, 0.0))
    );
    let err = toml::from_str::<Transform>(
        "rpy = [0.0, 0.0, 0.0]\nrotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("either `rpy` or `rotation`"), "{err}");
}
