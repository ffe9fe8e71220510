//! Signed distances between the bodies at one configuration, by parry3d-f64.
//!
//! The distance of two bodies is the smallest distance between a part of one and a part of the
//! other: [`parry3d_f64::query::distance`] when they are apart, and minus the penetration depth
//! from [`parry3d_f64::query::contact()`] (GJK, then EPA) when they overlap. parry's cylinder
//! and capsule have their axis along y; the parts here have it along z, and each is turned
//! once when compiled.
//!
//! Accuracy: for separated convex shapes parry's GJK stops when its upper and lower bounds on
//! the distance agree to √(10 ε) ≈ 4.7e-8 relative; balls have exact formulas. The accuracy
//! actually reached on the shapes of the case study is measured in `tests/geometry.rs`
//! against closed forms (see there and the module doc of [`super`]).

use super::{Geometry, GeometryError, Part, PoseWorkspace, Shape};
use flextraj_dynamics::Transform;
use parry3d_f64::math::{Pose, Rot3, Vec3};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape, TriMesh};

/// The closest checked pair at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    /// Signed distance, m: negative when the bodies overlap (minus the penetration depth).
    pub distance: f64,
    /// Index of the pair in [`Geometry::pairs`].
    pub pair: usize,
    /// First body (index into [`Geometry::bodies`]).
    pub a: usize,
    /// Second body.
    pub b: usize,
}

/// Each body's parts as parry shapes, with their poses in the body frame (axis turned).
#[derive(Clone, Default)]
pub(super) struct Compiled {
    parts: Vec<Vec<(Transform, SharedShape)>>,
}

impl std::fmt::Debug for Compiled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Compiled")
            .field(
                "parts",
                &self.parts.iter().map(Vec::len).collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// The rotation that takes parry's y axis to z (a quarter turn about x).
fn y_to_z() -> Transform {
    Transform::from_axis_angle(&nalgebra::Vector3::x(), std::f64::consts::FRAC_PI_2)
}

impl Compiled {
    pub(super) fn new(bodies: &[super::Body]) -> Result<Compiled, GeometryError> {
        let mut parts = Vec::with_capacity(bodies.len());
        for body in bodies {
            let mut list = Vec::with_capacity(body.parts.len());
            for (k, part) in body.parts.iter().enumerate() {
                list.push(compile(part).map_err(|message| GeometryError::Invalid {
                    item: format!("body '{}' shape {k}", body.name),
                    message,
                })?);
            }
            parts.push(list);
        }
        Ok(Compiled { parts })
    }
}

fn compile(part: &Part) -> Result<(Transform, SharedShape), String> {
    Ok(match &part.shape {
        Shape::Sphere { radius } => (part.pose, SharedShape::new(Ball::new(*radius))),
        Shape::Cylinder { radius, length } => (
            part.pose * y_to_z(),
            SharedShape::new(Cylinder::new(length / 2.0, *radius)),
        ),
        Shape::Capsule { radius, length } => (
            part.pose,
            SharedShape::new(Capsule::new_z(length / 2.0, *radius)),
        ),
        Shape::Box { size } => (
            part.pose,
            SharedShape::new(Cuboid::new(Vec3::new(
                size[0] / 2.0,
                size[1] / 2.0,
                size[2] / 2.0,
            ))),
        ),
        Shape::Mesh { file, .. } => {
            let mesh = part
                .mesh
                .as_ref()
                .ok_or_else(|| format!("mesh '{file}' was not read"))?;
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| Vec3::new(v[0], v[1], v[2]))
                .collect();
            let tri = TriMesh::new(vertices, mesh.triangles.clone())
                .map_err(|e| format!("mesh '{file}' is not a valid triangle mesh: {e}"))?;
            (part.pose, SharedShape::new(tri))
        }
    })
}

/// A pose as parry's.
pub(super) fn to_parry(x: &Transform) -> Pose {
    let r = nalgebra::Rotation3::from_matrix_unchecked(*x.rotation());
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
    let t = x.translation();
    Pose::from_parts(
        Vec3::new(t.x, t.y, t.z),
        Rot3::from_xyzw(q.i, q.j, q.k, q.w).normalize(),
    )
}

/// Signed distance between two placed parry shapes.
pub(super) fn signed_distance(x1: &Pose, g1: &SharedShape, x2: &Pose, g2: &SharedShape) -> f64 {
    let d = parry3d_f64::query::distance(x1, &**g1, x2, &**g2).map_or(0.0, |d| d.distance);
    if d > 0.0 {
        return d;
    }
    match parry3d_f64::query::contact(x1, &**g1, x2, &**g2, 0.0) {
        Ok(Some(c)) => c.dist.min(0.0),
        _ => 0.0,
    }
}

