//! `ik`: an end configuration for a goal pose of the payload or of a link, in the base frame
//! ([`crate::ik`]), from the scenario's start configuration.

use crate::ik::{solve, IkFrame, IkSettings};
use crate::scenario::Scenario;
use crate::Error;
use flextraj_dynamics::Transform;
use nalgebra::Vector3;

/// The goal of [`ik`].
#[derive(Clone, Debug, PartialEq)]
pub struct IkOptions {
    /// The link whose frame is placed; the payload's COM frame when `None`.
    pub link: Option<String>,
    /// Position of the frame in the base frame B, m.
    pub xyz: [f64; 3],
    /// Orientation, roll-pitch-yaw as in a URDF `<origin>`, rad.
    pub rpy: [f64; 3],
    /// Where the iteration starts; the scenario's first waypoint when `None`.
    pub start: Option<Vec<f64>>,
}

/// The outcome of [`ik`], printed as JSON.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct IkOutcome {
    /// Scenario name.
    pub scenario: String,
    /// The frame placed: `payload` or the link's name.
    pub frame: String,
    /// Joint names.
    pub joints: Vec<String>,
    /// The end configuration, rad.
    pub q: Vec<f64>,
    /// Position error, m.
    pub position_error: f64,
    /// Rotation error, rad.
    pub rotation_error: f64,
    /// Iterations.
    pub iterations: usize,
}

/// An end configuration of `scenario`'s arm for the goal of `options`.
pub fn ik(scenario: &Scenario, options: &IkOptions) -> Result<IkOutcome, Error> {
    for (name, v) in [("xyz", options.xyz), ("rpy", options.rpy)] {
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(Error::Invalid {
                item: format!("goal {name}"),
                value: x.to_string(),
                expected: "finite numbers".into(),
            });
        }
    }
    let frame = match &options.link {
        Some(l) => IkFrame::Link(l.clone()),
        None => IkFrame::Payload,
    };
    let target = Transform::from_xyz_rpy(Vector3::from(options.xyz), Vector3::from(options.rpy));
    let start = options
        .start
        .clone()
        .unwrap_or_else(|| scenario.file.path.waypoints[0].clone());
    let s = solve(
        &scenario.model,
        &frame,
        &target,
        &start,
        &IkSettings::default(),
    )?;
    Ok(IkOutcome {
        scenario: scenario.name.clone(),
        frame: options.link.clone().unwrap_or_else(|| "payload".into()),
        joints: scenario.joint_names.clone(),
        q: s.q,
        position_error: s.position_error,
        rotation_error: s.rotation_error,
        iterations: s.iterations,
    })
}
