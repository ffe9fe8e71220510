//! The kinematic tree of an arm: bodies carried by revolute joints.
//!
//! # Frames and numbering
//!
//! Body `i` is carried by joint `i`; bodies are numbered so that a parent comes before its
//! children (`parent(i) < i`), root to tip for a chain. The frame of body `i` is the frame of
//! joint `i`'s child link; at joint angle `q_i` its pose in the parent body's frame (or in the
//! root link's frame `A` when the joint has no parent body) is
//!
//! ```text
//! x_parent_i(q_i) = origin_i · Rot(axis_i, q_i)
//! ```
//!
//! with `origin_i` the joint frame at `q_i = 0` and `axis_i` the unit joint axis in that
//! frame; a positive `q_i` turns the child about `axis_i` by the right-hand rule. The motion
//! subspace of joint i in body i's frame is `S_i = [axis_i; 0]`.
//!
//! Links hung on a moving link by fixed joints are merged into that link's body (their
//! inertias transformed into the body frame and summed) and remembered with their pose in it
//! ([`Chain::link_pose`]). The root link and the links fixed to it do not move with any joint:
//! they belong to the base and are recorded apart ([`Chain::root_inertia`]).

use crate::spatial::{Inertia, Transform};
use crate::Error;
use nalgebra::Vector3;
use std::collections::HashSet;

/// A moving body of the arm.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name of the link whose frame is the body frame.
    pub name: String,
    /// Spatial inertia of the body and everything merged into it, in the body frame, about its
    /// origin.
    pub inertia: Inertia,
    /// Links rigidly fixed to this body and merged into it, with their poses in the body frame.
    pub merged: Vec<MergedLink>,
}

/// A link merged into a body (or into the root), with its pose there.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MergedLink {
    /// The link's name.
    pub name: String,
    /// Pose of the link frame in the carrying body's frame (or in the root frame).
    pub pose: Transform,
}

/// A revolute joint. Angles in rad, speeds in rad/s, on the link side of any gear.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name.
    pub name: String,
    /// Index of the parent body; `None` when the joint hangs on the root link.
    pub parent: Option<usize>,
    /// Pose of the joint frame at `q = 0` in the parent body's frame (or the root frame).
    pub origin: Transform,
    /// Unit rotation axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Lower position limit, rad (may be −∞).
    pub lower: f64,
    /// Upper position limit, rad (may be +∞).
    pub upper: f64,
    /// Speed limit |q̇| ≤ `velocity_limit`, rad/s (may be +∞).
    pub velocity_limit: f64,
}

/// The arm: a tree of bodies carried by revolute joints, hung on a root link.
///
/// Immutable once built; built from a URDF ([`Chain::from_urdf_str`]), read from the project's
/// TOML model file (serde), or assembled from bodies and joints ([`Chain::new`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "file::ChainFile", into = "file::ChainFile")]
pub struct Chain {
    pub(super) root: String,
    root_inertia: Inertia,
    root_merged: Vec<MergedLink>,
    pub(super) bodies: Vec<Body>,
    joints: Vec<Joint>,
    pub(super) root_collision: Vec<super::LinkShape>,
    pub(super) collision: Vec<Vec<super::LinkShape>>,
}

impl Chain {
    /// A chain with root link `root` (with no inertia of its own and nothing merged into it)
    /// and the given bodies and joints (joint `i` carries body `i`).
    ///
    /// Checks: as many joints as bodies, each parent index below its child's, unique names,
    /// finite non-zero axes (normalised here), limits with `lower ≤ upper` and a positive
    /// speed limit.
    pub fn new(root: &str, bodies: Vec<Body>, joints: Vec<Joint>) -> Result<Chain, Error> {
        Self::with_root(root, Inertia::zero(), Vec::new(), bodies, joints)
    }

