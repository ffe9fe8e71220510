//! The clearance of a motion: the smallest distance of every checked pair along the whole path,
//! continuous in λ.

use serde::{Deserialize, Serialize};

/// Default tolerance of the continuous check, m.
pub const DEFAULT_TOLERANCE: f64 = 1e-5;

/// The smallest distance of one pair along a path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairClearance {
    /// First body's name.
    pub a: String,
    /// Second body's name.
    pub b: String,
    /// Smallest signed distance along the path, m (negative: minus the penetration depth).
    pub distance: f64,
    /// Where it is reached.
    pub lambda: f64,
    /// A certified lower bound on the pair's smallest distance along the path, m: within the
    /// tolerance of `distance` for the pairs that matter (module doc of
    /// [`Geometry::path_clearance`]), lower for the pairs far from their clearance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower_bound: Option<f64>,
    /// The pair's clearance, m.
    pub clearance: f64,
    /// Whether coming closer than the clearance is an error for this pair.
    pub check: bool,
    /// When it is reached along the plan's time law, s (`None` for a path alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
}

/// The clearance of a path: every measured pair's smallest distance along it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clearance {
    /// The pairs, the one closest to its clearance (smallest distance − clearance) first.
    pub pairs: Vec<PairClearance>,
    /// The guarantee: no pair comes closer than its `lower_bound`, and for the binding pair,
    /// the closest pair and every pair within [`SKIP_MARGIN`] of its clearance the lower bound
    /// is within this of the reported distance, m.
    pub tolerance: f64,
}

impl Clearance {
    /// The pair with the smallest distance.
    pub fn closest(&self) -> Option<&PairClearance> {
        self.pairs
            .iter()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }

    /// The pair closest to its clearance (smallest distance − clearance).
    pub fn binding(&self) -> Option<&PairClearance> {
        self.pairs.first()
    }

