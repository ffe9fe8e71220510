//! Validation: every field checked (naming it, its value and what was expected) and the model,
//! the limits and the path built.

use super::load::chain;
use super::{invalid, model_err};
use super::{
    BaseMode, BodySpec, Origin, PerAxis, PerJoint, PlanLimits, PoseSpec, Scenario, ScenarioError,
    ScenarioFile, ScenarioPath,
};
use crate::limits::num;
use std::path::PathBuf;

fn check_finite(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, format!("value {v} is not a finite number")))
    }
}

fn positive(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(
            field,
            format!("value {}, expected a finite number > 0", num(v)),
        ))
    }
}

fn per_joint_positive(field: &str, spec: &PerJoint, n: usize) -> Result<Vec<f64>, ScenarioError> {
    let v = spec.resolve(field, n)?;
    for (i, x) in v.iter().enumerate() {
        positive(&format!("{field}[{i}]"), *x)?;
    }
    Ok(v)
}

/// A scenario pose as a transform; an error names `field` when a value is not finite.
fn pose(field: &str, p: &PoseSpec) -> Result<flextraj_dynamics::Transform, ScenarioError> {
    p.transform().map_err(|(entry, v)| {
        invalid(
            format!("{field}.{entry}"),
            format!("value {v} is not a finite number"),
        )
    })
}

/// Mass, COM (in the body frame) and rotational inertia about the COM of a body spec.
fn body(field: &str, spec: &BodySpec) -> Result<MassProperties, ScenarioError> {
    let err = |e: flextraj_dynamics::Error| invalid(field, e.to_string());
    let (mass, com, inertia) = body_unchecked(field, spec, err)?;
    if let Some(x) = inertia.iter().find(|x| !x.is_finite()) {
        return Err(invalid(
            field,
            format!(
                "its rotational inertia has an entry {x}: mass and sizes are outside the range \
                 of f64 arithmetic, expected values whose products are finite"
            ),
        ));
    }
    positive(&format!("{field}.mass"), mass)?;
    flextraj_dynamics::Inertia::from_com(mass, com, inertia)
        .validate("the body")
        .map_err(err)?;
    Ok((mass, com, inertia))
}

type MassProperties = (f64, nalgebra::Vector3<f64>, nalgebra::Matrix3<f64>);

fn body_unchecked(
    field: &str,
    spec: &BodySpec,
    err: impl Fn(flextraj_dynamics::Error) -> ScenarioError,
) -> Result<MassProperties, ScenarioError> {
    use flextraj_dynamics::model::shapes;
    use nalgebra::{Matrix3, Vector3};
    match spec {
        BodySpec::Cylinder {
            mass,
            radius,
            length,
        } => Ok((
            *mass,
            Vector3::zeros(),
            shapes::solid_cylinder(*mass, *radius, *length).map_err(err)?,
        )),
        BodySpec::Box { mass, size } => Ok((
            *mass,
            Vector3::zeros(),
            shapes::solid_box(*mass, Vector3::from(*size)).map_err(err)?,
        )),
        BodySpec::Inertia { mass, com, inertia } => {
            let [ixx, iyy, izz, ixy, ixz, iyz] = *inertia;
            positive(&format!("{field}.mass"), *mass)?;
            for (i, c) in com.iter().enumerate() {
                check_finite(&format!("{field}.com[{i}]"), *c)?;
            }
            Ok((
                *mass,
                Vector3::from(*com),
                Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
            ))
        }
    }
}

impl Scenario {
    /// Checks a parsed scenario and builds its model and path.
    pub fn build(file: ScenarioFile, origin: Origin) -> Result<Scenario, ScenarioError> {
        use flextraj_dynamics::{Base, Drive, Inertia, Model, ModelSpec, Payload};

        let (chain, mut warnings) = chain(&file.robot, &origin)?;
        let n = chain.dof();
        let joint_names: Vec<String> = chain.joints().iter().map(|j| j.name.clone()).collect();

        // Drives.
        let d = &file.drives;
        let stiffness = per_joint_positive("drives.stiffness", &d.stiffness, n)?;
        let gear = per_joint_positive("drives.gear_ratio", &d.gear_ratio, n)?;
        let link_damping = d
            .link_damping
            .clone()
            .unwrap_or(PerJoint::All(0.0))
            .resolve("drives.link_damping", n)?;
        let motor_inertia = d.motor_inertia.resolve("drives.motor_inertia", n)?;
        let motor_damping = d.motor_damping.resolve("drives.motor_damping", n)?;
        for (field, v) in [
            ("drives.link_damping", &link_damping),
            ("drives.motor_inertia", &motor_inertia),
            ("drives.motor_damping", &motor_damping),
        ] {
            for (i, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x >= 0.0) {
                    return Err(invalid(
                        format!("{field}[{i}]"),
                        format!("value {}, expected a finite number ≥ 0", num(*x)),
                    ));
                }
            }
        }
        let drives: Vec<Drive> = (0..n)
            .map(|i| Drive {
                stiffness: stiffness[i],
                link_damping: link_damping[i],
                gear_ratio: gear[i],
                motor_inertia: motor_inertia[i],
                motor_damping: motor_damping[i],
            })
            .collect();

