//! The static picture of the 3D view: the bodies' outlines at the start (solid) and at the end
//! (dashed) of the motion, projected orthographically on the x–z and x–y planes of the world,
//! drawn through the plot crate's figure model. Each shape is drawn as a wire outline: a
//! cylinder or capsule by its two end circles and four lines along its side, a box by its
//! twelve edges, a sphere by three great circles (meshes are left out).

use super::{desired, geometry};
use crate::geometry::{BodyKind, Shape};
use crate::scenario::Scenario;
use crate::Error;
use flextraj_dynamics::Transform;
use flextraj_plot::{Color, Figure, FigureLegend, Panel, Series, Style};
use nalgebra::Vector3;

use super::super::PlanData;

/// Points per circle.
const CIRCLE: usize = 32;

fn circle(r: f64, z: f64, plane: usize) -> Vec<Vector3<f64>> {
    (0..=CIRCLE)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / CIRCLE as f64;
            let (c, s) = (r * a.cos(), r * a.sin());
            match plane {
                0 => Vector3::new(c, s, z),
                1 => Vector3::new(c, z, s),
                _ => Vector3::new(z, c, s),
            }
        })
        .collect()
}

/// The outline polylines of `shape` in its own frame.
fn outline(shape: &Shape) -> Vec<Vec<Vector3<f64>>> {
    match shape {
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            let h = 0.5 * length;
            let mut out = vec![circle(*radius, -h, 0), circle(*radius, h, 0)];
            for k in 0..4 {
                let a = 0.5 * std::f64::consts::PI * k as f64;
                let (x, y) = (radius * a.cos(), radius * a.sin());
                out.push(vec![Vector3::new(x, y, -h), Vector3::new(x, y, h)]);
            }
            out
        }
        Shape::Sphere { radius } => (0..3).map(|p| circle(*radius, 0.0, p)).collect(),
        Shape::Box { size } => {
            let h = Vector3::from(*size) * 0.5;
            let corner = |i: usize| {
                Vector3::new(
                    if i & 1 == 0 { -h.x } else { h.x },
                    if i & 2 == 0 { -h.y } else { h.y },
                    if i & 4 == 0 { -h.z } else { h.z },
                )
            };
            let mut out = Vec::new();
            for i in 0..8 {
                for bit in [1, 2, 4] {
                    if i & bit == 0 {
                        out.push(vec![corner(i), corner(i | bit)]);
                    }
                }
            }
            out
        }
        Shape::Mesh { .. } => Vec::new(),
    }
}

fn color(kind: BodyKind) -> Color {
    match kind {
        BodyKind::Base => Color::rgb(0x60, 0x6a, 0x78),
        BodyKind::Link => Color::rgb(0xd0, 0x70, 0x10),
        BodyKind::Payload => Color::rgb(0x28, 0x68, 0xb0),
        BodyKind::KeepOut => Color::rgb(0xb0, 0x20, 0x20),
    }
}

/// The picture of `plan`'s first and last pose.
pub fn start_end_figure(plan: &PlanData, scenario: &Scenario) -> Result<Figure, Error> {
    let geometry = geometry(scenario)?;
    let track = desired(plan, scenario)?;
    let last = track.t.len().saturating_sub(1);
    // World polylines per instant, with their body kind.
    let mut lines: Vec<(usize, BodyKind, Vec<Vector3<f64>>)> = Vec::new();
    for (instant, k) in [0, last].into_iter().enumerate() {
        let base = super::transform(&track.base[k]);
        let poses: Vec<Transform> = geometry
            .body_poses(&track.q[k], &base)
            .map_err(|e| Error::Usage(format!("3D view: {e}")))?;
        for (body, pose) in geometry.bodies().iter().zip(&poses) {
            for part in &body.parts {
                let x = *pose * part.pose;
                for line in outline(&part.shape) {
                    let world = line.iter().map(|p| x.apply_point(p)).collect();
                    lines.push((instant, body.kind, world));
                }
            }
        }
    }
    // One range for both axes of both views: equal scales.
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for (_, _, l) in &lines {
        for p in l {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
    }
    if lines.is_empty() {
        (lo, hi) = (Vector3::repeat(-1.0), Vector3::repeat(1.0));
    }
    let centre = (lo + hi) * 0.5;
    let half = 0.55 * (hi - lo).max().max(1e-3);
    let mut panels = Vec::new();
    for (title, axis) in [("side view (x–z)", 2usize), ("top view (x–y)", 1)] {
        let mut panel = Panel::new(title)
            .labels("x [m]", if axis == 2 { "z [m]" } else { "y [m]" })
            .x_range(centre.x - half, centre.x + half)
            .y_range(centre[axis] - half, centre[axis] + half);
        let mut labelled = [false; 2];
        for (instant, kind, l) in &lines {
            let label = if labelled[*instant] {
                String::new()
            } else {
                labelled[*instant] = true;
                (if *instant == 0 {
                    "start (solid)"
                } else {
                    "end (dashed)"
                })
                .to_string()
            };
            let style = if *instant == 0 {
                Style::Line
            } else {
                Style::Dashed
            };
            panel = panel.series(
                Series::new(
                    label,
                    l.iter().map(|p| p.x).collect(),
                    l.iter().map(|p| p[axis]).collect(),
                    style,
                )
                .color(color(*kind)),
            );
        }
        panels.push(panel);
    }
    let mut figure = Figure::new("Bodies at the start and the end of the motion", 1200, 600)
        .columns(2)
        .legend(FigureLegend::PerPanel);
    for p in panels {
        figure = figure.panel(p);
    }
    Ok(figure)
}
