//! The 3D view of a report: the bodies of the collision model ([`crate::geometry`]) moving
//! along the motion, drawn in the page by a small renderer of its own (`view.js`, Canvas 2D).
//!
//! # What is embedded
//!
//! One JSON document in the page (`<script type="application/json">`): the bodies with their
//! shapes (sphere, cylinder, capsule, box in their part frames; meshes as vertices and
//! triangles), and per track — the desired motion of the plan and, for a simulation, the
//! simulated one — the world pose of every body's frame at each frame of the animation, as
//! `[x, y, z, q_x, q_y, q_z, q_w]` rounded to 1e-6 (m, and the unit quaternion). The frames
//! are the plan's samples every [`stride`] control periods (about 25 per second) and the last
//! one; after its end a track holds its last pose. The base moves as it does: on a free base
//! the desired pose of B is the zero-momentum motion along the plan's time law
//! ([`crate::study::plan_base_poses`]), the simulated one is the run's. At each frame the
//! pair of the desired motion nearest its clearance ([`Geometry::closest_to_clearance`]: the
//! checked pairs, or every measured pair when none is checked), its distance and clearance are
//! listed; the page tints the pair.
//!
//! # Why the renderer is written here
//!
//! The page must work offline and the project ships no third-party source, so no WebGL
//! library is vendored. Canvas 2D with flat-shaded triangles sorted back to front (painter's
//! algorithm) renders the same in every browser, also headless without a GPU, which WebGL
//! through a software rasteriser does not reliably do; a few thousand triangles draw in a
//! few milliseconds. The drawn poses are exposed to scripts as `window.flextrajView.poses(t)`
//! and, with `?t=SECONDS` in the page's address, written into the page as JSON
//! (`#flextraj-view-state`), with a count of the canvas pixels drawn, for tests that read the
//! page back.

use crate::geometry::{Body, Geometry, Shape};
use crate::scenario::{BaseMode, Scenario};
use crate::Error;
use flextraj_dynamics::Transform;
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use std::fmt::Write;

use super::{PlanData, RunData};

mod picture;
pub(crate) use picture::start_end_figure;

/// The renderer, included in the page as it is.
const SCRIPT: &str = include_str!("view.js");

/// Frames per second of the animation, about.
const FPS: f64 = 25.0;

/// Control periods between two frames at `rate` Hz.
pub fn stride(rate: f64) -> usize {
    ((rate / FPS).round() as usize).max(1)
}

/// One motion to draw: a label, its instants on the k/rate grid, q per instant (instant-major)
/// and the pose of B per instant as `[x, y, z, q_x, q_y, q_z, q_w]`.
struct Track<'a> {
    label: String,
    t: &'a [f64],
    q: Vec<Vec<f64>>,
    base: Vec<[f64; 7]>,
}

/// The collision model the view draws: the scenario's own ([`Scenario::geometry`]), keep-outs,
/// meshes and the pairs' checks and clearances included.
pub fn geometry(scenario: &Scenario) -> Result<Geometry, Error> {
    Ok(scenario.geometry.clone())
}

fn transform(p: &[f64; 7]) -> Transform {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(p[6], p[3], p[4], p[5]));
    Transform::new(q.to_rotation_matrix(), Vector3::new(p[0], p[1], p[2]))
}

/// A number rounded to 1e-6, shortest form.
fn num(out: &mut String, x: f64) {
    let r = (x * 1e6).round() / 1e6;
    let r = if r == 0.0 { 0.0 } else { r };
    let _ = write!(out, "{r}");
}

fn pose_json(out: &mut String, x: &Transform) {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*x.rotation()));
    let p = x.translation();
    out.push('[');
    for (i, v) in [p.x, p.y, p.z, q.i, q.j, q.k, q.w].into_iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        num(out, v);
    }
    out.push(']');
}

fn string_json(out: &mut String, s: &str) {
    out.push_str(&serde_json::Value::String(s.to_string()).to_string());
}

