//! `export`: a plan, optimize or simulate folder as a recording of the motion that robotics
//! tools replay — joint states, the frames of every body, the base wrench and the robot
//! description — written as MCAP by [`crate::io::mcap`].
//!
//! # What a recording holds
//!
//! At every control sample t_k = k/rate of the plan (`trajectory.csv`):
//!
//! - the link joint state: q, q̇ and, as effort, the motor torque τ_m (motor side, N·m);
//! - the motor joint state: q_m/N, the motor angle brought to the link side of the gear so that
//!   it reads against q (the spring sees q_m/N − q), with τ_m as effort; q_m is the command held
//!   over [t_k, t_k + 1/rate), as in `trajectory.csv`;
//! - the frames: `world` → base (the pose of frame B: identity for a fixed or controlled base;
//!   for a free base the pose the zero-momentum motion gives, integrated along the folder's
//!   time law by [`crate::moving_base::BaseMotion`], from the scenario's initial twist, with
//!   gravity's free fall ½ g t² added), and each joint's parent frame → its body's frame
//!   (the joint origin turned by q); the static frames base → the arm's root link (the mount)
//!   and carrying body → payload (its COM frame) are given once;
//! - for a controlled base, the wrench [τ_b; F_b] that holds it (frame B, about its COM).
//!
//! A simulate folder adds the simulated link states at its own instants (`simulation.csv`).
//! The robot description is a URDF written from the model ([`crate::io::urdf`]): the base, the
//! moving bodies with their revolute joints, the payload.

use crate::io::{self, FolderKind, IoError, Manifest, SIMULATION_FILE, TIMELAW_FILE};
use crate::io::{SUMMARY_FILE, TRAJECTORY_FILE};
use crate::moving_base::BaseMotion;
use crate::scenario::{BaseMode, Scenario};
use crate::Error;
use flextraj_profile::{Profile, TimeLaw};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Names of the frames a recording adds to the model's links.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameNames {
    /// The inertial frame.
    pub world: String,
    /// The base body's frame B.
    pub base: String,
    /// The payload's COM frame (when there is a payload).
    pub payload: String,
}

/// A pose `[x, y, z, q_x, q_y, q_z, q_w]` of a child frame in its parent (m, unit quaternion).
pub type Pose = [f64; 7];

/// A frame of the recording: its parent and its name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    /// Parent frame.
    pub parent: String,
    /// This frame.
    pub child: String,
}

/// The simulated link states of a simulate folder.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulatedStates {
    /// Instants, s.
    pub t: Vec<f64>,
    /// Link angles, instant-major, rad.
    pub q: Vec<f64>,
    /// Link rates, instant-major, rad/s.
    pub qd: Vec<f64>,
}

/// A motion as tools replay it (module docs). Arrays are sample-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The folder it was read from.
    pub source: PathBuf,
    /// The command that made the folder.
    pub kind: FolderKind,
    /// Joint names, root to tip.
    pub joints: Vec<String>,
    /// Control rate, Hz.
    pub rate: f64,
    /// Sample instants t_k, s.
    pub t: Vec<f64>,
    /// Link angles q, rad.
    pub q: Vec<f64>,
    /// Link rates q̇, rad/s.
    pub qd: Vec<f64>,
    /// Motor angles on the link side, q_m/N, rad.
    pub q_motor: Vec<f64>,
    /// Motor torques τ_m (motor side), N·m.
    pub tau_m: Vec<f64>,
    /// Base wrench [τ_b; F_b] per sample (controlled base), else empty.
    pub base_wrench: Vec<f64>,
    /// The frames added to the model's links.
    pub names: FrameNames,
    /// Frames that move: world → base, then one per joint.
    pub frames: Vec<Frame>,
    /// Their poses, `frames.len()` per sample.
    pub poses: Vec<Pose>,
    /// Frames that never move, with their poses.
    pub static_frames: Vec<(Frame, Pose)>,
    /// The URDF text of the model.
    pub robot_description: String,
    /// The simulated states (simulate folders).
    pub simulated: Option<SimulatedStates>,
    /// The files it was read from (an output must not replace one of them).
    pub inputs: Vec<PathBuf>,
}

/// The pose of `rotation`, `translation` as [`Pose`].
pub fn pose(rotation: &Matrix3<f64>, translation: &Vector3<f64>) -> Pose {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*rotation));
    [
        translation.x,
        translation.y,
        translation.z,
        q.i,
        q.j,
        q.k,
        q.w,
    ]
}

