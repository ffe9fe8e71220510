//! Where the bodies are: the collision model of a scenario, distances between its bodies and
//! the clearance of a motion.
//!
//! # Bodies
//!
//! A [`Geometry`] holds named [`Body`]s, each attached to a [`Frame`] and made of one or more
//! [`Part`]s (a [`Shape`] placed in that frame):
//!
//! - `base`: the base body of the scenario (`[base] body`, a cylinder or a box), frame B;
//! - one body per moving link of the arm, named as the link (its own `<collision>` shapes and
//!   those of the links merged into it), frame of that link's body;
//! - the root link, when it has shapes: a part of the base (frame B, at the mount);
//! - `payload`: the grasped payload (`[payload] body`), its COM frame;
//! - the keep-out volumes of the scenario (`[geometry] keep_out`), frame B.
//!
//! [`Geometry::body_poses`] gives every body's frame in the world at a configuration (q and
//! the pose of B); a part's world pose is the body's pose times [`Part::pose`].
//!
//! # Distances
//!
//! Distances between convex shapes are parry3d-f64's (GJK/EPA on support maps, exact special
//! cases for balls): a maintained crate used by the Rapier physics engine, with f64 throughout
//! and the five shapes a URDF names (a mesh becomes a triangle mesh). Its GJK stops when the
//! bound on the distance is within about 5e-8 of it, relative; [`distance`] polishes each
//! distance that counts (the pair's closest one) with one refinement step of its own on the
//! witness directions (see there), which brings cylinder–cylinder distances to 1e-12 m of the
//! closed forms in the tests. Measured: see the module doc of [`distance`].
//!
//! # Which pairs are checked
//!
//! Every pair of bodies is checked except, by default:
//!
//! - two bodies joined by a joint (a link and its parent link; the first link and the base,
//!   since the root link is fixed to the base): they touch at the joint by construction;
//! - bodies fused by fixed joints are one body already (merged links; the root link is part of
//!   the base); the payload and the link that grasps it are fused by the grasp;
//! - two links of the arm whose shapes overlap at the zero configuration (every joint at 0):
//!   they overlap by design, as the cylinders a URDF draws around a joint often do (Baxter's
//!   do for links two joints apart); MoveIt's setup assistant disables such pairs the same way;
//! - two keep-out volumes, and a keep-out and the base (both fixed in B).
//!
//! The scenario changes this in `[geometry]` (see [`spec`]): a pair excluded, a pair's check
//! switched off or on, a pair's own clearance, or the check switched off altogether.
//!
//! All distances are taken in the base frame B: self-collision between arm, base and payload
//! depends on relative geometry only, and keep-outs are fixed in B, so the check is the same
//! for fixed, controlled and free bases (on a free base, B moves and everything with it).

mod build;
pub mod clearance;
pub mod distance;
pub mod spec;

pub(crate) use build::check_mesh;
pub use build::{GeometryError, MeshReader};
pub use clearance::{Clearance, PairClearance};
pub use distance::Closest;
pub use flextraj_dynamics::model::Shape;

use flextraj_dynamics::Transform;
use serde::{Deserialize, Serialize};

/// The frame a body is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Frame {
    /// The base frame B (origin at the base COM).
    Base,
    /// The frame of the arm's moving body `i` (joint `i`'s child link), root to tip.
    Link(usize),
    /// The payload's COM frame.
    Payload,
}

/// What a body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// The base body (with the root link's shapes).
    Base,
    /// A moving link of the arm.
    Link,
    /// The grasped payload.
    Payload,
    /// A keep-out volume fixed in B.
    KeepOut,
}

/// A triangle mesh read from a file, in its part's frame (scale applied). Metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, indices into `vertices`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// One shape of a body, placed in the body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The shape, in its own frame (a cylinder's axis is its z).
    pub shape: Shape,
    /// Pose of the shape's frame in the body's frame.
    pub pose: Transform,
    /// The link it came from (a merged link for the arm's bodies), if any.
    pub link: Option<String>,
    /// The triangles of a mesh shape, read from its file (`None` for other shapes).
    pub mesh: Option<std::sync::Arc<Mesh>>,
}

/// A named rigid body with its shapes.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Its name: `base`, `payload`, the link's name, or the keep-out's name.
    pub name: String,
    /// What it is.
    pub kind: BodyKind,
    /// The frame it moves with.
    pub frame: Frame,
    /// Its shapes (empty: a body without geometry, never checked).
    pub parts: Vec<Part>,
}

/// A pair of bodies (indices into [`Geometry::bodies`], `a < b`) and what is asked of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    /// First body.
    pub a: usize,
    /// Second body.
    pub b: usize,
    /// The distance the pair must keep, m (0: may not touch).
    pub clearance: f64,
    /// Whether coming closer than `clearance` is an error (false: measured and reported only).
    pub check: bool,
}

