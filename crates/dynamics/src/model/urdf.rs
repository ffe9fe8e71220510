//! Building a [`Chain`] from a URDF between a root link and a tip link.
//!
//! URDF frames: a joint's `<origin xyz rpy>` is the pose of the joint frame in the parent
//! link's frame, `R = R_z(yaw) R_y(pitch) R_x(roll)`; the child link's frame is the joint frame
//! turned by the joint angle about `<axis>`. A link's `<inertial><origin>` is the pose of a
//! frame at its centre of mass whose axes the `<inertia>` tensor is expressed in.
//!
//! The chain is the path of joints from the root link to the tip link. Its revolute (and
//! continuous, with infinite position limits) joints become the chain's joints; every link
//! reached from the path by fixed joints only, including those below the tip, is merged into
//! the moving body that carries it (or into the root, if no moving joint lies between them).
//! Real robots' URDFs carry more than the arm: a gripper's moving fingers below the tip are
//! frozen (at zero or a given position) and merged into the tip, and moving branches off the
//! path are left out; both are reported as [`UrdfWarning`]s, which the caller shows.
//! Every link's `<collision>` elements are kept as its collision shapes ([`LinkShape`], in the
//! link's frame), with the body that carries it; mesh files are named, not read.
//! URDF joint damping, friction and effort limits are not part of the model. A zero or missing
//! URDF velocity limit means no limit.

use super::chain::{Body, Chain, Joint, MergedLink};
use super::collision::{LinkShape, Shape};
use crate::spatial::{Inertia, Transform};
use crate::Error;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use urdf_rs::JointType;

/// What building a chain from a URDF decided on its own, for the caller to show: a moving
/// joint frozen below the tip, or a moving branch left out of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfWarning {
    /// The joint concerned.
    pub joint: String,
    /// What was done, as a sentence that names the joint.
    pub message: String,
}

impl std::fmt::Display for UrdfWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl Chain {
    /// Builds the chain from URDF text, from link `root` to link `tip`, with every moving joint
    /// below the tip frozen at zero; see [`Chain::from_urdf_str_frozen`] for the rules and the
    /// warnings, which this drops.
    pub fn from_urdf_str(xml: &str, root: &str, tip: &str) -> Result<Chain, Error> {
        Self::from_urdf_str_frozen(xml, root, tip, &[]).map(|(chain, _)| chain)
    }

    /// Builds the chain from URDF text, from link `root` to link `tip`.
    ///
    /// The revolute joints on the path from root to tip become the chain's joints (continuous
    /// joints too, with infinite position limits; a zero or missing URDF velocity limit means
    /// none). Every link reached from the path through fixed joints only is merged into the
    /// moving body that carries it, or into the root when no moving joint lies between them
    /// ([`Chain::root_inertia`]). Below the tip, moving joints (a gripper's fingers) are frozen:
    /// at the position `frozen` gives for them (rad, or m for a prismatic joint), else at zero,
    /// and their links merged into the tip like fixed ones; each gives a warning. A moving joint
    /// that branches off the path above the tip is left out with the links it carries (it cannot
    /// move in this model and is not part of the arm), with a warning. URDF damping, friction
    /// and effort limits are not read.
    ///
    /// Errors: the URDF does not parse, a link or joint name is used twice, a link is unknown,
    /// the joints do not form a tree, `tip` is not below `root`, root and tip give no moving
    /// joint, a joint on the path is neither revolute, continuous nor fixed, an entry of
    /// `frozen` that names no moving joint below the tip or is not finite.
    pub fn from_urdf_str_frozen(
        xml: &str,
        root: &str,
        tip: &str,
        frozen: &[(String, f64)],
    ) -> Result<(Chain, Vec<UrdfWarning>), Error> {
        let robot = urdf_rs::read_from_string(xml).map_err(|e| Error::UrdfParse(e.to_string()))?;
        from_robot(&robot, root, tip, frozen)
    }
}

/// The pose of a URDF `<origin>`.
fn pose(p: &urdf_rs::Pose) -> Transform {
    Transform::from_xyz_rpy(Vector3::from(p.xyz.0), Vector3::from(p.rpy.0))
}

/// A URDF link's inertia in its own frame.
fn link_inertia(link: &urdf_rs::Link) -> Inertia {
    let i = &link.inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let x_link_com = pose(&link.inertial.origin);
    let r = x_link_com.rotation();
    Inertia::from_com(
        link.inertial.mass.value,
        *x_link_com.translation(),
        r * tensor * r.transpose(),
    )
}

