//! The validated robot model: arm, drives, limits, base, payload and gravity.

use super::{Base, Chain, Drive, Payload};
use crate::spatial::inertia::{check_finite_positive, validate_rotational_inertia};
use crate::spatial::{Inertia, Transform};
use crate::Error;
use nalgebra::{Matrix6, Vector3};

/// What a user states about the robot; [`Model::new`] checks it and turns it into a [`Model`].
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// The arm.
    pub chain: Chain,
    /// One elastic drive per joint, root to tip.
    pub drives: Vec<Drive>,
    /// Motor-torque limit |τ_m,i| ≤ `motor_torque_limit[i]` per joint, N·m, motor side (may be
    /// +∞).
    pub motor_torque_limit: Vec<f64>,
    /// The base body and the pose of the arm's root in it.
    pub base: Base,
    /// A payload rigidly held by one body, if any.
    pub payload: Option<Payload>,
    /// Gravitational acceleration in the root frame A, m/s² (zero in orbit). For a floating
    /// base it is the gravity seen in A at the instant considered.
    pub gravity: Vector3<f64>,
}

/// The robot, checked and ready for the dynamics algorithms. Immutable; build a
/// [`Workspace`](crate::Workspace) from it for each thread.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    spec: ModelSpec,
    /// Body inertias with the payload folded into its body, body frames.
    inertias: Vec<Inertia>,
    /// The same as 6×6 matrices, and the base's: formed once for the articulated-body
    /// algorithms, which start every pass from them.
    inertia_matrices: Vec<Matrix6<f64>>,
    base_inertia_matrix: Matrix6<f64>,
}

impl Model {
    /// Checks `spec` and builds the model.
    ///
    /// Checks: one drive and one motor-torque limit per joint; every drive's signs
    /// ([`Drive::validate`]); torque limits > 0; every body, the base and the payload with a
    /// positive mass and a physical rotational inertia (symmetric positive definite, triangle
    /// inequality); the payload's body index in range; finite numbers everywhere (limits may be
    /// +∞). Each error names the item and the value.
    pub fn new(spec: ModelSpec) -> Result<Model, Error> {
        let n = spec.chain.dof();
        let joints = spec.chain.joints();
        for (what, len) in [
            ("drives", spec.drives.len()),
            ("motor_torque_limit", spec.motor_torque_limit.len()),
        ] {
            if len != n {
                return Err(Error::Length {
                    what: format!("{what} (one per joint)"),
                    len,
                    expected: n,
                });
            }
        }
        for ((drive, &limit), joint) in spec.drives.iter().zip(&spec.motor_torque_limit).zip(joints)
        {
            drive.validate(&joint.name)?;
            if limit.is_nan() || limit <= 0.0 {
                return Err(Error::InvalidValue {
                    item: format!("joint '{}'", joint.name),
                    quantity: "motor torque limit".into(),
                    value: limit,
                    unit: " N·m",
                    expected: "> 0",
                });
            }
        }
        for body in spec.chain.bodies() {
            body.inertia.validate(&format!("body '{}'", body.name))?;
        }
        spec.base.inertia.validate("base")?;
        check_transform("base root pose", &spec.base.root_pose)?;
        if let Some(p) = &spec.payload {
            if p.body >= n {
                return Err(Error::Index {
                    item: "payload body".into(),
                    index: p.body,
                    expected: format!("< {n} (number of bodies)"),
                });
            }
            check_finite_positive("payload", "mass", p.mass, " kg")?;
            validate_rotational_inertia("payload", &p.inertia_com)?;
            check_transform("payload pose", &p.pose)?;
        }
        if let Some(&g) = spec.gravity.iter().find(|g| !g.is_finite()) {
            return Err(Error::InvalidValue {
                item: "model".into(),
                quantity: "gravity component".into(),
                value: g,
                unit: " m/s²",
                expected: "finite",
            });
        }
        let mut inertias: Vec<Inertia> = spec.chain.bodies().iter().map(|b| b.inertia).collect();
        if let Some(p) = &spec.payload {
            inertias[p.body] += p.inertia();
        }
        let inertia_matrices = inertias.iter().map(Inertia::matrix).collect();
        let base_inertia_matrix = spec.base.inertia.matrix();
        Ok(Model {
            spec,
            inertias,
            inertia_matrices,
            base_inertia_matrix,
        })
    }

    /// What the model was built from.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// Gives back the specification, e.g. to change it and build a new model.
    pub fn into_spec(self) -> ModelSpec {
        self.spec
    }

    /// Number of joints n.
    #[inline]
    pub fn dof(&self) -> usize {
        self.inertias.len()
    }

    /// The arm.
    pub fn chain(&self) -> &Chain {
        &self.spec.chain
    }

    /// The drives, root to tip.
    pub fn drives(&self) -> &[Drive] {
        &self.spec.drives
    }

    /// Motor-torque limits, N·m, root to tip.
    pub fn motor_torque_limit(&self) -> &[f64] {
        &self.spec.motor_torque_limit
    }

    /// The base.
    pub fn base(&self) -> &Base {
        &self.spec.base
    }

    /// The payload.
    pub fn payload(&self) -> Option<&Payload> {
        self.spec.payload.as_ref()
    }

    /// Gravity in the root frame A, m/s².
    pub fn gravity(&self) -> &Vector3<f64> {
        &self.spec.gravity
    }

    /// Inertia of body `i` in its frame, the payload included if body `i` carries it.
    #[inline]
    pub fn body_inertia(&self, i: usize) -> &Inertia {
        &self.inertias[i]
    }

    /// Body i's inertia (payload included) as the 6×6 matrix of [`Inertia::matrix`].
    #[inline]
    pub(crate) fn body_inertia_matrix(&self, i: usize) -> &Matrix6<f64> {
        &self.inertia_matrices[i]
    }

    /// The base body's inertia as the 6×6 matrix of [`Inertia::matrix`].
    #[inline]
    pub(crate) fn base_inertia_matrix(&self) -> &Matrix6<f64> {
        &self.base_inertia_matrix
    }

    /// Inertias of all bodies, payload included, body frames.
    #[inline]
    pub fn body_inertias(&self) -> &[Inertia] {
        &self.inertias
    }
}

fn check_transform(item: &str, x: &Transform) -> Result<(), Error> {
    Transform::from_matrix(*x.rotation(), *x.translation(), item).map(|_| ())
}
