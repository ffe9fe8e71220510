//! Building a [`Geometry`] from a model, the base's and payload's shapes and `[geometry]`.

use super::spec::GeometrySpec;
use super::{Body, BodyKind, Frame, Geometry, Kinematics, Mesh, Pair, Part, Shape};
use flextraj_dynamics::{Model, Transform};
use std::sync::Arc;

/// Errors of the collision model: bad input, and a motion that collides.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A value or name out of its range.
    #[error("{item}: {message}")]
    Invalid {
        /// The item (`geometry.keep_out[1].shape`, `body 'payload' shape 0`, …).
        item: String,
        /// The value and what was expected.
        message: String,
    },
    /// A mesh file that could not be read or is not a mesh.
    #[error("mesh '{file}' of link '{link}': {message}")]
    Mesh {
        /// The link whose collision shape names it.
        link: String,
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// Two bodies come closer than their clearance along a motion.
    #[error(
        "bodies '{a}' and '{b}' {} at λ = {lambda:.6} (t = {t:.6} s){}",
        if *distance < 0.0 { format!("collide: penetration depth {:.6} m", -distance) }
        else { format!("come within {distance:.6} m of each other") },
        if *clearance > 0.0 { format!(", less than their clearance of {clearance} m") } else { String::new() }
    )]
    Collision {
        /// First body.
        a: String,
        /// Second body.
        b: String,
        /// Signed distance, m (negative: minus the penetration depth).
        distance: f64,
        /// The pair's clearance, m.
        clearance: f64,
        /// Where along the path.
        lambda: f64,
        /// When, s.
        t: f64,
    },
}

fn invalid(item: impl Into<String>, message: impl Into<String>) -> GeometryError {
    GeometryError::Invalid {
        item: item.into(),
        message: message.into(),
    }
}

/// Reads a mesh file named by a link's shape (the name as written, the scale), or says why not.
pub type MeshReader<'a> = dyn FnMut(&str, [f64; 3]) -> Result<Mesh, String> + 'a;

/// The group names a pair entry may use besides body names.
const GROUPS: [&str; 2] = ["arm", "keep_out"];

