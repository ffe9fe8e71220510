//! `flextraj ik`: an end configuration for a goal pose of the payload (or of a link) in the
//! base frame, as one JSON object on standard output.

use crate::inspect::parse_vector;
use flextraj::scenario::Scenario;
use flextraj::study::{self, IkOptions};
use std::path::PathBuf;

/// Arguments of `flextraj ik`.
#[derive(clap::Args)]
#[command(after_help = "\
Prints q (rad, joints root to tip), the position and rotation errors (m, rad) and the
iterations. The pose is of the payload's COM frame unless --link names a link, in the base
frame B (origin at the base COM). Vectors are comma-separated: --xyz 2.1,0.4,3.0.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Position of the frame in B, m.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y,Z")]
    pub xyz: String,
    /// Orientation of the frame in B, roll-pitch-yaw as a URDF <origin>, rad (default zeros).
    #[arg(long, allow_hyphen_values = true, value_name = "R,P,Y")]
    pub rpy: Option<String>,
    /// The link placed instead of the payload.
    #[arg(long, value_name = "NAME")]
    pub link: Option<String>,
    /// Configuration the search starts from, rad (default: the scenario's first waypoint).
    #[arg(long, allow_hyphen_values = true, value_name = "Q")]
    pub from: Option<String>,
}

fn three(name: &str, v: Option<Vec<f64>>) -> anyhow::Result<[f64; 3]> {
    match v {
        None => Ok([0.0; 3]),
        Some(v) => <[f64; 3]>::try_from(v.as_slice())
            .map_err(|_| anyhow::anyhow!("--{name}: {} values, expected 3", v.len())),
    }
}

/// Runs `flextraj ik`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    crate::warn(&scenario);
    let options = IkOptions {
        link: args.link,
        xyz: three("xyz", parse_vector("xyz", Some(&args.xyz))?)?,
        rpy: three("rpy", parse_vector("rpy", args.rpy.as_deref())?)?,
        start: parse_vector("from", args.from.as_deref())?,
    };
    let outcome = study::ik(&scenario, &options)?;
    println!("{}", flextraj::io::json_text(&outcome));
    Ok(())
}