/// Buffers of the distance queries: body poses in B and part poses.
#[derive(Clone, Debug)]
pub struct DistanceWorkspace {
    poses: PoseWorkspace,
    bodies: Vec<Transform>,
    parts: Vec<Vec<Pose>>,
}

impl Geometry {
    /// Buffers for [`Geometry::pair_distances`].
    pub fn distance_workspace(&self) -> DistanceWorkspace {
        DistanceWorkspace {
            poses: self.workspace(),
            bodies: Vec::with_capacity(self.bodies.len()),
            parts: self
                .compiled
                .parts
                .iter()
                .map(|p| vec![Pose::IDENTITY; p.len()])
                .collect(),
        }
    }

    /// The signed distance of every pair of [`Geometry::pairs`] at joint angles `q` (in B),
    /// written to `out` (one per pair), m.
    pub fn pair_distances(
        &self,
        q: &[f64],
        ws: &mut DistanceWorkspace,
        out: &mut [f64],
    ) -> Result<(), GeometryError> {
        self.place(q, ws)?;
        for (d, pair) in out.iter_mut().zip(&self.pairs) {
            *d = self.body_distance(ws, pair.a, pair.b);
        }
        Ok(())
    }

    /// The signed distance of pair `k` at `q`, m.
    pub fn pair_distance(
        &self,
        q: &[f64],
        k: usize,
        ws: &mut DistanceWorkspace,
    ) -> Result<f64, GeometryError> {
        let p = &self.pairs[k];
        self.place_bodies(q, ws, &[p.a, p.b])?;
        Ok(self.body_distance(ws, p.a, p.b))
    }

    /// The closest measured pair at `q` (`None` without pairs), checked or not.
    pub fn min_distance(
        &self,
        q: &[f64],
        ws: &mut DistanceWorkspace,
    ) -> Result<Option<Closest>, GeometryError> {
        self.place(q, ws)?;
        let mut best: Option<Closest> = None;
        for (k, p) in self.pairs.iter().enumerate() {
            let d = self.body_distance(ws, p.a, p.b);
            if best.is_none_or(|b| d < b.distance) {
                best = Some(Closest {
                    distance: d,
                    pair: k,
                    a: p.a,
                    b: p.b,
                });
            }
        }
        Ok(best)
    }

    /// The pair nearest its clearance at `q` (smallest distance − clearance) among the checked
    /// pairs, or among all measured pairs when none is checked; `None` without pairs.
    pub fn closest_to_clearance(
        &self,
        q: &[f64],
        ws: &mut DistanceWorkspace,
    ) -> Result<Option<Closest>, GeometryError> {
        self.place(q, ws)?;
        let any_checked = self.pairs.iter().any(|p| p.check);
        let mut best: Option<(f64, Closest)> = None;
        for (k, p) in self.pairs.iter().enumerate() {
            if any_checked && !p.check {
                continue;
            }
            let d = self.body_distance(ws, p.a, p.b);
            let margin = d - p.clearance;
            if best.is_none_or(|b| margin < b.0) {
                let c = Closest {
                    distance: d,
                    pair: k,
                    a: p.a,
                    b: p.b,
                };
                best = Some((margin, c));
            }
        }
        Ok(best.map(|b| b.1))
    }

    pub(super) fn place(&self, q: &[f64], ws: &mut DistanceWorkspace) -> Result<(), GeometryError> {
        self.body_poses_into(q, &Transform::identity(), &mut ws.poses, &mut ws.bodies)?;
        for ((x_body, parts), out) in ws
            .bodies
            .iter()
            .zip(&self.compiled.parts)
            .zip(ws.parts.iter_mut())
        {
            for ((x_part, _), o) in parts.iter().zip(out.iter_mut()) {
                *o = to_parry(&(*x_body * *x_part));
            }
        }
        Ok(())
    }

    /// Like [`Geometry::place`], for the parts of `which` bodies only.
    fn place_bodies(
        &self,
        q: &[f64],
        ws: &mut DistanceWorkspace,
        which: &[usize],
    ) -> Result<(), GeometryError> {
        self.body_poses_into(q, &Transform::identity(), &mut ws.poses, &mut ws.bodies)?;
        for &i in which {
            for ((x_part, _), o) in self.compiled.parts[i].iter().zip(ws.parts[i].iter_mut()) {
                *o = to_parry(&(ws.bodies[i] * *x_part));
            }
        }
        Ok(())
    }

    pub(super) fn body_distance(&self, ws: &DistanceWorkspace, a: usize, b: usize) -> f64 {
        let mut best = f64::INFINITY;
        for ((_, ga), xa) in self.compiled.parts[a].iter().zip(&ws.parts[a]) {
            for ((_, gb), xb) in self.compiled.parts[b].iter().zip(&ws.parts[b]) {
                best = best.min(signed_distance(xa, ga, xb, gb));
            }
        }
        best
    }
}