/// The kind of the folder at `dir`: its manifest's command, or for a folder without one, the
/// file that marks it.
fn folder_kind(dir: &Path) -> Result<FolderKind, Error> {
    if !dir.is_dir() {
        return Err(Error::Usage(format!(
            "'{}' does not exist or is not a folder",
            dir.display()
        )));
    }
    let kind = match Manifest::read(dir)? {
        Some(m) => Some(m.command),
        None if dir.join(SIMULATION_FILE).is_file() => Some(FolderKind::Simulate),
        None if dir.join(TRAJECTORY_FILE).is_file() => Some(FolderKind::Plan),
        None => None,
    };
    match kind {
        Some(k @ (FolderKind::Plan | FolderKind::Optimize | FolderKind::Simulate)) => Ok(k),
        other => Err(Error::Usage(format!(
            "'{}' is {}: expected a folder written by flextraj plan, optimize or simulate",
            dir.display(),
            match other {
                Some(k) => format!("a folder of flextraj {}", k.as_str()),
                None => format!("not an output folder (no {TRAJECTORY_FILE})"),
            }
        ))),
    }
}

/// The scenario a folder was made from: its own copy, or the built-in case study.
fn folder_scenario(dir: &Path) -> Result<Scenario, Error> {
    match io::provenance::read(dir)? {
        Some(s) => Ok(s),
        None => Ok(Scenario::load(None)?),
    }
}

/// A name not among `taken`: `name`, else `name` with `_frame` appended until it is free.
fn free_name(name: &str, taken: &[&str]) -> String {
    let mut out = name.to_string();
    while taken.contains(&out.as_str()) {
        out.push_str("_frame");
    }
    out
}

/// The frame names of `scenario`'s model: `world`, `base` and `payload` unless a link has one
/// of these names.
pub fn frame_names(scenario: &Scenario) -> FrameNames {
    let chain = scenario.model.chain();
    let mut taken: Vec<&str> = vec![chain.root_link()];
    taken.extend(chain.bodies().iter().map(|b| b.name.as_str()));
    FrameNames {
        world: free_name("world", &taken),
        base: free_name("base", &taken),
        payload: free_name("payload", &taken),
    }
}

/// The time law of the plan folder `dir`, from its exact record `timelaw.json`.
fn folder_law(dir: &Path) -> Result<Profile, Error> {
    let file = dir.join(TIMELAW_FILE);
    if !file.is_file() {
        return Err(IoError::format(
            &file,
            "missing: the free base's motion is integrated along the folder's time law",
        )
        .into());
    }
    let law: TimeLaw = io::read_json(&file)?;
    Profile::from_record(&law).map_err(|e| Error::from(e).context(format!("'{}'", file.display())))
}

/// The pose of B in the world at the instants `t` (on the grid k/rate) of a plan along
/// `profile` (needed for a free base only): identity unless the base is free; a free base's zero-momentum motion (from the
/// scenario's initial twist) by [`BaseMotion`], plus gravity's free fall ½ g t².
pub(crate) fn plan_base_poses(
    scenario: &Scenario,
    profile: Option<&Profile>,
    base: BaseMode,
    rate: f64,
    t: &[f64],
) -> Result<Vec<Pose>, Error> {
    let identity = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let profile = match profile {
        Some(p) if base == BaseMode::Free && !t.is_empty() => p,
        _ => return Ok(vec![identity; t.len()]),
    };
    let step = 1.0 / rate;
    let horizon = t.last().copied().unwrap_or(0.0) + step;
    let path: Arc<dyn crate::path::Path> = Arc::new(scenario.path.clone());
    let motion = BaseMotion::new(
        &scenario.model,
        path,
        profile,
        scenario.initial_twist(),
        step,
        horizon,
    )?;
    // Gravity is given in the root frame A at t = 0; B starts at the world's origin and axes.
    let g = scenario.model.base().root_pose.rotation() * scenario.model.gravity();
    t.iter()
        .map(|&tk| {
            let k = (tk * rate).round() as usize;
            let g_b = motion.pose(k).ok_or_else(|| {
                Error::Usage(format!(
                    "the base motion ends before t = {tk} s of the plan"
                ))
            })?;
            let p = g_b.position + g * (0.5 * tk * tk);
            let q = g_b.attitude;
            Ok([p.x, p.y, p.z, q.i, q.j, q.k, q.w])
        })
        .collect()
}