/// A URDF `<collision>` element as a shape of link `link` (sizes checked by the chain).
fn link_shape(link: &str, c: &urdf_rs::Collision) -> LinkShape {
    use urdf_rs::Geometry as G;
    let shape = match &c.geometry {
        G::Sphere { radius } => Shape::Sphere { radius: *radius },
        G::Cylinder { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        G::Capsule { radius, length } => Shape::Capsule {
            radius: *radius,
            length: *length,
        },
        G::Box { size } => Shape::Box { size: size.0 },
        G::Mesh { filename, scale } => Shape::Mesh {
            file: filename.clone(),
            scale: scale.as_ref().map_or([1.0; 3], |s| s.0),
        },
    };
    LinkShape {
        link: link.to_string(),
        pose: pose(&c.origin),
        shape,
    }
}

fn from_robot(
    robot: &urdf_rs::Robot,
    root: &str,
    tip: &str,
    frozen: &[(String, f64)],
) -> Result<(Chain, Vec<UrdfWarning>), Error> {
    let mut link_index: HashMap<&str, usize> = HashMap::with_capacity(robot.links.len());
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(Error::DuplicateName {
                name: l.name.clone(),
                what: "URDF links",
            });
        }
    }
    let mut joint_names = std::collections::HashSet::with_capacity(robot.joints.len());
    for j in &robot.joints {
        if !joint_names.insert(j.name.as_str()) {
            return Err(Error::DuplicateName {
                name: j.name.clone(),
                what: "URDF joints",
            });
        }
    }
    for (name, value) in frozen {
        if !value.is_finite() {
            return Err(Error::InvalidValue {
                item: format!("frozen joint '{name}'"),
                quantity: "position".into(),
                value: *value,
                unit: "",
                expected: "a finite number",
            });
        }
    }
    let find = |name: &str| {
        link_index
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownLink {
                link: name.to_string(),
                available: robot.links.len(),
            })
    };
    let root_i = find(root)?;
    let tip_i = find(tip)?;
    if root_i == tip_i {
        return Err(Error::NoJoints {
            root: root.to_string(),
            tip: tip.to_string(),
            reason: "root and tip are the same link",
        });
    }

    // Parent joint and child joints of every link.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let p = find(&j.parent.link)?;
        let c = find(&j.child.link)?;
        if let Some(other) = parent_joint[c] {
            return Err(Error::NotATree {
                link: j.child.link.clone(),
                problem: format!(
                    "has two parent joints '{}' and '{}'",
                    robot.joints[other].name, j.name
                ),
            });
        }
        parent_joint[c] = Some(ji);
        child_joints[p].push(ji);
    }

    // The path from tip up to root; a loop or the top of the tree without meeting root means
    // they are not joined.
    let mut on_path = vec![false; robot.joints.len()];
    let mut link = tip_i;
    let mut steps = 0;
    while link != root_i {
        let ji = parent_joint[link].ok_or_else(|| Error::NotJoined {
            root: root.to_string(),
            tip: tip.to_string(),
        })?;
        on_path[ji] = true;
        link = find(&robot.joints[ji].parent.link)?;
        steps += 1;
        if steps > robot.joints.len() {
            return Err(Error::NotATree {
                link: robot.links[link].name.clone(),
                problem: "lies on a loop of joints".into(),
            });
        }
    }

    // Walk the subtree of root depth first, carrying each link's carrier (None = root), its
    // pose in the carrier's frame and whether it hangs below the tip.
    let mut root_inertia = Inertia::zero();
    let mut root_merged = Vec::new();
    let mut root_collision: Vec<LinkShape> = Vec::new();
    let mut collision: Vec<Vec<LinkShape>> = Vec::new();
    let mut bodies: Vec<Body> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();
    let mut warnings = Vec::new();
    let mut used_frozen = vec![false; frozen.len()];
    let mut stack: Vec<(usize, Option<usize>, Transform, bool)> =
        vec![(root_i, None, Transform::identity(), false)];
    let mut visited = vec![false; robot.links.len()];
    while let Some((li, carrier, x_carrier_link, below_tip)) = stack.pop() {
        let link = &robot.links[li];
        if std::mem::replace(&mut visited[li], true) {
            return Err(Error::NotATree {
                link: link.name.clone(),
                problem: "lies on a loop of joints".into(),
            });
        }
        let inertia = link_inertia(link).transform(&x_carrier_link);
        let is_carrier_frame = match carrier {
            None => li == root_i,
            Some(b) => bodies[b].name == link.name,
        };
        let merged = MergedLink {
            name: link.name.clone(),
            pose: x_carrier_link,
        };
        let shapes = link.collision.iter().map(|c| link_shape(&link.name, c));
        match carrier {
            None => root_collision.extend(shapes),
            Some(b) => collision[b].extend(shapes),
        }
        match carrier {
            None => {
                root_inertia += inertia;
                if !is_carrier_frame {
                    root_merged.push(merged);
                }
            }
            Some(b) => {
                bodies[b].inertia += inertia;
                if !is_carrier_frame {
                    bodies[b].merged.push(merged);
                }
            }
        }
        let children_below_tip = below_tip || li == tip_i;
        // Push children in reverse so that they are visited in URDF order.
        for &ji in child_joints[li].iter().rev() {
            let j = &robot.joints[ji];
            let child = find(&j.child.link)?;
            let x_carrier_joint = x_carrier_link * pose(&j.origin);
            let kind = format!("{:?}", j.joint_type).to_lowercase();
            match j.joint_type {
                JointType::Fixed => {
                    stack.push((child, carrier, x_carrier_joint, children_below_tip))
                }
                JointType::Revolute | JointType::Continuous if on_path[ji] => {
                    let continuous = j.joint_type == JointType::Continuous;
                    let v = j.limit.velocity;
                    joints.push(Joint {
                        name: j.name.clone(),
                        parent: carrier,
                        origin: x_carrier_joint,
                        axis: Vector3::from(j.axis.xyz.0),
                        lower: if continuous {
                            f64::NEG_INFINITY
                        } else {
                            j.limit.lower
                        },
                        upper: if continuous {
                            f64::INFINITY
                        } else {
                            j.limit.upper
                        },
                        velocity_limit: if v > 0.0 { v } else { f64::INFINITY },
                    });
                    bodies.push(Body {
                        name: j.child.link.clone(),
                        inertia: Inertia::zero(),
                        merged: Vec::new(),
                    });
                    collision.push(Vec::new());
                    stack.push((child, Some(bodies.len() - 1), Transform::identity(), false));
                }
                _ if on_path[ji] => {
                    return Err(Error::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind,
                    })
                }
                _ if children_below_tip => {
                    // A moving joint below the tip: frozen, its links merged into the tip.
                    let given = frozen.iter().position(|(name, _)| *name == j.name);
                    let value = given.map_or(0.0, |i| {
                        used_frozen[i] = true;
                        frozen[i].1
                    });
                    let axis = Vector3::from(j.axis.xyz.0);
                    let norm = axis.norm();
                    let motion = match j.joint_type {
                        JointType::Revolute | JointType::Continuous if norm > 0.0 => {
                            Transform::from_axis_angle(&(axis / norm), value)
                        }
                        JointType::Prismatic if norm > 0.0 => {
                            Transform::from_translation(axis / norm * value)
                        }
                        _ if value == 0.0 => Transform::identity(),
                        _ => {
                            return Err(Error::InvalidValue {
                                item: format!("frozen joint '{}' ({kind})", j.name),
                                quantity: "position".into(),
                                value,
                                unit: "",
                                expected: "0 (only revolute, continuous and prismatic joints \
                                           with an axis can be frozen elsewhere)",
                            })
                        }
                    };
                    let unit = if j.joint_type == JointType::Prismatic {
                        "m"
                    } else {
                        "rad"
                    };
                    warnings.push(UrdfWarning {
                        joint: j.name.clone(),
                        message: format!(
                            "{kind} joint '{}' below the tip '{tip}' is frozen at {value} {unit}{}, \
                             link '{}' merged into the tip",
                            j.name,
                            if given.is_some() { "" } else { " (default)" },
                            j.child.link
                        ),
                    });
                    stack.push((child, carrier, x_carrier_joint * motion, true));
                }
                _ => {
                    // A moving branch off the path: not part of the arm.
                    let mut carried = 0;
                    let mut below = vec![child];
                    while let Some(l) = below.pop() {
                        if std::mem::replace(&mut visited[l], true) {
                            return Err(Error::NotATree {
                                link: robot.links[l].name.clone(),
                                problem: "lies on a loop of joints".into(),
                            });
                        }
                        carried += 1;
                        for &cj in &child_joints[l] {
                            below.push(find(&robot.joints[cj].child.link)?);
                        }
                    }
                    warnings.push(UrdfWarning {
                        joint: j.name.clone(),
                        message: format!(
                            "{kind} joint '{}' branches off the path from '{root}' to '{tip}' \
                             at link '{}': it and the {carried} link(s) it carries are left out \
                             of the model",
                            j.name, link.name
                        ),
                    });
                }
            }
        }
    }
    if let Some(i) = used_frozen.iter().position(|used| !used) {
        return Err(Error::NotFrozen {
            joint: frozen[i].0.clone(),
            tip: tip.to_string(),
        });
    }
    if joints.is_empty() {
        return Err(Error::NoJoints {
            root: root.to_string(),
            tip: tip.to_string(),
            reason: "only fixed joints join them",
        });
    }
    let chain = Chain::with_root(root, root_inertia, root_merged, bodies, joints)?
        .with_collision(root_collision, collision)?;
    Ok((chain, warnings))
}
