//! `flextraj export`: a plan, optimize or simulate folder as a recording for robotics tools.
//! The recording is made by [`flextraj::study::export`] and written by [`flextraj::io::mcap`];
//! this command parses its arguments, calls them and prints what it wrote.

use flextraj::io::{mcap, refuse_overwriting_input};
use std::path::PathBuf;

/// Arguments of `flextraj export`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes an MCAP file of ROS 2 messages (CDR), which Foxglove opens and `ros2 bag play` replays:
  /robot_description  std_msgs/msg/String           the model as URDF (latched, first)
  /tf_static, /tf     tf2_msgs/msg/TFMessage        world -> base -> links -> payload
  /joint_states       sensor_msgs/msg/JointState    q, qd, effort = motor torque
  /motor_states       sensor_msgs/msg/JointState    q_m / N (link side), effort = motor torque
  /base_wrench        geometry_msgs/msg/WrenchStamped  the holding wrench (controlled base)
  /simulated/joint_states                           simulated q, qd (simulate folders)
every topic but the latched ones at the control rate, stamped from t = 0.")]
pub struct Args {
    /// Folder written by plan, optimize or simulate.
    pub dir: PathBuf,
    /// The MCAP file to write (replaced whole if it exists).
    #[arg(long, value_name = "FILE")]
    pub mcap: PathBuf,
}

/// Runs `flextraj export`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let recording = flextraj::study::export(&args.dir)?;
    let inputs: Vec<&std::path::Path> = recording.inputs.iter().map(PathBuf::as_path).collect();
    refuse_overwriting_input(&args.mcap, &inputs)?;
    mcap::write(&recording, &args.mcap)?;
    eprintln!(
        "export: {} samples at {} Hz, {} joints, {} frames{} -> {}",
        recording.t.len(),
        recording.rate,
        recording.joints.len(),
        recording.frames.len() + recording.static_frames.len(),
        match &recording.simulated {
            Some(s) => format!(", {} simulated instants", s.t.len()),
            None => String::new(),
        },
        args.mcap.display()
    );
    Ok(())
}