/// The joints and frames that place the bodies: a copy of the model's kinematics.
#[derive(Clone, Debug, PartialEq)]
struct Kinematics {
    /// Joint origins (at q = 0, in the parent body's frame or the root frame A).
    origin: Vec<Transform>,
    /// Unit joint axes.
    axis: Vec<nalgebra::Vector3<f64>>,
    /// Parent body of each body (`None`: hangs on the root).
    parent: Vec<Option<usize>>,
    /// Pose of the root frame A in B.
    root_pose: Transform,
    /// The payload's carrying body and its COM frame's pose in that body's frame.
    payload: Option<(usize, Transform)>,
}

impl Kinematics {
    fn new(model: &flextraj_dynamics::Model) -> Self {
        let joints = model.chain().joints();
        Kinematics {
            origin: joints.iter().map(|j| j.origin).collect(),
            axis: joints.iter().map(|j| j.axis).collect(),
            parent: joints.iter().map(|j| j.parent).collect(),
            root_pose: model.base().root_pose,
            payload: model.payload().map(|p| (p.body, p.pose)),
        }
    }

    fn dof(&self) -> usize {
        self.origin.len()
    }

    /// Poses in B of every link body (`links`) and of the payload frame.
    fn link_poses(&self, q: &[f64], links: &mut [Transform]) -> Option<Transform> {
        for i in 0..self.dof() {
            let x = self.origin[i].then_rotate(&self.axis[i], q[i]);
            links[i] = match self.parent[i] {
                Some(p) => links[p] * x,
                None => self.root_pose * x,
            };
        }
        self.payload.map(|(b, x)| links[b] * x)
    }
}

/// A scenario's collision model: the bodies, the pairs checked and their clearances.
///
/// Built with the scenario ([`crate::scenario::Scenario::geometry`]); see the module docs.
#[derive(Clone, Debug)]
pub struct Geometry {
    bodies: Vec<Body>,
    pairs: Vec<Pair>,
    kin: Kinematics,
    check: bool,
    clearance: f64,
    tolerance: f64,
    compiled: distance::Compiled,
    reach: clearance::Reach,
}

/// Reusable buffers of [`Geometry::body_poses_into`] and the distance queries.
#[derive(Clone, Debug)]
pub struct PoseWorkspace {
    links: Vec<Transform>,
}

impl Geometry {
    /// The bodies, in this order: base, links root to tip, payload, keep-outs.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The index of the body named `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The pairs checked (each with its clearance), in body order.
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// Whether the check is on (`[geometry] check`, default true; a scenario without any
    /// geometry has no pair).
    pub fn check(&self) -> bool {
        self.check
    }

    /// The default clearance of a pair, m (`[geometry] clearance`).
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// The continuous check's tolerance, m (`[geometry] tolerance`).
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Number of joints the configuration has.
    pub fn dof(&self) -> usize {
        self.kin.dof()
    }

    /// A workspace for this geometry.
    pub fn workspace(&self) -> PoseWorkspace {
        PoseWorkspace {
            links: vec![Transform::identity(); self.kin.dof()],
        }
    }

    /// The pose of every body's frame (in [`Geometry::bodies`] order) in the world, for joint
    /// angles `q` (rad, one per joint) and the pose `base` of B in the world, written to
    /// `out` (resized). No allocation once `out` has its size.
    ///
    /// Errors: `q` without one entry per joint, or with a non-finite entry.
    pub fn body_poses_into(
        &self,
        q: &[f64],
        base: &Transform,
        ws: &mut PoseWorkspace,
        out: &mut Vec<Transform>,
    ) -> Result<(), GeometryError> {
        self.check_q(q)?;
        let payload = self.kin.link_poses(q, &mut ws.links);
        out.resize(self.bodies.len(), Transform::identity());
        for (x, body) in out.iter_mut().zip(&self.bodies) {
            let in_b = match body.frame {
                Frame::Base => Transform::identity(),
                Frame::Link(i) => ws.links[i],
                Frame::Payload => payload.unwrap_or(Transform::identity()),
            };
            *x = *base * in_b;
        }
        Ok(())
    }

    /// [`Geometry::body_poses_into`] with fresh buffers.
    pub fn body_poses(&self, q: &[f64], base: &Transform) -> Result<Vec<Transform>, GeometryError> {
        let mut ws = self.workspace();
        let mut out = Vec::with_capacity(self.bodies.len());
        self.body_poses_into(q, base, &mut ws, &mut out)?;
        Ok(out)
    }

    fn check_q(&self, q: &[f64]) -> Result<(), GeometryError> {
        if q.len() != self.kin.dof() {
            return Err(GeometryError::Invalid {
                item: "q".into(),
                message: format!(
                    "{} values, expected {} (one per joint)",
                    q.len(),
                    self.dof()
                ),
            });
        }
        if let Some(i) = q.iter().position(|x| !x.is_finite()) {
            return Err(GeometryError::Invalid {
                item: format!("q[{i}]"),
                message: format!("value {}, expected a finite angle", q[i]),
            });
        }
        Ok(())
    }
}