    /// Fills every pair's time from the time law λ(t) (λ from 0 to 1, increasing).
    pub fn with_times(mut self, law: &flextraj_profile::Profile) -> Clearance {
        let tf = law.duration();
        for p in &mut self.pairs {
            let (mut lo, mut hi) = (0.0, tf);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if law.eval(mid)[0] < p.lambda {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            p.t = Some(if p.lambda >= 1.0 {
                tf
            } else if p.lambda <= 0.0 {
                0.0
            } else {
                0.5 * (lo + hi)
            });
        }
        self
    }

    /// An error naming the pair, its distance (or penetration depth), λ and t, for the first
    /// checked pair that comes closer than its clearance.
    pub fn check(&self) -> Result<(), GeometryError> {
        match self
            .pairs
            .iter()
            .find(|p| p.check && p.distance < p.clearance)
        {
            None => Ok(()),
            Some(p) => Err(GeometryError::Collision {
                a: p.a.clone(),
                b: p.b.clone(),
                distance: p.distance,
                clearance: p.clearance,
                lambda: p.lambda,
                t: p.t.unwrap_or(f64::NAN),
            }),
        }
    }
}

use super::{Frame, Geometry, GeometryError};
use crate::path::{Jet, Path};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Samples per unit of λ before any refinement (at least 8 per smooth piece of the path).
const INITIAL_SAMPLES: f64 = 128.0;

/// A pair whose certified lower bound is this far above its clearance, m, is not refined
/// further: it cannot bind, and its distance is the polished smallest sample.
pub const SKIP_MARGIN: f64 = 0.05;

/// The most distance evaluations spent on one pair before the check gives up.
const MAX_EVALUATIONS: usize = 2_000_000;

/// An interval of λ waiting to be examined, ordered by its lower bound (smallest first).
struct Interval {
    lb: f64,
    a: f64,
    b: f64,
    da: f64,
    db: f64,
}

impl PartialEq for Interval {
    fn eq(&self, o: &Self) -> bool {
        self.lb == o.lb
    }
}
impl Eq for Interval {}
impl PartialOrd for Interval {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Interval {
    fn cmp(&self, o: &Self) -> Ordering {
        o.lb.total_cmp(&self.lb)
    }
}

/// Bounds on how fast the bodies can move: per body and joint, the largest distance of any
/// point of the body from the joint's axis (0 when the joint does not move the body).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Reach {
    /// `reach[body][joint]`, m.
    reach: Vec<Vec<f64>>,
}

/// The radius of a ball about the shape's origin that holds the shape, m.
fn bounding_radius(part: &super::Part) -> f64 {
    use super::Shape;
    match &part.shape {
        Shape::Sphere { radius } => *radius,
        Shape::Cylinder { radius, length } => radius.hypot(length / 2.0),
        Shape::Capsule { radius, length } => radius + length / 2.0,
        Shape::Box { size } => {
            0.5 * (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt()
        }
        Shape::Mesh { .. } => part.mesh.as_ref().map_or(0.0, |m| {
            m.vertices
                .iter()
                .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
                .fold(0.0, f64::max)
        }),
    }
}

impl Reach {
    pub(super) fn new(bodies: &[super::Body], kin: &super::Kinematics) -> Reach {
        let n = kin.dof();
        let reach = bodies
            .iter()
            .map(|body| {
                let mut r = vec![0.0; n];
                // The carrying link, and the pose of the body's frame in that link's frame.
                let (link, to_link) = match (body.frame, kin.payload) {
                    (Frame::Base, _) | (Frame::Payload, None) => return r,
                    (Frame::Link(i), _) => (i, flextraj_dynamics::Transform::identity()),
                    (Frame::Payload, Some((i, x))) => (i, x),
                };
                let extent = body
                    .parts
                    .iter()
                    .map(|p| (to_link * p.pose).translation().norm() + bounding_radius(p))
                    .fold(0.0, f64::max);
                // Walk up from the link: joint j's axis passes through body j's frame origin;
                // the body's points lie within (lengths of the joint origins below j) + extent.
                let mut along = extent;
                let mut j = Some(link);
                while let Some(k) = j {
                    r[k] = along;
                    along += kin.origin[k].translation().norm();
                    j = kin.parent[k];
                }
                r
            })
            .collect();
        Reach { reach }
    }

    /// Per joint, the lever arm of the pair's relative motion: the reach of the one body the
    /// joint moves, 0 when it moves both or neither (a joint that moves both bodies rigidly
    /// together does not change their distance).
    fn pair(&self, a: usize, b: usize, out: &mut [f64]) {
        for ((o, &ra), &rb) in out.iter_mut().zip(&self.reach[a]).zip(&self.reach[b]) {
            *o = match (ra > 0.0, rb > 0.0) {
                (true, false) => ra,
                (false, true) => rb,
                _ => 0.0,
            };
        }
    }
}

/// The largest |q′_j| on [a, b] for a path whose fourth derivative is linear on the interval
/// (lines and quintic pieces; `a` and `b` within one smooth piece): Taylor's expansion about
/// the midpoint with the fourth derivative bounded by its larger end value.
fn speed_bound(path: &dyn Path, a: f64, b: f64, jets: &mut [Jet; 3], out: &mut [f64]) {
    let c = 0.5 * (a + b);
    let d = 0.5 * (b - a);
    path.eval(a, &mut jets[0]);
    path.eval(c, &mut jets[1]);
    path.eval(b, &mut jets[2]);
    for (j, o) in out.iter_mut().enumerate() {
        let m = jets[1].joint(j);
        let q4 = jets[0].order(4)[j].abs().max(jets[2].order(4)[j].abs());
        *o = m[1].abs() + d * m[2].abs() + d * d / 2.0 * m[3].abs() + d * d * d / 6.0 * q4;
    }
}

impl Geometry {
    /// The clearance of `path`: for every pair of [`Geometry::pairs`], the smallest signed
    /// distance along the whole path, continuous in λ, the closest pair first.
    ///
    /// # Guarantee
    ///
    /// Between two values of λ a pair's distance changes no faster than L = Σ_j max|q′_j| ·
    /// r_j, where r_j bounds the distance of the points of the one body joint j moves from
    /// the joint's axis (joints that move both bodies rigidly, or neither, do not change
    /// their distance), and max|q′_j| is bounded on each interval by a Taylor expansion that is
    /// exact for paths whose pieces are polynomials of degree ≤ 5 (the line and the quintic
    /// spline). On an interval [a, b] with distances d_a, d_b the distance is then at least
    /// (d_a + d_b − L (b − a)) / 2. Starting from a grid of 128 samples per unit of λ (and the
    /// path's breaks), every interval whose bound is below the smallest distance found minus
    /// the tolerance is halved, until none is: no pair comes closer than its reported distance
    /// minus [`Geometry::tolerance`]. A pair that cannot bind stops earlier: once every
    /// interval's bound is at least [`SKIP_MARGIN`] above the pair's clearance it is not
    /// refined further (its `lower_bound` is that certified bound, its distance the polished
    /// smallest sample, which may lie above the true minimum by more than the tolerance). The
    /// pair with the smallest sampled distance − clearance and the pair with the smallest
    /// sampled distance are refined to the tolerance whatever their margin, so that the
    /// binding and the closest pair are reported to the tolerance unless every pair clears by
    /// [`SKIP_MARGIN`]. A pair is therefore never reported clear of its clearance when it is
    /// not. The smallest sample is then polished by a golden-section
    /// search on its neighbourhood, so that the distance and λ reported are the local minimum
    /// itself (to the accuracy of the distance query).
    ///
    /// Errors: a path with another number of joints, non-finite angles, or a pair that needs
    /// more than 2,000,000 evaluations (a tolerance too small for the path).
    pub fn path_clearance(&self, path: &dyn Path) -> Result<Clearance, GeometryError> {
        let n = self.dof();
        if path.dof() != n {
            return Err(GeometryError::Invalid {
                item: "path".into(),
                message: format!("{} joints, expected {n}", path.dof()),
            });
        }
        let mut ws = self.distance_workspace();
        let mut jet = Jet::new(n);
        let mut jets = [Jet::new(n), Jet::new(n), Jet::new(n)];
        let mut q = vec![0.0; n];
        let mut lever = vec![0.0; n];
        let mut speed = vec![0.0; n];

        // The initial grid: every break, and uniform samples within each piece.
        let breaks = path.breaks();
        let mut grid = Vec::new();
        for w in breaks.windows(2) {
            let m = ((w[1] - w[0]) * INITIAL_SAMPLES).ceil().max(8.0) as usize;
            for i in 0..m {
                grid.push(w[0] + (w[1] - w[0]) * i as f64 / m as f64);
            }
        }
        grid.push(*breaks.last().unwrap_or(&1.0));
        let np = self.pairs.len();
        let mut dist = vec![0.0; grid.len() * np];
        for (i, &l) in grid.iter().enumerate() {
            path.eval(l, &mut jet);
            q.copy_from_slice(jet.order(0));
            self.pair_distances(&q, &mut ws, &mut dist[i * np..(i + 1) * np])?;
        }
        let is_break = |l: f64| breaks.contains(&l);

        // The sampled minimum of each pair: the binding pair (smallest distance − clearance)
        // and the closest one are refined to the tolerance whatever their margin.
        let sampled_min = |k: usize| {
            (0..grid.len())
                .map(|i| dist[i * np + k])
                .fold(f64::INFINITY, f64::min)
        };
        let by = |f: &dyn Fn(usize) -> f64| (0..np).min_by(|&x, &y| f(x).total_cmp(&f(y)));
        let binding = by(&|k| sampled_min(k) - self.pairs[k].clearance);
        let closest = by(&|k| sampled_min(k));

        let mut out = Vec::with_capacity(np);
        let mut heap = BinaryHeap::new();
        for (k, pair) in self.pairs.iter().enumerate() {
            let full = Some(k) == binding || Some(k) == closest;
            let skip_above = pair.clearance + SKIP_MARGIN;
            self.reach.pair(pair.a, pair.b, &mut lever);
            let mut eval = |l: f64, ws: &mut super::distance::DistanceWorkspace| {
                path.eval(l, &mut jet);
                q.copy_from_slice(jet.order(0));
                self.pair_distance(&q, k, ws)
            };
            let (mut best, mut at) = (f64::INFINITY, 0.0);
            for (i, &l) in grid.iter().enumerate() {
                if dist[i * np + k] < best {
                    best = dist[i * np + k];
                    at = l;
                }
            }
            let mut width = 0.0_f64;
            heap.clear();
            let mut push = |heap: &mut BinaryHeap<Interval>, a: f64, b: f64, da: f64, db: f64| {
                speed_bound(path, a, b, &mut jets, &mut speed);
                let rate: f64 = speed.iter().zip(&lever).map(|(s, r)| s * r).sum();
                let lb = 0.5 * (da + db - rate * (b - a));
                heap.push(Interval { lb, a, b, da, db });
            };
            for i in 0..grid.len() - 1 {
                push(
                    &mut heap,
                    grid[i],
                    grid[i + 1],
                    dist[i * np + k],
                    dist[(i + 1) * np + k],
                );
            }
            let mut evaluations = 0;
            while let Some(top) = heap.peek() {
                let target = if full {
                    best - self.tolerance
                } else {
                    (best - self.tolerance).min(skip_above)
                };
                if top.lb >= target {
                    break; // the smallest bound left is high enough: so are all the others
                }
                let Some(iv) = heap.pop() else { break };
                evaluations += 1;
                if evaluations > MAX_EVALUATIONS || iv.b - iv.a < 1e-14 {
                    return Err(GeometryError::Invalid {
                        item: "geometry.tolerance".into(),
                        message: format!(
                            "{} m could not be reached for the pair '{}'–'{}' near λ = {} \
                             after {evaluations} distance evaluations, expected a larger \
                             tolerance",
                            self.tolerance,
                            self.bodies[self.pairs[k].a].name,
                            self.bodies[self.pairs[k].b].name,
                            iv.a
                        ),
                    });
                }
                let c = 0.5 * (iv.a + iv.b);
                let dc = eval(c, &mut ws)?;
                if dc < best {
                    best = dc;
                    at = c;
                    width = iv.b - iv.a;
                }
                push(&mut heap, iv.a, c, iv.da, dc);
                push(&mut heap, c, iv.b, dc, iv.db);
            }
            // Every λ lies in one interval left: the smallest bound holds for the whole path.
            let lower_bound = heap.peek().map_or(best, |iv| iv.lb.min(best));
            if width == 0.0 {
                width = 2.0 / INITIAL_SAMPLES;
            }
            // Polish: golden-section search about the best sample, within its piece.
            let piece = breaks.windows(2).find(|w| w[0] <= at && at <= w[1]);
            let (lo, hi) = piece.map_or((0.0, 1.0), |w| (w[0], w[1]));
            let (mut x0, mut x1) = ((at - width).max(lo), (at + width).min(hi));
            if !is_break(at) || x1 > x0 {
                let g = 0.5 * (5f64.sqrt() - 1.0);
                let (mut u, mut v) = (x1 - g * (x1 - x0), x0 + g * (x1 - x0));
                let (mut fu, mut fv) = (eval(u, &mut ws)?, eval(v, &mut ws)?);
                for _ in 0..80 {
                    if x1 - x0 < 1e-13 {
                        break;
                    }
                    if fu < fv {
                        x1 = v;
                        v = u;
                        fv = fu;
                        u = x1 - g * (x1 - x0);
                        fu = eval(u, &mut ws)?;
                    } else {
                        x0 = u;
                        u = v;
                        fu = fv;
                        v = x0 + g * (x1 - x0);
                        fv = eval(v, &mut ws)?;
                    }
                }
                for (l, d) in [(u, fu), (v, fv)] {
                    if d < best {
                        best = d;
                        at = l;
                    }
                }
            }
            let pair = &self.pairs[k];
            out.push(PairClearance {
                a: self.bodies[pair.a].name.clone(),
                b: self.bodies[pair.b].name.clone(),
                distance: best,
                lambda: at,
                lower_bound: Some(lower_bound),
                clearance: pair.clearance,
                check: pair.check,
                t: None,
            });
        }
        out.sort_by(|x, y| (x.distance - x.clearance).total_cmp(&(y.distance - y.clearance)));
        Ok(Clearance {
            pairs: out,
            tolerance: self.tolerance,
        })
    }
}