fn part_json(out: &mut String, body: &Body) {
    out.push('[');
    for (i, part) in body.parts.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let shape = match &part.shape {
            Shape::Sphere { radius } => format!("\"type\":\"sphere\",\"r\":{radius}"),
            Shape::Cylinder { radius, length } => {
                format!("\"type\":\"cylinder\",\"r\":{radius},\"l\":{length}")
            }
            Shape::Capsule { radius, length } => {
                format!("\"type\":\"capsule\",\"r\":{radius},\"l\":{length}")
            }
            Shape::Box { size } => {
                format!(
                    "\"type\":\"box\",\"size\":[{},{},{}]",
                    size[0], size[1], size[2]
                )
            }
            Shape::Mesh { .. } => {
                let mut s = String::from("\"type\":\"mesh\",\"v\":[");
                let (vertices, triangles) = match &part.mesh {
                    Some(m) => (&m.vertices[..], &m.triangles[..]),
                    None => (&[][..], &[][..]),
                };
                for (k, x) in vertices.iter().flatten().enumerate() {
                    if k > 0 {
                        s.push(',');
                    }
                    num(&mut s, *x);
                }
                s.push_str("],\"f\":[");
                for (k, i) in triangles.iter().flatten().enumerate() {
                    if k > 0 {
                        s.push(',');
                    }
                    let _ = write!(s, "{i}");
                }
                s.push(']');
                s
            }
        };
        let _ = write!(out, "{{{shape},\"pose\":");
        pose_json(out, &part.pose);
        out.push('}');
    }
    out.push(']');
}

/// The view's data of `tracks` (the first one the desired motion) as JSON.
fn data_json(geometry: &Geometry, tracks: &[Track<'_>], rate: f64) -> Result<String, Error> {
    let stride = stride(rate);
    let samples = tracks.iter().map(|t| t.t.len()).max().unwrap_or(0);
    let mut frames: Vec<usize> = (0..samples).step_by(stride).collect();
    if samples > 0 && frames.last() != Some(&(samples - 1)) {
        frames.push(samples - 1);
    }
    let longest = tracks
        .iter()
        .max_by_key(|t| t.t.len())
        .map(|t| t.t)
        .unwrap_or(&[]);
    let mut out = String::with_capacity(1 << 20);
    out.push_str("{\"t\":[");
    for (i, &k) in frames.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        num(&mut out, longest[k]);
    }
    out.push_str("],\"bodies\":[");
    for (i, body) in geometry.bodies().iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str("{\"name\":");
        string_json(&mut out, &body.name);
        let _ = write!(out, ",\"kind\":\"{:?}\",\"parts\":", body.kind);
        part_json(&mut out, body);
        out.push('}');
    }
    out.push_str("],\"tracks\":[");
    let mut ws = geometry.workspace();
    let mut poses = Vec::new();
    let mut dist = geometry.distance_workspace();
    let mut closest = String::new();
    for (ti, track) in tracks.iter().enumerate() {
        if ti > 0 {
            out.push(',');
        }
        out.push_str("{\"label\":");
        string_json(&mut out, &track.label);
        out.push_str(",\"poses\":[");
        for (i, &k) in frames.iter().enumerate() {
            let k = k.min(track.t.len().saturating_sub(1));
            let base = transform(&track.base[k]);
            geometry
                .body_poses_into(&track.q[k], &base, &mut ws, &mut poses)
                .map_err(|e| Error::Usage(format!("3D view: {e}")))?;
            if i > 0 {
                out.push(',');
            }
            out.push('[');
            for (b, x) in poses.iter().enumerate() {
                if b > 0 {
                    out.push(',');
                }
                pose_json(&mut out, x);
            }
            out.push(']');
            if ti == 0 {
                let c = geometry
                    .closest_to_clearance(&track.q[k], &mut dist)
                    .map_err(|e| Error::Usage(format!("3D view: {e}")))?;
                if i > 0 {
                    closest.push(',');
                }
                match c {
                    Some(c) => {
                        let _ = write!(closest, "[{},{},", c.a, c.b);
                        num(&mut closest, c.distance);
                        closest.push(',');
                        num(&mut closest, geometry.pairs()[c.pair].clearance);
                        closest.push(']');
                    }
                    None => closest.push_str("null"),
                }
            }
        }
        out.push_str("]}");
    }
    let _ = write!(out, "],\"closest\":[{closest}]}}");
    // Safe inside a <script> element: no "</" can end it early.
    Ok(out.replace("</", "<\\/"))
}