    /// Like [`Chain::new`], with the inertia of the root link and the links fixed to it
    /// (`root_inertia`, in the root frame) and those links' poses in the root frame.
    pub fn with_root(
        root: &str,
        root_inertia: Inertia,
        root_merged: Vec<MergedLink>,
        bodies: Vec<Body>,
        mut joints: Vec<Joint>,
    ) -> Result<Chain, Error> {
        if joints.len() != bodies.len() {
            return Err(Error::Length {
                what: "joints".into(),
                len: joints.len(),
                expected: bodies.len(),
            });
        }
        let mut links = HashSet::new();
        let mut insert_link = |name: &str| {
            if links.insert(name.to_string()) {
                Ok(())
            } else {
                Err(Error::DuplicateName {
                    name: name.to_string(),
                    what: "links",
                })
            }
        };
        insert_link(root)?;
        for m in &root_merged {
            insert_link(&m.name)?;
        }
        for b in &bodies {
            insert_link(&b.name)?;
            for m in &b.merged {
                insert_link(&m.name)?;
            }
        }
        let mut joint_names = HashSet::new();
        for (i, j) in joints.iter_mut().enumerate() {
            let item = format!("joint '{}'", j.name);
            if !joint_names.insert(j.name.clone()) {
                return Err(Error::DuplicateName {
                    name: j.name.clone(),
                    what: "joints",
                });
            }
            if let Some(p) = j.parent {
                if p >= i {
                    return Err(Error::Index {
                        item: format!("{item} (carrying body {i}) parent"),
                        index: p,
                        expected: format!("< {i} (parents come before their children)"),
                    });
                }
            }
            Transform::from_matrix(*j.origin.rotation(), *j.origin.translation(), &item)?;
            let norm = j.axis.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(Error::InvalidValue {
                    item,
                    quantity: "axis length".into(),
                    value: norm,
                    unit: "",
                    expected: "finite and > 0",
                });
            }
            j.axis /= norm;
            if j.lower.is_nan() || j.upper.is_nan() || j.lower > j.upper {
                return Err(Error::InvalidValue {
                    item,
                    quantity: format!("upper limit (lower limit {} rad)", j.lower),
                    value: j.upper,
                    unit: " rad",
                    expected: "≥ the lower limit",
                });
            }
            if j.velocity_limit.is_nan() || j.velocity_limit <= 0.0 {
                return Err(Error::InvalidValue {
                    item,
                    quantity: "velocity limit".into(),
                    value: j.velocity_limit,
                    unit: " rad/s",
                    expected: "> 0",
                });
            }
        }
        let n = bodies.len();
        Ok(Chain {
            root: root.to_string(),
            root_inertia,
            root_merged,
            bodies,
            joints,
            root_collision: Vec::new(),
            collision: vec![Vec::new(); n],
        })
    }

    /// Number of joints (= bodies), n.
    #[inline]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The bodies, root to tip (parents first).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The joints; joint `i` carries body `i`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Name of the root link (frame A).
    pub fn root_link(&self) -> &str {
        &self.root
    }

    /// Inertia of the root link and of every link fixed to it, in the root frame A. These
    /// belong to the base, not to the arm; no algorithm of this crate counts them unless they
    /// are added to the [`Base`](crate::model::Base).
    pub fn root_inertia(&self) -> &Inertia {
        &self.root_inertia
    }

    /// Links fixed to the root link (not counting the root link itself), with their poses in
    /// the root frame.
    pub fn root_merged(&self) -> &[MergedLink] {
        &self.root_merged
    }

    /// Index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of the body named `name` (its own link, not a merged one).
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The body that carries link `name` (its own link or one merged into it) and the link's
    /// pose in that body's frame; `None` if no moving body carries it (see
    /// [`root_link_pose`](Self::root_link_pose) for the links of the root).
    pub fn link_pose(&self, name: &str) -> Option<(usize, Transform)> {
        self.bodies.iter().enumerate().find_map(|(i, b)| {
            if b.name == name {
                Some((i, Transform::identity()))
            } else {
                b.merged
                    .iter()
                    .find(|m| m.name == name)
                    .map(|m| (i, m.pose))
            }
        })
    }

    /// The pose in the root frame of link `name` if it is the root link or fixed to it.
    pub fn root_link_pose(&self, name: &str) -> Option<Transform> {
        if name == self.root {
            Some(Transform::identity())
        } else {
            self.root_merged
                .iter()
                .find(|m| m.name == name)
                .map(|m| m.pose)
        }
    }
}

