//! Shared test fixtures: the case-study model, seeded random trees, tolerances.
#![allow(dead_code)] // each test binary uses its own subset

use flextraj_dynamics::model::shapes::{solid_box, solid_cylinder};
use flextraj_dynamics::{
    Base, Body, Chain, Drive, Force, Inertia, Joint, Model, ModelSpec, Motion, Payload, Transform,
};
use nalgebra::{DMatrix, DVector, Rotation3, Unit, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The project's Baxter left-arm model file.
pub const BAXTER_LEFT_ARM: &str = include_str!("../../../../models/baxter_left_arm.toml");

/// q_a of the case-study path, rad.
pub const Q_A: [f64; 7] = [0.0, -0.6, 0.0, 1.2, 0.0, 0.6, 0.0];
/// q_b of the case-study path, rad.
pub const Q_B: [f64; 7] = [0.7, -0.85, 0.5, 1.45, -0.6, 0.85, 0.9];

/// Number of random cases: `FLEXTRAJ_STRESS_CASES` or `default`.
pub fn stress_cases(default: usize) -> usize {
    std::env::var("FLEXTRAJ_STRESS_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The Baxter drives of the case study (DESIGN.md, paper Table 1).
pub fn baxter_drives() -> Vec<Drive> {
    let k = [843.0, 843.0, 843.0, 843.0, 250.0, 250.0, 250.0];
    let b_m = [8.0, 8.0, 8.0, 8.0, 6.0, 6.0, 6.0];
    let n = [20.0, 20.0, 20.0, 20.0, 18.0, 18.0, 18.0];
    (0..7)
        .map(|i| Drive {
            stiffness: k[i],
            link_damping: 0.0,
            gear_ratio: n[i],
            motor_inertia: 0.5 * 10f64.powf(-3.5),
            motor_damping: b_m[i],
        })
        .collect()
}

/// The case study: Baxter's left arm on a 6600 kg cylinder (r 1.5 m, L 5 m), mount at
/// p_BA = (1, 0, 2.5) m, holding a 2200 kg cylinder (r 0.7 m, L 4.3 m) with COM at
/// (0.5, 0, 2.15) m in `left_hand`, axes aligned; zero gravity.
pub fn case_study() -> Model {
    let chain = Chain::from_toml_str(BAXTER_LEFT_ARM).expect("model file");
    let base = Base {
        inertia: Inertia::from_com(
            6600.0,
            Vector3::zeros(),
            solid_cylinder(6600.0, 1.5, 5.0).unwrap(),
        ),
        root_pose: Transform::from_translation(Vector3::new(1.0, 0.0, 2.5)),
    };
    let payload = Payload::at_link(
        &chain,
        "left_hand",
        Transform::from_translation(Vector3::new(0.5, 0.0, 2.15)),
        2200.0,
        solid_cylinder(2200.0, 0.7, 4.3).unwrap(),
    )
    .unwrap();
    Model::new(ModelSpec {
        chain,
        drives: baxter_drives(),
        motor_torque_limit: vec![75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0],
        base,
        payload: Some(payload),
        gravity: Vector3::zeros(),
    })
    .expect("case study model")
}

/// A uniformly random rotation.
pub fn random_rotation(rng: &mut StdRng) -> Rotation3<f64> {
    let axis = random_unit(rng);
    Rotation3::from_axis_angle(&Unit::new_normalize(axis), rng.random_range(-3.1..3.1))
}

/// A random unit vector.
pub fn random_unit(rng: &mut StdRng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// A random vector with entries in [−r, r].
pub fn random_vector(rng: &mut StdRng, r: f64) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(-r..r),
        rng.random_range(-r..r),
        rng.random_range(-r..r),
    )
}

/// A random pose: random rotation, translation entries in [−r, r] m.
pub fn random_transform(rng: &mut StdRng, r: f64) -> Transform {
    Transform::new(random_rotation(rng), random_vector(rng, r))
}

/// A random physical inertia: a solid box of random mass and edges, rotated and offset.
pub fn random_inertia(rng: &mut StdRng) -> Inertia {
    let mass = rng.random_range(0.1..10.0);
    let size = Vector3::new(
        rng.random_range(0.05..0.6),
        rng.random_range(0.05..0.6),
        rng.random_range(0.05..0.6),
    );
    let r = random_rotation(rng);
    let i_com = r * solid_box(mass, size).unwrap() * r.transpose();
    Inertia::from_com(mass, random_vector(rng, 0.3), i_com)
}

/// A random joint vector with entries in [−r, r].
pub fn random_joint_vector(rng: &mut StdRng, n: usize, r: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-r..r)).collect()
}