impl Geometry {
    /// Builds the collision model of `model`: `base` and `payload` are the shapes of the base
    /// body (in B, at its COM) and of the payload (in its COM frame), when they have one;
    /// `read_mesh` reads a mesh file named by a link's shape (file name as written, scale).
    ///
    /// Errors name the item: a keep-out or pair entry out of range, a name that is no body or
    /// group, a body without geometry named in a pair, a mesh that cannot be read.
    pub fn build(
        model: &Model,
        base: Option<Shape>,
        payload: Option<Shape>,
        spec: &GeometrySpec,
        read_mesh: &mut MeshReader<'_>,
    ) -> Result<Geometry, GeometryError> {
        let chain = model.chain();
        let mut bodies = Vec::new();

        // The base, with the root link's shapes at the mount.
        let mut base_parts = Vec::new();
        if let Some(shape) = base {
            shape
                .validate("base.body")
                .map_err(|e| invalid("base.body", e.to_string()))?;
            base_parts.push(Part {
                shape,
                pose: Transform::identity(),
                link: None,
                mesh: None,
            });
        }
        let root_pose = model.base().root_pose;
        for (s, (x, _)) in chain
            .root_collision()
            .iter()
            .zip(chain.root_collision_in_root())
        {
            base_parts.push(part_of(&s.link, root_pose * x, &s.shape, read_mesh)?);
        }
        bodies.push(Body {
            name: "base".into(),
            kind: BodyKind::Base,
            frame: Frame::Base,
            parts: base_parts,
        });

        // The links.
        for (i, b) in chain.bodies().iter().enumerate() {
            let mut parts = Vec::new();
            for (s, (x, _)) in chain.collision(i).iter().zip(chain.collision_in_body(i)) {
                parts.push(part_of(&s.link, x, &s.shape, read_mesh)?);
            }
            bodies.push(Body {
                name: b.name.clone(),
                kind: BodyKind::Link,
                frame: Frame::Link(i),
                parts,
            });
        }

        // The payload.
        if model.payload().is_some() {
            let mut parts = Vec::new();
            if let Some(shape) = payload {
                shape
                    .validate("payload.body")
                    .map_err(|e| invalid("payload.body", e.to_string()))?;
                parts.push(Part {
                    shape,
                    pose: Transform::identity(),
                    link: None,
                    mesh: None,
                });
            }
            bodies.push(Body {
                name: "payload".into(),
                kind: BodyKind::Payload,
                frame: Frame::Payload,
                parts,
            });
        }

        // Keep-outs.
        for (k, ko) in spec.keep_out.iter().enumerate() {
            let item = format!("geometry.keep_out[{k}]");
            if ko.name.trim().is_empty() {
                return Err(invalid(format!("{item}.name"), "empty, expected a name"));
            }
            if GROUPS.contains(&ko.name.as_str()) || bodies.iter().any(|b| b.name == ko.name) {
                return Err(invalid(
                    format!("{item}.name"),
                    format!(
                        "'{}' is already the name of a body or group, expected a new name",
                        ko.name
                    ),
                ));
            }
            if let Shape::Mesh { .. } = ko.shape {
                return Err(invalid(
                    format!("{item}.shape"),
                    "a mesh, expected a sphere, box, cylinder or capsule",
                ));
            }
            ko.shape
                .validate(&format!("{item}.shape"))
                .map_err(|e| invalid(format!("{item}.shape"), e.to_string()))?;
            let pose = ko.pose.transform().map_err(|(entry, v)| {
                invalid(
                    format!("{item}.pose.{entry}"),
                    format!("value {v} is not a finite number"),
                )
            })?;
            bodies.push(Body {
                name: ko.name.clone(),
                kind: BodyKind::KeepOut,
                frame: Frame::Base,
                parts: vec![Part {
                    shape: ko.shape.clone(),
                    pose,
                    link: None,
                    mesh: None,
                }],
            });
        }

        // Settings.
        if !(spec.clearance.is_finite() && spec.clearance >= 0.0) {
            return Err(invalid(
                "geometry.clearance",
                format!("value {}, expected a finite distance ≥ 0 m", spec.clearance),
            ));
        }
        if let Some(t) = spec.tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(invalid(
                    "geometry.tolerance",
                    format!("value {t}, expected a finite distance > 0 m"),
                ));
            }
        }

        let compiled = super::distance::Compiled::new(&bodies)?;
        let kin = Kinematics::new(model);
        let reach = super::clearance::Reach::new(&bodies, &kin);
        let mut geometry = Geometry {
            bodies,
            pairs: Vec::new(),
            kin,
            reach,
            check: spec.check,
            clearance: spec.clearance,
            tolerance: spec
                .tolerance
                .unwrap_or(super::clearance::DEFAULT_TOLERANCE),
            compiled,
        };
        // Links that overlap at the zero configuration overlap by design.
        let mut overlapping = Vec::new();
        let mut ws = geometry.distance_workspace();
        geometry.place(&vec![0.0; geometry.dof()], &mut ws)?;
        let links: Vec<usize> = (0..geometry.bodies.len())
            .filter(|&i| geometry.bodies[i].kind == BodyKind::Link)
            .collect();
        for &a in &links {
            for &b in links.iter().filter(|&&b| b > a) {
                if geometry.body_distance(&ws, a, b) < 0.0 {
                    overlapping.push((a, b));
                }
            }
        }
        geometry.pairs = pairs(model, &geometry.bodies, spec, &overlapping)?;
        Ok(geometry)
    }
}

