//! A URDF text of a scenario's model, for tools that draw a robot from its description (the
//! `/robot_description` of an MCAP export).
//!
//! Links: the base (frame B), the arm's root link on a fixed joint at the mount, one link per
//! moving body on its revolute joint (origin, axis, limits of the model; `continuous` where
//! the model has no position limit), and the payload (its COM frame) on a fixed joint to its
//! carrying body. The base and the payload are drawn as their scenario bodies (a cylinder along
//! z or a box, centred on the frame's origin); links merged into a body are not listed (their
//! frames move with it).

use crate::scenario::{BodySpec, Scenario};
use crate::study::FrameNames;
use flextraj_dynamics::Transform;
use std::fmt::Write;

/// `<origin xyz rpy>` of a pose.
fn origin(x: &Transform) -> String {
    let r = nalgebra::Rotation3::from_matrix_unchecked(*x.rotation());
    let (roll, pitch, yaw) = r.euler_angles();
    let p = x.translation();
    format!(
        "<origin xyz=\"{} {} {}\" rpy=\"{roll} {pitch} {yaw}\"/>",
        p.x, p.y, p.z
    )
}

/// `<visual>` and `<collision>` of a scenario body, when it has a shape.
fn shape(body: &BodySpec) -> String {
    let geometry = match body {
        BodySpec::Cylinder { radius, length, .. } => {
            format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>")
        }
        BodySpec::Box { size, .. } => {
            format!("<box size=\"{} {} {}\"/>", size[0], size[1], size[2])
        }
        _ => return String::new(),
    };
    format!(
        "    <visual><geometry>{geometry}</geometry><material name=\"body\"><color rgba=\"0.7 0.72 0.75 1\"/></material></visual>\n    <collision><geometry>{geometry}</geometry></collision>\n"
    )
}

/// Escapes a name for an XML attribute.
fn attr(text: &str) -> String {
    flextraj_plot::report::escape_html(text)
}

/// The URDF text of `scenario`'s model, with the frames named by `names` (module docs).
pub fn write(scenario: &Scenario, names: &crate::study::FrameNames) -> String {
    let FrameNames { base, payload, .. } = names;
    let model = &scenario.model;
    let chain = model.chain();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<?xml version=\"1.0\"?>\n<robot name=\"{}\">",
        attr(&scenario.name)
    );
    let _ = writeln!(
        out,
        "  <link name=\"{}\">\n{}  </link>",
        attr(base),
        shape(&scenario.file.base.body)
    );
    let _ = writeln!(out, "  <link name=\"{}\"/>", attr(chain.root_link()));
    let _ = writeln!(
        out,
        "  <joint name=\"{0}_mount\" type=\"fixed\"><parent link=\"{0}\"/><child link=\"{1}\"/>{2}</joint>",
        attr(base),
        attr(chain.root_link()),
        origin(&model.base().root_pose)
    );
    for (i, (joint, body)) in chain.joints().iter().zip(chain.bodies()).enumerate() {
        let parent = match joint.parent {
            Some(p) => chain.bodies()[p].name.as_str(),
            None => chain.root_link(),
        };
        let bounded = joint.lower.is_finite() && joint.upper.is_finite();
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        let effort = finite(model.motor_torque_limit().get(i).copied().unwrap_or(0.0));
        let limit = if bounded {
            format!(
                "<limit lower=\"{}\" upper=\"{}\" effort=\"{effort}\" velocity=\"{}\"/>",
                joint.lower,
                joint.upper,
                finite(joint.velocity_limit)
            )
        } else {
            format!(
                "<limit effort=\"{effort}\" velocity=\"{}\"/>",
                finite(joint.velocity_limit)
            )
        };
        let a = joint.axis;
        let _ = writeln!(out, "  <link name=\"{}\"/>", attr(&body.name));
        let _ = writeln!(
            out,
            "  <joint name=\"{}\" type=\"{}\"><parent link=\"{}\"/><child link=\"{}\"/>{}<axis xyz=\"{} {} {}\"/>{limit}</joint>",
            attr(&joint.name),
            if bounded { "revolute" } else { "continuous" },
            attr(parent),
            attr(&body.name),
            origin(&joint.origin),
            a.x,
            a.y,
            a.z
        );
    }
    if let (Some(p), Some(spec)) = (model.payload(), &scenario.file.payload) {
        let _ = writeln!(
            out,
            "  <link name=\"{}\">\n{}  </link>",
            attr(payload),
            shape(&spec.body)
        );
        let _ = writeln!(
            out,
            "  <joint name=\"{0}_grasp\" type=\"fixed\"><parent link=\"{1}\"/><child link=\"{0}\"/>{2}</joint>",
            attr(payload),
            attr(&chain.bodies()[p.body].name),
            origin(&p.pose)
        );
    }
    out.push_str("</robot>\n");
    out
}