/// The project's model-file form of a [`Chain`]: parents by name, one table per body.
mod file {
    use super::*;
    use crate::model::LinkShape;

    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(super) struct ChainFile {
        root: RootFile,
        #[serde(default, rename = "body")]
        bodies: Vec<BodyFile>,
    }

    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct RootFile {
        link: String,
        inertia: Inertia,
        #[serde(default)]
        merged: Vec<MergedLink>,
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        collision: Vec<LinkShape>,
    }

    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct BodyFile {
        name: String,
        joint: JointFile,
        inertia: Inertia,
        #[serde(default)]
        merged: Vec<MergedLink>,
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        collision: Vec<LinkShape>,
    }

    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct JointFile {
        name: String,
        /// Name of the parent body; absent when the joint hangs on the root link.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        parent: Option<String>,
        origin: Transform,
        axis: [f64; 3],
        lower: f64,
        upper: f64,
        velocity_limit: f64,
    }

    impl TryFrom<ChainFile> for Chain {
        type Error = String;
        fn try_from(f: ChainFile) -> Result<Self, String> {
            let mut bodies: Vec<Body> = Vec::with_capacity(f.bodies.len());
            let mut joints = Vec::with_capacity(f.bodies.len());
            let mut collision = Vec::with_capacity(f.bodies.len());
            for b in f.bodies {
                collision.push(b.collision);
                let parent = match b.joint.parent {
                    None => None,
                    Some(p) => Some(bodies.iter().position(|x| x.name == p).ok_or_else(|| {
                        format!(
                            "joint '{}': parent body '{p}' is not defined before it",
                            b.joint.name
                        )
                    })?),
                };
                joints.push(Joint {
                    name: b.joint.name,
                    parent,
                    origin: b.joint.origin,
                    axis: Vector3::from(b.joint.axis),
                    lower: b.joint.lower,
                    upper: b.joint.upper,
                    velocity_limit: b.joint.velocity_limit,
                });
                bodies.push(Body {
                    name: b.name,
                    inertia: b.inertia,
                    merged: b.merged,
                });
            }
            Chain::with_root(&f.root.link, f.root.inertia, f.root.merged, bodies, joints)
                .and_then(|c| c.with_collision(f.root.collision, collision))
                .map_err(|e| e.to_string())
        }
    }

    impl From<Chain> for ChainFile {
        fn from(c: Chain) -> Self {
            let names: Vec<String> = c.bodies.iter().map(|b| b.name.clone()).collect();
            ChainFile {
                root: RootFile {
                    link: c.root,
                    inertia: c.root_inertia,
                    merged: c.root_merged,
                    collision: c.root_collision,
                },
                bodies: c
                    .bodies
                    .into_iter()
                    .zip(c.joints)
                    .zip(c.collision)
                    .map(|((b, j), collision)| BodyFile {
                        name: b.name,
                        joint: JointFile {
                            name: j.name,
                            parent: j.parent.map(|p| names[p].clone()),
                            origin: j.origin,
                            axis: [j.axis.x, j.axis.y, j.axis.z],
                            lower: j.lower,
                            upper: j.upper,
                            velocity_limit: j.velocity_limit,
                        },
                        inertia: b.inertia,
                        merged: b.merged,
                        collision,
                    })
                    .collect(),
            }
        }
    }
}

impl Chain {
    /// Reads a chain from the project's TOML model file text (the form [`Chain::to_toml`]
    /// writes: a `[root]` table and one `[[body]]` table per body, root to tip).
    pub fn from_toml_str(text: &str) -> Result<Chain, Error> {
        toml::from_str(text).map_err(|e| Error::ModelFile(e.to_string()))
    }

    /// The chain as the project's TOML model file text.
    pub fn to_toml(&self) -> Result<String, Error> {
        toml::to_string(self).map_err(|e| Error::ModelFile(e.to_string()))
    }
}