fn part_of(
    link: &str,
    pose: Transform,
    shape: &Shape,
    read_mesh: &mut MeshReader<'_>,
) -> Result<Part, GeometryError> {
    let mesh = match shape {
        Shape::Mesh { file, scale } => {
            let mesh = read_mesh(file, *scale).map_err(|message| GeometryError::Mesh {
                link: link.into(),
                file: file.clone(),
                message,
            })?;
            check_mesh(&mesh).map_err(|message| GeometryError::Mesh {
                link: link.into(),
                file: file.clone(),
                message,
            })?;
            Some(Arc::new(mesh))
        }
        _ => None,
    };
    Ok(Part {
        shape: shape.clone(),
        pose,
        link: Some(link.to_string()),
        mesh,
    })
}

/// A mesh has triangles, finite vertices and indices in range.
pub(crate) fn check_mesh(mesh: &Mesh) -> Result<(), String> {
    if mesh.triangles.is_empty() {
        return Err("no triangles, expected a triangle mesh".into());
    }
    if let Some(v) = mesh
        .vertices
        .iter()
        .find(|v| v.iter().any(|x| !x.is_finite()))
    {
        return Err(format!("vertex {v:?} is not finite"));
    }
    let n = mesh.vertices.len();
    if let Some(t) = mesh
        .triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(format!(
            "triangle {t:?} names a vertex past the {n} vertices"
        ));
    }
    Ok(())
}

/// Whether two bodies are excluded by default (see the module docs).
fn default_excluded(model: &Model, bodies: &[Body], a: usize, b: usize) -> bool {
    use BodyKind::*;
    let joints = model.chain().joints();
    let carrier = model.payload().map(|p| p.body);
    let (fa, fb) = (bodies[a].frame, bodies[b].frame);
    // The group of fused bodies a body belongs to: base, link i (the payload is fused to its
    // carrier), or a keep-out (all fixed in B, like the base).
    let link_of = |f: Frame| match f {
        Frame::Link(i) => Some(i),
        Frame::Payload => carrier,
        Frame::Base => None,
    };
    match (bodies[a].kind, bodies[b].kind) {
        (KeepOut, KeepOut) | (Base, KeepOut) | (KeepOut, Base) => return true,
        (KeepOut, _) | (_, KeepOut) => return false,
        _ => {}
    }
    let (la, lb) = (link_of(fa), link_of(fb));
    if la == lb {
        return true; // fused: the payload and its link
    }
    let parent = |i: usize| joints[i].parent;
    match (la, lb) {
        (None, Some(i)) | (Some(i), None) => parent(i).is_none(),
        (Some(i), Some(j)) => parent(i) == Some(j) || parent(j) == Some(i),
        (None, None) => true,
    }
}

/// The bodies a name in a pair entry stands for.
fn resolve(bodies: &[Body], name: &str, item: &str) -> Result<Vec<usize>, GeometryError> {
    let set: Vec<usize> = match name {
        "arm" => (0..bodies.len())
            .filter(|&i| bodies[i].kind == BodyKind::Link && !bodies[i].parts.is_empty())
            .collect(),
        "keep_out" => (0..bodies.len())
            .filter(|&i| bodies[i].kind == BodyKind::KeepOut)
            .collect(),
        _ => match bodies.iter().position(|b| b.name == name) {
            Some(i) if bodies[i].parts.is_empty() => {
                return Err(invalid(
                    item,
                    format!(
                        "body '{name}' has no geometry (no collision shape{}), so no distance \
                         to it can be checked",
                        match bodies[i].kind {
                            BodyKind::Base | BodyKind::Payload =>
                                ": its scenario body is not a cylinder or a box",
                            _ => " in the model",
                        }
                    ),
                ))
            }
            Some(i) => vec![i],
            None => {
                let names: Vec<&str> = bodies
                    .iter()
                    .map(|b| b.name.as_str())
                    .chain(GROUPS)
                    .collect();
                return Err(invalid(
                    item,
                    format!("'{name}' is no body or group, expected one of {names:?}"),
                ));
            }
        },
    };
    Ok(set)
}