/// The desired track of `plan`.
fn desired<'a>(plan: &'a PlanData, scenario: &Scenario) -> Result<Track<'a>, Error> {
    let base = crate::study::plan_base_poses(
        scenario,
        Some(&plan.profile),
        plan.base,
        plan.rate,
        &plan.t,
    )?;
    Ok(Track {
        label: "desired".into(),
        t: &plan.t,
        q: (0..plan.t.len()).map(|k| plan.configuration(k)).collect(),
        base,
    })
}

/// The simulated track of `run`.
fn simulated(run: &RunData) -> Track<'_> {
    let base = if run.base_pose.is_empty() {
        vec![[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]; run.t.len()]
    } else {
        run.base_pose
            .iter()
            .map(|p| [p[0], p[1], p[2], p[4], p[5], p[6], p[3]])
            .collect()
    };
    Track {
        label: if run.label == "simulated" {
            run.label.clone()
        } else {
            format!("simulated: {}", run.label)
        },
        t: &run.t,
        q: (0..run.t.len())
            .map(|k| run.q.iter().map(|c| c[k]).collect())
            .collect(),
        base,
    }
}

/// The HTML of the view of `plan` and the simulated `runs` (drawn beside it).
pub fn html(plan: &PlanData, runs: &[&RunData], scenario: &Scenario) -> Result<String, Error> {
    let geometry = geometry(scenario)?;
    let mut tracks = vec![desired(plan, scenario)?];
    tracks.extend(runs.iter().map(|r| simulated(r)));
    let data = data_json(&geometry, &tracks, plan.rate)?;
    let free = if plan.base == BaseMode::Free {
        " The base is free: it moves as the arm's motion makes it."
    } else {
        ""
    };
    Ok(format!(
        "<figure class=\"view3d\" id=\"flextraj-view\">\n\
<canvas id=\"flextraj-view-canvas\" width=\"960\" height=\"600\" \
style=\"width:100%;max-width:960px;border:1px solid #eee;background:#fafbfc;touch-action:none\"></canvas>\n\
<div style=\"display:flex;gap:10px;align-items:center;max-width:960px;margin-top:6px\">\
<button type=\"button\" id=\"flextraj-view-play\">play</button>\
<input type=\"range\" id=\"flextraj-view-slider\" min=\"0\" max=\"1000\" value=\"0\" step=\"1\" style=\"flex:1\" aria-label=\"time\">\
<span id=\"flextraj-view-time\" style=\"font-variant-numeric:tabular-nums;min-width:7em\"></span></div>\n\
<div id=\"flextraj-view-closest\" style=\"color:#555\"></div>\n\
<figcaption>The bodies as their collision shapes along the motion (drag to orbit, wheel to \
zoom; world axes: x red, y green, z blue).{free} Side by side: {}. The pair of the desired \
motion nearest its clearance is tinted red.</figcaption>\n\
<pre id=\"flextraj-view-state\" hidden></pre>\n\
<script type=\"application/json\" id=\"flextraj-view-data\">{data}</script>\n\
<script>\n{SCRIPT}</script>\n</figure>",
        tracks
            .iter()
            .map(|t| t.label.as_str())
            .collect::<Vec<_>>()
            .join(", "),
    ))
}
