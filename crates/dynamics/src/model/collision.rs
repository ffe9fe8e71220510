//! Collision shapes of the links, as a URDF's `<collision>` elements give them.
//!
//! Each shape belongs to one link and is placed in that link's frame (`pose`, the URDF
//! collision `<origin>`). The chain keeps every link's shapes with the moving body (or the
//! root) that carries the link; [`Chain::collision_in_body`] places them in the body frame.
//! This crate only describes the shapes: distances are computed by the `flextraj` crate's
//! geometry module, which also reads mesh files.
//!
//! In the project's model file a shape is a `[[body.collision]]` (or `[[root.collision]]`)
//! table:
//!
//! ```toml
//! [[body.collision]]
//! link = "left_upper_elbow_visual"          # the body's own link or one merged into it
//! pose = { xyz = [0.0, 0.0, 0.1365] }      # in the link's frame (rpy or rotation optional)
//! shape = { cylinder = { radius = 0.06, length = 0.273 } }
//! ```
//!
//! Shapes: `sphere = { radius }`, `cylinder = { radius, length }` (axis z, centred),
//! `capsule = { radius, length }` (axis z, `length` between the centres of its end caps),
//! `box = { size = [x, y, z] }` (centred), `mesh = { file, scale = [sx, sy, sz] }` (a file as
//! the URDF names it; STL or OBJ).

use super::Chain;
use crate::spatial::Transform;
use crate::Error;

/// A collision shape in its own frame. Metres.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    /// A ball centred at the origin.
    Sphere {
        /// m.
        radius: f64,
    },
    /// A solid cylinder along z, centred at the origin.
    Cylinder {
        /// m.
        radius: f64,
        /// Full length along z, m.
        length: f64,
    },
    /// A capsule along z, centred: the segment from z = −length/2 to length/2, swollen by
    /// `radius`.
    Capsule {
        /// m.
        radius: f64,
        /// Distance between the centres of the end caps, m.
        length: f64,
    },
    /// A box centred at the origin.
    Box {
        /// Edge lengths along x, y, z, m.
        size: [f64; 3],
    },
    /// A triangle mesh read from a file (STL or OBJ), its vertices scaled per axis.
    Mesh {
        /// The file, as written (a URDF's `filename`); relative names are resolved by the
        /// reader against the file that named it.
        file: String,
        /// Scale factors along x, y, z (default 1).
        #[serde(default = "unit_scale")]
        scale: [f64; 3],
    },
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

impl Shape {
    /// The shape's kind, as written in files ("sphere", "cylinder", …).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Capsule { .. } => "capsule",
            Shape::Box { .. } => "box",
            Shape::Mesh { .. } => "mesh",
        }
    }

    /// Checks every size: finite and > 0 (a capsule's length may be 0); `item` names the
    /// shape in the error.
    pub fn validate(&self, item: &str) -> Result<(), Error> {
        let check = |quantity: &str, value: f64, zero_ok: bool| {
            if value.is_finite() && (value > 0.0 || (zero_ok && value == 0.0)) {
                Ok(())
            } else {
                Err(Error::InvalidValue {
                    item: format!("{item} ({})", self.kind()),
                    quantity: quantity.to_string(),
                    value,
                    unit: " m",
                    expected: if zero_ok {
                        "a finite number ≥ 0"
                    } else {
                        "a finite number > 0"
                    },
                })
            }
        };
        match self {
            Shape::Sphere { radius } => check("radius", *radius, false),
            Shape::Cylinder { radius, length } => {
                check("radius", *radius, false)?;
                check("length", *length, false)
            }
            Shape::Capsule { radius, length } => {
                check("radius", *radius, false)?;
                check("length", *length, true)
            }
            Shape::Box { size } => {
                for (axis, v) in ["x", "y", "z"].iter().zip(size) {
                    check(&format!("size {axis}"), *v, false)?;
                }
                Ok(())
            }
            Shape::Mesh { file, scale } => {
                if file.trim().is_empty() {
                    return Err(Error::InvalidValue {
                        item: format!("{item} (mesh)"),
                        quantity: "file name length".into(),
                        value: 0.0,
                        unit: "",
                        expected: "a file name",
                    });
                }
                for (axis, v) in ["x", "y", "z"].iter().zip(scale) {
                    if !(v.is_finite() && *v != 0.0) {
                        return Err(Error::InvalidValue {
                            item: format!("{item} (mesh '{file}')"),
                            quantity: format!("scale {axis}"),
                            value: *v,
                            unit: "",
                            expected: "a finite non-zero number",
                        });
                    }
                }
                Ok(())
            }
        }
    }
}