/// A random tree of `n` bodies (each parent drawn among the earlier bodies or the root), random
/// axes, origins and inertias, a random base, maybe a heavy payload, maybe gravity.
pub fn random_model(rng: &mut StdRng, n: usize) -> Model {
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for i in 0..n {
        let parent = if i == 0 || rng.random_bool(0.25) {
            None
        } else if rng.random_bool(0.6) {
            Some(i - 1)
        } else {
            Some(rng.random_range(0..i))
        };
        joints.push(Joint {
            name: format!("j{i}"),
            parent,
            origin: random_transform(rng, 0.4),
            axis: random_unit(rng),
            lower: -3.0,
            upper: 3.0,
            velocity_limit: 2.0,
        });
        bodies.push(Body {
            name: format!("b{i}"),
            inertia: random_inertia(rng),
            merged: Vec::new(),
        });
    }
    let chain = Chain::new("root", bodies, joints).unwrap();
    let base_mass = rng.random_range(5.0..500.0);
    let base_i = solid_cylinder(
        base_mass,
        rng.random_range(0.2..1.5),
        rng.random_range(0.5..3.0),
    )
    .unwrap();
    let base = Base {
        inertia: Inertia::from_com(base_mass, Vector3::zeros(), base_i),
        root_pose: random_transform(rng, 1.5),
    };
    let payload = rng.random_bool(0.5).then(|| {
        let m = rng.random_range(1.0..200.0);
        Payload {
            body: rng.random_range(0..n),
            pose: random_transform(rng, 0.8),
            mass: m,
            inertia_com: solid_cylinder(m, 0.3, 1.0).unwrap(),
        }
    });
    let gravity = if rng.random_bool(0.5) {
        random_vector(rng, 10.0)
    } else {
        Vector3::zeros()
    };
    let drive = Drive {
        stiffness: 100.0,
        link_damping: 0.0,
        gear_ratio: 10.0,
        motor_inertia: 1e-4,
        motor_damping: 1.0,
    };
    Model::new(ModelSpec {
        chain,
        drives: vec![drive; n],
        motor_torque_limit: vec![10.0; n],
        base,
        payload,
        gravity,
    })
    .unwrap()
}

/// A seeded generator; the seed is printed by failing assertions via `case`.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// The same model with gravity set to `g`.
pub fn with_gravity(model: &Model, g: Vector3<f64>) -> Model {
    let mut spec = model.spec().clone();
    spec.gravity = g;
    Model::new(spec).unwrap()
}

/// ‖a − b‖∞ / max(‖b‖∞, floor).
pub fn rel_err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let diff = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let scale = b.iter().map(|y| y.abs()).fold(floor, f64::max);
    diff / scale
}

/// Same for matrices.
pub fn rel_err_mat(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    rel_err(a.as_slice(), b.as_slice(), 1e-300)
}

/// The vector as a column.
pub fn col(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}

/// A random base twist with entries in [−r, r].
pub fn random_twist(rng: &mut StdRng, r: f64) -> Motion {
    Motion::new(random_vector(rng, r), random_vector(rng, r))
}

/// A spatial 6-vector stacked over joint entries: `[top; rest]`, as ν = [V_B; q̇] or
/// [f_b; τ] of the floating-base equations.
pub fn stack(top: &Vector6<f64>, rest: &[f64]) -> DVector<f64> {
    let mut x = DVector::zeros(6 + rest.len());
    x.fixed_rows_mut::<6>(0).copy_from(top);
    x.rows_mut(6, rest.len()).copy_from_slice(rest);
    x
}

/// ν = [V_B; q̇] as one column.
pub fn nu(v: &Motion, qd: &[f64]) -> DVector<f64> {
    stack(&v.to_vector(), qd)
}

/// [f_b; τ] as one column.
pub fn wrench_tau(f: &Force, tau: &[f64]) -> DVector<f64> {
    stack(&f.to_vector(), tau)
}

/// The `j`-th unit vector of length `n`.
pub fn unit(n: usize, j: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[j] = 1.0;
    e
}

/// The `k`-th unit spatial motion (angular first).
pub fn motion_unit(k: usize) -> Motion {
    let mut v = Vector6::zeros();
    v[k] = 1.0;
    Motion::from_vector(&v)
}

/// A revolute joint about its z axis at `origin` (no rotation) in its parent, limits ±1 rad and
/// 1 rad/s.
pub fn z_joint(name: &str, parent: Option<usize>, origin: Vector3<f64>) -> Joint {
    Joint {
        name: name.into(),
        parent,
        origin: Transform::from_translation(origin),
        axis: Vector3::z(),
        lower: -1.0,
        upper: 1.0,
        velocity_limit: 1.0,
    }
}

/// A body of 1 kg at its frame origin with unit rotational inertia.
pub fn unit_body(name: &str) -> Body {
    Body {
        name: name.into(),
        inertia: Inertia::from_com(1.0, Vector3::zeros(), nalgebra::Matrix3::identity()),
        merged: vec![],
    }
}