/// The recording of the plan, optimize or simulate folder `dir` (module docs).
///
/// Errors: `dir` missing or of another kind (a compare folder: export one of its plan or
/// simulation sub-folders), its files unreadable or not matching its scenario.
pub fn export(dir: &Path) -> Result<Recording, Error> {
    let kind = folder_kind(dir)?;
    let (plan_dir, simulated) = if kind == FolderKind::Simulate {
        let run = io::simulation::read(dir)?;
        let states = SimulatedStates {
            t: run.t,
            q: run.q,
            qd: run.qd,
        };
        (crate::report::plan_folder_of(dir)?, Some((states, run.n)))
    } else {
        (dir.to_path_buf(), None)
    };
    let scenario = folder_scenario(&plan_dir)?;
    let (header, plan) = io::trajectory::read(&plan_dir)?;
    let model = &scenario.model;
    let n = plan.n;
    if model.dof() != n {
        return Err(IoError::format(
            &plan_dir.join(TRAJECTORY_FILE),
            format!(
                "{n} joints, but its scenario '{}' has {}",
                scenario.name,
                model.dof()
            ),
        )
        .into());
    }
    if let Some((_, m)) = &simulated {
        if *m != n {
            return Err(IoError::format(
                &dir.join(SIMULATION_FILE),
                format!("{m} joints, but its plan has {n}"),
            )
            .into());
        }
    }
    let summary: serde_json::Value = io::read_json(&plan_dir.join(SUMMARY_FILE))?;
    let joints: Vec<String> = summary
        .get("joints")
        .and_then(|j| serde_json::from_value(j.clone()).ok())
        .filter(|j: &Vec<String>| j.len() == n)
        .unwrap_or_else(|| scenario.joint_names.clone());

    let names = frame_names(&scenario);
    let chain = model.chain();
    let mut frames = vec![Frame {
        parent: names.world.clone(),
        child: names.base.clone(),
    }];
    for joint_body in chain.joints().iter().zip(chain.bodies()) {
        let (joint, body) = joint_body;
        let parent = match joint.parent {
            Some(p) => chain.bodies()[p].name.clone(),
            None => chain.root_link().to_string(),
        };
        frames.push(Frame {
            parent,
            child: body.name.clone(),
        });
    }
    let law = match header.base_mode {
        BaseMode::Free => Some(folder_law(&plan_dir)?),
        _ => None,
    };
    let base = plan_base_poses(
        &scenario,
        law.as_ref(),
        header.base_mode,
        plan.rate,
        &plan.t,
    )?;
    let samples = plan.t.len();
    let mut poses = Vec::with_capacity(samples * frames.len());
    for (k, base_pose) in base.iter().enumerate() {
        poses.push(*base_pose);
        for (i, joint) in chain.joints().iter().enumerate() {
            let x = joint.origin.then_rotate(&joint.axis, plan.q[k * n + i]);
            poses.push(pose(x.rotation(), x.translation()));
        }
    }
    let mount = &model.base().root_pose;
    let mut static_frames = vec![(
        Frame {
            parent: names.base.clone(),
            child: chain.root_link().to_string(),
        },
        pose(mount.rotation(), mount.translation()),
    )];
    if let Some(payload) = model.payload() {
        static_frames.push((
            Frame {
                parent: chain.bodies()[payload.body].name.clone(),
                child: names.payload.clone(),
            },
            pose(payload.pose.rotation(), payload.pose.translation()),
        ));
    }
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let q_motor = plan
        .q_m
        .iter()
        .enumerate()
        .map(|(j, q_m)| q_m / gear[j % n])
        .collect();
    let robot_description = io::urdf::write(&scenario, &names);
    let mut inputs: Vec<PathBuf> = [TRAJECTORY_FILE, SUMMARY_FILE, TIMELAW_FILE]
        .iter()
        .chain(&[io::SCENARIO_FILE, io::MODEL_FILE, io::MANIFEST_FILE])
        .map(|f| plan_dir.join(f))
        .collect();
    inputs.push(plan_dir.join(io::provenance::URDF_FILE));
    if simulated.is_some() {
        inputs.extend([SIMULATION_FILE, SUMMARY_FILE, io::MANIFEST_FILE].map(|f| dir.join(f)));
    }
    Ok(Recording {
        source: dir.to_path_buf(),
        kind,
        joints,
        rate: plan.rate,
        t: plan.t,
        q: plan.q,
        qd: plan.qd,
        q_motor,
        tau_m: plan.tau_m,
        base_wrench: plan.f_b,
        names,
        frames,
        poses,
        static_frames,
        robot_description,
        simulated: simulated.map(|(s, _)| s),
        inputs,
    })
}
