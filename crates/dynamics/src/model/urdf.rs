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
//! URDF joint damping, friction and effort limits are not part of the model. A zero or missing
//! URDF velocity limit means no limit.

use super::chain::{Body, Chain, Joint, MergedLink};
use crate::spatial::{Inertia, Transform};
use crate::Error;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use urdf_rs::JointType;

impl Chain {
    /// Builds the chain from URDF text, from link `root` to link `tip`.
    ///
    /// The revolute joints on the path from root to tip become the chain's joints (continuous
    /// joints too, with infinite position limits; a zero or missing URDF velocity limit means
    /// none). Every link reached from the path through fixed joints only, including those below
    /// the tip, is merged into the moving body that carries it, or into the root when no moving
    /// joint lies between them ([`Chain::root_inertia`]). URDF damping, friction and effort
    /// limits are not read.
    ///
    /// Errors: the URDF does not parse, a link is unknown, the joints do not form a tree, `tip`
    /// is not below `root`, a joint on the path is neither revolute, continuous nor fixed, or a
    /// moving joint branches off the path.
    pub fn from_urdf_str(xml: &str, root: &str, tip: &str) -> Result<Chain, Error> {
        let robot = urdf_rs::read_from_string(xml).map_err(|e| Error::UrdfParse(e.to_string()))?;
        from_robot(&robot, root, tip)
    }

    /// Like [`Chain::from_urdf_str`], reading the URDF from the file at `path`.
    pub fn from_urdf_file(
        path: impl AsRef<std::path::Path>,
        root: &str,
        tip: &str,
    ) -> Result<Chain, Error> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&xml, root, tip)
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

fn from_robot(robot: &urdf_rs::Robot, root: &str, tip: &str) -> Result<Chain, Error> {
    let link_index: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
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

    // Walk the subtree of root depth first, carrying each link's carrier (None = root) and
    // pose in the carrier's frame.
    let mut root_inertia = Inertia::zero();
    let mut root_merged = Vec::new();
    let mut bodies: Vec<Body> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();
    let mut stack: Vec<(usize, Option<usize>, Transform)> =
        vec![(root_i, None, Transform::identity())];
    let mut visited = vec![false; robot.links.len()];
    while let Some((li, carrier, x_carrier_link)) = stack.pop() {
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
        // Push children in reverse so that they are visited in URDF order.
        for &ji in child_joints[li].iter().rev() {
            let j = &robot.joints[ji];
            let child = find(&j.child.link)?;
            let x_carrier_joint = x_carrier_link * pose(&j.origin);
            match j.joint_type {
                JointType::Fixed => stack.push((child, carrier, x_carrier_joint)),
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
                    stack.push((child, Some(bodies.len() - 1), Transform::identity()));
                }
                JointType::Revolute | JointType::Continuous => {
                    return Err(Error::BranchOffPath {
                        joint: j.name.clone(),
                        link: j.child.link.clone(),
                        root: root.to_string(),
                        tip: tip.to_string(),
                    })
                }
                ref other => {
                    return Err(Error::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    })
                }
            }
        }
    }
    Chain::with_root(root, root_inertia, root_merged, bodies, joints)
}
