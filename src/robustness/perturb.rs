//! The perturbed plant of one draw.

use super::{Draw, Parameter};
use crate::Error;
use flextraj_dynamics::{Inertia, Model, Transform};
use nalgebra::{Rotation3, Vector3};

/// The plant of `model` with the errors of `draw` (see the module docs of `flextraj::robustness`).
///
/// Errors: a payload parameter on a model without payload, a perturbed value the model rejects
/// (e.g. a non-positive stiffness).
pub fn perturb(model: &Model, draw: &Draw) -> Result<Model, Error> {
    let mut spec = model.clone().into_spec();
    for (p, v) in &draw.values {
        let scale = |x: f64, d: f64| x * (1.0 + d);
        match p {
            Parameter::Stiffness => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.stiffness = scale(d.stiffness, e)),
            Parameter::MotorDamping => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.motor_damping = scale(d.motor_damping, e)),
            Parameter::MotorInertia => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.motor_inertia = scale(d.motor_inertia, e)),
            Parameter::GearRatio => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.gear_ratio = scale(d.gear_ratio, e)),
            Parameter::LinkDamping => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.link_damping = (d.link_damping + e).max(0.0)),
            Parameter::PayloadMass | Parameter::PayloadCom | Parameter::PayloadInertia => {
                let payload = spec.payload.as_mut().ok_or_else(|| {
                    Error::Usage(format!("{}: the model has no payload", p.name()))
                })?;
                match p {
                    Parameter::PayloadMass => payload.mass = scale(payload.mass, v[0]),
                    Parameter::PayloadInertia => {
                        payload.inertia_com *= 1.0 + v[0];
                    }
                    _ => {
                        let r = Rotation3::from_matrix_unchecked(*payload.pose.rotation());
                        let t = payload.pose.translation() + Vector3::new(v[0], v[1], v[2]);
                        payload.pose = Transform::new(r, t);
                    }
                }
            }
            Parameter::BaseMass | Parameter::BaseInertia => {
                let i = spec.base.inertia;
                let (mut mass, mut rot) = (i.mass(), i.inertia_com());
                if *p == Parameter::BaseMass {
                    mass = scale(mass, v[0]);
                } else {
                    rot *= 1.0 + v[0];
                }
                spec.base.inertia = Inertia::from_com(mass, i.com(), rot);
            }
            Parameter::MountAngle | Parameter::MountPosition => {
                let x = spec.base.root_pose;
                let mut r = Rotation3::from_matrix_unchecked(*x.rotation());
                let mut t = *x.translation();
                let d = Vector3::new(v[0], v[1], v[2]);
                if *p == Parameter::MountAngle {
                    r = Rotation3::new(d) * r;
                } else {
                    t += d;
                }
                spec.base.root_pose = Transform::new(r, t);
            }
        }
    }
    Ok(Model::new(spec)?)
}