/// One collision shape of a link, placed in the link's frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkShape {
    /// The link it belongs to.
    pub link: String,
    /// Pose of the shape's frame in the link's frame.
    #[serde(default)]
    pub pose: Transform,
    /// The shape.
    pub shape: Shape,
}

impl Chain {
    /// The chain with collision shapes: `root` for the root link and the links fixed to it,
    /// `bodies[i]` for body `i` and the links merged into it.
    ///
    /// Errors: not one list per body, a shape whose link is not the body's (or the root's)
    /// own or merged link, a size that is not finite and positive.
    pub fn with_collision(
        mut self,
        root: Vec<LinkShape>,
        bodies: Vec<Vec<LinkShape>>,
    ) -> Result<Chain, Error> {
        if bodies.len() != self.bodies.len() {
            return Err(Error::Length {
                what: "collision shape lists (one per body)".into(),
                len: bodies.len(),
                expected: self.bodies.len(),
            });
        }
        for (k, s) in root.iter().enumerate() {
            let item = format!("collision shape {k} of link '{}'", s.link);
            s.shape.validate(&item)?;
            if self.root_link_pose(&s.link).is_none() {
                return Err(Error::LinkNotInChain {
                    link: format!("{} (named by root collision shape {k})", s.link),
                    root: self.root.clone(),
                });
            }
        }
        for (i, list) in bodies.iter().enumerate() {
            for (k, s) in list.iter().enumerate() {
                let item = format!("collision shape {k} of link '{}'", s.link);
                s.shape.validate(&item)?;
                match self.link_pose(&s.link) {
                    Some((b, _)) if b == i => {}
                    _ => {
                        return Err(Error::LinkNotInChain {
                            link: format!(
                                "{} (named by a collision shape of body '{}', which neither \
                                 is nor carries it)",
                                s.link, self.bodies[i].name
                            ),
                            root: self.root.clone(),
                        })
                    }
                }
            }
        }
        self.root_collision = root;
        self.collision = bodies;
        Ok(self)
    }

    /// Collision shapes of body `i`'s links, each pose in that link's frame.
    pub fn collision(&self, i: usize) -> &[LinkShape] {
        self.collision.get(i).map_or(&[], |v| v.as_slice())
    }

    /// Collision shapes of the root link and the links fixed to it, in their links' frames.
    pub fn root_collision(&self) -> &[LinkShape] {
        &self.root_collision
    }

    /// Body `i`'s collision shapes with their poses in the body frame.
    pub fn collision_in_body(&self, i: usize) -> Vec<(Transform, &Shape)> {
        self.collision(i)
            .iter()
            .map(|s| {
                let x = self
                    .link_pose(&s.link)
                    .map_or(Transform::identity(), |(_, x)| x);
                (x * s.pose, &s.shape)
            })
            .collect()
    }

    /// The root's collision shapes with their poses in the root frame A.
    pub fn root_collision_in_root(&self) -> Vec<(Transform, &Shape)> {
        self.root_collision
            .iter()
            .map(|s| {
                let x = self.root_link_pose(&s.link).unwrap_or_default();
                (x * s.pose, &s.shape)
            })
            .collect()
    }

    /// Whether any link of the chain has a collision shape.
    pub fn has_collision(&self) -> bool {
        !self.root_collision.is_empty() || self.collision.iter().any(|v| !v.is_empty())
    }
}
