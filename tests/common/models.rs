//! Models and drives: one joint with a closed form, the case study's shoulder drive, edited
//! case studies and random trees.

use flextraj::dynamics::{Base, Body, Chain, Drive, Inertia, Joint, Model, ModelSpec, Transform};
use nalgebra::{Matrix3, Vector3};
use rand::rngs::StdRng;
use rand::Rng;

/// The model with every drive changed by `f`.
pub fn with_drives(model: &Model, f: impl Fn(&mut Drive)) -> Model {
    let mut spec = model.clone().into_spec();
    spec.drives.iter_mut().for_each(f);
    Model::new(spec).unwrap()
}

/// One link on one revolute joint about z through the base origin; link inertia about the
/// axis `j` (kg·m², COM on the axis); base: a box of inertia `base_izz` about z.
pub fn one_joint(j: f64, drive: Drive, base_izz: f64) -> Model {
    let link = Inertia::from_com(
        2.0,
        Vector3::new(0.0, 0.0, 0.3),
        Matrix3::from_diagonal(&Vector3::new(j, j, j)),
    );
    let chain = Chain::new(
        "root",
        vec![Body {
            name: "link".into(),
            inertia: link,
            merged: vec![],
        }],
        vec![Joint {
            name: "joint".into(),
            parent: None,
            origin: Transform::identity(),
            axis: Vector3::z(),
            lower: -10.0,
            upper: 10.0,
            velocity_limit: 100.0,
        }],
    )
    .unwrap();
    Model::new(ModelSpec {
        chain,
        drives: vec![drive],
        motor_torque_limit: vec![f64::INFINITY],
        base: Base {
            inertia: Inertia::from_com(
                50.0,
                Vector3::zeros(),
                Matrix3::from_diagonal(&Vector3::new(base_izz, base_izz, base_izz)),
            ),
            root_pose: Transform::identity(),
        },
        payload: None,
        gravity: Vector3::zeros(),
    })
    .unwrap()
}

/// A drive of stiffness `k`, link damping `b_l` and gear ratio `n`, with a light damped rotor
/// (I_m = 1e-4 kg·m², b_m = 0.5 N·m·s/rad).
pub fn drive(k: f64, b_l: f64, n: f64) -> Drive {
    Drive {
        stiffness: k,
        link_damping: b_l,
        gear_ratio: n,
        motor_inertia: 1e-4,
        motor_damping: 0.5,
    }
}

/// The shoulder drive of the case study, with link damping `b_l`.
pub fn shoulder(b_l: f64) -> Drive {
    Drive {
        stiffness: 843.0,
        link_damping: b_l,
        gear_ratio: 20.0,
        motor_inertia: 0.5 * 10f64.powf(-3.5),
        motor_damping: 8.0,
    }
}

/// An inertia-dominated motor (a h = (b_m/I_m) h ≪ 1 at 400 Hz): sampling zero near −1.
pub fn heavy_rotor() -> Drive {
    Drive {
        motor_inertia: 1e-2,
        motor_damping: 1e-3,
        ..shoulder(0.0)
    }
}

/// A random chain or tree of 2–5 bodies with random drives on a random base.
pub fn random_model(rng: &mut StdRng) -> Model {
    let n = rng.random_range(2..=5);
    let unit = |rng: &mut StdRng| {
        let v: Vector3<f64> = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        v / v.norm().max(1e-3)
    };
    let inertia = |rng: &mut StdRng| {
        let m: f64 = rng.random_range(0.5..5.0);
        let d = Vector3::new(
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
        );
        // principal moments of a box: always physical
        let i = Matrix3::from_diagonal(&Vector3::new(d.y + d.z, d.x + d.z, d.x + d.y)) * m;
        Inertia::from_com(
            m,
            Vector3::new(
                rng.random_range(-0.2..0.2),
                0.1,
                rng.random_range(-0.2..0.2),
            ),
            i,
        )
    };
    let bodies = (0..n)
        .map(|i| Body {
            name: format!("b{i}"),
            inertia: inertia(rng),
            merged: vec![],
        })
        .collect();
    let joints = (0..n)
        .map(|i| Joint {
            name: format!("j{i}"),
            parent: if i == 0 {
                None
            } else {
                Some(rng.random_range(0..i))
            },
            origin: Transform::new(
                nalgebra::Rotation3::from_scaled_axis(unit(rng) * rng.random_range(0.0..3.0)),
                Vector3::new(0.0, 0.0, rng.random_range(0.1..0.4)),
            ),
            axis: unit(rng),
            lower: -10.0,
            upper: 10.0,
            velocity_limit: 10.0,
        })
        .collect();
    let chain = Chain::new("root", bodies, joints).unwrap();
    let drives = (0..n)
        .map(|_| Drive {
            stiffness: rng.random_range(50.0..500.0),
            link_damping: rng.random_range(0.0..0.2),
            gear_ratio: rng.random_range(5.0..50.0),
            motor_inertia: 1e-4,
            motor_damping: 1.0,
        })
        .collect();
    Model::new(ModelSpec {
        chain,
        drives,
        motor_torque_limit: vec![f64::INFINITY; n],
        base: Base {
            // a base a few tens of times heavier than a link
            inertia: {
                let b = inertia(rng);
                Inertia::from_com(b.mass() * 40.0, b.com(), b.inertia_com() * 40.0)
            },
            root_pose: Transform::from_translation(Vector3::new(0.1, -0.2, 0.3)),
        },
        payload: None,
        gravity: Vector3::zeros(),
    })
    .unwrap()
}