        // Limits.
        let lim = &file.limits;
        if !(lim.margin.is_finite() && (0.0..100.0).contains(&lim.margin)) {
            return Err(invalid(
                "limits.margin",
                format!(
                    "value {}, expected a percentage in [0, 100)",
                    num(lim.margin)
                ),
            ));
        }
        let keep = 1.0 - lim.margin / 100.0;
        let scale = |v: Vec<f64>| v.into_iter().map(|x| x * keep).collect::<Vec<_>>();
        let motor_torque = lim
            .motor_torque
            .as_ref()
            .map(|s| per_joint_positive("limits.motor_torque", s, n).map(scale))
            .transpose()?;
        let joint_speed = lim
            .joint_speed
            .as_ref()
            .map(|s| per_joint_positive("limits.joint_speed", s, n).map(scale))
            .transpose()?;
        let axis = |field: &str, a: Option<PerAxis>| -> Result<Option<[f64; 3]>, ScenarioError> {
            a.map(|a| {
                let v = a.values();
                for (i, x) in v.iter().enumerate() {
                    positive(&format!("{field}[{i}]"), *x)?;
                }
                Ok(v.map(|x| x * keep))
            })
            .transpose()
        };
        let limits = PlanLimits {
            motor_torque,
            joint_speed,
            base_torque: axis("limits.base_torque", lim.base_torque)?,
            base_force: axis("limits.base_force", lim.base_force)?,
            margin: lim.margin,
        };

        // Base: the base body, and on request the arm's root link (and the links fixed to it),
        // which are rigidly attached to it. By default the root link is left out: in URDFs it
        // is often a placeholder (Baxter's mount weighs 1e-4 kg), and B's origin must stay at
        // the base COM.
        for (i, x) in file.base.initial_twist.iter().enumerate() {
            check_finite(&format!("base.initial_twist[{i}]"), *x)?;
        }
        let (bm, bcom, bi) = body("base.body", &file.base.body)?;
        positive("base.body.mass", bm)?;
        let root_pose = pose("base.mount", &file.base.mount)?;
        let mut base_inertia = Inertia::from_com(bm, bcom, bi);
        if file.base.include_root_link {
            base_inertia += chain.root_inertia().transform(&root_pose);
        }
        let base = Base {
            inertia: base_inertia,
            root_pose,
        };

        // Payload.
        let payload = match &file.payload {
            None => None,
            Some(p) => {
                let (m, com, i) = body("payload.body", &p.body)?;
                positive("payload.body.mass", m)?;
                let mut at = pose("payload.pose", &p.pose)?;
                if com != nalgebra::Vector3::zeros() {
                    at = at * flextraj_dynamics::Transform::from_translation(com);
                }
                Some(
                    Payload::at_link(&chain, &p.link, at, m, i)
                        .map_err(|e| invalid("payload.link", e.to_string()))?,
                )
            }
        };

        let gravity = nalgebra::Vector3::from(file.robot.gravity);
        for (i, g) in file.robot.gravity.iter().enumerate() {
            check_finite(&format!("robot.gravity[{i}]"), *g)?;
            if g.abs() > crate::limits::MAX_GRAVITY {
                return Err(invalid(
                    format!("robot.gravity[{i}]"),
                    format!(
                        "value {} m/s², expected at most {} m/s² in magnitude (100 g, \
                         flextraj::limits::MAX_GRAVITY)",
                        num(*g),
                        crate::limits::MAX_GRAVITY
                    ),
                ));
            }
        }
        let motor_torque_limit = limits
            .motor_torque
            .clone()
            .unwrap_or_else(|| vec![f64::INFINITY; n]);
        let model = Model::new(ModelSpec {
            chain: chain.clone(),
            drives,
            motor_torque_limit,
            base,
            payload,
            gravity,
        })
        .map_err(model_err)?;

        let geometry = build_geometry(&file, &origin, &model)?;