fn pairs(
    model: &Model,
    bodies: &[Body],
    spec: &GeometrySpec,
    overlapping: &[(usize, usize)],
) -> Result<Vec<Pair>, GeometryError> {
    let n = bodies.len();
    // None: not measured; Some(pair).
    let mut table: Vec<Option<Pair>> = Vec::with_capacity(n * n);
    for a in 0..n {
        for b in 0..n {
            let on = a < b
                && !bodies[a].parts.is_empty()
                && !bodies[b].parts.is_empty()
                && !default_excluded(model, bodies, a, b)
                && !overlapping.contains(&(a, b));
            table.push(on.then_some(Pair {
                a,
                b,
                clearance: spec.clearance,
                check: spec.check,
            }));
        }
    }
    let mut each = |names: &[String; 2],
                    item: &str,
                    f: &mut dyn FnMut(&mut Option<Pair>, usize, usize)|
     -> Result<(), GeometryError> {
        let sa = resolve(bodies, &names[0], &format!("{item}[0]"))?;
        let sb = resolve(bodies, &names[1], &format!("{item}[1]"))?;
        for &x in &sa {
            for &y in &sb {
                if x != y {
                    let (a, b) = (x.min(y), x.max(y));
                    f(&mut table[a * n + b], a, b);
                }
            }
        }
        Ok(())
    };
    for (k, names) in spec.exclude.iter().enumerate() {
        each(names, &format!("geometry.exclude[{k}]"), &mut |p, _, _| {
            *p = None
        })?;
    }
    for (k, ps) in spec.pairs.iter().enumerate() {
        let item = format!("geometry.pairs[{k}]");
        if let Some(c) = ps.clearance {
            if !(c.is_finite() && c >= 0.0) {
                return Err(invalid(
                    format!("{item}.clearance"),
                    format!("value {c}, expected a finite distance ≥ 0 m"),
                ));
            }
        }
        // A group (`arm`, `keep_out`) sets the pairs it names that are measured; two bodies
        // named one by one switch their pair on even when it is excluded.
        let group = ps.bodies.iter().any(|b| GROUPS.contains(&b.as_str()));
        each(&ps.bodies, &format!("{item}.bodies"), &mut |p, a, b| {
            if group && p.is_none() {
                return;
            }
            let mut pair = p.clone().unwrap_or(Pair {
                a,
                b,
                clearance: spec.clearance,
                check: spec.check,
            });
            if let Some(c) = ps.clearance {
                pair.clearance = c;
            }
            if let Some(on) = ps.check {
                pair.check = on && spec.check;
            }
            *p = Some(pair);
        })?;
    }
    Ok(table.into_iter().flatten().collect())
}

impl Geometry {
    /// Refuses keep-out volumes that overlap a body at the configuration `q` (the start of
    /// the path): the motion could not begin outside them.
    pub fn check_keep_outs_at(&self, q: &[f64], what: &str) -> Result<(), GeometryError> {
        let mut ws = self.distance_workspace();
        self.place(q, &mut ws)?;
        for p in self.pairs.iter().filter(|p| p.check) {
            let (a, b) = (&self.bodies[p.a], &self.bodies[p.b]);
            let (ko, other) = match (a.kind, b.kind) {
                (BodyKind::KeepOut, _) => (a, b),
                (_, BodyKind::KeepOut) => (b, a),
                _ => continue,
            };
            let d = self.body_distance(&ws, p.a, p.b);
            if d < 0.0 {
                return Err(invalid(
                    format!("geometry.keep_out '{}'", ko.name),
                    format!(
                        "overlaps body '{}' by {:.6} m at {what}, expected a volume that the \
                         bodies start outside of",
                        other.name, -d
                    ),
                ));
            }
        }
        Ok(())
    }
}