        // Path.
        let wp = &file.path.waypoints;
        if wp.len() > crate::limits::MAX_WAYPOINTS {
            return Err(invalid(
                "path.waypoints",
                format!(
                    "{} waypoints, more than the limit of {} (flextraj::limits::MAX_WAYPOINTS)",
                    wp.len(),
                    crate::limits::MAX_WAYPOINTS
                ),
            ));
        }
        for (k, w) in wp.iter().enumerate() {
            if w.len() != n {
                return Err(invalid(
                    format!("path.waypoints[{k}]"),
                    format!("{} values, expected {n} (one per joint)", w.len()),
                ));
            }
            for (i, x) in w.iter().enumerate() {
                check_finite(&format!("path.waypoints[{k}][{i}]"), *x)?;
            }
        }
        let path_err = |e: crate::path::PathError| invalid("path.waypoints", e.to_string());
        let path = match wp.len() {
            0 | 1 => {
                return Err(invalid(
                    "path.waypoints",
                    format!("{} waypoints, expected at least 2", wp.len()),
                ))
            }
            2 => ScenarioPath::Line(crate::path::JointLine::new(&wp[0], &wp[1]).map_err(path_err)?),
            _ => ScenarioPath::Spline(
                crate::path::QuinticSpline::new(wp, crate::path::Knots::ChordLength)
                    .map_err(path_err)?,
            ),
        };
        let path = match &file.path.bspline {
            None => path,
            Some(spec) => ScenarioPath::BSpline(crate::pathopt::spec::build(spec, wp)?),
        };
        let lower: Vec<f64> = chain.joints().iter().map(|j| j.lower).collect();
        let upper: Vec<f64> = chain.joints().iter().map(|j| j.upper).collect();
        crate::path::check_limits(path.as_path(), &lower, &upper, &joint_names)
            .map_err(path_err)?;
        geometry.check_keep_outs_at(&wp[0], "the start of the path (λ = 0)")?;

        // Time law and control.
        let [v, a, j, s] = file.profile.eta;
        let eta = flextraj_profile::Limits { v, a, j, s };
        for (name, x) in ["v", "a", "j", "s"].iter().zip(file.profile.eta) {
            positive(&format!("profile.eta.{name}"), x)?;
        }
        let rate = positive("control.rate", file.control.rate)?;

        // Fields that do not act on the scenario's own base mode: a warning, not an error, as
        // `--base` may select the mode they act on.
        if file.base.mode != BaseMode::Free && file.base.initial_twist.iter().any(|&x| x != 0.0) {
            warnings.push(format!(
                "base.initial_twist is set, but the scenario's base is {}: the twist starts a \
                 free base only (it acts with --base free)",
                file.base.mode
            ));
        }
        if file.base.mode != BaseMode::Controlled
            && (file.limits.base_torque.is_some() || file.limits.base_force.is_some())
        {
            warnings.push(format!(
                "limits.base_torque / limits.base_force are set, but the scenario's base is {}: \
                 they bound the wrench of a controlled base only (they act with --base \
                 controlled)",
                file.base.mode
            ));
        }
        Ok(Scenario {
            name: file.name.clone(),
            description: file.description.clone(),
            origin,
            model,
            joint_names,
            base_mode: file.base.mode,
            path,
            eta,
            profile_kind: file.profile.kind,
            rate,
            limits,
            geometry,
            file,
            warnings,
        })
    }
}

/// The shape of a scenario body (`None` for explicit mass properties).
fn body_shape(spec: &BodySpec) -> Option<crate::geometry::Shape> {
    use crate::geometry::Shape;
    match spec {
        BodySpec::Cylinder { radius, length, .. } => Some(Shape::Cylinder {
            radius: *radius,
            length: *length,
        }),
        BodySpec::Box { size, .. } => Some(Shape::Box { size: *size }),
        BodySpec::Inertia { .. } => None,
    }
}

/// The collision model: the links' shapes, the base and payload bodies, `[geometry]`. Mesh
/// files are named relative to the URDF or model file that names them.
fn build_geometry(
    file: &ScenarioFile,
    origin: &Origin,
    model: &flextraj_dynamics::Model,
) -> Result<crate::geometry::Geometry, ScenarioError> {
    let named_by = match (&file.robot.urdf, &file.robot.model) {
        (Some(u), _) => Some(super::load::resolve_relative(origin, u)),
        (None, Some(m)) if !m.starts_with("builtin:") => {
            Some(super::load::resolve_relative(origin, m))
        }
        _ => None,
    };
    let mut read_mesh = |name: &str, scale: [f64; 3]| {
        if name.starts_with("package://") {
            return Err(
                "'package://' names are not resolved, expected the mesh's path relative to the \
                 file that names it"
                    .to_string(),
            );
        }
        let p = PathBuf::from(name.strip_prefix("file://").unwrap_or(name));
        let path = match &named_by {
            Some(f) if p.is_relative() => f.parent().map(|d| d.join(&p)).unwrap_or(p),
            _ => p,
        };
        crate::io::mesh::read(&path, scale)
    };
    let payload = file.payload.as_ref().and_then(|p| body_shape(&p.body));
    Ok(crate::geometry::Geometry::build(
        model,
        body_shape(&file.base.body),
        payload,
        &file.geometry,
        &mut read_mesh,
    )?)
}
